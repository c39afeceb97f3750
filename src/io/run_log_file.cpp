// Run-log files, CSV and JSON (include/tubecert/io/run_log_file.h, docs/check-run.md).
//
// Every byte is untrusted: the two formats are read into one table of the known columns
// (the cells of other columns are never parsed), and one assembly step checks the columns,
// the cells and the steps, with messages that name the file, the row and the column.
#include "tubecert/io/run_log_file.h"

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <map>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "io/text_escape.h"
#include "tubecert/io/problem_file.h"
#include "tubecert/io/user_number.h"
#include "tubecert/limits.h"

namespace tubecert::io {
namespace {

// A decimal cell is at most this long (a double needs 24 characters); an exact fraction of a
// nominal column may be longer (an exact plan's rationals).
constexpr std::size_t kMaxDecimalChars = 64;
constexpr std::size_t kMaxFractionChars = 20000;
constexpr std::size_t kMaxColumns = 10000;
constexpr std::int64_t kMaxStepIndex = 1000000000;

enum class Kind { K, T, X, U, V, Ua, Xbar, Vbar };

struct Column {
  Kind kind;
  int index = 0;     // x_j, xbar_j: j − 1
  std::string name;  // as the file spells it
  std::vector<double> values;
  std::vector<char> empty;
  std::map<std::size_t, Rational> exact;  // row -> an exact fraction p/q (nominal columns)
};

bool per_step(Kind k) { return k == Kind::U || k == Kind::V || k == Kind::Ua || k == Kind::Xbar || k == Kind::Vbar; }
bool nominal(Kind k) { return k == Kind::Xbar || k == Kind::Vbar; }

std::string lower(std::string_view s) {
  std::string out(s);
  for (char& c : out)
    if (c >= 'A' && c <= 'Z') c = static_cast<char>(c - 'A' + 'a');
  return out;
}

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r')) s.remove_suffix(1);
  return s;
}

std::string shown(std::string_view s) { return "\"" + printable(s, 60) + "\""; }

// The table and how to name a place in it.
struct Table {
  std::string file;
  std::string format;                // "csv", "json"
  std::vector<Column> columns;       // the known ones, in the file's order
  std::vector<std::string> ignored;  // the other names
  std::size_t rows = 0;
  std::vector<std::size_t> line;     // CSV: the line of each row (1-based)
  std::size_t header_line = 0;       // CSV
  std::string model, controller;
  std::vector<std::string> notes;

