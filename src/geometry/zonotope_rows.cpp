// Rows of Z and of P ⊕ Z by candidate normals, with a certified double filter
// (include/tubecert/geometry/zonotope_rows.h).
#include "tubecert/geometry/zonotope_rows.h"

#include <fmt/core.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "tubecert/exact/linear_algebra.h"
#include "tubecert/geometry/filtered_rows.h"
#include "tubecert/limits.h"

namespace tubecert {

namespace {

// γ_k = k u / (1 − k u) (Higham, Lemma 3.1).
double gamma(double k) { return k * kUnitRoundoff / (1 - k * kUnitRoundoff); }

// The column as integers with the same direction: multiplied by the lcm of its denominators,
// divided by the gcd of the result.
std::vector<mpz_class> integer_direction(const QVector& v) {
  mpz_class l = 1;
  for (Eigen::Index i = 0; i < v.size(); ++i) mpz_lcm(l.get_mpz_t(), l.get_mpz_t(), v(i).get_den_mpz_t());
  std::vector<mpz_class> d(static_cast<std::size_t>(v.size()));
  mpz_class g = 0;
  for (Eigen::Index i = 0; i < v.size(); ++i) {
    d[static_cast<std::size_t>(i)] = v(i).get_num() * (l / v(i).get_den());
    mpz_gcd(g.get_mpz_t(), g.get_mpz_t(), d[static_cast<std::size_t>(i)].get_mpz_t());
  }
  if (g > 1)
    for (mpz_class& x : d) mpz_divexact(x.get_mpz_t(), x.get_mpz_t(), g.get_mpz_t());
  return d;
}

// C(m, k), saturating at int64 max.
std::int64_t binomial(std::int64_t m, std::int64_t k) {
  if (k < 0 || k > m) return 0;
  k = std::min(k, m - k);
  long double r = 1;
  for (std::int64_t i = 1; i <= k; ++i) r = r * static_cast<long double>(m - k + i) / static_cast<long double>(i);
  const long double cap = static_cast<long double>(std::numeric_limits<std::int64_t>::max());
  return r >= cap ? std::numeric_limits<std::int64_t>::max() : static_cast<std::int64_t>(std::llround(r));
}

// The generalised cross product of the n−1 integer directions (a_k = (−1)^k det of the
// directions without coordinate k); zero when they are dependent.
std::vector<mpz_class> cross(const std::vector<const std::vector<mpz_class>*>& cols, Eigen::Index n) {
  std::vector<mpz_class> a(static_cast<std::size_t>(n));
  if (n == 2) {
    a[0] = (*cols[0])[1];
    a[1] = -(*cols[0])[0];
    return a;
  }
  if (n == 3) {
    const auto& u = *cols[0];
    const auto& v = *cols[1];
    a[0] = u[1] * v[2] - u[2] * v[1];
    a[1] = u[2] * v[0] - u[0] * v[2];
    a[2] = u[0] * v[1] - u[1] * v[0];
    return a;
  }
  for (Eigen::Index k = 0; k < n; ++k) {
    exact::IntMatrix M;
    for (Eigen::Index r = 0; r < n; ++r) {
      if (r == k) continue;
      exact::IntRow row;
      for (const auto* c : cols) row.push_back((*c)[static_cast<std::size_t>(r)]);
      M.push_back(std::move(row));
    }
    a[static_cast<std::size_t>(k)] = exact::bareiss_determinant(std::move(M));
    if (k % 2 == 1) a[static_cast<std::size_t>(k)] = -a[static_cast<std::size_t>(k)];
  }
  return a;
}

// The integer vector a as doubles scaled by one power of two (largest entry in [0.5, 1)):
// each entry truncated once, relative error below 2u (entries far below the largest may
// underflow, an absolute error below the floor).
Eigen::VectorXd scaled_double(const std::vector<mpz_class>& a) {
  long emax = std::numeric_limits<long>::min();
  std::vector<double> m(a.size());
  std::vector<long> e(a.size());
  for (std::size_t k = 0; k < a.size(); ++k) {
    m[k] = mpz_get_d_2exp(&e[k], a[k].get_mpz_t());
    if (sgn(a[k]) != 0) emax = std::max(emax, e[k]);
  }
  Eigen::VectorXd v(static_cast<Eigen::Index>(a.size()));
  for (std::size_t k = 0; k < a.size(); ++k)
    v(static_cast<Eigen::Index>(k)) = sgn(a[k]) == 0 ? 0.0 : std::ldexp(m[k], static_cast<int>(std::max<long>(e[k] - emax, -2000)));
  return v;
}

// Edge directions of the polytope P (full-dimensional, exact): vertices j, k span an edge iff
// no third vertex lies on every facet through both (the smallest face containing two vertices
// is the intersection of the facets through both; it is an edge iff it has no other vertex).
std::vector<QVector> edge_directions(const Polytope& P) {
  const QMatrix& V = P.vertices();
  const QMatrix& A = P.A();
  const QVector& b = P.b();
  const Eigen::Index nv = V.rows(), nf = A.rows();
  const std::size_t words = static_cast<std::size_t>((nf + 63) / 64);
  std::vector<std::vector<std::uint64_t>> tight(static_cast<std::size_t>(nv), std::vector<std::uint64_t>(words, 0));
  for (Eigen::Index j = 0; j < nv; ++j)
    for (Eigen::Index i = 0; i < nf; ++i)
      if ((A.row(i) * V.row(j).transpose())(0) == b(i))
        tight[static_cast<std::size_t>(j)][static_cast<std::size_t>(i / 64)] |= std::uint64_t(1) << (i % 64);
  std::vector<QVector> dirs;
  std::vector<std::uint64_t> common(words);
  for (Eigen::Index j = 0; j < nv; ++j)
    for (Eigen::Index k = j + 1; k < nv; ++k) {
      for (std::size_t w = 0; w < words; ++w) common[w] = tight[static_cast<std::size_t>(j)][w] & tight[static_cast<std::size_t>(k)][w];
      bool edge = true;
      for (Eigen::Index l = 0; l < nv && edge; ++l) {
        if (l == j || l == k) continue;
        bool inside = true;
        for (std::size_t w = 0; w < words && inside; ++w) inside = (common[w] & ~tight[static_cast<std::size_t>(l)][w]) == 0;
        edge = !inside;
      }
      if (edge) dirs.push_back(QVector(V.row(k).transpose() - V.row(j).transpose()));
    }
  return dirs;
}

}  // namespace

namespace {

void check_sum_operands(const Polytope& P, const Zonotope& Z) {
  if (P.dim() != Z.dim())
    throw std::invalid_argument(fmt::format("ZonotopeSumRows: P is in R^{}, Z in R^{}", P.dim(), Z.dim()));
  if (P.is_empty()) throw std::invalid_argument("ZonotopeSumRows: P is empty");
}

}  // namespace

ZonotopeSumRows::ZonotopeSumRows(const Zonotope& Z) { build(nullptr, Z); }

ZonotopeSumRows::ZonotopeSumRows(const Polytope& P, const Zonotope& Z) {
  check_sum_operands(P, Z);
  build(&P, Z);
}

std::optional<ZonotopeSumRows> ZonotopeSumRows::if_at_most(const Polytope* P, const Zonotope& Z, std::int64_t max_rows) {
  if (P) check_sum_operands(*P, Z);
  ZonotopeSumRows rows;
  if (!rows.build(P, Z, std::max<std::int64_t>(max_rows, 0))) return std::nullopt;
  return rows;
}

std::int64_t ZonotopeSumRows::candidate_rows(std::int64_t directions, Eigen::Index n) {
  const std::int64_t subsets = binomial(directions, n - 1);
  return subsets > std::numeric_limits<std::int64_t>::max() / 2 ? std::numeric_limits<std::int64_t>::max() : 2 * subsets;
}

bool ZonotopeSumRows::build(const Polytope* P, const Zonotope& Z, std::int64_t max_rows) {
  // Zero and parallel generators are kept: they give zero normals (skipped) or repeated rows.
  n_ = Z.dim();
  if (n_ < 2) throw std::invalid_argument("ZonotopeSumRows: needs n >= 2");
  if (exact::rank(Z.generators()) != n_)
    throw std::invalid_argument(fmt::format("ZonotopeSumRows: the zonotope is flat (its {} generators have rank < n = {})",
                                            Z.num_generators(), n_));
  c_ = Z.centre();
  G_ = Z.generators();
  // G = G_int / L over one common denominator: the exact supports are then integer sums.
  L_ = 1;
  for (Eigen::Index i = 0; i < G_.size(); ++i) mpz_lcm(L_.get_mpz_t(), L_.get_mpz_t(), G_.data()[i].get_den_mpz_t());
  G_int_.resize(static_cast<std::size_t>(G_.size()));
  for (Eigen::Index i = 0; i < G_.size(); ++i)
    G_int_[static_cast<std::size_t>(i)] = G_.data()[i].get_num() * (L_ / G_.data()[i].get_den());
  // A first count from the generators alone, before the edges of P are looked for.
  if (max_rows >= 0 && candidate_rows(G_.cols(), n_) > max_rows) return false;
  V_ = P ? P->vertices() : QMatrix(0, n_);
  for (Eigen::Index i = 0; i < G_.cols(); ++i) dir_.push_back(integer_direction(G_.col(i)));
  if (P && P->num_vertices() > 1) {
    if (!P->is_full_dimensional()) {
      // Edges of a flat P from its own hull would need its affine hull; its vertex differences
      // span every face direction, so all of them serve (more rows, same set).
      for (Eigen::Index j = 0; j < V_.rows(); ++j)
        for (Eigen::Index k = j + 1; k < V_.rows(); ++k) dir_.push_back(integer_direction(QVector(V_.row(k).transpose() - V_.row(j).transpose())));
    } else {
      for (const QVector& d : edge_directions(*P)) dir_.push_back(integer_direction(d));
    }
  }
  const std::int64_t nd = static_cast<std::int64_t>(dir_.size());
  const std::int64_t bound = candidate_rows(nd, n_);
  if (max_rows >= 0 && bound > max_rows) {
    *this = ZonotopeSumRows();
    return false;
  }
  check_facet_bound(bound, fmt::format("the rows of {}a zonotope with {} generators in R^{} (2·C({}, {}) candidate normals)",
                                       P ? "a polytope plus " : "", G_.cols(), n_, nd, n_ - 1));

  // Exact normals, one per independent subset, rounded to scaled doubles.
  std::vector<Eigen::VectorXd> normals;
  std::vector<std::int32_t> idx(static_cast<std::size_t>(n_ - 1));
  for (Eigen::Index i = 0; i < n_ - 1; ++i) idx[static_cast<std::size_t>(i)] = static_cast<std::int32_t>(i);
  std::vector<const std::vector<mpz_class>*> cols(static_cast<std::size_t>(n_ - 1));
  std::int64_t visited = 0;
  for (;;) {
    if ((++visited & 4095) == 0) check_time_limit("the candidate normals of a zonotope sum");
    for (std::size_t j = 0; j < idx.size(); ++j) cols[j] = &dir_[static_cast<std::size_t>(idx[j])];
    const std::vector<mpz_class> a = cross(cols, n_);
    if (std::any_of(a.begin(), a.end(), [](const mpz_class& x) { return sgn(x) != 0; })) {
      const Eigen::VectorXd ad = scaled_double(a);
      for (int s : {1, -1}) {
        subset_.insert(subset_.end(), idx.begin(), idx.end());
        sign_.push_back(static_cast<std::int8_t>(s));
        normals.push_back(s * ad);
      }
    }
    Eigen::Index i = n_ - 2;
    while (i >= 0 && idx[static_cast<std::size_t>(i)] == nd - (n_ - 1) + i) --i;
    if (i < 0) break;
    ++idx[static_cast<std::size_t>(i)];
    for (Eigen::Index j = i + 1; j < n_ - 1; ++j) idx[static_cast<std::size_t>(j)] = idx[static_cast<std::size_t>(j - 1)] + 1;
  }
  const Eigen::Index R = static_cast<Eigen::Index>(normals.size());
  A_.resize(R, n_);
  for (Eigen::Index r = 0; r < R; ++r) A_.row(r) = normals[static_cast<std::size_t>(r)].transpose();
  absA_ = A_.cwiseAbs();
  norm_ = absA_.rowwise().maxCoeff();

  // h(a) in double with its bound: the terms |g_iᵀa|, cᵀa and max_j v_jᵀa, each a dot product
  // of n rounded factors (2u each) with n roundings, then g + 2 more sums:
  //   |h(a)·2^−e − h̃| <= 2 γ_{g+n+8} (Σ_i |g̃_i|ᵀ|ã| + |c̃|ᵀ|ã| + max_j |ṽ_j|ᵀ|ã|) + (g+n+8)·floor.
  const Eigen::MatrixXd Gd = to_double(G_), Vd = to_double(V_);
  const Eigen::VectorXd cd = to_double(c_);
  const Eigen::MatrixXd absG = Gd.cwiseAbs(), absV = Vd.cwiseAbs();
  const double g = static_cast<double>(G_.cols() + n_ + 8);
  h_.resize(R);
  eh_.resize(R);
  // In blocks of rows, the products in buffers allocated once (a fresh block per step spent
  // more time in page faults than in the products).
  const Eigen::Index block = 1024;
  Eigen::MatrixXd PG(block, Gd.cols()), PV(block, Vd.rows());
  Eigen::VectorXd hz(block), S(block);
  for (Eigen::Index r0 = 0; r0 < R; r0 += block) {
    check_time_limit("the rows of a zonotope sum");
    const Eigen::Index m = std::min(block, R - r0);
    const auto Ab = A_.middleRows(r0, m);
    const auto absAb = absA_.middleRows(r0, m);
    PG.topRows(m).noalias() = Ab * Gd;
    hz.head(m) = PG.topRows(m).cwiseAbs().rowwise().sum();
    hz.head(m).noalias() += Ab * cd;
    PG.topRows(m).noalias() = absAb * absG;
    S.head(m) = PG.topRows(m).rowwise().sum();
    S.head(m).noalias() += absAb * cd.cwiseAbs();
    if (V_.rows() > 0) {
      PV.topRows(m).noalias() = Ab * Vd.transpose();
      hz.head(m) += PV.topRows(m).rowwise().maxCoeff();
      PV.topRows(m).noalias() = absAb * absV.transpose();
      S.head(m) += PV.topRows(m).rowwise().maxCoeff();
    }
    h_.segment(r0, m) = hz.head(m);
    eh_.segment(r0, m) = (2 * gamma(g)) * S.head(m) * (1 + gamma(g)) + Eigen::VectorXd::Constant(m, g * kUnderflowFloor);
  }
  return true;
}

std::vector<mpz_class> ZonotopeSumRows::exact_normal(std::int64_t row) const {
  std::vector<const std::vector<mpz_class>*> cols(static_cast<std::size_t>(n_ - 1));
  for (Eigen::Index j = 0; j < n_ - 1; ++j)
    cols[static_cast<std::size_t>(j)] = &dir_[static_cast<std::size_t>(subset_[static_cast<std::size_t>(row * (n_ - 1) + j)])];
  std::vector<mpz_class> a = cross(cols, n_);
  if (sign_[static_cast<std::size_t>(row)] < 0)
    for (mpz_class& x : a) x = -x;
  return a;
}

const ZonotopeSumRows::ExactRow& ZonotopeSumRows::exact_row(std::int64_t row) const {
  {
    std::lock_guard<std::mutex> lock(cache_->mutex);
    if (cache_->rows.size() != static_cast<std::size_t>(rows())) cache_->rows.resize(static_cast<std::size_t>(rows()));
    if (const ExactRow* e = cache_->rows[static_cast<std::size_t>(row)].get()) return *e;
  }
  // Computed outside the lock (two threads may both compute a row; the first stored is kept).
  auto e = std::make_unique<ExactRow>();
  e->a = exact_normal(row);
  const std::vector<mpz_class>& a = e->a;
  auto dot = [&](const auto& v) {
    Rational s = 0;
    for (Eigen::Index k = 0; k < n_; ++k) s += v(k) * Rational(a[static_cast<std::size_t>(k)]);
    return s;
  };
  Rational h = dot(c_);
  mpz_class sum = 0, t;
  for (Eigen::Index i = 0; i < G_.cols(); ++i) {
    t = 0;
    for (Eigen::Index k = 0; k < n_; ++k)
      mpz_addmul(t.get_mpz_t(), G_int_[static_cast<std::size_t>(i * n_ + k)].get_mpz_t(), a[static_cast<std::size_t>(k)].get_mpz_t());
    mpz_abs(t.get_mpz_t(), t.get_mpz_t());
    sum += t;
  }
  Rational hz(sum, L_);
  hz.canonicalize();
  h += hz;
  if (V_.rows() > 0) {
    Rational best = dot(V_.row(0).transpose());
    for (Eigen::Index j = 1; j < V_.rows(); ++j) best = std::max(best, Rational(dot(V_.row(j).transpose())));
    h += best;
  }
  e->h = std::move(h);
  e->norm = 0;
  for (const mpz_class& x : a) e->norm = std::max(e->norm, mpz_class(abs(x)));
  std::lock_guard<std::mutex> lock(cache_->mutex);
  std::unique_ptr<ExactRow>& slot = cache_->rows[static_cast<std::size_t>(row)];
  if (!slot) slot = std::move(e);
  return *slot;
}

Rational ZonotopeSumRows::row_margin(std::int64_t row, const QVector& y) const {
  if (row < 0 || row >= rows()) throw std::out_of_range("ZonotopeSumRows::row_margin: no such row");
  if (y.size() != n_) throw std::invalid_argument("ZonotopeSumRows::row_margin: y has the wrong size");
  const ExactRow& e = exact_row(row);
  Rational ay = 0;
  for (Eigen::Index k = 0; k < n_; ++k) ay += y(k) * Rational(e.a[static_cast<std::size_t>(k)]);
  return (e.h - ay) / Rational(e.norm);
}

ZonotopeSumRows::Decision ZonotopeSumRows::decide(const Eigen::VectorXd& y, const Eigen::VectorXd& r,
                                                  const std::function<QVector()>& exact_y, bool exact_margin) const {
  if (y.size() != n_ || (r.size() != 0 && r.size() != n_))
    throw std::invalid_argument("ZonotopeSumRows::decide: the point has the wrong size");
  Decision d;
  if (rows() == 0) throw std::logic_error("ZonotopeSumRows::decide: no rows");
  if (!y.allFinite()) {
    d.holds = false;
    d.margin = -INFINITY;
    return d;
  }
  // Row i at ỹ: f̃ = h̃ − ãᵀỹ and its proven error bound e (one pass, no temporaries of the
  // row count: a sweep calls this for every grid point).
  const double gam = gamma(static_cast<double>(n_ + 4)), floor_n = static_cast<double>(n_ + 4) * kUnderflowFloor;
  const bool has_r = r.size() != 0;
  auto row_fe = [&](Eigen::Index i, double& f, double& e) {
    double fy = 0, ay = 0, ar = 0;
    for (Eigen::Index k = 0; k < n_; ++k) {
      fy += A_(i, k) * y(k);
      ay += absA_(i, k) * std::abs(y(k));
      if (has_r) ar += absA_(i, k) * r(k);
    }
    f = h_(i) - fy;
    e = (eh_(i) + gam * ay + ar * (1 + gam) + floor_n) * (1 + 16 * kUnitRoundoff);
  };
  std::optional<QVector> yq;
  auto point = [&]() -> const QVector& {
    if (!yq) yq = exact_y();
    return *yq;
  };
  bool outside = false;
  double best = INFINITY;
  double min_hi = INFINITY;
  std::vector<std::int64_t> undecided;
  for (Eigen::Index i = 0; i < rows(); ++i) {
    double f, e;
    row_fe(i, f, e);
    const double lo = f - e, hi = f + e;
    if (hi < 0) outside = true;
    else if (lo < 0) undecided.push_back(i);
    const double m = f / norm_(i);
    if (m < best) best = m, d.row = i;
    const double hin = hi / norm_(i);
    min_hi = std::min(min_hi, hin + std::abs(hin) * 8 * kUnitRoundoff + kUnderflowFloor);
  }
  d.margin = best;
  if (!outside) {
    for (std::int64_t i : undecided) {
      ++d.exact_rows;
      if (row_margin(i, point()) < 0) {
        outside = true;
        break;
      }
    }
  }
  d.holds = !outside;
  if (exact_margin) {
    std::optional<Rational> m;
    for (Eigen::Index i = 0; i < rows(); ++i) {
      double f, e;
      row_fe(i, f, e);
      const double lon = (f - e) / norm_(i);
      if (lon - std::abs(lon) * 8 * kUnitRoundoff - kUnderflowFloor > min_hi) continue;
      ++d.exact_rows;
      Rational q = row_margin(i, point());
      if (!m || q < *m) m = q, d.row = i;
    }
    d.exact_margin = m;
    d.margin = to_double(*m);
    d.holds = *m >= 0;
  }
  return d;
}

ZonotopeSumRows::Decision ZonotopeSumRows::decide(const QVector& y, bool exact_margin) const {
  const Eigen::VectorXd yd = to_double(y);
  const Eigen::VectorXd r = yd.cwiseAbs() * (2 * kUnitRoundoff) + Eigen::VectorXd::Constant(yd.size(), kUnderflowFloor);
  return decide(yd, r, [&] { return y; }, exact_margin);
}

}  // namespace tubecert
