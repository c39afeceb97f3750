// The grid sweep and the metrics of docs/method.md §5 (eval/sweep.h, eval/metrics.h), the certified
// floating-point filters they rest on (geometry/filtered_rows.h, mpc farkas_proves_infeasible),
// and the partial-result JSON (io/sweep_report.h).
#include <boost/test/unit_test.hpp>

#include <cmath>
#include <numbers>
#include <random>

#include "reference_fixture.h"
#include "tubecert/control/controllers.h"
#include "tubecert/design/tube_sets.h"
#include "tubecert/eval/metrics.h"
#include "tubecert/eval/sweep.h"
#include "tubecert/geometry/filtered_rows.h"
#include "tubecert/invariance/certificates.h"
#include "tubecert/io/problem_file.h"
#include "tubecert/io/sweep_report.h"
#include "tubecert/mpc/active_set_solver.h"
#include "tubecert/mpc/qp.h"

using namespace tubecert;
using control::ControllerKind;

namespace {

using Fixture = tubecert_test::ReferenceFixture;
using tubecert_test::reference;

QVector q2(const Rational& a, const Rational& b) {
  QVector v(2);
  v << a, b;
  return v;
}

// Synthetic tube sets for compute_metrics: X and both K_H given, nothing else used.
design::ModelSets synthetic_sets(const Polytope& X, const Polytope& K_H) {
  design::ModelSets s;
  for (design::TubeSets& t : s) {
    t.model.X = X;
    t.sets.K_H = K_H;
  }
  return s;
}

// A sweep whose controller `kind` is feasible exactly at the grid points where feasible(x)
// holds, with cost(x); the others copy it unless given.
eval::SweepResult planted_sweep(const eval::Grid& g, const std::vector<ControllerKind>& kinds,
                                const std::vector<std::function<bool(const QVector&)>>& feasible,
                                const std::function<double(const QVector&)>& cost) {
  eval::SweepResult r;
  r.grid_step = g.step;
  r.n_grid = g.size();
  for (Eigen::Index i = 0; i < g.size(); ++i) r.point_ids.push_back(i);
  for (std::size_t c = 0; c < kinds.size(); ++c) {
    eval::ControllerSweep cs{kinds[c], std::vector<eval::PointOutcome>(g.size())};
    for (Eigen::Index i = 0; i < g.size(); ++i) {
      const QVector x = g.exact_point(i);
      eval::PointOutcome& o = cs.points[i];
      o.feasible = o.feasible_outer = feasible[c](x);
      o.cost = cost(x);
      o.final_error = 0.01 * (1 + i % 7);
    }
    r.controllers.push_back(std::move(cs));
  }
  return r;
}

// Area of the regular polygon of ball_polygon (vertices rounded to double) in closed form
// up to that rounding: (s/2) δ² sin(2π/s).
double regular_polygon_area(double delta, int s) { return 0.5 * s * delta * delta * std::sin(2 * std::numbers::pi / s); }

}  // namespace

BOOST_AUTO_TEST_SUITE(grid)

BOOST_AUTO_TEST_CASE(a_box_gives_the_full_lattice_in_lexicographic_order) {
  const Polytope X = Polytope::box(q2(-5, -2), q2(5, 2));
  const eval::Grid g = eval::make_grid(X, Rational(1, 2));
  BOOST_TEST(g.size() == 21 * 9);
  BOOST_TEST((g.exact_point(0) == q2(-5, -2)));
  BOOST_TEST((g.exact_point(1) == q2(-5, Rational(-3, 2))));  // the last coordinate fastest
  BOOST_TEST((g.exact_point(g.size() - 1) == q2(5, 2)));
  BOOST_TEST(g.points(9, 0) == -4.5);
}

BOOST_AUTO_TEST_CASE(a_triangle_keeps_exactly_its_lattice_points) {
  // x1 >= 0, x2 >= 0, x1 + x2 <= 1 with δ = 1/10: the points i + j <= 10, 66 of them; the
  // hypotenuse points lie on the boundary and are kept (exact membership).
  QMatrix V(3, 2);
  V << 0, 0, 1, 0, 0, 1;
  const eval::Grid g = eval::make_grid(Polytope::from_vertices(V), Rational(1, 10));
  BOOST_TEST(g.size() == 66);
  for (Eigen::Index i = 0; i < g.size(); ++i) BOOST_TEST(g.index(i, 0) + g.index(i, 1) <= 10);
}

