// Exact maxima of many objectives over one fixed polytope (internal header of the invariance
// module), for the certificate Pre(S) ∩ within ⊆ K: one LP per facet of K over the same
// lifted polytope {(x, u) : A x + B u ∈ S, u ∈ U, x ∈ within, mixed rows}.
//
// The general exact LP (geometry/lp.h) starts every call from nothing: it canonicalises the
// whole constraint matrix, hands it to cddlib's floating-point simplex, and proves the basis
// found. Here the matrix is prepared once (canonical rationals and their doubles), a small
// dense floating-point simplex walks from the previous objective's optimal basis (a warm
// start: neighbouring facets of K have neighbouring optima), and the basis it ends in is
// proven optimal exactly:
//   primal: the vertex z_B = L_B⁻¹ b_B satisfies every row (by the proven rounding bound of
//           geometry/filtered_rows.h where it separates the slack from 0, exactly otherwise);
//           checked once per basis and cached with the exact inverse L_B⁻¹;
//   dual:   y = L_B⁻ᵀ c >= 0, exactly, for each objective.
// Together they give max cᵀz = cᵀz_B exactly (weak duality). Nothing the floating-point
// simplex does is trusted: when it fails, or the basis it proposes does not prove, maximize()
// returns nothing and the caller solves the exact LP.
#pragma once

#include <map>
#include <optional>
#include <vector>

#include <Eigen/Core>

#include "tubecert/geometry/rational.h"

namespace tubecert::invariance_detail {

class RepeatedLp {
 public:
  /// The polytope {z : L z <= b}: bounded and non-empty (the caller's LP decided that).
  RepeatedLp(const QMatrix& L, const QVector& b);

  /// Starts the next walk from a basis of rows tight at the exact point z (an optimal vertex
  /// of an exact LP over the same polytope); ignored when no such basis is found.
  void seed(const QVector& z);

  /// The exact max cᵀz, or std::nullopt when it was not proven (no seed yet, the
  /// floating-point walk failed, or its basis did not prove optimal).
  std::optional<Rational> maximize(const QVector& c);

  struct Stats {
    long proven = 0, unproven = 0, pivots = 0, bases = 0;
  };
  const Stats& stats() const { return stats_; }

 private:
  struct Basis {
    bool ok = false;  // invertible and its vertex satisfies every row
    QMatrix inverse;  // L_B⁻¹ (rows of L_B in the sorted order of the key)
    QVector z;        // L_B⁻¹ b_B
  };
  bool walk(const Eigen::VectorXd& c);  // the floating-point simplex from basis_
  const Basis& exact_basis(const std::vector<Eigen::Index>& sorted_rows);

  QMatrix L_;
  QVector b_;
  Eigen::MatrixXd Ld_, absLd_;
  Eigen::VectorXd bd_;
  bool float_ok_ = true;
  std::vector<Eigen::Index> basis_;  // current basis (d rows), empty before a seed
  std::map<std::vector<Eigen::Index>, Basis> cache_;
  Stats stats_;
};

}  // namespace tubecert::invariance_detail
