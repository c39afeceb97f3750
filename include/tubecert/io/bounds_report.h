// The bounds report (tubecert bounds): readable text and one JSON object.
#pragma once

#include <string>

#include "tubecert/adaptive/bounds.h"
#include "tubecert/problem.h"

namespace tubecert::io {

/// Human-readable report: every quantity of docs/method.md §2.5 with its tag, each term separately.
std::string bounds_report_text(const Problem& problem, const TheoremBounds& bounds);

/// One JSON object (docs/bounds.md lists the keys). Absent quantities are null with a
/// "<key>_reason" string beside them.
std::string bounds_report_json(const Problem& problem, const TheoremBounds& bounds, int indent = 2);

}  // namespace tubecert::io
