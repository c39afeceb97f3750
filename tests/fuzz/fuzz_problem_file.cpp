// libFuzzer harness: the problem-file parser, io::parse_problem (YAML text -> validated Problem).
//
// Oracle. Any byte string either
//   - parses into a Problem, which must then satisfy what validate_problem promises and the
//     rest of the library relies on (the checks in check_problem below), or
//   - is refused with tubecert::InputError, the parser's one documented error type, whose
//     message must name the file it was given.
// Any other exception, a crash, a sanitizer report or a hang (libFuzzer's -timeout) is a
// finding.
#include <cstddef>
#include <cstdint>
#include <exception>
#include <sstream>
#include <string>
#include <typeinfo>


#include "fuzz_util.h"
#include "tubecert/io/problem_file.h"
#include "tubecert/problem.h"

namespace {

constexpr const char* kHarness = "fuzz_problem_file";
constexpr const char* kFileName = "fuzz-input.yaml";

// GMP needs reduced fractions with positive denominators for ==, < and hashing (the trap in
// rational.h); every Rational the parser hands out must be canonical.
bool canonical(const tubecert::Rational& q) {
  if (sgn(q.get_den()) <= 0) return false;
  mpz_class g;
  mpz_gcd(g.get_mpz_t(), q.get_num().get_mpz_t(), q.get_den().get_mpz_t());
  return g == 1;
}

template <class M>
void require_canonical(const Eigen::MatrixBase<M>& m, const std::string& what) {
  for (Eigen::Index i = 0; i < m.rows(); ++i)
    for (Eigen::Index j = 0; j < m.cols(); ++j)
      FUZZ_REQUIRE(canonical(m(i, j)), what + " holds a non-canonical rational " + m(i, j).get_str());
}

void require_size(Eigen::Index got, Eigen::Index want, const std::string& what) {
  FUZZ_REQUIRE(got == want, what + ": size " + std::to_string(got) + ", the plant has n = " + std::to_string(want));
}

void check_set(const tubecert::HalfspaceSet& s, Eigen::Index n, const std::string& what) {
  require_size(s.A.cols(), n, what + ".A columns");
  FUZZ_REQUIRE(s.A.rows() == s.b.size(), what + ": A and b have different row counts");
  FUZZ_REQUIRE(s.A.rows() >= 1, what + ": no rows (an unbounded set was accepted)");
  require_canonical(s.A, what + ".A");
  require_canonical(s.b, what + ".b");
  FUZZ_REQUIRE(s.box_lo.has_value() == s.box_hi.has_value(), what + ": half a box");
  if (s.box_lo) {
    require_size(s.box_lo->size(), n, what + ".box_lo");
    require_size(s.box_hi->size(), n, what + ".box_hi");
    for (Eigen::Index j = 0; j < n; ++j)
      FUZZ_REQUIRE((*s.box_lo)(j) <= (*s.box_hi)(j), what + ": a box with lo > hi was accepted");
  }
}

void check_interval(const tubecert::Interval& iv, const std::string& what) {
  FUZZ_REQUIRE(canonical(iv.lo) && canonical(iv.hi), what + ": non-canonical bound");
  FUZZ_REQUIRE(iv.lo <= iv.hi, what + ": lo > hi was accepted");
}

// What a Problem that came out of the parser must satisfy (problem.h's header comment and
// the member comments): consistent dimensions, canonical exact data, values in range.
void check_problem(const tubecert::Problem& p) {
  const Eigen::Index n = p.n();
  FUZZ_REQUIRE(n >= 1, "a problem with n = 0 was accepted");
  require_size(p.A.cols(), n, "plant.A columns");
  require_size(p.b.size(), n, "plant.b");
  require_size(p.c.size(), n, "plant.c");
  require_size(p.k_m.size(), n, "plant.k_m");
  require_canonical(p.A, "plant.A");
  require_canonical(p.b, "plant.b");
  require_canonical(p.c, "plant.c");
  require_canonical(p.k_m, "plant.k_m");
  FUZZ_REQUIRE(!p.b.isZero(), "b = 0 was accepted (the pair (A, b) cannot be controllable)");

  check_set(p.X, n, "constraints.X");
  check_interval(p.U, "constraints.U");
  check_interval(p.V, "constraints.V");
  FUZZ_REQUIRE(p.U.lo < 0 && p.U.hi > 0, "0 is not interior to U");
  FUZZ_REQUIRE(p.V.lo < 0 && p.V.hi > 0, "0 is not interior to V");

  require_size(p.theta_lo.size(), n, "uncertainty.theta.lo");
  require_size(p.theta_hi.size(), n, "uncertainty.theta.hi");
  require_size(p.theta_true.size(), n, "uncertainty.theta_true");
  require_canonical(p.theta_lo, "theta.lo");
  require_canonical(p.theta_hi, "theta.hi");
  require_canonical(p.theta_true, "theta_true");
  for (Eigen::Index j = 0; j < n; ++j) {
    FUZZ_REQUIRE(p.theta_lo(j) <= p.theta_hi(j), "theta lo > hi was accepted");
    FUZZ_REQUIRE(p.theta_lo(j) <= p.theta_true(j) && p.theta_true(j) <= p.theta_hi(j),
                 "theta_true outside the theta box was accepted");
  }
  check_interval(p.Xi, "uncertainty.xi");
  FUZZ_REQUIRE(canonical(p.xi_true), "xi_true not canonical");
  FUZZ_REQUIRE(p.Xi.lo <= p.xi_true && p.xi_true <= p.Xi.hi, "xi_true outside Xi was accepted");

  const auto& f = p.filter;
  const Eigen::Index k = f.order();
  FUZZ_REQUIRE(f.Ac.cols() == k, "filter A_c is not square");
  FUZZ_REQUIRE(f.bc.size() == k && f.cc.size() == k, "filter b_c / c_c do not match A_c");
  require_canonical(f.Ac, "filter A_c");
  require_canonical(f.bc, "filter b_c");
  require_canonical(f.cc, "filter c_c");
  FUZZ_REQUIRE(canonical(f.dc), "filter d_c not canonical");
  if (f.kind == tubecert::FilterSpec::Kind::FirstOrder) {
    FUZZ_REQUIRE(k == 1, "a first-order filter of order " + std::to_string(k));
    FUZZ_REQUIRE(p.filter.omega > 0, "omega <= 0 was accepted");
  }

  require_size(p.rho_hat0.size(), n + 1, "l1.rho_hat0 (n + 1)");
  require_size(p.lyap_R.rows(), n, "l1.lyapunov_R rows");
  require_size(p.lyap_R.cols(), n, "l1.lyapunov_R columns");
  require_size(p.cbar.size(), n, "l1.cbar");
  FUZZ_REQUIRE(p.cbar(0) == 1, "cbar is not monic");
  require_size(p.Q.rows(), n, "mpc.Q rows");
  require_size(p.Q.cols(), n, "mpc.Q columns");
  require_canonical(p.Q, "mpc.Q");
  FUZZ_REQUIRE(p.Q == p.Q.transpose(), "a non-symmetric Q was accepted");
  FUZZ_REQUIRE(p.lyap_R == p.lyap_R.transpose(), "a non-symmetric lyapunov_R was accepted");
  FUZZ_REQUIRE(canonical(p.R) && p.R > 0, "R <= 0 was accepted");
  FUZZ_REQUIRE(p.N >= 1 && p.H >= 1, "N or H below 1 was accepted");
  FUZZ_REQUIRE(canonical(p.grid_step) && p.grid_step > 0, "grid_step <= 0 was accepted");
  FUZZ_REQUIRE(canonical(p.mrpi_epsilon) && p.mrpi_epsilon > 0, "mrpi_epsilon <= 0 was accepted");
  FUZZ_REQUIRE(!p.sublevels.empty(), "no sublevels were accepted");
  for (std::size_t i = 0; i < p.sublevels.size(); ++i) {
    FUZZ_REQUIRE(canonical(p.sublevels[i]) && p.sublevels[i] > 0, "a sublevel <= 0 was accepted");
    if (i > 0) FUZZ_REQUIRE(p.sublevels[i - 1] < p.sublevels[i], "sublevels not increasing");
  }
  FUZZ_REQUIRE(p.ball_sides >= 3, "ball_sides below 3 was accepted");
  FUZZ_REQUIRE(canonical(p.r_max) && p.r_max > 0, "r_max <= 0 was accepted");
  if (p.trajectory_x0) {
    require_size(p.trajectory_x0->size(), n, "evaluation.trajectory_x0");
    const tubecert::QVector ax = p.X.A * *p.trajectory_x0;
    for (Eigen::Index i = 0; i < ax.size(); ++i)
      FUZZ_REQUIRE(ax(i) <= p.X.b(i), "trajectory_x0 outside X was accepted");
  }
  if (p.W_given) check_set(*p.W_given, n, "disturbance.W");
  if (p.W_l1_given) check_set(*p.W_l1_given, n, "disturbance.W_l1");
  FUZZ_REQUIRE(p.source_file == kFileName, "source_file is not the name given: " + p.source_file);
  FUZZ_REQUIRE(!p.name.empty(), "an empty problem name");
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  // load_problem refuses files above this size before parsing; parse_problem is the text
  // path behind it, so stay within what a file can deliver.
  if (size > tubecert::io::kMaxProblemFileBytes) return 0;
  const std::string text(reinterpret_cast<const char*>(data), size);
  tubecert::Problem problem;
  try {
    problem = tubecert::io::parse_problem(text, kFileName);
  } catch (const tubecert::InputError& e) {
    // The documented refusal. Its message must say which file it is about.
    FUZZ_REQUIRE(std::string(e.what()).find(kFileName) != std::string::npos,
                 std::string("an InputError that does not name the file: ") + e.what());
    return 0;
  } catch (const std::exception& e) {
    FUZZ_REQUIRE(false, std::string("an exception other than InputError: ") + typeid(e).name() + ": " + e.what());
  } catch (...) {
    FUZZ_REQUIRE(false, "a non-std exception escaped parse_problem");
  }
  check_problem(problem);
  return 0;
}
