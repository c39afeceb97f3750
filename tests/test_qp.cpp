// The QP layer (mpc/qp.h, mpc/active_set_solver.h, mpc/ipopt_qp.h, mpc/solve_qp.h):
// planted solutions, degenerate and infeasible problems with exact verification of the
// certificates, one catalogue run against both backends, warm starts, the iteration cap
// and misuse.
#include <boost/test/unit_test.hpp>

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <set>
#include <string>
#include <vector>

#include "tubecert/mpc/active_set_solver.h"
#include "tubecert/mpc/ipopt_qp.h"
#include "tubecert/mpc/qp.h"
#include "tubecert/mpc/solve_qp.h"

using namespace tubecert::mpc;
using Eigen::MatrixXd;
using Eigen::VectorXd;

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// ---- comparison helper (one place; NaN never compares equal) ------------------------------------

/// max_i |a_i − b_i| / max(1, |b_i|); +inf when the sizes differ or an entry is not finite.
double rel_err(const VectorXd& a, const VectorXd& b) {
  if (a.size() != b.size()) return kInf;
  double e = 0;
  for (Eigen::Index i = 0; i < a.size(); ++i) {
    if (!std::isfinite(a(i)) || !std::isfinite(b(i))) return kInf;
    e = std::max(e, std::abs(a(i) - b(i)) / std::max(1.0, std::abs(b(i))));
  }
  return e;
}

bool close(const VectorXd& a, const VectorXd& b, double tol) { return rel_err(a, b) <= tol; }

// ---- random problems ----------------------------------------------------------------------------

double unif(std::mt19937& rng, double a, double b) { return std::uniform_real_distribution<double>(a, b)(rng); }

MatrixXd random_matrix(std::mt19937& rng, Eigen::Index r, Eigen::Index c) {
  std::normal_distribution<double> N(0, 1);
  MatrixXd M(r, c);
  for (Eigen::Index i = 0; i < r; ++i)
    for (Eigen::Index j = 0; j < c; ++j) M(i, j) = N(rng);
  return M;
}

/// A random SPD matrix with eigenvalues roughly in [1, 1 + n].
MatrixXd random_spd(std::mt19937& rng, Eigen::Index n) {
  const MatrixXd M = random_matrix(rng, n, n);
  MatrixXd H = M * M.transpose() / static_cast<double>(n) + MatrixXd::Identity(n, n);
  return 0.5 * (H + H.transpose());
}

std::set<std::pair<int, int>> as_set(const std::vector<ActiveConstraint>& a) {
  std::set<std::pair<int, int>> s;
  for (const auto& c : a) s.insert({static_cast<int>(c.kind), c.index});
  return s;
}

/// A QP whose minimiser and multipliers were chosen first (g and d are set so that the KKT
/// conditions hold with strict complementarity; the active normals are random, hence
/// linearly independent with probability 1, so z* and the multipliers are unique).
struct Planted {
  Qp qp;
  VectorXd z, lambda_rows, lambda_bounds, lambda_eq;
  std::vector<ActiveConstraint> active;
};

struct PlantSpec {
  int n = 5, m = 12, p = 0;
  int active_rows = 2, active_bounds = 1;
  double infinite_bound_fraction = 0.3;  // of the inactive bounds
};

Planted plant(std::mt19937& rng, const PlantSpec& s) {
  Planted P;
  Qp& qp = P.qp;
  const int n = s.n;
  qp.H = random_spd(rng, n);
  P.z = VectorXd::NullaryExpr(n, [&](Eigen::Index) { return unif(rng, -1, 1); });
  qp.C = random_matrix(rng, s.m, n);
  qp.d.resize(s.m);
  P.lambda_rows = VectorXd::Zero(s.m);
  for (int i = 0; i < s.m; ++i) {
    qp.d(i) = qp.C.row(i).dot(P.z);
    if (i < s.active_rows) {
      P.lambda_rows(i) = unif(rng, 0.5, 2);
      P.active.push_back({ActiveConstraint::Kind::Row, i});
    } else {
      qp.d(i) += unif(rng, 0.1, 1);
    }
  }
  qp.lo.resize(n);
  qp.hi.resize(n);
  P.lambda_bounds = VectorXd::Zero(n);
  for (int j = 0; j < n; ++j) {
    qp.lo(j) = P.z(j) - unif(rng, 0.1, 1);
    qp.hi(j) = P.z(j) + unif(rng, 0.1, 1);
    if (j < s.active_bounds) {
      if (j % 2 == 0) {
        qp.hi(j) = P.z(j);
        P.lambda_bounds(j) = unif(rng, 0.5, 2);
        P.active.push_back({ActiveConstraint::Kind::Upper, j});
      } else {
        qp.lo(j) = P.z(j);
        P.lambda_bounds(j) = -unif(rng, 0.5, 2);
        P.active.push_back({ActiveConstraint::Kind::Lower, j});
      }
    } else {
      if (unif(rng, 0, 1) < s.infinite_bound_fraction) qp.lo(j) = -kInf;
      if (unif(rng, 0, 1) < s.infinite_bound_fraction) qp.hi(j) = kInf;
    }
  }
  qp.E = random_matrix(rng, s.p, n);
  qp.f = qp.E * P.z;
  P.lambda_eq = VectorXd::NullaryExpr(s.p, [&](Eigen::Index) { return unif(rng, -2, 2); });
  qp.g = -(qp.H * P.z + qp.C.transpose() * P.lambda_rows + P.lambda_bounds + qp.E.transpose() * P.lambda_eq);
  return P;
}

/// Rows c_1..c_k with c_k = −Σ_{i<k} y_i c_i / y_k and yᵀd = −gap < 0 (plus `extra` unrelated
/// rows that a point near the origin satisfies), in the box [−10, 10]ⁿ: infeasible, with the
/// planted certificate y on the first k rows.
struct PlantedInfeasible {
  Qp qp;
  Farkas y;
};

PlantedInfeasible plant_infeasible(std::mt19937& rng, int n, int k, int extra, double gap) {
  PlantedInfeasible P;
  Qp& qp = P.qp;
  qp.H = random_spd(rng, n);
  qp.g = random_matrix(rng, n, 1);
  qp.C.resize(k + extra, n);
  qp.d.resize(k + extra);
  VectorXd y(k);
  for (int i = 0; i < k; ++i) y(i) = unif(rng, 0.5, 2);
  VectorXd sum = VectorXd::Zero(n);
  double sd = 0;
  for (int i = 0; i + 1 < k; ++i) {
    qp.C.row(i) = random_matrix(rng, 1, n);
    qp.d(i) = unif(rng, -1, 1);
    sum += y(i) * qp.C.row(i).transpose();
    sd += y(i) * qp.d(i);
  }
  qp.C.row(k - 1) = -sum.transpose() / y(k - 1);
  qp.d(k - 1) = (-gap - sd) / y(k - 1);
  for (int i = k; i < k + extra; ++i) {
    qp.C.row(i) = random_matrix(rng, 1, n);
    qp.d(i) = unif(rng, 0.5, 2);
  }
  qp.lo = VectorXd::Constant(n, -10);
  qp.hi = VectorXd::Constant(n, 10);
  qp.E.resize(0, n);
  qp.f.resize(0);
  P.y.y_rows = VectorXd::Zero(k + extra);
  P.y.y_rows.head(k) = y;
  P.y.y_upper = VectorXd::Zero(n);
  P.y.y_lower = VectorXd::Zero(n);
  P.y.mu_eq.resize(0);
  return P;
}

