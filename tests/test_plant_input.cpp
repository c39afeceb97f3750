// The plant input in the tube (docs/method.md "The plant input in the tube"): Pre with mixed
// state–input rows by hand and against independent methods, the set bundle's identities, the
// input-error estimate E_u against a direct recomputation, and closed-loop runs whose plant
// input must stay in U (and must leave it when the tube covers only v).
#include <boost/test/unit_test.hpp>

#include <algorithm>
#include <cmath>
#include <random>
#include <string>

#include "cli_run.h"
#include "test_polytope_util.h"
#include "tubecert/control/controllers.h"
#include "tubecert/design/tube_sets.h"
#include "tubecert/eval/disturbance.h"
#include "tubecert/invariance/certificates.h"
#include "tubecert/invariance/errors.h"
#include "tubecert/invariance/pre.h"
#include "tubecert/invariance/set_bundle.h"
#include "tubecert/io/problem_file.h"
#include "tubecert/mpc/solve_qp.h"
#include "tubecert/mpc/sparse_mpc.h"

using namespace tubecert;
using tubecert::test::mat;
using tubecert::test::qq;

namespace {

Polytope interval(const Rational& lo, const Rational& hi) {
  return Polytope::box(QVector::Constant(1, lo), QVector::Constant(1, hi));
}

// The rows a (P_x x + P_u u) <= b of "P_x x + P_u u ∈ [lo, hi]" for one input.
MixedRows band(const QMatrix& Px, const Rational& Pu, const Rational& lo, const Rational& hi) {
  MixedRows r;
  r.Px = QMatrix(2, Px.cols());
  r.Px.row(0) = Px.row(0);
  r.Px.row(1) = -Px.row(0);
  r.Pu = mat({{Pu}, {Rational(-Pu)}});
  r.p = QVector(2);
  r.p << hi, Rational(-lo);
  return r;
}

const std::string kPendulum = std::string(TUBECERT_SOURCE_DIR) + "/tests/data/pendulum_eu.yaml";

}  // namespace

BOOST_AUTO_TEST_SUITE(pre_with_mixed_rows)

// x+ = x + u, S = U = [−1, 1], inside [−10, 10], and the mixed constraint |u − 2x| <= 1: the
// input must lie in [2x − 1, 2x + 1] ∩ [−1, 1] ∩ [−1 − x, 1 − x], non-empty iff |x| <= 2/3
// (for x >= 0 the binding pair is 2x − 1 <= 1 − x). Without the mixed rows Pre is [−2, 2].
BOOST_AUTO_TEST_CASE(scalar_case_by_hand) {
  const QMatrix A = mat({{1}}), B = mat({{1}});
  const Polytope S = interval(-1, 1), U = interval(-1, 1), X = interval(-10, 10);
  const MixedRows m = band(mat({{-2}}), 1, -1, 1);
  BOOST_TEST((pre_set(S, A, B, U, X) == interval(-2, 2)));
  BOOST_TEST((pre_set(S, A, B, U, X, m) == interval(qq(-2, 3), qq(2, 3))));
  BOOST_TEST((pre_set_by_vertices(S, A, B, U, X, m) == interval(qq(-2, 3), qq(2, 3))));
  // The certificates see the mixed rows: the exact set passes both ways, a set 1/100 wider
  // fails "⊆ Pre" and a set 1/100 narrower fails "Pre ⊆".
  BOOST_TEST(certify_subset_of_pre("in", interval(qq(-2, 3), qq(2, 3)), S, A, B, U, X, m).holds);
  BOOST_TEST(certify_pre_subset_of("out", S, A, B, U, X, interval(qq(-2, 3), qq(2, 3)), m).holds);
  const Certificate wide = certify_subset_of_pre("in", interval(qq(-2, 3), qq(2, 3) + qq(1, 100)), S, A, B, U, X, m);
  BOOST_TEST(!wide.holds);
  BOOST_TEST(!certify_pre_subset_of("out", S, A, B, U, X, interval(qq(-2, 3), qq(2, 3) - qq(1, 100)), m).holds);
  // Without the rows the wider set is fine: the certificate really used them.
  BOOST_TEST(certify_subset_of_pre("in", interval(qq(-2, 3), qq(2, 3) + qq(1, 100)), S, A, B, U, X).holds);
}

