// The sparse backend (tubecert/mpc/sparse_qp.h, sparse_mpc.h): the sparse MPC/RMPC QP is the
// condensed one in other variables (objective, rows, equalities on simulated trajectories);
// the interior point agrees with the dense active-set solver and with Ipopt on random
// MPC/RMPC instances (n = 2..6, H = 5..60, both tube forms) in status, v_0, x̄0, z, the
// multipliers (KKT residuals of the condensed QP) and the objective; infeasible states come
// back Infeasible with a certificate that verify_infeasibility proves; planted solutions and
// planted infeasibility; closed forms (LQR cost-to-go, a tube that contains x, scalar QPs);
// Backend::Sparse through solve_qp and solve_mpc_qp; misuse.
#include <boost/test/unit_test.hpp>

#include <Eigen/Dense>
#include <Eigen/Eigenvalues>
#include <cmath>
#include <limits>
#include <ostream>
#include <random>
#include <string>
#include <vector>

#include "mpc_test_util.h"
#include "tubecert/lti/riccati.h"
#include "tubecert/mpc/active_set_solver.h"
#include "tubecert/mpc/ipopt_qp.h"
#include "tubecert/mpc/mpc_problem.h"
#include "tubecert/mpc/qp.h"
#include "tubecert/mpc/solve_qp.h"
#include "tubecert/mpc/sparse_mpc.h"
#include "tubecert/mpc/sparse_qp.h"

using namespace tubecert::mpc;
namespace tubecert::mpc {
std::ostream& operator<<(std::ostream& os, QpStatus s) { return os << to_string(s); }
}  // namespace tubecert::mpc
using Eigen::MatrixXd;
using Eigen::VectorXd;

using tubecert_test::append_row;
using tubecert_test::box;
using tubecert_test::rel_diff;

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();




// A random single-input plant with spectral radius in [0.7, 1.05] (some unstable), diagonal
// Q, R > 0, P_f and K from the DARE, and box limits.
struct RandomPlant {
  PredictionModel model;
  MatrixXd K;
  VectorXd xmax;
  double vmax = 0;
};

RandomPlant random_plant(std::mt19937& gen, int n, int horizon) {
  std::normal_distribution<double> N(0, 1);
  std::uniform_real_distribution<double> U(0, 1);
  for (;;) {
    RandomPlant p;
    MatrixXd A(n, n);
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) A(i, j) = N(gen);
    const double rho = A.eigenvalues().cwiseAbs().maxCoeff();
    if (!(rho > 1e-3)) continue;
    A *= (0.7 + 0.35 * U(gen)) / rho;
    MatrixXd B(n, 1);
    for (int i = 0; i < n; ++i) B(i, 0) = N(gen);
    p.model.A = A;
    p.model.B = B;
    p.model.Q = MatrixXd::Zero(n, n);
    for (int i = 0; i < n; ++i) p.model.Q(i, i) = 0.1 + 1.9 * U(gen);
    p.model.R = 0.01 + U(gen);
    p.model.horizon = horizon;
    try {
      const auto lqr = tubecert::lti::dlqr(A, B, p.model.Q, MatrixXd::Constant(1, 1, p.model.R));
      p.model.P_f = lqr.P;
      p.K = lqr.K;
    } catch (const std::exception&) {
      continue;
    }
    p.xmax.resize(n);
    for (int i = 0; i < n; ++i) p.xmax(i) = 1 + 4 * U(gen);
    p.vmax = 1 + 2 * U(gen);
    return p;
  }
}

Eigen::RowVectorXd random_row(std::mt19937& gen, int n) {
  std::normal_distribution<double> N(0, 1);
  Eigen::RowVectorXd a(n);
  for (int i = 0; i < n; ++i) a(i) = N(gen);
  return a;
}

// One MPC problem of the random catalogue with the scale of its states.
struct Instance {
  std::string name;
  MpcProblem problem;
  VectorXd xmax;
};

