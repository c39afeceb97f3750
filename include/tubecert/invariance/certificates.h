// Certificates (docs/method.md §6): exact checks that a computed set is what it claims to be.
//
// Every check is a containment "inner ⊆ outer" evaluated in exact rational arithmetic on the
// canonical H-representation of the outer set (rows scaled to max-norm 1, see polytope.h):
//
//   margin = min over the rows (f_i, g_i) of outer of  g_i − h_inner(f_i),
//
// with h the support function. holds ⇔ margin >= 0. The margin is in the units of the
// state: for an axis-aligned facet ±x_j <= c it is the distance of the inner set from that
// facet; a negative margin is the amount by which the inner set sticks out. When the inner
// set is a Minkowski sum of linear images Σ_k M_k P_k it is never formed: its support
// function is Σ_k h_{P_k}(M_kᵀ f). An empty inner set is contained in everything
// (holds, margin 0, where says "vacuous"); a non-empty inner set in an empty outer set fails
// with margin −1.
//
// `where` names the outer row attaining the worst margin and the point of the inner set
// attaining it, in decimals, e.g. "Z: x1 − 0.25 x2 ≤ 0.75; worst point [0.5, 0.1]" (by its inequality).
//
// Points: point_margin(P, x) = min_i (g_i − f_iᵀx); a double x is taken exactly as the
// rational it is (from_double), so trajectory checks are exact about the stored numbers.
#pragma once

#include <Eigen/Core>
#include <string>
#include <utility>
#include <vector>

#include "tubecert/geometry/polytope.h"
#include "tubecert/geometry/rational.h"
#include "tubecert/geometry/zonotope.h"
#include "tubecert/invariance/mixed_rows.h"
#include "tubecert/verdict.h"

namespace tubecert {

/// A claim about sets (name, e.g. "A_K Z ⊕ W ⊆ Z", and holds: see tubecert/verdict.h) with its
/// exact margin.
struct Certificate : Verdict {
  Rational margin;    // worst slack (see file comment); >= 0 iff holds
  std::string where;  // where the worst slack occurs

