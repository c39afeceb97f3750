// The command-line option policy (cli/options.h).
#include "cli/options.h"

#include <fmt/format.h>

#include <algorithm>
#include <cstdint>
#include <limits>
#include <optional>

#include "tubecert/io/user_number.h"
#include "tubecert/problem.h"

namespace tubecert::cli {
namespace {

std::string shown_value(const std::string& text) { return "'" + io::printable(text, 60) + "'"; }

// What was expected when `text` is not a number by the rule (nullopt when it is). A fraction
// is replaced by the nearest double so that CLI11 converts it.
std::optional<std::string> not_a_number(std::string& text) {
  const io::UserNumber u = io::read_user_number(text);
  if (!u.value) return u.expected;
  if (text.find('/') != std::string::npos) text = fmt::format("{}", to_double(*u.value));
  return std::nullopt;
}

std::string expected(const std::string& what, const std::string& text) {
  return "expected " + what + ", got " + shown_value(text);
}

CLI::Validator bound(double lo, double hi, bool strict_lo, const std::string& words) {
  return CLI::Validator(
      [=](std::string& text) -> std::string {
        if (const auto e = not_a_number(text)) return expected(*e, text);
        const double v = std::stod(text);
        return (strict_lo ? v > lo : v >= lo) && v <= hi ? "" : expected(words, text);
      },
      "");
}

// An INT option: an integer that int64 holds, rewritten in plain digits ("1e3" -> "1000")
// for CLI11, which then checks the option's own type.
std::string signed_integer(std::string& text) {
  const io::UserInteger u =
      io::read_user_integer(text, std::numeric_limits<std::int64_t>::min(), std::numeric_limits<std::int64_t>::max());
  if (!u.value) return expected("an integer of at most 18 digits", text);
  text = std::to_string(*u.value);
  return "";
}

// A UINT option (seeds): plain digits up to 2^64 − 1 (strtoull would turn "-1" and
// 99999999999999999999 into 2^64 − 1).
std::string unsigned_integer(std::string& text) {
  const std::string max = std::to_string(std::numeric_limits<std::uint64_t>::max());
  const bool digits = !text.empty() && std::all_of(text.begin(), text.end(), [](char c) { return c >= '0' && c <= '9'; });
  if (!digits) return expected("an integer >= 0", text);
  const std::string t = text.substr(std::min(text.find_first_not_of('0'), text.size() - 1));
  if (t.size() > max.size() || (t.size() == max.size() && t > max)) return expected("an integer <= " + max, text);
  return "";
}

}  // namespace

CLI::Validator greater_than(double lo) {
  return bound(lo, std::numeric_limits<double>::max(), true, fmt::format("a number > {}", lo));
}
CLI::Validator at_least(double lo) {
  return bound(lo, std::numeric_limits<double>::max(), false, fmt::format("a number >= {}", lo));
}
CLI::Validator between(double lo, double hi) {
  return bound(lo, hi, false, fmt::format("a number from {} to {}", lo, hi));
}

void apply_option_policy(CLI::App& app) {
  const CLI::Validator not_empty(
      [](std::string& text) -> std::string { return text.empty() ? "expected a value, got an empty one" : ""; }, "");
  const CLI::Validator number(
      [](std::string& text) -> std::string {
        const auto e = not_a_number(text);
        return e ? expected(*e, text) : "";
      },
      "");
  const CLI::Validator sint(signed_integer, "");
  const CLI::Validator uint(unsigned_integer, "");
  const auto all = [&](CLI::App& a) {
    for (CLI::Option* o : a.get_options()) {
      if (o->get_items_expected_max() == 0) continue;  // a flag
      // transform() puts a validator before the option's own checks and lets it rewrite the
      // text (a fraction, "1e3"); the one put last runs first.
      const std::string type = o->get_type_name();
      if (type.find("FLOAT") != std::string::npos) o->transform(number);
      else if (type.find("UINT") != std::string::npos) o->transform(uint);
      else if (type.find("INT") != std::string::npos) o->transform(sint);
      o->transform(not_empty);
    }
  };
  all(app);
  for (CLI::App* sub : app.get_subcommands({})) all(*sub);
}

std::vector<double> parse_number_list(const std::string& text, const std::string& option) {
  std::vector<double> out;
  std::size_t start = 0;
  while (true) {
    const std::size_t comma = text.find(',', start);
    std::string item = text.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
    if (item.empty()) throw InputError("", option, "comma-separated numbers, none empty", shown_value(text));
    if (const auto e = not_a_number(item))
      throw InputError("", option, "comma-separated numbers, each " + *e, shown_value(item) + " in " + shown_value(text));
    out.push_back(std::stod(item));
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return out;
}

Eigen::VectorXd number_vector(const std::string& text, const std::string& option, Eigen::Index n) {
  const std::vector<double> v = parse_number_list(text, option);
  const auto k = static_cast<Eigen::Index>(v.size());
  if (k != n)
    throw InputError("", option, fmt::format("{} comma-separated number{}", n, n == 1 ? "" : "s"),
                     fmt::format("{} number{} ({})", k, k == 1 ? "" : "s", shown_value(text)));
  return Eigen::Map<const Eigen::VectorXd>(v.data(), n);
}

}  // namespace tubecert::cli
