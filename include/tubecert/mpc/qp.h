// The convex quadratic program of the MPC layer, its result and its infeasibility evidence.
//
//   minimise   ½ zᵀ H z + gᵀ z          over z ∈ Rⁿ
//   subject to C z <= d                 (m inequality rows, "rows")
//              lo <= z <= hi            (simple bounds; entries may be -inf / +inf)
//              E z  = f                 (p equality rows)
//
// Conventions (used by every backend and by verify_infeasibility):
//   - H is symmetric positive definite (the MPC problems are strictly convex), so a feasible
//     problem has exactly one minimiser.
//   - Multipliers satisfy the stationarity condition
//         H z + g + Cᵀ λ_rows + λ_bounds + Eᵀ λ_eq = 0,
//     with λ_rows >= 0 and λ_bounds(j) > 0 when the upper bound of z_j is active, < 0 when
//     the lower bound is active (one signed vector for both sides of the box), λ_eq free.
//   - An infeasible problem is an outcome (QpStatus::Infeasible), never an exception. Only
//     misuse throws: std::invalid_argument naming what was expected and what came
//     (mismatched sizes, NaN/inf where finite numbers are required, lo = +inf, hi = -inf,
//     an H that is not symmetric positive definite).
//   - Empty lo / hi vectors mean "no bound on that side"; a C or E with zero rows means
//     "no rows of that kind" (its column count is then not checked).
//
// Infeasibility evidence (a Farkas certificate, treating the bounds as rows z_j <= hi_j and
// -z_j <= -lo_j): y_rows, y_upper, y_lower >= 0 and μ free with
//     Cᵀ y_rows + y_upper - y_lower + Eᵀ μ = 0   and   dᵀ y_rows + hiᵀ y_upper - loᵀ y_lower + fᵀ μ < 0
// (multipliers of infinite bounds are 0). If such numbers exist the constraints have no
// common point: multiplying the rows by them and summing gives 0 <= (negative number).
// A certificate computed in floating point satisfies the first identity only to rounding;
// verify_infeasibility() decides in exact rational arithmetic (see its comment).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

namespace tubecert::mpc {

/// The QP data (a plain value; see the file comment for the conventions).
struct Qp {
  Eigen::MatrixXd H;   // n×n, symmetric positive definite
  Eigen::VectorXd g;   // n
  Eigen::MatrixXd C;   // m×n (m may be 0)
  Eigen::VectorXd d;   // m, finite
  Eigen::VectorXd lo;  // n or empty; entries finite or -inf
  Eigen::VectorXd hi;  // n or empty; entries finite or +inf
  Eigen::MatrixXd E;   // p×n (p may be 0)
  Eigen::VectorXd f;   // p, finite

  Eigen::Index num_variables() const { return H.rows(); }
  Eigen::Index num_rows() const { return C.rows(); }
  Eigen::Index num_equalities() const { return E.rows(); }

