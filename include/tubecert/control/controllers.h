// The seven controllers of docs/method.md §4, each built from a Design and its tube sets:
//
//   name      outer         inner   model B   W       sets (model's SetBundle)
//   LQR       LQR  v = K x  none    b         W       —
//   MPC       nominal MPC   none    b         —       X, V, Xf (Xf_nominal)
//   RMPC      tube RMPC     none    b         W       X̄, V̄, X̄f, Z
//   L1AC      none (v ≡ 0)  ℓ1      b_ℓ1      —       —
//   LQR-L1    LQR  v = K x  ℓ1      b_ℓ1      W_ℓ1    —
//   MPC-L1    nominal MPC   ℓ1      b_ℓ1      —       X, V, Xf (Xf_nominal)
//   RMPC-L1   tube RMPC     ℓ1      b_ℓ1      W_ℓ1    X̄, V̄, X̄f, Z
//
// K is the model's LQR gain (u = K x), the terminal cost its Riccati solution P_f, the stage
// cost (Q, R) the problem's. The QPs see the exact sets as double rows, each moved inwards by
// ControllerOptions::constraint_backoff times the problem's unit (ControllerSuite::unit(), so
// that the tolerances scale with the data), so that a solution the QP solver accepts (to its
// feasibility tolerance, in the same unit) lies inside the exact sets and the solver checks of the run
// certificates (x − x̄0* ∈ Z, x̄0* ∈ X̄) are not failed by rounding (docs/controllers.md). When
// Z is kept as a zonotope (n >= 3) the RMPC QPs take it in generator form with the generators
// scaled by 1 − constraint_backoff, and the run certificates decide x ∈ Z exactly by Z's
// candidate-normal rows or by LP (geometry/zonotope_membership.h), built once per model here.
//
// An infeasible QP ends the run. Before it does, the infeasibility is proven: by the solver's
// Farkas certificate checked in floating point with bounded rounding when that suffices
// (mpc::farkas_proves_infeasible), else in exact arithmetic (mpc::verify_infeasibility: an
// exact LP on the QP's rows); an "infeasible" the exact LP does not confirm is retried cold
// and then with Ipopt, and reported as a numerical failure if it persists. A plan from an
// interior point (Ipopt, the sparse backend) is used only when it meets the QP's constraints
// to ActiveSetOptions::feasibility_tolerance (mpc::scaled_primal_violation); otherwise the step
// is a numerical failure too.
#pragma once

#include <array>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "tubecert/design/tube_sets.h"
#include "tubecert/mpc/mpc_problem.h"
#include "tubecert/mpc/solve_qp.h"
#include "tubecert/mpc/tube_cuts.h"
#include "tubecert/sim/closed_loop.h"

namespace tubecert::control {

class ExactTubePlanner;  // control/exact_plan.h

enum class ControllerKind { Lqr, Mpc, Rmpc, L1ac, LqrL1, MpcL1, RmpcL1 };

inline constexpr std::array<ControllerKind, 7> kAllControllers{
    ControllerKind::Lqr,  ControllerKind::Mpc,   ControllerKind::Rmpc,  ControllerKind::L1ac,
    ControllerKind::LqrL1, ControllerKind::MpcL1, ControllerKind::RmpcL1};

/// "LQR", "MPC", "RMPC", "L1AC", "LQR-L1", "MPC-L1", "RMPC-L1".
const char* name(ControllerKind kind);
/// The kind of a name, case-insensitive, '_' read as '-' ("rmpc_l1", "RMPC-L1"); nullopt otherwise.
std::optional<ControllerKind> parse_controller(std::string_view text);
bool has_l1_layer(ControllerKind kind);
/// The tube model whose data a controller uses: rmpc_l1 for the four with the ℓ1 layer, rmpc
/// for LQR, MPC and RMPC.
design::ModelId model_of(ControllerKind kind);
/// The tube controller of a model: RMPC (rmpc) or RMPC-L1 (rmpc_l1).
ControllerKind tube_controller(design::ModelId model);
bool is_tube(ControllerKind kind);

struct ControllerOptions {
  /// QP backend of MPC and RMPC (the active-set solver is the fast path; Ipopt the reference;
  /// Sparse the non-condensed interior point, without warm starts).
  mpc::Backend backend = mpc::Backend::ActiveSet;
  mpc::QpSolveOptions qp;
  mpc::MpcProblemOptions problem;
  /// Start each QP from the previous step's active set (changes iterations, not answers).
  bool warm_start = true;
  /// Relative to the suite's unit L (ControllerSuite::unit(), a power of four between an eighth
  /// and a half of the size of X and V; 1 on the shipped examples): every inequality row a x <= b of a QP
  /// set becomes a x <= b − backoff·L·‖a‖₂ (a distance of backoff units), and the input
  /// interval shrinks by backoff·L at each end (by at most a quarter of its width); a zonotope
  /// Z = c + G[−1, 1]^g becomes c + (1 − backoff) G [−1, 1]^g. Must exceed the QP solver's
  /// feasibility tolerance (ActiveSetOptions::feasibility_tolerance, in the same unit) by a
  /// margin; it makes the controllers conservative by that distance.
  double constraint_backoff = 1e-7;
  /// What a run keeps (per-step plans or only the verdicts).
  sim::RecordLevel record = sim::RecordLevel::Full;
  /// Accept an infeasible QP on the solver's Farkas certificate when it proves infeasibility in
  /// floating point with bounded rounding (mpc::farkas_proves_infeasible); otherwise, and when
  /// false, the exact LP of mpc::verify_infeasibility decides.
  bool fast_infeasibility_proofs = true;
  /// Tube RMPC (Z as a polytope or, n >= 3 by default, as a zonotope): where the backed-off QP
  /// gives no plan, decide x ∈ K_H exactly and use an exact plan (control/exact_plan.h) when it holds; a
  /// state outside K_H is then proven infeasible for the tube QP itself. False: the QP's verdict
  /// stands (a proof about the backed-off QP only).
  bool exact_fallback = true;
  /// Tube RMPC with Z kept as a zonotope in 3-D and the active-set backend: solve the QP in
  /// (x̄0, v) with Z's facet rows generated on demand (mpc/tube_cuts.h) instead of one λ per
  /// generator; the same feasible set, without the ½ε‖λ‖² regularisation. Whenever that solve
  /// neither solves nor proves infeasibility, the λ form decides as before. False: the λ form only.
  bool tube_facet_cuts = true;
  /// Exact margins for every membership (true), or the certified floating-point filter first
  /// with the same verdicts and estimated margins (false; sim::ClosedLoopSpec::exact_margins).
  bool exact_margins = true;

