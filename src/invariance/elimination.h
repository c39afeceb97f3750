// Internal helpers of the invariance module (not a public header): H-representations that
// may be unbounded, Fourier–Motzkin elimination and exact LP-based redundancy removal.
#pragma once

#include <optional>

#include "tubecert/geometry/polytope.h"
#include "tubecert/geometry/rational.h"
#include "tubecert/invariance/mixed_rows.h"

namespace tubecert::invariance_detail {

/// A system {z : A z <= b}; may be unbounded or empty.
struct HSystem {
  QMatrix A;
  QVector b;
};

/// Scales every row to max-norm 1, drops rows 0ᵀz <= c with c >= 0 and keeps, among rows
/// with the same normal, the smallest offset. If some row reads 0ᵀz <= c with c < 0 the
/// system is infeasible and the single row 0ᵀz <= −1 is returned.
HSystem normalise_rows(const HSystem& s);

/// True iff the system is the canonical infeasible one (a single zero row with b < 0).
bool is_trivially_infeasible(const HSystem& s);

/// Removes redundant rows with exact LPs (one per row, against the rows kept so far); works
/// for unbounded systems. An infeasible system becomes the row 0ᵀz <= −1.
HSystem remove_redundant_rows(const HSystem& s);

/// Eliminates the trailing `k` variables of s by Fourier–Motzkin: the result lives in the
/// leading A.cols() − k variables and describes the projection of {A z <= b} onto them.
/// `bounded` says the system (hence every projection) is bounded: intermediate systems are
/// then reduced by the Polytope engine, otherwise by remove_redundant_rows.
HSystem fourier_motzkin(const HSystem& s, Eigen::Index k, bool bounded);

/// Lifted system of Pre(S) in (x, u) ∈ R^{n+m}:
///   F (A x + B u) <= g  (S = {F y <= g}),  G u <= h  (U = {G u <= h}),  E x <= e (within),
///   P_x x + P_u u <= p (mixed, when given and not empty).
HSystem lifted_pre_system(const Polytope& S, const QMatrix& A, const QMatrix& B, const Polytope& U,
                          const Polytope* within, const MixedRows* mixed = nullptr);

/// Throws std::invalid_argument unless A is n×n, B n×m, S ⊂ Rⁿ, U ⊂ R^m (and within ⊂ Rⁿ,
/// mixed r×n and r×m with r offsets).
void check_pre_dimensions(const char* who, const Polytope& S, const QMatrix& A, const QMatrix& B,
                          const Polytope& U, const Polytope* within, const MixedRows* mixed = nullptr);

}  // namespace tubecert::invariance_detail