BOOST_AUTO_TEST_CASE(every_start_is_a_double_inside_X) {
  // hi = 0.1 and 0.3 are not doubles; the nearest double of the lattice points 0.1 and 0.3
  // lie above them. The starts are moved inside: every row of points is in X exactly.
  const Polytope X = Polytope::box(q2(Rational(-3, 10), Rational(-1, 10)), q2(Rational(3, 10), Rational(1, 10)));
  const eval::Grid g = eval::make_grid(X, Rational(1, 10));
  BOOST_TEST(g.size() == 7 * 3);
  int moved = 0;
  for (Eigen::Index i = 0; i < g.size(); ++i) {
    BOOST_TEST(X.contains(from_double(Eigen::VectorXd(g.points.row(i).transpose()))));
    moved += g.points(i, 0) != to_double(g.exact_point(i)(0)) || g.points(i, 1) != to_double(g.exact_point(i)(1));
  }
  BOOST_TEST(moved > 0);  // the case arises (otherwise this test tests nothing)
}

BOOST_AUTO_TEST_CASE(bad_steps_are_input_errors) {
  const Polytope X = Polytope::box(q2(-5, -2), q2(5, 2));
  BOOST_CHECK_THROW(eval::make_grid(X, Rational(0)), InputError);
  BOOST_CHECK_THROW(eval::make_grid(X, Rational(-1, 10)), InputError);
  eval::GridOptions small;
  small.max_points = 100;
  BOOST_CHECK_THROW(eval::make_grid(X, Rational(1, 2), small), InputError);  // 189 > 100
}

BOOST_AUTO_TEST_CASE(shards_parse_one_based) {
  BOOST_TEST((eval::parse_shard("2/3") == eval::Shard{1, 3}));
  BOOST_TEST((eval::parse_shard("1/1") == eval::Shard{0, 1}));
  for (const char* bad : {"0/3", "4/3", "3", "a/b", "1/0", "-1/2", "1/2x", "", "1//2"})
    BOOST_TEST(!eval::parse_shard(bad).has_value(), bad);
}

BOOST_AUTO_TEST_SUITE_END()

BOOST_AUTO_TEST_SUITE(filters)

BOOST_AUTO_TEST_CASE(filtered_rows_never_contradict_exact_arithmetic) {
  // The reference Z: many rows with long rationals. Points near its boundary (scaled
  // vertices) and random ones; whenever the filter decides, the exact margin agrees.
  const Polytope& Z = reference().sets.rmpc_l1.sets.Z;
  const FilteredRows F(Z);
  const Eigen::MatrixXd V = Z.vertices_double();
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> t(0.999999, 1.000001), any(-1, 1);
  int decided = 0, total = 0;
  for (int k = 0; k < 3000; ++k) {
    Eigen::VectorXd y(2);
    if (k % 2 == 0) {
      y = V.row(k % V.rows()).transpose() * t(rng);
    } else {
      y << any(rng), any(rng);
      y *= 0.4;
    }
    const FilteredRows::Margin m = F.margin(y);
    const Rational exact = point_margin(Z, from_double(y));
    ++total;
    if (m.decided()) {
      ++decided;
      BOOST_TEST(m.proves_inside() == (exact >= 0));
      BOOST_TEST(m.lo <= to_double(exact));
      BOOST_TEST(to_double(exact) <= m.hi);
    }
  }
  BOOST_TEST(decided > total * 9 / 10);  // the filter is useful, not only safe
}

