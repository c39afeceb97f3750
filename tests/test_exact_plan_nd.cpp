// The exact fallback of the tube controllers with Z kept as a zonotope (n >= 3,
// control/exact_plan.h): x ∈ K_H = K̄_H ⊕ Z is decided by one exact representation
// x = x̄0 + c + G λ, which is also the plan's start. Boundary points of K_H (support points,
// known exactly: the sum of the support points of K̄_H and of Z in one direction) get a
// verified rational plan; the same points pushed 1e-9 outside are refused with the exact
// reason; a planted wrong set fails the plan's own verification; a planted wrong witness λ
// fails it too; and the closed loop reaches the fallback from such points and holds.
#include <boost/test/unit_test.hpp>

#include <random>
#include <string>

#include "tubecert/control/controllers.h"
#include "tubecert/control/exact_plan.h"
#include "tubecert/design/tube_sets.h"
#include "tubecert/geometry/lp.h"
#include "tubecert/io/problem_file.h"

using namespace tubecert;

namespace {

struct Example {
  design::Design d;
  design::ModelSets sets;
};

// double_integrator4 with X̄, Ū exact (its offsets need 73 bits), and the tube covering v only
// (its RMPC-l1 tube cannot carry the plant input; see test_closed_loop_nd.cpp).
const Example& exact_four_state() {
  static const Example f = [] {
    design::DesignOptions o;
    o.plant_input_in_tube = false;
    Example t{design::make_design(
                  io::load_problem(std::string(TUBECERT_SOURCE_DIR) + "/examples/double_integrator4.yaml"), o),
              {}};
    SetBundleOptions so;
    so.tightening_bit_budget = 4096;
    t.sets = design::compute_tube_sets(t.d, so);
    return t;
  }();
  return f;
}

// Directions with small integer entries (deterministic), none zero in every entry.
std::vector<QVector> directions(Eigen::Index n, int count) {
  std::mt19937 rng(7);
  std::uniform_int_distribution<int> pick(-3, 3);
  std::vector<QVector> out;
  while (static_cast<int>(out.size()) < count) {
    QVector a(n);
    for (Eigen::Index k = 0; k < n; ++k) a(k) = pick(rng);
    if (!a.isZero()) out.push_back(a);
  }
  return out;
}

// The support point of K_H = K̄_H ⊕ Z in direction a, exactly: aᵀx = h_{K̄_H}(a) + h_Z(a).
QVector support_point(const SetBundle& s, const QVector& a) {
  const Polytope& K = s.K_bar.back();
  const LpResult lp = lp_maximize(K.A(), K.b(), a);
  BOOST_REQUIRE(lp.optimal());
  return QVector(lp.x + s.Z_zonotope->support_point(a));
}

}  // namespace

BOOST_AUTO_TEST_CASE(boundary_points_of_K_H_get_a_verified_plan_with_Z_a_zonotope) {
  const Example& f = exact_four_state();
  for (const design::TubeSets& t : f.sets) {
    BOOST_REQUIRE(!t.sets.explicit_sets);
    BOOST_REQUIRE(t.sets.Z_zonotope.has_value());
    BOOST_REQUIRE(t.sets.tightening_round_bits == 0);  // exact X̄, Ū
    const control::ExactTubePlanner planner(t.sets, t.model.A, t.model.B, t.model.K, t.model.plant_input);
    int planned = 0;
    for (const QVector& a : directions(4, 12)) {
      const QVector x = support_point(t.sets, a);
      const control::ExactPlanOutcome o = planner.plan(x);
      BOOST_TEST_CONTEXT(t.model.key << " a = " << a.transpose()) {
        BOOST_TEST(o.in_K_H);
        BOOST_REQUIRE(o.plan.has_value());
        BOOST_TEST(planner.verify(x, *o.plan).empty());
        BOOST_TEST(o.plan->xbar.size() == t.sets.K_bar.size());
        BOOST_TEST(o.plan->z_weights.size() == t.sets.Z_zonotope->num_generators());
        // x̄0 on the boundary of K̄_H and x − x̄0 on the boundary of Z in direction a: the
        // support values add up, so both parts are support points.
        BOOST_TEST(a.dot(x) == a.dot(o.plan->xbar0) + t.sets.Z_zonotope->support(a));
        ++planned;
      }
    }
    BOOST_TEST(planned == 12);
  }
}

