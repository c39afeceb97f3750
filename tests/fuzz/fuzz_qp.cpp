// libFuzzer harness: the dense active-set QP solver (mpc/solve_qp.h, Backend::ActiveSet)
// against exact rational arithmetic.
//
// The bytes decode into a small strictly convex QP (mpc/qp.h): n <= 4 variables,
// H = L Lᵀ + I with L's entries in {-2, -1.5, ..., 2}, integer g, up to 5 rows C z <= d with
// small integer entries, each row scaled by a power of two (same half-space, other numbers),
// up to 2 equality rows, and per variable a lower / upper bound or none (lo > hi is allowed:
// an infeasible box). Every number is a small dyadic rational, so the data are exactly the
// doubles the solver sees, and the exact LP (geometry/lp.h) decides the true status.
//
// Oracles:
//   - the constraints are exactly feasible  => status Solved, and
//       * the KKT residuals (kkt_residuals) are within a tolerance scaled to the data,
//       * the objective is no worse than at an exactly feasible point of the LP,
//       * a warm-started re-solve from the returned active set gives the same status and z;
//   - the constraints are exactly infeasible => status Infeasible with a Farkas certificate
//     that verify_infeasibility turns into an exact proof (certificate_proves).
// IterationLimit and NumericalFailure are findings on data this small and well conditioned.
// Ipopt is not used (slow, and not safe to call from libFuzzer's threads).
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <limits>
#include <string>

#include <fmt/format.h>

#include "fuzz_util.h"
#include "tubecert/geometry/lp.h"
#include "tubecert/geometry/rational.h"
#include "tubecert/mpc/qp.h"
#include "tubecert/mpc/solve_qp.h"

