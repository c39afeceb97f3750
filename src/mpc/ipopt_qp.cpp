// The Ipopt backend of the QP layer (ipopt_qp.h). The only translation unit of the mpc module
// that includes Ipopt.
#include "tubecert/mpc/ipopt_qp.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <vector>

#include "mpc/ipopt_lock.h"

#ifdef TUBECERT_HAVE_IPOPT
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wunused-parameter"
#include <coin/IpIpoptApplication.hpp>
#include <coin/IpIpoptData.hpp>
#include <coin/IpTNLP.hpp>
#pragma GCC diagnostic pop
#endif

namespace tubecert::mpc {

void IpoptQpOptions::validate() const {
  if (!(tolerance > 0) || !std::isfinite(tolerance))
    throw std::invalid_argument(fmt::format("IpoptQpOptions.tolerance must be finite and > 0, got {}", tolerance));
  if (!(bound_relax_factor >= 0) || !std::isfinite(bound_relax_factor))
    throw std::invalid_argument(
        fmt::format("IpoptQpOptions.bound_relax_factor must be finite and >= 0, got {}", bound_relax_factor));
  if (max_iterations < 1)
    throw std::invalid_argument(fmt::format("IpoptQpOptions.max_iterations must be >= 1, got {}", max_iterations));
  if (!(active_multiplier_threshold >= 0) || !std::isfinite(active_multiplier_threshold))
    throw std::invalid_argument(fmt::format(
        "IpoptQpOptions.active_multiplier_threshold must be finite and >= 0, got {}", active_multiplier_threshold));
}

bool ipopt_qp_available() {
#ifdef TUBECERT_HAVE_IPOPT
  return true;
#else
  return false;
#endif
}

#ifdef TUBECERT_HAVE_IPOPT
namespace {

using Ipopt::Index;
using Ipopt::Number;

constexpr double kIpoptInf = 2e19;  // beyond Ipopt's nlp_{lower,upper}_bound_inf (1e19)

// min ½xᵀHx + gᵀx  s.t.  [C; E] x in [(-inf, d); (f, f)],  lo <= x <= hi.
class QpNlp : public Ipopt::TNLP {
 public:
  explicit QpNlp(const Qp& qp) : qp_(qp) {
    n_ = static_cast<Index>(qp.num_variables());
    m_ = static_cast<Index>(qp.num_rows());
    p_ = static_cast<Index>(qp.num_equalities());
    for (Index i = 0; i < m_ + p_; ++i)
      for (Index j = 0; j < n_; ++j)
        if (a(i, j) != 0) {
          jrow_.push_back(i);
          jcol_.push_back(j);
        }
    for (Index i = 0; i < n_; ++i)
      for (Index j = 0; j <= i; ++j)
        if (qp.H(i, j) != 0) {
          hrow_.push_back(i);
          hcol_.push_back(j);
        }
  }

  bool get_nlp_info(Index& n, Index& m, Index& nnz_jac_g, Index& nnz_h_lag, IndexStyleEnum& style) override {
    n = n_;
    m = m_ + p_;
    nnz_jac_g = static_cast<Index>(jrow_.size());
    nnz_h_lag = static_cast<Index>(hrow_.size());
    style = C_STYLE;
    return true;
  }

  bool get_bounds_info(Index n, Number* x_l, Number* x_u, Index, Number* g_l, Number* g_u) override {
    for (Index j = 0; j < n; ++j) {
      const double lo = qp_.lo.size() ? qp_.lo(j) : -kIpoptInf, hi = qp_.hi.size() ? qp_.hi(j) : kIpoptInf;
      x_l[j] = std::isinf(lo) ? -kIpoptInf : lo;
      x_u[j] = std::isinf(hi) ? kIpoptInf : hi;
    }
    for (Index i = 0; i < m_; ++i) {
      g_l[i] = -kIpoptInf;
      g_u[i] = qp_.d(i);
    }
    for (Index i = 0; i < p_; ++i) g_l[m_ + i] = g_u[m_ + i] = qp_.f(i);
    return true;
  }