BOOST_AUTO_TEST_CASE(the_bounds_hold_an_ulp_from_the_facets_and_with_a_radius) {
  // Points one to a few ulps from Z's vertices (in the rounding regime, where the filter
  // must say "undecided" rather than guess), and points with a radius: for every point the
  // exact margin lies in [lo, hi], and for a radius the exact margin of every point of the
  // ball's corners does too.
  const Polytope& Z = reference().sets.rmpc_l1.sets.Z;
  const FilteredRows F(Z);
  const Eigen::MatrixXd V = Z.vertices_double();
  std::mt19937_64 rng(5);
  std::uniform_int_distribution<int> ulps(-4, 4);
  for (int k = 0; k < 2000; ++k) {
    Eigen::VectorXd y = V.row(k % V.rows()).transpose();
    for (Eigen::Index c = 0; c < 2; ++c)
      for (int u = ulps(rng); u != 0; u += u > 0 ? -1 : 1) y(c) = std::nextafter(y(c), u > 0 ? INFINITY : -INFINITY);
    const FilteredRows::Margin m = F.margin(y);
    const double exact = to_double(point_margin(Z, from_double(y)));
    BOOST_TEST(m.lo <= exact);
    BOOST_TEST(exact <= m.hi);
    // A radius of a few ulps around the same point: every corner of the box ỹ ± r is a
    // possible exact point, and its margin must lie in the interval too.
    const Eigen::Vector2d r = y.cwiseAbs() * 1e-15;
    const FilteredRows::Margin mr = F.margin(y, r);
    for (double s0 : {-1.0, 1.0})
      for (double s1 : {-1.0, 1.0}) {
        QVector corner = from_double(y);
        corner(0) += from_double(s0 * r(0));
        corner(1) += from_double(s1 * r(1));
        const Rational e = point_margin(Z, corner);
        BOOST_TEST(mr.lo <= to_double(e));
        BOOST_TEST(to_double(e) <= mr.hi);
      }
  }
}

BOOST_AUTO_TEST_CASE(a_row_that_overflows_leaves_the_margin_undecided) {
  // {3 x1 + 2 x2 <= −1} ∩ [−1.7e308, 1.7e308]² at y = (1e308, −1.5e308): exactly outside.
  // (Canonical rows are scaled to max |a_ij| = 1, so single terms cannot overflow; huge
  // magnitudes must still never give an inside verdict.) Then a non-finite radius, where
  // 0·inf = NaN appears in the rounding bound of the rows with a zero coefficient.
  const Rational big = from_double(1.7e308);
  QMatrix A(5, 2);
  A << 3, 2, 1, 0, -1, 0, 0, 1, 0, -1;
  QVector b(5);
  b << -1, big, big, big, big;
  const Polytope P = Polytope::from_halfspaces(A, b);
  const FilteredRows F(P);
  const Eigen::VectorXd y = Eigen::Vector2d(1e308, -1.5e308);
  BOOST_TEST(!(point_margin(P, from_double(y)) >= 0));  // exactly outside
  BOOST_TEST(!F.margin(y).proves_inside());
  const FilteredRows B(Polytope::box(q2(-1, -1), q2(1, 1)));
  BOOST_TEST(!B.margin(Eigen::VectorXd::Zero(2), Eigen::Vector2d(INFINITY, 0)).decided());
}

BOOST_AUTO_TEST_CASE(a_point_on_the_boundary_is_never_proven_outside) {
  // Margin exactly 0 (box vertex, all doubles exact): inside or undecided, never outside.
  const Polytope B = Polytope::box(q2(-5, -2), q2(5, 2));
  const FilteredRows F(B);
  Eigen::VectorXd y(2);
  y << 5, -2;
  BOOST_TEST(!F.margin(y).proves_outside());
  // With an uncertainty radius the same point is undecided.
  BOOST_TEST(!F.margin(y, Eigen::Vector2d(1e-12, 1e-12)).decided());
  y << 5.000001, 0;
  BOOST_TEST(F.margin(y).proves_outside());
}

BOOST_AUTO_TEST_CASE(farkas_in_floating_point_proves_only_infeasible_qps) {
  // z1 + z2 <= -1 with 0 <= z <= 1: infeasible, y = 1 proves it (ρ = (1, 1), min over the box 0 > −1).
  mpc::Qp qp;
  qp.H = Eigen::Matrix2d::Identity();
  qp.g = Eigen::Vector2d::Zero();
  qp.C = Eigen::RowVector2d(1, 1);
  qp.d = Eigen::VectorXd::Constant(1, -1);
  qp.lo = Eigen::Vector2d::Zero();
  qp.hi = Eigen::Vector2d::Ones();
  qp.E.resize(0, 2);
  qp.f.resize(0);
  mpc::Farkas c{Eigen::VectorXd::Ones(1), Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero(), Eigen::VectorXd(0)};
  BOOST_TEST(mpc::farkas_proves_infeasible(qp, c));
  BOOST_TEST(mpc::verify_infeasibility(qp, c).infeasible);  // the exact LP agrees
  qp.d(0) = 0;  // z = 0 is feasible now (on the boundary): no proof may succeed
  BOOST_TEST(!mpc::farkas_proves_infeasible(qp, c));
  qp.d(0) = -1;
  c.y_rows(0) = -1;  // a wrong sign is read as 0: nothing proven
  BOOST_TEST(!mpc::farkas_proves_infeasible(qp, c));
  c.y_rows(0) = 1;
  qp.hi(1) = std::numeric_limits<double>::infinity();  // an unbounded variable: no box argument
  BOOST_TEST(!mpc::farkas_proves_infeasible(qp, c));
}

