// The adversarial search for large one-step model errors of the ℓ1 loop (the only
// translation unit that includes Ipopt).
//
// For every target (component i, sign s, step k) it maximises s·w_i(k) over
// z = (θ, ξ, x0, r(0), …, r(k)) ∈ Θ × Ξ × X × [r_lo, r_hi]^{k+1} (w(k) does not depend on
// later references). Ipopt runs with an L-BFGS Hessian and gradients by central finite
// differences of the plain-double simulation: the map z ↦ w(k) is only piecewise smooth
// (the projection Π of (M5) and std::clamp are kinks), so forward-mode derivatives would be
// no more exact across a kink and finite differences keep one simulation code path.
// Each Ipopt result is finished by a short polish (snap near-bound variables onto their
// bounds, then a small compass search), since the maximisers are often at vertices that an
// interior-point method only approaches. Without Ipopt (or on request) a derivative-free
// compass search does the local step.
//
// What is reported is never an optimiser's own number: every local-search outcome (the
// solver's final point, projected into the sets, and the best feasible point it evaluated)
// is re-simulated with simulate_scenario, and the reported values are those of the
// re-simulation of the reported scenario.
#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <exception>
#include <limits>
#include <memory>
#include <mutex>
#include <numeric>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "eval/disturbance_internal.h"
#include "mpc/ipopt_lock.h"
#include "tubecert/eval/disturbance.h"
#include "tubecert/limits.h"

#ifdef TUBECERT_HAVE_OPENMP
#include <omp.h>
#endif

#ifdef TUBECERT_HAVE_IPOPT
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wunused-parameter"
#include <coin/IpIpoptApplication.hpp>
#include <coin/IpTNLP.hpp>
#pragma GCC diagnostic pop
#endif

namespace tubecert::eval {

bool ipopt_available() {
#ifdef TUBECERT_HAVE_IPOPT
  return true;
#else
  return false;
#endif
}

namespace {

// Decision vector layout for target step k: [θ (n) | ξ | x0 (n) | r(0..k)].
struct Layout {
  Eigen::Index n = 0;
  int k = 0;
  Eigen::Index dim() const { return 2 * n + 2 + k; }
  Eigen::Index xi() const { return n; }
  Eigen::Index x0(Eigen::Index j) const { return n + 1 + j; }
  Eigen::Index r(int t) const { return 2 * n + 1 + t; }
};

Scenario scenario_of(const Layout& L, const std::vector<double>& z) {
  Scenario s;
  s.theta.resize(L.n);
  s.x0.resize(L.n);
  for (Eigen::Index j = 0; j < L.n; ++j) {
    s.theta(j) = z[j];
    s.x0(j) = z[L.x0(j)];
  }
  s.xi = z[L.xi()];
  s.r.resize(L.k + 1);
  for (int t = 0; t <= L.k; ++t) s.r[t] = z[L.r(t)];
  return s;
}

std::vector<double> z_of(const Layout& L, const Scenario& s) {
  std::vector<double> z(L.dim());
  for (Eigen::Index j = 0; j < L.n; ++j) {
    z[j] = s.theta(j);
    z[L.x0(j)] = s.x0(j);
  }
  z[L.xi()] = s.xi;
  for (int t = 0; t <= L.k; ++t)
    z[L.r(t)] = s.r.empty() ? 0.0 : s.r[std::min<std::size_t>(t, s.r.size() - 1)];
  return z;
}

// The sets, the objective s·w_i(k) and its finite-difference gradient, and the record of
// the best feasible point evaluated.
class Target {
 public:
  Target(const DisturbanceSetup& setup, const AdversarialOptions& opt, int component, double sign, int k,
         long* evaluations)
      : setup_(setup), opt_(opt), i_(component), sign_(sign), evaluations_(evaluations) {
    L_.n = setup.n();
    L_.k = k;
    lo_.resize(L_.dim());
    hi_.resize(L_.dim());
    for (Eigen::Index j = 0; j < L_.n; ++j) {
      lo_[j] = setup.theta_lo(j);
      hi_[j] = setup.theta_hi(j);
      lo_[L_.x0(j)] = setup.X_lo(j);
      hi_[L_.x0(j)] = setup.X_hi(j);
    }
    lo_[L_.xi()] = setup.xi_lo;
    hi_[L_.xi()] = setup.xi_hi;
    for (int t = 0; t <= k; ++t) {
      lo_[L_.r(t)] = setup.r_lo;
      hi_[L_.r(t)] = setup.r_hi;
    }
    center_ = setup.X_vertices.colwise().mean().transpose();
  }