BOOST_AUTO_TEST_CASE(a_point_just_outside_K_H_is_refused_exactly_with_Z_a_zonotope) {
  const Example& f = exact_four_state();
  const design::TubeSets& t = f.sets.rmpc_l1;
  const control::ExactTubePlanner planner(t.sets, t.model.A, t.model.B, t.model.K, t.model.plant_input);
  for (const QVector& a : directions(4, 6)) {
    const QVector on = support_point(t.sets, a);
    const QVector out = on + a * (Rational(1, 1000000000) / a.squaredNorm());
    BOOST_TEST_CONTEXT("a = " << a.transpose()) {
      BOOST_TEST(planner.plan(on).plan.has_value());
      const control::ExactPlanOutcome o = planner.plan(out);
      BOOST_TEST(!o.in_K_H);
      BOOST_TEST(!o.plan.has_value());
      BOOST_TEST(o.detail.find("x ∉ K_H (exact") != std::string::npos, o.detail);
    }
  }
}

// Planted errors: X̄ halved (the plan of the true sets starts at a support point of K̄_H ⊆ X̄,
// which then fails "x̄_0 ∈ X̄" in a planner holding the wrong set, for most directions), and a
// witness λ with one weight moved (fails "x − x̄0 ∈ Z").
BOOST_AUTO_TEST_CASE(planted_wrong_sets_and_witnesses_fail_the_verification_with_Z_a_zonotope) {
  const Example& f = exact_four_state();
  const design::TubeSets& t = f.sets.rmpc;
  const control::ExactTubePlanner good(t.sets, t.model.A, t.model.B, t.model.K, t.model.plant_input);
  SetBundle wrong = t.sets;
  wrong.X_bar = wrong.X_bar.linear_map(QMatrix(QMatrix::Identity(4, 4) * Rational(1, 2)));
  const control::ExactTubePlanner bad(wrong, t.model.A, t.model.B, t.model.K, t.model.plant_input);
  int failed = 0, planned = 0;
  for (const QVector& a : directions(4, 12)) {
    const QVector x = support_point(t.sets, a);
    const control::ExactPlanOutcome o = good.plan(x);
    BOOST_REQUIRE(o.plan.has_value());
    ++planned;
    failed += bad.verify(x, *o.plan) == "x̄_0 ∈ X̄";
    control::ExactPlan moved = *o.plan;
    moved.z_weights(0) += Rational(1, 1000);
    BOOST_TEST(good.verify(x, moved) == "x − x̄0 ∈ Z");
    // Without the witness, verify searches one: the true plan passes, a moved x̄0 does not.
    control::ExactPlan bare = *o.plan;
    bare.z_weights.resize(0);
    BOOST_TEST(good.verify(x, bare).empty());
    bare.xbar0 -= a * Rational(1, 1000000);  // x − x̄0 moves outside Z along a
    bare.xbar[0] = bare.xbar0;
    BOOST_TEST(good.verify(x, bare) == "x − x̄0 ∈ Z");
  }
  BOOST_TEST(failed > 0, failed << " of " << planned);
}

namespace {

// three_state with X̄, Ū exact (3285 bits) and the plant input in the tube.
const Example& exact_three_state() {
  static const Example f = [] {
    Example t{design::make_design(io::load_problem(std::string(TUBECERT_SOURCE_DIR) + "/examples/three_state.yaml")),
              {}};
    SetBundleOptions so;
    so.tightening_bit_budget = 4096;
    t.sets = design::compute_tube_sets(t.d, so);
    return t;
  }();
  return f;
}

}  // namespace