  /// Checks sizes and finiteness (not definiteness: the solvers check that when they
  /// factorise H). Throws std::invalid_argument naming the first offending field, what was
  /// expected and what came.
  void validate() const;
};

/// The checks of Qp::validate() split by what changes between solves, for solvers that take
/// the matrices once (setup) and the vectors per solve. Both throw std::invalid_argument.
/// check_qp_matrices: H n×n (n >= 1) finite; C m×n, E p×n finite (zero rows allowed);
/// lo, hi of size n or empty, lo without NaN or +inf, hi without NaN or -inf.
void check_qp_matrices(const Eigen::MatrixXd& H, const Eigen::MatrixXd& C, const Eigen::MatrixXd& E,
                       const Eigen::VectorXd& lo, const Eigen::VectorXd& hi);
/// check_qp_vectors: g of size n, d of size m, f of size p, all finite.
void check_qp_vectors(Eigen::Index n, Eigen::Index m, Eigen::Index p, const Eigen::Ref<const Eigen::VectorXd>& g,
                      const Eigen::Ref<const Eigen::VectorXd>& d, const Eigen::Ref<const Eigen::VectorXd>& f);

enum class QpStatus {
  Solved,           // z is the minimiser to the solver's tolerances; multipliers are valid
  Infeasible,       // the constraints have no common point (with evidence when has_farkas)
  IterationLimit,   // the iteration cap was reached; z is the last iterate
  NumericalFailure  // a non-finite number, or the backend gave up for numerical reasons
};

const char* to_string(QpStatus status);

/// One constraint of an active set: row i of C, or the upper / lower bound of z_index.
/// Equality rows are always active and never listed.
struct ActiveConstraint {
  enum class Kind : std::uint8_t { Row, Upper, Lower };
  Kind kind = Kind::Row;
  int index = 0;
  bool operator==(const ActiveConstraint&) const = default;
};

/// A Farkas certificate of infeasibility (see the file comment). Sizes m, n, n, p.
struct Farkas {
  Eigen::VectorXd y_rows;   // >= 0, one per row of C
  Eigen::VectorXd y_upper;  // >= 0, one per variable; 0 where hi = +inf
  Eigen::VectorXd y_lower;  // >= 0, one per variable; 0 where lo = -inf
  Eigen::VectorXd mu_eq;    // free sign, one per equality row
};

/// The outcome of one solve. Sizes: z, lambda_bounds n; lambda_rows m; lambda_eq p.
struct QpResult {
  QpStatus status = QpStatus::NumericalFailure;
  Eigen::VectorXd z;              // the solution (Solved) or the last iterate (otherwise)
  Eigen::VectorXd lambda_rows;    // multipliers of C z <= d (>= 0)
  Eigen::VectorXd lambda_bounds;  // signed bound multipliers (+ upper active, - lower active)
  Eigen::VectorXd lambda_eq;      // multipliers of E z = f
  double objective = 0;           // ½ zᵀHz + gᵀz at z
  /// Active-set backend: steps of the dual method (each adds or drops one constraint; the
  /// factorisation of a warm-start set is not counted). Ipopt: its iteration count.
  int iterations = 0;
  /// Active-set backend: how many constraints of the warm-start set were taken into the
  /// starting active set (after removing dependent ones and ones with negative multipliers).
  int warm_start_used = 0;
  /// The active inequality constraints at z (rows and bounds; equalities are not listed).
  /// Pass it to the next solve as its warm start. Ipopt: the rows and bounds whose
  /// multiplier exceeds its threshold (IpoptQpOptions), an approximation.
  std::vector<ActiveConstraint> active_set;
  /// True when status == Infeasible and `farkas` holds a certificate.
  bool has_farkas = false;
  Farkas farkas;  // meaningful only when has_farkas
  /// A static explanation of the status (never owned memory), e.g. why no certificate.
  const char* detail = "";