Qp empty_constraints(const MatrixXd& H, const VectorXd& g) {
  Qp qp;
  qp.H = H;
  qp.g = g;
  qp.C.resize(0, H.rows());
  qp.d.resize(0);
  qp.E.resize(0, H.rows());
  qp.f.resize(0);
  return qp;
}

/// Asserts a Solved result satisfies the KKT conditions of qp to tol.
void check_kkt(const Qp& qp, const QpResult& r, double tol, const std::string& what) {
  BOOST_TEST_REQUIRE(r.solved(), what << ": status " << to_string(r.status) << " (" << r.detail << ")");
  const KktResiduals k = kkt_residuals(qp, r);
  BOOST_TEST(k.stationarity <= tol, what << ": stationarity " << k.stationarity);
  BOOST_TEST(k.primal <= tol, what << ": primal " << k.primal);
  BOOST_TEST(k.dual_sign <= tol, what << ": dual sign " << k.dual_sign);
  BOOST_TEST(k.complementarity <= tol, what << ": complementarity " << k.complementarity);
}

/// Asserts an Infeasible result of the active-set backend carries a certificate that the
/// exact check accepts.
void check_certified_infeasible(const Qp& qp, const QpResult& r, const std::string& what) {
  BOOST_TEST_REQUIRE((r.status == QpStatus::Infeasible), what << ": status " << to_string(r.status));
  BOOST_TEST_REQUIRE(r.has_farkas, what);
  const FarkasResiduals fr = farkas_residuals(qp, r.farkas);
  BOOST_TEST(fr.min_multiplier >= 0.0, what);
  BOOST_TEST(fr.gap < 0.0, what << ": gap " << fr.gap);
  BOOST_TEST(fr.combination <= 1e-8 * std::max(1.0, -fr.gap * 1e6), what << ": combination " << fr.combination);
  const InfeasibilityVerdict v = verify_infeasibility(qp, r.farkas);
  BOOST_TEST(v.infeasible, what);
  BOOST_TEST(v.certificate_proves, what << ": " << v.detail);
}

}  // namespace

BOOST_AUTO_TEST_SUITE(qp)

// ---- planted solutions ------------------------------------------------------------------------

BOOST_AUTO_TEST_CASE(planted_solutions) {
  // z* to 1e-8 and the multipliers to 1e-6 (relative to max(1, |value|)); the active set is
  // the planted one exactly.
  std::mt19937 rng(20240611);
  int cases = 0;
  for (int n : {2, 3, 5, 8, 12, 20})
    for (int p : {0, 1, 2})
      for (int trial = 0; trial < 8; ++trial) {
        if (p >= n) continue;
        PlantSpec s;
        s.n = n;
        s.p = p;
        s.m = 4 * n;
        std::uniform_int_distribution<int> ka(0, n - p);
        s.active_rows = ka(rng);
        s.active_bounds = std::uniform_int_distribution<int>(0, n - p - s.active_rows)(rng);
        const Planted P = plant(rng, s);
        const std::string what = "n=" + std::to_string(n) + " p=" + std::to_string(p) +
                                 " rows=" + std::to_string(s.active_rows) + " bounds=" + std::to_string(s.active_bounds) +
                                 " trial=" + std::to_string(trial);
        ActiveSetSolver solver;
        const QpResult& r = solver.solve(P.qp);
        BOOST_TEST_REQUIRE(r.solved(), what << ": " << to_string(r.status) << " " << r.detail);
        BOOST_TEST(rel_err(r.z, P.z) <= 1e-8, what << ": z error " << rel_err(r.z, P.z));
        BOOST_TEST(rel_err(r.lambda_rows, P.lambda_rows) <= 1e-6, what);
        BOOST_TEST(rel_err(r.lambda_bounds, P.lambda_bounds) <= 1e-6, what);
        BOOST_TEST(rel_err(r.lambda_eq, P.lambda_eq) <= 1e-6, what);
        BOOST_TEST((as_set(r.active_set) == as_set(P.active)), what);
        const double obj = 0.5 * P.z.dot(P.qp.H * P.z) + P.qp.g.dot(P.z);
        BOOST_TEST(std::abs(r.objective - obj) <= 1e-8 * std::max(1.0, std::abs(obj)), what);
        check_kkt(P.qp, r, 1e-8, what);
        ++cases;
      }
  BOOST_TEST(cases > 100);
}

BOOST_AUTO_TEST_CASE(unconstrained_and_empty_bounds) {
  // No rows and no bounds: z = −H⁻¹g, zero iterations. Empty lo/hi mean no bounds at all.
  std::mt19937 rng(7);
  const MatrixXd H = random_spd(rng, 6);
  const VectorXd g = random_matrix(rng, 6, 1);
  const Qp qp = empty_constraints(H, g);
  const QpResult r = solve_qp(qp, Backend::ActiveSet);
  BOOST_TEST_REQUIRE(r.solved());
  BOOST_TEST(close(r.z, VectorXd(-H.llt().solve(g)), 1e-12));
  BOOST_TEST(r.iterations == 0);
  BOOST_TEST(r.active_set.empty());
}

BOOST_AUTO_TEST_CASE(infinite_bounds) {
  // min ½‖z − c‖² with c = (3, −3, 3, −3): lo = −inf / hi = +inf entries never bind; the
  // finite sides bind where c lies outside them.
  Qp qp = empty_constraints(MatrixXd::Identity(4, 4), -VectorXd((VectorXd(4) << 3, -3, 3, -3).finished()));
  qp.lo = (VectorXd(4) << -kInf, -1, -kInf, -kInf).finished();
  qp.hi = (VectorXd(4) << 1, kInf, kInf, kInf).finished();
  const QpResult r = solve_qp(qp, Backend::ActiveSet);
  BOOST_TEST_REQUIRE(r.solved());
  BOOST_TEST(close(r.z, (VectorXd(4) << 1, -1, 3, -3).finished(), 1e-14));
  BOOST_TEST(close(r.lambda_bounds, (VectorXd(4) << 2, -2, 0, 0).finished(), 1e-14));
  check_kkt(qp, r, 1e-12, "infinite bounds");
  // A warm start naming infinite bounds is accepted and they are left out.
  ActiveSetSolver s;
  s.setup(qp);
  const std::vector<ActiveConstraint> warm{{ActiveConstraint::Kind::Upper, 2}, {ActiveConstraint::Kind::Lower, 3},
                                           {ActiveConstraint::Kind::Upper, 0}};
  const QpResult& w = s.solve(qp.g, qp.d, qp.f, warm);
  BOOST_TEST_REQUIRE(w.solved());
  BOOST_TEST(close(w.z, r.z, 1e-14));
  BOOST_TEST(w.warm_start_used == 1);
}