// With P_x = 0 the mixed rows are an input constraint: Pre with U and the rows u ∈ [a, b]
// equals Pre with U ∩ [a, b] (an identity), and elimination equals vertex enumeration with
// general mixed rows (two independent methods), on random instances.
BOOST_AUTO_TEST_CASE(identities_and_two_methods_on_random_instances) {
  std::mt19937 rng(7171);
  std::uniform_int_distribution<int> d(-12, 12);
  int checked = 0;
  for (int trial = 0; trial < 24; ++trial) {
    QMatrix A(2, 2), B(2, 1);
    for (int i = 0; i < 2; ++i) {
      for (int j = 0; j < 2; ++j) A(i, j) = qq(d(rng), 8);
      B(i, 0) = qq(d(rng), 6);
    }
    QMatrix V(6, 2);
    for (int i = 0; i < 6; ++i) V.row(i) << qq(d(rng), 4), qq(d(rng), 4);
    const Polytope S = Polytope::from_vertices(V);
    if (S.is_empty() || S.num_facets() < 3) continue;
    const Polytope U = interval(qq(-3, 2), qq(5, 4));
    const Polytope X = Polytope::box(QVector::Constant(2, Rational(-4)), QVector::Constant(2, Rational(4)));
    const Rational a = qq(-1 - (d(rng) + 12) % 4, 3), b = qq(1 + (d(rng) + 12) % 4, 5);
    const MixedRows input_only = band(QMatrix::Zero(1, 2), 1, a, b);
    const Polytope narrowed = U.intersect(interval(a, b));
    BOOST_TEST_CONTEXT("trial " << trial) {
      BOOST_TEST((pre_set(S, A, B, U, X, input_only) == pre_set(S, A, B, narrowed, X)));
      const MixedRows general = band(mat({{qq(d(rng), 5), qq(d(rng), 7)}}), qq(1 + (d(rng) + 12) % 3, 2), -1, 1);
      const Polytope p1 = pre_set(S, A, B, U, X, general);
      const Polytope p2 = pre_set_by_vertices(S, A, B, U, X, general);
      BOOST_TEST((p1 == p2));
      BOOST_TEST((p1 == p1.intersect(pre_set(S, A, B, U, X))));  // the rows only remove states
      if (!p1.is_empty()) {
        BOOST_TEST(certify_subset_of_pre("in", p1, S, A, B, U, X, general).holds);
        BOOST_TEST(certify_pre_subset_of("out", S, A, B, U, X, p1, general).holds);
      }
    }
    ++checked;
  }
  BOOST_TEST(checked >= 15);
}

BOOST_AUTO_TEST_CASE(mixed_rows_of_the_wrong_shape_are_refused) {
  const QMatrix A = mat({{1}}), B = mat({{1}});
  MixedRows bad = band(mat({{1}}), 1, -1, 1);
  bad.Pu = mat({{1}});  // one row for two offsets
  BOOST_CHECK_THROW(pre_set(interval(-1, 1), A, B, interval(-1, 1), interval(-2, 2), bad), std::invalid_argument);
}

BOOST_AUTO_TEST_SUITE_END()

BOOST_AUTO_TEST_SUITE(plant_input_sets)

// A plant input u = v (P_x = 0, P_v = 1, no E) bounded by the model's own V: Ū = V ⊖ K Z = V̄,
// so every set is exactly the set without it, and the two extra certificates hold.
BOOST_AUTO_TEST_CASE(a_plant_input_equal_to_v_changes_no_set) {
  const Problem p = io::load_problem(std::string(TUBECERT_SOURCE_DIR) + "/examples/reference.yaml");
  design::DesignOptions off;
  off.plant_input_in_tube = false;
  const design::Design d = design::make_design(p, off);
  SetModel plain = d.rmpc.set_model();
  BOOST_REQUIRE(!plain.plant_input);
  SetModel with = plain;
  PlantInputModel pi;
  pi.Px = QMatrix::Zero(1, 2);
  pi.Pv = mat({{1}});
  pi.U = plain.U;
  with.plant_input = pi;
  const SetBundle a = compute_set_bundle(plain), b = compute_set_bundle(with);
  BOOST_REQUIRE(b.U_plant_bar.has_value());
  BOOST_TEST((*b.U_plant_bar == a.U_bar));
  BOOST_TEST((b.Xf_bar == a.Xf_bar));
  BOOST_REQUIRE(a.K_bar.size() == b.K_bar.size());
  for (std::size_t j = 0; j < a.K_bar.size(); ++j) BOOST_TEST((a.K_bar[j] == b.K_bar[j]), "j = " << j);
  BOOST_TEST((a.K_H == b.K_H));
  BOOST_TEST(b.certificates.size() == a.certificates.size() + 2);
  BOOST_TEST(b.all_certificates_hold());
}

