// Closed-loop runs in three to six dimensions with Z kept as a zonotope (examples/three_state,
// double_integrator4, six_state): the RMPC QPs take Z in generator form, the trajectory
// certificates decide x ∈ Z exactly by Z's candidate-normal rows (double_integrator4: 112 and
// 440 rows, three_state: 110 556) or by LP (six_state: 27 983 088 rows would be needed).
// Runs from K̄_H must be feasible with every certificate holding (recursive feasibility,
// docs/method.md §3), and a tube that is too small must be caught by either engine.
#include <boost/test/unit_test.hpp>

#include "reference_fixture.h"
#include "test_polytope_util.h"
#include "tubecert/control/controllers.h"
#include "tubecert/design/tube_sets.h"
#include "tubecert/io/problem_file.h"

using namespace tubecert;
using control::ControllerKind;

namespace {

using Example = tubecert_test::ExampleFixture;
using tubecert_test::three_state;

Example load(const std::string& name) {
  // double_integrator4's RMPC-l1 tube cannot carry the plant input ((k_g K) Z and E_u need more
  // than U = [-0.5, 0.5]): these tests are about Z in generator form, so that example runs with
  // the tube covering v only (the plant input is tested in test_plant_input.cpp).
  design::DesignOptions o;
  o.plant_input_in_tube = name != "double_integrator4";
  return tubecert_test::load_example(name, o);
}

struct Case {
  const char* name;
  ZonotopeMembership::Method method;
};
const Case kCases[] = {{"three_state", ZonotopeMembership::Method::kRows},
                       {"double_integrator4", ZonotopeMembership::Method::kRows},
                       {"six_state", ZonotopeMembership::Method::kLp}};

using tubecert::test::sample_points;

void check_runs_from_K_bar_H(const Example& f, ZonotopeMembership::Method method) {
  for (const design::TubeSets& t : f.sets) {
    BOOST_TEST(!t.sets.explicit_sets);
    BOOST_REQUIRE(t.sets.Z_zonotope.has_value());
  }
  control::ControllerOptions opt;
  opt.record = sim::RecordLevel::Summary;
  const control::ControllerSuite suite(f.d, f.sets, opt);
  for (ControllerKind k : {ControllerKind::Rmpc, ControllerKind::RmpcL1}) {
    const mpc::MpcProblem* p = suite.problem(k);
    BOOST_REQUIRE(p);
    BOOST_TEST((p->tube_form() == mpc::TubeForm::Zonotope));
    BOOST_TEST(p->num_lambda() == f.sets[control::model_of(k)].sets.Z_zonotope->num_generators());
    BOOST_REQUIRE(suite.spec(k).tube.has_value());
    BOOST_REQUIRE(suite.spec(k).tube->Z_member != nullptr);
    BOOST_TEST((suite.spec(k).tube->Z_member->method() == method));
  }
  // From points of K̄_H ⊆ K_H every run is feasible and keeps its tube.
  for (ControllerKind k : {ControllerKind::Rmpc, ControllerKind::RmpcL1}) {
    const Polytope& K_bar_H = f.sets[control::model_of(k)].sets.K_bar.back();
    for (const Eigen::VectorXd& x0 : sample_points(K_bar_H, 4, 0.95, 5)) {
      const sim::ClosedLoopRun r = suite.run(k, x0);
      BOOST_TEST_CONTEXT(control::name(k) << " from " << x0.transpose()) {
        BOOST_TEST(r.completed);
        BOOST_TEST(r.feasible_outer);
        for (const sim::RunCertificate& c : r.certificates) {
          // W_ℓ1 comes from an experiment, so w(k) ∈ W_ℓ1 may fail for RMPC-L1 (a finding); for
          // RMPC, W is the (M21a) bound and must hold.
          if (c.name == sim::certificate_name(sim::RunCertificateId::WinW) && k == ControllerKind::RmpcL1) continue;
          BOOST_TEST(c.holds, c.name << " margin " << c.margin);
          BOOST_TEST(c.evaluations > 0);
        }
        const sim::RunCertificate* z0 = r.certificate(sim::RunCertificateId::Tube0);
        BOOST_REQUIRE(z0);
        BOOST_TEST(!z0->margin_exact);  // an estimate; the verdict is exact
      }
    }
  }
}

void check_shrunk_tube_is_caught(Example f) {


  // Z shrunk a thousandfold, in generator form: the QP uses it too, so the plans are admissible, but
  // the next state leaves the tube.
  f.sets.rmpc.sets.Z_zonotope = f.sets.rmpc.sets.Z_zonotope->scale(Rational(1, 1000));
  control::ControllerOptions opt;
  opt.record = sim::RecordLevel::Summary;
  const control::ControllerSuite suite(f.d, f.sets, opt);
  const Eigen::VectorXd x0 = sample_points(f.sets.rmpc.sets.K_bar.back(), 1, 0.9, 3).front();
  const sim::ClosedLoopRun r = suite.run(ControllerKind::Rmpc, x0);
  const sim::RunCertificate* claim = r.certificate(sim::RunCertificateId::TubeClaim);
  const sim::RunCertificate* w = r.certificate(sim::RunCertificateId::WinW);
  BOOST_REQUIRE(claim && w);
  BOOST_TEST(w->holds);
  BOOST_TEST(!claim->holds);
  BOOST_TEST(claim->margin < 0);
  BOOST_TEST(!r.all_certificates_hold());
}

}  // namespace

BOOST_AUTO_TEST_CASE(z_stays_a_zonotope_and_the_qp_takes_its_generators) {
  for (const Case& c : kCases)
    BOOST_TEST_CONTEXT(c.name) { check_runs_from_K_bar_H(std::string(c.name) == "three_state" ? three_state() : load(c.name), c.method); }
}

BOOST_AUTO_TEST_CASE(a_tube_smaller_than_the_rpi_set_is_caught_by_both_engines) {
  for (const Case& c : kCases)
    BOOST_TEST_CONTEXT(c.name) { check_shrunk_tube_is_caught(std::string(c.name) == "three_state" ? three_state() : load(c.name)); }
}
