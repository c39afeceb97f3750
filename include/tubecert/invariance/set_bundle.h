// All the sets of the tube MPC for one prediction model (docs/method.md §3, (M20), (M24)) with their
// certificates (§6): the SetBundle stage of docs/architecture.md "Data flow".
//
// Model x+ = A x + B u + w, w ∈ W, ancillary feedback u = K x (A_K = A + B K Schur), state
// constraint X and input constraint U. In tubecert's composition (docs/method.md §4) A is A_m, B is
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
//
// The plant input (SetModel::plant_input, docs/method.md "The plant input in the tube"): when
// the model input v is not the plant input, u = P_x x + P_v v + e with e ∈ E. With x = x̄ + z,
// v = v̄ + K z (z ∈ Z) that is u = P_x x̄ + P_v v̄ + (P_x + P_v K) z + e, and u ∈ U_plant for
// every z ∈ Z, e ∈ E iff the nominal pair meets the mixed constraint
//   P_x x̄ + P_v v̄ ∈ Ū_plant = U_plant ⊖ ((P_x + P_v K) Z ⊕ E).
// The terminal set then also asks (P_x + P_v K) x̄ ∈ Ū_plant (its feedback is v̄ = K x̄), and
// every Pre of the recursion carries the mixed rows.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "tubecert/geometry/polytope.h"
#include "tubecert/geometry/zonotope.h"
#include "tubecert/invariance/certificates.h"
#include "tubecert/invariance/max_invariant.h"
#include "tubecert/invariance/mixed_rows.h"
#include "tubecert/invariance/mrpi.h"

