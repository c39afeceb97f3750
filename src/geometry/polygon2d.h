// Internal: exact planar kernel used by Polytope when n = 2.
//
// A Polygon is a canonical convex polygon: its vertices in counter-clockwise order, starting
// at the lowest vertex (smallest y, then smallest x), with no repeated and no collinear
// consecutive points. Size 0 is the empty set, 1 a point, 2 a segment (start = lower end),
// >= 3 a polygon with non-empty interior. In canonical form the edge vectors
// e_i = v_{i+1} − v_i have strictly increasing polar angles in [0, 2π), which is what the
// O(log k) support query and the O(k + l) Minkowski sum rely on.
#pragma once

#include <optional>
#include <vector>

#include "tubecert/geometry/rational.h"

namespace tubecert::geometry_detail::planar {

struct Pt {
  Rational x, y;
  bool operator==(const Pt& o) const { return x == o.x && y == o.y; }
};
using Polygon = std::vector<Pt>;

/// Andrew's monotone chain: canonical hull of any finite point set.
Polygon convex_hull(std::vector<Pt> pts);

/// The edge vectors of a canonical polygon as integer pairs (each edge v_{i+1} − v_i times a
/// positive integer), for repeated O(log k) support queries without rational arithmetic.
struct EdgeDirections {
  std::vector<mpz_class> x, y;
};

/// A half-plane ax·x + ay·y <= b.
struct Line {
  Rational ax, ay, b;
};

/// {x : A x <= b} for A m×2. std::nullopt if the row normals do not positively span R²
/// (then the set is empty or unbounded, and the caller decides with a general method).
/// Sorts the rows by normal angle and runs sorted_halfplane_intersection().
std::optional<Polygon> halfplane_intersection(const QMatrix& A, const QVector& b);

/// Intersection of half-planes whose normals are non-zero, in strictly increasing angular
/// order (cyclically: one turn) and positively spanning R², so the result is bounded.
/// Fast path: the sorted-deque algorithm, O(m), whose output is then certified (convex,
/// edges on their lines with the right orientation, every dropped line satisfied by an
/// O(log k) support query). If the fast path fails or cannot certify its output (empty or
/// lower-dimensional results), the exact clipping path runs instead: `container` (a polygon
/// known to contain the result) or, if null, a bounding box derived from the lines.
Polygon sorted_halfplane_intersection(const std::vector<Line>& lines, const Polygon* container);

/// The certificate that sorted_halfplane_intersection's fast path checks on its output,
/// exposed so that tests can hand it wrong polygons. `vertices` (in counter-clockwise order,
/// any start) are claimed to be ∩ lines, the edge vertices[j] → vertices[j+1] lying on
/// lines[edge_line[j]]. Checks: both end points of each edge on its line; (1) each edge runs
/// along its line with the feasible side on its left; (2) strictly convex (consecutive edges
/// turn left; zero-length edges are dropped first); (3) every line that carries no edge of
/// positive length holds on the polygon (an O(log k) support query each). Together these give
/// polygon = ∩ lines. Returns the canonical polygon if certified, std::nullopt otherwise (fewer
/// than three edges of positive length included); std::invalid_argument on malformed input.
std::optional<Polygon> certify_halfplane_polygon(const std::vector<Line>& lines, const Polygon& vertices,
                                                 const std::vector<std::size_t>& edge_line);

/// The edge lines of a canonical full-dimensional polygon in counter-clockwise order, with
/// the unnormalised outward normals (e_y, −e_x) of the integer edge directions E.
std::vector<Line> edge_lines(const Polygon& P, const EdgeDirections& E);

/// Merges two counter-clockwise edge-line lists (each from edge_lines()) into one sorted list,
/// keeping the tighter of two lines with the same normal direction.
std::vector<Line> merge_edge_lines(const std::vector<Line>& L1, const std::vector<Line>& L2);

/// P ∩ {x : A x <= b} for a canonical P (rows processed in order; redundant rows are
/// detected by an O(log k) support query and skipped).
Polygon clip_all(Polygon P, const QMatrix& A, const QVector& b);

/// P ∩ (every line), same method as clip_all.
Polygon clip_lines(Polygon P, const std::vector<Line>& L);

/// P ∩ {x : ax x + ay y <= c}.
Polygon clip(const Polygon& P, const Rational& ax, const Rational& ay, const Rational& c);

/// Index of a vertex of the non-empty canonical P maximising ax x + ay y.
std::size_t support_index(const Polygon& P, const Rational& ax, const Rational& ay);

EdgeDirections edge_directions(const Polygon& P);

/// support_index() using precomputed edge directions of P.
std::size_t support_index(const Polygon& P, const EdgeDirections& E, const Rational& ax, const Rational& ay);

/// P ⊕ Q by merging the edge sequences (both canonical, non-empty or empty).
Polygon minkowski_sum(const Polygon& P, const Polygon& Q);
/// The same with precomputed edge directions (ignored for points); if `out_edges` is given it
/// receives edge directions of the result (as positive multiples of its edges).
Polygon minkowski_sum(const Polygon& P, const EdgeDirections& EP, const Polygon& Q, const EdgeDirections& EQ,
                      EdgeDirections* out_edges);

/// Twice the signed area (>= 0 for canonical polygons).
Rational twice_area(const Polygon& P);

/// Canonical H-representation (see Polytope's class comment): equality pairs first
/// (n_eq of them), then facets in counter-clockwise edge order with max-norm-1 normals.
void facets(const Polygon& P, QMatrix& A, QVector& b, Eigen::Index& n_eq);

/// Rotates a counter-clockwise cycle so that it starts at its lowest point.
void rotate_to_lowest(Polygon& P);

/// Removes consecutive duplicates (cyclically).
void dedupe_cyclic(Polygon& P);

Polygon from_rows(const QMatrix& V);   // V k×2, rows taken in order
QMatrix to_rows(const Polygon& P);

}  // namespace tubecert::geometry_detail::planar
