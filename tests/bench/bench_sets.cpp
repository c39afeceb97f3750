// Benchmark: every set of both prediction models (METHOD §3, (M20), (M24)) with the
// certificates of §6, in exact arithmetic, for the reference example and a 4-state example.
//
//   bench_sets [problem.yaml ...] [--repeat N]
//
// Default problems: examples/reference.yaml and examples/double_integrator4.yaml. For each
// model it prints the time of each stage (wall clock and CPU time of this process, one
// thread) and the set sizes; the total of the reference example is the figure compared
// with the 0.5 s target of issue 4. The disturbance sets are computed once per problem
// outside the timed region (they belong to the disturbance stage).
#include <fmt/core.h>

#include <chrono>
#include <ctime>
#include <string>
#include <vector>

#include "tubecert/adaptive/l1_controller.h"
#include "tubecert/eval/disturbance.h"
#include "tubecert/invariance/max_invariant.h"
#include "tubecert/invariance/mrpi.h"
#include "tubecert/invariance/pre.h"
#include "tubecert/invariance/set_bundle.h"
#include "tubecert/invariance/tightening.h"
#include "tubecert/io/problem_file.h"
#include "tubecert/lti/riccati.h"

using namespace tubecert;

namespace {

struct Clock {
  std::chrono::steady_clock::time_point wall = std::chrono::steady_clock::now();
  std::clock_t cpu = std::clock();
  std::pair<double, double> lap() {
    auto w = std::chrono::steady_clock::now();
    std::clock_t c = std::clock();
    std::pair<double, double> r{std::chrono::duration<double>(w - wall).count(),
                                double(c - cpu) / CLOCKS_PER_SEC};
    wall = w;
    cpu = c;
    return r;
  }
};

SetModel model_for(const Problem& p, const QVector& B, const Polytope& W) {
  SetModel m;
  m.A = p.A_m();
  m.B = B;
  Eigen::MatrixXd R(1, 1);
  R(0, 0) = to_double(p.R);
  m.K = from_double(Eigen::MatrixXd(lti::dlqr(to_double(m.A), to_double(QMatrix(B)), to_double(p.Q), R).K));
  m.W = W;
  m.X = Polytope::from_halfspaces(p.X.A, p.X.b);
  QVector lo(1), hi(1);
  lo(0) = p.V.lo;
  hi(0) = p.V.hi;
  m.U = Polytope::box(lo, hi);
  m.H = p.H;
  m.epsilon = p.mrpi_epsilon;
  return m;
}

std::string sizes(const Polytope& P) {
  return fmt::format("{} facets / {} vertices", P.num_facets(), P.num_vertices());
}

// Stage by stage (the same steps as compute_set_bundle), with timings.
double run_model(const std::string& label, const SetModel& m) {
  fmt::print("  {}:\n", label);
  Clock clk, total;
  const QMatrix A_K = m.A + m.B * m.K;
  MrpiResult mr = mrpi_outer_approximation(A_K, m.W, m.epsilon);
  auto t = clk.lap();
  fmt::print("    mRPI (M20)          {:8.3f} s wall {:8.3f} s cpu   s = {}, alpha = {:.3g}; Z: {}\n", t.first,
             t.second, mr.s, to_double(mr.alpha), sizes(mr.Z));
  Polytope X_bar = tighten_state_constraints(m.X, mr.Z);
  Polytope U_bar = tighten_input_constraints(m.U, m.K, mr.Z);
  t = clk.lap();
  fmt::print("    tightening          {:8.3f} s wall {:8.3f} s cpu   X_bar: {}\n", t.first, t.second, sizes(X_bar));
  MaxInvariantResult xf = max_invariant_set(A_K, admissible_set(X_bar, m.K, U_bar));
  MaxInvariantResult xn = max_invariant_set(A_K, admissible_set(m.X, m.K, m.U));
  t = clk.lap();
  fmt::print("    terminal sets       {:8.3f} s wall {:8.3f} s cpu   Xf_bar: {} ({} steps); Xf: {} ({} steps)\n",
             t.first, t.second, sizes(xf.set), xf.iterations, sizes(xn.set), xn.iterations);
  std::vector<Polytope> K = robust_controllable_sets(xf.set, m.A, m.B, U_bar, X_bar, m.H);
  t = clk.lap();
  fmt::print("    K_bar_0..{} (M24)    {:8.3f} s wall {:8.3f} s cpu   K_bar_H: {}\n", m.H, t.first, t.second,
             sizes(K.back()));
  Polytope K_H = K.back().minkowski_sum(mr.Z).remove_redundancy();
  t = clk.lap();
  fmt::print("    K_H = K_bar_H + Z   {:8.3f} s wall {:8.3f} s cpu   K_H: {}, volume {:.6g}\n", t.first, t.second,
             sizes(K_H), to_double(K_H.volume()));
  SetBundle s;
  s.A_K = A_K;
  s.mrpi = mr;
  s.Z = mr.Z;
  s.X_bar = X_bar;
  s.U_bar = U_bar;
  s.Xf_bar = xf.set;
  s.Xf_nominal = xn.set;
  s.K_bar = K;
  s.K_H = K_H;
  std::vector<Certificate> c = certify_set_bundle(m, s);
  t = clk.lap();
  int fails = 0;
  for (const Certificate& x : c) fails += x.holds ? 0 : 1;
  fmt::print("    certificates        {:8.3f} s wall {:8.3f} s cpu   {} checked, {} fail\n", t.first, t.second,
             c.size(), fails);
  auto tt = total.lap();
  fmt::print("    total               {:8.3f} s wall {:8.3f} s cpu\n", tt.first, tt.second);
  return tt.second;
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> files;
  int repeat = 1;
  for (int i = 1; i < argc; ++i) {
    std::string a = argv[i];
    if (a == "--repeat" && i + 1 < argc) {
      repeat = std::stoi(argv[++i]);
    } else {
      files.push_back(a);
    }
  }
  if (files.empty()) {
    files.push_back(std::string(TUBECERT_SOURCE_DIR) + "/examples/reference.yaml");
    files.push_back(std::string(TUBECERT_SOURCE_DIR) + "/examples/double_integrator4.yaml");
  }
  for (const std::string& f : files) {
    Problem p = io::load_problem(f);
    Polytope W = p.W_given ? Polytope::from_halfspaces(p.W_given->A, p.W_given->b)
                           : [&] {
                               eval::WBox wb = eval::compute_W(p);
                               return Polytope::box(wb.lo, wb.hi);
                             }();
    Polytope W_l1;
    if (p.W_l1_given) {
      W_l1 = Polytope::from_halfspaces(p.W_l1_given->A, p.W_l1_given->b);
    } else {
      const Rational w = from_double(eval::run_experiment(eval::DisturbanceSetup::from_problem(p)).inf);
      W_l1 = Polytope::box(QVector::Constant(p.n(), Rational(-w)), QVector::Constant(p.n(), w));
    }
    const SetModel m1 = model_for(p, p.b, W), m2 = model_for(p, adaptive::exact_b_l1(p), W_l1);
    for (int r = 0; r < repeat; ++r) {
      fmt::print("{} (n = {}, H = {}, eps = {}){}\n", p.name, p.n(), p.H, to_decimal_string(p.mrpi_epsilon, 6),
                 repeat > 1 ? fmt::format(", run {}", r + 1) : "");
      const double c1 = run_model("rmpc    (b, W)", m1);
      const double c2 = run_model("rmpc_l1 (b_l1, W_l1)", m2);
      fmt::print("  both models: {:.3f} s cpu\n", c1 + c2);
    }
  }
  return 0;
}
