// tubecert simulate-l1 FILE --x0 a,b --r 5: one run of the ℓ1 adaptive loop alone (plant (M1)
// under the ℓ1 controller (M3, M5, M6)), per step x, u, ρ̂ and the model error w (M21b).
#include <fmt/core.h>
#include <fmt/format.h>

#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "cli/command.h"
#include "io/json_util.h"
#include "tubecert/eval/disturbance.h"
#include "tubecert/io/problem_file.h"

namespace tubecert::cli {
namespace {

using nlohmann::json;

struct SimArgs {
  std::string file;
  std::vector<double> x0, r, theta;
  double xi = 0;
  bool xi_set = false;
  int steps = 0;
};

Eigen::VectorXd to_vec(const std::vector<double>& v) {
  Eigen::VectorXd e(static_cast<Eigen::Index>(v.size()));
  for (std::size_t i = 0; i < v.size(); ++i) e(static_cast<Eigen::Index>(i)) = v[i];
  return e;
}

std::string list_text(Eigen::Index n) { return fmt::format("{} comma-separated numbers", n); }

std::function<int(const GlobalOptions&)> setup_simulate_l1(CLI::App& app) {
  auto a = std::make_shared<SimArgs>();
  CLI::App* sub = app.add_subcommand(
      "simulate-l1",
      "One run of the l1 adaptive loop alone: per step x, u, rho_hat and the one-step model error "
      "w(k) = x(k+1) - (A_m x(k) + b_l1 r(k))");
  sub->add_option("file", a->file, "Problem file (YAML)")->required();
  sub->add_option("--x0", a->x0, "Initial state, comma-separated (default: evaluation.trajectory_x0)")
      ->delimiter(',')
      ->allow_extra_args(false);
  sub->add_option("--r", a->r,
                  "Reference r(k): one value held for all k, or a comma-separated sequence whose last value "
                  "is held (default 0)")
      ->delimiter(',')
      ->allow_extra_args(false);
  sub->add_option("--steps", a->steps, "Number of steps (default: the problem's N)")->check(CLI::PositiveNumber);
  sub->add_option("--theta", a->theta, "True theta, comma-separated (default: uncertainty.theta_true)")
      ->delimiter(',')
      ->allow_extra_args(false);
  sub->add_option("--xi", a->xi, "True xi (default: uncertainty.xi_true)")
      ->each([a](const std::string&) { a->xi_set = true; });
  return [a](const GlobalOptions& g) {
    const Problem p = io::load_problem(a->file);
    const eval::DisturbanceSetup s = eval::DisturbanceSetup::from_problem(p);
    const Eigen::Index n = p.n();
    eval::Scenario sc;
    if (!a->x0.empty()) {
      if (static_cast<Eigen::Index>(a->x0.size()) != n)
        throw InputError("", "--x0", list_text(n), std::to_string(a->x0.size()) + " numbers");
      sc.x0 = to_vec(a->x0);
    } else if (p.trajectory_x0) {
      sc.x0 = to_double(*p.trajectory_x0);
    } else {
      throw InputError(p.source_file, "--x0", "an initial state (the problem has no evaluation.trajectory_x0)",
                       "none");
    }
    if (!a->theta.empty()) {
      if (static_cast<Eigen::Index>(a->theta.size()) != n)
        throw InputError("", "--theta", list_text(n), std::to_string(a->theta.size()) + " numbers");
      sc.theta = to_vec(a->theta);
    } else {
      sc.theta = to_double(p.theta_true);
    }
    sc.xi = a->xi_set ? a->xi : to_double(p.xi_true);
    const int steps = a->steps > 0 ? a->steps : p.N;
    const std::vector<double> given = a->r.empty() ? std::vector<double>{0.0} : a->r;
    for (int k = 0; k < steps; ++k) sc.r.push_back(given[std::min<std::size_t>(k, given.size() - 1)]);

    const sim::L1Run run = eval::simulate_scenario(s, sc);
    const double u_lo = to_double(p.U.lo), u_hi = to_double(p.U.hi);
    double max_inf = 0;
    int max_step = 0, x_outside = 0, u_outside = 0;
    for (int k = 0; k < run.steps(); ++k) {
      const double wi = run.w[k].lpNorm<Eigen::Infinity>();
      if (wi > max_inf) {
        max_inf = wi;
        max_step = k;
      }
      x_outside += !s.in_X(run.x[k + 1]);
      u_outside += !(run.u[k] >= u_lo && run.u[k] <= u_hi);
    }
    const bool x0_in_X = s.in_X(sc.x0);
    const bool theta_in = (sc.theta.array() >= s.theta_lo.array()).all() &&
                          (sc.theta.array() <= s.theta_hi.array()).all() && sc.xi >= s.xi_lo && sc.xi <= s.xi_hi;

    if (g.json) {
      json j;
      j["problem"] = p.name;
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
      std::cout << j.dump(2) << "\n";
      return kOk;
    }
    std::ostringstream os;
    os << fmt::format("tubecert simulate-l1: {} — x0 = [", p.name);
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
    std::cout << os.str();
    return kOk;
  };
}

}  // namespace
TUBECERT_REGISTER_COMMAND("simulate-l1", setup_simulate_l1);
}  // namespace tubecert::cli
