// certify::certify and the pass rule (include/tubecert/certify/certify.h, eval/checks.h): the rule
// on planted lines, a planted failure (a given W_ℓ1 too small for the (M21b) experiment), --strict
// on the reference's findings, the trajectory lines against runs made here, the stage order, and
// the CLI printing exactly the library's lines.
#include <boost/test/unit_test.hpp>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>

#include "cli_run.h"
#include "tubecert/certify/certify.h"
#include "tubecert/control/controllers.h"
#include "tubecert/io/problem_file.h"
#include "tubecert/limits.h"

namespace tc = tubecert;
using tc::eval::CheckLine;

namespace {

const std::string kReference = std::string(TUBECERT_SOURCE_DIR) + "/examples/reference.yaml";

// certify without the slow parts unless asked.
tc::certify::Options quick() {
  tc::certify::Options o;
  o.adversarial = false;
  o.sweep = false;
  return o;
}

const CheckLine* find_line(const std::vector<CheckLine>& lines, const std::string& prefix) {
  for (const CheckLine& c : lines)
    if (c.name.rfind(prefix, 0) == 0) return &c;
  return nullptr;
}

}  // namespace

BOOST_AUTO_TEST_SUITE(pass_rule)

BOOST_AUTO_TEST_CASE(a_failing_check_fails_a_failing_finding_only_when_strict) {
  const CheckLine ok{"a", true, false, ""}, finding{"b", false, true, ""}, fail{"c", false, false, ""},
      ok_finding{"d", true, true, ""};
  BOOST_TEST(tc::eval::passes({}, true));
  BOOST_TEST(tc::eval::passes({ok, ok_finding}, true));
  BOOST_TEST(tc::eval::passes({ok, finding}, false));
  BOOST_TEST(!tc::eval::passes({ok, finding}, true));
  BOOST_TEST(!tc::eval::passes({ok, fail}, false));
  BOOST_TEST(!tc::eval::passes({fail, finding}, false));
  const std::vector<CheckLine> all{ok, finding, fail, ok_finding, fail};
  BOOST_TEST(tc::eval::count_failed(all) == 2u);
  BOOST_TEST(tc::eval::count_findings(all) == 1u);
}

BOOST_AUTO_TEST_SUITE_END()

BOOST_AUTO_TEST_SUITE(pipeline)

BOOST_AUTO_TEST_CASE(the_reference_passes_and_its_findings_fail_it_when_strict) {
  const tc::Problem p = tc::io::load_problem(kReference);
  tc::certify::Options o = quick();
  const tc::certify::Report r = tc::certify::certify(p, o);
  BOOST_TEST(r.passed());
  BOOST_TEST(tc::eval::count_failed(r.checks) == 0u);
  // The random estimator's E_u box pokes out of the experiment's E_u on the reference (a finding):
  // the same lines with strict fail.
  BOOST_REQUIRE(tc::eval::count_findings(r.checks) > 0u);
  o.strict = true;
  const tc::certify::Report s = tc::certify::certify(p, o);
  BOOST_TEST(!s.passed());
  BOOST_TEST(s.checks.size() == r.checks.size());
  // Stage order: the premises first, then the sets, the disturbance sets, proofs-check.
  BOOST_REQUIRE(r.checks.size() > 3u);
  BOOST_TEST(r.checks[0].name.rfind("bounds: lambda_theta", 0) == 0);
  BOOST_TEST(r.checks[1].name.rfind("bounds: Assumption A2", 0) == 0);
  BOOST_TEST(r.checks[2].name.rfind("sets rmpc: ", 0) == 0);
  BOOST_TEST(r.checks.back().name.rfind("proofs-check: ", 0) == 0);
  // No sweep asked: none ran and no sweep line exists.
  BOOST_TEST(!r.sweep.has_value());
  BOOST_TEST(find_line(r.checks, "sweep ") == nullptr);
}

BOOST_AUTO_TEST_CASE(a_given_W_l1_too_small_for_the_experiment_fails) {
  tc::Problem p = tc::io::load_problem(kReference);
  // W_ℓ1 = [-0.1, 0.1]²: the experiment's errors reach 0.3118 (the reference's computed W_ℓ1).
  const tc::QVector lo = tc::QVector::Constant(2, tc::Rational(-1, 10)), hi = tc::QVector::Constant(2, tc::Rational(1, 10));
  p.W_l1_given = tc::HalfspaceSet::from_box(lo, hi);
  const tc::certify::Report r = tc::certify::certify(p, quick());
  const CheckLine* c = find_line(r.checks, "W_l1 (given) contains the (M21b) experiment's errors");
  BOOST_REQUIRE(c != nullptr);
  BOOST_TEST(!c->holds);
  BOOST_TEST(!c->finding_only);
  BOOST_TEST(!r.passed());
  BOOST_TEST(tc::eval::count_failed(r.checks) >= 1u);
}

