// The check lines of the verdict (docs/evaluation.md, "certify"): one line per thing the
// toolkit certifies or finds, and the one rule that turns lines into PASS or FAIL. The line
// builders here take what each stage computed; certify::certify (tubecert/certify/certify.h)
// runs the stages and collects the lines.
#pragma once

#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "tubecert/adaptive/bounds.h"
#include "tubecert/control/controllers.h"
#include "tubecert/design/design.h"
#include "tubecert/design/tube_sets.h"
#include "tubecert/eval/disturbance.h"
#include "tubecert/eval/metrics.h"
#include "tubecert/eval/sweep.h"
#include "tubecert/verdict.h"

namespace tubecert::eval {

/// One line of the verdict (a Verdict: tubecert/verdict.h): what is checked (`name`, e.g.
/// "sets rmpc_l1: A_K Z ⊕ W ⊆ Z"), whether it holds, and the margin, counts or place of failure
/// (`detail`).
struct CheckLine : Verdict {
  /// A finding (a stronger estimator found an error outside W_ℓ1, a given W misses the (M21a)
  /// box): it fails the verdict only when strict.
  bool finding_only = false;
  std::string detail;

  CheckLine() = default;
  CheckLine(std::string name_, bool holds_, bool finding_only_, std::string detail_)
      : Verdict{std::move(name_), holds_}, finding_only(finding_only_), detail(std::move(detail_)) {}
};

/// The pass rule of certify and reproduce: every line holds, or is a finding and !strict.
bool passes(const std::vector<CheckLine>& lines, bool strict);
/// The lines that do not hold and are not findings (they fail the verdict whatever `strict`
/// is), and the findings that do not hold (they fail it only when strict).
std::size_t count_failed(const std::vector<CheckLine>& lines);
std::size_t count_findings(const std::vector<CheckLine>& lines);

/// The premises of the ℓ1 theory that `bounds` reports as findings: λθ < 1 (M10), A2 (M13).
std::vector<CheckLine> bounds_checks(const TheoremBounds& bounds);

/// A failing line per model whose tube does not fit ("sets rmpc_l1: the tube fits in the
/// constraints and a terminal set exists"), with the numbers of its InvarianceError.
std::vector<CheckLine> tube_fit_checks(const design::ModelSets& sets);

/// tube_fit_checks, then one line per set certificate of docs/method.md §6 of each model.
std::vector<CheckLine> set_checks(const design::ModelSets& sets);

/// The disturbance sets against the estimates, decided exactly: W_ℓ1 contains the (M21b)
/// experiment's box (a check); W (when given) the (M21a) box, W_ℓ1 the random and
/// adversarial estimates' boxes (findings); E_u likewise for the input errors of RMPC-ℓ1.
std::vector<CheckLine> disturbance_checks(const design::Design& design, const DisturbanceReport& report);

/// The sweep's lines: per tube controller its trajectory certificates at every run, and with
/// the metrics the validation of K_H (every feasible grid point lies in K_H), failing when the
/// grid has no point in K_H (the other lines would then pass with nothing certified).
std::vector<CheckLine> sweep_checks(const SweepResult& sweep, const Grid& grid, const std::optional<Metrics>& metrics,
                                    const std::vector<control::ControllerKind>& kinds);

/// The run of tube controller `kind` from evaluation.trajectory_x0: its certificates.
CheckLine trajectory_check(control::ControllerKind kind, const sim::ClosedLoopRun& run);

}  // namespace tubecert::eval