  bool get_starting_point(Index n, bool init_x, Number* x, bool, Number*, Number*, Index, bool, Number*) override {
    if (init_x)
      for (Index j = 0; j < n; ++j) {
        double v = 0;
        if (qp_.lo.size() && v < qp_.lo(j)) v = qp_.lo(j);
        if (qp_.hi.size() && v > qp_.hi(j)) v = qp_.hi(j);
        x[j] = v;
      }
    return true;
  }

  bool eval_f(Index n, const Number* x, bool, Number& obj) override {
    const Eigen::Map<const Eigen::VectorXd> z(x, n);
    obj = 0.5 * z.dot(qp_.H * z) + qp_.g.dot(z);
    return true;
  }

  bool eval_grad_f(Index n, const Number* x, bool, Number* grad) override {
    const Eigen::Map<const Eigen::VectorXd> z(x, n);
    Eigen::Map<Eigen::VectorXd>(grad, n) = qp_.H * z + qp_.g;
    return true;
  }

  bool eval_g(Index n, const Number* x, bool, Index, Number* g) override {
    for (Index i = 0; i < m_ + p_; ++i) {
      double s = 0;
      for (Index j = 0; j < n; ++j) s += a(i, j) * x[j];
      g[i] = s;
    }
    return true;
  }

  bool eval_jac_g(Index, const Number*, bool, Index, Index nele, Index* iRow, Index* jCol, Number* values) override {
    for (Index e = 0; e < nele; ++e) {
      if (values) values[e] = a(jrow_[e], jcol_[e]);
      else {
        iRow[e] = jrow_[e];
        jCol[e] = jcol_[e];
      }
    }
    return true;
  }

  bool eval_h(Index, const Number*, bool, Number obj_factor, Index, const Number*, bool, Index nele, Index* iRow,
              Index* jCol, Number* values) override {
    for (Index e = 0; e < nele; ++e) {
      if (values) values[e] = obj_factor * qp_.H(hrow_[e], hcol_[e]);
      else {
        iRow[e] = hrow_[e];
        jCol[e] = hcol_[e];
      }
    }
    return true;
  }

  void finalize_solution(Ipopt::SolverReturn status, Index n, const Number* x, const Number* z_L, const Number* z_U,
                         Index m, const Number*, const Number* lambda, Number obj, const Ipopt::IpoptData* ip_data,
                         Ipopt::IpoptCalculatedQuantities*) override {
    status_ = status;
    x_.assign(x, x + n);
    zl_.assign(z_L, z_L + n);
    zu_.assign(z_U, z_U + n);
    lambda_.assign(lambda, lambda + m);
    obj_ = obj;
    iterations_ = ip_data ? static_cast<int>(ip_data->iter_count()) : 0;
  }

  std::vector<double> x_, zl_, zu_, lambda_;
  double obj_ = 0;
  int iterations_ = 0;
  Ipopt::SolverReturn status_ = Ipopt::UNASSIGNED;

 private:
  double a(Index i, Index j) const { return i < m_ ? qp_.C(i, j) : qp_.E(i - m_, j); }

