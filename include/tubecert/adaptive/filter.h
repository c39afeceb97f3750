// The ℓ1 low-pass filter C(z) of the control law (M6) as a discrete state-space system.
#pragma once

#include <Eigen/Core>

namespace tubecert {
struct FilterSpec;
}

namespace tubecert::adaptive {

/// A single-input single-output discrete filter in double, in state-space form:
///
///   s(k+1) = A_c s(k) + b_c v(k),   y(k) = c_cᵀ s(k) + d_c v(k),   s(0) = 0.
///
/// The output at time k depends on v(k) through the feedthrough d_c: d_c ≠ 0 gives a
/// biproper filter such as the first-order (M7), d_c = 0 a strictly proper one; both are
/// accepted. Order 0 (no state, C(z) = d_c) is allowed; the default-constructed filter is
/// C(z) = 1. step(v) returns y(k) and advances the state to s(k+1), so after step k the
/// state() is s(k+1). Stability and C(1) = 1 are the caller's business (io validates them
/// for problem files); dc_gain() computes C(1) = c_cᵀ(I − A_c)⁻¹b_c + d_c.
class Filter {
 public:
  Filter();  // C(z) = 1
  /// Throws std::invalid_argument if the dimensions do not agree (A_c square, b_c, c_c of its order).
  Filter(Eigen::MatrixXd Ac, Eigen::VectorXd bc, Eigen::VectorXd cc, double dc);
  /// (M7): C(z) = ω / (1 + (ω − 1) z⁻¹), realised with s(k) = y(k−1):
  /// A_c = 1 − ω, b_c = ω, c_c = 1 − ω, d_c = ω.
  static Filter first_order(double omega);
  /// The double realisation of a problem's filter (a FirstOrder spec is realised as above
  /// with 1 − ω formed exactly and rounded once; a StateSpace spec is rounded entry by entry).
  static Filter from_spec(const FilterSpec& spec);

  /// y(k) for input v(k) (computed from s(k) first, then s ← A_c s + b_c v).
  double step(double v);
  /// y(k) for input v(k) without advancing the state.
  double output(double v) const;
  /// Back to s = 0.
  void reset();
  const Eigen::VectorXd& state() const { return s_; }
  /// Throws std::invalid_argument on a size mismatch.
  void set_state(const Eigen::VectorXd& s);

  /// C(1) = c_cᵀ(I − A_c)⁻¹b_c + d_c (LU in double; I − A_c must be invertible).
  double dc_gain() const;
  Eigen::Index order() const { return Ac_.rows(); }
  bool strictly_proper() const { return dc_ == 0.0; }

  const Eigen::MatrixXd& Ac() const { return Ac_; }
  const Eigen::VectorXd& bc() const { return bc_; }
  const Eigen::VectorXd& cc() const { return cc_; }
  double dc() const { return dc_; }

 private:
  Eigen::MatrixXd Ac_;
  Eigen::VectorXd bc_, cc_;
  double dc_ = 1.0;
  Eigen::VectorXd s_;
};

}  // namespace tubecert::adaptive