// Nominal MPC: X = box ∩ one slanted row, |v| <= vmax, a terminal box of 0.6·X's.
// Tube RMPC: Z a box of 5% of X (off-centre) as rows, or a zonotope of n + 2 generators;
// X̄, V̄ tightened by Z's support; x̄0 boxed (1.5·X, never active) so every variable is bounded.
std::vector<Instance> random_instances(std::mt19937& gen, int n, int horizon) {
  const RandomPlant p = random_plant(gen, n, horizon);
  std::uniform_real_distribution<double> U(-1, 1);
  std::vector<Instance> out;
  const Eigen::RowVectorXd a = random_row(gen, n);
  const double h_box = a.cwiseAbs().dot(p.xmax.transpose());
  {
    MpcSets s;
    s.state = append_row(box(p.xmax), a, 0.8 * h_box);
    s.v_lo = -p.vmax;
    s.v_hi = p.vmax;
    s.terminal = box(0.6 * p.xmax);
    out.push_back({"nominal", MpcProblem::nominal(p.model, s), p.xmax});
  }
  const VectorXd zh = 0.05 * p.xmax;
  VectorXd centre(n);
  for (int i = 0; i < n; ++i) centre(i) = 0.2 * zh(i) * U(gen);
  MpcSets s;
  s.state = append_row(box(p.xmax - zh), a, 0.8 * h_box - a.cwiseAbs().dot(zh.transpose()));
  s.v_lo = -p.vmax;  // V̄ = V ⊖ K Z for V = ±(vmax + |K| zh)
  s.v_hi = p.vmax;
  s.terminal = box(0.6 * (p.xmax - zh));
  s.box_lo = -1.5 * p.xmax;
  s.box_hi = 1.5 * p.xmax;
  {
    HRows Z = box(zh);
    Z.b.head(n) += centre;
    Z.b.tail(n) -= centre;
    MpcProblemOptions o;
    o.tube_form = TubeForm::Rows;
    out.push_back({"tube/rows", MpcProblem::tube(p.model, s, TubeSet::from_rows(Z), p.K, o), p.xmax});
  }
  {
    MatrixXd G = MatrixXd::Zero(n, n + 2);
    G.leftCols(n) = (0.7 * zh).asDiagonal();
    for (int k = 0; k < 2; ++k)
      for (int i = 0; i < n; ++i) G(i, n + k) = 0.15 * zh(i) * U(gen);
    MpcProblemOptions o;
    o.tube_form = TubeForm::Zonotope;
    out.push_back({"tube/zonotope", MpcProblem::tube(p.model, s, TubeSet::from_zonotope(Zonotope{centre, G}), p.K, o),
                   p.xmax});
  }
  return out;
}

VectorXd random_state(std::mt19937& gen, const VectorXd& xmax, double scale) {
  std::uniform_real_distribution<double> U(-1, 1);
  VectorXd x(xmax.size());
  for (Eigen::Index i = 0; i < x.size(); ++i) x(i) = scale * xmax(i) * U(gen);
  return x;
}

// Scale of the condensed KKT residuals: the terms they are sums of.
double kkt_scale(const Qp& qp, const QpResult& r) {
  const double zs = 1 + r.z.cwiseAbs().maxCoeff();
  const double ls = 1 + (r.lambda_rows.size() ? r.lambda_rows.cwiseAbs().maxCoeff() : 0.0) +
                    (r.lambda_eq.size() ? r.lambda_eq.cwiseAbs().maxCoeff() : 0.0);
  const double cs = qp.C.size() ? qp.C.cwiseAbs().maxCoeff() : 0.0;
  return 1 + qp.H.cwiseAbs().maxCoeff() * zs + qp.g.cwiseAbs().maxCoeff() + cs * ls;
}

// x̄_{i+1} = A x̄_i + B v_i stacked with v (and λ) into the sparse layout.
VectorXd sparse_point(const SparseMpcProblem& sp, const VectorXd& xbar0, const VectorXd& v, const VectorXd& lambda) {
  const PredictionModel& m = sp.condensed().model();
  const int n = sp.condensed().state_dim(), H = sp.condensed().horizon();
  VectorXd w = VectorXd::Zero(sp.num_variables());
  w.head(n) = xbar0;
  for (int i = 0; i < H; ++i)
    w.segment(sp.state_offset(i + 1), n) = m.A * w.segment(sp.state_offset(i), n) + m.B * v(i);
  w.segment(sp.input_offset(), H) = v;
  if (lambda.size()) w.segment(sp.lambda_offset(), lambda.size()) = lambda;
  return w;
}

}  // namespace

