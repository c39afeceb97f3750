// State-space systems and interconnections (tubecert/lti/state_space.h): impulse responses of
// series/parallel/feedback against direct convolution, sums and step-by-step simulation of the
// loop; closed-form poles; spectral radius, Schur and controllability tests.
#include <boost/test/unit_test.hpp>

#include <cmath>
#include <random>

#include <Eigen/Dense>

#include "tubecert/lti/state_space.h"

using namespace tubecert::lti;
using Eigen::MatrixXd;
using Eigen::VectorXd;

namespace {

MatrixXd m1(double x) { return MatrixXd::Constant(1, 1, x); }

MatrixXd random_matrix(std::mt19937& gen, Eigen::Index r, Eigen::Index c) {
  std::normal_distribution<double> N(0.0, 1.0);
  MatrixXd M(r, c);
  for (Eigen::Index i = 0; i < M.size(); ++i) M.data()[i] = N(gen);
  return M;
}

StateSpace random_system(std::mt19937& gen, int n, int m, int p, double radius) {
  MatrixXd A = random_matrix(gen, n, n);
  if (n > 0) A *= radius / spectral_radius(A);
  return StateSpace(A, random_matrix(gen, n, m), random_matrix(gen, p, n), random_matrix(gen, p, m));
}

double max_diff(const std::vector<MatrixXd>& a, const std::vector<MatrixXd>& b) {
  BOOST_REQUIRE_EQUAL(a.size(), b.size());
  double d = 0;
  for (std::size_t k = 0; k < a.size(); ++k) d = std::max(d, (a[k] - b[k]).cwiseAbs().maxCoeff());
  return d;
}

// Simulates y(k) for u(k) = impulse on input `j` at k = 0, directly from the recursion.
std::vector<VectorXd> simulate_impulse(const StateSpace& g, int j, int count) {
  VectorXd x = VectorXd::Zero(g.states());
  std::vector<VectorXd> y;
  for (int k = 0; k < count; ++k) {
    VectorXd u = VectorXd::Zero(g.inputs());
    if (k == 0) u(j) = 1.0;
    y.push_back(g.step(x, u));
  }
  return y;
}

}  // namespace

BOOST_AUTO_TEST_SUITE(lti_state_space)

BOOST_AUTO_TEST_CASE(construction_checks_sizes) {
  BOOST_CHECK_THROW(StateSpace(MatrixXd(2, 3), MatrixXd(2, 1), MatrixXd(1, 2), MatrixXd(1, 1)),
                    std::invalid_argument);
  BOOST_CHECK_THROW(StateSpace(MatrixXd::Zero(2, 2), MatrixXd(3, 1), MatrixXd(1, 2), MatrixXd(1, 1)),
                    std::invalid_argument);
  BOOST_CHECK_THROW(StateSpace(MatrixXd::Zero(2, 2), MatrixXd::Zero(2, 1), MatrixXd::Zero(1, 3),
                               MatrixXd::Zero(1, 1)),
                    std::invalid_argument);
  BOOST_CHECK_THROW(StateSpace(MatrixXd::Zero(2, 2), MatrixXd::Zero(2, 1), MatrixXd::Zero(1, 2),
                               MatrixXd::Zero(2, 1)),
                    std::invalid_argument);
  BOOST_CHECK_THROW(StateSpace(m1(NAN), m1(1), m1(1), m1(0)), std::invalid_argument);
  const StateSpace g = StateSpace::gain(MatrixXd::Constant(2, 3, 1.5));
  BOOST_TEST(g.states() == 0);
  BOOST_TEST(g.inputs() == 3);
  BOOST_TEST(g.outputs() == 2);
  const auto h = impulse_response(g, 3);
  BOOST_TEST(h.size() == 3u);
  BOOST_TEST(h[0](1, 2) == 1.5);
  BOOST_TEST(h[1].cwiseAbs().maxCoeff() == 0.0);
  BOOST_TEST(h[2].rows() == 2);
}

