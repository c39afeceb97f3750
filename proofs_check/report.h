// Text and JSON output of the proof checker (docs/proofs-check.md describes both).
#pragma once

#include <string>

#include "engine.h"  // proofs_check/engine.h (sibling include)

namespace tubecert::proofs {

/// The table (one row per check: tag, premise, evaluations, min slack, min relative slack,
/// tightness, violations), then the worst cases, then every recorded violation with its
/// scenario, step and values, and the command line that reproduces it.
std::string proofs_report_text(const ProofsCheckReport& report);

/// One JSON object: {"violations": N (checks whose premise holds; decides the exit status),
/// "violations_all_checks", "seed", "steps", "scenarios", "premises", "quantities",
/// "tolerances", "checks": [{"name", "tag", "statement", "identity", "premise_holds",
/// "premise", "evaluable", "not_evaluated", "evaluations", "min_slack", "min_rel_slack",
/// "tightness", "max_residual", "max_rel_residual", "violations", "recorded_violations",
/// "worst"}]}. Numbers that do not exist (no evaluations, no tightness) are null.
std::string proofs_report_json(const ProofsCheckReport& report);

}  // namespace tubecert::proofs
