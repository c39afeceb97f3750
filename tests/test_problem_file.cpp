// Problem files: exact reading, defaults, every validation error, and the exact Schur test.
#include <boost/test/unit_test.hpp>

#include <Eigen/Eigenvalues>
#include <filesystem>
#include <random>
#include <string>

#include "tubecert/exact/charpoly.h"
#include "tubecert/io/problem_file.h"
#include "tubecert/problem.h"

using namespace tubecert;

namespace {

const std::string kSource = TUBECERT_SOURCE_DIR;

Rational q(long p, long d = 1) {
  Rational r(p, d);
  r.canonicalize();
  return r;
}

// A complete, valid problem; each line is unique so tests can swap one line.
const std::string kBase = R"(name: base
plant:
  A: [[1.0, 0.5], [-0.5, -0.2]]
  b: [0.5, 0.5]
  c: [1, 0]
  k_m: [0, 0]
constraints:
  X: {box: {lo: [-5, -2], hi: [5, 2]}}
  U: {lo: -5, hi: 5}
uncertainty:
  theta: {lo: [-0.05, -0.05], hi: [0.05, 0.05]}
  xi: {lo: -0.2, hi: 0.2}
  theta_true: [-0.0425, -0.0425]
  xi_true: -0.175
l1:
  filter: {first_order: {omega: 0.95}}
  rho_hat0: [0, 0, 0]
  lyapunov_R: identity
  cbar: [1, 0]
mpc:
  Q: {diag: [1, 0.1]}
  R: 0.055
  N: 15
  H: 9
  mrpi_epsilon: 5e-5
evaluation:
  grid_step: 0.05
  sublevels: [10, 20, 30, 40, 50, 60]
  ball_sides: 32
  trajectory_x0: [-3.0, -1.0]
disturbance:
  r_max: 5
)";

/// kBase with the line `from` (exactly once, whole line) replaced by `to` ("" deletes it).
std::string with(const std::string& from, const std::string& to, const std::string& base = kBase) {
  const std::string line = from + "\n";
  const auto pos = base.find(line);
  BOOST_REQUIRE_MESSAGE(pos != std::string::npos, "test bug: line not in base: " + from);
  BOOST_REQUIRE_MESSAGE(base.find(line, pos + 1) == std::string::npos, "test bug: line twice: " + from);
  std::string out = base;
  out.replace(pos, line.size(), to.empty() ? "" : to + "\n");
  return out;
}

Problem parse(const std::string& text) { return io::parse_problem(text, "test.yaml"); }

/// Parsing `text` must throw an InputError naming `key`, with `word` in the message.
void expect_error(const std::string& text, const std::string& key, const std::string& word) {
  try {
    parse(text);
    BOOST_ERROR("no error; expected one at " + key + " (" + word + ")");
  } catch (const InputError& e) {
    const std::string msg = e.what();
    BOOST_TEST_MESSAGE(msg);
    BOOST_TEST_INFO("message: " << msg);
    BOOST_CHECK_EQUAL(e.key(), key);
    BOOST_CHECK_EQUAL(e.file(), "test.yaml");
    BOOST_CHECK(msg.rfind("test.yaml: " + (key.empty() ? "" : key + ": ") + "expected ", 0) == 0);
    BOOST_CHECK(msg.find(word) != std::string::npos);
  }
}

/// C(1) = c_cᵀ (I − A_c)⁻¹ b_c + d_c for a first-order realisation, by hand.
Rational dc_gain_1x1(const FilterSpec& f) {
  BOOST_REQUIRE_EQUAL(f.order(), 1);
  return f.cc(0) * f.bc(0) / (Rational(1) - f.Ac(0, 0)) + f.dc;
}

/// det(M) by cofactor expansion (independent of the code under test).
Rational det_cofactor(const QMatrix& M) {
  const Eigen::Index n = M.rows();
  if (n == 0) return 1;
  if (n == 1) return M(0, 0);
  Rational d = 0;
  for (Eigen::Index j = 0; j < n; ++j) {
    QMatrix minor(n - 1, n - 1);
    for (Eigen::Index r = 1; r < n; ++r)
      for (Eigen::Index c = 0, cc = 0; c < n; ++c)
        if (c != j) minor(r - 1, cc++) = M(r, c);
    const Rational term = M(0, j) * det_cofactor(minor);
    d += (j % 2 == 0) ? term : Rational(-term);
  }
  return d;
}

QMatrix qmat(std::initializer_list<std::initializer_list<Rational>> rows) {
  QMatrix M(static_cast<Eigen::Index>(rows.size()), static_cast<Eigen::Index>(rows.begin()->size()));
  Eigen::Index i = 0;
  for (const auto& r : rows) {
    Eigen::Index j = 0;
    for (const auto& x : r) M(i, j++) = x;
    ++i;
  }
  return M;
}

QVector qvec(std::initializer_list<Rational> xs) {
  QVector v(static_cast<Eigen::Index>(xs.size()));
  Eigen::Index i = 0;
  for (const auto& x : xs) v(i++) = x;
  return v;
}

}  // namespace

BOOST_AUTO_TEST_SUITE(problem_file)

// ---- the reference example -----------------------------------------------------------------

