// Bounded convex polytopes in Rⁿ over exact rationals (docs/geometry.md).
#pragma once

#include <Eigen/Core>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "tubecert/geometry/rational.h"

namespace tubecert {

struct PolytopeAccess;  // internal (src/geometry)

/// Result of a containment test inner ⊆ outer, with the worst margin and where it occurs.
///
/// margin = min over the rows i of outer.A() of ( b_i − h_inner(a_i) ); the rows are the
/// canonical H-representation of the outer set (facets with max-norm-1 normals, plus the
/// equality pairs of a lower-dimensional set). holds ⇔ margin >= 0 ⇔ inner ⊆ outer.
/// `row` is the row index in outer.A() attaining the minimum, `witness` a vertex of inner
/// attaining h_inner(a_row). If inner is empty: holds = true, margin = 0, row = −1,
/// witness empty.
struct ContainmentMargin {
  bool holds = false;
  Rational margin;
  Eigen::Index row = -1;
  QVector witness;
};

/// A bounded convex polytope P ⊂ Rⁿ in exact rational arithmetic.
///
/// Representation. P is stored as an immutable value holding an H-representation
/// {x : A x <= b}, a V-representation conv(rows of V), or both; whichever is missing is
/// computed on first use and cached. The accessors return the canonical forms:
///   * vertices(): exactly the extreme points, one per row, no duplicates. In 2-D they are
///     in counter-clockwise order starting at the lowest vertex (smallest y, then smallest
///     x); in other dimensions in lexicographic order.
///   * A(), b(): an irredundant H-representation. Every inequality row is scaled so that its
///     largest absolute coefficient is 1 (max-norm 1; an axis-aligned facet reads ±x_j <= c).
///     In 2-D the facets follow the counter-clockwise edge order (edge v_i → v_{i+1}).
/// Two Polytopes describing the same set have identical vertices() (and A(), b()).
///
/// Lower-dimensional sets (a segment or a point in 2-D, a polygon in 3-D, ...) are
/// supported. Their affine hull {x : E x = f} (E in reduced row echelon form, n − d rows for
/// affine dimension d) is stored in A(), b() as the FIRST 2(n − d) rows, in pairs
/// (e_k, f_k), (−e_k, −f_k); num_equalities() = n − d counts the pairs. The remaining rows
/// are the facets relative to the affine hull, with normals reduced to zero in E's pivot
/// columns. A single point p is n pairs ±x_j <= ±p_j.
///
/// The empty set keeps its ambient dimension n: is_empty() is true, vertices() has 0 rows,
/// A(), b() is the single infeasible row 0ᵀx <= −1, affine_dim() = −1, volume() = 0.
/// A default-constructed Polytope is the empty set in R⁰ (a placeholder).
///
/// Boundedness. Only bounded sets are polytopes: from_halfspaces() throws
/// std::invalid_argument if {A x <= b} is non-empty and unbounded (an empty system is fine
/// and gives the empty set). preimage() and pontryagin_difference(∅) throw for the same
/// reason. Dimension mismatches between operands throw std::invalid_argument, as do
/// bounding_box(), interior_point() and chebyshev_center() on the empty set.
///
/// Exactness. Every operation is exact; there is no tolerance anywhere (no Options struct is
/// needed). 1-D and 2-D sets use specialised exact algorithms (interval arithmetic; a sorted
/// half-plane pass with a certified result and polygon clipping as fallback, Andrew's
/// monotone chain, edge-merge Minkowski sums, O(log n) support by binary search on the edge
/// angles); dimensions >= 3 use an exact quickhull in integer arithmetic (facets; vertices
/// through the polar set), with cddlib's double description in GMP rationals as fallback for
/// lower-dimensional sets.
///
/// Thread safety. A Polytope is an immutable value; copies share their cache. The lazy
/// cache is filled under std::call_once, so const methods may be called concurrently on the
/// same object from several threads. cddlib calls are serialised by a global mutex.
class Polytope {
 public:
  /// The empty set in R⁰ (placeholder for containers and default members).
  Polytope();

  // ---- construction -------------------------------------------------------------------
  /// {x : A x <= b}. A is m×n (n >= 1, m >= 0), b has m entries. Redundant rows, duplicate
  /// rows and implicit equalities are fine. Throws std::invalid_argument if the set is
  /// non-empty and unbounded, or on mismatched sizes.
  static Polytope from_halfspaces(QMatrix A, QVector b);
  /// conv(rows of V). V is k×n, n >= 1; k = 0 gives the empty set. Non-extreme and repeated
  /// points are allowed.
  static Polytope from_vertices(QMatrix V);
  /// The box ∏ [lo_j, hi_j]; empty if some lo_j > hi_j, lower-dimensional if lo_j = hi_j.
  static Polytope box(const QVector& lo, const QVector& hi);
  static Polytope empty(Eigen::Index n);
  static Polytope point(const QVector& x);

