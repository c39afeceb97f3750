// The report of `tubecert check-run` (docs/check-run.md): a logged run certified against a tube
// model, as text and as the JSON object of docs/schema/check-run.schema.json.
#pragma once

#include <optional>
#include <string>

#include "tubecert/io/run_log_file.h"
#include "tubecert/problem.h"
#include "tubecert/sim/check_run.h"

namespace tubecert::io {

struct CheckRunReport {
  std::string log_file;             ///< the path as given
  const RunLogFile* file = nullptr; ///< what was read
  std::string model;                ///< "rmpc" or "rmpc_l1"
  std::string model_source;         ///< "--model", "the log" or "the default"
  std::string v_note;               ///< how v was obtained when the log has no v column ("" otherwise)
  /// The result; none when the model's tube does not fit (then `finding` says why).
  const sim::CheckRunResult* result = nullptr;
  std::string finding;
  bool plant_input_in_tube = true;  ///< the model's tube covers u ∈ U
};

/// The recursive-feasibility statement in words (empty when not evaluated).
std::string recursive_feasibility_text(const CheckRunReport& r);

/// One line per certificate and the verdicts.
std::string check_run_report_text(const Problem& problem, const CheckRunReport& r);
/// {command: "check-run", problem, problem_file, tubecert_version, log_file, …}.
std::string check_run_report_json(const Problem& problem, const CheckRunReport& r, int indent = 2);

/// certify --run: the log's verdict in one line ("" when everything holds is not special: the
/// detail names the certificates, and the failing ones with their first failing step).
std::string check_run_summary(const CheckRunReport& r);

}  // namespace tubecert::io