BOOST_AUTO_TEST_SUITE(sparse_qp)

BOOST_AUTO_TEST_CASE(sparse_form_is_the_condensed_problem) {
  // On random points z of the condensed problem and the trajectory they generate: the sparse
  // objective minus objective_constant(x) is the condensed objective, every sparse row has
  // the condensed row's slack, the equalities have the condensed residuals (and the dynamics 0).
  std::mt19937 gen(11);
  int checked = 0;
  for (int n : {2, 4, 6})
    for (int H : {5, 17}) {
      for (const Instance& inst : random_instances(gen, n, H)) {
        BOOST_TEST_CONTEXT(inst.name << " n = " << n << " H = " << H) {
          const MpcProblem& p = inst.problem;
          const SparseMpcProblem sp(p);
          for (int trial = 0; trial < 5; ++trial) {
            const VectorXd x = random_state(gen, inst.xmax, 1.0);
            const VectorXd z = random_state(gen, VectorXd::Ones(p.num_variables()), 2.0);
            const Qp qc = p.make_qp(x);
            const SparseQp qs = sp.make_qp(x);
            const bool tube = p.kind() == MpcKind::Tube;
            const VectorXd xbar0 = tube ? VectorXd(z.head(n)) : x;
            const VectorXd v = z.segment(p.input_offset(), H);
            const VectorXd lambda = p.num_lambda() ? VectorXd(z.tail(p.num_lambda())) : VectorXd();
            const VectorXd w = sparse_point(sp, xbar0, v, lambda);
            const double obj_c = 0.5 * z.dot(qc.H * z) + qc.g.dot(z);
            const double obj_s = 0.5 * w.dot(qs.H * w) + qs.g.dot(w) - p.objective_constant(x);
            BOOST_TEST(rel_diff(obj_c, obj_s) <= 1e-11);
            BOOST_TEST(rel_diff(VectorXd(qc.C * z - qc.d), VectorXd(qs.C * w - qs.d)) <= 1e-11);
            const VectorXd es = qs.E * w - qs.f;
            const Eigen::Index pc = qc.E.rows();
            BOOST_TEST(rel_diff(VectorXd(qc.E * z - qc.f), VectorXd(es.head(pc))) <= 1e-12);
            BOOST_TEST(es.tail(es.size() - pc).cwiseAbs().maxCoeff() <= 1e-10 * (1 + w.cwiseAbs().maxCoeff()));
            for (Eigen::Index j = 0; j < p.num_variables(); ++j) {
              BOOST_TEST(qs.lo(sp.sparse_index(j)) == qc.lo(j));
              BOOST_TEST(qs.hi(sp.sparse_index(j)) == qc.hi(j));
            }
            ++checked;
          }
        }
      }
    }
  BOOST_TEST(checked == 90);
}