namespace {

namespace mpc = tubecert::mpc;
using tubecert::QMatrix;
using tubecert::QVector;
using tubecert::Rational;
using tubecert_fuzz::ByteReader;

constexpr const char* kHarness = "fuzz_qp";
constexpr double kInf = std::numeric_limits<double>::infinity();

std::string describe(const mpc::Qp& qp) {
  // Doubles printed with enough digits to be read back exactly (the data are dyadic).
  auto mat = [](const Eigen::MatrixXd& M) {
    std::string s = "[";
    for (Eigen::Index i = 0; i < M.rows(); ++i) {
      s += i ? "; " : "";
      for (Eigen::Index j = 0; j < M.cols(); ++j) s += fmt::format("{}{}", j ? " " : "", M(i, j));
    }
    return s + "]";
  };
  auto vec = [&](const Eigen::VectorXd& v) { return mat(v.transpose()); };
  return "H = " + mat(qp.H) + ", g = " + vec(qp.g) + ", C = " + mat(qp.C) + ", d = " + vec(qp.d) +
         ", lo = " + vec(qp.lo) + ", hi = " + vec(qp.hi) + ", E = " + mat(qp.E) + ", f = " + vec(qp.f);
}

mpc::Qp decode(ByteReader& in) {
  mpc::Qp qp;
  const int n = in.in_range(1, 4);
  const int m = in.in_range(0, 5);
  const int p = in.in_range(0, 2);
  Eigen::MatrixXd L(n, n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) L(i, j) = 0.5 * in.in_range(-4, 4);
  qp.H = L * L.transpose() + Eigen::MatrixXd::Identity(n, n);  // exact: small dyadics
  qp.g.resize(n);
  for (int j = 0; j < n; ++j) qp.g(j) = in.in_range(-8, 8);
  qp.C.resize(m, n);
  qp.d.resize(m);
  for (int i = 0; i < m; ++i) {
    const double scale = std::ldexp(1.0, in.in_range(-4, 4));
    for (int j = 0; j < n; ++j) qp.C(i, j) = scale * in.in_range(-4, 4);
    qp.d(i) = scale * in.in_range(-8, 8);
  }
  qp.E.resize(p, n);
  qp.f.resize(p);
  for (int i = 0; i < p; ++i) {
    for (int j = 0; j < n; ++j) qp.E(i, j) = in.in_range(-3, 3);
    qp.f(i) = in.in_range(-4, 4);
  }
  // Bounds: none at all, or per variable a finite value or an infinite one on each side.
  if (in.flag()) {
    qp.lo.resize(n);
    qp.hi.resize(n);
    for (int j = 0; j < n; ++j) {
      const int code = in.in_range(0, 3);
      qp.lo(j) = (code & 1) ? static_cast<double>(in.in_range(-6, 4)) : -kInf;
      qp.hi(j) = (code & 2) ? static_cast<double>(in.in_range(-4, 6)) : kInf;
    }
  }
  return qp;
}

// The feasible set {C z <= d, lo <= z <= hi, E z = f} as exact rows A z <= b.
void exact_rows(const mpc::Qp& qp, QMatrix& A, QVector& b) {
  const Eigen::Index n = qp.num_variables(), m = qp.num_rows(), p = qp.num_equalities();
  Eigen::Index rows = m + 2 * p;
  for (Eigen::Index j = 0; j < qp.lo.size(); ++j) rows += std::isfinite(qp.lo(j)) + std::isfinite(qp.hi(j));
  A = QMatrix::Zero(rows, n);
  b.resize(rows);
  Eigen::Index r = 0;
  auto row = [&](const Eigen::VectorXd& a, double rhs, double sign) {
    for (Eigen::Index j = 0; j < n; ++j) A(r, j) = tubecert::from_double(sign * a(j));
    b(r++) = tubecert::from_double(sign * rhs);
  };
  for (Eigen::Index i = 0; i < m; ++i) row(qp.C.row(i).transpose(), qp.d(i), 1);
  for (Eigen::Index i = 0; i < p; ++i) {
    row(qp.E.row(i).transpose(), qp.f(i), 1);
    row(qp.E.row(i).transpose(), qp.f(i), -1);
  }
  for (Eigen::Index j = 0; j < qp.lo.size(); ++j) {
    const Eigen::VectorXd e = Eigen::VectorXd::Unit(n, j);
    if (std::isfinite(qp.hi(j))) row(e, qp.hi(j), 1);
    if (std::isfinite(qp.lo(j))) row(e, qp.lo(j), -1);
  }
}

double inf_norm(const Eigen::VectorXd& v) { return v.size() ? v.lpNorm<Eigen::Infinity>() : 0.0; }
double inf_norm(const Eigen::MatrixXd& M) { return M.size() ? M.cwiseAbs().maxCoeff() : 0.0; }

// The largest magnitude in the data (finite bounds included): the scale of the tolerances.
double data_scale(const mpc::Qp& qp) {
  double s = std::max({1.0, inf_norm(qp.H), inf_norm(qp.g), inf_norm(qp.C), inf_norm(qp.d), inf_norm(qp.E),
                       inf_norm(qp.f)});
  for (Eigen::Index j = 0; j < qp.lo.size(); ++j) {
    if (std::isfinite(qp.lo(j))) s = std::max(s, std::abs(qp.lo(j)));
    if (std::isfinite(qp.hi(j))) s = std::max(s, std::abs(qp.hi(j)));
  }
  return s;
}

void check_solved(const mpc::Qp& qp, const mpc::QpResult& res, const QMatrix& A, const QVector& b,
                  const std::string& ctx) {
  const double s = data_scale(qp);
  const double zs = 1 + inf_norm(res.z);
  const double ls = 1 + std::max({inf_norm(res.lambda_rows), inf_norm(res.lambda_bounds), inf_norm(res.lambda_eq)});
  const mpc::KktResiduals k = mpc::kkt_residuals(qp, res);
  // The solver stops at a primal violation of 1e-9·‖c_i‖₂; the factorisation of H = LLᵀ + I
  // (condition number below ~100 here) costs a few hundred ulps of the data's size.
  const double eps = 1e-8;
  const std::string kkt = fmt::format(" (stationarity {:.3g}, primal {:.3g}, dual sign {:.3g}, complementarity {:.3g}; "
                                      "scale {}, |z| {:.3g}, |lambda| {:.3g})",
                                      k.stationarity, k.primal, k.dual_sign, k.complementarity, s, zs, ls);
  FUZZ_REQUIRE(k.stationarity <= eps * s * zs * ls, ctx + ": stationarity residual too large" + kkt);
  FUZZ_REQUIRE(k.primal <= eps * s * zs, ctx + ": primal residual too large" + kkt);
  FUZZ_REQUIRE(k.dual_sign <= eps * ls, ctx + ": a multiplier of the wrong sign" + kkt);
  FUZZ_REQUIRE(k.complementarity <= eps * s * zs * ls, ctx + ": complementarity residual too large" + kkt);

  // The minimiser is no worse than any feasible point: compare with exact LP vertices
  // (minimising and maximising gᵀz; an LP point is exactly feasible).
  const Eigen::Index n = qp.num_variables();
  QVector c(n);
  for (Eigen::Index j = 0; j < n; ++j) c(j) = tubecert::from_double(qp.g(j));
  for (const tubecert::LpResult& lp : {tubecert::lp_minimize(A, b, c), tubecert::lp_maximize(A, b, c)}) {
    if (lp.x.size() != n) continue;  // unbounded LPs without a point
    const Eigen::VectorXd x = tubecert::to_double(lp.x);
    const double fx = 0.5 * x.dot(qp.H * x) + qp.g.dot(x);
    const double tol = eps * s * (1 + inf_norm(x)) * (1 + inf_norm(x)) * zs * ls;
    FUZZ_REQUIRE(res.objective <= fx + tol,
                 ctx + fmt::format(": objective {} exceeds {} at an exactly feasible point", res.objective, fx));
  }
  FUZZ_REQUIRE(std::abs(res.objective - (0.5 * res.z.dot(qp.H * res.z) + qp.g.dot(res.z))) <= eps * s * zs * zs,
               ctx + ": the reported objective is not ½zᵀHz + gᵀz at z");
}

void check_infeasible(const mpc::Qp& qp, const mpc::QpResult& res, const std::string& ctx) {
  FUZZ_REQUIRE(res.has_farkas, ctx + ": Infeasible without a Farkas certificate (detail: " + res.detail + ")");
  const mpc::InfeasibilityVerdict v = mpc::verify_infeasibility(qp, res.farkas);
  FUZZ_REQUIRE(v.infeasible, ctx + ": verify_infeasibility's exact LP says feasible, the oracle's says infeasible");
  FUZZ_REQUIRE(
      v.certificate_proves,
      ctx + fmt::format(": the certificate does not prove infeasibility exactly ({}; combination {:.3g}, "
                        "gap {:.3g}, min multiplier {:.3g}, exact gap {:.3g})",
                        v.detail, v.residuals.combination, v.residuals.gap, v.residuals.min_multiplier, v.exact_gap));
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  ByteReader in(data, size);
  const mpc::Qp qp = decode(in);
  const std::string ctx = describe(qp);
  try {
    QMatrix A;
    QVector b;
    exact_rows(qp, A, b);
    const bool feasible = tubecert::lp_feasible(A, b);
    const mpc::QpResult res = mpc::solve_qp(qp, mpc::Backend::ActiveSet);
    // TUBECERT_FUZZ_VERBOSE=1: one line per input (what a corpus covers, for triage).
    static const bool verbose = std::getenv("TUBECERT_FUZZ_VERBOSE") != nullptr;
    if (verbose)
      std::fprintf(stderr, "fuzz_qp: n %ld, m %ld, p %ld, bounds %s: exact %s, solver %s, %d iterations\n",
                   static_cast<long>(qp.num_variables()), static_cast<long>(qp.num_rows()),
                   static_cast<long>(qp.num_equalities()), qp.lo.size() ? "yes" : "no",
                   feasible ? "feasible" : "infeasible", mpc::to_string(res.status), res.iterations);
    const std::string got = std::string(", status ") + mpc::to_string(res.status) + " (" + res.detail + ")";
    if (feasible) {
      FUZZ_REQUIRE(res.status == mpc::QpStatus::Solved, ctx + ": exactly feasible, but the solver says" + got);
      check_solved(qp, res, A, b, ctx);
    } else {
      FUZZ_REQUIRE(res.status == mpc::QpStatus::Infeasible, ctx + ": exactly infeasible, but the solver says" + got);
      check_infeasible(qp, res, ctx);
    }

    // Warm start from the solver's own active set: same outcome, same minimiser.
    mpc::ActiveSetSolver solver;
    const mpc::QpResult warm = solver.solve(qp, res.active_set);
    FUZZ_REQUIRE(warm.status == res.status, ctx + ": a warm start from the returned active set changed the status to " +
                                                mpc::to_string(warm.status) + got);
    if (res.status == mpc::QpStatus::Solved) {
      const double diff = inf_norm(Eigen::VectorXd(warm.z - res.z));
      FUZZ_REQUIRE(diff <= 1e-7 * data_scale(qp) * (1 + inf_norm(res.z)),
                   ctx + fmt::format(": a warm start moved the minimiser by {:.3g}", diff));
    }
  } catch (const std::exception& e) {
    FUZZ_REQUIRE(false, ctx + ": unexpected exception: " + e.what());
  }
  return 0;
}