BOOST_AUTO_TEST_CASE(the_mpc_certificates_agree_with_the_exact_lp_and_never_prove_a_feasible_qp) {
  // The reference RMPC-L1 QP at points across and beyond X: when the solver reports
  // infeasible with a certificate that the float check accepts, the exact LP must agree;
  // and that certificate must not "prove" the QP of any point inside K_H.
  const Fixture& f = reference();
  const control::ControllerSuite suite(f.d, f.sets);
  for (ControllerKind k : {ControllerKind::Mpc, ControllerKind::RmpcL1}) {
    const mpc::MpcProblem& P = *suite.problem(k);
    mpc::ActiveSetSolver solver;
    solver.setup(P.hessian(), P.constraint_matrix(), P.equality_matrix(), P.lower_bounds(), P.upper_bounds());
    std::vector<mpc::Farkas> proofs;
    int proven = 0;
    for (double x1 = -5; x1 <= 5; x1 += 0.5)
      for (double x2 : {-2.0, -1.9, 1.9, 2.0}) {
        const Eigen::Vector2d x(x1, x2);
        const mpc::Qp qp = P.make_qp(x);
        const mpc::QpResult r = solver.solve(qp.g, qp.d, qp.f, {});
        if (r.status != mpc::QpStatus::Infeasible || !r.has_farkas) continue;
        if (!mpc::farkas_proves_infeasible(qp, r.farkas)) continue;
        ++proven;
        BOOST_TEST(mpc::verify_infeasibility(qp, r.farkas).infeasible, control::name(k) << " at " << x.transpose());
        proofs.push_back(r.farkas);
      }
    BOOST_TEST(proven > 5, control::name(k) << ": " << proven << " infeasible QPs proven in floating point");
    const Polytope& K_H = f.sets[control::model_of(k)].sets.K_H;
    const Eigen::MatrixXd V = K_H.vertices_double();
    for (const mpc::Farkas& c : proofs)
      for (Eigen::Index i = 0; i < V.rows(); ++i) {
        const Eigen::VectorXd x = 0.9 * V.row(i).transpose();  // strictly inside K_H: feasible
        BOOST_TEST(!mpc::farkas_proves_infeasible(P.make_qp(x), c));
      }
  }
}

BOOST_AUTO_TEST_SUITE_END()

BOOST_AUTO_TEST_SUITE(metrics)

BOOST_AUTO_TEST_CASE(a_box_of_feasible_points_has_the_closed_form_areas) {
  // Feasible exactly on [−1, 1] × [−1/2, 1/2] inside X = [−5, 5] × [−2, 2], δ = 1/4: the hull
  // is that box (area 2); (M22) box ⊕ B(δ) has area wh + w·2δ + h·2δ + area(B(δ)) (B(δ) has
  // width and height 2δ: its vertices at angles 0, π/2, π, 3π/2 are exact doubles).
  const Polytope X = Polytope::box(q2(-5, -2), q2(5, 2));
  const Polytope inner = Polytope::box(q2(-1, Rational(-1, 2)), q2(1, Rational(1, 2)));
  const eval::Grid g = eval::make_grid(X, Rational(1, 4));
  auto in = [&](const QVector& x) { return inner.contains(x); };
  const eval::SweepResult r =
      planted_sweep(g, {ControllerKind::Lqr, ControllerKind::RmpcL1}, {in, in}, [](const QVector&) { return 1.0; });
  Problem p = reference().p;
  const eval::Metrics m = eval::compute_metrics(r, g, synthetic_sets(X, inner), p);
  const eval::ControllerMetrics& c = m.controllers[0];
  BOOST_TEST(c.n_feasible == 9 * 5);
  BOOST_TEST((c.hull == inner));
  const double d = 0.25;
  BOOST_TEST(c.area == 2 + 2 * 2 * d + 1 * 2 * d + regular_polygon_area(d, 32), boost::test_tools::tolerance(1e-12));
  BOOST_TEST(m.area_X == 40.0);
  BOOST_TEST(*m.controllers[1].area_K_H == 2.0);
  BOOST_TEST(*c.area_pct_of_rmpc_l1 == 100 * c.area / 2, boost::test_tools::tolerance(1e-12));
}