// On the pendulum (k_m = [20, 6]) the plant-input tube is a real constraint: Ū is strictly
// inside U, every set certificate holds, K̄_H is smaller than without it, and a planted wrong
// Ū (one that ignores the tube part) fails "Ū ⊕ (K − k_mᵀ) Z ⊆ U".
BOOST_AUTO_TEST_CASE(the_pendulum_tube_carries_the_plant_input) {
  const Problem p = io::load_problem(kPendulum);
  const design::Design d = design::make_design(p);
  BOOST_REQUIRE(d.rmpc.plant_input.has_value());
  BOOST_REQUIRE(d.rmpc_l1.plant_input.has_value());
  BOOST_TEST(d.rmpc_l1.plant_input->E.has_value());
  const SetModel m = d.rmpc.set_model();
  const SetBundle s = compute_set_bundle(m);
  BOOST_TEST(s.all_certificates_hold());
  BOOST_REQUIRE(s.U_plant_bar.has_value());
  const auto [lo, hi] = s.U_plant_bar->bounding_box();
  BOOST_TEST((lo(0) > p.U.lo && hi(0) < p.U.hi));
  SetModel off = m;
  off.plant_input.reset();
  const SetBundle s_off = compute_set_bundle(off);
  BOOST_TEST(s.K_bar.back().volume() < s_off.K_bar.back().volume());
  SetBundle planted = s;
  planted.U_plant_bar = design::to_polytope(p.U);
  bool failed = false;
  for (const Certificate& c : certify_set_bundle(m, planted))
    if (c.name.rfind("Ū ⊕ (K − k_mᵀ) Z ⊆ U", 0) == 0) failed = !c.holds;
  BOOST_TEST(failed);
}

// Before any set is computed: an error set E that alone is as wide as U leaves no room for the
// tube part (Z ⊇ W), so compute_set_bundle reports it without the mRPI search; one a little
// narrower passes that check (and then fails, or not, on the real Z).
BOOST_AUTO_TEST_CASE(an_error_set_wider_than_U_is_a_finding_before_any_set) {
  const Problem p = io::load_problem(kPendulum);
  const design::Design d = design::make_design(p);
  SetModel m = d.rmpc_l1.set_model();
  BOOST_REQUIRE(m.plant_input.has_value());
  m.plant_input->E = interval(-3, 3);  // U = [−3, 3]: with any tube part, wider than U
  try {
    compute_set_bundle(m);
    BOOST_FAIL("expected an InvarianceError");
  } catch (const InvarianceError& e) {
    BOOST_TEST(std::string(e.what()).find("is empty before any set is computed") != std::string::npos, e.what());
  }
  m.plant_input->E = interval(qq(-1, 10), qq(1, 10));
  BOOST_CHECK_NO_THROW(compute_set_bundle(m));
}

BOOST_AUTO_TEST_SUITE_END()

BOOST_AUTO_TEST_SUITE(tightening_budget)

