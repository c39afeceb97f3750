// Exact membership in a zonotope Z = {c + G λ : ‖λ‖∞ <= 1}, or in a sum P ⊕ Z with P a polytope
// given by its vertices, by linear programming: the cost follows the number of generators and
// vertices, not the number of facets (geometry/zonotope_rows.h enumerates 2·C(|D|, n−1)
// candidate normals, which for 704 generators in R^4 are 1.2·10⁸).
//
//   y ∈ P ⊕ Z  ⟺  ∃ μ ∈ [0,1]^p, λ ∈ [−1,1]^g :  Vᵀμ + G λ = y − c,  1ᵀμ = 1      (m = n + 1 rows;
//                                                                                 n rows without P)
//
// How a point is decided (every verdict is exact; doubles only propose):
//   1. A bounded-variable simplex in double shoots the ray from the interior point
//      q = c + mean(vertices) through y: t* = max {t : q + t (y − q) ∈ P ⊕ Z}; y is inside iff
//      t* >= 1.
//   2. t* >= 1: y = (1 − 1/t*) q + (1/t*)(q + t*(y − q)) gives weights within the bounds (strictly
//      inside them when t* > 1). n generators chosen by pivoted QR (and the largest vertex weight)
//      are solved for exactly, the others fixed at their weights rounded to multiples of 2⁻⁶⁰; if
//      the exact solution is within the bounds, that representation proves y inside.
//   3. t* < 1: the simplex's dual gives a normal a with aᵀy > h(a) in double; a is rounded to
//      integers and h(a) = max_j aᵀv_j + cᵀa + Σ_i |g_iᵀa| is evaluated exactly: a strict
//      exact inequality proves y outside.
//   4. Neither proof succeeded (y within rounding of the boundary): with P, its rows moved out by
//      Z (fᵀy > k + h_Z(f) exactly proves y outside: prove_outside_by_rows); then a crossover: a
//      vertex of the system found in double, its nonbasic weights at their bounds and the basic
//      ones solved for exactly; within the bounds, they prove y inside.
//   5. Otherwise (or the double simplex failed): an exact rational simplex (phase 1 of the system
//      above; Dantzig's rule, Bland's after a run of degenerate pivots, so it terminates) decides.
//
// Margins (estimates, like the rows' filter margins): inside, the ℓ1 distance to the boundary
// min_{k,±} max {t : y ± t e_k ∈ P ⊕ Z} (y + r B₁ ⊆ S iff the 2n points y ± r e_k are in S),
// 2n ray shots in double; outside, −(aᵀy − h(a))/‖a‖∞ for the separating normal of step 3 (or
// the row's excess of step 4).
// on_boundary() answers exactly whether a point of the set lies on its boundary (an exact ray
// shot: t* = 1).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <optional>
#include <vector>

#include "tubecert/geometry/polytope.h"
#include "tubecert/geometry/rational.h"
#include "tubecert/geometry/zonotope.h"

// The engines behind ZonotopeMembership (geometry/zonotope_membership.h), the public interface:
// namespace geometry_detail, for the library and its tests.
namespace tubecert::geometry_detail {

class ZonotopeSumLp {
 public:
  ZonotopeSumLp() = default;
  /// Membership in Z (G of rank n >= 1). Throws std::invalid_argument when Z is flat.
  explicit ZonotopeSumLp(const Zonotope& Z);
  /// Membership in P ⊕ Z (P non-empty and bounded, same dimension; its vertices are used).
  ZonotopeSumLp(const Polytope& P, const Zonotope& Z);

  Eigen::Index dim() const { return n_; }

  /// How a decision was reached.
  enum class Path : std::uint8_t {
    kNonFinite,       ///< ỹ has a non-finite entry: outside (the set is bounded)
    kRepresentation,  ///< inside, by an exact representation (step 2)
    kSeparation,      ///< outside, by an exact separating normal (step 3, or a row of P: step 4)
    kCrossover,       ///< inside, by exact weights from a vertex found in double (step 4)
    kExactSimplex     ///< the exact simplex (step 5)
  };
  struct Decision {
    bool holds = false;
    double margin = 0;  ///< the estimate described above (0 when not asked for)
    Path path = Path::kNonFinite;
  };

  /// y ∈ set, y exactly `exact_y()` and approximately ỹ (the doubles only guide the search).
  /// With want_margin the margin estimate is computed (2n more double LPs when inside).
  Decision decide(const Eigen::VectorXd& y_approx, const std::function<QVector()>& exact_y, bool want_margin) const;
  /// The same for an exact point.
  Decision decide(const QVector& y, bool want_margin) const;
  /// Whether y lies on the boundary of the set (exact; false for a point outside).
  bool on_boundary(const QVector& y) const;
  /// The ray shot alone, in double: max {t >= 0 : o + t d ∈ set} for o in the set; NaN when the
  /// simplex fails or o is outside. For drawings (the slices of K_H): nothing is proven.
  double ray(const Eigen::VectorXd& o, const Eigen::VectorXd& d) const;

