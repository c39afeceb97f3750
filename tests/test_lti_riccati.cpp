// DARE/LQR and discrete Lyapunov (tubecert/lti/riccati.h): scalar closed forms, residuals on
// seeded random systems, closed-loop stability, and cross-checks against independent methods
// (Riccati value iteration; the Lyapunov series Σ (Aᵀ)^k Q A^k).
#include <boost/test/unit_test.hpp>

#include <Eigen/Dense>
#include <cmath>
#include <random>

#include "tubecert/lti/riccati.h"
#include "tubecert/lti/state_space.h"

using namespace tubecert::lti;
using Eigen::MatrixXd;

namespace {

MatrixXd m1(double x) { return MatrixXd::Constant(1, 1, x); }

MatrixXd random_matrix(std::mt19937& gen, Eigen::Index r, Eigen::Index c) {
  std::normal_distribution<double> N(0.0, 1.0);
  MatrixXd M(r, c);
  for (Eigen::Index i = 0; i < M.size(); ++i) M.data()[i] = N(gen);
  return M;
}

// Riccati value iteration P ← AᵀPA − AᵀPB(R + BᵀPB)⁻¹BᵀPA + Q from P = Q: an independent,
// slowly converging method (linear rate = spectral radius² of the closed loop).
MatrixXd riccati_value_iteration(const MatrixXd& A, const MatrixXd& B, const MatrixXd& Q,
                                 const MatrixXd& R, int steps) {
  MatrixXd P = Q;
  for (int k = 0; k < steps; ++k) {
    const MatrixXd S = R + B.transpose() * P * B;
    const MatrixXd BtPA = B.transpose() * P * A;
    P = A.transpose() * P * A - BtPA.transpose() * S.ldlt().solve(BtPA) + Q;
    P = 0.5 * (P + P.transpose());
  }
  return P;
}

// Positive root of b²p² + (r − a²r − qb²)p − qr = 0, the scalar DARE.
double scalar_dare(double a, double b, double q, double r) {
  const double beta = r - a * a * r - q * b * b;
  return (-beta + std::sqrt(beta * beta + 4 * b * b * q * r)) / (2 * b * b);
}

}  // namespace

BOOST_AUTO_TEST_SUITE(lti_riccati)

BOOST_AUTO_TEST_CASE(scalar_dare_closed_form) {
  struct Case { double a, b, q, r; };
  for (const Case c : {Case{1.2, 0.5, 1.0, 0.055}, Case{0.5, 1.0, 1.0, 1.0}, Case{-2.0, 1.0, 0.1, 3.0},
                       Case{0.9, -0.3, 2.0, 0.01}, Case{3.0, 2.0, 0.0, 1.0}}) {
    BOOST_TEST_CONTEXT("a=" << c.a << " b=" << c.b << " q=" << c.q << " r=" << c.r) {
      const LqrResult res = dlqr(m1(c.a), m1(c.b), m1(c.q), m1(c.r));
      const double p = scalar_dare(c.a, c.b, c.q, c.r);
      const double k = -c.a * c.b * p / (c.r + c.b * c.b * p);
      BOOST_TEST(std::abs(res.P(0, 0) - p) <= 1e-10 * std::max(1.0, p));
      BOOST_TEST(std::abs(res.K(0, 0) - k) <= 1e-10 * std::max(1.0, std::abs(k)));
      BOOST_TEST(std::abs(c.a + c.b * res.K(0, 0)) < 1.0);
      BOOST_TEST(res.residual <= 1e-12);
      BOOST_TEST(res.closed_loop_radius < 1.0);
      // The scalar DARE itself, evaluated directly.
      const double P = res.P(0, 0);
      const double rhs = c.a * c.a * P - c.a * c.a * c.b * c.b * P * P / (c.r + c.b * c.b * P) + c.q;
      BOOST_TEST(std::abs(rhs - P) <= 1e-10 * std::max(1.0, P));
    }
  }
}

BOOST_AUTO_TEST_CASE(reference_example_lqr) {
  // Reference example (docs/reference-example.md): A = [[1, .5], [−.5, −.2]], b = [.5, .5], Q = diag(1, .1), R = 0.055.
  MatrixXd A(2, 2), B(2, 1), Q = MatrixXd::Zero(2, 2);
  A << 1, 0.5, -0.5, -0.2;
  B << 0.5, 0.5;
  Q(0, 0) = 1;
  Q(1, 1) = 0.1;
  const LqrResult res = dlqr(A, B, Q, m1(0.055));
  BOOST_TEST(res.residual <= 1e-12);
  BOOST_TEST(spectral_radius(A + B * res.K) < 1.0);
  const MatrixXd Pv = riccati_value_iteration(A, B, Q, m1(0.055), 2000);
  BOOST_TEST((res.P - Pv).norm() <= 1e-10 * Pv.norm());
  BOOST_TEST(dare_residual(A, B, Q, m1(0.055), res.P) == res.residual);
}

