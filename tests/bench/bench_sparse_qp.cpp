// Dense condensed (active set) against sparse non-condensed (interior point, SuiteSparse LDL)
// MPC QPs over the horizon and the state dimension (not a test; built, not run by ctest).
//   build-*/tests/bench_sparse_qp [states=40] [repeats=3] [kind=tube|nominal|both] [horizons=9,20,50,100]
//                                 [refinement_steps=2]
//
// Plants: for each n a seeded random single-input plant (spectral radius in [0.7, 1.05]),
// Q diagonal in [0.1, 2], R in [0.01, 1.01], P_f and K from the DARE; X a box with half-widths
// in [1, 5] and one slanted row, |v| <= vmax in [1, 3], a terminal box of 0.6·X. The tube
// problem (RMPC): Z a box of 5% of X as rows, X̄, V̄ tightened, x̄0 boxed. For every (n, H),
// `states` seeded random states in 0.5·X; each QP solved `repeats` times back to back, the
// minimum kept (wall clock, one thread):
//   dense  — MpcProblem (condensed once) + ActiveSetSolver set up once; per solve fill + a cold
//            solve (no warm start);
//   sparse — SparseMpcSolver set up once (pattern, AMD, symbolic LDLᵀ); per solve fill + the
//            interior point + polish + re-indexing to the condensed conventions.
// Also: the one-time set-up of each, the agreement (max |z_sparse − z_dense|∞), how many
// solves had active constraints, and the mean interior-point iterations.
#include <Eigen/Dense>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <string>
#include <vector>

#include "../mpc_test_util.h"
#include "tubecert/lti/riccati.h"
#include "tubecert/mpc/active_set_solver.h"
#include "tubecert/mpc/mpc_problem.h"
#include "tubecert/mpc/sparse_mpc.h"

using namespace tubecert::mpc;
using Eigen::MatrixXd;
using Eigen::VectorXd;
using Clock = std::chrono::steady_clock;

using tubecert_test::append_row;
using tubecert_test::box;
using tubecert_test::rel_diff;

namespace {



struct Plant {
  PredictionModel model;
  MatrixXd K;
  VectorXd xmax;
  double vmax = 0;
  Eigen::RowVectorXd slant;
};

Plant make_plant(int n) {
  std::mt19937 gen(1000 + n);
  std::normal_distribution<double> N(0, 1);
  std::uniform_real_distribution<double> U(0, 1);
  for (;;) {
    Plant p;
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
    p.slant.resize(n);
    for (int i = 0; i < n; ++i) p.slant(i) = N(gen);
    return p;
  }
}

MpcProblem make_problem(const Plant& p, int H, bool tube) {
  PredictionModel m = p.model;
  m.horizon = H;
  const double hb = p.slant.cwiseAbs().dot(p.xmax.transpose());
  if (!tube) {
    MpcSets s;
    s.state = append_row(box(p.xmax), p.slant, 0.8 * hb);
    s.v_lo = -p.vmax;
    s.v_hi = p.vmax;
    s.terminal = box(0.6 * p.xmax);
    return MpcProblem::nominal(m, s);
  }
  const VectorXd zh = 0.05 * p.xmax;
  MpcSets s;
  s.state = append_row(box(p.xmax - zh), p.slant, 0.8 * hb - p.slant.cwiseAbs().dot(zh.transpose()));
  s.v_lo = -p.vmax;
  s.v_hi = p.vmax;
  s.terminal = box(0.6 * (p.xmax - zh));
  s.box_lo = -1.5 * p.xmax;
  s.box_hi = 1.5 * p.xmax;
  return MpcProblem::tube(m, s, TubeSet::from_rows(box(zh)), p.K);
}

double median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const std::size_t k = v.size() / 2;
  return v.size() % 2 ? v[k] : 0.5 * (v[k - 1] + v[k]);
}

double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

}  // namespace

