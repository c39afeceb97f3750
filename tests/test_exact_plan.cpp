// The exact fallback of the tube controllers (control/exact_plan.h): boundary points of K_H get
// a verified rational plan, a point just outside K_H is refused with the exact reason, a run
// from a boundary point of K_H completes with every certificate, and a planted wrong set makes
// the plan's own verification fail.
#include <boost/test/unit_test.hpp>

#include <cmath>
#include <string>

#include "reference_fixture.h"
#include "tubecert/control/controllers.h"
#include "tubecert/control/exact_plan.h"

using namespace tubecert;
using tubecert_test::reference;

namespace {

// Points of K_H's boundary: its vertices and the midpoints of its edges (2-D), exactly.
std::vector<QVector> boundary_points(const Polytope& K) {
  std::vector<QVector> out;
  const QMatrix& V = K.vertices();
  for (Eigen::Index i = 0; i < V.rows(); ++i) {
    out.push_back(V.row(i).transpose());
    for (Eigen::Index j = i + 1; j < V.rows(); ++j) {
      const QVector m = (V.row(i).transpose() + V.row(j).transpose()) / Rational(2);
      // On the boundary iff some facet is tight at both ends.
      for (Eigen::Index r = 0; r < K.A().rows(); ++r)
        if (K.A().row(r).dot(V.row(i).transpose()) == K.b()(r) && K.A().row(r).dot(V.row(j).transpose()) == K.b()(r)) {
          out.push_back(m);
          break;
        }
    }
  }
  return out;
}

}  // namespace

BOOST_AUTO_TEST_CASE(boundary_points_of_K_H_get_a_verified_plan) {
  const auto& f = reference();
  for (const design::TubeSets& t : f.sets) {
    const control::ExactTubePlanner planner(t.sets, t.model.A, t.model.B, t.model.K, t.model.plant_input);
    const std::vector<QVector> pts = boundary_points(t.sets.K_H);
    BOOST_REQUIRE(pts.size() >= 20);
    for (const QVector& x : pts) {
      const control::ExactPlanOutcome o = planner.plan(x);
      BOOST_TEST_CONTEXT(t.model.key << " x = " << x.transpose()) {
        BOOST_TEST(o.in_K_H);
        BOOST_REQUIRE(o.plan.has_value());
        BOOST_TEST(planner.verify(x, *o.plan).empty());
        BOOST_TEST(o.plan->xbar.size() == t.sets.K_bar.size());
      }
    }
  }
}

// 1e-9 outside K_H along a facet normal: refused, with the exact reason; on the facet: planned.
BOOST_AUTO_TEST_CASE(a_point_just_outside_K_H_is_refused_exactly) {
  const auto& f = reference();
  const design::TubeSets& t = f.sets.rmpc_l1;
  const control::ExactTubePlanner planner(t.sets, t.model.A, t.model.B, t.model.K, t.model.plant_input);
  const Polytope& K = t.sets.K_H;
  int checked = 0;
  for (Eigen::Index r = 0; r < K.A().rows(); ++r) {
    // A point on facet r: the mean of the vertices tight there.
    QVector on = QVector::Zero(2);
    int tight = 0;
    for (Eigen::Index i = 0; i < K.vertices().rows(); ++i)
      if (K.A().row(r).dot(K.vertices().row(i).transpose()) == K.b()(r)) {
        on += K.vertices().row(i).transpose();
        ++tight;
      }
    if (tight < 2) continue;
    on /= Rational(tight);
    const QVector a = K.A().row(r).transpose();
    const QVector out = on + a * (Rational(1, 1000000000) / a.squaredNorm());
    BOOST_TEST(planner.plan(on).plan.has_value());
    const control::ExactPlanOutcome o = planner.plan(out);
    BOOST_TEST(!o.in_K_H);
    BOOST_TEST(!o.plan.has_value());
    BOOST_TEST(o.detail.find("x ∉ K_H (exact membership)") != std::string::npos);
    ++checked;
  }
  BOOST_TEST(checked >= 4);
}

// The closed loop reaches the fallback: from a vertex of K_H (as a double, nudged inside when
// the double lies outside) RMPC-L1 completes its run, every certificate holds, and the first
// step's plan is the exact one.
BOOST_AUTO_TEST_CASE(runs_from_the_boundary_of_K_H_use_the_exact_plan_and_hold) {
  const auto& f = reference();
  const control::ControllerSuite suite(f.d, f.sets);
  const Polytope& K = f.sets.rmpc_l1.sets.K_H;
  int exact_first_steps = 0;
  for (Eigen::Index i = 0; i < K.vertices().rows(); ++i) {
    Eigen::VectorXd x0 = to_double(QVector(K.vertices().row(i).transpose()));
    if (!K.contains(QVector(from_double(x0)))) x0 *= 1 - 1e-15;
    BOOST_REQUIRE(K.contains(QVector(from_double(x0))));
    const sim::ClosedLoopRun run = suite.run(control::ControllerKind::RmpcL1, x0);
    BOOST_TEST_CONTEXT("vertex " << i << " x0 = " << x0.transpose()) {
      BOOST_TEST(run.completed);
      BOOST_TEST(run.all_certificates_hold());
    }
    const std::unique_ptr<sim::OuterController> outer = suite.make_outer(control::ControllerKind::RmpcL1);
    const sim::OuterDecision d = outer->decide(x0);
    exact_first_steps += d.x0_star_exact.has_value();
  }
  // Most vertices of K_H are refused by the backed-off QP: the fallback must have been used.
  BOOST_TEST(exact_first_steps > 0);
  // With the fallback off the backed-off QP refuses those states.
  control::ControllerOptions off;
  off.exact_fallback = false;
  const control::ControllerSuite plain(f.d, f.sets, off);
  int refused = 0;
  for (Eigen::Index i = 0; i < K.vertices().rows(); ++i) {
    Eigen::VectorXd x0 = to_double(QVector(K.vertices().row(i).transpose()));
    if (!K.contains(QVector(from_double(x0)))) x0 *= 1 - 1e-15;
    refused += !plain.make_outer(control::ControllerKind::RmpcL1)->decide(x0).solved;
  }
  BOOST_TEST(refused == exact_first_steps);
}