BOOST_AUTO_TEST_CASE(a_single_point_and_collinear_points) {
  const Polytope X = Polytope::box(q2(-5, -2), q2(5, 2));
  const eval::Grid g = eval::make_grid(X, Rational(1, 2));
  auto origin = [](const QVector& x) { return x(0) == 0 && x(1) == 0; };
  auto segment = [](const QVector& x) { return x(1) == 1 && x(0) >= -2 && x(0) <= 1; };  // length 3
  const eval::SweepResult r = planted_sweep(g, {ControllerKind::Lqr, ControllerKind::Mpc, ControllerKind::RmpcL1},
                                            {origin, segment, origin}, [](const QVector&) { return 1.0; });
  const eval::Metrics m = eval::compute_metrics(r, g, synthetic_sets(X, X), reference().p);
  BOOST_TEST(m.controllers[0].hull.affine_dim() == 0);
  BOOST_TEST(m.controllers[0].area == regular_polygon_area(0.5, 32), boost::test_tools::tolerance(1e-12));
  BOOST_TEST(m.controllers[1].hull.affine_dim() == 1);
  BOOST_TEST(m.controllers[1].area == 3 * 2 * 0.5 + regular_polygon_area(0.5, 32), boost::test_tools::tolerance(1e-12));
}

BOOST_AUTO_TEST_CASE(the_lattice_hull_equals_the_general_exact_hull_on_a_disc) {
  const Polytope X = Polytope::box(q2(-5, -2), q2(5, 2));
  const eval::Grid g = eval::make_grid(X, Rational(1, 10));
  std::vector<std::int64_t> ids;
  for (Eigen::Index i = 0; i < g.size(); ++i) {
    const QVector x = g.exact_point(i);
    if ((x(0) - 1) * (x(0) - 1) + x(1) * x(1) <= Rational(3, 2)) ids.push_back(i);
  }
  QMatrix all(static_cast<Eigen::Index>(ids.size()), 2);
  for (std::size_t k = 0; k < ids.size(); ++k) all.row(static_cast<Eigen::Index>(k)) = g.exact_point(ids[k]).transpose();
  const Polytope h = eval::hull_of_points(g, ids);
  BOOST_TEST((h == Polytope::from_vertices(all)));
  BOOST_TEST(to_double(h.volume()) < std::numbers::pi * 1.5);  // inside the disc
  BOOST_TEST(to_double(h.volume()) > 0.9 * std::numbers::pi * 1.5);
}

