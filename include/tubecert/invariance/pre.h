// One-step backward reachable sets (predecessor sets) of x+ = A x + B u, u ∈ U:
//   Pre(S) = {x : ∃u ∈ U, A x + B u ∈ S},
// and the robust controllable sets of (M24).
//
// Primary method (pre_set, pre_set_halfspaces): elimination. The lifted polytope
//   L = {(x, u) : F (A x + B u) <= g, G u <= h [, E x <= e]}   (S = {F y <= g}, U = {G u <= h})
// is projected onto x by Fourier–Motzkin elimination of the m input coordinates, exactly;
// redundant rows are removed with exact LPs after each elimination. It never inverts A,
// so singular and nilpotent A are fine. Pre(S) itself can be unbounded when A is singular
// (directions in ker A are free); pre_set_halfspaces returns it as an H-representation, and
// the Polytope-valued functions take a bounded set `within` to intersect with (in (M24)
// this is X̄), or require Pre(S) to be bounded.
//
// Independent methods (used to cross-check the primary one in tests):
//   pre_set_by_vertices: the vertices of L (double description), projected onto x, convex
//     hull. L must be bounded (A invertible, or `within` given).
//   pre_set_by_inverse: A⁻¹ (S ⊕ (−B U)) as the linear image of the Minkowski sum under
//     A⁻¹, for invertible A only.
//
// Dimensions: A n×n, B n×m, S ⊂ Rⁿ, U ⊂ R^m, within ⊂ Rⁿ. Mismatches throw
// std::invalid_argument. Empty S or U give the empty set.
#pragma once

#include <vector>

#include "tubecert/geometry/polytope.h"
#include "tubecert/invariance/mixed_rows.h"
#include "tubecert/problem.h"

namespace tubecert {

/// Pre(S) as an irredundant H-representation {x : A x <= b} (possibly unbounded; an empty
/// Pre(S) is the single row 0ᵀx <= −1). HalfspaceSet::box_lo/box_hi are left unset.
HalfspaceSet pre_set_halfspaces(const Polytope& S, const QMatrix& A, const QMatrix& B,
                                const Polytope& U);

/// Pre(S) ∩ within, by elimination. With `mixed` rows (mixed_rows.h) the input must also
/// meet P_x x + P_u u <= p: Pre(S) = {x : ∃u ∈ U, P_x x + P_u u <= p, A x + B u ∈ S}.
Polytope pre_set(const Polytope& S, const QMatrix& A, const QMatrix& B, const Polytope& U,
                 const Polytope& within, const MixedRows& mixed = {});

/// Pre(S), by elimination. Throws std::invalid_argument if Pre(S) is non-empty and
/// unbounded (use the overload with `within`).
Polytope pre_set(const Polytope& S, const QMatrix& A, const QMatrix& B, const Polytope& U);

/// Pre(S) ∩ within from the vertices of the lifted polytope (second method); `mixed` as for
/// pre_set.
Polytope pre_set_by_vertices(const Polytope& S, const QMatrix& A, const QMatrix& B,
                             const Polytope& U, const Polytope& within, const MixedRows& mixed = {});

/// Pre(S) from the vertices of the lifted polytope; throws std::invalid_argument if the
/// lifted polytope is unbounded (A singular).
Polytope pre_set_by_vertices(const Polytope& S, const QMatrix& A, const QMatrix& B,
                             const Polytope& U);

/// Pre(S) = A⁻¹ (S ⊕ (−B U)) (third method). Throws std::invalid_argument if A is singular.
Polytope pre_set_by_inverse(const Polytope& S, const QMatrix& A, const QMatrix& B,
                            const Polytope& U);

/// From this many facets of K̄_{j−1} (and n >= 3) robust_controllable_sets takes Pre by the
/// vertex method instead of elimination: the same set, found faster.
inline constexpr Eigen::Index kPreVertexMethodFacets = 100;

/// The robust controllable sets of (M24): K̄_0 = Xf_bar, K̄_j = Pre(K̄_{j−1}) ∩ X_bar with
/// Pre taken for x+ = A x + B u, u ∈ U_bar (and the `mixed` rows, when given); returns
/// K̄_0..K̄_H (H + 1 sets). H >= 0, otherwise std::invalid_argument. (K_H = K̄_H ⊕ Z is formed
/// by the caller.)
std::vector<Polytope> robust_controllable_sets(const Polytope& Xf_bar, const QMatrix& A,
                                               const QMatrix& B, const Polytope& U_bar,
                                               const Polytope& X_bar, int H, const MixedRows& mixed = {});

}  // namespace tubecert
