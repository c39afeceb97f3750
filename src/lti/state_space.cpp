// State-space systems and interconnections (include/tubecert/lti/state_space.h).
#include "tubecert/lti/state_space.h"

#include <Eigen/Dense>
#include <Eigen/Eigenvalues>
#include <Eigen/SVD>
#include <cmath>
#include <complex>
#include <sstream>
#include <string>

namespace tubecert::lti {
namespace {

std::string dims(const Eigen::MatrixXd& M) {
  std::ostringstream s;
  s << M.rows() << "x" << M.cols();
  return s.str();
}

void require(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument(what);
}

}  // namespace

StateSpace::StateSpace(Eigen::MatrixXd A_, Eigen::MatrixXd B_, Eigen::MatrixXd C_,
                       Eigen::MatrixXd D_)
    : A(std::move(A_)), B(std::move(B_)), C(std::move(C_)), D(std::move(D_)) {
  const Eigen::Index n = A.rows();
  require(A.cols() == n, "StateSpace: A must be square, got " + dims(A));
  require(B.rows() == n, "StateSpace: B must have " + std::to_string(n) + " rows, got " + dims(B));
  require(C.cols() == n, "StateSpace: C must have " + std::to_string(n) + " columns, got " + dims(C));
  require(D.rows() == C.rows() && D.cols() == B.cols(),
          "StateSpace: D must be " + std::to_string(C.rows()) + "x" + std::to_string(B.cols()) +
              ", got " + dims(D));
  require(A.allFinite() && B.allFinite() && C.allFinite() && D.allFinite(),
          "StateSpace: matrices must have finite entries");
}

StateSpace StateSpace::gain(const Eigen::MatrixXd& D) {
  return StateSpace(Eigen::MatrixXd(0, 0), Eigen::MatrixXd(0, D.cols()),
                    Eigen::MatrixXd(D.rows(), 0), D);
}

Eigen::VectorXd StateSpace::step(Eigen::VectorXd& x, const Eigen::VectorXd& u) const {
  require(x.size() == states() && u.size() == inputs(), "StateSpace::step: wrong vector sizes");
  Eigen::VectorXd y = C * x + D * u;
  x = A * x + B * u;
  return y;
}

StateSpace series(const StateSpace& first, const StateSpace& second) {
  require(first.outputs() == second.inputs(),
          "series: first has " + std::to_string(first.outputs()) + " outputs, second has " +
              std::to_string(second.inputs()) + " inputs");
  const Eigen::Index n1 = first.states(), n2 = second.states();
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(n1 + n2, n1 + n2);
  A.topLeftCorner(n1, n1) = first.A;
  A.bottomLeftCorner(n2, n1) = second.B * first.C;
  A.bottomRightCorner(n2, n2) = second.A;
  Eigen::MatrixXd B(n1 + n2, first.inputs());
  B.topRows(n1) = first.B;
  B.bottomRows(n2) = second.B * first.D;
  Eigen::MatrixXd C(second.outputs(), n1 + n2);
  C.leftCols(n1) = second.D * first.C;
  C.rightCols(n2) = second.C;
  return StateSpace(std::move(A), std::move(B), std::move(C), second.D * first.D);
}

StateSpace parallel(const StateSpace& g1, const StateSpace& g2, double sign2) {
  require(g1.inputs() == g2.inputs() && g1.outputs() == g2.outputs(),
          "parallel: systems must have the same inputs and outputs");
  const Eigen::Index n1 = g1.states(), n2 = g2.states();
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(n1 + n2, n1 + n2);
  A.topLeftCorner(n1, n1) = g1.A;
  A.bottomRightCorner(n2, n2) = g2.A;
  Eigen::MatrixXd B(n1 + n2, g1.inputs());
  B.topRows(n1) = g1.B;
  B.bottomRows(n2) = g2.B;
  Eigen::MatrixXd C(g1.outputs(), n1 + n2);
  C.leftCols(n1) = g1.C;
  C.rightCols(n2) = sign2 * g2.C;
  return StateSpace(std::move(A), std::move(B), std::move(C), g1.D + sign2 * g2.D);
}

StateSpace feedback(const StateSpace& g, const StateSpace& k, double sign,
                    const InterconnectOptions& opt) {
  require(k.inputs() == g.outputs() && k.outputs() == g.inputs(),
          "feedback: controller must map the plant's " + std::to_string(g.outputs()) +
              " outputs to its " + std::to_string(g.inputs()) + " inputs");
  require(std::isfinite(sign), "feedback: sign must be finite");
  const Eigen::Index m = g.inputs(), ng = g.states(), nk = k.states();
  // u = r + s(C_k x_k + D_k y), y = C x + D u  =>  (I − s D_k D) u = r + s C_k x_k + s D_k C x.
  const Eigen::MatrixXd L = Eigen::MatrixXd::Identity(m, m) - sign * k.D * g.D;
  if (m > 0) {
    Eigen::JacobiSVD<Eigen::MatrixXd> svd(L);
    const auto& sv = svd.singularValues();
    const double rcond = sv(0) > 0 ? sv(sv.size() - 1) / sv(0) : 0.0;
    if (!(rcond >= opt.ill_posed_rcond)) {
      std::ostringstream s;
      s << "feedback: algebraic loop is ill-posed, I - sign*D_k*D_g has reciprocal condition "
        << rcond << " < " << opt.ill_posed_rcond;
      throw IllPosedLoopError(s.str());
    }
  }
  const Eigen::MatrixXd F = m > 0 ? Eigen::MatrixXd(L.fullPivLu().inverse()) : Eigen::MatrixXd(0, 0);
  // u = F r + s F D_k C x + s F C_k x_k.
  const Eigen::MatrixXd Ux = sign * F * k.D * g.C;  // m×ng
  const Eigen::MatrixXd Uk = sign * F * k.C;        // m×nk
  // y = C x + D u.
  const Eigen::MatrixXd Yx = g.C + g.D * Ux, Yk = g.D * Uk, Yr = g.D * F;
  Eigen::MatrixXd A(ng + nk, ng + nk);
  A.topLeftCorner(ng, ng) = g.A + g.B * Ux;
  A.topRightCorner(ng, nk) = g.B * Uk;
  A.bottomLeftCorner(nk, ng) = k.B * Yx;
  A.bottomRightCorner(nk, nk) = k.A + k.B * Yk;
  Eigen::MatrixXd B(ng + nk, m);
  B.topRows(ng) = g.B * F;
  B.bottomRows(nk) = k.B * Yr;
  Eigen::MatrixXd C(g.outputs(), ng + nk);
  C.leftCols(ng) = Yx;
  C.rightCols(nk) = Yk;
  return StateSpace(std::move(A), std::move(B), std::move(C), Yr);
}

StateSpace scale_output(const StateSpace& g, const Eigen::MatrixXd& M) {
  require(M.cols() == g.outputs(), "scale_output: M must have " + std::to_string(g.outputs()) +
                                       " columns, got " + dims(M));
  return StateSpace(g.A, g.B, M * g.C, M * g.D);
}

StateSpace scale_input(const StateSpace& g, const Eigen::MatrixXd& M) {
  require(M.rows() == g.inputs(), "scale_input: M must have " + std::to_string(g.inputs()) +
                                      " rows, got " + dims(M));
  return StateSpace(g.A, g.B * M, g.C, g.D * M);
}

StateSpace stack_outputs(const StateSpace& g1, const StateSpace& g2) {
  require(g1.inputs() == g2.inputs(), "stack_outputs: systems must have the same inputs");
  const Eigen::Index n1 = g1.states(), n2 = g2.states(), p1 = g1.outputs(), p2 = g2.outputs();
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(n1 + n2, n1 + n2);
  A.topLeftCorner(n1, n1) = g1.A;
  A.bottomRightCorner(n2, n2) = g2.A;
  Eigen::MatrixXd B(n1 + n2, g1.inputs());
  B.topRows(n1) = g1.B;
  B.bottomRows(n2) = g2.B;
  Eigen::MatrixXd C = Eigen::MatrixXd::Zero(p1 + p2, n1 + n2);
  C.topLeftCorner(p1, n1) = g1.C;
  C.bottomRightCorner(p2, n2) = g2.C;
  Eigen::MatrixXd D(p1 + p2, g1.inputs());
  D.topRows(p1) = g1.D;
  D.bottomRows(p2) = g2.D;
  return StateSpace(std::move(A), std::move(B), std::move(C), std::move(D));
}

std::vector<Eigen::MatrixXd> impulse_response(const StateSpace& g, int count) {
  require(count >= 0, "impulse_response: count must be >= 0");
  std::vector<Eigen::MatrixXd> h;
  h.reserve(static_cast<std::size_t>(count));
  if (count == 0) return h;
  h.push_back(g.D);
  Eigen::MatrixXd X = g.B;  // A^{k-1} B
  for (int k = 1; k < count; ++k) {
    h.push_back(g.C * X);
    X = g.A * X;
  }
  return h;
}

double spectral_radius(const Eigen::MatrixXd& A) {
  require(A.rows() == A.cols(), "spectral_radius: A must be square, got " + dims(A));
  require(A.allFinite(), "spectral_radius: A must have finite entries");
  if (A.rows() == 0) return 0.0;
  Eigen::EigenSolver<Eigen::MatrixXd> es(A, /*computeEigenvectors=*/false);
  if (es.info() != Eigen::Success)
    throw std::runtime_error("spectral_radius: eigenvalue iteration did not converge");
  return es.eigenvalues().cwiseAbs().maxCoeff();
}

bool is_schur(const Eigen::MatrixXd& A, double margin) {
  require(margin >= 0 && margin < 1, "is_schur: margin must be in [0, 1)");
  return spectral_radius(A) < 1.0 - margin;
}

bool is_controllable(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B,
                     const ControllabilityOptions& opt) {
  const Eigen::Index n = A.rows();
  require(A.cols() == n && B.rows() == n, "is_controllable: A must be n x n and B n x m");
  require(A.allFinite() && B.allFinite(), "is_controllable: entries must be finite");
  if (n == 0) return true;
  Eigen::MatrixXd AB(n, n + B.cols());
  AB << A, B;
  const double scale = AB.jacobiSvd().singularValues()(0);
  if (scale == 0) return false;  // A = 0, B = 0, n > 0
  Eigen::EigenSolver<Eigen::MatrixXd> es(A, false);
  if (es.info() != Eigen::Success)
    throw std::runtime_error("is_controllable: eigenvalue iteration did not converge");
  using CMat = Eigen::MatrixXcd;
  for (Eigen::Index i = 0; i < n; ++i) {
    const std::complex<double> lambda = es.eigenvalues()(i);
    CMat M(n, n + B.cols());
    M.leftCols(n) = A.cast<std::complex<double>>() - lambda * CMat::Identity(n, n);
    M.rightCols(B.cols()) = B.cast<std::complex<double>>();
    const auto sv = M.jacobiSvd().singularValues();
    if (sv(n - 1) < opt.relative_tolerance * scale) return false;
  }
  return true;
}

}  // namespace tubecert::lti
