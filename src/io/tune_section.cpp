// The keys and ranges of the `tune:` section and of --vary (io/tune_section.h). The section's
// YAML is read in problem_file.cpp, with the rest of the file.
#include "tubecert/io/tune_section.h"

#include <cctype>

#include "tubecert/io/user_number.h"

namespace tubecert::io {

namespace {

struct KeySpelling {
  TuneKeyKind kind;
  const char* canonical;  // without the index
  const char* short_form;
  bool indexed;
};

constexpr KeySpelling kKeys[] = {
    {TuneKeyKind::Omega, "l1.filter.first_order.omega", "omega", false},
    {TuneKeyKind::FilterPole, "l1.filter.poles", "poles", true},
    {TuneKeyKind::LyapunovDiag, "l1.lyapunov_R.diag", "lyapunov_R.diag", true},
    {TuneKeyKind::LyapunovScale, "l1.lyapunov_R", "lyapunov_R", false},
    {TuneKeyKind::CbarCoefficient, "l1.cbar", "cbar", true},
    {TuneKeyKind::QDiag, "mpc.Q.diag", "Q.diag", true},
    {TuneKeyKind::QScale, "mpc.Q", "Q", false},
    {TuneKeyKind::R, "mpc.R", "R", false},
    {TuneKeyKind::Horizon, "mpc.H", "H", false},
    {TuneKeyKind::MrpiEpsilon, "mpc.mrpi_epsilon", "mrpi_epsilon", false},
};

const KeySpelling& spelling(TuneKeyKind kind) {
  for (const KeySpelling& k : kKeys)
    if (k.kind == kind) return k;
  return kKeys[0];
}

std::string shown(const Rational& q) { return to_decimal_string(q, 10); }

}  // namespace

std::string TuneKey::name() const {
  const KeySpelling& s = spelling(kind);
  return s.indexed ? std::string(s.canonical) + "[" + std::to_string(index) + "]" : std::string(s.canonical);
}

std::optional<TuneKey> parse_tune_key(std::string_view text) {
  for (const KeySpelling& k : kKeys) {
    for (const char* form : {k.canonical, k.short_form}) {
      const std::string_view f(form);
      if (!k.indexed) {
        if (text == f) return TuneKey{k.kind, -1};
        continue;
      }
      // FORM[i], i a decimal integer of at most 4 digits.
      if (text.size() < f.size() + 3 || text.substr(0, f.size()) != f || text[f.size()] != '[' || text.back() != ']')
        continue;
      const std::string_view digits = text.substr(f.size() + 1, text.size() - f.size() - 2);
      if (digits.empty() || digits.size() > 4) continue;
      bool ok = true;
      for (char c : digits) ok = ok && std::isdigit(static_cast<unsigned char>(c));
      if (!ok) continue;
      return TuneKey{k.kind, std::stoi(std::string(digits))};
    }
  }
  return std::nullopt;
}

std::string tune_key_list() {
  return "l1.filter.first_order.omega, l1.filter.poles[i], l1.lyapunov_R, l1.lyapunov_R.diag[i], l1.cbar[i], mpc.Q, "
         "mpc.Q.diag[i], mpc.R, mpc.H, mpc.mrpi_epsilon (short forms: omega, poles[i], lyapunov_R, cbar[i], Q, "
         "Q.diag[i], R, H, mrpi_epsilon)";
}

TuneScale TuneRange::effective_scale() const {
  if (scale != TuneScale::Auto) return scale;
  switch (key.kind) {
    case TuneKeyKind::LyapunovScale:
    case TuneKeyKind::LyapunovDiag:
    case TuneKeyKind::QScale:
    case TuneKeyKind::QDiag:
    case TuneKeyKind::R:
    case TuneKeyKind::MrpiEpsilon: return lo > 0 ? TuneScale::Log : TuneScale::Linear;
    default: return TuneScale::Linear;
  }
}

const std::vector<std::string>& tune_objective_names() {
  static const std::vector<std::string> names = {"kh_volume", "feasible_fraction", "gamma0", "modeling_error", "w_l1"};
  return names;
}

void check_tune_range(const TuneRange& r, Eigen::Index n, const std::string& file, const std::string& key_path) {
  const auto fail = [&](const std::string& expected, const std::string& got) {
    throw InputError(file, key_path, expected, got);
  };
  const std::string range = "lo = " + shown(r.lo) + ", hi = " + shown(r.hi);
  if (!(r.lo < r.hi))
    fail("a range with lo < hi (a range to search; to fix a value, write it in the problem file)", range);
  const auto index_below = [&](long limit, const std::string& what) {
    if (r.key.index < 0 || r.key.index >= limit)
      fail("an index " + what, "[" + std::to_string(r.key.index) + "]");
  };
  switch (r.key.kind) {
    case TuneKeyKind::Omega:
      if (!(r.lo > 0 && r.hi < 2)) fail("a range inside 0 < ω < 2 (the filter pole 1 − ω inside the unit circle)", range);
      break;
    case TuneKeyKind::FilterPole:
      index_below(8, "from 0 to 7 (a filter of order at most 8)");
      if (!(r.lo > -1 && r.hi < 1)) fail("a range inside −1 < p < 1 (a pole inside the unit circle)", range);
      break;
    case TuneKeyKind::LyapunovDiag:
    case TuneKeyKind::QDiag:
      index_below(static_cast<long>(n), "from 0 to " + std::to_string(n - 1) + " (n = " + std::to_string(n) + " states)");
      [[fallthrough]];
    case TuneKeyKind::LyapunovScale:
    case TuneKeyKind::QScale:
      if (r.key.kind == TuneKeyKind::QDiag || r.key.kind == TuneKeyKind::QScale ? r.lo < 0 : !(r.lo > 0))
        fail(r.key.kind == TuneKeyKind::QDiag || r.key.kind == TuneKeyKind::QScale
                 ? "a range of non-negative numbers (Q is positive semidefinite)"
                 : "a range of positive numbers (R in P = A_mᵀPA_m + R + I is positive definite)",
             range);
      break;
    case TuneKeyKind::CbarCoefficient:
      if (n < 2) fail("a problem with at least 2 states (c̄ has degree n − 1; for n = 1 it is the constant 1)", "n = 1");
      index_below(static_cast<long>(n),
                  "from 1 to " + std::to_string(n - 1) + " (c̄ is monic: its leading coefficient [0] is 1)");
      if (r.key.index == 0) fail("an index from 1 to " + std::to_string(n - 1) + " (c̄ is monic)", "[0]");
      break;
    case TuneKeyKind::R:
      if (!(r.lo > 0)) fail("a range of positive numbers (R > 0)", range);
      break;
    case TuneKeyKind::Horizon:
      if (r.lo.get_den() != 1 || r.hi.get_den() != 1) fail("integer ends (the horizon H is an integer)", range);
      if (r.lo < 1 || r.hi > kMaxHorizon) fail("a range inside 1 <= H <= " + std::to_string(kMaxHorizon), range);
      break;
    case TuneKeyKind::MrpiEpsilon:
      if (!(r.lo > 0)) fail("a range of positive numbers (ε > 0)", range);
      break;
  }
  if (r.scale == TuneScale::Log && !(r.lo > 0)) fail("lo > 0 for the log scale", range);
  if (r.scale == TuneScale::Log && r.key.integer()) fail("the linear scale for the integer key mpc.H", "log");
}

std::vector<VaryItem> parse_vary_option(const std::string& text, Eigen::Index n) {
  const std::string opt = "--vary";
  const auto fail = [&](const std::string& expected, const std::string& got) {
    throw InputError("", opt, expected, got);
  };
  if (text.empty()) fail("a key, or KEY=LO:HI", "an empty value");
  std::vector<VaryItem> items;
  std::size_t start = 0;
  while (true) {
    const std::size_t comma = text.find(',', start);
    const std::string item = text.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
    if (item.empty()) fail("a comma-separated list of KEY or KEY=LO:HI[:lin|log] without empty items", "'" + printable(text, 60) + "'");
    const std::size_t eq = item.find('=');
    const std::string key_text = item.substr(0, eq);
    const std::optional<TuneKey> key = parse_tune_key(key_text);
    if (!key)
      fail("a key the search can vary (" + tune_key_list() + ")", "unknown key '" + printable(key_text, 60) + "'");
    VaryItem v{*key, std::nullopt};
    if (eq != std::string::npos) {
      const std::string range = item.substr(eq + 1);
      std::vector<std::string> parts;
      std::size_t p = 0;
      while (true) {
        const std::size_t c = range.find(':', p);
        parts.push_back(range.substr(p, c == std::string::npos ? std::string::npos : c - p));
        if (c == std::string::npos) break;
        p = c + 1;
      }
      if (parts.size() < 2 || parts.size() > 3 || parts[0].empty() || parts[1].empty())
        fail("KEY=LO:HI or KEY=LO:HI:lin or KEY=LO:HI:log", "'" + printable(item, 60) + "'");
      TuneRange r;
      r.key = *key;
      for (int end = 0; end < 2; ++end) {
        const UserNumber u = read_user_number(parts[static_cast<std::size_t>(end)]);
        if (!u.value)
          fail(std::string(end == 0 ? "LO" : "HI") + " of " + key->name() + ": " + u.expected,
               "'" + printable(parts[static_cast<std::size_t>(end)], 60) + "'");
        (end == 0 ? r.lo : r.hi) = *u.value;
      }
      if (parts.size() == 3) {
        if (parts[2] == "lin" || parts[2] == "linear")
          r.scale = TuneScale::Linear;
        else if (parts[2] == "log")
          r.scale = TuneScale::Log;
        else
          fail("the scale lin or log after LO:HI", "'" + printable(parts[2], 60) + "'");
      }
      check_tune_range(r, n, "", opt + " " + key->name());
      v.range = r;
    }
    for (const VaryItem& o : items)
      if (o.key == v.key) fail("each key at most once", key->name() + " twice");
    items.push_back(v);
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return items;
}

}  // namespace tubecert::io