  // "row 3 (line 5), column x2" (CSV) or "row 3 (x2[2]), column x2" (JSON); rows 1-based.
  std::string where(std::size_t row, const std::string& column) const {
    if (format == "csv")
      return fmt::format("row {} (line {}), column {}", row + 1, row < line.size() ? line[row] : 0, column);
    return fmt::format("row {} ({}[{}]), column {}", row + 1, column, row, column);
  }
  std::string header() const { return format == "csv" ? fmt::format("header (line {})", header_line) : "columns"; }
  [[noreturn]] void fail(const std::string& key, const std::string& expected, const std::string& got) const {
    throw InputError(file, key, expected, got);
  }
};

// The name of a known column, or none. Names a state beyond n as an error.
std::optional<Column> classify(std::string_view raw, Eigen::Index n, const Table& t) {
  const std::string name = lower(trim(raw));
  Column c{Kind::K, 0, std::string(trim(raw)), {}, {}, {}};
  if (name == "k") return c.kind = Kind::K, c;
  if (name == "t") return c.kind = Kind::T, c;
  if (name == "u") return c.kind = Kind::U, c;
  if (name == "v") return c.kind = Kind::V, c;
  if (name == "ua" || name == "u_a") return c.kind = Kind::Ua, c;
  if (name == "vbar") return c.kind = Kind::Vbar, c;
  for (const auto& [prefix, kind] : {std::pair<const char*, Kind>{"xbar", Kind::Xbar}, {"x", Kind::X}}) {
    const std::string p = prefix;
    if (name.size() > p.size() && name.compare(0, p.size(), p) == 0) {
      const std::string digits = name.substr(p.size());
      if (!std::all_of(digits.begin(), digits.end(), [](char ch) { return ch >= '0' && ch <= '9'; })) continue;
      const long j = digits.size() > 6 ? 0 : std::stol(digits);
      if (j < 1 || j > n || digits[0] == '0')
        t.fail(t.header(), fmt::format("state columns {0}1..{0}{1} (the problem has n = {1})", p, n),
               "a column " + shown(c.name));
      c.kind = kind;
      c.index = static_cast<int>(j - 1);
      return c;
    }
  }
  return std::nullopt;
}

// A cell's text: the nearest double, or for `fraction` also p/q exactly. "" is empty.
struct Cell {
  bool empty = false;
  double value = 0;
  std::optional<Rational> exact;
  std::string expected;  // non-empty: not a number
};

Cell parse_cell(std::string_view text, bool fraction) {
  Cell c;
  text = trim(text);
  if (text.size() >= 2 && text.front() == '"' && text.back() == '"') text = trim(text.substr(1, text.size() - 2));
  if (text.empty()) return c.empty = true, c;
  const std::string what = fraction ? "a finite decimal number or an exact fraction p/q" : "a finite decimal number";
  const std::string low = lower(text.substr(0, std::min<std::size_t>(text.size(), 12)));
  if (low.find("nan") != std::string::npos || low.find("inf") != std::string::npos) {
    c.expected = what + " (NaN and infinities are not values of a run)";
    return c;
  }
  if (fraction && text.find('/') != std::string_view::npos) {
    if (text.size() > kMaxFractionChars) return c.expected = fmt::format("a fraction of at most {} characters", kMaxFractionChars), c;
    const std::optional<Rational> q = parse_decimal(text);
    if (!q) return c.expected = what, c;
    const double d = to_double(*q);
    if (!std::isfinite(d)) return c.expected = "a fraction within the range of a double", c;
    c.value = d;
    c.exact = *q;
    return c;
  }
  if (text.size() > kMaxDecimalChars) return c.expected = fmt::format("a number of at most {} characters", kMaxDecimalChars), c;
  // sign, digits with an optional point, an optional exponent; nothing else (no hex, no spaces).
  std::size_t i = 0;
  if (text[i] == '+' || text[i] == '-') ++i;
  const std::size_t mant = i;
  std::size_t digits = 0;
  while (i < text.size() && text[i] >= '0' && text[i] <= '9') ++i, ++digits;
  if (i < text.size() && text[i] == '.') {
    ++i;
    while (i < text.size() && text[i] >= '0' && text[i] <= '9') ++i, ++digits;
  }
  if (digits == 0) return c.expected = what, c;
  if (i < text.size() && (text[i] == 'e' || text[i] == 'E')) {
    ++i;
    if (i < text.size() && (text[i] == '+' || text[i] == '-')) ++i;
    std::size_t e = 0;
    while (i < text.size() && text[i] >= '0' && text[i] <= '9') ++i, ++e;
    if (e == 0) return c.expected = what, c;
  }
  if (i != text.size()) return c.expected = what, c;
  const char* first = text.data() + (text[0] == '+' ? 1 : 0);
  (void)mant;
  double d = 0;
  const auto r = std::from_chars(first, text.data() + text.size(), d);
  if (r.ec == std::errc::result_out_of_range || !std::isfinite(d))
    return c.expected = "a number within the range of a double (beyond about 1e-308 to 1e308 it would not be the value logged)", c;
  if (r.ec != std::errc() || r.ptr != text.data() + text.size()) return c.expected = what, c;
  c.value = d;
  return c;
}

// ---- CSV ----------------------------------------------------------------------------------

// Splits a line at commas (a cell "..." may not hold a comma; logs of numbers need none).
void split(std::string_view line, std::vector<std::string_view>& cells) {
  cells.clear();
  std::size_t start = 0;
  for (;;) {
    const std::size_t comma = line.find(',', start);
    if (comma == std::string_view::npos) {
      cells.push_back(line.substr(start));
      return;
    }
    cells.push_back(line.substr(start, comma - start));
    start = comma + 1;
  }
}

// "# model: rmpc_l1" and "# controller: RMPC-L1" set the log's own metadata; others are notes.
void comment(std::string_view text, Table& t) {
  text = trim(text.substr(1));
  for (const auto& [key, slot] : {std::pair<const char*, std::string*>{"model:", &t.model}, {"controller:", &t.controller}}) {
    const std::string k = key;
    if (lower(text.substr(0, std::min(text.size(), k.size()))) == k) {
      *slot = std::string(trim(text.substr(k.size())));
      return;
    }
  }
  if (t.notes.size() < 100) t.notes.emplace_back(text.substr(0, std::min<std::size_t>(text.size(), 500)));
}

Table read_csv(std::string_view text, const std::string& file, Eigen::Index n) {
  Table t;
  t.file = file;
  t.format = "csv";
  if (text.size() >= 3 && static_cast<unsigned char>(text[0]) == 0xEF && static_cast<unsigned char>(text[1]) == 0xBB &&
      static_cast<unsigned char>(text[2]) == 0xBF)
    text.remove_prefix(3);  // a UTF-8 byte-order mark
  std::vector<std::string_view> cells;
  std::vector<int> slot;  // per file column: the index into t.columns, or -1 (ignored)
  std::size_t pos = 0, line_no = 0;
  bool have_header = false;
  while (pos < text.size()) {
    std::size_t end = text.find('\n', pos);
    if (end == std::string_view::npos) end = text.size();
    const std::string_view line = text.substr(pos, end - pos);
    pos = end + 1;
    ++line_no;
    const std::string_view body = trim(line);
    if (body.empty()) continue;
    if (body.front() == '#') {
      comment(body, t);
      continue;
    }
    if (body.find('\0') != std::string_view::npos)
      t.fail(fmt::format("line {}", line_no), "text (a CSV file)", "a NUL byte");
    split(line, cells);
    if (!have_header) {
      have_header = true;
      t.header_line = line_no;
      if (cells.size() == 1 && (body.find(';') != std::string_view::npos || body.find('\t') != std::string_view::npos))
        t.fail(t.header(), "column names separated by commas", shown(body));
      if (cells.size() > kMaxColumns)
        t.fail(t.header(), fmt::format("at most {} columns", kMaxColumns), fmt::format("{} columns", cells.size()));
      for (std::size_t j = 0; j < cells.size(); ++j) {
        std::string_view name = trim(cells[j]);
        if (name.size() >= 2 && name.front() == '"' && name.back() == '"') name = trim(name.substr(1, name.size() - 2));
        std::optional<Column> c = classify(name, n, t);
        if (!c) {
          slot.push_back(-1);
          t.ignored.push_back(name.empty() ? fmt::format("(column {} without a name)", j + 1) : std::string(name));
          continue;
        }
        for (const Column& o : t.columns)
          if (lower(o.name) == lower(c->name))
            t.fail(t.header(), "each column once", "the column " + shown(c->name) + " twice");
        slot.push_back(static_cast<int>(t.columns.size()));
        t.columns.push_back(std::move(*c));
      }
      continue;
    }
    if (t.rows >= kMaxRunLogRows)
      t.fail(fmt::format("line {}", line_no),
             fmt::format("at most {} rows (a run of at most {} steps, the limit of mpc.N)", kMaxRunLogRows,
                         kMaxSimulationSteps),
             "a longer log");
    const std::size_t row = t.rows++;
    t.line.push_back(line_no);
    if (cells.size() != slot.size())
      t.fail(fmt::format("row {} (line {})", row + 1, line_no),
             fmt::format("{} cells (the header has {} columns)", slot.size(), slot.size()),
             fmt::format("{} cells", cells.size()));
    for (std::size_t j = 0; j < cells.size(); ++j) {
      if (slot[j] < 0) continue;
      Column& c = t.columns[static_cast<std::size_t>(slot[j])];
      const Cell cell = parse_cell(cells[j], nominal(c.kind));
      if (!cell.expected.empty()) t.fail(t.where(row, c.name), cell.expected, shown(trim(cells[j])));
      c.values.push_back(cell.value);
      c.empty.push_back(cell.empty);
      if (cell.exact) c.exact.emplace(row, *cell.exact);
    }
  }
  if (!have_header) t.fail("", "a CSV run log: a header row naming the columns, then one row per step", "no header");
  return t;
}

// ---- JSON ---------------------------------------------------------------------------------

using nlohmann::json;

// The SAX reader: one object; each key holds an array of numbers, nulls or texts (a column)
// or a text (metadata: model, controller, anything else is a note). Nothing nested deeper.
class JsonReader final : public nlohmann::json_sax<json> {
 public:
  JsonReader(Table& t, Eigen::Index n) : t_(t), n_(n) {}

