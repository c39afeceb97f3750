// vol(P ⊕ Z) by the prism decomposition (see the header for the formula and its proof sketch,
// docs/sets.md for the derivation of the k = n − 1 and k = n forms).
#include "tubecert/geometry/sum_volume.h"

#include <fmt/format.h>

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <bit>
#include <cstdint>
#include <cmath>
#include <limits>
#include <numeric>
#include <stdexcept>
#include <vector>

#include "tubecert/exact/linear_algebra.h"
#include "tubecert/geometry/filtered_rows.h"

namespace tubecert {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr long double kInfL = std::numeric_limits<long double>::infinity();

// ---- rounding a rational to the doubles on either side ----------------------------------

double rat_down(const Rational& q) {
  double d = q.get_d();  // truncates towards zero; ±inf beyond the double range
  if (std::isfinite(d) && Rational(d) > q) d = std::nextafter(d, -kInf);
  return d;
}
double rat_up(const Rational& q) {
  double d = q.get_d();
  if (std::isfinite(d) && Rational(d) < q) d = std::nextafter(d, kInf);
  return d;
}

// ---- interval arithmetic: round to nearest, then one step outwards ------------------------
// Round to nearest errs by at most half an ulp of the result, so the neighbouring double on
// the outer side encloses the exact result (also under underflow: a subnormal's ulp is 2^-1074).

struct Iv {
  double lo = 0, hi = 0;
  Iv() = default;
  explicit Iv(int v) : lo(v), hi(v) {}
  Iv(double l, double h) : lo(l), hi(h) {}
};
/// std::nextafter(x, −∞) and (x, +∞), inline (they dominate the interval loops otherwise).
inline double dn(double x) {
  if (x > 0 && x <= std::numeric_limits<double>::max()) return std::bit_cast<double>(std::bit_cast<std::uint64_t>(x) - 1);
  if (x < 0 && x >= -std::numeric_limits<double>::max()) return std::bit_cast<double>(std::bit_cast<std::uint64_t>(x) + 1);
  return std::nextafter(x, -kInf);  // 0, ±inf, NaN
}
inline double up(double x) { return -dn(-x); }
inline Iv operator+(Iv a, Iv b) { return {dn(a.lo + b.lo), up(a.hi + b.hi)}; }
inline Iv operator-(Iv a, Iv b) { return {dn(a.lo - b.hi), up(a.hi - b.lo)}; }
inline Iv operator-(Iv a) { return {-a.hi, -a.lo}; }
inline Iv operator*(Iv a, Iv b) {
  const double p1 = a.lo * b.lo, p2 = a.lo * b.hi, p3 = a.hi * b.lo, p4 = a.hi * b.hi;
  return {dn(std::min(std::min(p1, p2), std::min(p3, p4))), up(std::max(std::max(p1, p2), std::max(p3, p4)))};
}
inline Iv abs_of(Iv a) {
  if (a.lo >= 0) return a;
  if (a.hi <= 0) return {-a.hi, -a.lo};
  return {0, std::max(-a.lo, a.hi)};
}
inline Iv max_of(Iv a, Iv b) { return {std::max(a.lo, b.lo), std::max(a.hi, b.hi)}; }
inline Iv min_of(Iv a, Iv b) { return {std::min(a.lo, b.lo), std::min(a.hi, b.hi)}; }
/// 2^k a: exact, except that an overflowing lower end is clamped to the largest double.
inline Iv scale2(Iv a, int k) {
  return {std::min(std::ldexp(a.lo, k), std::numeric_limits<double>::max()), std::ldexp(a.hi, k)};
}
inline Iv to_iv(const Rational& q) { return {rat_down(q), rat_up(q)}; }

inline Rational abs_val(const Rational& a) { return abs(a); }
inline Iv abs_val(Iv a) { return abs_of(a); }
inline Rational max_of(const Rational& a, const Rational& b) { return a < b ? b : a; }
inline Rational min_of(const Rational& a, const Rational& b) { return b < a ? b : a; }
inline Rational scale2(const Rational& a, int k) { return a * Rational(mpz_class(1) << k); }

/// A running sum of non-negative terms: exact, or an interval in long double rounded outwards.
struct SumIv {
  long double lo = 0, hi = 0;
  void add(Iv t) {
    lo = std::nextafter(lo + static_cast<long double>(std::max(t.lo, 0.0)), -kInfL);
    hi = std::nextafter(hi + static_cast<long double>(t.hi), kInfL);
  }
};
struct SumQ {
  Rational s = 0;
  void add(const Rational& t) { s += t; }
};

// ---- subsets ------------------------------------------------------------------------------

double binomial(double m, int k) {
  if (k < 0 || m < k) return 0;
  double c = 1;
  for (int i = 0; i < k; ++i) c = c * (m - i) / (i + 1);
  return c;
}

/// Advances c (an increasing k-subset of {0..m−1}) to the next one in lexicographic order;
/// false after the last.
bool next_subset(std::vector<Eigen::Index>& c, Eigen::Index m) {
  const auto k = static_cast<Eigen::Index>(c.size());
  Eigen::Index i = k - 1;
  while (i >= 0 && c[static_cast<std::size_t>(i)] == m - k + i) --i;
  if (i < 0) return false;
  ++c[static_cast<std::size_t>(i)];
  for (Eigen::Index j = i + 1; j < k; ++j) c[static_cast<std::size_t>(j)] = c[static_cast<std::size_t>(j - 1)] + 1;
  return true;
}

// ---- the k = n − 1 and k = n terms ----------------------------------------------------------

/// Σ over (n−1)-subsets S of 2^{n−1}(h_P(w_S) + h_P(−w_S)) plus Σ over n-subsets of 2^n |det G_S|,
/// in arithmetic T (Iv or Rational). G is n×m column-major, V is p×n row-major (P's vertices).
template <class T, class Sum>
void high_terms(int n, Eigen::Index m, const std::vector<T>& G, Eigen::Index p, const std::vector<T>& V, Sum& width_sum,
                Sum& det_sum, double& subsets) {
  const int cols = n - 1;
  if (m < cols) return;
  std::vector<Eigen::Index> c(static_cast<std::size_t>(cols));
  std::iota(c.begin(), c.end(), Eigen::Index{0});
  const std::size_t full = (std::size_t{1} << n) - 1;
  std::vector<T> dp(std::size_t{1} << n);
  std::vector<T> w(static_cast<std::size_t>(n));
  auto g = [&](int row, Eigen::Index col) -> const T& { return G[static_cast<std::size_t>(col * n + row)]; };
  do {
    // dp[mask] = the minor on the rows of mask (increasing) and the first popcount(mask)
    // columns of S, by expansion along its last column.
    dp[0] = T(1);
    for (int cc = 1; cc <= cols; ++cc) {
      const Eigen::Index col = c[static_cast<std::size_t>(cc - 1)];
      for (std::size_t mask = 1; mask <= full; ++mask) {
        if (__builtin_popcountll(mask) != cc) continue;
        T acc = T(0);
        int pos = 0;
        for (int t = 0; t < n; ++t) {
          if (!(mask >> t & 1)) continue;
          const T term = g(t, col) * dp[mask & ~(std::size_t{1} << t)];
          if ((pos + cc - 1) % 2 == 0) {
            acc = acc + term;
          } else {
            acc = acc - term;
          }
          ++pos;
        }
        dp[mask] = acc;
      }
    }
    // det[G_S | x] = Σ_j (−1)^{j + n − 1} M_j x_j, M_j the minor without row j.
    for (int j = 0; j < n; ++j) {
      const T& Mj = dp[full & ~(std::size_t{1} << j)];
      if ((j + n - 1) % 2 == 0) {
        w[static_cast<std::size_t>(j)] = Mj;
      } else {
        w[static_cast<std::size_t>(j)] = -Mj;
      }
    }
    // k = n − 1: the width of P along w, max − min over the vertices.
    if (p > 0) {
      T hi_s = T(0), lo_s = T(0);
      for (Eigen::Index v = 0; v < p; ++v) {
        T s = T(0);
        for (int j = 0; j < n; ++j) s = s + w[static_cast<std::size_t>(j)] * V[static_cast<std::size_t>(v * n + j)];
        if (v == 0) {
          hi_s = s, lo_s = s;
        } else {
          hi_s = max_of(hi_s, s), lo_s = min_of(lo_s, s);
        }
      }
      width_sum.add(scale2(abs_val(hi_s - lo_s), n - 1));
    }
    // k = n: every n-subset S ∪ {l} with l after S's last generator, once.
    subsets += 1;
    // (Summed per S first: one outward step of the long-double total per S, not per det.)
    T block = T(0);
    for (Eigen::Index l = cols == 0 ? 0 : c.back() + 1; l < m; ++l) {
      T d = T(0);
      for (int j = 0; j < n; ++j) d = d + w[static_cast<std::size_t>(j)] * g(j, l);
      block = block + abs_val(d);
      subsets += 1;
    }
    det_sum.add(scale2(block, n));
  } while (cols > 0 && next_subset(c, m));
}

// ---- the terms with 1 <= k <= n − 2 ----------------------------------------------------

/// For a full-dimensional P, the k = 1 terms by Cauchy's projection formula,
/// vol_{n−1}(π_{u⊥} P) = ½ Σ_f |n_fᵀu| vol_{n−1}(F) over the facets F (unit normals n_f):
/// 2‖g‖ vol_{n−1}(π_{g⊥} P) = Σ_f |a_fᵀg| c_f with c_f = vol_{n−1}(F)/‖a_f‖ = vol_{n−1}(F_j)/|a_fj|,
/// F_j the facet with coordinate j dropped (a_fj ≠ 0): one exact hull per facet, not per generator.
struct FacetWeights {
  QMatrix A;                 // the facet normals a_f, one per row
  std::vector<Rational> c;   // c_f
};
FacetWeights facet_weights(const Polytope& P, double& hulls) {
  const Eigen::Index n = P.dim();
  FacetWeights fw;
  fw.A = P.A();
  const QMatrix& V = P.vertices();
  for (Eigen::Index f = 0; f < P.num_facets(); ++f) {
    Eigen::Index j = 0;
    for (Eigen::Index i = 1; i < n; ++i)
      if (abs(P.A()(f, i)) > abs(P.A()(f, j))) j = i;
    std::vector<Eigen::Index> on;
    for (Eigen::Index v = 0; v < V.rows(); ++v)
      if ((P.A().row(f) * V.row(v).transpose())(0) == P.b()(f)) on.push_back(v);
    QMatrix W(static_cast<Eigen::Index>(on.size()), n - 1);
    for (Eigen::Index r = 0; r < W.rows(); ++r)
      for (Eigen::Index i = 0, col = 0; i < n; ++i)
        if (i != j) W(r, col++) = V(on[static_cast<std::size_t>(r)], i);
    fw.c.push_back(Polytope::from_vertices(W).volume() / abs(P.A()(f, j)));
    hulls += 1;
  }
  return fw;
}

/// Σ_i Σ_f c_f |a_fᵀg_i|, in arithmetic T, added to sum.
template <class T, class Sum, class Conv>
void cauchy_terms(const FacetWeights& fw, const QMatrix& G, Conv conv, Sum& sum) {
  const Eigen::Index n = G.rows();
  std::vector<T> A(static_cast<std::size_t>(fw.A.size())), Gt(static_cast<std::size_t>(G.size())), c;
  for (Eigen::Index f = 0; f < fw.A.rows(); ++f)
    for (Eigen::Index i = 0; i < n; ++i) A[static_cast<std::size_t>(f * n + i)] = conv(fw.A(f, i));
  for (Eigen::Index j = 0; j < G.cols(); ++j)
    for (Eigen::Index i = 0; i < n; ++i) Gt[static_cast<std::size_t>(j * n + i)] = conv(G(i, j));
  for (const Rational& cf : fw.c) c.push_back(conv(cf));
  for (Eigen::Index j = 0; j < G.cols(); ++j)
    for (Eigen::Index f = 0; f < fw.A.rows(); ++f) {
      T d = T(0);
      for (Eigen::Index i = 0; i < n; ++i) d = d + A[static_cast<std::size_t>(f * n + i)] * Gt[static_cast<std::size_t>(j * n + i)];
      sum.add(c[static_cast<std::size_t>(f)] * abs_val(d));
    }
}

// The terms with k_from <= k <= n − 2, exact, by a hull of P's projected vertices per subset.

Rational low_terms(const QMatrix& G, const QMatrix& V, Eigen::Index k_from, double& hulls) {
  const Eigen::Index n = G.rows(), m = G.cols();
  Rational total = 0;
  for (Eigen::Index k = k_from; k <= n - 2 && k <= m; ++k) {
    std::vector<Eigen::Index> c(static_cast<std::size_t>(k));
    std::iota(c.begin(), c.end(), Eigen::Index{0});
    do {
      QMatrix GS(n, k);
      for (Eigen::Index j = 0; j < k; ++j) GS.col(j) = G.col(c[static_cast<std::size_t>(j)]);
      // Pivot rows R of G_S by exact elimination on a copy (rank < k: a zero term).
      QMatrix E = GS;
      std::vector<Eigen::Index> R;
      std::vector<bool> used(static_cast<std::size_t>(n), false);
      for (Eigen::Index j = 0; j < k; ++j) {
        Eigen::Index piv = -1;
        for (Eigen::Index r = 0; r < n && piv < 0; ++r)
          if (!used[static_cast<std::size_t>(r)] && E(r, j) != 0) piv = r;
        if (piv < 0) break;
        used[static_cast<std::size_t>(piv)] = true;
        R.push_back(piv);
        for (Eigen::Index r = 0; r < n; ++r) {
          if (r == piv || E(r, j) == 0) continue;
          const Rational f = E(r, j) / E(piv, j);
          for (Eigen::Index jj = j; jj < k; ++jj) E(r, jj) -= f * E(piv, jj);
        }
      }
      if (static_cast<Eigen::Index>(R.size()) == k) {
        std::vector<Eigen::Index> Rc;
        for (Eigen::Index r = 0; r < n; ++r)
          if (!used[static_cast<std::size_t>(r)]) Rc.push_back(r);
        QMatrix GR(k, k), GRc(n - k, k);
        for (Eigen::Index i = 0; i < k; ++i) GR.row(i) = GS.row(R[static_cast<std::size_t>(i)]);
        for (Eigen::Index i = 0; i < n - k; ++i) GRc.row(i) = GS.row(Rc[static_cast<std::size_t>(i)]);
        const Rational D = abs(exact::determinant(GR));
        const QMatrix M = GRc * *exact::inverse(GR);  // (n−k)×k
        QMatrix W(V.rows(), n - k);
        for (Eigen::Index v = 0; v < V.rows(); ++v)
          for (Eigen::Index i = 0; i < n - k; ++i) {
            Rational s = V(v, Rc[static_cast<std::size_t>(i)]);
            for (Eigen::Index j = 0; j < k; ++j) s -= M(i, j) * V(v, R[static_cast<std::size_t>(j)]);
            W(v, i) = s;
          }
        total += Rational(mpz_class(1) << static_cast<unsigned long>(k)) * D * Polytope::from_vertices(W).volume();
        hulls += 1;
      }
    } while (next_subset(c, m));
  }
  return total;
}

struct Bounds {
  double lo = 0, hi = 0;
  std::optional<Rational> exact;
};

/// The formula for P ⊕ {Gλ}, all of G's columns.
Bounds formula(const Polytope& P, const QMatrix& G, const SumVolumeOptions& opt, double& subsets, double& hulls) {
  const int n = static_cast<int>(G.rows());
  const Eigen::Index m = G.cols();
  const QMatrix& V = P.vertices();
  const Eigen::Index p = V.rows();
  Rational exact_part = n >= 2 ? P.volume() : Rational(0);  // k = 0 (for n = 1 it is the width term)
  // k = 1 <= n − 2: by Cauchy's formula when P is full-dimensional, else by hulls.
  const bool cauchy = n >= 3 && P.is_full_dimensional();
  FacetWeights fw;
  if (cauchy) fw = facet_weights(P, hulls);
  exact_part += low_terms(G, V, cauchy ? 2 : 1, hulls);
  const double cauchy_work = cauchy ? static_cast<double>(m) * static_cast<double>(fw.A.rows()) : 0.0;
  const double work = binomial(static_cast<double>(m), n - 1) * static_cast<double>(std::max<Eigen::Index>(p, 1)) +
                      binomial(static_cast<double>(m), n) + cauchy_work;
  Bounds b;
  if (work <= opt.max_exact_work) {
    if (cauchy) {
      SumQ k1;
      cauchy_terms<Rational>(fw, G, [](const Rational& q) { return q; }, k1);
      exact_part += k1.s;
    }
    std::vector<Rational> Gq(static_cast<std::size_t>(n * m)), Vq(static_cast<std::size_t>(p * n));
    for (Eigen::Index j = 0; j < m; ++j)
      for (int i = 0; i < n; ++i) Gq[static_cast<std::size_t>(j * n + i)] = G(i, j);
    for (Eigen::Index v = 0; v < p; ++v)
      for (int i = 0; i < n; ++i) Vq[static_cast<std::size_t>(v * n + i)] = V(v, i);
    SumQ widths, dets;
    high_terms<Rational>(n, m, Gq, p, Vq, widths, dets, subsets);
    b.exact = exact_part + widths.s + dets.s;
    b.lo = rat_down(*b.exact);
    b.hi = rat_up(*b.exact);
    return b;
  }
  std::vector<Iv> Gi(static_cast<std::size_t>(n * m)), Vi(static_cast<std::size_t>(p * n));
  for (Eigen::Index j = 0; j < m; ++j)
    for (int i = 0; i < n; ++i) Gi[static_cast<std::size_t>(j * n + i)] = to_iv(G(i, j));
  for (Eigen::Index v = 0; v < p; ++v)
    for (int i = 0; i < n; ++i) Vi[static_cast<std::size_t>(v * n + i)] = to_iv(V(v, i));
  const auto finite = [](const std::vector<Iv>& xs) {
    return std::all_of(xs.begin(), xs.end(), [](const Iv& x) { return std::isfinite(x.lo) && std::isfinite(x.hi); });
  };
  if (!finite(Gi) || !finite(Vi)) {  // beyond the double range: only the exact part is known
    b.lo = std::max(0.0, rat_down(exact_part));
    b.hi = kInf;
    return b;
  }
  SumIv widths, dets;
  if (cauchy) cauchy_terms<Iv>(fw, G, [](const Rational& q) { return to_iv(q); }, widths);
  high_terms<Iv>(n, m, Gi, p, Vi, widths, dets, subsets);
  const long double lo = std::nextafter(std::nextafter(static_cast<long double>(rat_down(exact_part)) + widths.lo, -kInfL) + dets.lo, -kInfL);
  const long double hi = std::nextafter(std::nextafter(static_cast<long double>(rat_up(exact_part)) + widths.hi, kInfL) + dets.hi, kInfL);
  b.lo = std::isnan(static_cast<double>(lo)) ? 0.0 : std::max(0.0, dn(static_cast<double>(lo)));
  b.hi = std::isnan(static_cast<double>(hi)) ? kInf : up(static_cast<double>(hi));
  return b;
}

/// Whether the formula with m generators stays within the budget (p = P's vertex count).
bool fits(double m, int n, double p, const SumVolumeOptions& opt) {
  double hulls = 0;
  for (int k = 2; k <= n - 2; ++k) hulls += binomial(m, k);  // k = 1: Cauchy's formula, one hull per facet
  return hulls * p <= opt.max_hull_points && binomial(m, n - 1) * p + binomial(m, n) <= opt.max_work;
}

}  // namespace

