// The disturbance sets of docs/method.md §4: W of the plain plant (M21a), and the one-step model
// error set W_ℓ1 of the ℓ1 loop, estimated four ways — the published vertex/step experiment
// (M21b), a randomised estimate with a scenario-style statement, and an adversarial search
// that tries to break the experiment's box. docs/disturbance.md says what each guarantees.
//
// Conventions. The model error of the ℓ1 loop at step k is
//   w(k) = x(k+1) − ( A_m x(k) + b_ℓ1 r(k) )                                      (M21b)
// with x from the plant (M1) under the ℓ1 controller (M3, M5, M6), ρ̂(0) = rho_hat0, zero
// filter state, and k = 0..N−1 for a run of N steps. The reference r(k) is the signal the
// outer controller sends (r = v of docs/method.md §4); the estimators other than (M21b) let it range
// over the interval [r_lo, r_hi] = V of the problem (the bound on v; V defaults to U).
// Simulation is in double; W (M21a) is exact.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "tubecert/adaptive/l1_controller.h"
#include "tubecert/geometry/rational.h"
#include "tubecert/problem.h"
#include "tubecert/sim/l1_loop.h"

namespace tubecert::eval {

// ---- the data every estimator uses ---------------------------------------------------------

/// The problem data the W_ℓ1 estimators need, in double (bounds rounded to nearest).
struct DisturbanceSetup {
  adaptive::L1Design design;       // A_m, b, k_m, k_g, b_ℓ1, C(z), Θ×Ξ, ρ̂0
  Eigen::MatrixXd A;               // plant A (the plant input is u = −k_mᵀx + u_a)
  Eigen::MatrixXd X_vertices;      // vertices of X, one per row (exact enumeration, rounded)
  Eigen::MatrixXd X_A;             // X = {x : X_A x <= X_b}, the problem's rows, rounded
  Eigen::VectorXd X_b;
  bool X_is_box = false;           // X given as a box: then X = [X_lo, X_hi]
  Eigen::VectorXd X_lo, X_hi;      // bounding box of X (tight)
  Eigen::VectorXd theta_lo, theta_hi;
  double xi_lo = 0, xi_hi = 0;
  double r_max = 0;                // step size of (M21b)
  double r_lo = 0, r_hi = 0;       // reference interval of the other estimators (= V)
  int steps = 0;                   // N, the simulation length