BOOST_AUTO_TEST_CASE(reference_example_loads_exactly) {
  const Problem p = io::load_problem(kSource + "/examples/reference.yaml");
  BOOST_CHECK_EQUAL(p.name, "reference");
  BOOST_CHECK_EQUAL(p.n(), 2);
  BOOST_CHECK(p.A == qmat({{1, q(1, 2)}, {q(-1, 2), q(-1, 5)}}));  // "-0.2" == -1/5
  BOOST_CHECK(p.b == qvec({q(1, 2), q(1, 2)}));
  BOOST_CHECK(p.c == qvec({1, 0}));
  BOOST_CHECK(p.k_m == qvec({0, 0}));
  BOOST_CHECK(p.A_m() == p.A);
  BOOST_REQUIRE(p.X.box_lo && p.X.box_hi);
  BOOST_CHECK(*p.X.box_lo == qvec({-5, -2}));
  BOOST_CHECK(*p.X.box_hi == qvec({5, 2}));
  BOOST_CHECK_EQUAL(p.X.A.rows(), 4);
  BOOST_CHECK(p.U.lo == -5 && p.U.hi == 5);
  BOOST_CHECK(p.V.lo == -5 && p.V.hi == 5);  // default V = U
  BOOST_CHECK(p.theta_lo == qvec({q(-1, 20), q(-1, 20)}));
  BOOST_CHECK(p.theta_hi == qvec({q(1, 20), q(1, 20)}));
  BOOST_CHECK(p.Xi.lo == q(-1, 5) && p.Xi.hi == q(1, 5));  // "0.2" == 1/5
  BOOST_CHECK(p.theta_true == qvec({q(-17, 400), q(-17, 400)}));  // -0.0425 == -17/400
  BOOST_CHECK(p.xi_true == q(-7, 40));
  BOOST_CHECK(p.filter.kind == FilterSpec::Kind::FirstOrder);
  BOOST_CHECK(p.filter.omega == q(19, 20));
  BOOST_CHECK(p.rho_hat0 == qvec({0, 0, 0}));
  BOOST_CHECK(p.lyap_R == QMatrix::Identity(2, 2));
  BOOST_CHECK(p.cbar == qvec({1, 0}));
  BOOST_CHECK(p.Q == qmat({{1, 0}, {0, q(1, 10)}}));
  BOOST_CHECK(p.R == q(11, 200));                  // 0.055
  BOOST_CHECK_EQUAL(p.N, 15);
  BOOST_CHECK_EQUAL(p.H, 9);
  BOOST_CHECK(p.mrpi_epsilon == q(1, 20000));      // "5e-5"
  BOOST_CHECK(p.grid_step == q(1, 20));
  BOOST_REQUIRE_EQUAL(p.sublevels.size(), 6u);
  for (int i = 0; i < 6; ++i) BOOST_CHECK(p.sublevels[i] == 10 * (i + 1));
  BOOST_CHECK_EQUAL(p.ball_sides, 32);
  BOOST_REQUIRE(p.trajectory_x0);
  BOOST_CHECK(*p.trajectory_x0 == qvec({-3, -1}));
  BOOST_CHECK(p.r_max == 5);
  BOOST_CHECK(!p.W_given && !p.W_l1_given);
  BOOST_CHECK(p.L_theta() == q(1, 10));  // (M2): 0.05 + 0.05
  BOOST_CHECK(p.L_xi() == q(1, 5));
  BOOST_CHECK(p.source_file == kSource + "/examples/reference.yaml");
}

BOOST_AUTO_TEST_CASE(every_shipped_example_loads) {
  int count = 0;
  for (const auto& entry : std::filesystem::directory_iterator(kSource + "/examples")) {
    if (entry.path().extension() != ".yaml") continue;
    BOOST_TEST_INFO("example: " << entry.path());
    BOOST_CHECK_NO_THROW(io::load_problem(entry.path().string()));
    ++count;
  }
  BOOST_CHECK_GE(count, 2);
  // The second example: k_m stabilises an unstable A; A_m has the poles 0.5 and 0.6.
  const Problem p = io::load_problem(kSource + "/examples/stabilised_km.yaml");
  BOOST_CHECK(!is_schur_stable(p.A));
  BOOST_CHECK(characteristic_polynomial(p.A_m()) == qvec({1, q(-11, 10), q(3, 10)}));
  BOOST_CHECK(p.V.lo == -2 && p.U.lo == -3);
  BOOST_CHECK(p.filter.strictly_proper());
  BOOST_CHECK(p.r_max == 2);  // default: V.max_abs() (r is the outer signal, r ∈ V = [−2, 2]), not U's 3
}

BOOST_AUTO_TEST_CASE(defaults_of_a_minimal_file) {
  const Problem p = io::load_problem(kSource + "/tests/data/minimal.yaml");
  BOOST_CHECK_EQUAL(p.name, "minimal");  // file stem
  BOOST_CHECK(p.c == qvec({1, 0}));
  BOOST_CHECK(p.k_m == qvec({0, 0}));
  BOOST_CHECK(p.rho_hat0 == qvec({0, 0, 0}));
  BOOST_CHECK(p.lyap_R == QMatrix::Identity(2, 2));
  BOOST_CHECK(p.Q == QMatrix::Identity(2, 2));
  BOOST_CHECK(p.cbar == qvec({1, 0}));
  BOOST_CHECK(p.R == 1);
  BOOST_CHECK_EQUAL(p.N, 15);
  BOOST_CHECK_EQUAL(p.H, 9);
  BOOST_CHECK(p.mrpi_epsilon == q(1, 20000));
  BOOST_CHECK(p.grid_step == q(1, 20));
  BOOST_CHECK_EQUAL(p.sublevels.size(), 6u);
  BOOST_CHECK_EQUAL(p.ball_sides, 32);
  BOOST_CHECK(!p.trajectory_x0);
  BOOST_CHECK(p.V.lo == p.U.lo && p.V.hi == p.U.hi);
  BOOST_CHECK(p.r_max == 5);  // V.max_abs() (V defaults to U)
}

