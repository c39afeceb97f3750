// Exact membership in a zonotope Z = {c + G λ : ‖λ‖∞ <= 1}, or in a sum P ⊕ Z with P a
// polytope (K_H = K̄_H ⊕ Z of (M24)), for n >= 2; the closed-loop commands use it for n >= 3,
// where neither set is formed as a Polytope.
//
// The rows. Every facet of P ⊕ Z is orthogonal to n−1 independent directions taken from the
// generators of Z and the edge directions of P (a facet is a sum of a face of P and a face of
// Z whose dimensions add to n−1). So the candidate normals
//     a_S = the generalised cross product of the directions in S,  S an (n−1)-subset of D,
//     D = [generators of Z, edge directions of P],
// taken with both signs, include every facet normal; each gives the valid inequality
//     aᵀx <= h(a) = h_P(a) + cᵀa + Σ_i |g_iᵀa|
// (the support function of the sum), and their intersection is exactly P ⊕ Z. Rows that are
// not facets are redundant, never wrong. The exact normals are the integer cofactors of the
// directions scaled to integers, kept as the subset S and computed when a row needs them.
//
// The filter. Each row is evaluated once in double together with a proven bound on its
// rounding error; a point test computes h̃ − ãᵀỹ for a row in double, a row whose value clears
// its bound is decided by it, and only the rows it cannot decide are evaluated exactly (the
// exact normal from S, the exact support, the exact point). The verdict is therefore exact:
// never decided by a tolerance. The double normal ã of a row is either the exact normal
// rounded (2u relative per entry) or, for n = 3, the cross product of the two directions in
// double with a proven absolute bound δ on its error (no integer arithmetic; taken only when
// δ <= 2⁻⁴⁰ ‖ã‖∞, otherwise, for nearly parallel pairs, the exact product is rounded). The
// bounds of h̃ and of ãᵀỹ carry δ (the derivations are in zonotope_rows.cpp).
//
// The cells. From kCellRows rows on, the rows are also kept in a k-d tree over the directions
// of their normals (first by the entry of ‖ã‖∞ and its sign, then halved at the median of the
// coordinate of largest spread, down to leaves of at most 32 rows). A node C keeps a direction
// d, a point p (Z's, or the sum's, support point in direction d), ρ >= ‖v_i − d‖₁ over its
// normalised normals v_i, and κ <= min over its rows of η_i − (v_i − d)ᵀp minus the row's
// rounding terms (η_i = h̃_i / ‖ã_i‖∞). Then for every row of C and every point y
//     (h(a_i) − a_iᵀy) / ‖a_i‖∞  >=  κ − dᵀy − ρ ‖y − p‖∞ − (small rounding terms),
// because η_i − v_iᵀy = η_i − (v_i − d)ᵀp − dᵀy − (v_i − d)ᵀ(y − p). A point test walks the tree
// and skips every subtree whose bound exceeds max(0, the smallest upper end of a row value
// found so far): the rows of a skipped subtree are satisfied exactly and none of them attains
// the margin, so the verdict, the margin and its row are those of the full scan
// (tests/test_zonotope_facet_membership.cpp compares the two).
//
// Margins are normalised by the normal's ∞-norm: m(y) = min_rows (h(a) − aᵀy) / ‖a‖∞, the
// smallest distance to a row measured along its normal in the dual norm (the same value for
// every scaling of a). The exact margin, when asked for, is the exact minimum over the rows
// whose filtered interval can reach the smallest upper bound (so the minimiser is among them).
//
// Cost: 2·C(|D|, n−1) rows, checked against --max-facets before anything is built (LimitError).
// For the 3-state example's RMPC model Z has 333 generators (110 556 rows for Z, about 180 000
// for K_H); built in about 0.1 s, a point test then scans a few per cent of the rows.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <vector>

#include "tubecert/geometry/polytope.h"
#include "tubecert/geometry/rational.h"
#include "tubecert/geometry/zonotope.h"

// The engines behind ZonotopeMembership (geometry/zonotope_membership.h), the public interface:
// namespace geometry_detail, for the library and its tests.
namespace tubecert::geometry_detail {

class ZonotopeSumRows {
 public:
  ZonotopeSumRows() = default;
  /// The rows of Z (n >= 2, G of rank n). Throws std::invalid_argument when G has rank < n
  /// (Z flat: not the mRPI of a full-dimensional W) and LimitError when the row count exceeds
  /// the facet limit.
  explicit ZonotopeSumRows(const Zonotope& Z);
  /// The rows of P ⊕ Z (P non-empty and bounded, same dimension). Throws as above, and
  /// std::invalid_argument when P is empty or of another dimension.
  ZonotopeSumRows(const Polytope& P, const Zonotope& Z);
  /// The rows of Z (P null) or P ⊕ Z when they number at most max_rows, std::nullopt otherwise
  /// (nothing is built then). Throws as the constructors for a flat Z or an empty P.
  static std::optional<ZonotopeSumRows> if_at_most(const Polytope* P, const Zonotope& Z, std::int64_t max_rows);
  /// 2·C(directions, n−1), saturating: the row count for that many directions in R^n.
  static std::int64_t candidate_rows(std::int64_t directions, Eigen::Index n);

