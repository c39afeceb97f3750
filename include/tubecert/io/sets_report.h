// The sets report (tubecert sets): readable text, one JSON object, SVG figures, MPT3 lines.
// docs/sets.md lists the JSON keys.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "tubecert/design/tube_sets.h"

namespace tubecert::io {

/// One JSON object (docs/json.md): the envelope, both models' sets, certificates, sources of W
/// and K. `exact` adds every set as exact rationals under "exact"; `seconds` is the total wall
/// time. A model of `findings` (model key, reason: its tube does not fit) is given as
/// {"sets": null, "finding": reason}, and all_certificates_hold is then false.
std::string sets_report_json(const design::Design& design, const std::vector<design::TubeSets>& sets, bool exact,
                             double seconds, const std::vector<std::pair<std::string, std::string>>& findings = {},
                             int indent = 2);

/// The same for both models of compute_tube_sets_all: a stand-in (a model whose tube does not
/// fit) is one of the findings.
std::string sets_report_json(const design::Design& design, const design::ModelSets& sets, bool exact, double seconds,
                             int indent = 2);

/// The text report.
std::string sets_report_text(const design::Design& design, const std::vector<design::TubeSets>& sets,
                             double seconds,
                             const std::vector<std::pair<std::string, std::string>>& findings = {});

/// Every set as an MPT3 `Polyhedron('H', [A b])` line (exact fractions or 17-digit decimals).
std::string sets_report_mpt3(const std::vector<design::TubeSets>& sets, bool exact);

/// The figure of one model's sets (2-D problems): X, X̄, K_H, X̄f and Z with a legend.
std::string sets_figure_svg(const design::Design& design, const design::TubeSets& sets);

}  // namespace tubecert::io
