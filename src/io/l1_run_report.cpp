// The report of one ℓ1-loop run (include/tubecert/io/l1_run_report.h).
#include "tubecert/io/l1_run_report.h"

#include <fmt/core.h>
#include <fmt/format.h>

#include <nlohmann/json.hpp>
#include <sstream>

#include "io/json_envelope.h"
#include "io/json_util.h"
#include "io/text_escape.h"

namespace tubecert::io {
namespace {

using nlohmann::json;

// What both reports state about a run besides its trajectory.
struct RunSummary {
  double max_inf = 0;
  int max_step = 0, x_outside = 0, u_outside = 0;
  bool x0_in_X = false, theta_in = false;
};

RunSummary summarise(const Problem& p, const eval::DisturbanceSetup& s, const eval::Scenario& sc,
                     const sim::L1Run& run) {
  RunSummary r;
  const double u_lo = to_double(p.U.lo), u_hi = to_double(p.U.hi);
  for (int k = 0; k < run.steps(); ++k) {
    const double wi = run.w[k].lpNorm<Eigen::Infinity>();
    if (wi > r.max_inf) {
      r.max_inf = wi;
      r.max_step = k;
    }
    r.x_outside += !s.in_X(run.x[k + 1]);
    r.u_outside += !(run.u[k] >= u_lo && run.u[k] <= u_hi);
  }
  r.x0_in_X = s.in_X(sc.x0);
  r.theta_in = (sc.theta.array() >= s.theta_lo.array()).all() && (sc.theta.array() <= s.theta_hi.array()).all() &&
               sc.xi >= s.xi_lo && sc.xi <= s.xi_hi;
  return r;
}

}  // namespace

std::string l1_run_report_json(const Problem& p, const eval::DisturbanceSetup& s, const eval::Scenario& sc,
                               const sim::L1Run& run, int indent) {
  const RunSummary sum = summarise(p, s, sc, run);
  const double max_inf = sum.max_inf;
  const int max_step = sum.max_step, x_outside = sum.x_outside, u_outside = sum.u_outside;
  const bool x0_in_X = sum.x0_in_X, theta_in = sum.theta_in;
  json j;
  io::put_envelope(j, "simulate-l1", p);
  j["x0"] = io::to_json_vector(sc.x0);
  j["theta"] = io::to_json_vector(sc.theta);
  j["xi"] = sc.xi;
  j["steps"] = run.steps();
  j["finite"] = run.finite;
  j["k_g"] = s.design.k_g;
  j["b_l1"] = io::to_json_vector(s.design.b_l1);
  auto vlist = [](const std::vector<Eigen::VectorXd>& v) {
    json a2 = json::array();
    for (const auto& e : v) a2.push_back(io::to_json_vector(e));
    return a2;
  };
  j["x"] = vlist(run.x);
  j["r"] = run.r;
  j["u"] = run.u;
  j["u_a"] = run.u_a;
  j["eta_hat"] = run.eta_hat;
  j["rho_hat"] = vlist(run.rho_hat);
  j["x_hat"] = vlist(run.x_hat);
  j["x_id"] = vlist(run.x_id);
  j["w"] = vlist(run.w);
  j["max_inf"] = max_inf;
  j["max_inf_step"] = max_step;
  j["x0_in_X"] = x0_in_X;
  j["parameters_in_Theta_Xi"] = theta_in;
  j["steps_with_x_outside_X"] = x_outside;
  j["steps_with_u_outside_U"] = u_outside;
  return dump_json(j, indent);
}

std::string l1_run_report_text(const Problem& p, const eval::DisturbanceSetup& s, const eval::Scenario& sc,
                               const sim::L1Run& run) {
  const RunSummary sum = summarise(p, s, sc, run);
  const double max_inf = sum.max_inf;
  const int max_step = sum.max_step, x_outside = sum.x_outside, u_outside = sum.u_outside;
  const bool x0_in_X = sum.x0_in_X, theta_in = sum.theta_in;
  const Eigen::Index n = p.n();
  std::ostringstream os;
  os << fmt::format("tubecert simulate-l1: {} — x0 = [", text_escape(p.name));
  for (Eigen::Index i = 0; i < n; ++i) os << (i ? ", " : "") << fmt::format("{:.6g}", sc.x0(i));
  os << "], theta = [";
  for (Eigen::Index i = 0; i < n; ++i) os << (i ? ", " : "") << fmt::format("{:.6g}", sc.theta(i));
  os << fmt::format("], xi = {:.6g}, {} steps\n", sc.xi, run.steps());
  if (!x0_in_X) os << "note: x0 is outside X\n";
  if (!theta_in) os << "note: (theta, xi) is outside Theta x Xi (the estimator still projects onto Theta x Xi)\n";
  os << fmt::format("{:>3}", "k");
  for (Eigen::Index i = 0; i < n; ++i) os << fmt::format(" {:>11}", fmt::format("x{}", i + 1));
  os << fmt::format(" {:>9} {:>11} {:>11}", "r", "u", "u_a");
  for (Eigen::Index i = 0; i < n; ++i) os << fmt::format(" {:>10}", fmt::format("theta^{}", i + 1));
  os << fmt::format(" {:>10}", "xi^");
  for (Eigen::Index i = 0; i < n; ++i) os << fmt::format(" {:>11}", fmt::format("w{}", i + 1));
  os << "\n";
  for (int k = 0; k < run.steps(); ++k) {
    os << fmt::format("{:>3}", k);
    for (Eigen::Index i = 0; i < n; ++i) os << fmt::format(" {:>11.6f}", run.x[k](i));
    os << fmt::format(" {:>9.4g} {:>11.6f} {:>11.6f}", run.r[k], run.u[k], run.u_a[k]);
    for (Eigen::Index i = 0; i <= n; ++i) os << fmt::format(" {:>10.6f}", run.rho_hat[k](i));
    for (Eigen::Index i = 0; i < n; ++i) os << fmt::format(" {:>11.3e}", run.w[k](i));
    os << "\n";
  }
  os << fmt::format("{:>3}", run.steps());
  for (Eigen::Index i = 0; i < n; ++i) os << fmt::format(" {:>11.6f}", run.x.back()(i));
  os << "\n";
  os << fmt::format("max ||w(k)||_inf = {:.12g} at k = {}; steps with x(k+1) outside X: {}; with u(k) outside U: {}\n",
                    max_inf, max_step, x_outside, u_outside);
  if (!run.finite) os << "the run produced a non-finite value and stopped\n";
  return os.str();
}

}  // namespace tubecert::io
