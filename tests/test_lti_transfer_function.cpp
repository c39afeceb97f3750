// Polynomials and transfer functions (tubecert/lti/transfer_function.h): realisation round
// trips, relative degree, improper input, characteristic polynomials, roots, and the value of
// the transfer function against C (zI − A)⁻¹ B + D evaluated directly.
#include <boost/test/unit_test.hpp>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <complex>
#include <random>

#include "tubecert/lti/transfer_function.h"

using namespace tubecert::lti;
using Eigen::MatrixXd;
using cd = std::complex<double>;

namespace {

MatrixXd random_matrix(std::mt19937& gen, Eigen::Index r, Eigen::Index c) {
  std::normal_distribution<double> N(0.0, 1.0);
  MatrixXd M(r, c);
  for (Eigen::Index i = 0; i < M.size(); ++i) M.data()[i] = N(gen);
  return M;
}

// Same rational function up to a common scale: compare after normalising den to monic.
void check_same_tf(const TransferFunction& a, const TransferFunction& b, double tol) {
  BOOST_TEST(a.den.degree() == b.den.degree());
  BOOST_TEST(a.num.degree() == b.num.degree());
  const double la = a.den.leading(), lb = b.den.leading();
  for (int k = 0; k <= a.den.degree(); ++k)
    BOOST_TEST(std::abs(a.den.coefficient(k) / la - b.den.coefficient(k) / lb) <= tol);
  for (int k = 0; k <= std::max(a.num.degree(), 0); ++k)
    BOOST_TEST(std::abs(a.num.coefficient(k) / la - b.num.coefficient(k) / lb) <= tol);
}

cd direct_eval(const StateSpace& g, int i, int j, cd z) {
  const Eigen::Index n = g.states();
  const Eigen::MatrixXcd M = z * Eigen::MatrixXcd::Identity(n, n) - g.A.cast<cd>();
  const Eigen::VectorXcd x = M.lu().solve(g.B.col(j).cast<cd>());
  return g.C.row(i).cast<cd>().dot(x) + g.D(i, j);  // dot conjugates the first argument (real)
}

}  // namespace

BOOST_AUTO_TEST_SUITE(lti_transfer_function)

BOOST_AUTO_TEST_CASE(polynomial_basics) {
  const Polynomial p({1.0, 0.0, -1.0});  // z² − 1
  BOOST_TEST(p.degree() == 2);
  BOOST_TEST(p.eval(3.0) == 8.0);
  BOOST_TEST(std::abs(p.eval(cd(0, 1)) - cd(-2, 0)) == 0.0);
  const Polynomial q = Polynomial({1.0, -1.0}) * Polynomial({1.0, 1.0});
  BOOST_TEST(q.coeffs == p.coeffs);
  BOOST_TEST((p - q).degree() == -1);
  BOOST_TEST((p + Polynomial({2.0})).coeffs == std::vector<double>({1.0, 0.0, 1.0}));
  BOOST_TEST(Polynomial({0.0, 0.0, 3.0, 1.0}).degree() == 1);
  BOOST_TEST(Polynomial({0.0, 0.0, 3.0, 1.0}).leading() == 3.0);
  BOOST_TEST(Polynomial({1e-20, 2.0}).trim(1e-15).degree() == 0);
  BOOST_TEST(Polynomial().degree() == -1);
  BOOST_TEST((Polynomial({2.0, 4.0}).monic().coeffs == std::vector<double>({1.0, 2.0})));
  BOOST_CHECK_THROW(Polynomial({0.0}).monic(), std::invalid_argument);
}

BOOST_AUTO_TEST_CASE(roots_of_known_polynomials) {
  const std::vector<cd> roots{cd(1, 0), cd(-2, 0), cd(0.5, 0.3), cd(0.5, -0.3)};
  const Polynomial p = Polynomial::from_roots(roots);
  BOOST_TEST(p.degree() == 4);
  BOOST_TEST(p.leading() == 1.0);
  auto found = p.roots();
  BOOST_REQUIRE_EQUAL(found.size(), roots.size());
  for (const cd& r : roots) {
    double best = INFINITY;
    for (const cd& f : found) best = std::min(best, std::abs(f - r));
    BOOST_TEST(best <= 1e-12);
    BOOST_TEST(std::abs(p.eval(r)) <= 1e-13);
  }
  // (z − 0.5)² · 3: roots with multiplicity (accuracy ~ sqrt(u) for a double root).
  const auto d = (Polynomial({1.0, -0.5}) * Polynomial({1.0, -0.5}) * 3.0).roots();
  BOOST_REQUIRE_EQUAL(d.size(), 2u);
  for (const cd& f : d) BOOST_TEST(std::abs(f - 0.5) <= 1e-7);
  BOOST_TEST(Polynomial({5.0}).roots().empty());
}

