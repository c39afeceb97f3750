// Theorem bounds of docs/method.md §2.5; see include/tubecert/adaptive/bounds.h.
#include "tubecert/adaptive/bounds.h"

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <iomanip>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "tubecert/adaptive/l1_controller.h"
#include "tubecert/exact/charpoly.h"
#include "tubecert/geometry/polytope.h"
#include "tubecert/limits.h"
#include "tubecert/lti/l1_norm.h"
#include "tubecert/lti/riccati.h"
#include "tubecert/lti/state_space.h"
#include "tubecert/lti/transfer_function.h"

namespace tubecert {

namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;

MaybeValue present(double v) { return {v, ""}; }
MaybeValue absent(std::string why) { return {std::nullopt, std::move(why)}; }

// Options asking for l1_tolerance on the scaled norm |scale|·‖·‖.
lti::L1NormOptions scaled_options(const BoundsOptions& opt, double scale) {
  lti::L1NormOptions o;
  o.tolerance = opt.l1_tolerance / std::max(1.0, std::abs(scale));
  return o;
}

NormEntry entry_from(const lti::L1NormResult& r, double scale, int noncausal_taps = 0) {
  NormEntry e;
  e.value = std::abs(scale) * r.value;
  e.error = std::abs(scale) * r.error_bound;
  e.terms = r.terms;
  e.tail_bound = r.tail_bound;
  e.noncausal_taps = noncausal_taps;
  return e;
}

// The poles a certified quantity of the bounds can depend on, to say which one is too slow
// when a norm needs more taps than lti::L1NormOptions::max_terms.
struct PoleContext {
  double filter_radius = 0;  // of A_c (l1.filter); for the first-order filter |1 − ω|
  std::string filter_text;   // how the filter's pole is named in the message
  double plant_radius = 0;   // of A_m = A − b k_mᵀ
  double cbar_radius = 0;    // of the roots of c̄ (M16)
};

std::string format_g(double x, int digits) {
  std::ostringstream s;
  s << std::setprecision(digits) << x;
  return s.str();
}

// Runs `f`, the certification of `what`. A TapLimitError becomes a LimitError that names the
// quantity, the pole that makes its response decay too slowly and what to change; any other
// certification failure keeps its type and gets the quantity as a prefix.
template <class F>
auto in_stage(const std::string& what, const PoleContext& poles, F&& f) -> decltype(f()) {
  try {
    return f();
  } catch (const lti::TapLimitError& e) {
    const double sr = e.spectral_radius();
    // The candidate nearest to the system's spectral radius is the slow pole.
    struct Candidate {
      double radius;
      std::string name, change;
    };
    const std::vector<Candidate> cands = {
        {poles.filter_radius, poles.filter_text, "l1.filter (its pole farther inside the unit circle)"},
        {poles.plant_radius,
         "an eigenvalue of A_m = A - b k_m^T of modulus " + format_g(poles.plant_radius, 12),
         "plant.A or plant.k_m (the eigenvalues of A_m farther inside the unit circle)"},
        {poles.cbar_radius, "a root of l1.cbar of modulus " + format_g(poles.cbar_radius, 12),
         "l1.cbar (its roots farther inside the unit circle)"}};
    const Candidate* slow = &cands[0];
    for (const Candidate& c : cands)
      if (std::abs(c.radius - sr) < std::abs(slow->radius - sr)) slow = &c;
    // The taps grow like 1/(1 − rho): the cap fits a pole about this far from the unit circle.
    const double cap = lti::L1NormOptions{}.max_terms;
    const double fits = (1.0 - e.rho()) * e.taps_needed() / cap;
    std::ostringstream s;
    s << "bounds: " << what << " was not certified within the cap of " << lti::L1NormOptions{}.max_terms
      << " taps: its slowest pole, " << slow->name << ", is within " << format_g(1.0 - sr, 3)
      << " of the unit circle, the certified tail bound decays like rho^k with rho = " << format_g(e.rho(), 12)
      << " and would need about " << format_g(e.taps_needed(), 2) << " taps";
    if (std::isfinite(fits) && fits > 0 && fits < 1)
      s << " (the cap fits a pole of modulus up to about 1 - " << format_g(fits, 2) << ")";
    s << "; change " << slow->change << "; a looser --l1-tol helps only logarithmically; nothing was computed ["
      << e.what() << "]";
    throw LimitError(s.str());
  } catch (const lti::CertificationError& e) {
    throw lti::CertificationError("bounds: " + what + ": " + e.what());
  } catch (const LimitError&) {
    throw;  // the time limit names its own stage
  } catch (const InputError&) {
    throw;
  } catch (const std::runtime_error& e) {  // e.g. lti::dlyap finding no Schur form
    throw std::runtime_error("bounds: " + what + ": " + e.what());
  }
}

// The largest modulus of the roots of the monic c̄ (highest degree first), from its companion
// matrix; 0 for degree 0.
double cbar_root_radius(const QVector& cbar) {
  const Eigen::Index d = cbar.size() - 1;
  if (d <= 0) return 0.0;
  MatrixXd M = MatrixXd::Zero(d, d);
  const double lead = to_double(cbar(0));
  for (Eigen::Index j = 0; j < d; ++j) M(0, j) = -to_double(cbar(j + 1)) / lead;
  for (Eigen::Index i = 1; i < d; ++i) M(i, i - 1) = 1.0;
  return lti::spectral_radius(M);
}

std::string vector_text(const VectorXd& v) {
  std::string s = "[";
  for (Eigen::Index i = 0; i < v.size(); ++i) s += (i ? ", " : "") + format_g(v(i), 6);
  return s + "]";
}

NormEntry norm_of(const lti::StateSpace& g, const BoundsOptions& opt, double scale = 1.0) {
  return entry_from(lti::l1_norm(g, scaled_options(opt, scale)), scale);
}

lti::StateSpace filter_system(const FilterSpec& f) {
  MatrixXd Ac = to_double(f.Ac);
  MatrixXd bc = to_double(QVector(f.bc));
  MatrixXd cc = to_double(QVector(f.cc)).transpose();
  MatrixXd dc(1, 1);
  dc(0, 0) = to_double(f.dc);
  return lti::StateSpace(Ac, bc, cc, dc);
}

// Coefficients of a polynomial given highest degree first, as an lti::Polynomial.
lti::Polynomial poly_from(const std::vector<double>& c) {
  lti::Polynomial p;
  p.coeffs = c;
  return p;
}

// ℓ1 norm of a SISO rational function that may be improper, over its two-sided impulse
// response (lti::l1_norm_two_sided), scaled by |scale|.
NormEntry two_sided_norm(const lti::TransferFunction& tf, const BoundsOptions& opt, double scale) {
  lti::TwoSidedL1Result r = lti::l1_norm_two_sided(tf, scaled_options(opt, scale));
  return entry_from(r.norm, scale, r.non_causal_taps);
}

struct LyapunovPart {
  MatrixXd P;
  double residual, sigma2, lmin, bPb, tau;
};

LyapunovPart lyapunov_part(const MatrixXd& Am, const VectorXd& b, const MatrixXd& R) {
  LyapunovPart L;
  MatrixXd Qlyap = R + MatrixXd::Identity(Am.rows(), Am.rows());
  L.P = lti::dlyap(Am, Qlyap);
  L.residual = lti::dlyap_residual(Am, Qlyap, L.P);
  Eigen::SelfAdjointEigenSolver<MatrixXd> es_p(L.P);
  L.lmin = es_p.eigenvalues().minCoeff();
  MatrixXd S = Am.transpose() * L.P * Am;
  Eigen::SelfAdjointEigenSolver<MatrixXd> es_s(0.5 * (S + S.transpose()));
  L.sigma2 = es_s.eigenvalues().maxCoeff();
  L.bPb = b.dot(L.P * b);
  L.tau = 2.0 * (L.sigma2 + 1.0) * L.bPb / L.lmin;  // (M11)
  return L;
}

struct GammaPart {
  MaybeValue a, lhs, gamma0_star;
  bool a2 = false;
};

// (M13) with overflow handled: a = (e^{τρ} − 1)/2 overflows double for τρ > ~709.
GammaPart gamma_part(double tau, double rho_max, int n, const MaybeValue& c1, const MaybeValue& c2) {
  GammaPart g;
  double t = tau * rho_max;
  if (!c1.value || !c2.value) {
    std::string why = !c1.value ? c1.reason : c2.reason;
    g.a = t < 700 ? present(0.5 * std::expm1(t)) : absent("e^(tau*rho_max) overflows");
    g.lhs = absent(why);
    g.gamma0_star = absent(why);
    return g;
  }
  if (t >= 700) {
    g.a = absent("a = (e^(tau*rho_max) - 1)/2 overflows double (tau*rho_max = " + std::to_string(t) + ")");
    g.a2 = *c1.value == 0.0;
    g.lhs = g.a2 ? present(0.0) : absent(g.a.reason);
    g.gamma0_star = absent(g.a.reason);
    return g;
  }
  double a = 0.5 * std::expm1(t);
  g.a = present(a);
  double c1v = *c1.value, c2v = *c2.value;
  double lhs = 4.0 * n * a * c1v * c1v;
  g.lhs = present(lhs);
  g.a2 = lhs < 1.0;
  if (!g.a2) {
    g.gamma0_star = absent("Assumption A2 fails: 4 n a c1^2 = " + std::to_string(lhs) + " >= 1");
    return g;
  }
  g.gamma0_star = present(std::sqrt(a * (1.0 + 4.0 * n * c2v * c2v) / (1.0 - lhs)));
  return g;
}

// (M15) at a given γ0; requires λθ < 1.
double xhat_bound_at(const TheoremBounds& B, double g0) {
  return (B.lambda_theta * g0 + B.G.value * B.L_xi + B.kgHC.value * B.r_inf + B.x_in) /
         (1.0 - B.lambda_theta);
}

// (M18) total at a given γ0; requires λθ < 1.
double modeling_error_total_at(const TheoremBounds& B, double g0) {
  return B.H_kg_C_minus_1.value * B.r_inf + B.H_H1.value * g0 +
         B.lambda_theta * (xhat_bound_at(B, g0) + g0) + B.lambda_xi;
}

}  // namespace

