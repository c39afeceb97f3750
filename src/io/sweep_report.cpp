// Per-point sweep results as JSON (include/tubecert/io/sweep_report.h).
#include "tubecert/io/sweep_report.h"

#include <fmt/format.h>

#include <cmath>
#include <functional>
#include <initializer_list>
#include <limits>
#include <optional>
#include <stdexcept>
#include <utility>
#include <nlohmann/json.hpp>

#include "tubecert/problem.h"
#include "io/json_envelope.h"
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

// The two notions of feasibility of one record (PointOutcome::failure and failure_outer), as
// run_closed_loop records them.
struct Notion {
  const char* flag;         // "feasible", "feasible_outer"
  const char* failure;      // "failure", "failure_outer"
  const char* step;         // "failure_step", "failure_outer_step"
  const char* input_check;  // the violation that lets the run go on: "u(k) ∈ U", "v(k) ∈ V"
};
constexpr Notion kPlant{"feasible", "failure", "failure_step", "u(k) ∈ U"};
constexpr Notion kOuter{"feasible_outer", "failure_outer", "failure_outer_step", "v(k) ∈ V"};
constexpr const char* kQpFailure = "QP";
constexpr const char* kStateFailure = "x(k+1) ∈ X";

// A failure that ended the run: an unsolved QP at step k (k steps taken) or x(k+1) ∉ X (k + 1 taken).
bool ends_run(const std::string& failure) { return failure == kQpFailure || failure == kStateFailure; }

// The controllers whose outer layer solves a QP at every step (MPC and the tube RMPC).
bool solves_qps(control::ControllerKind k) {
  return control::is_tube(k) || k == control::ControllerKind::Mpc || k == control::ControllerKind::MpcL1;
}

// The first relation between the columns of one record that the record breaks: the column to
// blame, the value it should have and why, and the value it has; nullopt when the record is one
// that run_closed_loop and summarise_run can produce in a run of N steps.
struct Contradiction {
  const char* column;
  std::string expected, why, got;
};

std::optional<Contradiction> contradiction(const eval::PointOutcome& o, control::ControllerKind kind, int N) {
  using C = Contradiction;
  const auto quoted = [](const std::string& s) { return json(s).dump(); };
  const auto flag = [](bool b) { return std::string(b ? "true" : "false"); };
  const auto num = [](std::int64_t v) { return std::to_string(v); };
  const std::string who = control::name(kind);
  if (o.steps > N)
    return C{"steps", fmt::format("at most {}", N), fmt::format("the simulation has N = {} steps", N), num(o.steps)};
  const auto failure_of = [&](const Notion* n) -> const std::string& {
    return n == &kPlant ? o.failure : o.failure_outer;
  };
  const auto step_of = [&](const Notion* n) { return n == &kPlant ? o.failure_step : o.failure_outer_step; };
  const auto flag_of = [&](const Notion* n) { return n == &kPlant ? o.feasible : o.feasible_outer; };
  for (const Notion* n : {&kPlant, &kOuter}) {
    const std::string& f = failure_of(n);
    const int k = step_of(n);
    if (!f.empty() && !ends_run(f) && f != n->input_check)
      return C{n->failure, fmt::format("\"\", \"{}\", \"{}\" or \"{}\"", kQpFailure, kStateFailure, n->input_check),
               "the failures a run records", quoted(f)};
    if (f == kQpFailure && !solves_qps(kind)) return C{n->failure, "no \"QP\"", who + " solves no QP", quoted(f)};
    if (flag_of(n) != f.empty())
      return C{n->flag, flag(f.empty()),
               f.empty() ? std::string("the record has no failure")
                         : fmt::format("the record has the failure {} at step {}", quoted(f), k),
               flag(flag_of(n))};
    if (f.empty() && k != -1) return C{n->step, "-1", "the record has no failure", num(k)};
    if (f == kQpFailure && k != o.steps)
      return C{n->step, num(o.steps),
               fmt::format("the run took {} steps, and an unsolved QP ends it before its step", o.steps), num(k)};
    if (f == kStateFailure && k != o.steps - 1)
      return C{n->step, num(o.steps - 1),
               fmt::format("the run took {} steps, and x(k+1) outside X ends it after step k", o.steps), num(k)};
    if (f == n->input_check && !(k >= 0 && k < o.steps))
      return C{n->step, fmt::format("a step from 0 to {}", o.steps - 1), fmt::format("the run took {} steps", o.steps),
               num(k)};
  }
  // The failure that ended the run is recorded for both notions unless an input violation came first.
  for (const auto& [a, b] : {std::pair{&kPlant, &kOuter}, std::pair{&kOuter, &kPlant}}) {
    const std::string &fa = failure_of(a), &fb = failure_of(b);
    if (ends_run(fa) && (fb.empty() || (ends_run(fb) && (fb != fa || step_of(b) != step_of(a)))))
      return C{b->failure, fmt::format("{} at step {} or \"{}\" earlier", quoted(fa), step_of(a), b->input_check),
               fmt::format("{} records that failure as the one that ended the run", a->failure),
               fb.empty() ? quoted(fb) : fmt::format("{} at step {}", quoted(fb), step_of(b))};
  }
  if (o.steps < N && (o.failure.empty() || o.failure_outer.empty()))
    return C{o.failure.empty() ? "failure" : "failure_outer", "a failure",
             fmt::format("the run stopped after {} of N = {} steps", o.steps, N), "\"\""};
  if (o.verified && o.failure != kQpFailure)
    return C{"verified", "false", "only an unsolved QP's infeasibility is verified", "true"};
  if (o.reference_outside_U > o.steps)
    return C{"reference_outside_U", fmt::format("at most {}", o.steps), fmt::format("the run took {} steps", o.steps),
             num(o.reference_outside_U)};
  const int qps = solves_qps(kind) ? o.steps + (o.failure == kQpFailure ? 1 : 0) : 0;
  if (o.qp_count != qps)
    return C{"qp_count", num(qps),
             solves_qps(kind) ? std::string("one QP per step taken, and one for an unsolved QP")
                              : who + " solves no QP",
             num(o.qp_count)};
  if (!control::is_tube(kind) && !o.certificates_hold)
    return C{"certificates_hold", "true", who + " has no run certificates", "false"};
  if (o.certificates_hold != o.failed_certificate.empty())
    return C{"failed_certificate", o.certificates_hold ? "\"\"" : "the name of a failed certificate",
             fmt::format("certificates_hold is {}", flag(o.certificates_hold)), quoted(o.failed_certificate)};
  // Costs and the final error are those of a completed run: N steps and no failure that ended it.
  const bool completed = o.steps == N && !ends_run(o.failure) && !ends_run(o.failure_outer);
  for (const auto& [column, v] :
       {std::pair{"cost", o.cost}, std::pair{"cost_outer", o.cost_outer}, std::pair{"final_error", o.final_error}})
    if (v != 0 && !completed) return C{column, "0", "the run did not complete its N steps", json(v).dump()};
  return std::nullopt;
}

}  // namespace

