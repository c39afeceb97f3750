// The MPC and RMPC problems of mpc_problem.h in sparse (non-condensed) form, solved by the
// interior point of sparse_qp.h, with results in the condensed problem's conventions.
//
// Variables w = (x̄_0, …, x̄_H, v_0, …, v_{H−1} [, λ_1..λ_q]) (x̄_i at n·i, v_i at n(H+1) + i,
// λ after the inputs). Constraints:
//   equalities, in this order: the condensed problem's own (zonotope form: x̄0 + Gλ = x − c);
//     nominal MPC: x̄_0 = x; then the dynamics x̄_{i+1} − A x̄_i − B v_i = 0, i = 0..H−1;
//   rows: exactly the condensed problem's rows, in its order (row_origins()): a set row
//     aᵀx̄_i <= b on the stage it belongs to, the tube rows −a_Zᵀx̄_0 <= b_Z − a_Zᵀx;
//   bounds: v_i ∈ [v_lo, v_hi], λ ∈ [−1, 1], x̄_0 in the optional box (tube); states free.
// Objective ½wᵀPw with P = blkdiag(2Q, …, 2Q, 2P_f, 2R·I_H, ε I_q): it equals J (plus ½ε‖λ‖²,
// with the condensed problem's ε), so the condensed objective is this one minus
// objective_constant(x).
//
// Why the multipliers carry over: eliminating x̄_1..x̄_H (and x̄_0 = x in the nominal problem)
// by the dynamics turns the sparse KKT conditions into the condensed ones with the same row,
// bound and zonotope-equality multipliers; the dynamics multipliers are what the elimination
// removes. The same holds for a Farkas certificate: its row, bound and (condensed) equality
// parts certify the condensed QP, with the same gap. So to_condensed() only re-indexes.
//
// Sizes: n(H+1) + H + q variables, O(H·(n² + rows per stage)) nonzeros in the KKT matrix:
// one factorisation costs O(H) where the condensed dense solver works with O(H²) matrices.
#pragma once

#include <Eigen/Core>

#include "tubecert/mpc/mpc_problem.h"
#include "tubecert/mpc/solve_qp.h"
#include "tubecert/mpc/sparse_qp.h"

namespace tubecert::mpc {

class SparseMpcProblem {
 public:
  /// The sparse form of `condensed` (a copy of it is kept, for objective_constant and the
  /// layout). Construction is O(size of the condensed problem) once; per step it is O(H).
  explicit SparseMpcProblem(const MpcProblem& condensed);

  const MpcProblem& condensed() const { return condensed_; }
  Eigen::Index num_variables() const { return nw_; }
  Eigen::Index num_rows() const { return C_.rows(); }
  Eigen::Index num_equalities() const { return E_.rows(); }
  Eigen::Index state_offset(int stage) const { return static_cast<Eigen::Index>(n_) * stage; }
  Eigen::Index input_offset() const { return static_cast<Eigen::Index>(n_) * (H_ + 1); }
  Eigen::Index lambda_offset() const { return q_ > 0 ? input_offset() + H_ : -1; }

  /// The constant matrices and bounds with vectors sized (zeros until fill()).
  SparseQp make_qp() const;
  SparseQp make_qp(const Eigen::Ref<const Eigen::VectorXd>& x) const;
  /// g (always 0), d and f for the measured state x. Throws std::invalid_argument on a wrong
  /// size of x or of the vectors.
  void fill(const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::Ref<Eigen::VectorXd> g, Eigen::Ref<Eigen::VectorXd> d,
            Eigen::Ref<Eigen::VectorXd> f) const;
  void fill(const Eigen::Ref<const Eigen::VectorXd>& x, SparseQp& qp) const;

  /// A result of the sparse QP (for the state x) in the condensed problem's conventions: z,
  /// the multipliers, the objective, the active set and the Farkas certificate, re-indexed.
  void to_condensed(const QpResult& sparse, const Eigen::Ref<const Eigen::VectorXd>& x, QpResult& out) const;
  QpResult to_condensed(const QpResult& sparse, const Eigen::Ref<const Eigen::VectorXd>& x) const;

  /// Sparse variable index of condensed variable j.
  Eigen::Index sparse_index(Eigen::Index j) const { return map_[static_cast<std::size_t>(j)]; }

 private:
  MpcProblem condensed_;
  int n_ = 0, H_ = 0;
  Eigen::Index q_ = 0, nw_ = 0, pc_ = 0;  // pc_: equalities of the condensed problem
  SparseMatrixD P_, C_, E_;
  Eigen::VectorXd lo_, hi_, d0_;
  Eigen::MatrixXd tube_Dx_;           // rows form: −A_Z (d = d0 + Dx x on the tube rows)
  std::vector<Eigen::Index> tube_rows_;  // their indices among the rows
  std::vector<Eigen::Index> map_;     // condensed variable -> sparse variable
  std::vector<Eigen::Index> inverse_; // sparse variable -> condensed variable (-1: none)
};

/// A SparseMpcProblem with its solver set up once: solve(x) per step.
class SparseMpcSolver {
 public:
  explicit SparseMpcSolver(const MpcProblem& problem, const SparseQpOptions& options = {});
  /// Solves for the measured state x; the result is in the condensed conventions (valid
  /// until the next solve).
  const QpResult& solve(const Eigen::Ref<const Eigen::VectorXd>& x);
  /// The last result in the sparse variables.
  const QpResult& sparse_result() const { return *last_; }
  const SparseMpcProblem& problem() const { return problem_; }
  const SparseQpSolver& solver() const { return solver_; }

 private:
  SparseMpcProblem problem_;
  SparseQpSolver solver_;
  SparseQp qp_;
  const QpResult* last_ = nullptr;
  QpResult result_;
};

/// One MPC QP for the state x with the chosen backend, cold, the result in the condensed
/// conventions: ActiveSet and Ipopt solve problem.make_qp(x), Sparse builds the sparse form
/// (use SparseMpcSolver to reuse it over many states).
QpResult solve_mpc_qp(const MpcProblem& problem, const Eigen::Ref<const Eigen::VectorXd>& x, Backend backend,
                      const QpSolveOptions& options = {});

}  // namespace tubecert::mpc