BOOST_AUTO_TEST_CASE(sublevel_sets_and_subset_relations_both_ways) {
  // Cost ‖x‖²; RMPC-L1 feasible on x1 <= 1/2, LQR on |x1| <= 1/4, MPC on x1 >= 0. V(ζ) is the
  // lattice disc of radius √ζ cut to the feasible part: LQR's is a subset of RMPC-L1's (and
  // not a superset), MPC's neither.
  const Polytope X = Polytope::box(q2(-5, -2), q2(5, 2));
  const eval::Grid g = eval::make_grid(X, Rational(1, 4));
  auto half = [](const QVector& x) { return x(0) <= Rational(1, 2); };
  auto strip = [](const QVector& x) { return abs(x(0)) <= Rational(1, 4); };
  auto right = [](const QVector& x) { return x(0) >= 0; };
  auto cost = [](const QVector& x) { return to_double(x(0) * x(0) + x(1) * x(1)); };
  const eval::SweepResult r =
      planted_sweep(g, {ControllerKind::Lqr, ControllerKind::Mpc, ControllerKind::RmpcL1}, {strip, right, half}, cost);
  Problem p = reference().p;
  p.sublevels = {Rational(2), Rational(9, 2)};
  const eval::Metrics m = eval::compute_metrics(r, g, synthetic_sets(X, X), p);
  BOOST_REQUIRE(m.sublevel.size() == 2);
  BOOST_TEST(m.sublevel[0].first == "2");
  BOOST_TEST(m.sublevel[1].first == "4.5");
  for (const auto& [zeta, row] : m.sublevel) {
    BOOST_TEST_CONTEXT("zeta " << zeta) {
      BOOST_TEST(row[0].subset_of_rmpc_l1.value());
      BOOST_TEST(!row[0].superset_of_rmpc_l1.value());
      BOOST_TEST(!row[1].subset_of_rmpc_l1.value());
      BOOST_TEST(!row[1].superset_of_rmpc_l1.value());
      BOOST_TEST(row[2].subset_of_rmpc_l1.value());
      BOOST_TEST(row[2].superset_of_rmpc_l1.value());
      BOOST_TEST(*row[2].pct == 100.0);
      BOOST_TEST(*row[0].pct < 100.0);
    }
  }
  // Without RMPC-L1 in the sweep there is nothing to compare with: not false, but not computed.
  const eval::SweepResult no_ref = planted_sweep(g, {ControllerKind::Lqr, ControllerKind::Mpc}, {strip, right}, cost);
  for (const auto& [zeta, row] : eval::compute_metrics(no_ref, g, synthetic_sets(X, X), p).sublevel)
    for (const eval::SublevelMetrics& s : row) {
      BOOST_TEST(!s.subset_of_rmpc_l1.has_value(), "zeta " << zeta);
      BOOST_TEST(!s.superset_of_rmpc_l1.has_value(), "zeta " << zeta);
      BOOST_TEST(!s.pct.has_value(), "zeta " << zeta);
    }
  // ζ = 2: RMPC-L1's points with x1² + x2² <= 2 and x1 <= 1/2; the disc of radius √2 cut at
  // x1 = 1/2 keeps 72% of its area; the lattice hull lies inside that.
  const eval::SublevelMetrics& s = m.sublevel[0].second[2];
  BOOST_TEST(s.area < 0.73 * std::numbers::pi * 2);
  BOOST_TEST(s.area > 0.55 * std::numbers::pi * 2);
}

BOOST_AUTO_TEST_CASE(validation_lists_the_planted_exceptions) {
  // K_H = [−1, 1]²; RMPC feasible on [−1, 1] × [−1, 5/4]: the points with x2 = 5/4 are
  // feasible outside K_H; the point (1, 1) is made infeasible inside K_H.
  const Polytope X = Polytope::box(q2(-5, -2), q2(5, 2));
  const Polytope K_H = Polytope::box(q2(-1, -1), q2(1, 1));
  const eval::Grid g = eval::make_grid(X, Rational(1, 4));
  auto f = [](const QVector& x) {
    return abs(x(0)) <= 1 && x(1) >= -1 && x(1) <= Rational(5, 4) && !(x(0) == 1 && x(1) == 1);
  };
  const eval::SweepResult r = planted_sweep(g, {ControllerKind::Rmpc}, {f}, [](const QVector&) { return 1.0; });
  const eval::Metrics m = eval::compute_metrics(r, g, synthetic_sets(X, K_H), reference().p);
  BOOST_REQUIRE(m.validation.size() == 1);
  BOOST_TEST(m.validation[0].feasible_outside_K_H.size() == 9u);
  for (std::int64_t id : m.validation[0].feasible_outside_K_H) BOOST_TEST((g.exact_point(id)(1) == Rational(5, 4)));
  BOOST_REQUIRE(m.validation[0].in_K_H_infeasible.size() == 1u);
  BOOST_TEST((g.exact_point(m.validation[0].in_K_H_infeasible[0]) == q2(1, 1)));
  BOOST_TEST(m.validation[0].in_K_H_infeasible_on_boundary == 1);  // (1, 1) is a corner of K_H
  BOOST_TEST(m.validation[0].n_in_K_H == 81);
}

BOOST_AUTO_TEST_CASE(zeta_keys_are_the_decimals) {
  BOOST_TEST(eval::zeta_key(Rational(10)) == "10");
  BOOST_TEST(eval::zeta_key(Rational(25, 2)) == "12.5");
  BOOST_TEST(eval::zeta_key(Rational(1, 3)) == "1/3");
  BOOST_TEST(eval::zeta_key(Rational(3, 400)) == "0.0075");
  BOOST_TEST(eval::zeta_key(Rational(-7, 4)) == "-1.75");
  BOOST_TEST(eval::zeta_key(Rational(1, 1024)) == "0.0009765625");
  BOOST_TEST(eval::zeta_key(Rational(60)) == "60");
}

BOOST_AUTO_TEST_SUITE_END()

BOOST_AUTO_TEST_SUITE(sweeps)