// n >= 3: X̄ and Ū stay exact within the bit budget and are rounded beyond it; the report's
// number is the exact offsets' bit length, and the rounded sets are inside the exact ones.
BOOST_AUTO_TEST_CASE(exact_within_the_budget_rounded_beyond_it) {
  const Problem p = io::load_problem(std::string(TUBECERT_SOURCE_DIR) + "/examples/double_integrator4.yaml");
  const design::Design d = design::make_design(p);
  const SetModel m = d.rmpc.set_model();
  SetBundleOptions exact;
  exact.tightening_bit_budget = 100000;
  const SetBundle a = compute_set_bundle(m, exact);
  BOOST_TEST(a.tightening_round_bits == 0);
  BOOST_TEST(a.tightening_exact_bits > 1);
  BOOST_TEST(a.tightening_exact_bits == std::max(max_bit_length(a.X_bar.b()), max_bit_length(a.U_bar.b())));
  SetBundleOptions tight;
  tight.tightening_bit_budget = a.tightening_exact_bits - 1;  // one bit short: rounded
  const SetBundle b = compute_set_bundle(m, tight);
  BOOST_TEST(b.tightening_round_bits == 40);
  BOOST_TEST(b.tightening_exact_bits == a.tightening_exact_bits);
  BOOST_TEST(a.X_bar.contains(b.X_bar));
  BOOST_TEST(a.K_bar.back().contains(b.K_bar.back()));
  BOOST_TEST(b.all_certificates_hold());
  tight.tightening_bit_budget = a.tightening_exact_bits;  // exactly at the budget: exact
  BOOST_TEST(compute_set_bundle(m, tight).tightening_round_bits == 0);
}

BOOST_AUTO_TEST_SUITE_END()

BOOST_AUTO_TEST_SUITE(input_error_estimate)

// The experiment's E_u is the extreme of u_a(k) − k_g r(k) over its own runs: recomputed here
// run by run from simulate_scenario, it must agree exactly (the same doubles), and the attaining
// scenario must reproduce the extreme.
BOOST_AUTO_TEST_CASE(the_experiment_records_the_extremes_of_its_runs) {
  const Problem p = io::load_problem(kPendulum);
  const eval::DisturbanceSetup setup = eval::DisturbanceSetup::from_problem(p);
  const eval::ExperimentResult ex = eval::run_experiment(setup);
  double lo = INFINITY, hi = -INFINITY;
  int runs = 0;
  for (Eigen::Index v = 0; v < setup.X_vertices.rows(); ++v)
    for (double sign : {1.0, -1.0})
      for (double t0 : {setup.theta_lo(0), setup.theta_hi(0)})
        for (double t1 : {setup.theta_lo(1), setup.theta_hi(1)})
          for (double xi : {setup.xi_lo, setup.xi_hi}) {
            eval::Scenario s;
            s.x0 = setup.X_vertices.row(v).transpose();
            s.theta = Eigen::Vector2d(t0, t1);
            s.xi = xi;
            s.r.assign(static_cast<std::size_t>(ex.steps), sign * ex.r_max);
            const sim::L1Run run = eval::simulate_scenario(setup, s);
            for (std::size_t k = 0; k < run.u_a.size(); ++k) {
              const double e = run.u_a[k] - setup.design.k_g * run.r[k];  // independently of eval::input_error
              lo = std::min(lo, e);
              hi = std::max(hi, e);
            }
            ++runs;
          }
  BOOST_TEST(runs == ex.runs);
  BOOST_TEST(ex.e_u.lo == lo);
  BOOST_TEST(ex.e_u.hi == hi);
  BOOST_TEST(ex.e_u.max_abs() == std::max(-lo, hi));
  const sim::L1Run again = eval::simulate_scenario(setup, ex.e_u.at_hi.scenario);
  const auto k = static_cast<std::size_t>(ex.e_u.at_hi.step);
  BOOST_TEST(again.u_a[k] - setup.design.k_g * again.r[k] == hi);
  // r_max defaults to the bound of V (r is the outer signal), here 0.5, not U's 3.
  BOOST_TEST(ex.r_max == 0.5);
}

BOOST_AUTO_TEST_SUITE_END()

BOOST_AUTO_TEST_SUITE(plant_input_runs)

