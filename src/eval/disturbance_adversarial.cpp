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
#include <cmath>
#include <limits>
#include <numeric>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "eval/disturbance_internal.h"
#include "mpc/ipopt_lock.h"
#include "tubecert/eval/disturbance.h"
#include "tubecert/limits.h"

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

}  // namespace

AdversarialResult run_adversarial(const DisturbanceSetup& setup, const AdversarialOptions& opt) {
  if (opt.steps < 0) throw std::invalid_argument("AdversarialOptions.steps must be >= 0");
  if (opt.screen_samples < 0) throw std::invalid_argument("AdversarialOptions.screen_samples must be >= 0");
  if (opt.starts < 1) throw std::invalid_argument("AdversarialOptions.starts must be >= 1");
  if (opt.max_iterations < 1) throw std::invalid_argument("AdversarialOptions.max_iterations must be >= 1");
  if (!(opt.tolerance > 0)) throw std::invalid_argument("AdversarialOptions.tolerance must be > 0");
  if (!(opt.fd_relative_step > 0)) throw std::invalid_argument("AdversarialOptions.fd_relative_step must be > 0");
  if (!(opt.pattern_initial_step > 0) || !(opt.pattern_min_step > 0) || opt.pattern_max_evaluations < 1)
    throw std::invalid_argument("AdversarialOptions: pattern-search steps must be > 0 and the budget >= 1");
  if (!(opt.switch_probability >= 0 && opt.switch_probability <= 1))
    throw std::invalid_argument("AdversarialOptions.switch_probability must be in [0, 1]");
  bool use_ipopt = false;
  switch (opt.method) {
    case AdversarialOptions::Method::Auto: use_ipopt = ipopt_available(); break;
    case AdversarialOptions::Method::Ipopt:
      if (!ipopt_available())
        throw std::invalid_argument("AdversarialOptions: Method::Ipopt requested, but tubecert was built without Ipopt");
      use_ipopt = true;
      break;
    case AdversarialOptions::Method::PatternSearch: use_ipopt = false; break;
  }
  const Eigen::Index n = setup.n();
  const int steps = opt.steps > 0 ? opt.steps : setup.steps;
  if (steps <= 0) throw std::invalid_argument("run_adversarial: the number of steps must be positive");

  if (opt.screen_samples == 0 && opt.warm_starts.empty())
    throw std::invalid_argument("AdversarialOptions: no candidates (screen_samples = 0 and no warm starts)");
  if (!(opt.polish_snap_fraction >= 0) || !(opt.polish_initial_step > 0))
    throw std::invalid_argument("AdversarialOptions: polish_snap_fraction must be >= 0 and polish_initial_step > 0");
  AdversarialResult res;
  res.method = use_ipopt ? "ipopt" : "pattern-search";
  res.max_inf_per_step = Eigen::VectorXd::Zero(steps);
  detail::ErrorStats stats(n);

#ifdef TUBECERT_HAVE_IPOPT
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app;
  if (use_ipopt) {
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

  int target_index = 0;
  for (int k = 0; k < steps; ++k) {
    // Components 0..n−1 of w(k), then (i = n) the input error e_u(k).
    const Eigen::Index last = opt.input_error_targets ? n : n - 1;
    for (Eigen::Index i = 0; i <= last; ++i) {
      for (double sign : {+1.0, -1.0}) {
        Target T(setup, opt, static_cast<int>(i), sign, k, &res.evaluations);
        const Layout& L = T.layout();
        // Candidates: warm starts, then seeded random scenarios; keep the best `starts`.
        std::vector<std::vector<double>> cand;
        for (const Scenario& s : opt.warm_starts) cand.push_back(T.project(z_of(L, s)));
        if (i == n)
          for (const Scenario& s : opt.input_error_warm_starts) cand.push_back(T.project(z_of(L, s)));
        for (int c = 0; c < opt.screen_samples; ++c) {
          if ((c & 1023) == 0 && time_limit_reached())
            check_time_limit("the adversarial search's screening at step k = " + std::to_string(k) + " (candidate " +
                                 std::to_string(c) + " of " + std::to_string(opt.screen_samples) + ")",
                             "fewer --screen candidates or --adv-steps");
          // The input-error targets draw from their own streams, so that adding them leaves
          // the candidates of the w targets as they were.
          const std::uint64_t stream_index =
              i < n ? static_cast<std::uint64_t>(target_index)
                    : 0x80000000ULL + 2 * static_cast<std::uint64_t>(k) + (sign < 0 ? 1 : 0);
          auto rng = detail::SplitMix64::stream(opt.seed, (stream_index << 32) + static_cast<std::uint64_t>(c));
          cand.push_back(z_of(L, detail::draw_scenario(setup, rng, k + 1, opt.switch_probability,
                                                       opt.max_rejections)));
        }
        std::vector<double> fc(cand.size());
        for (std::size_t c = 0; c < cand.size(); ++c) fc[c] = T.value(cand[c]);
        std::vector<std::size_t> order(cand.size());
        std::iota(order.begin(), order.end(), 0);
        std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return fc[a] > fc[b]; });
        const std::size_t nstarts = std::min<std::size_t>(opt.starts, order.size());
        for (std::size_t si = 0; si < nstarts; ++si) {
          if (time_limit_reached())
            check_time_limit("the adversarial search of W_l1 at step k = " + std::to_string(k) + " of " +
                                 std::to_string(steps),
                             "fewer --starts, --screen or --adv-steps, or --no-adversarial");
          const std::vector<double>& start = cand[order[si]];
          T.reset_best();
          T.value_and_record(start);
          std::vector<double> final_z;
          if (use_ipopt) {
#ifdef TUBECERT_HAVE_IPOPT
            Ipopt::SmartPtr<AdversaryNlp> nlp = new AdversaryNlp(T, setup, start);
            std::unique_lock<std::mutex> lock(mpc::ipopt_mutex());  // MUMPS is not thread-safe
            const Ipopt::ApplicationReturnStatus st = app->OptimizeTNLP(Ipopt::SmartPtr<Ipopt::TNLP>(GetRawPtr(nlp)));
            if (st == Ipopt::Solve_Succeeded || st == Ipopt::Solved_To_Acceptable_Level)
              ++res.solver_converged;
            else
              ++res.solver_other;
            lock.unlock();
            final_z = polish(T, nlp->final_point(), opt);
#endif
          } else {
            final_z = pattern_search(T, start, opt);
          }
          ++res.local_searches;
          // Re-simulate the projected final point and the best feasible point seen; keep both.
          std::vector<std::vector<double>> outcomes{T.project(final_z)};
          if (!T.best_z().empty()) outcomes.push_back(T.best_z());
          for (const auto& z : outcomes) {
            const Scenario s = scenario_of(L, z);
            const sim::L1Run run = simulate_scenario(setup, s);
            ++res.evaluations;
            stats.add(run, s);
            res.e_u.add(run, s, setup.design.k_g);
            for (std::size_t j = 0; j < run.w.size(); ++j)
              res.max_inf_per_step(j) = std::max(res.max_inf_per_step(j), run.w[j].lpNorm<Eigen::Infinity>());
          }
        }
        if (i < n) ++target_index;
        ++res.targets;
      }
    }
  }
  res.max_inf = stats.max_inf;
  res.worst = stats.argmax;
  res.per_component = stats.max_abs;
  res.lo = stats.lo;
  res.hi = stats.hi;
  return res;
}

}  // namespace tubecert::eval
