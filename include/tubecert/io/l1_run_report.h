// The report of one run of the ℓ1 loop alone (tubecert simulate-l1): per step x, u, ρ̂ and the
// model error w(k) of (M21b); text and one JSON object (docs/disturbance.md).
#pragma once

#include <string>

#include "tubecert/eval/disturbance.h"
#include "tubecert/problem.h"
#include "tubecert/sim/l1_loop.h"

namespace tubecert::io {

std::string l1_run_report_json(const Problem& problem, const eval::DisturbanceSetup& setup,
                               const eval::Scenario& scenario, const sim::L1Run& run, int indent = 2);

std::string l1_run_report_text(const Problem& problem, const eval::DisturbanceSetup& setup,
                               const eval::Scenario& scenario, const sim::L1Run& run);

}  // namespace tubecert::io
