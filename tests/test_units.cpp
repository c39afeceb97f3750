// Issue 24, second probe, item 9: the verdicts do not depend on the units. The reference
// problem is written in other units (x, u, ξ scaled by s = 1e-6, 1e6, 1e-8; the files in
// tests/data/probe2/units_scaled_*.yaml say what was scaled) and swept on the grid scaled
// alike: every controller's number of feasible grid points and the validation verdicts are
// those of the reference. Before the QP tolerances were relative to the problem's unit
// (ControllerSuite::unit(), docs/controllers.md "Constraint back-off"), the 1e-6 problem gave
// MPC 2513 feasible points instead of 2309 (MPC-L1 2853 instead of 2606) on the 0.1 grid, and
// at 1e-8 (|U| < 1e-7, the absolute back-off) simulate, certify and sweep ended with
// "internal error: MPC problem: sets.v_lo = 5e-08 exceeds sets.v_hi = -5e-08".
#include <boost/test/unit_test.hpp>

#include <map>
#include <nlohmann/json.hpp>
#include <string>

#include "cli_run.h"
#include "tubecert/control/controllers.h"
#include "tubecert/design/design.h"
#include "tubecert/design/tube_sets.h"
#include "tubecert/io/problem_file.h"

using tubecert_test::run_cli;
using tubecert_test::run_shell;

namespace {

const std::string kSrc = TUBECERT_SOURCE_DIR;
const std::string kRef = kSrc + "/examples/reference.yaml";
std::string scaled(const std::string& s) { return kSrc + "/tests/data/probe2/units_scaled_" + s + ".yaml"; }

nlohmann::json sweep(const std::string& file, const std::string& step) {
  const tubecert_test::CliRun r = run_cli("sweep " + file + " --grid-step " + step + " --json");
  // Exit status 1: a failed run certificate. In the small units RMPC-L1's runs fail
  // e_u(k) ∈ E_u, an estimate of the ℓ1 layer, whose estimator is not unit-free (below).
  BOOST_REQUIRE_MESSAGE(r.status == 0 || r.status == 1, file << ": sweep exit status " << r.status << "\n"
                                                             << r.out.substr(0, 400));
  return nlohmann::json::parse(r.out);
}

// The controllers whose cost is unit-free: the ℓ1 estimator (M5) normalises its step by
// 1 + xᵀx, which is not (method.md §2.2), so the ℓ1 loops' trajectories, their costs and the
// estimated E_u depend on the units even in exact arithmetic. Their feasibility verdicts are
// compared; their sublevel counts and certificate failures are not.
bool cost_is_unit_free(const std::string& name) { return name == "LQR" || name == "MPC" || name == "RMPC"; }

void same_verdicts(const nlohmann::json& ref, const nlohmann::json& other, const std::string& what) {
  BOOST_TEST_CONTEXT(what) {
    BOOST_TEST(other["n_grid"] == ref["n_grid"]);
    BOOST_TEST(other["controllers"].size() == ref["controllers"].size());
    for (const auto& [name, c] : ref["controllers"].items()) {
      BOOST_REQUIRE(other["controllers"].contains(name));
      const nlohmann::json& o = other["controllers"][name];
      BOOST_TEST(o["n_feasible"] == c["n_feasible"], name << ": " << o["n_feasible"] << " vs " << c["n_feasible"]);
      BOOST_TEST(o["n_feasible_outer"] == c["n_feasible_outer"], name);
      BOOST_TEST(o["reference_outside_U"] == c["reference_outside_U"], name);
      if (name == "RMPC") BOOST_TEST(o["certificate_failures"] == c["certificate_failures"]);
    }
    BOOST_TEST(other["validation"] == ref["validation"], other["validation"].dump() << " vs " << ref["validation"].dump());
    // The sublevel sets (M23) at the levels ζ·s²: the counts of the unit-free costs.
    std::vector<nlohmann::json> ref_levels, other_levels;
    for (const auto& [z, l] : ref["sublevel"].items()) ref_levels.push_back(l);
    for (const auto& [z, l] : other["sublevel"].items()) other_levels.push_back(l);
    BOOST_REQUIRE(ref_levels.size() == other_levels.size());
    // The keys are the levels as text; sort both by value so that level i pairs with level i.
    auto by_value = [](const nlohmann::json& s) {
      std::map<double, nlohmann::json> m;
      for (const auto& [z, l] : s.items()) m.emplace(std::stod(z), l);
      return m;
    };
    const auto rl = by_value(ref["sublevel"]), ol = by_value(other["sublevel"]);
    auto oi = ol.begin();
    for (auto ri = rl.begin(); ri != rl.end(); ++ri, ++oi)
      for (const auto& [name, c] : ri->second.items())
        if (cost_is_unit_free(name))
          BOOST_TEST(oi->second[name]["n_points"] == c["n_points"],
                     name << " at level " << ri->first << ": " << oi->second[name]["n_points"] << " vs " << c["n_points"]);
  }
}

}  // namespace

