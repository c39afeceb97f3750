// The numbers users write (include/tubecert/io/user_number.h).
#include "tubecert/io/user_number.h"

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
  std::string out;
  const auto byte = [](char c) { return static_cast<unsigned char>(c); };
  std::size_t i = 0;
  for (; i < text.size() && i < max_bytes;) {
    const unsigned char c = byte(text[i]);
    // Length of a well-formed UTF-8 sequence starting at i (0: not one).
    std::size_t len = 0;
    if (c >= 0x20 && c < 0x7f) len = 1;
    else if (c >= 0xc2 && c <= 0xdf) len = 2;
    else if (c >= 0xe0 && c <= 0xef) len = 3;
    else if (c >= 0xf0 && c <= 0xf4) len = 4;
    if (len > 1) {
      if (i + len > text.size()) len = 0;
      for (std::size_t k = 1; k < len; ++k)
        if ((byte(text[i + k]) & 0xc0) != 0x80) len = 0;
      // Overlong forms and surrogates are not UTF-8 either.
      if (len == 3 && ((c == 0xe0 && byte(text[i + 1]) < 0xa0) || (c == 0xed && byte(text[i + 1]) >= 0xa0))) len = 0;
      if (len == 4 && ((c == 0xf0 && byte(text[i + 1]) < 0x90) || (c == 0xf4 && byte(text[i + 1]) >= 0x90))) len = 0;
    }
    if (len == 0) {
      out += fmt::format("\\x{:02X}", c);
      ++i;
    } else {
      out.append(text.substr(i, len));
      i += len;
    }
  }
  if (i < text.size()) out += fmt::format("… ({} bytes in all)", text.size());
  return out;
}

}  // namespace tubecert::io