BOOST_AUTO_TEST_CASE(number_forms_are_exact) {
  const Problem p = parse(with("  R: 0.055", "  R: 1/3"));
  BOOST_CHECK(p.R == q(1, 3));
  const Problem p2 = parse(with("  mrpi_epsilon: 5e-5", "  mrpi_epsilon: 2.5E-3"));
  BOOST_CHECK(p2.mrpi_epsilon == q(1, 400));
  const Problem p3 = parse(with("  N: 15", "  N: 1.5e1"));  // an integer written as a decimal
  BOOST_CHECK_EQUAL(p3.N, 15);
  const Problem p4 = parse(with("  xi_true: -0.175", "  xi_true: \"-0.175\""));  // quoted is fine too
  BOOST_CHECK(p4.xi_true == q(-7, 40));
}

BOOST_AUTO_TEST_CASE(decimal_digits_are_base_ten) {
  // Regression: digit strings with leading zeros ("0.08" -> "008") must be read in base 10,
  // not as octal (GMP's base 0): "0.0425" is 17/400, "0.08" is 2/25, "0.175" is 7/40.
  BOOST_CHECK(parse_decimal("0.0425") == q(17, 400));
  BOOST_CHECK(parse_decimal("0.08") == q(2, 25));
  BOOST_CHECK(parse_decimal("-0.175") == q(-7, 40));
  BOOST_CHECK(parse_decimal("010") == q(10));
  BOOST_CHECK(parse_decimal("09/08") == q(9, 8));
  BOOST_CHECK(parse_decimal("0.95") == q(19, 20));
}

BOOST_AUTO_TEST_CASE(alternative_forms) {
  // U as an H-form column, V explicit, Q and R as full matrices, a triangle X.
  std::string t = with("  U: {lo: -5, hi: 5}", "  U: {A: [[1], [-1], [2]], b: [5, 4, 12]}\n  V: {box: {lo: [-3], hi: [3]}}");
  t = with("  Q: {diag: [1, 0.1]}", "  Q: [[2, 1], [1, 1]]", t);
  t = with("  lyapunov_R: identity", "  lyapunov_R: {diag: [2, 3]}", t);
  t = with("  X: {box: {lo: [-5, -2], hi: [5, 2]}}", "  X: {A: [[1, 0], [0, 1], [-1, -1]], b: [1, 1, 1]}", t);
  t = with("  trajectory_x0: [-3.0, -1.0]", "  trajectory_x0: [-0.5, -0.5]", t);
  const Problem p = parse(t);
  BOOST_CHECK(p.U.lo == -4 && p.U.hi == 5);  // min(5/1, 12/2) = 5; -x <= 4
  BOOST_CHECK(p.V.lo == -3 && p.V.hi == 3);
  BOOST_CHECK(p.Q == qmat({{2, 1}, {1, 1}}));
  BOOST_CHECK(p.lyap_R == qmat({{2, 0}, {0, 3}}));
  BOOST_CHECK(!p.X.box_lo);
  BOOST_CHECK_EQUAL(p.X.A.rows(), 3);
  BOOST_CHECK(p.r_max == 5);  // given in the file

  // A U given as a plain coefficient list, and a singular PSD Q is accepted.
  const Problem p2 = parse(with("  Q: {diag: [1, 0.1]}", "  Q: [[1, 1], [1, 1]]",
                                with("  U: {lo: -5, hi: 5}", "  U: {A: [2, -1], b: [4, 1]}")));
  BOOST_CHECK(p2.U.lo == -1 && p2.U.hi == 2);

  // A state-space filter, strictly proper, of order 2 with C(1) = 2·(1/4) + (4/3)·(3/8) = 1.
  const Problem p3 = parse(with("  filter: {first_order: {omega: 0.95}}",
                                "  filter: {state_space: {A: [[0.5, 0], [0, 0.25]], b: [1, 1], c: [0.25, 0.375]}}"));
  BOOST_CHECK(p3.filter.kind == FilterSpec::Kind::StateSpace);
  BOOST_CHECK(p3.filter.dc == 0);
  BOOST_CHECK(p3.filter.strictly_proper());
  BOOST_CHECK_EQUAL(p3.filter.order(), 2);

  // Explicit disturbance sets.
  const Problem p4 = parse(with("  r_max: 5", "  r_max: 4\n  W: {lo: [-0.1, -0.1], hi: [0.1, 0.2]}\n"
                                              "  W_l1: {A: [[1, 0], [-1, 0], [0, 1], [0, -1]], b: [0.01, 0.01, 0.02, 0]}"));
  BOOST_REQUIRE(p4.W_given && p4.W_l1_given);
  BOOST_CHECK(*p4.W_given->box_hi == qvec({q(1, 10), q(1, 5)}));
  BOOST_CHECK(p4.W_l1_given->b(3) == 0);  // the origin on the boundary is fine for W
  BOOST_CHECK(p4.r_max == 4);
}

BOOST_AUTO_TEST_CASE(first_order_filter_has_unit_dc_gain_exactly) {
  for (const Rational& w : {q(19, 20), q(1, 2), q(1, 3), q(3, 2), q(1, 1000), q(1999, 1000)}) {
    const FilterSpec f = FilterSpec::first_order(w);
    BOOST_CHECK(dc_gain_1x1(f) == 1);
    BOOST_CHECK(f.Ac(0, 0) == 1 - w);
    BOOST_CHECK(f.dc == w);
    BOOST_CHECK(!f.strictly_proper());
    // Impulse response of the realisation: C(z) = ω / (1 − (1−ω) z⁻¹) has taps ω (1−ω)^k.
    Rational s = 0, pole_pow = 1;
    for (int k = 0; k < 6; ++k) {
      const Rational v = (k == 0) ? 1 : 0;
      const Rational y = f.cc(0) * s + f.dc * v;
      BOOST_CHECK(y == w * pole_pow);
      s = f.Ac(0, 0) * s + f.bc(0) * v;
      pole_pow *= 1 - w;
    }
  }
}

// ---- parse errors --------------------------------------------------------------------------

