// The grid sweep of docs/method.md §5: for each controller and each point x0 of the grid X_δ a
// closed-loop run of N steps (sim/closed_loop.h) with the true θ, ξ, reduced to what the
// evaluation needs (feasibility both ways, costs, final error, certificate verdicts).
//
// Grid. X_δ = {x_min + jδ : j ∈ Zⁿ, j >= 0} ∩ X, x_min the lower corner of X's bounding
// box; membership in X is decided exactly on the rational point x_min + jδ. The points are
// ordered lexicographically in j (the first coordinate slowest). A run starts from the
// double nearest to the rational point, kept inside X (Grid::points); the metrics
// (eval/metrics.h) use the rational points.
//
// Determinism. Every point's run depends only on the point (each run has its own solver
// state and a cold start), so the result is the same for any thread count, any shard split
// and on every run; the JSON of io/sweep_report.h is byte-identical in all these cases.
//
// Shards. Shard i of N (0-based) takes the points whose index is ≡ i (mod N): interleaving
// balances the cheap infeasible points at the border of X against the full runs inside.
// merge_shards() puts the N partial results back into the unsplit one.
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "tubecert/control/controllers.h"
#include "tubecert/geometry/polytope.h"
#include "tubecert/geometry/rational.h"

namespace tubecert::eval {

/// The lattice points of X_δ.
struct Grid {
  QVector origin;  ///< x_min (the lower corner of X's bounding box)
  Rational step;   ///< δ
  /// Lattice index j of every point (rows = points, in the sweep's order).
  Eigen::Matrix<std::int64_t, Eigen::Dynamic, Eigen::Dynamic> index;
  /// The runs' starting points in double: the nearest double to each coordinate of
  /// origin + jδ, moved by a few ulps towards X's interior when that double point would lie
  /// outside X (a boundary point such as 0.1); every row is in X exactly.
  Eigen::MatrixXd points;

  Eigen::Index size() const { return index.rows(); }
  Eigen::Index dim() const { return index.cols(); }
  /// origin + jδ of point i, exact.
  QVector exact_point(Eigen::Index i) const;
};

/// The default grid limit of make_grid.
inline constexpr std::int64_t kMaxGridPoints = 20'000'000;

/// Limits of make_grid (a sweep over more points is refused with an InputError).
struct GridOptions {
  std::int64_t max_points = kMaxGridPoints;
  /// Where δ came from, for the messages ("--grid-step" on the command line).
  std::string step_key = "evaluation.grid_step";
};

/// The one rule for the double a run starts from, at an exact point x ∈ X (a grid point,
/// --x0, evaluation.trajectory_x0): the nearest double to each coordinate, moved an ulp at a
/// time towards X's interior point until the double point itself lies in X (decided exactly),
/// so that x(0) ∈ X holds for the run as started. Throws std::invalid_argument when x ∉ X and
/// std::logic_error when 64 moves do not suffice.
Eigen::VectorXd start_inside(const Polytope& X, const QVector& x);

/// X_δ for a bounded, full-dimensional X and δ > 0. Throws InputError (key step_key) when
/// δ <= 0, when δ exceeds the narrowest side of X's bounding box (the grid would have a single
/// point along that axis: no sweep or metric would mean anything), or when the lattice box
/// has more than max_points points.
Grid make_grid(const Polytope& X, const Rational& step, const GridOptions& options = {});

/// The outcome of one controller from one grid point.
struct PointOutcome {
  bool feasible = false;        ///< docs/method.md §5 with the plant input: u(k) ∈ U
  bool feasible_outer = false;  ///< ... with the outer signal: v(k) ∈ V
  /// The first violation that made the point infeasible ("" when feasible): "QP",
  /// "x(k+1) ∈ X", "u(k) ∈ U", and its step k. For "QP", verified tells whether the QP's
  /// infeasibility was proven exactly (otherwise the solvers failed to give an answer).
  std::string failure;
  int failure_step = -1;
  bool verified = false;
  std::string failure_outer;  ///< the same for feasible_outer ("v(k) ∈ V" instead of "u(k) ∈ U")
  int failure_outer_step = -1;
  double cost = 0;        ///< V_N with the plant input (a completed run; 0 otherwise)
  double cost_outer = 0;  ///< V_N with the outer signal
  double final_error = 0; ///< ‖x(N)‖ of a completed run
  int reference_outside_U = 0;  ///< steps with v(k) ∉ U (the reference the ℓ1 layer got)
  int qp_count = 0;             ///< QPs solved or attempted
  /// Tube controllers: every trajectory certificate held (false also names it below).
  bool certificates_hold = true;
  /// The first failing certificate: its name, the step of its worst margin and that margin
  /// ("u(k) ∈ U at k = 3, margin -1.25"; "" when all hold).
  std::string failed_certificate;
  int steps = 0;                   ///< steps taken
};

struct ControllerSweep {
  control::ControllerKind kind = control::ControllerKind::Lqr;
  std::vector<PointOutcome> points;  ///< one per swept grid point, in the grid's order
};

struct Shard {
  int index = 0;  ///< 0-based
  int count = 1;
  bool operator==(const Shard&) const = default;
};

/// The most shards a sweep may be split into (no more shards than the grid limit has points).
inline constexpr std::int64_t kMaxShards = kMaxGridPoints;

/// Parses "i/N" (1-based i, 1 <= i <= N <= kMaxShards): "2/3" is Shard{1, 3}. nullopt on
/// anything else.
std::optional<Shard> parse_shard(const std::string& text);

struct SweepOptions {
  std::vector<control::ControllerKind> controllers{control::kAllControllers.begin(), control::kAllControllers.end()};
  int threads = 0;  ///< 0: all hardware threads (OpenMP's default)
  Shard shard;
  /// Called from the main thread with (points done, points of this shard) now and then. An
  /// exception it throws stops the sweep and is rethrown by run_sweep (as a run's failure is).
  std::function<void(std::int64_t, std::int64_t)> progress;
};

struct SweepResult {
  Rational grid_step;
  std::int64_t n_grid = 0;    ///< points of the whole grid
  Shard shard;
  std::vector<std::int64_t> point_ids;  ///< the grid indices swept (all of them, unless sharded)
  std::vector<ControllerSweep> controllers;
  std::int64_t qp_count = 0;
  double seconds = 0;  ///< wall time (not part of the deterministic JSON)
  int threads_used = 1;

  const ControllerSweep* find(control::ControllerKind kind) const;
};

/// Runs the sweep of `options.controllers` over `grid` (its shard). Runs in parallel over
/// grid points with OpenMP when built with it. Outcomes (infeasible points, failed
/// certificates) are results, not exceptions. std::invalid_argument on misuse (a grid of the
/// wrong dimension, a bad shard); an exception from a run (a numerical failure) stops the
/// sweep and is rethrown after the parallel region.
SweepResult run_sweep(const control::ControllerSuite& suite, const Grid& grid, const SweepOptions& options = {});

/// The unsplit result from the partial results of shards 1..N of one sweep (any order).
/// Throws std::invalid_argument naming what does not fit: different grids or controllers,
/// a missing or repeated shard.
SweepResult merge_shards(std::vector<SweepResult> parts);

/// The outcome of one run, as the sweep records it.
PointOutcome summarise_run(const sim::ClosedLoopRun& run, const sim::ClosedLoopSpec& spec);

}  // namespace tubecert::eval
