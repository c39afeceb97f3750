// The unit-cube coordinates of the design space (internal to src/tune): a coordinate u in [0, 1]
// per varied key, linear in the value or in its logarithm (io::TuneRange::effective_scale), and
// the value written for it (5 significant digits, an integer for H, inside [lo, hi]).
#pragma once

#include "tubecert/io/tune_section.h"

namespace tubecert::tune::detail {

/// The value at coordinate u of the range, rounded as it is written into a problem file.
Rational value_at(const io::TuneRange& range, double u);
/// The coordinate of a value (clamped into [0, 1]).
double unit_of(const io::TuneRange& range, const Rational& value);
/// A double rounded to 5 significant digits (an integer for H) and clamped into the range.
Rational round_value(const io::TuneRange& range, double v);

}  // namespace tubecert::tune::detail
