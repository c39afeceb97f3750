// All the sets of the tube MPC for one prediction model (METHOD §3, (M20), (M24)) with their
// certificates (§6): the SetBundle stage of DESIGN.md.
//
// Model x+ = A x + B u + w, w ∈ W, ancillary feedback u = K x (A_K = A + B K Schur), state
// constraint X and input constraint U. In tubecert's composition (METHOD §4) A is A_m, B is
// b or b_ℓ1, and U is the bound V on the outer controller's signal v (V defaults to the
// plant-input bound); the caller chooses. Everything is exact; K usually is a double LQR
// gain taken exactly (from_double).
//
//   Z        ε-outer approximation of the mRPI set (M20)
//   X_bar    X ⊖ Z                  U_bar   U ⊖ K Z
//   Xf_bar   maximal positively invariant set of x+ = A_K x in {x ∈ X_bar : K x ∈ U_bar}
//   Xf_nominal  the same for the nominal MPC: in {x ∈ X : K x ∈ U}
//   K_bar[j] K̄_0 = Xf_bar, K̄_j = Pre(K̄_{j−1}) ∩ X_bar with u ∈ U_bar  (j = 0..H)
//   K_H      K̄_H ⊕ Z (M24)
#pragma once

#include <vector>

#include "tubecert/geometry/polytope.h"
#include "tubecert/invariance/certificates.h"
#include "tubecert/invariance/max_invariant.h"
#include "tubecert/invariance/mrpi.h"

namespace tubecert {

struct SetModel {
  QMatrix A;  // n×n (A_m)
  QMatrix B;  // n×m
  QMatrix K;  // m×n, u = K x
  Polytope W; // ⊂ Rⁿ, origin in the interior
  Polytope X; // ⊂ Rⁿ
  Polytope U; // ⊂ R^m
  int H = 9;  // horizon of (M24)
  Rational epsilon = Rational(1, 20000);  // ε of (M20)
};

struct SetBundleOptions {
  MrpiOptions mrpi;
  MaxInvariantOptions max_invariant;  // for both terminal sets
  /// Evaluate the certificates of §6 at the end (certify_set_bundle).
  bool certify = true;
};

struct SetBundle {
  QMatrix A_K;
  MrpiResult mrpi;  // s, α, M(s), ε, δ, F_s and Z
  Polytope Z, X_bar, U_bar, Xf_bar, Xf_nominal;
  int Xf_bar_iterations = 0;      // Gilbert–Tan determinedness index of Xf_bar
  int Xf_nominal_iterations = 0;  // ... of Xf_nominal
  std::vector<Polytope> K_bar;    // K̄_0..K̄_H
  Polytope K_H;
  std::vector<Certificate> certificates;
  bool all_certificates_hold() const { return all_hold(certificates); }
};

/// Computes every set above, then (opt.certify) the certificates. Throws
/// std::invalid_argument on dimension mismatches and the preconditions of
/// mrpi_outer_approximation; InvarianceError if X_bar or U_bar is empty (the tube does not
/// fit in the constraints) or Xf_bar / Xf_nominal is empty (no terminal set: the
/// constraints contain no invariant point); IterationLimitError from the iterative parts.
SetBundle compute_set_bundle(const SetModel& model, const SetBundleOptions& opt = {});

/// The certificates of METHOD §6 for the sets of `sets`, in this order:
///   A_K Z ⊕ W ⊆ Z;  X̄ ⊕ Z ⊆ X;  Ū ⊕ K Z ⊆ U;
///   A_K X̄f ⊆ X̄f;  X̄f ⊆ X̄;  K X̄f ⊆ Ū;
///   A_K Xf ⊆ Xf;  Xf ⊆ X;  K Xf ⊆ U   (nominal terminal set);
///   for j = 1..H:  K̄_j ⊆ Pre(K̄_{j−1}) ∩ X̄  and  Pre(K̄_{j−1}) ∩ X̄ ⊆ K̄_j;
///   K̄_0 = X̄f (two certificates) and K̄_H ⊕ Z ⊆ K_H, K_H ⊆ K̄_H ⊕ Z.
/// Only the sets stored in `sets` are trusted as given (A_K is recomputed from the model),
/// so a perturbed set is caught.
std::vector<Certificate> certify_set_bundle(const SetModel& model, const SetBundle& sets);

}  // namespace tubecert