BOOST_AUTO_TEST_CASE(trajectory_lines_are_the_runs_certificates) {
  const tc::Problem p = tc::io::load_problem(kReference);
  tc::certify::Options o = quick();
  o.trajectories = true;
  const tc::certify::Report r = tc::certify::certify(p, o);
  // Every controller that can run on the reference ran: all seven.
  BOOST_TEST(r.trajectories.size() == tc::control::kAllControllers.size());
  // The runs made here with the library's own suite give the same verdicts.
  const tc::design::Design d = tc::design::make_design(p);
  const auto sets = tc::design::compute_tube_sets_all(d);
  const tc::control::ControllerSuite suite(d, sets);
  const Eigen::VectorXd x0 = tc::eval::start_inside(tc::design::to_polytope(p.X), *p.trajectory_x0);
  int lines = 0;
  for (tc::control::ControllerKind k : {tc::control::ControllerKind::Rmpc, tc::control::ControllerKind::RmpcL1}) {
    const CheckLine* c = find_line(r.checks, std::string("trajectory ") + tc::control::name(k) + " from");
    BOOST_REQUIRE(c != nullptr);
    const tc::sim::ClosedLoopRun run = suite.run(k, x0);
    BOOST_TEST(c->holds == run.all_certificates_hold());
    BOOST_TEST(run.all_certificates_hold());
    // Every certificate the run reports has a typed id, and the id finds it.
    for (const tc::sim::RunCertificate& rc : run.certificates) {
      bool typed = false;
      for (int i = 0; i <= static_cast<int>(tc::sim::RunCertificateId::X0inKH); ++i) {
        const auto id = static_cast<tc::sim::RunCertificateId>(i);
        if (rc.name == tc::sim::certificate_name(id)) typed = run.certificate(id) == &rc;
      }
      BOOST_TEST(typed, rc.name);
    }
    // The ℓ1 layer's estimate is recorded at every step of RMPC-L1 (n + 1 entries), and not for RMPC.
    for (const tc::sim::StepRecord& s : run.steps)
      BOOST_TEST(s.rho_hat.size() == (k == tc::control::ControllerKind::RmpcL1 ? p.n() + 1 : 0));
    ++lines;
  }
  BOOST_TEST(lines == 2);
}

BOOST_AUTO_TEST_CASE(the_cli_prints_the_librarys_lines) {
  const tc::Problem p = tc::io::load_problem(kReference);
  tc::certify::Options o = quick();
  o.adversarial = false;
  const tc::certify::Report r = tc::certify::certify(p, o);
  const tubecert_test::CliRun cli = tubecert_test::run_cli("certify " + kReference + " --no-adversarial --no-sweep --json");
  BOOST_TEST(cli.status == 0);
  const nlohmann::json j = nlohmann::json::parse(cli.out);
  BOOST_TEST(j["passed"].get<bool>() == r.passed());
  BOOST_REQUIRE(j["checks"].size() == r.checks.size());
  for (std::size_t i = 0; i < r.checks.size(); ++i) {
    BOOST_TEST(j["checks"][i]["name"].get<std::string>() == r.checks[i].name);
    BOOST_TEST(j["checks"][i]["holds"].get<bool>() == r.checks[i].holds);
    BOOST_TEST(j["checks"][i]["finding_only"].get<bool>() == r.checks[i].finding_only);
    BOOST_TEST(j["checks"][i]["detail"].get<std::string>() == r.checks[i].detail);
  }
}

BOOST_AUTO_TEST_SUITE_END()

BOOST_AUTO_TEST_SUITE(budget)

// A budget passed in the options is in force for the call only: a spent one stops certify with
// a LimitError, and afterwards the process's own limits are what they were.
BOOST_AUTO_TEST_CASE(a_spent_budget_stops_certify_and_the_limits_before_come_back) {
  const tc::Problem p = tc::io::load_problem(kReference);
  tc::set_time_limit(0);
  tc::SizeLimits before;
  before.max_facets = 123456;
  tc::set_size_limits(before);
  tc::certify::Options o = quick();
  o.budget = tc::Budget{1e-9, tc::SizeLimits{}};  // spent by the first clock check
  BOOST_CHECK_THROW(tc::certify::certify(p, o), tc::LimitError);
  BOOST_TEST(!tc::time_limit_reached());
  BOOST_TEST(tc::size_limits().max_facets == 123456);
  // A size budget too small for the reference's sets stops it as well (its Z has more than 4 facets).
  o.budget = tc::Budget{0, tc::SizeLimits{4, 0, 0}};
  BOOST_CHECK_THROW(tc::certify::certify(p, o), tc::LimitError);
  BOOST_TEST(tc::size_limits().max_facets == 123456);
  // Without a budget the one in force applies: no limit on time, the 123456 facets, and it passes.
  o.budget.reset();
  BOOST_TEST(tc::certify::certify(p, o).passed());
  tc::set_size_limits(tc::SizeLimits{});
}

BOOST_AUTO_TEST_CASE(one_budget_scope_at_a_time_and_invalid_budgets_are_refused) {
  {
    const tc::BudgetScope outer(tc::Budget{});
    BOOST_CHECK_THROW(tc::BudgetScope(tc::Budget{}), std::logic_error);
  }
  BOOST_CHECK_NO_THROW(tc::BudgetScope(tc::Budget{}));  // the first one ended
  BOOST_CHECK_THROW((tc::Budget{std::nan(""), tc::SizeLimits{}}.validate()), std::invalid_argument);
  BOOST_CHECK_THROW((tc::Budget{0, tc::SizeLimits{-1, 0, 0}}.validate()), std::invalid_argument);
  BOOST_CHECK_NO_THROW((tc::Budget{-5, tc::SizeLimits{0, 0, 0}}.validate()));  // <= 0 and 0: no limits
}

BOOST_AUTO_TEST_SUITE_END()
