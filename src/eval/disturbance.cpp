// W (M21a), the experiment (M21b), the randomised estimate, and the composition of all four
// estimators. The adversarial search is in disturbance_adversarial.cpp (the one Ipopt unit).
#include "tubecert/eval/disturbance.h"

#include <chrono>
#include <cmath>
#include <stdexcept>
#include <string>

#include "eval/disturbance_internal.h"
#include "tubecert/geometry/polytope.h"
#include "tubecert/limits.h"

namespace tubecert::eval {

namespace {

// The vertices of X, exactly: corners directly for a box, otherwise vertex enumeration.
QMatrix exact_vertices_of_X(const Problem& p) {
  const Eigen::Index n = p.n();
  if (p.X.box_lo && p.X.box_hi) {
    const QVector& lo = *p.X.box_lo;
    const QVector& hi = *p.X.box_hi;
    const Eigen::Index count = Eigen::Index(1) << n;
    QMatrix V(count, n);
    for (Eigen::Index m = 0; m < count; ++m)
      for (Eigen::Index j = 0; j < n; ++j) V(m, j) = ((m >> j) & 1) ? hi(j) : lo(j);
    return V;
  }
  return Polytope::from_halfspaces(p.X.A, p.X.b).vertices();
}

// The values an interval contributes as "vertices": both ends, or one when lo = hi.
std::vector<double> interval_vertices(double lo, double hi) {
  if (lo == hi) return {lo};
  return {lo, hi};
}

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

// ---- setup -----------------------------------------------------------------------------------

DisturbanceSetup DisturbanceSetup::from_problem(const Problem& p) {
  DisturbanceSetup s;
  const Eigen::Index n = p.n();
  s.design = adaptive::L1Design::from_problem(p);
  s.A = to_double(p.A);
  s.X_vertices = to_double(exact_vertices_of_X(p));
  s.X_A = to_double(p.X.A);
  s.X_b = to_double(p.X.b);
  s.X_is_box = p.X.box_lo.has_value() && p.X.box_hi.has_value();
  if (s.X_vertices.rows() == 0) throw InputError(p.source_file, "constraints.X", "a non-empty set", "an empty set");
  s.X_lo = s.X_vertices.colwise().minCoeff().transpose();
  s.X_hi = s.X_vertices.colwise().maxCoeff().transpose();
  s.theta_lo = to_double(p.theta_lo);
  s.theta_hi = to_double(p.theta_hi);
  s.xi_lo = to_double(p.Xi.lo);
  s.xi_hi = to_double(p.Xi.hi);
  const bool V_set = !(p.V.lo == 0 && p.V.hi == 0);
  s.r_max = to_double(p.r_max != 0 ? p.r_max : (V_set ? p.V : p.U).max_abs());
  s.r_lo = to_double(V_set ? p.V.lo : p.U.lo);
  s.r_hi = to_double(V_set ? p.V.hi : p.U.hi);
  s.steps = p.N;
  if (s.theta_lo.size() != n || s.theta_hi.size() != n)
    throw std::invalid_argument("DisturbanceSetup: Θ must have n components");
  return s;
}

bool DisturbanceSetup::in_X(const Eigen::VectorXd& x) const {
  const Eigen::VectorXd Ax = X_A * x;
  for (Eigen::Index i = 0; i < Ax.size(); ++i)
    if (!(Ax(i) <= X_b(i))) return false;
  return true;
}

sim::L1Run simulate_scenario(const DisturbanceSetup& setup, const Scenario& s) {
  const sim::Plant plant(setup.A, setup.design.b, s.theta, s.xi);
  return sim::simulate_l1_loop(setup.design, plant, s.x0, s.r);
}

// ---- helpers ---------------------------------------------------------------------------------

namespace detail {

Scenario draw_scenario(const DisturbanceSetup& setup, SplitMix64& rng, int steps,
                       double switch_probability, int max_rejections, long* proposed, long* accepted) {
  const Eigen::Index n = setup.n();
  Scenario s;
  s.theta.resize(n);
  for (Eigen::Index j = 0; j < n; ++j) s.theta(j) = rng.uniform(setup.theta_lo(j), setup.theta_hi(j));
  s.xi = rng.uniform(setup.xi_lo, setup.xi_hi);
  s.x0.resize(n);
  for (int attempt = 0;; ++attempt) {
    if (attempt >= max_rejections)
      throw std::runtime_error("random scenario: " + std::to_string(max_rejections) +
                               " consecutive x0 proposals fell outside X (X fills too little of its "
                               "bounding box for rejection sampling)");
    for (Eigen::Index j = 0; j < n; ++j) s.x0(j) = rng.uniform(setup.X_lo(j), setup.X_hi(j));
    if (proposed) ++*proposed;
    if (setup.X_is_box || setup.in_X(s.x0)) break;
  }
  if (accepted) ++*accepted;
  s.r.resize(steps);
  double level = rng.uniform(setup.r_lo, setup.r_hi);
  for (int k = 0; k < steps; ++k) {
    if (k > 0 && rng.uniform01() < switch_probability) level = rng.uniform(setup.r_lo, setup.r_hi);
    s.r[k] = level;
  }
  return s;
}

ErrorStats::ErrorStats(Eigen::Index n)
    : max_abs(Eigen::VectorXd::Constant(n, -1.0)),
      lo(Eigen::VectorXd::Constant(n, std::numeric_limits<double>::infinity())),
      hi(Eigen::VectorXd::Constant(n, -std::numeric_limits<double>::infinity())),
      argmax_per_component(n) {}

bool ErrorStats::add(const sim::L1Run& run, const Scenario& s) {
  if (!run.finite) throw std::runtime_error("disturbance estimate: the l1-loop simulation produced a non-finite value");
  bool raised = false;
  for (int k = 0; k < static_cast<int>(run.w.size()); ++k) {
    const Eigen::VectorXd& w = run.w[k];
    for (Eigen::Index i = 0; i < w.size(); ++i) {
      const double a = std::abs(w(i));
      lo(i) = std::min(lo(i), w(i));
      hi(i) = std::max(hi(i), w(i));
      if (a > max_abs(i)) {
        max_abs(i) = a;
        argmax_per_component[i] = WorstCase{s, k, static_cast<int>(i), w(i), w};
      }
      if (a > max_inf) {
        max_inf = a;
        argmax = WorstCase{s, k, static_cast<int>(i), w(i), w};
        raised = true;
      }
    }
  }
  return raised;
}

}  // namespace detail

double input_error(const sim::L1Run& run, std::size_t k, double k_g) { return run.u_a[k] - k_g * run.r[k]; }

double InputErrorRange::max_abs() const {
  if (!(hi >= lo)) return 0;
  return std::max(std::abs(lo), std::abs(hi));
}

bool InputErrorRange::add(const sim::L1Run& run, const Scenario& s, double k_g) {
  bool widened = false;
  const std::size_t steps = std::min(run.u_a.size(), run.r.size());
  for (std::size_t k = 0; k < steps; ++k) {
    const double e = input_error(run, k, k_g);
    const Eigen::VectorXd w = k < run.w.size() ? run.w[k] : Eigen::VectorXd();
    if (e < lo) {
      lo = e;
      at_lo = WorstCase{s, static_cast<int>(k), -1, e, w};
      widened = true;
    }
    if (e > hi) {
      hi = e;
      at_hi = WorstCase{s, static_cast<int>(k), -1, e, w};
      widened = true;
    }
  }
  return widened;
}

namespace detail {

WorstCase worst_of_run(const sim::L1Run& run, const Scenario& s) {
  ErrorStats st(s.x0.size());
  st.add(run, s);
  return st.argmax;
}

}  // namespace detail

// ---- W (M21a) ----------------------------------------------------------------------------------

WBox compute_W(const Problem& p) {
  const Eigen::Index n = p.n();
  const QMatrix V = exact_vertices_of_X(p);
  if (V.rows() == 0) throw InputError(p.source_file, "constraints.X", "a non-empty set", "an empty set");
  WBox W;
  bool first = true;
  // q = θᵀx + ξ: for a fixed x the extremes over the box Θ are Σ_j max/min(θ_lo,j x_j, θ_hi,j x_j),
  // and the extremes over x of these convex/concave functions are at vertices of X.
  for (Eigen::Index v = 0; v < V.rows(); ++v) {
    Rational qmax = p.Xi.hi, qmin = p.Xi.lo;
    QVector tmax(n), tmin(n);
    for (Eigen::Index j = 0; j < n; ++j) {
      const Rational a = p.theta_lo(j) * V(v, j), b = p.theta_hi(j) * V(v, j);
      if (a >= b) {
        qmax += a; tmax(j) = p.theta_lo(j);
        qmin += b; tmin(j) = p.theta_hi(j);
      } else {
        qmax += b; tmax(j) = p.theta_hi(j);
        qmin += a; tmin(j) = p.theta_lo(j);
      }
    }
    if (first || qmax > W.q_max) {
      W.q_max = qmax;
      W.x_at_q_max = V.row(v).transpose();
      W.theta_at_q_max = tmax;
    }
    if (first || qmin < W.q_min) {
      W.q_min = qmin;
      W.x_at_q_min = V.row(v).transpose();
      W.theta_at_q_min = tmin;
    }
    first = false;
  }
  W.lo.resize(n);
  W.hi.resize(n);
  W.halfwidth.resize(n);
  W.inf = 0;
  for (Eigen::Index i = 0; i < n; ++i) {
    const Rational a = p.b(i) * W.q_min, b = p.b(i) * W.q_max;
    W.lo(i) = a < b ? a : b;
    W.hi(i) = a < b ? b : a;
    const Rational al = abs(W.lo(i)), ah = abs(W.hi(i));
    W.halfwidth(i) = al > ah ? al : ah;
    if (W.halfwidth(i) > W.inf) W.inf = W.halfwidth(i);
  }
  return W;
}

// ---- the experiment (M21b) -----------------------------------------------------------------------

ExperimentResult run_experiment(const DisturbanceSetup& setup, const ExperimentOptions& opt) {
  if (opt.steps < 0) throw std::invalid_argument("ExperimentOptions.steps must be >= 0");
  if (opt.r_max < 0 || !std::isfinite(opt.r_max))
    throw std::invalid_argument("ExperimentOptions.r_max must be finite and >= 0");
  const Eigen::Index n = setup.n();
  ExperimentResult res;
  res.steps = opt.steps > 0 ? opt.steps : setup.steps;
  res.r_max = opt.r_max > 0 ? opt.r_max : setup.r_max;
  if (res.steps <= 0) throw std::invalid_argument("run_experiment: the number of steps must be positive");

  // Vertices of Θ×Ξ: every combination of interval ends.
  std::vector<std::vector<double>> ends(n + 1);
  for (Eigen::Index j = 0; j < n; ++j) ends[j] = interval_vertices(setup.theta_lo(j), setup.theta_hi(j));
  ends[n] = interval_vertices(setup.xi_lo, setup.xi_hi);
  std::vector<Eigen::VectorXd> rho_vertices;
  std::vector<std::size_t> idx(n + 1, 0);
  while (true) {
    Eigen::VectorXd rho(n + 1);
    for (Eigen::Index j = 0; j <= n; ++j) rho(j) = ends[j][idx[j]];
    rho_vertices.push_back(rho);
    Eigen::Index j = 0;
    while (j <= n && ++idx[j] == ends[j].size()) idx[j++] = 0;
    if (j > n) break;
  }

  detail::ErrorStats st(n);
  for (Eigen::Index v = 0; v < setup.X_vertices.rows(); ++v) {
    for (double sign : {+1.0, -1.0}) {
      for (const Eigen::VectorXd& rho : rho_vertices) {
        check_time_limit("the (M21b) experiment at run " + std::to_string(res.runs + 1) + " of " +
                         std::to_string(2 * setup.X_vertices.rows() * static_cast<Eigen::Index>(rho_vertices.size())),
                         "it runs 2 scenarios per vertex of X and of the box of (theta, xi): give disturbance.W_l1 and "
                         "disturbance.E_u in the problem file instead, or fewer uncertain parameters");
        Scenario s;
        s.x0 = setup.X_vertices.row(v).transpose();
        s.theta = rho.head(n);
        s.xi = rho(n);
        s.r.assign(res.steps, sign * res.r_max);
        const sim::L1Run run = simulate_scenario(setup, s);
        st.add(run, s);
        res.e_u.add(run, s, setup.design.k_g);
        ++res.runs;
      }
    }
  }
  res.inf = st.max_inf;
  res.per_component = st.max_abs;
  res.lo = st.lo;
  res.hi = st.hi;
  res.argmax = st.argmax;
  res.argmax_per_component = st.argmax_per_component;
  return res;
}

// ---- randomised estimate -----------------------------------------------------------------------

Scenario random_scenario(const DisturbanceSetup& setup, const RandomOptions& opt, int index) {
  auto rng = detail::SplitMix64::stream(opt.seed, static_cast<std::uint64_t>(index));
  const int steps = opt.steps > 0 ? opt.steps : setup.steps;
  return detail::draw_scenario(setup, rng, steps, opt.switch_probability, opt.max_rejections);
}

RandomResult run_random(const DisturbanceSetup& setup, const RandomOptions& opt,
                        const ExperimentResult* experiment) {
  if (opt.runs < 1) throw std::invalid_argument("RandomOptions.runs must be >= 1");
  if (!(opt.beta > 0 && opt.beta < 1)) throw std::invalid_argument("RandomOptions.beta must be in (0, 1)");
  if (!(opt.switch_probability >= 0 && opt.switch_probability <= 1))
    throw std::invalid_argument("RandomOptions.switch_probability must be in [0, 1]");
  if (opt.steps < 0) throw std::invalid_argument("RandomOptions.steps must be >= 0");
  if (opt.max_rejections < 1) throw std::invalid_argument("RandomOptions.max_rejections must be >= 1");
  const Eigen::Index n = setup.n();
  RandomResult res;
  res.runs = opt.runs;
  res.steps = opt.steps > 0 ? opt.steps : setup.steps;
  res.seed = opt.seed;
  res.beta = opt.beta;
  // (1 − ε)^M = β  ⇔  ε = 1 − β^{1/M}; expm1/log keep it accurate for large M.
  res.epsilon = -std::expm1(std::log(opt.beta) / static_cast<double>(opt.runs));
  if (experiment) res.runs_outside_hypercube = res.runs_outside_box = res.runs_outside_E_u = 0;
  detail::ErrorStats st(n);
  long proposed = 0, accepted = 0;
  for (int i = 0; i < opt.runs; ++i) {
    if (time_limit_reached())
      check_time_limit("the randomised estimate of W_l1 at run " + std::to_string(i) + " of " + std::to_string(opt.runs),
                       "fewer --runs or --steps, or --no-random");
    auto rng = detail::SplitMix64::stream(opt.seed, static_cast<std::uint64_t>(i));
    const Scenario s = detail::draw_scenario(setup, rng, res.steps, opt.switch_probability,
                                             opt.max_rejections, &proposed, &accepted);
    const sim::L1Run run = simulate_scenario(setup, s);
    if (st.add(run, s)) res.argmax_index = i;
    res.e_u.add(run, s, setup.design.k_g);
    if (experiment) {
      const double e_max = experiment->e_u.max_abs();
      bool out_e = false;
      for (std::size_t k = 0; k < run.u_a.size() && k < run.r.size(); ++k)
        if (std::abs(input_error(run, k, setup.design.k_g)) > e_max) out_e = true;
      res.runs_outside_E_u += out_e;
      bool out_cube = false, out_box = false;
      for (const Eigen::VectorXd& w : run.w) {
        for (Eigen::Index j = 0; j < n; ++j) {
          const double a = std::abs(w(j));
          if (a > experiment->inf) out_cube = true;
          if (a > experiment->per_component(j)) out_box = true;
        }
      }
      res.runs_outside_hypercube += out_cube;
      res.runs_outside_box += out_box;
    }
  }
  res.max_inf = st.max_inf;
  res.per_component = st.max_abs;
  res.lo = st.lo;
  res.hi = st.hi;
  res.argmax = st.argmax;
  res.x0_acceptance = proposed > 0 ? static_cast<double>(accepted) / static_cast<double>(proposed) : 1.0;
  return res;
}

// ---- everything ----------------------------------------------------------------------------------

bool DisturbanceReport::random_outside_experiment() const {
  return has_random && random.max_inf > experiment.inf;
}

bool DisturbanceReport::adversarial_outside_experiment() const {
  return has_adversarial && adversarial.max_inf > experiment.inf;
}

bool DisturbanceReport::random_outside_experiment_E_u() const {
  return has_random && random.e_u.max_abs() > experiment.e_u.max_abs();
}

bool DisturbanceReport::adversarial_outside_experiment_E_u() const {
  return has_adversarial && adversarial.e_u.max_abs() > experiment.e_u.max_abs();
}

DisturbanceReport estimate_disturbances(const Problem& p, const DisturbanceOptions& opt) {
  return estimate_disturbances(p, DisturbanceSetup::from_problem(p), opt);
}

DisturbanceReport estimate_disturbances(const Problem& p, const DisturbanceSetup& setup,
                                        const DisturbanceOptions& opt) {
  DisturbanceReport rep;
  rep.W = compute_W(p);
  auto t0 = std::chrono::steady_clock::now();
  rep.experiment = run_experiment(setup, opt.experiment);
  rep.seconds_experiment = seconds_since(t0);
  AdversarialOptions adv = opt.adversarial;
  if (opt.warm_start_adversarial) {
    adv.warm_starts.push_back(rep.experiment.argmax.scenario);
    for (const WorstCase& wc : rep.experiment.argmax_per_component) adv.warm_starts.push_back(wc.scenario);
    if (rep.experiment.e_u.max_abs() > 0) {
      adv.input_error_warm_starts.push_back(rep.experiment.e_u.at_lo.scenario);
      adv.input_error_warm_starts.push_back(rep.experiment.e_u.at_hi.scenario);
    }
  }
  if (opt.run_random) {
    t0 = std::chrono::steady_clock::now();
    rep.random = run_random(setup, opt.random, &rep.experiment);
    rep.seconds_random = seconds_since(t0);
    rep.has_random = true;
    if (opt.warm_start_adversarial) adv.warm_starts.push_back(rep.random.argmax.scenario);
  }
  if (opt.run_adversarial) {
    t0 = std::chrono::steady_clock::now();
    rep.adversarial = run_adversarial(setup, adv);
    rep.seconds_adversarial = seconds_since(t0);
    rep.has_adversarial = true;
  }
  return rep;
}

}  // namespace tubecert::eval