  bool null() override { return value(Cell{true, 0, std::nullopt, ""}, "null"); }
  bool boolean(bool b) override {
    scalar_at_top("a boolean");
    t_.fail(cell_key(), "a number", b ? "true" : "false");
  }
  bool number_integer(number_integer_t v) override { return number(static_cast<double>(v), std::to_string(v)); }
  bool number_unsigned(number_unsigned_t v) override { return number(static_cast<double>(v), std::to_string(v)); }
  bool number_float(number_float_t, const string_t& text) override {
    if (depth_ == 2 && column_ >= 0) {
      const Cell c = parse_cell(text, nominal(t_.columns[static_cast<std::size_t>(column_)].kind));
      return value(c, text);
    }
    return number(0, text);
  }
  bool string(string_t& s) override {
    if (depth_ == 1) {  // metadata
      if (key_ == "model") t_.model = s;
      else if (key_ == "controller") t_.controller = s;
      else if (t_.notes.size() < 100) t_.notes.push_back(key_ + ": " + s.substr(0, 500));
      return true;
    }
    if (depth_ == 2 && column_ >= 0) return value(parse_cell(s, nominal(t_.columns[static_cast<std::size_t>(column_)].kind)), s);
    if (depth_ == 2) return advance();
    t_.fail("(document)", "an object of columns", "a text");
  }
  bool binary(binary_t&) override { t_.fail("(document)", "JSON text", "binary data"); }
  bool start_object(std::size_t) override {
    if (depth_ != 0)
      t_.fail(depth_ == 1 ? key_ : cell_key(),
              depth_ == 1 ? "an array of numbers (a column) or a text" : "a number, null (an empty cell) or a text",
              "an object");
    ++depth_;
    return true;
  }
  bool key(string_t& k) override {
    key_ = k;
    if (std::find(keys_.begin(), keys_.end(), k) != keys_.end())
      t_.fail("(document)", "each key once", "the key " + shown(k) + " twice");
    keys_.push_back(k);
    return true;
  }
  bool end_object() override {
    --depth_;
    return true;
  }
  bool start_array(std::size_t) override {
    if (depth_ != 1) t_.fail(depth_ == 0 ? "(document)" : cell_key(), depth_ == 0 ? "an object of columns" : "a number",
                             "an array");
    ++depth_;
    row_ = 0;
    column_ = -1;
    if (std::optional<Column> c = classify(key_, n_, t_)) {
      for (const Column& o : t_.columns)
        if (lower(o.name) == lower(c->name)) t_.fail("columns", "each column once", "the column " + shown(c->name) + " twice");
      column_ = static_cast<int>(t_.columns.size());
      t_.columns.push_back(std::move(*c));
    } else {
      t_.ignored.push_back(key_.empty() ? std::string("(a column without a name)") : key_);
    }
    if (t_.columns.size() + t_.ignored.size() > kMaxColumns)
      t_.fail("columns", fmt::format("at most {} columns", kMaxColumns), "more");
    return true;
  }
  bool end_array() override {
    --depth_;
    if (column_ >= 0) {
      const std::size_t len = t_.columns[static_cast<std::size_t>(column_)].values.size();
      if (first_length_ && len != *first_length_)
        t_.fail("column " + key_, fmt::format("{} entries (as many as column {})", *first_length_, first_name_),
                fmt::format("{}", len));
      if (!first_length_) first_length_ = len, first_name_ = key_;
    }
    return true;
  }
  bool parse_error(std::size_t position, const std::string&, const nlohmann::detail::exception& ex) override {
    std::string what = ex.what();
    if (const std::size_t p = what.find("] "); p != std::string::npos) what = what.substr(p + 2);
    t_.fail(fmt::format("byte {}", position), "valid JSON", what);
  }
  std::size_t rows() const { return first_length_.value_or(0); }

