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

// The engines behind ZonotopeMembership (geometry/zonotope_membership.h), the public interface:
// namespace geometry_detail, for the library and its tests.
namespace tubecert::geometry_detail {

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

namespace {

// The candidate normals of build(), one per independent (n − 1)-subset of the directions `dir`,
// each giving the rows +a and −a (rows 2t and 2t + 1; its indices appended twice to `subset`,
// the signs to `sign`). For n = 3 the pair's cross product is first formed in double from the directions
// rounded to doubles (x, y below, each scaled by a power of two, largest entry in [0.5, 1)):
// entry k is x_i y_j − x_j y_i. Each rounded direction entry is within 2u of the exact scaled
// one (relative, truncation) or below the floor, so each product is within (4u + 4u²) of the
// exact product plus 2 floors, the products and the difference round once more (u each): the
// entry is within 6.1u (|x_i y_j| + |x_j y_i|) + 4 floor of entry k of the exact cross product
// of the exactly scaled directions (a positive multiple of the integer normal). The bound δ
// below takes 8u and 8 floors. The double normal is kept when δ <= 2⁻⁴⁰ ‖ã‖∞ (then ã is
// certainly non-zero); otherwise (nearly parallel or parallel directions) the exact integer
// product decides: zero (no row) or its rounding (δ = 0).
// The double normal is kept when its error bound δ is at most this fraction of ‖ã‖∞.
constexpr double kDoubleNormalRelTol = 0x1p-40;

struct PairNormals {
  std::vector<double> normals;  // pairs × n, row-major
  std::vector<double> delta;    // δ per pair
};

PairNormals candidate_normals(const std::vector<std::vector<mpz_class>>& dir, Eigen::Index n,
                              std::vector<std::int32_t>& subset, std::vector<std::int8_t>& sign) {
  PairNormals out;
  std::vector<double>& pair_normals = out.normals;
  std::vector<double>& pair_delta = out.delta;
  const std::int64_t nd = static_cast<std::int64_t>(dir.size());
  std::vector<double> dird;          // n = 3: the directions as scaled doubles, nd × 3
  if (n == 3) {
    dird.resize(static_cast<std::size_t>(nd * 3));
    for (std::int64_t j = 0; j < nd; ++j) {
      const Eigen::VectorXd v = scaled_double(dir[static_cast<std::size_t>(j)]);
      for (int k = 0; k < 3; ++k) dird[static_cast<std::size_t>(j * 3 + k)] = v(k);
    }
  }
  auto push_pair = [&](const std::vector<std::int32_t>& idx, const double* a, double delta) {
    for (int s : {1, -1}) {
      subset.insert(subset.end(), idx.begin(), idx.end());
      sign.push_back(static_cast<std::int8_t>(s));
    }
    pair_normals.insert(pair_normals.end(), a, a + n);
    pair_delta.push_back(delta);
  };
  std::vector<std::int32_t> idx(static_cast<std::size_t>(n - 1));
  for (Eigen::Index i = 0; i < n - 1; ++i) idx[static_cast<std::size_t>(i)] = static_cast<std::int32_t>(i);
  std::vector<const std::vector<mpz_class>*> cols(static_cast<std::size_t>(n - 1));
  std::int64_t visited = 0;
  for (;;) {
    if ((++visited & 4095) == 0) check_time_limit("the candidate normals of a zonotope sum");
    bool done = false;
    if (n == 3) {
      const double* x = &dird[static_cast<std::size_t>(idx[0]) * 3];
      const double* y = &dird[static_cast<std::size_t>(idx[1]) * 3];
      double a[3], amax = 0, emax = 0;
      for (int k = 0; k < 3; ++k) {
        const int i = (k + 1) % 3, j = (k + 2) % 3;
        const double p = x[i] * y[j], q = x[j] * y[i];
        a[k] = p - q;
        amax = std::max(amax, std::abs(a[k]));
        emax = std::max(emax, std::abs(p) + std::abs(q));
      }
      const double delta = 8 * kUnitRoundoff * emax + 8 * kUnderflowFloor;
      if (amax > 0 && delta <= kDoubleNormalRelTol * amax) {
        // Scaled by a power of two to a largest entry in [0.5, 1): exact (the entries are
        // far above the underflow range, δ >= 8 floors covers any bit lost there anyway).
        int e = 0;
        std::frexp(amax, &e);
        for (double& v : a) v = std::ldexp(v, -e);
        push_pair(idx, a, std::ldexp(delta, -e) + kUnderflowFloor);
        done = true;
      }
    }
    if (!done) {
      for (std::size_t j = 0; j < idx.size(); ++j) cols[j] = &dir[static_cast<std::size_t>(idx[j])];
      const std::vector<mpz_class> a = cross(cols, n);
      if (std::any_of(a.begin(), a.end(), [](const mpz_class& x) { return sgn(x) != 0; })) {
        const Eigen::VectorXd ad = scaled_double(a);
        push_pair(idx, ad.data(), 0.0);
      }
    }
    Eigen::Index i = n - 2;
    while (i >= 0 && idx[static_cast<std::size_t>(i)] == nd - (n - 1) + i) --i;
    if (i < 0) break;
    ++idx[static_cast<std::size_t>(i)];
    for (Eigen::Index j = i + 1; j < n - 1; ++j) idx[static_cast<std::size_t>(j)] = idx[static_cast<std::size_t>(j - 1)] + 1;
  }
  return out;
}

// The supports of build(): row r of A (rows 2t, 2t + 1 = ±normal t of `pn`) gets h(r), the
// support of the sum in that direction in double, and eh(r), a bound on its error.
// h(a) in double with its bound: the terms |g_iᵀa|, cᵀa and max_j v_jᵀa, each a dot product
// of n rounded factors (2u each) with n roundings, then g + 2 more sums:
//   |h(a)·2^−e − h̃| <= 2 γ_{g+n+8} (Σ_i |g̃_i|ᵀ|ã| + |c̃|ᵀ|ã| + max_j |ṽ_j|ᵀ|ã|) + (g+n+8)·floor.
// The bracket S is evaluated as |ã|ᵀ(Σ_i |g̃_i|) + ...: in real arithmetic the same sum, and its
// own rounding (γ_{g+n+2} relative) is covered by the factor 1 + γ_{g+n+8}. A double normal
// within δ of the exact one (entrywise) moves h by at most δ (Σ_i ‖g_i‖₁ + ‖c‖₁ + max_j ‖v_j‖₁)
// for the exact g_i, c, v_j: Hs below bounds that bracket (each double within u of the exact
// entry, the sums rounded: the factor (1 + 2u)(1 + 2γ)), and δ·Hs is added, rounded up by 4u.
// Σ_i |g_iᵀa| and S do not depend on the sign of a: they are computed once per pair, by plain
// loops over blocks of pairs (Eigen's matrix product with an inner dimension of n = 3 spent
// most of its time starting OpenMP threads).
void support_bounds(const PairNormals& pn, Eigen::Index n, const Eigen::MatrixXd& Gd, const Eigen::VectorXd& cd,
                    const Eigen::MatrixXd& Vd, Eigen::VectorXd& h, Eigen::VectorXd& eh) {
  const Eigen::VectorXd absGsum = Gd.cwiseAbs().rowwise().sum();
  const Eigen::VectorXd absc = cd.cwiseAbs();
  const Eigen::MatrixXd absV = Vd.cwiseAbs();
  const double g = static_cast<double>(Gd.cols() + n + 8);
  const Eigen::Index ng = Gd.cols(), nv = Vd.rows();
  const double Hs = (absGsum.sum() + absc.sum() + (nv > 0 ? absV.rowwise().sum().maxCoeff() : 0.0)) * (1 + 2 * kUnitRoundoff) *
                    (1 + 2 * gamma(static_cast<double>((ng + nv + 2) * n)));
  const Eigen::Index pairs = static_cast<Eigen::Index>(pn.delta.size());
  h.resize(2 * pairs);
  eh.resize(2 * pairs);
  const Eigen::Index block = 256;
  std::vector<double> zsum(static_cast<std::size_t>(block));
  for (Eigen::Index t0 = 0; t0 < pairs; t0 += block) {
    if ((t0 & 4095) == 0) check_time_limit("the rows of a zonotope sum");
    const Eigen::Index m = std::min(block, pairs - t0);
    const double* an = pn.normals.data() + t0 * n;
    std::fill(zsum.begin(), zsum.begin() + m, 0.0);
    for (Eigen::Index i = 0; i < ng; ++i) {
      const double* gi = Gd.col(i).data();
      for (Eigen::Index t = 0; t < m; ++t) {
        double s = 0;
        for (Eigen::Index k = 0; k < n; ++k) s += an[t * n + k] * gi[k];
        zsum[static_cast<std::size_t>(t)] += std::abs(s);
      }
    }
    for (Eigen::Index t = 0; t < m; ++t) {
      const double* a = an + t * n;
      double ca = 0, S = 0, Sc = 0;
      for (Eigen::Index k = 0; k < n; ++k) {
        ca += a[k] * cd(k);
        S += std::abs(a[k]) * absGsum(k);
        Sc += std::abs(a[k]) * absc(k);
      }
      S += Sc;
      double vplus = 0, vminus = 0, vS = 0;
      for (Eigen::Index j = 0; j < nv; ++j) {
        double va = 0, vs = 0;
        for (Eigen::Index k = 0; k < n; ++k) {
          va += a[k] * Vd(j, k);
          vs += std::abs(a[k]) * absV(j, k);
        }
        vplus = j == 0 ? va : std::max(vplus, va);
        vminus = j == 0 ? -va : std::max(vminus, -va);
        vS = j == 0 ? vs : std::max(vS, vs);
      }
      S += vS;
      const Eigen::Index r = 2 * (t0 + t);
      const double z = zsum[static_cast<std::size_t>(t)];
      h(r) = (z + ca) + vplus;
      h(r + 1) = (z - ca) + vminus;
      const double dh = pn.delta[static_cast<std::size_t>(t0 + t)] * Hs * (1 + 4 * kUnitRoundoff);
      const double e0 = (2 * gamma(g)) * S * (1 + gamma(g));
      eh(r) = eh(r + 1) = (dh > 0 ? (e0 + dh) * (1 + 2 * kUnitRoundoff) : e0) + g * kUnderflowFloor;
    }
  }
}

}  // namespace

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

