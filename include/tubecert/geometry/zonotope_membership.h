// Exact membership in Z or in P ⊕ Z for the closed-loop commands (n >= 3, Z kept as a zonotope):
// one interface over the two engines, chosen per set when it is built.
//
//   rows (geometry/zonotope_rows.h)  every candidate facet normal, 2·C(|D|, n−1) of them, each
//                                    row filtered in double; a point scans the rows of the cells
//                                    of normal directions whose proven bound can reach its
//                                    margin (every row below ZonotopeSumRows::kCellRows rows),
//                                    and the margin is exact when asked for;
//   LP   (geometry/zonotope_lp.h)    a ray shot by a double simplex, then an exact proof (a
//                                    representation or a separating normal; near the boundary
//                                    also P's rows moved out by Z and a crossover), the exact
//                                    simplex when none is conclusive; a point costs a few small
//                                    LPs whatever the facet count.
// Both engines are in namespace geometry_detail.
//
// The rows are taken when they number at most kMaxRows and the facet limit (--max-facets);
// otherwise the LP. The rows take about 0.1–0.2 s to build for 100 000–180 000 rows (three_state's
// Z and K_H) and then 10–50 µs per point with the margin, where the LP takes 0.2–0.8 ms
// (`bench_membership`, docs/sets.md). Both verdicts are exact, and both margins are, inside the
// set, estimates of the ℓ1 distance to its boundary (the rows' filter value of the nearest row,
// or the LP's 2n ray shots in double); outside, the rows give the largest normalised violation
// of a row, the LP that of its separating normal.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#include <functional>
#include <optional>

#include "tubecert/geometry/polytope.h"
#include "tubecert/geometry/rational.h"
#include "tubecert/geometry/zonotope.h"
#include "tubecert/geometry/zonotope_lp.h"
#include "tubecert/geometry/zonotope_rows.h"

namespace tubecert {

class ZonotopeMembership {
 public:
  enum class Method { kRows, kLp };
  /// Above this many candidate rows the LP is used (see docs/sets.md for the measurements).
  static constexpr std::int64_t kMaxRows = 250000;

  /// Membership in Z; `force` picks the engine (tests, benchmarks), otherwise the rule above.
  explicit ZonotopeMembership(const Zonotope& Z, std::optional<Method> force = std::nullopt);
  /// Membership in P ⊕ Z.
  ZonotopeMembership(const Polytope& P, const Zonotope& Z, std::optional<Method> force = std::nullopt);

  Method method() const { return lp_ ? Method::kLp : Method::kRows; }
  /// The number of rows (0 for the LP engine).
  std::int64_t rows() const { return rows_ ? rows_->rows() : 0; }

  struct Decision {
    bool holds = false;
    double margin = 0;                    ///< estimate; 0 when not asked for (LP engine)
    std::optional<Rational> exact_margin; ///< rows engine with exact_margin only
    std::int64_t row = -1;                ///< rows engine: the row attaining the margin
  };
  /// y ∈ set for y exactly exact_y() and approximately ỹ, |y − ỹ| <= r componentwise (r empty:
  /// ỹ is y). want_margin asks for the margin estimate, exact_margin (rows only) for the exact one.
  /// margin_cutoff (rows only, ZonotopeSumRows::decide): the estimate is needed only below it; at
  /// or above it `margin` is some row's value, also at or above it.
  Decision decide(const Eigen::VectorXd& y, const Eigen::VectorXd& r, const std::function<QVector()>& exact_y,
                  bool want_margin, bool exact_margin = false, double margin_cutoff = INFINITY) const;
  /// Whether y ∈ set lies on its boundary (exact; false outside).
  bool on_boundary(const Eigen::VectorXd& y, const Eigen::VectorXd& r, const std::function<QVector()>& exact_y) const;

 private:
  void choose(const Polytope* P, const Zonotope& Z, std::optional<Method> force);
  std::optional<geometry_detail::ZonotopeSumRows> rows_;
  std::optional<geometry_detail::ZonotopeSumLp> lp_;
};

}  // namespace tubecert