QMatrix h1_numerator_matrix(const QMatrix& A_m, const QVector& b) {
  const Eigen::Index n = A_m.rows();
  if (A_m.cols() != n || b.size() != n)
    throw std::invalid_argument("h1_numerator_matrix: A_m must be n×n and b of length n");
  // Faddeev–LeVerrier (exact/charpoly.h): adj(zI − A) = Σ_{k=0}^{n−1} z^{n−1−k} B_k, and
  // column k of N is B_k b.
  const exact::FaddeevLeVerrier fl = exact::faddeev_leverrier(A_m);
  QMatrix N(n, n);
  for (Eigen::Index k = 0; k < n; ++k) N.col(k) = fl.adjugate[static_cast<std::size_t>(k)] * b;
  return N;
}

QVector h1_c0(const QMatrix& A_m, const QVector& b, const QVector& cbar) {
  const Eigen::Index n = A_m.rows();
  if (cbar.size() != n)
    throw std::invalid_argument("h1_c0: cbar must have n coefficients (monic, degree n-1)");
  QMatrix N = h1_numerator_matrix(A_m, b);
  Eigen::FullPivLU<QMatrix> lu(N.transpose());
  if (lu.rank() < n)
    throw std::invalid_argument("h1_c0: (A_m, b) is not controllable, N is singular");
  return lu.solve(cbar);  // Nᵀ c0 = c̄  ⇔  c0ᵀ N = c̄ᵀ
}