  const Layout& layout() const { return L_; }
  const std::vector<double>& lo() const { return lo_; }
  const std::vector<double>& hi() const { return hi_; }
  int component() const { return i_; }
  double sign() const { return sign_; }

  // s·w_i(k) of the plain-double simulation; for i = n (an input-error target) s·e_u(k) with
  // e_u(k) = u_a(k) − k_g r(k).
  double value(const std::vector<double>& z) {
    ++*evaluations_;
    if (fast_) return fast_->evaluate(z.data(), i_, sign_, nullptr);
    const sim::L1Run run = simulate_scenario(setup_, scenario_of(L_, z));
    if (!run.finite || static_cast<int>(run.w.size()) <= L_.k)
      return -std::numeric_limits<double>::infinity();
    if (i_ == L_.n) return sign_ * input_error(run, static_cast<std::size_t>(L_.k), setup_.design.k_g);
    return sign_ * run.w[L_.k](i_);
  }

  // value() at a point the caller evaluates; records it when it is feasible.
  double value_and_record(const std::vector<double>& z) {
    const double f = value(z);
    if (f > best_value_ && feasible(z)) {
      best_value_ = f;
      best_z_ = z;
    }
    return f;
  }

  // Central differences with step fd_relative_step × width per variable (0 for fixed ones).
  void gradient(const std::vector<double>& z, double* g) {
    std::vector<double> zp = z;
    for (Eigen::Index j = 0; j < L_.dim(); ++j) {
      const double h = opt_.fd_relative_step * (hi_[j] - lo_[j]);
      if (!(h > 0)) {
        g[j] = 0;
        continue;
      }
      zp[j] = z[j] + h;
      const double fp = value(zp);
      zp[j] = z[j] - h;
      const double fm = value(zp);
      zp[j] = z[j];
      g[j] = (fp - fm) / (2 * h);
    }
  }

  bool feasible(const std::vector<double>& z) const {
    for (Eigen::Index j = 0; j < L_.dim(); ++j)
      if (!(z[j] >= lo_[j] && z[j] <= hi_[j])) return false;
    if (setup_.X_is_box) return true;
    Eigen::VectorXd x0(L_.n);
    for (Eigen::Index j = 0; j < L_.n; ++j) x0(j) = z[L_.x0(j)];
    return setup_.in_X(x0);
  }

  // Into the sets: clip to the bounds; for a general X pull x0 towards the vertex centroid
  // (an interior point) by bisection until it lies in X.
  std::vector<double> project(std::vector<double> z) const {
    for (Eigen::Index j = 0; j < L_.dim(); ++j) z[j] = std::clamp(z[j], lo_[j], hi_[j]);
    if (setup_.X_is_box) return z;
    Eigen::VectorXd x0(L_.n);
    for (Eigen::Index j = 0; j < L_.n; ++j) x0(j) = z[L_.x0(j)];
    if (setup_.in_X(x0)) return z;
    double t_in = 0, t_out = 1;  // centre + t (x0 − centre): in X at t_in
    for (int it = 0; it < 60; ++it) {
      const double t = 0.5 * (t_in + t_out);
      (setup_.in_X(center_ + t * (x0 - center_)) ? t_in : t_out) = t;
    }
    const Eigen::VectorXd xp = center_ + t_in * (x0 - center_);
    for (Eigen::Index j = 0; j < L_.n; ++j) z[L_.x0(j)] = xp(j);
    return z;
  }

  /// Evaluate with the allocation-free simulation of `g` (its value may differ from
  /// simulate_scenario's by rounding; every outcome is re-simulated anyway).
  void use_fast_evaluation(detail::LoopGradient* g) { fast_ = g; }

  double best_value() const { return best_value_; }
  const std::vector<double>& best_z() const { return best_z_; }
  void reset_best() {
    best_value_ = -std::numeric_limits<double>::infinity();
    best_z_.clear();
  }