BOOST_AUTO_TEST_CASE(non_number_message_format) {
  const std::string path = kSource + "/tests/data/bad_number.yaml";
  try {
    io::load_problem(path);
    BOOST_ERROR("no error");
  } catch (const InputError& e) {
    BOOST_CHECK_EQUAL(std::string(e.what()), path + ": plant.A[1][0]: expected a number (such as 0.05, -2, 1e-3 or 1/3), got \"abc\"");
    BOOST_CHECK_EQUAL(e.key(), "plant.A[1][0]");
    BOOST_CHECK_EQUAL(e.expected(), "a number (such as 0.05, -2, 1e-3 or 1/3)");
    BOOST_CHECK_EQUAL(e.got(), "\"abc\"");
  }
  // The same text under the file name of the task description.
  try {
    io::parse_problem(with("  A: [[1.0, 0.5], [-0.5, -0.2]]", "  A: [[1.0, 0.5], [abc, -0.2]]"), "examples/x.yaml");
    BOOST_ERROR("no error");
  } catch (const InputError& e) {
    BOOST_CHECK_EQUAL(std::string(e.what()), "examples/x.yaml: plant.A[1][0]: expected a number (such as 0.05, -2, 1e-3 or 1/3), got \"abc\"");
  }
  expect_error(with("  R: 0.055", "  R: nan"), "mpc.R", "a number");
  expect_error(with("  R: 0.055", "  R: .inf"), "mpc.R", "a number");
  expect_error(with("  R: 0.055", "  R: yes"), "mpc.R", "a number");
  expect_error(with("  R: 0.055", "  R: [1]"), "mpc.R", "a number");
  expect_error(with("  b: [0.5, 0.5]", "  b: [0.5, 1/0]"), "plant.b[1]", "a number");
  expect_error(with("  N: 15", "  N: 1.5"), "mpc.N", "integer");
  expect_error(with("  k_m: [0, 0]", "  k_m:"), "plant.k_m", "null");
}

BOOST_AUTO_TEST_CASE(unknown_duplicate_and_missing_keys) {
  {
    const std::string path = kSource + "/tests/data/bad_unknown_key.yaml";
    try {
      io::load_problem(path);
      BOOST_ERROR("no error");
    } catch (const InputError& e) {
      const std::string msg = e.what();
      BOOST_CHECK_EQUAL(e.key(), "mpc.horizon");
      BOOST_CHECK(msg.find("unknown key") != std::string::npos);
      BOOST_CHECK(msg.find("Q, R, N, H, mrpi_epsilon") != std::string::npos);  // lists the allowed
    }
  }
  expect_error(kBase + "extra: 1\n", "extra", "unknown key");
  expect_error(with("  c: [1, 0]", "  cc: [1, 0]"), "plant.cc", "unknown key");
  expect_error(with("  filter: {first_order: {omega: 0.95}}", "  filter: {first_order: {omega: 0.95, w: 1}}"),
               "l1.filter.first_order.w", "unknown key");
  expect_error(with("  c: [1, 0]", "  c: [1, 0]\n  c: [0, 1]"), "plant.c", "twice");
  expect_error(with("  A: [[1.0, 0.5], [-0.5, -0.2]]", ""), "plant.A", "required");
  expect_error(with("  X: {box: {lo: [-5, -2], hi: [5, 2]}}", ""), "constraints.X", "required");
  expect_error(with("  U: {lo: -5, hi: 5}", ""), "constraints.U", "required");
  expect_error(with("  theta_true: [-0.0425, -0.0425]", ""), "uncertainty.theta_true", "required");
  expect_error(with("  xi_true: -0.175", ""), "uncertainty.xi_true", "required");
  expect_error(with("  filter: {first_order: {omega: 0.95}}", ""), "l1.filter", "required");
  expect_error(with("  X: {box: {lo: [-5, -2], hi: [5, 2]}}", "  X: {box: {lo: [-5, -2]}}"),
               "constraints.X.box.hi", "required");
  expect_error(with("  X: {box: {lo: [-5, -2], hi: [5, 2]}}", "  X: {box: {lo: [-5, -2], hi: [5, 2]}, b: [1]}"),
               "constraints.X", "box");
  expect_error(with("  filter: {first_order: {omega: 0.95}}",
                    "  filter: {first_order: {omega: 0.95}, state_space: {A: [[0]], b: [1], c: [1]}}"),
               "l1.filter", "exactly one");
  expect_error("", "", "empty document");
  expect_error("- 1\n- 2\n", "", "mapping");
}

BOOST_AUTO_TEST_CASE(yaml_syntax_and_missing_file) {
  const std::string path = kSource + "/tests/data/bad_syntax.yaml";
  try {
    io::load_problem(path);
    BOOST_ERROR("no error");
  } catch (const InputError& e) {
    BOOST_CHECK_EQUAL(e.file(), path);
    BOOST_CHECK(e.key().rfind("line ", 0) == 0);
    BOOST_CHECK_EQUAL(e.expected(), "valid YAML");
  }
  const std::string missing = kSource + "/tests/data/does_not_exist.yaml";
  try {
    io::load_problem(missing);
    BOOST_ERROR("no error");
  } catch (const InputError& e) {
    BOOST_CHECK_EQUAL(e.file(), missing);
    BOOST_CHECK(std::string(e.what()).find("readable") != std::string::npos);
  }
}

// ---- validation errors ---------------------------------------------------------------------

