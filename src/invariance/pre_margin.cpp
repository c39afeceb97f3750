// The one-input margin LP of K ⊆ Pre(S) by its closed form, proven exactly (pre_margin.h).
#include "invariance/pre_margin.h"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <vector>

#include "tubecert/exact/linear_algebra.h"
#include "tubecert/geometry/filtered_rows.h"

namespace tubecert::invariance_detail {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
// Rows whose floating-point slack at the floating-point peak is within this fraction of the
// problem's scale are taken as (possibly) active and handled exactly. The choice affects
// speed only: a wrong guess makes a proof fail and the caller solve the LP.
constexpr double kActiveFraction = 1e-9;
// More (possibly) active rows than this: a very degenerate vertex, left to the LP.
constexpr std::size_t kMaxActive = 24;
constexpr int kMaxPeakSteps = 200;

// A radius for the exact x given its nearest double x̃: |x − x̃| <= u|x̃| in the normal range
// and <= 2⁻¹⁰⁷⁴ below it; 2u|x̃| + 2⁻¹⁰²² covers both with room (as TightRows in
// certificates.cpp and geometry/filtered_rows.h use it).
double radius_of(double xd) { return 2 * kUnitRoundoff * std::abs(xd) + kUnderflowFloor; }

}  // namespace

OneInputPreMargin::OneInputPreMargin(const QMatrix& alpha, const QVector& a, const QVector& beta)
    : alpha_(exact::canonical(alpha)), a_(exact::canonical(a)), beta_(exact::canonical(beta)) {
  if (a.size() != alpha.rows() || beta.size() != alpha.rows())
    throw std::invalid_argument("OneInputPreMargin: alpha, a and beta must have one row per constraint");
  const Eigen::Index R = a_.size();
  sign_.resize(R);
  for (Eigen::Index k = 0; k < R; ++k) sign_(k) = sgn(a_(k));
  alpha_d_ = to_double(alpha_);
  abs_alpha_d_ = alpha_d_.cwiseAbs();
  a_d_ = to_double(a_);
  beta_d_ = to_double(beta_);
  float_ok_ = alpha_d_.allFinite() && a_d_.allFinite() && beta_d_.allFinite();
  // The floating-point search below classifies rows by the sign of ã_k; a nonzero a_k whose
  // double underflowed to 0 would be misclassified there (harmless, the proof uses the exact
  // sign), but keep the classification consistent anyway.
  for (Eigen::Index k = 0; k < R; ++k)
    if ((a_d_(k) > 0) != (sign_(k) > 0) || (a_d_(k) < 0) != (sign_(k) < 0)) float_ok_ = false;
}

Rational OneInputPreMargin::exact_r(Eigen::Index k, const QVector& v) const {
  Rational s = beta_(k);
  for (Eigen::Index j = 0; j < v.size(); ++j)
    if (sgn(alpha_(k, j)) != 0) s -= alpha_(k, j) * v(j);
  return s;
}

struct OneInputPreMargin::FloatRows {
  Eigen::VectorXd vd, rv;                 // ṽ and the radii of v around it
  Eigen::VectorXd rd, abs_part, rad_part; // r̃_k; Σ|β̃_k| + |α̃_k|ᵀ|ṽ| and |α̃_k|ᵀ r_v, for the error bounds
};

// ---- the point and the right-hand sides in floating point -----------------------------------
bool OneInputPreMargin::float_rows(const QVector& v, FloatRows& f) const {
  const Eigen::Index R = rows(), n = alpha_.cols();
  f.vd.resize(n);
  f.rv.resize(n);
  for (Eigen::Index j = 0; j < n; ++j) {
    f.vd(j) = to_double(v(j));
    if (!std::isfinite(f.vd(j))) return false;
    f.rv(j) = radius_of(f.vd(j));
  }
  // r̃_k = fl(β̃_k − Σ_j α̃_kj ṽ_j), summed left to right (the order the bounds below assume).
  f.rd.resize(R);
  f.abs_part.resize(R);
  f.rad_part.resize(R);
  for (Eigen::Index k = 0; k < R; ++k) {
    double s = beta_d_(k), S = std::abs(beta_d_(k)), T = 0;
    for (Eigen::Index j = 0; j < n; ++j) {
      s -= alpha_d_(k, j) * f.vd(j);
      S += abs_alpha_d_(k, j) * std::abs(f.vd(j));
      T += abs_alpha_d_(k, j) * f.rv(j);
    }
    f.rd(k) = s;
    f.abs_part(k) = S;
    f.rad_part(k) = T;
  }
  return f.rd.allFinite() && f.abs_part.allFinite() && f.rad_part.allFinite();
}

