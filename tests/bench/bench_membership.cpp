// Benchmark: exact membership tests in the sets of an n >= 3 problem with Z kept as a
// zonotope: x ∈ Z and x ∈ K_H = K̄_H ⊕ Z by both engines of geometry/zonotope_membership.h
// (the candidate-normal rows, when they fit in --max-rows, and the LP), at random points of Z's
// bounding box and of X: the time to build each, per point, per point with the margin, and
// whether the two engines' verdicts agree. (The general exact LP, Zonotope::contains, did not
// finish one point of the 3-state example's Z, 333 generators, in 10 minutes.)
//
//   bench_membership [problem.yaml] [--points N] [--max-rows R]
#include <fmt/core.h>

#include <chrono>
#include <random>
#include <string>

#include "tubecert/design/tube_sets.h"
#include "tubecert/geometry/zonotope_membership.h"
#include "tubecert/io/problem_file.h"

using namespace tubecert;

int main(int argc, char** argv) {
  std::string file = "examples/three_state.yaml";
  int points = 50;
  std::int64_t max_rows = 2000000;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--points" && i + 1 < argc) points = std::stoi(argv[++i]);
    else if (a == "--max-rows" && i + 1 < argc) max_rows = std::stoll(argv[++i]);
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
      const Polytope* P = which == 0 ? nullptr : &s.K_bar.back();
      QVector l = lo, h = hi;
      if (which == 1) std::tie(l, h) = d.rmpc.X.bounding_box();
      std::vector<QVector> pts;
      for (int k = 0; k < points; ++k) pts.push_back(sample(l, h));
      std::vector<bool> verdict_rows;
      for (ZonotopeMembership::Method m : {ZonotopeMembership::Method::kRows, ZonotopeMembership::Method::kLp}) {
        const bool rows = m == ZonotopeMembership::Method::kRows;
        if (rows && ZonotopeSumRows::candidate_rows(Z.num_generators(), n) > max_rows) {
          fmt::print("{}: {} ({} generators): rows: over {} candidate rows, skipped\n", o.model.key,
                     which == 0 ? "Z" : "K_H = K_bar_H + Z", Z.num_generators(), max_rows);
          continue;
        }
        auto t0 = std::chrono::steady_clock::now();
        const ZonotopeMembership test = P ? ZonotopeMembership(*P, Z, m) : ZonotopeMembership(Z, m);
        const double build = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        int in = 0, disagree = 0;
        std::vector<double> times[2];
        for (int with_margin = 0; with_margin < 2; ++with_margin) {
          t0 = std::chrono::steady_clock::now();
          for (int k = 0; k < points; ++k) {
            const QVector& y = pts[static_cast<std::size_t>(k)];
            const ZonotopeMembership::Decision dec =
                test.decide(to_double(y), Eigen::VectorXd(), [&] { return y; }, with_margin == 1);
            if (with_margin) continue;
            in += dec.holds;
            if (rows) verdict_rows.push_back(dec.holds);
            else if (!verdict_rows.empty()) disagree += verdict_rows[static_cast<std::size_t>(k)] != dec.holds;
          }
          times[with_margin].push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() / points);
        }
        fmt::print("{}: {} ({} generators): {}: built in {:.3f} s{}; {} points, {} inside; {:.2e} s per point, {:.2e} s with "
                   "the margin estimate{}\n",
                   o.model.key, which == 0 ? "Z" : "K_H = K_bar_H + Z", Z.num_generators(), rows ? "rows" : "LP", build,
                   rows ? fmt::format(" ({} rows)", test.rows()) : std::string(), points, in, times[0][0], times[1][0],
                   !rows && !verdict_rows.empty() ? fmt::format("; {} verdicts differ from the rows'", disagree) : std::string());
      }
    }
  }
}