// ---- degenerate problems ----------------------------------------------------------------------------

BOOST_AUTO_TEST_CASE(duplicated_rows) {
  // Copies of active and inactive rows: z* is unchanged, one copy of each active row is
  // active, and the multipliers of the copies sum to the planted one.
  std::mt19937 rng(11);
  for (int trial = 0; trial < 20; ++trial) {
    PlantSpec s;
    s.n = 6;
    s.m = 14;
    s.active_rows = 3;
    s.active_bounds = 1;
    Planted P = plant(rng, s);
    Qp& qp = P.qp;
    const int m = static_cast<int>(qp.C.rows());
    MatrixXd C(m + 3, 6);
    VectorXd d(m + 3);
    C << qp.C, qp.C.row(0), qp.C.row(1), qp.C.row(5);  // two active rows, one inactive
    d << qp.d, qp.d(0), qp.d(1), qp.d(5);
    qp.C = C;
    qp.d = d;
    const QpResult r = solve_qp(qp, Backend::ActiveSet);
    const std::string what = "trial " + std::to_string(trial);
    check_kkt(qp, r, 1e-8, what);
    BOOST_TEST(rel_err(r.z, P.z) <= 1e-8, what);
    BOOST_TEST(std::abs(r.lambda_rows(0) + r.lambda_rows(m) - P.lambda_rows(0)) <= 1e-7, what);
    BOOST_TEST(std::abs(r.lambda_rows(1) + r.lambda_rows(m + 1) - P.lambda_rows(1)) <= 1e-7, what);
    BOOST_TEST(r.lambda_rows(m + 2) == 0.0, what);
    BOOST_TEST(r.active_set.size() == P.active.size(), what);  // never both copies
  }
}

BOOST_AUTO_TEST_CASE(redundant_and_weakly_active_rows) {
  // A row that is a positive combination of two active rows, tight at z*, and a tight row with
  // zero multiplier (weakly active): the minimiser is still z*; KKT holds.
  std::mt19937 rng(13);
  for (int trial = 0; trial < 20; ++trial) {
    PlantSpec s;
    s.n = 5;
    s.m = 10;
    s.active_rows = 3;
    s.active_bounds = 0;
    Planted P = plant(rng, s);
    Qp& qp = P.qp;
    const int m = static_cast<int>(qp.C.rows());
    const Eigen::RowVectorXd comb = 0.7 * qp.C.row(0) + 1.3 * qp.C.row(2);
    const Eigen::RowVectorXd weak = random_matrix(rng, 1, 5);
    MatrixXd C(m + 2, 5);
    VectorXd d(m + 2);
    C << qp.C, comb, weak;
    d << qp.d, comb.dot(P.z), weak.dot(P.z);
    qp.C = C;
    qp.d = d;
    const QpResult r = solve_qp(qp, Backend::ActiveSet);
    const std::string what = "trial " + std::to_string(trial);
    check_kkt(qp, r, 1e-8, what);
    BOOST_TEST(rel_err(r.z, P.z) <= 1e-8, what);
  }
}

BOOST_AUTO_TEST_CASE(fixed_variables_and_dependent_equalities) {
  // lo = hi fixes a variable; a duplicated (consistent) equality row is dependent and ignored.
  std::mt19937 rng(17);
  PlantSpec s;
  s.n = 6;
  s.m = 10;
  s.p = 2;
  s.active_rows = 1;
  s.active_bounds = 0;
  Planted P = plant(rng, s);
  Qp& qp = P.qp;
  qp.lo(3) = qp.hi(3) = P.z(3);  // fixed at z*_3: the planted point stays feasible
  MatrixXd E(3, 6);
  E << qp.E, 2.0 * qp.E.row(1);
  qp.E = E;
  qp.f = E * P.z;
  const QpResult r = solve_qp(qp, Backend::ActiveSet);
  check_kkt(qp, r, 1e-8, "fixed variable and dependent equality");
  BOOST_TEST(std::abs(r.z(3) - P.z(3)) <= 1e-12);
}

// ---- equalities ----------------------------------------------------------------------------------

BOOST_AUTO_TEST_CASE(equality_only) {
  // min ½‖z‖² s.t. z0 + z1 + z2 = 3: z = (1, 1, 1), λ_eq = −1.
  Qp qp = empty_constraints(MatrixXd::Identity(3, 3), VectorXd::Zero(3));
  qp.E = MatrixXd::Ones(1, 3);
  qp.f = VectorXd::Constant(1, 3);
  const QpResult r = solve_qp(qp, Backend::ActiveSet);
  BOOST_TEST_REQUIRE(r.solved());
  BOOST_TEST(close(r.z, VectorXd::Ones(3), 1e-14));
  BOOST_TEST(std::abs(r.lambda_eq(0) + 1) <= 1e-14);
  BOOST_TEST(r.active_set.empty());  // equalities are never listed
}

// ---- infeasible problems ---------------------------------------------------------------------------

BOOST_AUTO_TEST_CASE(infeasible_planted_certificates) {
  // The solver says Infeasible and its certificate is proven exactly; the planted certificate
  // (whose combination is 0 only up to rounding) is also proven exactly, after the repair.
  std::mt19937 rng(23);
  for (int n : {2, 4, 7, 11})
    for (int trial = 0; trial < 6; ++trial) {
      const int k = std::uniform_int_distribution<int>(2, n + 1)(rng);
      const PlantedInfeasible P = plant_infeasible(rng, n, k, 2 * n, unif(rng, 0.05, 1));
      const std::string what = "n=" + std::to_string(n) + " k=" + std::to_string(k) + " trial=" + std::to_string(trial);
      const QpResult r = solve_qp(P.qp, Backend::ActiveSet);
      check_certified_infeasible(P.qp, r, what);
      const InfeasibilityVerdict planted = verify_infeasibility(P.qp, P.y);
      BOOST_TEST(planted.infeasible, what);
      BOOST_TEST(planted.certificate_proves, what << ": " << planted.detail);
    }
}

