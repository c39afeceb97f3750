// The dense dual active-set QP solver (Goldfarb & Idnani 1983, "A numerically stable dual
// method for solving strictly convex quadratic programs", Math. Programming 27).
//
// Solves the QP of qp.h (same sign conventions and multipliers). The method, in short:
// start at the unconstrained minimiser -H⁻¹g (or at the minimiser on a warm-start active
// set), which is dual feasible; repeatedly pick the most violated constraint and raise its
// multiplier, moving z so that stationarity and the active constraints keep holding, dropping
// an active constraint whose multiplier reaches 0 on the way, until the picked constraint
// is satisfied with equality and joins the active set. Every full step increases the dual
// objective, so the active set never repeats; when nothing is violated z is optimal. When
// a violated constraint is a combination of the active normals with signs that no dual step
// can resolve, the problem is infeasible, and those combination coefficients are the Farkas
// certificate. docs/qp.md has the derivation and the notation.
//
// Numerics: H = L Lᵀ (Cholesky, once per setup) and the active normals N satisfy
// L⁻¹ N = Q [R; 0]; the solver keeps J = L⁻ᵀ Q and the upper-triangular R, updated by Givens
// rotations when a constraint is added or dropped (O(n²) per step, no refactorisation).
//
// Reuse: setup(H, C, E, lo, hi) factorises and allocates everything once; solve(g, d, f, warm)
// then changes only the vectors (the MPC Hessian and constraint matrices are constant along a
// run; the state enters g and d) and does not allocate. A warm start is the previous
// solve's active set: it may change the iteration count, never the answer (up to rounding).
//
// Not thread-safe: one solver object per thread.
#pragma once

#include <Eigen/Core>
#include <span>

#include "tubecert/mpc/qp.h"

namespace tubecert::mpc {

struct ActiveSetOptions {
  /// Primal feasibility: row i counts as violated when c_iᵀz - d_i > feasibility_tolerance ·
  /// ‖c_i‖₂ (the distance of z from the half-space exceeds it; a zero row uses scale 1), a
  /// bound when z_j - hi_j or lo_j - z_j exceeds feasibility_tolerance. The solver stops
  /// (Solved) when no inactive constraint is violated, so the returned z satisfies every
  /// constraint to this tolerance. A dependent equality row is inconsistent (Infeasible) when
  /// |e_iᵀz - f_i| > feasibility_tolerance · ‖e_i‖₂. Larger: earlier stop, less accurate z.
  double feasibility_tolerance = 1e-9;
  /// Linear dependence: a constraint with normal c is dependent on the active normals when
  /// ‖d₂‖ <= dependence_tolerance · ‖d‖, d = Jᵀc split into its components in the span of
  /// the active normals (d₁) and in the null space (d₂) — the sine of the angle between c
  /// and the active span in the metric of H⁻¹. A dependent constraint can be added only
  /// after a dual step drops an active one, and is the infeasibility exit when none can.
  /// Larger: near-dependent constraints are treated as dependent (more robust steps, a risk
  /// of declaring a barely feasible problem infeasible; verify_infeasibility decides).
  double dependence_tolerance = 1e-11;
  /// Dual step: an active inequality j limits the step (its multiplier would decrease) only
  /// when its dual direction r_j > dual_step_tolerance · max(1, ‖r‖∞). Rounding noise below
  /// it is read as 0, so it neither blocks the step nor prevents the infeasibility exit.
  double dual_step_tolerance = 1e-13;
  /// Cap on the steps of the dual method (adds plus drops) per solve; IterationLimit when hit.
  int max_iterations = 1000;
  /// H must be symmetric: max |H_ij - H_ji| <= symmetry_tolerance · max |H_ij|.
  double symmetry_tolerance = 1e-12;
  /// H counts as positive definite when its Cholesky factor exists and
  /// min_i L_ii² >= definiteness_tolerance · max_i L_ii² (a cheap reciprocal-condition test).
  double definiteness_tolerance = 1e-14;

  /// Throws std::invalid_argument naming the first invalid field (tolerances must be finite
  /// and >= 0, feasibility and dependence tolerances > 0, max_iterations >= 1).
  void validate() const;
};

class ActiveSetSolver {
 public:
  explicit ActiveSetSolver(const ActiveSetOptions& options = {});