namespace tubecert {

/// The plant input u = P_x x + P_v v + e, e ∈ E, of a model whose input v is not the plant
/// input (RMPC with k_m ≠ 0: P_x = −k_mᵀ, P_v = 1, no E; RMPC-ℓ1: P_x = −k_mᵀ, P_v = k_g,
/// E = E_u). `gain_text` and `error_text` name P_x + P_v K and E in certificate names
/// ("K − k_mᵀ", "E_u").
struct PlantInputModel {
  QMatrix Px;                  ///< 1×n
  QMatrix Pv;                  ///< 1×1
  Polytope U;                  ///< ⊂ R¹, the plant-input bound
  std::optional<Polytope> E;   ///< ⊂ R¹, the extra error (none: 0)
  std::string gain_text = "P_x + P_v K";
  std::string error_text = "E";
};

struct SetModel {
  QMatrix A;  // n×n (A_m)
  QMatrix B;  // n×m
  QMatrix K;  // m×n, u = K x
  Polytope W; // ⊂ Rⁿ, origin in the interior
  Polytope X; // ⊂ Rⁿ
  Polytope U; // ⊂ R^m
  int H = 9;  // horizon of (M24)
  Rational epsilon = Rational(1, 20000);  // ε of (M20)
  /// The plant input in the tube (see the file comment); none: U bounds the plant input itself.
  std::optional<PlantInputModel> plant_input;
};

/// Whether Z and K_H are formed as Polytopes (their H- and V-forms). Auto: for n <= 2, where
/// they are small. Otherwise Z is kept in generator form (SetBundle::Z_zonotope; W must be a
/// box, which W and W_ℓ1 are) and K_H as the pair (K̄_H, Z).
enum class ExplicitSets { Auto, Always, Never };

struct SetBundleOptions {
  /// mrpi.explicit_form is overridden by `explicit_sets`.
  MrpiOptions mrpi;
  ExplicitSets explicit_sets = ExplicitSets::Auto;
  /// Offsets of X̄ and Ū rounded down to multiples of 2^−bits (round_offsets_inward) for n >= 3
  /// when the exact ones need more than tightening_bit_budget bits; 0 keeps them exact. For
  /// n <= 2 they are always exact. The rounding is an inner approximation, certified like the
  /// exact sets (X̄ ⊕ Z ⊆ X, Ū ⊕ K Z ⊆ U), and declared (SetBundle::tightening_exact_bits).
  int tightening_round_bits = 40;
  /// n >= 3: X̄ and Ū stay exact while every numerator and denominator of their offsets has at
  /// most this many bits (the exact offsets b − h_Z(a) carry the powers of A_K of (M20): each
  /// later set inherits their length); longer ones are rounded as above (the global option
  /// --tightening-bit-budget; 0: always round). Rounded, K_H is an inner approximation: it
  /// contains the exact K_H of the problem whose X, V and U offsets are each reduced by 2^−bits
  /// (every set of the chain is monotone in X̄, V̄, Ū), and lattice points on X's faces that
  /// the exact K_H contains fall out of it (docs/sets.md).
  static constexpr std::int64_t kDefaultTighteningBitBudget = 128;
  std::int64_t tightening_bit_budget = kDefaultTighteningBitBudget;
  MaxInvariantOptions max_invariant;  // for both terminal sets
  /// Evaluate the certificates of §6 at the end (certify_set_bundle).
  bool certify = true;
  /// design::compute_tube_sets_each: the two tube models' sets at once on two threads (0: when
  /// the machine has two cores or more; 1: one after the other, for callers that already run
  /// in parallel). The sets are the same either way.
  int threads = 0;
};

/// Wall-clock seconds of each stage of compute_set_bundle (reports and benchmarks).
struct SetBundleTimings {
  double mrpi = 0, tightening = 0, terminal_sets = 0, controllable_sets = 0, K_H = 0, certificates = 0;
};

struct SetBundle {
  QMatrix A_K;
  MrpiResult mrpi;  // s, α, M(s), ε, δ, F_s and Z
  /// Z and K_H as Polytopes are present only when `explicit_sets` (otherwise they are the
  /// placeholder Polytope() in R⁰): K_H = K̄_H ⊕ Z is then K_bar.back() ⊕ Z_zonotope.
  bool explicit_sets = true;
  /// Z in generator form, when W is a box (always for the design's models).
  std::optional<Zonotope> Z_zonotope;
  /// The rounding applied to X̄ and Ū (SetBundleOptions::tightening_round_bits; 0: exact).
  int tightening_round_bits = 0;
  /// The bit length of the exact offsets of X̄ and Ū (the largest numerator or denominator), the
  /// quantity SetBundleOptions::tightening_bit_budget is compared with.
  std::int64_t tightening_exact_bits = 0;
  Polytope Z, X_bar, U_bar, Xf_bar, Xf_nominal;
  int Xf_bar_iterations = 0;      // Gilbert–Tan determinedness index of Xf_bar
  int Xf_nominal_iterations = 0;  // ... of Xf_nominal
  std::vector<Polytope> K_bar;    // K̄_0..K̄_H
  Polytope K_H;
  /// With SetModel::plant_input: Ū_plant = U_plant ⊖ ((P_x + P_v K) Z ⊕ E) and its rows on the
  /// pair (x̄, v̄) (Ū_plant's canonical rows a: a P_x x̄ + a P_v v̄ <= b), empty otherwise.
  std::optional<Polytope> U_plant_bar;
  MixedRows plant_rows;
  std::vector<Certificate> certificates;
  SetBundleTimings timings;
  bool all_certificates_hold() const { return all_hold(certificates); }
  /// h_Z(a), from whichever form is present.
  Rational Z_support(const QVector& a) const;
  /// x ∈ K_H = K̄_H ⊕ Z, exact: a point test on K_H when explicit, otherwise one exact LP
  /// (x = y + c + G λ, y ∈ K̄_H, ‖λ‖∞ <= 1). The LP has one variable per generator and is
  /// meant for small cases and as an independent check; with hundreds of generators it does
  /// not finish in useful time. The commands decide x ∈ K_H by ZonotopeMembership(K̄_H, Z)
  /// (geometry/zonotope_membership.h: candidate-normal rows, or an LP over K̄_H's vertices
  /// whose cost follows the generator count).
  bool K_H_contains(const QVector& x) const;
};

/// Computes every set above, then (opt.certify) the certificates. Throws
/// std::invalid_argument on dimension mismatches and the preconditions of
/// mrpi_outer_approximation; InvarianceError if X_bar or U_bar is empty (the tube does not
/// fit in the constraints) or Xf_bar / Xf_nominal is empty (no terminal set: the
/// constraints contain no invariant point); IterationLimitError from the iterative parts.
SetBundle compute_set_bundle(const SetModel& model, const SetBundleOptions& opt = {});

/// The certificates of docs/method.md §6 for the sets of `sets`, in this order:
///   A_K Z ⊕ W ⊆ Z (facet by facet on Z's H-form when explicit, otherwise through the premise
///   of (M20): certify_mrpi_premise);  X̄ ⊕ Z ⊆ X;  V̄ ⊕ K Z ⊆ V (support functions; V is
///   SetModel::U, the bound of the model input);  with a plant input: Ū ⊕ (P_x + P_v K) Z [⊕ E] ⊆ U;
///   A_K X̄f ⊆ X̄f;  X̄f ⊆ X̄;  K X̄f ⊆ V̄;  with a plant input: (P_x + P_v K) X̄f ⊆ Ū;
///   A_K Xf ⊆ Xf;  Xf ⊆ X;  K Xf ⊆ V   (nominal terminal set);
///   for j = 1..H:  K̄_j ⊆ Pre(K̄_{j−1}) ∩ X̄  and  Pre(K̄_{j−1}) ∩ X̄ ⊆ K̄_j (Pre with the
///   plant-input rows when there are any);
///   K̄_0 = X̄f (two certificates) and, when explicit, K̄_H ⊕ Z ⊆ K_H, K_H ⊆ K̄_H ⊕ Z (otherwise
///   K_H is that sum by representation).
/// Only the sets stored in `sets` are trusted as given (A_K is recomputed from the model),
/// so a perturbed set is caught.
std::vector<Certificate> certify_set_bundle(const SetModel& model, const SetBundle& sets);

}  // namespace tubecert