// RMPC from states of K_H keeps the plant input in U at every step (the seventh run
// certificate holds); with the tube covering only v (plant_input_in_tube off) some run from
// that tube's K_H leaves U and the certificate "u(k) ∈ U" fails.
BOOST_AUTO_TEST_CASE(runs_from_K_H_keep_the_plant_input_in_U_only_with_the_plant_input_tube) {
  const Problem p = io::load_problem(kPendulum);
  for (bool on : {true, false}) {
    design::DesignOptions o;
    o.plant_input_in_tube = on;
    const design::Design d = design::make_design(p, o);
    const design::ModelSets sets = design::compute_tube_sets(d);
    const control::ControllerSuite suite(d, sets);
    const Polytope& K_H = sets.rmpc.sets.K_H;
    // Points of K_H: its vertices pulled 1/10 of the way towards its vertex centroid.
    const QMatrix& V = K_H.vertices();
    const QVector c = V.colwise().sum().transpose() / Rational(static_cast<long>(V.rows()));
    int runs = 0, u_failed = 0;
    for (Eigen::Index i = 0; i < V.rows(); i += std::max<Eigen::Index>(1, V.rows() / 24)) {
      const QVector x = c + (V.row(i).transpose() - c) * qq(9, 10);
      const Eigen::VectorXd x0 = to_double(x);
      const sim::ClosedLoopRun run = suite.run(control::ControllerKind::Rmpc, x0);
      const sim::RunCertificate* u = run.certificate(sim::RunCertificateId::UinU);
      BOOST_REQUIRE(u != nullptr);
      ++runs;
      if (!u->holds) ++u_failed;
      if (on) {
        BOOST_TEST(run.all_certificates_hold(), "x0 = " << x0.transpose());
        BOOST_TEST(u->evaluations > 0);
      }
    }
    BOOST_TEST(runs >= 10);
    if (on) BOOST_TEST(u_failed == 0);
    else BOOST_TEST(u_failed > 0);
  }
}

