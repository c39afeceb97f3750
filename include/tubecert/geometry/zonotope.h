// Zonotopes: Z = {c + G λ : ‖λ‖∞ <= 1} with centre c ∈ Qⁿ and generators G ∈ Q^{n×m}, in
// exact rational arithmetic (DESIGN.md "Numbers": the mRPI of a box W is a zonotope and should
// stay one; its H-form has O(m^{n−1}) facets and is made only on request).
//
// What is cheap here and why:
//   support     h_Z(a) = cᵀa + Σ_i |g_iᵀa|                         O(nm), exact
//   map         M Z = {Mc + MG λ}                                   one product
//   sum         Z1 ⊕ Z2 = {c1 + c2, [G1 G2]}                        concatenation
//   scale       t Z = {tc, tG}, t >= 0
//   contains    x ∈ Z  ⟺  ∃λ: Gλ = x − c, ‖λ‖∞ <= 1                  one exact LP (geometry/lp.h)
//   volume      vol Z = 2ⁿ Σ_{|S| = n} |det G_S|                     exact; C(m, n) determinants
//   H-form      one facet pair ±a per (n−1)-subset S of rank n−1, a the generalised cross product
//               of G_S (its cofactors), offsets h_Z(±a)               C(m, n−1) supports
// to_polytope() builds the H-form for a full-dimensional zonotope (and falls back to
// Minkowski sums of segments in the Polytope engine when G has rank < n or n = 1).
#pragma once

#include <Eigen/Core>

#include "tubecert/geometry/polytope.h"
#include "tubecert/geometry/rational.h"

namespace tubecert {

class Zonotope {
 public:
  /// The point {0} in R⁰.
  Zonotope() = default;
  /// Throws std::invalid_argument when generators.rows() != centre.size().
  Zonotope(QVector centre, QMatrix generators);
  /// The box ∏[lo_i, hi_i]: centre (lo + hi)/2, one generator (hi_i − lo_i)/2 e_i per
  /// non-degenerate side. Throws std::invalid_argument when sizes differ or lo_i > hi_i.
  static Zonotope box(const QVector& lo, const QVector& hi);

  Eigen::Index dim() const { return c_.size(); }
  Eigen::Index num_generators() const { return G_.cols(); }
  const QVector& centre() const { return c_; }
  const QMatrix& generators() const { return G_; }

  /// h_Z(a) = max_{z ∈ Z} aᵀz. Throws std::invalid_argument on a size mismatch.
  Rational support(const QVector& a) const;
  /// M Z for M of size p×n.
  Zonotope map(const QMatrix& M) const;
  /// Z ⊕ other (same dimension).
  Zonotope sum(const Zonotope& other) const;
  /// t Z, t >= 0.
  Zonotope scale(const Rational& t) const;
  /// The same set with zero generators dropped and parallel ones merged (g and k g, k ≠ 0,
  /// become (1 + |k|) g): fewer generators, exactly the same zonotope.
  Zonotope reduced() const;

  /// x ∈ Z, by one exact LP.
  bool contains(const QVector& x) const;
  /// n-dimensional volume, exact (0 when rank G < n).
  Rational volume() const;
  /// The exact Polytope (canonical H- and V-form; see the file comment for the cost).
  Polytope to_polytope() const;

 private:
  QVector c_;
  QMatrix G_;
};

}  // namespace tubecert
