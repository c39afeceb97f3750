// The SetBundle stage (docs/architecture.md "Data flow") for a Design: the exact sets of both tube models
// (invariance/set_bundle.h) with their certificates and timings.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "tubecert/design/design.h"
#include "tubecert/invariance/set_bundle.h"

namespace tubecert::design {

/// A tube model with its sets. From compute_tube_sets_all it may also be a stand-in for a model
/// whose tube does not fit (`failure` says why): then `sets` holds no tube sets (K̄ and the
/// certificates empty, K_H the empty set) and only the nominal terminal set Xf_nominal, which
/// needs no tube, so that the nominal MPC of the same model still runs (when Xf_nominal is
/// empty too, `nominal_terminal_set` is false and that MPC does not run either).
struct TubeSets {
  TubeModel model;
  SetBundle sets;
  double seconds = 0;  ///< wall time to compute and certify `sets`
  std::string failure;  ///< "" when the tube fits; otherwise the InvarianceError's message
  bool nominal_terminal_set = true;  ///< Xf_nominal exists (always true when the tube fits)
  bool fits() const { return failure.empty(); }
};

/// One model's outcome: its sets, or why it has none (the tube does not fit, no terminal set:
/// an InvarianceError's message with the numbers behind it).
struct TubeSetsOutcome {
  TubeModel model;
  std::optional<TubeSets> sets;
  std::string failure;  ///< "" when sets is present
};

/// Both models, each on its own: a model whose tube does not fit does not stop the other.
/// Throws IterationLimitError (with the model key in front) and what compute_set_bundle
/// throws for misuse.
std::vector<TubeSetsOutcome> compute_tube_sets_each(const Design& design, const SetBundleOptions& options = {});

/// Both models, always [rmpc, rmpc_l1]: a model whose tube does not fit is a stand-in (see
/// TubeSets) instead of stopping the other. Throws what compute_tube_sets_each throws.
std::vector<TubeSets> compute_tube_sets_all(const Design& design, const SetBundleOptions& options = {});

/// The sets of design.rmpc and design.rmpc_l1, in that order (the design must have its
/// tube models). Throws what compute_set_bundle throws; an InvarianceError (the tube does not
/// fit, no terminal set) is rethrown as InvarianceError with the model key in front, and an
/// IterationLimitError likewise as IterationLimitError.
std::vector<TubeSets> compute_tube_sets(const Design& design, const SetBundleOptions& options = {});

}  // namespace tubecert::design
