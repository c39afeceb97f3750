// The SetBundle stage of DESIGN.md for a Design: the exact sets of both tube models
// (invariance/set_bundle.h) with their certificates and timings.
#pragma once

#include <vector>

#include "tubecert/design/design.h"
#include "tubecert/invariance/set_bundle.h"

namespace tubecert::design {

/// A tube model with its sets.
struct TubeSets {
  TubeModel model;
  SetBundle sets;
  double seconds = 0;  ///< wall time to compute and certify `sets`
};

/// The sets of design.rmpc and design.rmpc_l1, in that order (the design must have its
/// tube models). Throws what compute_set_bundle throws; an InvarianceError (the tube does not
/// fit, no terminal set) is rethrown as InvarianceError with the model key in front, and an
/// IterationLimitError likewise as IterationLimitError.
std::vector<TubeSets> compute_tube_sets(const Design& design, const SetBundleOptions& options = {});

}  // namespace tubecert::design
