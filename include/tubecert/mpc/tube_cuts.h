// The tube RMPC QP with Z = c + G[−1, 1]^q taken out of the variables (n >= 3): Z's facet rows
// generated on demand (docs/qp.md, "Z's facets on demand").
//
// The zonotope form of MpcProblem (mpc_problem.h) has the variables (x̄0, v, λ) with
// x̄0 + Gλ = x − c and ‖λ‖∞ <= 1. Only x̄0 meets Z, so the same feasible set in y = (x̄0, v) is
// given by the rows of Z: s aᵀ(f − x̄0) <= h_Z(a) for every facet normal a and sign s, with
// f = x − c (the λ problem's equality values, as fill() computes them). Every facet of an
// n-dimensional zonotope is spanned by n − 1 linearly independent generators, and its normal is
// their generalised cross product. In 3-D (ZonotopeFacets with dim() == 3) all of them are
// enumerated: g_i × g_j for every pair (unit 2-norm, in double) with an upper bound on h_Z(a)
// that covers the rounding, so that every row is a valid inequality of Z whatever the rounding
// of a. For n >= 4 (C(q, n − 1) candidates: 58 M for two_mass_drive) a separation oracle
// (FacetSeparator) finds a violated facet instead: the LP min h_Z(a) s.t. aᵀe = 1, whose vertex
// optimum is a facet normal and whose primal is a representation e = G λ of the point.
// TubeCutSolver solves the QP in y with the facets found so far (a pool), checks f − x̄0* (all
// facets for n = 3, the oracle for n >= 4), adds a violated facet and re-solves warm, until the
// point is accepted:
//   n = 3:  no facet is violated by more than the active-set feasibility tolerance (a distance,
//           as for every other row);
//   n >= 4: a certificate that f − x̄0* lies within that tolerance of Z (2-norm distance, with a
//           bound on the rounding), which implies the n = 3 rule (every unit facet row is met to
//           the tolerance).
// Then y* meets every constraint of the λ problem to that tolerance and is optimal for J over
// that feasible set (no ½ε‖λ‖² regularisation: the λ form's optimum lies within
// MpcProblem::regularisation_bound() of it).
//
// Infeasibility: the QP with a subset of valid rows is a relaxation of the λ problem, so a proof
// that it is infeasible (a Farkas certificate or the exact LP over make_qp(), whose rows are the
// pool's valid facet rows with offsets rounded outwards) proves the λ problem infeasible.
//
// The pool only grows until reset() (row indices stay valid, so a previous active set remains a
// warm start): a controller keeps it between the steps of one run and resets it before the next
// run. Not thread-safe; ZonotopeFacets is immutable and may be shared.
#pragma once

#include <Eigen/Core>
#include <Eigen/LU>
#include <map>
#include <memory>
#include <span>
#include <vector>

#include "tubecert/mpc/active_set_solver.h"
#include "tubecert/mpc/mpc_problem.h"

namespace tubecert::mpc {

/// The facets of a zonotope c + G[−1, 1]^q (G of full row rank n >= 3), as valid rows
/// |aᵀ(y − c)| <= h with a unit normal a (double) and h >= Σ_k |g_kᵀa| exactly (the support of
/// G[−1, 1]^q in the direction a, with a bound on the rounding added).
///   n = 3: the table of all candidate rows, a = g_i × g_j / ‖g_i × g_j‖₂ for every pair i < j
///          of non-parallel generators (every facet is one of them; the others are valid and
///          tight at an edge or a vertex): size(), normal(i), support(i).
///   n >= 4: no table; facet(span) gives the row of n − 1 generators, and FacetSeparator finds
///          the facets on demand.
class ZonotopeFacets {
 public:
  /// nullptr unless G is finite with n >= 3 rows of rank n and (n = 3) at least one pair of
  /// non-parallel generators.
  static std::shared_ptr<const ZonotopeFacets> of(const Eigen::MatrixXd& G);
  Eigen::Index dim() const { return G_.rows(); }
  /// True for n = 3 (the table); false for n >= 4 (the oracle).
  bool enumerated() const { return dim() == 3; }
  const Eigen::MatrixXd& generators() const { return G_; }

  // The table (n = 3; empty otherwise).
  Eigen::Index size() const { return h_.size(); }
  /// Row i (0 <= i < size()): unit normal and support bound.
  Eigen::Vector3d normal(Eigen::Index i) const { return A_.row(i).transpose(); }
  double support(Eigen::Index i) const { return h_(i); }
  const Eigen::Matrix<double, Eigen::Dynamic, 3>& normals() const { return A_; }
  const Eigen::VectorXd& supports() const { return h_; }
  /// a_iᵀe as most_violated() evaluates it (one expression for every row and caller).
  double row_value(Eigen::Index i, const Eigen::Vector3d& e) const;
  /// The table's largest violation at the point e (n = 3): max_i |a_iᵀe| − h_i with a_iᵀe by
  /// row_value(), the lowest i among equal maxima; writes the signed id (2i, or 2i + 1 when
  /// a_iᵀe < 0, the row −a_i). The same answer as the scan of every row, found by scanning only
  /// the cells of normals (directions grouped on the unit sphere) whose bound
  /// |cᵀe| + ρ‖e‖₂ − min h, with a margin for rounding, reaches the best value seen.
  double most_violated(const Eigen::Vector3d& e, Eigen::Index& id) const;