BOOST_AUTO_TEST_CASE(impulse_response_matches_simulation_and_closed_form) {
  // First order: h(0) = d, h(k) = c a^{k−1} b.
  const auto h = impulse_response(StateSpace(m1(-0.5), m1(2), m1(3), m1(0.25)), 5);
  BOOST_TEST(h[0](0, 0) == 0.25);
  for (int k = 1; k < 5; ++k) BOOST_TEST(h[static_cast<std::size_t>(k)](0, 0) == 6.0 * std::pow(-0.5, k - 1));
  std::mt19937 gen(7);
  const StateSpace g = random_system(gen, 3, 2, 2, 0.9);
  const auto H = impulse_response(g, 20);
  for (int j = 0; j < 2; ++j) {
    const auto y = simulate_impulse(g, j, 20);
    for (int k = 0; k < 20; ++k)
      BOOST_TEST((H[static_cast<std::size_t>(k)].col(j) - y[static_cast<std::size_t>(k)]).norm() <= 1e-12);
  }
}

BOOST_AUTO_TEST_CASE(series_is_convolution) {
  std::mt19937 gen(11);
  const StateSpace g1 = random_system(gen, 3, 2, 3, 0.8);  // 2 in, 3 out
  const StateSpace g2 = random_system(gen, 2, 3, 2, 0.7);  // 3 in, 2 out
  const int K = 25;
  const auto h1 = impulse_response(g1, K), h2 = impulse_response(g2, K);
  std::vector<MatrixXd> conv;
  for (int k = 0; k < K; ++k) {
    MatrixXd s = MatrixXd::Zero(2, 2);
    for (int l = 0; l <= k; ++l) s += h2[static_cast<std::size_t>(l)] * h1[static_cast<std::size_t>(k - l)];
    conv.push_back(s);
  }
  const StateSpace s = series(g1, g2);
  BOOST_TEST(s.states() == 5);
  BOOST_TEST(s.inputs() == 2);
  BOOST_TEST(s.outputs() == 2);
  BOOST_TEST(max_diff(impulse_response(s, K), conv) <= 1e-10);
  BOOST_CHECK_THROW(series(g2, g2), std::invalid_argument);
  // A gain in series: M·G equals scale_output.
  const MatrixXd M = random_matrix(gen, 4, 3);
  BOOST_TEST(max_diff(impulse_response(series(g1, StateSpace::gain(M)), K),
                      impulse_response(scale_output(g1, M), K)) <= 1e-12);
}

BOOST_AUTO_TEST_CASE(parallel_is_sum) {
  std::mt19937 gen(13);
  const StateSpace g1 = random_system(gen, 2, 2, 2, 0.9), g2 = random_system(gen, 3, 2, 2, 0.6);
  const int K = 15;
  const auto h1 = impulse_response(g1, K), h2 = impulse_response(g2, K);
  for (double sgn : {1.0, -1.0, 0.5}) {
    const auto h = impulse_response(parallel(g1, g2, sgn), K);
    std::vector<MatrixXd> expect;
    for (int k = 0; k < K; ++k) expect.push_back(h1[static_cast<std::size_t>(k)] + sgn * h2[static_cast<std::size_t>(k)]);
    BOOST_TEST(max_diff(h, expect) <= 1e-12);
  }
  BOOST_CHECK_THROW(parallel(g1, random_system(gen, 1, 1, 2, 0.5)), std::invalid_argument);
}