BOOST_AUTO_TEST_CASE(characteristic_polynomial_of_companion_is_exact) {
  // Companion with first row −a1..−an: det(zI − A) = z^4 + a1 z³ + … + a4, exactly.
  const std::vector<double> a{0.25, -1.5, 0.125, 2.0};
  MatrixXd A = MatrixXd::Zero(4, 4);
  for (int j = 0; j < 4; ++j) A(0, j) = -a[static_cast<std::size_t>(j)];
  for (int i = 1; i < 4; ++i) A(i, i - 1) = 1.0;
  const Polynomial p = characteristic_polynomial(A);
  BOOST_TEST(p.coeffs == std::vector<double>({1.0, 0.25, -1.5, 0.125, 2.0}));
  BOOST_TEST(characteristic_polynomial(MatrixXd(0, 0)).coeffs == std::vector<double>({1.0}));
  MatrixXd T(2, 2);
  T << 1, 0.5, -0.5, -0.2;  // reference example: z² − 0.8 z + 0.05
  const Polynomial pt = characteristic_polynomial(T);
  BOOST_TEST(std::abs(pt.coefficient(1) + 0.8) <= 1e-15);
  BOOST_TEST(std::abs(pt.coefficient(0) - 0.05) <= 1e-15);
}

BOOST_AUTO_TEST_CASE(characteristic_polynomial_of_random_matrices) {
  std::mt19937 gen(5);
  for (int n : {1, 3, 6, 9}) {
    const MatrixXd A = random_matrix(gen, n, n);
    const Polynomial p = characteristic_polynomial(A);
    BOOST_TEST(p.degree() == n);
    BOOST_TEST(p.leading() == 1.0);
    // Independent: the coefficients from the eigenvalues, Π (z − λ_i); and Cayley–Hamilton.
    Eigen::EigenSolver<MatrixXd> es(A, false);
    std::vector<cd> ev(es.eigenvalues().data(), es.eigenvalues().data() + n);
    const Polynomial q = Polynomial::from_roots(ev);
    for (int k = 0; k < n; ++k)
      BOOST_TEST(std::abs(p.coefficient(k) - q.coefficient(k)) <= 1e-10 * std::pow(A.norm() + 1, n - k));
    MatrixXd PA = MatrixXd::Zero(n, n);  // Horner in A
    for (double c : p.coeffs) PA = PA * A + c * MatrixXd::Identity(n, n);
    BOOST_TEST(PA.norm() <= 1e-10 * std::pow(A.norm() + 1, n));
  }
}

BOOST_AUTO_TEST_CASE(relative_degree_and_improper) {
  const TransferFunction strictly(Polynomial({2.0, 1.0}), Polynomial({1.0, 0.3, -0.1, 0.2}));
  BOOST_TEST(strictly.relative_degree() == 2);
  BOOST_TEST(strictly.proper());
  BOOST_TEST(strictly.strictly_proper());
  const TransferFunction bi(Polynomial({0.95, 0.0}), Polynomial({1.0, -0.05}));
  BOOST_TEST(bi.relative_degree() == 0);
  BOOST_TEST(bi.proper());
  BOOST_TEST(!bi.strictly_proper());
  const TransferFunction improper(Polynomial({1.0, 0.0, 0.0, 1.0}), Polynomial({1.0, 0.5}));
  BOOST_TEST(improper.relative_degree() == -2);
  BOOST_TEST(!improper.proper());
  try {
    realize(improper);
    BOOST_FAIL("realize() of an improper transfer function must throw");
  } catch (const ImproperError& e) {
    BOOST_TEST(std::string(e.what()).find("not proper: relative degree -2") != std::string::npos);
  }
  BOOST_CHECK_THROW(realize(improper), std::domain_error);
  BOOST_CHECK_THROW(realize(TransferFunction(Polynomial({1.0}), Polynomial({0.0}))), std::invalid_argument);
}