  /// The row spanned by the generators `span` (n − 1 indices, any n): `normal` the unit
  /// generalised cross product (in double; its sign is that of the cofactor expansion) and the
  /// returned h >= Σ_k |g_kᵀ normal| exactly. Returns a negative number when the generators are
  /// linearly dependent (no row).
  double facet(std::span<const Eigen::Index> span, Eigen::VectorXd& normal) const;
  /// An upper bound on Σ_k |g_kᵀa| for the given a (exact support of G[−1, 1]^q, any n).
  double support_bound(const Eigen::Ref<const Eigen::VectorXd>& a) const;
  /// S_j = Σ_k |G_jk| (computed in double).
  const Eigen::VectorXd& row_abs_sums() const { return S_; }

 private:
  Eigen::MatrixXd G_;
  Eigen::VectorXd S_;
  Eigen::Matrix<double, Eigen::Dynamic, 3> A_;
  Eigen::VectorXd h_;
  // The table's rows grouped by direction (n = 3): cell k holds rows [begin[k], begin[k + 1])
  // of the arrays below (a row's normal, support and index in the table), with a unit centre c
  // of the cell's normals folded to one side (a or −a), their largest distance ρ from it and
  // their smallest support.
  struct Cells {
    std::vector<Eigen::Index> begin;
    std::vector<Eigen::Vector3d> centre;
    std::vector<double> radius, h_min;
    std::vector<double> a0, a1, a2, h;
    std::vector<Eigen::Index> row;
  } cells_;
  void build_cells();
};

/// The separation oracle of Z's facets (n >= 4; any n >= 2 with G of rank n works): for a point
/// e (an offset from c) either a certificate that e lies within `tol` of Z (the 2-norm distance,
/// rounding included) or a facet of Z that e violates by more than `tol` (a distance: unit
/// normal). It solves
///     min_a  Σ_k |g_kᵀa|   s.t.  eᵀa = 1                         (the value is 1 / gauge_Z(e))
/// by a simplex method on the vertices of that piecewise-linear function: a vertex is n − 1
/// generators with g_kᵀa = 0 (a facet normal); a step leaves it along an edge and goes, by an
/// exact line search over the kinks (a long step), to the vertex where the slope turns. At the
/// optimum the multipliers give e = G λ / ρ with ‖λ‖∞ <= 1, ρ the optimal value: the candidate
/// for the certificate (λ/ρ clipped to [−1, 1], the residual bounded with its rounding), while
/// the optimal vertex's generators give the facet (ZonotopeFacets::facet: a valid row whatever
/// the rounding). Nothing is decided by the iteration itself: a returned facet is one whose
/// violation was computed from its valid row, an inside answer one whose certificate holds, and
/// anything else is Undecided (the caller falls back). The last optimal vertex is kept as the
/// warm start of the next call. Not thread-safe (workspace).
class FacetSeparator {
 public:
  enum class Answer { Inside, Violated, Undecided };
  struct Result {
    Answer answer = Answer::Undecided;
    /// Violated: the facet's generators (sorted), unit normal (signed: normalᵀe > h), h, and
    /// the side: +1 when normal is ZonotopeFacets::facet(span)'s, −1 when its negative.
    std::vector<Eigen::Index> span;
    int side = 0;
    Eigen::VectorXd normal;
    double support = 0;
    /// Violated: normalᵀe − h (> tol). Inside: the certified bound on the distance from e to Z
    /// (<= tol). Undecided: the best facet's violation, or NaN.
    double violation = 0;
    /// 1 / ρ (the gauge of e, approximately), the simplex steps of this call.
    double gauge = 0;
    int steps = 0;
  };
  explicit FacetSeparator(std::shared_ptr<const ZonotopeFacets> Z);
  const Result& separate(const Eigen::Ref<const Eigen::VectorXd>& e, double tol);
  const Result& result() const { return res_; }
  /// Steps taken by all calls so far.
  long total_steps() const { return total_steps_; }

 private:
  bool factor();       // LU of M = [g_B1ᵀ; ...; g_B(n−1)ᵀ; eᵀ]; false when (nearly) singular
  bool cold_basis();   // n − 1 generators, greedily independent of e and of each other
  bool optimise(int max_steps);
  bool certify_inside(double tol, double& bound);
  double distance_bound(const Eigen::VectorXd& lc) const;