 private:
  const DisturbanceSetup& setup_;
  const AdversarialOptions& opt_;
  Layout L_;
  int i_;
  double sign_;
  long* evaluations_;
  detail::LoopGradient* fast_ = nullptr;
  std::vector<double> lo_, hi_;
  Eigen::VectorXd center_;
  double best_value_ = -std::numeric_limits<double>::infinity();
  std::vector<double> best_z_;
};

// ---- derivative-free local search ---------------------------------------------------------------

// Compass search: try ± step along each coordinate (clipped to the bounds, skipped outside
// X), take the first improvement; halve all steps when none improves.
std::vector<double> pattern_search(Target& T, std::vector<double> z, const AdversarialOptions& opt) {
  const Eigen::Index d = T.layout().dim();
  std::vector<double> step(d);
  for (Eigen::Index j = 0; j < d; ++j) step[j] = opt.pattern_initial_step * (T.hi()[j] - T.lo()[j]);
  double f = T.value_and_record(z);
  int evals = 1;
  while (evals < opt.pattern_max_evaluations) {
    bool improved = false, any_active = false;
    for (Eigen::Index j = 0; j < d && evals < opt.pattern_max_evaluations; ++j) {
      const double width = T.hi()[j] - T.lo()[j];
      if (!(width > 0) || step[j] < opt.pattern_min_step * width) continue;
      any_active = true;
      for (double dir : {+1.0, -1.0}) {
        std::vector<double> zt = z;
        zt[j] = std::clamp(z[j] + dir * step[j], T.lo()[j], T.hi()[j]);
        if (zt[j] == z[j] || !T.feasible(zt)) continue;
        const double ft = T.value_and_record(zt);
        ++evals;
        if (ft > f) {
          z = std::move(zt);
          f = ft;
          improved = true;
          break;
        }
      }
    }
    if (!any_active) break;
    if (!improved)
      for (double& s : step) s *= 0.5;
  }
  return z;
}

// Snap near-bound variables onto their bounds (all at once, then one by one), then a short
// compass search: the finish for an interior-point result.
[[maybe_unused]] std::vector<double> polish(Target& T, std::vector<double> z, const AdversarialOptions& opt) {
  if (opt.polish_max_evaluations <= 0) return z;
  const Eigen::Index d = T.layout().dim();
  z = T.project(std::move(z));
  double f = T.value_and_record(z);
  auto snapped = [&](std::vector<double> y, Eigen::Index j) {
    const double width = T.hi()[j] - T.lo()[j], tol = opt.polish_snap_fraction * width;
    if (y[j] - T.lo()[j] <= tol) y[j] = T.lo()[j];
    else if (T.hi()[j] - y[j] <= tol) y[j] = T.hi()[j];
    return y;
  };
  std::vector<double> all = z;
  for (Eigen::Index j = 0; j < d; ++j) all = snapped(all, j);
  if (all != z && T.feasible(all)) {
    const double fa = T.value_and_record(all);
    if (fa > f) {
      z = all;
      f = fa;
    }
  }
  for (Eigen::Index j = 0; j < d; ++j) {
    std::vector<double> y = snapped(z, j);
    if (y == z || !T.feasible(y)) continue;
    const double fy = T.value_and_record(y);
    if (fy > f) {
      z = std::move(y);
      f = fy;
    }
  }
  AdversarialOptions local = opt;
  local.pattern_initial_step = opt.polish_initial_step;
  local.pattern_max_evaluations = opt.polish_max_evaluations;
  return pattern_search(T, z, local);
}

// ---- Ipopt ----------------------------------------------------------------------------------------

#ifdef TUBECERT_HAVE_IPOPT
using Ipopt::Index;
using Ipopt::Number;

class AdversaryNlp : public Ipopt::TNLP {
 public:
  AdversaryNlp(Target& T, const DisturbanceSetup& setup, std::vector<double> start)
      : T_(T), setup_(setup), start_(std::move(start)), final_(start_) {}

  bool get_nlp_info(Index& n, Index& m, Index& nnz_jac_g, Index& nnz_h_lag,
                    IndexStyleEnum& index_style) override {
    n = static_cast<Index>(T_.layout().dim());
    m = setup_.X_is_box ? 0 : static_cast<Index>(setup_.X_A.rows());
    nnz_jac_g = m * static_cast<Index>(T_.layout().n);
    nnz_h_lag = 0;
    index_style = C_STYLE;
    return true;
  }

