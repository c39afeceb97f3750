// Canonical forms, affine dimension and volume for Polytope (see polytope_nd.h).
#include "polytope_nd.h"

#include <algorithm>
#include <numeric>
#include <stdexcept>

namespace tubecert::geometry_detail {

bool row_less(const QMatrix& M, Eigen::Index i, Eigen::Index j) {
  for (Eigen::Index c = 0; c < M.cols(); ++c) {
    const int s = cmp(M(i, c), M(j, c));
    if (s != 0) return s < 0;
  }
  return false;
}

QMatrix sorted_unique_rows(const QMatrix& V) {
  std::vector<Eigen::Index> idx(static_cast<std::size_t>(V.rows()));
  std::iota(idx.begin(), idx.end(), Eigen::Index{0});
  std::sort(idx.begin(), idx.end(), [&](Eigen::Index a, Eigen::Index b) { return row_less(V, a, b); });
  std::vector<Eigen::Index> keep;
  for (Eigen::Index i : idx)
    if (keep.empty() || row_less(V, keep.back(), i)) keep.push_back(i);
  QMatrix out(static_cast<Eigen::Index>(keep.size()), V.cols());
  for (std::size_t k = 0; k < keep.size(); ++k) out.row(static_cast<Eigen::Index>(k)) = V.row(keep[k]);
  return out;
}

void canonical_h(const QMatrix& A, const QVector& b, QMatrix E, QVector f, QMatrix& outA, QVector& outb,
                 Eigen::Index& n_eq) {
  const Eigen::Index n = A.cols();
  const std::vector<Eigen::Index> piv = rref(E, f);
  // Reduced, normalised facet rows [a | b].
  QMatrix F(A.rows(), n + 1);
  Eigen::Index m = 0;
  for (Eigen::Index i = 0; i < A.rows(); ++i) {
    QVector a = A.row(i).transpose();
    Rational bi = b(i);
    for (std::size_t k = 0; k < piv.size(); ++k) {
      const Rational c = a(piv[k]);
      if (sgn(c) == 0) continue;
      for (Eigen::Index j = 0; j < n; ++j) a(j) -= c * E(static_cast<Eigen::Index>(k), j);
      bi -= c * f(static_cast<Eigen::Index>(k));
    }
    Rational mx = 0;
    for (Eigen::Index j = 0; j < n; ++j)
      if (abs(a(j)) > mx) mx = abs(a(j));
    if (sgn(mx) == 0) continue;  // 0 <= c: trivial for a non-empty set
    for (Eigen::Index j = 0; j < n; ++j) F(m, j) = a(j) / mx;
    F(m, n) = bi / mx;
    ++m;
  }
  F.conservativeResize(m, n + 1);
  const QMatrix Fs = sorted_unique_rows(F);
  n_eq = E.rows();
  outA.resize(2 * n_eq + Fs.rows(), n);
  outb.resize(2 * n_eq + Fs.rows());
  for (Eigen::Index k = 0; k < n_eq; ++k) {
    outA.row(2 * k) = E.row(k);
    outb(2 * k) = f(k);
    outA.row(2 * k + 1) = -E.row(k);
    outb(2 * k + 1) = -f(k);
  }
  for (Eigen::Index i = 0; i < Fs.rows(); ++i) {
    outA.row(2 * n_eq + i) = Fs.row(i).head(n);
    outb(2 * n_eq + i) = Fs(i, n);
  }
}

int affine_dimension(const QMatrix& V) {
  if (V.rows() == 0) return -1;
  QMatrix D(V.rows() - 1, V.cols());
  for (Eigen::Index i = 1; i < V.rows(); ++i) D.row(i - 1) = V.row(i) - V.row(0);
  return static_cast<int>(exact_rank(std::move(D)));
}

namespace {

struct Triangulator {
  const QMatrix& V;
  std::vector<std::vector<Eigen::Index>> incidence;  // per facet: sorted vertex indices

  int dim_of(const std::vector<Eigen::Index>& S) const {
    QMatrix D(static_cast<Eigen::Index>(S.size()), V.cols());
    for (std::size_t i = 0; i < S.size(); ++i) D.row(static_cast<Eigen::Index>(i)) = V.row(S[i]) - V.row(S[0]);
    return static_cast<int>(exact_rank(std::move(D)));
  }

  // Appends to `out` simplices (vertex index lists) triangulating the face S of dimension k.
  void triangulate(const std::vector<Eigen::Index>& S, int k, std::vector<Eigen::Index>& prefix,
                   std::vector<std::vector<Eigen::Index>>& out) const {
    const Eigen::Index apex = S.front();
    prefix.push_back(apex);
    if (k == 0) {
      out.push_back(prefix);
      prefix.pop_back();
      return;
    }
    std::vector<std::vector<Eigen::Index>> seen;
    for (const auto& F : incidence) {
      std::vector<Eigen::Index> G;
      std::set_intersection(S.begin(), S.end(), F.begin(), F.end(), std::back_inserter(G));
      if (static_cast<int>(G.size()) < k || std::binary_search(G.begin(), G.end(), apex)) continue;
      if (std::find(seen.begin(), seen.end(), G) != seen.end()) continue;
      if (dim_of(G) != k - 1) continue;
      seen.push_back(G);
      triangulate(G, k - 1, prefix, out);
    }
    prefix.pop_back();
  }
};

}  // namespace

Rational volume_nd(const QMatrix& V, const QMatrix& A, const QVector& b) {
  const Eigen::Index n = V.cols();
  Triangulator t{V, {}};
  for (Eigen::Index j = 0; j < A.rows(); ++j) {
    std::vector<Eigen::Index> F;
    for (Eigen::Index i = 0; i < V.rows(); ++i) {
      Rational s = 0;
      for (Eigen::Index c = 0; c < n; ++c) s += A(j, c) * V(i, c);
      if (s == b(j)) F.push_back(i);
    }
    t.incidence.push_back(std::move(F));
  }
  std::vector<Eigen::Index> all(static_cast<std::size_t>(V.rows()));
  std::iota(all.begin(), all.end(), Eigen::Index{0});
  std::vector<std::vector<Eigen::Index>> simplices;
  std::vector<Eigen::Index> prefix;
  t.triangulate(all, static_cast<int>(n), prefix, simplices);
  Rational total = 0;
  for (const auto& s : simplices) {
    QMatrix D(n, n);
    for (Eigen::Index i = 1; i <= n; ++i) D.row(i - 1) = V.row(s[static_cast<std::size_t>(i)]) - V.row(s[0]);
    total += abs(exact::determinant(std::move(D)));
  }
  mpz_class fact = 1;
  for (Eigen::Index i = 2; i <= n; ++i) fact *= static_cast<unsigned long>(i);
  return total / Rational(fact);
}

}  // namespace tubecert::geometry_detail