BOOST_AUTO_TEST_CASE(random_mpc_agrees_with_active_set_and_ipopt) {
  // The catalogue: n = 2..6, H ∈ {5, 12, 30, 60}, nominal / tube rows / tube zonotope, 12 states
  // each (some outside the feasible region). Tolerances: z, v_0, x̄0 within 1e-7 (relative to
  // max(1, ‖z‖∞)) of the active-set solution, objectives within 1e-8 relative; Ipopt within 1e-6.
  std::mt19937 gen(2024);
  int solved = 0, infeasible = 0, certified = 0, ipopt_compared = 0, polished = 0;
  double worst_z = 0, worst_obj = 0, worst_kkt = 0;
  for (int n = 2; n <= 6; ++n)
    for (int H : {5, 12, 30, 60}) {
      for (const Instance& inst : random_instances(gen, n, H)) {
        BOOST_TEST_CONTEXT(inst.name << " n = " << n << " H = " << H) {
          const MpcProblem& p = inst.problem;
          Qp qp = p.make_qp();
          ActiveSetSolver dense;
          dense.setup(qp);
          SparseMpcSolver sparse(p);
          int ipopt_here = 0, verified_here = 0;
          for (int trial = 0; trial < 12; ++trial) {
            const VectorXd x = random_state(gen, inst.xmax, trial < 8 ? 0.5 : 1.0);
            p.fill(x, qp);
            const QpResult rd = dense.solve(qp.g, qp.d, qp.f);
            const QpResult& rs = sparse.solve(x);
            BOOST_TEST_REQUIRE((rd.status == QpStatus::Solved || rd.status == QpStatus::Infeasible), rd.detail);
            BOOST_TEST(rs.status == rd.status, "x = " << x.transpose() << ": sparse " << rs.detail);
            if (rs.status != rd.status) continue;
            if (rd.solved()) {
              ++solved;
              polished += sparse.solver().polished();
              const double dz = rel_diff(rs.z, rd.z);
              worst_z = std::max(worst_z, dz);
              BOOST_TEST(dz <= 1e-7, "x = " << x.transpose());
              const double zs = std::max(1.0, rd.z.cwiseAbs().maxCoeff());
              const Eigen::Index v0 = p.input_offset();
              BOOST_TEST(std::abs(rs.z(v0) - rd.z(v0)) <= 1e-7 * zs);
              if (p.kind() == MpcKind::Tube)
                BOOST_TEST((rs.z.head(n) - rd.z.head(n)).cwiseAbs().maxCoeff() <= 1e-7 * zs);
              const double dobj = std::abs(rs.objective - rd.objective) / std::max(1.0, std::abs(rd.objective));
              worst_obj = std::max(worst_obj, dobj);
              BOOST_TEST(dobj <= 1e-8);
              const KktResiduals k = kkt_residuals(qp, rs);
              const double sc = kkt_scale(qp, rs);
              worst_kkt = std::max({worst_kkt, k.stationarity / sc, k.primal, k.dual_sign / sc});
              BOOST_TEST(k.stationarity <= 1e-8 * sc);
              BOOST_TEST(k.primal <= 1e-8 * (1 + qp.d.cwiseAbs().maxCoeff()));
              BOOST_TEST(k.dual_sign <= 1e-9 * sc);
            } else {
              ++infeasible;
              BOOST_TEST(rs.has_farkas, rs.detail);
              if (!rs.has_farkas) continue;
              const FarkasResiduals fr = farkas_residuals(qp, rs.farkas);
              BOOST_TEST(fr.gap < 0);
              BOOST_TEST(fr.min_multiplier >= 0);
              // Exact verdicts on the smaller problems (one exact LP each).
              if (H <= 12 && verified_here < 2) {
                ++verified_here;
                const InfeasibilityVerdict v = verify_infeasibility(qp, rs.farkas);
                BOOST_TEST(v.infeasible, "x = " << x.transpose());
                BOOST_TEST(v.certificate_proves, "x = " << x.transpose() << ": " << v.detail);
                certified += v.certificate_proves;
              }
            }
            if (ipopt_qp_available() && ipopt_here < 2 && (trial % 5 == 0)) {
              ++ipopt_here;
              ++ipopt_compared;
              const QpResult ri = solve_qp(qp, Backend::Ipopt);
              BOOST_TEST(ri.solved() == rs.solved(), "ipopt " << to_string(ri.status));
              if (ri.solved() && rs.solved()) {
                BOOST_TEST(rel_diff(ri.z, rs.z) <= 1e-6);
                BOOST_TEST(std::abs(ri.objective - rs.objective) <= 1e-6 * std::max(1.0, std::abs(rs.objective)));
              }
            }
          }
        }
      }
    }
  BOOST_TEST_MESSAGE("sparse vs dense: " << solved << " solved (" << polished << " polished), " << infeasible
                                         << " infeasible (" << certified << " proven exactly), " << ipopt_compared
                                         << " compared with Ipopt; worst relative z difference " << worst_z
                                         << ", objective " << worst_obj << ", scaled KKT residual " << worst_kkt);
  BOOST_TEST(solved >= 400);
  BOOST_TEST(infeasible >= 30);
  BOOST_TEST(certified >= 10);
}

