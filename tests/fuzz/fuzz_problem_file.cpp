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

using tubecert_fuzz::require;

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
      require(canonical(m(i, j)), kHarness, what + " holds a non-canonical rational " + m(i, j).get_str());
}

void require_size(Eigen::Index got, Eigen::Index want, const std::string& what) {
  require(got == want, kHarness,
          what + ": size " + std::to_string(got) + ", the plant has n = " + std::to_string(want));
}

void check_set(const tubecert::HalfspaceSet& s, Eigen::Index n, const std::string& what) {
  require_size(s.A.cols(), n, what + ".A columns");
  require(s.A.rows() == s.b.size(), kHarness, what + ": A and b have different row counts");
  require(s.A.rows() >= 1, kHarness, what + ": no rows (an unbounded set was accepted)");
  require_canonical(s.A, what + ".A");
  require_canonical(s.b, what + ".b");
  require(s.box_lo.has_value() == s.box_hi.has_value(), kHarness, what + ": half a box");
  if (s.box_lo) {
    require_size(s.box_lo->size(), n, what + ".box_lo");
    require_size(s.box_hi->size(), n, what + ".box_hi");
    for (Eigen::Index j = 0; j < n; ++j)
      require((*s.box_lo)(j) <= (*s.box_hi)(j), kHarness, what + ": a box with lo > hi was accepted");
  }
}

void check_interval(const tubecert::Interval& iv, const std::string& what) {
  require(canonical(iv.lo) && canonical(iv.hi), kHarness, what + ": non-canonical bound");
  require(iv.lo <= iv.hi, kHarness, what + ": lo > hi was accepted");
}

// What a Problem that came out of the parser must satisfy (problem.h's header comment and
// the member comments): consistent dimensions, canonical exact data, values in range.
void check_problem(const tubecert::Problem& p) {
  const Eigen::Index n = p.n();
  require(n >= 1, kHarness, "a problem with n = 0 was accepted");
  require_size(p.A.cols(), n, "plant.A columns");
  require_size(p.b.size(), n, "plant.b");
  require_size(p.c.size(), n, "plant.c");
  require_size(p.k_m.size(), n, "plant.k_m");
  require_canonical(p.A, "plant.A");
  require_canonical(p.b, "plant.b");
  require_canonical(p.c, "plant.c");
  require_canonical(p.k_m, "plant.k_m");
  require(!p.b.isZero(), kHarness, "b = 0 was accepted (the pair (A, b) cannot be controllable)");

  check_set(p.X, n, "constraints.X");
  check_interval(p.U, "constraints.U");
  check_interval(p.V, "constraints.V");
  require(p.U.lo < 0 && p.U.hi > 0, kHarness, "0 is not interior to U");
  require(p.V.lo < 0 && p.V.hi > 0, kHarness, "0 is not interior to V");

  require_size(p.theta_lo.size(), n, "uncertainty.theta.lo");
  require_size(p.theta_hi.size(), n, "uncertainty.theta.hi");
  require_size(p.theta_true.size(), n, "uncertainty.theta_true");
  require_canonical(p.theta_lo, "theta.lo");
  require_canonical(p.theta_hi, "theta.hi");
  require_canonical(p.theta_true, "theta_true");
  for (Eigen::Index j = 0; j < n; ++j) {
    require(p.theta_lo(j) <= p.theta_hi(j), kHarness, "theta lo > hi was accepted");
    require(p.theta_lo(j) <= p.theta_true(j) && p.theta_true(j) <= p.theta_hi(j), kHarness,
            "theta_true outside the theta box was accepted");
  }
  check_interval(p.Xi, "uncertainty.xi");
  require(canonical(p.xi_true), kHarness, "xi_true not canonical");
  require(p.Xi.lo <= p.xi_true && p.xi_true <= p.Xi.hi, kHarness, "xi_true outside Xi was accepted");

  const auto& f = p.filter;
  const Eigen::Index k = f.order();
  require(f.Ac.cols() == k, kHarness, "filter A_c is not square");
  require(f.bc.size() == k && f.cc.size() == k, kHarness, "filter b_c / c_c do not match A_c");
  require_canonical(f.Ac, "filter A_c");
  require_canonical(f.bc, "filter b_c");
  require_canonical(f.cc, "filter c_c");
  require(canonical(f.dc), kHarness, "filter d_c not canonical");
  if (f.kind == tubecert::FilterSpec::Kind::FirstOrder) {
    require(k == 1, kHarness, "a first-order filter of order " + std::to_string(k));
    require(p.filter.omega > 0, kHarness, "omega <= 0 was accepted");
  }

  require_size(p.rho_hat0.size(), n + 1, "l1.rho_hat0 (n + 1)");
  require_size(p.lyap_R.rows(), n, "l1.lyapunov_R rows");
  require_size(p.lyap_R.cols(), n, "l1.lyapunov_R columns");
  require_size(p.cbar.size(), n, "l1.cbar");
  require(p.cbar(0) == 1, kHarness, "cbar is not monic");
  require_size(p.Q.rows(), n, "mpc.Q rows");
  require_size(p.Q.cols(), n, "mpc.Q columns");
  require_canonical(p.Q, "mpc.Q");
  require(p.Q == p.Q.transpose(), kHarness, "a non-symmetric Q was accepted");
  require(p.lyap_R == p.lyap_R.transpose(), kHarness, "a non-symmetric lyapunov_R was accepted");
  require(canonical(p.R) && p.R > 0, kHarness, "R <= 0 was accepted");
  require(p.N >= 1 && p.H >= 1, kHarness, "N or H below 1 was accepted");
  require(canonical(p.grid_step) && p.grid_step > 0, kHarness, "grid_step <= 0 was accepted");
  require(canonical(p.mrpi_epsilon) && p.mrpi_epsilon > 0, kHarness, "mrpi_epsilon <= 0 was accepted");
  require(!p.sublevels.empty(), kHarness, "no sublevels were accepted");
  for (std::size_t i = 0; i < p.sublevels.size(); ++i) {
    require(canonical(p.sublevels[i]) && p.sublevels[i] > 0, kHarness, "a sublevel <= 0 was accepted");
    if (i > 0) require(p.sublevels[i - 1] < p.sublevels[i], kHarness, "sublevels not increasing");
  }
  require(p.ball_sides >= 3, kHarness, "ball_sides below 3 was accepted");
  require(canonical(p.r_max) && p.r_max > 0, kHarness, "r_max <= 0 was accepted");
  if (p.trajectory_x0) {
    require_size(p.trajectory_x0->size(), n, "evaluation.trajectory_x0");
    const tubecert::QVector ax = p.X.A * *p.trajectory_x0;
    for (Eigen::Index i = 0; i < ax.size(); ++i)
      require(ax(i) <= p.X.b(i), kHarness, "trajectory_x0 outside X was accepted");
  }
  if (p.W_given) check_set(*p.W_given, n, "disturbance.W");
  if (p.W_l1_given) check_set(*p.W_l1_given, n, "disturbance.W_l1");
  require(p.source_file == kFileName, kHarness, "source_file is not the name given: " + p.source_file);
  require(!p.name.empty(), kHarness, "an empty problem name");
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
    require(std::string(e.what()).find(kFileName) != std::string::npos, kHarness,
            std::string("an InputError that does not name the file: ") + e.what());
    return 0;
  } catch (const std::exception& e) {
    require(false, kHarness, std::string("an exception other than InputError: ") + typeid(e).name() + ": " + e.what());
  } catch (...) {
    require(false, kHarness, "a non-std exception escaped parse_problem");
  }
  check_problem(problem);
  return 0;
}
