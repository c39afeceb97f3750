// Benchmark: the exact tube plan with Z kept as a zonotope (control/exact_plan.h), the fallback
// of the tube controllers where the backed-off QP fails. For each tube model of an n >= 3
// problem, at support points of K_H = K̄_H ⊕ Z (on its boundary, where the fallback runs): the
// time to set up the exact simplex over K̄_H's vertices and Z's generators, one exact
// representation x = x̄0 + c + G λ, and one whole plan (representation, H stages, verification).
//
//   bench_exact_plan [problem.yaml] [--points N] [--bit-budget B]
//
// --bit-budget is SetBundleOptions::tightening_bit_budget (0: X̄, Ū rounded to 2^-40).
#include <fmt/core.h>

#include <chrono>
#include <random>
#include <string>

#include "tubecert/control/exact_plan.h"
#include "tubecert/design/tube_sets.h"
#include "tubecert/geometry/lp.h"
#include "tubecert/io/problem_file.h"

using namespace tubecert;

namespace {
double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}
}  // namespace

int main(int argc, char** argv) {
  std::string file = "examples/three_state.yaml";
  int points = 10;
  std::int64_t budget = 4096;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--points" && i + 1 < argc) points = std::stoi(argv[++i]);
    else if (a == "--bit-budget" && i + 1 < argc) budget = std::stoll(argv[++i]);
    else file = a;
  }
  const design::Design d = design::make_design(io::load_problem(file));
  SetBundleOptions so;
  so.tightening_bit_budget = budget;
  auto t0 = std::chrono::steady_clock::now();
  const design::ModelSets all = design::compute_tube_sets(d, so);
  fmt::print("{}: sets {:.3f} s (bit budget {})\n", file, seconds_since(t0), budget);
  std::mt19937 rng(3);
  std::uniform_int_distribution<int> pick(-3, 3);
  for (const design::TubeSets& t : all) {
    const SetBundle& s = t.sets;
    if (!s.Z_zonotope) continue;
    const Eigen::Index n = s.Z_zonotope->dim();
    const Polytope& K = s.K_bar.back();
    t0 = std::chrono::steady_clock::now();
    const geometry_detail::ZonotopeSumLp sum(K, *s.Z_zonotope);
    const double setup = seconds_since(t0);
    const control::ExactTubePlanner planner(s, t.model.A, t.model.B, t.model.K, t.model.plant_input);
    double rep = 0, plan = 0;
    int planned = 0;
    for (int p = 0; p < points; ++p) {
      QVector a(n);
      do {
        for (Eigen::Index k = 0; k < n; ++k) a(k) = pick(rng);
      } while (a.isZero());
      const LpResult lp = lp_maximize(K.A(), K.b(), a);
      const QVector x = lp.x + s.Z_zonotope->support_point(a);
      t0 = std::chrono::steady_clock::now();
      const bool in = sum.represent(x).has_value();
      rep += seconds_since(t0);
      t0 = std::chrono::steady_clock::now();
      const control::ExactPlanOutcome o = planner.plan(x);
      plan += seconds_since(t0);
      planned += in && o.plan.has_value();
    }
    fmt::print(
        "  {}: K̄_H {} rows, {} vertices; Z {} generators; X̄ offsets {} bits (rounded to 2^-{}: {})\n"
        "    set-up {:.3f} s; per point: representation {:.4f} s, plan {:.4f} s (the first includes the set-up); "
        "{} of {} boundary points planned\n",
        t.model.key, K.A().rows(), K.vertices().rows(), s.Z_zonotope->num_generators(), s.tightening_exact_bits,
        s.tightening_round_bits, s.tightening_round_bits > 0 ? "yes" : "no", setup, rep / points, plan / points,
        planned, points);
  }
  return 0;
}
