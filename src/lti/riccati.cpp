// DARE (doubling + Newton refinement) and discrete Lyapunov (complex Bartels–Stewart).
#include "tubecert/lti/riccati.h"

#include <Eigen/Dense>
#include <Eigen/Eigenvalues>
#include <cmath>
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
  if (!P.allFinite())
    throw RiccatiError("dlqr: the doubling iteration diverged; (A, B) is probably not stabilisable");
  double residual = dare_residual(A, B, Q, R, P);
  int newton_steps = opt.refinement_steps;
  if (!is_schur(A + B * lqr_gain(A, B, R, P))) {
    // Doubling found a non-stabilising solution ((A, Q) has undetectable unstable modes, e.g.
    // Q = 0): take a stabilising gain from the regularised Q + δI and run Newton from it, which
    // converges monotonically to the stabilising solution when one exists.
    const double delta = kRegularisation * std::max(1.0, Q.norm());
    int it2 = 0;
    bool conv2 = false;
    P = sda(A, B, sym(Q) + delta * I, R, opt, it2, conv2);
    if (!P.allFinite() || !is_schur(A + B * lqr_gain(A, B, R, P)))
      throw RiccatiError("dlqr: no stabilising gain found; (A, B) is probably not stabilisable");
    it += it2;
    // Full Newton from the stabilising gain (every iterate stays stabilising, P decreases).
    for (int s = 0; s < opt.max_iterations; ++s) {
      const Eigen::MatrixXd K = lqr_gain(A, B, R, P);
      const Eigen::MatrixXd AK = A + B * K;
      if (!is_schur(AK)) break;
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
  const Eigen::ComplexSchur<Eigen::MatrixXd> schur(A);
  if (schur.info() != Eigen::Success) throw std::runtime_error("dlyap: Schur decomposition failed");
  const CM& T = schur.matrixT();
  const CM& U = schur.matrixU();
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
