// The finite-horizon MPC problems of docs/method.md §3 (nominal MPC and tube RMPC) as condensed QPs
// in the form of qp.h.
//
// Prediction model (M19 without w): x̄_{i+1} = A x̄_i + B v_i, one input (B is n×1). Cost
//     J = Σ_{i=0}^{H-1} ( x̄_iᵀ Q x̄_i + R v_i² ) + x̄_Hᵀ P_f x̄_H.
// Sets are plain rows (double): the state set S_x = {x : A_x x <= b_x} (X for nominal MPC,
// X̄ = X ⊖ Z for RMPC), the input interval S_v = [v_lo, v_hi] (V or V̄), the terminal set
// S_f (Xf or X̄f), and for RMPC the tube set Z, as rows {e : A_Z e <= b_Z} or as a zonotope
// {c + G λ : ‖λ‖∞ <= 1}.
//
// Condensing. With x̄_i = A^i x̄0 + Σ_{j<i} A^{i-1-j} B v_j the trajectory is affine in the
// decision vector z; every matrix of the QP is constant and only the vectors depend on the
// measured state x = x(k), affinely:
//     g = G_x x,   d = d_0 + D_x x,   f = f_0 + F_x x.
//   Nominal MPC: z = (v_0, …, v_{H-1}), x̄0 = x fixed. Rows: x̄_i ∈ S_x for i = 1..H (i = 0 is
//     the measurement, not a constraint), x̄_H ∈ S_f. Bounds: v_i ∈ S_v. No equalities.
//   Tube RMPC (Mayne–Seron–Raković): z = (x̄0, v_0, …, v_{H-1}) [, λ_1..λ_q]. Rows:
//     x̄_i ∈ S_x for i = 0..H, x̄_H ∈ S_f, and x − x̄0 ∈ Z:
//       - Rows form:      -A_Z x̄0 <= b_Z - A_Z x   (exact);
//       - Zonotope form:  x̄0 + G λ = x − c (equalities), -1 <= λ <= 1 (bounds); λ has no cost
//         in J, so the Hessian gets ½ ε ‖λ‖² added to stay positive definite (see
//         MpcProblemOptions::zonotope_regularisation: this can move the optimum, by at most
//         regularisation_bound() in (x̄0, v)).
// The QP objective equals J up to a constant: ½ zᵀHz + gᵀz + objective_constant(x) = J (plus
// ½ ε ‖λ‖² in the zonotope form). H = 2(ΨᵀQ̄Ψ + R·I_v) with Ψ the map z ↦ (x̄_0, …, x̄_H) and
// Q̄ = blkdiag(Q, …, Q, P_f).
//
// Applied input (docs/method.md §3, sign convention u = K x of §0): nominal MPC v_0*; RMPC
// v_0* + K (x − x̄0*).
//
// Row removal: a condensed row is dropped only when it is identically satisfied, i.e. its
// entries in C and D_x are exactly 0 and d_0 >= 0 (a zero row of a set gives such a row).
// No other redundancy is removed. row_origins() says which set row each QP row comes from.
//
// Misuse (wrong sizes, non-finite entries, an empty input interval, an H that is not positive
// definite, bad options) throws std::invalid_argument naming the field. An infeasible MPC
// problem is not misuse: it is the QP solver's outcome (QpStatus::Infeasible).
//
// Cost of the per-step calls: fill() is two matrix–vector products and a copy into
// preallocated vectors (no allocation); applied_input() is a dot product. An MpcProblem does
// not change after construction: its const members may be called from several threads.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <limits>
#include <optional>
#include <utility>
#include <vector>

#include "tubecert/mpc/qp.h"

