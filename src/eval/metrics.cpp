// The metrics of docs/method.md §5 (include/tubecert/eval/metrics.h).
#include "tubecert/eval/metrics.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <map>
#include <numbers>
#include <stdexcept>

#include "tubecert/geometry/filtered_rows.h"
#include "tubecert/geometry/zonotope_membership.h"
#include "tubecert/geometry/rational.h"
#include "tubecert/geometry/sum_volume.h"
#include "tubecert/invariance/certificates.h"
#include "tubecert/limits.h"

namespace tubecert::eval {

namespace {

using P2 = std::array<std::int64_t, 2>;

// Cross product of (a − o) and (b − o) on the lattice; exact in 128 bits.
__int128 cross(const P2& o, const P2& a, const P2& b) {
  return static_cast<__int128>(a[0] - o[0]) * (b[1] - o[1]) - static_cast<__int128>(a[1] - o[1]) * (b[0] - o[0]);
}

// Andrew's monotone chain on integer points: the hull's vertices, no collinear ones.
std::vector<P2> lattice_hull(std::vector<P2> pts) {
  std::sort(pts.begin(), pts.end());
  pts.erase(std::unique(pts.begin(), pts.end()), pts.end());
  if (pts.size() < 3) return pts;
  std::vector<P2> h(2 * pts.size());
  std::size_t k = 0;
  for (const P2& p : pts) {
    while (k >= 2 && cross(h[k - 2], h[k - 1], p) <= 0) --k;
    h[k++] = p;
  }
  for (std::size_t i = pts.size() - 1, t = k + 1; i-- > 0;) {
    while (k >= t && cross(h[k - 2], h[k - 1], pts[i]) <= 0) --k;
    h[k++] = pts[i];
  }
  h.resize(k - 1);
  return h;
}

}  // namespace

Polytope hull_of_points(const Grid& grid, const std::vector<std::int64_t>& ids) {
  if (ids.empty()) return Polytope::empty(grid.dim());
  if (grid.dim() != 2) {
    QMatrix V(static_cast<Eigen::Index>(ids.size()), grid.dim());
    for (std::size_t r = 0; r < ids.size(); ++r) V.row(static_cast<Eigen::Index>(r)) = grid.exact_point(ids[r]).transpose();
    return Polytope::from_vertices(V);
  }
  std::vector<P2> pts;
  pts.reserve(ids.size());
  for (std::int64_t i : ids) pts.push_back({grid.index(i, 0), grid.index(i, 1)});
  const std::vector<P2> h = lattice_hull(std::move(pts));
  QMatrix V(static_cast<Eigen::Index>(h.size()), 2);
  for (std::size_t r = 0; r < h.size(); ++r)
    for (int c = 0; c < 2; ++c) V(static_cast<Eigen::Index>(r), c) = grid.origin(c) + Rational(h[r][c]) * grid.step;
  return Polytope::from_vertices(V);
}

Polytope ball_polygon(const Rational& delta, int sides) {
  if (sides < 3) throw std::invalid_argument("ball_polygon: at least 3 sides");
  if (delta <= 0) throw std::invalid_argument("ball_polygon: delta must be > 0");
  QMatrix V(sides, 2);
  for (int k = 0; k < sides; ++k) {
    const double t = 2 * std::numbers::pi * k / sides;
    V(k, 0) = delta * from_double(std::cos(t));
    V(k, 1) = delta * from_double(std::sin(t));
  }
  return Polytope::from_vertices(V);
}

Polytope ball_polytope(const Rational& delta, Eigen::Index n, int sides) {
  if (n == 2) return ball_polygon(delta, sides);
  if (n < 1) throw std::invalid_argument("ball_polytope: n must be >= 1");
  if (delta <= 0) throw std::invalid_argument("ball_polytope: delta must be > 0");
  // q <= 1/sqrt(n), exactly: the cube's vertices δq(±1, …, ±1) then have norm <= δ.
  Rational q = from_double(1 / std::sqrt(static_cast<double>(n)));
  while (q * q * n > 1) q -= Rational(1) / Rational(mpz_class(1) << 60);
  const Eigen::Index cube = n <= 16 ? (Eigen::Index(1) << n) : 0;
  QMatrix V = QMatrix::Zero(2 * n + cube, n);
  for (Eigen::Index i = 0; i < n; ++i) {
    V(2 * i, i) = delta;
    V(2 * i + 1, i) = -delta;
  }
  for (Eigen::Index k = 0; k < cube; ++k)
    for (Eigen::Index i = 0; i < n; ++i) V(2 * n + k, i) = ((k >> i) & 1) ? Rational(delta * q) : Rational(-delta * q);
  return Polytope::from_vertices(V);
}

Polytope controllable_set_approximation(const Polytope& hull, const Rational& delta, int sides, const Polytope& X) {
  if (hull.is_empty()) return Polytope::empty(X.dim());
  return hull.minkowski_sum(ball_polytope(delta, X.dim(), sides)).intersect(X);
}

const ControllerMetrics* Metrics::find(control::ControllerKind kind) const {
  for (const ControllerMetrics& c : controllers)
    if (c.kind == kind) return &c;
  return nullptr;
}

std::string Metrics::VolumeEnclosure::text() const {
  return "[" + to_directed_decimal(lo, 10, false) + ", " + to_directed_decimal(hi, 10, true) + "] (" + method + ")";
}

std::string zeta_key(const Rational& zeta) {
  // A finite decimal when the denominator is 2^a 5^b (exact digits); p/q otherwise.
  mpz_class d = zeta.get_den();
  int a = 0, b = 0;
  while (d % 2 == 0) d /= 2, ++a;
  while (d % 5 == 0) d /= 5, ++b;
  if (d != 1) return zeta.get_str();
  const int k = std::max(a, b);
  mpz_class scale = 1;
  for (int i = 0; i < k; ++i) scale *= 10;
  const mpz_class N = zeta.get_num() * scale / zeta.get_den();  // exact: q·10^k is an integer
  mpz_class mag = abs(N);
  std::string digits = mag.get_str();
  if (k > 0) {
    if (static_cast<int>(digits.size()) <= k) digits.insert(0, static_cast<std::size_t>(k + 1) - digits.size(), '0');
    digits.insert(digits.size() - static_cast<std::size_t>(k), ".");
    while (digits.back() == '0') digits.pop_back();
    if (digits.back() == '.') digits.pop_back();
  }
  return (N < 0 ? "-" : "") + digits;
}

namespace {

// The volumes of K_H of both models (those whose tube fits), and for K_H kept as K̄_H ⊕ Z their
// proven enclosures in m. Exact when K_H is a Polytope (n <= 2, or formed on request); when it is
// kept as K̄_H ⊕ Z, the midpoint of a proven enclosure (sum_volume) stands for it.
design::PerModel<std::optional<Rational>> K_H_volumes(const design::ModelSets& sets, Metrics& m) {
  const bool explicit_K_H = sets.rmpc.sets.explicit_sets && sets.rmpc_l1.sets.explicit_sets;
  design::PerModel<std::optional<Rational>> area_K_H;
  for (const design::ModelId which : design::kModelIds) {
    if (!sets[which].fits()) continue;  // no K_H: the tube does not fit
    const SetBundle& b = sets[which].sets;
    std::optional<Rational>& area = area_K_H[which];
    if (explicit_K_H) {
      area = b.K_H.volume();
    } else if (b.Z_zonotope && !b.K_bar.empty()) {
      const SumVolume v = sum_volume(b.K_bar.back(), *b.Z_zonotope);
      area = v.exact ? *v.exact : from_double(v.estimate());
      (which == design::ModelId::Rmpc ? m.K_H_bounds_rmpc : m.K_H_bounds_rmpc_l1) = Metrics::VolumeEnclosure{v.lo, v.hi, v.method()};
    }
    if (area) (which == design::ModelId::Rmpc ? m.area_K_H_rmpc : m.area_K_H_rmpc_l1) = to_double(*area);
  }
  return area_K_H;
}

// Controllers often share a feasible set (in n >= 3 an exact hull of many points is costly): each
// distinct point set is hulled (and summed with the ball) and measured once.
class HullCache {
 public:
  struct Measured {
    Polytope set;
    Rational volume;
  };
  explicit HullCache(const Grid& grid) : grid_(grid) {}
  const Measured& hull(const std::vector<std::int64_t>& ids) {
    auto it = hulls_.find(ids);
    if (it == hulls_.end()) {
      Polytope h = hull_of_points(grid_, ids);
      Rational v = h.volume();
      it = hulls_.emplace(ids, Measured{std::move(h), std::move(v)}).first;
    }
    return it->second;
  }
  // The (M22) approximation of the hull of ids: hull ⊕ B(δ), intersected with X.
  const Measured& approximation(const std::vector<std::int64_t>& ids, const Rational& delta, int sides, const Polytope& X) {
    auto it = approximations_.find(ids);
    if (it == approximations_.end()) {
      Polytope a = controllable_set_approximation(hull(ids).set, delta, sides, X);
      Rational v = a.volume();
      it = approximations_.emplace(ids, Measured{std::move(a), std::move(v)}).first;
    }
    return it->second;
  }

