// The proof checker's JSON report as a value (proofs_report_json is this, dumped), for the
// commands that put it into a larger document. Private: nlohmann::json stays out of report.h.
#pragma once

#include <nlohmann/json.hpp>

#include "report.h"  // proofs_check/report.h (sibling include)

namespace tubecert::proofs {

nlohmann::json proofs_report_value(const ProofsCheckReport& report);

}  // namespace tubecert::proofs
