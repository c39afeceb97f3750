// Timings of the exact n-D convex hull (quickhull in integer homogeneous arithmetic, then its
// independent check) on the kinds of point sets the n-D metrics hand it (not a test; built, not
// run by ctest).
//   build/tests/bench_hull_nd [repeats]
// Cases: lattice points of {−k..k}ⁿ inside an ellipsoid or a cut cube (the hull of a sweep's
// feasible grid points: many coplanar points), and each hull's vertices plus each vertex of the
// metrics' B(δ) (eval::ball_polytope; the candidate points of (M22)'s sum).
// Prints, per case, the points, the facets and vertices found and the mean wall time.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "bench_util.h"
#include "tubecert/eval/metrics.h"
#include "tubecert/geometry/polytope.h"

using namespace tubecert;

namespace {

/// The points x of {−k..k}ⁿ with keep(x).
template <class Keep>
QMatrix lattice_points(int n, int k, Keep keep) {
  std::vector<std::vector<long>> pts;
  std::vector<long> x(static_cast<std::size_t>(n), -k);
  for (;;) {
    if (keep(x)) pts.push_back(x);
    int i = 0;
    while (i < n && x[static_cast<std::size_t>(i)] == k) x[static_cast<std::size_t>(i++)] = -k;
    if (i == n) break;
    ++x[static_cast<std::size_t>(i)];
  }
  QMatrix V(static_cast<Eigen::Index>(pts.size()), n);
  for (std::size_t r = 0; r < pts.size(); ++r)
    for (int j = 0; j < n; ++j) V(static_cast<Eigen::Index>(r), j) = pts[r][static_cast<std::size_t>(j)];
  return V;
}

/// The points of {−k..k}ⁿ with Σ (x_i / a_i)² <= 1, a_i = k (1 + i / (2n)) (an ellipsoid, not a
/// ball, so that the hull has few symmetries).
QMatrix lattice_ellipsoid(int n, int k) {
  return lattice_points(n, k, [&](const std::vector<long>& x) {
    double s = 0;
    for (int i = 0; i < n; ++i) {
      const double a = k * (1.0 + i / (2.0 * n));
      s += (x[static_cast<std::size_t>(i)] / a) * (x[static_cast<std::size_t>(i)] / a);
    }
    return s <= 1;
  });
}

/// The points of {−1, 0, 1}ⁿ with Σ w_i |x_i| <= n / 2, w_i = 1 + i / (2n): a lattice cube's
/// corner cut off by a slanted plane (like a 6-D sweep's feasible points at a coarse grid step).
QMatrix lattice_cut_cube(int n) {
  return lattice_points(n, 1, [&](const std::vector<long>& x) {
    double s = 0;
    for (int i = 0; i < n; ++i) s += (1.0 + i / (2.0 * n)) * std::abs(x[static_cast<std::size_t>(i)]);
    return s <= n / 2.0;
  });
}

/// Every vertex of P plus each vertex of the metrics' B(δ) (eval::ball_polytope: the
/// cross-polytope and the inscribed cube for n >= 3): the candidate points of P ⊕ B(δ).
QMatrix sum_candidates(const Polytope& P, const Rational& delta) {
  const QMatrix& V = P.vertices();
  const QMatrix B = eval::ball_polytope(delta, P.dim(), 32).vertices();
  QMatrix S(V.rows() * B.rows(), P.dim());
  Eigen::Index r = 0;
  for (Eigen::Index i = 0; i < V.rows(); ++i)
    for (Eigen::Index b = 0; b < B.rows(); ++b) S.row(r++) = V.row(i) + B.row(b);
  return S;
}

}  // namespace

int main(int argc, char** argv) {
  const int repeats = argc > 1 ? std::atoi(argv[1]) : 1;
  if (repeats < 1) {
    std::fprintf(stderr, "usage: bench_hull_nd [repeats >= 1]\n");
    return 2;
  }
  struct Case {
    std::string name;
    QMatrix V;
  };
  const Case cases[] = {
      {"lattice ellipsoid n=3 k=10", lattice_ellipsoid(3, 10)}, {"lattice ellipsoid n=4 k=4", lattice_ellipsoid(4, 4)},
      {"lattice ellipsoid n=5 k=3", lattice_ellipsoid(5, 3)},   {"lattice cut cube n=5", lattice_cut_cube(5)},
      {"lattice cut cube n=6", lattice_cut_cube(6)},
  };
  std::printf("%-34s %8s %8s %8s %10s\n", "case", "points", "facets", "vertices", "seconds");
  auto timed = [&](const std::string& name, const QMatrix& V) {
    Polytope P = Polytope::empty(V.cols());
    double t = 0;
    for (int r = 0; r < repeats; ++r)
      t += tubecert_bench::seconds([&] {
        P = Polytope::from_vertices(V);
        (void)P.num_facets();
      });
    std::printf("%-34s %8ld %8ld %8ld %10.3f\n", name.c_str(), static_cast<long>(V.rows()),
                static_cast<long>(P.num_facets()), static_cast<long>(P.num_vertices()), t / repeats);
    std::fflush(stdout);
    return P;
  };
  for (const Case& c : cases) {
    const Polytope hull = timed(c.name, c.V);
    timed("  its vertices + B(1/4)", sum_candidates(hull, Rational(1, 4)));
  }
  return 0;
}
