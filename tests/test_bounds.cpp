// Theorem bounds (docs/method.md §2.5): the H1 construction, cross-checks of the ℓ1 norms against
// direct simulation of the difference equations, and the absent-quantity logic.
#include <boost/test/unit_test.hpp>

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <cmath>
#include <random>

#include "tubecert/adaptive/bounds.h"
#include "test_polytope_util.h"
#include "tubecert/io/problem_file.h"

using namespace tubecert;
using tubecert::test::qq;

namespace {

Problem reference() { return io::load_problem(std::string(TUBECERT_SOURCE_DIR) + "/examples/reference.yaml"); }

// Exact c0ᵀ (zI − A)⁻¹ b at a rational z.
Rational c0_H_at(const QMatrix& A, const QVector& b, const QVector& c0, const Rational& z) {
  const Eigen::Index n = A.rows();
  QMatrix M = z * QMatrix::Identity(n, n) - A;
  QVector s = Eigen::FullPivLU<QMatrix>(M).solve(b);
  return c0.dot(s);
}

// Impulse response of the reference loop's G(z) = H(z)(1 − C(z)) with the first-order filter
// (M7), by running the difference equations directly: v = δ, u_a = (1−ω)u_a⁻ + ω v,
// x+ = A_m x + b (v − u_a) (the input of H is (1 − C) v).
Eigen::VectorXd G_l1_by_simulation(const Eigen::MatrixXd& Am, const Eigen::VectorXd& b, double omega,
                                   int steps) {
  const Eigen::Index n = Am.rows();
  Eigen::VectorXd x = Eigen::VectorXd::Zero(n), sum = Eigen::VectorXd::Zero(n);
  double ua = 0;
  for (int k = 0; k < steps; ++k) {
    double v = k == 0 ? 1.0 : 0.0;
    ua = (1 - omega) * ua + omega * v;
    sum += x.cwiseAbs();  // output y(k) = x(k) (H has no feedthrough)
    x = Am * x + b * (v - ua);
  }
  return sum;
}

// Assumption A2's left-hand side 4 n a c1² (M13) for the reference problem, derived without
// compute_bounds: P from the Lyapunov equation P = A_mᵀ P A_m + 2 I (R = I) solved through the
// Kronecker form, σ² = λ_max(A_mᵀ P A_m), τ = 2 (σ² + 1) bᵀPb / λ_min(P) (M11),
// ρ_max = 4 (2 · 0.05² + 0.2²) = 0.18, a = (e^{τ ρ_max} − 1)/2, ‖G‖ by direct simulation,
// Lθ = max ‖θ‖₁ over Θ = 0.1, λθ = ‖G‖ Lθ, c1 = λθ / (1 − λθ). Worked out: σ² ≈ 7.087,
// τ ≈ 33.91, a ≈ 223.4, ‖G‖ ≈ 0.0825, c1 ≈ 0.00832, so 4 n a c1² ≈ 0.124 < 1: A2 holds.
double reference_assumption2_lhs() {
  Eigen::Matrix2d A;
  A << 1.0, 0.5, -0.5, -0.2;
  const Eigen::Vector2d b(0.5, 0.5);
  // vec(Aᵀ P A) = (Aᵀ ⊗ Aᵀ) vec(P) (column-major vec).
  Eigen::Matrix4d K;
  for (int i = 0; i < 2; ++i)
    for (int j = 0; j < 2; ++j) K.block<2, 2>(2 * i, 2 * j) = A(j, i) * A.transpose();
  Eigen::Vector4d q;
  q << 2, 0, 0, 2;
  const Eigen::Vector4d p = (Eigen::Matrix4d::Identity() - K).fullPivLu().solve(q);
  Eigen::Matrix2d P;
  P << p(0), p(2), p(1), p(3);
  const double sigma2 = Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>(A.transpose() * P * A).eigenvalues().maxCoeff();
  const double lmin = Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>(P).eigenvalues().minCoeff();
  const double tau = 2 * (sigma2 + 1) * b.dot(P * b) / lmin;
  const double a = (std::exp(tau * 0.18) - 1) / 2;
  const double G = G_l1_by_simulation(A, b, 0.95, 5000).maxCoeff();
  const double lambda_theta = G * 0.1;
  const double c1 = lambda_theta / (1 - lambda_theta);
  return 4 * 2 * a * c1 * c1;
}

}  // namespace