 private:
  std::string cell_key() const { return column_ >= 0 ? t_.where(row_, key_) : key_; }
  void scalar_at_top(const char* what) {
    if (depth_ <= 1) t_.fail(depth_ == 0 ? "(document)" : key_, "an array of numbers (a column) or a text", what);
  }
  bool advance() {
    if (++row_ > kMaxRunLogRows)
      t_.fail("column " + key_,
              fmt::format("at most {} rows (a run of at most {} steps, the limit of mpc.N)", kMaxRunLogRows,
                          kMaxSimulationSteps),
              "a longer log");
    return true;
  }
  bool number(double v, const std::string& text) {
    scalar_at_top("a number");
    if (column_ < 0) return advance();
    Cell c;
    c.value = v;
    return value(c, text);
  }
  bool value(const Cell& c, const std::string& text) {
    scalar_at_top(c.empty ? "null" : "a value");
    if (column_ < 0) return advance();
    if (!c.expected.empty()) t_.fail(cell_key(), c.expected, shown(text));
    Column& col = t_.columns[static_cast<std::size_t>(column_)];
    if (row_ >= kMaxRunLogRows) advance();
    col.values.push_back(c.value);
    col.empty.push_back(c.empty);
    if (c.exact) col.exact.emplace(row_, *c.exact);
    ++row_;
    return true;
  }