BOOST_AUTO_TEST_CASE(plant_errors) {
  expect_error(with("  A: [[1.0, 0.5], [-0.5, -0.2]]", "  A: [[1.0, 0.5, 0]]"), "plant.A", "square");
  expect_error(with("  A: [[1.0, 0.5], [-0.5, -0.2]]", "  A: [[1.0, 0.5], [-0.5]]"), "plant.A[1]", "length");
  expect_error(with("  b: [0.5, 0.5]", "  b: [0.5]"), "plant.b", "length 2");
  expect_error(with("  b: [0.5, 0.5]", "  b: []"), "plant.b", "non-empty");
  expect_error(with("  c: [1, 0]", "  c: [1, 0, 0]"), "plant.c", "length 2");
  expect_error(with("  k_m: [0, 0]", "  k_m: [0]"), "plant.k_m", "length 2");
  // A_m = A − b k_mᵀ = [[3, 0.5], [1.5, −0.2]]: unstable because of k_m.
  expect_error(with("  k_m: [0, 0]", "  k_m: [-4, 0]"), "plant.k_m", "Schur");
  // Unstable A with k_m = 0; and an eigenvalue exactly 1 (boundary) from a fixture.
  expect_error(with("  A: [[1.0, 0.5], [-0.5, -0.2]]", "  A: [[1.1, 0], [0, 0.5]]",
                    with("  b: [0.5, 0.5]", "  b: [1, 1]")),
               "plant.A", "spectral radius");
  try {
    io::load_problem(kSource + "/tests/data/bad_unstable_plant.yaml");
    BOOST_ERROR("no error");
  } catch (const InputError& e) {
    BOOST_CHECK_EQUAL(e.key(), "plant.A");
    BOOST_CHECK(std::string(e.what()).find("Schur") != std::string::npos);
  }
  // A stabilising k_m makes an unstable A acceptable: A = [[1.1, 0], [0, 0.5]], b = [1, 1],
  // k_m = [0.6, 0] gives A_m = [[0.5, 0], [-0.6, 0.5]] (eigenvalues 0.5, 0.5).
  {
    std::string t = with("  A: [[1.0, 0.5], [-0.5, -0.2]]", "  A: [[1.1, 0], [0, 0.5]]");
    t = with("  b: [0.5, 0.5]", "  b: [1, 1]", t);
    t = with("  k_m: [0, 0]", "  k_m: [0.6, 0]", t);
    const Problem p = parse(t);
    BOOST_CHECK(p.A_m() == qmat({{q(1, 2), 0}, {q(-3, 5), q(1, 2)}}));
  }
  // Uncontrollable: A = 0.5 I with b = [1, 1].
  expect_error(with("  A: [[1.0, 0.5], [-0.5, -0.2]]", "  A: [[0.5, 0], [0, 0.5]]",
                    with("  b: [0.5, 0.5]", "  b: [1, 1]")),
               "plant.b", "controllable");
  // k_g undefined: A = diag(0.5, 0.2), b = [1, 1], (I − A)⁻¹b = [2, 1.25], c = [1.25, −2].
  {
    std::string t = with("  A: [[1.0, 0.5], [-0.5, -0.2]]", "  A: [[0.5, 0], [0, 0.2]]");
    t = with("  b: [0.5, 0.5]", "  b: [1, 1]", t);
    t = with("  c: [1, 0]", "  c: [1.25, -2]", t);
    expect_error(t, "plant.c", "k_g");
  }
}

BOOST_AUTO_TEST_CASE(constraint_errors) {
  const std::string X = "  X: {box: {lo: [-5, -2], hi: [5, 2]}}";
  expect_error(with(X, "  X: {box: {lo: [-5, 3], hi: [5, 2]}}"), "constraints.X.box.lo[1]", "lo <= hi");
  expect_error(with(X, "  X: {box: {lo: [-5, -2], hi: [5]}}"), "constraints.X.box.hi", "length 2");
  expect_error(with(X, "  X: {box: {lo: [-5, -2, -1], hi: [5, 2, 1]}}"), "constraints.X.box.lo", "length 2");
  expect_error(with(X, "  X: {A: [[1, 0], [-1, 0], [0, 1], [0, -1]], b: [-1, -1, 1, 1]}"), "constraints.X", "empty");
  expect_error(with(X, "  X: {A: [[1, 0], [0, 1], [-1, 1]], b: [1, 1, 1]}"), "constraints.X", "unbounded");
  expect_error(with(X, "  X: {A: [[1, 0], [-1, 0], [0, 1], [0, -1]], b: [1, 1, 1]}"), "constraints.X.b", "length");
  expect_error(with(X, "  X: {A: [[1, 0, 0], [-1, 0, 0]], b: [1, 1]}"), "constraints.X.A", "columns");
  expect_error(with(X, "  X: {box: {lo: [0, -2], hi: [5, 2]}}"), "constraints.X", "interior");
  expect_error(with(X, "  X: {A: [[1, 0], [-1, 0], [0, 1], [0, -1]], b: [2, -1, 1, 1]}"), "constraints.X", "interior");
  try {
    io::load_problem(kSource + "/tests/data/bad_unbounded_X.yaml");
    BOOST_ERROR("no error");
  } catch (const InputError& e) {
    BOOST_CHECK_EQUAL(e.key(), "constraints.X");
    BOOST_CHECK(std::string(e.what()).find("unbounded") != std::string::npos);
  }

  const std::string U = "  U: {lo: -5, hi: 5}";
  expect_error(with(U, "  U: {lo: 0, hi: 5}"), "constraints.U", "interior");
  expect_error(with(U, "  U: {lo: 6, hi: 5}"), "constraints.U.lo", "lo <= hi");
  expect_error(with(U, "  U: {lo: [-5, -5], hi: [5, 5]}"), "constraints.U.lo", "single number");
  expect_error(with(U, "  U: {A: [1], b: [5]}"), "constraints.U", "bounded");
  expect_error(with(U, "  U: {A: [1, -1], b: [-2, 3]}"), "constraints.U", "interior");
  expect_error(with(U, "  U: {A: [1, -1], b: [-4, 3]}"), "constraints.U", "non-empty");
  expect_error(with(U, "  U: {A: [[1, 0], [-1, 0]], b: [5, 5]}"), "constraints.U.A", "single column");
  // V explicitly [0, 0] is an error, not silently replaced by the default U.
  expect_error(with(U, U + "\n  V: {lo: 0, hi: 0}"), "constraints.V", "interior");
  expect_error(with(U, U + "\n  V: {lo: -1, hi: 0}"), "constraints.V", "interior");
}

