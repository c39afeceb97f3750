// Discrete-time linear time-invariant systems in state-space form, and their interconnections.
//
// Representation: x(k+1) = A x(k) + B u(k),  y(k) = C x(k) + D u(k), with n states, m inputs,
// p outputs (A n×n, B n×m, C p×n, D p×m), all double. n = 0 is allowed and means a static
// gain y = D u (A 0×0, B 0×m, C p×0). m = 0 or p = 0 are allowed too (empty systems).
// Initial state zero unless a caller says otherwise. Transfer matrix G(z) = C (zI − A)⁻¹ B + D;
// impulse response G(0) = D, G(k) = C A^{k−1} B for k ≥ 1 (docs/method.md §0).
//
// Sign conventions: series(first, second) is second ∘ first; feedback() closes u = r + sign·K y
// (sign = −1 is negative feedback). The MPC layer's state feedback u = K x is a static gain
// K here, closed with feedback(g_state_output, StateSpace::gain(K), +1).
#pragma once

#include <Eigen/Core>
#include <vector>

#include "tubecert/lti/errors.h"

namespace tubecert::lti {

/// Discrete-time x(k+1) = A x(k) + B u(k), y(k) = C x(k) + D u(k). Dimensions n states,
/// m inputs, p outputs; n may be 0 (a static gain D). Throws std::invalid_argument on size
/// mismatch or non-finite entries.
struct StateSpace {
  Eigen::MatrixXd A, B, C, D;

  StateSpace(Eigen::MatrixXd A, Eigen::MatrixXd B, Eigen::MatrixXd C, Eigen::MatrixXd D);
  /// The static gain y = D u (zero states).
  static StateSpace gain(const Eigen::MatrixXd& D);

  Eigen::Index states() const { return A.rows(); }
  Eigen::Index inputs() const { return B.cols(); }
  Eigen::Index outputs() const { return C.rows(); }

  /// One simulation step from state x with input u: returns y(k) and overwrites x with x(k+1).
  Eigen::VectorXd step(Eigen::VectorXd& x, const Eigen::VectorXd& u) const;
};

/// Options of the interconnections that have to invert a matrix.
struct InterconnectOptions {
  /// feedback(): the loop matrix I − sign·D_g·D_k is declared ill-posed (IllPosedLoopError)
  /// when its reciprocal condition number (smallest / largest singular value) is below this.
  double ill_posed_rcond = 1e-12;
};

/// second ∘ first: y = G2 (G1 u). Needs first.outputs() == second.inputs().
/// State [x1; x2].
StateSpace series(const StateSpace& first, const StateSpace& second);

/// G1 + sign2·G2 (same inputs and outputs). State [x1; x2].
StateSpace parallel(const StateSpace& g1, const StateSpace& g2, double sign2 = +1.0);

/// Closed loop from r to y of u = r + sign·K y, where the plant g maps u ↦ y and the
/// controller k maps y ↦ K y (k.inputs() == g.outputs(), k.outputs() == g.inputs()).
/// State [x_g; x_k]. Throws IllPosedLoopError when I − sign·D_g D_k is (numerically)
/// singular (see InterconnectOptions::ill_posed_rcond).
StateSpace feedback(const StateSpace& g, const StateSpace& k, double sign = -1.0,
                    const InterconnectOptions& opt = {});

/// M · G (M has g.outputs() columns).
StateSpace scale_output(const StateSpace& g, const Eigen::MatrixXd& M);

/// G · M (M has g.inputs() rows).
StateSpace scale_input(const StateSpace& g, const Eigen::MatrixXd& M);

/// Stacks outputs: y = [G1 u; G2 u] (same inputs).
StateSpace stack_outputs(const StateSpace& g1, const StateSpace& g2);

/// Impulse response matrices h(0) = D, h(k) = C A^{k−1} B, k = 0..count−1 (count >= 0).
std::vector<Eigen::MatrixXd> impulse_response(const StateSpace& g, int count);

/// Largest eigenvalue modulus (floating-point eigenvalues; 0 for a 0×0 matrix).
double spectral_radius(const Eigen::MatrixXd& A);

/// spectral_radius(A) < 1 − margin (margin >= 0; 0 by default). A floating-point test, good
/// for validation; for a proof use certify_contraction() (contraction.h), which l1_norm() uses.
bool is_schur(const Eigen::MatrixXd& A, double margin = 0.0);

struct ControllabilityOptions {
  /// PBH test: (A, B) is declared uncontrollable when for some eigenvalue λ of A the smallest
  /// singular value of [A − λI, B] is below relative_tolerance · ‖[A, B]‖₂.
  double relative_tolerance = 1e-10;
};

/// (A, B) controllable, by the Popov–Belevitch–Hautus rank test at every eigenvalue of A.
bool is_controllable(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B,
                     const ControllabilityOptions& opt = {});

}  // namespace tubecert::lti
