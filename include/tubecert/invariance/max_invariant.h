// The maximal positively invariant set of an autonomous linear system inside a polytope
// (Gilbert and Tan, IEEE TAC 36(9), 1991), as used for the terminal sets of docs/method.md §3.
//
//   O∞ = {x : A^t x ∈ C for all t >= 0}
// for x+ = A x and a bounded polytope C. With O_0 = C and O_{t+1} = O_t ∩ A⁻¹(O_t)
// (= C ∩ A⁻¹(O_t), i.e. "add the constraints at A^{t+1}"), the iteration stops at the first
// t with O_{t+1} = O_t: every new row (a_iᵀ A) x <= b_i of A⁻¹(O_t) is redundant for O_t,
// which is decided exactly, row by row, by max_{x∈O_t} a_iᵀ A x <= b_i (an exact LP /
// support-function evaluation). O_t is then invariant (A O_t ⊆ O_t) and maximal. For A
// Schur stable and the origin in the interior of C the iteration is finitely determined;
// otherwise it may not terminate, which the iteration cap turns into a clear error.
// A preimage A⁻¹ is the set {x : A x ∈ ·}; A need not be invertible.
//
// The result may be empty (when C contains no invariant point, e.g. 0 ∉ C); that is a
// valid outcome and is returned as the empty Polytope.
#pragma once

#include "tubecert/geometry/polytope.h"
#include "tubecert/invariance/errors.h"

namespace tubecert {

struct MaxInvariantOptions {
  /// Largest t (number of constraint-adding steps) tried; reaching it throws
  /// IterationLimitError naming the number of rows that were still not redundant.
  int max_iterations = 500;
};

struct MaxInvariantResult {
  Polytope set;        // O∞ in canonical (irredundant) form
  int iterations = 0;  // t* : O∞ = O_{t*} (the determinedness index)
};

/// O∞ of x+ = A x inside C. Throws std::invalid_argument if A is not square or its size
/// differs from C's dimension; IterationLimitError when opt.max_iterations is reached.
MaxInvariantResult max_invariant_set(const QMatrix& A, const Polytope& C,
                                     const MaxInvariantOptions& opt = {});

}  // namespace tubecert
