// Characteristic polynomials and Schur–Cohn (see tubecert/exact/charpoly.h).
#include "tubecert/exact/charpoly.h"

#include <Eigen/Eigenvalues>
#include <stdexcept>
#include <string>
#include <utility>

#include "tubecert/limits.h"

namespace tubecert::exact {

FaddeevLeVerrier faddeev_leverrier(const QMatrix& A) {
  if (A.rows() != A.cols())
    throw std::invalid_argument("characteristic_polynomial: matrix is not square");
  const Eigen::Index n = A.rows();
  // B_0 = I; for k = 1..n: c_k = −tr(A B_{k−1})/k, B_k = A B_{k−1} + c_k I (B_n = 0 is not
  // kept). Then det(zI − A) = z^n + c_1 z^{n−1} + … + c_n.
  FaddeevLeVerrier r;
  r.characteristic.resize(n + 1);
  r.characteristic(0) = 1;
  r.adjugate.reserve(static_cast<std::size_t>(n));
  if (n == 0) return r;
  r.adjugate.push_back(QMatrix::Identity(n, n));
  for (Eigen::Index k = 1; k <= n; ++k) {
    check_time_limit("the exact characteristic polynomial (Faddeev-LeVerrier step " + std::to_string(k) + " of " +
                     std::to_string(n) + ")");
    QMatrix AM = A * r.adjugate.back();
    Rational tr = 0;
    for (Eigen::Index i = 0; i < n; ++i) tr += AM(i, i);
    r.characteristic(k) = -tr / Rational(static_cast<long>(k));
    if (k < n) {
      for (Eigen::Index i = 0; i < n; ++i) AM(i, i) += r.characteristic(k);
      r.adjugate.push_back(std::move(AM));
    }
  }
  return r;
}

QVector characteristic_polynomial(const QMatrix& A) { return faddeev_leverrier(A).characteristic; }

bool is_schur_polynomial(const QVector& p_in) {
  if (p_in.size() == 0) throw std::invalid_argument("is_schur_polynomial: empty polynomial");
  if (p_in(0) == 0) throw std::invalid_argument("is_schur_polynomial: leading coefficient is zero");
  // Schur–Cohn: with p(z) = a_0 z^d + … + a_d, all roots lie in |z| < 1 iff |a_d| < |a_0| and
  // the degree-(d−1) polynomial q with q_i = a_0 a_i − a_d a_{d−i} (i = 0..d−1) has all its
  // roots in |z| < 1. Here q(z) = (a_0 p(z) − a_d p*(z))/z with p*(z) = z^d p(1/z). On
  // |z| = 1, |p*(z)| = |p(z)| (real coefficients), so where p ≠ 0 there |a_0 p| > |a_d p*|
  // and by Rouché z·q has as many roots in the disk as p; z·q has the root 0, so q has all
  // d−1 roots inside iff p has all d. A root of p on the circle is a root of p* and hence
  // of q, so it is never lost and the recursion ends with |a_d| = |a_0|. q_0 = a_0² − a_d² > 0.
  QVector p = p_in;
  while (p.size() > 1) {
    const Eigen::Index d = p.size() - 1;
    check_time_limit("the exact Schur-Cohn test (degree " + std::to_string(d) + ")");
    if (abs(p(d)) >= abs(p(0))) return false;
    QVector q(d);
    for (Eigen::Index i = 0; i < d; ++i) q(i) = p(0) * p(i) - p(d) * p(d - i);
    // Scale to monic to keep the numbers small; roots are unchanged (q(0) > 0).
    const Rational lead = q(0);
    for (Eigen::Index i = 0; i < d; ++i) q(i) /= lead;
    p = q;
  }
  return true;
}

bool is_schur_stable(const QMatrix& A) { return is_schur_polynomial(characteristic_polynomial(A)); }

Rational evaluate_polynomial(const QVector& p, const Rational& x) {
  Rational acc = 0;
  for (Eigen::Index i = 0; i < p.size(); ++i) acc = acc * x + p(i);
  return acc;
}

double spectral_radius_double(const QMatrix& A) {
  if (A.rows() != A.cols())
    throw std::invalid_argument("spectral_radius_double: matrix is not square");
  if (A.rows() == 0) return 0.0;
  Eigen::EigenSolver<Eigen::MatrixXd> es(to_double(A), /*computeEigenvectors=*/false);
  return es.eigenvalues().cwiseAbs().maxCoeff();
}

}  // namespace tubecert::exact