namespace tubecert::mpc {

/// A polytope {x : A x <= b} given by its rows (m×n, m entries; m = 0 means the whole space).
struct HRows {
  Eigen::MatrixXd A;
  Eigen::VectorXd b;
};

/// A zonotope {c + G λ : ‖λ‖∞ <= 1}; c has n entries, G is n×q (q >= 0).
struct Zonotope {
  Eigen::VectorXd c;
  Eigen::MatrixXd G;
};

/// The prediction model and cost of docs/method.md §3 (M19 without the disturbance).
struct PredictionModel {
  Eigen::MatrixXd A;    // n×n (A_m)
  Eigen::MatrixXd B;    // n×1 (b or b_ℓ1)
  Eigen::MatrixXd Q;    // n×n symmetric (stage state weight)
  double R = 0;         // > 0 (stage input weight)
  Eigen::MatrixXd P_f;  // n×n symmetric (terminal weight; the DARE solution in §3)
  int horizon = 0;      // H >= 1
};

/// The constraint sets of one MPC problem (X, V, Xf for nominal MPC; X̄, V̄, X̄f for RMPC).
struct MpcSets {
  HRows state;  // S_x, n columns
  double v_lo = -std::numeric_limits<double>::infinity();  // S_v = [v_lo, v_hi]; ±inf: no bound
  double v_hi = std::numeric_limits<double>::infinity();
  HRows terminal;  // S_f, n columns (0 rows: no terminal set)
  /// Tube RMPC only, optional (empty: none): a box [box_lo, box_hi] that contains S_x. It
  /// becomes simple bounds on x̄0, redundant with x̄0 ∈ S_x (choose it strictly larger, so
  /// that it is never active); with it every variable is bounded, which lets an infeasibility
  /// certificate be checked in floating point (qp.h, farkas_proves_infeasible).
  Eigen::VectorXd box_lo, box_hi;
  /// Tube RMPC only, optional (0 rows: none): mixed rows [a_x a_v] (x̄_i; v_i) <= b over the
  /// pair of every stage i = 0..H−1 (n + 1 columns): the plant input in the tube.
  HRows mixed;
};

/// The tube set Z of the RMPC, in one form or both (the problem then picks one,
/// MpcProblemOptions::tube_form).
struct TubeSet {
  std::optional<HRows> rows;
  std::optional<Zonotope> zonotope;

  static TubeSet from_rows(HRows r) { return TubeSet{std::move(r), std::nullopt}; }
  static TubeSet from_zonotope(Zonotope z) { return TubeSet{std::nullopt, std::move(z)}; }
};

enum class MpcKind { Nominal, Tube };
/// How x − x̄0 ∈ Z enters the QP. Auto: Rows when Z.rows is given and has at most n + 2q rows
/// (the n equalities and 2q bounds the zonotope form adds), or when no zonotope is given;
/// Zonotope otherwise. Ties go to Rows, which is exact.
enum class TubeForm { Auto, Rows, Zonotope };

const char* to_string(MpcKind kind);
const char* to_string(TubeForm form);

struct MpcProblemOptions {
  /// Which form of Z to use in the tube problem (ignored for nominal MPC).
  TubeForm tube_form = TubeForm::Auto;
  /// Zonotope form only: the Hessian block of λ is ε·I with
  ///     ε = zonotope_regularisation · max_j (H_y)_jj,
  /// H_y the Hessian block of y = (x̄0, v) (relative, so it scales with the cost). The QP then
  /// minimises J(y) + ½ ε ‖λ‖² instead of J(y): its y-part differs from the exact optimum y*
  /// by at most regularisation_bound() = sqrt(ε q / μ) in the 2-norm (μ = λ_min(H_y)), and J
  /// by at most ε q / 2 (proof in docs/mpc.md). Larger: a better-conditioned QP, a larger
  /// shift. Must be finite and > 0.
  double zonotope_regularisation = 1e-9;
  /// Q and P_f must be symmetric: |M_ij − M_ji| <= symmetry_tolerance · max |M_ij|
  /// (std::invalid_argument otherwise). They are then symmetrised.
  double symmetry_tolerance = 1e-12;