BOOST_AUTO_TEST_CASE(random_stabilisable_systems) {
  std::mt19937 gen(424242);
  for (int n : {2, 3, 5, 8}) {
    for (int m : {1, 2}) {
      for (int rep = 0; rep < 3; ++rep) {
        BOOST_TEST_CONTEXT("n=" << n << " m=" << m << " rep=" << rep) {
          MatrixXd A = random_matrix(gen, n, n);
          A *= (0.6 + 0.4 * rep) / spectral_radius(A);  // radius 0.6, 1.0, 1.4 (unstable)
          const MatrixXd B = random_matrix(gen, n, m);
          const MatrixXd G = random_matrix(gen, n, n);
          const MatrixXd Q = G.transpose() * G + 0.1 * MatrixXd::Identity(n, n);
          const MatrixXd H = random_matrix(gen, m, m);
          const MatrixXd R = H.transpose() * H + 0.5 * MatrixXd::Identity(m, m);
          const LqrResult res = dlqr(A, B, Q, R);
          BOOST_TEST(res.residual <= 1e-9);
          BOOST_TEST(dare_residual(A, B, Q, R, res.P) <= 1e-9);
          BOOST_TEST(spectral_radius(A + B * res.K) < 1.0);
          BOOST_TEST((res.P - res.P.transpose()).norm() <= 1e-12 * res.P.norm());
          BOOST_TEST(Eigen::SelfAdjointEigenSolver<MatrixXd>(res.P).eigenvalues()(0) > 0.0);
          // K is the stated formula of P.
          const MatrixXd K = -(R + B.transpose() * res.P * B).ldlt().solve(B.transpose() * res.P * A);
          BOOST_TEST((K - res.K).norm() <= 1e-10 * std::max(1.0, K.norm()));
          // Independent method.
          const MatrixXd Pv = riccati_value_iteration(A, B, Q, R, 5000);
          BOOST_TEST((res.P - Pv).norm() <= 1e-8 * Pv.norm());
        }
      }
    }
  }
}

BOOST_AUTO_TEST_CASE(unstabilisable_throws) {
  MatrixXd A = MatrixXd::Zero(2, 2), B(2, 1);
  A(0, 0) = 2.0;  // unstable and unreachable
  A(1, 1) = 0.5;
  B << 0, 1;
  BOOST_CHECK_THROW(dlqr(A, B, MatrixXd::Identity(2, 2), m1(1.0)), RiccatiError);
  // Bad input.
  BOOST_CHECK_THROW(dlqr(A, B, MatrixXd::Identity(2, 2), m1(-1.0)), std::invalid_argument);
  MatrixXd Qn = MatrixXd::Identity(2, 2);
  Qn(0, 1) = 0.5;  // not symmetric
  BOOST_CHECK_THROW(dlqr(A, B, Qn, m1(1.0)), std::invalid_argument);
  BOOST_CHECK_THROW(dlqr(A, B, -MatrixXd::Identity(2, 2), m1(1.0)), std::invalid_argument);
  BOOST_CHECK_THROW(dlqr(A, MatrixXd(3, 1), MatrixXd::Identity(2, 2), m1(1.0)), std::invalid_argument);
}

BOOST_AUTO_TEST_CASE(no_inputs_reduces_to_lyapunov) {
  const LqrResult res = dlqr(m1(0.5), MatrixXd(1, 0), m1(3.0), MatrixXd(0, 0));
  BOOST_TEST(res.K.rows() == 0);
  BOOST_TEST(std::abs(res.P(0, 0) - 3.0 / 0.75) <= 1e-12);
  BOOST_CHECK_THROW(dlqr(m1(1.5), MatrixXd(1, 0), m1(3.0), MatrixXd(0, 0)), RiccatiError);
}

BOOST_AUTO_TEST_CASE(lyapunov_scalar_closed_form) {
  for (double a : {0.0, 0.5, -0.9, 0.999}) {
    for (double q : {1.0, 0.3}) {
      const MatrixXd P = dlyap(m1(a), m1(q));
      BOOST_TEST(std::abs(P(0, 0) - q / (1 - a * a)) <= 1e-12 * q / (1 - a * a));
    }
  }
  BOOST_CHECK_THROW(dlyap(m1(1.0), m1(1.0)), UnstableError);
  BOOST_CHECK_THROW(dlyap(m1(-1.5), m1(1.0)), UnstableError);
}

BOOST_AUTO_TEST_CASE(lyapunov_random_schur_matrices) {
  std::mt19937 gen(99);
  for (int n : {1, 2, 4, 7, 12}) {
    for (double radius : {0.3, 0.9, 0.99}) {
      BOOST_TEST_CONTEXT("n=" << n << " radius=" << radius) {
        MatrixXd A = random_matrix(gen, n, n);
        A *= radius / spectral_radius(A);
        const MatrixXd G = random_matrix(gen, n, n);
        const MatrixXd Q = G * G.transpose() + MatrixXd::Identity(n, n);
        const MatrixXd P = dlyap(A, Q);
        BOOST_TEST(dlyap_residual(A, Q, P) <= 1e-12);
        BOOST_TEST((P - P.transpose()).norm() == 0.0);
        // Independent: the series Σ (Aᵀ)^k Q A^k, by doubling (S ← S + MᵀSM, M ← M²).
        MatrixXd S = Q, M = A;
        for (int it = 0; it < 40; ++it) {
          S = S + M.transpose() * S * M;
          M = M * M;
        }
        BOOST_TEST((P - S).norm() <= 1e-9 * S.norm());
        // A non-symmetric right-hand side.
        const MatrixXd Qn = random_matrix(gen, n, n);
        BOOST_TEST(dlyap_residual(A, Qn, dlyap(A, Qn)) <= 1e-12);
      }
    }
  }
}

BOOST_AUTO_TEST_SUITE_END()