// A planted wrong set: K̄_{H−1} replaced by a smaller one. The plan built from the true sets
// then fails the verification of a planner holding the wrong one (and the planner holding the
// wrong set finds no admissible input at the first stage).
BOOST_AUTO_TEST_CASE(a_planted_wrong_set_fails_the_verification) {
  const auto& f = reference();
  const design::TubeSets& t = f.sets.rmpc;
  const control::ExactTubePlanner good(t.sets, t.model.A, t.model.B, t.model.K, t.model.plant_input);
  SetBundle wrong = t.sets;
  wrong.Xf_bar = wrong.Xf_bar.linear_map(QMatrix(QMatrix::Identity(2, 2) * Rational(1, 2)));
  const control::ExactTubePlanner bad(wrong, t.model.A, t.model.B, t.model.K, t.model.plant_input);
  int failed = 0, planned = 0;
  for (const QVector& x : boundary_points(t.sets.K_H)) {
    const control::ExactPlanOutcome o = good.plan(x);
    BOOST_REQUIRE(o.plan.has_value());
    ++planned;
    const std::string why = bad.verify(x, *o.plan);
    failed += why == "x̄_H ∈ X̄f";
    // The filtered test of the planted set against its rows in rationals.
    BOOST_TEST((why == "x̄_H ∈ X̄f") == !wrong.Xf_bar.contains(o.plan->xbar.back()));
  }
  BOOST_TEST(failed > 0, failed << " of " << planned);
}

// The double overload decides x ∈ K_H by the certified filter of K_H's rows first, and verify()
// decides x̄_i ∈ X̄, x̄_H ∈ X̄f by the filter on the rationals' nearest doubles: the outcome must
// be the exact overload's at points clear of K_H's boundary, a few ulps from it on either side,
// and on it (K_H's vertices and edge midpoints as doubles), for both models.
BOOST_AUTO_TEST_CASE(the_filtered_decisions_are_the_exact_ones) {
  const auto& f = reference();
  int inside = 0, outside = 0;
  for (const design::TubeSets& t : f.sets) {
    const control::ExactTubePlanner planner(t.sets, t.model.A, t.model.B, t.model.K, t.model.plant_input);
    std::vector<Eigen::VectorXd> probes;
    const Eigen::VectorXd c = to_double(QVector(t.sets.K_H.vertices().colwise().sum().transpose() /
                                                Rational(static_cast<long>(t.sets.K_H.vertices().rows()))));
    for (const QVector& b : boundary_points(t.sets.K_H)) {
      const Eigen::VectorXd x = to_double(b);
      for (const double s : {0.5, 0.999, 1.0, 1.001, 1.5}) probes.push_back(c + (x - c) * s);
      for (int ulps = 1; ulps <= 2; ++ulps) {  // each coordinate moved ulps outwards and inwards
        Eigen::VectorXd up = x, down = x;
        for (Eigen::Index j = 0; j < x.size(); ++j)
          for (int k = 0; k < ulps; ++k) up(j) = std::nextafter(up(j), INFINITY), down(j) = std::nextafter(down(j), -INFINITY);
        probes.push_back(up), probes.push_back(down);
      }
    }
    for (const Eigen::VectorXd& x : probes) {
      const QVector q = from_double(x);
      const control::ExactPlanOutcome a = planner.plan(x), b = planner.plan(q);
      BOOST_TEST_CONTEXT(t.model.key << " x = " << x.transpose()) {
        BOOST_TEST(a.in_K_H == t.sets.K_H.contains(q));
        BOOST_TEST(a.in_K_H == b.in_K_H);
        BOOST_TEST(a.plan.has_value() == b.plan.has_value());
        BOOST_TEST(a.detail == b.detail);
        if (a.plan && b.plan) {
          BOOST_TEST(a.plan->applied == b.plan->applied);
          BOOST_TEST((a.plan->xbar0 == b.plan->xbar0));
          // What verify() accepted through the filter, in rationals.
          for (const QVector& xb : a.plan->xbar) BOOST_TEST(t.sets.X_bar.contains(xb));
          BOOST_TEST(t.sets.Xf_bar.contains(a.plan->xbar.back()));
        }
        (a.in_K_H ? inside : outside) += 1;
      }
    }
  }
  BOOST_TEST(inside > 50);
  BOOST_TEST(outside > 50);
}