  bool solved() const { return status == QpStatus::Solved; }
};

/// Optimality residuals of a candidate solution of a QP (all ∞-norms, in double).
struct KktResiduals {
  double stationarity = 0;     // ‖H z + g + Cᵀλ_rows + λ_bounds + Eᵀλ_eq‖∞
  double primal = 0;           // max violation of C z <= d, lo <= z <= hi, |E z - f|
  double dual_sign = 0;        // max violation of λ_rows >= 0 and of the bound multiplier signs
  double complementarity = 0;  // max |λ_i| · |slack_i| over rows and bounds
};

/// The largest violation of z's constraints in the active-set solver's measure
/// (ActiveSetOptions::feasibility_tolerance): (c_iᵀz − d_i)/‖c_i‖₂ over the rows,
/// |e_iᵀz − f_i|/‖e_i‖₂ over the equalities (zero rows: the unscaled residual), z_j − hi_j and
/// lo_j − z_j over the bounds; 0 when all hold. +inf for a z with a NaN or of the wrong size.
double scaled_primal_violation(const Qp& qp, const Eigen::VectorXd& z);

/// KKT residuals of (z, multipliers) of `result` for `qp` (the result's vectors must have the
/// QP's sizes; throws std::invalid_argument otherwise). A bound multiplier of the wrong
/// sign for its side, or on an infinite bound, counts in dual_sign.
KktResiduals kkt_residuals(const Qp& qp, const QpResult& result);

/// The certificate's own residuals in double: ‖Cᵀy + y_upper - y_lower + Eᵀμ‖∞, the gap
/// dᵀy + hiᵀy_upper - loᵀy_lower + fᵀμ (should be < 0; infinite-bound terms skipped when
/// their multiplier is 0), and the most negative multiplier (should be >= 0).
struct FarkasResiduals {
  double combination = 0;
  double gap = 0;
  double min_multiplier = 0;
};
FarkasResiduals farkas_residuals(const Qp& qp, const Farkas& certificate);

/// How the certificate itself was turned into an exact proof (InfeasibilityVerdict::proof).
enum class CertificateProof {
  None,              // it could not be (the LP verdict still stands on its own)
  AsGiven,           // y, μ taken as exact rationals: the combination is exactly 0, the gap < 0
  BoundRepair,       // the exact residual r = Cᵀy + y_upper − y_lower + Eᵀμ was absorbed into
                     // finite bounds (y_upper_j += max(−r_j, 0), y_lower_j += max(r_j, 0))
  KernelProjection,  // y restricted to its support, projected exactly onto the kernel of the
                     // support's normals (the exact dependency the floating point only saw)
};
const char* to_string(CertificateProof proof);

/// What verify_infeasibility() found.
struct InfeasibilityVerdict {
  /// THE VERDICT: the exact LP feasibility test (geometry/lp.h, rationals) of
  /// {C z <= d, lo <= z <= hi, E z = f}, with every double taken as the rational it is, found
  /// the set empty. It does not depend on the certificate.
  bool infeasible = false;
  /// An independent exact proof from the certificate itself (after at most one of the
  /// repairs of CertificateProof): multipliers >= 0 on inequality rows and bounds, none on an
  /// infinite bound, the combination exactly 0 and the exact gap < 0. When true, `infeasible`
  /// is true as well (two proofs of the same fact). A floating-point certificate often fails
  /// AsGiven (its combination is 0 only to rounding); with finite bounds BoundRepair nearly
  /// always succeeds; without bounds the rows may even be exactly feasible far away (then the
  /// LP says feasible and no repair can succeed).
  bool certificate_proves = false;
  CertificateProof proof = CertificateProof::None;
  /// The exact gap of the proof (or of the last attempt), rounded to double; NaN when no
  /// attempt got as far as a gap.
  double exact_gap = 0;
  /// The certificate's residuals in double, as given (no repair).
  FarkasResiduals residuals;
  /// A static explanation when certificate_proves is false (empty otherwise).
  const char* detail = "";
};

/// A floating-point proof of infeasibility from a certificate, with every rounding bounded
/// (the QP's doubles are taken as the exact data). It needs every variable bounded (finite
/// lo and hi): with ρ = Cᵀy + Eᵀμ (y >= 0 the row multipliers, negative entries read as 0),
/// every feasible z satisfies ρᵀz <= dᵀy + fᵀμ, while over the box ρᵀz >= Σ_j min(ρ_j lo_j,
/// ρ_j hi_j); so Σ_j min(ρ_j lo_j, ρ_j hi_j) > dᵀy + fᵀμ proves the rows have no common point
/// in the box. ρ_j is known as ρ̃_j ± e_j (e_j = 2(m+p+4)u Σ_i |C_ij| y_i + |E_ij||μ_i|), the
/// minimum is taken over both ends, and both sides carry their own rounding bound.
/// True only when that proves it (false says nothing: use verify_infeasibility). O(mn).
bool farkas_proves_infeasible(const Qp& qp, const Farkas& certificate);

/// Checks a claimed infeasibility of qp exactly. The objective (H, g) plays no role. Throws
/// std::invalid_argument when the certificate's sizes do not match the QP or an entry is not
/// finite (and from qp.validate()). Cost: one exact LP of n variables and
/// m + 2p + (number of finite bounds) rows.
InfeasibilityVerdict verify_infeasibility(const Qp& qp, const Farkas& certificate);

}  // namespace tubecert::mpc
