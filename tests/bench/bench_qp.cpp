// Timings of the QP layer on MPC problems of the reference size (not a test; built, not run by
// ctest).
//   build-*/tests/bench_qp [initial_states=300] [steps=30] [ipopt_solves=300] [repeats=20]
//
// The plant is the reference example's x+ = A x + b u with A = [[1, 0.5], [-0.5, -0.2]],
// b = [0.5, 0.5], Q = diag(1, 0.1), R = 0.055, horizon 9, X = {|x1| <= 5, |x2| <= 2},
// U = {|u| <= 5}; P_f and K from the DARE (lti::dlqr). Two condensed QPs are built by hand:
//   mpc  (9 variables u_0..u_8; 36 state rows x_1..x_9 in X; 18 input bounds)   54 constraints
//   rmpc (11 variables x̄_0, u_0..u_8; x̄_0..x̄_9 in X̄ = X ⊖ Z (40 rows), x − x̄_0 ∈ Z (4 rows),
//         x̄_9 in a 10-facet terminal polygon inscribed in a level set of P_f (10 rows), 18
//         input bounds in Ū)                                                       72 constraints
// with Z = [−0.2, 0.2] × [−0.1, 0.1] (a stand-in tube; the sets are not certified here, the
// QPs only have their shape and size). A closed loop is run from `initial_states` seeded random
// states in X for `steps` steps with a disturbance uniform in 0.5·Z, so that solves are
// consecutive; every QP is solved cold (no warm start) and warm (from the previous step's
// active set) by two ActiveSetSolver objects set up once, and the first `ipopt_solves` by Ipopt.
// Wall time of each solve (steady_clock) on one thread; the machine may be shared, so the 99th
// percentile includes preemption.
#include <Eigen/LU>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <string>
#include <vector>

#include "tubecert/lti/riccati.h"
#include "tubecert/mpc/active_set_solver.h"
#include "tubecert/mpc/ipopt_qp.h"
#include "tubecert/mpc/qp.h"

using namespace tubecert;
using Eigen::MatrixXd;
using Eigen::VectorXd;

