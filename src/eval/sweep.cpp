// The grid sweep of docs/method.md §5 (include/tubecert/eval/sweep.h).
#include "tubecert/eval/sweep.h"
#include "tubecert/limits.h"

#include <algorithm>
#include <atomic>
#include <charconv>
#include <cmath>
#include <chrono>
#include <map>
#include <exception>
#include <memory>
#include <mutex>
#include <stdexcept>

#ifdef TUBECERT_HAVE_OPENMP
#include <omp.h>
#endif

#include <fmt/format.h>

#include "tubecert/geometry/filtered_rows.h"
#include "tubecert/problem.h"

namespace tubecert::eval {

QVector Grid::exact_point(Eigen::Index i) const {
  QVector x(dim());
  for (Eigen::Index j = 0; j < dim(); ++j) x(j) = origin(j) + Rational(index(i, j)) * step;
  return x;
}

namespace {

// y moved an ulp at a time towards `centre` until the double point lies in X (start_inside).
void move_inside(const Polytope& X, const FilteredRows& filter, const Eigen::VectorXd& centre, Eigen::VectorXd& y) {
  for (int moves = 0;; ++moves) {
    if (filtered_contains(X, filter, y).holds) return;
    if (moves == 64) throw std::logic_error("start_inside: cannot place a double start inside X near the point");
    for (Eigen::Index c = 0; c < y.size(); ++c) y(c) = std::nextafter(y(c), centre(c));
  }
}

}  // namespace

Grid make_grid(const Polytope& X, const Rational& step, const GridOptions& options) {
  if (step <= 0)
    throw InputError("", options.step_key, "a number > 0", to_decimal_string(step, 12));
  if (X.is_empty() || X.affine_dim() != X.dim())
    throw std::invalid_argument("make_grid: X must be full-dimensional");
  const auto [lo, hi] = X.bounding_box();
  const Eigen::Index n = X.dim();
  std::vector<std::int64_t> count(n);
  double total = 1;
  for (Eigen::Index j = 0; j < n; ++j) {
    const Rational q = (hi(j) - lo(j)) / step;
    mpz_class f;
    mpz_fdiv_q(f.get_mpz_t(), q.get_num_mpz_t(), q.get_den_mpz_t());
    if (f < 1)
      throw InputError("", options.step_key,
                       "a step no larger than the narrowest side of X's bounding box (" +
                           to_decimal_string(hi(j) - lo(j), 6) + " along x" + std::to_string(j + 1) +
                           "), so that the grid has at least two points along every axis",
                       to_decimal_string(step, 12));
    if (!f.fits_slong_p() || f.get_si() >= options.max_points)
      throw InputError("", options.step_key,
                       "a step giving at most " + std::to_string(options.max_points) + " grid points",
                       to_decimal_string(step, 12) + " (" +
                           (f.fits_slong_p() ? f.get_str() : fmt::format("{:.3g}", f.get_d())) + "+1 points along x" +
                           std::to_string(j + 1) + ")");
    count[j] = f.get_si() + 1;
    total *= static_cast<double>(count[j]);
  }
  if (total > static_cast<double>(options.max_points))
    throw InputError("", options.step_key,
                     "a step giving at most " + std::to_string(options.max_points) + " grid points",
                     to_decimal_string(step, 12) + " (" + fmt::format("{:.3g}", total) + " lattice points in the bounding box of X)");

  Grid g;
  g.origin = lo;
  g.step = step;
  std::vector<std::int64_t> kept;  // flattened indices
  std::vector<std::int64_t> j(n, 0);
  QVector x(n);
  const bool box = X.contains(Polytope::box(lo, hi));  // every lattice point of the box is in X
  for (;;) {
    bool inside = box;
    if (!inside) {
      for (Eigen::Index c = 0; c < n; ++c) x(c) = lo(c) + Rational(j[c]) * step;
      inside = X.contains(x);
    }
    if (inside) kept.insert(kept.end(), j.begin(), j.end());
    Eigen::Index c = n - 1;  // the last coordinate fastest
    while (c >= 0 && ++j[c] == count[c]) j[c--] = 0;
    if (c < 0) break;
  }
  const Eigen::Index m = static_cast<Eigen::Index>(kept.size()) / n;
  g.index.resize(m, n);
  g.points.resize(m, n);
  // The double nearest to a lattice point on the boundary of X may lie just outside X (0.1
  // is not a double): such a start is moved an ulp at a time towards X's interior until the
  // double point itself is in X (exactly), so that x(0) ∈ X holds for the run as started.
  const FilteredRows filter(X);
  const Eigen::VectorXd centre = to_double(X.interior_point());
  Eigen::VectorXd y(n);
  for (Eigen::Index i = 0; i < m; ++i) {
    for (Eigen::Index c = 0; c < n; ++c) {
      g.index(i, c) = kept[i * n + c];
      y(c) = to_double(lo(c) + Rational(g.index(i, c)) * step);
    }
    move_inside(X, filter, centre, y);
    g.points.row(i) = y.transpose();
  }
  return g;
}

Eigen::VectorXd start_inside(const Polytope& X, const QVector& x) {
  if (x.size() != X.dim() || !X.contains(x)) throw std::invalid_argument("start_inside: the point is not in X");
  Eigen::VectorXd y = to_double(x);
  move_inside(X, FilteredRows(X), to_double(X.interior_point()), y);
  return y;
}

std::optional<Shard> parse_shard(const std::string& text) {
  const auto slash = text.find('/');
  if (slash == std::string::npos) return std::nullopt;
  int i = 0, n = 0;
  const char* b = text.data();
  const auto r1 = std::from_chars(b, b + slash, i);
  const auto r2 = std::from_chars(b + slash + 1, b + text.size(), n);
  if (r1.ec != std::errc() || r1.ptr != b + slash || r2.ec != std::errc() || r2.ptr != b + text.size()) return std::nullopt;
  if (n < 1 || i < 1 || i > n || n > kMaxShards) return std::nullopt;
  return Shard{i - 1, n};
}

const ControllerSweep* SweepResult::find(control::ControllerKind kind) const {
  for (const ControllerSweep& c : controllers)
    if (c.kind == kind) return &c;
  return nullptr;
}

namespace {

// t ∉ I, in double when `ends` are I's ends exactly (nullptr: in rationals).
bool outside(const Interval& I, const sim::IntervalEnds* ends, double t) {
  if (!std::isfinite(t)) return true;
  if (ends) return t < ends->lo || t > ends->hi;
  const Rational q = from_double(t);
  return q < I.lo || q > I.hi;
}

}  // namespace

PointOutcome summarise_run(const sim::ClosedLoopRun& run, const sim::ClosedLoopSpec& spec) {
  PointOutcome o;
  o.feasible = run.feasible;
  o.feasible_outer = run.feasible_outer;
  if (run.violation) {
    o.failure = run.violation->constraint;
    o.failure_step = run.violation->step;
    o.verified = o.failure == "QP" && run.violation->proven;
  }
  if (run.violation_outer) {
    o.failure_outer = run.violation_outer->constraint;
    o.failure_outer_step = run.violation_outer->step;
  }
  if (run.completed) {
    o.cost = run.cost;
    o.cost_outer = run.cost_outer;
    o.final_error = run.final_error;
  }
  const sim::IntervalEnds* U =
      spec.filters && spec.filters->U.exact && spec.filters->U.of_interval(spec.U) ? &spec.filters->U : nullptr;
  for (double v : run.v) o.reference_outside_U += outside(spec.U, U, v);
  o.steps = static_cast<int>(run.u.size());
  for (const sim::RunCertificate& c : run.certificates)
    if (!c.holds) {
      o.certificates_hold = false;
      o.failed_certificate = fmt::format("{} at k = {}, margin {:.6g}", c.name, c.step, c.margin);
      break;
    }
  return o;
}

SweepResult run_sweep(const control::ControllerSuite& suite, const Grid& grid, const SweepOptions& options) {
  const auto t0 = std::chrono::steady_clock::now();
  if (options.shard.count < 1 || options.shard.index < 0 || options.shard.index >= options.shard.count)
    throw std::invalid_argument("run_sweep: shard index must be in 0..count-1");
  if (options.threads < 0) throw std::invalid_argument("run_sweep: threads must be >= 0");
  if (grid.size() > 0 && grid.dim() != suite.spec(control::ControllerKind::Lqr).plant.n())
    throw std::invalid_argument("run_sweep: the grid's dimension is not the plant's");
  for (control::ControllerKind k : options.controllers)
    if (!suite.available(k))
      throw std::invalid_argument(std::string("run_sweep: ") + control::name(k) + " cannot run: " +
                                  suite.unavailable_reason(k));

  SweepResult r;
  r.grid_step = grid.step;
  r.n_grid = grid.size();
  r.shard = options.shard;
  for (std::int64_t i = options.shard.index; i < grid.size(); i += options.shard.count) r.point_ids.push_back(i);
  const auto m = static_cast<std::int64_t>(r.point_ids.size());
  for (control::ControllerKind k : options.controllers) r.controllers.push_back({k, std::vector<PointOutcome>(m)});
  const std::size_t nc = r.controllers.size();

  std::atomic<std::int64_t> done{0};
  std::atomic<bool> failed{false};
  std::mutex error_mutex;
  std::exception_ptr error;
  std::int64_t error_point = -1;
  int threads_used = 1;
#ifdef TUBECERT_HAVE_OPENMP
  const int threads = options.threads > 0 ? options.threads : omp_get_max_threads();
#pragma omp parallel num_threads(threads)
#endif
  {
#ifdef TUBECERT_HAVE_OPENMP
    const bool main_thread = omp_get_thread_num() == 0;
#pragma omp single
    threads_used = omp_get_num_threads();
#else
    const bool main_thread = true;
#endif
    // One outer controller per kind and thread, reset before every run (a cold start), so
    // the outcome of a point does not depend on which points the thread ran before.
    // Built inside the region, so that a failure here is caught like a run's (an exception that
    // left the region would end the process in std::terminate).
    std::vector<std::unique_ptr<sim::OuterController>> outers;
    try {
      for (const ControllerSweep& c : r.controllers) outers.push_back(suite.make_outer(c.kind));
    } catch (...) {
      const std::lock_guard<std::mutex> lock(error_mutex);
      if (!error) error = std::current_exception(), error_point = -1;
      failed = true;
    }
#ifdef TUBECERT_HAVE_OPENMP
#pragma omp for schedule(dynamic, 8)
#endif
    for (std::int64_t p = 0; p < m; ++p) {
      if (failed.load(std::memory_order_relaxed)) continue;  // an exception ends the sweep
      try {
        if (time_limit_reached())
          check_time_limit("the sweep's runs at grid point " + std::to_string(r.point_ids[p]) + " (" +
                         std::to_string(done.load() + 1) + " of " + std::to_string(m) + ")",
                         "a coarser grid step, fewer controllers, or shards (--shard i/N) run apart");
        const Eigen::VectorXd x0 = grid.points.row(r.point_ids[p]).transpose();
        for (std::size_t c = 0; c < nc; ++c) {
          const sim::ClosedLoopSpec& spec = suite.spec(r.controllers[c].kind);
          const sim::ClosedLoopRun run = sim::run_closed_loop(spec, outers[c].get(), x0);
          PointOutcome o = summarise_run(run, spec);
          if (suite.problem(r.controllers[c].kind) != nullptr)  // an MPC layer: one QP per decision
            o.qp_count = o.steps + (o.failure == "QP" ? 1 : 0);
          r.controllers[c].points[p] = std::move(o);
        }
      } catch (...) {
        // An exception must not leave the parallel region (std::terminate): keep the one of
        // the lowest point index seen, stop, and rethrow it after the region.
        const std::lock_guard<std::mutex> lock(error_mutex);
        if (!error || p < error_point) error = std::current_exception(), error_point = p;
        failed = true;
      }
      const std::int64_t d = ++done;
      if (main_thread && options.progress) {
        // A callback that throws (a Python callback's exception, an interrupt) stops the sweep
        // like a run's failure: caught here, rethrown after the region.
        try {
          options.progress(d, m);
        } catch (...) {
          const std::lock_guard<std::mutex> lock(error_mutex);
          if (!error || p < error_point) error = std::current_exception(), error_point = p;
          failed = true;
        }
      }
    }
  }
  if (error) std::rethrow_exception(error);
  if (options.progress) options.progress(m, m);
  r.threads_used = threads_used;
  for (const ControllerSweep& c : r.controllers)
    for (const PointOutcome& o : c.points) r.qp_count += o.qp_count;
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

SweepResult merge_shards(std::vector<SweepResult> parts) {
  if (parts.empty()) throw std::invalid_argument("merge: no partial results");
  const int count = parts.front().shard.count;
  if (static_cast<int>(parts.size()) != count)
    throw std::invalid_argument("merge: the sweep was split into " + std::to_string(count) + " shards, " +
                                std::to_string(parts.size()) + " were given");
  std::sort(parts.begin(), parts.end(), [](const SweepResult& a, const SweepResult& b) { return a.shard.index < b.shard.index; });
  SweepResult r;
  const SweepResult& f = parts.front();
  r.grid_step = f.grid_step;
  r.n_grid = f.n_grid;
  r.shard = Shard{0, 1};
  for (int s = 0; s < count; ++s) {
    const SweepResult& p = parts[s];
    if (p.shard.count != count || p.shard.index != s)
      throw std::invalid_argument("merge: shard " + std::to_string(s + 1) + "/" + std::to_string(count) +
                                  " is missing or given twice");
    if (p.grid_step != f.grid_step || p.n_grid != f.n_grid)
      throw std::invalid_argument("merge: shards " + std::to_string(f.shard.index + 1) + " and " + std::to_string(s + 1) +
                                  " have different grids (step or size)");
    const std::string other = "merge: shards " + std::to_string(f.shard.index + 1) + " and " + std::to_string(s + 1) +
                              " swept different controllers";
    if (p.controllers.size() != f.controllers.size()) throw std::invalid_argument(other);
    for (std::size_t c = 0; c < p.controllers.size(); ++c)
      if (p.controllers[c].kind != f.controllers[c].kind || p.controllers[c].points.size() != p.point_ids.size())
        throw std::invalid_argument(other);
    for (std::size_t q = 0; q < p.point_ids.size(); ++q)
      if (p.point_ids[q] != s + static_cast<std::int64_t>(q) * count)
        throw std::invalid_argument("merge: shard " + std::to_string(s + 1) + " has points of another shard");
    if (static_cast<std::int64_t>(p.point_ids.size()) != (f.n_grid - s + count - 1) / count)
      throw std::invalid_argument("merge: shard " + std::to_string(s + 1) + " is incomplete");
  }
  r.point_ids.resize(r.n_grid);
  for (std::int64_t i = 0; i < r.n_grid; ++i) r.point_ids[i] = i;
  for (std::size_t c = 0; c < f.controllers.size(); ++c) {
    ControllerSweep cs{f.controllers[c].kind, std::vector<PointOutcome>(r.n_grid)};
    for (int s = 0; s < count; ++s)
      for (std::size_t q = 0; q < parts[s].point_ids.size(); ++q)
        cs.points[parts[s].point_ids[q]] = std::move(parts[s].controllers[c].points[q]);
    r.controllers.push_back(std::move(cs));
  }
  for (const SweepResult& p : parts) {
    r.qp_count += p.qp_count;
    r.seconds = std::max(r.seconds, p.seconds);
    r.threads_used = std::max(r.threads_used, p.threads_used);
  }
  return r;
}

}  // namespace tubecert::eval
