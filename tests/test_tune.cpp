// tubecert::tune (docs/tune.md) with known answers: the scalar problem whose λθ and γ0* are
// closed-form functions of ω (tests/data/tune_scalar.yaml), a planted box where only one corner
// meets the premises of the theory, the same result for any number of threads; and the pieces
// it stands on: the problem writer (a problem written and read back is the same problem) and
// the tune: section and --vary with their errors.
#include <boost/test/unit_test.hpp>

#include <cmath>
#include <filesystem>
#include <string>

#include "tubecert/adaptive/bounds.h"
#include "tubecert/io/problem_file.h"
#include "tubecert/io/problem_writer.h"
#include "tubecert/io/tune_section.h"
#include "tubecert/tune/report.h"
#include "tubecert/tune/tune.h"

using namespace tubecert;

namespace {

const std::string kSource = TUBECERT_SOURCE_DIR;
const std::string kScalar = kSource + "/tests/data/tune_scalar.yaml";

Rational q(long p, long d = 1) {
  Rational r(p, d);
  r.canonicalize();
  return r;
}

// The closed forms of tests/data/tune_scalar.yaml (A_m = 0, b = 1, c = 1, Lθ = Lξ = 0.1,
// X = [-2, 2], V = U = [-3, 3], R = I): H(z) = b/z, C(z) = ωz/(z − p), p = 1 − ω.
//   ‖G‖ = ‖H(1 − C)‖: the impulse response of (z − 1)/(z − p) is 1, (p − 1)p^(k−1) (k >= 1), so
//         ‖G‖ = |b||p|(1 + ω/(1 − |p|)): 2|b|(1 − ω) for ω <= 1, 2|b|(ω − 1)/(2 − ω) above;
//   ‖k_g H C‖ = ω/(1 − |p|) (k_g = 1/b): 1 for ω <= 1, ω/(2 − ω) above;
//   ‖x_in‖ = max |x0| = 2 (A_m = 0: the peak is at k = 0); ‖r‖ = 3;
//   P = R + I = 2 (A_m = 0), σ² = 0, λ_min(P) = 2, bᵀPb = 2: τ = 2(σ² + 1)bᵀPb/λ_min = 2;
//   ρ_max = 4(0.1² + 0.1²) = 0.08, a = (e^(τρ_max) − 1)/2;
//   c1 = λθ/(1 − λθ), c2 = (λξ + ‖r‖‖k_g H C‖ + ‖x_in‖)/(1 − λθ), γ0* = √(a(1 + 4c2²)/(1 − 4a c1²)) (n = 1).
struct ScalarClosedForm {
  double G, kgHC, lambda_theta, gamma0_star;
};
ScalarClosedForm scalar_closed_form(double omega) {
  const double b = 1, L_theta = 0.1, L_xi = 0.1, r = 3, x_in = 2;
  ScalarClosedForm f;
  f.G = omega <= 1 ? 2 * b * (1 - omega) : 2 * b * (omega - 1) / (2 - omega);
  f.kgHC = omega <= 1 ? 1 : omega / (2 - omega);
  f.lambda_theta = f.G * L_theta;
  const double a = 0.5 * std::expm1(2 * 0.08);
  const double c1 = f.lambda_theta / (1 - f.lambda_theta);
  const double c2 = (f.G * L_xi + r * f.kgHC + x_in) / (1 - f.lambda_theta);
  f.gamma0_star = std::sqrt(a * (1 + 4 * c2 * c2) / (1 - 4 * a * c1 * c1));
  return f;
}

tune::Options scalar_options(int budget, int threads) {
  tune::Options o;
  io::TuneRange r;
  r.key = *io::parse_tune_key("omega");
  r.lo = q(3, 10);
  r.hi = q(18, 10);
  o.vary = {r};
  o.objectives = {tune::Objective::Gamma0};
  // RMPC's sets do not depend on the filter: the premises alone decide (RMPC-L1's tube stops
  // fitting near both ends of the box, where E_u grows).
  o.model = "rmpc";
  o.budget = budget;
  o.seed = 3;
  o.threads = threads;
  return o;
}

// The InputError's message, or "" when `f` does not throw one.
template <class F>
std::string input_error(F&& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

}  // namespace

BOOST_AUTO_TEST_SUITE(tune_writer)

BOOST_AUTO_TEST_CASE(numbers_are_written_exactly) {
  BOOST_TEST(io::exact_number_text(q(1, 5)) == "0.2");
  BOOST_TEST(io::exact_number_text(q(-17, 400)) == "-0.0425");
  BOOST_TEST(io::exact_number_text(q(250)) == "250");
  BOOST_TEST(io::exact_number_text(q(1, 3)) == "1/3");
  BOOST_TEST(io::exact_number_text(q(1, 20000)) == "0.00005");
  Rational tiny(1);
  for (int i = 0; i < 50; ++i) tiny /= 10;
  BOOST_TEST(io::exact_number_text(tiny) == "1e-50");
  BOOST_TEST(*parse_decimal(io::exact_number_text(tiny)) == tiny);
  Rational big = q(-25);
  for (int i = 0; i < 59; ++i) big *= 10;
  BOOST_TEST(*parse_decimal(io::exact_number_text(big)) == big);
}

// Every shipped example written and read back: the same problem (the written text of the second
// reading equals the first, and the data that the text does not show are compared directly).
BOOST_AUTO_TEST_CASE(every_example_round_trips) {
  int count = 0;
  for (const auto& e : std::filesystem::directory_iterator(kSource + "/examples")) {
    if (e.path().extension() != ".yaml") continue;
    const Problem p = io::load_problem(e.path().string());
    const std::string text = io::problem_yaml(p, {"a header", "of two lines"});
    BOOST_TEST(text.rfind("# a header\n# of two lines\n", 0) == 0);
    const Problem back = io::parse_problem(text, e.path().string());
    BOOST_TEST(io::problem_yaml(back) == io::problem_yaml(p), e.path());
    BOOST_TEST(back.name == p.name);
    BOOST_TEST((back.A == p.A));
    BOOST_TEST((back.X.A == p.X.A));
    BOOST_TEST((back.X.b == p.X.b));
    BOOST_TEST((back.Q == p.Q));
    BOOST_TEST((back.lyap_R == p.lyap_R));
    BOOST_TEST((back.filter.kind == p.filter.kind));
    BOOST_TEST((back.filter.Ac == p.filter.Ac));
    BOOST_TEST(back.R == p.R);
    BOOST_TEST(back.mrpi_epsilon == p.mrpi_epsilon);
    BOOST_TEST(back.W_l1_given.has_value() == p.W_l1_given.has_value());
    ++count;
  }
  BOOST_TEST(count >= 8);
}

BOOST_AUTO_TEST_CASE(a_name_with_quotes_and_controls_round_trips) {
  Problem p = io::load_problem(kScalar);
  p.name = "a \"quoted\" name\\ with\ta tab";
  BOOST_TEST(io::parse_problem(io::problem_yaml(p), "x.yaml").name == p.name);
}

BOOST_AUTO_TEST_SUITE_END()

BOOST_AUTO_TEST_SUITE(tune_section)

BOOST_AUTO_TEST_CASE(the_scalar_file_has_its_section) {
  const io::ProblemWithTune pt = io::load_problem_with_tune(kScalar);
  BOOST_TEST(pt.tune.present);
  BOOST_REQUIRE(pt.tune.vary.size() == 1u);
  BOOST_TEST(pt.tune.vary[0].key.name() == "l1.filter.first_order.omega");
  BOOST_TEST(pt.tune.vary[0].lo == q(3, 10));
  BOOST_TEST(pt.tune.vary[0].hi == q(9, 5));
  BOOST_TEST(pt.tune.objectives == std::vector<std::string>{"gamma0"});
  BOOST_TEST(*pt.tune.budget == 40);
  BOOST_TEST(*pt.tune.seed == 3);
  // load_problem reads the same file (the section is checked and dropped).
  BOOST_TEST(io::load_problem(kScalar).name == "tune_scalar");
}

// Every bad section is an InputError naming the file, the key path, what was expected and what came.
BOOST_AUTO_TEST_CASE(bad_sections_name_file_key_expected_got) {
  const std::string base = R"(plant:
  A: [[0.5, 0.1], [0, 0.3]]
  b: [1, 1]
constraints:
  X: {lo: [-2, -2], hi: [2, 2]}
  U: {lo: -3, hi: 3}
uncertainty:
  theta: {lo: [-0.1, -0.1], hi: [0.1, 0.1]}
  xi: {lo: -0.1, hi: 0.1}
  theta_true: [0.05, 0]
  xi_true: 0.05
l1:
  filter: {first_order: {omega: 0.5}}
)";
  const auto err = [&](const std::string& tune) {
    return input_error([&] { io::parse_problem_with_tune(base + tune, "t.yaml"); });
  };
  const auto expect = [&](const std::string& tune, const std::string& key, const std::string& part) {
    const std::string m = err(tune);
    BOOST_TEST(contains(m, "t.yaml: " + key + ": expected"), m);
    BOOST_TEST(contains(m, part), m);
    // load_problem refuses the same file (every command checks the section).
    BOOST_TEST(input_error([&] { io::parse_problem(base + tune, "t.yaml"); }) == m);
  };
  expect("tune:\n  vary:\n    foo: {lo: 1, hi: 2}\n", "tune.vary.foo", "unknown key \"foo\"");
  expect("tune:\n  vary:\n    omega: {lo: 1.5, hi: 0.5}\n", "tune.vary.omega", "lo < hi");
  expect("tune:\n  vary:\n    omega: {lo: 0.5, hi: 0.5}\n", "tune.vary.omega", "lo < hi");
  expect("tune:\n  vary:\n    omega: {lo: nan, hi: 0.5}\n", "tune.vary.omega.lo", "got \"nan\"");
  expect("tune:\n  vary:\n    omega: {lo: 0.5}\n", "tune.vary.omega.hi", "the key is missing");
  expect("tune:\n  vary:\n    omega: {lo: 0.5, hi: 2.5}\n", "tune.vary.omega", "0 < ω < 2");
  expect("tune:\n  vary:\n    mpc.R: {lo: 0, hi: 1, scale: log}\n", "tune.vary.mpc.R", "positive");
  expect("tune:\n  vary:\n    mpc.R: {lo: 0.1, hi: 1, scale: cubic}\n", "tune.vary.mpc.R.scale", "lin or log");
  expect("tune:\n  vary:\n    mpc.H: {lo: 2.5, hi: 9}\n", "tune.vary.mpc.H", "integer");
  expect("tune:\n  vary:\n    mpc.Q.diag[2]: {lo: 1, hi: 9}\n", "tune.vary.mpc.Q.diag[2]", "from 0 to 1");
  expect("tune:\n  vary:\n    l1.cbar[0]: {lo: -0.5, hi: 0.5}\n", "tune.vary.l1.cbar[0]", "monic");
  expect("tune:\n  vary: {}\n", "tune.vary", "at least one key");
  expect("tune:\n  objective: volume\n", "tune.objective", "one of the objectives");
  expect("tune:\n  objective: [gamma0, gamma0]\n", "tune.objective[1]", "two different");
  expect("tune:\n  budget: 0\n", "tune.budget", "from 1 to 100000");
  expect("tune:\n  model: mpc\n", "tune.model", "rmpc or rmpc_l1");
  expect("tune:\n  seeds: 3\n", "tune.seeds", "unknown key");
}