namespace {
std::string points_text(const eval::SweepResult& r) { return io::sweep_points_json(r, "test"); }
}  // namespace

BOOST_AUTO_TEST_CASE(threads_shards_and_the_exact_paths_give_the_same_outcomes) {
  const Fixture& f = reference();
  control::ControllerOptions fast;
  fast.record = sim::RecordLevel::Summary;
  fast.exact_margins = false;
  const control::ControllerSuite suite(f.d, f.sets, fast);
  const eval::Grid g = eval::make_grid(f.d.rmpc.X, Rational(1, 2));
  eval::SweepOptions one;
  one.threads = 1;
  const eval::SweepResult a = eval::run_sweep(suite, g, one);
  eval::SweepOptions two;
  two.threads = 2;
  const std::string ref = points_text(a);
  const eval::SweepResult b = eval::run_sweep(suite, g, two);
  BOOST_TEST(points_text(b) == ref);
#ifdef _OPENMP
  BOOST_TEST(b.threads_used == 2);  // the two-thread run really ran in two threads
#endif
  std::vector<eval::SweepResult> parts;
  for (int s : {2, 0, 1}) {
    eval::SweepOptions o;
    o.shard = {s, 3};
    parts.push_back(eval::run_sweep(suite, g, o));
  }
  BOOST_TEST(points_text(eval::merge_shards(parts)) == ref);
  // Every membership exact and every infeasibility by the exact LP: the same verdicts.
  control::ControllerOptions exact;
  exact.record = sim::RecordLevel::Summary;
  exact.fast_infeasibility_proofs = false;
  const control::ControllerSuite exact_suite(f.d, f.sets, exact);
  BOOST_TEST(points_text(eval::run_sweep(exact_suite, g, one)) == ref);
  // The sweep is not trivial: some points are feasible, some not, for every MPC controller.
  for (const eval::ControllerSweep& c : a.controllers) {
    int feasible = 0;
    for (const eval::PointOutcome& o : c.points) feasible += o.feasible;
    BOOST_TEST(feasible > 0);
    BOOST_TEST(feasible < static_cast<int>(c.points.size()));
  }
  // Read back: the partial-result JSON round-trips exactly.
  std::string fp;
  BOOST_TEST(points_text(io::sweep_from_json(ref, "mem", &fp)) == ref);
  BOOST_TEST(fp == "test");
}

BOOST_AUTO_TEST_CASE(merge_refuses_parts_that_do_not_fit) {
  const Fixture& f = reference();
  control::ControllerOptions fast;
  fast.record = sim::RecordLevel::Summary;
  fast.exact_margins = false;
  const control::ControllerSuite suite(f.d, f.sets, fast);
  const eval::Grid g = eval::make_grid(f.d.rmpc.X, Rational(1));
  std::vector<eval::SweepResult> parts;
  for (int s = 0; s < 3; ++s) {
    eval::SweepOptions o;
    o.shard = {s, 3};
    o.controllers = {ControllerKind::Lqr};
    parts.push_back(eval::run_sweep(suite, g, o));
  }
  BOOST_CHECK_THROW(eval::merge_shards({parts[0], parts[1]}), std::invalid_argument);             // one missing
  BOOST_CHECK_THROW(eval::merge_shards({parts[0], parts[1], parts[1]}), std::invalid_argument);  // one twice
  std::vector<eval::SweepResult> other = parts;
  other[2].grid_step = Rational(1, 2);
  BOOST_CHECK_THROW(eval::merge_shards(other), std::invalid_argument);
  BOOST_CHECK_NO_THROW(eval::merge_shards(parts));
}

