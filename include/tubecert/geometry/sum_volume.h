// The volume of P ⊕ Z, P a polytope and Z = {c + Gλ : ‖λ‖∞ <= 1} a zonotope, without forming
// the sum: K_H = K̄_H ⊕ Z (M24) is kept that way for n >= 3 (docs/sets.md), and its H-form
// would have O(m^{n−1}) facets.
//
// The formula (McMullen's decomposition of P ⊕ Σ segments into prisms; docs/sets.md derives
// the form used here). For every set S of k <= n linearly independent generators, pick k rows
// R where G_S[R, :] is invertible, and let L_S x = x_{R^c} − G_S[R^c, :] G_S[R, :]^{-1} x_R be
// the projection along span G_S onto the other n − k coordinates. Then
//
//   vol(P ⊕ Z) = Σ_{k=0}^{n} 2^k Σ_{|S| = k} |det G_S[R, :]| · vol_{n−k}(L_S P),
//
// every term rational (it does not depend on the choice of R). Two sizes have a closed form:
//   k = n:     |det G_S|;
//   k = n − 1: h_P(w) + h_P(−w), w the cofactor vector of the n×(n−1) matrix G_S
//              (det[G_S | x] = wᵀx), evaluated on P's vertices.
// The terms with k <= n − 2 are exact: the hull of the projected vertices (k = 0 is vol P),
// except k = 1 for a full-dimensional P, which is Cauchy's projection formula over P's facets,
// Σ_f |a_fᵀg| vol_{n−1}(F)/‖a_f‖: one hull per facet instead of one per generator.
// The k = n − 1 and k = n terms (C(m, n−1) and C(m, n) of them: the bulk) are exact when few,
// otherwise evaluated in interval arithmetic (each operation rounded outwards, the inputs
// enclosed by the doubles on either side of each rational), which proves lo <= vol <= hi.
//
// When even that is too much work (SumVolumeOptions), Z is reduced to zonotopes with fewer
// generators, Z_in ⊆ Z ⊆ Z_out, and vol(P ⊕ Z_in) <= vol(P ⊕ Z) <= vol(P ⊕ Z_out) (the volume
// grows with Z): a proven enclosure, wider the more Z is cut. Z_out keeps the largest
// generators and encloses the rest in a box (in the best of a few bases); Z_in sums groups of
// generators into one each (sum_volume.cpp says how, and why both inclusions hold).
//
// Rounding. In n >= 4 exact projection hulls of long rationals are slow (a slow A_K gives
// generators of thousands of bits). Data longer than SumVolumeOptions::round_bits are first
// rounded to doubles with the rounding on the safe side, through the reduction's two bounds:
// an inner P_in ⊆ P whose rounded vertices are checked in P exactly; inner generators shrunk by
// τ and rounded, their zonotope proven inside Z; and the rounding errors of P and of the outer
// generators as a box folded into the outer bound's box (sum_volume.cpp, round_inside and
// round_polytope).
#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include "tubecert/geometry/polytope.h"
#include "tubecert/geometry/rational.h"
#include "tubecert/geometry/zonotope.h"

namespace tubecert {

struct SumVolumeOptions {
  /// The work of the k = n − 1 and k = n terms per formula, C(m, n−1)·p + C(m, n) for m
  /// generators and p vertices of P, at most this (about 3 s per 10^8 here); beyond it Z is
  /// reduced (file comment).
  double max_work = 1e8;
  /// The exact projection hulls (the terms with 2 <= k <= n − 2) times p, at most this.
  double max_hull_points = 2e5;
  /// The k = n − 1 and k = n terms are summed exactly when there are at most this many
  /// subsets (times P's vertex count for k = n − 1), otherwise in interval arithmetic.
  double max_exact_work = 2e4;
  /// In n >= 4, P's vertices and Z's generators are rounded (file comment, "Rounding") when
  /// either has an entry of more than this many bits (numerator or denominator).
  std::int64_t round_bits = 1024;
};

struct SumVolume {
  /// Proven: lo <= vol(P ⊕ Z) <= hi (lo == hi == *exact when every term was exact).
  double lo = 0, hi = 0;
  std::optional<Rational> exact;
  /// Generators of Z (after dropping zero and merging parallel ones) and how many the formula
  /// kept: fewer than all means the enclosure by reduction of the file comment.
  std::int64_t generators = 0, generators_kept = 0;
  /// The dimension n.
  std::int64_t dim = 0;
  /// Whether P's vertices and Z's generators were rounded to doubles first (file comment).
  bool rounded = false;
  /// Subsets of sizes n − 1 and n evaluated, and exact hulls formed, over both formulas.
  double subsets = 0, hulls = 0;

  bool reduced() const { return generators_kept < generators; }
  /// The midpoint of the enclosure (the exact value when known).
  double estimate() const;
  /// (hi − lo) / (hi + lo), 0 when exact; +inf when nothing is known.
  double relative_width() const;
  /// One line: "exact", "interval arithmetic …" or "enclosure by reduction …", with the width.
  std::string method() const;
};

/// vol(P ⊕ Z), proven as above. P may be empty (volume 0) or lower-dimensional. Throws
/// std::invalid_argument when the dimensions differ.
SumVolume sum_volume(const Polytope& P, const Zonotope& Z, const SumVolumeOptions& options = {});

}  // namespace tubecert
