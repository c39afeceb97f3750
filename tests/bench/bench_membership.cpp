// Benchmark: exact membership tests in the sets of an n >= 3 problem with Z kept as a
// zonotope: x ∈ Z and x ∈ K_H = K̄_H ⊕ Z by both engines of geometry/zonotope_membership.h
// (the candidate-normal rows, when they fit in --max-rows, and the LP), at random points of Z's
// bounding box and of X: the time to build each, per point, per point with the margin, and
// whether the two engines' verdicts agree. (The general exact LP, Zonotope::contains, did not
// finish one point of the 3-state example's Z, 333 generators, in 10 minutes.) Then, for Z,
// points near its boundary as the run certificates see them (on the ray from the centre
// through a random support point, 10⁻⁷ of the way inside): the rows with and without their
// cell index (geometry/zonotope_rows.h) and the LP, per point with the margin, the share of
// rows the cells scan, and whether the verdicts, margins and rows agree.
//
//   bench_membership [problem.yaml] [--points N] [--max-rows R]
#include <fmt/core.h>

#include <chrono>
#include <random>
#include <string>

#include "tubecert/design/tube_sets.h"
#include "tubecert/geometry/zonotope_membership.h"
#include "tubecert/geometry/zonotope_rows.h"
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
    if (geometry_detail::ZonotopeSumRows::candidate_rows(Z.num_generators(), n) <= max_rows) {
      std::vector<QVector> near;
      for (int k = 0; k < points; ++k) {
        QVector a(n);
        for (Eigen::Index j = 0; j < n; ++j) a(j) = from_double(std::normal_distribution<double>(0, 1)(rng));
        const QVector x = Z.support_point(a);
        near.push_back(from_double(to_double(QVector(Z.centre() + (x - Z.centre()) * Rational(9999999, 10000000)))));
      }
      auto t0 = std::chrono::steady_clock::now();
      const geometry_detail::ZonotopeSumRows cells(Z);
      const double build = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      const geometry_detail::ZonotopeSumRows full = cells.without_cells();
      const geometry_detail::ZonotopeSumLp lp(Z);
      std::vector<geometry_detail::ZonotopeSumRows::Decision> dc, df;
      std::vector<geometry_detail::ZonotopeSumLp::Decision> dl;
      double tc = 0, tf = 0, tl = 0;
      std::int64_t scanned = 0;
      for (const QVector& y : near) {
        const Eigen::VectorXd yd = to_double(y);
        auto s0 = std::chrono::steady_clock::now();
        dc.push_back(cells.decide(yd, Eigen::VectorXd(), [&] { return y; }, false));
        auto s1 = std::chrono::steady_clock::now();
        df.push_back(full.decide(yd, Eigen::VectorXd(), [&] { return y; }, false));
        auto s2 = std::chrono::steady_clock::now();
        dl.push_back(lp.decide(yd, [&] { return y; }, true));
        auto s3 = std::chrono::steady_clock::now();
        tc += std::chrono::duration<double>(s1 - s0).count();
        tf += std::chrono::duration<double>(s2 - s1).count();
        tl += std::chrono::duration<double>(s3 - s2).count();
        scanned += dc.back().rows_scanned;
      }
      int same = 0, in = 0;
      double dmargin = 0;
      for (std::size_t k = 0; k < near.size(); ++k) {
        same += dc[k].holds == df[k].holds && dc[k].holds == dl[k].holds && dc[k].margin == df[k].margin && dc[k].row == df[k].row;
        in += dc[k].holds;
        dmargin = std::max(dmargin, std::abs(dc[k].margin - dl[k].margin));
      }
      fmt::print("{}: Z near its boundary: rows built in {:.3f} s ({} rows, {} cells); {} points, {} inside; per point with the "
                 "margin: cells {:.2e} s (scanning {:.1f} % of the rows), all rows {:.2e} s, LP {:.2e} s; {} of {} agree "
                 "(verdicts of all three, margin and row of both scans); rows' margin − LP's: at most {:.1e}\n",
                 o.model.key, build, cells.rows(), cells.cells(), points, in, tc / points,
                 100.0 * static_cast<double>(scanned) / static_cast<double>(points) / static_cast<double>(cells.rows()), tf / points,
                 tl / points, same, points, dmargin);
    }
    for (int which = 0; which < 2; ++which) {
      const Polytope* P = which == 0 ? nullptr : &s.K_bar.back();
      QVector l = lo, h = hi;
      if (which == 1) std::tie(l, h) = d.rmpc.X.bounding_box();
      std::vector<QVector> pts;
      for (int k = 0; k < points; ++k) pts.push_back(sample(l, h));
      std::vector<bool> verdict_rows;
      for (ZonotopeMembership::Method m : {ZonotopeMembership::Method::kRows, ZonotopeMembership::Method::kLp}) {
        const bool rows = m == ZonotopeMembership::Method::kRows;
        if (rows && geometry_detail::ZonotopeSumRows::candidate_rows(Z.num_generators(), n) > max_rows) {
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