BOOST_AUTO_TEST_CASE(vary_option_forms_and_errors) {
  const auto items = io::parse_vary_option("omega=0.5:1.5,mpc.R=1/100:1:log,mpc.Q.diag[1]", 2);
  BOOST_REQUIRE(items.size() == 3u);
  BOOST_TEST(items[0].key.name() == "l1.filter.first_order.omega");
  BOOST_TEST(items[1].range->lo == q(1, 100));
  BOOST_TEST((items[1].range->scale == io::TuneScale::Log));
  BOOST_TEST(!items[2].range.has_value());
  BOOST_TEST(items[2].key.name() == "mpc.Q.diag[1]");
  const auto msg = [](const std::string& v) { return input_error([&] { io::parse_vary_option(v, 2); }); };
  BOOST_TEST(contains(msg("foo=1:2"), "--vary: expected a key the search can vary"));
  BOOST_TEST(contains(msg("omega=1.5:0.5"), "lo < hi"));
  BOOST_TEST(contains(msg("omega=nan:1"), "got 'nan'"));
  BOOST_TEST(contains(msg("omega="), "KEY=LO:HI"));
  BOOST_TEST(contains(msg("omega=0.5"), "KEY=LO:HI"));
  BOOST_TEST(contains(msg("omega=0.5:1:cube"), "lin or log"));
  BOOST_TEST(contains(msg("omega=0.5:1,omega=0.6:1"), "each key at most once"));
  BOOST_TEST(contains(msg("omega=0.5:1,,mpc.R=1:2"), "without empty items"));
  BOOST_TEST(contains(msg(""), "an empty value"));
}