BOOST_AUTO_TEST_CASE(uncertainty_errors) {
  const std::string T = "  theta: {lo: [-0.05, -0.05], hi: [0.05, 0.05]}";
  expect_error(with(T, "  theta: {lo: [-0.05], hi: [0.05]}"), "uncertainty.theta.lo", "length 2");
  expect_error(with(T, "  theta: {lo: [-0.05, 0.06], hi: [0.05, 0.05]}"), "uncertainty.theta", "lo <= hi");
  expect_error(with("  xi: {lo: -0.2, hi: 0.2}", "  xi: {lo: 0.3, hi: 0.2}"), "uncertainty.xi", "lo <= hi");
  expect_error(with("  theta_true: [-0.0425, -0.0425]", "  theta_true: [-0.0425, 0.0500001]"),
               "uncertainty.theta_true[1]", "inside");
  expect_error(with("  theta_true: [-0.0425, -0.0425]", "  theta_true: [-0.0425]"), "uncertainty.theta_true",
               "length 2");
  expect_error(with("  xi_true: -0.175", "  xi_true: -0.2000001"), "uncertainty.xi_true", "inside");
  // On the boundary is inside (exact comparison): -0.05 and 0.2 are allowed.
  const Problem p = parse(with("  xi_true: -0.175", "  xi_true: 0.2",
                               with("  theta_true: [-0.0425, -0.0425]", "  theta_true: [-0.05, 0.05]")));
  BOOST_CHECK(p.xi_true == q(1, 5));
}

BOOST_AUTO_TEST_CASE(l1_errors) {
  const std::string F = "  filter: {first_order: {omega: 0.95}}";
  expect_error(with(F, "  filter: {first_order: {omega: 2}}"), "l1.filter.first_order.omega", "0 < ω < 2");
  expect_error(with(F, "  filter: {first_order: {omega: 0}}"), "l1.filter.first_order.omega", "0 < ω < 2");
  expect_error(with(F, "  filter: {first_order: {omega: -0.5}}"), "l1.filter.first_order.omega", "0 < ω < 2");
  // ω = 1.999 is inside (0, 2): accepted.
  BOOST_CHECK(parse(with(F, "  filter: {first_order: {omega: 1.999}}")).filter.omega == q(1999, 1000));
  // State-space filter: C(1) = 0.25 / (1 − 0.5) = 0.5 ≠ 1.
  expect_error(with(F, "  filter: {state_space: {A: [[0.5]], b: [1], c: [0.25]}}"), "l1.filter.state_space", "C(1)");
  // C(1) = 0.5 + d with d = 0.5 gives exactly 1: accepted (biproper).
  BOOST_CHECK(!parse(with(F, "  filter: {state_space: {A: [[0.5]], b: [1], c: [0.25], d: 0.5}}"))
                   .filter.strictly_proper());
  // Filter pole on the unit circle (−1) and outside.
  expect_error(with(F, "  filter: {state_space: {A: [[-1]], b: [1], c: [2]}}"), "l1.filter.state_space.A", "Schur");
  expect_error(with(F, "  filter: {state_space: {A: [[0, 1], [-1, 0]], b: [0, 1], c: [1, 1]}}"),
               "l1.filter.state_space.A", "Schur");
  expect_error(with(F, "  filter: {state_space: {A: [[0.5]], b: [1, 1], c: [0.5]}}"), "l1.filter.state_space.b",
               "length 1");
  expect_error(with(F, "  filter: {state_space: {A: [[0.5, 0]], b: [1], c: [0.5]}}"), "l1.filter.state_space.A",
               "square");

  expect_error(with("  rho_hat0: [0, 0, 0]", "  rho_hat0: [0, 0]"), "l1.rho_hat0", "length 3");
  expect_error(with("  rho_hat0: [0, 0, 0]", "  rho_hat0: [0, 0, 0.3]"), "l1.rho_hat0[2]", "Θ×Ξ");
  expect_error(with("  rho_hat0: [0, 0, 0]", "  rho_hat0: [0.06, 0, 0]"), "l1.rho_hat0[0]", "Θ×Ξ");

  const std::string LR = "  lyapunov_R: identity";
  expect_error(with(LR, "  lyapunov_R: [[1, 0], [0, 0]]"), "l1.lyapunov_R", "positive definite");
  expect_error(with(LR, "  lyapunov_R: [[1, 2], [2, 1]]"), "l1.lyapunov_R", "positive definite");
  expect_error(with(LR, "  lyapunov_R: [[1, 1], [0, 1]]"), "l1.lyapunov_R", "symmetric");
  expect_error(with(LR, "  lyapunov_R: [[1]]"), "l1.lyapunov_R", "2×2");
  expect_error(with(LR, "  lyapunov_R: eye"), "l1.lyapunov_R", "identity");

  const std::string C = "  cbar: [1, 0]";
  expect_error(with(C, "  cbar: [2, 0]"), "l1.cbar", "monic");
  expect_error(with(C, "  cbar: [1]"), "l1.cbar", "length 2");
  expect_error(with(C, "  cbar: [1, -1]"), "l1.cbar", "roots");   // root exactly 1
  expect_error(with(C, "  cbar: [1, 1.5]"), "l1.cbar", "roots");  // root −1.5
  BOOST_CHECK(parse(with(C, "  cbar: [1, -0.999]")).cbar(1) == q(-999, 1000));
}

