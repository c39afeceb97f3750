// Benchmark: exact membership tests in the sets of an n >= 3 problem with Z kept as a
// zonotope: x ∈ Z and x ∈ K_H = K̄_H ⊕ Z by ZonotopeSumRows (geometry/zonotope_rows.h), at
// random points of Z's bounding box and of X: the time to build the rows, and per point.
// (The general exact LP, Zonotope::contains, did not finish one point of the 3-state
// example's Z, 333 generators, in 10 minutes.)
//
//   bench_membership [problem.yaml] [--points N]
#include <fmt/core.h>

#include <chrono>
#include <random>
#include <string>

#include "tubecert/design/tube_sets.h"
#include "tubecert/geometry/zonotope_rows.h"
#include "tubecert/io/problem_file.h"

using namespace tubecert;

int main(int argc, char** argv) {
  std::string file = "examples/three_state.yaml";
  int points = 50;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--points" && i + 1 < argc) points = std::stoi(argv[++i]);
    else file = a;
  }
  const design::Design d = design::make_design(io::load_problem(file));
  std::mt19937 rng(1);
  for (const design::TubeSetsOutcome& o : design::compute_tube_sets_each(d)) {
    if (!o.sets) continue;
    const SetBundle& s = o.sets->sets;
    if (!s.Z_zonotope) continue;
    const Zonotope& Z = *s.Z_zonotope;
    const Eigen::Index n = Z.dim();
    QVector lo(n), hi(n);
    for (Eigen::Index j = 0; j < n; ++j) {
      QVector e = QVector::Zero(n);
      e(j) = 1;
      hi(j) = Z.support(e);
      lo(j) = -Z.support(QVector(-e));
    }
    auto sample = [&](const QVector& l, const QVector& h) {
      QVector x(n);
      for (Eigen::Index j = 0; j < n; ++j) {
        const double t = std::uniform_real_distribution<double>(0, 1)(rng);
        x(j) = from_double(to_double(l(j)) + t * (to_double(h(j)) - to_double(l(j))));
      }
      return x;
    };
    for (int which = 0; which < 2; ++which) {
      auto t0 = std::chrono::steady_clock::now();
      const ZonotopeSumRows rows = which == 0 ? ZonotopeSumRows(Z) : ZonotopeSumRows(s.K_bar.back(), Z);
      const double build = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      QVector l = lo, h = hi;
      if (which == 1) std::tie(l, h) = d.rmpc.X.bounding_box();
      int in = 0;
      std::int64_t exact_rows = 0;
      t0 = std::chrono::steady_clock::now();
      for (int k = 0; k < points; ++k) {
        const ZonotopeSumRows::Decision dec = rows.decide(sample(l, h), false);
        in += dec.holds;
        exact_rows += dec.exact_rows;
      }
      const double sec = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      // The exact margin (the exact minimum over the rows the filter cannot separate from it).
      const int exact_points = std::max(1, points / 20);
      std::int64_t margin_rows = 0;
      t0 = std::chrono::steady_clock::now();
      for (int k = 0; k < exact_points; ++k) margin_rows += rows.decide(sample(l, h), true).exact_rows;
      const double sec_exact = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      fmt::print("{}: {} ({} generators): {} rows built in {:.3f} s; {} points, {} inside, {} rows decided exactly, "
                 "{:.2e} s per point; with the exact margin: {} points, {:.1f} rows each, {:.2e} s per point\n",
                 o.model.key, which == 0 ? "Z" : "K_H = K_bar_H + Z", Z.num_generators(), rows.rows(), build, points, in,
                 exact_rows, sec / points, exact_points, double(margin_rows) / exact_points, sec_exact / exact_points);
    }
  }
}
