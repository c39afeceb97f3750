// Exact membership in Z or in P ⊕ Z for the closed-loop commands (n >= 3, Z kept as a zonotope):
// one interface over the two engines, chosen per set when it is built.
//
//   rows (geometry/zonotope_rows.h)  every candidate facet normal, 2·C(|D|, n−1) of them, each
//                                    row filtered in double; a point costs one pass over the rows,
//                                    and the margin is exact when asked for;
//   LP   (geometry/zonotope_lp.h)    a ray shot by a double simplex, then an exact proof (a
//                                    representation or a separating normal), the exact simplex when
//                                    neither is conclusive; a point costs a few small LPs whatever
//                                    the facet count.
//
// The rows are taken when they number at most kMaxRows and the facet limit (--max-facets);
// otherwise the LP. A row costs about 7 ns per point; an LP decision costs 12 µs – 7 ms without
// the margin and 60 µs – 18 ms with it on the shipped examples, growing with the generators and
// vertices (`bench_membership`, docs/sets.md). With the margin, the two cost about the same
// between 10 000 and 40 000 rows. Both verdicts are exact, and both margins are, inside the set, the
// ℓ1 distance to its boundary (the rows' filter estimate, or the LP's 2n ray shots in double).
#pragma once

#include <Eigen/Core>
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
  static constexpr std::int64_t kMaxRows = 20000;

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
  Decision decide(const Eigen::VectorXd& y, const Eigen::VectorXd& r, const std::function<QVector()>& exact_y,
                  bool want_margin, bool exact_margin = false) const;
  /// Whether y ∈ set lies on its boundary (exact; false outside).
  bool on_boundary(const Eigen::VectorXd& y, const Eigen::VectorXd& r, const std::function<QVector()>& exact_y) const;

 private:
  void choose(const Polytope* P, const Zonotope& Z, std::optional<Method> force);
  std::optional<ZonotopeSumRows> rows_;
  std::optional<ZonotopeSumLp> lp_;
};

}  // namespace tubecert
