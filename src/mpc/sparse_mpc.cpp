// The sparse (non-condensed) MPC and RMPC QPs (sparse_mpc.h).
#include "tubecert/mpc/sparse_mpc.h"

#include <fmt/format.h>

#include <limits>
#include <stdexcept>
#include <vector>

namespace tubecert::mpc {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
using Triplet = Eigen::Triplet<double, int>;

void add_block(std::vector<Triplet>& t, Eigen::Index row, Eigen::Index col, const Eigen::MatrixXd& M, double scale) {
  for (Eigen::Index j = 0; j < M.cols(); ++j)
    for (Eigen::Index i = 0; i < M.rows(); ++i)
      if (M(i, j) != 0.0)
        t.emplace_back(static_cast<int>(row + i), static_cast<int>(col + j), scale * M(i, j));
}

}  // namespace

SparseMpcProblem::SparseMpcProblem(const MpcProblem& condensed) : condensed_(condensed) {
  const MpcProblem& c = condensed_;
  const PredictionModel& m = c.model();
  const MpcSets& sets = c.sets();
  n_ = c.state_dim();
  H_ = c.horizon();
  q_ = c.num_lambda();
  const int n = n_, H = H_;
  const bool tube = c.kind() == MpcKind::Tube;
  const Eigen::Index xs = 0, vs = static_cast<Eigen::Index>(n) * (H + 1), ls = vs + H;
  nw_ = ls + q_;

  // Objective ½wᵀPw = Σ x̄_iᵀQx̄_i + x̄_HᵀP_f x̄_H + R Σ v_i² (+ ½ε‖λ‖²).
  std::vector<Triplet> t;
  for (int i = 0; i < H; ++i) add_block(t, xs + n * i, xs + n * i, m.Q, 2.0);
  add_block(t, xs + n * H, xs + n * H, m.P_f, 2.0);
  for (int i = 0; i < H; ++i) t.emplace_back(static_cast<int>(vs + i), static_cast<int>(vs + i), 2.0 * m.R);
  for (Eigen::Index k = 0; k < q_; ++k)
    t.emplace_back(static_cast<int>(ls + k), static_cast<int>(ls + k), c.regularisation());
  P_.resize(nw_, nw_);
  P_.setFromTriplets(t.begin(), t.end());
  P_.makeCompressed();

  // Rows: the condensed rows, one for one, on the stage they come from.
  const std::vector<RowOrigin>& origins = c.row_origins();
  const Eigen::Index mrows = static_cast<Eigen::Index>(origins.size());
  t.clear();
  d0_.resize(mrows);
  tube_rows_.clear();
  std::vector<Eigen::Index> tube_set_rows;
  for (Eigen::Index r = 0; r < mrows; ++r) {
    const RowOrigin& o = origins[static_cast<std::size_t>(r)];
    switch (o.kind) {
      case RowOrigin::Kind::State:
        add_block(t, r, xs + n * o.stage, sets.state.A.row(o.set_row), 1.0);
        d0_(r) = sets.state.b(o.set_row);
        break;
      case RowOrigin::Kind::Terminal:
        add_block(t, r, xs + n * H, sets.terminal.A.row(o.set_row), 1.0);
        d0_(r) = sets.terminal.b(o.set_row);
        break;
      case RowOrigin::Kind::Mixed:
        add_block(t, r, xs + n * o.stage, sets.mixed.A.row(o.set_row).head(n), 1.0);
        if (sets.mixed.A(o.set_row, n) != 0.0)
          t.emplace_back(static_cast<int>(r), static_cast<int>(vs + o.stage), sets.mixed.A(o.set_row, n));
        d0_(r) = sets.mixed.b(o.set_row);
        break;
      case RowOrigin::Kind::Tube:
        add_block(t, r, xs, c.tube_rows().A.row(o.set_row), -1.0);
        d0_(r) = c.tube_rows().b(o.set_row);
        tube_rows_.push_back(r);
        tube_set_rows.push_back(o.set_row);
        break;
    }
  }
  C_.resize(mrows, nw_);
  C_.setFromTriplets(t.begin(), t.end());
  C_.makeCompressed();
  tube_Dx_.resize(static_cast<Eigen::Index>(tube_rows_.size()), n);
  for (std::size_t k = 0; k < tube_rows_.size(); ++k)
    tube_Dx_.row(static_cast<Eigen::Index>(k)) = -c.tube_rows().A.row(tube_set_rows[k]);

  // Equalities: the condensed ones (zonotope), x̄_0 = x (nominal), then the dynamics.
  pc_ = c.num_equalities();
  const Eigen::Index p0 = tube ? 0 : n, pe = pc_ + p0 + static_cast<Eigen::Index>(n) * H;
  t.clear();
  if (pc_ > 0) {
    // x̄0 + Gλ = x − c
    add_block(t, 0, xs, Eigen::MatrixXd::Identity(n, n), 1.0);
    add_block(t, 0, ls, c.tube_zonotope().G, 1.0);
  }
  if (!tube) add_block(t, pc_, xs, Eigen::MatrixXd::Identity(n, n), 1.0);
  const Eigen::Index dyn = pc_ + p0;
  for (int i = 0; i < H; ++i) {
    const Eigen::Index row = dyn + static_cast<Eigen::Index>(n) * i;
    add_block(t, row, xs + n * (i + 1), Eigen::MatrixXd::Identity(n, n), 1.0);
    add_block(t, row, xs + n * i, m.A, -1.0);
    add_block(t, row, vs + i, m.B, -1.0);
  }
  E_.resize(pe, nw_);
  E_.setFromTriplets(t.begin(), t.end());
  E_.makeCompressed();

  // Bounds and the map between the condensed and the sparse variables.
  lo_ = Eigen::VectorXd::Constant(nw_, -kInf);
  hi_ = Eigen::VectorXd::Constant(nw_, kInf);
  map_.clear();
  if (tube)
    for (int j = 0; j < n; ++j) map_.push_back(xs + j);
  for (int i = 0; i < H; ++i) map_.push_back(vs + i);
  for (Eigen::Index k = 0; k < q_; ++k) map_.push_back(ls + k);
  const Eigen::VectorXd& clo = c.lower_bounds();
  const Eigen::VectorXd& chi = c.upper_bounds();
  inverse_.assign(static_cast<std::size_t>(nw_), -1);
  for (std::size_t j = 0; j < map_.size(); ++j) {
    lo_(map_[j]) = clo(static_cast<Eigen::Index>(j));
    hi_(map_[j]) = chi(static_cast<Eigen::Index>(j));
    inverse_[static_cast<std::size_t>(map_[j])] = static_cast<Eigen::Index>(j);
  }
}

