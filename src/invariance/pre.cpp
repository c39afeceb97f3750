// Predecessor sets Pre(S) and the robust controllable sets of (M24). See pre.h.
#include "tubecert/invariance/pre.h"
#include "tubecert/limits.h"

#include <Eigen/LU>
#include <stdexcept>
#include <string>

#include "invariance/elimination.h"

namespace tubecert {

using invariance_detail::check_pre_dimensions;
using invariance_detail::fourier_motzkin;
using invariance_detail::HSystem;
using invariance_detail::is_trivially_infeasible;
using invariance_detail::lifted_pre_system;

HalfspaceSet pre_set_halfspaces(const Polytope& S, const QMatrix& A, const QMatrix& B,
                                const Polytope& U) {
  check_pre_dimensions("pre_set_halfspaces", S, A, B, U, nullptr);
  const Eigen::Index n = A.rows();
  HalfspaceSet out;
  if (S.is_empty() || U.is_empty()) {
    out.A = QMatrix::Zero(1, n);
    out.b = QVector::Constant(1, Rational(-1));
    return out;
  }
  HSystem r = fourier_motzkin(lifted_pre_system(S, A, B, U, nullptr), B.cols(), /*bounded=*/false);
  out.A = std::move(r.A);
  out.b = std::move(r.b);
  return out;
}

Polytope pre_set(const Polytope& S, const QMatrix& A, const QMatrix& B, const Polytope& U,
                 const Polytope& within, const MixedRows& mixed) {
  check_pre_dimensions("pre_set", S, A, B, U, &within, &mixed);
  const Eigen::Index n = A.rows();
  if (S.is_empty() || U.is_empty() || within.is_empty()) return Polytope::empty(n);
  // The lifted polytope is bounded (x ∈ within, u ∈ U), so every elimination stays bounded.
  HSystem r = fourier_motzkin(lifted_pre_system(S, A, B, U, &within, &mixed), B.cols(), /*bounded=*/true);
  if (is_trivially_infeasible(r)) return Polytope::empty(n);
  return Polytope::from_halfspaces(r.A, r.b).remove_redundancy();
}

Polytope pre_set(const Polytope& S, const QMatrix& A, const QMatrix& B, const Polytope& U) {
  check_pre_dimensions("pre_set", S, A, B, U, nullptr);
  HalfspaceSet h = pre_set_halfspaces(S, A, B, U);
  if (h.A.rows() == 1 && h.A.row(0).isZero() && h.b(0) < 0) return Polytope::empty(A.rows());
  try {
    return Polytope::from_halfspaces(h.A, h.b).remove_redundancy();
  } catch (const std::invalid_argument&) {
    throw std::invalid_argument(
        "pre_set: Pre(S) is unbounded (A is singular and its kernel is not constrained); pass a "
        "bounded set to intersect with, or use pre_set_halfspaces");
  }
}

namespace {

Polytope project_vertices(const QMatrix& V, Eigen::Index n) {
  return Polytope::from_vertices(QMatrix(V.leftCols(n))).remove_redundancy();
}

Polytope pre_by_vertices_impl(const Polytope& S, const QMatrix& A, const QMatrix& B,
                              const Polytope& U, const Polytope* within, const MixedRows* mixed = nullptr) {
  const Eigen::Index n = A.rows();
  if (S.is_empty() || U.is_empty() || (within && within->is_empty())) return Polytope::empty(n);
  HSystem L = lifted_pre_system(S, A, B, U, within, mixed);
  Polytope lifted;
  try {
    lifted = Polytope::from_halfspaces(L.A, L.b);
  } catch (const std::invalid_argument&) {
    throw std::invalid_argument(
        "pre_set_by_vertices: the lifted polytope {(x, u) : A x + B u ∈ S, u ∈ U} is unbounded "
        "(A singular); pass a bounded set to intersect with");
  }
  if (lifted.is_empty()) return Polytope::empty(n);
  return project_vertices(lifted.vertices(), n);
}

}  // namespace

Polytope pre_set_by_vertices(const Polytope& S, const QMatrix& A, const QMatrix& B,
                             const Polytope& U, const Polytope& within, const MixedRows& mixed) {
  check_pre_dimensions("pre_set_by_vertices", S, A, B, U, &within, &mixed);
  return pre_by_vertices_impl(S, A, B, U, &within, &mixed);
}

Polytope pre_set_by_vertices(const Polytope& S, const QMatrix& A, const QMatrix& B,
                             const Polytope& U) {
  check_pre_dimensions("pre_set_by_vertices", S, A, B, U, nullptr);
  return pre_by_vertices_impl(S, A, B, U, nullptr);
}

Polytope pre_set_by_inverse(const Polytope& S, const QMatrix& A, const QMatrix& B,
                            const Polytope& U) {
  check_pre_dimensions("pre_set_by_inverse", S, A, B, U, nullptr);
  const Eigen::Index n = A.rows();
  Eigen::FullPivLU<QMatrix> lu(A);
  if (!lu.isInvertible())
    throw std::invalid_argument("pre_set_by_inverse: A is singular (rank " +
                                std::to_string(lu.rank()) + " < " + std::to_string(n) + ")");
  if (S.is_empty() || U.is_empty()) return Polytope::empty(n);
  const QMatrix Ainv = lu.inverse();
  // A x + B u ∈ S  ⇔  A x ∈ S ⊕ (−B U)  ⇔  x ∈ A⁻¹ (S ⊕ (−B U)).
  Polytope T = S.minkowski_sum(U.linear_map(QMatrix(-B)));
  return T.linear_map(Ainv).remove_redundancy();
}

std::vector<Polytope> robust_controllable_sets(const Polytope& Xf_bar, const QMatrix& A,
                                               const QMatrix& B, const Polytope& U_bar,
                                               const Polytope& X_bar, int H, const MixedRows& mixed) {
  if (H < 0) throw std::invalid_argument("robust_controllable_sets: H must be >= 0, got " + std::to_string(H));
  check_pre_dimensions("robust_controllable_sets", Xf_bar, A, B, U_bar, &X_bar, &mixed);
  std::vector<Polytope> K;
  K.reserve(static_cast<std::size_t>(H) + 1);
  K.push_back(Xf_bar.remove_redundancy());  // K̄_0 = X̄f
  for (int j = 1; j <= H; ++j) {  // K̄_j = Pre(K̄_{j−1}) ∩ X̄   (M24)
    if (time_limit_reached()) check_time_limit("the Pre recursion (M24) at j = " + std::to_string(j));
    // Both methods give the same set exactly (canonical forms); the choice is speed only
    // (tests/bench/bench_pre.cpp). Elimination combines every pair of rows with opposite input
    // coefficients and then reduces the ~|S|²/4 candidates; from ~100 facets of S in n >= 3
    // enumerating the lifted polytope's vertices is several times faster (15.8 s against 2.5 s
    // for the 556-facet step of examples/two_mass_drive.yaml).
    const Polytope& S = K.back();
    const bool by_vertices = A.rows() >= 3 && S.num_facets() >= kPreVertexMethodFacets;
    K.push_back(by_vertices ? pre_set_by_vertices(S, A, B, U_bar, X_bar, mixed)
                            : pre_set(S, A, B, U_bar, X_bar, mixed));
  }
  return K;
}

}  // namespace tubecert