BOOST_AUTO_TEST_CASE(planted_weakly_active_row_keeps_the_solution) {
  // A state row through the optimal trajectory's farthest point in a random direction (b =
  // max_i aᵀx̄_i*) keeps the optimum optimal and is tight at it with a zero multiplier (a
  // degenerate case for an interior point): the sparse backend finds the planted solution.
  std::mt19937 gen(5);
  int planted = 0;
  for (int n : {2, 3, 5})
    for (int H : {6, 25}) {
      const std::vector<Instance> cat = random_instances(gen, n, H);
      const Instance& inst = cat[0];  // nominal
      const MpcProblem& p = inst.problem;
      for (int trial = 0; trial < 6; ++trial) {
        const VectorXd x = random_state(gen, inst.xmax, 0.3);
        const QpResult r0 = solve_qp(p.make_qp(x), Backend::ActiveSet);
        if (!r0.solved()) continue;
        const MatrixXd X = p.trajectory(r0.z, x);
        const Eigen::RowVectorXd a = random_row(gen, n);
        double b = -kInf;
        for (int i = 1; i <= H; ++i) b = std::max(b, a.dot(X.col(i)));
        MpcSets s = p.sets();
        s.state = append_row(s.state, a, b);
        const MpcProblem pp = MpcProblem::nominal(p.model(), s);
        const QpResult rs = solve_mpc_qp(pp, x, Backend::Sparse);
        BOOST_TEST_REQUIRE(rs.solved(), rs.detail);
        BOOST_TEST(rel_diff(rs.z, r0.z) <= 1e-7, "n = " << n << " H = " << H);
        BOOST_TEST(rel_diff(rs.objective, r0.objective) <= 1e-9);
        ++planted;
      }
    }
  BOOST_TEST(planted >= 20);
}

BOOST_AUTO_TEST_CASE(planted_infeasibility_is_certified) {
  // Contradictory terminal rows aᵀx̄_H <= −1 and −aᵀx̄_H <= −1 (sum: 0 <= −2): infeasible for
  // every x; the planted certificate is y = 1 on both. The sparse backend's certificate,
  // mapped to the condensed QP, is proven exactly; a lower bound above the upper one likewise.
  std::mt19937 gen(8);
  for (int n : {2, 4, 6}) {
    const std::vector<Instance> cat = random_instances(gen, n, 8);
    for (const Instance& inst : cat) {
      BOOST_TEST_CONTEXT(inst.name << " n = " << n) {
        const MpcProblem& p = inst.problem;
        const Eigen::RowVectorXd a = random_row(gen, n);
        MpcSets s = p.sets();
        s.terminal = append_row(append_row(s.terminal, a, -1.0), -a, -1.0);
        MpcProblemOptions o;
        o.tube_form = p.tube_form();
        const MpcProblem pp = p.kind() == MpcKind::Nominal
                                  ? MpcProblem::nominal(p.model(), s)
                                  : MpcProblem::tube(p.model(), s,
                                                     p.tube_form() == TubeForm::Rows
                                                         ? TubeSet::from_rows(p.tube_rows())
                                                         : TubeSet::from_zonotope(p.tube_zonotope()),
                                                     p.gain(), o);
        const VectorXd x = random_state(gen, inst.xmax, 0.2);
        const Qp qp = pp.make_qp(x);
        const QpResult rs = solve_mpc_qp(pp, x, Backend::Sparse);
        BOOST_TEST_REQUIRE(rs.status == QpStatus::Infeasible, rs.detail);
        BOOST_TEST_REQUIRE(rs.has_farkas);
        const InfeasibilityVerdict v = verify_infeasibility(qp, rs.farkas);
        BOOST_TEST(v.infeasible);
        BOOST_TEST(v.certificate_proves, v.detail);
        BOOST_TEST((solve_qp(qp, Backend::ActiveSet).status == QpStatus::Infeasible));
      }
    }
  }
  // Generic small cases through solve_qp(·, Backend::Sparse).
  Qp q;
  q.H = MatrixXd::Identity(2, 2);
  q.g = VectorXd::Zero(2);
  q.C = MatrixXd(2, 2);
  q.C << 1, 1, -1, -1;
  q.d = Eigen::Vector2d(-1, -1);  // x1 + x2 <= −1 and x1 + x2 >= 1
  q.E.resize(0, 2);
  q.f.resize(0);
  const QpResult r1 = solve_qp(q, Backend::Sparse);
  BOOST_TEST_REQUIRE(r1.status == QpStatus::Infeasible);
  BOOST_TEST(verify_infeasibility(q, r1.farkas).infeasible);
  BOOST_TEST(farkas_residuals(q, r1.farkas).gap < 0);
  Qp qb = q;
  qb.C.resize(0, 2);
  qb.d.resize(0);
  qb.lo = Eigen::Vector2d(0, 1);
  qb.hi = Eigen::Vector2d(1, 0);  // lo_1 > hi_1
  const QpResult r2 = solve_qp(qb, Backend::Sparse);
  BOOST_TEST_REQUIRE(r2.status == QpStatus::Infeasible);
  BOOST_TEST(verify_infeasibility(qb, r2.farkas).certificate_proves);
  Qp qe = q;
  qe.C.resize(0, 2);
  qe.d.resize(0);
  qe.E = MatrixXd(2, 2);
  qe.E << 1, 2, 2, 4;
  qe.f = Eigen::Vector2d(1, 3);  // inconsistent: the second is twice the first with 3 != 2
  const QpResult r3 = solve_qp(qe, Backend::Sparse);
  BOOST_TEST_REQUIRE(r3.status == QpStatus::Infeasible, r3.detail);
  BOOST_TEST(verify_infeasibility(qe, r3.farkas).infeasible);
}