SparseQp SparseMpcProblem::make_qp() const {
  SparseQp qp;
  qp.H = P_;
  qp.C = C_;
  qp.E = E_;
  qp.lo = lo_;
  qp.hi = hi_;
  qp.g = Eigen::VectorXd::Zero(nw_);
  qp.d = d0_;
  qp.f = Eigen::VectorXd::Zero(E_.rows());
  return qp;
}

SparseQp SparseMpcProblem::make_qp(const Eigen::Ref<const Eigen::VectorXd>& x) const {
  SparseQp qp = make_qp();
  fill(x, qp);
  return qp;
}

void SparseMpcProblem::fill(const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::Ref<Eigen::VectorXd> g,
                            Eigen::Ref<Eigen::VectorXd> d, Eigen::Ref<Eigen::VectorXd> f) const {
  if (x.size() != n_) throw std::invalid_argument(fmt::format("SparseMpcProblem: x must have {} entries, got {}", n_, x.size()));
  if (g.size() != nw_ || d.size() != C_.rows() || f.size() != E_.rows())
    throw std::invalid_argument(fmt::format("SparseMpcProblem::fill: g, d, f must have {}, {}, {} entries, got {}, {}, {}",
                                            nw_, C_.rows(), E_.rows(), g.size(), d.size(), f.size()));
  g.setZero();
  d = d0_;
  for (std::size_t k = 0; k < tube_rows_.size(); ++k)
    d(tube_rows_[k]) += tube_Dx_.row(static_cast<Eigen::Index>(k)).dot(x);
  f.setZero();
  if (pc_ > 0) f.head(n_) = x - condensed_.tube_zonotope().c;
  if (condensed_.kind() == MpcKind::Nominal) f.segment(pc_, n_) = x;
}