double SumVolume::estimate() const { return exact ? to_double(*exact) : 0.5 * (lo + hi); }

double SumVolume::relative_width() const {
  if (exact) return 0;
  if (!std::isfinite(hi)) return kInf;
  return hi + lo > 0 ? (hi - lo) / (hi + lo) : 0;
}

std::string SumVolume::method() const {
  if (exact) return "exact";
  const char* r = rounded ? ", data rounded to doubles on the safe side" : "";
  if (!reduced())
    return fmt::format("interval arithmetic over all {} generators{}, relative half-width {:.1e}", generators, r, relative_width());
  return fmt::format("enclosure by reduction: the {} largest of {} generators kept, the rest enclosed by n each way{}; "
                     "relative half-width {:.1e}",
                     generators_kept, generators, r, relative_width());
}

namespace {

/// Bounds on vol(P ⊕ {Gλ}) for the G's the reduction forms. Exact data are used as they are;
/// data with long rationals in n >= 4 (whose exact projection hulls cost seconds each) are first
/// rounded to doubles, with the rounding kept on the safe side (the header's "Rounding"):
///   P_in = conv(p_v) ⊆ P, p_v the vertices pulled towards the centroid by 2^-40 and rounded,
///          each checked in P exactly; P ⊆ P_in ⊕ B(δ), δ_j = max_v |v_j − p_vj|;
///   G̃ = G rounded, e = Σ_i |g_i − g̃_i|: Z̃ ⊆ Z ⊕ B(e) and Z ⊆ Z̃ ⊕ B(e);
///   upper: vol(P ⊕ Z) <= vol(P_in ⊕ Z̃ ⊕ B(e + δ));
///   lower: vol(P ⊕ Z) >= vol(P_in ⊕ Z) >= vol(P_in ⊕ Z̃) − vol(P_in ⊕ Z̃ ⊕ B(2e)) + vol(P_in ⊕ Z̃ ⊕ B(e)),
///          because Δ(K) = vol(K ⊕ B) − vol(K) (a sum of mixed volumes) grows with K, and
///          P_in ⊕ Z ⊆ P_in ⊕ Z̃ ⊕ B(e), while vol(P_in ⊕ Z ⊕ B(e)) >= vol(P_in ⊕ Z̃).
class Evaluator {
 public:
  Evaluator(const Polytope& P, const QMatrix& G, const SumVolumeOptions& opt, double& subsets, double& hulls)
      : P_(P), opt_(opt), subsets_(subsets), hulls_(hulls) {
    const Eigen::Index n = P.dim();
    if (n < 4 || !P.is_full_dimensional() ||
        (max_bit_length(G) <= opt.round_bits && max_bit_length(P.vertices()) <= opt.round_bits))
      return;
    const QMatrix& V = P.vertices();
    QVector c = QVector::Zero(n);
    for (Eigen::Index v = 0; v < V.rows(); ++v) c += V.row(v).transpose();
    c /= Rational(V.rows());
    const FilteredRows F(P);
    for (int shift = 40; shift >= 8; shift -= 8) {
      const Rational keep = 1 - Rational(1, mpz_class(1) << shift);
      QMatrix W(V.rows(), n);
      bool inside = true;
      for (Eigen::Index v = 0; v < V.rows() && inside; ++v) {
        Eigen::VectorXd y(n);
        for (Eigen::Index j = 0; j < n; ++j) y(j) = to_double(Rational(c(j) + keep * (V(v, j) - c(j))));
        inside = filtered_contains(P, F, y).holds;
        for (Eigen::Index j = 0; j < n; ++j) W(v, j) = from_double(y(j));
      }
      if (!inside) continue;
      QVector delta = QVector::Zero(n);
      for (Eigen::Index v = 0; v < V.rows(); ++v)
        for (Eigen::Index j = 0; j < n; ++j) delta(j) = max_of(delta(j), Rational(abs(V(v, j) - W(v, j))));
      P_in_ = Polytope::from_vertices(W);
      delta_ = delta;
      rounded_ = true;
      return;
    }
  }