BOOST_AUTO_TEST_CASE(corrupt_partial_results_name_the_key) {
  const std::string good =
      R"({"format":"tubecert-sweep-points/1","problem_fingerprint":"x","grid_step":"1/2","n_grid":3,)"
      R"("shard":{"index":1,"count":1},"n_points":3,"qp_count":0,"controllers":[]})";
  std::string fp;
  BOOST_CHECK_NO_THROW(io::sweep_from_json(good, "f.json", &fp));
  auto key_of = [](const std::string& text) {
    std::string fp2;
    try {
      io::sweep_from_json(text, "f.json", &fp2);
    } catch (const InputError& e) {
      return e.key();
    }
    return std::string("no error");
  };
  BOOST_TEST(key_of("{") == "");
  BOOST_TEST(key_of(R"({"format":"other"})") == "format");
  std::string t = good;
  t.replace(t.find("\"n_points\":3"), 12, "\"n_points\":2");
  BOOST_TEST(key_of(t) == "n_points");
  t = good;
  t.replace(t.find("\"1/2\""), 5, "\"-1\"");
  BOOST_TEST(key_of(t) == "grid_step");
  t = good;
  t.replace(t.find("[]"), 2, R"([{"name":"PID"}])");
  BOOST_TEST(key_of(t) == "controllers[0].name");
  t = good;
  t.replace(t.find("\"n_grid\":3"), 10, "\"n_grid\":1000000000000000000");
  BOOST_TEST(key_of(t) == "n_grid");  // refused before anything is allocated
}

BOOST_AUTO_TEST_SUITE_END()

BOOST_AUTO_TEST_CASE(metrics_geometry_in_three_dimensions) {
  // The hull of the lattice points of a sub-box is that box, exactly.
  QVector lo(3), hi(3);
  lo << -2, -1, -1;
  hi << 2, 1, 1;
  const Polytope X = Polytope::box(lo, hi);
  const eval::Grid g = eval::make_grid(X, Rational(1, 2));
  BOOST_REQUIRE(g.size() == 9 * 5 * 5);
  std::vector<std::int64_t> ids;
  for (std::int64_t i = 0; i < g.size(); ++i) {
    const QVector y = g.exact_point(i);
    if (abs(Rational(y(0))) <= 1 && y(1) >= 0 && y(1) <= Rational(1, 2) && abs(Rational(y(2))) <= Rational(1, 2))
      ids.push_back(i);
  }
  QVector blo(3), bhi(3);
  blo << -1, 0, Rational(-1, 2);
  bhi << 1, Rational(1, 2), Rational(1, 2);
  const Polytope hull = eval::hull_of_points(g, ids);
  BOOST_TEST((hull == Polytope::box(blo, bhi)));
  // B(δ) in R^3: inscribed in the Euclidean ball (every vertex, exactly), containing the
  // cross-polytope, with a volume between the octahedron's 4δ³/3 and the ball's 4πδ³/3.
  const Rational delta(1, 4);
  const Polytope B = eval::ball_polytope(delta, 3, 32);
  for (Eigen::Index j = 0; j < B.num_vertices(); ++j) BOOST_TEST((B.vertices().row(j).squaredNorm() <= delta * delta));
  BOOST_TEST(B.num_vertices() == 6 + 8);
  const double d3 = std::pow(to_double(delta), 3);
  BOOST_TEST(to_double(B.volume()) > 4.0 / 3 * d3);
  BOOST_TEST(to_double(B.volume()) < 4.0 / 3 * std::numbers::pi * d3);
  // (M22) in 3-D: the hull grown by B(δ), cut by X; here the grown box stays inside X, so the
  // volume is that of the box ⊕ B(δ).
  const Polytope K = eval::controllable_set_approximation(hull, delta, 32, X);
  BOOST_TEST(K.contains(hull));
  BOOST_TEST(X.contains(K));
  BOOST_TEST((K.volume() == hull.minkowski_sum(B).volume()));
  BOOST_TEST((K.volume() > hull.volume()));
}

BOOST_AUTO_TEST_CASE(a_progress_callback_that_throws_stops_the_sweep_with_its_exception) {
  // The exception leaves run_sweep (on 1 and on 2 threads) instead of ending the process inside
  // the parallel region.
  const Fixture& f = reference();
  control::ControllerOptions fast;
  fast.record = sim::RecordLevel::Summary;
  fast.exact_margins = false;
  const control::ControllerSuite suite(f.d, f.sets, fast);
  const eval::Grid g = eval::make_grid(f.d.rmpc.X, Rational(1, 2));
  for (int threads : {1, 2}) {
    eval::SweepOptions o;
    o.threads = threads;
    o.controllers = {ControllerKind::Rmpc};
    int calls = 0;
    o.progress = [&calls](std::int64_t, std::int64_t) {
      ++calls;
      throw std::runtime_error("stop here");
    };
    BOOST_CHECK_EXCEPTION(eval::run_sweep(suite, g, o), std::runtime_error,
                          [](const std::runtime_error& e) { return std::string(e.what()) == "stop here"; });
    BOOST_TEST(calls >= 1);
  }
}