  const PairNormals pn = candidate_normals(dir_, n_, subset_, sign_);
  const Eigen::Index pairs = static_cast<Eigen::Index>(pn.delta.size());
  const Eigen::Index R = 2 * pairs;
  A_.resize(R, n_);
  dA_.resize(R);
  for (Eigen::Index t = 0; t < pairs; ++t) {
    for (Eigen::Index k = 0; k < n_; ++k) {
      A_(2 * t, k) = pn.normals[static_cast<std::size_t>(t * n_ + k)];
      A_(2 * t + 1, k) = -pn.normals[static_cast<std::size_t>(t * n_ + k)];
    }
    dA_(2 * t) = dA_(2 * t + 1) = pn.delta[static_cast<std::size_t>(t)];
  }
  norm_ = A_.cwiseAbs().rowwise().maxCoeff();

  const Eigen::MatrixXd Gd = to_double(G_), Vd = to_double(V_);
  const Eigen::VectorXd cd = to_double(c_);
  support_bounds(pn, n_, Gd, cd, Vd, h_, eh_);
  if (R >= kCellRows) build_cells(Gd, cd, Vd);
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

// The cell index (see the header). All of its data are doubles derived from the rows; the
// bound of a cell is proven for the exact normalised margin of each of its rows:
//
// Row i: ã (double, w = ‖ã‖∞, |ã_k − α_k| <= 2.01u |ã_k| + δ for the exact scaled normal α),
// h̃ within eh of h(α). With v = ã/w, η = h̃/w (exact quotients), N = ‖α‖∞ ∈ w [1 − τ, 1 + τ],
// τ = 2.01u + δ/w, the exact margin μ = (h(α) − αᵀy)/N satisfies
//     μ >= (η − vᵀy) − β − c_y ‖y‖₁,   β = eh/w + 2τ (|η| + eh/w),   c_y = 2.01u + δ/w + 4τ
// (numerator h̃ − ãᵀy − eh − (2.01u w + δ)‖y‖₁ over N, and 1/(1 ± τ) within 1 ∓ 2τ of 1). For a
// cell with direction d and point p,  η − vᵀy = [η − (v − d)ᵀp] − dᵀy − (v − d)ᵀ(y − p), so
//     μ >= κ − dᵀy − ρ ‖y − p‖∞ − c_y ‖y‖₁,   κ <= min_i (η_i − (v_i − d)ᵀp − β_i),   ρ >= max_i ‖v_i − d‖₁.
// κ and ρ are computed from û = fl(ã/w), η̂ = fl(h̃/w) (within u of v and η, relative), with the
// rounding of the computation itself taken off (4 γ_{3n+6} of the magnitudes involved, and
// u‖p‖₁ for û against v). At the point: y within r of ỹ, so vᵀy >= vᵀỹ − ‖r‖₁ (‖v‖∞ = 1) and
// ‖y‖₁ <= s1; the filter's estimate m = fl(f̃/w) of a row is at least μ − τ|μ| − e/w − u|m|,
// e the row's bound. decide() takes all of these, and the rounding of evaluating the cell's
// bound (γ_{n+6} of its magnitudes), twice over as `slack`: a cell whose computed bound minus
// the slack exceeds T >= 0 has μ > T and m > T for every row.
struct ZonotopeSumRows::Cells {
  // The nodes of a k-d tree over the normalised normals, in depth-first order: node i covers
  // the packed rows [j0, j1); its subtree ends before node skip[i]; a leaf has skip = i + 1.
  Eigen::Index nodes = 0, leaves = 0;
  std::vector<Eigen::Index> j0, j1, skip;
  std::vector<double> d, p;         // nodes × n, row-major: each node's direction and point
  std::vector<double> kappa, rho;
  std::vector<std::int64_t> id;     // packed position -> row
  Eigen::MatrixXd A;                // packed rows (positions × n), the same doubles as A_
  Eigen::VectorXd h, eh, norm, dA;  // packed, the same doubles as h_, eh_, norm_, dA_
  // Maxima over the rows or nodes, for the slack of a point test.
  double max_kp = 0;   // max over nodes of |κ| + ρ ‖p‖∞
  double max_d = 0;    // max ‖d‖∞
  double max_rho = 0;  // max ρ
  double max_eta = 0;  // max |η|
  double max_ehn = 0;  // max eh/w
  double max_dn = 0;   // max δ/w
  double max_tau = 0;  // max τ
  double max_cy = 0;   // max c_y
};

void ZonotopeSumRows::build_cells(const Eigen::MatrixXd& Gd, const Eigen::VectorXd& cd, const Eigen::MatrixXd& Vd) {
  const Eigen::Index R = static_cast<Eigen::Index>(h_.size()), n = n_;
  const double u = kUnitRoundoff;
  const Eigen::Index leaf_rows = 32;
  // The normalised normals û = fl(ã / w), and the order of the rows: by the face of the cube
  // (the entry of ‖·‖∞ and its sign), then as the tree splits them.
  Eigen::MatrixXd U(R, n);
  for (Eigen::Index i = 0; i < R; ++i)
    for (Eigen::Index k = 0; k < n; ++k) U(i, k) = A_(i, k) / norm_(i);
  std::vector<std::pair<std::int64_t, std::int64_t>> keyed(static_cast<std::size_t>(R));
  for (Eigen::Index i = 0; i < R; ++i) {
    Eigen::Index kmax = 0;
    while (std::abs(A_(i, kmax)) != norm_(i)) ++kmax;  // w is one of the |entries|
    keyed[static_cast<std::size_t>(i)] = {2 * static_cast<std::int64_t>(kmax) + (A_(i, kmax) > 0 ? 1 : 0), i};
  }
  std::sort(keyed.begin(), keyed.end());
  std::vector<std::int64_t> ord(static_cast<std::size_t>(R));
  for (Eigen::Index j = 0; j < R; ++j) ord[static_cast<std::size_t>(j)] = keyed[static_cast<std::size_t>(j)].second;

  auto c = std::make_shared<Cells>();
  const double g_kappa = 4 * gamma(static_cast<double>(3 * n + 6));
  const double g_rho = (1 + 4 * gamma(static_cast<double>(2 * n + 2))) * (1 + 4 * u);
  Eigen::VectorXd lo(n), hi(n), dir(n), pt(n);
  // A node over ord[j0, j1): its direction (the midrange of û), point (the support point of
  // the set in that direction, in double: any point keeps the bound proven) and κ, ρ.
  auto add_node = [&](Eigen::Index j0, Eigen::Index j1) {
    lo.setConstant(INFINITY), hi.setConstant(-INFINITY);
    for (Eigen::Index j = j0; j < j1; ++j)
      for (Eigen::Index k = 0; k < n; ++k) {
        const double v = U(ord[static_cast<std::size_t>(j)], k);
        lo(k) = std::min(lo(k), v), hi(k) = std::max(hi(k), v);
      }
    dir = (lo + hi) * 0.5;
    pt = cd;
    for (Eigen::Index i = 0; i < Gd.cols(); ++i) pt += (Gd.col(i).dot(dir) >= 0 ? 1.0 : -1.0) * Gd.col(i);
    if (Vd.rows() > 0) {
      Eigen::Index best = 0;
      (Vd * dir).maxCoeff(&best);
      pt += Vd.row(best).transpose();
    }
    if (!pt.allFinite()) pt.setZero();
    const double p1 = pt.cwiseAbs().sum(), pinf = pt.cwiseAbs().maxCoeff();
    double kappa = INFINITY, rho = 0;
    for (Eigen::Index j = j0; j < j1; ++j) {
      const std::int64_t i = ord[static_cast<std::size_t>(j)];
      const double w = norm_(i);
      const double eta = h_(i) / w;
      const double ehn = eh_(i) / w * (1 + 2 * u);
      const double dn = dA_(i) / w * (1 + 2 * u);
      const double tau = (2.01 * u + dn) * (1 + 2 * u);
      const double beta = (ehn + 2 * tau * (std::abs(eta) + ehn)) * (1 + 4 * u);
      double sp = 0, l1 = 0;
      for (Eigen::Index k = 0; k < n; ++k) {
        sp += (U(i, k) - dir(k)) * pt(k);
        l1 += std::abs(U(i, k) - dir(k));
      }
      const double corr = g_kappa * (std::abs(eta) + p1 + l1 * pinf + beta) + 2 * u * p1 + 4 * kUnderflowFloor;
      kappa = std::min(kappa, eta - sp - beta - corr);
      rho = std::max(rho, l1 * g_rho + static_cast<double>(n) * 1.01 * u + kUnderflowFloor);
      c->max_eta = std::max(c->max_eta, std::abs(eta) * (1 + 2 * u));
      c->max_ehn = std::max(c->max_ehn, ehn);
      c->max_dn = std::max(c->max_dn, dn);
      c->max_tau = std::max(c->max_tau, tau);
      c->max_cy = std::max(c->max_cy, (2.01 * u + dn + 4 * tau) * (1 + 4 * u));
    }
    c->j0.push_back(j0), c->j1.push_back(j1), c->skip.push_back(0);
    c->d.insert(c->d.end(), dir.data(), dir.data() + n);
    c->p.insert(c->p.end(), pt.data(), pt.data() + n);
    c->kappa.push_back(kappa), c->rho.push_back(rho);
    c->max_kp = std::max(c->max_kp, std::abs(kappa) + rho * pinf);
    c->max_d = std::max(c->max_d, dir.cwiseAbs().maxCoeff());
    c->max_rho = std::max(c->max_rho, rho);
    // The coordinate of the largest spread, to split at its median.
    Eigen::Index split = 0;
    (hi - lo).maxCoeff(&split);
    return std::pair<Eigen::Index, double>(split, hi(split) - lo(split));
  };
  // Depth-first: a node, then its halves; the subtree's end is known when both are done.
  std::function<void(Eigen::Index, Eigen::Index)> subtree = [&](Eigen::Index j0, Eigen::Index j1) {
    const std::size_t node = c->j0.size();
    const auto [k, spread] = add_node(j0, j1);
    if (j1 - j0 > leaf_rows && spread > 0) {
      const Eigen::Index mid = j0 + (j1 - j0) / 2;
      std::nth_element(ord.begin() + j0, ord.begin() + mid, ord.begin() + j1,
                       [&](std::int64_t a, std::int64_t b) { return U(a, k) < U(b, k); });
      subtree(j0, mid);
      subtree(mid, j1);
    } else {
      ++c->leaves;
    }
    c->skip[node] = static_cast<Eigen::Index>(c->j0.size());
  };
  for (Eigen::Index j = 0; j < R;) {
    Eigen::Index e = j;
    while (e < R && keyed[static_cast<std::size_t>(e)].first == keyed[static_cast<std::size_t>(j)].first) ++e;
    subtree(j, e);
    j = e;
  }
  c->nodes = static_cast<Eigen::Index>(c->j0.size());
  // The rows packed in the tree's order.
  c->id = ord;
  c->A.resize(R, n);
  c->h.resize(R), c->eh.resize(R), c->norm.resize(R), c->dA.resize(R);
  for (Eigen::Index j = 0; j < R; ++j) {
    const std::int64_t i = ord[static_cast<std::size_t>(j)];
    c->A.row(j) = A_.row(i);
    c->h(j) = h_(i), c->eh(j) = eh_(i), c->norm(j) = norm_(i), c->dA(j) = dA_(i);
  }
  cells_ = std::move(c);
}

std::int64_t ZonotopeSumRows::cells() const { return cells_ ? static_cast<std::int64_t>(cells_->leaves) : 0; }

ZonotopeSumRows ZonotopeSumRows::without_cells() const {
  ZonotopeSumRows copy = *this;
  copy.cells_.reset();
  return copy;
}

namespace {

// A table of filter rows: the rows themselves (A_, h_, …, id = the position) or the cells'
// packed copy (the same doubles, id = the row the position holds).
struct RowTable {
  const Eigen::MatrixXd& A;
  const Eigen::VectorXd &h, &eh, &norm, &dA;
  const std::vector<std::int64_t>* id;  // null: the position is the row
};

// The filter of one point ỹ (|y − ỹ| <= r, ‖y‖₁ <= s1) over rows of a table.
struct PointFilter {
  const Eigen::VectorXd& y;
  const Eigen::VectorXd& r;
  bool has_r;
  double s1, gam, floor_n;
  // Row j of the table at ỹ: f̃ = h̃ − ãᵀỹ and its proven error bound e against the exact row at
  // the exact point: the rounded normal (2u relative, within γ_{n+4} with the products and sums)
  // or δ (δ ‖y‖₁), the radius |ã|ᵀr, h̃'s bound eh; the same doubles in the same order for the
  // full scan and the cells. Calls visit(f̃, e, ‖ã‖∞, δ, row) for the rows [j0, j1).
  template <class Visit>
  void scan(const RowTable& t, Eigen::Index j0, Eigen::Index j1, Visit&& visit) const {
    for (Eigen::Index j = j0; j < j1; ++j) {
      double fy = 0, ay = 0, ar = 0;
      for (Eigen::Index k = 0; k < y.size(); ++k) {
        const double a = t.A(j, k), aa = std::abs(a);
        fy += a * y(k);
        ay += aa * std::abs(y(k));
        if (has_r) ar += aa * r(k);
      }
      const double f = t.h(j) - fy;
      const double e = (t.eh(j) + gam * ay + ar * (1 + gam) + t.dA(j) * s1 + floor_n) * (1 + 16 * kUnitRoundoff);
      visit(f, e, t.norm(j), t.dA(j), t.id ? (*t.id)[static_cast<std::size_t>(j)] : static_cast<std::int64_t>(j));
    }
  }
};

// The walk of the k-d tree for one point: first the leaf reached by always taking the child of
// the smaller bound (from the root of the smaller bound), so that the threshold T is small early;
// then every other node whose proven bound κ − dᵀỹ − ρ ‖ỹ − p‖∞, less the slack of its rounding,
// can reach T (threshold(), which falls as rows are visited). Every row of a skipped node has μ
// and m above T. Returns the leaves scanned, in order.
template <class CellsT, class Visit, class Threshold>
std::vector<Eigen::Index> walk_cells(const CellsT& c, const PointFilter& pf, double y1, double r1, Visit&& visit,
                                     Threshold&& threshold) {
  const Eigen::VectorXd& y = pf.y;
  const Eigen::Index n = y.size();
  const double u = kUnitRoundoff;
  const RowTable packed{c.A, c.h, c.eh, c.norm, c.dA, &c.id};
  std::vector<Eigen::Index> scanned;
  auto scan_leaf = [&](Eigen::Index node) {
    scanned.push_back(node);
    pf.scan(packed, c.j0[static_cast<std::size_t>(node)], c.j1[static_cast<std::size_t>(node)], visit);
  };
  auto bound = [&](Eigen::Index node) {
    const double* dd = &c.d[static_cast<std::size_t>(node * n)];
    const double* pp = &c.p[static_cast<std::size_t>(node * n)];
    double dy = 0, dist = 0;
    for (Eigen::Index k = 0; k < n; ++k) {
      dy += dd[k] * y(k);
      dist = std::max(dist, std::abs(y(k) - pp[k]));
    }
    return c.kappa[static_cast<std::size_t>(node)] - dy - c.rho[static_cast<std::size_t>(node)] * dist;
  };
  const double yinf = y.cwiseAbs().maxCoeff();
  const double M = (c.max_eta + pf.s1 + c.max_ehn) * 1.01;
  const double E = (c.max_ehn + pf.gam * y1 + (1 + pf.gam) * r1 + c.max_dn * pf.s1 + 2 * pf.floor_n) * (1 + 32 * u);
  const double round_lb = gamma(static_cast<double>(n + 6)) * (c.max_kp + c.max_d * y1 + c.max_rho * yinf);
  const double slack = 2 * (c.max_cy * pf.s1 + r1 + E + 2 * c.max_tau * M + u * M + round_lb) + 8 * kUnderflowFloor;
  Eigen::Index first = 0;
  double first_lb = INFINITY;
  for (Eigen::Index root = 0; root < c.nodes; root = c.skip[static_cast<std::size_t>(root)]) {
    const double b0 = bound(root);
    if (b0 < first_lb) first_lb = b0, first = root;
  }
  while (c.skip[static_cast<std::size_t>(first)] != first + 1) {
    const Eigen::Index left = first + 1, right = c.skip[static_cast<std::size_t>(left)];
    first = bound(left) <= bound(right) ? left : right;
  }
  scan_leaf(first);
  for (Eigen::Index node = 0; node < c.nodes;) {
    const Eigen::Index next = c.skip[static_cast<std::size_t>(node)];
    const bool leaf = next == node + 1;
    if (node == first || bound(node) - slack > threshold()) {
      node = next;
      continue;
    }
    if (leaf) scan_leaf(node);
    node = node + 1;
  }
  return scanned;
}

}  // namespace

ZonotopeSumRows::Decision ZonotopeSumRows::decide(const Eigen::VectorXd& y, const Eigen::VectorXd& r,
                                                  const std::function<QVector()>& exact_y, bool exact_margin,
                                                  double margin_cutoff) const {
  if (exact_margin) margin_cutoff = INFINITY;
  if (y.size() != n_ || (r.size() != 0 && r.size() != n_))
    throw std::invalid_argument("ZonotopeSumRows::decide: the point has the wrong size");
  Decision d;
  if (rows() == 0) throw std::logic_error("ZonotopeSumRows::decide: no rows");
  if (!y.allFinite()) {
    d.holds = false;
    d.margin = -INFINITY;
    return d;
  }
  const double u = kUnitRoundoff;
  const bool has_r = r.size() != 0;
  const double y1 = y.cwiseAbs().sum(), r1 = has_r ? r.sum() : 0.0;
  const PointFilter pf{y, r, has_r, (y1 + r1) * (1 + 2 * gamma(static_cast<double>(2 * n_))),  // s1 >= ‖y‖₁
                       gamma(static_cast<double>(n_ + 4)), static_cast<double>(n_ + 4) * kUnderflowFloor};
  const RowTable all{A_, h_, eh_, norm_, dA_, nullptr};
  std::optional<QVector> yq;
  auto point = [&]() -> const QVector& {
    if (!yq) yq = exact_y();
    return *yq;
  };
  bool outside = false;
  double best = INFINITY;
  double min_hi = INFINITY;
  std::vector<std::int64_t> undecided;
  // One row in double: its verdict if the bound decides it, the margin estimate f̃ / ‖ã‖∞ (the
  // first row of the smallest, by row number), and the smallest upper end of the normalised
  // interval (inflated by the quotient's rounding and, for a double normal, by δ/w twice).
  auto visit = [&](double f, double e, double w, double dAi, std::int64_t id) {
    ++d.rows_scanned;
    const double lo = f - e, hi = f + e;
    if (hi < 0) outside = true;
    else if (lo < 0) undecided.push_back(id);
    const double m = f / w;
    if (m < best || (m == best && id < d.row)) best = m, d.row = id;
    const double hin = hi / w;
    min_hi = std::min(min_hi, hin + std::abs(hin) * (8 * u + 2 * dAi / w) + kUnderflowFloor);
  };
  // The threshold of the tree walk: once a row is proven violated the verdict stands and T is the
  // margin's alone; with a cutoff, rows at or above it are not looked for.
  auto threshold = [&] {
    const double t = std::min(min_hi, margin_cutoff);
    return outside ? t : std::max(0.0, t);
  };
  std::vector<Eigen::Index> scanned_cells;
  if (!cells_) pf.scan(all, 0, rows(), visit);
  else scanned_cells = walk_cells(*cells_, pf, y1, r1, visit, threshold);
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
  if (!exact_margin) return d;
  // The exact margin: every row visited whose interval can reach below min_hi, exactly.
  std::optional<Rational> m;
  std::int64_t mrow = -1;
  auto exact_pass = [&](double f, double e, double w, double dAi, std::int64_t id) {
    const double lon = (f - e) / w;
    if (lon - std::abs(lon) * (8 * u + 2 * dAi / w) - kUnderflowFloor > min_hi) return;
    ++d.exact_rows;
    Rational q = row_margin(id, point());
    if (!m || q < *m || (q == *m && id < mrow)) m = q, mrow = id;
  };
  if (!cells_) pf.scan(all, 0, rows(), exact_pass);
  else {
    const Cells& c = *cells_;
    const RowTable packed{c.A, c.h, c.eh, c.norm, c.dA, &c.id};
    for (Eigen::Index node : scanned_cells)
      pf.scan(packed, c.j0[static_cast<std::size_t>(node)], c.j1[static_cast<std::size_t>(node)], exact_pass);
  }
  d.exact_margin = m;
  d.row = mrow;
  d.margin = to_double(*m);
  d.holds = *m >= 0;
  return d;
}

ZonotopeSumRows::Decision ZonotopeSumRows::decide(const QVector& y, bool exact_margin, double margin_cutoff) const {
  const Eigen::VectorXd yd = to_double(y);
  const Eigen::VectorXd r = yd.cwiseAbs() * (2 * kUnitRoundoff) + Eigen::VectorXd::Constant(yd.size(), kUnderflowFloor);
  return decide(yd, r, [&] { return y; }, exact_margin, margin_cutoff);
}

}  // namespace tubecert::geometry_detail
