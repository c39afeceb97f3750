// Zonotopes: Z = {c + G λ : ‖λ‖∞ <= 1} with centre c ∈ Qⁿ and generators G ∈ Q^{n×m}, in
// exact rational arithmetic (docs/geometry.md "Numbers": the mRPI of a box W is a zonotope and should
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
#include <optional>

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
  /// The box P as a zonotope when P's canonical H-form is an axis-aligned box (2n rows ±e_j,
  /// each side of positive width or flat), std::nullopt otherwise (P empty, or any other shape).
  static std::optional<Zonotope> from_box_polytope(const Polytope& P);

  Eigen::Index dim() const { return c_.size(); }
  Eigen::Index num_generators() const { return G_.cols(); }
  const QVector& centre() const { return c_; }
  const QMatrix& generators() const { return G_; }

  /// h_Z(a) = max_{z ∈ Z} aᵀz. Throws std::invalid_argument on a size mismatch.
  Rational support(const QVector& a) const;
  /// A point of Z attaining h_Z(a): c + Σ_i sign(g_iᵀa) g_i.
  QVector support_point(const QVector& a) const;
  /// M Z for M of size p×n.
  Zonotope map(const QMatrix& M) const;
  /// Z ⊕ other (same dimension).
  Zonotope sum(const Zonotope& other) const;
  /// t Z, t >= 0.
  Zonotope scale(const Rational& t) const;
  /// The same set with zero generators dropped and parallel ones merged (g and k g, k ≠ 0,
  /// become (1 + |k|) g): fewer generators, exactly the same zonotope.
  Zonotope reduced() const;
  /// Exact equality of the representations (same centre, same generators in the same order);
  /// a sufficient, not a necessary, condition for the sets to be equal.
  bool same_representation(const Zonotope& other) const { return c_ == other.c_ && G_ == other.G_; }

  /// x ∈ Z, by one exact LP.
  bool contains(const QVector& x) const;
  /// n-dimensional volume, exact (0 when rank G < n).
  Rational volume() const;
  /// The exact Polytope (canonical H- and V-form; see the file comment for the cost).
  Polytope to_polytope() const;

 private:
  void make_integer_generators();
  /// Σ_k G_int(k, i) a_int(k) for generator i, a = a_int / a_den (integers: no gcd per term).
  mpz_class integer_dot(Eigen::Index i, const std::vector<mpz_class>& a_int) const;

  QVector c_;
  QMatrix G_;
  // G = G_int / L with L the lcm of G's denominators (column-major n×m integers): supports
  // and support points are then sums of integer products, one fraction at the end.
  mpz_class L_ = 1;
  std::vector<mpz_class> G_int_;
};

}  // namespace tubecert