BOOST_AUTO_TEST_CASE(infeasible_small_known) {
  // z0 + z1 <= −3 in the box [−1, 1]²: y_row = 1, y_lower = (1, 1); gap −1.
  Qp qp = empty_constraints(MatrixXd::Identity(2, 2), VectorXd::Zero(2));
  qp.C = MatrixXd::Ones(1, 2);
  qp.d = VectorXd::Constant(1, -3);
  qp.lo = VectorXd::Constant(2, -1);
  qp.hi = VectorXd::Constant(2, 1);
  const QpResult r = solve_qp(qp, Backend::ActiveSet);
  check_certified_infeasible(qp, r, "row vs box");
  const VectorXd y = r.farkas.y_rows(0) * VectorXd::Ones(2);
  BOOST_TEST(close(r.farkas.y_lower, y, 1e-12));
  BOOST_TEST(r.farkas.y_upper.isZero());
  BOOST_TEST(std::abs(farkas_residuals(qp, r.farkas).gap + r.farkas.y_rows(0)) <= 1e-12);

  // lo > hi on one variable.
  Qp qb = empty_constraints(MatrixXd::Identity(3, 3), VectorXd::Zero(3));
  qb.lo = (VectorXd(3) << 0, 2, 0).finished();
  qb.hi = (VectorXd(3) << 1, 1, 1).finished();
  check_certified_infeasible(qb, solve_qp(qb, Backend::ActiveSet), "lo > hi");

  // Equality against a row: z0 = 2, z0 <= 1.
  Qp qe = empty_constraints(MatrixXd::Identity(2, 2), VectorXd::Zero(2));
  qe.E = (MatrixXd(1, 2) << 1, 0).finished();
  qe.f = VectorXd::Constant(1, 2);
  qe.C = (MatrixXd(1, 2) << 1, 0).finished();
  qe.d = VectorXd::Constant(1, 1);
  const QpResult re = solve_qp(qe, Backend::ActiveSet);
  check_certified_infeasible(qe, re, "equality vs row");
  BOOST_TEST(re.farkas.mu_eq(0) < 0.0);

  // Inconsistent equalities: z0 + z1 = 1 and 2 z0 + 2 z1 = 3.
  Qp qi = empty_constraints(MatrixXd::Identity(2, 2), VectorXd::Zero(2));
  qi.E = (MatrixXd(2, 2) << 1, 1, 2, 2).finished();
  qi.f = (VectorXd(2) << 1, 3).finished();
  const QpResult ri = solve_qp(qi, Backend::ActiveSet);
  check_certified_infeasible(qi, ri, "inconsistent equalities");
  BOOST_TEST(ri.iterations == 0);

  // A zero row with a negative right-hand side: 0ᵀz <= −1.
  Qp qz = empty_constraints(MatrixXd::Identity(2, 2), VectorXd::Zero(2));
  qz.C = MatrixXd::Zero(1, 2);
  qz.d = VectorXd::Constant(1, -1);
  check_certified_infeasible(qz, solve_qp(qz, Backend::ActiveSet), "zero row");
}

BOOST_AUTO_TEST_CASE(wrong_certificates_rejected) {
  std::mt19937 rng(29);
  // (1) A feasible planted QP with an arbitrary nonnegative "certificate".
  PlantSpec s;
  s.n = 4;
  s.m = 8;
  const Planted P = plant(rng, s);
  Farkas bogus;
  bogus.y_rows = VectorXd::NullaryExpr(8, [&](Eigen::Index) { return unif(rng, 0, 1); });
  bogus.y_upper = VectorXd::Zero(4);
  bogus.y_lower = VectorXd::Zero(4);
  bogus.mu_eq.resize(0);
  const InfeasibilityVerdict v = verify_infeasibility(P.qp, bogus);
  BOOST_TEST(!v.infeasible);
  BOOST_TEST(!v.certificate_proves);

  // (2) A valid certificate of an infeasible QP, applied to the same rows relaxed so that they
  // become feasible: the LP finds a point, and the certificate's exact gap is >= 0.
  PlantedInfeasible I = plant_infeasible(rng, 4, 3, 4, 0.5);
  BOOST_TEST_REQUIRE(verify_infeasibility(I.qp, I.y).certificate_proves);
  I.qp.d(2) += 1.0 / I.y.y_rows(2);  // yᵀd: −0.5 → +0.5
  const InfeasibilityVerdict w = verify_infeasibility(I.qp, I.y);
  BOOST_TEST(!w.infeasible);
  BOOST_TEST(!w.certificate_proves);
  BOOST_TEST(w.exact_gap > 0.0);
  BOOST_TEST(solve_qp(I.qp, Backend::ActiveSet).solved());

  // (3) A certificate with a negative multiplier, and one on an infinite bound, are not proofs.
  PlantedInfeasible J = plant_infeasible(rng, 3, 3, 0, 0.5);
  Farkas neg = J.y;
  neg.y_rows(0) = -neg.y_rows(0);
  BOOST_TEST(!verify_infeasibility(J.qp, neg).certificate_proves);
  BOOST_TEST(verify_infeasibility(J.qp, neg).infeasible);  // the verdict is the LP's, still true
  Farkas inf_bound = J.y;
  J.qp.hi(0) = kInf;
  inf_bound.y_upper(0) = 1;
  BOOST_TEST(!verify_infeasibility(J.qp, inf_bound).certificate_proves);
}

BOOST_AUTO_TEST_CASE(exact_verdict_without_bounds) {
  // Without bounds, rows that are infeasible in floating point (the planted certificate's
  // combination is 0 only to rounding) can be exactly feasible, at points ~1e15 away: the
  // exact LP is the verdict and the certificate is then not a proof. With the box back, both
  // the LP and the certificate (by bound repair) prove infeasibility.
  std::mt19937 rng(31);
  int exactly_feasible = 0;
  for (int trial = 0; trial < 10; ++trial) {
    PlantedInfeasible P = plant_infeasible(rng, 5, 4, 3, 0.5);
    const InfeasibilityVerdict boxed = verify_infeasibility(P.qp, P.y);
    BOOST_TEST(boxed.infeasible);
    BOOST_TEST(boxed.certificate_proves);
    BOOST_TEST((boxed.proof == CertificateProof::BoundRepair || boxed.proof == CertificateProof::AsGiven));
    P.qp.lo.resize(0);
    P.qp.hi.resize(0);
    const InfeasibilityVerdict v = verify_infeasibility(P.qp, P.y);
    BOOST_TEST(v.residuals.combination <= 1e-13);
    BOOST_TEST(v.residuals.gap < 0.0);
    if (v.certificate_proves) BOOST_TEST(v.infeasible);  // a proof never contradicts the LP
    if (!v.infeasible) {
      ++exactly_feasible;
      BOOST_TEST(!v.certificate_proves);
    }
  }
  BOOST_TEST(exactly_feasible > 0);
}

