// One entry point for every QP backend: solve_qp(qp, backend, options).
//
// Backend::ActiveSet is the project's dense dual active-set solver (active_set_solver.h; the
// fast path, with Farkas certificates), Backend::Ipopt the interior-point reference
// (ipopt_qp.h; no certificates), Backend::Sparse the interior point with a sparse LDLᵀ of the
// KKT system (sparse_qp.h; certificates from its elastic phase). All return a QpResult with
// the conventions of qp.h. For an MPC problem, Sparse pays off in the non-condensed form:
// solve_mpc_qp or SparseMpcSolver (sparse_mpc.h); here it gets the condensed matrices. For
// many QPs with the same H, C, E (an MPC run), keep an ActiveSetSolver and call its solve()
// with warm starts instead: this function sets up from scratch every time.
#pragma once

#include "tubecert/mpc/active_set_solver.h"
#include "tubecert/mpc/ipopt_qp.h"
#include "tubecert/mpc/qp.h"
#include "tubecert/mpc/sparse_qp.h"

namespace tubecert::mpc {

enum class Backend { ActiveSet, Ipopt, Sparse };

const char* to_string(Backend backend);

struct QpSolveOptions {
  ActiveSetOptions active_set;
  IpoptQpOptions ipopt;
  SparseQpOptions sparse;
};

/// Solves qp with the chosen backend (cold start). Throws std::invalid_argument on misuse
/// (and for Backend::Ipopt when Ipopt is not available).
QpResult solve_qp(const Qp& qp, Backend backend, const QpSolveOptions& options = {});

}  // namespace tubecert::mpc
