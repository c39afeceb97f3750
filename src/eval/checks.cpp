// The check lines of the verdict and the pass rule (eval/checks.h).
#include "tubecert/eval/checks.h"

#include <fmt/format.h>

#include "tubecert/invariance/certificates.h"

namespace tubecert::eval {

bool passes(const std::vector<CheckLine>& lines, bool strict) {
  for (const CheckLine& c : lines)
    if (!c.holds && (strict || !c.finding_only)) return false;
  return true;
}

std::size_t count_failed(const std::vector<CheckLine>& lines) {
  std::size_t n = 0;
  for (const CheckLine& c : lines) n += !c.holds && !c.finding_only;
  return n;
}

std::size_t count_findings(const std::vector<CheckLine>& lines) {
  std::size_t n = 0;
  for (const CheckLine& c : lines) n += !c.holds && c.finding_only;
  return n;
}

std::vector<CheckLine> sweep_checks(const SweepResult& sweep, const Grid& grid,
                                        const std::optional<Metrics>& metrics,
                                        const std::vector<control::ControllerKind>& kinds) {
  std::vector<CheckLine> out;
  for (control::ControllerKind k : kinds) {
    const ControllerSweep* cs = sweep.find(k);
    if (!cs || !control::is_tube(k)) continue;
    std::int64_t failed = 0, runs = 0;
    std::string first;
    for (std::size_t p = 0; p < cs->points.size(); ++p) {
      ++runs;
      if (cs->points[p].certificates_hold) continue;
      if (failed++ == 0) {
        const Eigen::VectorXd x = grid.points.row(sweep.point_ids[p]).transpose();
        first = fmt::format("; first at grid point {} x0 = ({:.6g}, {:.6g}…): {}", sweep.point_ids[p], x(0),
                            x.size() > 1 ? x(1) : 0.0, cs->points[p].failed_certificate);
      }
    }
    out.push_back({fmt::format("sweep {}: trajectory certificates (docs/method.md §6) of every run", control::name(k)),
                   failed == 0, false, fmt::format("{} runs, {} with a failed certificate{}", runs, failed, first)});
  }
  if (metrics)
    for (const Validation& v : metrics->validation)
      out.push_back({fmt::format("sweep {}: every feasible grid point lies in K_H (validation, docs/method.md §5)",
                                 control::name(v.kind)),
                     v.feasible_outside_K_H.empty(), false,
                     fmt::format("{} feasible points outside K_H; {} of {} grid points in K_H were infeasible ({} on "
                                 "its boundary)",
                                 v.feasible_outside_K_H.size(), v.in_K_H_infeasible.size(), v.n_in_K_H,
                                 v.in_K_H_infeasible_on_boundary)});
  // A grid with no point in K_H runs no tube controller from where it is guaranteed: the checks
  // above would then pass without certifying anything.
  if (metrics)
    for (const Validation& v : metrics->validation)
      if (v.n_in_K_H == 0)
        out.push_back({fmt::format("sweep {}: the grid has points in K_H, so its runs certify the tube",
                                   control::name(v.kind)),
                       false, false,
                       fmt::format("none of the {} grid points lies in K_H; a finer grid step is needed",
                                   grid.size())});
  return out;
}

std::vector<CheckLine> tube_fit_checks(const design::ModelSets& sets) {
  std::vector<CheckLine> out;
  for (const design::TubeSets& t : sets)
    if (!t.fits())
      out.push_back({"sets " + t.model.key + ": the tube fits in the constraints and a terminal set exists", false,
                     false, t.failure + " (its tube controller does not run)"});
  return out;
}

std::vector<CheckLine> bounds_checks(const TheoremBounds& bounds) {
  return {{"bounds: lambda_theta = ||G|| L_theta < 1 (M10)", bounds.lambda_condition_holds, false,
           fmt::format("lambda_theta = {:.6g}", bounds.lambda_theta)},
          {"bounds: Assumption A2 (M13), so that gamma0* and (M14)-(M18) exist", bounds.assumption2_holds, false,
           bounds.assumption2_holds ? "holds" : "fails: the bounds (M14)-(M18) are undefined"}};
}

std::vector<CheckLine> set_checks(const design::ModelSets& sets) {
  std::vector<CheckLine> out = tube_fit_checks(sets);
  for (const design::TubeSets& t : sets)
    for (const Certificate& c : t.sets.certificates)
      out.push_back({"sets " + t.model.key + ": " + c.name, c.holds, false,
                     "margin " + to_decimal_string(c.margin, 6) + (c.holds || c.where.empty() ? "" : " at " + c.where)});
  return out;
}

namespace {

// box(lo, hi) ⊆ W, exactly; the detail names the box.
CheckLine box_in(const std::string& name, const Polytope& W, const Eigen::VectorXd& lo, const Eigen::VectorXd& hi,
                     bool finding_only) {
  const Polytope box = Polytope::box(from_double(lo), from_double(hi));
  const ContainmentMargin m = W.containment_margin(box);
  std::string sides;
  for (Eigen::Index i = 0; i < lo.size(); ++i) sides += fmt::format("{}[{:.4g}, {:.4g}]", i ? " x " : "", lo(i), hi(i));
  return {name, m.holds, finding_only, fmt::format("box {}, margin {}", sides, to_decimal_string(m.margin, 4))};
}

}  // namespace

std::vector<CheckLine> disturbance_checks(const design::Design& d, const DisturbanceReport& r) {
  std::vector<CheckLine> out;
  const Polytope& W_l1 = d.rmpc_l1.W;
  out.push_back(box_in(std::string("W_l1 (") + (d.problem.W_l1_given ? "given" : "the experiment") +
                           ") contains the (M21b) experiment's errors",
                       W_l1, r.experiment.lo, r.experiment.hi, false));
  if (d.problem.W_given)
    out.push_back(box_in("W (given) contains the (M21a) box of b(theta^T x + xi)", d.rmpc.W, to_double(r.W.lo),
                         to_double(r.W.hi), true));
  if (r.has_random)
    out.push_back(box_in(fmt::format("W_l1 contains the random estimate's errors ({} runs)", r.random.runs), W_l1,
                         r.random.lo, r.random.hi, true));
  if (r.has_adversarial && r.adversarial.lo.size() == W_l1.dim())
    out.push_back(box_in("W_l1 contains the adversarial search's errors (" + r.adversarial.method + ")", W_l1,
                         r.adversarial.lo, r.adversarial.hi, true));
  // E_u, the input error of the l1 layer in the plant-input tightening of RMPC-l1.
  if (d.rmpc_l1.E_u && d.rmpc_l1.plant_input) {
    const Polytope& E = *d.rmpc_l1.E_u;
    auto one = [](double v) { return Eigen::VectorXd::Constant(1, v); };
    auto e_in = [&](const std::string& name, const InputErrorRange& e, bool finding_only) {
      if (e.hi >= e.lo) out.push_back(box_in(name, E, one(e.lo), one(e.hi), finding_only));
    };
    e_in(std::string("E_u (") + (d.problem.E_u_given ? "given" : "the experiment") +
             ") contains the (M21b) experiment's input errors u_a - k_g r",
         r.experiment.e_u, false);
    if (r.has_random)
      e_in(fmt::format("E_u contains the random estimate's input errors ({} runs)", r.random.runs), r.random.e_u, true);
    if (r.has_adversarial)
      e_in("E_u contains the adversarial search's input errors (" + r.adversarial.method + ")", r.adversarial.e_u, true);
  }
  return out;
}

CheckLine trajectory_check(control::ControllerKind kind, const sim::ClosedLoopRun& run) {
  return {fmt::format("trajectory {} from trajectory_x0: its certificates (docs/method.md §6)", control::name(kind)),
          run.all_certificates_hold(), false,
          fmt::format("{}, final error {:.4g}", run.feasible ? "feasible" : "infeasible", run.final_error)};
}

}  // namespace tubecert::eval
