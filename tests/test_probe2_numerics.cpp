// Issue 24 ("Hardening, second probe"), items 6-8: numerical corners that gave internal errors
// or false diagnoses. Each case fails on the code before its fix (docs/reliability.md, "Second
// probe (issue 24)", "Numerics (items 6-8)"). The probe problems are tests/data/probe2/numerics_*.yaml,
// each examples/reference.yaml with one change.
#include <boost/test/unit_test.hpp>

#include <Eigen/Dense>
#include <cmath>
#include <initializer_list>
#include <string>

#include "cli_run.h"
#include "tubecert/lti/l1_norm.h"
#include "tubecert/lti/riccati.h"
#include "tubecert/lti/state_space.h"
#include "tubecert/lti/transfer_function.h"

using tubecert_test::CliRun;
using tubecert_test::run_cli;
using tubecert_test::run_shell;

namespace {

const std::string kProbe = std::string(TUBECERT_SOURCE_DIR) + "/tests/data/probe2/";

using tubecert_test::run_cli_stderr;

bool has(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

enum class Stream { Out, Err };

// Runs `tubecert <args>` and reads its stdout (Stream::Out) or stderr (Stream::Err): the exit
// status must be `status` and the text must hold each of `parts`. Returns the run, for more.
CliRun expect_run(Stream stream, const std::string& args, int status, std::initializer_list<std::string> parts) {
  const CliRun r = stream == Stream::Out ? run_cli(args) : run_cli_stderr(args);
  BOOST_TEST(r.status == status, args << ":\n" << r.out);
  for (const std::string& part : parts) BOOST_TEST(has(r.out, part), args << ": no \"" << part << "\" in\n" << r.out);
  return r;
}

// The companion matrix of z^(n-1) (z - a): what realize() makes of H1 (M16) of an (n-1)-state
// plant with the default c̄(z) = z^(n-2) and a first-order filter with pole a.
Eigen::MatrixXd companion_with_pole(int n, double a) {
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(n, n);
  A(0, 0) = a;
  for (int i = 1; i < n; ++i) A(i, i - 1) = 1.0;
  return A;
}

}  // namespace

// ---- item 6: no uncertainty ---------------------------------------------------------------

// Θ = {0}, Ξ = {0}: γ0* = 0 (ρ_max = 0 in (M13)). proofs-check and certify stopped with
// "set_gamma0: gamma0 must be positive" (exit 3); γ0 = 0 is the right value (ρ̂ ≡ ρ = 0, so
// x̃ ≡ 0) and every check holds at it.
BOOST_AUTO_TEST_CASE(a_plant_without_uncertainty_passes_proofs_check_and_certify) {
  const std::string file = kProbe + "numerics_no_uncertainty.yaml";
  expect_run(Stream::Out, "proofs-check " + file, 0,
             {"gamma0 = 0 (gamma0*), gamma0* = 0", "gamma0 >= gamma0*: yes",
              "violations of checks whose premise holds: 0 (all checks: 0)"});
  expect_run(Stream::Out, "certify " + file + " --no-adversarial --no-sweep", 0,
             {"PASS     proofs-check: every inequality of the l1 analysis", "certify PASSED"});
}

// ---- item 7: slow poles and high-order realisations ------------------------------------------

// Eigen's complex Schur iteration does not converge on these companion matrices (measured from
// 17 states on); dlyap threw "dlyap: Schur decomposition failed". It now triangularises the real
// Schur form instead, and the Lyapunov equation is solved to rounding.
BOOST_AUTO_TEST_CASE(dlyap_solves_high_order_companion_matrices) {
  for (int n : {17, 21}) {
    const Eigen::MatrixXd A = companion_with_pole(n, 0.05);
    const Eigen::MatrixXd Q = Eigen::MatrixXd::Identity(n, n);
    BOOST_TEST_CONTEXT("n = " << n) {
      Eigen::MatrixXd P;
      BOOST_REQUIRE_NO_THROW(P = tubecert::lti::dlyap(A, Q));
      BOOST_TEST(tubecert::lti::dlyap_residual(A, Q, P) <= 1e-14);
      BOOST_TEST((P - P.transpose()).norm() == 0.0);
    }
  }
  // The l1 norm that stopped the 20-state plant's `bounds`: 1/(z^16 (z - 0.05)) has the
  // impulse response 0.05^k delayed, norm 1/0.95.
  tubecert::lti::Polynomial den;
  den.coeffs = std::vector<double>(18, 0.0);
  den.coeffs[0] = 1.0;
  den.coeffs[1] = -0.05;  // z^17 - 0.05 z^16
  tubecert::lti::Polynomial num;
  num.coeffs = {1.0};
  const tubecert::lti::L1NormResult r = tubecert::lti::l1_norm(tubecert::lti::TransferFunction(num, den));
  BOOST_TEST(r.lower <= 1.0 / 0.95);
  BOOST_TEST(r.value >= 1.0 / 0.95 - 1e-15);
  BOOST_TEST(r.error_bound <= 1e-9);
}

// A filter pole within 1e-9 of the unit circle (ω = 1e-9 or 1.999999999): "l1_norm: not
// certified within max_terms … raise L1NormOptions::max_terms", an internal error naming a field
// no user can reach. Now a limit (exit 3) that names the norm, the pole and what to change.
BOOST_AUTO_TEST_CASE(a_filter_pole_near_the_unit_circle_is_a_limit_naming_it) {
  for (const char* which : {"small", "big"}) {
    const CliRun r = run_cli_stderr("bounds " + kProbe + "numerics_omega_" + which + ".yaml");
    BOOST_TEST_CONTEXT(which) {
      BOOST_TEST(r.status == 3, r.out);
      BOOST_TEST(has(r.out, "tubecert: limit: bounds: the l1 norm of G(z) = H(z)(1 - C(z)) (M10) was not certified "
                            "within the cap of 10000000 taps: its slowest pole, the filter pole 1 - omega = "),
                 r.out);
      BOOST_TEST(has(r.out, std::string(which) == "small" ? "1 - omega = 0.999999999 (l1.filter.first_order.omega = 1e-09)"
                                                           : "1 - omega = -0.999999999 (l1.filter.first_order.omega = 1.999999999)"),
                 r.out);
      BOOST_TEST(has(r.out, "is within 1e-09 of the unit circle"), r.out);
      BOOST_TEST(has(r.out, "change l1.filter"), r.out);
      BOOST_TEST(!has(r.out, "raise L1NormOptions::max_terms"), r.out);
      BOOST_TEST(!has(r.out, "internal error"), r.out);
    }
  }
  // The working end measured for the reference example: ω = 5e-6 is certified within the cap
  // (exit 1: Assumption A2 fails there, a finding with every bound reported).
  const CliRun edge = expect_run(Stream::Err, "bounds " + kProbe + "numerics_omega_edge.yaml", 1, {"tubecert: finding:"});
  BOOST_TEST(!has(edge.out, "limit"), edge.out);
}

// The caps as the library reports them: a TapLimitError (a CertificationError) carrying rho and
// the predicted taps, for the norm and for the free-response peak.
BOOST_AUTO_TEST_CASE(the_tap_cap_reports_rho_and_the_taps_needed) {
  tubecert::lti::L1NormOptions opt;
  opt.max_terms = 1000;
  const tubecert::lti::StateSpace g(Eigen::MatrixXd::Constant(1, 1, 0.999), Eigen::MatrixXd::Ones(1, 1),
                                    Eigen::MatrixXd::Ones(1, 1), Eigen::MatrixXd::Zero(1, 1));
  try {
    tubecert::lti::l1_norm(g, opt);
    BOOST_FAIL("l1_norm returned although 1000 taps cannot certify a pole 0.999");
  } catch (const tubecert::lti::TapLimitError& e) {
    BOOST_TEST(e.spectral_radius() == 0.999);
    BOOST_TEST(e.rho() >= 0.999);
    BOOST_TEST(e.rho() < 1.0);
    BOOST_TEST(e.taps_needed() > 1000.0);
    BOOST_TEST(e.taps_needed() < 1e6);
    BOOST_TEST(has(e.what(), "max_terms = 1000"));
  }
  Eigen::MatrixXd A(2, 2);
  A << 0.9999, 0, 0, 0.5;
  Eigen::VectorXd x0(2);
  x0 << 0, -2;  // the slow mode starts at 0: the peak is 2 at k = 0, the tail bound is large
  opt.max_terms = 10;
  BOOST_CHECK_THROW(tubecert::lti::free_response_peak(A, x0, opt), tubecert::lti::TapLimitError);
}

// An eigenvalue 0.9999 of A: the free-response peak of (M12) ran to max_terms = 10^7 ("not
// certified within max_terms") because the bound on its rounding errors alone (1.6e-10) exceeds
// the default tolerance 1e-10. It is now returned at the accuracy reached once no later step can
// raise it (50310 steps), with the accuracy in error_bound, and `bounds` notes it.
BOOST_AUTO_TEST_CASE(an_eigenvalue_near_one_gives_the_peak_at_the_accuracy_reached) {
  Eigen::MatrixXd A(2, 2);
  A << 0.9999, 0, 0, 0.5;
  Eigen::VectorXd x0(2);
  x0 << -5, -2;
  tubecert::lti::L1NormOptions opt;
  opt.tolerance = 1e-10;
  const tubecert::lti::L1NormResult r = tubecert::lti::free_response_peak(A, x0, opt);
  BOOST_TEST(r.lower <= 5.0);
  BOOST_TEST(r.value >= 5.0);
  BOOST_TEST(r.error_bound > 1e-10);  // the accuracy reached, above the tolerance, said so
  BOOST_TEST(r.error_bound < 1e-9);
  BOOST_TEST(r.terms < 1000000);
  BOOST_TEST(has(r.tail_bound, "the rounding bound alone exceeds it"));

  const CliRun b = expect_run(Stream::Err, "bounds " + kProbe + "numerics_eigenvalue_9999.yaml", 1,  // A2 fails: a finding
                              {"tubecert: note: an l1 norm or the free-response peak (M12) is certified to +-1.62e-10 only"});
  BOOST_TEST(!has(b.out, "max_terms"), b.out);
  BOOST_TEST(!has(b.out, "internal error"), b.out);
}

// ---- item 8: the MPC weights -----------------------------------------------------------------

// dlqr: a tiny R made the doubling diverge ("(A, B) is probably not stabilisable"); a huge one
// overflowed the definiteness test ("R must be positive definite"). The gain depends on the
// ratio only: common scaling gives the same K and P scaled.
BOOST_AUTO_TEST_CASE(dlqr_handles_weights_of_any_magnitude) {
  Eigen::MatrixXd A(2, 2), B(2, 1), Q(2, 2), R(1, 1);
  A << 1.0, 0.5, -0.5, -0.2;
  B << 0.5, 0.5;
  Q << 1.0, 0.0, 0.0, 0.1;
  R << 0.055;
  const tubecert::lti::LqrResult ref = tubecert::lti::dlqr(A, B, Q, R);
  for (double s : {1e-200, 1e200}) {
    BOOST_TEST_CONTEXT("scale " << s) {
      tubecert::lti::LqrResult sc;
      BOOST_REQUIRE_NO_THROW(sc = tubecert::lti::dlqr(A, B, s * Q, s * R));
      BOOST_TEST((sc.K - ref.K).norm() <= 1e-12 * ref.K.norm());
      BOOST_TEST((sc.P / s - ref.P).norm() <= 1e-12 * ref.P.norm());
    }
  }
  for (double r : {1e-20, 1e-300}) {
    BOOST_TEST_CONTEXT("R = " << r) {
      tubecert::lti::LqrResult cheap;
      BOOST_REQUIRE_NO_THROW(cheap = tubecert::lti::dlqr(A, B, Q, Eigen::MatrixXd::Constant(1, 1, r)));
      BOOST_TEST(cheap.closed_loop_radius < 1.0);
      BOOST_TEST(cheap.residual <= 1e-9);
    }
  }
  BOOST_REQUIRE_NO_THROW(tubecert::lti::dlqr(A, B, Q, Eigen::MatrixXd::Constant(1, 1, 1e200)));
}

// R = 1e-20 said "(A, B) is probably not stabilisable" (exit 3); it now runs, certificates and all.
BOOST_AUTO_TEST_CASE(a_tiny_input_weight_runs) {
  const CliRun r = expect_run(Stream::Out, "simulate " + kProbe + "numerics_R_1e-20.yaml", 0, {});
  BOOST_TEST(!has(r.out, "[FAIL]"), r.out);
  // The upper end of the documented range runs too.
  expect_run(Stream::Out, "simulate " + kProbe + "numerics_R_1e10.yaml", 0, {});
}

// R = 1e20 ended in "QP: H must be positive definite" and R = 1e200 in "dlqr: R must be positive
// definite" (exit 3). Above 1e10 times Q's largest diagonal entry the tube QP cannot be solved
// in double: refused at validation (exit 2) with the range.
BOOST_AUTO_TEST_CASE(an_input_weight_beyond_the_range_is_refused_with_it) {
  for (const char* r : {"1e20", "1e200"}) {
    const CliRun s = run_cli_stderr("simulate " + kProbe + "numerics_R_" + r + ".yaml");
    BOOST_TEST_CONTEXT(r) {
      BOOST_TEST(s.status == 2, s.out);
      BOOST_TEST(has(s.out, std::string("numerics_R_") + r +
                                ".yaml: mpc.R: expected a number at most 1e10 times the largest diagonal entry of "
                                "mpc.Q (1), so that the MPC QPs stay well-conditioned"),
                 s.out);
    }
  }
}

// Q = 0 passed validation and `sets`, then `simulate` ended with "the condensed Hessian … is not
// positive definite" (exit 3): the tube MPC's cost does not depend on x̄0. So does any Q with
// (A_m, Q) unobservable. Refused at validation, naming observability.
BOOST_AUTO_TEST_CASE(a_state_weight_the_tube_cost_cannot_see_is_refused) {
  expect_run(Stream::Err, "sets " + kProbe + "numerics_Q_zero.yaml", 2,
             {"mpc.Q: expected a weight with (A_m, Q) observable", "got rank 0 of 2 (Q = 0)"});
  expect_run(Stream::Err, "simulate " + kProbe + "numerics_Q_unobservable.yaml", 2,
             {"mpc.Q: expected a weight with (A_m, Q) observable", "got rank 1 of 2"});
}
