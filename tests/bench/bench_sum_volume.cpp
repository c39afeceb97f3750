// Benchmark: vol(K_H) = vol(K̄_H ⊕ Z) by geometry/sum_volume.h for both models of a problem
// (Z kept as a zonotope): the time, the proven enclosure [lo, hi], the path taken and the
// number of generator subsets and hulls, under the default budget or a given one.
//
//   bench_sum_volume [problem.yaml] [--max-work W] [--max-hull-points H] [--max-exact-work E] [--round-bits B]
#include <fmt/core.h>

#include <chrono>
#include <string>

#include "tubecert/design/tube_sets.h"
#include "tubecert/geometry/sum_volume.h"
#include "tubecert/io/problem_file.h"

using namespace tubecert;

int main(int argc, char** argv) {
  std::string file = "examples/three_state.yaml";
  SumVolumeOptions opt;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--max-work" && i + 1 < argc) opt.max_work = std::stod(argv[++i]);
    else if (a == "--max-hull-points" && i + 1 < argc) opt.max_hull_points = std::stod(argv[++i]);
    else if (a == "--max-exact-work" && i + 1 < argc) opt.max_exact_work = std::stod(argv[++i]);
    else if (a == "--round-bits" && i + 1 < argc) opt.round_bits = std::stoll(argv[++i]);
    else file = a;
  }
  const design::Design d = design::make_design(io::load_problem(file));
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
  }
}
