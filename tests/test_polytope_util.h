// Shared helpers for the Polytope tests (not a test file itself).
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <initializer_list>
#include <random>
#include <string>
#include <vector>

#include "tubecert/geometry/polytope.h"
#include "tubecert/geometry/rational.h"
#include "tubecert/geometry/zonotope.h"

namespace tubecert::test {

inline Rational q(const char* s) { return Rational(s); }  // "3/4", "-2"
inline Rational q(long v) { return Rational(v); }
inline Rational q(int v) { return Rational(v); }
/// p/d in canonical form (mpq_class(p, d) does not reduce, and GMP needs reduced operands).
inline Rational qq(long p, long d) {
  Rational r(p, d);
  r.canonicalize();
  return r;
}

inline QVector vec(std::initializer_list<Rational> xs) {
  QVector v(static_cast<Eigen::Index>(xs.size()));
  Eigen::Index i = 0;
  for (const auto& x : xs) v(i++) = x;
  return v;
}

inline QMatrix mat(std::initializer_list<std::initializer_list<Rational>> rows) {
  const auto m = static_cast<Eigen::Index>(rows.size());
  const auto n = static_cast<Eigen::Index>(rows.begin()->size());
  QMatrix M(m, n);
  Eigen::Index i = 0;
  for (const auto& r : rows) {
    Eigen::Index j = 0;
    for (const auto& x : r) M(i, j++) = x;
    ++i;
  }
  return M;
}

/// Exact equality of two matrices or vectors of any sizes (false if the sizes differ).
template <class X, class Y>
bool same(const Eigen::MatrixBase<X>& a, const Eigen::MatrixBase<Y>& b) {
  return a.rows() == b.rows() && a.cols() == b.cols() && a.cwiseEqual(b).all();
}

/// A random rational p/d with |p| <= range*d, d in [1, den].
inline Rational rand_q(std::mt19937& g, long range, long den) {
  std::uniform_int_distribution<long> dd(1, den);
  const long d = dd(g);
  std::uniform_int_distribution<long> pd(-range * d, range * d);
  Rational r(pd(g), d);
  r.canonicalize();
  return r;
}

/// conv of k random points in [-range, range]^n with denominators up to den.
inline Polytope random_vpoly(std::mt19937& g, Eigen::Index n, int k, long range = 10, long den = 3) {
  QMatrix V(k, n);
  for (int i = 0; i < k; ++i)
    for (Eigen::Index j = 0; j < n; ++j) V(i, j) = rand_q(g, range, den);
  return Polytope::from_vertices(V);
}

/// Random H-polytope containing the origin in its interior: m random rows with b_i > 0 plus
/// the box [-range, range]^n (so it is bounded).
inline Polytope random_hpoly(std::mt19937& g, Eigen::Index n, int m, long range = 10) {
  QMatrix A(m + 2 * n, n);
  QVector b(m + 2 * n);
  std::uniform_int_distribution<long> pos(1, 4 * range);
  for (int i = 0; i < m; ++i) {
    for (Eigen::Index j = 0; j < n; ++j) A(i, j) = rand_q(g, 3, 2);
    b(i) = qq(pos(g), 4);
  }
  for (Eigen::Index j = 0; j < n; ++j) {
    A.row(m + 2 * j).setZero();
    A.row(m + 2 * j + 1).setZero();
    A(m + 2 * j, j) = 1;
    A(m + 2 * j + 1, j) = -1;
    b(m + 2 * j) = range;
    b(m + 2 * j + 1) = range;
  }
  return Polytope::from_halfspaces(A, b);
}

inline QVector random_vec(std::mt19937& g, Eigen::Index n, long range = 5, long den = 4) {
  QVector a(n);
  for (Eigen::Index j = 0; j < n; ++j) a(j) = rand_q(g, range, den);
  return a;
}

/// Product P × [0, 1] (a prism in one dimension more), built from vertices.
inline Polytope prism(const Polytope& P) {
  const QMatrix& V = P.vertices();
  QMatrix W(2 * V.rows(), V.cols() + 1);
  for (Eigen::Index i = 0; i < V.rows(); ++i) {
    W.row(2 * i).head(V.cols()) = V.row(i);
    W(2 * i, V.cols()) = 0;
    W.row(2 * i + 1).head(V.cols()) = V.row(i);
    W(2 * i + 1, V.cols()) = 1;
  }
  return Polytope::from_vertices(W);
}

/// Independent support function: max over the vertex list (no fast path).
inline Rational brute_support(const QMatrix& V, const QVector& a) {
  Rational best = (V.row(0) * a)(0);
  for (Eigen::Index i = 1; i < V.rows(); ++i) {
    Rational v = (V.row(i) * a)(0);
    if (v > best) best = v;
  }
  return best;
}

/// Independent membership: every row of (A, b).
inline bool satisfies(const QMatrix& A, const QVector& b, const QVector& x) {
  for (Eigen::Index i = 0; i < A.rows(); ++i)
    if ((A.row(i) * x)(0) > b(i)) return false;
  return true;
}

/// Random points of P: convex combinations of its vertices (exponential weights), pulled
/// towards its Chebyshev centre by `shrink` (so that rounding to double keeps them inside).
inline std::vector<Eigen::VectorXd> sample_points(const Polytope& P, int count, double shrink, unsigned seed) {
  const Eigen::MatrixXd V = P.vertices_double();
  const Eigen::VectorXd c = to_double(P.chebyshev_center().first);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  std::vector<Eigen::VectorXd> out;
  for (int i = 0; i < count; ++i) {
    Eigen::VectorXd w(V.rows());
    for (Eigen::Index j = 0; j < w.size(); ++j) w(j) = -std::log(u(rng) + 1e-300);
    w /= w.sum();
    out.push_back(c + shrink * (V.transpose() * w - c));
  }
  return out;
}

/// The normalised margin of y in P from P's H-form: min_i (b_i − a_iᵀy) / ‖a_i‖∞; inside P it
/// is the ℓ1 distance from y to P's boundary (the margin ZonotopeSumRows reports).
inline Rational l1_margin(const Polytope& P, const QVector& y) {
  bool first = true;
  Rational m;
  for (Eigen::Index i = 0; i < P.num_facets(); ++i) {
    Rational norm = 0;
    for (Eigen::Index k = 0; k < P.dim(); ++k) norm = std::max(norm, Rational(abs(P.A()(i, k))));
    const Rational s = (P.b()(i) - (P.A().row(i) * y)(0)) / norm;
    if (first || s < m) m = s, first = false;
  }
  return m;
}

/// A random full-dimensional zonotope: small rational centre and m generators.
inline Zonotope random_zonotope(std::mt19937& rng, int n, int m) {
  std::uniform_int_distribution<int> v(-5, 5), d(1, 4);
  for (;;) {
    QVector c(n);
    QMatrix G(n, m);
    for (int i = 0; i < n; ++i) c(i) = qq(v(rng), d(rng));
    for (int j = 0; j < m; ++j)
      for (int i = 0; i < n; ++i) G(i, j) = qq(v(rng), d(rng));
    Zonotope z(c, G);
    if (z.volume() > 0) return z;
  }
}

/// The hull of `points` random small rationals, redrawn until full-dimensional.
inline Polytope random_full_polytope(std::mt19937& rng, int n, int points) {
  std::uniform_int_distribution<int> v(-6, 6), d(1, 3);
  for (;;) {
    QMatrix V(points, n);
    for (int j = 0; j < points; ++j)
      for (int i = 0; i < n; ++i) V(j, i) = qq(v(rng), d(rng));
    Polytope P = Polytope::from_vertices(V);
    if (P.is_full_dimensional()) return P;
  }
}

/// Test points: the vertices (on the boundary), each moved by ±2^−80 of its offset from the
/// centre (just outside / just inside: closer than any double can resolve), and random points
/// of the bounding box.
inline std::vector<QVector> probe_points(std::mt19937& rng, const Polytope& K, const QVector& centre) {
  std::vector<QVector> pts;
  const Rational tiny = Rational(1) / Rational(mpz_class(1) << 80);
  for (Eigen::Index j = 0; j < K.num_vertices(); ++j) {
    const QVector v = K.vertices().row(j).transpose();
    pts.push_back(v);
    pts.push_back(QVector(v + tiny * (v - centre)));
    pts.push_back(QVector(v - tiny * (v - centre)));
  }
  const auto [lo, hi] = K.bounding_box();
  std::uniform_int_distribution<int> t(0, 64);
  for (int k = 0; k < 40; ++k) {
    QVector y(K.dim());
    for (Eigen::Index i = 0; i < K.dim(); ++i) y(i) = lo(i) - Rational(1, 8) + (hi(i) - lo(i) + Rational(1, 4)) * qq(t(rng), 64);
    pts.push_back(y);
  }
  return pts;
}

}  // namespace tubecert::test