BOOST_AUTO_TEST_CASE(the_sweep_verdicts_do_not_depend_on_the_units) {
  const nlohmann::json ref = sweep(kRef, "0.1");
  same_verdicts(ref, sweep(scaled("1e-6"), "1e-7"), "scaled by 1e-6");
  same_verdicts(ref, sweep(scaled("1e6"), "1e5"), "scaled by 1e6");
  same_verdicts(ref, sweep(scaled("1e-8"), "1e-9"), "scaled by 1e-8 (|U| < 1e-7)");
}

BOOST_AUTO_TEST_CASE(simulate_and_certify_run_with_an_input_set_narrower_than_the_old_back_off) {
  const tubecert_test::CliRun sim = run_shell(std::string(TUBECERT_CLI) + " simulate " + scaled("1e-8") + " 2>&1");
  BOOST_TEST(sim.status == 0, sim.out.substr(0, 400));
  BOOST_TEST(sim.out.find("internal error") == std::string::npos, sim.out.substr(0, 400));
  // certify may fail a check here (the ℓ1 layer's estimates E_u and the bounds depend on the
  // units by the method itself), but it must end with its report, not with an internal error.
  const tubecert_test::CliRun cert = run_shell(std::string(TUBECERT_CLI) + " certify " + scaled("1e-8") + " 2>&1");
  BOOST_TEST((cert.status == 0 || cert.status == 1), "exit status " << cert.status);
  BOOST_TEST(cert.out.find("internal error") == std::string::npos, cert.out.substr(0, 400));
  BOOST_TEST(cert.out.find("certify ") != std::string::npos);
}

BOOST_AUTO_TEST_CASE(the_interior_point_backends_give_the_reference_verdicts_in_other_units) {
  // Before, the sparse backend's (and Ipopt's) absolute tolerances made MPC and MPC-L1
  // infeasible from x0 in the units scaled by 1e6; they now solve the QP in the unit.
  auto verdicts = [](const std::string& file) {
    const tubecert_test::CliRun r = run_cli("simulate " + file + " --backend sparse --json");
    BOOST_REQUIRE_MESSAGE(r.status == 0 || r.status == 1, file << ": exit status " << r.status);
    const nlohmann::json j = nlohmann::json::parse(r.out);
    std::map<std::string, std::pair<bool, bool>> v;
    for (const auto& [name, run] : j["controllers"].items())
      v[name] = {run["feasible"].get<bool>(), run["all_certificates_hold"].get<bool>()};
    return v;
  };
  const auto ref = verdicts(kRef);
  BOOST_TEST(ref.size() == 7u);
  for (const char* s : {"1e-6", "1e6", "1e-8"}) {
    const auto other = verdicts(scaled(s));
    for (const auto& [name, v] : ref) {
      BOOST_REQUIRE(other.count(name) == 1);
      BOOST_TEST(other.at(name).first == v.first, s << " " << name << " feasible");
      BOOST_TEST(other.at(name).second == v.second, s << " " << name << " certificates");
    }
  }
}

BOOST_AUTO_TEST_CASE(the_unit_is_a_power_of_four_between_an_eighth_and_a_half_of_the_size) {
  // s/8 < L <= s/2, s the largest |coordinate| of X's bounding box and of V: 1 for the
  // reference (s = 5) and every s in [2, 8), so their QPs are those of the absolute
  // tolerances, bit for bit.
  struct Case {
    std::string file;
    double unit;
  };
  for (const Case& c : {Case{kRef, 1.0}, Case{kSrc + "/examples/pendulum.yaml", 1.0}, Case{scaled("1e-6"), 0x1p-20}, Case{scaled("1e6"), 0x1p20},
                        Case{scaled("1e-8"), 0x1p-26}}) {
    const tubecert::Problem p = tubecert::io::load_problem(c.file);
    const tubecert::design::Design d = tubecert::design::make_design(p);
    const tubecert::control::ControllerSuite suite(d, tubecert::design::compute_tube_sets_all(d));
    BOOST_TEST(suite.unit() == c.unit, c.file << ": " << suite.unit());
  }
}