void SparseMpcProblem::fill(const Eigen::Ref<const Eigen::VectorXd>& x, SparseQp& qp) const {
  if (qp.g.size() != nw_) qp.g.resize(nw_);
  if (qp.d.size() != C_.rows()) qp.d.resize(C_.rows());
  if (qp.f.size() != E_.rows()) qp.f.resize(E_.rows());
  fill(x, qp.g, qp.d, qp.f);
}

void SparseMpcProblem::to_condensed(const QpResult& s, const Eigen::Ref<const Eigen::VectorXd>& x, QpResult& out) const {
  if (s.z.size() != nw_ || s.lambda_rows.size() != C_.rows() || s.lambda_eq.size() != E_.rows() ||
      s.lambda_bounds.size() != nw_)
    throw std::invalid_argument("SparseMpcProblem::to_condensed: the result does not have the sparse problem's sizes");
  const Eigen::Index nc = static_cast<Eigen::Index>(map_.size());
  out.status = s.status;
  out.z.resize(nc);
  out.lambda_bounds.resize(nc);
  for (Eigen::Index j = 0; j < nc; ++j) {
    out.z(j) = s.z(map_[static_cast<std::size_t>(j)]);
    out.lambda_bounds(j) = s.lambda_bounds(map_[static_cast<std::size_t>(j)]);
  }
  out.lambda_rows = s.lambda_rows;
  out.lambda_eq = s.lambda_eq.head(pc_);
  out.objective = s.objective - condensed_.objective_constant(x);
  out.iterations = s.iterations;
  out.warm_start_used = 0;
  out.active_set.clear();
  for (const ActiveConstraint& a : s.active_set) {
    if (a.kind == ActiveConstraint::Kind::Row) {
      out.active_set.push_back(a);
    } else {
      const Eigen::Index j = inverse_[static_cast<std::size_t>(a.index)];
      if (j >= 0) out.active_set.push_back({a.kind, static_cast<int>(j)});
    }
  }
  out.has_farkas = s.has_farkas;
  out.detail = s.detail;
  if (s.has_farkas) {
    out.farkas.y_rows = s.farkas.y_rows;
    out.farkas.y_upper.resize(nc);
    out.farkas.y_lower.resize(nc);
    for (Eigen::Index j = 0; j < nc; ++j) {
      out.farkas.y_upper(j) = s.farkas.y_upper(map_[static_cast<std::size_t>(j)]);
      out.farkas.y_lower(j) = s.farkas.y_lower(map_[static_cast<std::size_t>(j)]);
    }
    out.farkas.mu_eq = s.farkas.mu_eq.head(pc_);
  } else {
    out.farkas = Farkas{};
  }
}

QpResult SparseMpcProblem::to_condensed(const QpResult& sparse, const Eigen::Ref<const Eigen::VectorXd>& x) const {
  QpResult out;
  to_condensed(sparse, x, out);
  return out;
}

SparseMpcSolver::SparseMpcSolver(const MpcProblem& problem, const SparseQpOptions& options)
    : problem_(problem), solver_(options), qp_(problem_.make_qp()) {
  solver_.setup(qp_);
}

const QpResult& SparseMpcSolver::solve(const Eigen::Ref<const Eigen::VectorXd>& x) {
  problem_.fill(x, qp_);
  last_ = &solver_.solve(qp_.g, qp_.d, qp_.f);
  problem_.to_condensed(*last_, x, result_);
  return result_;
}

QpResult solve_mpc_qp(const MpcProblem& problem, const Eigen::Ref<const Eigen::VectorXd>& x, Backend backend,
                      const QpSolveOptions& options) {
  if (backend == Backend::Sparse) {
    SparseMpcSolver solver(problem, options.sparse);
    return solver.solve(x);
  }
  return solve_qp(problem.make_qp(x), backend, options);
}

}  // namespace tubecert::mpc
