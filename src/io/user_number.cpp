// The numbers users write (include/tubecert/io/user_number.h).
#include "tubecert/io/user_number.h"

#include "io/text_escape.h"

#include <fmt/format.h>

#include <limits>

namespace tubecert::io {

UserNumber read_user_number(std::string_view text) {
  UserNumber r;
  if (text.size() > kMaxNumberChars) {
    r.expected = fmt::format("a number of at most {} characters", kMaxNumberChars);
    return r;
  }
  std::optional<Rational> q = parse_decimal(text);
  if (!q) {
    r.expected = "a number (such as 0.05, -2, 1e-3 or 1/3)";
    return r;
  }
  if (*q != 0) {
    const Rational a = abs(*q);
    if (a < from_double(std::numeric_limits<double>::min()) || a > from_double(std::numeric_limits<double>::max())) {
      r.expected = "a number that double can hold (0, or a magnitude between 2.2e-308 and 1.8e308)";
      return r;
    }
  }
  r.value = std::move(q);
  return r;
}

UserInteger read_user_integer(std::string_view text, std::int64_t lo, std::int64_t hi) {
  UserInteger r;
  const std::string range = fmt::format("an integer from {} to {}", lo, hi);
  const std::optional<Rational> q = text.size() > kMaxNumberChars ? std::nullopt : parse_decimal(text);
  if (!q || q->get_den() != 1) {
    r.expected = range;
    return r;
  }
  const mpz_class& z = q->get_num();
  if (z < mpz_class(std::to_string(lo)) || z > mpz_class(std::to_string(hi))) {
    r.expected = range;
    return r;
  }
  r.value = std::stoll(z.get_str());
  return r;
}

std::string printable(std::string_view text, std::size_t max_bytes) {
  // The terminal-text escape (io/text_escape.h), of at most max_bytes bytes cut where no UTF-8
  // sequence is split.
  std::size_t cut = std::min(text.size(), max_bytes);
  while (cut > 0 && cut < text.size() && (static_cast<unsigned char>(text[cut]) & 0xc0) == 0x80) --cut;
  std::string out = text_escape(text.substr(0, cut));
  if (cut < text.size()) out += fmt::format("… ({} bytes in all)", text.size());
  return out;
}

}  // namespace tubecert::io
