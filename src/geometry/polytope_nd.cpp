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

// The vertices in homogeneous integer form: row i of V is X_i / W_i with X_i ∈ Zⁿ, W_i > 0
// (W_i the lcm of the row's denominators). Rows [W_i, X_i] turn the affine questions of the
// triangulation into integer ones: the affine dimension of a vertex subset is the rank of its
// rows minus one, and the volume of a simplex is |det [W_i, X_i]| / (n! Π W_i). Bareiss'
// elimination computes both without a single gcd (exact divisions only).
exact::IntMatrix homogeneous_rows(const QMatrix& V) {
  const Eigen::Index n = V.cols();
  exact::IntMatrix H(static_cast<std::size_t>(V.rows()), exact::IntRow(static_cast<std::size_t>(n + 1)));
  for (Eigen::Index i = 0; i < V.rows(); ++i) {
    exact::IntRow& h = H[static_cast<std::size_t>(i)];
    mpz_class W = 1;
    for (Eigen::Index j = 0; j < n; ++j) mpz_lcm(W.get_mpz_t(), W.get_mpz_t(), V(i, j).get_den_mpz_t());
    for (Eigen::Index j = 0; j < n; ++j) h[static_cast<std::size_t>(j + 1)] = V(i, j).get_num() * (W / V(i, j).get_den());
    h[0] = std::move(W);
  }
  return H;
}

struct Triangulator {
  const exact::IntMatrix& H;  // homogeneous vertex rows
  std::vector<std::vector<Eigen::Index>> incidence;  // per facet: sorted vertex indices

  int dim_of(const std::vector<Eigen::Index>& S) const {
    exact::IntMatrix D;
    D.reserve(S.size());
    for (Eigen::Index i : S) D.push_back(H[static_cast<std::size_t>(i)]);
    return static_cast<int>(exact::bareiss_rank(std::move(D))) - 1;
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
  const exact::IntMatrix H = homogeneous_rows(V);
  Triangulator t{H, {}};
  for (Eigen::Index j = 0; j < A.rows(); ++j) {
    // The facet a·x <= β as the integer row [−q β, q a] (q the lcm of its denominators):
    // vertex i lies on it iff [W_i, X_i]·[−q β, q a] = 0.
    mpz_class q = b(j).get_den();
    for (Eigen::Index c = 0; c < n; ++c) mpz_lcm(q.get_mpz_t(), q.get_mpz_t(), A(j, c).get_den_mpz_t());
    exact::IntRow f(static_cast<std::size_t>(n + 1));
    f[0] = -(b(j).get_num() * (q / b(j).get_den()));
    for (Eigen::Index c = 0; c < n; ++c) f[static_cast<std::size_t>(c + 1)] = A(j, c).get_num() * (q / A(j, c).get_den());
    std::vector<Eigen::Index> F;
    mpz_class s;
    for (Eigen::Index i = 0; i < V.rows(); ++i) {
      const exact::IntRow& h = H[static_cast<std::size_t>(i)];
      s = 0;
      for (std::size_t c = 0; c <= static_cast<std::size_t>(n); ++c) mpz_addmul(s.get_mpz_t(), h[c].get_mpz_t(), f[c].get_mpz_t());
      if (sgn(s) == 0) F.push_back(i);
    }
    t.incidence.push_back(std::move(F));
  }
  std::vector<Eigen::Index> all(static_cast<std::size_t>(V.rows()));
  std::iota(all.begin(), all.end(), Eigen::Index{0});
  std::vector<std::vector<Eigen::Index>> simplices;
  std::vector<Eigen::Index> prefix;
  t.triangulate(all, static_cast<int>(n), prefix, simplices);
  Rational total = 0;
  for (const auto& simplex : simplices) {
    exact::IntMatrix D;
    mpz_class W = 1;
    for (Eigen::Index i : simplex) {
      D.push_back(H[static_cast<std::size_t>(i)]);
      W *= H[static_cast<std::size_t>(i)][0];
    }
    Rational term(abs(exact::bareiss_determinant(std::move(D))), W);
    term.canonicalize();
    total += term;
  }
  mpz_class fact = 1;
  for (Eigen::Index i = 2; i <= n; ++i) fact *= static_cast<unsigned long>(i);
  return total / Rational(fact);
}

}  // namespace tubecert::geometry_detail