BOOST_AUTO_TEST_CASE(kernel_projection_proof) {
  // Inconsistent equalities e1 = 0.25 e0 (exactly, in doubles) with f = (1, 0.3), no bounds.
  // A certificate μ = (1, −4·(1 + 2⁻⁵²)) is off the exact dependency by one ulp, so it is not
  // a proof as given and cannot be repaired by bounds; projected onto the exact kernel of the
  // support's normals, spanned by (1, −4), it proves infeasibility (gap 1 − 4·0.3 < 0).
  Qp q = empty_constraints(MatrixXd::Identity(3, 3), VectorXd::Zero(3));
  q.E = (MatrixXd(2, 3) << 3, 7, 1, 0.75, 1.75, 0.25).finished();
  q.f = (VectorXd(2) << 1, 0.3).finished();
  Farkas F;
  F.y_rows.resize(0);
  F.y_upper = VectorXd::Zero(3);
  F.y_lower = VectorXd::Zero(3);
  F.mu_eq = (VectorXd(2) << 1, std::nextafter(-4.0, -5.0)).finished();
  BOOST_TEST_REQUIRE(farkas_residuals(q, F).combination > 0.0);
  const InfeasibilityVerdict v = verify_infeasibility(q, F);
  BOOST_TEST(v.infeasible);
  BOOST_TEST(v.certificate_proves, v.detail);
  BOOST_TEST(to_string(v.proof) == std::string(to_string(CertificateProof::KernelProjection)));
  BOOST_TEST(std::abs(v.exact_gap + 0.2) <= 1e-12);
  // The solver's own certificate on the same problem is proven too (by whichever route).
  const QpResult r = solve_qp(q, Backend::ActiveSet);
  check_certified_infeasible(q, r, "dependent equalities");
  // A certificate whose sign pattern is wrong cannot be projected into a proof.
  F.mu_eq(1) = 4.0 * (1 + 1e-15);
  BOOST_TEST(!verify_infeasibility(q, F).certificate_proves);
}

// ---- the catalogue, against both backends ------------------------------------------------------------

namespace {

struct Case {
  std::string name;
  Qp qp;
  QpStatus expected;
  VectorXd z;  // the known minimiser (Solved cases)
};

// Condensed MPC of the benchmark's plant (horizon H, decision u_0..u_{H−1}; state box rows).
Qp mpc_qp(const VectorXd& x0, int H) {
  MatrixXd A(2, 2);
  A << 1, 0.5, -0.5, -0.2;
  const VectorXd b = (VectorXd(2) << 0.5, 0.5).finished();
  const MatrixXd Q = (VectorXd(2) << 1, 0.1).finished().asDiagonal();
  const double R = 0.055;
  // x_{k} = A^k x0 + Σ_{i<k} A^{k−1−i} b u_i = Phi_k x0 + Gam_k u.
  std::vector<MatrixXd> Phi(H + 1), Gam(H + 1);
  Phi[0] = MatrixXd::Identity(2, 2);
  Gam[0] = MatrixXd::Zero(2, H);
  for (int k = 1; k <= H; ++k) {
    Phi[k] = A * Phi[k - 1];
    Gam[k] = A * Gam[k - 1];
    Gam[k].col(k - 1) += b;
  }
  Qp qp;
  qp.H = 2 * R * MatrixXd::Identity(H, H);
  qp.g = VectorXd::Zero(H);
  for (int k = 1; k <= H; ++k) {
    qp.H += 2 * Gam[k].transpose() * Q * Gam[k];
    qp.g += 2 * Gam[k].transpose() * Q * Phi[k] * x0;
  }
  qp.H = 0.5 * (qp.H + qp.H.transpose());
  qp.C.resize(4 * H, H);
  qp.d.resize(4 * H);
  const VectorXd xmax = (VectorXd(2) << 5, 2).finished();
  for (int k = 1; k <= H; ++k) {
    const VectorXd free = Phi[k] * x0;
    for (int i = 0; i < 2; ++i) {
      qp.C.row(4 * (k - 1) + 2 * i) = Gam[k].row(i);
      qp.d(4 * (k - 1) + 2 * i) = xmax(i) - free(i);
      qp.C.row(4 * (k - 1) + 2 * i + 1) = -Gam[k].row(i);
      qp.d(4 * (k - 1) + 2 * i + 1) = xmax(i) + free(i);
    }
  }
  qp.lo = VectorXd::Constant(H, -5);
  qp.hi = VectorXd::Constant(H, 5);
  qp.E.resize(0, H);
  qp.f.resize(0);
  return qp;
}

std::vector<Case> catalogue() {
  std::vector<Case> cat;
  std::mt19937 rng(41);
  for (int i = 0; i < 12; ++i) {
    PlantSpec s;
    s.n = 3 + i % 8;
    s.m = 3 * s.n;
    s.p = i % 3 == 2 ? 1 : 0;
    s.active_rows = std::min(s.n - s.p, 1 + i % 3);
    s.active_bounds = std::min(s.n - s.p - s.active_rows, i % 2);
    Planted P = plant(rng, s);
    cat.push_back({"planted " + std::to_string(i), P.qp, QpStatus::Solved, P.z});
  }
  for (int i = 0; i < 4; ++i) {
    PlantedInfeasible P = plant_infeasible(rng, 3 + i, 2 + i, 3, 0.5);
    cat.push_back({"infeasible " + std::to_string(i), P.qp, QpStatus::Infeasible, VectorXd()});
  }
  {
    Qp qp = empty_constraints(MatrixXd::Identity(3, 3), VectorXd::Zero(3));
    qp.E = MatrixXd::Ones(1, 3);
    qp.f = VectorXd::Constant(1, 3);
    cat.push_back({"equality only", qp, QpStatus::Solved, VectorXd::Ones(3)});
  }
  {
    Qp qp = empty_constraints(MatrixXd::Identity(2, 2), VectorXd::Zero(2));
    qp.E = (MatrixXd(1, 2) << 1, 0).finished();
    qp.f = VectorXd::Constant(1, 2);
    qp.C = (MatrixXd(1, 2) << 1, 0).finished();
    qp.d = VectorXd::Constant(1, 1);
    cat.push_back({"equality vs row", qp, QpStatus::Infeasible, VectorXd()});
  }
  for (const VectorXd& x0 : {VectorXd((VectorXd(2) << 4.5, -1.5).finished()),
                              VectorXd((VectorXd(2) << -3.0, 1.9).finished())}) {
    Qp qp = mpc_qp(x0, 9);
    const QpResult ref = solve_qp(qp, Backend::ActiveSet);  // the known z is not planted here
    cat.push_back({"mpc from (" + std::to_string(x0(0)) + ", " + std::to_string(x0(1)) + ")", qp, QpStatus::Solved,
                   ref.z});
  }
  {
    Qp qp = mpc_qp(VectorXd((VectorXd(2) << 5.0, 2.0).finished()) * 3, 9);  // far outside the box
    cat.push_back({"mpc infeasible start", qp, QpStatus::Infeasible, VectorXd()});
  }
  return cat;
}

}  // namespace

