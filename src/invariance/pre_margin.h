// The per-vertex margin LP of the certificate K ⊆ Pre(S) ∩ within for one input (m = 1),
// decided without a general LP (internal header of the invariance module).
//
// certify_subset_of_pre solves, at every vertex v of K, the exact LP
//   t*(v) = max { t : a_k u + t <= r_k(v) for every row k },   r_k(v) = β_k − α_kᵀ v,
// whose rows are those of S (α = F A, a = F B, β = g), of U (α = 0) and the mixed rows
// (α = P_x, a = P_u, β = p). With one input this is the peak of the concave piecewise-linear
// function φ(u) = min_k (r_k − a_k u), and it has a closed form: every row with a_k = 0 bounds
// t by r_k, and every pair i, j with a_i > 0 > a_j bounds it by the weighted mean
//   t_ij = (a_i r_j − a_j r_i) / (a_i − a_j)   (multipliers −a_j/(a_i − a_j), a_i/(a_i − a_j) >= 0,
//                                               summing to 1, cancelling u),
// which the two lines reach at u_ij = (r_i − r_j) / (a_i − a_j). LP duality in two variables
// gives t* = min(min_{a_k = 0} r_k, min_{a_i > 0 > a_j} t_ij) whenever both signs occur (U is a
// bounded interval, so they do).
//
// evaluate() finds the peak in floating point, then proves it exactly: the exact r_k of the
// few rows (near-)active at the peak give a dual bound t_c >= t* (a pair or a zero row), and a
// point u_c (the pair's crossing, or the floating-point peak for a zero row) at which every
// row satisfies r_k − a_k u_c >= t_c gives t* >= t_c. That check is done by the proven
// rounding bound of geometry/filtered_rows.h for rows it separates clearly, and exactly for
// the others. If any step fails the answer is Undecided and the caller solves the exact LP
// as before. Before all that, a rigorous floating-point lower bound of φ at the floating-point
// peak may already prove t* >= threshold (Kind::AtLeast), which is all the certificate needs
// for a vertex that cannot lower its margin.
#pragma once

#include <Eigen/Core>
#include <optional>

#include "tubecert/geometry/rational.h"

namespace tubecert::invariance_detail {

class OneInputPreMargin {
 public:
  /// The rows a_k u + t <= β_k − α_kᵀ v: alpha R×n, a and beta R entries. Throws
  /// std::invalid_argument on mismatched sizes.
  OneInputPreMargin(const QMatrix& alpha, const QVector& a, const QVector& beta);

  struct Result {
    enum class Kind {
      AtLeast,   // proven t*(v) >= threshold; value not computed
      Exact,     // value = t*(v), proven exactly
      Undecided  // the closed form could not be proven: solve the exact LP
    };
    Kind kind = Kind::Undecided;
    Rational value;
  };

  /// t*(v) at the point v (n entries, canonical rationals), or the proof t*(v) >= threshold.
  Result evaluate(const QVector& v, const Rational& threshold) const;

  Eigen::Index rows() const { return a_.size(); }

 private:
  Rational exact_r(Eigen::Index k, const QVector& v) const;  // β_k − α_kᵀ v

  // The steps of evaluate() (pre_margin.cpp says what each proves).
  struct FloatRows;  // ṽ, its radii, r̃ and the parts of their error bounds
  struct FloatPeak {
    double u = 0, t = 0;  // ũ and t̃ = φ̃(ũ) capped by the zero rows
  };
  bool float_rows(const QVector& v, FloatRows& f) const;
  std::optional<FloatPeak> float_peak(const FloatRows& f) const;
  bool proves_at_least(const FloatRows& f, double u, const Rational& threshold) const;
  std::optional<Rational> exact_peak(const QVector& v, const FloatRows& f, const FloatPeak& peak) const;

  QMatrix alpha_;
  QVector a_, beta_;
  Eigen::VectorXi sign_;  // sgn(a_k), exact
  Eigen::MatrixXd alpha_d_, abs_alpha_d_;
  Eigen::VectorXd a_d_, beta_d_;
  bool float_ok_ = true;  // every coefficient converted to a finite double
};

}  // namespace tubecert::invariance_detail
