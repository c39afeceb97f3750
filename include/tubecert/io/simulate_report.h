// The report of closed-loop runs (tubecert simulate): a table per controller, one JSON
// object, and for 2-D problems an SVG figure of the trajectories with the tube.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "tubecert/control/controllers.h"
#include "tubecert/design/tube_sets.h"
#include "tubecert/sim/closed_loop.h"

namespace tubecert::io {

using NamedRun = std::pair<control::ControllerKind, sim::ClosedLoopRun>;

/// A controller that cannot run on the problem, with the reason (its tube does not fit, or
/// there is no nominal terminal set).
using UnavailableController = std::pair<control::ControllerKind, std::string>;

/// One controller's run as the JSON object of docs/controllers.md (an entry of "controllers" below).
std::string simulate_run_json(control::ControllerKind kind, const sim::ClosedLoopRun& run, int indent = 2);
/// The simulate object of docs/json.md, for one run or several: the envelope,
/// "controllers": {NAME: {…}, …} and "unavailable": {NAME: reason, …}.
std::string simulate_report_json(const Problem& problem, const std::vector<NamedRun>& runs,
                                 const std::vector<UnavailableController>& unavailable, int indent = 2);
/// The controllers of the seven that `suite` cannot run, in the order of kAllControllers.
std::vector<UnavailableController> unavailable_controllers(const control::ControllerSuite& suite);

/// The text report: per controller the verdicts, final error, cost, certificates.
std::string simulate_report_text(const design::Design& design, const std::vector<NamedRun>& runs);

/// The figure (2-D): X, X̄ of each tube model, the trajectories, and the tube x̄0*(k) ⊕ Z
/// of the tube controllers, with a zoomed panel near the origin.
std::string simulate_figure_svg(const design::Design& design, const design::ModelSets& sets,
                                const std::vector<NamedRun>& runs);

}  // namespace tubecert::io