BOOST_AUTO_TEST_CASE(catalogue_both_backends,
                     *boost::unit_test::precondition([](boost::unit_test::test_unit_id) {
                       return boost::test_tools::assertion_result(ipopt_qp_available());
                     })) {
  // Both backends reach the expected status; on solved cases z agrees with the known
  // minimiser to 1e-6 (Ipopt: interior point with tol 1e-10) and the multipliers of the two
  // backends agree to 1e-5; on infeasible ones the active-set certificate is proven exactly
  // and Ipopt says Infeasible without a certificate.
  for (const Case& c : catalogue()) {
    const QpResult as = solve_qp(c.qp, Backend::ActiveSet);
    const QpResult ip = solve_qp(c.qp, Backend::Ipopt);
    BOOST_TEST((as.status == c.expected), c.name << ": active-set " << to_string(as.status));
    BOOST_TEST((ip.status == c.expected), c.name << ": ipopt " << to_string(ip.status) << " (" << ip.detail << ")");
    if (c.expected == QpStatus::Solved) {
      if (c.z.size()) {
        BOOST_TEST(rel_err(as.z, c.z) <= 1e-8, c.name);
        BOOST_TEST(rel_err(ip.z, c.z) <= 1e-6, c.name << ": ipopt z error " << rel_err(ip.z, c.z));
      }
      BOOST_TEST(rel_err(ip.lambda_rows, as.lambda_rows) <= 1e-5, c.name);
      BOOST_TEST(rel_err(ip.lambda_bounds, as.lambda_bounds) <= 1e-5, c.name);
      BOOST_TEST(rel_err(ip.lambda_eq, as.lambda_eq) <= 1e-5, c.name);
      BOOST_TEST(std::abs(ip.objective - as.objective) <= 1e-7 * std::max(1.0, std::abs(as.objective)), c.name);
      BOOST_TEST((as_set(ip.active_set) == as_set(as.active_set)), c.name);
      check_kkt(c.qp, as, 1e-8, c.name + " (active-set)");
    } else if (c.expected == QpStatus::Infeasible) {
      check_certified_infeasible(c.qp, as, c.name);
      BOOST_TEST(!ip.has_farkas, c.name);
      BOOST_TEST(std::string(ip.detail).find("no Farkas") != std::string::npos, c.name);
    }
  }
}

BOOST_AUTO_TEST_CASE(catalogue_active_set_certificates) {
  // The part of the catalogue that needs no Ipopt: statuses and certificates of the
  // active-set backend (runs in every build).
  for (const Case& c : catalogue()) {
    const QpResult as = solve_qp(c.qp, Backend::ActiveSet);
    BOOST_TEST((as.status == c.expected), c.name);
    if (c.expected == QpStatus::Infeasible) check_certified_infeasible(c.qp, as, c.name);
    else check_kkt(c.qp, as, 1e-8, c.name);
  }
}

// ---- warm start -------------------------------------------------------------------------------------

BOOST_AUTO_TEST_CASE(warm_start_mpc_closed_loop) {
  // The closed loop of the benchmark's MPC (only g and d change from step to step): each
  // warm-started solve (from the previous step's active set) returns the cold solution.
  const int H = 9;
  ActiveSetSolver cold, warm;
  const Qp qp0 = mpc_qp(VectorXd::Zero(2), H);
  cold.setup(qp0);
  warm.setup(qp0);
  std::vector<ActiveConstraint> last;
  std::mt19937 rng(43);
  MatrixXd A(2, 2);
  A << 1, 0.5, -0.5, -0.2;
  VectorXd x = (VectorXd(2) << 4.8, -1.9).finished();
  int constrained = 0, infeasible = 0;
  for (int step = 0; step < 80; ++step) {
    const Qp q = mpc_qp(x, H);
    BOOST_TEST_REQUIRE((q.H - qp0.H).cwiseAbs().maxCoeff() == 0.0);
    const QpResult c = cold.solve(q.g, q.d, q.f);
    const QpResult& w = warm.solve(q.g, q.d, q.f, last);
    BOOST_TEST_REQUIRE((w.status == c.status), "step " << step << ": cold " << to_string(c.status) << ", warm "
                                                      << to_string(w.status));
    if (c.status == QpStatus::Infeasible) {  // a random restart outside the feasible region
      check_certified_infeasible(q, w, "step " + std::to_string(step));
      ++infeasible;
      x = (VectorXd(2) << unif(rng, -2, 2), unif(rng, -1, 1)).finished();
      last.clear();
      continue;
    }
    BOOST_TEST_REQUIRE(c.solved(), "step " << step);
    BOOST_TEST(rel_err(w.z, c.z) <= 1e-10, "step " << step);
    BOOST_TEST(rel_err(w.lambda_rows, c.lambda_rows) <= 1e-8, "step " << step);
    BOOST_TEST(rel_err(w.lambda_bounds, c.lambda_bounds) <= 1e-8, "step " << step);
    constrained += !c.active_set.empty();
    last = w.active_set;
    x = A * x + VectorXd::Constant(2, 0.5) * c.z(0) +
        VectorXd::NullaryExpr(2, [&](Eigen::Index) { return unif(rng, -0.05, 0.05); });
    if (step % 5 == 4) x = (VectorXd(2) << unif(rng, -4.9, 4.9), unif(rng, -1.95, 1.95)).finished();
  }
  BOOST_TEST(constrained >= 10);  // the sequence does exercise active constraints
  BOOST_TEST_MESSAGE("mpc closed loop: " << constrained << " constrained, " << infeasible << " infeasible solves");
}

BOOST_AUTO_TEST_CASE(warm_start_reduces_iterations) {
  // Slowly drifting problems whose active set mostly persists (7 active constraints of 40):
  // warm starts return the cold solution and take far fewer iterations in total.
  std::mt19937 rng(44);
  PlantSpec s;
  s.n = 10;
  s.m = 30;
  s.p = 1;
  s.active_rows = 5;
  s.active_bounds = 2;
  s.infinite_bound_fraction = 0;
  const Planted P = plant(rng, s);
  ActiveSetSolver cold, warm;
  cold.setup(P.qp);
  warm.setup(P.qp);
  VectorXd g = P.qp.g, d = P.qp.d;
  std::vector<ActiveConstraint> last;
  long cold_it = 0, warm_it = 0;
  for (int step = 0; step < 50; ++step) {
    g += 0.01 * random_matrix(rng, 10, 1);
    d += VectorXd::NullaryExpr(30, [&](Eigen::Index) { return unif(rng, -0.005, 0.005); });
    const QpResult c = cold.solve(g, d, P.qp.f);
    const QpResult& w = warm.solve(g, d, P.qp.f, last);
    BOOST_TEST_REQUIRE((w.status == c.status), "step " << step);
    BOOST_TEST_REQUIRE(c.solved(), "step " << step);
    BOOST_TEST(rel_err(w.z, c.z) <= 1e-10, "step " << step);
    cold_it += c.iterations;
    warm_it += w.iterations;
    last = w.active_set;
  }
  BOOST_TEST_MESSAGE("warm-start iterations: warm " << warm_it << ", cold " << cold_it);
  BOOST_TEST(warm_it * 3 < cold_it, "warm " << warm_it << " vs cold " << cold_it);
}

