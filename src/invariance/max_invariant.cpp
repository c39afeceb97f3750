// Maximal positively invariant set, Gilbert–Tan iteration. See max_invariant.h.
#include "tubecert/invariance/max_invariant.h"
#include "tubecert/limits.h"

#include <stdexcept>
#include <string>
#include <vector>

namespace tubecert {

MaxInvariantResult max_invariant_set(const QMatrix& A, const Polytope& C,
                                     const MaxInvariantOptions& opt) {
  if (A.rows() != A.cols())
    throw std::invalid_argument("max_invariant_set: A must be square, got " +
                                std::to_string(A.rows()) + "x" + std::to_string(A.cols()));
  if (A.rows() != C.dim())
    throw std::invalid_argument("max_invariant_set: A is " + std::to_string(A.rows()) +
                                "x" + std::to_string(A.rows()) + " but C is in R^" +
                                std::to_string(C.dim()));
  if (opt.max_iterations < 0)
    throw std::invalid_argument("MaxInvariantOptions::max_iterations must be >= 0");

  Polytope O = C.remove_redundancy();  // O_0 = C
  std::size_t last_new = 0;
  for (int t = 0; t <= opt.max_iterations; ++t) {
    if (time_limit_reached()) check_time_limit("Gilbert-Tan's maximal invariant set at step t = " + std::to_string(t));
    if (O.is_empty()) return {O, t};
    // Rows of A⁻¹(O_t) = {x : (F A) x <= g}; keep those not implied by O_t.
    const QMatrix FA = O.A() * A;
    const QVector& g = O.b();
    std::vector<Eigen::Index> fresh;
    for (Eigen::Index i = 0; i < FA.rows(); ++i) {
      const QVector a = FA.row(i).transpose();
      if (O.support(a) > g(i)) fresh.push_back(i);  // exact: redundant iff h_{O_t}(a) <= g_i
    }
    if (fresh.empty()) return {O, t};  // O_{t+1} = O_t: invariant and maximal
    last_new = fresh.size();
    if (t == opt.max_iterations) break;
    QMatrix Fn(static_cast<Eigen::Index>(fresh.size()), A.cols());
    QVector gn(static_cast<Eigen::Index>(fresh.size()));
    for (std::size_t k = 0; k < fresh.size(); ++k) {
      Fn.row(static_cast<Eigen::Index>(k)) = FA.row(fresh[k]);
      gn(static_cast<Eigen::Index>(k)) = g(fresh[k]);
    }
    O = O.intersect_halfspaces(Fn, gn).remove_redundancy();
  }
  throw IterationLimitError(
      "max_invariant_set: the Gilbert-Tan iteration did not terminate within "
      "MaxInvariantOptions::max_iterations = " +
      std::to_string(opt.max_iterations) + " steps (" + std::to_string(last_new) +
      " constraints at the last step were still not redundant); the closed loop may not be "
      "Schur stable, or the origin may not be in the interior of the constraint set; raise "
      "max_iterations (--max-invariant-steps) if neither applies");
}

}  // namespace tubecert
