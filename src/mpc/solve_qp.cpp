// solve_qp: one entry point for the QP backends (solve_qp.h).
#include "tubecert/mpc/solve_qp.h"

#include <stdexcept>

namespace tubecert::mpc {

const char* to_string(Backend backend) {
  switch (backend) {
    case Backend::ActiveSet: return "active-set";
    case Backend::Ipopt: return "ipopt";
    case Backend::Sparse: return "sparse";
  }
  return "unknown";
}

QpResult solve_qp(const Qp& qp, Backend backend, const QpSolveOptions& options) {
  switch (backend) {
    case Backend::ActiveSet: {
      ActiveSetSolver solver(options.active_set);
      return solver.solve(qp);
    }
    case Backend::Ipopt:
      return solve_qp_ipopt(qp, options.ipopt);
    case Backend::Sparse:
      return solve_sparse_qp(to_sparse(qp), options.sparse);
  }
  throw std::invalid_argument("solve_qp: unknown backend");
}

}  // namespace tubecert::mpc
