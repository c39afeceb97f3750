// The ε-outer approximation of the minimal robust positively invariant (mRPI) set (M20),
// after Raković, Kerrigan, Kouramas and Mayne, IEEE TAC 50(3), 2005.
//
// System x+ = A_K x + w, w ∈ W, with A_K Schur stable and W a polytope containing the origin
// in its interior, W = {w : f_iᵀ w <= g_i} (g_i > 0; the canonical H-representation of W is
// used, i.e. rows scaled to max-norm 1 — α° does not depend on that scaling). With
//   α°(s) = max_i h_W((A_K^s)ᵀ f_i) / g_i,
//   M(s)  = max_j max( Σ_{i<s} h_W((A_K^i)ᵀ e_j), Σ_{i<s} h_W(−(A_K^i)ᵀ e_j) ),
// s is the smallest integer >= 1 with α°(s) <= ε / (ε + M(s)), α = α°(s) and
//   Z = (1 − α)⁻¹ ⊕_{i=0}^{s−1} A_K^i W.
// Then Z is RPI (A_K Z ⊕ W ⊆ Z) and F∞ ⊆ Z ⊆ F∞ ⊕ ε·B∞ with F∞ = ⊕_{i>=0} A_K^i W the mRPI
// set and B∞ the unit max-norm ball. The precision actually achieved is
//   δ = α M(s) / (1 − α)  (<= ε):  Z ⊆ F∞ ⊕ δ·B∞,
// because F_s = ⊕_{i<s} A_K^i W ⊆ F∞, F_s ⊆ M(s)·B∞ and Z = F_s ⊕ α/(1−α)·F_s.
//
// Everything is exact (Rational); A_K typically holds a double LQR gain taken exactly
// (from_double), so the entries of A_K^i grow in bit length with i. The partial sums F_i are
// reduced to their irredundant form after each Minkowski addition to keep them small.
#pragma once

#include <optional>
#include <string>

#include "tubecert/geometry/polytope.h"
#include "tubecert/geometry/rational.h"
#include "tubecert/geometry/zonotope.h"
#include "tubecert/invariance/errors.h"

namespace tubecert {

struct MrpiOptions {
  /// Largest s tried. Reaching it throws IterationLimitError (A_K close to the unit circle
  /// or a very small ε need more terms). The test it bounds: α°(s) <= ε / (ε + M(s)).
  int max_terms = 1000;
  /// Reduce each partial sum F_i to its canonical irredundant form before adding the next
  /// term (keeps vertex lists and bit sizes small; turning it off only makes it slower).
  bool reduce_partial_sums = true;
  /// Form F_s and Z as Polytopes (the H- and V-form of a Minkowski sum of s polytopes). When
  /// false and W is a box, only the generator form Z_zonotope is made: in n >= 3 dimensions the
  /// H-form has O((n s)^{n−1}) facets with rationals of thousands of bits, the generator form
  /// n·s generators. When W is not a box the Polytopes are always formed.
  bool explicit_form = true;
};

struct MrpiResult {
  int s = 0;                   // number of terms (the smallest admissible s of (M20))
  Rational alpha;              // α = α°(s) (>= 0; 0 when A_K is nilpotent of index <= s)
  Rational M;                  // M(s)
  Rational epsilon;            // the requested ε
  Rational achieved_precision; // δ = α M(s) / (1 − α) <= ε
  Polytope F_s;                // ⊕_{i<s} A_K^i W (an inner approximation of F∞); see has_explicit
  Polytope Z;                  // (1 − α)⁻¹ F_s; see has_explicit
  /// Z in generator form when W is a box (then Z is a zonotope): centre (1 − α)⁻¹ Σ_{i<s} A_K^i c_W
  /// and generators (1 − α)⁻¹ A_K^i G_W for i = 0..s−1 in that order (c_W, G_W: W's centre and
  /// its half-width generators, Zonotope::box). The same set as Z when both are present.
  std::optional<Zonotope> Z_zonotope;
  /// F_s and Z are formed (MrpiOptions::explicit_form, or W is not a box).
  bool has_explicit = false;
};

/// (M20). Throws std::invalid_argument if A_K is not square, its size differs from W's
/// dimension, A_K is not Schur stable (exact test), ε <= 0, or W is empty, lower-dimensional
/// or does not contain the origin in its interior. Throws IterationLimitError when no
/// s <= opt.max_terms satisfies the test.
/// Why W cannot serve (M20), or "" when it can: (M20) divides by the offsets g_i of W's rows,
/// so W must be non-empty and full-dimensional with the origin in its interior (every g_i > 0
/// in the canonical H-form). The one statement of this precondition: mrpi_outer_approximation
/// throws std::invalid_argument with it, the design stage an InputError naming the file's key.
std::string mrpi_disturbance_defect(const Polytope& W);

MrpiResult mrpi_outer_approximation(const QMatrix& A_K, const Polytope& W, const Rational& epsilon,
                                    const MrpiOptions& opt = {});

/// α°(s) and M(s) of (M20) for one s >= 1 (for reports and tests; the search above computes
/// them incrementally). Same preconditions as mrpi_outer_approximation.
std::pair<Rational, Rational> mrpi_alpha_and_M(const QMatrix& A_K, const Polytope& W, int s);

/// The stopping test of (M20) at one s: α°(s) <= ε / (ε + M(s)), decided exactly as
/// α (ε + M) <= ε (ε > 0 and M >= 0, so ε + M > 0). mrpi_outer_approximation stops at the
/// smallest s where this holds. Note it is stronger than α M <= ε (which alone does not give
/// δ = α M / (1 − α) <= ε): for α = 3/5, M = 1, ε = 1 the latter holds and this does not.
bool mrpi_stopping_rule_holds(const Rational& alpha, const Rational& M, const Rational& epsilon);

/// A_K^i W for i = 0..s−1 summed, without the scaling: F_s (exact, reduced after each sum).
Polytope mrpi_partial_sum(const QMatrix& A_K, const Polytope& W, int s, bool reduce = true);

/// (1 − α)⁻¹ ⊕_{i<s} A_K^i W in generator form for a box W (MrpiResult::Z_zonotope). Throws
/// std::invalid_argument when W is not a box, s < 1 or α is not in [0, 1).
Zonotope mrpi_zonotope(const QMatrix& A_K, const Zonotope& W, int s, const Rational& alpha);

}  // namespace tubecert
