// Closed-loop runs of the seven controllers (control/controllers.h, sim/closed_loop.h) on the
// reference example: closed-form fixed points, recursive feasibility from K_H, planted faults
// caught by the trajectory certificates, warm start and the Ipopt backend change nothing.
#include <boost/test/unit_test.hpp>

#include <Eigen/Eigenvalues>
#include <random>

#include "reference_fixture.h"
#include "test_polytope_util.h"
#include "tubecert/control/controllers.h"
#include "tubecert/design/tube_sets.h"
#include "tubecert/eval/checks.h"
#include "tubecert/invariance/certificates.h"
#include "tubecert/io/problem_file.h"
#include "tubecert/mpc/ipopt_qp.h"
#include "tubecert/mpc/solve_qp.h"

using namespace tubecert;
using control::ControllerKind;

namespace {

using Fixture = tubecert_test::ReferenceFixture;
using tubecert_test::reference;

Eigen::VectorXd vec2(double a, double b) {
  Eigen::VectorXd v(2);
  v << a, b;
  return v;
}

std::vector<Eigen::VectorXd> sample(const Polytope& P, int count, double shrink, unsigned seed) {
  return tubecert::test::sample_points(P, count, shrink, seed);
}

double max_trajectory_gap(const sim::ClosedLoopRun& a, const sim::ClosedLoopRun& b) {
  BOOST_REQUIRE_EQUAL(a.x.size(), b.x.size());
  double gap = 0;
  for (std::size_t k = 0; k < a.x.size(); ++k) gap = std::max(gap, (a.x[k] - b.x[k]).lpNorm<Eigen::Infinity>());
  return gap;
}

}  // namespace

BOOST_AUTO_TEST_CASE(rmpc_settles_at_the_fixed_point_of_its_linear_loop) {
  const Fixture& f = reference();
  const control::ControllerSuite suite(f.d, f.sets);
  const sim::ClosedLoopRun run = suite.run(ControllerKind::Rmpc, vec2(-3, -1));
  BOOST_REQUIRE(run.feasible);
  BOOST_TEST(run.all_certificates_hold());
  // Near the origin x̄0* = 0 and ū0* = 0, so v = K x and (k_m = 0) u = K x: the plant is
  // x+ = (A + bK + bθᵀ) x + b ξ with fixed point x* = (I − A_cl)⁻¹ b ξ (closed form).
  const Eigen::MatrixXd A = to_double(f.p.A);
  const Eigen::VectorXd b = to_double(f.p.b);
  const Eigen::MatrixXd A_cl = A + b * (f.d.rmpc.K_double + to_double(f.p.theta_true).transpose());
  const Eigen::VectorXd x_star = (Eigen::MatrixXd::Identity(2, 2) - A_cl).lu().solve(b * to_double(f.p.xi_true));
  const double rho = A_cl.eigenvalues().cwiseAbs().maxCoeff();
  BOOST_TEST(rho < 0.3);  // the loop contracts fast (about 0.26 here)
  // From the first step after which the plan stays at the origin, the distance to x* obeys
  // ‖x(N) − x*‖ ≤ ‖A_cl^(N−k0)‖₂ ‖x(k0) − x*‖ (up to the QP's solution accuracy).
  int k0 = -1;
  for (int k = static_cast<int>(run.steps.size()) - 1; k >= 0; --k) {
    if (run.steps[k].x0_star.norm() > 1e-7) break;
    k0 = k;
  }
  BOOST_REQUIRE(k0 >= 0);
  BOOST_REQUIRE(k0 < f.p.N - 3);  // a few steps of the linear loop at least
  Eigen::MatrixXd Ap = Eigen::MatrixXd::Identity(2, 2);
  for (int i = k0; i < f.p.N; ++i) Ap = A_cl * Ap;
  const double predicted = Ap.operatorNorm() * (run.x[k0] - x_star).norm();
  BOOST_TEST((run.x.back() - x_star).norm() <= predicted + 1e-7);
  BOOST_TEST((run.x.back() - x_star).norm() < 1e-3 * x_star.norm());
  BOOST_TEST(run.final_error == x_star.norm(), boost::test_tools::tolerance(1e-3));
}

BOOST_AUTO_TEST_CASE(rmpc_l1_reaches_the_origin_far_closer_than_rmpc) {
  const Fixture& f = reference();
  const control::ControllerSuite suite(f.d, f.sets);
  const sim::ClosedLoopRun rmpc = suite.run(ControllerKind::Rmpc, vec2(-3, -1));
  const sim::ClosedLoopRun l1 = suite.run(ControllerKind::RmpcL1, vec2(-3, -1));
  BOOST_REQUIRE(rmpc.feasible && l1.feasible);
  BOOST_TEST(l1.all_certificates_hold());
  BOOST_TEST(l1.final_error < 1e-2 * rmpc.final_error);
}