BOOST_AUTO_TEST_CASE(closed_forms) {
  // (1) Unconstrained MPC with P_f the DARE solution is LQR: v_i = K x̄_i and J = xᵀ P x.
  std::mt19937 gen(17);
  for (int n : {2, 4, 6}) {
    RandomPlant pl = random_plant(gen, n, 40);
    MpcSets s;
    s.state = box(VectorXd::Constant(n, 1e6));
    const MpcProblem p = MpcProblem::nominal(pl.model, s);
    for (int trial = 0; trial < 3; ++trial) {
      const VectorXd x = random_state(gen, VectorXd::Ones(n), 1.0);
      const QpResult r = solve_mpc_qp(p, x, Backend::Sparse);
      BOOST_TEST_REQUIRE(r.solved(), r.detail);
      const MpcSolution sol = p.decode(r.z, x);
      for (int i = 0; i < 40; ++i)
        BOOST_TEST(std::abs(sol.v(i) - pl.K.row(0).dot(sol.trajectory.col(i))) <= 1e-8, "n = " << n << " stage " << i);
      const double J = r.objective + p.objective_constant(x);
      BOOST_TEST(rel_diff(J, x.dot(pl.model.P_f * x)) <= 1e-10);
    }
    // (2) RMPC: when x lies in Z (centred box) the optimum is x̄0 = 0, v = 0, J = 0.
    MpcSets st = s;
    st.box_lo = VectorXd::Constant(n, -1e7);
    st.box_hi = VectorXd::Constant(n, 1e7);
    const MpcProblem t = MpcProblem::tube(pl.model, st, TubeSet::from_rows(box(VectorXd::Ones(n))), pl.K);
    const VectorXd x = random_state(gen, VectorXd::Ones(n), 0.9);
    const QpResult r = solve_mpc_qp(t, x, Backend::Sparse);
    BOOST_TEST_REQUIRE(r.solved(), r.detail);
    BOOST_TEST(r.z.cwiseAbs().maxCoeff() <= 1e-9);
    BOOST_TEST(std::abs(r.objective) <= 1e-12);
  }
  // (3) Scalar: minimise ½z² − 2z s.t. z <= 1 → z = 1, λ = 1, objective −1.5 (as a row and as
  // a bound); and minimise ½‖z‖² s.t. 1ᵀz = 1 → z = 1/4, λ_eq = −1/4.
  Qp q;
  q.H = MatrixXd::Identity(1, 1);
  q.g = VectorXd::Constant(1, -2);
  q.C = MatrixXd::Ones(1, 1);
  q.d = VectorXd::Ones(1);
  q.E.resize(0, 1);
  q.f.resize(0);
  const QpResult r1 = solve_qp(q, Backend::Sparse);
  BOOST_TEST_REQUIRE(r1.solved());
  BOOST_TEST(std::abs(r1.z(0) - 1) <= 1e-12);
  BOOST_TEST(std::abs(r1.lambda_rows(0) - 1) <= 1e-10);
  BOOST_TEST(std::abs(r1.objective + 1.5) <= 1e-12);
  BOOST_TEST(r1.active_set.size() == 1u);
  Qp qb = q;
  qb.C.resize(0, 1);
  qb.d.resize(0);
  qb.hi = VectorXd::Ones(1);
  qb.lo = VectorXd::Constant(1, -kInf);
  const QpResult r2 = solve_qp(qb, Backend::Sparse);
  BOOST_TEST_REQUIRE(r2.solved());
  BOOST_TEST(std::abs(r2.z(0) - 1) <= 1e-12);
  BOOST_TEST(std::abs(r2.lambda_bounds(0) - 1) <= 1e-10);
  Qp qe;
  qe.H = MatrixXd::Identity(4, 4);
  qe.g = VectorXd::Zero(4);
  qe.C.resize(0, 4);
  qe.d.resize(0);
  qe.E = MatrixXd::Ones(1, 4);
  qe.f = VectorXd::Ones(1);
  const QpResult r3 = solve_qp(qe, Backend::Sparse);
  BOOST_TEST_REQUIRE(r3.solved());
  BOOST_TEST(rel_diff(r3.z, VectorXd::Constant(4, 0.25)) <= 1e-12);
  BOOST_TEST(std::abs(r3.lambda_eq(0) + 0.25) <= 1e-12);
}

