// Timings of typical Polytope operations (not a test; built, not run by ctest).
//   build-*/tests/bench_polytope [repeats]
// Prints the mean CPU time (this thread) per operation.
#include <ctime>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <string>

#include "tubecert/geometry/lp.h"
#include "tubecert/geometry/polytope.h"

using namespace tubecert;

namespace {

/// k rational points on the ellipse (a cos, b sin) via t ↦ ((1−t²)/(1+t²), 2t/(1+t²)),
/// rotated by a phase: a polygon with k facets, every vertex extreme.
Polytope rational_gon(int k, const Rational& a, const Rational& b, int phase) {
  QMatrix V(k, 2);
  for (int i = 0; i < k; ++i) {
    const double ang = 2 * M_PI * (i + 0.37 * phase) / k;
    Rational t(static_cast<long>(std::lround(std::tan(ang / 2) * 1000)), 1000);
    t.canonicalize();
    const Rational d = 1 + t * t;
    V(i, 0) = a * (1 - t * t) / d;
    V(i, 1) = b * 2 * t / d;
  }
  return Polytope::from_vertices(V);
}

/// The same shape with coordinates that are exact values of doubles (53-bit mantissas), as
/// sets computed from double-precision gains are.
Polytope double_gon(int k, double a, double b, int phase) {
  QMatrix V(k, 2);
  for (int i = 0; i < k; ++i) {
    const double ang = 2 * M_PI * (i + 0.37 * phase) / k;
    V(i, 0) = from_double(a * std::cos(ang));
    V(i, 1) = from_double(b * std::sin(ang));
  }
  return Polytope::from_vertices(V);
}

/// CPU time of this thread (the machine may be shared: wall time would count waiting).
double thread_cpu_us() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) * 1e6 + static_cast<double>(ts.tv_nsec) * 1e-3;
}

double time_us(int repeats, const std::function<void()>& f) {
  f();  // warm-up
  const double t0 = thread_cpu_us();
  for (int r = 0; r < repeats; ++r) f();
  return (thread_cpu_us() - t0) / repeats;
}

void row(const std::string& name, double us) { std::printf("  %-52s %10.1f us\n", name.c_str(), us); }

long sink = 0;  // consumed at the end so the work is not optimised away

void planar_suite(const char* title, const Polytope& P, const Polytope& Q, int repeats) {
  std::printf("%s (P: %ld vertices, Q: %ld vertices)\n", title, static_cast<long>(P.num_vertices()),
              static_cast<long>(Q.num_vertices()));
  const QMatrix A = P.A();
  const QVector b = P.b();
  const QMatrix V = P.vertices();
  const Polytope big = P.scale(Rational(3));
  QVector dir(2);
  dir << Rational(3, 7), Rational(-5, 11);
  row("H->V (from_halfspaces, 20 rows)", time_us(repeats, [&] { sink += Polytope::from_halfspaces(A, b).num_vertices(); }));
  row("V->H (from_vertices + A())", time_us(repeats, [&] { sink += Polytope::from_vertices(V).A().rows(); }));
  row("Minkowski sum P + Q", time_us(repeats, [&] { sink += P.minkowski_sum(Q).num_vertices(); }));
  row("Pontryagin difference 3P - Q", time_us(repeats, [&] { sink += big.pontryagin_difference(Q).num_vertices(); }));
  row("intersection P n Q", time_us(repeats, [&] { sink += P.intersect(Q).num_vertices(); }));
  row("contains 3P ⊇ Q", time_us(repeats, [&] { sink += big.contains(Q); }));
  row("containment_margin 3P ⊇ Q", time_us(repeats, [&] { sink += big.containment_margin(Q).holds; }));
  row("support h_P(a)", time_us(repeats * 20, [&] { sink += sgn(P.support(dir)); }));
  QMatrix M(2, 2);
  M << Rational(9, 10), Rational(1, 5), Rational(-1, 3), Rational(7, 10);
  row("linear map M P", time_us(repeats, [&] { sink += P.linear_map(M).num_vertices(); }));
  row("convex hull P u Q", time_us(repeats, [&] { sink += P.hull(Q).num_vertices(); }));
  row("area", time_us(repeats, [&] { sink += sgn(P.volume()); }));
}

}  // namespace