BOOST_AUTO_TEST_CASE(c0_puts_the_zeros_of_c0H_where_cbar_puts_them) {
  std::mt19937 rng(7);
  std::uniform_int_distribution<int> d(-9, 9);
  for (int trial = 0; trial < 20; ++trial) {
    const int n = 2 + trial % 3;
    QMatrix A(n, n);
    QVector b(n);
    for (int i = 0; i < n; ++i) {
      b(i) = qq(d(rng), 4);
      for (int j = 0; j < n; ++j) A(i, j) = qq(d(rng), 10);
    }
    // c̄ with roots 1/2, −1/3, 1/5 (first n−1 of them): monic, highest degree first.
    const Rational roots[] = {Rational(1, 2), Rational(-1, 3), Rational(1, 5)};
    std::vector<Rational> cb{1};
    for (int r = 0; r < n - 1; ++r) {
      std::vector<Rational> next(cb.size() + 1, Rational(0));
      for (size_t k = 0; k < cb.size(); ++k) {
        next[k] += cb[k];
        next[k + 1] -= roots[r] * cb[k];
      }
      cb = next;
    }
    QVector cbar(n);
    for (int k = 0; k < n; ++k) cbar(k) = cb[k];
    QMatrix N = h1_numerator_matrix(A, b);
    if (Eigen::FullPivLU<QMatrix>(N).rank() < n) {
      BOOST_CHECK_THROW(h1_c0(A, b, cbar), std::invalid_argument);
      continue;
    }
    QVector c0 = h1_c0(A, b, cbar);
    BOOST_CHECK((QVector(N.transpose() * c0) - cbar).isZero());
    for (int r = 0; r < n - 1; ++r) {
      // A root of c̄ that is not an eigenvalue of A must be a zero of c0ᵀH exactly.
      QMatrix M = roots[r] * QMatrix::Identity(n, n) - A;
      if (Eigen::FullPivLU<QMatrix>(M).rank() < n) continue;
      BOOST_CHECK(c0_H_at(A, b, c0, roots[r]) == 0);
    }
    // Away from the roots, c0ᵀH(z) = c̄(z)/det(zI − A): check at z = 3.
    Rational z = 3, cbar_z = 0, det = Eigen::FullPivLU<QMatrix>(QMatrix(z * QMatrix::Identity(n, n) - A)).determinant();
    for (int k = 0; k < n; ++k) cbar_z = cbar_z * z + cbar(k);
    BOOST_CHECK_MESSAGE(c0_H_at(A, b, c0, z) == cbar_z / det, "n=" << n << " lhs=" << c0_H_at(A, b, c0, z) << " rhs=" << cbar_z / det << " det=" << det);
  }
}

BOOST_AUTO_TEST_CASE(h1_numerator_matrix_rejects_bad_sizes) {
  QMatrix A = QMatrix::Identity(2, 2);
  QVector b(3);
  b << 1, 2, 3;
  BOOST_CHECK_THROW(h1_numerator_matrix(A, b), std::invalid_argument);
}

BOOST_AUTO_TEST_CASE(reference_G_norm_matches_direct_simulation) {
  Problem p = reference();
  TheoremBounds B = compute_bounds(p);
  Eigen::VectorXd rows = G_l1_by_simulation(B.A_m, to_double(p.b), 0.95, 5000);
  const double sim = rows.maxCoeff();
  // The certified value is an upper bound within its error of the true norm; the 5000-step
  // sum is a lower bound missing a tail of order 0.6^5000 (A_m's spectral radius ≈ 0.63).
  BOOST_CHECK_LE(sim, B.G.value + 1e-12);
  BOOST_CHECK_GE(sim, B.G.value - B.G.error - 1e-9);
  BOOST_CHECK_LE(B.G.error, 1e-9);
}

BOOST_AUTO_TEST_CASE(reference_identities_between_terms) {
  Problem p = reference();
  TheoremBounds B = compute_bounds(p);
  // H k_g (C − 1) = −k_g G: built through different compositions, same norm.
  BOOST_CHECK_CLOSE(B.H_kg_C_minus_1.value, std::abs(B.k_g) * B.G.value, 1e-6);
  // The first-order filter with 0 < ω ≤ 1 has a non-negative impulse response summing to C(1) = 1.
  BOOST_CHECK_CLOSE(B.C.value, 1.0, 1e-7);
  // k_g = 1/(cᵀ(I − A)⁻¹b) for the reference A, b, c: (I−A) = [[0,−.5],[.5,1.2]], det = 1/4,
  // (I−A)⁻¹ b = [[1.2,.5],[−.5,0]]·4·[.5,.5] = [3.4, −1], so k_g = 1/3.4 = 5/17.
  BOOST_CHECK(B.k_g_exact == Rational(5, 17));
  // The biproper filter makes H1 improper by exactly one tap; H H1 stays proper.
  BOOST_CHECK_EQUAL(B.H1.noncausal_taps, 1);
  BOOST_CHECK_EQUAL(B.H_H1.noncausal_taps, 0);
  // λθ, λξ as defined in (M10); c1, c2 (M12); γ0* (M13) recomputed from the reported parts.
  BOOST_CHECK_CLOSE(B.lambda_theta, B.G.value * 0.1, 1e-9);
  BOOST_CHECK_CLOSE(B.lambda_xi, B.G.value * 0.2, 1e-9);
  BOOST_REQUIRE(B.c1.value && B.c2.value);
  BOOST_CHECK_CLOSE(*B.c1.value, B.lambda_theta / (1 - B.lambda_theta), 1e-9);
  BOOST_CHECK_CLOSE(B.rho_max, 4 * (0.05 * 0.05 * 2 + 0.2 * 0.2), 1e-9);
  // x_in: the free response of A_m from the vertices of X starts at ‖x0‖∞ = 5.
  BOOST_CHECK_GE(B.x_in, 5.0);
  // Assumption A2 holds on the reference problem (derived independently above), so γ0*
  // exists and the (M18) total is the sum of its terms. (A case where A2 fails:
  // strictly_proper_filter_keeps_H1_causal.)
  const double lhs = reference_assumption2_lhs();
  BOOST_TEST(lhs < 1.0);
  BOOST_TEST(B.assumption2_holds);
  BOOST_REQUIRE(B.assumption2_lhs.value);
  BOOST_CHECK_CLOSE(*B.assumption2_lhs.value, lhs, 1e-5);
  BOOST_REQUIRE(B.gamma0_star.value);
  BOOST_TEST(B.gamma0_star.reason.empty());
  const double a = *B.a.value, c1 = *B.c1.value, c2 = *B.c2.value;
  const double g = std::sqrt(a * (1 + 8 * c2 * c2) / (1 - 8 * a * c1 * c1));
  BOOST_CHECK_CLOSE(*B.gamma0_star.value, g, 1e-9);
  BOOST_REQUIRE(B.modeling_error.total.value);
  const auto& M = B.modeling_error;
  BOOST_CHECK_CLOSE(*M.total.value,
                    *M.reference_term.value + *M.h_h1_term.value + *M.lambda_term.value + *M.xi_term.value,
                    1e-9);
  // LQR gains stabilise both models (u = K x).
  for (const auto* L : {&B.lqr, &B.lqr_l1}) {
    Eigen::VectorXd bb = L == &B.lqr ? to_double(p.b) : B.b_l1;
    Eigen::MatrixXd AK = B.A_m + bb * L->K;
    BOOST_CHECK_LT(AK.eigenvalues().cwiseAbs().maxCoeff(), 1.0);
  }
}

