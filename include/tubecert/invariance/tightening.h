// Constraint tightening of tube MPC (docs/method.md §3): X̄ = X ⊖ Z and Ū = U ⊖ K Z.
//
// P ⊖ Q = {x : x + q ∈ P for all q ∈ Q}, evaluated row by row on P's canonical
// H-representation: ā_i x <= b_i − h_Q(a_i). Exact. The result may be empty (the tube does
// not fit): that is returned as the empty Polytope, and the caller decides what it means
// (compute_set_bundle turns it into an InvarianceError).
//
// Sign convention: u = K x (K is m×n), so the input spent by the ancillary feedback on the
// error e ∈ Z is K e ∈ K Z.
#pragma once

#include "tubecert/geometry/polytope.h"
#include "tubecert/geometry/zonotope.h"

namespace tubecert {

/// X ⊖ Z. Throws std::invalid_argument on a dimension mismatch or an empty Z.
Polytope tighten_state_constraints(const Polytope& X, const Polytope& Z);

/// U ⊖ K Z, U ⊂ R^m (an interval for one input), K m×n, Z ⊂ Rⁿ. Throws
/// std::invalid_argument on dimension mismatches or an empty Z.
Polytope tighten_input_constraints(const Polytope& U, const QMatrix& K, const Polytope& Z);

/// X ⊖ Z and U ⊖ K Z for Z in generator form: the same rows b_i − h_Z(a_i) with the support
/// h_Z(a) = cᵀa + Σ|gᵀa| (Z's H-form is never made). Same throws as above.
Polytope tighten_state_constraints(const Polytope& X, const Zonotope& Z);
Polytope tighten_input_constraints(const Polytope& U, const QMatrix& K, const Zonotope& Z);
/// P with every canonical offset rounded down to a multiple of 2^−bits: an inner approximation
/// P' ⊆ P with the same rows, within 2^−bits of P facet by facet (rows have max-norm 1). Used on
/// X̄ and Ū for n >= 3, whose exact offsets b_i − h_Z(a_i) carry the thousands of bits of the
/// powers of A_K into every later set; shrinking them keeps every claim sound (X̄' ⊕ Z ⊆ X is
/// still certified) and makes K_H an inner approximation. bits must be in [1, 1000]. For a
/// lower-dimensional P (an equality pair in its canonical form) both rows move inwards, so
/// the result is usually empty: a tube that leaves X̄ no interior is reported as not fitting.
Polytope round_offsets_inward(const Polytope& P, int bits);
/// The admissible set of the closed loop u = K x: {x ∈ X : K x ∈ U} = X ∩ K⁻¹(U) (bounded
/// because X is). Throws std::invalid_argument on dimension mismatches.
Polytope admissible_set(const Polytope& X, const QMatrix& K, const Polytope& U);

}  // namespace tubecert
