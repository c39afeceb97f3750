// A run log certified against a tube model: what `tubecert check-run` and the run-log lines of
// certify::certify share (docs/check-run.md).
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "tubecert/control/controllers.h"
#include "tubecert/design/tube_sets.h"
#include "tubecert/io/check_run_report.h"
#include "tubecert/io/run_log_file.h"
#include "tubecert/sim/check_run.h"

namespace tubecert::certify {

struct LoggedRun {
  io::RunLogFile file;
  std::string log_path;
  std::string model, model_source, v_note;
  std::optional<sim::CheckRunResult> result;  ///< none when the model's tube does not fit
  std::string finding;
  bool plant_input_in_tube = true;
  /// The report's view (pointers into this object).
  io::CheckRunReport report() const;
};

/// Reads `log_path` for `problem` and settles the model: `model` ("rmpc", "rmpc_l1"), or when
/// "" the model the log names, else rmpc; derives v = u where the log has no v column and the
/// model allows it. Throws InputError (exit 2) for a bad log, naming the file, the row and the
/// column. Cheap: run it before the design stage.
LoggedRun read_logged_run(const Problem& problem, const std::string& log_path, const std::string& model);

/// Certifies a log read by read_logged_run against its model, with the suite's spec of that
/// model's tube controller (a tube that does not fit leaves `result` empty with the finding).
void certify_logged_run(LoggedRun& run, const Problem& problem, const design::Design& design,
                        const design::ModelSets& sets, const control::ControllerSuite& suite);

}  // namespace tubecert::certify