  bool get_bounds_info(Index n, Number* x_l, Number* x_u, Index m, Number* g_l, Number* g_u) override {
    for (Index j = 0; j < n; ++j) {
      x_l[j] = T_.lo()[j];
      x_u[j] = T_.hi()[j];
    }
    for (Index i = 0; i < m; ++i) {
      g_l[i] = -2e19;  // below nlp_lower_bound_inf: no lower bound
      g_u[i] = setup_.X_b(i);
    }
    return true;
  }

  bool get_starting_point(Index n, bool init_x, Number* x, bool, Number*, Number*, Index, bool,
                          Number*) override {
    if (init_x)
      for (Index j = 0; j < n; ++j) x[j] = start_[j];
    return true;
  }

  bool eval_f(Index n, const Number* x, bool, Number& obj_value) override {
    obj_value = -T_.value_and_record(std::vector<double>(x, x + n));  // Ipopt minimises
    return std::isfinite(obj_value);
  }

  bool eval_grad_f(Index n, const Number* x, bool, Number* grad_f) override {
    T_.gradient(std::vector<double>(x, x + n), grad_f);
    for (Index j = 0; j < n; ++j) grad_f[j] = -grad_f[j];
    return true;
  }

  bool eval_g(Index, const Number* x, bool, Index m, Number* g) override {
    const Layout& L = T_.layout();
    for (Index i = 0; i < m; ++i) {
      double s = 0;
      for (Eigen::Index j = 0; j < L.n; ++j) s += setup_.X_A(i, j) * x[L.x0(j)];
      g[i] = s;
    }
    return true;
  }

  bool eval_jac_g(Index, const Number*, bool, Index m, Index, Index* iRow, Index* jCol,
                  Number* values) override {
    const Layout& L = T_.layout();
    Index e = 0;
    for (Index i = 0; i < m; ++i)
      for (Eigen::Index j = 0; j < L.n; ++j, ++e) {
        if (values) {
          values[e] = setup_.X_A(i, j);
        } else {
          iRow[e] = i;
          jCol[e] = static_cast<Index>(L.x0(j));
        }
      }
    return true;
  }

  void finalize_solution(Ipopt::SolverReturn status, Index n, const Number* x, const Number*,
                         const Number*, Index, const Number*, const Number*, Number,
                         const Ipopt::IpoptData*, Ipopt::IpoptCalculatedQuantities*) override {
    status_ = status;
    final_.assign(x, x + n);
  }

  const std::vector<double>& final_point() const { return final_; }
  Ipopt::SolverReturn status() const { return status_; }

