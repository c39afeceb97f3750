// Benchmark: every set of both prediction models (docs/method.md §3, (M20), (M24)) with the
// certificates of §6, in exact arithmetic, as `tubecert sets` computes them.
//
//   bench_sets [problem.yaml ...] [--repeat N] [--explicit] [--epsilon E]
//
// Default problems: examples/reference.yaml and the n >= 3 examples. The design stage (LQR
// gains, W, W_ℓ1: the (M21b) experiment when W_ℓ1 is not given) runs once per problem outside
// the timed region; then, per run, compute_tube_sets_each (design/tube_sets.h) with the wall
// time of each stage from SetBundle::timings and the CPU time of the process (one thread).
// --explicit forms Z and K_H as polytopes also for n >= 3 (ExplicitSets::Always); --epsilon
// replaces every problem's mpc.mrpi_epsilon (a decimal, read exactly), e.g. the 4-state chain
// double_integrator4.yaml at 5e-5.
#include <fmt/core.h>

#include <ctime>
#include <optional>
#include <string>
#include <vector>

#include "tubecert/design/tube_sets.h"
#include "tubecert/io/problem_file.h"

using namespace tubecert;

namespace {

std::string sizes(const Polytope& P) { return fmt::format("{} facets / {} vertices", P.num_facets(), P.num_vertices()); }

double run(const design::Design& d, const SetBundleOptions& opt) {
  const std::clock_t c0 = std::clock();
  for (const design::TubeSetsOutcome& o : design::compute_tube_sets_each(d, opt)) {
    fmt::print("  {}:\n", o.model.key);
    if (!o.sets) {
      fmt::print("    no sets: {}\n", o.failure);
      continue;
    }
    const SetBundle& s = o.sets->sets;
    const SetBundleTimings& t = s.timings;
    const std::string z = s.explicit_sets ? sizes(s.Z) : fmt::format("zonotope, {} generators", s.Z_zonotope->num_generators());
    fmt::print("    mRPI (M20)          {:8.3f} s   s = {}, alpha = {:.3g}; Z: {}\n", t.mrpi, s.mrpi.s,
               to_double(s.mrpi.alpha), z);
    fmt::print("    tightening          {:8.3f} s   X_bar: {}\n", t.tightening, sizes(s.X_bar));
    fmt::print("    terminal sets       {:8.3f} s   Xf_bar: {} ({} steps); Xf: {} ({} steps)\n", t.terminal_sets,
               sizes(s.Xf_bar), s.Xf_bar_iterations, sizes(s.Xf_nominal), s.Xf_nominal_iterations);
    fmt::print("    K_bar_0..{} (M24)    {:8.3f} s   K_bar_H: {}\n", o.model.H, t.controllable_sets, sizes(s.K_bar.back()));
    if (s.explicit_sets)
      fmt::print("    K_H = K_bar_H + Z   {:8.3f} s   K_H: {}, volume {:.6g}\n", t.K_H, sizes(s.K_H),
                 to_double(s.K_H.volume()));
    else
      fmt::print("    K_H = K_bar_H + Z   {:8.3f} s   kept as the sum\n", t.K_H);
    int fails = 0;
    for (const Certificate& c : s.certificates) fails += c.holds ? 0 : 1;
    fmt::print("    certificates        {:8.3f} s   {} checked, {} fail\n", t.certificates, s.certificates.size(), fails);
    fmt::print("    total               {:8.3f} s\n", o.sets->seconds);
  }
  return double(std::clock() - c0) / CLOCKS_PER_SEC;
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> files;
  int repeat = 1;
  SetBundleOptions opt;
  opt.threads = 1;  // one model after the other: the wall time per model is its own
  std::optional<Rational> epsilon;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--repeat" && i + 1 < argc) repeat = std::stoi(argv[++i]);
    else if (a == "--explicit") opt.explicit_sets = ExplicitSets::Always;
    else if (a == "--epsilon" && i + 1 < argc) epsilon = parse_decimal(argv[++i]);
    else files.push_back(a);
  }
  if (files.empty())
    for (const char* f : {"reference.yaml", "three_state.yaml", "double_integrator4.yaml", "two_mass_drive.yaml",
                          "six_state.yaml"})
      files.push_back(std::string(TUBECERT_SOURCE_DIR) + "/examples/" + f);
  for (const std::string& f : files) {
    Problem p = io::load_problem(f);
    if (epsilon) p.mrpi_epsilon = *epsilon;
    const design::Design d = design::make_design(p);
    for (int r = 0; r < repeat; ++r) {
      fmt::print("{} (n = {}, H = {}, eps = {}){}\n", d.problem.name, d.problem.n(), d.problem.H,
                 to_decimal_string(d.problem.mrpi_epsilon, 6), repeat > 1 ? fmt::format(", run {}", r + 1) : "");
      fmt::print("  both models: {:.3f} s cpu\n", run(d, opt));
    }
  }
  return 0;
}