BOOST_AUTO_TEST_SUITE_END()

BOOST_AUTO_TEST_SUITE(tune_search)

// The closed forms above agree with compute_bounds across the box (both sides of ω = 1).
BOOST_AUTO_TEST_CASE(scalar_bounds_match_the_closed_form) {
  const Problem base = io::load_problem(kScalar);
  const double a = 0.5 * std::expm1(0.16);
  for (const char* w : {"0.3", "0.5", "0.8", "0.99", "1", "1.2", "1.5", "1.75", "1.8"}) {
    Problem p = base;
    p.filter = FilterSpec::first_order(*parse_decimal(w));
    const TheoremBounds b = compute_bounds(p);
    const ScalarClosedForm f = scalar_closed_form(to_double(*parse_decimal(w)));
    BOOST_TEST(b.G.value == f.G, boost::test_tools::tolerance(1e-8));
    BOOST_TEST(b.kgHC.value == f.kgHC, boost::test_tools::tolerance(1e-8));
    BOOST_TEST(b.lambda_theta == f.lambda_theta, boost::test_tools::tolerance(1e-8));
    // A2: 4 n a c1² < 1, which fails from ω ≈ 1.759 on (at 1.8 here).
    const double c1 = f.lambda_theta / (1 - f.lambda_theta);
    BOOST_TEST(b.assumption2_holds == (4 * a * c1 * c1 < 1), w);
    if (!b.assumption2_holds) continue;
    BOOST_REQUIRE(b.gamma0_star.value.has_value());
    BOOST_TEST(*b.gamma0_star.value == f.gamma0_star, boost::test_tools::tolerance(1e-8));
  }
}