BOOST_AUTO_TEST_CASE(warm_start_never_changes_the_answer) {
  // Warm starts that are wrong for the problem — random sets, dependent constraints (both
  // copies of a duplicated row, both bounds of a variable), more constraints than variables,
  // the active set of an infeasible neighbour — give the cold answer.
  std::mt19937 rng(47);
  for (int trial = 0; trial < 40; ++trial) {
    PlantSpec s;
    s.n = 6;
    s.m = 16;
    s.p = trial % 3 == 0 ? 1 : 0;
    s.active_rows = 2;
    s.active_bounds = 2;
    Planted P = plant(rng, s);
    Qp& qp = P.qp;
    MatrixXd C(17, 6);
    VectorXd d(17);
    C << qp.C, qp.C.row(3);
    d << qp.d, qp.d(3);
    qp.C = C;
    qp.d = d;
    ActiveSetSolver solver;
    solver.setup(qp);
    const QpResult cold = solver.solve(qp.g, qp.d, qp.f);
    BOOST_TEST_REQUIRE(cold.solved());
    std::vector<ActiveConstraint> warm;
    for (int k = 0; k < 9; ++k) {
      const int kind = std::uniform_int_distribution<int>(0, 2)(rng);
      if (kind == 0) warm.push_back({ActiveConstraint::Kind::Row, std::uniform_int_distribution<int>(0, 16)(rng)});
      else
        warm.push_back({kind == 1 ? ActiveConstraint::Kind::Upper : ActiveConstraint::Kind::Lower,
                        std::uniform_int_distribution<int>(0, 5)(rng)});
    }
    warm.push_back({ActiveConstraint::Kind::Row, 3});
    warm.push_back({ActiveConstraint::Kind::Row, 16});
    warm.push_back({ActiveConstraint::Kind::Upper, 4});
    warm.push_back({ActiveConstraint::Kind::Lower, 4});
    const QpResult& w = solver.solve(qp.g, qp.d, qp.f, warm);
    BOOST_TEST_REQUIRE((w.status == cold.status), "trial " << trial << ": " << to_string(w.status));
    BOOST_TEST(rel_err(w.z, P.z) <= 1e-8, "trial " << trial);
    BOOST_TEST(rel_err(w.z, cold.z) <= 1e-10, "trial " << trial);
    BOOST_TEST(w.warm_start_used <= 6 - s.p);
    // The exact previous active set reproduces the answer with zero iterations.
    const std::vector<ActiveConstraint> prev = cold.active_set;
    const QpResult& again = solver.solve(qp.g, qp.d, qp.f, prev);
    BOOST_TEST(again.iterations == 0, "trial " << trial);
    BOOST_TEST(rel_err(again.z, cold.z) <= 1e-10);
  }
  // The active set of a feasible neighbour on an infeasible problem: still Infeasible, proven.
  PlantedInfeasible I = plant_infeasible(rng, 4, 3, 4, 0.5);
  Qp relaxed = I.qp;
  relaxed.d(2) += 2.0 / I.y.y_rows(2);
  ActiveSetSolver s;
  s.setup(relaxed);
  const std::vector<ActiveConstraint> prev = s.solve(relaxed.g, relaxed.d, relaxed.f).active_set;
  const QpResult& r = s.solve(I.qp.g, I.qp.d, I.qp.f, prev);
  check_certified_infeasible(I.qp, r, "warm infeasible");
}

BOOST_AUTO_TEST_CASE(setup_reuse_and_set_bounds) {
  // One setup, many right-hand sides: identical to fresh solves. set_bounds changes only the
  // bounds.
  std::mt19937 rng(53);
  PlantSpec s;
  s.n = 7;
  s.m = 20;
  s.p = 1;
  Planted P = plant(rng, s);
  ActiveSetSolver solver;
  solver.setup(P.qp);
  for (int k = 0; k < 10; ++k) {
    Qp q = P.qp;
    q.g += 0.3 * random_matrix(rng, 7, 1);
    q.d += VectorXd::NullaryExpr(20, [&](Eigen::Index) { return unif(rng, -0.2, 0.2); });
    const QpResult fresh = solve_qp(q, Backend::ActiveSet);
    const QpResult& reused = solver.solve(q.g, q.d, q.f);
    BOOST_TEST_REQUIRE((fresh.status == reused.status));
    if (fresh.solved()) BOOST_TEST(rel_err(reused.z, fresh.z) <= 1e-12);
    // The solver's own result as the warm start (the span aliases the result it overwrites).
    const QpResult& again = solver.solve(q.g, q.d, q.f, reused.active_set);
    BOOST_TEST_REQUIRE((again.status == fresh.status));
    if (fresh.solved()) {
      BOOST_TEST(rel_err(again.z, fresh.z) <= 1e-12);
      BOOST_TEST(again.iterations == 0);
    }
  }
  Qp q = P.qp;
  q.lo = VectorXd::Constant(7, -0.05);
  q.hi = VectorXd::Constant(7, 0.05);
  solver.set_bounds(q.lo, q.hi);
  const QpResult& r = solver.solve(q.g, q.d, q.f);
  const QpResult fresh = solve_qp(q, Backend::ActiveSet);
  BOOST_TEST_REQUIRE((r.status == fresh.status));
  if (r.solved()) {
    BOOST_TEST(rel_err(r.z, fresh.z) <= 1e-12);
    BOOST_TEST(r.z.cwiseAbs().maxCoeff() <= 0.05 + 1e-9);
  }
}

// ---- limits and misuse -----------------------------------------------------------------------------

BOOST_AUTO_TEST_CASE(iteration_limit) {
  // A problem needing several steps, with the cap below that: IterationLimit after exactly
  // the cap; with the default cap it solves.
  std::mt19937 rng(59);
  PlantSpec s;
  s.n = 8;
  s.m = 24;
  s.active_rows = 5;
  s.active_bounds = 2;
  const Planted P = plant(rng, s);
  const QpResult full = solve_qp(P.qp, Backend::ActiveSet);
  BOOST_TEST_REQUIRE(full.solved());
  BOOST_TEST_REQUIRE(full.iterations >= 7);
  QpSolveOptions opt;
  opt.active_set.max_iterations = 3;
  const QpResult capped = solve_qp(P.qp, Backend::ActiveSet, opt);
  BOOST_TEST((capped.status == QpStatus::IterationLimit));
  BOOST_TEST(capped.iterations == 3);
  if (ipopt_qp_available()) {
    opt.ipopt.max_iterations = 1;
    BOOST_TEST((solve_qp(P.qp, Backend::Ipopt, opt).status == QpStatus::IterationLimit));
  }
}