BOOST_AUTO_TEST_CASE(feedback_scalar_closed_form_pole) {
  // g = b c / (z − a), u = r − κ y: closed-loop pole a − b c κ; y = b c / (z − a + b c κ) r.
  const double a = 1.3, b = 0.5, c = 2.0, kappa = 0.9;
  const StateSpace cl = feedback(StateSpace(m1(a), m1(b), m1(c), m1(0)), StateSpace::gain(m1(kappa)));
  BOOST_TEST(cl.states() == 1);
  BOOST_TEST(std::abs(cl.A(0, 0) - (a - b * c * kappa)) <= 1e-15);
  const auto h = impulse_response(cl, 6);
  for (int k = 1; k < 6; ++k)
    BOOST_TEST(std::abs(h[static_cast<std::size_t>(k)](0, 0) - b * c * std::pow(a - b * c * kappa, k - 1)) <= 1e-12);
  // Positive feedback sign.
  const StateSpace clp = feedback(StateSpace(m1(a), m1(b), m1(c), m1(0)), StateSpace::gain(m1(kappa)), +1.0);
  BOOST_TEST(std::abs(clp.A(0, 0) - (a + b * c * kappa)) <= 1e-15);
  // MPC-layer state feedback u = r + K x with the state as output: A + B K.
  MatrixXd A(2, 2), B(2, 1), K(1, 2);
  A << 1, 0.5, -0.5, -0.2;
  B << 0.5, 0.5;
  K << -0.7, 0.3;
  const StateSpace sf = feedback(StateSpace(A, B, MatrixXd::Identity(2, 2), MatrixXd::Zero(2, 1)),
                                 StateSpace::gain(K), +1.0);
  BOOST_TEST((sf.A - (A + B * K)).cwiseAbs().maxCoeff() <= 1e-15);
}

BOOST_AUTO_TEST_CASE(feedback_matches_loop_simulation) {
  // Dynamic plant and controller, both with feedthrough (well-posed algebraic loop): simulate
  // the loop step by step, solving the loop equation for u at each step, and compare.
  std::mt19937 gen(17);
  const StateSpace g = random_system(gen, 3, 2, 2, 0.8);
  StateSpace k = random_system(gen, 2, 2, 2, 0.5);
  k.D *= 0.2;
  for (double sgn : {-1.0, 1.0}) {
    const StateSpace cl = feedback(g, k, sgn);
    const int K = 20;
    const auto h = impulse_response(cl, K);
    for (int j = 0; j < 2; ++j) {
      VectorXd xg = VectorXd::Zero(3), xk = VectorXd::Zero(2);
      for (int t = 0; t < K; ++t) {
        VectorXd r = VectorXd::Zero(2);
        if (t == 0) r(j) = 1.0;
        // u = r + s (Ck xk + Dk (Cg xg + Dg u))  =>  (I − s Dk Dg) u = r + s Ck xk + s Dk Cg xg
        const MatrixXd L = MatrixXd::Identity(2, 2) - sgn * k.D * g.D;
        const VectorXd u = L.lu().solve(r + sgn * (k.C * xk + k.D * g.C * xg));
        const VectorXd y = g.C * xg + g.D * u;
        xg = g.A * xg + g.B * u;
        xk = k.A * xk + k.B * y;
        BOOST_TEST((h[static_cast<std::size_t>(t)].col(j) - y).norm() <= 1e-10);
      }
    }
  }
}

BOOST_AUTO_TEST_CASE(ill_posed_loop_throws) {
  // u = r + y with y = u: I − D_k D_g = 0.
  BOOST_CHECK_THROW(feedback(StateSpace::gain(m1(1.0)), StateSpace::gain(m1(1.0)), +1.0),
                    IllPosedLoopError);
  BOOST_CHECK_THROW(feedback(StateSpace(m1(0.5), m1(1), m1(1), m1(2.0)), StateSpace::gain(m1(-0.5))),
                    IllPosedLoopError);
  BOOST_CHECK_NO_THROW(feedback(StateSpace::gain(m1(1.0)), StateSpace::gain(m1(1.0)), -1.0));
  BOOST_CHECK_THROW(feedback(StateSpace::gain(MatrixXd::Ones(2, 1)), StateSpace::gain(MatrixXd::Ones(2, 1))),
                    std::invalid_argument);
}