// ---- the peak of φ̃(u) = min_k (r̃_k − ã_k u), in floating point --------------------------------
// φ̃₊ (rows with ã > 0) decreases and φ̃₋ (ã < 0) increases strictly, so h = φ̃₊ − φ̃₋ has a
// single sign change, at the peak of min(φ̃₊, φ̃₋); rows with ã = 0 cap it by z̃.
std::optional<OneInputPreMargin::FloatPeak> OneInputPreMargin::float_peak(const FloatRows& f) const {
  const Eigen::Index R = rows();
  const Eigen::VectorXd& rd = f.rd;
  double zmin = kInf;
  bool has_pos = false, has_neg = false;
  for (Eigen::Index k = 0; k < R; ++k) {
    if (a_d_(k) == 0) zmin = std::min(zmin, rd(k));
    has_pos = has_pos || a_d_(k) > 0;
    has_neg = has_neg || a_d_(k) < 0;
  }
  if (!has_pos || !has_neg) return std::nullopt;  // not for a bounded U; the LP decides
  struct Probe {
    double h = 0, value = 0;
    Eigen::Index i = -1, j = -1;  // the active rows of φ̃₊ and φ̃₋
  };
  auto probe = [&](double u) {
    double fp = kInf, fm = kInf;
    Probe p;
    for (Eigen::Index k = 0; k < R; ++k) {
      const double a = a_d_(k);
      if (a == 0) continue;
      const double val = rd(k) - a * u;
      if (a > 0 && val < fp) {
        fp = val;
        p.i = k;
      } else if (a < 0 && val < fm) {
        fm = val;
        p.j = k;
      }
    }
    p.h = fp - fm;
    p.value = std::min(fp, fm);
    return p;
  };
  double lo = -1, hi = 1;
  Probe plo = probe(lo), phi = probe(hi);
  for (double step = 2; plo.h < 0; step *= 2) {  // the sign change lies left of lo
    hi = lo;
    phi = plo;
    lo -= step;
    if (!std::isfinite(lo)) return std::nullopt;
    plo = probe(lo);
  }
  for (double step = 2; phi.h > 0; step *= 2) {
    lo = hi;
    plo = phi;
    hi += step;
    if (!std::isfinite(hi)) return std::nullopt;
    phi = probe(hi);
  }
  if (!std::isfinite(plo.h) || !std::isfinite(phi.h)) return std::nullopt;
  double best_u = plo.value >= phi.value ? lo : hi;
  double best_value = std::max(plo.value, phi.value);
  // Safeguarded Newton steps: the crossing of the two rows active at the last probe (exact at
  // the peak once they are the peak's rows), bisection when that leaves the bracket or every
  // fourth step so that the bracket surely shrinks.
  Probe last = plo.value >= phi.value ? plo : phi;
  for (int step = 0; step < kMaxPeakSteps && last.h != 0; ++step) {
    double u = lo + (hi - lo) / 2;
    if (step % 4 != 3) {
      const double q = (rd(last.i) - rd(last.j)) / (a_d_(last.i) - a_d_(last.j));
      if (q > lo && q < hi) u = q;
    }
    if (!(u > lo && u < hi)) break;  // the bracket holds no double strictly inside
    last = probe(u);
    if (!std::isfinite(last.h)) return std::nullopt;
    if (last.value > best_value) {
      best_value = last.value;
      best_u = u;
    }
    if (last.h > 0) lo = u;
    else if (last.h < 0) hi = u;
  }
  return FloatPeak{best_u, std::min(best_value, zmin)};
}

// ---- a proven lower bound: t* >= min_k (r_k − a_k ũ) ---------------------------------------------
// s_k = fl(r̃_k − ã_k ũ) evaluates b̃ − ãᵀỹ for the row [α̃_k, ã_k] at ỹ = (ṽ, ũ) (ũ exact,
// radius 0) by recursive summation; E_k is the bound of geometry/filtered_rows.h for
// dimension d = n + 1: c·(|b̃| + |ã|ᵀ|ỹ|) + (1 + c)·|α̃_k|ᵀ r_v + (d + 1)·2⁻¹⁰²², c = 2(d + 4)u.
bool OneInputPreMargin::proves_at_least(const FloatRows& f, double ut, const Rational& threshold) const {
  const Eigen::Index R = rows(), n = alpha_.cols();
  const double md = to_double(threshold);
  const double d = static_cast<double>(n + 1);
  const double c = 2.0 * (d + 4) * kUnitRoundoff;
  if (!std::isfinite(md)) return false;
  const double mup = std::nextafter(md, kInf);  // >= threshold (md is the nearest double)
  for (Eigen::Index k = 0; k < R; ++k) {
    const double s = f.rd(k) - a_d_(k) * ut;
    const double e = c * (f.abs_part(k) + std::abs(a_d_(k)) * std::abs(ut)) + (1 + c) * f.rad_part(k) +
                     (d + 1) * kUnderflowFloor;
    // s − e > mup as doubles implies the real s − e > mup (rounding is monotone), and
    // mup > threshold: so the slack exceeds the threshold.
    if (!(std::isfinite(s) && std::isfinite(e) && s - e > mup)) return false;
  }
  return true;
}