  /// Generators the bounds add beyond G's (for the budget).
  Eigen::Index extra() const { return rounded_ ? P_.dim() : 0; }
  bool rounded() const { return rounded_; }

  /// The formula itself (exact data only).
  Bounds both(const QMatrix& G) const { return formula(P_, G, opt_, subsets_, hulls_); }

  double lower(const QMatrix& G) const {
    if (!rounded_) return both(G).lo;
    const auto [Gt, e] = round(G);
    if (e.isZero()) return formula(P_in_, Gt, opt_, subsets_, hulls_).lo;
    const double a = formula(P_in_, Gt, opt_, subsets_, hulls_).lo;
    const double b = formula(P_in_, with_box(Gt, QVector(2 * e)), opt_, subsets_, hulls_).hi;
    const double d = formula(P_in_, with_box(Gt, e), opt_, subsets_, hulls_).lo;
    // a − b + d, rounded down (each step outwards).
    return std::max(0.0, dn(dn(a - b) + d));
  }

  double upper(const QMatrix& G) const {
    if (!rounded_) return both(G).hi;
    const auto [Gt, e] = round(G);
    return formula(P_in_, with_box(Gt, QVector(e + delta_)), opt_, subsets_, hulls_).hi;
  }

 private:
  static std::pair<QMatrix, QVector> round(const QMatrix& G) {
    QMatrix Gt(G.rows(), G.cols());
    QVector e = QVector::Zero(G.rows());
    for (Eigen::Index j = 0; j < G.cols(); ++j)
      for (Eigen::Index i = 0; i < G.rows(); ++i) {
        Gt(i, j) = from_double(to_double(G(i, j)));
        e(i) += abs(G(i, j) - Gt(i, j));
      }
    return {Gt, e};
  }
  static QMatrix with_box(const QMatrix& G, const QVector& r) {
    QMatrix out(G.rows(), G.cols() + G.rows());
    out.leftCols(G.cols()) = G;
    out.rightCols(G.rows()).setZero();
    for (Eigen::Index i = 0; i < G.rows(); ++i) out(i, G.cols() + i) = r(i);
    return out;
  }