  std::shared_ptr<const ZonotopeFacets> Z_;
  Eigen::Index n_ = 0, q_ = 0;
  std::vector<Eigen::Index> basis_;
  std::vector<signed char> sign_;  // nonbasic generators: the side of g_kᵀa = 0 (+1 / −1); basic: 0
  Eigen::VectorXd e_, a_, v_, w_, s_, lambda_, u_, rhs_, row_scale_, col_abs_;
  Eigen::MatrixXd M_;
  Eigen::PartialPivLU<Eigen::MatrixXd> lu_;
  std::vector<std::pair<double, Eigen::Index>> kinks_;
  double rho_ = 0;
  Result res_;
  long total_steps_ = 0;
};

class TubeCutSolver {
 public:
  /// `p` a tube problem in zonotope form with n >= 3 and `facets` = ZonotopeFacets::of(its G)
  /// (the table for n = 3, the oracle for n >= 4). Throws std::invalid_argument otherwise.
  TubeCutSolver(const MpcProblem& p, std::shared_ptr<const ZonotopeFacets> facets, const ActiveSetOptions& options);

  /// Solves for the λ problem's vectors g, d, f (MpcProblem::fill) from the warm start `warm`
  /// (an active set of an earlier result of this solver, or empty). `result().z` is then
  /// y = (x̄0, v); `full_z()` the same in the λ problem's layout (λ = 0: λ carries no cost, and
  /// decode()/applied_input() do not read it). At most 200 rounds of facet additions (kMaxRounds in the
  /// .cpp): past them the status is IterationLimit.
  const QpResult& solve(const Eigen::Ref<const Eigen::VectorXd>& g, const Eigen::Ref<const Eigen::VectorXd>& d,
                        const Eigen::Ref<const Eigen::VectorXd>& f, std::span<const ActiveConstraint> warm = {});
  const QpResult& result() const { return result_; }
  const Eigen::VectorXd& full_z() const { return z_full_; }
  /// Back to the state after construction for the next solve: the pool emptied (the λ problem's
  /// rows only) and the oracle made anew (separator() then points to a new one, its
  /// total_steps() from zero); result() and full_z() still hold the last solve's. A solve's
  /// floating-point result depends on the rows pooled before it, so a caller whose results must
  /// not depend on earlier solves (a sweep's cold start of every run) resets first.
  void reset();
  /// The QP of the last solve: y, the λ problem's other rows, the pool's facet rows (offsets
  /// rounded outwards: valid inequalities of Z), the bounds on y, no equalities. A relaxation of
  /// the λ problem; with every facet of Z, the same feasible set.
  Qp make_qp() const;
  /// Facets in the pool, rounds (QP solves) of the last solve, the largest facet violation of
  /// its last iterate (a distance; <= the feasibility tolerance when Solved; for n >= 4 the
  /// violation of the facet found, or when Solved the certified bound on the distance to Z).
  Eigen::Index pool_size() const { return pool_A_.rows(); }
  int rounds() const { return rounds_; }
  double last_violation() const { return last_violation_; }
  /// The pool's row k (0 <= k < pool_size()): signed unit normal a and h (the row aᵀe <= h).
  Eigen::VectorXd pool_normal(Eigen::Index k) const { return pool_A_.row(k).transpose(); }
  double pool_support(Eigen::Index k) const { return pool_h_(k); }
  /// The oracle (n >= 4; nullptr for n = 3).
  const FacetSeparator* separator() const { return separator_.get(); }
  /// n = 3: the most violated signed facet of the point e (an offset from c): returns the
  /// violation |aᵀe| − h (a distance, negative inside) and writes the signed id (2i, or 2i + 1
  /// for −a).
  double most_violated_facet(const Eigen::Ref<const Eigen::Vector3d>& e, Eigen::Index& id);

 private:
  void add_row(const Eigen::Ref<const Eigen::VectorXd>& a, double h);
  void add_facet(Eigen::Index id);
  bool add_oracle_facet(const FacetSeparator::Result& s);  // false when pooled already
  double facet_offset(Eigen::Index k, const Eigen::Ref<const Eigen::VectorXd>& f) const;

  std::shared_ptr<const ZonotopeFacets> facets_;
  ActiveSetOptions options_;
  Eigen::Index n_ = 0, ny_ = 0, m0_ = 0;
  Eigen::MatrixXd H_, C_, E_;
  Eigen::VectorXd lo_, hi_, g_, d_, f_, z_full_;
  std::vector<Eigen::Index> pool_;        // n = 3: signed facet ids, in row order after the m0_ rows
  std::vector<int> in_pool_;              // n = 3: signed id -> 1 when pooled
  std::map<std::vector<Eigen::Index>, int> pooled_spans_;  // n >= 4: span + sign -> 1 when pooled
  Eigen::MatrixXd pool_A_;                // the pool's signed unit normals (rows)
  Eigen::VectorXd pool_h_;                // and support bounds
  std::unique_ptr<FacetSeparator> separator_;
  std::vector<ActiveConstraint> warm_;
  ActiveSetSolver solver_;
  QpResult result_;
  int rounds_ = 0;
  double last_violation_ = 0;
};

}  // namespace tubecert::mpc