// ---- the exact value: a dual bound from the (possibly) active rows, then a primal point ----------
std::optional<Rational> OneInputPreMargin::exact_peak(const QVector& v, const FloatRows& f, const FloatPeak& peak) const {
  const Eigen::Index R = rows(), n = alpha_.cols();
  const Eigen::VectorXd& rd = f.rd;
  const double ut = peak.u, tt = peak.t;
  double scale = 1;
  for (Eigen::Index k = 0; k < R; ++k) scale = std::max(scale, 1 + std::abs(rd(k)) + std::abs(a_d_(k) * ut));
  const double tau = kActiveFraction * scale;
  std::vector<Eigen::Index> active;
  for (Eigen::Index k = 0; k < R; ++k)
    if (rd(k) - a_d_(k) * ut - tt <= tau) {
      active.push_back(k);
      if (active.size() > kMaxActive) return std::nullopt;
    }
  std::vector<Rational> r_active(active.size());
  for (std::size_t q = 0; q < active.size(); ++q) r_active[q] = exact_r(active[q], v);

  // t_c = the least of the bounds r_k (a_k = 0) and t_ij (a_i > 0 > a_j) over the active rows;
  // each is an upper bound on t* (weak duality), so t_c >= t*. A pair wins ties (its crossing
  // is the primal point).
  bool have = false, by_pair = false;
  Rational tc, uc;
  for (std::size_t q = 0; q < active.size(); ++q)
    if (sign_(active[q]) == 0 && (!have || r_active[q] < tc)) {
      tc = r_active[q];
      have = true;
    }
  for (std::size_t p = 0; p < active.size(); ++p) {
    if (sign_(active[p]) <= 0) continue;
    const Rational& ai = a_(active[p]);
    for (std::size_t q = 0; q < active.size(); ++q) {
      if (sign_(active[q]) >= 0) continue;
      const Rational& aj = a_(active[q]);
      const Rational den = ai - aj;  // > 0
      Rational t = (ai * r_active[q] - aj * r_active[p]) / den;
      if (!have || t < tc || (t == tc && !by_pair)) {
        tc = std::move(t);
        uc = (r_active[p] - r_active[q]) / den;
        have = by_pair = true;
      }
    }
  }
  if (!have) return std::nullopt;
  if (!by_pair) uc = Rational(ut);  // a zero row binds: φ >= t_c on the plateau around ũ

  // Primal feasibility of (u_c, t_c): r_k − a_k u_c − t_c >= 0 for every row, so t* >= t_c.
  // Active rows exactly; the others by the bound of geometry/filtered_rows.h for the row
  // [α̃_k, ã_k, 1] at ỹ = (ṽ, ũ_c, t̃_c) with radii (r_v, r(ũ_c), r(t̃_c)), d = n + 2, and exactly
  // where that bound does not separate the slack from 0.
  const double ud = to_double(uc), td = to_double(tc);
  if (!std::isfinite(ud) || !std::isfinite(td)) return std::nullopt;
  const double ru = radius_of(ud), rt = radius_of(td);
  const double d = static_cast<double>(n + 2);
  const double c = 2.0 * (d + 4) * kUnitRoundoff;
  std::vector<char> is_active(static_cast<std::size_t>(R), 0);
  for (std::size_t q = 0; q < active.size(); ++q) {
    is_active[static_cast<std::size_t>(active[q])] = 1;
    if (r_active[q] - a_(active[q]) * uc - tc < 0) return std::nullopt;
  }
  for (Eigen::Index k = 0; k < R; ++k) {
    if (is_active[static_cast<std::size_t>(k)]) continue;
    const double s = rd(k) - a_d_(k) * ud - td;
    const double e = c * (f.abs_part(k) + std::abs(a_d_(k)) * std::abs(ud) + std::abs(td)) +
                     (1 + c) * (f.rad_part(k) + std::abs(a_d_(k)) * ru + rt) + (d + 1) * kUnderflowFloor;
    if (std::isfinite(s) && std::isfinite(e) && s >= e) continue;  // compared exactly
    if (exact_r(k, v) - a_(k) * uc - tc < 0) return std::nullopt;
  }
  return tc;
}

OneInputPreMargin::Result OneInputPreMargin::evaluate(const QVector& v, const Rational& threshold) const {
  if (v.size() != alpha_.cols()) throw std::invalid_argument("OneInputPreMargin::evaluate: the point has the wrong dimension");
  Result r;  // Undecided
  if (!float_ok_ || rows() == 0) return r;
  FloatRows f;
  if (!float_rows(v, f)) return r;
  const std::optional<FloatPeak> peak = float_peak(f);
  if (!peak) return r;
  if (proves_at_least(f, peak->u, threshold)) {
    r.kind = Result::Kind::AtLeast;
    return r;
  }
  if (std::optional<Rational> t = exact_peak(v, f, *peak)) {
    r.kind = Result::Kind::Exact;
    r.value = std::move(*t);
  }
  return r;
}

}  // namespace tubecert::invariance_detail