BOOST_AUTO_TEST_CASE(mpc_and_evaluation_errors) {
  expect_error(with("  Q: {diag: [1, 0.1]}", "  Q: [[1, 2], [2, 1]]"), "mpc.Q", "semidefinite");
  expect_error(with("  Q: {diag: [1, 0.1]}", "  Q: [[1, 0], [1, 1]]"), "mpc.Q", "symmetric");
  expect_error(with("  Q: {diag: [1, 0.1]}", "  Q: {diag: [1, 0.1, 1]}"), "mpc.Q", "2×2");
  expect_error(with("  Q: {diag: [1, 0.1]}", "  Q: {diag: [1, -0.1]}"), "mpc.Q", "semidefinite");
  expect_error(with("  R: 0.055", "  R: 0"), "mpc.R", "positive");
  expect_error(with("  R: 0.055", "  R: -1"), "mpc.R", "positive");
  expect_error(with("  N: 15", "  N: 0"), "mpc.N", "an integer from 1 to 200000");
  expect_error(with("  N: 15", "  N: 200001"), "mpc.N", "an integer from 1 to 200000");
  expect_error(with("  H: 9", "  H: -1"), "mpc.H", "an integer from 1 to 1000");
  expect_error(with("  H: 9", "  H: 1001"), "mpc.H", "an integer from 1 to 1000");
  expect_error(with("  H: 9", "  H: 99999999999"), "mpc.H", "integer");
  expect_error(with("  mrpi_epsilon: 5e-5", "  mrpi_epsilon: 0"), "mpc.mrpi_epsilon", "positive");
  expect_error(with("  grid_step: 0.05", "  grid_step: 0"), "evaluation.grid_step", "positive");
  expect_error(with("  grid_step: 0.05", "  grid_step: -0.1"), "evaluation.grid_step", "positive");
  expect_error(with("  sublevels: [10, 20, 30, 40, 50, 60]", "  sublevels: []"), "evaluation.sublevels", "non-empty");
  expect_error(with("  sublevels: [10, 20, 30, 40, 50, 60]", "  sublevels: [10, 30, 20]"), "evaluation.sublevels[2]",
               "increasing");
  expect_error(with("  sublevels: [10, 20, 30, 40, 50, 60]", "  sublevels: [0, 10]"), "evaluation.sublevels[0]",
               "positive");
  expect_error(with("  ball_sides: 32", "  ball_sides: 2"), "evaluation.ball_sides", "from 3 to 4096");
  expect_error(with("  ball_sides: 32", "  ball_sides: 4097"), "evaluation.ball_sides", "from 3 to 4096");
  expect_error(with("  trajectory_x0: [-3.0, -1.0]", "  trajectory_x0: [-3.0, -2.5]"), "evaluation.trajectory_x0",
               "inside X");
  expect_error(with("  trajectory_x0: [-3.0, -1.0]", "  trajectory_x0: [-3.0]"), "evaluation.trajectory_x0",
               "length 2");
}

BOOST_AUTO_TEST_CASE(disturbance_errors) {
  expect_error(with("  r_max: 5", "  r_max: 0"), "disturbance.r_max", "positive");
  expect_error(with("  r_max: 5", "  r_max: 5\n  W: {lo: [0.1, -0.1], hi: [0.2, 0.1]}"), "disturbance.W", "origin");
  expect_error(with("  r_max: 5", "  r_max: 5\n  W: {lo: [-0.1], hi: [0.1]}"), "disturbance.W.lo", "length 2");
  expect_error(with("  r_max: 5", "  r_max: 5\n  W_l1: {A: [[1, 0], [-1, 0], [0, 1]], b: [1, 1, 1]}"),
               "disturbance.W_l1", "unbounded");
}

// ---- problems built in code ----------------------------------------------------------------

BOOST_AUTO_TEST_CASE(validate_problem_built_in_code) {
  Problem p = parse(kBase);
  p.source_file.clear();
  BOOST_CHECK_NO_THROW(validate_problem(p));
  Problem bad = p;
  bad.X = HalfspaceSet::from_box(qvec({-5, 3}), qvec({5, 2}));
  try {
    validate_problem(bad);
    BOOST_ERROR("no error");
  } catch (const InputError& e) {
    BOOST_CHECK_EQUAL(e.key(), "constraints.X");
    BOOST_CHECK(std::string(e.what()).rfind("constraints.X: expected", 0) == 0);  // no file prefix
  }
  // fill_defaults on a bare problem gives the file defaults.
  Problem bare;
  bare.A = p.A;
  bare.b = p.b;
  bare.X = p.X;
  bare.U = p.U;
  bare.theta_lo = p.theta_lo;
  bare.theta_hi = p.theta_hi;
  bare.Xi = p.Xi;
  bare.theta_true = p.theta_true;
  bare.xi_true = p.xi_true;
  bare.filter = FilterSpec::first_order(q(19, 20));
  fill_defaults(bare);
  BOOST_CHECK_NO_THROW(validate_problem(bare));
  BOOST_CHECK(bare.V.lo == -5 && bare.r_max == 5 && bare.cbar == qvec({1, 0}) && bare.c == qvec({1, 0}));
}

BOOST_AUTO_TEST_SUITE_END()

// ---- exact polynomials and the Schur test ---------------------------------------------------

BOOST_AUTO_TEST_SUITE(exact_poly)

