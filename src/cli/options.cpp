// The command-line option policy (cli/options.h).
#include "cli/options.h"

#include <fmt/format.h>

#include <algorithm>
#include <cstdint>
#include <limits>
#include <optional>

#include "tubecert/design/design.h"
#include "tubecert/eval/sweep.h"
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

// Compared exactly, value and bounds: "0.0100000000000000001" is above 0.01 although its
// double is not. `hi` empty: no upper bound.
CLI::Validator bound(const Rational& lo, const std::optional<Rational>& hi, bool strict_lo, const std::string& words) {
  return CLI::Validator(
      [=](std::string& text) -> std::string {
        const io::UserNumber u = io::read_user_number(text);
        if (!u.value) return expected(u.expected, text);
        const Rational& v = *u.value;
        return (strict_lo ? v > lo : v >= lo) && (!hi || v <= *hi) ? "" : expected(words, text);
      },
      "");
}

// An INT option: an integer that int64 holds, rewritten in plain digits ("1e3" -> "1000")
// for CLI11, which then checks the option's own type.
std::string signed_integer(std::string& text) {
  const io::UserInteger u =
      io::read_user_integer(text, std::numeric_limits<std::int64_t>::min(), std::numeric_limits<std::int64_t>::max());
  if (!u.value) return expected("an integer that 64 bits hold", text);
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

CLI::Validator greater_than(const Rational& lo) {
  return bound(lo, std::nullopt, true, "a number > " + to_decimal_string(lo));
}
CLI::Validator at_least(const Rational& lo) {
  return bound(lo, std::nullopt, false, "a number >= " + to_decimal_string(lo));
}
CLI::Validator between(const Rational& lo, const Rational& hi) {
  return bound(lo, hi, false, "a number from " + to_decimal_string(lo) + " to " + to_decimal_string(hi));
}

CLI::Validator run_steps() { return CLI::Range(1, kMaxRunSteps); }

CLI::Validator l1_tolerance() {
  return bound(0, Rational(1, 100), true, "a number > 0 and at most 0.01");
}

CLI::Validator one_of(std::vector<std::string> words) {
  std::string list;
  for (const std::string& w : words) list += (list.empty() ? "" : ", ") + w;
  return CLI::Validator(
      [words, list](std::string& text) -> std::string {
        for (const std::string& w : words)
          if (text == w) return "";
        return expected("one of " + list, text);
      },
      "");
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

std::vector<Rational> parse_exact_list(const std::string& text, const std::string& option) {
  std::vector<Rational> out;
  std::size_t start = 0;
  while (true) {
    const std::size_t comma = text.find(',', start);
    const std::string item = text.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
    if (item.empty()) throw InputError("", option, "comma-separated numbers, none empty", shown_value(text));
    io::UserNumber u = io::read_user_number(item);
    if (!u.value)
      throw InputError("", option, "comma-separated numbers, each " + u.expected,
                       shown_value(item) + " in " + shown_value(text));
    out.push_back(std::move(*u.value));
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return out;
}

std::vector<double> parse_number_list(const std::string& text, const std::string& option) {
  std::vector<double> out;
  for (const Rational& q : parse_exact_list(text, option)) out.push_back(to_double(q));
  return out;
}

QVector exact_vector(const std::string& text, const std::string& option, Eigen::Index n) {
  const std::vector<Rational> v = parse_exact_list(text, option);
  const auto k = static_cast<Eigen::Index>(v.size());
  if (k != n)
    throw InputError("", option, fmt::format("{} comma-separated number{}", n, n == 1 ? "" : "s"),
                     fmt::format("{} number{} ({})", k, k == 1 ? "" : "s", shown_value(text)));
  QVector q(n);
  for (Eigen::Index i = 0; i < n; ++i) q(i) = v[static_cast<std::size_t>(i)];
  return q;
}

Eigen::VectorXd number_vector(const std::string& text, const std::string& option, Eigen::Index n) {
  return to_double(exact_vector(text, option, n));
}

Eigen::VectorXd initial_state(const std::string& text, const Problem& p) {
  if (text.empty()) {
    if (!p.trajectory_x0)
      throw InputError(p.source_file, "--x0", "an initial state (the problem has no evaluation.trajectory_x0)",
                       "none");
    return eval::start_inside(design::to_polytope(p.X), *p.trajectory_x0);
  }
  const QVector exact = exact_vector(text, "--x0", p.n());
  // A start outside X breaks the state constraint at k = 0 (decided exactly, as for the file).
  if (!p.X.contains(exact))
    throw InputError("", "--x0", "an initial state inside X (constraints.X)", shown_value(text) + ", outside X");
  // The double the run starts from, by the grid's rule (eval::start_inside).
  return eval::start_inside(design::to_polytope(p.X), exact);
}

}  // namespace tubecert::cli