BOOST_AUTO_TEST_CASE(scale_input_and_stack_outputs) {
  std::mt19937 gen(19);
  const StateSpace g1 = random_system(gen, 2, 2, 1, 0.5), g2 = random_system(gen, 1, 2, 2, 0.5);
  const auto st = impulse_response(stack_outputs(g1, g2), 8);
  const auto h1 = impulse_response(g1, 8), h2 = impulse_response(g2, 8);
  for (int k = 0; k < 8; ++k) {
    BOOST_TEST((st[static_cast<std::size_t>(k)].topRows(1) - h1[static_cast<std::size_t>(k)]).norm() <= 1e-14);
    BOOST_TEST((st[static_cast<std::size_t>(k)].bottomRows(2) - h2[static_cast<std::size_t>(k)]).norm() <= 1e-14);
  }
  const MatrixXd M = random_matrix(gen, 2, 3);
  const auto hs = impulse_response(scale_input(g1, M), 8);
  for (int k = 0; k < 8; ++k)
    BOOST_TEST((hs[static_cast<std::size_t>(k)] - h1[static_cast<std::size_t>(k)] * M).norm() <= 1e-13);
}

BOOST_AUTO_TEST_CASE(spectral_radius_and_schur) {
  MatrixXd R(2, 2);
  const double r = 0.97, th = 0.4;
  R << r * std::cos(th), -r * std::sin(th), r * std::sin(th), r * std::cos(th);
  BOOST_TEST(std::abs(spectral_radius(R) - r) <= 1e-14);
  BOOST_TEST(is_schur(R));
  BOOST_TEST(!is_schur(R, 0.05));
  BOOST_TEST(!is_schur(2.0 * R));
  MatrixXd J(3, 3);
  J << 0.5, 1, 0, 0, 0.5, 1, 0, 0, -0.9;
  BOOST_TEST(std::abs(spectral_radius(J) - 0.9) <= 1e-14);
  BOOST_TEST(spectral_radius(MatrixXd(0, 0)) == 0.0);
  // Reference example A (docs/reference-example.md) [[1, .5], [−.5, −.2]]: tr = 0.8, det = 0.05, so the
  // eigenvalues are real, 0.4 ± sqrt(0.11), and the radius is 0.4 + sqrt(0.11) ≈ 0.7317.
  MatrixXd A(2, 2);
  A << 1, 0.5, -0.5, -0.2;
  BOOST_TEST(std::abs(spectral_radius(A) - (0.4 + std::sqrt(0.11))) <= 1e-14);
}

BOOST_AUTO_TEST_CASE(controllability_pbh) {
  MatrixXd A(2, 2), B(2, 1);
  A << 1, 0.5, -0.5, -0.2;
  B << 0.5, 0.5;
  BOOST_TEST(is_controllable(A, B));  // the reference example
  MatrixXd D = MatrixXd::Zero(2, 2);
  D(0, 0) = 0.5;
  D(1, 1) = 0.3;
  MatrixXd b1(2, 1);
  b1 << 1, 0;
  BOOST_TEST(!is_controllable(D, b1));  // second mode unreachable
  b1 << 1, 1;
  BOOST_TEST(is_controllable(D, b1));
  BOOST_TEST(!is_controllable(0.5 * MatrixXd::Identity(2, 2), b1));  // repeated eigenvalue, one input
  BOOST_TEST(is_controllable(0.5 * MatrixXd::Identity(2, 2), MatrixXd::Identity(2, 2)));
  // Controllable canonical form is controllable; hide a mode by a similarity to check invariance.
  MatrixXd Ac(3, 3), bc(3, 1);
  Ac << -0.1, 0.2, -0.3, 1, 0, 0, 0, 1, 0;
  bc << 1, 0, 0;
  BOOST_TEST(is_controllable(Ac, bc));
  std::mt19937 gen(23);
  const MatrixXd T = random_matrix(gen, 3, 3);
  BOOST_TEST(is_controllable(T * Ac * T.inverse(), T * bc));
  MatrixXd Au = MatrixXd::Zero(3, 3), bu(3, 1);
  Au.diagonal() << 0.2, 0.4, 0.6;
  bu << 1, 1, 0;
  BOOST_TEST(!is_controllable(T * Au * T.inverse(), T * bu));
}

BOOST_AUTO_TEST_SUITE_END()