  Table& t_;
  Eigen::Index n_;
  int depth_ = 0;
  std::string key_;
  std::vector<std::string> keys_;
  int column_ = -1;
  std::size_t row_ = 0;
  std::optional<std::size_t> first_length_;
  std::string first_name_;
};

Table read_json(std::string_view text, const std::string& file, Eigen::Index n) {
  Table t;
  t.file = file;
  t.format = "json";
  JsonReader reader(t, n);
  json::sax_parse(text.begin(), text.end(), &reader);
  t.rows = reader.rows();
  return t;
}

// ---- assembly -----------------------------------------------------------------------------

std::string column_list(const Table& t) {
  std::string s;
  for (const Column& c : t.columns) s += (s.empty() ? "" : ", ") + printable(c.name, 40);
  for (const std::string& c : t.ignored) s += (s.empty() ? "" : ", ") + printable(c, 40);
  return s.empty() ? "no columns" : "the columns " + s;
}

RunLogFile assemble(Table& t, const RunLogReadOptions& opt) {
  const Eigen::Index n = opt.n;
  auto find = [&](Kind k, int index = 0) -> const Column* {
    for (const Column& c : t.columns)
      if (c.kind == k && c.index == index) return &c;
    return nullptr;
  };
  const Column* K = find(Kind::K);
  const Column* T = find(Kind::T);
  if (!K && !T) t.fail(t.header(), "a column k (the step) or t (timestamps)", column_list(t));
  for (int j = 0; j < n; ++j)
    if (!find(Kind::X, j))
      t.fail(t.header(), fmt::format("a column x{} (the problem has n = {} states: x1..x{})", j + 1, n, n), column_list(t));
  if (!find(Kind::U)) t.fail(t.header(), "a column u (the plant input)", column_list(t));
  int xbars = 0;
  for (int j = 0; j < n; ++j) xbars += find(Kind::Xbar, j) != nullptr;
  if (xbars > 0 && xbars < n)
    for (int j = 0; j < n; ++j)
      if (!find(Kind::Xbar, j))
        t.fail(t.header(), fmt::format("a column xbar{} (the nominal state has all n = {} entries, or none)", j + 1, n),
               column_list(t));
  if (find(Kind::Vbar) && xbars == 0) t.fail(t.header(), "the columns xbar1..xbarn with vbar (the nominal plan)", column_list(t));
  if (t.rows == 0) t.fail("", "at least one row (x(0))", "a log without rows");
  const std::size_t R = t.rows;

  // Empty cells: never in k, t, x; in the per-step columns only on the last row, all together.
  bool last_has_input = true;
  for (const Column& c : t.columns) {
    if (c.values.size() != R) throw std::logic_error("run log: a column of another length");
    const std::size_t first_empty = std::find(c.empty.begin(), c.empty.end(), char(1)) - c.empty.begin();
    if (first_empty == R) continue;
    if (!per_step(c.kind) || first_empty + 1 < R)
      t.fail(t.where(first_empty, c.name),
             per_step(c.kind) ? "a number (only the last row, the final state, may leave the inputs empty)" : "a number",
             "an empty cell");
    if (c.kind == Kind::U) last_has_input = false;
  }
  for (const Column& c : t.columns)
    if (per_step(c.kind) && bool(c.empty[R - 1]) == last_has_input)
      t.fail(t.where(R - 1, c.name),
             last_has_input ? "a number (the row has an input u)" : "an empty cell, as u is empty on this last row (the final state)",
             last_has_input ? "an empty cell" : "a value");
  const std::size_t steps = last_has_input ? R : R - 1;

  RunLogFile out;
  sim::RunLog& log = out.log;
  log.n = n;
  log.model = t.model;
  log.controller = t.controller;
  log.notes = t.notes;
  out.format = t.format;
  out.ignored = t.ignored;
  for (const Column& c : t.columns) out.columns.push_back(c.name);

  // The steps: k consecutive, or t equally spaced by the sample time.
  log.k.resize(R);
  if (K) {
    for (std::size_t i = 0; i < R; ++i) {
      const double k = K->values[i];
      if (k != std::floor(k) || k < 0 || k > static_cast<double>(kMaxStepIndex))
        t.fail(t.where(i, K->name), fmt::format("an integer step from 0 to {}", kMaxStepIndex), fmt::format("{}", k));
      log.k[i] = static_cast<std::int64_t>(k);
      if (i > 0 && log.k[i] != log.k[i - 1] + 1)
        t.fail(t.where(i, K->name),
               fmt::format("k = {} (the row before has k = {}; the rows must be consecutive steps)", log.k[i - 1] + 1,
                           log.k[i - 1]),
               fmt::format("{}{}", log.k[i], log.k[i] > log.k[i - 1] + 1 ? ": a gap" : ""));
    }
  }
  if (T) {
    out.timestamps = !K;
    if (!opt.sample_time)
      t.fail(t.header(),
             "a problem file with plant.sample_time for a log with timestamps (column t), or a column k",
             printable(opt.problem_file, 100) + " gives no plant.sample_time");
    const double ts = to_double(*opt.sample_time);
    // Equally spaced, but by another step: the log's sample time and the problem's disagree.
    if (R >= 2) {
      const double d0 = T->values[1] - T->values[0];
      bool equal = d0 > 0;
      for (std::size_t i = 2; i < R && equal; ++i) equal = std::abs(T->values[i] - T->values[i - 1] - d0) <= 0.01 * d0;
      if (equal && !(std::abs(d0 - ts) <= 0.01 * ts))
        t.fail(t.where(1, T->name), fmt::format("timestamps spaced by the sample time {:.6g} s of plant.sample_time", ts),
               fmt::format("timestamps equally spaced by {:.6g} s: the log's sample time and the problem's differ", d0));
    }
    for (std::size_t i = 1; i < R; ++i) {
      const double dt = T->values[i] - T->values[i - 1];
      if (!(std::abs(dt - ts) <= 0.01 * ts)) {
        const double steps_seen = dt / ts;
        t.fail(t.where(i, T->name),
               fmt::format("t = {:.10g} (the row before + the sample time {:.6g} s of plant.sample_time, within 1 %)",
                           T->values[i - 1] + ts, ts),
               fmt::format("t = {:.10g}, a step of {:.6g} s{}", T->values[i], dt,
                           std::abs(steps_seen - std::round(steps_seen)) < 0.01 && std::round(steps_seen) >= 2
                               ? fmt::format(": {} samples (a gap)", std::round(steps_seen))
                               : ": another sample time, or timestamps not equally spaced"));
      }
      if (!K) log.k[i] = static_cast<std::int64_t>(i);
    }
    if (!K) log.k[0] = 0;
  }

  log.x.assign(R, Eigen::VectorXd(n));
  for (const Column& c : t.columns)
    if (c.kind == Kind::X)
      for (std::size_t i = 0; i < R; ++i) log.x[i](c.index) = c.values[i];
  const bool has_exact = std::any_of(t.columns.begin(), t.columns.end(), [](const Column& c) { return !c.exact.empty(); });
  if (xbars == n) {
    log.xbar.assign(steps, Eigen::VectorXd(n));
    if (has_exact) log.xbar_exact.assign(steps, std::nullopt);
  }
  if (find(Kind::Vbar) && has_exact) log.vbar_exact.assign(steps, std::nullopt);
  for (const Column& c : t.columns) {
    const std::vector<double> head(c.values.begin(), c.values.begin() + static_cast<std::ptrdiff_t>(steps));
    switch (c.kind) {
      case Kind::U: log.u = head; break;
      case Kind::V: log.v = head; break;
      case Kind::Ua: log.u_a = head; break;
      case Kind::Vbar:
        log.vbar = head;
        for (const auto& [row, q] : c.exact)
          if (row < steps) log.vbar_exact[row] = q;
        break;
      case Kind::Xbar:
        for (std::size_t i = 0; i < steps; ++i) log.xbar[i](c.index) = c.values[i];
        for (const auto& [row, q] : c.exact) {
          if (row >= steps) continue;
          std::optional<QVector>& e = log.xbar_exact[row];
          if (!e) e = QVector(n);  // entries filled below from the doubles where not exact
          (*e)(c.index) = q;
        }
        break;
      default: break;
    }
  }
  // An exact nominal row: its decimal entries are the doubles they are.
  for (std::size_t i = 0; i < log.xbar_exact.size(); ++i) {
    if (!log.xbar_exact[i]) continue;
    for (const Column& c : t.columns)
      if (c.kind == Kind::Xbar && !c.exact.count(i)) (*log.xbar_exact[i])(c.index) = from_double(log.xbar[i](c.index));
  }
  return out;
}

std::string number_text(double d) { return fmt::format("{}", d); }

}  // namespace

