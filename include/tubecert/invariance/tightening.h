// Constraint tightening of tube MPC (METHOD §3): X̄ = X ⊖ Z and Ū = U ⊖ K Z.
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

namespace tubecert {

/// X ⊖ Z. Throws std::invalid_argument on a dimension mismatch or an empty Z.
Polytope tighten_state_constraints(const Polytope& X, const Polytope& Z);

/// U ⊖ K Z, U ⊂ R^m (an interval for one input), K m×n, Z ⊂ Rⁿ. Throws
/// std::invalid_argument on dimension mismatches or an empty Z.
Polytope tighten_input_constraints(const Polytope& U, const QMatrix& K, const Polytope& Z);

/// The admissible set of the closed loop u = K x: {x ∈ X : K x ∈ U} = X ∩ K⁻¹(U) (bounded
/// because X is). Throws std::invalid_argument on dimension mismatches.
Polytope admissible_set(const Polytope& X, const QMatrix& K, const Polytope& U);

}  // namespace tubecert