  const Polytope& P_;
  const SumVolumeOptions& opt_;
  double& subsets_;
  double& hulls_;
  bool rounded_ = false;
  Polytope P_in_;
  QVector delta_;
};

}  // namespace

SumVolume sum_volume(const Polytope& P, const Zonotope& Z, const SumVolumeOptions& opt) {
  if (P.dim() != Z.dim()) throw std::invalid_argument("sum_volume: P and Z have different dimensions");
  if (!(opt.max_work >= 0) || !(opt.max_hull_points >= 0) || !(opt.max_exact_work >= 0) || opt.round_bits < 0)
    throw std::invalid_argument("sum_volume: the budgets must be non-negative numbers");
  SumVolume out;
  const int n = static_cast<int>(P.dim());
  if (P.is_empty() || n == 0) {
    out.exact = Rational(P.is_empty() ? 0 : 1);
    out.lo = out.hi = to_double(*out.exact);
    return out;
  }
  const Zonotope Zr = Z.reduced();
  const QMatrix& G = Zr.generators();
  const Eigen::Index m = G.cols();
  out.generators = m;
  const Evaluator ev(P, G, opt, out.subsets, out.hulls);
  out.rounded = ev.rounded();
  const auto p = static_cast<double>(P.num_vertices());
  const auto extra = static_cast<double>(ev.extra());
  if (fits(static_cast<double>(m) + extra, n, p, opt)) {
    out.generators_kept = m;
    if (!ev.rounded()) {
      const Bounds b = ev.both(G);
      out.lo = b.lo, out.hi = b.hi, out.exact = b.exact;
    } else {
      out.lo = ev.lower(G), out.hi = ev.upper(G);
    }
    return out;
  }
  // Reduction. Keep the m largest generators (by ∞-norm; any choice is sound, this one cuts
  // least) and replace the tail T = Σ_{i ∈ tail} [−g_i, g_i] by n generators h_j each way:
  //   inner: each tail generator joins the group j of the principal axis u_j (of Σ g gᵀ) it
  //          leans on most, h_j = Σ_{i ∈ group j} sign(u_jᵀg_i) g_i; Σ_j [−h_j, h_j] ⊆ T,
  //          since every g_i then enters with a coefficient of modulus <= 1;
  //   outer: for any invertible B, T ⊆ Σ_j [−r_j b_j, r_j b_j] with
  //          r_j = Σ_{i ∈ tail} |(B^{-1} g_i)_j|: B^{-1}T lies in the box [−r, r].
  std::vector<Eigen::Index> order(static_cast<std::size_t>(m));
  std::iota(order.begin(), order.end(), Eigen::Index{0});
  const Eigen::MatrixXd Gd = to_double(G);
  std::vector<double> size(static_cast<std::size_t>(m));
  for (Eigen::Index j = 0; j < m; ++j) size[static_cast<std::size_t>(j)] = Gd.col(j).cwiseAbs().maxCoeff();
  std::stable_sort(order.begin(), order.end(),
                   [&](Eigen::Index a, Eigen::Index b) { return size[static_cast<std::size_t>(a)] > size[static_cast<std::size_t>(b)]; });
  Eigen::Index keep = 0;
  while (keep < m && fits(static_cast<double>(keep + 1 + n) + extra, n, p, opt)) ++keep;
  out.generators_kept = keep;
  // Principal axes of the tail (double: only a choice, the sets below are exact).
  Eigen::MatrixXd S = Eigen::MatrixXd::Zero(n, n);
  for (Eigen::Index j = keep; j < m; ++j) S += Gd.col(order[static_cast<std::size_t>(j)]) * Gd.col(order[static_cast<std::size_t>(j)]).transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(S);
  QMatrix H = QMatrix::Zero(n, n);
  for (Eigen::Index j = keep; j < m; ++j) {
    const Eigen::Index i = order[static_cast<std::size_t>(j)];
    Eigen::Index best = 0;
    double best_v = -1, sign = 1;
    for (Eigen::Index a = 0; a < n; ++a) {
      const double v = eig.eigenvectors().col(a).dot(Gd.col(i));
      if (std::abs(v) > best_v) best_v = std::abs(v), best = a, sign = v < 0 ? -1 : 1;
    }
    H.col(best) += sign > 0 ? QVector(G.col(i)) : QVector(-G.col(i));
  }
  // Outer: the box in the coordinates of H (when invertible; otherwise of the principal axes,
  // rounded to multiples of 2^-16: any invertible matrix is sound) and the axis-aligned box
  // (Girard's); the smaller upper bound is kept.
  std::vector<QMatrix> bases;
  if (exact::inverse(H)) {
    bases.push_back(H);
  } else {
    QMatrix U(n, n);
    for (Eigen::Index i = 0; i < n; ++i)
      for (Eigen::Index j = 0; j < n; ++j) U(i, j) = Rational(static_cast<long>(std::lround(std::ldexp(eig.eigenvectors()(i, j), 16))), 65536L);
    if (exact::inverse(U)) bases.push_back(U);
  }
  bases.push_back(QMatrix::Identity(n, n));
  QMatrix Gin(n, keep + n);
  for (Eigen::Index j = 0; j < keep; ++j) Gin.col(j) = G.col(order[static_cast<std::size_t>(j)]);
  Gin.rightCols(n) = H;  // zero columns (empty groups) are harmless
  out.lo = ev.lower(Gin);
  out.hi = kInf;
  for (const QMatrix& B : bases) {
    const QMatrix Binv = *exact::inverse(B);
    QVector r = QVector::Zero(n);
    for (Eigen::Index j = keep; j < m; ++j) r += QVector((Binv * G.col(order[static_cast<std::size_t>(j)])).cwiseAbs());
    QMatrix Gout(n, keep + n);
    Gout.leftCols(keep) = Gin.leftCols(keep);
    for (Eigen::Index a = 0; a < n; ++a) Gout.col(keep + a) = r(a) * B.col(a);
    out.hi = std::min(out.hi, ev.upper(Gout));
  }
  return out;
}

}  // namespace tubecert