  // ---- representation -------------------------------------------------------------------
  Eigen::Index dim() const;
  const QMatrix& A() const;  ///< canonical H-representation (see class comment)
  const QVector& b() const;
  const QMatrix& vertices() const;  ///< canonical V-representation, one vertex per row
  Eigen::Index num_vertices() const;
  /// Rows of A() that are facets (excludes the equality pairs; 0 for the empty set).
  Eigen::Index num_facets() const;
  /// Number of equality pairs at the top of A() (= n − affine_dim(); 0 for the empty set).
  Eigen::Index num_equalities() const;
  /// The affine hull {x : E x = f}, E in reduced row echelon form with (n − affine_dim())
  /// rows (0 rows if full-dimensional). For the empty set: E = 0 (1×n), f = (−1).
  std::pair<QMatrix, QVector> affine_hull() const;

  // ---- queries --------------------------------------------------------------------------
  bool is_empty() const;
  bool is_full_dimensional() const;
  /// Dimension of the affine hull: −1 empty, 0 point, ..., n full-dimensional.
  int affine_dim() const;
  /// h_P(a) = max_{x∈P} aᵀx. Throws std::invalid_argument on the empty set (h = −∞).
  Rational support(const QVector& a) const;
  /// A vertex of P attaining h_P(a). Throws std::invalid_argument on the empty set.
  QVector support_vertex(const QVector& a) const;
  bool contains(const QVector& x) const;
  /// other ⊆ *this. The empty set is contained in everything.
  bool contains(const Polytope& other) const;
  /// other ⊆ *this with the worst margin (see ContainmentMargin).
  ContainmentMargin containment_margin(const Polytope& inner) const;
  /// Set equality (two-sided containment).
  bool operator==(const Polytope& other) const;
  bool operator!=(const Polytope& other) const { return !(*this == other); }
  /// n-dimensional volume (area in 2-D, length in 1-D), exact; 0 if lower-dimensional/empty.
  Rational volume() const;
  /// (lo, hi) with P ⊆ ∏ [lo_j, hi_j] tight. Throws on the empty set.
  std::pair<QVector, QVector> bounding_box() const;
  /// A point in the relative interior: the centroid of the vertices. Throws on the empty set.
  QVector interior_point() const;
  /// Centre c and radius r of a largest max-norm ball (axis-aligned cube c + r[−1,1]ⁿ)
  /// inside P, by the exact LP max r s.t. a_iᵀc + r‖a_i‖₁ <= b_i. (The Euclidean version
  /// has irrational row norms; the max-norm ball keeps it exact.) For a lower-dimensional
  /// set r = 0 and c = interior_point(). Throws on the empty set.
  std::pair<QVector, Rational> chebyshev_center() const;

  // ---- operations (all return new Polytopes) ----------------------------------------------
  Polytope intersect(const Polytope& other) const;
  /// P ∩ {x : A x <= b}.
  Polytope intersect_halfspaces(const QMatrix& A, const QVector& b) const;
  /// Convex hull of P ∪ Q.
  Polytope hull(const Polytope& other) const;
  /// P ⊕ Q = {p + q}. Empty if either operand is empty.
  Polytope minkowski_sum(const Polytope& other) const;
  /// P ⊖ Q = {x : x + Q ⊆ P} = ∩_i {a_iᵀx <= b_i − h_Q(a_i)} over P's H-rows.
  /// Throws std::invalid_argument if Q is empty (the result would be Rⁿ).
  Polytope pontryagin_difference(const Polytope& other) const;
  /// M·P = {M x : x ∈ P}; M is m×n (any m >= 1, may be singular). Result lives in R^m.
  Polytope linear_map(const QMatrix& M) const;
  /// {x ∈ R^k : M x ∈ P} for M n×k. Throws std::invalid_argument if the result is non-empty
  /// and unbounded (e.g. M has a non-trivial kernel).
  Polytope preimage(const QMatrix& M) const;
  /// Orthogonal projection onto the listed coordinates, in the listed order (indices
  /// distinct, in [0, n)); result in R^{coords.size()}. Eliminating one coordinate of an
  /// H-described set uses Fourier–Motzkin; otherwise the vertices are projected.
  Polytope project(const std::vector<int>& coords) const;
  /// s·P (s may be 0 or negative).
  Polytope scale(const Rational& s) const;
  /// P + t.
  Polytope translate(const QVector& t) const;
  /// The same set, with its canonical (irredundant) H- and V-representation computed.
  Polytope remove_redundancy() const;

  // ---- export -----------------------------------------------------------------------------
  /// One MPT3 line, e.g. "P = Polyhedron('H', [1, 0, 5; -1, 0, 5; ...]);". With exact = true
  /// the entries are exact fractions ("-3/4"), else 17-digit decimals. Lower-dimensional
  /// sets add the affine hull as 'He', [E f]; the empty set is the row [0 ... 0 -1].
  std::string to_mpt3(const std::string& name = "P", bool exact = true) const;
  // Conversions for the double-precision (QP) layer: nearest doubles of the canonical forms.
  Eigen::MatrixXd A_double() const;
  Eigen::VectorXd b_double() const;
  Eigen::MatrixXd vertices_double() const;

  struct Impl;  // internal (src/geometry/polytope_impl.h)

 private:
  friend struct PolytopeAccess;
  explicit Polytope(std::shared_ptr<Impl> impl);
  std::shared_ptr<Impl> impl_;
};

}  // namespace tubecert
