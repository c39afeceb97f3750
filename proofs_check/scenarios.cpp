// Scenario sets of the proof checker; see proofs_check/scenarios.h.
#include "proofs_check/scenarios.h"

#include <cmath>

#include <fmt/format.h>
#include <random>
#include <sstream>
#include <stdexcept>

#include "tubecert/geometry/polytope.h"
#include "tubecert/problem.h"

namespace tubecert::proofs {

namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;

// Rejection attempts per random initial state before falling back to a random convex
// combination of the vertices (only reached for very thin X).
constexpr int kRejectionAttempts = 10000;

std::string number(double v) {
  std::ostringstream os;
  os << v;
  return os.str();
}

struct ParameterPoint {
  std::string label;
  VectorXd theta;
  double xi;
};

}  // namespace

void ScenarioOptions::validate() const {
  if (steps < 1) throw std::invalid_argument("ScenarioOptions: steps must be at least 1");
  if (random_parameters < 0 || random_initial_states < 0 || random_references < 0)
    throw std::invalid_argument("ScenarioOptions: counts must be non-negative");
  if (max_hold < 1) throw std::invalid_argument("ScenarioOptions: max_hold must be at least 1");
  for (const auto& p : policies)
    if (!p.policy) throw std::invalid_argument("ScenarioOptions: policy '" + p.name + "' is empty");
}

std::string Scenario::label() const {
  return "theta/xi " + parameters_label + ", x0 " + x0_label + ", r " + reference_label;
}

std::vector<Scenario> make_scenarios(const Problem& p, const ScenarioOptions& opt) {
  opt.validate();
  const int n = static_cast<int>(p.n());
  std::mt19937_64 rng(opt.seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);

  // The scenarios are every (parameters, x0, reference) triple, each with its own copy of the
  // reference: count them before anything is drawn, so that an absurd count is refused at once
  // instead of filling memory.
  const MatrixXd V = Polytope::from_halfspaces(p.X.A, p.X.b).vertices_double();  // one vertex per row
  {
    const double params = (opt.vertex_parameters ? std::ldexp(1.0, n + 1) : 0.0) + opt.random_parameters;
    const double starts = (opt.vertex_initial_states ? static_cast<double>(V.rows()) : 0.0) + opt.random_initial_states;
    const double refs = (opt.step_references ? 2.0 : 0.0) + (opt.zero_reference ? 1.0 : 0.0) + opt.random_references +
                        static_cast<double>(opt.policies.size());
    const double total = params * starts * refs, stored = total * (opt.steps + 1.0);
    if (total > kMaxScenarios || stored > kMaxStoredSteps)
      throw InputError("", "--random-parameters, --random-x0, --random-references",
                       fmt::format("at most {} scenarios and {} stored reference steps in all (scenarios = parameter "
                                   "points × initial states × references, each reference of --steps + 1 values)",
                                   kMaxScenarios, kMaxStoredSteps),
                       fmt::format("{:.0f} × {:.0f} × {:.0f} = {:.4g} scenarios, {:.4g} stored steps", params,
                                   starts, refs, total, stored));
  }

  // Θ×Ξ as a box of n+1 intervals.
  VectorXd lo(n + 1), hi(n + 1);
  for (int i = 0; i < n; ++i) {
    lo(i) = to_double(p.theta_lo(i));
    hi(i) = to_double(p.theta_hi(i));
  }
  lo(n) = to_double(p.Xi.lo);
  hi(n) = to_double(p.Xi.hi);

  std::vector<ParameterPoint> params;
  if (opt.vertex_parameters) {
    const long count = 1L << (n + 1);
    for (long m = 0; m < count; ++m) {
      VectorXd rho(n + 1);
      for (int i = 0; i <= n; ++i) rho(i) = (m >> i) & 1 ? hi(i) : lo(i);
      params.push_back({"vertex " + std::to_string(m), rho.head(n), rho(n)});
    }
  }
  for (int j = 0; j < opt.random_parameters; ++j) {
    VectorXd rho(n + 1);
    for (int i = 0; i <= n; ++i) rho(i) = lo(i) + (hi(i) - lo(i)) * unit(rng);
    params.push_back({"random " + std::to_string(j), rho.head(n), rho(n)});
  }

  // Initial states: vertices of X, then uniform points of X.
  const MatrixXd Xa = to_double(p.X.A);
  const VectorXd Xb = to_double(p.X.b);
  std::vector<std::pair<std::string, VectorXd>> x0s;
  if (opt.vertex_initial_states)
    for (Eigen::Index v = 0; v < V.rows(); ++v) x0s.emplace_back("vertex " + std::to_string(v), V.row(v).transpose());
  {
    const VectorXd box_lo = V.colwise().minCoeff().transpose(), box_hi = V.colwise().maxCoeff().transpose();
    for (int j = 0; j < opt.random_initial_states; ++j) {
      VectorXd x(n);
      bool found = false;
      for (int attempt = 0; attempt < kRejectionAttempts && !found; ++attempt) {
        for (int i = 0; i < n; ++i) x(i) = box_lo(i) + (box_hi(i) - box_lo(i)) * unit(rng);
        found = ((Xa * x - Xb).array() <= 0.0).all();
      }
      if (!found) {  // random convex combination of the vertices
        VectorXd w(V.rows());
        for (Eigen::Index v = 0; v < V.rows(); ++v) w(v) = -std::log(1.0 - unit(rng));
        x = V.transpose() * (w / w.sum());
      }
      x0s.emplace_back("random " + std::to_string(j), x);
    }
  }

  // References.
  struct Ref {
    std::string label;
    std::vector<double> r;
    ReferencePolicy policy;
  };
  const double vlo = to_double(p.V.lo), vhi = to_double(p.V.hi);
  const std::size_t len = static_cast<std::size_t>(opt.steps) + 1;
  std::vector<Ref> refs;
  if (opt.step_references) {
    refs.push_back({"step " + std::string(vhi >= 0 ? "+" : "") + number(vhi), std::vector<double>(len, vhi), {}});
    refs.push_back({"step " + std::string(vlo >= 0 ? "+" : "") + number(vlo), std::vector<double>(len, vlo), {}});
  }
  if (opt.zero_reference) refs.push_back({"zero", std::vector<double>(len, 0.0), {}});
  std::uniform_int_distribution<int> hold(1, opt.max_hold);
  for (int j = 0; j < opt.random_references; ++j) {
    std::vector<double> r;
    r.reserve(len);
    while (r.size() < len) {
      const double level = vlo + (vhi - vlo) * unit(rng);
      const int h = hold(rng);
      for (int t = 0; t < h && r.size() < len; ++t) r.push_back(level);
    }
    refs.push_back({"random " + std::to_string(j), std::move(r), {}});
  }
  for (const auto& pol : opt.policies) refs.push_back({"policy " + pol.name, {}, pol.policy});

  std::vector<Scenario> out;
  out.reserve(params.size() * x0s.size() * refs.size());
  for (const auto& pp : params)
    for (const auto& [xl, x0] : x0s)
      for (const auto& ref : refs) {
        Scenario s;
        s.id = static_cast<int>(out.size());
        s.parameters_label = pp.label;
        s.x0_label = xl;
        s.reference_label = ref.label;
        s.theta = pp.theta;
        s.xi = pp.xi;
        s.x0 = x0;
        s.r = ref.r;
        s.policy = ref.policy;
        out.push_back(std::move(s));
      }
  return out;
}

}  // namespace tubecert::proofs