  /// Step 2 alone: true iff the weights (μ for the vertices, then λ for the generators), with n
  /// of them (and one μ) solved for exactly, represent y within the bounds. Never true for a
  /// point outside, whatever the weights. With `strict`, the solved λ's must lie strictly inside
  /// (−1, 1): then every point near y has such a representation too, which proves y interior.
  bool prove_inside(const Eigen::VectorXd& weights, const QVector& y, bool strict = false) const;
  /// An exact representation of y ∈ P ⊕ Z: y = p + c + G λ with p = Vᵀμ ∈ P (μ >= 0, 1ᵀμ = 1
  /// over P's vertices V) and ‖λ‖∞ <= 1, all rational; nullopt iff y lies outside the set. A point
  /// clearly outside is proven so by step 3; otherwise the weights come from a crossover (a
  /// vertex of the system found in double, its basic weights solved for exactly) or, where that
  /// leaves the bounds, from the exact simplex of step 5, whatever the position of y: it is the
  /// witness a caller can check by itself (the exact tube plan's x̄0 and x − x̄0 ∈ Z,
  /// control/exact_plan.h). Without P, p is the zero vector.
  struct Representation {
    QVector point;   ///< p = Vᵀμ, a point of P
    QVector lambda;  ///< the generators' weights, each in [−1, 1]
  };
  std::optional<Representation> represent(const QVector& y) const;
  /// Step 3 alone: true iff the normal a, rounded to integers, satisfies aᵀy > h(a) exactly
  /// (then *violation, if given, is (aᵀy − h(a))/‖a‖∞). Never true for a point of the set.
  bool prove_outside(const Eigen::VectorXd& a, const QVector& y, double* violation = nullptr) const;
  /// With P: true iff some row fᵀx <= k of P's H-representation has fᵀy > k + h_Z(f) exactly
  /// (P ⊕ Z lies below that bound, so y is outside; *violation is the excess over ‖f‖∞). Only the
  /// rows that a double estimate puts within kRowScreen of violated are evaluated exactly, the
  /// most violated first, at most kRowTries of them: a cheap proof for a point just outside a
  /// face the sum shares with P's rows moved out by Z (a grid point on a face of X outside a
  /// K_H rounded inwards), which the ray shot leaves undecided. Never true for a point of the set.
  bool prove_outside_by_rows(const Eigen::VectorXd& y_approx, const QVector& y, double* violation = nullptr) const;
  static constexpr double kRowScreen = 1e-9;  ///< relative to 1 + |k + h_Z(f)|
  static constexpr int kRowTries = 4;

 private:
  void build(const Polytope* P, const Zonotope& Z);
  void build_rows(const Polytope& P, const Eigen::MatrixXd& Gd);
  bool exact_contains(const QVector& y, const Eigen::VectorXd& hint) const;
  // The weights (μ, λ) of an exact feasible point of the system of step 5, or nullopt.
  std::optional<QVector> exact_weights(const QVector& y, const Eigen::VectorXd& hint) const;
  // Weights from a vertex of the system found in double, with the basic ones solved for exactly
  // and the others at their bounds; nullopt when they leave their bounds (nothing is decided).
  // `vertex` receives the vertex in double (empty when the double simplex failed).
  std::optional<QVector> crossover_weights(const QVector& y, const Eigen::VectorXd& yd, Eigen::VectorXd& vertex) const;

  Eigen::Index n_ = 0, p_ = 0, g_ = 0;
  // Double data: columns [vertices | generators], and the last row 1ᵀμ when p_ > 0.
  Eigen::MatrixXd Md_;
  Eigen::VectorXd cd_, qd_;
  Eigen::VectorXd box_lo_, box_hi_;  // a box around the set (caps the ray shots)
  // Exact data: the first n rows scaled by D to integers, column-major m × (p + g).
  mpz_class D_ = 1;
  std::vector<mpz_class> Mi_;
  QVector c_;
  // Generator columns chosen by pivoted QR as the basis of the representation (n of them), and
  // the inverse of their scaled integer matrix G_B as adj(G_B) / det(G_B) (row-major n×n).
  std::vector<Eigen::Index> rep_basis_;
  std::vector<mpz_class> rep_adj_;
  mpz_class rep_det_;
  // P's H-representation (with P): the rows f_i scaled to integers F_i = L_i f_i (row-major
  // rows × n), L_i, the offsets k_i, and in double f_i and the estimate of k_i + h_Z(f_i).
  QMatrix PA_;
  QVector Pb_;
  std::vector<mpz_class> PF_, PL_;
  Eigen::MatrixXd PAd_;
  Eigen::VectorXd Poff_d_;
};

}  // namespace tubecert::geometry_detail