RunLogFile parse_run_log(std::string_view text, const std::string& file_name, const RunLogReadOptions& options) {
  if (options.n < 1) throw std::invalid_argument("parse_run_log: n must be positive");
  std::size_t i = 0;
  while (i < text.size() && (text[i] == ' ' || text[i] == '\t' || text[i] == '\r' || text[i] == '\n')) ++i;
  Table t = i < text.size() && text[i] == '{' ? read_json(text, file_name, options.n) : read_csv(text, file_name, options.n);
  return assemble(t, options);
}

RunLogFile read_run_log(const std::string& path, const RunLogReadOptions& options) {
  const std::string text = read_input_file(path, kMaxRunLogBytes, "run log");
  return parse_run_log(text, path, options);
}

std::string run_log_csv(const sim::RunLog& log, const std::string& source) {
  const Eigen::Index n = log.n;
  std::string s = "# tubecert run log (docs/check-run.md): " + text_escape(source) + "\n";
  if (!log.model.empty()) s += "# model: " + text_escape(log.model) + "\n";
  if (!log.controller.empty()) s += "# controller: " + text_escape(log.controller) + "\n";
  for (const std::string& note : log.notes) s += "# " + text_escape(note) + "\n";
  // The rows up to the last finite state (check-run refuses NaN and infinities).
  std::size_t rows = log.rows();
  for (std::size_t i = 0; i < log.rows(); ++i) {
    bool finite = log.x[i].allFinite();
    if (i < log.steps()) {
      finite = finite && std::isfinite(log.u[i]) && (!log.has_v() || std::isfinite(log.v[i])) &&
               (!log.has_u_a() || std::isfinite(log.u_a[i]));
      if (log.has_nominal()) finite = finite && log.xbar[i].allFinite() && (!log.has_vbar() || std::isfinite(log.vbar[i]));
    }
    if (!finite) {
      rows = i;
      s += fmt::format("# the run is not finite from k = {} on: the log stops before\n", log.k[i]);
      break;
    }
  }
  s += "k";
  for (Eigen::Index j = 0; j < n; ++j) s += fmt::format(",x{}", j + 1);
  s += ",u";
  if (log.has_v()) s += ",v";
  if (log.has_u_a()) s += ",ua";
  if (log.has_nominal()) {
    for (Eigen::Index j = 0; j < n; ++j) s += fmt::format(",xbar{}", j + 1);
    if (log.has_vbar()) s += ",vbar";
  }
  s += "\n";
  auto exact_or_double = [](double d, const Rational* q) {
    return q && from_double(d) != *q ? to_exact_string(*q) : number_text(d);
  };
  for (std::size_t i = 0; i < rows; ++i) {
    s += std::to_string(log.k[i]);
    for (Eigen::Index j = 0; j < n; ++j) s += "," + number_text(log.x[i](j));
    const bool step = i < log.steps();
    s += "," + (step ? number_text(log.u[i]) : std::string());
    if (log.has_v()) s += "," + (step ? number_text(log.v[i]) : std::string());
    if (log.has_u_a()) s += "," + (step ? number_text(log.u_a[i]) : std::string());
    if (log.has_nominal()) {
      const std::optional<QVector>* xq = step && !log.xbar_exact.empty() ? &log.xbar_exact[i] : nullptr;
      for (Eigen::Index j = 0; j < n; ++j)
        s += "," + (step ? exact_or_double(log.xbar[i](j), xq && *xq ? &(**xq)(j) : nullptr) : std::string());
      if (log.has_vbar()) {
        const std::optional<Rational>* vq = step && !log.vbar_exact.empty() ? &log.vbar_exact[i] : nullptr;
        s += "," + (step ? exact_or_double(log.vbar[i], vq && *vq ? &**vq : nullptr) : std::string());
      }
    }
    s += "\n";
  }
  return s;
}

std::optional<Rational> read_sample_time(const std::string& problem_path) {
  const std::string text = read_input_file(problem_path, kMaxProblemFileBytes, "problem file");
  const YAML::Node root = YAML::Load(text);
  if (!root.IsMap() || !root["plant"] || !root["plant"].IsMap()) return std::nullopt;
  const YAML::Node ts = root["plant"]["sample_time"];
  if (!ts || !ts.IsScalar()) return std::nullopt;
  return read_user_number(ts.Scalar()).value;
}

}  // namespace tubecert::io
