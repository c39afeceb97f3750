// `tubecert sets`: the command against the library, its JSON layout, the W sources, the
// figures and exports, and the exit statuses (0 holds, 1 finding, 2 bad input).
#include <boost/test/unit_test.hpp>

#include <cmath>

#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "cli_run.h"
#include "tubecert/eval/disturbance.h"
#include "tubecert/invariance/set_bundle.h"
#include "tubecert/io/problem_file.h"
#include "tubecert/lti/riccati.h"

using namespace tubecert;
namespace fs = std::filesystem;

namespace {

const std::string kSource = TUBECERT_SOURCE_DIR;
const std::string kReference = kSource + "/examples/reference.yaml";

using Run = tubecert_test::CliRun;
using tubecert_test::read_file;

Run run(const std::string& args) { return tubecert_test::run_cli(args); }

// The reference problem with extra lines under `disturbance:` (after r_max).
std::string reference_with(const std::string& extra, const std::string& name) {
  std::string text = read_file(kReference);
  const std::string key = "  r_max: 5";
  const auto pos = text.find(key);
  BOOST_REQUIRE(pos != std::string::npos);
  const auto eol = text.find('\n', pos);
  text.insert(eol + 1, extra);
  const fs::path dir = fs::temp_directory_path() / "tubecert_test_invariance_cli";
  fs::create_directories(dir);
  const fs::path f = dir / (name + ".yaml");
  std::ofstream(f) << text;
  return f.string();
}

}  // namespace

BOOST_AUTO_TEST_CASE(json_layout_and_agreement_with_the_library) {
  Run r = run("sets " + kReference + " --json --exact");
  BOOST_REQUIRE_EQUAL(r.status, 0);
  const nlohmann::json j = nlohmann::json::parse(r.out);
  BOOST_TEST(j.at("all_certificates_hold").get<bool>());
  const Problem p = io::load_problem(kReference);
  for (const char* key : {"rmpc", "rmpc_l1"}) {
    BOOST_TEST_CONTEXT(key) {
      const auto& m = j.at(key);
      for (const char* set : {"Z", "X_bar", "U_bar", "Xf_bar", "Xf_nominal", "K_H", "W"}) {
        BOOST_TEST(m.at(set).contains("A"));
        BOOST_TEST(m.at(set).contains("b"));
        BOOST_TEST(m.at(set).contains("vertices"));
        BOOST_TEST(m.at(set).contains("volume"));
        BOOST_TEST(m.at(set).at("exact").contains("volume"));
      }
      BOOST_TEST(m.at("K_bar").size() == static_cast<std::size_t>(p.H + 1));
      BOOST_TEST(m.at("mrpi").at("s").get<int>() >= 1);
      BOOST_TEST(m.at("mrpi").at("epsilon").get<double>() == to_double(p.mrpi_epsilon));
      BOOST_TEST(m.at("mrpi").at("alpha").get<double>() >= 0.0);
      BOOST_TEST(m.at("certificates").size() >= 9u + 2u * static_cast<std::size_t>(p.H));
      for (const auto& c : m.at("certificates")) {
        BOOST_TEST(c.at("holds").get<bool>(), c.at("name").get<std::string>());
        BOOST_TEST(c.contains("margin"));
      }
    }
  }
  BOOST_TEST(j["rmpc"]["W"]["source"].get<std::string>().find("(M21a)") != std::string::npos);
  BOOST_TEST(j["rmpc_l1"]["W"]["source"].get<std::string>().find("(M21b)") != std::string::npos);

  // The command computes what the library computes for the same model.
  SetModel m;
  m.A = p.A_m();
  m.B = p.b;
  Eigen::MatrixXd R(1, 1);
  R(0, 0) = to_double(p.R);
  // The design rounds the LQR gain to 27 significant bits (DesignOptions::gain_significant_bits).
  Eigen::MatrixXd K = lti::dlqr(to_double(m.A), to_double(QMatrix(p.b)), to_double(p.Q), R).K;
  for (Eigen::Index j = 0; j < K.size(); ++j) {
    int e = 0;
    std::frexp(K(0, j), &e);
    K(0, j) = std::ldexp(std::nearbyint(std::ldexp(K(0, j), 27 - e)), e - 27);
  }
  m.K = from_double(K);
  const eval::WBox wb = eval::compute_W(p);
  m.W = Polytope::box(wb.lo, wb.hi);
  m.X = Polytope::from_halfspaces(p.X.A, p.X.b);
  QVector lo(1), hi(1);
  lo(0) = p.V.lo;
  hi(0) = p.V.hi;
  m.U = Polytope::box(lo, hi);
  m.H = p.H;
  m.epsilon = p.mrpi_epsilon;
  SetBundleOptions opt;
  opt.certify = false;
  const SetBundle s = compute_set_bundle(m, opt);
  BOOST_TEST(j["rmpc"]["K_H"]["exact"]["volume"].get<std::string>() == to_exact_string(s.K_H.volume()));
  BOOST_TEST(j["rmpc"]["Z"]["exact"]["volume"].get<std::string>() == to_exact_string(s.Z.volume()));
  BOOST_TEST(j["rmpc"]["mrpi"]["s"].get<int>() == s.mrpi.s);
  BOOST_TEST(j["rmpc"]["mrpi"]["exact"]["alpha"].get<std::string>() == to_exact_string(s.mrpi.alpha));
  BOOST_TEST(j["rmpc"]["Xf_bar"]["num_vertices"].get<long>() == static_cast<long>(s.Xf_bar.num_vertices()));
}