BOOST_AUTO_TEST_CASE(lqr_applies_its_gain_and_l1ac_sends_no_reference) {
  const Fixture& f = reference();
  const control::ControllerSuite suite(f.d, f.sets);
  const sim::ClosedLoopRun lqr = suite.run(ControllerKind::Lqr, vec2(0.5, 0.2));
  BOOST_REQUIRE(!lqr.u.empty());
  for (std::size_t k = 0; k < lqr.u.size(); ++k)
    BOOST_TEST(lqr.u[k] == (f.d.rmpc.K_double * lqr.x[k])(0), boost::test_tools::tolerance(1e-12));
  const sim::ClosedLoopRun l1ac = suite.run(ControllerKind::L1ac, vec2(0.5, 0.2));
  for (double v : l1ac.v) BOOST_TEST(v == 0.0);
  BOOST_TEST(lqr.certificates.empty());  // only the tube controllers claim anything
}

BOOST_AUTO_TEST_CASE(runs_from_K_H_stay_feasible_and_keep_their_tube) {
  const Fixture& f = reference();
  control::ControllerOptions opt;
  opt.record = sim::RecordLevel::Summary;
  const control::ControllerSuite suite(f.d, f.sets, opt);
  for (ControllerKind k : {ControllerKind::Rmpc, ControllerKind::RmpcL1}) {
    const Polytope& K_H = f.sets[control::model_of(k)].sets.K_H;
    int premise_failed = 0;
    for (const Eigen::VectorXd& x0 : sample(K_H, 60, 0.999, 7)) {
      const sim::ClosedLoopRun r = suite.run(k, x0);
      BOOST_TEST_CONTEXT(control::name(k) << " from " << x0.transpose()) {
        BOOST_TEST(r.completed);
        BOOST_TEST(r.feasible_outer);
        const sim::RunCertificate* w = r.certificate(sim::RunCertificateId::WinW);
        BOOST_REQUIRE(w);
        for (const sim::RunCertificate& c : r.certificates)
          if (c.name != sim::certificate_name(sim::RunCertificateId::WinW)) BOOST_TEST(c.holds, c.name << " margin " << c.margin);
        if (!w->holds) ++premise_failed;
        // Without the l1 layer w = b(θᵀx + ξ) ∈ W (M21a) whenever x ∈ X.
        if (k == ControllerKind::Rmpc) BOOST_TEST(w->holds);
      }
    }
    BOOST_TEST_MESSAGE(control::name(k) << ": runs with w(k) outside W: " << premise_failed);
  }
}

BOOST_AUTO_TEST_CASE(a_tube_smaller_than_the_rpi_set_is_caught) {
  Fixture f = reference();
  // Z shrunk tenfold: no longer robustly invariant (checked below); everything else as designed.
  const Polytope small = f.sets.rmpc.sets.Z.scale(Rational(1, 10));
  const QMatrix A_K = f.d.rmpc.A + f.d.rmpc.B * f.d.rmpc.K;
  BOOST_REQUIRE(!certify_sum_subset("A_K Z' ⊕ W ⊆ Z'", {{A_K, small}, {QMatrix(), f.d.rmpc.W}}, small, "Z'").holds);
  f.sets.rmpc.sets.Z = small;
  const control::ControllerSuite suite(f.d, f.sets);
  // From a point of K̄_H the nominal plan x̄0 = x0 is admissible whatever Z is.
  const Eigen::VectorXd x0 = sample(f.sets.rmpc.sets.K_bar.back(), 1, 0.9, 3).front();
  const sim::ClosedLoopRun r = suite.run(ControllerKind::Rmpc, x0);
  BOOST_REQUIRE(!r.steps.empty());
  BOOST_REQUIRE(r.steps.front().has_plan);
  const sim::RunCertificate* claim = r.certificate(sim::RunCertificateId::TubeClaim);
  const sim::RunCertificate* w = r.certificate(sim::RunCertificateId::WinW);
  BOOST_REQUIRE(claim && w);
  BOOST_TEST(w->holds);       // the premise holds ...
  BOOST_TEST(!claim->holds);  // ... and still the next state leaves the (too small) tube
  BOOST_TEST(claim->margin < 0);
  BOOST_TEST(!r.all_certificates_hold());
}

