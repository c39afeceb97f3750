// Contraction certificates (tubecert/lti/contraction.h): the certified inequality is checked
// on random vectors, ρ can never beat the spectral radius, unstable matrices get no
// certificate, and the certified eigenvalue bound holds on planted spectra. Also the two-sided
// ℓ1 norm of improper transfer functions against closed forms.
#include <boost/test/unit_test.hpp>

#include <Eigen/Dense>
#include <cmath>
#include <random>

#include "tubecert/lti/contraction.h"
#include "tubecert/lti/l1_norm.h"
#include "tubecert/lti/state_space.h"

using namespace tubecert::lti;
using Eigen::MatrixXd;
using Eigen::VectorXd;

namespace {

MatrixXd random_matrix(std::mt19937& gen, Eigen::Index r, Eigen::Index c) {
  std::normal_distribution<double> N(0.0, 1.0);
  MatrixXd M(r, c);
  for (Eigen::Index i = 0; i < M.size(); ++i) M.data()[i] = N(gen);
  return M;
}

MatrixXd random_orthogonal(std::mt19937& gen, Eigen::Index n) {
  return Eigen::HouseholderQR<MatrixXd>(random_matrix(gen, n, n)).householderQ();
}

}  // namespace

BOOST_AUTO_TEST_SUITE(lti_contraction)

BOOST_AUTO_TEST_CASE(certificate_holds_on_random_vectors) {
  std::mt19937 gen(31);
  for (int n : {1, 2, 4, 8}) {
    for (double radius : {0.3, 0.9, 0.99}) {
      MatrixXd A = random_matrix(gen, n, n);
      A *= radius / spectral_radius(A);
      for (double r : {1.0, radius + 0.5 * (1 - radius)}) {
        BOOST_TEST_CONTEXT("n=" << n << " radius=" << radius << " r=" << r) {
          const auto cert = certify_contraction(A, r);
          BOOST_REQUIRE(cert.has_value());
          BOOST_TEST(cert->rho < 1.0);
          BOOST_TEST(cert->rho >= radius * (1 - 1e-12));  // ‖A^k‖ ≥ ρ(A)^k: cannot beat it
          BOOST_TEST(cert->lambda_min_lower > 0.0);
          const Eigen::SelfAdjointEigenSolver<MatrixXd> es(cert->P);
          BOOST_TEST(cert->lambda_min_lower <= es.eigenvalues()(0));
          BOOST_TEST(cert->lambda_max_upper >= es.eigenvalues()(n - 1));
          for (int t = 0; t < 50; ++t) {
            const VectorXd x = random_matrix(gen, n, 1);
            const double px = std::sqrt(x.dot(cert->P * x)), pax = std::sqrt((A * x).dot(cert->P * (A * x)));
            BOOST_TEST(pax <= cert->rho * px * (1 + 1e-12));
            BOOST_TEST(p_norm_upper(*cert, x) >= px);
            // |cᵀx| <= ‖c‖_{P⁻¹} ‖x‖_P
            const VectorXd c = random_matrix(gen, n, 1);
            BOOST_TEST(std::abs(c.dot(x)) <= dual_norm_upper(*cert, c) * px * (1 + 1e-12));
            BOOST_TEST(dual_norm_upper(*cert, c) >= std::sqrt(c.dot(cert->P.llt().solve(c))));
          }
        }
      }
    }
  }
}

BOOST_AUTO_TEST_CASE(no_certificate_for_unstable_or_invalid) {
  MatrixXd A(2, 2);
  A << 1.0, 0.1, 0.0, 0.5;  // eigenvalue 1
  BOOST_TEST(!certify_contraction(A, 1.0).has_value());
  BOOST_TEST(!certify_contraction(2.0 * A, 1.0).has_value());
  MatrixXd S(1, 1);
  S << 0.8;
  BOOST_TEST(!certify_contraction(S, 0.7).has_value());  // r below the spectral radius
  BOOST_TEST(certify_contraction(S, 0.9).has_value());
  BOOST_CHECK_THROW(certify_contraction(S, 0.0), std::invalid_argument);
  BOOST_CHECK_THROW(certify_contraction(S, 1.5), std::invalid_argument);
  BOOST_CHECK_THROW(certify_contraction(MatrixXd(2, 3), 1.0), std::invalid_argument);
  const auto empty = certify_contraction(MatrixXd(0, 0), 1.0);
  BOOST_REQUIRE(empty.has_value());
  BOOST_TEST(empty->rho == 0.0);
}

BOOST_AUTO_TEST_CASE(certified_eigenvalue_lower_bound_on_planted_spectra) {
  std::mt19937 gen(37);
  for (int n : {1, 3, 6}) {
    const MatrixXd Q = random_orthogonal(gen, n);
    VectorXd d(n);
    for (int i = 0; i < n; ++i) d(i) = 0.5 + i;  // λmin = 0.5
    const MatrixXd M = Q * d.asDiagonal() * Q.transpose();
    const auto low = certified_min_eigenvalue_lower(M, 0.0, 0.5);
    BOOST_REQUIRE(low.has_value());
    BOOST_TEST(*low <= 0.5);
    BOOST_TEST(*low >= 0.4);  // first shift 0.9·0.5 minus tiny margins
    // An error allowance larger than λmin: nothing can be proven.
    BOOST_TEST(!certified_min_eigenvalue_lower(M, 0.6, 0.5).has_value());
    // Indefinite and singular matrices: no positive bound.
    d(0) = -1e-3;
    BOOST_TEST(!certified_min_eigenvalue_lower(Q * d.asDiagonal() * Q.transpose(), 0.0, 1.0).has_value());
    d(0) = 0.0;
    BOOST_TEST(!certified_min_eigenvalue_lower(Q * d.asDiagonal() * Q.transpose(), 0.0, 1.0).has_value());
  }
}

BOOST_AUTO_TEST_CASE(two_sided_norm_of_improper_transfer_functions) {
  // H = z² / (z − 0.5) = z + 0.5 + 0.25/(z − 0.5):
  // two-sided taps: 1 at time −1, then 0.5, then 0.25·0.5^{k−1}: Σ = 1 + 0.5 + 0.5 = 2.
  const TransferFunction h(Polynomial({1.0, 0.0, 0.0}), Polynomial({1.0, -0.5}));
  const auto r = l1_norm_two_sided(h);
  BOOST_TEST(r.non_causal_taps == 1);
  BOOST_TEST(r.norm.lower <= 2.0);
  BOOST_TEST(r.norm.value >= 2.0);
  BOOST_TEST(r.norm.value - 2.0 <= 1e-9);
  // Proper input: same as l1_norm, no non-causal taps.
  const TransferFunction p(Polynomial({0.5}), Polynomial({1.0, 0.6}));  // 0.5/(z + 0.6), alternating
  const auto rp = l1_norm_two_sided(p);
  BOOST_TEST(rp.non_causal_taps == 0);
  BOOST_TEST(std::abs(rp.norm.value - 0.5 / 0.4) <= 1e-9);
  // Pure advance z²: taps 1 at time −2; FIR after shifting.
  const auto ra = l1_norm_two_sided(TransferFunction(Polynomial({-3.0, 0.0, 0.0}), Polynomial({1.0})));
  BOOST_TEST(ra.non_causal_taps == 2);
  BOOST_TEST(ra.norm.value == 3.0);
  BOOST_TEST(ra.norm.exact);
}

BOOST_AUTO_TEST_SUITE_END()
