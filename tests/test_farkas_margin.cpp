// The floating-point Farkas proof (mpc::farkas_proves_infeasible) on QPs planted feasible by a
// margin of a few ulps: the naive comparison (no rounding-error term) "proves" some of them
// infeasible, the real check must prove none. With the error term e_j of ρ set to 0 the first
// test fails.
#include <boost/test/unit_test.hpp>

#include <cmath>
#include <random>

#include "tubecert/geometry/rational.h"
#include "tubecert/mpc/qp.h"

using namespace tubecert;

namespace {

// The comparison of farkas_proves_infeasible without any rounding allowance: Σ_j min over the
// box of ρ_j z_j  >  dᵀy, with ρ = Cᵀy, all in plain double.
bool naive_proves(const mpc::Qp& qp, const Eigen::VectorXd& y) {
  const Eigen::VectorXd rho = qp.C.transpose() * y;
  double lower = 0;
  for (Eigen::Index j = 0; j < rho.size(); ++j) lower += std::min(rho(j) * qp.lo(j), rho(j) * qp.hi(j));
  return lower > qp.d.dot(y);
}

}  // namespace

// z ∈ [1, 2]^n with rows C z <= d. C has entries near ±1000 but is projected so that Cᵀy ≈ 0
// and C z* ≈ 0 for a box vertex z* (cancellation: ρ = Cᵀy is known only to about u·Σ|C_ij| y_i,
// far more than u·|ρ|), and d_i is the smallest double with C_i z* <= d_i exactly. So z* is
// feasible and nothing may prove the QP infeasible, while the computed Σ min(ρ̃_j lo_j, ρ̃_j hi_j)
// and dᵀy are both rounding noise: only the bound on ρ's rounding error (the e_j of
// farkas_proves_infeasible) keeps the check from "proving" it.
BOOST_AUTO_TEST_CASE(feasible_by_a_few_ulps_is_never_proven_infeasible) {
  std::mt19937_64 rng(20261224);
  std::uniform_real_distribution<double> coef(-1000.0, 1000.0), weight(0.1, 1.0);
  std::bernoulli_distribution coin(0.5);
  int naive_wrong = 0, trials = 0;
  for (int trial = 0; trial < 2000; ++trial) {
    const int n = 2 + trial % 5, m = 3 + trial % 7;
    mpc::Qp qp;
    qp.H = Eigen::MatrixXd::Identity(n, n);
    qp.g = Eigen::VectorXd::Zero(n);
    qp.lo = Eigen::VectorXd::Constant(n, 1.0);
    qp.hi = Eigen::VectorXd::Constant(n, 2.0);
    Eigen::VectorXd y(m), z(n);
    for (int i = 0; i < m; ++i) y(i) = weight(rng);
    for (int j = 0; j < n; ++j) z(j) = coin(rng) ? 1.0 : 2.0;
    const Eigen::MatrixXd C0 = Eigen::MatrixXd::NullaryExpr(m, n, [&] { return coef(rng); });
    const Eigen::MatrixXd Py = Eigen::MatrixXd::Identity(m, m) - y * y.transpose() / y.squaredNorm();
    const Eigen::MatrixXd Pz = Eigen::MatrixXd::Identity(n, n) - z * z.transpose() / z.squaredNorm();
    qp.C = Py * C0 * Pz;
    qp.d.resize(m);
    for (int i = 0; i < m; ++i) {
      Rational exact = 0;
      for (int j = 0; j < n; ++j) exact += from_double(qp.C(i, j)) * from_double(z(j));
      double d = to_double(exact);
      while (from_double(d) < exact) d = std::nextafter(d, INFINITY);
      qp.d(i) = d;
    }
    qp.E.resize(0, n);
    qp.f.resize(0);
    const mpc::Farkas c{y, Eigen::VectorXd::Zero(n), Eigen::VectorXd::Zero(n), Eigen::VectorXd::Zero(0)};
    ++trials;
    naive_wrong += naive_proves(qp, y);
    BOOST_TEST_CONTEXT("trial " << trial) { BOOST_TEST(!mpc::farkas_proves_infeasible(qp, c)); }
  }
  // The planted QPs are hard enough: the comparison without the error term is fooled.
  BOOST_TEST(naive_wrong > 0, naive_wrong << " of " << trials << " fooled the naive comparison");
}

// And it still proves what is infeasible by a clear margin (the same construction with every
// d_i moved down by 1e-6 · (1 + |d_i|)).
BOOST_AUTO_TEST_CASE(infeasible_by_a_clear_margin_is_proven) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> coef(-1.0, 1.0), weight(0.1, 1.0);
  for (int trial = 0; trial < 200; ++trial) {
    const int n = 3, m = 5;
    mpc::Qp qp;
    qp.H = Eigen::MatrixXd::Identity(n, n);
    qp.g = Eigen::VectorXd::Zero(n);
    qp.lo = Eigen::VectorXd::Constant(n, 1.0);
    qp.hi = Eigen::VectorXd::Constant(n, 2.0);
    qp.C = Eigen::MatrixXd::NullaryExpr(m, n, [&] { return coef(rng); });
    Eigen::VectorXd y = Eigen::VectorXd::NullaryExpr(m, [&] { return weight(rng); });
    const Eigen::VectorXd rho = qp.C.transpose() * y;
    Eigen::VectorXd z(n);
    for (int j = 0; j < n; ++j) z(j) = rho(j) >= 0 ? 1.0 : 2.0;
    qp.d = qp.C * z;
    for (int i = 0; i < m; ++i) qp.d(i) -= 1e-6 * (1 + std::abs(qp.d(i)));
    qp.E.resize(0, n);
    qp.f.resize(0);
    const mpc::Farkas c{y, Eigen::VectorXd::Zero(n), Eigen::VectorXd::Zero(n), Eigen::VectorXd::Zero(0)};
    BOOST_TEST(mpc::farkas_proves_infeasible(qp, c), "trial " << trial);
  }
}