BOOST_AUTO_TEST_CASE(planted_generic_qps) {
  // Random strictly convex QPs with a planted minimiser, active set and positive multipliers
  // (rows and bounds, some infinite bounds, 0–2 equalities), through solve_qp(·, Sparse).
  std::mt19937 gen(31);
  std::normal_distribution<double> N(0, 1);
  std::uniform_real_distribution<double> U(0, 1);
  int cases = 0;
  for (int trial = 0; trial < 60; ++trial) {
    const int n = 2 + trial % 15, m = static_cast<int>(n * (0.5 + 2 * U(gen))), p = trial % 3 == 0 ? 1 : 0;
    MatrixXd M(n, n);
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) M(i, j) = N(gen);
    Qp q;
    q.H = M * M.transpose() + MatrixXd::Identity(n, n);
    VectorXd z(n);
    for (int i = 0; i < n; ++i) z(i) = N(gen);
    q.C.resize(m, n);
    for (int i = 0; i < m; ++i)
      for (int j = 0; j < n; ++j) q.C(i, j) = N(gen);
    q.d.resize(m);
    VectorXd lam = VectorXd::Zero(m), lb = VectorXd::Zero(n);
    const int active = std::min(m, std::max(0, n / 2 - p));
    for (int i = 0; i < m; ++i) {
      if (i < active) {
        q.d(i) = q.C.row(i).dot(z);
        lam(i) = 0.1 + U(gen);
      } else {
        q.d(i) = q.C.row(i).dot(z) + 0.1 + U(gen);
      }
    }
    q.lo = VectorXd::Constant(n, -kInf);
    q.hi = VectorXd::Constant(n, kInf);
    for (int j = 0; j < n; ++j) {
      const double r = U(gen);
      if (r < 0.15 && j >= active) {
        q.hi(j) = z(j);
        lb(j) = 0.1 + U(gen);
      } else if (r < 0.4) {
        q.lo(j) = z(j) - 0.5 - U(gen);
      } else if (r < 0.6) {
        q.hi(j) = z(j) + 0.5 + U(gen);
      }
    }
    q.E.resize(p, n);
    q.f.resize(p);
    VectorXd mu(p);
    for (int k = 0; k < p; ++k) {
      for (int j = 0; j < n; ++j) q.E(k, j) = N(gen);
      q.f(k) = q.E.row(k).dot(z);
      mu(k) = N(gen);
    }
    q.g = -(q.H * z + q.C.transpose() * lam + lb + q.E.transpose() * mu);
    const QpResult r = solve_qp(q, Backend::Sparse);
    BOOST_TEST_CONTEXT("trial " << trial << " n = " << n << " m = " << m) {
      BOOST_TEST_REQUIRE(r.solved(), r.detail);
      BOOST_TEST(rel_diff(r.z, z) <= 1e-8);
      BOOST_TEST(rel_diff(r.lambda_rows, lam) <= 1e-6);
      BOOST_TEST(rel_diff(r.lambda_bounds, lb) <= 1e-6);
      BOOST_TEST(rel_diff(r.lambda_eq, mu) <= 1e-6);
      const QpResult ra = solve_qp(q, Backend::ActiveSet);
      BOOST_TEST(rel_diff(r.objective, ra.objective) <= 1e-9);
    }
    ++cases;
  }
  BOOST_TEST(cases == 60);
}