// The mixed rows in the non-condensed QP (sparse backend) and in Ipopt's: the same plan as the
// active-set solver's at states inside K_H where the plant-input rows are active.
BOOST_AUTO_TEST_CASE(the_backends_agree_with_the_mixed_rows) {
  const Problem p = io::load_problem(kPendulum);
  const design::Design d = design::make_design(p);
  const design::ModelSets sets = design::compute_tube_sets(d);
  const control::ControllerSuite dense(d, sets);
  control::ControllerOptions so;
  so.backend = mpc::Backend::Sparse;
  so.exact_fallback = false;
  const control::ControllerSuite sparse(d, sets, so);
  const mpc::MpcProblem& prob = *dense.problem(control::ControllerKind::Rmpc);
  int mixed_rows = 0;
  for (const mpc::RowOrigin& o : prob.row_origins()) mixed_rows += o.kind == mpc::RowOrigin::Kind::Mixed;
  BOOST_TEST(mixed_rows == 2 * prob.horizon());  // Ū's two rows at every stage i < H
  const Polytope& K_H = sets.rmpc.sets.K_H;
  const QMatrix& V = K_H.vertices();
  const QVector c = V.colwise().sum().transpose() / Rational(static_cast<long>(V.rows()));
  int compared = 0, active = 0;
  Eigen::VectorXd x_big;  // the state with the largest |v̄0|, for the planted row below
  double v_big = 0;
  for (Eigen::Index i = 0; i < V.rows(); i += std::max<Eigen::Index>(1, V.rows() / 12)) {
    const Eigen::VectorXd x = to_double(QVector(c + (V.row(i).transpose() - c) * qq(4, 5)));
    const sim::OuterDecision a = dense.make_outer(control::ControllerKind::Rmpc)->decide(x);
    if (std::abs(a.v0_star) > std::abs(v_big)) {
      v_big = a.v0_star;
      x_big = x;
    }
    const sim::OuterDecision b = sparse.make_outer(control::ControllerKind::Rmpc)->decide(x);
    BOOST_REQUIRE(a.solved);
    BOOST_REQUIRE(b.solved);
    BOOST_TEST(std::abs(a.v - b.v) <= 1e-5, "x = " << x.transpose() << ": " << a.v << " vs " << b.v);
    // Is a plant-input row active at stage 0? ū0 = −k_mᵀx̄0 + v̄0 at an end of Ū.
    const double ubar = -to_double(p.k_m).dot(a.x0_star) + a.v0_star;
    const auto [lo, hi] = sets.rmpc.sets.U_plant_bar->bounding_box();
    active += std::min(std::abs(ubar - to_double(lo(0))), std::abs(ubar - to_double(hi(0)))) < 1e-6;
    ++compared;
  }
  BOOST_TEST(compared >= 8);
  BOOST_TEST_MESSAGE(active << " of " << compared << " plans have a plant-input row active at stage 0");

  // A mixed row that must bind: s (0.01 x̄1 + v) <= s 0.01 x̄0,1 + |v̄0| / 2 at every stage (s the
  // sign of v̄0 in the plan without mixed rows at x_big), in the RMPC problem. Dense (active set) and
  // non-condensed (sparse interior point) solutions agree, and the row is active.
  // The plan without any mixed row first: the planted row cuts its v̄0, so the new optimum (the
  // QP is strictly convex) has a mixed row active.
  mpc::MpcSets ms = prob.sets();
  ms.mixed = mpc::HRows{};
  const mpc::TubeSet Zr = mpc::TubeSet::from_rows(prob.tube_rows());
  const mpc::MpcProblem free = mpc::MpcProblem::tube(prob.model(), ms, Zr, prob.gain());
  const Eigen::VectorXd x0 = x_big;
  const mpc::QpResult r0 = mpc::solve_qp(free.make_qp(x0), mpc::Backend::ActiveSet);
  BOOST_REQUIRE(r0.status == mpc::QpStatus::Solved);
  const double v0 = r0.z(free.input_offset());
  BOOST_REQUIRE(std::abs(v0) > 1e-3);
  const double sgn = v0 > 0 ? 1.0 : -1.0;
  ms.mixed.A.resize(1, 3);
  ms.mixed.A << sgn * 0.01, 0.0, sgn;
  ms.mixed.b = Eigen::VectorXd::Constant(1, sgn * 0.01 * r0.z(0) + std::abs(v0) / 2);
  const mpc::MpcProblem bound = mpc::MpcProblem::tube(prob.model(), ms, Zr, prob.gain());
  const mpc::Qp qp = bound.make_qp(x0);
  const mpc::QpResult ra = mpc::solve_qp(qp, mpc::Backend::ActiveSet);
  mpc::SparseMpcSolver sp(bound);
  const mpc::QpResult rb = sp.solve(x0);
  BOOST_REQUIRE(ra.status == mpc::QpStatus::Solved);
  BOOST_REQUIRE(rb.status == mpc::QpStatus::Solved);
  BOOST_TEST((ra.z - rb.z).lpNorm<Eigen::Infinity>() <= 1e-5);
  double slack = INFINITY;
  for (Eigen::Index r = 0; r < bound.num_rows(); ++r)
    if (bound.row_origins()[static_cast<std::size_t>(r)].kind == mpc::RowOrigin::Kind::Mixed)
      slack = std::min(slack, qp.d(r) - qp.C.row(r).dot(rb.z));
  BOOST_TEST(std::abs(slack) <= 1e-6, "the planted mixed row is not active: slack " << slack);
}

// The command line: the sweep's certificate line fails naming u(k) ∈ U, its step and margin,
// when the tube leaves U out, and holds with it. RMPC-L1's line fails either way here: the
// fixture's E_u (±0.3, chosen so that the tube fits) is smaller than the input errors of real
// runs, and the run certificate e_u(k) ∈ E_u, the premise of u(k) ∈ U, says so.
BOOST_AUTO_TEST_CASE(sweep_fails_on_the_plant_input_without_the_plant_input_tube) {
  const tubecert_test::CliRun with = tubecert_test::run_cli("sweep " + kPendulum + " --grid-step 0.1");
  BOOST_TEST(with.status == 1);
  BOOST_TEST(with.out.find("[ ok ] sweep RMPC: trajectory certificates") != std::string::npos);
  BOOST_TEST(with.out.find("e_u(k) ∈ E_u at k = ") != std::string::npos);
  const tubecert_test::CliRun without =
      tubecert_test::run_cli("sweep " + kPendulum + " --grid-step 0.1 --no-plant-input-tube");
  BOOST_TEST(without.status == 1);
  BOOST_TEST(without.out.find("u(k) ∈ U at k = ") != std::string::npos);
  BOOST_TEST(without.out.find("[FAIL] sweep RMPC: trajectory certificates") != std::string::npos);
}

BOOST_AUTO_TEST_SUITE_END()