int main(int argc, char** argv) {
  const int states = argc > 1 ? std::atoi(argv[1]) : 40;
  const int repeats = argc > 2 ? std::max(1, std::atoi(argv[2])) : 3;
  const std::string kinds = argc > 3 ? argv[3] : "tube";
  std::vector<int> horizons;
  {
    const std::string list = argc > 4 ? argv[4] : "9,20,50,100";
    std::size_t pos = 0;
    while (pos < list.size()) {
      const std::size_t comma = list.find(',', pos);
      horizons.push_back(std::atoi(list.substr(pos, comma - pos).c_str()));
      if (comma == std::string::npos) break;
      pos = comma + 1;
    }
  }
  SparseQpOptions sparse_options;
  if (argc > 5) sparse_options.refinement_steps = std::atoi(argv[5]);
  std::printf("bench_sparse_qp: %d states per (n, H), minimum of %d back-to-back solves each (wall clock, one thread)\n",
              states, repeats);
  for (const bool tube : {true, false}) {
    if ((tube && kinds == "nominal") || (!tube && kinds == "tube")) continue;
    std::printf("\n%s MPC QP\n", tube ? "tube (RMPC, Z as rows)" : "nominal");
    std::printf("%3s %4s %6s %6s %6s | %10s %10s %7s | %9s %9s | %6s %6s %6s %9s\n", "n", "H", "vars", "rows", "kkt",
                "dense us", "sparse us", "ratio", "dense su", "sparse su", "solved", "activ", "ipm it", "max dz");
    std::vector<std::string> crossover;
    for (int n : {2, 3, 4, 6}) {
      const Plant plant = make_plant(n);
      int first_faster = -1;
      for (int H : horizons) {
        auto t0 = Clock::now();
        const MpcProblem p = make_problem(plant, H, tube);
        Qp qp = p.make_qp();
        ActiveSetSolver dense;
        dense.setup(qp);
        const double dense_setup = seconds_since(t0);
        t0 = Clock::now();
        SparseMpcSolver sparse(p, sparse_options);
        const double sparse_setup = seconds_since(t0);

        std::mt19937 gen(7 * n + H);
        std::uniform_real_distribution<double> U(-1, 1);
        std::vector<double> td, ts;
        int solved = 0, active = 0;
        long ipm_iterations = 0;
        double max_dz = 0;
        for (int k = 0; k < states; ++k) {
          VectorXd x(n);
          for (int i = 0; i < n; ++i) x(i) = 0.5 * plant.xmax(i) * U(gen);
          double best_d = 1e300, best_s = 1e300;
          QpStatus sd = QpStatus::NumericalFailure, ss = QpStatus::NumericalFailure;
          VectorXd zd, zs;
          for (int r = 0; r < repeats; ++r) {
            auto a = Clock::now();
            p.fill(x, qp);
            const QpResult& rd = dense.solve(qp.g, qp.d, qp.f);
            best_d = std::min(best_d, seconds_since(a));
            sd = rd.status;
            zd = rd.z;
            active += r == 0 && rd.solved() && !rd.active_set.empty();
            a = Clock::now();
            const QpResult& rs = sparse.solve(x);
            best_s = std::min(best_s, seconds_since(a));
            ss = rs.status;
            zs = rs.z;
            if (r == 0) ipm_iterations += rs.iterations;
          }
          td.push_back(1e6 * best_d);
          ts.push_back(1e6 * best_s);
          if (sd == QpStatus::Solved && ss == QpStatus::Solved) {
            ++solved;
            max_dz = std::max(max_dz, (zd - zs).cwiseAbs().maxCoeff());
          } else if (sd != ss) {
            std::printf("  status differs at state %d: dense %s, sparse %s\n", k, to_string(sd), to_string(ss));
          }
        }
        const double md = median(td), ms = median(ts);
        if (ms < md && first_faster < 0) first_faster = H;
        std::printf("%3d %4d %6ld %6ld %6ld | %10.1f %10.1f %7.2f | %9.0f %9.0f | %6d %6d %6.1f %9.1e\n", n, H,
                    static_cast<long>(p.num_variables()), static_cast<long>(p.num_rows()),
                    static_cast<long>(sparse.solver().kkt_dimension()), md, ms, ms / md, 1e6 * dense_setup,
                    1e6 * sparse_setup, solved, active, static_cast<double>(ipm_iterations) / states, max_dz);
        std::fflush(stdout);
      }
      crossover.push_back(first_faster < 0 ? "n = " + std::to_string(n) + ": sparse never faster up to H = " +
                                                 std::to_string(horizons.back())
                                           : "n = " + std::to_string(n) + ": sparse faster from H = " +
                                                 std::to_string(first_faster));
    }
    for (const std::string& c : crossover) std::printf("  %s\n", c.c_str());
  }
  std::printf("\ncolumns: median time per solve in microseconds (dense, sparse) and sparse/dense; one-time set-up\n"
              "(su) in microseconds; solves where both said Solved; of those with an active constraint (dense);\n"
              "mean interior-point iterations; largest |z_sparse - z_dense| over the solved states\n");
  return 0;
}