  /// Throws std::invalid_argument naming the first invalid field.
  void validate() const;
};

/// The seven controllers of one design. Building it condenses the MPC problems once; each
/// run gets its own QP solver state (make_outer), so runs are independent and may run in
/// parallel threads.
class ControllerSuite {
 public:
  /// `sets` are design::compute_tube_sets(design) or compute_tube_sets_all(design).
  ControllerSuite(const design::Design& design, const design::ModelSets& sets,
                  const ControllerOptions& options = {});

  /// The closed-loop data of a controller (plant, constraints, model, W and tube sets).
  const sim::ClosedLoopSpec& spec(ControllerKind kind) const;
  /// A fresh outer controller (nullptr for L1AC, whose outer signal is v ≡ 0).
  std::unique_ptr<sim::OuterController> make_outer(ControllerKind kind) const;
  /// The condensed MPC problem of MPC, RMPC, MPC-L1 or RMPC-L1 (nullptr for the others).
  const mpc::MpcProblem* problem(ControllerKind kind) const;
  /// One closed-loop run from x0 (a fresh outer controller).
  sim::ClosedLoopRun run(ControllerKind kind, const Eigen::VectorXd& x0) const;
  /// False for the tube controller of a model whose tube does not fit (a stand-in of
  /// design::compute_tube_sets_all), and for a nominal MPC without a nominal terminal set: such
  /// a controller is not run (make_outer and run throw std::invalid_argument).
  bool available(ControllerKind kind) const { return available_[static_cast<std::size_t>(kind)]; }
  /// Why a controller is not available ("" when it is).
  std::string unavailable_reason(ControllerKind kind) const;
  /// The available ones of `kinds`, in their order.
  std::vector<ControllerKind> available_of(const std::vector<ControllerKind>& kinds) const;
  const ControllerOptions& options() const { return options_; }
  /// The unit of the QPs' tolerances: the power of four L with s/8 < L <= s/2, s the largest
  /// |coordinate| of X's bounding box and of V (L = 1 for s in [2, 8): the reference example,
  /// s = 5, and every shipped example, whose QPs are those of absolute tolerances). The
  /// back-off is constraint_backoff·L, the active-set feasibility tolerance (and the measure an
  /// interior-point plan must meet) ActiveSetOptions::feasibility_tolerance·L, and Ipopt and the
  /// sparse backend solve the QP with z, g, d, f and the bounds divided by L: a problem written in
  /// other units (x, u, ξ scaled alike) gets the same relative tolerances, within a factor 4.
  double unit() const { return unit_; }

 private:
  ControllerOptions options_;
  std::vector<sim::ClosedLoopSpec> specs_;  // indexed by ControllerKind
  std::array<std::shared_ptr<const mpc::MpcProblem>, 7> problems_;
  std::array<std::shared_ptr<const mpc::MpcProblem>, 7> unit_problems_;  // Backend::Sparse, unit_ != 1
  double unit_ = 1;
  std::array<std::shared_ptr<const ExactTubePlanner>, 7> planners_;
  std::array<std::shared_ptr<const mpc::ZonotopeFacets>, 7> facets_;  // tube_facet_cuts: Z's facet rows
  std::array<Eigen::MatrixXd, 7> gains_;
  void require_available(ControllerKind kind) const;  // std::invalid_argument unless available
  std::array<bool, 7> available_{};
  design::PerModel<std::string> failures_;  // why each model's tube does not fit ("" when it does)
};

}  // namespace tubecert::control
