// Exact zonotopes (include/tubecert/geometry/zonotope.h).
#include "tubecert/geometry/zonotope.h"

#include <map>
#include <stdexcept>
#include <string>
#include <vector>

#include "tubecert/exact/linear_algebra.h"
#include "tubecert/geometry/lp.h"

namespace tubecert {

namespace {

void check_dim(Eigen::Index got, Eigen::Index n, const char* what) {
  if (got != n)
    throw std::invalid_argument(std::string("Zonotope::") + what + ": expected size " + std::to_string(n) + ", got " +
                                std::to_string(got));
}

// Visits every k-subset of {0..m−1} in lexicographic order.
template <class F>
void for_each_subset(Eigen::Index m, Eigen::Index k, F f) {
  if (k > m || k < 0) return;
  std::vector<Eigen::Index> idx(static_cast<std::size_t>(k));
  for (Eigen::Index i = 0; i < k; ++i) idx[i] = i;
  for (;;) {
    f(idx);
    Eigen::Index i = k - 1;
    while (i >= 0 && idx[i] == m - k + i) --i;
    if (i < 0) return;
    ++idx[i];
    for (Eigen::Index j = i + 1; j < k; ++j) idx[j] = idx[j - 1] + 1;
  }
}

QMatrix columns(const QMatrix& G, const std::vector<Eigen::Index>& idx) {
  QMatrix S(G.rows(), static_cast<Eigen::Index>(idx.size()));
  for (std::size_t j = 0; j < idx.size(); ++j) S.col(static_cast<Eigen::Index>(j)) = G.col(idx[j]);
  return S;
}

// The generalised cross product of the n−1 columns of S (n×(n−1)): a_j = (−1)^j det(S without
// row j); aᵀs = 0 for every column s, and a ≠ 0 iff the columns are independent.
QVector cross(const QMatrix& S) {
  const Eigen::Index n = S.rows();
  QVector a(n);
  for (Eigen::Index j = 0; j < n; ++j) {
    QMatrix minor(n - 1, n - 1);
    for (Eigen::Index r = 0, q = 0; r < n; ++r)
      if (r != j) minor.row(q++) = S.row(r);
    const Rational d = exact::determinant(minor);
    a(j) = j % 2 == 0 ? d : Rational(-d);
  }
  return a;
}

}  // namespace

Zonotope::Zonotope(QVector centre, QMatrix generators) : c_(std::move(centre)), G_(std::move(generators)) {
  if (G_.cols() > 0) check_dim(G_.rows(), c_.size(), "Zonotope (generator rows)");
  if (G_.cols() == 0) G_.resize(c_.size(), 0);
  c_ = exact::canonical(c_);
  G_ = exact::canonical(G_);
  make_integer_generators();
}

void Zonotope::make_integer_generators() {
  L_ = 1;
  for (Eigen::Index i = 0; i < G_.cols(); ++i)
    for (Eigen::Index k = 0; k < G_.rows(); ++k) mpz_lcm(L_.get_mpz_t(), L_.get_mpz_t(), G_(k, i).get_den_mpz_t());
  G_int_.assign(static_cast<std::size_t>(G_.size()), mpz_class(0));
  for (Eigen::Index i = 0; i < G_.cols(); ++i)
    for (Eigen::Index k = 0; k < G_.rows(); ++k) {
      mpz_class& e = G_int_[static_cast<std::size_t>(i * G_.rows() + k)];
      mpz_divexact(e.get_mpz_t(), L_.get_mpz_t(), G_(k, i).get_den_mpz_t());
      e *= G_(k, i).get_num();
    }
}

mpz_class Zonotope::integer_dot(Eigen::Index i, const std::vector<mpz_class>& a_int) const {
  mpz_class s = 0;
  const std::size_t base = static_cast<std::size_t>(i * G_.rows());
  for (std::size_t k = 0; k < a_int.size(); ++k)
    if (a_int[k] != 0) mpz_addmul(s.get_mpz_t(), G_int_[base + k].get_mpz_t(), a_int[k].get_mpz_t());
  return s;
}

namespace {

// a = a_int / a_den with integers (a_den the lcm of a's denominators).
std::vector<mpz_class> integer_direction(const QVector& a, mpz_class& a_den) {
  a_den = 1;
  for (Eigen::Index k = 0; k < a.size(); ++k) mpz_lcm(a_den.get_mpz_t(), a_den.get_mpz_t(), a(k).get_den_mpz_t());
  std::vector<mpz_class> out(static_cast<std::size_t>(a.size()));
  for (Eigen::Index k = 0; k < a.size(); ++k) {
    mpz_divexact(out[k].get_mpz_t(), a_den.get_mpz_t(), a(k).get_den_mpz_t());
    out[k] *= a(k).get_num();
  }
  return out;
}

}  // namespace

Zonotope Zonotope::box(const QVector& lo, const QVector& hi) {
  check_dim(hi.size(), lo.size(), "box (hi)");
  const Eigen::Index n = lo.size();
  QVector c(n);
  std::vector<Eigen::Index> sides;
  for (Eigen::Index i = 0; i < n; ++i) {
    if (lo(i) > hi(i)) throw std::invalid_argument("Zonotope::box: lo > hi in coordinate " + std::to_string(i));
    c(i) = (lo(i) + hi(i)) / 2;
    if (lo(i) < hi(i)) sides.push_back(i);
  }
  QMatrix G = QMatrix::Zero(n, static_cast<Eigen::Index>(sides.size()));
  for (std::size_t k = 0; k < sides.size(); ++k)
    G(sides[k], static_cast<Eigen::Index>(k)) = (hi(sides[k]) - lo(sides[k])) / 2;
  return Zonotope(c, G);
}

Rational Zonotope::support(const QVector& a) const {
  check_dim(a.size(), dim(), "support");
  mpz_class a_den;
  const std::vector<mpz_class> a_int = integer_direction(a, a_den);
  mpz_class sum = 0;
  for (Eigen::Index i = 0; i < G_.cols(); ++i) sum += abs(integer_dot(i, a_int));
  Rational g(sum, L_ * a_den);
  g.canonicalize();
  return Rational(c_.dot(a)) + g;
}

QVector Zonotope::support_point(const QVector& a) const {
  check_dim(a.size(), dim(), "support_point");
  mpz_class a_den;
  const std::vector<mpz_class> a_int = integer_direction(a, a_den);
  // p = c + (Σ_i sign_i G_int,i) / L, summed in integers.
  std::vector<mpz_class> acc(static_cast<std::size_t>(dim()), mpz_class(0));
  for (Eigen::Index i = 0; i < G_.cols(); ++i) {
    const int sg = sgn(integer_dot(i, a_int));
    if (sg == 0) continue;
    const std::size_t base = static_cast<std::size_t>(i * G_.rows());
    for (std::size_t k = 0; k < acc.size(); ++k) {
      if (sg > 0) acc[k] += G_int_[base + k];
      else acc[k] -= G_int_[base + k];
    }
  }
  QVector p = c_;
  for (Eigen::Index k = 0; k < dim(); ++k) {
    Rational t(acc[static_cast<std::size_t>(k)], L_);
    t.canonicalize();
    p(k) += t;
  }
  return p;
}

std::optional<Zonotope> Zonotope::from_box_polytope(const Polytope& P) {
  if (P.is_empty()) return std::nullopt;
  const Eigen::Index n = P.dim();
  const QMatrix& A = P.A();
  const QVector& b = P.b();
  // Canonical rows are scaled to max-norm 1, so a box side is exactly +e_j or −e_j.
  std::vector<int> seen_hi(static_cast<std::size_t>(n), -1), seen_lo(static_cast<std::size_t>(n), -1);
  for (Eigen::Index i = 0; i < A.rows(); ++i) {
    Eigen::Index j = -1;
    int sgn = 0;
    for (Eigen::Index k = 0; k < n; ++k) {
      if (A(i, k) == 0) continue;
      if (j >= 0) return std::nullopt;  // two non-zero entries: not an axis-aligned side
      j = k;
      if (A(i, k) == 1) sgn = 1;
      else if (A(i, k) == -1) sgn = -1;
      else return std::nullopt;
    }
    if (j < 0) return std::nullopt;
    auto& seen = sgn > 0 ? seen_hi : seen_lo;
    if (seen[static_cast<std::size_t>(j)] >= 0) return std::nullopt;
    seen[static_cast<std::size_t>(j)] = static_cast<int>(i);
  }
  QVector lo(n), hi(n);
  for (Eigen::Index j = 0; j < n; ++j) {
    const int ih = seen_hi[static_cast<std::size_t>(j)], il = seen_lo[static_cast<std::size_t>(j)];
    if (ih < 0 || il < 0) return std::nullopt;  // unbounded along e_j (cannot happen for a Polytope)
    hi(j) = b(ih);
    lo(j) = -b(il);
  }
  return box(lo, hi);
}

Zonotope Zonotope::map(const QMatrix& M) const {
  check_dim(M.cols(), dim(), "map (columns of M)");
  return Zonotope(QVector(M * c_), QMatrix(M * G_));
}

Zonotope Zonotope::sum(const Zonotope& other) const {
  check_dim(other.dim(), dim(), "sum");
  QMatrix G(dim(), G_.cols() + other.G_.cols());
  G << G_, other.G_;
  return Zonotope(QVector(c_ + other.c_), G);
}

Zonotope Zonotope::scale(const Rational& t) const {
  if (t < 0) throw std::invalid_argument("Zonotope::scale: t must be >= 0");
  return Zonotope(QVector(t * c_), QMatrix(t * G_));
}

Zonotope Zonotope::reduced() const {
  // Parallel generators share their direction scaled to a first non-zero entry of +1: g = s d
  // with s = ±|g(p)|. A generator parallel to a kept h = s_h d becomes (1 + |s/s_h|) h.
  // One normalisation per generator and a sorted map: O(m log m) comparisons, not O(m²).
  std::vector<QVector> kept;
  std::vector<Rational> kept_scale;  // |s_h| of each kept generator
  std::map<std::vector<Rational>, std::size_t> by_direction;
  for (Eigen::Index i = 0; i < G_.cols(); ++i) {
    const QVector g = G_.col(i);
    if (g.isZero()) continue;
    Eigen::Index p = 0;
    while (g(p) == 0) ++p;
    const Rational s = abs(g(p));
    std::vector<Rational> d(static_cast<std::size_t>(g.size()));
    for (Eigen::Index r = 0; r < g.size(); ++r) d[static_cast<std::size_t>(r)] = g(r) / g(p);
    const auto [it, fresh] = by_direction.emplace(std::move(d), kept.size());
    if (fresh) {
      kept.push_back(g);
      kept_scale.push_back(s);
    } else {
      QVector& h = kept[it->second];
      h = QVector((1 + s / kept_scale[it->second]) * h);
      kept_scale[it->second] += s;
    }
  }
  QMatrix G(dim(), static_cast<Eigen::Index>(kept.size()));
  for (std::size_t j = 0; j < kept.size(); ++j) G.col(static_cast<Eigen::Index>(j)) = kept[j];
  return Zonotope(c_, G);
}

bool Zonotope::contains(const QVector& x) const {
  check_dim(x.size(), dim(), "contains");
  const Eigen::Index n = dim(), m = G_.cols();
  if (m == 0) return x == c_;
  // Rows: G λ <= x − c, −G λ <= −(x − c), λ <= 1, −λ <= 1.
  QMatrix A(2 * n + 2 * m, m);
  QVector b(2 * n + 2 * m);
  const QVector d = x - c_;
  A.topRows(n) = G_;
  A.middleRows(n, n) = -G_;
  b.head(n) = d;
  b.segment(n, n) = -d;
  A.bottomRows(2 * m).setZero();
  for (Eigen::Index j = 0; j < m; ++j) {
    A(2 * n + j, j) = 1;
    A(2 * n + m + j, j) = -1;
  }
  b.tail(2 * m).setOnes();
  return lp_feasible(A, b);
}

Rational Zonotope::volume() const {
  const Eigen::Index n = dim();
  if (n == 0) return Rational(1);
  Rational sum = 0;
  for_each_subset(G_.cols(), n, [&](const std::vector<Eigen::Index>& idx) { sum += abs(exact::determinant(columns(G_, idx))); });
  Rational scale = 1;
  for (Eigen::Index i = 0; i < n; ++i) scale *= 2;
  return scale * sum;
}

Polytope Zonotope::to_polytope() const {
  const Eigen::Index n = dim();
  const Zonotope z = reduced();
  if (n >= 2 && exact::rank(z.G_) == n) {
    // One facet pair per (n−1)-subset of independent generators: a x <= h(a), −a x <= h(−a).
    std::vector<QVector> normals;
    for_each_subset(z.G_.cols(), n - 1, [&](const std::vector<Eigen::Index>& idx) {
      QVector a = cross(columns(z.G_, idx));
      if (!a.isZero()) normals.push_back(std::move(a));
    });
    QMatrix A(2 * static_cast<Eigen::Index>(normals.size()), n);
    QVector b(A.rows());
    for (std::size_t k = 0; k < normals.size(); ++k) {
      const auto r = static_cast<Eigen::Index>(2 * k);
      A.row(r) = normals[k].transpose();
      b(r) = z.support(normals[k]);
      A.row(r + 1) = -normals[k].transpose();
      b(r + 1) = z.support(QVector(-normals[k]));
    }
    return Polytope::from_halfspaces(A, b);
  }
  // Low rank or n = 1: the Minkowski sum of the segments [c − g, c + g] in the Polytope engine.
  Polytope P = Polytope::point(z.c_);
  for (Eigen::Index i = 0; i < z.G_.cols(); ++i) {
    QMatrix seg(2, n);
    seg.row(0) = -z.G_.col(i).transpose();
    seg.row(1) = z.G_.col(i).transpose();
    P = P.minkowski_sum(Polytope::from_vertices(seg));
  }
  return P;
}

}  // namespace tubecert
