// The exact answer of the tube QP where the floating-point QP gives none (docs/controllers.md
// "Where the QP fails"). The QPs the controllers solve have every row backed off by
// ControllerOptions::constraint_backoff, so at a state x on the boundary of K_H the backed-off
// QP is infeasible although the tube QP itself is feasible: K_H = K̄_H ⊕ Z is exactly the set
// of states where it is (M24). ExactTubePlanner decides x ∈ K_H exactly and, when it holds,
// builds a plan in rational arithmetic and verifies it against every constraint of the tube QP:
//   x̄0  ∈ K̄_H ∩ (x ⊕ (−Z)), the point of largest common slack (an exact LP);
//   v̄_i the midpoint of the exact interval of v with v ∈ V̄, the plant-input rows at x̄_i and
//        A x̄_i + B v ∈ K̄_{H−1−i}  (non-empty because x̄_i ∈ K̄_{H−i} = Pre(K̄_{H−1−i}) ∩ X̄);
// and then checks x − x̄0 ∈ Z, x̄_i ∈ X̄ (i = 0..H), v̄_i ∈ V̄, the mixed rows and x̄_H ∈ X̄f.
// A state outside K_H is a proof that the tube QP itself is infeasible there.
//
// Both forms of the sets: with Z and K_H as polytopes (SetBundle::explicit_sets, n <= 2 by
// default) x̄0 comes from the exact LP above and x ∈ K_H from K_H's rows; with Z kept as a
// zonotope c + G λ (n >= 3) one exact representation x = x̄0 + c + G λ, x̄0 ∈ K̄_H, ‖λ‖∞ <= 1
// (geometry/zonotope_lp.h, the exact simplex over K̄_H's vertices and Z's generators) decides
// x ∈ K_H = K̄_H ⊕ Z and gives x̄0 with its witness λ, which verify() checks exactly.
#pragma once

#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "tubecert/geometry/filtered_rows.h"
#include "tubecert/geometry/polytope.h"
#include "tubecert/geometry/zonotope_lp.h"
#include "tubecert/invariance/set_bundle.h"

namespace tubecert::control {

struct ExactPlan {
  QVector xbar0;              ///< x̄0*
  std::vector<Rational> v;    ///< v̄_0 … v̄_{H−1}
  std::vector<QVector> xbar;  ///< x̄_0 … x̄_H
  Rational applied;           ///< v̄_0 + K (x − x̄0), exact
  /// Z as a zonotope c + G λ: the weights λ with x − x̄0 = c + G λ, ‖λ‖∞ <= 1 (empty when Z is
  /// a polytope, whose rows decide x − x̄0 ∈ Z).
  QVector z_weights;
};

struct ExactPlanOutcome {
  bool in_K_H = false;          ///< x ∈ K_H, decided exactly
  std::optional<ExactPlan> plan;  ///< when in_K_H and the plan passed every check
  std::string detail;           ///< the reason, in words (the failed check when in_K_H and no plan)
};

class ExactTubePlanner {
 public:
  /// The tube sets of one model (Z and K_H as polytopes, or Z as a zonotope, and H >= 1
  /// required; std::invalid_argument otherwise), its dynamics A, B (n×1), gain K (1×n) and, when the sets carry the plant input
  /// (SetBundle::U_plant_bar), its map (SetModel::plant_input, required then), exactly.
  ExactTubePlanner(const SetBundle& sets, const QMatrix& A, const QMatrix& B, const QMatrix& K,
                   const std::optional<PlantInputModel>& plant_input = std::nullopt);
  /// x taken exactly (from_double of each entry). With Z and K_H as polytopes, x ∈ K_H is
  /// decided by the certified floating-point filter of K_H's rows first (geometry/filtered_rows.h:
  /// the same verdict, no rationals for a state clearly inside or outside).
  ExactPlanOutcome plan(const Eigen::VectorXd& x) const;
  /// The same for an exact x.
  ExactPlanOutcome plan(const QVector& x) const;
  /// The checks of the file comment on a given plan (empty string: all hold; otherwise the
  /// first that fails), and that `applied` is v̄_0 + K (x − x̄0). Independent of how the plan was
  /// found: the plant input ū_i = P_x x̄_i + P_v v̄_i is checked against Ū itself.
  std::string verify(const QVector& x, const ExactPlan& plan) const;

 private:
  // Z as a zonotope: x ∈ K̄_H ⊕ Z with its representation. Built at the first call (it needs
  // K̄_H's vertices, which a run that never falls back should not pay for), once, thread-safe.
  const geometry_detail::ZonotopeSumLp& sum_lp() const;
  // Z and K_H as polytopes: the x̄0 of largest common slack in K̄_H ∩ (x − Z) (an exact LP).
  std::optional<QVector> largest_slack_start(const QVector& x) const;
  // d ∈ Z, exactly: Z's rows, or the weights λ (d = c + G λ, ‖λ‖∞ <= 1; none given: an exact
  // representation is searched).
  bool in_Z(const QVector& d, const QVector& weights) const;
  // The plan for an exact x; `in_K_H` when x ∈ K_H is already decided (explicit sets).
  ExactPlanOutcome plan(const QVector& x, std::optional<bool> in_K_H) const;

  SetBundle s_;  // a copy: the planner outlives the caller's sets
  mutable std::once_flag sum_lp_once_;
  mutable std::unique_ptr<geometry_detail::ZonotopeSumLp> sum_lp_;
  QMatrix A_, B_, K_;
  QVector plant_px_;  // P_x as a vector (empty without a plant input)
  Rational plant_pv_;
  FilteredRows K_H_rows_;  // explicit sets only
  FilteredRows X_bar_rows_, Xf_bar_rows_;
};

}  // namespace tubecert::control
