// The tube RMPC QP with Z = c + G[−1, 1]^q taken out of the variables (n = 3): Z's facet rows
// generated on demand (docs/qp.md, "Z's facets on demand").
//
// The zonotope form of MpcProblem (mpc_problem.h) has the variables (x̄0, v, λ) with
// x̄0 + Gλ = x − c and ‖λ‖∞ <= 1. Only x̄0 meets Z, so the same feasible set in y = (x̄0, v) is
// given by the rows of Z: s aᵀ(f − x̄0) <= h_Z(a) for every facet normal a and sign s, with
// f = x − c (the λ problem's equality values, as fill() computes them). In 3-D every facet of
// a zonotope is spanned by two non-parallel generators, so its normal is a cross product
// g_i × g_j: ZonotopeFacets holds all of them (unit 2-norm, in double) with an upper bound on
// h_Z(a) that covers the rounding, so that every row is a valid inequality of Z whatever the
// rounding of a. TubeCutSolver solves the QP in y with the facets found so far (a pool), checks
// f − x̄0* against all facets, adds the most violated one and re-solves warm, until no facet
// is violated by more than the active-set feasibility tolerance (a distance, as for every other
// row). Then y* meets every constraint of the λ problem to that tolerance and is optimal for J
// over that feasible set (no ½ε‖λ‖² regularisation: the λ form's optimum lies within
// MpcProblem::regularisation_bound() of it).
//
// Infeasibility: the QP with a subset of valid rows is a relaxation of the λ problem, so a proof
// that it is infeasible (a Farkas certificate or the exact LP over make_qp(), whose rows are the
// pool's valid facet rows with offsets rounded outwards) proves the λ problem infeasible.
//
// The pool only grows (row indices stay valid, so a previous active set remains a warm start)
// and is kept for the life of the solver: between the steps and the runs of one controller in
// one thread. Not thread-safe; ZonotopeFacets is immutable and may be shared.
#pragma once

#include <Eigen/Core>
#include <memory>
#include <span>
#include <vector>

#include "tubecert/mpc/active_set_solver.h"
#include "tubecert/mpc/mpc_problem.h"

namespace tubecert::mpc {

/// The candidate facet rows of a 3-D zonotope c + G[−1, 1]^q: for every pair i < j of
/// non-parallel generators, a = g_i × g_j / ‖g_i × g_j‖₂ (double) and h >= Σ_k |g_kᵀa| exactly
/// (the support of G[−1, 1]^q in the direction a, with a bound on the rounding added). The rows |aᵀ(y − c)| <= h describe Z (every facet is one of
/// them; the others are valid and tight at an edge or a vertex).
class ZonotopeFacets {
 public:
  /// nullptr unless G has 3 rows and at least one pair of non-parallel generators.
  static std::shared_ptr<const ZonotopeFacets> of(const Eigen::MatrixXd& G);
  Eigen::Index size() const { return h_.size(); }
  /// Row i (0 <= i < size()): unit normal and support bound.
  Eigen::Vector3d normal(Eigen::Index i) const { return A_.row(i).transpose(); }
  double support(Eigen::Index i) const { return h_(i); }
  const Eigen::Matrix<double, Eigen::Dynamic, 3>& normals() const { return A_; }
  const Eigen::VectorXd& supports() const { return h_; }

 private:
  Eigen::Matrix<double, Eigen::Dynamic, 3> A_;
  Eigen::VectorXd h_;
};

class TubeCutSolver {
 public:
  /// `p` a tube problem in zonotope form with n = 3 and `facets` = ZonotopeFacets::of(its G).
  /// Throws std::invalid_argument otherwise.
  TubeCutSolver(const MpcProblem& p, std::shared_ptr<const ZonotopeFacets> facets, const ActiveSetOptions& options);

  /// Solves for the λ problem's vectors g, d, f (MpcProblem::fill) from the warm start `warm`
  /// (an active set of an earlier result of this solver, or empty). `result().z` is then
  /// y = (x̄0, v); `full_z()` the same in the λ problem's layout (λ = 0: λ carries no cost, and
  /// decode()/applied_input() do not read it). At most `max_rounds` facet additions.
  const QpResult& solve(const Eigen::Ref<const Eigen::VectorXd>& g, const Eigen::Ref<const Eigen::VectorXd>& d,
                        const Eigen::Ref<const Eigen::VectorXd>& f, std::span<const ActiveConstraint> warm = {});
  const QpResult& result() const { return result_; }
  const Eigen::VectorXd& full_z() const { return z_full_; }
  /// The QP of the last solve: y, the λ problem's other rows, the pool's facet rows (offsets
  /// rounded outwards: valid inequalities of Z), the bounds on y, no equalities. A relaxation of
  /// the λ problem; with every facet of Z, the same feasible set.
  Qp make_qp() const;
  /// Facets in the pool, rounds (QP solves) of the last solve, the largest facet violation of
  /// its last iterate (a distance; <= the feasibility tolerance when Solved).
  Eigen::Index pool_size() const { return static_cast<Eigen::Index>(pool_.size()); }
  int rounds() const { return rounds_; }
  double last_violation() const { return last_violation_; }
  /// The most violated signed facet of the point e (an offset from c): returns the violation
  /// |aᵀe| − h (a distance, negative inside) and writes the signed id (2i, or 2i + 1 for −a).
  double most_violated_facet(const Eigen::Ref<const Eigen::Vector3d>& e, Eigen::Index& id);

 private:
  void add_facet(Eigen::Index id);
  double facet_offset(Eigen::Index id, const Eigen::Ref<const Eigen::VectorXd>& f) const;

  std::shared_ptr<const ZonotopeFacets> facets_;
  ActiveSetOptions options_;
  Eigen::Index n_ = 0, ny_ = 0, m0_ = 0;
  Eigen::MatrixXd H_, C_, E_;
  Eigen::VectorXd lo_, hi_, g_, d_, f_, scan_, z_full_;
  std::vector<Eigen::Index> pool_;        // signed facet ids, in row order after the m0_ rows
  std::vector<int> in_pool_;              // signed id -> 1 when pooled
  std::vector<ActiveConstraint> warm_;
  ActiveSetSolver solver_;
  QpResult result_;
  int rounds_ = 0;
  double last_violation_ = 0;
};

}  // namespace tubecert::mpc