namespace {

// compute_bounds by equation group: each part fills its fields of B from the problem and the
// parts before it.

// The loop's transfer functions and their certified ℓ1 norms: G (M10), C (M17), k_g H C (M12),
// H k_g (C − 1) and H (1 − C k_g) (M18).
PoleContext loop_norms(const Problem& p, const BoundsOptions& opt, const MatrixXd& Am, const VectorXd& b,
                       TheoremBounds& B) {
  const int n = static_cast<int>(p.n());
  const lti::StateSpace H(Am, b, MatrixXd::Identity(n, n), MatrixXd::Zero(n, 1));  // (M4)
  const lti::StateSpace C = filter_system(p.filter);
  const lti::StateSpace one = lti::StateSpace::gain(MatrixXd::Ones(1, 1));
  const lti::StateSpace one_minus_C = lti::parallel(one, C, -1.0);
  const lti::StateSpace G = lti::series(one_minus_C, H);  // (M10): H (1 − C)
  PoleContext poles;
  poles.plant_radius = lti::spectral_radius(Am);
  poles.filter_radius = C.states() > 0 ? lti::spectral_radius(C.A) : 0.0;
  poles.filter_text = p.filter.kind == FilterSpec::Kind::FirstOrder
                          ? "the filter pole 1 - omega = " + format_g(to_double(Rational(1 - p.filter.omega)), 12) +
                                " (l1.filter.first_order.omega = " + format_g(to_double(p.filter.omega), 12) + ")"
                          : "a pole of l1.filter of modulus " + format_g(poles.filter_radius, 12);
  poles.cbar_radius = cbar_root_radius(p.cbar);
  B.G = in_stage("the l1 norm of G(z) = H(z)(1 - C(z)) (M10)", poles, [&] { return norm_of(G, opt); });
  B.C = in_stage("the l1 norm of the filter C(z) (M17)", poles, [&] { return norm_of(C, opt); });
  B.kgHC = in_stage("the l1 norm of k_g H(z) C(z) (M12)", poles,
                    [&] { return norm_of(lti::series(C, H), opt, B.k_g); });
  // H k_g (C − 1) = −k_g G, computed through its own composition (C − 1) then H.
  B.H_kg_C_minus_1 = in_stage("the l1 norm of H(z) k_g (C(z) - 1) (M18)", poles, [&] {
    return norm_of(lti::series(lti::parallel(C, one, -1.0), H), opt, B.k_g);
  });
  {
    MatrixXd kg(1, 1);
    kg(0, 0) = B.k_g;
    lti::StateSpace Ckg = lti::scale_output(C, kg);
    B.H_one_minus_C_kg = in_stage("the l1 norm of H(z)(1 - C(z) k_g) (the circulated form of (M18))", poles, [&] {
      return norm_of(lti::series(lti::parallel(one, Ckg, -1.0), H), opt);
    });
  }

  return poles;
}

// (M16): the norms of H H1 and H1 through c0.
void h1_norms(const Problem& p, const BoundsOptions& opt, const QMatrix& Am_q, const MatrixXd& Am,
              const PoleContext& poles, TheoremBounds& B) {
  const int n = static_cast<int>(p.n());
  const lti::StateSpace C = filter_system(p.filter);
  // c0 = N⁻ᵀ c̄ makes c0ᵀH(z) = c̄(z)/D(z); then
  //   H H1 = C(z) · [N_i(z)/c̄(z)]_i · c0ᵀ  and  H1 = C(z) D(z)/c̄(z) · c0ᵀ,
  // so each ℓ1 norm factors as ‖c0‖₁ times the norm of a column (resp. scalar) system.
  {
    QMatrix N = h1_numerator_matrix(Am_q, p.b);
    QVector c0 = h1_c0(Am_q, p.b, p.cbar);
    B.c0 = to_double(c0);
    B.cbar = to_double(p.cbar);
    const double c0_l1 = B.c0.lpNorm<1>();
    std::vector<double> cbar_c(B.cbar.data(), B.cbar.data() + n);
    lti::TransferFunction Ctf = lti::to_transfer_function(C);
    // Column system F(z) = C(z) N(z)/c̄(z), realised in one state space: 1/c̄ in controllable
    // form with outputs N_i, then the filter in front.
    NormEntry worst;
    worst.value = -1;
    for (int i = 0; i < n; ++i) {
      std::vector<double> num(n);
      for (int k = 0; k < n; ++k) num[k] = to_double(N(i, k));
      lti::TransferFunction Ni{poly_from(num), poly_from(cbar_c)};
      lti::TransferFunction Fi{Ctf.num * Ni.num, Ctf.den * Ni.den};
      NormEntry e = in_stage("the l1 norm of H(z) H1(z) (M16, M18), row " + std::to_string(i + 1), poles,
                             [&] { return two_sided_norm(Fi, opt, c0_l1); });
      if (e.value > worst.value) worst = e;
    }
    B.H_H1 = worst;  // proper by construction: noncausal_taps must be 0
    lti::Polynomial D = lti::characteristic_polynomial(Am);
    lti::TransferFunction H1tf{Ctf.num * D, Ctf.den * poly_from(cbar_c)};
    B.H1 = in_stage("the l1 norm of H1(z) (M16, M17)", poles, [&] { return two_sided_norm(H1tf, opt, c0_l1); });
  }

}

// (M11) the Lyapunov part and ρ_max.
void lyapunov_terms(const Problem& p, const MatrixXd& Am, const VectorXd& b, const PoleContext& poles, TheoremBounds& B) {
  const int n = static_cast<int>(p.n());
  const MatrixXd Rl = to_double(p.lyap_R);
  LyapunovPart L = in_stage("the Lyapunov matrix P = A_m^T P A_m + R + I (M11)", poles,
                            [&] { return lyapunov_part(Am, b, Rl); });
  B.P = L.P;
  B.lyapunov_residual = L.residual;
  B.sigma2 = L.sigma2;
  B.lambda_min_P = L.lmin;
  B.bPb = L.bPb;
  B.tau = L.tau;
  {
    Rational rho = 0;
    for (int i = 0; i < n; ++i) {
      Rational m = std::max(abs(p.theta_lo(i)), abs(p.theta_hi(i)));
      rho += m * m;
    }
    Rational m = p.Xi.max_abs();
    rho += m * m;
    B.rho_max = to_double(Rational(4 * rho));
  }

}

// (M12): the free-response peak ‖x_in‖ over the vertices of X, and ‖r‖.
void initial_state_terms(const Problem& p, const BoundsOptions& opt, const MatrixXd& Am, const PoleContext& poles,
                         TheoremBounds& B) {
  B.r_inf = opt.r_inf ? *opt.r_inf : to_double(p.V.max_abs());
  {
    // sup_k ‖A_m^k x0‖∞ is certified by lti::free_response_peak; over a polytope of initial
    // states the maximum is attained at a vertex (docs/method.md (M12)).
    const MatrixXd V = [&] {
      const LimitStage stage("bounds: the vertices of X for (M12)");
      return Polytope::from_halfspaces(p.X.A, p.X.b).vertices_double();
    }();
    lti::L1NormOptions o;
    o.tolerance = opt.l1_tolerance;
    B.x_in = -1;
    for (Eigen::Index v = 0; v < V.rows(); ++v) {
      check_time_limit("the free-response peak (M12) at vertex " + std::to_string(v + 1) + " of the " +
                           std::to_string(V.rows()) + " of X",
                       "a state set X with fewer vertices (a box in n states has 2^n)");
      const VectorXd x0 = V.row(v).transpose();
      const lti::L1NormResult r =
          in_stage("the free-response peak sup_k ||A_m^k x0|| (M12) from the vertex " + vector_text(x0) + " of X",
                   poles, [&] { return lti::free_response_peak(Am, x0, o); });
      B.x_in_error = std::max(B.x_in_error, r.error_bound);
      if (r.value > B.x_in) {
        B.x_in = r.value;
        B.x_in_argmax = x0;
      }
    }
  }
}

// (M13)–(M18): c1, c2, Assumption A2, γ0*, the chosen γ0 and the bounds at it.
void gamma_and_error_bounds(const Problem& p, const BoundsOptions& opt, TheoremBounds& B) {
  const int n = static_cast<int>(p.n());
  const std::string lambda_fail =
      "lambda_theta = " + std::to_string(B.lambda_theta) + " >= 1: condition (M10) fails";
  if (B.lambda_condition_holds) {
    const double d = 1.0 - B.lambda_theta;
    B.c1 = present(B.lambda_theta / d);
    B.c2 = present((B.lambda_xi + B.kgHC.value * B.r_inf + B.x_in) / d);
  } else {
    B.c1 = absent(lambda_fail);
    B.c2 = absent(lambda_fail);
  }

  // (M13)
  GammaPart g = gamma_part(B.tau, B.rho_max, n, B.c1, B.c2);
  B.a = g.a;
  B.assumption2_lhs = g.lhs;
  B.assumption2_holds = g.a2 && B.lambda_condition_holds;
  B.gamma0_star = g.gamma0_star;
  if (opt.gamma0) {
    if (B.gamma0_star.value && *opt.gamma0 <= *B.gamma0_star.value)
      B.gamma0 = absent("the requested gamma0 is not above gamma0* = " +
                        std::to_string(*B.gamma0_star.value));
    else if (!B.lambda_condition_holds)
      B.gamma0 = absent(lambda_fail);
    else
      B.gamma0 = present(*opt.gamma0);
    if (B.gamma0.value && !B.assumption2_holds)
      B.gamma0.reason = "Assumption A2 fails: the bounds at this gamma0 are evaluated, not guaranteed";
  } else {
    B.gamma0 = B.gamma0_star;
  }

  // (M15), (M17), (M18)
  auto& M = B.modeling_error;
  M.reference_term = present(B.H_kg_C_minus_1.value * B.r_inf);
  M.alternative_reference_term = present(B.H_one_minus_C_kg.value * B.r_inf);
  M.xi_term = present(B.lambda_xi);
  if (B.gamma0.value && B.lambda_condition_holds) {
    const double g0 = *B.gamma0.value, d = 1.0 - B.lambda_theta;
    const double xhat = xhat_bound_at(B, g0);
    B.xhat_bound = present(xhat);
    const double g1 = B.C.value * g0 / d;
    B.gamma1 = present(g1);
    B.gamma2 = present(B.H1.value * g0 + B.C.value * B.L_theta * g1);
    if (B.H1.noncausal_taps > 0)
      B.gamma2.reason = "rests on the non-causal operator H1 (" + std::to_string(B.H1.noncausal_taps) +
                        " tap(s) before k = 0): C has direct feedthrough";
    M.h_h1_term = present(B.H_H1.value * g0);
    M.lambda_term = present(B.lambda_theta * (xhat + g0));
    M.total = present(modeling_error_total_at(B, g0));
  } else {
    std::string why = B.gamma0.reason.empty() ? lambda_fail : B.gamma0.reason;
    B.xhat_bound = absent(why);
    B.gamma1 = absent(why);
    B.gamma2 = absent(why);
    M.h_h1_term = absent(why);
    M.lambda_term = absent(why);
    M.total = absent(why);
  }

}

// The LQR gains and Riccati matrices for (A_m, b) and (A_m, b_ℓ1).
void lqr_gains(const Problem& p, const MatrixXd& Am, const VectorXd& b, TheoremBounds& B) {
  {
    const MatrixXd Q = to_double(p.Q);
    MatrixXd R(1, 1);
    R(0, 0) = to_double(p.R);
    auto lqr = [&](const VectorXd& Bv) {
      lti::LqrResult r = lti::dlqr(Am, Bv, Q, R);
      return LqrSummary{r.K, r.P, r.residual};
    };
    B.lqr = lqr(b);
    B.lqr_l1 = lqr(B.b_l1);
  }

}

// The sensitivity of γ0* and of the (M18) total to the Lyapunov design matrix R.
void lyapunov_sensitivity(const Problem& p, const BoundsOptions& opt, const MatrixXd& Am, const VectorXd& b,
                          TheoremBounds& B) {
  const int n = static_cast<int>(p.n());
  const MatrixXd Rl = to_double(p.lyap_R);
  for (double s : opt.lyapunov_scales) {
    if (!(s > 0)) throw std::invalid_argument("BoundsOptions::lyapunov_scales must be positive");
    LyapunovPart Ls = lyapunov_part(Am, b, s * Rl);
    GammaPart gs = gamma_part(Ls.tau, B.rho_max, n, B.c1, B.c2);
    SensitivityRow row{s, Ls.sigma2, Ls.tau, gs.gamma0_star, {}};
    if (gs.gamma0_star.value && B.lambda_condition_holds) {
      row.modeling_error_total = present(modeling_error_total_at(B, *gs.gamma0_star.value));
    } else {
      row.modeling_error_total = absent(gs.gamma0_star.reason);
    }
    B.sensitivity.push_back(row);
  }
}

}  // namespace