BOOST_AUTO_TEST_CASE(text_report_svg_and_mpt3) {
  const fs::path dir = fs::temp_directory_path() / "tubecert_test_invariance_cli" / "svg";
  fs::remove_all(dir);
  Run r = run("sets " + kReference + " --svg " + dir.string() + " --mpt3");
  BOOST_REQUIRE_EQUAL(r.status, 0);
  BOOST_TEST(r.out.find("All certificates hold.") != std::string::npos);
  BOOST_TEST(r.out.find("mRPI (M20)") != std::string::npos);
  BOOST_TEST(r.out.find("rmpc_K_H = Polyhedron('H', [") != std::string::npos);
  BOOST_TEST(r.out.find("rmpc_l1_Z = Polyhedron('H', [") != std::string::npos);
  for (const char* f : {"sets_rmpc.svg", "sets_rmpc_l1.svg"}) {
    const std::string svg = read_file((dir / f).string());
    BOOST_TEST(svg.rfind("<svg", 0) == 0u, f);
    BOOST_TEST(svg.find("Legend") != std::string::npos);
    BOOST_TEST(svg.find("K_H") != std::string::npos);
    BOOST_TEST(svg.find("</svg>") != std::string::npos);
  }
}

BOOST_AUTO_TEST_CASE(given_W_is_used_and_reported) {
  const std::string f = reference_with("  W: {box: {lo: [-0.1, -0.1], hi: [0.1, 0.1]}}\n", "given_W");
  Run r = run("sets " + f + " --json");
  BOOST_REQUIRE_EQUAL(r.status, 0);
  const nlohmann::json j = nlohmann::json::parse(r.out);
  BOOST_TEST(j["rmpc"]["W"]["source"].get<std::string>().find("disturbance.W") != std::string::npos);
  BOOST_TEST(j["rmpc"]["W"]["volume"].get<double>() == 0.04, boost::test_tools::tolerance(1e-12));
  // The ℓ1 model still uses the experiment.
  BOOST_TEST(j["rmpc_l1"]["W"]["source"].get<std::string>().find("(M21b)") != std::string::npos);
}

BOOST_AUTO_TEST_CASE(a_tube_that_does_not_fit_is_a_finding) {
  // |w| <= 1.5 gives a Z wider than X in x2 (|x2| <= 2 needs Z within ±2 after A_K spreads it).
  const std::string f = reference_with("  W: {box: {lo: [-1.5, -1.5], hi: [1.5, 1.5]}}\n", "huge_W");
  BOOST_TEST(run("sets " + f).status == 1);
}

BOOST_AUTO_TEST_CASE(a_model_whose_tube_does_not_fit_does_not_hide_the_other) {
  // stabilised_km: the (M21a) W is flat and gets widened; the RMPC model's sets exist and are
  // certified, the RMPC-L1 model's tube does not fit: a finding (exit 1) with the numbers. It is
  // found before any set: (k_g K − k_mᵀ) W ⊕ E_u is already wider than U (its tube is also wider
  // than X, see the next check with the plant input left out).
  Run r = run("sets " + kSource + "/examples/stabilised_km.yaml --json");
  BOOST_TEST(r.status == 1);
  const nlohmann::json j = nlohmann::json::parse(r.out);
  BOOST_TEST(j["rmpc"]["all_certificates_hold"].get<bool>());
  BOOST_TEST(j["rmpc"].contains("K_H"));
  const std::string why = j["rmpc_l1"]["finding"];
  BOOST_TEST(why.find("is empty before any set is computed") != std::string::npos, why);
  BOOST_TEST(why.find("wider than U = [-3, 3]") != std::string::npos, why);
  BOOST_TEST(j["all_certificates_hold"] == false);
  Run off = run("--no-plant-input-tube sets " + kSource + "/examples/stabilised_km.yaml --json");
  BOOST_TEST(off.status == 1);
  const std::string why_off = nlohmann::json::parse(off.out)["rmpc_l1"]["finding"];
  BOOST_TEST(why_off.find("X ⊖ Z is empty") != std::string::npos, why_off);
  BOOST_TEST(why_off.find("h_Z(a) = ") != std::string::npos, why_off);
}

BOOST_AUTO_TEST_CASE(a_flat_W_given_in_the_file_is_bad_input) {  // never changed, unlike a computed one
  const std::string f = reference_with("  W_l1: {A: [[1, 0], [-1, 0], [0, 1], [0, -1]], b: [0.1, 0.1, 0, 0]}\n",
                                       "flat_W");
  BOOST_TEST(run("sets " + f).status == 2);
}
