// Per-step cost of the controllers on the real reference example (not a test; built, not run
// by ctest):  build/tests/bench_controllers [grid_step=0.25] [ipopt_points=40] [problem.yaml]
// (another problem file: its own sets; for n >= 3 Z stays a zonotope and the RMPC QPs take
// it in generator form, one λ per generator).
//
// The design, the certified sets and the condensed QPs are the toolkit's own (ControllerSuite).
// Closed loops of MPC, RMPC and RMPC-L1 run from every point of the grid {x_min + jδ} ∩ X for
// N steps; every outer decision (fill + QP solve + decode) is timed with steady_clock, with
// the active-set solver warm-started, cold, and (on the first `ipopt_points` grid points) with
// Ipopt. Reported: decisions, median and 99th percentile µs, mean and max QP iterations, and
// the whole closed-loop run (with its exact certificates) per grid point.
#include <fmt/core.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <string>
#include <vector>

#include "tubecert/control/controllers.h"
#include "tubecert/design/tube_sets.h"
#include "tubecert/io/problem_file.h"
#include "tubecert/mpc/ipopt_qp.h"

using namespace tubecert;
using Clock = std::chrono::steady_clock;

namespace {

// Wraps an outer controller and records the wall time and iterations of each decision.
class Timed final : public sim::OuterController {
 public:
  Timed(std::unique_ptr<sim::OuterController> inner, std::vector<double>* us, std::vector<int>* it)
      : inner_(std::move(inner)), us_(us), it_(it) {}
  void reset() override { inner_->reset(); }
  sim::OuterDecision decide(const Eigen::VectorXd& x) override {
    const auto t0 = Clock::now();
    sim::OuterDecision d = inner_->decide(x);
    us_->push_back(std::chrono::duration<double, std::micro>(Clock::now() - t0).count());
    it_->push_back(d.qp_iterations);
    return d;
  }

 private:
  std::unique_ptr<sim::OuterController> inner_;
  std::vector<double>* us_;
  std::vector<int>* it_;
};

double percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<std::size_t>(p * (v.size() - 1) + 0.5))];
}

}  // namespace

int main(int argc, char** argv) {
  const double step = argc > 1 ? std::atof(argv[1]) : 0.25;
  const int ipopt_points = argc > 2 ? std::atoi(argv[2]) : 40;
  const std::string file = argc > 3 ? argv[3] : std::string(TUBECERT_SOURCE_DIR) + "/examples/reference.yaml";
  const Problem p = io::load_problem(file);
  const design::Design d = design::make_design(p);
  const design::ModelSets sets = design::compute_tube_sets(d);
  // The lattice {lo + jδ} of X's bounding box, in every dimension.
  std::vector<Eigen::VectorXd> grid;
  const auto [lo, hi] = d.rmpc.X.bounding_box();
  const Eigen::VectorXd l = to_double(lo), h = to_double(hi);
  Eigen::VectorXd x = l;
  for (;;) {
    grid.push_back(x);
    Eigen::Index i = 0;
    for (; i < x.size(); ++i) {
      x(i) += step;
      if (x(i) <= h(i) + 1e-12) break;
      x(i) = l(i);
    }
    if (i == x.size()) break;
  }
  fmt::print("{}, grid step {} ({} points), N = {}, H = {}\n", file, step, grid.size(), p.N, p.H);
  fmt::print("{:<8} {:<18} {:>8} {:>10} {:>10} {:>9} {:>7} {:>14}\n", "", "backend", "QPs", "median us", "p99 us",
             "mean it", "max it", "run/point us");
  for (control::ControllerKind k : {control::ControllerKind::Mpc, control::ControllerKind::Rmpc,
                                    control::ControllerKind::RmpcL1}) {
    struct Variant {
      const char* label;
      mpc::Backend backend;
      bool warm;
      std::size_t points;
    };
    std::vector<Variant> variants{{"active-set warm", mpc::Backend::ActiveSet, true, grid.size()},
                                  {"active-set cold", mpc::Backend::ActiveSet, false, grid.size()}};
    if (mpc::ipopt_qp_available())
      variants.push_back({"ipopt", mpc::Backend::Ipopt, false, std::min<std::size_t>(ipopt_points, grid.size())});
    for (const Variant& v : variants) {
      control::ControllerOptions opt;
      opt.backend = v.backend;
      opt.warm_start = v.warm;
      opt.record = sim::RecordLevel::Summary;
      const control::ControllerSuite suite(d, sets, opt);
      std::vector<double> us;
      std::vector<int> it;
      const auto t0 = Clock::now();
      for (std::size_t i = 0; i < v.points; ++i) {
        Timed outer(suite.make_outer(k), &us, &it);
        sim::run_closed_loop(suite.spec(k), &outer, grid[i]);
      }
      const double per_point = std::chrono::duration<double, std::micro>(Clock::now() - t0).count() / v.points;
      double mean_it = 0;
      int max_it = 0;
      for (int n : it) mean_it += n, max_it = std::max(max_it, n);
      mean_it /= std::max<std::size_t>(1, it.size());
      fmt::print("{:<8} {:<18} {:>8} {:>10.2f} {:>10.2f} {:>9.2f} {:>7} {:>14.0f}\n", control::name(k), v.label,
                 us.size(), percentile(us, 0.5), percentile(us, 0.99), mean_it, max_it, per_point);
    }
  }
  return 0;
}