TheoremBounds compute_bounds(const Problem& p, const BoundsOptions& opt) {
  if (opt.gamma0 && !(*opt.gamma0 > 0))
    throw std::invalid_argument("BoundsOptions::gamma0 must be positive");
  if (opt.r_inf && !(*opt.r_inf >= 0))
    throw std::invalid_argument("BoundsOptions::r_inf must be non-negative");
  TheoremBounds B;
  const QMatrix Am_q = p.A_m();
  const MatrixXd Am = to_double(Am_q);
  const VectorXd b = to_double(p.b);
  B.A_m = Am;

  // (M4) exactly: k_g = 1 / (cᵀ (I − A_m)⁻¹ b).
  B.k_g_exact = adaptive::exact_k_g(p);
  B.k_g = to_double(B.k_g_exact);
  B.b_l1 = to_double(adaptive::exact_b_l1(p));

  const PoleContext poles = loop_norms(p, opt, Am, b, B);
  h1_norms(p, opt, Am_q, Am, poles, B);
  // (M2), (M10) — with the certified upper bound of ‖G‖.
  B.L_theta = to_double(p.L_theta());
  B.L_xi = to_double(p.L_xi());
  B.lambda_theta = B.G.value * B.L_theta;
  B.lambda_xi = B.G.value * B.L_xi;
  B.lambda_condition_holds = B.lambda_theta < 1.0;

  lyapunov_terms(p, Am, b, poles, B);
  initial_state_terms(p, opt, Am, poles, B);
  gamma_and_error_bounds(p, opt, B);
  lqr_gains(p, Am, b, B);
  lyapunov_sensitivity(p, opt, Am, b, B);
  return B;
}

}  // namespace tubecert