namespace {

constexpr int kH = 9;

struct Plant {
  MatrixXd A = (MatrixXd(2, 2) << 1, 0.5, -0.5, -0.2).finished();
  VectorXd b = (VectorXd(2) << 0.5, 0.5).finished();
  MatrixXd Q = VectorXd((VectorXd(2) << 1, 0.1).finished()).asDiagonal();
  double R = 0.055;
  VectorXd xmax = (VectorXd(2) << 5, 2).finished();
  double umax = 5;
  VectorXd zbox = (VectorXd(2) << 0.2, 0.1).finished();
  MatrixXd Pf, K;
};

// x_k = Phi_k x0 + Gam_k u (k = 0..H).
void prediction(const Plant& P, std::vector<MatrixXd>& Phi, std::vector<MatrixXd>& Gam) {
  Phi.assign(kH + 1, MatrixXd());
  Gam.assign(kH + 1, MatrixXd());
  Phi[0] = MatrixXd::Identity(2, 2);
  Gam[0] = MatrixXd::Zero(2, kH);
  for (int k = 1; k <= kH; ++k) {
    Phi[k] = P.A * Phi[k - 1];
    Gam[k] = P.A * Gam[k - 1];
    Gam[k].col(k - 1) += P.b;
  }
}

/// A parametric QP: H, C, bounds fixed; g = Gx x and d = d0 + Dx x depend on the state x.
struct MpcQp {
  std::string name;
  mpc::Qp qp;  // H, C, lo, hi (g, d set per state)
  MatrixXd Gx, Dx;
  VectorXd d0;
  int applied = 0;  // index of u_0 in z
  bool tube = false;
  void at(const VectorXd& x) {
    qp.g = Gx * x;
    qp.d = d0 + Dx * x;
  }
};

// Nominal MPC: z = u, cost Σ_{k<H} x_kᵀQx_k + u_kᵀRu_k + x_Hᵀ P_f x_H with x_0 = x.
MpcQp build_mpc(const Plant& P) {
  std::vector<MatrixXd> Phi, Gam;
  prediction(P, Phi, Gam);
  MpcQp M;
  M.name = "mpc  9 var, 54 con";
  MatrixXd H = 2 * P.R * MatrixXd::Identity(kH, kH);
  MatrixXd Gx = MatrixXd::Zero(kH, 2);
  for (int k = 1; k <= kH; ++k) {
    const MatrixXd& W = k == kH ? P.Pf : P.Q;
    H += 2 * Gam[k].transpose() * W * Gam[k];
    Gx += 2 * Gam[k].transpose() * W * Phi[k];
  }
  M.qp.H = 0.5 * (H + H.transpose());
  M.Gx = Gx;
  M.qp.C.resize(4 * kH, kH);
  M.d0.resize(4 * kH);
  M.Dx.resize(4 * kH, 2);
  for (int k = 1; k <= kH; ++k)
    for (int i = 0; i < 2; ++i)
      for (int s = 0; s < 2; ++s) {
        const int r = 4 * (k - 1) + 2 * i + s;
        const double sg = s == 0 ? 1.0 : -1.0;
        M.qp.C.row(r) = sg * Gam[k].row(i);
        M.d0(r) = P.xmax(i);
        M.Dx.row(r) = -sg * Phi[k].row(i);
      }
  M.qp.lo = VectorXd::Constant(kH, -P.umax);
  M.qp.hi = VectorXd::Constant(kH, P.umax);
  M.qp.E.resize(0, kH);
  M.qp.f.resize(0);
  M.applied = 0;
  return M;
}

// Tube MPC: z = (x̄_0, u), x̄_k = Phi_k x̄_0 + Gam_k u; the state enters only x − x̄_0 ∈ Z.
MpcQp build_rmpc(const Plant& P) {
  std::vector<MatrixXd> Phi, Gam;
  prediction(P, Phi, Gam);
  const int nz = 2 + kH;
  auto Mk = [&](int k) {
    MatrixXd M(2, nz);
    M << Phi[k], Gam[k];
    return M;
  };
  MpcQp M;
  M.name = "rmpc 11 var, 72 con";
  M.tube = true;
  MatrixXd H = MatrixXd::Zero(nz, nz);
  for (int k = 0; k <= kH; ++k) {
    const MatrixXd& W = k == kH ? P.Pf : P.Q;
    H += 2 * Mk(k).transpose() * W * Mk(k);
  }
  H.bottomRightCorner(kH, kH) += 2 * P.R * MatrixXd::Identity(kH, kH);
  M.qp.H = 0.5 * (H + H.transpose());
  M.Gx = MatrixXd::Zero(nz, 2);
  const VectorXd xbar = P.xmax - P.zbox;  // X̄ = X ⊖ Z for boxes
  // Terminal polygon: 10 facets a_jᵀx <= sqrt(γ a_jᵀ P_f⁻¹ a_j), tangent to {xᵀP_f x <= γ}, with γ
  // such that the ellipse fits in X̄.
  const MatrixXd Pinv = P.Pf.inverse();
  const double gamma = std::min(xbar(0) * xbar(0) / Pinv(0, 0), xbar(1) * xbar(1) / Pinv(1, 1));
  const int nrows = 4 * (kH + 1) + 4 + 10;
  M.qp.C = MatrixXd::Zero(nrows, nz);
  M.d0 = VectorXd::Zero(nrows);
  M.Dx = MatrixXd::Zero(nrows, 2);
  int r = 0;
  for (int k = 0; k <= kH; ++k)
    for (int i = 0; i < 2; ++i)
      for (double sg : {1.0, -1.0}) {
        M.qp.C.row(r) = sg * Mk(k).row(i);
        M.d0(r++) = xbar(i);
      }
  for (int i = 0; i < 2; ++i)  // x − x̄_0 ∈ Z:  −x̄_0,i <= z_i − x_i  and  x̄_0,i <= z_i + x_i
    for (double sg : {1.0, -1.0}) {
      M.qp.C(r, i) = sg;
      M.d0(r) = P.zbox(i);
      M.Dx(r++, i) = sg;
    }
  for (int j = 0; j < 10; ++j) {
    const double th = 2 * M_PI * j / 10;
    const VectorXd a = (VectorXd(2) << std::cos(th), std::sin(th)).finished();
    M.qp.C.row(r) = a.transpose() * Mk(kH);
    M.d0(r++) = std::sqrt(gamma * a.dot(Pinv * a));
  }
  const double ubar = P.umax - (P.K.cwiseAbs() * P.zbox)(0);  // Ū = U ⊖ K Z
  M.qp.lo = VectorXd::Constant(nz, -ubar);
  M.qp.hi = VectorXd::Constant(nz, ubar);
  M.qp.lo.head(2).setConstant(-std::numeric_limits<double>::infinity());
  M.qp.hi.head(2).setConstant(std::numeric_limits<double>::infinity());
  M.qp.E.resize(0, nz);
  M.qp.f.resize(0);
  M.applied = 2;
  return M;
}

/// The previous step's active set moved one stage earlier (what a receding horizon does to
/// it): state rows of stage k become those of stage k − 1 (stage-0/1 rows are dropped), the
/// bound of u_k becomes that of u_{k−1}; the other rows (Z, terminal) are kept.
std::vector<mpc::ActiveConstraint> shifted(const MpcQp& M, const std::vector<mpc::ActiveConstraint>& a) {
  std::vector<mpc::ActiveConstraint> s;
  const int first_stage_rows = 4;  // rows per stage
  const int stage_rows = M.tube ? 4 * (kH + 1) : 4 * kH;
  for (const auto& c : a) {
    if (c.kind == mpc::ActiveConstraint::Kind::Row) {
      if (c.index < stage_rows) {
        if (c.index >= first_stage_rows) s.push_back({c.kind, c.index - first_stage_rows});
      } else {
        s.push_back(c);
      }
    } else if (c.index > M.applied) {
      s.push_back({c.kind, c.index - 1});
    }
  }
  return s;
}

struct Stats {
  std::vector<double> us;
  std::vector<int> it;
  void add(double t, int i) {
    us.push_back(t);
    it.push_back(i);
  }
  double pct(double q) const {
    if (us.empty()) return NAN;
    std::vector<double> s = us;
    std::sort(s.begin(), s.end());
    return s[std::min<std::size_t>(s.size() - 1, static_cast<std::size_t>(q * static_cast<double>(s.size())))];
  }
  double mean_it() const {
    double s = 0;
    for (int i : it) s += i;
    return it.empty() ? NAN : s / static_cast<double>(it.size());
  }
  int max_it() const { return it.empty() ? 0 : *std::max_element(it.begin(), it.end()); }
};

double now_us() {
  return std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

// Time of one solve: the minimum over `repeats` back-to-back solves of the same QP (the machine
// is shared: the minimum removes preemption; the data are in cache either way, as in a loop).
template <class F>
double time_min_us(int repeats, F&& f) {
  double best = 1e300;
  for (int r = 0; r < repeats; ++r) {
    const double t0 = now_us();
    f();
    best = std::min(best, now_us() - t0);
  }
  return best;
}

void run(const Plant& P, MpcQp M, int initial_states, int steps, int ipopt_solves, int repeats) {
  mpc::ActiveSetSolver cold, warm, warm_shift;
  for (mpc::ActiveSetSolver* s : {&cold, &warm, &warm_shift}) s->setup(M.qp.H, M.qp.C, M.qp.E, M.qp.lo, M.qp.hi);
  // All solves; and the solves whose answer has active constraints or is infeasible ("hard").
  Stats sc, sw, ss, si, hc, hw, hs;
  std::mt19937 rng(2024);
  std::uniform_real_distribution<double> U(-1, 1);
  std::vector<mpc::ActiveConstraint> last, last_shifted;
  long infeasible = 0, constrained = 0, solves = 0;
  double max_diff = 0, max_ipopt_diff = 0;
  for (int s0 = 0; s0 < initial_states; ++s0) {
    VectorXd x = (VectorXd(2) << P.xmax(0) * U(rng), P.xmax(1) * U(rng)).finished();
    last.clear();
    last_shifted.clear();
    for (int k = 0; k < steps; ++k) {
      M.at(x);
      const mpc::QpResult* rc = nullptr;
      const double tc = time_min_us(repeats, [&] { rc = &cold.solve(M.qp.g, M.qp.d, M.qp.f); });
      const mpc::QpStatus cold_status = rc->status;
      const VectorXd zc = rc->z;
      const int cold_it = rc->iterations;
      const mpc::QpResult* rs = nullptr;
      const double ts = time_min_us(repeats, [&] { rs = &warm_shift.solve(M.qp.g, M.qp.d, M.qp.f, last_shifted); });
      const VectorXd zs = rs->z;
      const int shift_it = rs->iterations;
      const mpc::QpStatus shift_status = rs->status;
      last_shifted = shifted(M, rs->active_set);
      const mpc::QpResult* rwp = nullptr;
      const double tw = time_min_us(repeats, [&] { rwp = &warm.solve(M.qp.g, M.qp.d, M.qp.f, last); });
      const mpc::QpResult& rw = *rwp;
      sc.add(tc, cold_it);
      sw.add(tw, rw.iterations);
      ss.add(ts, shift_it);
      const bool hard = !rw.solved() || !rw.active_set.empty();
      if (hard) {
        hc.add(tc, cold_it);
        hw.add(tw, rw.iterations);
        hs.add(ts, shift_it);
      }
      ++solves;
      if (rw.status != cold_status || rw.status != shift_status)
        std::printf("  !! status differs: cold %s, warm %s, shifted %s\n", mpc::to_string(cold_status),
                    mpc::to_string(rw.status), mpc::to_string(shift_status));
      if (static_cast<int>(si.us.size()) < ipopt_solves && mpc::ipopt_qp_available()) {
        const double t0 = now_us();
        const mpc::QpResult ri = mpc::solve_qp_ipopt(M.qp);
        si.add(now_us() - t0, ri.iterations);
        if (ri.status != rw.status)
          std::printf("  !! status differs: active-set %s, ipopt %s\n", mpc::to_string(rw.status),
                      mpc::to_string(ri.status));
        else if (rw.solved())
          max_ipopt_diff = std::max(max_ipopt_diff, (ri.z - rw.z).lpNorm<Eigen::Infinity>());
      }
      if (!rw.solved()) {
        ++infeasible;
        break;
      }
      max_diff = std::max({max_diff, (zc - rw.z).lpNorm<Eigen::Infinity>(), (zs - rw.z).lpNorm<Eigen::Infinity>()});
      constrained += !rw.active_set.empty();
      last = rw.active_set;
      double u = rw.z(M.applied);
      if (M.tube) u += (P.K * (x - rw.z.head(2)))(0);
      const VectorXd w = (VectorXd(2) << 0.5 * P.zbox(0) * U(rng), 0.5 * P.zbox(1) * U(rng)).finished();
      x = P.A * x + P.b * u + w;
    }
  }
  std::printf("\n%s: %ld solves (%ld solved with active constraints, %ld infeasible = trajectory ends)\n",
              M.name.c_str(), solves, constrained, infeasible);
  std::printf("  max |z_warm - z_cold| = %.2e, max |z_ipopt - z_active_set| = %.2e\n", max_diff, max_ipopt_diff);
  std::printf("  %-34s %8s %10s %10s %9s %7s\n", "solver", "solves", "median us", "p99 us", "mean it", "max it");
  auto line = [](const char* name, const Stats& s) {
    std::printf("  %-34s %8zu %10.2f %10.2f %9.2f %7d\n", name, s.us.size(), s.pct(0.5), s.pct(0.99), s.mean_it(),
                s.max_it());
  };
  line("active-set, cold", sc);
  line("active-set, warm (previous set)", sw);
  line("active-set, warm (shifted set)", ss);
  line("  hard only: cold", hc);
  line("  hard only: warm (previous set)", hw);
  line("  hard only: warm (shifted set)", hs);
  if (!si.us.empty()) line("ipopt (first solves, cold)", si);
}

}  // namespace

int main(int argc, char** argv) {
  const int initial_states = argc > 1 ? std::atoi(argv[1]) : 300;
  const int steps = argc > 2 ? std::atoi(argv[2]) : 30;
  const int ipopt_solves = argc > 3 ? std::atoi(argv[3]) : 300;
  const int repeats = argc > 4 ? std::max(1, std::atoi(argv[4])) : 20;
  Plant P;
  const lti::LqrResult lqr = lti::dlqr(P.A, P.b, P.Q, MatrixXd::Constant(1, 1, P.R));
  P.Pf = lqr.P;
  P.K = lqr.K;
  std::printf("bench_qp: %d initial states x %d steps, Ipopt on the first %d solves%s; active-set times are the\n"
              "minimum of %d back-to-back solves of each QP (wall clock, one thread)\n",
              initial_states, steps, ipopt_solves, mpc::ipopt_qp_available() ? "" : " (Ipopt not available)", repeats);
  run(P, build_rmpc(P), initial_states, steps, ipopt_solves, repeats);
  run(P, build_mpc(P), initial_states, steps, ipopt_solves, repeats);
  return 0;
}
