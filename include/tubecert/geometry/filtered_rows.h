// Certified floating-point membership filter for an exact polytope (docs/geometry.md "Numbers":
// a certificate may be decided in floating point when its margin clears a proven rounding
// bound, and falls back to exact otherwise; never a bare tolerance).
//
// For the rows a_iᵀx <= b_i of a Polytope (exact rationals) it keeps ã_i, b̃_i, the doubles
// nearest to them. Given a point known only approximately, ỹ with |y_j − ỹ_j| <= r_j, it
// computes s_i = fl(b̃_i − ã_iᵀỹ) and a bound E_i >= |s_i − (b_i − a_iᵀy)|:
//
//   E_i = c·(|b̃_i| + Σ_j |ã_ij||ỹ_j|) + (1 + c)·Σ_j |ã_ij| r_j + (n+1)·2⁻¹⁰²²,
//   c = 2(n+4)·u,  u = 2⁻⁵³.
//
// Why it suffices (round-to-nearest, Higham's γ_k = ku/(1−ku)): evaluating b̃ − ã ᵀỹ with
// n products and n sums errs by at most γ_{n+1}(|b̃| + |ã|ᵀ|ỹ|); rounding a and b to double
// moves the value by at most u(|b| + |a|ᵀ|ỹ|) <= u(1+u)(|b̃| + |ã|ᵀ|ỹ|); the point's own
// uncertainty adds at most |a|ᵀr <= (1+u)|ã|ᵀr, and computing |ã|ᵀr loses at most γ_n of
// it: (1 + c) covers both. The factor 2 in c covers γ's denominator and the rounding of E
// itself; the last term covers underflow (each of the ~2n operations loses at most 2⁻¹⁰⁷⁴
// absolutely). The margin min_i (b_i − a_iᵀy) then lies in [lo, hi] with
// lo = min_i (s_i − E_i), hi = min_i (s_i + E_i): lo >= 0 proves y ∈ P, hi < 0 proves y ∉ P.
// A row whose s_i or E_i is not finite (overflow, an infinite radius) leaves the margin
// undecided: lo = −∞, hi = +∞.
#pragma once

#include <Eigen/Core>

#include "tubecert/geometry/polytope.h"

namespace tubecert {

class FilteredRows {
 public:
  FilteredRows() = default;
  explicit FilteredRows(const Polytope& P);

  /// Bounds on the exact margin min_i (b_i − a_iᵀy) for a y with |y − ỹ| <= r componentwise
  /// (r empty: ỹ is exact). `estimate` is min_i s_i, `row` the row attaining it.
  struct Margin {
    double lo = 0, hi = 0, estimate = 0;
    Eigen::Index row = -1;
    bool proves_inside() const { return lo >= 0; }
    bool proves_outside() const { return hi < 0; }
    bool decided() const { return proves_inside() || proves_outside(); }
  };
  Margin margin(const Eigen::VectorXd& y, const Eigen::VectorXd& r = Eigen::VectorXd()) const;

  Eigen::Index dim() const { return A_.cols(); }
  Eigen::Index rows() const { return A_.rows(); }

 private:
  Eigen::MatrixXd A_, absA_;
  Eigen::VectorXd b_;
};

/// The decision y ∈ P for a point given exactly as doubles: by the filter when its margin
/// clears the rounding bound (by_filter = true), otherwise by the exact margin in rational
/// arithmetic. Never wrong: the filter only decides what its proven bounds decide. A point with
/// a non-finite entry is outside (P is bounded). F must be FilteredRows(P).
struct FilteredDecision {
  bool holds = false;
  bool by_filter = false;
};
FilteredDecision filtered_contains(const Polytope& P, const FilteredRows& F, const Eigen::VectorXd& y);
/// The same for an exact point q (a name of its own: an Eigen expression would convert to
/// either argument type): the filter on q's nearest doubles with their rounding as the
/// radius (u|ỹ_j| + 2⁻¹⁰²²: to_double rounds to nearest), P's rows in rationals when it cannot
/// decide.
FilteredDecision filtered_contains_exact(const Polytope& P, const FilteredRows& F, const QVector& q);

/// u = 2⁻⁵³, the unit roundoff of double (round to nearest).
inline constexpr double kUnitRoundoff = 0x1p-53;
/// An absolute floor for the rounding bounds: 2⁻¹⁰²² covers the underflow of one operation
/// many times over.
inline constexpr double kUnderflowFloor = 0x1p-1022;

}  // namespace tubecert