  /// Factorises H and stores C, E and the bounds; allocates all work space. H must be n×n
  /// symmetric positive definite (ActiveSetOptions), C m×n, E p×n (zero-row matrices allowed),
  /// lo/hi of size n or empty. Throws std::invalid_argument on misuse. May be called again
  /// with other data (sizes may change).
  void setup(const Eigen::MatrixXd& H, const Eigen::MatrixXd& C, const Eigen::MatrixXd& E,
             const Eigen::VectorXd& lo, const Eigen::VectorXd& hi);
  /// setup(qp.H, qp.C, qp.E, qp.lo, qp.hi) after qp.validate().
  void setup(const Qp& qp);

  /// Replaces the bounds (sizes n or empty) without refactorising H.
  void set_bounds(const Eigen::VectorXd& lo, const Eigen::VectorXd& hi);

  /// Solves for the linear term g (n), row bounds d (m) and equality values f (p) with the
  /// matrices of the last setup(). warm_start: an active set (e.g. the previous result's
  /// active_set); entries out of range throw std::invalid_argument, duplicates, infinite
  /// bounds, dependent constraints and constraints with a negative multiplier at the
  /// warm-start point are left out; it may be this solver's own previous result.active_set
  /// (it is read before the result is overwritten). The returned reference stays valid until
  /// the next call of solve() or setup(). Does not allocate (everything is sized in setup()).
  const QpResult& solve(const Eigen::Ref<const Eigen::VectorXd>& g, const Eigen::Ref<const Eigen::VectorXd>& d,
                        const Eigen::Ref<const Eigen::VectorXd>& f,
                        std::span<const ActiveConstraint> warm_start = {});
  /// setup(qp) followed by solve(qp.g, qp.d, qp.f, warm_start).
  const QpResult& solve(const Qp& qp, std::span<const ActiveConstraint> warm_start = {});

  bool is_setup() const { return n_ > 0; }
  Eigen::Index num_variables() const { return n_; }
  Eigen::Index num_rows() const { return m_; }
  Eigen::Index num_equalities() const { return p_; }
  const ActiveSetOptions& options() const { return options_; }

 private:
  // Constraint ids inside the solver: [0, p) equalities, [p, p+m) rows,
  // [p+m, p+m+n) upper bounds, [p+m+n, p+m+2n) lower bounds.
  const QpResult& run(std::span<const ActiveConstraint> warm_start);
  int id_of(const ActiveConstraint& c) const;
  ActiveConstraint constraint_of(int id) const;
  double rhs(int id) const;
  double normal_dot(int id, const double* x) const;
  void compute_d(int id);                 // d_ = Jᵀ n_id
  bool dependent() const;                 // the test of dependence_tolerance on d_
  void add_active(int id, double multiplier);  // rotates d_ (from compute_d) into R
  void drop_active(int k);                // removes active position k
  void compute_primal_dual();             // z_, u_ from the active set (z = minimiser on it)
  bool drop_negative_multiplier();        // drops the most negative inequality multiplier
  void compute_step();                    // zdir_, r_, d2norm2_ from d_
  int most_violated(double* violation);   // -1 when none
  const QpResult& finish(QpStatus status, int iterations, const char* detail);
  const QpResult& finish_infeasible(int p_id, int iterations);

  ActiveSetOptions options_;
  Eigen::Index n_ = 0, m_ = 0, p_ = 0;
  Eigen::MatrixXd H_, C_, Ct_, E_, Et_;   // Ct_, Et_: one constraint per column
  Eigen::MatrixXd J0_;                     // L⁻ᵀ (upper triangular)
  Eigen::VectorXd lo_, hi_;                // size n, ±inf where unbounded
  Eigen::VectorXd row_scale_, eq_scale_;   // ‖c_i‖₂ (1 for a zero row), ‖e_i‖₂
  // Per-solve state (sized in setup).
  Eigen::MatrixXd J_, R_;
  Eigen::VectorXd z_, u_, d_, r_, zdir_, h_, w_, Cz_;
  const double* g_ = nullptr;
  const double* dvec_ = nullptr;
  const double* fvec_ = nullptr;
  std::vector<int> active_;          // ids of the active constraints, equalities first
  std::vector<unsigned char> is_active_;
  int q_ = 0;                        // number of active constraints
  int q_eq_ = 0;                     // of which equalities
  double d2norm2_ = 0;
  QpResult result_;
};

}  // namespace tubecert::mpc
