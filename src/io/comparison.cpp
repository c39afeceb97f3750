// The comparison JSON of docs/evaluation.md (io::comparison_json in evaluation_report.h).
#include <nlohmann/json.hpp>

#include "io/json_envelope.h"
#include "io/json_util.h"
#include "io/report_values.h"
#include "tubecert/io/evaluation_report.h"

namespace tubecert::io {

using nlohmann::json;

namespace {

json maybe(const std::optional<double>& v) { return v ? json(*v) : json(nullptr); }
json maybe_bool(const std::optional<bool>& v) { return v ? json(*v) : json(nullptr); }

json point_json(const eval::Grid& grid, std::int64_t id) {
  return {{"id", id}, {"x", to_json_vector(grid.points.row(id).transpose())}};
}

}  // namespace

nlohmann::json comparison_value(const Evaluation& e, bool with_timings) {
  const eval::SweepResult& s = *e.sweep;
  const eval::Metrics& m = *e.metrics;
  json j;
  // `merge` prints this object too: it is the unsplit sweep's result, byte for byte.
  put_envelope(j, "sweep", e.design->problem);
  j["grid_step"] = to_double(s.grid_step);
  j["grid_step_exact"] = s.grid_step.get_str();
  j["n_grid"] = s.n_grid;
  j["qp_count"] = s.qp_count;
  j["ball_sides"] = m.ball_sides;
  j["area_X"] = m.area_X;
  j["measure"] = m.planar ? "area" : "volume";  // what every "area" below is

  json cs = json::object();
  for (const eval::ControllerMetrics& c : m.controllers) {
    json o;
    o["n_feasible"] = c.n_feasible;
    o["n_feasible_outer"] = c.n_feasible_outer;
    o["area"] = c.area;  // an n-D volume for n != 2 (top-level "measure")
    o["area_pct_of_rmpc_l1"] = maybe(c.area_pct_of_rmpc_l1);
    if (control::is_tube(c.kind)) {  // null when not known (a K_H volume that was not computed)
      o["area_K_H"] = maybe(c.area_K_H);
      o["area_K_H_pct_of_rmpc_l1"] = maybe(c.area_K_H_pct_of_rmpc_l1);
    }
    o["final_error_min"] = maybe(c.final_error_min);
    o["final_error_max"] = maybe(c.final_error_max);
    o["cost_max"] = maybe(c.cost_max);
    o["reference_outside_U"] = c.reference_outside_U;
    if (control::is_tube(c.kind)) o["certificate_failures"] = c.certificate_failures;
    cs[control::name(c.kind)] = std::move(o);
  }
  j["controllers"] = std::move(cs);
  json why = json::object();
  for (const auto& [k, reason] : e.unavailable) why[control::name(k)] = reason;
  j["unavailable"] = std::move(why);

  json sub = json::object();
  for (const auto& [zeta, row] : m.sublevel) {
    json z = json::object();
    for (std::size_t c = 0; c < row.size(); ++c) {
      const eval::SublevelMetrics& l = row[c];
      z[control::name(m.controllers[c].kind)] = {{"area", l.area},
                                                 {"n_points", l.n_points},
                                                 {"pct", maybe(l.pct)},
                                                 {"subset_of_rmpc_l1", maybe_bool(l.subset_of_rmpc_l1)},
                                                 {"superset_of_rmpc_l1", maybe_bool(l.superset_of_rmpc_l1)}};
    }
    sub[zeta] = std::move(z);
  }
  j["sublevel"] = std::move(sub);
  j["K_H_area"] = {{"RMPC", maybe(m.area_K_H_rmpc)}, {"RMPC-L1", maybe(m.area_K_H_rmpc_l1)}};
  auto bounds = [](const std::optional<eval::Metrics::VolumeEnclosure>& b) -> json {
    if (!b) return nullptr;
    return {{"lo", b->lo}, {"hi", b->hi}, {"method", b->method}};
  };
  j["K_H_area_bounds"] = {{"RMPC", bounds(m.K_H_bounds_rmpc)}, {"RMPC-L1", bounds(m.K_H_bounds_rmpc_l1)}};

  json val = json::object();
  for (const eval::Validation& v : m.validation) {
    json out = json::array(), in = json::array();
    for (std::int64_t id : v.feasible_outside_K_H) out.push_back(point_json(*e.grid, id));
    for (std::int64_t id : v.in_K_H_infeasible) in.push_back(point_json(*e.grid, id));
    val[control::name(v.kind)] = {{"holds", v.feasible_outside_K_H.empty()},
                                  {"n_in_K_H", v.n_in_K_H},
                                  {"feasible_outside_K_H", std::move(out)},
                                  {"in_K_H_infeasible", std::move(in)},
                                  {"in_K_H_infeasible_on_boundary", v.in_K_H_infeasible_on_boundary}};
    if (v.rounding_exposed_outside_K_H >= 0)
      val[control::name(v.kind)]["rounding_exposed_outside_K_H"] = v.rounding_exposed_outside_K_H;
  }
  j["validation"] = std::move(val);
  if (with_timings) {
    json t = json::object();
    for (const auto& [stage, seconds] : e.timings) t[stage] = seconds;
    j["timings"] = std::move(t);
  }
  return j;
}

std::string comparison_json(const Evaluation& e, bool with_timings, int indent) {
  return dump_json(comparison_value(e, with_timings), indent);
}

}  // namespace tubecert::io

