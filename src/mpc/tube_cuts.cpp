// Z's facet rows on demand for the tube RMPC QP (include/tubecert/mpc/tube_cuts.h).
#include "tubecert/mpc/tube_cuts.h"

#include <Eigen/Geometry>
#include <Eigen/LU>

#include <cmath>
#include <limits>
#include <stdexcept>

namespace tubecert::mpc {

namespace {
constexpr double kEps = std::numeric_limits<double>::epsilon();
}

std::shared_ptr<const ZonotopeFacets> ZonotopeFacets::of(const Eigen::MatrixXd& G) {
  if (G.rows() != 3 || !G.allFinite()) return nullptr;
  // A flat Z (G of rank < 3) has no bounded facet description by generator pairs: every cross
  // product is the one plane normal, and the rows would leave Z unbounded inside that plane.
  if (Eigen::FullPivLU<Eigen::MatrixXd>(G).rank() < 3) return nullptr;
  const Eigen::Index q = G.cols();
  // S_j = Σ_k |G_jk|: Σ_k Σ_j |G_jk||a_j| = Σ_j |a_j| S_j bounds the terms of the support.
  const Eigen::Vector3d S = G.cwiseAbs().rowwise().sum();
  std::vector<Eigen::Vector3d> normals;
  normals.reserve(static_cast<std::size_t>(q * (q - 1) / 2));
  for (Eigen::Index i = 0; i < q; ++i) {
    const Eigen::Vector3d gi = G.col(i);
    for (Eigen::Index j = i + 1; j < q; ++j) {
      const Eigen::Vector3d gj = G.col(j);
      const Eigen::Vector3d a = gi.cross(gj);
      const double na = a.norm();
      if (!(na > 1e-12 * gi.norm() * gj.norm()) || !(na > 0)) continue;  // parallel (or zero) generators
      normals.push_back(a / na);
    }
  }
  if (normals.empty()) return nullptr;
  auto out = std::make_shared<ZonotopeFacets>();
  const Eigen::Index F = static_cast<Eigen::Index>(normals.size());
  out->A_.resize(F, 3);
  for (Eigen::Index r = 0; r < F; ++r) out->A_.row(r) = normals[static_cast<std::size_t>(r)].transpose();
  out->h_.resize(F);
  // h = Σ_k |g_kᵀa| in blocks (A_block · G), plus the bound on its rounding: each g_kᵀa has
  // an error of at most γ_3 Σ_j |G_jk||a_j| and the sum of q terms γ_q times the sum of the
  // terms, so 2(q + 6)u · Σ_j |a_j| S_j covers both (and the rounding of this bound itself).
  const Eigen::Index block = 2048;
  Eigen::MatrixXd P;
  for (Eigen::Index r0 = 0; r0 < F; r0 += block) {
    const Eigen::Index nb = std::min(block, F - r0);
    P.noalias() = out->A_.middleRows(r0, nb) * G;
    for (Eigen::Index r = 0; r < nb; ++r) {
      const double h = P.row(r).cwiseAbs().sum();
      const double s = out->A_.row(r0 + r).cwiseAbs().dot(S.transpose());
      out->h_(r0 + r) = h + 2.0 * static_cast<double>(q + 6) * kEps * s + std::numeric_limits<double>::denorm_min();
    }
  }
  return out;
}

TubeCutSolver::TubeCutSolver(const MpcProblem& p, std::shared_ptr<const ZonotopeFacets> facets,
                             const ActiveSetOptions& options)
    : facets_(std::move(facets)), options_(options), solver_(options) {
  if (p.kind() != MpcKind::Tube || p.tube_form() != TubeForm::Zonotope || p.state_dim() != 3 || !facets_)
    throw std::invalid_argument("TubeCutSolver: needs a tube problem with Z in zonotope form, n = 3, and its facets");
  n_ = p.state_dim();
  ny_ = n_ + p.horizon();
  m0_ = p.num_rows();
  const Eigen::Index nz = p.num_variables();
  if (p.lambda_offset() != ny_ || nz != ny_ + p.num_lambda())
    throw std::invalid_argument("TubeCutSolver: unexpected variable layout");
  // The λ's appear only in the equalities x̄0 + Gλ = x − c: the other rows must not touch them.
  if (p.num_lambda() > 0 && p.constraint_matrix().rightCols(p.num_lambda()).cwiseAbs().maxCoeff() != 0)
    throw std::invalid_argument("TubeCutSolver: a row of the problem involves λ");
  H_ = p.hessian().topLeftCorner(ny_, ny_);
  C_ = p.constraint_matrix().leftCols(ny_);
  E_.resize(0, ny_);
  lo_ = p.lower_bounds().size() ? Eigen::VectorXd(p.lower_bounds().head(ny_)) : Eigen::VectorXd();
  hi_ = p.upper_bounds().size() ? Eigen::VectorXd(p.upper_bounds().head(ny_)) : Eigen::VectorXd();
  g_.setZero(ny_);
  d_.setZero(m0_);
  f_.resize(0);
  scan_.resize(facets_->size());
  z_full_.setZero(nz);
  in_pool_.assign(static_cast<std::size_t>(2 * facets_->size()), 0);
  solver_.setup(H_, C_, E_, lo_, hi_);
}

double TubeCutSolver::most_violated_facet(const Eigen::Ref<const Eigen::Vector3d>& e, Eigen::Index& id) {
  scan_.noalias() = facets_->normals() * e;
  Eigen::Index best = 0;
  double worst = -std::numeric_limits<double>::infinity();
  const double* v = scan_.data();
  const double* h = facets_->supports().data();
  for (Eigen::Index i = 0, F = facets_->size(); i < F; ++i) {
    const double viol = std::abs(v[i]) - h[i];
    if (viol > worst) {
      worst = viol;
      best = i;
    }
  }
  id = 2 * best + (scan_(best) < 0 ? 1 : 0);
  return worst;
}

// The row s aᵀ(f − x̄0) <= h as −s aᵀ x̄0 <= h − s aᵀf, the offset rounded outwards: the
// rounding of aᵀf (γ_3 Σ|a_j f_j|) and of the two subtractions is covered by 8u (h + Σ|a_j f_j|).
double TubeCutSolver::facet_offset(Eigen::Index id, const Eigen::Ref<const Eigen::VectorXd>& f) const {
  const Eigen::Index i = id / 2;
  const double s = id % 2 == 0 ? 1.0 : -1.0;
  const Eigen::Vector3d a = facets_->normal(i);
  const double h = facets_->support(i);
  const double t = s * a.dot(f.head<3>());
  const double mag = h + a.cwiseAbs().dot(f.head<3>().cwiseAbs());
  return (h - t) + 8 * kEps * mag;
}

void TubeCutSolver::add_facet(Eigen::Index id) {
  const Eigen::Index r = C_.rows();
  C_.conservativeResize(r + 1, Eigen::NoChange);
  C_.row(r).setZero();
  const double s = id % 2 == 0 ? 1.0 : -1.0;
  C_.row(r).head<3>() = -s * facets_->normal(id / 2).transpose();
  pool_.push_back(id);
  in_pool_[static_cast<std::size_t>(id)] = 1;
  solver_.setup(H_, C_, E_, lo_, hi_);
}

const QpResult& TubeCutSolver::solve(const Eigen::Ref<const Eigen::VectorXd>& g, const Eigen::Ref<const Eigen::VectorXd>& d,
                                     const Eigen::Ref<const Eigen::VectorXd>& f, std::span<const ActiveConstraint> warm) {
  if (g.size() != z_full_.size() || d.size() != m0_ || f.size() != n_)
    throw std::invalid_argument("TubeCutSolver::solve: g, d, f must be those of the λ problem");
  g_ = g.head(ny_);
  const auto fill_offsets = [&] {
    d_.resize(C_.rows());
    d_.head(m0_) = d;
    for (std::size_t k = 0; k < pool_.size(); ++k) d_(m0_ + static_cast<Eigen::Index>(k)) = facet_offset(pool_[k], f);
  };
  fill_offsets();
  warm_.assign(warm.begin(), warm.end());
  const double tol = options_.feasibility_tolerance;
  const int max_rounds = 200;
  int iterations = 0;
  rounds_ = 0;
  last_violation_ = 0;
  for (;;) {
    ++rounds_;
    const QpResult& r = solver_.solve(g_, d_, f_, warm_);
    iterations += r.iterations;
    result_ = r;
    result_.iterations = iterations;
    if (r.status != QpStatus::Solved) return result_;
    const Eigen::Vector3d e = f.head<3>() - r.z.head<3>();
    Eigen::Index id = 0;
    last_violation_ = most_violated_facet(e, id);
    if (last_violation_ <= tol) break;
    if (in_pool_[static_cast<std::size_t>(id)] || rounds_ > max_rounds) {
      // A pooled row violated beyond the solver's tolerance (rounding of the offset only moves it
      // outwards), or too many rounds: not an answer.
      result_.status = in_pool_[static_cast<std::size_t>(id)] ? QpStatus::NumericalFailure : QpStatus::IterationLimit;
      result_.detail = "Z's facet rows on demand: no convergence";
      return result_;
    }
    warm_ = r.active_set;  // read before setup() invalidates the result
    add_facet(id);
    fill_offsets();
  }
  z_full_.setZero();
  z_full_.head(ny_) = result_.z;
  return result_;
}

Qp TubeCutSolver::make_qp() const {
  Qp qp;
  qp.H = H_;
  qp.g = g_;
  qp.C = C_;
  qp.d = d_;  // the λ problem's offsets and the pool's facet offsets (solve() keeps them sized)
  qp.lo = lo_;
  qp.hi = hi_;
  qp.E = E_;
  qp.f = f_;
  return qp;
}

}  // namespace tubecert::mpc
