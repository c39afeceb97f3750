// A sparse convex QP and its interior-point solver with a sparse LDLᵀ of the KKT system
// (SuiteSparse LDL, AMD ordering). The backend for long horizons: the non-condensed MPC QP
// (sparse_mpc.h) has O(H) nonzeros, where the condensed one of mpc_problem.h has O(H²).
//
// The problem has the conventions of qp.h, with sparse matrices:
//   minimise ½ zᵀ H z + gᵀ z   s.t.   C z <= d,   lo <= z <= hi,   E z = f,
// H symmetric positive semidefinite (both triangles stored; a QP whose H is only
// semidefinite, e.g. an LP, is accepted: the method regularises it), multipliers with
//   H z + g + Cᵀ λ_rows + λ_bounds + Eᵀ λ_eq = 0,  λ_rows >= 0,  λ_bounds > 0 on upper bounds.
// Results are QpResult (qp.h); `farkas` of an Infeasible result is a certificate for the
// SparseQp (its sizes), with the same meaning as in qp.h (check it with
// verify_infeasibility(to_dense(qp), certificate)).
//
// The method (docs/qp.md, "The sparse backend"):
//   1. Mehrotra predictor–corrector primal–dual interior point on the rows G z <= h, where G
//      stacks the rows of C (each scaled to unit 2-norm) and one row ±e_j per finite bound.
//      The steps solve the quasi-definite KKT system
//          [ H + δ_p I    Gᵀ          Eᵀ     ]
//          [ G           −(W + δ_d I)  0      ]      W = diag(s ./ y)
//          [ E            0          −δ_d I  ]
//      by default in its reduced form [H + δ_p I + Gᵀ(W + δ_d I)⁻¹G, Eᵀ; E, −δ_d I] (the
//      inequality block eliminated; SparseQpOptions::reduced_kkt), with LDLᵀ (no pivoting: a
//      quasi-definite matrix has an LDLᵀ for every symmetric ordering; the ordering is AMD's,
//      computed once in setup together with the symbolic factorisation), and correct the
//      regularisation by iterative refinement against the unregularised full matrix.
//   2. Polish: from the interior-point solution, the rows with y_i > s_i are taken as the
//      active set and the equality-constrained KKT system of that set is solved (same
//      pattern, one more factorisation, refinement). The polished point is kept only when it
//      is primal feasible, its multipliers have the right signs and its KKT residuals are no
//      worse; then Solved carries an exact-active-set quality solution and `active_set`.
//   3. Infeasibility: when the primal residual stalls, the multipliers blow up or the
//      iteration cap is reached, the same interior point solves the elastic LP
//          minimise 1ᵀt  s.t.  G z − t <= h,  E z − t⁺ <= f,  −E z − t⁻ <= −f,  t >= 0.
//      Its optimal value t* is the least total violation; its dual multipliers y satisfy
//      Gᵀy + Eᵀμ = 0 (to the solver's tolerance) with hᵀy + fᵀμ = −t*, i.e. they are a Farkas
//      certificate. Infeasible is reported only when t* clears infeasibility_tolerance (on
//      the scale of the certificate's gap), and always with that certificate (has_farkas = true). Otherwise the status is
//      IterationLimit or NumericalFailure (never a guess).
#pragma once

#include <Eigen/Core>
#include <Eigen/SparseCore>
#include <memory>

#include "tubecert/mpc/qp.h"

namespace tubecert::mpc {

using SparseMatrixD = Eigen::SparseMatrix<double, Eigen::ColMajor, int>;

/// The QP of qp.h with sparse matrices (a plain value).
struct SparseQp {
  SparseMatrixD H;     // n×n, symmetric positive semidefinite, both triangles stored
  Eigen::VectorXd g;   // n
  SparseMatrixD C;     // m×n (m may be 0)
  Eigen::VectorXd d;   // m, finite
  Eigen::VectorXd lo;  // n or empty; entries finite or -inf
  Eigen::VectorXd hi;  // n or empty; entries finite or +inf
  SparseMatrixD E;     // p×n (p may be 0)
  Eigen::VectorXd f;   // p, finite

  Eigen::Index num_variables() const { return H.rows(); }
  Eigen::Index num_rows() const { return C.rows(); }
  Eigen::Index num_equalities() const { return E.rows(); }

