// One interface over the rows and the LP engines (include/tubecert/geometry/zonotope_membership.h).
#include "tubecert/geometry/zonotope_membership.h"

#include <algorithm>

#include "tubecert/limits.h"

namespace tubecert {

using geometry_detail::ZonotopeSumLp;
using geometry_detail::ZonotopeSumRows;

ZonotopeMembership::ZonotopeMembership(const Zonotope& Z, std::optional<Method> force) { choose(nullptr, Z, force); }

ZonotopeMembership::ZonotopeMembership(const Polytope& P, const Zonotope& Z, std::optional<Method> force) {
  choose(&P, Z, force);
}

void ZonotopeMembership::choose(const Polytope* P, const Zonotope& Z, std::optional<Method> force) {
  if (force == Method::kRows) {
    rows_ = P ? ZonotopeSumRows(*P, Z) : ZonotopeSumRows(Z);
    return;
  }
  if (!force) {
    std::int64_t cap = kMaxRows;
    if (size_limits().max_facets > 0) cap = std::min(cap, size_limits().max_facets);
    rows_ = ZonotopeSumRows::if_at_most(P, Z, cap);
    if (rows_) return;
  }
  lp_ = P ? ZonotopeSumLp(*P, Z) : ZonotopeSumLp(Z);
}

ZonotopeMembership::Decision ZonotopeMembership::decide(const Eigen::VectorXd& y, const Eigen::VectorXd& r,
                                                        const std::function<QVector()>& exact_y, bool want_margin,
                                                        bool exact_margin, double margin_cutoff) const {
  Decision d;
  if (rows_) {
    const ZonotopeSumRows::Decision e = rows_->decide(y, r, exact_y, exact_margin, margin_cutoff);
    d.holds = e.holds;
    d.margin = e.margin;
    d.exact_margin = e.exact_margin;
    d.row = e.row;
    return d;
  }
  const ZonotopeSumLp::Decision e = lp_->decide(y, exact_y, want_margin);
  d.holds = e.holds;
  d.margin = e.margin;
  return d;
}

bool ZonotopeMembership::on_boundary(const Eigen::VectorXd& y, const Eigen::VectorXd& r,
                                     const std::function<QVector()>& exact_y) const {
  if (rows_) {
    const ZonotopeSumRows::Decision e = rows_->decide(y, r, exact_y, true);
    return e.holds && *e.exact_margin == 0;
  }
  const QVector yq = exact_y();
  return lp_->on_boundary(yq);
}

}  // namespace tubecert