BOOST_AUTO_TEST_CASE(characteristic_polynomial_known_and_cross_checked) {
  // det(zI − A) for the reference A: z² − 0.8 z + 0.05.
  const QMatrix A = qmat({{1, q(1, 2)}, {q(-1, 2), q(-1, 5)}});
  BOOST_CHECK(characteristic_polynomial(A) == qvec({1, q(-4, 5), q(1, 20)}));
  BOOST_CHECK(characteristic_polynomial(QMatrix(0, 0)) == qvec({1}));
  // Random rational matrices: p(z) == det(zI − A) by cofactors at several z.
  std::mt19937 gen(12345);
  std::uniform_int_distribution<int> num(-9, 9), den(1, 7);
  for (int trial = 0; trial < 40; ++trial) {
    const int n = 1 + trial % 4;
    QMatrix M(n, n);
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) M(i, j) = q(num(gen), den(gen));
    const QVector p = characteristic_polynomial(M);
    BOOST_REQUIRE_EQUAL(p.size(), n + 1);
    for (const Rational& z : {q(0), q(1), q(-3, 2), q(7, 3)}) {
      const QMatrix zI_A = z * QMatrix::Identity(n, n) - M;
      BOOST_CHECK(evaluate_polynomial(p, z) == det_cofactor(zI_A));
    }
  }
}

BOOST_AUTO_TEST_CASE(schur_agrees_with_eigenvalues_away_from_the_boundary) {
  std::mt19937 gen(2024);
  std::uniform_int_distribution<int> num(-20, 20);
  std::uniform_real_distribution<double> scale(0.6, 1.4);
  int stable = 0, unstable = 0;
  for (int trial = 0; trial < 300; ++trial) {
    const int n = 1 + trial % 5;
    QMatrix M(n, n);
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) M(i, j) = q(num(gen), 10);
    const double rho0 = spectral_radius_double(M);
    if (rho0 == 0) continue;
    // Scale to a spectral radius near a random target in [0.6, 1.4], exactly (s rational).
    const Rational s = from_double(scale(gen) / rho0);
    const QMatrix A = s * M;
    Eigen::EigenSolver<Eigen::MatrixXd> es(to_double(A), false);
    const double rho = es.eigenvalues().cwiseAbs().maxCoeff();
    if (std::abs(rho - 1.0) < 1e-6) continue;  // too close to the boundary for double
    const bool expected = rho < 1.0;
    BOOST_CHECK_MESSAGE(is_schur_stable(A) == expected, "n = " << n << ", rho = " << rho);
    (expected ? stable : unstable)++;
  }
  BOOST_TEST_MESSAGE("stable " << stable << ", unstable " << unstable);
  BOOST_CHECK_GT(stable, 80);
  BOOST_CHECK_GT(unstable, 80);
}

BOOST_AUTO_TEST_CASE(schur_is_exact_on_the_boundary) {
  // Eigenvalue exactly 1, −1, ±i, 3/5 ± 4/5 i (|λ| = 1 exactly), a Jordan block at 1.
  BOOST_CHECK(!is_schur_stable(qmat({{1, 0}, {0, q(1, 2)}})));
  BOOST_CHECK(!is_schur_stable(qmat({{-1, 0}, {0, q(1, 2)}})));
  BOOST_CHECK(!is_schur_stable(qmat({{0, -1}, {1, 0}})));
  BOOST_CHECK(!is_schur_stable(qmat({{q(3, 5), q(-4, 5)}, {q(4, 5), q(3, 5)}})));
  BOOST_CHECK(!is_schur_stable(qmat({{1, 1}, {0, 1}})));
  // Just inside: the rotation scaled by 1 − 10⁻¹², and 1 − 10⁻¹⁵ on the diagonal.
  const Rational in = 1 - q(1, 1000000) * q(1, 1000000);
  BOOST_CHECK(is_schur_stable(in * qmat({{q(3, 5), q(-4, 5)}, {q(4, 5), q(3, 5)}})));
  BOOST_CHECK(is_schur_stable(qmat({{1 - q(1, 1000000000000000L), 0}, {0, q(1, 2)}})));
  // Just outside: 1 + 10⁻¹⁵ (indistinguishable from 1 in double arithmetic after rounding).
  BOOST_CHECK(!is_schur_stable(qmat({{1 + q(1, 1000000000000000L), 0}, {0, q(1, 2)}})));
  // A 3×3 companion matrix of (z − 1/2)(z + 1/2)(z + 1): root −1 exactly.
  // (z² − 1/4)(z + 1) = z³ + z² − z/4 − 1/4.
  const QMatrix comp = qmat({{-1, q(1, 4), q(1, 4)}, {1, 0, 0}, {0, 1, 0}});
  BOOST_CHECK(characteristic_polynomial(comp) == qvec({1, 1, q(-1, 4), q(-1, 4)}));
  BOOST_CHECK(!is_schur_stable(comp));
  // Polynomials directly.
  BOOST_CHECK(!is_schur_polynomial(qvec({1, 0, 1})));           // ±i
  BOOST_CHECK(is_schur_polynomial(qvec({1, 0, q(-1, 4)})));     // ±1/2
  BOOST_CHECK(is_schur_polynomial(qvec({1, q(-27, 10), q(243, 100), q(-729, 1000)})));  // (z − 0.9)³
  BOOST_CHECK(!is_schur_polynomial(qvec({1, 0, 0, -1})));       // cube roots of unity
  BOOST_CHECK(!is_schur_polynomial(qvec({1, q(-5, 2), 1})));    // roots 2 and 1/2
  BOOST_CHECK(!is_schur_polynomial(qvec({q(1, 2), q(-9, 10)}))); // root 1.8
  BOOST_CHECK(is_schur_polynomial(qvec({3})));                   // no roots
  BOOST_CHECK_THROW(is_schur_polynomial(qvec({0, 1})), std::invalid_argument);
  BOOST_CHECK_THROW(characteristic_polynomial(QMatrix(2, 3)), std::invalid_argument);
}

BOOST_AUTO_TEST_SUITE_END()
