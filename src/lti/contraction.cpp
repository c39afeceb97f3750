// Certified contraction ‖A x‖_P <= ρ‖x‖_P (include/tubecert/lti/contraction.h).
//
// Every inequality below is a proven statement about exact real numbers, obtained from
// floating-point computations whose rounding errors are bounded with rounding.h.
#include "tubecert/lti/contraction.h"

#include <Eigen/Cholesky>
#include <Eigen/Dense>
#include <Eigen/Eigenvalues>
#include <cmath>

#include "lti/rounding.h"
#include "tubecert/lti/riccati.h"
#include "tubecert/lti/state_space.h"

namespace tubecert::lti {
namespace {

using detail::gamma;
constexpr double kU = detail::unit_roundoff<double>();
// Factor by which every computed error bound is enlarged, to cover the rounding committed while
// evaluating the bound itself (a handful of operations, each off by at most u: 2 is ample).
constexpr double kBoundSafety = 2.0;

// Unblocked inner-product Cholesky of the upper triangle. True iff every pivot was positive,
// i.e. the factorisation ran to completion; Demmel's bound (Higham Thm 10.3) then holds:
// R̂ᵀR̂ = H + ΔH with |ΔH| <= γ_{n+1}|R̂ᵀ||R̂|.
bool cholesky_completes(const Eigen::MatrixXd& H) {
  const Eigen::Index n = H.rows();
  Eigen::MatrixXd R = Eigen::MatrixXd::Zero(n, n);
  for (Eigen::Index j = 0; j < n; ++j) {
    double d = H(j, j);
    for (Eigen::Index k = 0; k < j; ++k) d -= R(k, j) * R(k, j);
    if (!(d > 0.0) || !std::isfinite(d)) return false;
    R(j, j) = std::sqrt(d);
    for (Eigen::Index i = j + 1; i < n; ++i) {
      double s = H(j, i);
      for (Eigen::Index k = 0; k < j; ++k) s -= R(k, j) * R(k, i);
      R(j, i) = s / R(j, j);
      if (!std::isfinite(R(j, i))) return false;
    }
  }
  return true;
}

// Upper bound on the Frobenius norm of a double matrix (n² squares summed, then sqrt).
double frobenius_upper(const Eigen::MatrixXd& M) {
  const double k = static_cast<double>(M.size()) + 2.0;
  return M.norm() * (1.0 + kBoundSafety * gamma<double>(k));
}

}  // namespace

std::optional<double> certified_min_eigenvalue_lower(const Eigen::MatrixXd& M_hat,
                                                     double error_frobenius, double estimate) {
  const Eigen::Index n = M_hat.rows();
  if (M_hat.cols() != n) throw std::invalid_argument("certified_min_eigenvalue_lower: M must be square");
  if (n == 0) return std::numeric_limits<double>::infinity();
  if (!M_hat.allFinite() || !(error_frobenius >= 0)) return std::nullopt;
  const double g = gamma<double>(static_cast<double>(n) + 1.0);
  std::vector<double> shifts;
  if (estimate > 0 && std::isfinite(estimate))
    for (double f : {0.9, 0.5, 0.1, 0.01}) shifts.push_back(f * estimate);
  shifts.push_back(0.0);
  for (double shift : shifts) {
    Eigen::MatrixXd H = M_hat;
    H.diagonal().array() -= shift;  // each diagonal entry off by <= u |H_ii|
    if (!cholesky_completes(H)) continue;
    // λmin(M) >= shift + λmin(Ĥ) − ‖shift rounding‖₂ − ‖M − M_hat‖₂, λmin(Ĥ) >= −‖ΔĤ‖₂,
    // ‖ΔĤ‖₂ <= γ_{n+1} tr(R̂ᵀR̂) <= γ_{n+1}/(1 − γ_{n+1}) tr(Ĥ)  (all H_ii > 0 here).
    const double tr = H.diagonal().sum();
    const double err = (g / (1.0 - g)) * tr + kU * tr + error_frobenius;
    const double lower = std::nextafter(shift - kBoundSafety * err, -INFINITY);
    if (lower > 0) return lower;
    return std::nullopt;  // smaller shifts only give smaller bounds
  }
  return std::nullopt;
}

std::optional<ContractionCertificate> certify_contraction(const Eigen::MatrixXd& A, double r,
                                                          const ContractionOptions& opt) {
  const Eigen::Index n = A.rows();
  if (A.cols() != n) throw std::invalid_argument("certify_contraction: A must be square");
  if (!A.allFinite()) throw std::invalid_argument("certify_contraction: A must be finite");
  if (!(r > 0 && r <= 1)) throw std::invalid_argument("certify_contraction: r must be in (0, 1]");
  if (!(opt.slack > 0 && opt.slack < 1))
    throw std::invalid_argument("ContractionOptions::slack must be in (0, 1)");
  ContractionCertificate cert;
  cert.lyapunov_radius = r;
  if (n == 0) {
    cert.P = Eigen::MatrixXd(0, 0);
    cert.rho = 0.0;
    cert.lambda_min_lower = cert.lambda_max_upper = 1.0;
    cert.p_abs_frobenius = 0.0;
    return cert;
  }
  const Eigen::MatrixXd As = A / r;
  if (!(spectral_radius(As) < 1.0)) return std::nullopt;
  Eigen::MatrixXd P;
  try {
    P = dlyap(As, Eigen::MatrixXd::Identity(n, n));
  } catch (const UnstableError&) {
    return std::nullopt;
  }
  P = 0.5 * (P + P.transpose());
  if (!P.allFinite()) return std::nullopt;
  P /= P.cwiseAbs().maxCoeff();  // scale is irrelevant to the certificate; keep entries near 1

  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> pe(P, Eigen::EigenvaluesOnly);
  const double lmin_est = pe.eigenvalues()(0);
  if (!(lmin_est > 0)) return std::nullopt;
  const auto lmin = certified_min_eigenvalue_lower(P, 0.0, lmin_est);
  if (!lmin) return std::nullopt;
  cert.lambda_min_lower = *lmin;
  cert.p_abs_frobenius = frobenius_upper(P);  // ‖|P|‖_F = ‖P‖_F
  cert.lambda_max_upper = cert.p_abs_frobenius;

  // W = fl(Aᵀ fl(P A)); |W − AᵀPA| <= γ_n (2 + γ_n) |A|ᵀ|P||A| entrywise.
  const Eigen::MatrixXd W = A.transpose() * (P * A);
  const double gn = gamma<double>(static_cast<double>(n));
  const Eigen::MatrixXd absA = A.cwiseAbs();
  const double w_err = gn * (2.0 + gn) * frobenius_upper(absA.transpose() * (P.cwiseAbs() * absA));

  // s_est = λ_max(P⁻¹W) via the Cholesky factor of P (an estimate only).
  const Eigen::LLT<Eigen::MatrixXd> llt(P);
  if (llt.info() != Eigen::Success) return std::nullopt;
  const Eigen::MatrixXd L = llt.matrixL();
  const Eigen::MatrixXd Y = L.triangularView<Eigen::Lower>().solve(W);
  const Eigen::MatrixXd Z = L.triangularView<Eigen::Lower>().solve(Y.transpose());
  const double s_est =
      std::max(0.0, Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(0.5 * (Z + Z.transpose()),
                                                                   Eigen::EigenvaluesOnly)
                        .eigenvalues()
                        .maxCoeff());
  if (!(s_est < 1.0)) return std::nullopt;

  double slack = opt.slack;
  for (int attempt = 0; attempt < 4; ++attempt, slack = std::min(0.5, 10 * slack)) {
    const double s = s_est + slack * (1.0 - s_est);
    if (!(s < 1.0)) break;
    // M = fl(fl(sP) − W): |M − (sP − AᵀPA)| <= u s|P| + u|M| + |W − AᵀPA|.
    const Eigen::MatrixXd M = s * P - W;
    const double m_err = kU * s * cert.p_abs_frobenius + kU * frobenius_upper(M) + w_err;
    const double m_est = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(0.5 * (M + M.transpose()),
                                                                        Eigen::EigenvaluesOnly)
                             .eigenvalues()(0);
    const auto mlow = certified_min_eigenvalue_lower(M, kBoundSafety * m_err, m_est);
    if (!mlow) continue;
    // sP − AᵀPA ⪰ 0 proven; ρ >= √s (sqrt is correctly rounded, one step up covers it).
    const double rho = std::nextafter(std::sqrt(s), INFINITY);
    if (!(rho < 1.0)) break;
    cert.P = P;
    cert.rho = rho;
    return cert;
  }
  return std::nullopt;
}

double p_norm_upper(const ContractionCertificate& cert, const Eigen::VectorXd& x) {
  const Eigen::Index n = cert.P.rows();
  if (x.size() != n) throw std::invalid_argument("p_norm_upper: wrong vector size");
  if (n == 0) return 0.0;
  // |fl(xᵀ(Px)) − xᵀPx| <= γ_{2n}|x|ᵀ|P||x| <= γ_{2n} ‖P‖_F ‖x‖².
  const double q = x.dot(cert.P * x);
  const double g2n = gamma<double>(2.0 * static_cast<double>(n) + 1.0);
  const double x2 = x.squaredNorm() * (1.0 + gamma<double>(static_cast<double>(n) + 1.0));
  const double bound = std::max(q, 0.0) + kBoundSafety * g2n * cert.p_abs_frobenius * x2;
  return std::sqrt(bound) * (1.0 + 4 * kU);
}

double dual_norm_upper(const ContractionCertificate& cert, const Eigen::VectorXd& c) {
  const Eigen::Index n = cert.P.rows();
  if (c.size() != n) throw std::invalid_argument("dual_norm_upper: wrong vector size");
  if (n == 0 || c.isZero(0)) return 0.0;
  // For any y, with r = c − Py: P⁻¹c = y + P⁻¹r, so ‖c‖_{P⁻¹} <= ‖y‖_P + ‖r‖₂ / √λmin(P).
  const Eigen::VectorXd y = cert.P.llt().solve(c);
  const Eigen::VectorXd r_hat = c - cert.P * y;
  const double g = gamma<double>(static_cast<double>(n) + 2.0);
  const double r_up = r_hat.norm() * (1.0 + g) +
                      g * (c.norm() + cert.p_abs_frobenius * y.norm()) * (1.0 + g);
  const double total = p_norm_upper(cert, y) + kBoundSafety * r_up / std::sqrt(cert.lambda_min_lower);
  return total * (1.0 + 8 * kU);
}

}  // namespace tubecert::lti