  /// Throws std::invalid_argument naming the first invalid field.
  void validate() const;
};

/// Where a QP row comes from: set row `set_row` of S_x (State) at stage `stage`, of S_f
/// (Terminal, stage = H), of Z's rows (Tube, stage = 0) or of the mixed rows (Mixed, at stage).
struct RowOrigin {
  enum class Kind : std::uint8_t { State, Terminal, Tube, Mixed };
  Kind kind = Kind::State;
  int stage = 0;
  int set_row = 0;
  bool operator==(const RowOrigin&) const = default;
};

/// A decoded solution.
struct MpcSolution {
  Eigen::VectorXd xbar0;       // n: x̄0* (= x for nominal MPC)
  Eigen::VectorXd v;           // H: v_0*, …, v_{H-1}*
  Eigen::MatrixXd trajectory;  // n×(H+1): column i is x̄_i
  double applied_input = 0;    // v_0* (nominal), v_0* + K (x − x̄0*) (tube)
};

class MpcProblem {
 public:
  /// Nominal MPC: x̄0 = x fixed, sets (X, V, Xf). Throws std::invalid_argument on misuse.
  static MpcProblem nominal(const PredictionModel& model, const MpcSets& sets,
                            const MpcProblemOptions& options = {});
  /// Tube RMPC: x̄0 free, sets (X̄, V̄, X̄f), tube x − x̄0 ∈ Z, ancillary gain K (1×n, u = K x).
  static MpcProblem tube(const PredictionModel& model, const MpcSets& sets, const TubeSet& Z,
                         const Eigen::MatrixXd& K, const MpcProblemOptions& options = {});

  MpcKind kind() const { return kind_; }
  /// Rows or Zonotope for the tube problem (the resolved choice), Auto for nominal MPC.
  TubeForm tube_form() const { return form_; }
  int state_dim() const { return n_; }
  int horizon() const { return H_; }

  // ---- layout of z ----
  Eigen::Index num_variables() const { return H_qp_.rows(); }
  Eigen::Index num_rows() const { return C_.rows(); }
  Eigen::Index num_equalities() const { return E_.rows(); }
  /// Offset of x̄0 in z (tube), -1 for nominal MPC.
  Eigen::Index xbar0_offset() const { return kind_ == MpcKind::Tube ? 0 : -1; }
  /// Offset of v_0 in z (v_i at input_offset() + i).
  Eigen::Index input_offset() const { return kind_ == MpcKind::Tube ? n_ : 0; }
  /// Offset of λ_1 in z (zonotope form), -1 otherwise; num_lambda() = q (0 otherwise).
  Eigen::Index lambda_offset() const { return form_ == TubeForm::Zonotope ? n_ + H_ : -1; }
  Eigen::Index num_lambda() const { return q_; }

  // ---- the constant parts of the QP ----
  const Eigen::MatrixXd& hessian() const { return H_qp_; }
  const Eigen::MatrixXd& constraint_matrix() const { return C_; }
  const Eigen::VectorXd& lower_bounds() const { return lo_; }
  const Eigen::VectorXd& upper_bounds() const { return hi_; }
  const Eigen::MatrixXd& equality_matrix() const { return E_; }
  // ---- the affine maps of the vectors: g = G_x x, d = d_0 + D_x x, f = f_0 + F_x x ----
  const Eigen::MatrixXd& gradient_map() const { return Gx_; }
  const Eigen::VectorXd& row_offset() const { return d0_; }
  const Eigen::MatrixXd& row_state_map() const { return Dx_; }
  const Eigen::VectorXd& equality_offset() const { return f0_; }
  const Eigen::MatrixXd& equality_state_map() const { return Fx_; }
  /// One entry per QP row (see RowOrigin); removed_rows() counts the identically satisfied
  /// rows that were dropped.
  const std::vector<RowOrigin>& row_origins() const { return origins_; }
  Eigen::Index removed_rows() const { return removed_; }
  /// The stacked prediction: (x̄_0; …; x̄_H) = Φ x + Ψ z (Φ is 0 for the tube problem, whose
  /// x̄0 is in z). Φ: n(H+1)×n, Ψ: n(H+1)×num_variables() (zero columns for λ).
  const Eigen::MatrixXd& prediction_state_map() const { return Phi_; }
  const Eigen::MatrixXd& prediction_decision_map() const { return Psi_; }
  /// The ancillary gain K (1×n; zero for nominal MPC).
  const Eigen::RowVectorXd& gain() const { return K_; }

  // ---- the data the QP was built from (for other formulations, e.g. sparse_mpc.h) ----
  /// The prediction model as used: Q and P_f symmetrised.
  const PredictionModel& model() const { return model_; }
  /// The constraint sets as given.
  const MpcSets& sets() const { return sets_; }
  /// Z in the resolved form: rows (TubeForm::Rows) or zonotope (TubeForm::Zonotope); the
  /// other one (and both, for nominal MPC) empty.
  const HRows& tube_rows() const { return tube_rows_; }
  const Zonotope& tube_zonotope() const { return tube_zonotope_; }

