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

/// The double prefilters (facet incidences, planar hulls) skip exact work only where a double
/// evaluation clears this relative margin: 1e-9 of the magnitude of the terms, about 10^5 to
/// 10^6 times the rounding error of those evaluations (see each use). Only speed depends on it.
constexpr double kPrefilterMargin = 1e-9;
/// The rounded path tries the pulls 2^-40, 2^-32, …, 2^-8 (of P's vertices towards their
/// centroid, of the inner generators towards 0) until the rounded data are proven inside.
constexpr int kFirstPullShift = 40, kLastPullShift = 8, kPullShiftStep = 8;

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
/// An overflow (inf − inf, 0 · inf) gives NaN: the interval becomes everything, never a NaN
/// that a later min or max could silently drop.
inline Iv widen_nan(Iv a) {
  if (std::isnan(a.lo)) a.lo = -kInf;
  if (std::isnan(a.hi)) a.hi = kInf;
  return a;
}
inline Iv operator+(Iv a, Iv b) { return widen_nan({dn(a.lo + b.lo), up(a.hi + b.hi)}); }
inline Iv operator-(Iv a, Iv b) { return widen_nan({dn(a.lo - b.hi), up(a.hi - b.lo)}); }
inline Iv operator-(Iv a) { return {-a.hi, -a.lo}; }
inline Iv operator*(Iv a, Iv b) {
  const double p1 = a.lo * b.lo, p2 = a.lo * b.hi, p3 = a.hi * b.lo, p4 = a.hi * b.hi;
  if (std::isnan(p1) || std::isnan(p2) || std::isnan(p3) || std::isnan(p4)) return {-kInf, kInf};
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
  const Eigen::MatrixXd Ad = to_double(P.A()), Vd = to_double(V);
  const Eigen::VectorXd bd = to_double(P.b());
  for (Eigen::Index f = 0; f < P.num_facets(); ++f) {
    Eigen::Index j = 0;
    for (Eigen::Index i = 1; i < n; ++i)
      if (abs(P.A()(f, i)) > abs(P.A()(f, j))) j = i;
    // The vertices on facet f: a double evaluation rules out those clearly off it (its error
    // is below 1e-15 of the scale used), the rest are checked exactly.
    std::vector<Eigen::Index> on;
    for (Eigen::Index v = 0; v < V.rows(); ++v) {
      const double slack = Ad.row(f).dot(Vd.row(v)) - bd(f);
      const double scale = Ad.row(f).cwiseAbs().dot(Vd.row(v).cwiseAbs()) + std::abs(bd(f));
      if (std::abs(slack) > kPrefilterMargin * scale) continue;
      if ((P.A().row(f) * V.row(v).transpose())(0) == P.b()(f)) on.push_back(v);
    }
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

std::vector<Eigen::Index> all_rows(Eigen::Index count) {
  std::vector<Eigen::Index> r(static_cast<std::size_t>(count));
  std::iota(r.begin(), r.end(), Eigen::Index{0});
  return r;
}

/// Rows of W (points of the plane, doubles within ε <= about 1e-15·magnitude of exact points,
/// |W| <= magnitude) that may be vertices of the exact hull: all but those strictly inside
/// every edge line of the double hull with a margin. For the edge a → b and the point v, the
/// double cross product (b − a) × (v − a) errs by at most about 5ε(|b − a| + |v − a|) from the
/// points' errors plus 2u|b − a||v − a| <= 8u·magnitude(|b − a| + |v − a|) from its own rounding;
/// the margin kPrefilterMargin·magnitude·(|b − a| + |v − a|) is a hundred thousand times that. (The double
/// hull is Andrew's monotone chain; its vertices are input points, so "inside it" with that
/// margin means inside the exact hull of the corresponding exact points.)
std::vector<Eigen::Index> planar_candidates(const Eigen::MatrixXd& W, double magnitude) {
  const Eigen::Index p = W.rows();
  if (p <= 8) return all_rows(p);
  std::vector<Eigen::Index> idx = all_rows(p);
  std::sort(idx.begin(), idx.end(), [&](Eigen::Index a, Eigen::Index b) {
    return W(a, 0) < W(b, 0) || (W(a, 0) == W(b, 0) && W(a, 1) < W(b, 1));
  });
  auto cross = [&](Eigen::Index o, Eigen::Index a, Eigen::Index b) {
    return (W(a, 0) - W(o, 0)) * (W(b, 1) - W(o, 1)) - (W(a, 1) - W(o, 1)) * (W(b, 0) - W(o, 0));
  };
  std::vector<Eigen::Index> h(static_cast<std::size_t>(2 * p));
  std::size_t k = 0;
  for (Eigen::Index i : idx) {
    while (k >= 2 && cross(h[k - 2], h[k - 1], i) <= 0) --k;
    h[k++] = i;
  }
  for (std::size_t t = idx.size() - 1, lower = k + 1; t-- > 0;) {
    const Eigen::Index i = idx[t];
    while (k >= lower && cross(h[k - 2], h[k - 1], i) <= 0) --k;
    h[k++] = i;
  }
  h.resize(k > 0 ? k - 1 : 0);
  if (h.size() < 3) return all_rows(p);
  if (!(magnitude > 0) || !std::isfinite(magnitude) || !W.allFinite()) return all_rows(p);
  const double margin = kPrefilterMargin * magnitude;
  std::vector<Eigen::Index> out;
  for (Eigen::Index v = 0; v < p; ++v) {
    bool deep = true;  // inside every edge line by more than the margin (counter-clockwise hull)
    for (std::size_t e = 0; e < h.size() && deep; ++e) {
      const Eigen::Index a = h[e], b = h[(e + 1) % h.size()];
      const double len = std::hypot(W(b, 0) - W(a, 0), W(b, 1) - W(a, 1));
      const double dist = std::hypot(W(v, 0) - W(a, 0), W(v, 1) - W(a, 1));
      deep = cross(a, b, v) > margin * (len + dist);
    }
    if (!deep) out.push_back(v);
  }
  return out;
}

Rational low_terms(const QMatrix& G, const QMatrix& V, Eigen::Index k_from, double& hulls) {
  const Eigen::Index n = G.rows(), m = G.cols();
  const Eigen::MatrixXd Vd = to_double(V);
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
        // The projected vertices; in the plane, those a double hull shows to lie well inside
        // (planar_candidates) are left out of the exact hull, which they cannot change.
        const Eigen::MatrixXd Md = to_double(M);
        Eigen::MatrixXd Wd(V.rows(), n - k);
        double magnitude = 0;  // of the terms: the doubles err by ~1e-15 of it
        for (Eigen::Index v = 0; v < V.rows(); ++v)
          for (Eigen::Index i = 0; i < n - k; ++i) {
            double s = Vd(v, Rc[static_cast<std::size_t>(i)]), a = std::abs(s);
            for (Eigen::Index j = 0; j < k; ++j) {
              s -= Md(i, j) * Vd(v, R[static_cast<std::size_t>(j)]);
              a += std::abs(Md(i, j) * Vd(v, R[static_cast<std::size_t>(j)]));
            }
            Wd(v, i) = s;
            magnitude = std::max(magnitude, a);
          }
        const std::vector<Eigen::Index> cand = n - k == 2 ? planar_candidates(Wd, magnitude) : all_rows(V.rows());
        QMatrix W(static_cast<Eigen::Index>(cand.size()), n - k);
        for (Eigen::Index r = 0; r < W.rows(); ++r)
          for (Eigen::Index i = 0; i < n - k; ++i) {
            const Eigen::Index v = cand[static_cast<std::size_t>(r)];
            Rational s = V(v, Rc[static_cast<std::size_t>(i)]);
            for (Eigen::Index j = 0; j < k; ++j) s -= M(i, j) * V(v, R[static_cast<std::size_t>(j)]);
            W(r, i) = s;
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

/// What the formula needs of P, computed once per P: its volume (k = 0) and, when Cauchy's
/// formula applies (n >= 3, P full-dimensional), the facet weights.
struct PData {
  const Polytope* P = nullptr;
  Rational volume;
  bool cauchy = false;
  FacetWeights fw;
};
PData make_pdata(const Polytope& P, double& hulls) {
  PData d;
  d.P = &P;
  d.volume = P.dim() >= 2 ? P.volume() : Rational(0);  // for n = 1 the k = 0 term is the width term
  d.cauchy = P.dim() >= 3 && P.is_full_dimensional();
  if (d.cauchy) d.fw = facet_weights(P, hulls);
  return d;
}

/// The formula for P ⊕ {Gλ}, all of G's columns.
Bounds formula(const PData& pd, const QMatrix& G, const SumVolumeOptions& opt, double& subsets, double& hulls) {
  const Polytope& P = *pd.P;
  const int n = static_cast<int>(G.rows());
  const Eigen::Index m = G.cols();
  const QMatrix& V = P.vertices();
  const Eigen::Index p = V.rows();
  Rational exact_part = pd.volume;
  // k = 1 <= n − 2: by Cauchy's formula when P is full-dimensional, else by hulls.
  const bool cauchy = pd.cauchy;
  const FacetWeights& fw = pd.fw;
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
  return fmt::format("enclosure by reduction: Z's {} generators replaced by at most {} inside Z and {} around it{}; "
                     "relative half-width {:.1e}",
                     generators, generators_kept + dim, generators_kept + dim, r, relative_width());
}

namespace {

Rational round_up_rational(const Rational& q) { return from_double(rat_up(q)); }

/// The generators by decreasing ∞-norm (any order is sound; this one cuts least).
std::vector<Eigen::Index> by_size(const Eigen::MatrixXd& Gd) {
  std::vector<Eigen::Index> order(static_cast<std::size_t>(Gd.cols()));
  std::iota(order.begin(), order.end(), Eigen::Index{0});
  std::vector<double> size(order.size());
  for (Eigen::Index j = 0; j < Gd.cols(); ++j) size[static_cast<std::size_t>(j)] = Gd.col(j).cwiseAbs().maxCoeff();
  std::stable_sort(order.begin(), order.end(),
                   [&](Eigen::Index a, Eigen::Index b) { return size[static_cast<std::size_t>(a)] > size[static_cast<std::size_t>(b)]; });
  return order;
}

/// The n generators h_j replacing the tail (columns `tail` of G) in the inner bound: each tail
/// generator joins the group of the principal axis u_j (of Σ g gᵀ) it leans on most, and
/// h_j = Σ_{i ∈ group j} sign(u_jᵀg_i) g_i. Also returns the principal axes.
std::pair<QMatrix, Eigen::MatrixXd> tail_groups(const QMatrix& G, const Eigen::MatrixXd& Gd, const std::vector<Eigen::Index>& tail) {
  const Eigen::Index n = G.rows();
  Eigen::MatrixXd S = Eigen::MatrixXd::Zero(n, n);
  for (Eigen::Index i : tail) S += Gd.col(i) * Gd.col(i).transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(S);
  QMatrix H = QMatrix::Zero(n, n);
  for (Eigen::Index i : tail) {
    Eigen::Index best = 0;
    double best_v = -1, sign = 1;
    for (Eigen::Index a = 0; a < n; ++a) {
      const double v = eig.eigenvectors().col(a).dot(Gd.col(i));
      if (std::abs(v) > best_v) best_v = std::abs(v), best = a, sign = v < 0 ? -1 : 1;
    }
    H.col(best) += sign > 0 ? QVector(G.col(i)) : QVector(-G.col(i));
  }
  return {H, eig.eigenvectors()};
}

/// Columns of G that are not zero.
QMatrix nonzero_columns(const QMatrix& G) {
  std::vector<Eigen::Index> keep;
  for (Eigen::Index j = 0; j < G.cols(); ++j)
    if (!G.col(j).isZero()) keep.push_back(j);
  QMatrix out(G.rows(), static_cast<Eigen::Index>(keep.size()));
  for (std::size_t j = 0; j < keep.size(); ++j) out.col(static_cast<Eigen::Index>(j)) = G.col(keep[j]);
  return out;
}

/// Bases B for the outer box of the tail: the candidates in `cands` that are invertible, then
/// the identity (Girard's axis-aligned box). With `to_double_grid`, each is first rounded to
/// doubles (any invertible matrix is sound; short entries keep the formula cheap).
std::vector<QMatrix> outer_bases(const std::vector<QMatrix>& cands, Eigen::Index n, bool to_double_grid) {
  std::vector<QMatrix> bases;
  for (const QMatrix& C : cands) {
    const QMatrix B = to_double_grid ? from_double(to_double(C)) : C;
    if (exact::inverse(B)) bases.push_back(B);
  }
  bases.push_back(QMatrix::Identity(n, n));
  return bases;
}

/// r = Σ_{i ∈ tail} |B^{-1} g_i| + |B^{-1}| extra: then T ⊕ B(extra) ⊆ Σ_j [−r_j b_j, r_j b_j].
QVector box_radii(const QMatrix& B, const QMatrix& G, const std::vector<Eigen::Index>& tail, const QVector& extra) {
  const QMatrix Binv = *exact::inverse(B);
  QVector r = QVector::Zero(B.rows());
  for (Eigen::Index i : tail) r += QVector((Binv * G.col(i)).cwiseAbs());
  if (!extra.isZero()) r += QVector(Binv.cwiseAbs() * extra);
  return r;
}

/// q groups of G's columns by direction, sign-blind (Lloyd's iterations on the unit sphere
/// modulo ±; double only chooses, the sets built from the groups are exact). Starts from the
/// q largest generators; returns each column's group and the groups' unit directions.
std::pair<std::vector<Eigen::Index>, Eigen::MatrixXd> cluster_directions(const Eigen::MatrixXd& Gd, Eigen::Index q) {
  const Eigen::Index n = Gd.rows(), m = Gd.cols();
  const std::vector<Eigen::Index> order = by_size(Gd);
  q = std::min(q, m);
  Eigen::MatrixXd C(n, q);
  for (Eigen::Index c = 0; c < q; ++c) C.col(c) = Gd.col(order[static_cast<std::size_t>(c)]).normalized();
  std::vector<Eigen::Index> group(static_cast<std::size_t>(m), -1);
  for (int iter = 0; iter < 30; ++iter) {
    bool changed = false;
    for (Eigen::Index i = 0; i < m; ++i) {
      Eigen::Index best = 0;
      double best_v = -1;
      for (Eigen::Index c = 0; c < q; ++c) {
        const double v = std::abs(C.col(c).dot(Gd.col(i)));
        if (v > best_v) best_v = v, best = c;
      }
      changed |= group[static_cast<std::size_t>(i)] != best;
      group[static_cast<std::size_t>(i)] = best;
    }
    if (!changed) break;
    Eigen::MatrixXd S = Eigen::MatrixXd::Zero(n, q);
    for (Eigen::Index i = 0; i < m; ++i) {
      const Eigen::Index c = group[static_cast<std::size_t>(i)];
      S.col(c) += C.col(c).dot(Gd.col(i)) < 0 ? Eigen::VectorXd(-Gd.col(i)) : Eigen::VectorXd(Gd.col(i));
    }
    for (Eigen::Index c = 0; c < q; ++c)
      if (S.col(c).norm() > 0) C.col(c) = S.col(c).normalized();
  }
  return {group, C};
}

/// The rounded path's data (n >= 4, long rationals): P_in ⊆ P with P ⊆ P_in ⊕ B(δ), the
/// vertices of P pulled towards their centroid by 2^-40 (or more) and rounded to doubles, each
/// checked in P exactly. std::nullopt when no pull keeps every rounded vertex in P.
std::optional<std::pair<Polytope, QVector>> round_polytope(const Polytope& P) {
  const Eigen::Index n = P.dim();
  const QMatrix& V = P.vertices();
  QVector c = QVector::Zero(n);
  for (Eigen::Index v = 0; v < V.rows(); ++v) c += V.row(v).transpose();
  c /= Rational(V.rows());
  const FilteredRows F(P);
  for (int shift = kFirstPullShift; shift >= kLastPullShift; shift -= kPullShiftStep) {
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
    return std::pair{Polytope::from_vertices(W), delta};
  }
  return std::nullopt;
}

/// Generators G̃ of doubles with Z(G̃) ⊆ Z(G): G̃ = round((1 − τ) G), accepted when the rounding
/// error box B(e'), e' = Σ_i |g̃_i − (1 − τ) g_i|, fits in τ M[−1, 1]^n for n independent
/// columns M of G (|M^{-1}| e' <= τ); then Z(G̃) ⊆ (1 − τ) Z ⊕ τ Z = Z. std::nullopt when G
/// has rank < n or no τ <= 2^-8 works.
std::optional<QMatrix> round_inside(const QMatrix& G) {
  const Eigen::Index n = G.rows();
  // n independent columns, greedily by size (double only chooses; the inverse below is exact).
  const Eigen::MatrixXd Gd = to_double(G);
  std::vector<Eigen::Index> basis;
  Eigen::MatrixXd Q(n, 0);
  for (Eigen::Index i : by_size(Gd)) {
    if (static_cast<Eigen::Index>(basis.size()) == n) break;
    Eigen::VectorXd r = Gd.col(i);
    if (Q.cols() > 0) r -= Q * (Q.transpose() * r);
    if (r.norm() <= 1e-9 * Gd.col(i).norm()) continue;  // nearly dependent: a choice only (M is inverted exactly)
    Q.conservativeResize(n, Q.cols() + 1);
    Q.col(Q.cols() - 1) = r.normalized();
    basis.push_back(i);
  }
  if (static_cast<Eigen::Index>(basis.size()) < n) return std::nullopt;
  QMatrix M(n, n);
  for (Eigen::Index j = 0; j < n; ++j) M.col(j) = G.col(basis[static_cast<std::size_t>(j)]);
  const std::optional<QMatrix> Minv = exact::inverse(M);
  if (!Minv) return std::nullopt;
  const QMatrix absMinv = Minv->cwiseAbs();
  for (int shift = kFirstPullShift; shift >= kLastPullShift; shift -= kPullShiftStep) {
    const Rational tau(1, mpz_class(1) << shift);
    QMatrix Gt(n, G.cols());
    QVector e = QVector::Zero(n);
    for (Eigen::Index j = 0; j < G.cols(); ++j)
      for (Eigen::Index i = 0; i < n; ++i) {
        const Rational target = (1 - tau) * G(i, j);
        Gt(i, j) = from_double(to_double(target));
        e(i) += abs(Gt(i, j) - target);
      }
    const QVector need = absMinv * e;
    if ((need.array() <= tau).all()) return Gt;
  }
  return std::nullopt;
}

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
  out.dim = n;
  const auto p = static_cast<double>(P.num_vertices());

  // Long rationals in n >= 4 (header, "Rounding"): P and/or G rounded on the safe side.
  const bool long_P = n >= 4 && P.is_full_dimensional() && max_bit_length(P.vertices()) > opt.round_bits;
  const bool long_G = n >= 4 && max_bit_length(G) > opt.round_bits;
  std::optional<std::pair<Polytope, QVector>> P_round;
  if (long_P) P_round = round_polytope(P);
  const bool rounded = P_round.has_value() || long_G;
  out.rounded = rounded;
  const Polytope& P_used = P_round ? P_round->first : P;
  const QVector delta = P_round ? P_round->second : QVector(QVector::Zero(n));
  const PData pd = make_pdata(P_used, out.hulls);

  if (!rounded && fits(static_cast<double>(m), n, p, opt)) {
    out.generators_kept = m;
    const Bounds b = formula(pd, G, opt, out.subsets, out.hulls);
    out.lo = b.lo, out.hi = b.hi, out.exact = b.exact;
    return out;
  }

  // Reduction (and the rounded path, whose tail may be empty). Keep the largest generators and
  // replace the tail T = Σ_{i ∈ tail} [−g_i, g_i] by n generators each way:
  //   inner: the grouped sums h_j of tail_groups: Σ_j [−h_j, h_j] ⊆ T, since every g_i then
  //          enters with a coefficient of modulus <= 1;
  //   outer: for any invertible B, T ⊆ Σ_j [−r_j b_j, r_j b_j], r_j = Σ_{i ∈ tail} |(B^{-1} g_i)_j|
  //          (B^{-1}T lies in the box [−r, r]); the smallest upper bound over the bases is kept.
  // Rounded: the inner generators are replaced by round_inside's (a subset of their zonotope);
  // the outer's kept generators are rounded to doubles, and their rounding error and P's δ are
  // boxes B(e + δ) folded into r (T ⊕ B(e + δ) ⊆ Σ_j [−r_j b_j, r_j b_j] with r += |B^{-1}|(e + δ)),
  // the r_j rounded up.
  const Eigen::MatrixXd Gd = to_double(G);
  const std::vector<Eigen::Index> order = by_size(Gd);
  Eigen::Index keep = 0;
  while (keep < m && fits(static_cast<double>(keep + 1 + n), n, p, opt)) ++keep;
  out.generators_kept = keep;
  const std::vector<Eigen::Index> kept(order.begin(), order.begin() + keep), tail(order.begin() + keep, order.end());
  QMatrix Gkeep(n, keep);
  for (Eigen::Index j = 0; j < keep; ++j) Gkeep.col(j) = G.col(kept[static_cast<std::size_t>(j)]);
  QMatrix H = QMatrix::Zero(n, n);
  Eigen::MatrixXd axes = Eigen::MatrixXd::Identity(n, n);
  if (!tail.empty()) std::tie(H, axes) = tail_groups(G, Gd, tail);

  // Inner. (A lower bound from generators whose zonotope lies in Z.)
  const auto inner_bound = [&](const QMatrix& Gi) {
    if (!rounded) return formula(pd, Gi, opt, out.subsets, out.hulls).lo;
    const std::optional<QMatrix> Gr = round_inside(Gi);
    return Gr ? formula(pd, *Gr, opt, out.subsets, out.hulls).lo : std::max(0.0, rat_down(pd.volume));
  };
  QMatrix Gin(n, keep + n);
  Gin << Gkeep, H;
  out.lo = inner_bound(nonzero_columns(Gin));

  // Outer.
  QMatrix Gkeep_out = Gkeep;
  QVector extra = delta;
  if (rounded) {
    for (Eigen::Index j = 0; j < keep; ++j)
      for (Eigen::Index i = 0; i < n; ++i) {
        const Rational g = from_double(to_double(Gkeep(i, j)));
        extra(i) += abs(Gkeep(i, j) - g);
        Gkeep_out(i, j) = g;
      }
  }
  std::vector<QMatrix> cands;
  if (!tail.empty()) {
    cands.push_back(H);
    QMatrix U(n, n);
    for (Eigen::Index i = 0; i < n; ++i)
      for (Eigen::Index j = 0; j < n; ++j) U(i, j) = Rational(static_cast<long>(std::lround(std::ldexp(axes(i, j), 16))), 65536L);
    cands.push_back(U);
  }
  out.hi = kInf;
  for (const QMatrix& B : outer_bases(cands, n, rounded)) {
    QVector r = box_radii(B, G, tail, extra);
    if (r.isZero()) {
      out.hi = std::min(out.hi, formula(pd, Gkeep_out, opt, out.subsets, out.hulls).hi);
      continue;
    }
    if (rounded)
      for (Eigen::Index a = 0; a < n; ++a) r(a) = round_up_rational(r(a));
    QMatrix Gout(n, keep + n);
    Gout.leftCols(keep) = Gkeep_out;
    for (Eigen::Index a = 0; a < n; ++a) Gout.col(keep + a) = r(a) * B.col(a);
    out.hi = std::min(out.hi, formula(pd, nonzero_columns(Gout), opt, out.subsets, out.hulls).hi);
  }

  // A second inner bound, by clustering all generators by direction (better when no few
  // generators dominate, e.g. a slow A_K: hundreds of comparable ones): q groups,
  // h_c = Σ_{i ∈ c} ±g_i with the signs along the group's direction, ⊆ Z as above. (The same
  // clusters for the outer bound, each g_i = β_i d_c + ρ_i with the residuals ρ_i boxed, never
  // beat the boxed tail on the examples and were dropped.)
  if (m > n) {
    const Eigen::Index q_in = std::min<Eigen::Index>(m, keep + n);
    const auto [group, C] = cluster_directions(Gd, q_in);
    QMatrix Hc = QMatrix::Zero(n, q_in);
    for (Eigen::Index i = 0; i < m; ++i) {
      const Eigen::Index c = group[static_cast<std::size_t>(i)];
      if (C.col(c).dot(Gd.col(i)) < 0) {
        Hc.col(c) -= G.col(i);
      } else {
        Hc.col(c) += G.col(i);
      }
    }
    out.lo = std::max(out.lo, inner_bound(nonzero_columns(Hc)));
  }
  return out;
}

}  // namespace tubecert
