// The one rule for a number a user writes, in a problem file or on the command line, so that
// both accept and refuse the same texts with the same words.
//
//   number:  parse_decimal's grammar (sign, digits, optional point and exponent, or p/q), at
//            most kMaxNumberChars characters, and 0 or a magnitude that double holds as a
//            normal number (2.2e-308 … 1.8e308): the simulations and QPs run in double, so a
//            value that would become 0, inf or a subnormal is refused, not silently changed.
//            No "nan", "inf", hex (0x10), digit separators (1_000) or empty text.
//   integer: the same grammar with an integer value ("1e3" is 1000), within [lo, hi].
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include "tubecert/geometry/rational.h"

namespace tubecert::io {

/// Exact rationals cost what their digits cost: a 10,000-digit entry would make every exact
/// computation downstream crawl.
inline constexpr std::size_t kMaxNumberChars = 64;

/// A parsed user number: the exact value, or (value empty) what was expected, for an
/// InputError's "expected" part.
struct UserNumber {
  std::optional<Rational> value;
  std::string expected;
};

/// `text` read as a number (the rule above).
UserNumber read_user_number(std::string_view text);

/// `text` read as an integer in [lo, hi] (the rule above).
struct UserInteger {
  std::optional<std::int64_t> value;
  std::string expected;
};
UserInteger read_user_integer(std::string_view text, std::int64_t lo, std::int64_t hi);

/// `text` as it may appear in a message: the terminal-text escape of io/text_escape.h (valid
/// UTF-8 kept, every other byte and every C0 control as \xNN, C1 controls as \uNNNN), cut after
/// at most `max_bytes` bytes (never inside a character) with the full length said.
std::string printable(std::string_view text, std::size_t max_bytes = 80);

}  // namespace tubecert::io
