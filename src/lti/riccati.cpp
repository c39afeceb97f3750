// DARE (doubling + Newton refinement) and discrete Lyapunov (complex Bartels–Stewart).
#include "tubecert/lti/riccati.h"

#include <Eigen/Dense>
#include <Eigen/Eigenvalues>
#include <cmath>
#include <optional>
#include <sstream>
#include <string>

#include "tubecert/lti/state_space.h"

namespace tubecert::lti {
namespace {

void require(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument(what);
}

double relative(double num, double den) { return den > 0 ? num / den : (num > 0 ? INFINITY : 0.0); }

Eigen::MatrixXd sym(const Eigen::MatrixXd& M) { return 0.5 * (M + M.transpose()); }

Eigen::MatrixXd lqr_gain(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B,
                         const Eigen::MatrixXd& R, const Eigen::MatrixXd& P) {
  const Eigen::MatrixXd S = sym(R + B.transpose() * P * B);
  return -S.ldlt().solve(B.transpose() * P * A);
}

// Relative size of the δ in Q + δI used to find a first stabilising gain when the doubling
// converges to a non-stabilising solution (only the starting gain depends on it).
constexpr double kRegularisation = 1e-6;

// Structure-preserving doubling for X = AᵀX(I + GX)⁻¹A + H, G = B R⁻¹ Bᵀ, H_0 = Q; H_k → X:
//   A_{k+1} = A_k W⁻¹ A_k,  G_{k+1} = G_k + A_k W⁻¹ G_k A_kᵀ,  H_{k+1} = H_k + A_kᵀ H_k W⁻¹ A_k,
// W = I + G_k H_k. Quadratic convergence when a stabilising solution exists and (A, Q) is
// detectable.
Eigen::MatrixXd sda(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const Eigen::MatrixXd& Q,
                    const Eigen::MatrixXd& R, const RiccatiOptions& opt, int& iterations,
                    bool& converged) {
  const Eigen::Index n = A.rows();
  const Eigen::MatrixXd I = Eigen::MatrixXd::Identity(n, n);
  Eigen::MatrixXd Ak = A, G = sym(B * sym(R).ldlt().solve(B.transpose())), H = Q;
  converged = false;
  for (iterations = 0; iterations < opt.max_iterations; ++iterations) {
    const Eigen::PartialPivLU<Eigen::MatrixXd> W(I + G * H);
    const Eigen::MatrixXd WA = W.solve(Ak), WG = W.solve(G);
    Eigen::MatrixXd H_new = sym(H + Ak.transpose() * H * WA);
    G = sym(G + Ak * WG * Ak.transpose());
    Ak = Ak * WA;
    if (!H_new.allFinite() || !G.allFinite() || !Ak.allFinite()) return H_new;
    const double change = (H_new - H).norm();
    H = std::move(H_new);
    if (change <= opt.convergence_tolerance * H.norm()) {
      converged = true;
      ++iterations;
      break;
    }
  }
  return H;
}

// The complex Schur form A = U T U* (U unitary, T upper triangular). Eigen's ComplexSchur
// can fail to converge where its real QR iteration does not: measured on the companion matrix of
// z^16 (z − 0.05) (17x17), the realisation of H1 (M16) of a 16-state plant. Then the real Schur
// form A = U T Uᵀ (T quasi-triangular, 2x2 blocks for complex pairs) is made triangular by one
// unitary rotation per 2x2 block, acting on rows and columns k, k+1 of T and columns k, k+1 of
// U: its first column is the eigenvector (λ − t_{k+1,k+1}, t_{k+1,k}) of the block. False
// when neither iteration converges or the factors do not reproduce A.
bool complex_schur(const Eigen::MatrixXd& A, Eigen::MatrixXcd& T, Eigen::MatrixXcd& U) {
  using C = std::complex<double>;
  const Eigen::Index n = A.rows();
  {
    const Eigen::ComplexSchur<Eigen::MatrixXd> schur(A);
    if (schur.info() == Eigen::Success) {
      T = schur.matrixT();
      U = schur.matrixU();
      return true;
    }
  }
  const Eigen::RealSchur<Eigen::MatrixXd> real(A);
  if (real.info() != Eigen::Success) return false;
  T = real.matrixT().cast<C>();
  U = real.matrixU().cast<C>();
  for (Eigen::Index m = n - 1; m >= 1; --m) {
    const C sub = T(m, m - 1);
    if (sub == C(0)) continue;
    // An eigenvalue of the 2x2 block [[a, b], [c, d]] = T(m−1..m, m−1..m).
    const C a = T(m - 1, m - 1), b = T(m - 1, m), c = T(m, m - 1), d = T(m, m);
    const C half = 0.5 * (a - d);
    const C lambda = 0.5 * (a + d) + std::sqrt(half * half + b * c);
    const C mu = lambda - d;
    const double rr = std::hypot(std::abs(mu), std::abs(sub));
    if (!(rr > 0) || !std::isfinite(rr)) return false;
    const C cs = mu / rr, sn = sub / rr;
    // G = [[conj(cs), conj(sn)], [−sn, cs]] is unitary; G [mu; sub] = [rr; 0].
    Eigen::Matrix2cd G;
    G << std::conj(cs), std::conj(sn), -sn, cs;
    T.block(m - 1, m - 1, 2, n - m + 1) = G * T.block(m - 1, m - 1, 2, n - m + 1);
    T.block(0, m - 1, m + 1, 2) = T.block(0, m - 1, m + 1, 2) * G.adjoint();
    U.block(0, m - 1, n, 2) = U.block(0, m - 1, n, 2) * G.adjoint();
    T(m, m - 1) = C(0);
  }
  for (Eigen::Index j = 0; j < n; ++j)
    for (Eigen::Index i = j + 1; i < n; ++i) T(i, j) = C(0);
  // The factors must reproduce A (the rotations are backward stable; a loose check suffices).
  const double err = (U * T * U.adjoint() - A.cast<C>()).norm();
  return std::isfinite(err) && err <= 1e-10 * std::max(1.0, A.norm());
}

void check_symmetric(const Eigen::MatrixXd& M, const char* name, double tol) {
  const double norm = M.norm();
  require((M - M.transpose()).norm() <= tol * norm,
          std::string("dlqr: ") + name + " must be symmetric");
}

}  // namespace

void RiccatiOptions::validate() const {
  require(residual_tolerance > 0 && std::isfinite(residual_tolerance),
          "RiccatiOptions::residual_tolerance must be positive and finite");
  require(max_iterations >= 1, "RiccatiOptions::max_iterations must be >= 1");
  require(convergence_tolerance > 0 && convergence_tolerance < 1,
          "RiccatiOptions::convergence_tolerance must be in (0, 1)");
  require(refinement_steps >= 0, "RiccatiOptions::refinement_steps must be >= 0");
  require(symmetry_tolerance >= 0 && std::isfinite(symmetry_tolerance),
          "RiccatiOptions::symmetry_tolerance must be >= 0 and finite");
  require(definiteness_tolerance >= 0 && std::isfinite(definiteness_tolerance),
          "RiccatiOptions::definiteness_tolerance must be >= 0 and finite");
}

double dare_residual(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const Eigen::MatrixXd& Q,
                     const Eigen::MatrixXd& R, const Eigen::MatrixXd& P) {
  const Eigen::MatrixXd AtPA = A.transpose() * P * A;
  const Eigen::MatrixXd S = sym(R + B.transpose() * P * B);
  const Eigen::MatrixXd BtPA = B.transpose() * P * A;
  const Eigen::MatrixXd rhs = AtPA - BtPA.transpose() * S.ldlt().solve(BtPA) + Q;
  return relative((rhs - P).norm(), P.norm() + AtPA.norm() + Q.norm());
}

LqrResult dlqr(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const Eigen::MatrixXd& Q,
               const Eigen::MatrixXd& R, const RiccatiOptions& opt) {
  opt.validate();
  const Eigen::Index n = A.rows(), m = B.cols();
  require(A.cols() == n, "dlqr: A must be square");
  require(B.rows() == n, "dlqr: B must have as many rows as A");
  require(Q.rows() == n && Q.cols() == n, "dlqr: Q must be n x n");
  require(R.rows() == m && R.cols() == m, "dlqr: R must be m x m");
  require(A.allFinite() && B.allFinite() && Q.allFinite() && R.allFinite(),
          "dlqr: entries must be finite");
  // The gain depends on Q and R only through their ratio, and P scales with them: solve with
  // both divided by the power of two nearest their largest entry (exact), so that weights of any
  // magnitude double holds (1e-200, 1e200: the norms and eigenvalue solvers below square
  // entries) are as well-conditioned as their ratio allows.
  {
    const double big = std::max(Q.size() ? Q.cwiseAbs().maxCoeff() : 0.0, R.size() ? R.cwiseAbs().maxCoeff() : 0.0);
    if (big > 0 && (big > 2.0 || big < 0.5)) {
      const int e = std::ilogb(big);
      LqrResult scaled = dlqr(A, B, std::ldexp(1.0, -e) * Q, std::ldexp(1.0, -e) * R, opt);
      scaled.P *= std::ldexp(1.0, e);
      return scaled;
    }
  }
  check_symmetric(Q, "Q", opt.symmetry_tolerance);
  check_symmetric(R, "R", opt.symmetry_tolerance);
  if (n > 0) {
    const double qmin = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(sym(Q)).eigenvalues()(0);
    require(qmin >= -opt.definiteness_tolerance * Q.norm(), "dlqr: Q must be positive semidefinite");
  }
  if (m > 0) {
    const double rmin = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(sym(R)).eigenvalues()(0);
    require(rmin > opt.definiteness_tolerance * R.norm(), "dlqr: R must be positive definite");
  }
  LqrResult res;
  if (m == 0 && n > 0) {
    // No inputs: the DARE is the Lyapunov equation P = AᵀPA + Q (needs A Schur), K is empty.
    if (!is_schur(A)) throw RiccatiError("dlqr: no inputs and A is not Schur stable");
    res.P = sym(dlyap(A, sym(Q)));
    res.K = Eigen::MatrixXd(0, n);
    res.residual = dare_residual(A, B, Q, R, res.P);
    res.closed_loop_radius = spectral_radius(A);
    res.iterations = 0;
    return res;
  }
  if (n == 0) {
    res.K = Eigen::MatrixXd(m, 0);
    res.P = Eigen::MatrixXd(0, 0);
    res.residual = 0;
    res.closed_loop_radius = 0;
    res.iterations = 0;
    return res;
  }

  const Eigen::MatrixXd I = Eigen::MatrixXd::Identity(n, n);
  int it = 0;
  bool converged = false;
  Eigen::MatrixXd P = sda(A, B, sym(Q), R, opt, it, converged);
  double residual = P.allFinite() ? dare_residual(A, B, Q, R, P) : INFINITY;
  int newton_steps = opt.refinement_steps;
  if (!P.allFinite() || !is_schur(A + B * lqr_gain(A, B, R, P))) {
    // The doubling diverged (a tiny R: G = B R⁻¹ Bᵀ is huge, measured at R = 1e-20 ‖Q‖) or found
    // a non-stabilising solution ((A, Q) has undetectable unstable modes, e.g. Q = 0). Take a
    // stabilising gain from a better-conditioned problem, the regularised Q + δI with R, then
    // with R raised by factors of 10^4 (any stabilising gain will do), and K = 0 when A itself
    // is Schur stable; then run Newton with the true Q, R from it: every iterate stays
    // stabilising and P decreases monotonically to the stabilising solution when one exists.
    const double delta = kRegularisation * std::max(1.0, Q.norm());
    std::optional<Eigen::MatrixXd> start;  // a stabilising gain
    double r_scale = 1.0;
    for (int attempt = 0; attempt < 12 && !start; ++attempt, r_scale *= 1e4) {
      int it2 = 0;
      bool conv2 = false;
      const Eigen::MatrixXd Rr = R * r_scale;
      const Eigen::MatrixXd Pr = sda(A, B, sym(Q) + delta * I, Rr, opt, it2, conv2);
      it += it2;
      if (!Pr.allFinite()) continue;
      const Eigen::MatrixXd K0 = lqr_gain(A, B, Rr, Pr);
      if (K0.allFinite() && is_schur(A + B * K0)) start = K0;
    }
    if (!start && is_schur(A)) start = Eigen::MatrixXd::Zero(m, n);
    if (!start)
      throw RiccatiError("dlqr: no stabilising gain found; (A, B) is probably not stabilisable");
    // Full Newton from the stabilising gain.
    Eigen::MatrixXd K = *start;
    P = sym(dlyap(A + B * K, sym(Q + K.transpose() * R * K)));
    for (int s = 0; s < opt.max_iterations; ++s) {
      K = lqr_gain(A, B, R, P);
      const Eigen::MatrixXd AK = A + B * K;
      if (!K.allFinite() || !is_schur(AK)) break;
      Eigen::MatrixXd Pn = sym(dlyap(AK, sym(Q + K.transpose() * R * K)));
      const double change = (Pn - P).norm();
      P = std::move(Pn);
      if (change <= opt.convergence_tolerance * P.norm()) break;
    }
    residual = dare_residual(A, B, Q, R, P);
  }
  // Newton (Hewer) refinement: P ← solution of P = A_KᵀPA_K + Q + KᵀRK for the current K.
  for (int s = 0; s < newton_steps; ++s) {
    const Eigen::MatrixXd K = lqr_gain(A, B, R, P);
    const Eigen::MatrixXd AK = A + B * K;
    if (!is_schur(AK)) break;
    Eigen::MatrixXd Pn = sym(dlyap(AK, sym(Q + K.transpose() * R * K)));
    const double rn = dare_residual(A, B, Q, R, Pn);
    if (!(rn < residual)) break;
    P = std::move(Pn);
    residual = rn;
  }
  res.P = P;
  res.K = lqr_gain(A, B, R, P);
  res.residual = residual;
  res.closed_loop_radius = spectral_radius(A + B * res.K);
  res.iterations = it;
  if (!(res.closed_loop_radius < 1.0)) {
    std::ostringstream s;
    s << "dlqr: no stabilising solution found (spectral radius of A + B K = "
      << res.closed_loop_radius << "); (A, B) is probably not stabilisable";
    throw RiccatiError(s.str());
  }
  if (!(residual <= opt.residual_tolerance)) {
    std::ostringstream s;
    s << "dlqr: relative DARE residual " << residual << " above the tolerance "
      << opt.residual_tolerance << (converged ? "" : " (doubling did not converge)");
    throw RiccatiError(s.str());
  }
  return res;
}

Eigen::MatrixXd dlyap(const Eigen::MatrixXd& A, const Eigen::MatrixXd& Q) {
  const Eigen::Index n = A.rows();
  require(A.cols() == n && Q.rows() == n && Q.cols() == n, "dlyap: A and Q must be n x n");
  require(A.allFinite() && Q.allFinite(), "dlyap: entries must be finite");
  if (n == 0) return Eigen::MatrixXd(0, 0);
  const double r = spectral_radius(A);
  if (!(r < 1.0)) {
    std::ostringstream s;
    s << "dlyap: A is not Schur stable (spectral radius " << r << ")";
    throw UnstableError(s.str());
  }
  // A = U T U*, T upper triangular. With X = U*PU and Qt = U*QU: X = T* X T + Qt.
  // Column j: (I − T_jj T*) X_j = Qt_j + T* Σ_{l<j} X_l T_lj; I − T_jj T* is lower triangular.
  using CM = Eigen::MatrixXcd;
  CM T, U;
  if (!complex_schur(A, T, U)) {
    std::ostringstream s;
    s << "dlyap: no Schur form of the " << n << "x" << n << " matrix A (spectral radius " << r
      << ", Frobenius norm " << A.norm() << ") could be computed: Eigen's complex QR iteration did not "
      << "converge, nor did the real one (or its triangularised factors did not reproduce A), so "
      << "P = A^T P A + Q cannot be solved; A is too ill-conditioned for the solver, "
      << "typically a realisation of high order with many repeated or clustered poles (a companion "
      << "matrix); a system of lower order or with better separated poles avoids it";
    throw std::runtime_error(s.str());
  }
  const CM Ts = T.adjoint();
  const CM Qt = U.adjoint() * Q.cast<std::complex<double>>() * U;
  CM X = CM::Zero(n, n);
  for (Eigen::Index j = 0; j < n; ++j) {
    Eigen::VectorXcd acc = Eigen::VectorXcd::Zero(n);
    for (Eigen::Index l = 0; l < j; ++l) acc += X.col(l) * T(l, j);
    const Eigen::VectorXcd rhs = Qt.col(j) + Ts * acc;
    const CM M = CM::Identity(n, n) - T(j, j) * Ts;
    X.col(j) = M.triangularView<Eigen::Lower>().solve(rhs);
  }
  Eigen::MatrixXd P = (U * X * U.adjoint()).real();
  if ((Q - Q.transpose()).norm() == 0.0) P = sym(P);
  return P;
}

double dlyap_residual(const Eigen::MatrixXd& A, const Eigen::MatrixXd& Q, const Eigen::MatrixXd& P) {
  const Eigen::MatrixXd AtPA = A.transpose() * P * A;
  return relative((AtPA + Q - P).norm(), P.norm() + AtPA.norm() + Q.norm());
}

}  // namespace tubecert::lti
