// The tube RMPC QP of an example with Z a zonotope (n >= 3) in its two forms, per solve: one λ
// per generator (MpcProblem's zonotope form, the active-set solver cold) against Z's facet rows
// on demand (mpc/tube_cuts.h: the enumerated table for n = 3, the facet oracle for n >= 4; the
// pool kept from solve to solve, cold active set). Random states in X's bounding box; reports
// the status agreement, the largest difference of the costs, and the time per QP.
//
//   build/tests/bench_tube_cuts [examples/three_state.yaml] [states per controller, 300] [cuts]
//
// With "cuts" the λ form is not solved (for profiling the facet form alone; no agreement).
#include <fmt/core.h>

#include <algorithm>
#include <cmath>
#include <chrono>
#include <cstdlib>
#include <random>
#include <string>
#include <vector>

#include "tubecert/control/controllers.h"
#include "tubecert/design/tube_sets.h"
#include "tubecert/io/problem_file.h"
#include "tubecert/mpc/tube_cuts.h"

using namespace tubecert;

namespace {
double median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}
double mean(const std::vector<double>& v) {
  double s = 0;
  for (double x : v) s += x;
  return v.empty() ? 0 : s / static_cast<double>(v.size());
}
}  // namespace

int main(int argc, char** argv) {
  const std::string file = argc > 1 ? argv[1] : "examples/three_state.yaml";
  const int states = argc > 2 ? std::atoi(argv[2]) : 300;
  const bool cuts_only = argc > 3 && std::string(argv[3]) == "cuts";
  const design::Design d = design::make_design(io::load_problem(file));
  const design::ModelSets sets = design::compute_tube_sets(d);
  control::ControllerOptions o;
  o.record = sim::RecordLevel::Summary;
  const control::ControllerSuite suite(d, sets, o);
  using clk = std::chrono::steady_clock;
  for (control::ControllerKind k : {control::ControllerKind::Rmpc, control::ControllerKind::RmpcL1}) {
    const mpc::MpcProblem* p = suite.problem(k);
    const Eigen::Index n = p ? p->state_dim() : 0;
    if (!p || p->tube_form() != mpc::TubeForm::Zonotope || n < 3) {
      fmt::print("{}: not a tube QP with Z as a zonotope and n >= 3\n", control::name(k));
      continue;
    }
    mpc::ActiveSetOptions ao;
    ao.max_iterations = 20000;
    mpc::ActiveSetSolver lambda(ao);
    lambda.setup(p->hessian(), p->constraint_matrix(), p->equality_matrix(), p->lower_bounds(), p->upper_bounds());
    const auto t0 = clk::now();
    mpc::TubeCutSolver cut(*p, mpc::ZonotopeFacets::of(p->tube_zonotope().G), ao);
    const double build_ms = std::chrono::duration<double, std::milli>(clk::now() - t0).count();
    Eigen::VectorXd g(p->num_variables()), dv(p->num_rows()), f(p->num_equalities());
    const auto [lo, hi] = suite.spec(k).X.bounding_box();
    std::mt19937 rng(1);
    std::vector<double> tl, tc, rounds;
    int agree = 0, solved = 0, fallbacks = 0;
    double dJ = 0;
    long it_l = 0, it_c = 0;
    for (int s = 0; s < states; ++s) {
      Eigen::VectorXd x(n);
      for (Eigen::Index j = 0; j < n; ++j)
        x(j) = std::uniform_real_distribution<double>(to_double(lo(j)), to_double(hi(j)))(rng);
      p->fill(x, g, dv, f);
      auto a = clk::now();
      mpc::QpStatus sl = mpc::QpStatus::NumericalFailure;
      double Jl = 0;
      if (!cuts_only) {
        const mpc::QpResult& rl = lambda.solve(g, dv, f);
        sl = rl.status;
        Jl = sl == mpc::QpStatus::Solved ? p->cost(rl.z, x) : 0;
        it_l += rl.iterations;
      }
      auto b = clk::now();
      const mpc::QpResult& rc = cut.solve(g, dv, f);
      auto c = clk::now();
      it_c += rc.iterations;
      tl.push_back(std::chrono::duration<double, std::micro>(b - a).count());
      tc.push_back(std::chrono::duration<double, std::micro>(c - b).count());
      rounds.push_back(cut.rounds());
      agree += sl == rc.status;
      solved += rc.status == mpc::QpStatus::Solved;
      if (rc.status != mpc::QpStatus::Solved && rc.status != mpc::QpStatus::Infeasible) {
        ++fallbacks;
        if (fallbacks <= 5)
          fmt::print("  to the lambda form: {} ({}), lambda form {}, last violation {:.3g}, rounds {}\n",
                     mpc::to_string(rc.status), rc.detail, mpc::to_string(sl), cut.last_violation(), cut.rounds());
      }
      if (sl == mpc::QpStatus::Solved && rc.status == mpc::QpStatus::Solved)
        dJ = std::max(dJ, std::abs(p->cost(cut.full_z(), x) - Jl) / std::max(1.0, std::abs(Jl)));
    }
    const std::string table = n == 3 ? fmt::format("facet table {} rows", p->num_lambda() * (p->num_lambda() - 1) / 2)
                                     : fmt::format("facet oracle, {} simplex steps in all", cut.separator()->total_steps());
    fmt::print(
        "{}: n = {}, {} generators, {} states ({} solved), status agreement {}/{} ({} to the lambda form), "
        "largest relative |J_cut - J_lambda| {:.2g}; {} built in {:.1f} ms, pool {}\n",
        control::name(k), n, p->num_lambda(), states, solved, agree, states, fallbacks, dJ, table, build_ms,
        cut.pool_size());
    fmt::print("  lambda form ({} variables): median {:.1f} us, mean {:.1f} us, {:.1f} steps/QP\n", p->num_variables(),
               median(tl), mean(tl), static_cast<double>(it_l) / states);
    fmt::print("  facet rows ({} variables):  median {:.1f} us, mean {:.1f} us, {:.1f} steps/QP, {:.2f} rounds/QP\n",
               p->state_dim() + p->horizon(), median(tc), mean(tc), static_cast<double>(it_c) / states, mean(rounds));
  }
  return 0;
}