  Eigen::Index n() const { return A.rows(); }
  /// From a validated Problem; the vertices of X are enumerated exactly (geometry::Polytope).
  static DisturbanceSetup from_problem(const Problem& p);
  /// x ∈ X in double: X_A x <= X_b componentwise (no tolerance).
  bool in_X(const Eigen::VectorXd& x) const;
};

/// The inputs of one ℓ1-loop run: initial state, true parameters, reference sequence
/// (r.size() is the number of steps simulated).
struct Scenario {
  Eigen::VectorXd x0, theta;
  double xi = 0;
  std::vector<double> r;
};

/// Simulates a scenario (plant with the scenario's θ, ξ; controller of setup.design).
sim::L1Run simulate_scenario(const DisturbanceSetup& setup, const Scenario& s);

/// Where a maximum of the model error was attained.
struct WorstCase {
  Scenario scenario;
  int step = -1;        // k of w(k)
  int component = -1;   // i attaining ‖w(k)‖∞ (or the component asked for)
  double value = 0;     // w_i(k), signed
  Eigen::VectorXd w;    // the whole w(k)
  double inf() const { return value < 0 ? -value : value; }
};

/// The ℓ1 layer's input error e_u(k) = u_a(k) − k_g r(k) over the runs of an estimator: the
/// plant input of RMPC-ℓ1 is u = −k_mᵀx + k_g r + e_u, and E_u = [−max_abs, max_abs] sizes the
/// tube's plant-input tightening (docs/method.md "The plant input in the tube"). Estimated
/// like W_ℓ1, by the same runs; an estimate, not a guarantee.
/// e_u(k) = u_a(k) − k_g r(k) of a run (k < run.steps()).
double input_error(const sim::L1Run& run, std::size_t k, double k_g);

struct InputErrorRange {
  double lo = std::numeric_limits<double>::infinity();    ///< min e_u(k)
  double hi = -std::numeric_limits<double>::infinity();   ///< max e_u(k)
  WorstCase at_lo, at_hi;  ///< where they were attained (component = −1, w = w(k) of that step)
  /// max |e_u(k)| (0 before any step).
  double max_abs() const;
  /// e_u(k) of every step of a run; returns true when it widened the range.
  bool add(const sim::L1Run& run, const Scenario& s, double k_g);
};

// ---- W (M21a) ---------------------------------------------------------------------------------

/// The bounding box of {b(θᵀx + ξ) : θ ∈ Θ, x ∈ X, ξ ∈ Ξ}, exact.
///
/// The set itself is the segment {b q : q ∈ [q_min, q_max]} with q = θᵀx + ξ (it lies along
/// b); q is bilinear in (θ, x) and linear in ξ, so its extremes are attained at vertices of
/// Θ, X and Ξ, which is where they are computed: q_max = max over the vertices of X of
/// Σ_j max(θ_lo,j x_j, θ_hi,j x_j) + ξ_hi (likewise q_min). Component i of the box is
/// b_i·[q_min, q_max] (ends swapped when b_i < 0).
struct WBox {
  QVector lo, hi;        // the box ∏[lo_i, hi_i]
  QVector halfwidth;     // max(|lo_i|, |hi_i|): the smallest origin-centred box containing it
  Rational inf;          // max_i halfwidth_i = max ‖b(θᵀx + ξ)‖∞
  Rational q_min, q_max;
  QVector x_at_q_max, theta_at_q_max, x_at_q_min, theta_at_q_min;  // attaining vertices
};
WBox compute_W(const Problem& p);

// ---- W_ℓ1 by the experiment (M21b) ---------------------------------------------------------------

struct ExperimentOptions {
  /// Steps per run; 0 = the problem's N.
  int steps = 0;
  /// Step size; 0 = the problem's r_max.
  double r_max = 0;
};

/// Every vertex x0 of X × r(k) ≡ ±r_max from k = 0 × every vertex of Θ×Ξ (an interval with
/// lo = hi contributes one value), `steps` steps each.
struct ExperimentResult {
  int runs = 0, steps = 0;
  double r_max = 0;
  double inf = 0;                   // max over runs, steps of ‖w(k)‖∞: W_ℓ1 = {‖w‖∞ <= inf}
  Eigen::VectorXd per_component;    // max |w_i(k)| (the per-component box halfwidths)
  Eigen::VectorXd lo, hi;           // signed per-component box: min / max w_i(k)
  WorstCase argmax;                 // where inf was attained
  std::vector<WorstCase> argmax_per_component;  // where per_component(i) was attained
  InputErrorRange e_u;              // the input error over the same runs: E_u = [−e_u.max_abs(), e_u.max_abs()]
};
ExperimentResult run_experiment(const DisturbanceSetup& setup, const ExperimentOptions& opt = {});

// ---- randomised estimate ------------------------------------------------------------------------

struct RandomOptions {
  /// M, the number of independent runs.
  int runs = 1000;
  /// Run i draws its inputs from a SplitMix64 stream seeded with (seed, i): any run can be
  /// replayed alone with random_scenario(setup, opt, i).
  std::uint64_t seed = 1;
  /// Confidence parameter of the scenario statement: with probability >= 1 − β over the M
  /// runs, a fresh run exceeds the observed maximum with probability <= ε = 1 − β^{1/M}.
  double beta = 1e-6;
  /// Reference: r(0) uniform in [r_lo, r_hi]; at each k >= 1, with this probability, a new
  /// level uniform in [r_lo, r_hi] (otherwise r(k) = r(k−1)). Must be in [0, 1].
  double switch_probability = 0.2;
  /// Steps per run; 0 = the problem's N.
  int steps = 0;
  /// x0 is drawn uniformly in X by rejection from its bounding box; this many rejections
  /// in a row means X is too thin for the method (std::runtime_error).
  int max_rejections = 100000;
};

struct RandomResult {
  int runs = 0, steps = 0;
  std::uint64_t seed = 0;
  double max_inf = 0;                // max over runs, steps of ‖w(k)‖∞
  Eigen::VectorXd per_component, lo, hi;
  WorstCase argmax;
  int argmax_index = -1;             // run index i: replay with random_scenario(setup, opt, i)
  double beta = 0, epsilon = 0;      // ε = 1 − β^{1/M}
  double x0_acceptance = 1;          // accepted / proposed x0 in the rejection sampler
  /// Compared with the experiment passed to run_random (−1 when none was passed):
  int runs_outside_hypercube = -1;   // runs with some ‖w(k)‖∞ > experiment.inf
  int runs_outside_box = -1;         // runs with some |w_i(k)| > experiment.per_component(i)
  InputErrorRange e_u;               // the input error over the same runs
  int runs_outside_E_u = -1;         // runs with some |e_u(k)| > experiment.e_u.max_abs()
};

/// The inputs of run i (θ_j, ξ, x0, then the reference, in that order from the stream).
Scenario random_scenario(const DisturbanceSetup& setup, const RandomOptions& opt, int index);
/// Throws std::invalid_argument on invalid options.
RandomResult run_random(const DisturbanceSetup& setup, const RandomOptions& opt,
                        const ExperimentResult* experiment = nullptr);

// ---- adversarial search ------------------------------------------------------------------------

struct AdversarialOptions {
  enum class Method {
    Auto,          // QuasiNewton
    QuasiNewton,   // projected L-BFGS with exact gradients (forward sensitivities), in parallel
    Ipopt,         // interior point, L-BFGS Hessian, central finite-difference gradients (serial: one lock)
    PatternSearch  // derivative-free compass search (always available)
  };
  Method method = Method::Auto;
  /// Targets: maximise s·w_i(k) for every component i, sign s = ±1 and step k = 0..steps−1
  /// over z = (θ, ξ, x0, r(0..k)) ∈ Θ×Ξ×X×[r_lo, r_hi]^{k+1}. 0 = the problem's N.
  int steps = 0;
  /// Also maximise s·e_u(k) (the ℓ1 layer's input error, InputErrorRange) for s = ±1 and every
  /// step: 2·steps more targets.
  bool input_error_targets = true;
  /// Per target, this many random candidates (drawn like the random estimator's runs with
  /// their own seed stream) plus the warm starts are evaluated, and local searches start
  /// from the best `starts` of them (0: the method's default, 8 for QuasiNewton, whose local
  /// searches are cheap, and 2 for Ipopt and PatternSearch).
  int screen_samples = 32;
  int starts = 0;
  std::uint64_t seed = 1;
  /// Scenarios to add to every target's candidates (their reference is cut or extended with
  /// its last value to length k+1), e.g. the experiment's and the random estimate's argmax.
  std::vector<Scenario> warm_starts;
  /// More warm starts for the input-error targets only (e.g. the experiment's e_u extremes).
  std::vector<Scenario> input_error_warm_starts;
  /// Random candidates: reference switching probability and x0 rejection limit, as in
  /// RandomOptions.
  double switch_probability = 0.2;
  int max_rejections = 100000;
  /// Ipopt: iteration limit and convergence tolerance ("tol") per local solve.
  int max_iterations = 40;
  double tolerance = 1e-8;
  /// QuasiNewton: iteration limit per local search and the convergence test on the projected
  /// gradient (∞-norm in coordinates scaled to the unit box, relative to max(1, |f|)).
  int lbfgs_max_iterations = 100;
  double lbfgs_tolerance = 1e-9;
  /// Threads for the targets (QuasiNewton and PatternSearch; Ipopt runs in one): 0 = all
  /// (OpenMP's default). The result does not depend on it: every target is searched alone
  /// and the results are combined in target order.
  int threads = 0;
  /// Central finite-difference step for the gradient, as a fraction of each variable's
  /// interval width (the simulation is piecewise smooth: projection and clipping are kinks).
  double fd_relative_step = 1e-6;
  /// PatternSearch: initial and final step as fractions of each variable's width, and the
  /// evaluation budget per local search.
  double pattern_initial_step = 0.25;
  double pattern_min_step = 1e-7;
  int pattern_max_evaluations = 3000;
  /// After each Ipopt solve: variables within polish_snap_fraction × width of a bound are
  /// tried on the bound (the maximisers are often vertices, which an interior-point method
  /// only approaches), then a compass search from polish_initial_step × width with
  /// polish_max_evaluations evaluations. 0 evaluations switches the polish off. QuasiNewton
  /// polishes its results the same way with at most 20 compass evaluations.
  double polish_snap_fraction = 1e-3;
  double polish_initial_step = 1e-3;
  int polish_max_evaluations = 200;
};

struct AdversarialResult {
  std::string method;     // "projected-lbfgs", "ipopt" or "pattern-search"
  /// Largest ‖w(j)‖∞ of a plain-double re-simulation (simulate_scenario) of a reported
  /// scenario: re-simulating worst.scenario gives exactly worst.w at worst.step.
  double max_inf = 0;
  WorstCase worst;
  Eigen::VectorXd per_component, lo, hi;  // over all re-simulated local-search results
  /// max_inf_per_step(k): the largest ‖w(k)‖∞ among the re-simulated results (all targets).
  Eigen::VectorXd max_inf_per_step;
  int targets = 0, local_searches = 0;
  long evaluations = 0;   // simulations run (including finite differences; an exact gradient counts as one)
  /// Ipopt: solves ending Solve_Succeeded/Acceptable vs otherwise. QuasiNewton: searches whose
  /// stationarity test held (projected gradient or no further gain) vs those that stopped at
  /// the iteration limit or found no ascent step (at a kink). PatternSearch: 0, 0.
  int solver_converged = 0, solver_other = 0;
  int threads = 1;        // threads the targets ran on
  InputErrorRange e_u;    // the input error over all re-simulated results (all targets)
};

/// True when the library was built with Ipopt.
bool ipopt_available();
/// Throws std::invalid_argument on invalid options or Method::Ipopt without Ipopt.
AdversarialResult run_adversarial(const DisturbanceSetup& setup, const AdversarialOptions& opt = {});

// ---- everything at once ---------------------------------------------------------------------------

struct DisturbanceOptions {
  ExperimentOptions experiment;
  RandomOptions random;
  AdversarialOptions adversarial;
  bool run_random = true;
  bool run_adversarial = true;
  /// Add the experiment's and the random estimate's worst cases to adversarial.warm_starts.
  bool warm_start_adversarial = true;
};

struct DisturbanceReport {
  WBox W;
  ExperimentResult experiment;
  bool has_random = false, has_adversarial = false;
  RandomResult random;
  AdversarialResult adversarial;
  double seconds_experiment = 0, seconds_random = 0, seconds_adversarial = 0;
  /// The stronger estimates against the experiment's W_ℓ1 = {‖w‖∞ <= experiment.inf}.
  bool random_outside_experiment() const;
  bool adversarial_outside_experiment() const;
  /// The same for the input error against the experiment's E_u.
  bool random_outside_experiment_E_u() const;
  bool adversarial_outside_experiment_E_u() const;
};
DisturbanceReport estimate_disturbances(const Problem& p, const DisturbanceOptions& opt = {});
/// The same with the ℓ1 loop already derived (design::Design::loop), so it is derived once.
DisturbanceReport estimate_disturbances(const Problem& p, const DisturbanceSetup& setup,
                                        const DisturbanceOptions& opt = {});

}  // namespace tubecert::eval
