// Benchmark: exact membership tests in the sets of an n >= 3 problem with Z kept as a
// zonotope: x ∈ Z by the exact LP (Zonotope::contains) and x ∈ K_H = K̄_H ⊕ Z
// (SetBundle::K_H_contains), at random points of Z's bounding box and of X.
//
//   bench_membership [problem.yaml] [--points N]
#include <fmt/core.h>

#include <chrono>
#include <random>
#include <string>

#include "tubecert/design/tube_sets.h"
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
    int in = 0;
    auto t0 = std::chrono::steady_clock::now();
    for (int k = 0; k < points; ++k) in += Z.contains(sample(lo, hi));
    double sec = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    fmt::print("{}: Z ({} generators): {} points, {} inside, {:.4f} s per exact LP\n", o.model.key,
               Z.num_generators(), points, in, sec / points);
    auto [xlo, xhi] = d.rmpc.X.bounding_box();
    in = 0;
    t0 = std::chrono::steady_clock::now();
    for (int k = 0; k < points; ++k) in += s.K_H_contains(sample(xlo, xhi));
    sec = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    fmt::print("{}: K_H = K_bar_H + Z: {} points, {} inside, {:.4f} s per exact LP\n", o.model.key, points, in,
               sec / points);
  }
}