int main(int argc, char** argv) {
  const int repeats = argc > 1 ? std::atoi(argv[1]) : 200;

  planar_suite("2-D, small rationals", rational_gon(20, Rational(3), Rational(2), 0), rational_gon(20, Rational(1, 2), Rational(1, 3), 1),
               repeats);
  planar_suite("2-D, double-valued coordinates", double_gon(20, 3.0, 2.0, 0), double_gon(20, 0.5, 0.3333, 1), repeats);

  // An mRPI-like chain: Z = ⊕_{i<s} A^i W with A from doubles (big rationals), then X ⊖ Z.
  {
    QMatrix AK(2, 2);
    AK << from_double(0.61), from_double(0.29), from_double(-0.52), from_double(0.13);
    QVector lo(2), hi(2);
    lo << Rational(-1, 10), Rational(-1, 10);
    hi << Rational(1, 10), Rational(1, 10);
    const Polytope W = Polytope::box(lo, hi);
    QVector xl(2), xh(2);
    xl << -5, -2;
    xh << 5, 2;
    const Polytope X = Polytope::box(xl, xh);
    long verts = 0;
    const double us = time_us(std::max(1, repeats / 20), [&] {
      Polytope Z = W, Ai = W;
      for (int i = 1; i < 15; ++i) {
        Ai = Ai.linear_map(AK);
        Z = Z.minkowski_sum(Ai);
      }
      verts = Z.num_vertices();
      sink += X.pontryagin_difference(Z).num_vertices();
      sink += Z.contains(Z.linear_map(AK).minkowski_sum(W));
    });
    std::printf("2-D mRPI-like chain (15 terms, A from doubles; Z has %ld vertices)\n", verts);
    row("Z = sum A^i W, X - Z, check A Z + W in Z", us);
  }

  // 4-D: H→V, Minkowski sum and Pontryagin difference (cddlib path).
  {
    QMatrix A(16, 4);
    QVector b(16);
    for (int i = 0; i < 8; ++i) {
      for (int j = 0; j < 4; ++j) A(i, j) = ((i >> (j % 3)) & 1) ? Rational(1) : Rational(-1);
      Rational e(i + 1, 3);
      e.canonicalize();
      A(i, i % 4) += e;
      b(i) = 3;
    }
    for (int j = 0; j < 4; ++j) {
      A.row(8 + 2 * j).setZero();
      A.row(9 + 2 * j).setZero();
      A(8 + 2 * j, j) = 1;
      A(9 + 2 * j, j) = -1;
      b(8 + 2 * j) = 2;
      b(9 + 2 * j) = 2;
    }
    const Polytope P = Polytope::from_halfspaces(A, b);
    QVector l(4), h(4);
    l << Rational(-1, 4), Rational(-1, 5), Rational(-1, 6), Rational(-1, 7);
    h = -l;
    const Polytope Bx = Polytope::box(l, h);
    std::printf("4-D (P: %ld facets, %ld vertices; B a box)\n", static_cast<long>(P.num_facets()),
                static_cast<long>(P.num_vertices()));
    const int r4 = std::max(1, repeats / 20);
    row("H->V (from_halfspaces)", time_us(r4, [&] { sink += Polytope::from_halfspaces(A, b).num_vertices(); }));
    row("Minkowski sum P + B (with facets)", time_us(r4, [&] { sink += P.minkowski_sum(Bx).num_facets(); }));
    row("Pontryagin difference P - B (with vertices)", time_us(r4, [&] { sink += P.pontryagin_difference(Bx).num_vertices(); }));
    row("contains P ⊇ B", time_us(r4, [&] { sink += P.contains(Bx); }));
    row("volume", time_us(r4, [&] { sink += sgn(Polytope::from_halfspaces(A, b).volume()); }));
    QVector c(4);
    c << 1, 2, 3, 4;
    row("exact LP (16 rows)", time_us(r4, [&] { sink += lp_maximize(A, b, c).optimal(); }));
  }
  std::printf("(checksum %ld)\n", sink);
  return 0;
}