  const Qp& qp_;
  Index n_ = 0, m_ = 0, p_ = 0;
  std::vector<Index> jrow_, jcol_, hrow_, hcol_;
};

}  // namespace
#endif

QpResult solve_qp_ipopt(const Qp& qp, const IpoptQpOptions& options) {
  options.validate();
  qp.validate();
#ifndef TUBECERT_HAVE_IPOPT
  throw std::invalid_argument("solve_qp_ipopt: tubecert was built without Ipopt");
#else
  const std::lock_guard<std::mutex> lock(ipopt_mutex());  // MUMPS is not thread-safe (ipopt_lock.h)
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app = IpoptApplicationFactory();
  app->Options()->SetStringValue("sb", "yes");
  app->Options()->SetIntegerValue("print_level", 0);
  app->Options()->SetNumericValue("tol", options.tolerance);
  app->Options()->SetNumericValue("bound_relax_factor", options.bound_relax_factor);
  app->Options()->SetIntegerValue("max_iter", options.max_iterations);
  app->Options()->SetStringValue("hessian_constant", "yes");
  app->Options()->SetStringValue("jac_c_constant", "yes");
  app->Options()->SetStringValue("jac_d_constant", "yes");
  if (app->Initialize() != Ipopt::Solve_Succeeded) throw std::runtime_error("solve_qp_ipopt: Ipopt failed to initialise");
  Ipopt::SmartPtr<QpNlp> nlp = new QpNlp(qp);
  const Ipopt::ApplicationReturnStatus st = app->OptimizeTNLP(Ipopt::SmartPtr<Ipopt::TNLP>(GetRawPtr(nlp)));

  const Eigen::Index n = qp.num_variables(), m = qp.num_rows(), p = qp.num_equalities();
  QpResult res;
  res.z.setZero(n);
  res.lambda_rows.setZero(m);
  res.lambda_bounds.setZero(n);
  res.lambda_eq.setZero(p);
  if (static_cast<Eigen::Index>(nlp->x_.size()) == n) {
    for (Eigen::Index j = 0; j < n; ++j) {
      res.z(j) = nlp->x_[j];
      res.lambda_bounds(j) = nlp->zu_[j] - nlp->zl_[j];
    }
    for (Eigen::Index i = 0; i < m; ++i) res.lambda_rows(i) = nlp->lambda_[i];
    for (Eigen::Index i = 0; i < p; ++i) res.lambda_eq(i) = nlp->lambda_[m + i];
  }
  res.objective = 0.5 * res.z.dot(qp.H * res.z) + qp.g.dot(res.z);
  res.iterations = nlp->iterations_;
  const double thr = options.active_multiplier_threshold;
  for (Eigen::Index i = 0; i < m; ++i)
    if (res.lambda_rows(i) > thr) res.active_set.push_back({ActiveConstraint::Kind::Row, static_cast<int>(i)});
  for (Eigen::Index j = 0; j < n; ++j) {
    if (res.lambda_bounds(j) > thr) res.active_set.push_back({ActiveConstraint::Kind::Upper, static_cast<int>(j)});
    if (res.lambda_bounds(j) < -thr) res.active_set.push_back({ActiveConstraint::Kind::Lower, static_cast<int>(j)});
  }
  switch (st) {
    case Ipopt::Solve_Succeeded:
      res.status = QpStatus::Solved;
      break;
    case Ipopt::Solved_To_Acceptable_Level:
      res.status = QpStatus::Solved;
      res.detail = "Ipopt: solved to acceptable level";
      break;
    case Ipopt::Infeasible_Problem_Detected:
      res.status = QpStatus::Infeasible;
      res.detail = "Ipopt: infeasible problem detected (no Farkas certificate from this backend)";
      break;
    case Ipopt::Restoration_Failed:
      res.status = QpStatus::Infeasible;
      res.detail = "Ipopt: restoration phase failed (no Farkas certificate from this backend)";
      break;
    case Ipopt::Maximum_Iterations_Exceeded:
      res.status = QpStatus::IterationLimit;
      res.detail = "Ipopt: maximum iterations exceeded";
      break;
    case Ipopt::Maximum_CpuTime_Exceeded:
      res.status = QpStatus::IterationLimit;
      res.detail = "Ipopt: time limit exceeded";
      break;
    default:
      res.status = QpStatus::NumericalFailure;
      res.detail = "Ipopt: solver failure (see Ipopt's ApplicationReturnStatus)";
      break;
  }
  return res;
#endif
}

}  // namespace tubecert::mpc