  Certificate() = default;
  Certificate(std::string name_, bool holds_, Rational margin_, std::string where_)
      : Verdict{std::move(name_), holds_}, margin(std::move(margin_)), where(std::move(where_)) {}
};

/// One term M·P of a Minkowski sum; an empty M (0×0) means the identity.
struct MappedPolytope {
  QMatrix M;
  Polytope P;
};

/// inner ⊆ outer. `outer_label` is used in `where`.
Certificate certify_subset(std::string name, const Polytope& inner, const Polytope& outer,
                           const std::string& outer_label);

/// Σ_k M_k P_k ⊆ outer (the sum is not formed). All images must live in outer's space.
Certificate certify_sum_subset(std::string name, const std::vector<MappedPolytope>& terms,
                               const Polytope& outer, const std::string& outer_label);

/// Σ_k M_k P_k ⊕ Σ_l Z_l ⊆ outer with zonotope terms Z_l in generator form (support
/// h_Z(f) = cᵀf + Σ|gᵀf|; their H-form is never made). `terms` may be empty.
Certificate certify_sum_subset(std::string name, const std::vector<MappedPolytope>& terms,
                               const std::vector<Zonotope>& zonotopes, const Polytope& outer,
                               const std::string& outer_label);

/// One zonotope term M·Z, with M·Z never formed: h_{MZ}(f) = h_Z(Mᵀf), and the support point
/// of M Z in direction f is M times Z's in direction Mᵀf (the same generator signs). An empty
/// M (0×0) means the identity. Z is referred to, not copied: it must outlive the call.
struct MappedZonotope {
  QMatrix M;
  const Zonotope* Z = nullptr;
};

/// As above with mapped zonotope terms; the same margin and `where` as with the images M·Z
/// formed as zonotopes.
Certificate certify_sum_subset(std::string name, const std::vector<MappedPolytope>& terms,
                               const std::vector<MappedZonotope>& zonotopes, const Polytope& outer,
                               const std::string& outer_label);
/// A_K Z ⊕ W ⊆ Z for the (M20) set in generator form, through the premise of its
/// construction (docs/certificates.md gives the argument): Z must be exactly
/// (1 − α)⁻¹ ⊕_{i<s} A_K^i W (its generators are recomputed and compared, so a dropped or
/// altered generator fails), 0 <= α < 1, and A_K^s W ⊆ α W, checked on W's canonical rows
/// (f_i, g_i) as h_W((A_K^s)ᵀ f_i) <= α g_i. margin = min_i (α g_i − h_W((A_K^s)ᵀ f_i)), or −1
/// when Z is not the construction or α is outside [0, 1) (`where` says which). W must be a box.
Certificate certify_mrpi_premise(std::string name, const QMatrix& A_K, const Polytope& W, int s,
                                 const Rational& alpha, const Zonotope& Z);
/// min_i (g_i − f_iᵀx) over the canonical rows of P (>= 0 iff x ∈ P); `worst_row` receives
/// the row index attaining it (−1 if P is empty, where the margin is −1).
Rational point_margin(const Polytope& P, const QVector& x, Eigen::Index* worst_row = nullptr);

/// x ∈ P, exact.
Certificate certify_point(std::string name, const QVector& x, const Polytope& P,
                          const std::string& set_label);
/// x ∈ P for a double x taken exactly (from_double of each entry).
Certificate certify_point(std::string name, const Eigen::VectorXd& x, const Polytope& P,
                          const std::string& set_label);

/// K ⊆ Pre(S) ∩ within for x+ = A x + B u, u ∈ U: K ⊆ within, and for every vertex v of K
/// the exact LP  max t  s.t.  f_iᵀ(A v + B u) + t <= g_i (rows of S), c_kᵀu + t <= d_k
/// (rows of U)  has t* >= 0. The margin is the minimum of the two parts (same units as
/// above: how far the best input keeps A v + B u inside S and u inside U). With `mixed` rows
/// the LP also has the rows P_u u + t <= p − P_x v (rows as given).
/// With one input the LP's value comes from its closed form, proven exactly
/// (src/invariance/pre_margin.h); a vertex that sets the margin is still solved by the LP,
/// whose optimal input `where` quotes. Independent of the elimination used by pre_set().
Certificate certify_subset_of_pre(std::string name, const Polytope& K, const Polytope& S,
                                  const QMatrix& A, const QMatrix& B, const Polytope& U,
                                  const Polytope& within, const MixedRows& mixed = {});

/// Pre(S) ∩ within ⊆ K: for every row (f, g) of K the exact LP max fᵀx over the lifted
/// polytope {(x, u) : A x + B u ∈ S, u ∈ U, x ∈ within [, P_x x + P_u u <= p]} is at most g.
/// The maxima come from one warm-started simplex over that polytope whose bases are proven
/// exactly (src/invariance/repeated_lp.h), the exact LP where that fails and for the row
/// that sets the margin (its point is quoted). Independent of pre_set().
Certificate certify_pre_subset_of(std::string name, const Polytope& S, const QMatrix& A,
                                  const QMatrix& B, const Polytope& U, const Polytope& within,
                                  const Polytope& K, const MixedRows& mixed = {});

/// P ⊆ Q1 ⊕ Q2 without forming the sum: for every vertex v of P the exact LP
///   max t  s.t.  f_iᵀ q + t <= g_i (rows of Q1),  c_kᵀ (v − q) + t <= d_k (rows of Q2)
/// has t* >= 0 (v = q + (v − q) with q ∈ Q1, v − q ∈ Q2). margin = min_v t*.
Certificate certify_subset_of_sum(std::string name, const Polytope& P, const Polytope& Q1,
                                  const Polytope& Q2);

}  // namespace tubecert