BOOST_AUTO_TEST_CASE(a_disturbance_set_too_small_fails_its_certificate) {
  Fixture f = reference();
  // W_ℓ1 shrunk to a fifth (a design error): the sets are recomputed for it, so the tube is
  // consistent with the wrong W_ℓ1 and only w(k) ∈ W_ℓ1 can tell.
  const Rational w = from_double(f.d.W_l1_experiment->inf) / 5;
  f.p.W_l1_given = HalfspaceSet::from_box(QVector::Constant(2, Rational(-w)), QVector::Constant(2, w));
  f.d = design::make_design(f.p);
  f.sets = design::compute_tube_sets(f.d);
  const control::ControllerSuite suite(f.d, f.sets);
  const sim::ClosedLoopRun r = suite.run(ControllerKind::RmpcL1, vec2(-3, -1));
  const sim::RunCertificate* wc = r.certificate(sim::RunCertificateId::WinW);
  BOOST_REQUIRE(wc);
  BOOST_TEST(!wc->holds);
  BOOST_TEST(!r.all_certificates_hold());
}

BOOST_AUTO_TEST_CASE(warm_start_and_the_ipopt_backend_do_not_change_the_runs) {
  const Fixture& f = reference();
  control::ControllerOptions cold;
  cold.warm_start = false;
  const control::ControllerSuite warm_suite(f.d, f.sets), cold_suite(f.d, f.sets, cold);
  for (ControllerKind k : {ControllerKind::Mpc, ControllerKind::Rmpc, ControllerKind::MpcL1, ControllerKind::RmpcL1}) {
    for (const Eigen::VectorXd& x0 : {vec2(-3, -1), vec2(4, 1.5), vec2(-4.5, 1.9)}) {
      const sim::ClosedLoopRun a = warm_suite.run(k, x0), b = cold_suite.run(k, x0);
      BOOST_TEST_CONTEXT(control::name(k) << " from " << x0.transpose()) {
        BOOST_TEST(a.feasible == b.feasible);
        BOOST_TEST(a.x.size() == b.x.size());
        if (a.x.size() == b.x.size()) BOOST_TEST(max_trajectory_gap(a, b) < 1e-9);
      }
    }
  }
  if (!mpc::ipopt_qp_available()) return;
  control::ControllerOptions ip;
  ip.backend = mpc::Backend::Ipopt;
  const control::ControllerSuite ipopt_suite(f.d, f.sets, ip);
  for (ControllerKind k : {ControllerKind::Mpc, ControllerKind::RmpcL1}) {
    const sim::ClosedLoopRun a = warm_suite.run(k, vec2(-3, -1)), b = ipopt_suite.run(k, vec2(-3, -1));
    BOOST_TEST(a.feasible == b.feasible);
    if (a.x.size() == b.x.size()) BOOST_TEST(max_trajectory_gap(a, b) < 1e-4);
  }
}

BOOST_AUTO_TEST_CASE(the_sparse_backend_gives_the_same_runs) {
  // Backend::Sparse (interior point on the non-condensed QP) against the dense active-set
  // solver on the four MPC controllers, from feasible starts and from an infeasible corner.
  const Fixture& f = reference();
  control::ControllerOptions sp;
  sp.backend = mpc::Backend::Sparse;
  const control::ControllerSuite dense_suite(f.d, f.sets), sparse_suite(f.d, f.sets, sp);
  for (ControllerKind k : {ControllerKind::Mpc, ControllerKind::Rmpc, ControllerKind::MpcL1, ControllerKind::RmpcL1}) {
    for (const Eigen::VectorXd& x0 : {vec2(-3, -1), vec2(4, 1.5), vec2(5, 2)}) {
      const sim::ClosedLoopRun a = dense_suite.run(k, x0), b = sparse_suite.run(k, x0);
      BOOST_TEST_CONTEXT(control::name(k) << " from " << x0.transpose()) {
        BOOST_TEST(a.feasible == b.feasible);
        BOOST_TEST(a.x.size() == b.x.size());
        if (a.x.size() == b.x.size()) BOOST_TEST(max_trajectory_gap(a, b) < 1e-6);
        BOOST_TEST(a.all_certificates_hold() == b.all_certificates_hold());
      }
    }
  }
}