BOOST_AUTO_TEST_CASE(backends_are_interchangeable) {
  // The three backends through one call on the same MPC problem and state: same status, z.
  std::mt19937 gen(44);
  const std::vector<Instance> cat = random_instances(gen, 3, 15);
  BOOST_TEST(std::string(to_string(Backend::Sparse)) == "sparse");
  int compared = 0;
  for (const Instance& inst : cat)
    for (int trial = 0; trial < 4; ++trial) {
      const VectorXd x = random_state(gen, inst.xmax, 0.4);
      const QpResult a = solve_mpc_qp(inst.problem, x, Backend::ActiveSet);
      const QpResult s = solve_mpc_qp(inst.problem, x, Backend::Sparse);
      // The condensed QP through the generic sparse path (solve_qp) too.
      const QpResult c = solve_qp(inst.problem.make_qp(x), Backend::Sparse);
      BOOST_TEST(a.status == s.status);
      BOOST_TEST(a.status == c.status);
      if (a.solved() && s.solved() && c.solved()) {
        BOOST_TEST(rel_diff(a.z, s.z) <= 1e-7);
        BOOST_TEST(rel_diff(a.z, c.z) <= 1e-7);
        BOOST_TEST(inst.problem.applied_input(s.z, x) == inst.problem.applied_input(s.z, x));
        ++compared;
      }
      if (ipopt_qp_available()) {
        const QpResult i = solve_mpc_qp(inst.problem, x, Backend::Ipopt);
        BOOST_TEST(i.solved() == s.solved());
        if (i.solved() && s.solved()) BOOST_TEST(rel_diff(i.z, s.z) <= 1e-6);
      }
    }
  BOOST_TEST(compared >= 6);
}

BOOST_AUTO_TEST_CASE(misuse_throws) {
  auto expect = [](auto&& f, const std::string& what) {
    try {
      f();
      BOOST_ERROR("no exception; expected one naming '" << what << "'");
    } catch (const std::invalid_argument& e) {
      BOOST_TEST(std::string(e.what()).find(what) != std::string::npos, e.what());
    }
  };
  SparseQpOptions bad;
  bad.tolerance = 0;
  expect([&] { SparseQpSolver s(bad); }, "tolerance");
  bad = {};
  bad.max_iterations = 0;
  expect([&] { SparseQpSolver s(bad); }, "max_iterations");
  SparseQpSolver s;
  expect([&] { (void)s.solve(VectorXd::Zero(1), VectorXd::Zero(0), VectorXd::Zero(0)); }, "before setup");
  Qp q;
  q.H = MatrixXd::Identity(2, 2);
  q.g = VectorXd::Zero(2);
  q.C = MatrixXd::Ones(1, 2);
  q.d = VectorXd::Ones(1);
  q.E.resize(0, 2);
  q.f.resize(0);
  SparseQp sq = to_sparse(q);
  sq.g = VectorXd::Zero(3);
  expect([&] { (void)solve_sparse_qp(sq); }, "g must have");
  sq = to_sparse(q);
  sq.H.coeffRef(0, 1) = 1.0;  // asymmetric
  expect([&] { (void)solve_sparse_qp(sq); }, "symmetric");
  sq = to_sparse(q);
  sq.d(0) = std::numeric_limits<double>::quiet_NaN();
  expect([&] { (void)solve_sparse_qp(sq); }, "d must be finite");
  s.setup(to_sparse(q));
  expect([&] { (void)s.solve(VectorXd::Zero(2), VectorXd::Zero(2), VectorXd::Zero(0)); }, "d");
  std::mt19937 gen(1);
  const std::vector<Instance> cat = random_instances(gen, 2, 5);
  const SparseMpcProblem sp(cat[0].problem);
  SparseQp mq = sp.make_qp();
  expect([&] { sp.fill(VectorXd::Zero(3), mq); }, "x must have");
}

BOOST_AUTO_TEST_SUITE_END()
