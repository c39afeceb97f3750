// The disturbance report (include/tubecert/io/disturbance_report.h).
#include "tubecert/io/disturbance_report.h"

#include <fmt/core.h>
#include <fmt/format.h>
#include <algorithm>
#include <cmath>

#include <nlohmann/json.hpp>
#include <sstream>

#include "io/json_envelope.h"
#include "io/json_util.h"
#include "io/report_values.h"
#include "io/text_escape.h"

namespace tubecert::io {
namespace {

using nlohmann::json;

std::string vec_text(const Eigen::VectorXd& v, int digits = 10) {
  std::string s = "[";
  for (Eigen::Index i = 0; i < v.size(); ++i) s += (i ? ", " : "") + fmt::format("{:.{}g}", v(i), digits);
  return s + "]";
}

std::string ref_text(const std::vector<double>& r) {
  bool constant = true;
  for (double x : r) constant = constant && x == r.front();
  if (!r.empty() && constant) return fmt::format("r(k) = {:.10g} for k = 0..{}", r.front(), r.size() - 1);
  std::string s = "r = [";
  for (std::size_t i = 0; i < r.size(); ++i) s += (i ? ", " : "") + fmt::format("{:.10g}", r[i]);
  return s + "]";
}

std::string q_text(const Rational& q) { return fmt::format("{} = {}", to_exact_string(q), to_decimal_string(q, 12)); }

json scenario_json(const eval::WorstCase& wc) {
  json j;
  j["x0"] = io::to_json_vector(wc.scenario.x0);
  j["theta"] = io::to_json_vector(wc.scenario.theta);
  j["xi"] = wc.scenario.xi;
  j["r"] = wc.scenario.r;
  j["step"] = wc.step;
  j["component"] = wc.component;
  j["value"] = wc.value;
  j["w"] = io::to_json_vector(wc.w);
  return j;
}

json qvec_json(const QVector& v) {
  json a = json::array();
  for (Eigen::Index i = 0; i < v.size(); ++i) a.push_back(to_double(v(i)));
  return a;
}
json qvec_exact_json(const QVector& v) {
  json a = json::array();
  for (Eigen::Index i = 0; i < v.size(); ++i) a.push_back(to_exact_string(v(i)));
  return a;
}

json report_json_impl(const Problem& p, const eval::DisturbanceSetup& s, const eval::DisturbanceReport& rep) {
  json out;
  io::put_envelope(out, "disturbance", p);
  out["k_g"] = s.design.k_g;
  out["b_l1"] = io::to_json_vector(s.design.b_l1);
  out["reference_interval"] = {s.r_lo, s.r_hi};
  json W;
  W["method"] = "bounding box of {b(theta'x + xi)} over the vertices of Theta, X, Xi (M21a), exact";
  W["halfwidth"] = qvec_json(rep.W.halfwidth);
  W["inf"] = to_double(rep.W.inf);
  W["lo"] = qvec_json(rep.W.lo);
  W["hi"] = qvec_json(rep.W.hi);
  W["exact"] = {{"halfwidth", qvec_exact_json(rep.W.halfwidth)},
                {"inf", to_exact_string(rep.W.inf)},
                {"lo", qvec_exact_json(rep.W.lo)},
                {"hi", qvec_exact_json(rep.W.hi)},
                {"q_min", to_exact_string(rep.W.q_min)},
                {"q_max", to_exact_string(rep.W.q_max)}};
  W["argmax"] = {{"x", qvec_json(rep.W.x_at_q_max)}, {"theta", qvec_json(rep.W.theta_at_q_max)}};
  out["W"] = W;

  const eval::ExperimentResult& ex = rep.experiment;
  json E;
  E["method"] = "experiment (M21b)";
  E["guarantee"] = "none: the largest error seen in the vertex/step runs";
  E["inf"] = ex.inf;
  E["per_component"] = io::to_json_vector(ex.per_component);
  E["lo"] = io::to_json_vector(ex.lo);
  E["hi"] = io::to_json_vector(ex.hi);
  E["runs"] = ex.runs;
  E["steps"] = ex.steps;
  E["r_max"] = ex.r_max;
  E["argmax"] = scenario_json(ex.argmax);
  json apc = json::array();
  for (const auto& wc : ex.argmax_per_component) apc.push_back(scenario_json(wc));
  E["argmax_per_component"] = apc;
  E["seconds"] = rep.seconds_experiment;
  out["W_l1"] = E;
  // The input error e_u(k) = u_a(k) − k_g r(k) of the same runs (E_u of RMPC-l1's plant-input tightening).
  auto e_u_json = [](const eval::InputErrorRange& e) {
    json j;
    if (!(e.hi >= e.lo)) return json(nullptr);
    j["lo"] = e.lo;
    j["hi"] = e.hi;
    j["max_abs"] = e.max_abs();
    j["at_lo"] = scenario_json(e.at_lo);
    j["at_hi"] = scenario_json(e.at_hi);
    return j;
  };
  json EU;
  EU["definition"] = "e_u(k) = u_a(k) - k_g r(k); the experiment's E_u = [-max_abs, max_abs] (an estimate, not a bound)";
  EU["experiment"] = e_u_json(ex.e_u);
  EU["random"] = rep.has_random ? e_u_json(rep.random.e_u) : json(nullptr);
  if (rep.has_random) EU["random_runs_outside_experiment"] = rep.random.runs_outside_E_u;
  EU["adversarial"] = rep.has_adversarial ? e_u_json(rep.adversarial.e_u) : json(nullptr);
  out["E_u"] = EU;

  if (rep.has_random) {
    const eval::RandomResult& rr = rep.random;
    json R;
    R["runs"] = rr.runs;
    R["steps"] = rr.steps;
    R["seed"] = rr.seed;
    R["max_inf"] = rr.max_inf;
    R["per_component"] = io::to_json_vector(rr.per_component);
    R["lo"] = io::to_json_vector(rr.lo);
    R["hi"] = io::to_json_vector(rr.hi);
    R["epsilon"] = rr.epsilon;
    R["beta"] = rr.beta;
    R["statement"] = fmt::format(
        "with confidence 1 - beta, a fresh run drawn from the same distribution has max_k ||w(k)||_inf > "
        "max_inf with probability at most epsilon = 1 - beta^(1/runs)");
    R["argmax"] = scenario_json(rr.argmax);
    R["argmax"]["run_index"] = rr.argmax_index;
    R["argmax"]["seed"] = rr.seed;
    R["runs_outside_experiment_hypercube"] = rr.runs_outside_hypercube;
    R["runs_outside_experiment_box"] = rr.runs_outside_box;
    R["outside_experiment"] = rep.random_outside_experiment();
    R["x0_acceptance"] = rr.x0_acceptance;
    R["seconds"] = rep.seconds_random;
    out["random"] = R;
  } else {
    out["random"] = nullptr;
  }

  if (rep.has_adversarial) {
    const eval::AdversarialResult& ar = rep.adversarial;
    json A;
    A["method"] = ar.method;
    A["max_inf"] = ar.max_inf;
    A["inputs"] = scenario_json(ar.worst);
    A["per_component"] = io::to_json_vector(ar.per_component);
    A["lo"] = io::to_json_vector(ar.lo);
    A["hi"] = io::to_json_vector(ar.hi);
    A["max_inf_per_step"] = io::to_json_vector(ar.max_inf_per_step);
    A["targets"] = ar.targets;
    A["local_searches"] = ar.local_searches;
    A["evaluations"] = ar.evaluations;
    A["solver_converged"] = ar.solver_converged;
    A["solver_other"] = ar.solver_other;
    A["outside_experiment"] = rep.adversarial_outside_experiment();
    A["reported_value"] = "re-simulation in double of the reported inputs";
    A["seconds"] = rep.seconds_adversarial;
    out["adversarial"] = A;
  } else {
    out["adversarial"] = nullptr;
  }
  return out;
}

void print_worst(std::ostream& os, const eval::WorstCase& wc, const std::string& indent) {
  os << indent << "x0 = " << vec_text(wc.scenario.x0) << ", theta = " << vec_text(wc.scenario.theta)
     << ", xi = " << fmt::format("{:.10g}", wc.scenario.xi) << "\n";
  os << indent << ref_text(wc.scenario.r) << "\n";
  os << indent << fmt::format("at step k = {}, component {}: w(k) = {}", wc.step, wc.component + 1, vec_text(wc.w))
     << "\n";
}

std::string report_text_impl(const Problem& p, const eval::DisturbanceSetup& s, const eval::DisturbanceReport& rep) {
  std::ostringstream os;
  const Eigen::Index n = s.n();
  os << "tubecert disturbance: " << text_escape(p.name)
     << (p.source_file.empty() ? "" : " (" + text_escape(p.source_file) + ")") << "\n";
  os << fmt::format("k_g = {:.12g}, b_l1 = {}, references in [{:.10g}, {:.10g}] (V)\n\n", s.design.k_g,
                    vec_text(s.design.b_l1), s.r_lo, s.r_hi);

  os << "W (M21a): bounding box of {b(theta'x + xi) : theta in Theta, x in X, xi in Xi}, exact\n";
  os << "  theta'x + xi ranges over [" << q_text(rep.W.q_min) << ", " << q_text(rep.W.q_max) << "]\n";
  for (Eigen::Index i = 0; i < n; ++i)
    os << fmt::format("  w{}: [{}, {}]   halfwidth {}\n", i + 1, to_decimal_string(rep.W.lo(i), 12),
                      to_decimal_string(rep.W.hi(i), 12), q_text(rep.W.halfwidth(i)));
  os << "  ||w||_inf <= " << q_text(rep.W.inf) << "\n\n";

  const eval::ExperimentResult& ex = rep.experiment;
  os << fmt::format(
      "W_l1 by the experiment (M21b): {} runs x {} steps (every vertex of X, r = +/-{:.10g} held from k = 0, "
      "every vertex of Theta x Xi)\n",
      ex.runs, ex.steps, ex.r_max);
  if (ex.r_max > std::max(std::abs(s.r_lo), std::abs(s.r_hi)))
    os << fmt::format("  note: r_max = {:.10g} exceeds the bound of V = [{:.10g}, {:.10g}]: the experiment steps outside V, "
                      "where the outer signal r = v never goes\n",
                      ex.r_max, s.r_lo, s.r_hi);
  os << fmt::format("  hypercube: ||w||_inf <= {:.12g}\n", ex.inf);
  os << "  per-component box: ";
  for (Eigen::Index i = 0; i < n; ++i) os << fmt::format("{}|w{}| <= {:.12g}", i ? ", " : "", i + 1, ex.per_component(i));
  os << "\n  attained by:\n";
  print_worst(os, ex.argmax, "    ");
  os << "  (an experiment, not a guarantee: other references, parameters or initial states may do worse)\n\n";

  if (rep.has_random) {
    const eval::RandomResult& rr = rep.random;
    os << fmt::format(
        "Random estimate: {} runs x {} steps (seed {}), theta, xi uniform in Theta x Xi, x0 uniform in X, "
        "piecewise-constant references in [{:.10g}, {:.10g}]\n",
        rr.runs, rr.steps, rr.seed, s.r_lo, s.r_hi);
    os << fmt::format("  max ||w(k)||_inf = {:.12g}; per component ", rr.max_inf);
    for (Eigen::Index i = 0; i < n; ++i) os << fmt::format("{}{:.12g}", i ? ", " : "", rr.per_component(i));
    os << fmt::format("\n  attained by run {} (replay: seed {}, index {}):\n", rr.argmax_index, rr.seed, rr.argmax_index);
    print_worst(os, rr.argmax, "    ");
    os << fmt::format(
        "  scenario statement: M = {} i.i.d. runs, beta = {:.3g}, epsilon = 1 - beta^(1/M) = {:.6g}: with "
        "confidence {:.6g}, a fresh run of this distribution exceeds {:.12g} with probability <= {:.6g}\n",
        rr.runs, rr.beta, rr.epsilon, 1 - rr.beta, rr.max_inf, rr.epsilon);
    os << fmt::format(
        "  runs with an error outside the experiment's hypercube: {} of {}; outside its per-component box: {} of {}\n\n",
        rr.runs_outside_hypercube, rr.runs, rr.runs_outside_box, rr.runs);
  }

  if (rep.has_adversarial) {
    const eval::AdversarialResult& ar = rep.adversarial;
    os << fmt::format(
        "Adversarial search ({}): maximise +/-w_i(k) and +/-e_u(k) (the input error u_a - k_g r) over theta, xi, x0 "
        "and r(0..k) for every i and k < {} ({} targets, {} local searches, {} simulations{})\n",
        ar.method, ar.max_inf_per_step.size(), ar.targets, ar.local_searches, ar.evaluations,
        ar.method == "ipopt"
            ? fmt::format("; Ipopt converged {}, stopped otherwise {}; gradients by central differences",
                          ar.solver_converged, ar.solver_other)
        : ar.method == "projected-lbfgs"
            ? fmt::format("; projected L-BFGS converged {}, stopped otherwise {} (iteration limit or no ascent step "
                          "at a kink); exact gradients; {} threads",
                          ar.solver_converged, ar.solver_other, ar.threads)
            : std::string("; derivative-free compass search"));
    os << fmt::format("  max ||w(k)||_inf = {:.12g} (re-simulated in double from the inputs below); per component ",
                      ar.max_inf);
    for (Eigen::Index i = 0; i < n; ++i) os << fmt::format("{}{:.12g}", i ? ", " : "", ar.per_component(i));
    os << "\n  largest ||w(k)||_inf found per step k = 0, 1, ...: ";
    for (Eigen::Index k = 0; k < ar.max_inf_per_step.size(); ++k)
      os << fmt::format("{}{:.4g}", k ? " " : "", ar.max_inf_per_step(k));
    os << "\n  inputs:\n";
    print_worst(os, ar.worst, "    ");
    os << "\n";
  }

  // The input error of the l1 layer, E_u (docs/method.md "The plant input in the tube").
  auto range = [](const eval::InputErrorRange& e) {
    return e.hi >= e.lo ? fmt::format("[{:.12g}, {:.12g}]", e.lo, e.hi) : std::string("(no steps)");
  };
  os << "Input error e_u(k) = u_a(k) - k_g r(k) (E_u of RMPC-l1's plant-input tightening; estimates, not bounds):\n";
  os << fmt::format("  experiment {}: E_u = [-{:.12g}, {:.12g}]\n", range(ex.e_u), ex.e_u.max_abs(), ex.e_u.max_abs());
  if (rep.has_random)
    os << fmt::format("  random     {}{}\n", range(rep.random.e_u),
                      rep.random_outside_experiment_E_u()
                          ? fmt::format(": outside the experiment's E_u ({} of {} runs)", rep.random.runs_outside_E_u,
                                        rep.random.runs)
                          : std::string());
  if (rep.has_adversarial)
    os << fmt::format("  adversarial {}{}\n", range(rep.adversarial.e_u),
                      rep.adversarial_outside_experiment_E_u() ? ": outside the experiment's E_u" : "");
  if (rep.random_outside_experiment_E_u() || rep.adversarial_outside_experiment_E_u())
    os << "  (certify and reproduce report this as a finding when RMPC-l1's tube uses the experiment's E_u; give "
          "disturbance.E_u to cover it)\n";
  os << "\n";

  bool finding = false;
  if (rep.random_outside_experiment()) {
    finding = true;
    os << fmt::format(
        "FINDING: the random estimate found ||w||_inf = {:.12g} > {:.12g}, outside the experiment's W_l1 "
        "(run {} of seed {}); the experiment's box does not hold for that run.\n",
        rep.random.max_inf, ex.inf, rep.random.argmax_index, rep.random.seed);
  }
  if (rep.adversarial_outside_experiment()) {
    finding = true;
    os << fmt::format(
        "FINDING: the adversarial search found ||w||_inf = {:.12g} > {:.12g} (by {:.3g}, {:.1f}%), outside the "
        "experiment's W_l1; its inputs are printed above and re-simulate to that value.\n",
        rep.adversarial.max_inf, ex.inf, rep.adversarial.max_inf - ex.inf,
        100.0 * (rep.adversarial.max_inf - ex.inf) / ex.inf);
  }
  if (!finding && (rep.has_random || rep.has_adversarial))
    os << "No error outside the experiment's W_l1 was found by the estimates that ran (which proves nothing about "
          "inputs they did not try).\n";
  os << fmt::format("time: experiment {:.2f} s, random {:.2f} s, adversarial {:.2f} s\n", rep.seconds_experiment,
                    rep.seconds_random, rep.seconds_adversarial);
  return os.str();
}

}  // namespace

std::string disturbance_report_json(const Problem& p, const eval::DisturbanceSetup& setup,
                                    const eval::DisturbanceReport& report, int indent) {
  return dump_json(disturbance_report_value(p, setup, report), indent);
}

nlohmann::json disturbance_report_value(const Problem& p, const eval::DisturbanceSetup& setup,
                                        const eval::DisturbanceReport& report) {
  return report_json_impl(p, setup, report);
}

std::string disturbance_report_text(const Problem& p, const eval::DisturbanceSetup& setup,
                                    const eval::DisturbanceReport& report) {
  return report_text_impl(p, setup, report);
}

}  // namespace tubecert::io
