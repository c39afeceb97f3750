// Certified ℓ1 norms and free-response peaks (include/tubecert/lti/l1_norm.h, docs/lti.md).
#include "tubecert/lti/l1_norm.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <iomanip>
#include <limits>
#include <optional>
#include <sstream>

#include "lti/rounding.h"
#include "tubecert/geometry/rational.h"
#include "tubecert/lti/contraction.h"

namespace tubecert::lti {
namespace {

using LD = long double;
using MatrixL = Eigen::Matrix<LD, Eigen::Dynamic, Eigen::Dynamic>;
using VectorL = Eigen::Matrix<LD, Eigen::Dynamic, 1>;
using detail::gamma;
using detail::round_down;
using detail::round_up;
constexpr LD kUL = detail::unit_roundoff<LD>();

// Relative enlargement of the final bounds, covering the rounding of the few dozen long-double
// operations that combine partial sums, error bounds and tail bounds into upper/lower.
LD bound_slack() { return gamma<LD>(64); }

std::string fmt(double x, int digits = 6) {
  std::ostringstream s;
  s << std::setprecision(digits) << x;
  return s.str();
}

// ---- exact finite impulse responses -------------------------------------------------------

// Nilpotency index ν (A^ν = 0, ν <= n) proven in exact rational arithmetic, or nullopt when A
// is not nilpotent or n exceeds the limit. A floating-point pre-check skips the exact work for
// matrices whose computed A^n is not consistent with zero: |fl(A^n) − A^n| <= γ_{(n−1)n}|A|^n.
std::optional<int> exact_nilpotency_index(const Eigen::MatrixXd& A, int max_states) {
  const Eigen::Index n = A.rows();
  if (n == 0) return 0;
  if (n > max_states) return std::nullopt;
  // Necessary conditions, exact and cheap: tr(A) = 0 and tr(A²) = Σ_ij A_ij A_ji = 0.
  Rational tr(0), tr2(0);
  for (Eigen::Index i = 0; i < n; ++i) tr += from_double(A(i, i));
  if (tr != 0) return std::nullopt;
  for (Eigen::Index i = 0; i < n; ++i)
    for (Eigen::Index j = 0; j < n; ++j)
      if (A(i, j) != 0.0 && A(j, i) != 0.0) tr2 += from_double(A(i, j)) * from_double(A(j, i));
  if (tr2 != 0) return std::nullopt;
  Eigen::MatrixXd Pw = A, Pabs = A.cwiseAbs();
  for (Eigen::Index k = 1; k < n; ++k) {
    Pw = A * Pw;
    Pabs = A.cwiseAbs() * Pabs;
  }
  const double g = gamma<double>(static_cast<double>(n * n) + 1.0);
  if ((Pw.cwiseAbs().array() > 2.0 * g * Pabs.array()).any()) return std::nullopt;
  const QMatrix Aq = from_double(A);
  QMatrix Pq = Aq;
  for (Eigen::Index k = 1; k <= n; ++k) {
    bool zero = true;
    for (Eigen::Index i = 0; i < Pq.size() && zero; ++i) zero = (Pq.data()[i] == 0);
    if (zero) return static_cast<int>(k);
    if (k == n) break;
    Pq = Aq * Pq;
  }
  return std::nullopt;
}

// Rational value -> proven double interval [lo, hi] around it.
void rational_interval(const Rational& q, double& lo, double& hi) {
  const double d = to_double(q);
  const Rational dq = from_double(d);
  lo = dq <= q ? d : std::nextafter(d, -INFINITY);
  hi = dq >= q ? d : std::nextafter(d, INFINITY);
}

L1NormResult exact_fir(const StateSpace& g, int nu) {
  const Eigen::Index p = g.outputs(), m = g.inputs();
  const QMatrix Aq = from_double(g.A), Cq = from_double(g.C);
  std::vector<Rational> rows(static_cast<std::size_t>(p), Rational(0));
  const QMatrix Dq = from_double(g.D);
  for (Eigen::Index i = 0; i < p; ++i)
    for (Eigen::Index j = 0; j < m; ++j) rows[static_cast<std::size_t>(i)] += abs(Dq(i, j));
  QMatrix X = from_double(g.B);  // A^k B
  for (int k = 0; k < nu; ++k) {
    const QMatrix T = Cq * X;
    for (Eigen::Index i = 0; i < p; ++i)
      for (Eigen::Index j = 0; j < m; ++j) rows[static_cast<std::size_t>(i)] += abs(T(i, j));
    if (k + 1 < nu) X = Aq * X;
  }
  L1NormResult res;
  res.exact = true;
  res.terms = nu + 1;
  Rational best(0);
  for (Eigen::Index i = 0; i < p; ++i) {
    double lo, hi;
    rational_interval(rows[static_cast<std::size_t>(i)], lo, hi);
    res.row_norms.push_back(hi);
    res.row_lower.push_back(lo);
    if (rows[static_cast<std::size_t>(i)] > best) best = rows[static_cast<std::size_t>(i)];
  }
  rational_interval(best, res.lower, res.value);
  res.error_bound = round_up(static_cast<LD>(res.value) - static_cast<LD>(res.lower));
  if (res.error_bound > 0) res.error_bound = std::nextafter(res.error_bound, INFINITY);
  res.tail_bound = g.states() == 0
                       ? std::string("static gain: Σ|D_ij| summed exactly in rationals")
                       : "A is nilpotent (A^" + std::to_string(nu) +
                             " = 0 verified in exact rational arithmetic): finite impulse "
                             "response of " + std::to_string(nu + 1) +
                             " taps summed exactly in rationals; no tail";
  return res;
}

// ---- the contraction certificate used for a given (B, C) ----------------------------------

struct Chosen {
  ContractionCertificate cert;
  std::vector<double> dual;  // ‖c_i‖_{P⁻¹} upper bounds
  double predicted = 0;      // predicted taps
};

// Tries the plain Lyapunov certificate and several scaled ones (radius between the spectral
// radius and 1) and keeps the one whose geometric tail bound predicts the fewest taps.
std::optional<Chosen> choose_certificate(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B,
                                         const Eigen::MatrixXd& C, double radius, double target,
                                         double slack, std::string* failure = nullptr) {
  std::vector<double> radii{1.0};
  for (double f : {0.5, 0.2, 0.05, 0.01}) {
    const double r = radius + f * (1.0 - radius);
    if (r > radius && r < 1.0) radii.push_back(r);
  }
  std::optional<Chosen> best;
  for (double r : radii) {
    std::optional<ContractionCertificate> cert;
    try {
      cert = certify_contraction(A, r, ContractionOptions{slack});
    } catch (const std::runtime_error& e) {  // the Lyapunov solve failed (lti::dlyap): none at r
      if (failure && failure->empty()) *failure = e.what();
      continue;
    }
    if (!cert) continue;
    Chosen c{*cert, {}, 0};
    double bsum = 0;
    for (Eigen::Index j = 0; j < B.cols(); ++j) bsum += p_norm_upper(*cert, B.col(j));
    double worst = 0;
    for (Eigen::Index i = 0; i < C.rows(); ++i) {
      c.dual.push_back(dual_norm_upper(*cert, C.row(i).transpose()));
      worst = std::max(worst, c.dual.back() * bsum);
    }
    const double rho = cert->rho;
    const double need = target * (1.0 - rho) / 4.0;
    c.predicted = (worst <= need || rho == 0) ? 1.0 : std::log(need / worst) / std::log(rho);
    if (!std::isfinite(c.predicted)) continue;
    if (!best || c.predicted < best->predicted) best = std::move(c);
  }
  return best;
}

std::string describe(const ContractionCertificate& c) {
  std::string s = "‖A^k x‖_P <= rho^k ‖x‖_P with rho = " + fmt(c.rho, 10) +
                  ", proven by Cholesky of rho²P − AᵀPA and of P with rounding margins; P from the "
                  "Lyapunov equation P = (A/r)ᵀP(A/r) + I, r = " + fmt(c.lyapunov_radius, 10);
  return s;
}

void check_schur(const Eigen::MatrixXd& A, const char* who) {
  const double r = spectral_radius(A);
  if (!(r < 1.0)) {
    std::ostringstream s;
    s << who << ": A is not Schur stable (spectral radius " << std::setprecision(17) << r
      << " >= 1); the norm is infinite or undefined";
    throw UnstableError(s.str());
  }
}

// The long-double propagation x̂_{k+1} = fl(A x̂_k) and the certified P-norm of its iterates.
struct Propagation {
  MatrixL a, a_abs, p;
  LD gn;             // γ_n for dot products of length n (one guard term)
  LD one_minus_rho;  // proven lower bound on 1 − ρ
  double p_abs_frobenius;
  LD gnorm, g2n;
  Propagation(const Eigen::MatrixXd& A, const ContractionCertificate& cert)
      : a(A.cast<LD>()), a_abs(A.cwiseAbs().cast<LD>()), p(cert.P.cast<LD>()) {
    const auto n = static_cast<LD>(A.rows());
    gn = gamma<LD>(n + 1);
    gnorm = gamma<LD>(n + 2);
    g2n = gamma<LD>(2 * n + 1);
    one_minus_rho = (1.0L - static_cast<LD>(cert.rho)) * (1.0L - 2 * kUL);
    p_abs_frobenius = cert.p_abs_frobenius;
  }
  // Proven upper bound on ‖x‖_P: |fl(xᵀPx) − xᵀPx| <= γ_{2n} ‖P‖_F ‖x‖².
  LD p_norm(const VectorL& x) const {
    const LD q = x.dot(p * x);
    const LD x2 = x.squaredNorm() * (1 + gnorm);
    return std::sqrt(std::max(q, LD(0)) + 2 * g2n * static_cast<LD>(p_abs_frobenius) * x2) * (1 + 4 * kUL);
  }
};

// Upper bounds N(i, s) >= Σ_{l>=0} |c_iᵀ A^l e_s|, the ℓ1 gain from a unit error in state s to
// output i. Only multiplied by rounding constants, so a coarse bound is enough; the adjoint
// iteration ŵ_{l+1} = fl(ŵ_l A), ŵ_0 = c_i, gives it: N_i <= Σ_{l<K} |ŵ_l| + (tail of the
// continued ŵ_K, by ‖A^{j}e_s‖_P <= ρ^j‖e_s‖_P) + γ_n (Σ_l |ŵ_l|)|A| M, with the crude
// state-to-state bound M(t, s) = ‖e_t‖_{P⁻¹}‖e_s‖_P / (1 − ρ) covering the adjoint's own rounding.
MatrixL state_to_output_l1(const Eigen::MatrixXd& A, const Eigen::MatrixXd& C,
                           const ContractionCertificate& cert, const Propagation& prop,
                           long long max_steps) {
  const Eigen::Index n = A.rows(), p = C.rows();
  VectorL eP(n), eD(n);
  for (Eigen::Index s = 0; s < n; ++s) {
    const Eigen::VectorXd e = Eigen::VectorXd::Unit(n, s);
    eP(s) = p_norm_upper(cert, e);
    eD(s) = dual_norm_upper(cert, e);
  }
  const MatrixL M = (eD * eP.transpose()) / prop.one_minus_rho * (1 + 4 * kUL);
  const LD sqrt_lmin = std::sqrt(static_cast<LD>(cert.lambda_min_lower));
  MatrixL W = C.cast<LD>(), Wsum = MatrixL::Zero(p, n), tail(p, n);
  long long next_check = 0;
  for (long long k = 0;; ++k) {
    if (k >= next_check || k >= max_steps) {
      bool done = true;
      for (Eigen::Index i = 0; i < p; ++i) {
        // ‖ŵ‖_{P⁻¹} <= ‖w_d‖_{P⁻¹} + ‖ŵ − w_d‖₂/√λmin(P), w_d = ŵ rounded to double.
        const Eigen::VectorXd wd = W.row(i).transpose().cast<double>();
        const LD diff = (W.row(i).transpose() - wd.cast<LD>()).norm() * (1 + prop.gnorm);
        const LD dual = (static_cast<LD>(dual_norm_upper(cert, wd)) + diff / sqrt_lmin) * (1 + 4 * kUL);
        tail.row(i) = (dual / prop.one_minus_rho) * eP.transpose();
        if (tail.row(i).sum() > 0.25L * Wsum.row(i).sum()) done = false;
      }
      if (done || k >= max_steps) break;
      next_check = k + 1 + k / 4;
    }
    Wsum += W.cwiseAbs();
    W = W * prop.a;
  }
  const LD ws = 1 + gamma<LD>(static_cast<LD>(next_check) + 2);
  const MatrixL own = ((Wsum * ws) * prop.a_abs * (1 + prop.gn)) * M * (prop.gn * (1 + prop.gn));
  return (Wsum * ws + tail + own) * (1 + bound_slack());
}

// Next tail check: where the geometric bound `tail` * rho^s is predicted to drop below `room`,
// but at most 1/8 of the steps so far ahead (the actual decay is often faster than rho^k).
long long next_check_after(long long k, long long last, LD tail, LD room, double rho) {
  long long step = 1;
  if (tail > room && rho > 0 && room > 0) {
    const LD s = std::ceil(std::log(room / tail) / std::log(static_cast<LD>(rho)));
    if (std::isfinite(static_cast<double>(s)) && s > 1) step = static_cast<long long>(std::min<LD>(s, 1e12L));
  }
  step = std::min(step, 1 + k / 8);
  return std::min(k + step, last);
}

// Taps after which a tail bound `tail` at tap k, decaying like rho^j, falls below `room`: the
// prediction a TapLimitError reports (infinite when it cannot).
double predicted_taps(long long k, LD tail, LD room, double rho) {
  if (!(tail > room)) return static_cast<double>(k + 1);
  if (!(rho > 0 && rho < 1) || !(room > 0)) return INFINITY;
  const LD s = std::log(room / tail) / std::log(static_cast<LD>(rho));
  return static_cast<double>(static_cast<LD>(k + 1) + std::ceil(s));
}

std::string taps_text(double taps) {
  if (!std::isfinite(taps)) return "infinitely many";
  std::ostringstream s;
  s << std::setprecision(2) << taps;
  return s.str();
}

}  // namespace

void L1NormOptions::validate() const {
  auto bad = [](const char* what) { throw std::invalid_argument(std::string("L1NormOptions::") + what); };
  if (!(tolerance > 0 && std::isfinite(tolerance))) bad("tolerance must be positive and finite");
  if (!(relative_tolerance >= 0 && relative_tolerance < 1)) bad("relative_tolerance must be in [0, 1)");
  if (max_terms < 1) bad("max_terms must be >= 1");
  if (exact_fir_max_states < 0) bad("exact_fir_max_states must be >= 0");
  if (!(contraction_slack > 0 && contraction_slack < 1)) bad("contraction_slack must be in (0, 1)");
}

L1NormResult l1_norm(const StateSpace& g, const L1NormOptions& opt) {
  opt.validate();
  const Eigen::Index n = g.states(), m = g.inputs(), p = g.outputs();
  if (p == 0 || m == 0) {
    L1NormResult res;
    res.exact = true;
    res.terms = 0;
    res.row_norms.assign(static_cast<std::size_t>(p), 0.0);
    res.row_lower.assign(static_cast<std::size_t>(p), 0.0);
    res.tail_bound = "empty system (no inputs or no outputs): norm 0";
    return res;
  }
  if (n == 0) return exact_fir(g, 0);
  check_schur(g.A, "l1_norm");
  if (const auto nu = exact_nilpotency_index(g.A, opt.exact_fir_max_states)) return exact_fir(g, *nu);

  const double radius = spectral_radius(g.A);
  std::string lyapunov_failure;
  const auto chosen =
      choose_certificate(g.A, g.B, g.C, radius, opt.tolerance, opt.contraction_slack, &lyapunov_failure);
  if (!chosen) {
    std::ostringstream s;
    s << "l1_norm: could not certify a contraction ‖A x‖_P <= rho ‖x‖_P with rho < 1 (spectral "
         "radius " << std::setprecision(17) << radius << ", " << n << " states); A is too close to "
         "instability or too ill-conditioned for a double-precision certificate";
    if (!lyapunov_failure.empty()) s << " (" << lyapunov_failure << ")";
    throw CertificationError(s.str());
  }
  const ContractionCertificate& cert = chosen->cert;
  const Propagation prop(g.A, cert);
  const MatrixL N = state_to_output_l1(g.A, g.C, cert, prop, opt.max_terms);

  // ---- the summation, in long double ----
  const MatrixL CL = g.C.cast<LD>(), CabsL = g.C.cwiseAbs().cast<LD>();
  MatrixL X = g.B.cast<LD>();         // X̂_k ≈ A^k B; exact for k = 0
  MatrixL V = MatrixL::Zero(n, m);    // Σ_{l<k} |X̂_l| (entrywise)
  // Σ over summed taps of |computed tap entries|, summed in blocks of kBlock taps (S_block)
  // that are then added to S_total: the rounding is γ_{kBlock·m + m} + γ_{blocks + 2}
  // instead of γ_{K·m}.
  constexpr long long kBlock = 1024;
  VectorL S_total = VectorL::Zero(p), S_block(p);
  for (Eigen::Index i = 0; i < p; ++i) {
    S_block(i) = 0;
    for (Eigen::Index j = 0; j < m; ++j) S_block(i) += std::abs(static_cast<LD>(g.D(i, j)));
  }
  long long blocks = 0;
  std::vector<LD> dual(chosen->dual.begin(), chosen->dual.end());
  const LD slack = bound_slack();

  long long k = 0;  // powers consumed: taps h(0..k) are in S
  long long next_check = 0;
  const long long last = static_cast<long long>(opt.max_terms) - 1;
  std::vector<LD> upper(static_cast<std::size_t>(p)), lower(static_cast<std::size_t>(p)),
      tail(static_cast<std::size_t>(p));
  for (;;) {
    if (k >= next_check || k >= last) {
      // Tail of the computed trajectory continued exactly: Σ_{l>=k} |c_i A^{l−k} x̂_k| <=
      // ‖c_i‖_{P⁻¹} ‖x̂_k‖_P / (1 − ρ). Rounding (see the header): the propagation errors δ_q
      // of all k steps add at most γ_n (|A| V)ᵀ N_i over ALL taps (partial sum and tail), and the
      // taps' dot products γ_n |c_i|ᵀ V.
      LD tail_x = 0;
      for (Eigen::Index j = 0; j < m; ++j) tail_x += prop.p_norm(X.col(j));
      const LD vk = 1 + gamma<LD>(static_cast<LD>(k) + 1);  // V's own summation rounding
      const MatrixL AV = (prop.a_abs * V) * (vk * (1 + prop.gn));
      const MatrixL cV = (CabsL * V) * (vk * (1 + prop.gn));
      const MatrixL NAV = (N * AV) * (1 + prop.gn);
      const LD g_in = gamma<LD>(static_cast<LD>(kBlock + 1) * static_cast<LD>(m) + 1);
      const LD gs = g_in + gamma<LD>(static_cast<LD>(blocks) + 2) * (1 + g_in);
      const VectorL S = S_total + S_block;
      LD up_max = 0, lo_max = 0, floor_max = 0, rounding_max = 0, row_gap = 0;
      for (Eigen::Index i = 0; i < p; ++i) {
        const auto ii = static_cast<std::size_t>(i);
        // Underflow: each computed entry may also be off by the smallest subnormal.
        const LD uf = static_cast<LD>(k + 1) * static_cast<LD>(n + 1) * static_cast<LD>(m) *
                      std::numeric_limits<LD>::denorm_min() * (N.row(i).sum() + 1);
        const LD R = prop.gn * (cV.row(i).sum() + NAV.row(i).sum()) + uf;
        tail[ii] = dual[ii] * tail_x / prop.one_minus_rho;
        const LD hi_sum = S(i) / (1 - gs), lo_sum = S(i) / (1 + gs);
        upper[ii] = (hi_sum + R + tail[ii]) * (1 + slack);
        lower[ii] = std::max(LD(0), (lo_sum - R) * (1 - slack));
        up_max = std::max(up_max, upper[ii]);
        lo_max = std::max(lo_max, lower[ii]);
        floor_max = std::max(floor_max, (hi_sum + R) * (1 + slack) - lower[ii]);
        rounding_max = std::max(rounding_max, R + hi_sum - lo_sum);
        row_gap = std::max(row_gap, upper[ii] - lower[ii]);
      }
      const double value = round_up(up_max), low = round_down(lo_max);
      const double err = round_up((static_cast<LD>(value) - static_cast<LD>(low)) * (1 + 2 * kUL));
      const double target = std::max(opt.tolerance, opt.relative_tolerance * value);
      // Every row is certified to the target (so row_norms are as accurate as the norm).
      if (err <= target && static_cast<double>(row_gap * (1 + 4 * kUL)) <= target) {
        L1NormResult res;
        res.value = value;
        res.lower = low;
        res.error_bound = err;
        for (Eigen::Index i = 0; i < p; ++i) {
          res.row_norms.push_back(round_up(upper[static_cast<std::size_t>(i)]));
          res.row_lower.push_back(round_down(lower[static_cast<std::size_t>(i)]));
        }
        res.terms = static_cast<int>(k + 1);
        res.rho = cert.rho;
        res.tail = round_up(*std::max_element(tail.begin(), tail.end()));
        res.rounding = round_up(rounding_max);
        res.tail_bound = describe(cert) + "; tail after " + std::to_string(k + 1) +
                         " taps <= ‖c_i‖_{P^-1} Σ_j ‖A^K b_j‖_P / (1 − rho) = " + fmt(res.tail, 3) +
                         "; rounding bound " + fmt(res.rounding, 3);
        return res;
      }
      if (floor_max > static_cast<LD>(target)) {
        std::ostringstream s;
        s << "l1_norm: cannot certify to the tolerance " << target << ": the rounding-error bound "
          << "alone is " << round_down(floor_max) << " after " << (k + 1)
          << " taps (rho = " << cert.rho << "); loosen L1NormOptions::tolerance";
        throw CertificationError(s.str());
      }
      if (k >= last) {
        const LD tail_max = *std::max_element(tail.begin(), tail.end());
        const double taps =
            predicted_taps(k, tail_max, std::max(LD(target) - floor_max, LD(target) / 2), cert.rho);
        std::ostringstream s;
        s << "l1_norm: not certified within max_terms = " << opt.max_terms << " taps: partial sum "
          << static_cast<double>(lo_max) << ", tail bound " << static_cast<double>(up_max - lo_max)
          << " > tolerance " << target << " (rho = " << std::setprecision(12) << cert.rho
          << ", spectral radius " << radius << "); the tail bound would need about " << taps_text(taps)
          << " taps (L1NormOptions::max_terms)";
        throw TapLimitError(s.str(), cert.rho, radius, taps);
      }
      next_check = next_check_after(k, last, *std::max_element(tail.begin(), tail.end()),
                                    std::max(LD(target) - floor_max, LD(target) / 2), cert.rho);
    }
    // Sum the taps h(k+1) = C X̂_k, then propagate.
    const MatrixL T = CL * X;
    for (Eigen::Index i = 0; i < p; ++i)
      for (Eigen::Index j = 0; j < m; ++j) S_block(i) += std::abs(T(i, j));
    V += X.cwiseAbs();
    X = prop.a * X;
    ++k;
    if (k % kBlock == 0) {
      S_total += S_block;
      S_block.setZero();
      ++blocks;
    }
  }
}

L1NormResult l1_norm(const TransferFunction& tf, const L1NormOptions& opt) {
  return l1_norm(realize(tf), opt);
}

TwoSidedL1Result l1_norm_two_sided(const TransferFunction& tf, const L1NormOptions& opt) {
  if (tf.den.degree() < 0) throw std::invalid_argument("l1_norm_two_sided: zero denominator");
  TwoSidedL1Result res;
  res.non_causal_taps = std::max(0, -tf.relative_degree());
  if (res.non_causal_taps == 0) {
    res.norm = l1_norm(tf, opt);
    return res;
  }
  // z^{−d} num/den = num / (den · z^d): append d zero coefficients to den (exact).
  Polynomial den = tf.den.trim();
  den.coeffs.insert(den.coeffs.end(), static_cast<std::size_t>(res.non_causal_taps), 0.0);
  res.norm = l1_norm(TransferFunction(tf.num, den), opt);
  res.norm.tail_bound = std::to_string(res.non_causal_taps) +
                        " non-causal taps (two-sided response, computed as the norm of z^-" +
                        std::to_string(res.non_causal_taps) + "·H); " + res.norm.tail_bound;
  return res;
}

L1NormResult free_response_peak(const Eigen::MatrixXd& A, const Eigen::VectorXd& x0,
                                const L1NormOptions& opt) {
  opt.validate();
  const Eigen::Index n = A.rows();
  if (A.cols() != n || x0.size() != n)
    throw std::invalid_argument("free_response_peak: A must be n x n and x0 of size n");
  if (!A.allFinite() || !x0.allFinite())
    throw std::invalid_argument("free_response_peak: entries must be finite");
  L1NormResult res;
  if (n == 0) {
    res.exact = true;
    res.tail_bound = "no states";
    return res;
  }
  check_schur(A, "free_response_peak");
  if (const auto nu = exact_nilpotency_index(A, opt.exact_fir_max_states)) {
    // x_k = A^k x0 vanishes for k >= ν: the peak is a maximum over k < ν, exactly.
    const QMatrix Aq = from_double(A);
    QVector x = from_double(x0);
    std::vector<Rational> peak(static_cast<std::size_t>(n), Rational(0));
    for (int k = 0; k < *nu; ++k) {
      for (Eigen::Index i = 0; i < n; ++i)
        if (abs(x(i)) > peak[static_cast<std::size_t>(i)]) peak[static_cast<std::size_t>(i)] = abs(x(i));
      x = Aq * x;
    }
    Rational best(0);
    for (Eigen::Index i = 0; i < n; ++i) {
      double lo, hi;
      rational_interval(peak[static_cast<std::size_t>(i)], lo, hi);
      res.row_norms.push_back(hi);
      res.row_lower.push_back(lo);
      if (peak[static_cast<std::size_t>(i)] > best) best = peak[static_cast<std::size_t>(i)];
    }
    rational_interval(best, res.lower, res.value);
    res.error_bound = round_up(static_cast<LD>(res.value) - static_cast<LD>(res.lower));
    res.exact = true;
    res.terms = *nu;
    res.tail_bound = "A is nilpotent (A^" + std::to_string(*nu) +
                     " = 0 verified in exact rational arithmetic): maximum over the first " +
                     std::to_string(*nu) + " states, exactly";
    return res;
  }
  const double radius = spectral_radius(A);
  const Eigen::MatrixXd I = Eigen::MatrixXd::Identity(n, n);
  std::string lyapunov_failure;
  const auto chosen = choose_certificate(A, x0, I, radius, opt.tolerance, opt.contraction_slack, &lyapunov_failure);
  if (!chosen) {
    std::ostringstream s;
    s << "free_response_peak: could not certify a contraction ‖A x‖_P <= rho ‖x‖_P with rho < 1 (spectral "
         "radius " << std::setprecision(17) << radius << ", " << n << " states)";
    if (!lyapunov_failure.empty()) s << " (" << lyapunov_failure << ")";
    throw CertificationError(s.str());
  }
  const ContractionCertificate& cert = chosen->cert;
  const Propagation prop(A, cert);
  const MatrixL N = state_to_output_l1(A, I, cert, prop, opt.max_terms);  // n×n
  const LD slack = bound_slack();
  VectorL x = x0.cast<LD>();
  VectorL V = VectorL::Zero(n);  // Σ_{q<k} |x̂_q|
  std::vector<LD> peak(static_cast<std::size_t>(n), 0), row_up(static_cast<std::size_t>(n)),
      row_lo(static_cast<std::size_t>(n));
  long long next_check = 0;
  const long long last = static_cast<long long>(opt.max_terms) - 1;
  for (long long k = 0;; ++k) {
    for (Eigen::Index i = 0; i < n; ++i)
      peak[static_cast<std::size_t>(i)] = std::max(peak[static_cast<std::size_t>(i)], std::abs(x(i)));
    if (k < next_check && k < last) {
      V += x.cwiseAbs();
      x = prop.a * x;
      continue;
    }
    // |x_l,s − x̂_l,s| <= γ_n (N (|A| V))_s for every l <= k and for the exact continuation
    // beyond k of the computed x̂_k; for l >= k, |e_sᵀA^{l−k}x̂_k| <= ‖e_s‖_{P⁻¹}‖x̂_k‖_P.
    const LD vk = 1 + gamma<LD>(static_cast<LD>(k) + 1);
    const LD uf = static_cast<LD>(k + 1) * static_cast<LD>(n + 1) * std::numeric_limits<LD>::denorm_min();
    const VectorL err = (N * ((prop.a_abs * V) * (vk * (1 + prop.gn)))) * (prop.gn * (1 + prop.gn)) +
                        (N.rowwise().sum().array() + 1).matrix() * uf;
    const LD xP = prop.p_norm(x);
    LD up_max = 0, lo_max = 0, tail_max = 0, row_gap = 0, floor_max = 0;
    bool tails_below_peaks = true;
    for (Eigen::Index i = 0; i < n; ++i) {
      const auto ii = static_cast<std::size_t>(i);
      const LD tail_i = static_cast<LD>(chosen->dual[ii]) * xP + err(i);
      tail_max = std::max(tail_max, tail_i);
      tails_below_peaks = tails_below_peaks && tail_i <= peak[ii] + err(i);
      row_up[ii] = std::max(peak[ii] + err(i), tail_i) * (1 + slack);
      row_lo[ii] = std::max(LD(0), (peak[ii] - err(i)) * (1 - slack));
      up_max = std::max(up_max, row_up[ii]);
      lo_max = std::max(lo_max, row_lo[ii]);
      row_gap = std::max(row_gap, row_up[ii] - row_lo[ii]);
      // What the gap would be without the tail: the rounding bound alone, which only grows with k.
      floor_max = std::max(floor_max, (peak[ii] + err(i)) * (1 + slack) - row_lo[ii]);
    }
    const double value = round_up(up_max);
    const double low = round_down(lo_max);
    const double errb = round_up((static_cast<LD>(value) - static_cast<LD>(low)) * (1 + 2 * kUL));
    const double target = std::max(opt.tolerance, opt.relative_tolerance * value);
    // The rounding bound alone is above the target: no later step can meet it (the bound on the
    // errors never decreases). Once no later state can exceed the peaks either, the value is
    // final: return it at the accuracy reached (error_bound > tolerance says so) instead of
    // running to max_terms.
    const bool rounding_floor = static_cast<double>(floor_max * (1 + 4 * kUL)) > target;
    if ((errb <= target && static_cast<double>(row_gap * (1 + 4 * kUL)) <= target) ||
        (rounding_floor && tails_below_peaks)) {
      res.value = value;
      res.lower = low;
      res.error_bound = errb;
      for (Eigen::Index i = 0; i < n; ++i) {
        res.row_norms.push_back(round_up(row_up[static_cast<std::size_t>(i)]));
        res.row_lower.push_back(round_down(row_lo[static_cast<std::size_t>(i)]));
      }
      res.terms = static_cast<int>(k + 1);
      res.rho = cert.rho;
      res.tail = round_up(tail_max);
      res.rounding = round_up(err.maxCoeff());
      res.tail_bound = describe(cert) + "; for every later step ‖A^k x0‖∞ <= max_i ‖e_i‖_{P^-1} ‖x_K‖_P = " +
                       fmt(res.tail, 6) + " after " + std::to_string(k + 1) + " steps";
      if (errb > target)
        res.tail_bound += "; accuracy " + fmt(errb, 3) + ", not the tolerance " + fmt(target, 3) +
                          ": the rounding bound alone exceeds it (slow decay, rho = " + fmt(cert.rho, 10) + ")";
      return res;
    }
    if (k >= last) {
      LD room = LD(target);
      for (Eigen::Index i = 0; i < n; ++i) room = std::max(room, peak[static_cast<std::size_t>(i)]);
      const double taps = predicted_taps(k, tail_max, room, cert.rho);
      std::ostringstream s;
      s << "free_response_peak: not certified within max_terms = " << opt.max_terms
        << " steps: the bound on all later states is " << static_cast<double>(tail_max) << ", above the peak "
        << static_cast<double>(lo_max) << " found (rho = " << std::setprecision(12) << cert.rho
        << ", spectral radius " << radius << "); it would need about " << taps_text(taps)
        << " steps (L1NormOptions::max_terms)";
      throw TapLimitError(s.str(), cert.rho, radius, taps);
    }
    // Wait until the tail bound is predicted to fall below the peak found so far.
    next_check = next_check_after(k, last, tail_max, std::max(lo_max, LD(target)), cert.rho);
    V += x.cwiseAbs();
    x = prop.a * x;
  }
}

}  // namespace tubecert::lti
