// Benchmark: vol(K_H) = vol(K̄_H ⊕ Z) by geometry/sum_volume.h for both models of a problem
// (Z kept as a zonotope): the time, the proven enclosure [lo, hi], the path taken and the
// number of generator subsets and hulls, under the default budget or a given one. With
// --monte-carlo N, also an independent (unproven) estimate: the fraction of N uniform random
// points of X's bounding box that the exact membership test puts in K̄_H ⊕ Z, times the box's
// volume, ± one standard deviation.
//
//   bench_sum_volume [problem.yaml] [--max-work W] [--max-hull-points H] [--max-exact-work E] [--round-bits B]
//                    [--monte-carlo N]
#include <fmt/core.h>

#include <chrono>
#include <cmath>
#include <random>
#include <string>

#include "tubecert/design/tube_sets.h"
#include "tubecert/geometry/sum_volume.h"
#include "tubecert/geometry/zonotope_membership.h"
#include "tubecert/io/problem_file.h"

using namespace tubecert;

int main(int argc, char** argv) {
  std::string file = "examples/three_state.yaml";
  SumVolumeOptions opt;
  int monte_carlo = 0;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--max-work" && i + 1 < argc) opt.max_work = std::stod(argv[++i]);
    else if (a == "--max-hull-points" && i + 1 < argc) opt.max_hull_points = std::stod(argv[++i]);
    else if (a == "--max-exact-work" && i + 1 < argc) opt.max_exact_work = std::stod(argv[++i]);
    else if (a == "--round-bits" && i + 1 < argc) opt.round_bits = std::stoll(argv[++i]);
    else if (a == "--monte-carlo" && i + 1 < argc) monte_carlo = std::stoi(argv[++i]);
    else file = a;
  }
  const design::Design d = design::make_design(io::load_problem(file));
  std::mt19937 rng(7);
  for (const design::TubeSetsOutcome& o : design::compute_tube_sets_each(d)) {
    if (!o.sets || !o.sets->sets.Z_zonotope) continue;
    const SetBundle& s = o.sets->sets;
    const auto t0 = std::chrono::steady_clock::now();
    const SumVolume v = sum_volume(s.K_bar.back(), *s.Z_zonotope, opt);
    const double t = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    fmt::print("{}: n = {}, K_bar_H {} vertices ({} bits), Z {} generators ({} bits): vol(K_H) in [{}, {}], {}; {:.3g} subsets, "
               "{:.0f} hulls; {:.3f} s\n",
               o.model.key, s.K_bar.back().dim(), s.K_bar.back().num_vertices(), max_bit_length(s.K_bar.back().vertices()),
               v.generators, max_bit_length(s.Z_zonotope->generators()), to_directed_decimal(v.lo, 12, false),
               to_directed_decimal(v.hi, 12, true), v.method(), v.subsets, v.hulls, t);
    if (monte_carlo > 0) {
      const ZonotopeMembership in_K_H(s.K_bar.back(), *s.Z_zonotope);
      const auto [lo, hi] = d.rmpc.X.bounding_box();
      const Eigen::Index n = lo.size();
      double box = 1;
      for (Eigen::Index j = 0; j < n; ++j) box *= to_double(hi(j)) - to_double(lo(j));
      int hits = 0;
      for (int k = 0; k < monte_carlo; ++k) {
        QVector x(n);
        for (Eigen::Index j = 0; j < n; ++j)
          x(j) = from_double(to_double(lo(j)) +
                             std::uniform_real_distribution<double>(0, 1)(rng) * (to_double(hi(j)) - to_double(lo(j))));
        hits += in_K_H.decide(to_double(x), Eigen::VectorXd(), [&] { return x; }, false).holds;
      }
      const double p = static_cast<double>(hits) / monte_carlo;
      fmt::print("  Monte Carlo ({} points, seed 7): vol(K_H) ~ {:.6g} +- {:.2g} (one standard deviation)\n", monte_carlo,
                 p * box, box * std::sqrt(p * (1 - p) / monte_carlo));
    }
  }
}