BOOST_AUTO_TEST_CASE(an_interior_point_plan_is_kept_only_within_the_active_set_tolerance) {
  // Ipopt's "solved" is to its own tolerances; its plan may lie slightly outside the QP's rows.
  // The controller (controllers.cpp, check_plan: the Ipopt backend, the sparse backend and the
  // Ipopt fallback after an active-set failure) takes it exactly when its scaled violation, the
  // measure of ActiveSetOptions::feasibility_tolerance, is within that tolerance. The violation
  // is computed here independently, and the tolerance set on either side of it.
  if (!mpc::ipopt_qp_available()) return;
  const Fixture& f = reference();
  const Eigen::VectorXd x0 = vec2(-3, -1);
  control::ControllerOptions ip;
  ip.backend = mpc::Backend::Ipopt;
  const control::ControllerSuite probe(f.d, f.sets, ip);
  const mpc::MpcProblem& problem = *probe.problem(ControllerKind::Rmpc);
  const mpc::Qp qp = problem.make_qp(x0);
  const mpc::QpResult ipopt = mpc::solve_qp(qp, mpc::Backend::Ipopt, ip.qp);
  BOOST_REQUIRE(ipopt.status == mpc::QpStatus::Solved);
  const double violation = mpc::scaled_primal_violation(qp, ipopt.z);
  BOOST_TEST_MESSAGE("Ipopt's plan violates the first RMPC QP by " << violation << " (scaled)");
  BOOST_REQUIRE(violation > 0);  // else the refusing branch cannot be reached from here
  BOOST_REQUIRE(violation <= ip.qp.active_set.feasibility_tolerance);  // the default keeps it
  for (const double tolerance : {2 * violation, violation / 2}) {
    control::ControllerOptions opt = ip;
    opt.qp.active_set.feasibility_tolerance = tolerance;
    opt.exact_fallback = false;  // the refusal itself is tested here (the fallback: test_exact_plan.cpp)
    const control::ControllerSuite suite(f.d, f.sets, opt);
    const std::unique_ptr<sim::OuterController> outer = suite.make_outer(ControllerKind::Rmpc);
    const sim::OuterDecision dec = outer->decide(x0);
    BOOST_TEST_CONTEXT("feasibility tolerance " << tolerance) {
      const bool kept = tolerance >= violation;
      BOOST_TEST(dec.solved == kept);
      BOOST_TEST(dec.has_plan == kept);
      if (kept) {
        BOOST_TEST(dec.qp_status == "solved");
        // The plan is Ipopt's: its first nominal state is the one decoded from Ipopt's z.
        mpc::MpcSolution sol;
        problem.decode(ipopt.z, x0, sol);
        BOOST_TEST((dec.x0_star - sol.xbar0).lpNorm<Eigen::Infinity>() == 0.0);
      } else {
        BOOST_TEST(dec.qp_status == "numerical-failure");
        BOOST_TEST(dec.detail.find("Ipopt's solution violates") != std::string::npos, dec.detail);
      }
    }
  }
}

BOOST_AUTO_TEST_CASE(an_infeasible_start_ends_the_run_with_a_verified_verdict) {
  const Fixture& f = reference();
  const control::ControllerSuite suite(f.d, f.sets);
  // A corner of X: no input keeps the plant inside X̄ ⊕ Z from there.
  const sim::ClosedLoopRun r = suite.run(ControllerKind::Rmpc, vec2(5, 2));
  BOOST_TEST(!r.feasible);
  BOOST_REQUIRE(r.violation.has_value());
  BOOST_TEST(r.violation->constraint == "QP");
  BOOST_TEST(r.violation->step == 0);
  BOOST_TEST(r.violation->proven);
  // The start lies outside K_H: the exact fallback proves the tube QP itself infeasible.
  BOOST_TEST(r.violation->detail.find("(proven for the tube QP itself)") != std::string::npos, r.violation->detail);
  BOOST_TEST(!f.sets.rmpc.sets.K_H.contains(from_double(vec2(5, 2))));  // consistent with K_H
}

BOOST_AUTO_TEST_CASE(nothing_holds_by_default_and_an_unevaluated_run_certificate_says_so) {
  // tubecert/verdict.h: a verdict that nobody evaluated does not hold.
  BOOST_TEST(!Certificate{}.holds);
  BOOST_TEST(!sim::RunCertificate{}.holds);
  BOOST_TEST(!eval::CheckLine{}.holds);
  std::vector<Certificate> two(2);
  BOOST_TEST(all_hold(std::vector<Certificate>{}));
  two[0].holds = true;
  BOOST_TEST(!all_hold(two));
  two[1].holds = true;
  BOOST_TEST(all_hold(two));
  // A run whose first QP is infeasible evaluates no tube claim (there is no plan): that
  // certificate holds only vacuously, and says so by evaluations == 0; x(0) ∈ X was evaluated.
  const Fixture& f = reference();
  const control::ControllerSuite suite(f.d, f.sets);
  const sim::ClosedLoopRun r = suite.run(ControllerKind::Rmpc, vec2(5, 2));
  BOOST_REQUIRE(!r.feasible);
  const sim::RunCertificate* claim = r.certificate(sim::RunCertificateId::TubeClaim);
  BOOST_REQUIRE(claim != nullptr);
  BOOST_TEST(claim->evaluations == 0);
  BOOST_TEST(claim->holds);
  const sim::RunCertificate* in_X = r.certificate(sim::RunCertificateId::XinX);
  BOOST_REQUIRE(in_X != nullptr);
  BOOST_TEST(in_X->evaluations >= 1);
}