BOOST_AUTO_TEST_CASE(realize_then_back_round_trip) {
  const std::vector<TransferFunction> cases{
      TransferFunction(Polynomial({0.5}), Polynomial({1.0, -0.6})),                    // strictly proper, n = 1
      TransferFunction(Polynomial({0.95, 0.0}), Polynomial({1.0, -0.05})),             // (M7), ω = 0.95
      TransferFunction(Polynomial({2.0, -1.0, 0.5}), Polynomial({4.0, 0.4, -0.8})),    // biproper, non-monic den
      TransferFunction(Polynomial({1.0, 0.0}), Polynomial({1.0, 0.0, 0.0, 0.125})),    // relative degree 2
      TransferFunction(Polynomial({3.0}), Polynomial({2.0})),                          // static gain 1.5
  };
  for (std::size_t c = 0; c < cases.size(); ++c) {
    BOOST_TEST_CONTEXT("case " << c) {
      const StateSpace g = realize(cases[c]);
      BOOST_TEST(g.states() == cases[c].den.degree());
      const TransferFunction back = to_transfer_function(g);
      check_same_tf(back, cases[c], 1e-14);
      BOOST_TEST(back.relative_degree() == cases[c].relative_degree());
      for (cd z : {cd(2.0, 0.5), cd(-1.5, 1.0), cd(0.3, -2.0)})
        BOOST_TEST(std::abs(direct_eval(g, 0, 0, z) - cases[c].eval(z)) <= 1e-12 * std::abs(cases[c].eval(z)) + 1e-14);
    }
  }
}

BOOST_AUTO_TEST_CASE(to_transfer_function_of_mimo_entries) {
  std::mt19937 gen(3);
  const StateSpace g(random_matrix(gen, 4, 4) * 0.3, random_matrix(gen, 4, 2), random_matrix(gen, 3, 4),
                     random_matrix(gen, 3, 2));
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 2; ++j) {
      const TransferFunction tf = to_transfer_function(g, i, j);
      BOOST_TEST(tf.den.degree() == 4);
      for (cd z : {cd(1.7, 0.2), cd(-0.4, 1.1)})
        BOOST_TEST(std::abs(tf.eval(z) - direct_eval(g, i, j, z)) <= 1e-11 * (1 + std::abs(tf.eval(z))));
      // realize() of it has the same impulse response.
      const auto h1 = impulse_response(realize(tf), 12);
      const auto h2 = impulse_response(g, 12);
      for (int k = 0; k < 12; ++k)
        BOOST_TEST(std::abs(h1[static_cast<std::size_t>(k)](0, 0) - h2[static_cast<std::size_t>(k)](i, j)) <= 1e-10);
    }
  BOOST_CHECK_THROW(to_transfer_function(g, 3, 0), std::invalid_argument);
  BOOST_CHECK_THROW(to_transfer_function(g, 0, -1), std::invalid_argument);
  // Strictly proper entry with cᵀb = 0 exactly: relative degree 2 is seen.
  MatrixXd A(2, 2), B(2, 1), C(1, 2);
  A << 0.5, 0, 1, 0.3;
  B << 1, 0;
  C << 0, 1;
  BOOST_TEST(to_transfer_function(StateSpace(A, B, C, MatrixXd::Zero(1, 1))).relative_degree() == 2);
}

BOOST_AUTO_TEST_CASE(filter_from_z_inverse_M7) {
  // C(z) = ω / (1 + (ω − 1) z⁻¹): impulse response ω (1 − ω)^k, C(1) = 1.
  const double w = 0.95;
  const TransferFunction tf = TransferFunction::from_z_inverse({w}, {1.0, w - 1.0});
  BOOST_TEST(tf.relative_degree() == 0);
  BOOST_TEST(std::abs(tf.eval(cd(1.0, 0.0)) - 1.0) <= 1e-15);
  const auto h = impulse_response(realize(tf), 8);
  for (int k = 0; k < 8; ++k)
    BOOST_TEST(std::abs(h[static_cast<std::size_t>(k)](0, 0) - w * std::pow(1 - w, k)) <= 1e-15);
  // Strictly proper: (0.5 z⁻¹) / (1 − 0.6 z⁻¹) = 0.5 / (z − 0.6).
  const TransferFunction sp = TransferFunction::from_z_inverse({0.0, 0.5}, {1.0, -0.6});
  BOOST_TEST(sp.relative_degree() == 1);
  BOOST_CHECK_THROW(TransferFunction::from_z_inverse({1.0}, {0.0}), std::invalid_argument);
}

BOOST_AUTO_TEST_SUITE_END()