  Eigen::Index dim() const { return n_; }
  std::int64_t rows() const { return static_cast<std::int64_t>(h_.size()); }
  /// From this many rows on, the cell index is built.
  static constexpr std::int64_t kCellRows = 4096;
  /// The number of leaves of the tree (0: every point test scans every row).
  std::int64_t cells() const;
  /// The same rows without the cell index: every point test scans every row (for the tests and
  /// benchmarks that compare the two scans).
  ZonotopeSumRows without_cells() const;

  struct Decision {
    bool holds = false;
    /// Estimate of the normalised margin (>= 0 inside); exact when exact_margin is present.
    double margin = 0;
    std::optional<Rational> exact_margin;
    std::int64_t row = -1;         ///< the row attaining `margin`
    std::int64_t exact_rows = 0;   ///< rows the filter could not decide (evaluated exactly)
    std::int64_t rows_scanned = 0; ///< rows evaluated in double (all of them without cells)
  };

  /// y ∈ set for a point known as ỹ with |y − ỹ| <= r componentwise (r empty: ỹ is y), the
  /// exact y given by `exact_y` (called only when some row needs it). With `exact_margin` the
  /// exact margin is computed too. A non-finite ỹ is outside (the set is bounded).
  /// `margin_cutoff`: the margin estimate is wanted only below this value (a caller that keeps
  /// the smallest margin seen so far); when the margin is at least the cutoff, `margin` is the
  /// value of some row, >= the cutoff, and `row` that row. The verdict is never affected;
  /// ignored with exact_margin.
  Decision decide(const Eigen::VectorXd& y, const Eigen::VectorXd& r, const std::function<QVector()>& exact_y,
                  bool exact_margin, double margin_cutoff = INFINITY) const;
  /// The same for an exact point.
  Decision decide(const QVector& y, bool exact_margin, double margin_cutoff = INFINITY) const;

  /// The exact normalised margin (h(a) − aᵀy) / ‖a‖∞ of row `row` at y.
  Rational row_margin(std::int64_t row, const QVector& y) const;

 private:
  // Builds the rows; returns false (building nothing) when they would exceed max_rows (< 0: the
  // facet limit, which throws LimitError instead).
  bool build(const Polytope* P, const Zonotope& Z, std::int64_t max_rows = -1);
  std::vector<mpz_class> exact_normal(std::int64_t row) const;
  // The cell index over the built rows (see the header comment and the .cpp).
  void build_cells(const Eigen::MatrixXd& Gd, const Eigen::VectorXd& cd, const Eigen::MatrixXd& Vd);
  struct Cells;
  // The exact data of one row: the normal a (integers), h(a) and ‖a‖∞.
  struct ExactRow {
    std::vector<mpz_class> a;
    Rational h;
    mpz_class norm;
  };
  // Row `row`'s exact data, computed on first use and kept (a point on the boundary leaves the
  // same tight rows to the exact test again and again: a grid on X's faces, every step of a run
  // along a face). Thread-safe; copies of this object share the cache (the rows are the same).
  const ExactRow& exact_row(std::int64_t row) const;
  struct ExactCache {
    std::mutex mutex;
    std::vector<std::unique_ptr<ExactRow>> rows;
  };
  std::shared_ptr<ExactCache> cache_ = std::make_shared<ExactCache>();

  Eigen::Index n_ = 0;
  // Exact data: directions as integer columns (normals only), Z's centre and generators, P's vertices.
  std::vector<std::vector<mpz_class>> dir_;  // |D| directions, n integers each
  QVector c_;
  QMatrix G_;
  mpz_class L_ = 1;                // G = G_int / L
  std::vector<mpz_class> G_int_;   // column-major n×g integers
  QMatrix V_;  // P's vertices, one per row (0 rows: P = {0})
  // Per row: the subset S (n−1 direction indices), the sign, and the double filter data.
  std::vector<std::int32_t> subset_;  // rows × (n−1)
  std::vector<std::int8_t> sign_;
  Eigen::MatrixXd A_;      // rows × n: the normal, rounded and scaled by a power of 2 per row
  Eigen::VectorXd h_;      // h(a), rounded, same scale
  Eigen::VectorXd eh_;     // proven bound on |h(a)·2^−e − h_|
  Eigen::VectorXd norm_;   // ‖A_ row‖∞
  Eigen::VectorXd dA_;     // per row: δ, the absolute bound on ã's error from the double cross product (0: rounded exact)
  std::shared_ptr<const Cells> cells_;  // immutable; shared by copies
};

}  // namespace tubecert::geometry_detail
