// The design stage (docs/architecture.md "Data flow": Problem → Design): everything a validated problem
// implies before any set is computed, derived in one place for every command, the
// controllers and the sweep.
//
// A Design holds
//   - the ℓ1 loop in double (A_m, b, k_m, k_g, b_ℓ1 (M4), the filter C(z), Θ×Ξ, ρ̂0) together
//     with the data its simulations need (vertices of X, the reference interval V);
//   - k_g and b_ℓ1 exactly;
//   - the two tube models of docs/method.md §4, each with its provenance:
//       rmpc     (A_m, b,    W)      W    = disturbance.W of the problem, else (M21a)
//       rmpc_l1  (A_m, b_ℓ1, W_ℓ1)   W_ℓ1 = disturbance.W_l1 of the problem, else the
//                                           experiment (M21b), the box {‖w‖∞ <= max ‖w(k)‖∞}
//     with the ancillary gain K = dlqr(A_m, B, Q, R) (u = K x, docs/method.md §0), computed in double
//     and taken exactly as the rational those doubles are (docs/geometry.md "Numbers"), the Riccati
//     solution P_f of the same pair (terminal cost), and the outer-signal bound V (docs/method.md §4).
#pragma once

#include <Eigen/Core>
#include <optional>
#include <string>

#include "tubecert/eval/disturbance.h"
#include "tubecert/geometry/polytope.h"
#include "tubecert/invariance/set_bundle.h"
#include "tubecert/problem.h"

namespace tubecert::design {

/// One prediction model x+ = A_m x + B v + w, w ∈ W (M19), with its gain and sets.
struct TubeModel {
  std::string key;    ///< "rmpc" (b, W) or "rmpc_l1" (b_ℓ1, W_ℓ1)
  std::string title;  ///< for reports
  QMatrix A;          ///< A_m, n×n, exact
  QMatrix B;          ///< b or b_ℓ1, n×1, exact
  QMatrix K;          ///< 1×n, u = K x: K_double taken exactly
  /// The same in double. K_double is the LQR gain rounded to gain_significant_bits significant
  /// bits (DesignOptions::gain_significant_bits; 0: the LQR output itself), so K and K_double
  /// are the same number and the sets are exact for the gain the controllers apply.
  Eigen::MatrixXd A_double, B_double, K_double;
  int gain_significant_bits = 0;
  Eigen::MatrixXd P_f;         ///< DARE solution for (A_m, B, Q, R): terminal cost x_Hᵀ P_f x_H
  double closed_loop_radius = 0;  ///< spectral radius of A_m + B K (double)
  Polytope W;                  ///< disturbance set, irredundant, origin in its interior
  std::string W_source;        ///< where W came from, one sentence
  std::string W_key;           ///< the problem-file key that gives / would override W
  Rational W_margin;           ///< η of DesignOptions::flat_box_margin when a computed box was widened (0: not)
  Polytope X;                  ///< state constraints
  Polytope V;                  ///< bound on the outer signal v (1-D), docs/method.md §4
  int H = 9;                   ///< prediction horizon
  Rational epsilon;            ///< ε of (M20)
  Polytope U;                  ///< the plant-input bound (1-D)
  /// The plant input in the tube (docs/method.md "The plant input in the tube"): u = −k_mᵀx + v
  /// (rmpc) or u = −k_mᵀx + k_g v + e_u, e_u ∈ E_u (rmpc_l1), tightened into the mixed constraint
  /// on (x̄, v̄). Absent when DesignOptions::plant_input_in_tube is off, and for rmpc when it
  /// cannot bind (k_m = 0 and V ⊆ U: then u = v ∈ V ⊆ U).
  std::optional<PlantInputModel> plant_input;
  std::string plant_input_note;  ///< one sentence: what the tube covers about u (for reports)
  std::optional<Polytope> E_u;   ///< rmpc_l1: the input-error set used (given or estimated)
  std::string E_u_source;        ///< where E_u came from, one sentence

  /// The input of compute_set_bundle (invariance/set_bundle.h) for this model.
  SetModel set_model() const;
};

struct DesignOptions {
  /// Derive the two tube models (LQR gains, W, W_ℓ1). Commands that only need the ℓ1 loop
  /// (bounds, disturbance, simulate-l1) turn this off; it is what runs the (M21b) experiment
  /// when the problem gives no W_ℓ1.
  bool tube_models = true;
  /// Options of the (M21b) experiment, when it sizes W_ℓ1.
  eval::ExperimentOptions experiment;
  /// A computed W or W_ℓ1 box ((M21a), (M21b)) that is flat or does not hold the origin in its
  /// interior (a zero entry of b makes the (M21a) box flat: that component of w is exactly 0)
  /// cannot serve (M20). It is then replaced by the smallest outer box that can:
  /// [min(lo_i, −η), max(hi_i, η)] per component, η = flat_box_margin · max_i max(|lo_i|, |hi_i|)
  /// (η = flat_box_margin when the box is {0}). An outer box keeps the tube's claim sound
  /// (w ∈ W ⊆ W_used). W_source says so, with η. A W given in the problem file is never changed.
  Rational flat_box_margin = Rational(1, 1000000);
  /// The LQR gain K is rounded to this many significant bits per entry (a double with a short
  /// mantissa, so the exact rational the sets use is exactly the double the controllers use);
  /// 0 keeps the full 53-bit double. Short entries keep the powers A_K^i of (M20), the
  /// Gilbert–Tan rows and everything built on them small: each power adds about this many bits
  /// instead of 53. 27 bits is about 8 significant digits; docs/sets.md gives what it moves.
  int gain_significant_bits = 27;
  /// Carry the plant-input bound U in the tube as the mixed constraint of docs/method.md (the
  /// toolkit's extension). Off: the tube covers only the outer signal v ∈ V, and the run
  /// certificate u(k) ∈ U (always evaluated) is then what fails on a design that needs it.
  bool plant_input_in_tube = true;

  /// Only the ℓ1 loop: tube_models off.
  static DesignOptions loop_only() {
    DesignOptions o;
    o.tube_models = false;
    return o;
  }
};

struct Design {
  Problem problem;               ///< the validated problem the design was derived from
  eval::DisturbanceSetup loop;   ///< the ℓ1 loop and its simulation data, in double
  Rational k_g;                  ///< (M4), exact
  QVector b_l1;                  ///< (M4), exact
  /// The experiment that sized W_ℓ1 or E_u, when it did (one of them not given and tube_models on).
  std::optional<eval::ExperimentResult> W_l1_experiment;
  bool has_tube_models = false;
  TubeModel rmpc;     ///< (A_m, b, W)         — valid when has_tube_models
  TubeModel rmpc_l1;  ///< (A_m, b_ℓ1, W_ℓ1)   — valid when has_tube_models
};

/// Derives the design of a validated problem (io::load_problem or validate_problem).
/// Throws InputError when a disturbance set cannot serve (M20) (empty, lower-dimensional or
/// without the origin in its interior; the key names disturbance.W or disturbance.W_l1),
/// lti::RiccatiError when the DARE has no stabilising solution, and std::runtime_error when
/// the double LQR gain, taken exactly, does not make A_m + B K Schur stable (exact check).
Design make_design(const Problem& problem, const DesignOptions& options = {});

/// Polytope of a problem-file set / interval (exact).
Polytope to_polytope(const HalfspaceSet& set);
Polytope to_polytope(const Interval& interval);

}  // namespace tubecert::design
