// The disturbance report (tubecert disturbance): readable text and one JSON object.
// docs/disturbance.md lists the JSON keys.
#pragma once

#include <string>

#include "tubecert/eval/disturbance.h"
#include "tubecert/problem.h"

namespace tubecert::io {

/// One JSON object: W (M21a, exact), the experiment (M21b), the random and adversarial estimates.
std::string disturbance_report_json(const Problem& problem, const eval::DisturbanceSetup& setup,
                                    const eval::DisturbanceReport& report, int indent = 2);

/// The text report, with the findings (an estimate outside the experiment's box) spelled out.
std::string disturbance_report_text(const Problem& problem, const eval::DisturbanceSetup& setup,
                                    const eval::DisturbanceReport& report);

}  // namespace tubecert::io