// γ0*(ω) falls on (0, 1] and rises on [1, 2): the search finds ω = 1 and γ0*(1) = √(101 a).
BOOST_AUTO_TEST_CASE(scalar_search_finds_the_closed_form_optimum) {
  const Problem base = io::load_problem(kScalar);
  const tune::Result r = tune::search(base, scalar_options(40, 2));
  BOOST_REQUIRE(r.best.has_value());
  const tune::Candidate& b = r.candidates[static_cast<std::size_t>(*r.best)];
  const double omega = to_double(*b.values[0]);
  const double optimum = std::sqrt(101 * 0.5 * std::expm1(0.16));
  BOOST_TEST(std::abs(omega - 1) <= 0.01, "omega = " << omega);
  BOOST_TEST(*b.objectives[0] >= optimum * (1 - 1e-9));
  BOOST_TEST(*b.objectives[0] <= optimum * 1.01);
  BOOST_TEST(*b.objectives[0] == scalar_closed_form(omega).gamma0_star, boost::test_tools::tolerance(1e-8));
  // The shipped ω = 0.5 is in the box and worse; every accepted value agrees with the closed form.
  BOOST_TEST(r.candidates[0].stage == "shipped");
  BOOST_TEST(*r.candidates[0].objectives[0] == scalar_closed_form(0.5).gamma0_star, boost::test_tools::tolerance(1e-8));
  BOOST_TEST(tune::improvement(r, *r.best)->absolute > 0);
  std::size_t local = 0;
  for (const tune::Candidate& c : r.candidates) {
    // A2 holds iff 4 a c1² < 1: for ω up to about 1.759 (λθ < 0.629); above it the candidate is
    // rejected with that line, not dropped.
    const ScalarClosedForm f = scalar_closed_form(to_double(*c.values[0]));
    const double c1 = f.lambda_theta / (1 - f.lambda_theta);
    if (4 * 0.5 * std::expm1(0.16) * c1 * c1 < 1) {
      BOOST_TEST((c.status == tune::Status::Accepted), c.reason);
      BOOST_TEST(*c.objectives[0] == f.gamma0_star, boost::test_tools::tolerance(1e-8));
    } else {
      BOOST_TEST((c.status == tune::Status::Rejected));
      BOOST_TEST(c.failed_line.rfind("bounds: Assumption A2", 0) == 0u, c.reason);
    }
    local += c.stage == "local";
  }
  BOOST_TEST(local > 0u);
  BOOST_TEST(r.candidates.size() <= 40u);
}