  /// The absolute ε on the λ block (0 unless the zonotope form is used).
  double regularisation() const { return eps_; }
  /// sqrt(ε q / μ): the bound on ‖y_ε − y*‖₂ of MpcProblemOptions::zonotope_regularisation
  /// (0 unless the zonotope form is used).
  double regularisation_bound() const { return reg_bound_; }

  // ---- per step ----
  /// A Qp with the constant matrices and vectors of the right sizes (zeros until fill()).
  Qp make_qp() const;
  /// make_qp() followed by fill(x, ·).
  Qp make_qp(const Eigen::Ref<const Eigen::VectorXd>& x) const;
  /// Writes g, d, f for the measured state x (n entries) into qp (the matrices are not
  /// touched). Resizes qp.g, qp.d, qp.f only when their sizes are wrong (so after make_qp()
  /// it does not allocate). Throws std::invalid_argument when x has the wrong size.
  void fill(const Eigen::Ref<const Eigen::VectorXd>& x, Qp& qp) const;
  /// The same into caller-owned vectors of sizes num_variables(), num_rows(),
  /// num_equalities() (std::invalid_argument otherwise). Does not allocate.
  void fill(const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::Ref<Eigen::VectorXd> g,
            Eigen::Ref<Eigen::VectorXd> d, Eigen::Ref<Eigen::VectorXd> f) const;

  /// The constant of the objective: xᵀ Φᵀ Q̄ Φ x (nominal MPC), 0 (tube).
  double objective_constant(const Eigen::Ref<const Eigen::VectorXd>& x) const;
  /// J of docs/method.md §3 at z for the state x (without the ½ ε ‖λ‖² of the zonotope form).
  double cost(const Eigen::Ref<const Eigen::VectorXd>& z, const Eigen::Ref<const Eigen::VectorXd>& x) const;

  // ---- decoding ----
  /// The applied input: v_0* (nominal), v_0* + K (x − x̄0*) (tube). Does not allocate.
  double applied_input(const Eigen::Ref<const Eigen::VectorXd>& z,
                       const Eigen::Ref<const Eigen::VectorXd>& x) const;
  /// The predicted nominal trajectory x̄_0..x̄_H from the condensed maps into `out` (n×(H+1)).
  void trajectory(const Eigen::Ref<const Eigen::VectorXd>& z, const Eigen::Ref<const Eigen::VectorXd>& x,
                  Eigen::Ref<Eigen::MatrixXd> out) const;
  Eigen::MatrixXd trajectory(const Eigen::Ref<const Eigen::VectorXd>& z,
                             const Eigen::Ref<const Eigen::VectorXd>& x) const;
  /// Everything of MpcSolution (resizes `out` when needed).
  void decode(const Eigen::Ref<const Eigen::VectorXd>& z, const Eigen::Ref<const Eigen::VectorXd>& x,
              MpcSolution& out) const;
  MpcSolution decode(const Eigen::Ref<const Eigen::VectorXd>& z, const Eigen::Ref<const Eigen::VectorXd>& x) const;

 private:
  MpcProblem() = default;
  void check_x(Eigen::Index size, const char* what) const;
  void check_z(Eigen::Index size) const;

  MpcKind kind_ = MpcKind::Nominal;
  TubeForm form_ = TubeForm::Auto;
  int n_ = 0, H_ = 0;
  Eigen::Index q_ = 0;
  Eigen::MatrixXd H_qp_, C_, E_;
  Eigen::VectorXd lo_, hi_;
  Eigen::MatrixXd Gx_, Dx_, Fx_;
  Eigen::VectorXd d0_, f0_;
  Eigen::MatrixXd Phi_, Psi_;
  Eigen::MatrixXd M0_;  // Φᵀ Q̄ Φ (nominal), for objective_constant
  Eigen::RowVectorXd K_;
  PredictionModel model_;
  MpcSets sets_;
  HRows tube_rows_;
  Zonotope tube_zonotope_;
  std::vector<RowOrigin> origins_;
  Eigen::Index removed_ = 0;
  double eps_ = 0, reg_bound_ = 0;
};

}  // namespace tubecert::mpc