  /// Sizes, finiteness and the symmetry of H (max |H − Hᵀ| <= 1e-12 · max |H|). Throws
  /// std::invalid_argument naming the field, what was expected and what came.
  void validate() const;
};

/// The same QP with sparse matrices (exact zeros dropped) and back.
SparseQp to_sparse(const Qp& qp);
Qp to_dense(const SparseQp& qp);

struct SparseQpOptions {
  /// Stop when the primal residuals (Gz + s − h)_i and (Ez − f)_k are each below
  /// tolerance · (1 + |(Gz)_i| + |h_i|) (resp. (1 + |(Ez)_k| + |f_k|)), the dual residual
  /// ‖Hz + g + Gᵀy + Eᵀμ‖∞ below tolerance · (1 + the largest ∞-norm of its terms) and the
  /// complementarity sᵀy below tolerance · (1 + |objective|). > 0.
  double tolerance = 1e-10;
  /// Static regularisation of the KKT matrix (δ_p on the primal block, δ_d on the dual
  /// blocks); iterative refinement removes its effect on the solution. > 0.
  double primal_regularisation = 1e-9;
  double dual_regularisation = 1e-10;
  /// Refinement steps per linear solve (each: one multiplication by the unregularised KKT
  /// matrix and one triangular solve pair); an interior-point step stops refining when its
  /// residual is below 1e-10 relative, the polish and the elastic phase at 1e-15 (the polish
  /// takes at least 3). >= 0.
  int refinement_steps = 2;
  /// Interior-point iterations per phase (main and elastic). >= 1.
  int max_iterations = 100;
  /// Solve the active-set KKT system after convergence (see the file comment).
  bool polish = true;
  /// The interior point's steps from the reduced system [H + δ_p + GᵀW̃⁻¹G, Eᵀ; E, −δ_d]
  /// (the inequality block eliminated; dimension n + p) instead of the full quasi-definite
  /// matrix (dimension n + rows + finite bounds + p). Same steps up to rounding; the polish and
  /// the elastic phase always use the full matrix.
  bool reduced_kkt = true;
  /// Infeasible needs an elastic optimum t* > infeasibility_tolerance · (1 + Σ|h_i| y_i +
  /// Σ|f_k||μ_k|), where t* is the least sum of the violations of the unit-scaled rows, bounds
  /// and equalities and (y, μ) the certificate (so the scale is that of the certificate's gap,
  /// not of rows it does not use). Problems infeasible by less are reported as the main phase
  /// ended. > 0.
  double infeasibility_tolerance = 1e-8;

  /// Throws std::invalid_argument naming the first invalid field.
  void validate() const;
};

/// Interior-point solver for SparseQp. setup() takes H, C, E and the bounds (pattern, row
/// scaling, AMD ordering, symbolic factorisation); solve() takes g, d, f. One object per
/// thread. The returned reference is valid until the next solve() or setup().
/// In the result, `active_set` lists the rows and bounds the polish took as active (without
/// a polish: those whose multiplier exceeds their slack); `iterations` counts the main
/// interior-point iterations (elastic_iterations() the others); warm starts do not exist.
class SparseQpSolver {
 public:
  explicit SparseQpSolver(const SparseQpOptions& options = {});
  ~SparseQpSolver();
  SparseQpSolver(SparseQpSolver&&) noexcept;
  SparseQpSolver& operator=(SparseQpSolver&&) noexcept;

  /// Throws std::invalid_argument on bad sizes, non-finite entries or an asymmetric H.
  void setup(const SparseMatrixD& H, const SparseMatrixD& C, const SparseMatrixD& E, const Eigen::VectorXd& lo,
             const Eigen::VectorXd& hi);
  void setup(const SparseQp& qp) { setup(qp.H, qp.C, qp.E, qp.lo, qp.hi); }
  /// Solves with the matrices of the last setup(). Throws std::invalid_argument when called
  /// before setup() or with wrong sizes or non-finite entries.
  const QpResult& solve(const Eigen::Ref<const Eigen::VectorXd>& g, const Eigen::Ref<const Eigen::VectorXd>& d,
                        const Eigen::Ref<const Eigen::VectorXd>& f);
  /// setup(qp) followed by solve(qp.g, qp.d, qp.f).
  const QpResult& solve(const SparseQp& qp);

  /// Interior-point iterations of the last solve in the elastic phase (0 when it did not run).
  int elastic_iterations() const;
  /// Whether the last Solved result is the polished one.
  bool polished() const;
  /// Dimension and number of nonzeros of L of the interior point's KKT factorisation (the
  /// reduced one unless SparseQpOptions::reduced_kkt is false), after setup.
  Eigen::Index kkt_dimension() const;
  Eigen::Index factor_nonzeros() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// SparseQpSolver(options).solve(qp) (cold, from scratch).
QpResult solve_sparse_qp(const SparseQp& qp, const SparseQpOptions& options = {});

}  // namespace tubecert::mpc