// The closed loop: from support points of K_H (as doubles, nudged inside when the double lies
// outside) the backed-off QP fails at some of them, the exact plan takes over, and every run
// certificate holds; with the fallback off the QP refuses the same states.
BOOST_AUTO_TEST_CASE(runs_from_the_boundary_of_K_H_use_the_exact_plan_with_Z_a_zonotope) {
  const Example& f = exact_three_state();
  control::ControllerOptions opt;
  opt.record = sim::RecordLevel::Summary;
  const control::ControllerSuite suite(f.d, f.sets, opt);
  control::ControllerOptions off = opt;
  off.exact_fallback = false;
  const control::ControllerSuite plain(f.d, f.sets, off);
  for (const design::ModelId m : design::kModelIds) {
    const control::ControllerKind kind = control::tube_controller(m);
    const design::TubeSets& t = f.sets[m];
    const control::ExactTubePlanner planner(t.sets, t.model.A, t.model.B, t.model.K, t.model.plant_input);
    int exact_first = 0, refused = 0;
    for (const QVector& a : directions(3, 8)) {
      const QVector xq = support_point(t.sets, a);
      Eigen::VectorXd x0 = to_double(xq);
      // Inside K_H exactly: pull towards the centre of Z (inside K_H: K̄_H contains the origin).
      for (int tries = 0; !planner.plan(QVector(from_double(x0))).in_K_H && tries < 60; ++tries) x0 *= 1 - 1e-15;
      BOOST_REQUIRE(planner.plan(QVector(from_double(x0))).in_K_H);
      BOOST_TEST_CONTEXT(t.model.key << " a = " << a.transpose()) {
        const sim::ClosedLoopRun run = suite.run(kind, x0);
        BOOST_TEST(run.completed);
        BOOST_TEST(run.all_certificates_hold());
        for (const sim::RunCertificate& c : run.certificates)
          BOOST_TEST(c.holds, c.name << " margin " << c.margin << " at k = " << c.step << " (" << c.where << ")");
      }
      exact_first += suite.make_outer(kind)->decide(x0).x0_star_exact.has_value();
      refused += !plain.make_outer(kind)->decide(x0).solved;
    }
    BOOST_TEST_CONTEXT(t.model.key) {
      BOOST_TEST(exact_first > 0);
      BOOST_TEST(refused == exact_first);
    }
  }
}

// ZonotopeSumLp::represent, both of its paths (the crossover from a vertex in double, and the
// exact simplex where the crossover leaves the bounds): every representation it returns is
// checked exactly here (x = p + c + G λ, p ∈ K̄_H, ‖λ‖∞ <= 1), and it returns none exactly where
// the membership decision (a separate proof: a separating normal or the exact simplex) says
// outside. Points: support points of K_H, the same pushed out by 1e-9 and pulled in by 1/1000.
BOOST_AUTO_TEST_CASE(exact_representations_in_K_H_are_valid_and_exist_exactly_inside) {
  for (const Example* f : {&exact_four_state(), &exact_three_state()}) {
    for (const design::TubeSets& t : f->sets) {
      const Polytope& K = t.sets.K_bar.back();
      const Zonotope& Z = *t.sets.Z_zonotope;
      const geometry_detail::ZonotopeSumLp sum(K, Z);
      const Eigen::Index n = Z.dim();
      int inside = 0, outside = 0;
      for (const QVector& a : directions(n, 6)) {
        const QVector on = support_point(t.sets, a);
        for (const QVector& x : {on, QVector(on + a * (Rational(1, 1000000000) / a.squaredNorm())),
                                 QVector(on * Rational(999, 1000))}) {
          const std::optional<geometry_detail::ZonotopeSumLp::Representation> rep = sum.represent(x);
          const bool holds = sum.decide(x, false).holds;
          BOOST_TEST_CONTEXT(t.model.key << " n = " << n << " x = " << to_double(x).transpose()) {
            BOOST_TEST(rep.has_value() == holds);
            if (!rep) {
              ++outside;
              continue;
            }
            ++inside;
            BOOST_TEST(K.contains(rep->point));
            BOOST_TEST(rep->lambda.size() == Z.num_generators());
            BOOST_TEST(rep->lambda.cwiseAbs().maxCoeff() <= Rational(1));
            BOOST_TEST((rep->point + Z.centre() + Z.generators() * rep->lambda == x));
          }
        }
      }
      BOOST_TEST(inside == 12);
      BOOST_TEST(outside == 6);
    }
  }
}