 private:
  const Grid& grid_;
  std::map<std::vector<std::int64_t>, Measured> hulls_, approximations_;
};

// One controller's counts, extremes, hull, (M22) approximation and volumes.
ControllerMetrics controller_metrics(const ControllerSweep& cs, const SweepResult& sweep, const Problem& problem,
                                     const Polytope& X, HullCache& cache,
                                     const design::PerModel<std::optional<Rational>>& area_K_H,
                                     const std::function<std::optional<double>(const Rational&)>& pct) {
  ControllerMetrics c;
  c.kind = cs.kind;
  std::vector<std::int64_t> ids;
  for (std::size_t p = 0; p < cs.points.size(); ++p) {
    const PointOutcome& o = cs.points[p];
    if (!o.certificates_hold) ++c.certificate_failures;
    c.n_feasible_outer += o.feasible_outer;
    if (!o.feasible) continue;
    ++c.n_feasible;
    ids.push_back(sweep.point_ids[p]);
    c.final_error_min = std::min(c.final_error_min.value_or(o.final_error), o.final_error);
    c.final_error_max = std::max(c.final_error_max.value_or(o.final_error), o.final_error);
    c.cost_max = std::max(c.cost_max.value_or(o.cost), o.cost);
    c.reference_outside_U += o.reference_outside_U > 0;
  }
  const LimitStage stage("the metrics (M22) of " + std::string(control::name(cs.kind)) + ": the hull of its " +
                         std::to_string(ids.size()) + " feasible grid points and its approximation");
  c.hull = cache.hull(ids).set;
  const HullCache::Measured& ap = cache.approximation(ids, sweep.grid_step, problem.ball_sides, X);
  c.approximation = ap.set;
  c.area = to_double(ap.volume);
  c.area_pct_of_rmpc_l1 = pct(ap.volume);
  // Its own K_H's volume whenever that is known; the percentage only with RMPC-L1's too (pct).
  const std::optional<Rational>& own = area_K_H[control::model_of(cs.kind)];
  if (control::is_tube(cs.kind) && own) {
    c.area_K_H = to_double(*own);
    c.area_K_H_pct_of_rmpc_l1 = pct(*own);
  }
  return c;
}

// (M23) the sublevel sets at zeta of every controller, compared with RMPC-L1's.
std::vector<SublevelMetrics> sublevel_metrics(const Rational& zeta, const SweepResult& sweep, HullCache& cache) {
  std::vector<SublevelMetrics> row;
  std::vector<Rational> areas;
  for (const ControllerSweep& cs : sweep.controllers) {
    std::vector<std::int64_t> ids;
    for (std::size_t p = 0; p < cs.points.size(); ++p)
      if (cs.points[p].feasible && from_double(cs.points[p].cost) <= zeta) ids.push_back(sweep.point_ids[p]);
    SublevelMetrics s;
    s.n_points = static_cast<std::int64_t>(ids.size());
    const LimitStage stage("the sublevel set (M23) at zeta = " + zeta_key(zeta) + " of " +
                           std::string(control::name(cs.kind)) + ": the hull of its " + std::to_string(ids.size()) +
                           " grid points");
    const HullCache::Measured& h = cache.hull(ids);
    s.set = h.set;
    areas.push_back(h.volume);
    s.area = to_double(areas.back());
    row.push_back(std::move(s));
  }
  if (const ControllerSweep* ref = sweep.find(control::ControllerKind::RmpcL1)) {
    const std::size_t r = static_cast<std::size_t>(ref - sweep.controllers.data());
    for (std::size_t c = 0; c < row.size(); ++c) {
      if (areas[r] > 0) row[c].pct = to_double(100 * areas[c] / areas[r]);
      row[c].subset_of_rmpc_l1 = row[r].set.contains(row[c].set);
      row[c].superset_of_rmpc_l1 = row[c].set.contains(row[r].set);
    }
  }
  return row;
}

// Validation of tube controller cs on its model ts: feasible ⟹ in K_H, and in K_H ⟹ feasible
// (both listed when they fail).
Validation validate(const ControllerSweep& cs, const design::TubeSets& ts, const SweepResult& sweep, const Grid& grid) {
  if (!ts.fits()) throw std::invalid_argument("compute_metrics: the sweep ran a tube controller whose tube does not fit");
  Validation v;
  v.kind = cs.kind;
  // Membership of the rational grid point, exact in both forms: K_H as a Polytope by the
  // certified filter on its nearest double (|y − ỹ| <= u|ỹ| per coordinate) and exactly when
  // the filter cannot decide; K_H = K̄_H ⊕ Z (n >= 3) by its candidate-normal rows or by LP
  // (geometry/zonotope_membership.h), and for the infeasible points inside, exactly whether
  // they lie on the boundary.
  std::optional<FilteredRows> filter;
  std::optional<ZonotopeMembership> sum_member;
  if (ts.sets.explicit_sets) filter.emplace(ts.sets.K_H);
  else {
    const LimitStage stage("model " + ts.model.key + ", the membership test of K_H = K_bar_H + Z for the validation");
    sum_member.emplace(ts.sets.K_bar.back(), *ts.sets.Z_zonotope);
  }
  std::int64_t on_boundary = 0;
  const int round_bits = ts.sets.tightening_round_bits;
  v.round_bits = round_bits;
  if (round_bits > 0) v.rounding_exposed_outside_K_H = 0;
  const Rational exposed_width(mpz_class(1), mpz_class(1) << round_bits);
  const Polytope& X = ts.model.X;
  for (std::size_t p = 0; p < cs.points.size(); ++p) {
    const std::int64_t id = sweep.point_ids[p];
    const Eigen::VectorXd y = grid.points.row(id).transpose();
    const Eigen::VectorXd r = y.cwiseAbs() * (2 * kUnitRoundoff);
    bool in = false;
    std::optional<Rational> exact;
    if (filter) {
      const FilteredRows::Margin fm = filter->margin(y, r);
      // Exact only when the filter cannot decide (then also whether the point is on the boundary).
      if (!fm.decided() || (fm.lo <= 0 && fm.proves_inside())) exact = point_margin(ts.sets.K_H, grid.exact_point(id));
      in = exact ? *exact >= 0 : fm.proves_inside();
    } else {
      auto point = [&] { return grid.exact_point(id); };
      in = sum_member->decide(y, r, point, false).holds;
      if (in && !cs.points[p].feasible) on_boundary += sum_member->on_boundary(y, r, point);
    }
    v.n_in_K_H += in;
    if (!in && round_bits > 0) {
      const QVector x = grid.exact_point(id);
      bool exposed = false;
      for (Eigen::Index i = 0; i < X.A().rows() && !exposed; ++i) {
        const Rational slack = X.b()(i) - X.A().row(i).dot(x);
        exposed = slack >= 0 && slack < exposed_width;
      }
      v.rounding_exposed_outside_K_H += exposed;
    }
    if (cs.points[p].feasible && !in) v.feasible_outside_K_H.push_back(id);
    if (!cs.points[p].feasible && in) {
      v.in_K_H_infeasible.push_back(id);
      v.in_K_H_infeasible_on_boundary += exact && *exact == 0;
    }
  }
  v.in_K_H_infeasible_on_boundary += on_boundary;
  return v;
}

}  // namespace

Metrics compute_metrics(const SweepResult& sweep, const Grid& grid, const design::ModelSets& sets,
                        const Problem& problem) {
  if (grid.dim() != problem.n()) throw std::invalid_argument("compute_metrics: the grid's dimension is not the problem's");
  if (sweep.shard.count != 1 || static_cast<std::int64_t>(sweep.point_ids.size()) != grid.size())
    throw std::invalid_argument("compute_metrics: needs the complete sweep (merge the shards first)");
  if (sweep.grid_step != grid.step || sweep.n_grid != grid.size())
    throw std::invalid_argument("compute_metrics: the sweep was computed on another grid");
  Metrics m;
  m.planar = problem.n() == 2;
  m.ball_sides = problem.ball_sides;
  m.delta = sweep.grid_step;
  const Polytope& X = sets.rmpc.model.X;
  m.area_X = to_double(X.volume());
  const design::PerModel<std::optional<Rational>> area_K_H = K_H_volumes(sets, m);
  auto pct = [&](const Rational& a) -> std::optional<double> {
    if (!area_K_H.rmpc_l1 || *area_K_H.rmpc_l1 <= 0) return std::nullopt;
    return to_double(100 * a / *area_K_H.rmpc_l1);
  };
  HullCache cache(grid);
  for (const ControllerSweep& cs : sweep.controllers)
    m.controllers.push_back(controller_metrics(cs, sweep, problem, X, cache, area_K_H, pct));
  for (const Rational& zeta : problem.sublevels) m.sublevel.emplace_back(zeta_key(zeta), sublevel_metrics(zeta, sweep, cache));
  for (const ControllerSweep& cs : sweep.controllers)
    if (control::is_tube(cs.kind)) m.validation.push_back(validate(cs, sets[control::model_of(cs.kind)], sweep, grid));
  return m;
}

}  // namespace tubecert::eval