BOOST_AUTO_TEST_CASE(strictly_proper_filter_keeps_H1_causal) {
  Problem p = reference();
  // C(z) = ω z⁻¹ / (1 − (1−ω) z⁻¹): s+ = (1−ω)s + ω v, u_a = s. C(1) = ω/ω = 1.
  const Rational w(19, 20);
  p.filter.kind = FilterSpec::Kind::StateSpace;
  p.filter.Ac = QMatrix::Constant(1, 1, 1 - w);
  p.filter.bc = QVector::Constant(1, w);
  p.filter.cc = QVector::Constant(1, 1);
  p.filter.dc = 0;
  // This filter makes Assumption A2 fail on the reference plant, so γ0* does not exist;
  // evaluate at a given γ0 (flagged as not guaranteed) to reach γ2.
  BoundsOptions o;
  o.gamma0 = 100;
  TheoremBounds B = compute_bounds(p, o);
  BOOST_CHECK(!B.assumption2_holds);
  BOOST_CHECK(!B.gamma0_star.value);
  BOOST_CHECK(!B.gamma0_star.reason.empty());
  BOOST_CHECK(B.gamma0.value && !B.gamma0.reason.empty());
  BOOST_CHECK_EQUAL(B.H1.noncausal_taps, 0);
  BOOST_CHECK_MESSAGE(B.gamma2.value, B.gamma2.reason);
  BOOST_CHECK_MESSAGE(B.gamma2.reason.empty(), B.gamma2.reason);
}

BOOST_AUTO_TEST_CASE(lambda_theta_at_least_one_leaves_later_bounds_undefined) {
  Problem p = reference();
  // Θ so wide that λθ = ‖G‖ Lθ ≥ 1.
  p.theta_lo = QVector::Constant(2, Rational(-1000));
  p.theta_hi = QVector::Constant(2, Rational(1000));
  TheoremBounds B = compute_bounds(p);
  BOOST_CHECK(!B.lambda_condition_holds);
  BOOST_CHECK(!B.c1.value);
  BOOST_CHECK(!B.gamma0_star.value);
  BOOST_CHECK(!B.modeling_error.total.value);
  BOOST_CHECK(B.modeling_error.total.reason.find("lambda_theta") != std::string::npos);
  BOOST_CHECK(!B.assumption2_holds);
}

BOOST_AUTO_TEST_CASE(requested_gamma0_below_gamma0_star_is_refused) {
  Problem p = reference();
  TheoremBounds B0 = compute_bounds(p);
  // A2 holds on the reference problem (reference_assumption2_lhs() ≈ 0.124 < 1), so γ0* exists.
  BOOST_REQUIRE(B0.gamma0_star.value);
  BOOST_REQUIRE(B0.modeling_error.total.value);
  BoundsOptions o;
  o.gamma0 = 0.5 * *B0.gamma0_star.value;
  TheoremBounds B = compute_bounds(p, o);
  BOOST_CHECK(!B.gamma0.value);
  BOOST_CHECK(!B.modeling_error.total.value);
  o.gamma0 = 2 * *B0.gamma0_star.value;
  TheoremBounds B2 = compute_bounds(p, o);
  BOOST_REQUIRE(B2.modeling_error.total.value);
  BOOST_CHECK_GT(*B2.modeling_error.total.value, *B0.modeling_error.total.value);
}
