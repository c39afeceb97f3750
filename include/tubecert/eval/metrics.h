// The metrics of docs/method.md §5 from a sweep: the controllable-set approximation (M22), the
// cost sublevel sets (M23), the controllable-set comparison with K_H (M24), the validation
// and the accuracy, in any dimension: for n ≠ 2 the "areas" of (M22), (M23) are n-D volumes
// (B(δ) then a polytope inscribed in the ball, ball_polytope) and `planar` is false.
//
// Everything geometric is exact: the feasible grid points are the rationals x_min + jδ, their
// hull is computed on the integer lattice indices (no rounding), B(δ) is the regular polygon
// with `ball_sides` vertices δ(cos 2πk/s, sin 2πk/s) each rounded to the double nearest and
// taken as that rational, and (conv ⊕ B(δ)) ∩ X, its area, the sublevel hulls, their areas and
// the subset relations are exact Polytope operations. Areas are reported rounded to double.
#pragma once

#include <map>
#include <optional>
#include <string>
#include <vector>

#include "tubecert/design/tube_sets.h"
#include "tubecert/eval/sweep.h"
#include "tubecert/geometry/polytope.h"

namespace tubecert::eval {

/// The exact convex hull of the grid points `ids` (indices into the grid), as a Polytope
/// (empty for no point; lower-dimensional when the points are).
Polytope hull_of_points(const Grid& grid, const std::vector<std::int64_t>& ids);

/// B(δ): the regular polygon with `sides` vertices on the circle of radius δ (vertex 0 on
/// the positive x1 axis), vertices rounded to double and taken exactly.
Polytope ball_polygon(const Rational& delta, int sides);

/// B(δ) in Rⁿ, inscribed in the Euclidean ball of radius δ: ball_polygon(δ, sides) for n = 2;
/// for n ≠ 2 the hull of the cross-polytope {±δ e_i} and the cube δq{±1}ⁿ with q <= 1/√n
/// rational (every vertex within the ball, exactly; the cube only for n <= 16).
Polytope ball_polytope(const Rational& delta, Eigen::Index n, int sides);

/// (M22): (hull ⊕ B(δ)) ∩ X (empty when hull is), B(δ) = ball_polytope(δ, n, sides).
Polytope controllable_set_approximation(const Polytope& hull, const Rational& delta, int sides, const Polytope& X);

struct ControllerMetrics {
  control::ControllerKind kind = control::ControllerKind::Lqr;
  std::int64_t n_feasible = 0, n_feasible_outer = 0;
  Polytope hull;             ///< conv(feasible grid points)
  Polytope approximation;    ///< K_{N,δ} of (M22)
  double area = 0;           ///< area of K_{N,δ} (its n-D volume for n ≠ 2)
  std::optional<double> area_pct_of_rmpc_l1;  ///< 100 · area / area(K_H of RMPC-L1), when that volume is known
  std::optional<double> area_K_H, area_K_H_pct_of_rmpc_l1;  ///< RMPC and RMPC-L1: their K_H
  std::optional<double> final_error_min, final_error_max, cost_max;  ///< over feasible points
  std::int64_t reference_outside_U = 0;  ///< feasible points where v(k) left U at some step
  std::int64_t certificate_failures = 0; ///< tube controllers: points with a failed certificate
};

struct SublevelMetrics {
  Polytope set;   ///< V_δ(ζ) = conv{feasible x0 : V_N(x0) <= ζ}
  std::int64_t n_points = 0;
  double area = 0;
  std::optional<double> pct;  ///< 100 · area / (RMPC-L1's area at ζ); none when that is 0
  /// V_δ(ζ) ⊆ RMPC-L1's V_δ(ζ), and RMPC-L1's ⊆ this; none when RMPC-L1 was not swept.
  std::optional<bool> subset_of_rmpc_l1, superset_of_rmpc_l1;
};

struct Validation {
  control::ControllerKind kind = control::ControllerKind::Rmpc;
  std::vector<std::int64_t> feasible_outside_K_H;  ///< grid ids: feasible but not in K_H (should be none)
  std::vector<std::int64_t> in_K_H_infeasible;     ///< grid ids in K_H whose run was infeasible
  /// ... of which on the boundary of K_H (exact margin 0): the QPs' rows are moved inwards by
  /// ControllerOptions::constraint_backoff, so boundary points may be refused.
  std::int64_t in_K_H_infeasible_on_boundary = 0;
  std::int64_t n_in_K_H = 0;
  /// With X̄, V̄, Ū rounded (SetBundle::tightening_round_bits > 0, n >= 3): the grid points
  /// outside K_H that lie within 2^−bits of a face of X (0 <= b_i − a_iᵀx < 2^−bits, exactly):
  /// the lattice points that the rounding can take out of the exact K_H. −1 when the sets are exact.
  std::int64_t rounding_exposed_outside_K_H = -1;
  int round_bits = 0;  ///< the rounding's bits (0: the sets are exact)
};

struct Metrics {
  /// n = 2: the "areas" are areas; otherwise they are n-D volumes (every quantity is computed
  /// in every dimension; the volume of K_H kept as K̄_H ⊕ Z as a proven enclosure).
  bool planar = true;
  int ball_sides = 32;
  Rational delta;
  double area_X = 0;
  /// Volumes of the two K_H: exact when K_H is a Polytope (n <= 2); when it is kept as
  /// K̄_H ⊕ Z (n >= 3), the midpoints of the proven enclosures below.
  std::optional<double> area_K_H_rmpc, area_K_H_rmpc_l1;
  /// n >= 3: lo <= vol K_H <= hi, proven (geometry/sum_volume.h), and how it was obtained.
  struct VolumeEnclosure {
    double lo = 0, hi = 0;
    std::string method;
    /// "[lo, hi] (method)", the ends printed rounded outwards (10 digits): still an enclosure.
    std::string text() const;
  };
  std::optional<VolumeEnclosure> K_H_bounds_rmpc, K_H_bounds_rmpc_l1;
  std::vector<ControllerMetrics> controllers;  ///< in the sweep's controller order
  /// ζ (its decimal text, e.g. "10") → one entry per controller, in the sweep's order.
  std::vector<std::pair<std::string, std::vector<SublevelMetrics>>> sublevel;
  std::vector<Validation> validation;  ///< RMPC and RMPC-L1 when swept

  const ControllerMetrics* find(control::ControllerKind kind) const;
};

/// The metrics of a complete (unsharded or merged) sweep of a planar problem. `sets` are
/// the design's tube sets of both models (for K_H). The sublevel ζ's and ball_sides come
/// from the problem. Throws std::invalid_argument when the sweep is a single shard of
/// several or the grid does not match the problem.
Metrics compute_metrics(const SweepResult& sweep, const Grid& grid, const design::ModelSets& sets,
                        const Problem& problem);

/// The decimal text of ζ used as its JSON key ("10", "12.5", or "p/q" when not a finite decimal).
std::string zeta_key(const Rational& zeta);

}  // namespace tubecert::eval