BOOST_AUTO_TEST_CASE(misuse_throws) {
  std::mt19937 rng(61);
  PlantSpec s;
  s.n = 4;
  s.m = 6;
  s.p = 1;
  const Planted P = plant(rng, s);
  auto throws_with = [](const Qp& qp, const std::string& needle) {
    try {
      solve_qp(qp, Backend::ActiveSet);
    } catch (const std::invalid_argument& e) {
      const std::string what = e.what();
      BOOST_TEST(what.find(needle) != std::string::npos, "message '" << what << "' lacks '" << needle << "'");
      BOOST_TEST(what.find("got") != std::string::npos, "message '" << what << "' does not say what came");
      return;
    }
    BOOST_TEST(false, "no std::invalid_argument for " << needle);
  };
  Qp q = P.qp;
  q.H = MatrixXd::Identity(4, 3);
  throws_with(q, "H must be square");
  q = P.qp;
  q.H(1, 2) = std::nan("");
  throws_with(q, "H(1, 2)");
  q = P.qp;
  q.H(0, 1) += 0.5;
  throws_with(q, "symmetric");
  q = P.qp;
  q.H = -MatrixXd::Identity(4, 4);
  throws_with(q, "positive definite");
  q = P.qp;
  q.H = (VectorXd(4) << 1, 1, 1, 1e-20).finished().asDiagonal();
  throws_with(q, "positive definite");
  q = P.qp;
  q.g.resize(3);
  throws_with(q, "g must have 4 entries");
  q = P.qp;
  q.d(2) = std::nan("");
  throws_with(q, "d(2)");
  q = P.qp;
  q.C = MatrixXd::Ones(6, 5);
  throws_with(q, "C must have n = 4 columns");
  q = P.qp;
  q.lo(1) = kInf;
  throws_with(q, "lo(1)");
  q = P.qp;
  q.hi(0) = -kInf;
  throws_with(q, "hi(0)");
  q = P.qp;
  q.hi.resize(3);
  throws_with(q, "hi must have n = 4");
  q = P.qp;
  q.f(0) = kInf;
  throws_with(q, "f(0)");
  q = P.qp;
  q.E = MatrixXd::Ones(1, 2);
  throws_with(q, "E must have n = 4 columns");

  ActiveSetSolver solver;
  BOOST_CHECK_THROW(solver.solve(P.qp.g, P.qp.d, P.qp.f), std::invalid_argument);  // before setup
  solver.setup(P.qp);
  BOOST_CHECK_THROW(solver.solve(P.qp.g, VectorXd(P.qp.d.head(5)), P.qp.f), std::invalid_argument);
  const std::vector<ActiveConstraint> bad_row{{ActiveConstraint::Kind::Row, 6}};
  BOOST_CHECK_THROW(solver.solve(P.qp.g, P.qp.d, P.qp.f, bad_row), std::invalid_argument);
  const std::vector<ActiveConstraint> bad_bound{{ActiveConstraint::Kind::Lower, -1}};
  BOOST_CHECK_THROW(solver.solve(P.qp.g, P.qp.d, P.qp.f, bad_bound), std::invalid_argument);
  BOOST_TEST(solver.solve(P.qp.g, P.qp.d, P.qp.f).solved());  // still usable after misuse

  ActiveSetOptions o;
  o.feasibility_tolerance = 0;
  BOOST_CHECK_THROW(ActiveSetSolver{o}, std::invalid_argument);
  o = {};
  o.max_iterations = 0;
  BOOST_CHECK_THROW(ActiveSetSolver{o}, std::invalid_argument);
  o = {};
  o.dependence_tolerance = std::nan("");
  BOOST_CHECK_THROW(ActiveSetSolver{o}, std::invalid_argument);
  IpoptQpOptions io;
  io.tolerance = -1;
  BOOST_CHECK_THROW(io.validate(), std::invalid_argument);

  Farkas wrong;
  wrong.y_rows = VectorXd::Zero(5);
  wrong.y_upper = VectorXd::Zero(4);
  wrong.y_lower = VectorXd::Zero(4);
  wrong.mu_eq = VectorXd::Zero(1);
  BOOST_CHECK_THROW(verify_infeasibility(P.qp, wrong), std::invalid_argument);
  wrong.y_rows = VectorXd::Zero(6);
  wrong.y_lower(0) = std::nan("");
  BOOST_CHECK_THROW(verify_infeasibility(P.qp, wrong), std::invalid_argument);
}

BOOST_AUTO_TEST_SUITE_END()

BOOST_AUTO_TEST_CASE(scaled_primal_violation_measures_what_the_active_set_tolerance_does) {
  // Rows scaled by their norm, equalities both ways, bounds unscaled: planted points on, inside
  // and just outside each constraint. (The controllers refuse an Ipopt fallback plan whose
  // violation exceeds ActiveSetOptions::feasibility_tolerance.)
  Qp qp;
  qp.H = Eigen::MatrixXd::Identity(2, 2);
  qp.g = Eigen::VectorXd::Zero(2);
  qp.C = (Eigen::MatrixXd(1, 2) << 3, 4).finished();  // ‖c‖ = 5
  qp.d = (Eigen::VectorXd(1) << 5).finished();         // 3x + 4y <= 5
  qp.lo = (Eigen::VectorXd(2) << -1, -std::numeric_limits<double>::infinity()).finished();
  qp.hi = (Eigen::VectorXd(2) << 2, 2).finished();
  qp.E = (Eigen::MatrixXd(1, 2) << 0, 2).finished();  // 2y = 1, ‖e‖ = 2
  qp.f = (Eigen::VectorXd(1) << 1).finished();
  BOOST_TEST(scaled_primal_violation(qp, (Eigen::VectorXd(2) << 1, 0.5).finished()) == 0.0);  // 3 + 2 = 5: on the row
  BOOST_TEST(scaled_primal_violation(qp, (Eigen::VectorXd(2) << 0, 0.5).finished()) == 0.0);
  // The row exceeded by 1e-6 (3x + 4y = 5 + 1e-6): a violation of 1e-6 / 5.
  BOOST_TEST(scaled_primal_violation(qp, (Eigen::VectorXd(2) << 1 + 1e-6 / 3, 0.5).finished()) ==
                 1e-6 / 5, boost::test_tools::tolerance(1e-6));
  // The equality off by 2e-6 in 2y: 1e-6 after scaling (y = 0.5 + 1e-6; the row then has slack).
  BOOST_TEST(scaled_primal_violation(qp, (Eigen::VectorXd(2) << -0.5, 0.5 + 1e-6).finished()) == 1e-6,
             boost::test_tools::tolerance(1e-6));
  // A bound exceeded by 0.25 (x = -1.25; the row and equality hold).
  BOOST_TEST(scaled_primal_violation(qp, (Eigen::VectorXd(2) << -1.25, 0.5).finished()) == 0.25);
  // NaN or a wrong size: infinitely violated, never accepted.
  BOOST_TEST(std::isinf(scaled_primal_violation(qp, (Eigen::VectorXd(2) << std::nan(""), 0.5).finished())));
  BOOST_TEST(std::isinf(scaled_primal_violation(qp, Eigen::VectorXd::Zero(3))));
}