 private:
  Target& T_;
  const DisturbanceSetup& setup_;
  std::vector<double> start_, final_;
  Ipopt::SolverReturn status_ = Ipopt::UNASSIGNED;
};
#endif

// ---- one target --------------------------------------------------------------------------------

// What the search of one target leaves: the scenarios to re-simulate (in order) and its counts.
struct TargetOutcome {
  std::vector<Scenario> outcomes;
  long evaluations = 0;
  int local_searches = 0, converged = 0, other = 0;
};

struct TargetSpec {
  int k = 0;
  int component = 0;
  double sign = 1;
  std::uint64_t stream_index = 0;
};

enum class LocalMethod { QuasiNewton, Ipopt, Pattern };
// Local searches per target when AdversarialOptions::starts = 0 (the header documents both).
constexpr int kDefaultStarts = 2, kQuasiNewtonStarts = 8;
constexpr int kQuasiNewtonPolish = 20;

#ifdef TUBECERT_HAVE_IPOPT
using IpoptApp = Ipopt::SmartPtr<Ipopt::IpoptApplication>;
#else
using IpoptApp = void*;
#endif

TargetOutcome search_target(const DisturbanceSetup& setup, const AdversarialOptions& opt, const TargetSpec& spec,
                            LocalMethod method, [[maybe_unused]] IpoptApp* app) {
  TargetOutcome out;
  const Eigen::Index n = setup.n();
  const int k = spec.k;
  Target T(setup, opt, spec.component, spec.sign, k, &out.evaluations);
  const Layout& L = T.layout();
  std::unique_ptr<detail::LoopGradient> grad;
  if (method == LocalMethod::QuasiNewton) {
    grad = std::make_unique<detail::LoopGradient>(setup, k);
    T.use_fast_evaluation(grad.get());
  }
  // Candidates: warm starts, then seeded random scenarios; keep the best `starts` (ties: the
  // earlier candidate first, as a stable sort of all of them would).
  struct Kept {
    double f;
    std::vector<double> z;
  };
  std::vector<Kept> kept;
  const std::size_t nstarts_max = static_cast<std::size_t>(
      opt.starts > 0 ? opt.starts : method == LocalMethod::QuasiNewton ? kQuasiNewtonStarts : kDefaultStarts);
  auto offer = [&](std::vector<double> z) {
    const double f = T.value(z);
    if (kept.size() == nstarts_max && !(f > kept.back().f)) return;
    auto pos = std::find_if(kept.begin(), kept.end(), [&](const Kept& c) { return f > c.f; });
    kept.insert(pos, Kept{f, std::move(z)});
    if (kept.size() > nstarts_max) kept.pop_back();
  };
  for (const Scenario& s : opt.warm_starts) offer(T.project(z_of(L, s)));
  if (spec.component == n)
    for (const Scenario& s : opt.input_error_warm_starts) offer(T.project(z_of(L, s)));
  for (int c = 0; c < opt.screen_samples; ++c) {
    if ((c & 1023) == 0 && time_limit_reached())
      check_time_limit("the adversarial search's screening at step k = " + std::to_string(k) + " (candidate " +
                           std::to_string(c) + " of " + std::to_string(opt.screen_samples) + ")",
                       "fewer --screen candidates or --adv-steps");
    auto rng = detail::SplitMix64::stream(opt.seed, (spec.stream_index << 32) + static_cast<std::uint64_t>(c));
    offer(z_of(L, detail::draw_scenario(setup, rng, k + 1, opt.switch_probability, opt.max_rejections)));
  }
  const int steps = opt.steps > 0 ? opt.steps : setup.steps;
  auto time_check = [&]() {
    if (time_limit_reached())
      check_time_limit("the adversarial search of W_l1 at step k = " + std::to_string(k) + " of " +
                           std::to_string(steps),
                       "fewer --starts, --screen or --adv-steps, or --no-adversarial");
  };
  for (const Kept& cand : kept) {
    time_check();
    const std::vector<double>& start = cand.z;
    T.reset_best();
    T.value_and_record(start);
    std::vector<double> final_z;
    switch (method) {
      case LocalMethod::QuasiNewton: {
        // Exact gradients; the best point the solver evaluated is kept by its own value (it is
        // re-simulated below like every outcome).
        std::vector<double> best = start;
        double best_f = -std::numeric_limits<double>::infinity();
        const detail::ValueGradient f = [&](const std::vector<double>& z, std::vector<double>* g) {
          ++out.evaluations;
          const double v = grad->evaluate(z.data(), spec.component, spec.sign, g ? g->data() : nullptr);
          if (v > best_f && T.feasible(z)) best_f = v, best = z;
          return v;
        };
        const detail::Projection P = [&](std::vector<double> z) { return T.project(std::move(z)); };
        detail::LbfgsOptions lo;
        lo.max_iterations = opt.lbfgs_max_iterations;
        lo.tolerance = opt.lbfgs_tolerance;
        const detail::LbfgsResult r = detail::maximize_projected_lbfgs(f, P, T.lo(), T.hi(), start, lo, time_check);
        ++(r.converged ? out.converged : out.other);
        // The snap onto near bounds and a short compass search (at most kQuasiNewtonPolish
        // evaluations: the projected steps reach the bounds themselves).
        AdversarialOptions po = opt;
        po.polish_max_evaluations = std::min(opt.polish_max_evaluations, kQuasiNewtonPolish);
        final_z = polish(T, r.z, po);
        if (best != r.z) T.value_and_record(best);
        break;
      }
      case LocalMethod::Ipopt: {
#ifdef TUBECERT_HAVE_IPOPT
        Ipopt::SmartPtr<AdversaryNlp> nlp = new AdversaryNlp(T, setup, start);
        std::unique_lock<std::mutex> lock(mpc::ipopt_mutex());  // MUMPS is not thread-safe
        const Ipopt::ApplicationReturnStatus st = (*app)->OptimizeTNLP(Ipopt::SmartPtr<Ipopt::TNLP>(GetRawPtr(nlp)));
        if (st == Ipopt::Solve_Succeeded || st == Ipopt::Solved_To_Acceptable_Level)
          ++out.converged;
        else
          ++out.other;
        lock.unlock();
        final_z = polish(T, nlp->final_point(), opt);
#endif
        break;
      }
      case LocalMethod::Pattern: final_z = pattern_search(T, start, opt); break;
    }
    ++out.local_searches;
    // Re-simulate the projected final point and the best feasible point seen; keep both.
    out.outcomes.push_back(scenario_of(L, T.project(final_z)));
    if (!T.best_z().empty()) out.outcomes.push_back(scenario_of(L, T.best_z()));
  }
  return out;
}

}  // namespace

AdversarialResult run_adversarial(const DisturbanceSetup& setup, const AdversarialOptions& opt) {
  if (opt.steps < 0) throw std::invalid_argument("AdversarialOptions.steps must be >= 0");
  if (opt.screen_samples < 0) throw std::invalid_argument("AdversarialOptions.screen_samples must be >= 0");
  if (opt.starts < 0) throw std::invalid_argument("AdversarialOptions.starts must be >= 0");
  if (opt.max_iterations < 1) throw std::invalid_argument("AdversarialOptions.max_iterations must be >= 1");
  if (opt.lbfgs_max_iterations < 1) throw std::invalid_argument("AdversarialOptions.lbfgs_max_iterations must be >= 1");
  if (!(opt.tolerance > 0)) throw std::invalid_argument("AdversarialOptions.tolerance must be > 0");
  if (!(opt.lbfgs_tolerance > 0)) throw std::invalid_argument("AdversarialOptions.lbfgs_tolerance must be > 0");
  if (!(opt.fd_relative_step > 0)) throw std::invalid_argument("AdversarialOptions.fd_relative_step must be > 0");
  if (opt.threads < 0) throw std::invalid_argument("AdversarialOptions.threads must be >= 0");
  if (!(opt.pattern_initial_step > 0) || !(opt.pattern_min_step > 0) || opt.pattern_max_evaluations < 1)
    throw std::invalid_argument("AdversarialOptions: pattern-search steps must be > 0 and the budget >= 1");
  if (!(opt.switch_probability >= 0 && opt.switch_probability <= 1))
    throw std::invalid_argument("AdversarialOptions.switch_probability must be in [0, 1]");
  LocalMethod method = LocalMethod::QuasiNewton;
  switch (opt.method) {
    case AdversarialOptions::Method::Auto:
    case AdversarialOptions::Method::QuasiNewton: method = LocalMethod::QuasiNewton; break;
    case AdversarialOptions::Method::Ipopt:
      if (!ipopt_available())
        throw std::invalid_argument("AdversarialOptions: Method::Ipopt requested, but tubecert was built without Ipopt");
      method = LocalMethod::Ipopt;
      break;
    case AdversarialOptions::Method::PatternSearch: method = LocalMethod::Pattern; break;
  }
  const Eigen::Index n = setup.n();
  const int steps = opt.steps > 0 ? opt.steps : setup.steps;
  if (steps <= 0) throw std::invalid_argument("run_adversarial: the number of steps must be positive");

  if (opt.screen_samples == 0 && opt.warm_starts.empty())
    throw std::invalid_argument("AdversarialOptions: no candidates (screen_samples = 0 and no warm starts)");
  if (!(opt.polish_snap_fraction >= 0) || !(opt.polish_initial_step > 0))
    throw std::invalid_argument("AdversarialOptions: polish_snap_fraction must be >= 0 and polish_initial_step > 0");
  AdversarialResult res;
  res.method = method == LocalMethod::QuasiNewton ? "projected-lbfgs"
               : method == LocalMethod::Ipopt     ? "ipopt"
                                                  : "pattern-search";
  res.max_inf_per_step = Eigen::VectorXd::Zero(steps);
  detail::ErrorStats stats(n);

  IpoptApp app{};
#ifdef TUBECERT_HAVE_IPOPT
  if (method == LocalMethod::Ipopt) {
    app = IpoptApplicationFactory();
    app->Options()->SetStringValue("sb", "yes");
    app->Options()->SetIntegerValue("print_level", 0);
    app->Options()->SetStringValue("hessian_approximation", "limited-memory");
    app->Options()->SetIntegerValue("max_iter", opt.max_iterations);
    app->Options()->SetNumericValue("tol", opt.tolerance);
    // Keep the iterates inside Θ, Ξ, the box of X and [r_lo, r_hi] (no relaxed bounds).
    app->Options()->SetNumericValue("bound_relax_factor", 0.0);
    app->Options()->SetStringValue("jac_c_constant", "yes");
    app->Options()->SetStringValue("jac_d_constant", "yes");
    if (app->Initialize() != Ipopt::Solve_Succeeded)
      throw std::runtime_error("run_adversarial: Ipopt failed to initialise");
  }
#endif

  // The targets in their reporting order: for every k, components 0..n−1 of w(k), then (i = n)
  // the input error e_u(k); signs + then −. The input-error targets draw their candidates
  // from seed streams of their own, so that adding them leaves the w targets' candidates as
  // they were.
  std::vector<TargetSpec> specs;
  {
    int target_index = 0;
    const Eigen::Index last = opt.input_error_targets ? n : n - 1;
    for (int k = 0; k < steps; ++k)
      for (Eigen::Index i = 0; i <= last; ++i)
        for (double sign : {+1.0, -1.0}) {
          TargetSpec t;
          t.k = k;
          t.component = static_cast<int>(i);
          t.sign = sign;
          t.stream_index = i < n ? static_cast<std::uint64_t>(target_index++)
                                 : 0x80000000ULL + 2 * static_cast<std::uint64_t>(k) + (sign < 0 ? 1 : 0);
          specs.push_back(t);
        }
  }
  const auto count = static_cast<std::int64_t>(specs.size());
  std::vector<TargetOutcome> outcomes(specs.size());
  std::atomic<bool> failed{false};
  std::mutex error_mutex;
  std::exception_ptr error;
  std::int64_t error_target = count;
  auto run_one = [&](std::int64_t t) {
    if (failed.load(std::memory_order_relaxed)) return;
    try {
      outcomes[static_cast<std::size_t>(t)] = search_target(setup, opt, specs[static_cast<std::size_t>(t)], method, &app);
    } catch (...) {
      // The first failing target in target order is the one reported (deterministic).
      const std::lock_guard<std::mutex> lock(error_mutex);
      if (t < error_target) error = std::current_exception(), error_target = t;
      failed = true;
    }
  };
  res.threads = 1;
  if (method == LocalMethod::Ipopt) {
    for (std::int64_t t = 0; t < count; ++t) run_one(t);
  } else {
#ifdef TUBECERT_HAVE_OPENMP
    const int threads = opt.threads > 0 ? opt.threads : omp_get_max_threads();
    int used = 1;
    // Later steps cost more (longer runs, more variables): hand them out first.
#pragma omp parallel num_threads(threads)
    {
#pragma omp single
      used = omp_get_num_threads();
#pragma omp for schedule(dynamic, 1)
      for (std::int64_t j = 0; j < count; ++j) run_one(count - 1 - j);
    }
    res.threads = used;
#else
    for (std::int64_t t = 0; t < count; ++t) run_one(t);
#endif
  }
  if (error) std::rethrow_exception(error);

  for (std::size_t t = 0; t < specs.size(); ++t) {
    const TargetOutcome& o = outcomes[t];
    res.evaluations += o.evaluations;
    res.local_searches += o.local_searches;
    res.solver_converged += o.converged;
    res.solver_other += o.other;
    for (const Scenario& s : o.outcomes) {
      const sim::L1Run run = simulate_scenario(setup, s);
      ++res.evaluations;
      stats.add(run, s);
      res.e_u.add(run, s, setup.design.k_g);
      for (std::size_t j = 0; j < run.w.size(); ++j)
        res.max_inf_per_step(j) = std::max(res.max_inf_per_step(j), run.w[j].lpNorm<Eigen::Infinity>());
    }
    ++res.targets;
  }
  res.max_inf = stats.max_inf;
  res.worst = stats.argmax;
  res.per_component = stats.max_abs;
  res.lo = stats.lo;
  res.hi = stats.hi;
  return res;
}

}  // namespace tubecert::eval
