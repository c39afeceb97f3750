// Per-point sweep results as JSON (include/tubecert/io/sweep_report.h).
#include "tubecert/io/sweep_report.h"

#include <fmt/format.h>

#include <cmath>
#include <functional>
#include <initializer_list>
#include <limits>
#include <nlohmann/json.hpp>

#include "tubecert/problem.h"
#include "io/json_util.h"

namespace tubecert::io {

using nlohmann::json;

std::string file_fingerprint(const std::string& bytes) {
  std::uint64_t h = 1469598103934665603ULL;
  for (unsigned char c : bytes) {
    h ^= c;
    h *= 1099511628211ULL;
  }
  return fmt::format("{:016x}", h);
}

namespace {

constexpr const char* kFormat = "tubecert-sweep-points/1";

// An integer of a partial result in [lo, hi], written as one: nlohmann would turn 1.5 into 1 and
// 1e19 into INT64_MIN. Throws std::out_of_range otherwise (the caller names the key).
std::int64_t checked_integer(const json& v, std::int64_t lo, std::int64_t hi) {
  if (!v.is_number_integer() || (v.is_number_unsigned() && v.get<std::uint64_t>() > std::uint64_t(hi)))
    throw std::out_of_range("not an integer in range");
  const auto x = v.get<std::int64_t>();
  if (x < lo || x > hi) throw std::out_of_range("out of range");
  return x;
}
// A count or a step of a point (-1 for "none" where lo = -1).
int checked_int(const json& v, int lo) {
  return static_cast<int>(checked_integer(v, lo, std::numeric_limits<int>::max()));
}
// A cost or an error of a point: finite and >= 0 (sums of squares and norms).
double checked_nonnegative(const json& v) {
  const double x = v.get<double>();
  if (!(x >= 0) || !std::isfinite(x)) throw std::out_of_range("not a finite number >= 0");
  return x;
}

// One column per field of PointOutcome: name, writer, reader.
struct Column {
  const char* name;
  std::function<json(const eval::PointOutcome&)> get;
  std::function<void(eval::PointOutcome&, const json&)> set;
};

const std::vector<Column>& columns() {
  static const std::vector<Column> c{
      {"feasible", [](const auto& o) { return json(o.feasible); }, [](auto& o, const json& v) { o.feasible = v.get<bool>(); }},
      {"feasible_outer", [](const auto& o) { return json(o.feasible_outer); },
       [](auto& o, const json& v) { o.feasible_outer = v.get<bool>(); }},
      {"failure", [](const auto& o) { return json(o.failure); }, [](auto& o, const json& v) { o.failure = v.get<std::string>(); }},
      {"failure_step", [](const auto& o) { return json(o.failure_step); },
       [](auto& o, const json& v) { o.failure_step = checked_int(v, -1); }},
      {"verified", [](const auto& o) { return json(o.verified); }, [](auto& o, const json& v) { o.verified = v.get<bool>(); }},
      {"failure_outer", [](const auto& o) { return json(o.failure_outer); },
       [](auto& o, const json& v) { o.failure_outer = v.get<std::string>(); }},
      {"failure_outer_step", [](const auto& o) { return json(o.failure_outer_step); },
       [](auto& o, const json& v) { o.failure_outer_step = checked_int(v, -1); }},
      {"cost", [](const auto& o) { return json(o.cost); }, [](auto& o, const json& v) { o.cost = checked_nonnegative(v); }},
      {"cost_outer", [](const auto& o) { return json(o.cost_outer); }, [](auto& o, const json& v) { o.cost_outer = checked_nonnegative(v); }},
      {"final_error", [](const auto& o) { return json(o.final_error); },
       [](auto& o, const json& v) { o.final_error = checked_nonnegative(v); }},
      {"reference_outside_U", [](const auto& o) { return json(o.reference_outside_U); },
       [](auto& o, const json& v) { o.reference_outside_U = checked_int(v, 0); }},
      {"qp_count", [](const auto& o) { return json(o.qp_count); }, [](auto& o, const json& v) { o.qp_count = checked_int(v, 0); }},
      {"certificates_hold", [](const auto& o) { return json(o.certificates_hold); },
       [](auto& o, const json& v) { o.certificates_hold = v.get<bool>(); }},
      {"failed_certificate", [](const auto& o) { return json(o.failed_certificate); },
       [](auto& o, const json& v) { o.failed_certificate = v.get<std::string>(); }},
      {"steps", [](const auto& o) { return json(o.steps); }, [](auto& o, const json& v) { o.steps = checked_int(v, 0); }},
  };
  return c;
}

}  // namespace

std::string sweep_points_json(const eval::SweepResult& s, const std::string& fingerprint, int indent) {
  json j;
  j["format"] = kFormat;
  j["problem_fingerprint"] = fingerprint;
  j["grid_step"] = s.grid_step.get_str();
  j["n_grid"] = s.n_grid;
  j["shard"] = {{"index", s.shard.index + 1}, {"count", s.shard.count}};
  j["n_points"] = s.point_ids.size();
  j["qp_count"] = s.qp_count;
  json cs = json::array();
  for (const eval::ControllerSweep& c : s.controllers) {
    json o;
    o["name"] = control::name(c.kind);
    for (const Column& col : columns()) {
      json a = json::array();
      for (const eval::PointOutcome& p : c.points) a.push_back(col.get(p));
      o[col.name] = std::move(a);
    }
    cs.push_back(std::move(o));
  }
  j["controllers"] = std::move(cs);
  return dump_json(j, indent);
}

eval::SweepResult sweep_from_json(const std::string& text, const std::string& file, std::string* fingerprint) {
  auto bad = [&](const std::string& key, const std::string& expected, const std::string& got) {
    return InputError(file, key, expected, got);
  };
  json j;
  try {
    j = json::parse(text);
  } catch (const json::exception& e) {
    throw bad("", "a JSON file written by tubecert sweep --shard", std::string("unparsable JSON (") + e.what() + ")");
  }
  if (!j.is_object() || !j.contains("format") || j["format"] != kFormat)
    throw bad("format", std::string("\"") + kFormat + "\"", j.is_object() && j.contains("format") ? j["format"].dump() : "none");
  eval::SweepResult s;
  // A key's integer value, written as one and within [lo, hi]; else the value as given.
  const auto integer = [&](const json& parent, const char* key, const std::string& path, std::int64_t lo,
                           std::int64_t hi) {
    const json& v = parent.at(key);
    try {
      return checked_integer(v, lo, hi);
    } catch (const std::out_of_range&) {
      throw bad(path, fmt::format("an integer from {} to {}", lo, hi), v.dump());
    }
  };
  const auto only_keys = [&](const json& o, std::initializer_list<const char*> keys, const std::string& path) {
    for (auto it = o.begin(); it != o.end(); ++it) {
      bool known = false;
      for (const char* k : keys) known = known || it.key() == k;
      if (!known) throw bad(path.empty() ? it.key() : path + "." + it.key(), "only the keys tubecert sweep writes",
                            "an unknown key");
    }
  };
  try {
    only_keys(j, {"format", "problem_fingerprint", "grid_step", "n_grid", "n_points", "shard", "qp_count", "controllers"},
              "");
    *fingerprint = j.at("problem_fingerprint").get<std::string>();
    const std::string step = j.at("grid_step").get<std::string>();
    const std::optional<Rational> q = parse_decimal(step);
    if (!q) throw bad("grid_step", "a rational p/q", step);
    s.grid_step = *q;
    if (s.grid_step <= 0) throw bad("grid_step", "a positive rational", step);
    const std::int64_t max_points = eval::GridOptions{}.max_points;
    s.n_grid = integer(j, "n_grid", "n_grid", 0, max_points);
    const json& shard = j.at("shard");
    only_keys(shard, {"index", "count"}, "shard");
    const std::int64_t count = integer(shard, "count", "shard.count", 1, eval::kMaxShards);
    const std::int64_t index = integer(shard, "index", "shard.index", 1, count);
    s.shard = {static_cast<int>(index - 1), static_cast<int>(count)};
    const std::int64_t expected = s.n_grid > s.shard.index ? (s.n_grid - s.shard.index + count - 1) / count : 0;
    const std::int64_t n_given = integer(j, "n_points", "n_points", 0, max_points);
    if (n_given != expected)
      throw bad("n_points", std::to_string(expected) + " (the shard's points of a grid of " + std::to_string(s.n_grid) + ")",
                std::to_string(n_given));
    const auto n = static_cast<std::size_t>(expected);
    for (std::int64_t i = s.shard.index; i < s.n_grid; i += count) s.point_ids.push_back(i);
    s.qp_count = integer(j, "qp_count", "qp_count", 0, std::numeric_limits<std::int64_t>::max());  // and below
    const json& cs = j.at("controllers");
    if (!cs.is_array()) throw bad("controllers", "an array", cs.type_name());
    for (std::size_t c = 0; c < cs.size(); ++c) {
      const std::string key = fmt::format("controllers[{}]", c);
      for (auto it = cs[c].begin(); it != cs[c].end(); ++it) {
        bool known = it.key() == "name";
        for (const Column& col : columns()) known = known || it.key() == col.name;
        if (!known) throw bad(key + "." + it.key(), "only the keys tubecert sweep writes", "an unknown key");
      }
      const std::string name = cs[c].at("name").get<std::string>();
      const auto kind = control::parse_controller(name);
      if (!kind) throw bad(key + ".name", "a controller name (LQR, MPC, ...)", name);
      for (const eval::ControllerSweep& seen : s.controllers)
        if (seen.kind == *kind) throw bad(key + ".name", "each controller once", name + " twice");
      eval::ControllerSweep sweep{*kind, std::vector<eval::PointOutcome>(n)};
      for (const Column& col : columns()) {
        const json& a = cs[c].at(col.name);
        if (!a.is_array() || a.size() != n)
          throw bad(key + "." + col.name, fmt::format("an array of {} entries", n),
                    a.is_array() ? fmt::format("{} entries", a.size()) : a.type_name());
        for (std::size_t p = 0; p < n; ++p) {
          try {
            col.set(sweep.points[p], a[p]);
          } catch (const std::exception&) {  // json::exception, or std::out_of_range from checked_int
            throw bad(fmt::format("{}.{}[{}]", key, col.name, p), "a value of the column's type and range",
                      a[p].dump());
          }
        }
      }
      s.controllers.push_back(std::move(sweep));
    }
    std::int64_t qps = 0;
    for (const eval::ControllerSweep& c : s.controllers)
      for (const eval::PointOutcome& o : c.points) qps += o.qp_count;
    if (s.qp_count != qps)
      throw bad("qp_count", std::to_string(qps) + " (the sum of the points' qp_count)", std::to_string(s.qp_count));
  } catch (const json::exception& e) {
    throw bad("", "the keys of a tubecert sweep partial result", e.what());
  }
  return s;
}

}  // namespace tubecert::io
