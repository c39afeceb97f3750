// Exact linear programming over the rationals.
//
//   maximise cᵀx  subject to  A x <= b,   x ∈ Rⁿ free.
//
// Solved exactly: a floating-point simplex (cddlib, double) proposes an optimal basis, which
// is accepted only when proven optimal in rational arithmetic (the basic solution satisfies
// every row and its dual multipliers are >= 0); otherwise cddlib's dual simplex in GMP
// rationals (criss-cross as a second resort) decides. No tolerance affects the result: the
// reported value is the true optimum.
// The outcome is a status, never an exception; only malformed input (mismatched sizes,
// n = 0) throws std::invalid_argument.
#pragma once

#include "tubecert/geometry/rational.h"

namespace tubecert {

struct LpResult {
  enum class Status {
    Optimal,     // value = max cᵀx, x an optimal point
    Infeasible,  // {x : A x <= b} is empty; value = 0, x empty
    Unbounded    // feasible and cᵀx unbounded above; value = 0, x a feasible point
  };
  Status status = Status::Infeasible;
  Rational value;
  QVector x;
  bool optimal() const { return status == Status::Optimal; }
};

/// max cᵀx s.t. A x <= b (exact). A is m×n (m may be 0), b has m entries, c has n.
LpResult lp_maximize(const QMatrix& A, const QVector& b, const QVector& c);

/// min cᵀx s.t. A x <= b (exact); value is the minimum (status as for lp_maximize, with
/// Unbounded meaning unbounded below).
LpResult lp_minimize(const QMatrix& A, const QVector& b, const QVector& c);

/// True iff {x : A x <= b} is non-empty (an exact feasibility LP).
bool lp_feasible(const QMatrix& A, const QVector& b);

}  // namespace tubecert
