// The JSON reports as values, for the commands that put several into one document (certify,
// reproduce): the *_json functions of the public io headers are these, dumped. A private header
// (nlohmann::json stays out of the installed ones).
#pragma once

#include <nlohmann/json.hpp>
#include <vector>

#include "tubecert/io/bounds_report.h"
#include "tubecert/io/disturbance_report.h"
#include "tubecert/io/evaluation_report.h"
#include "tubecert/io/sets_report.h"
#include "tubecert/io/simulate_report.h"

namespace tubecert::io {

nlohmann::json bounds_report_value(const Problem& problem, const TheoremBounds& bounds);
nlohmann::json disturbance_report_value(const Problem& problem, const eval::DisturbanceSetup& setup,
                                        const eval::DisturbanceReport& report);
nlohmann::json sets_report_value(const design::Design& design, const design::ModelSets& sets, bool exact, double seconds);
nlohmann::json simulate_report_value(const Problem& problem, const std::vector<NamedRun>& runs,
                                     const std::vector<UnavailableController>& unavailable);
nlohmann::json comparison_value(const Evaluation& evaluation, bool with_timings);

}  // namespace tubecert::io