#include <fmt/format.h>

namespace tubecert::io {

namespace {
std::string opt_num(const std::optional<double>& v, const char* f = "{:.4g}") {
  return v ? fmt::format(fmt::runtime(f), *v) : std::string("-");
}
}  // namespace

std::string comparison_text(const Evaluation& e) {
  const eval::SweepResult& s = *e.sweep;
  const eval::Metrics& m = *e.metrics;
  std::string t = fmt::format("grid X_delta: delta = {}, {} points; {} QPs; B(delta) = {}\n",
                              to_decimal_string(s.grid_step, 6), s.n_grid, s.qp_count,
                              m.planar ? fmt::format("regular {}-gon", m.ball_sides)
                                       : std::string("hull of the cross-polytope and a cube inscribed in the ball"));
  t += fmt::format("{}(X) = {:.6g}; K_H: RMPC {}, RMPC-L1 {}\n", m.planar ? "area" : "volume", m.area_X,
                   opt_num(m.area_K_H_rmpc, "{:.6g}"), opt_num(m.area_K_H_rmpc_l1, "{:.6g}"));
  for (const auto& [name, b] : {std::pair{"RMPC", &m.K_H_bounds_rmpc}, std::pair{"RMPC-L1", &m.K_H_bounds_rmpc_l1}})
    if (*b)
      t += fmt::format("  {} K_H = K_bar_H + Z: volume proven in {}; the percentages use the midpoint\n", name, (*b)->text());
  t += "\n";
  t += fmt::format("{:<8} {:>9} {:>9} {:>10} {:>9} {:>10} {:>9} {:>11} {:>11} {:>9} {:>6}\n", "", "feasible", "outer",
                   m.planar ? "area M22" : "vol M22", "% RL1", m.planar ? "area K_H" : "vol K_H", "% RL1", "err min",
                   "err max", "cost max", "r∉U");
  for (const eval::ControllerMetrics& c : m.controllers)
    t += fmt::format("{:<8} {:>9} {:>9} {:>10} {:>9} {:>10} {:>9} {:>11} {:>11} {:>9} {:>6}\n",
                     control::name(c.kind), c.n_feasible, c.n_feasible_outer, fmt::format("{:.5g}", c.area),
                     opt_num(c.area_pct_of_rmpc_l1),
                     opt_num(c.area_K_H, "{:.5g}"), opt_num(c.area_K_H_pct_of_rmpc_l1), opt_num(c.final_error_min, "{:.3e}"),
                     opt_num(c.final_error_max, "{:.3e}"), opt_num(c.cost_max), c.reference_outside_U);
  {
    t += fmt::format("\nsublevel sets V_delta(zeta) (M23): {}, % of RMPC-L1's, ⊆ RMPC-L1's\n", m.planar ? "area" : "volume");
    t += fmt::format("{:<6}", "zeta");
    for (const eval::ControllerMetrics& c : m.controllers) t += fmt::format(" {:>20}", control::name(c.kind));
    t += "\n";
    for (const auto& [zeta, row] : m.sublevel) {
      t += fmt::format("{:<6}", zeta);
      for (const eval::SublevelMetrics& l : row)
        t += fmt::format(" {:>20}",
                         fmt::format("{:.4g} {}{} {}", l.area, opt_num(l.pct, "{:.3g}"), l.pct ? "%" : "",
                                     !l.subset_of_rmpc_l1 ? "-" : *l.subset_of_rmpc_l1 ? "⊆" : "⊄"));
      t += "\n";
    }
  }
  t += "\nvalidation (docs/method.md §5)\n";
  for (const eval::Validation& v : m.validation) {
    t += fmt::format("  {:<8} feasible outside K_H: {}; in K_H but infeasible: {} (of {} grid points in K_H; {} of them on "
                     "the boundary of K_H)\n",
                     control::name(v.kind), v.feasible_outside_K_H.size(), v.in_K_H_infeasible.size(), v.n_in_K_H,
                     v.in_K_H_infeasible_on_boundary);
    if (v.rounding_exposed_outside_K_H >= 0)
      t += fmt::format("  {:<8} K_H is an inner approximation (X_bar, V_bar, U_bar rounded inwards, see `sets`): {} grid "
                       "points outside it lie on or within 2^-{} of a face of X, where the exact K_H may hold them "
                       "(--tightening-bit-budget keeps the sets exact)\n",
                       "", v.rounding_exposed_outside_K_H, v.round_bits);
  }
  return t;
}

}  // namespace tubecert::io