void check_sweep_records(const eval::SweepResult& sweep, int N, const std::vector<std::string>& part_files) {
  const auto count = static_cast<std::int64_t>(part_files.size());
  if (count < 1) throw std::invalid_argument("check_sweep_records: no part files");
  for (std::size_t c = 0; c < sweep.controllers.size(); ++c) {
    const eval::ControllerSweep& cs = sweep.controllers[c];
    for (std::size_t p = 0; p < cs.points.size(); ++p) {
      const std::optional<Contradiction> bad = contradiction(cs.points[p], cs.kind, N);
      if (!bad) continue;
      const std::int64_t point = p < sweep.point_ids.size() ? sweep.point_ids[p] : static_cast<std::int64_t>(p);
      // Point i of the whole grid is entry i / count of shard i mod count (eval/sweep.h).
      throw InputError(part_files[static_cast<std::size_t>(point % count)],
                       fmt::format("controllers[{}].{}[{}]", c, bad->column, point / count),
                       fmt::format("{} ({} at grid point {}: {})", bad->expected, control::name(cs.kind), point, bad->why),
                       bad->got);
    }
  }
}

namespace {

json points_json(const eval::SweepResult& s, const std::string& fingerprint, const Problem* problem) {
  json j;
  if (problem) put_envelope(j, "sweep", *problem);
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
  return j;
}

}  // namespace

std::string sweep_points_json(const eval::SweepResult& s, const std::string& fingerprint, int indent) {
  return dump_json(points_json(s, fingerprint, nullptr), indent);
}

std::string sweep_points_json(const eval::SweepResult& s, const std::string& fingerprint, const Problem& problem,
                              int indent) {
  return dump_json(points_json(s, fingerprint, &problem), indent);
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
    only_keys(j, {"format", "problem_fingerprint", "grid_step", "n_grid", "n_points", "shard", "qp_count", "controllers",
                  "command", "problem", "problem_file", "tubecert_version"},
              "");
    // The envelope (docs/json.md) is optional: a part ties itself to the problem by its
    // fingerprint, not by a name or a path, which may differ between the machines of the shards.
    if (j.contains("command") && j["command"] != "sweep")
      throw bad("command", "\"sweep\" (a part written by tubecert sweep --shard)", j["command"].dump());
    for (const char* key : {"problem", "problem_file", "tubecert_version"})
      if (j.contains(key) && !j[key].is_string()) throw bad(key, "a string", j[key].dump());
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
