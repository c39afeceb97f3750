// Benchmark: the three exact Pre methods of invariance/pre.h on the Pre recursion (M24) of a
// problem's models, K̄_j = Pre(K̄_{j−1}) ∩ X̄ for x+ = A x + B u, u ∈ Ū:
//   elimination  pre_set              (Fourier–Motzkin on the lifted system, then reduction)
//   vertices     pre_set_by_vertices  (vertices of the lifted polytope, projected, hull)
//   inverse      pre_set_by_inverse   (A⁻¹ (K̄ ⊕ (−B Ū)), then ∩ X̄; A invertible only)
// Each step starts from the same K̄_{j−1} (the elimination result) and the three results are
// compared exactly (Polytope ==); a disagreement is printed and makes the exit status 1.
//
//   bench_pre [problem.yaml ...]      (default: examples/two_mass_drive.yaml)
#include <fmt/core.h>

#include <Eigen/LU>

#include <string>
#include <vector>

#include "bench_util.h"
#include "tubecert/design/tube_sets.h"
#include "tubecert/invariance/pre.h"
#include "tubecert/io/problem_file.h"

using namespace tubecert;
using tubecert_bench::seconds;

int main(int argc, char** argv) {
  int status = 0;
  SetBundleOptions opt;
  opt.certify = false;
  tubecert_bench::for_each_model(
      tubecert_bench::problem_files({argv + 1, argv + argc}, "two_mass_drive"), opt,
      [&](const design::Design& d, const design::TubeSetsOutcome& o) {
        const SetModel m = o.model.set_model();
        const SetBundle& s = o.sets->sets;
        const bool invertible = Eigen::FullPivLU<QMatrix>(m.A).isInvertible();
        fmt::print("{} / {} (n = {}): seconds per step, elimination / vertices / inverse\n", d.problem.name, o.model.key,
                   m.A.rows());
        for (std::size_t j = 1; j < s.K_bar.size(); ++j) {
          const Polytope& S = s.K_bar[j - 1];
          Polytope e, v, i;
          const double te = seconds([&] { e = pre_set(S, m.A, m.B, s.U_bar, s.X_bar); e.vertices(); });
          const double tv = seconds([&] { v = pre_set_by_vertices(S, m.A, m.B, s.U_bar, s.X_bar); v.A(); });
          double ti = -1;
          if (invertible) ti = seconds([&] { i = pre_set_by_inverse(S, m.A, m.B, s.U_bar).intersect(s.X_bar); i.A(); i.vertices(); });
          const bool same = e == v && (!invertible || e == i);
          if (!same) status = 1;
          fmt::print("  j = {}: {:8.3f} / {:8.3f} / {:8.3f}   K̄_j {} facets, {} vertices{}\n", j, te, tv, ti,
                     e.num_facets(), e.num_vertices(), same ? "" : "   DISAGREE");
        }
      });
  return status;
}