// The planted box of tests/data/tune_corner.yaml: of the four corners only (ω = 0.98, s = 0.01)
// meets the premises; every accepted candidate lies near it, every other one is reported with the
// premise that failed, and the search ends in that corner.
BOOST_AUTO_TEST_CASE(planted_box_only_one_corner_meets_the_premises) {
  const io::ProblemWithTune pt = io::load_problem_with_tune(kSource + "/tests/data/tune_corner.yaml");
  BOOST_REQUIRE(pt.tune.vary.size() == 2u);
  for (const Rational& w : {pt.tune.vary[0].lo, pt.tune.vary[0].hi})
    for (const Rational& sc : {pt.tune.vary[1].lo, pt.tune.vary[1].hi}) {
      const Problem p = tune::apply(pt.problem, pt.tune.vary, {w, sc});
      const TheoremBounds b = compute_bounds(p);
      const bool premises = b.lambda_condition_holds && b.assumption2_holds;
      BOOST_TEST(premises == (w == q(49, 50) && sc == q(1, 100)), "omega " << w << " s " << sc);
    }
  tune::Options o;
  o.vary = pt.tune.vary;
  o.objectives = {tune::Objective::Gamma0};
  o.model = "rmpc";
  o.budget = 30;
  o.threads = 2;
  const tune::Result r = tune::search(pt.problem, o);
  BOOST_REQUIRE(r.best.has_value());
  const tune::Candidate& best = r.candidates[static_cast<std::size_t>(*r.best)];
  BOOST_TEST(*best.values[0] == q(49, 50));
  BOOST_TEST(*best.values[1] == q(1, 100));
  std::size_t accepted = 0, rejected = 0;
  for (const tune::Candidate& c : r.candidates) {
    const double w = to_double(*c.values[0]), sc = to_double(*c.values[1]);
    if (c.status == tune::Status::Accepted) {
      ++accepted;
      BOOST_TEST((w > 0.84 && sc < 6), "accepted at omega " << w << " s " << sc);
    } else {
      ++rejected;
      BOOST_TEST((c.status == tune::Status::Rejected));
      BOOST_TEST(c.failed_line.rfind("bounds: ", 0) == 0u, c.reason);
      BOOST_TEST(!c.reason.empty());
    }
  }
  BOOST_TEST(accepted >= 3u);
  BOOST_TEST(rejected >= 10u);
  // The shipped design (ω = 0.5, s = 1) fails A2 and is reported so, with no objective value.
  BOOST_TEST((r.candidates[0].status == tune::Status::Rejected));
  BOOST_TEST(!r.candidates[0].objectives[0].has_value());
}

// The same search with 1 and 3 threads: the same candidates, statuses and values.
BOOST_AUTO_TEST_CASE(the_result_does_not_depend_on_the_threads) {
  const Problem base = io::load_problem(kScalar);
  const tune::Result a = tune::search(base, scalar_options(14, 1));
  const tune::Result b = tune::search(base, scalar_options(14, 3));
  BOOST_REQUIRE(a.candidates.size() == b.candidates.size());
  for (std::size_t i = 0; i < a.candidates.size(); ++i) {
    BOOST_TEST(a.candidates[i].stage == b.candidates[i].stage);
    BOOST_TEST((a.candidates[i].values == b.candidates[i].values));
    BOOST_TEST((a.candidates[i].status == b.candidates[i].status));
    BOOST_TEST((a.candidates[i].objectives == b.candidates[i].objectives));
  }
  BOOST_TEST((a.best == b.best));
  std::vector<std::pair<std::string, double>> none;
  // The JSON without the timings is the same text.
  const auto strip = [](std::string j) { return j.substr(0, j.find("\"timings\"")); };
  BOOST_TEST(strip(tune::result_json(base, a, {}, {"f", ""}, none, {})) ==
             strip(tune::result_json(base, b, {}, {"f", ""}, none, {})));
}

BOOST_AUTO_TEST_SUITE_END()
