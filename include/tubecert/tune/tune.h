// The design search of `tubecert tune` (docs/tune.md): a few problem-file keys varied over
// ranges, every candidate design gated by certify::certify, one objective optimised (or the
// Pareto front of two).
//
// Search. Derivative-free, because the objectives are set volumes and counts: the shipped
// design first, then a global stage (a Halton sequence over the unit cube of the varied keys,
// shifted by a SplitMix64 stream of the seed: Cranley–Patterson rotation), then a local stage
// (a compass search from the best accepted candidate: all 2d neighbours at step h in one batch,
// move to the best that improves, else halve h; when h falls below Options::min_step another
// compass search starts from the best accepted candidate away from the earlier ones; budget
// left when there is none goes to more global points). Candidates of one batch run in parallel; the
// next batch depends only on the results of the previous ones, in candidate order, so the
// result is the same for any number of threads. The budget counts evaluated candidates
// (the shipped design among them); a candidate whose values, rounded as they are written
// (5 significant digits, integers for H), repeat an earlier one is not evaluated again.
//
// Gate. A candidate is accepted when every check line that concerns the chosen model holds:
// the premises of the ℓ1 theory (λθ < 1, A2), the chosen model's tube fits and every set
// certificate of it holds (the plant input in the tube among them), its disturbance-set checks
// (W_ℓ1 and E_u against the (M21b) experiment for rmpc_l1), proofs-check, and with the sweep
// the chosen tube controller's trajectory certificates (u(k) ∈ U at every step) and validation;
// with Gate::All every line of the certify run. Findings (the random and adversarial
// estimators, a given W against the (M21a) box) never reject. A candidate that fails is kept with
// the reason (its first failing line and detail, or the validation or limit message).
//
// What a result guarantees: the chosen design passed the gate (and the CLI re-runs the full
// certify on it), not that it is the global optimum of the objective over the box.
#pragma once

#include <chrono>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "tubecert/certify/certify.h"
#include "tubecert/io/tune_section.h"

namespace tubecert::tune {

enum class Objective { KhVolume, FeasibleFraction, Gamma0, ModelingError, WL1 };

/// The objective's name in tune_objective_names() order ("kh_volume", …).
std::string objective_name(Objective o);
/// Parses a name of io::tune_objective_names().
std::optional<Objective> parse_objective(const std::string& name);
/// Maximised (vol K_H, the feasible fraction) or minimised (γ0*, (M18), W_ℓ1).
bool maximised(Objective o);
/// A short title with the model where it depends on one, e.g. "vol K_H (RMPC-L1)".
std::string objective_title(Objective o, const std::string& model_key);
/// Whether the objective needs the grid sweep.
bool needs_sweep(Objective o);

enum class Gate { Model, All };

struct Options {
  std::vector<io::TuneRange> vary;
  std::vector<Objective> objectives = {Objective::KhVolume};  ///< one, or two for the Pareto front
  std::string model = "rmpc_l1";                             ///< rmpc or rmpc_l1
  Gate gate = Gate::Model;
  int budget = 60;  ///< candidates evaluated, the shipped design included
  std::uint64_t seed = 1;
  /// Candidates evaluated at once (0: the hardware's threads). Each candidate's sweep then runs
  /// on one thread (with threads = 1, on `sweep_threads`).
  int threads = 0;
  int sweep_threads = 0;
  /// The share of the budget (after the shipped design) spent on the global stage in the
  /// single-objective mode; the two-objective mode spends it all there.
  double global_fraction = 0.5;
  /// The compass search stops when its step falls below this (in unit-cube coordinates).
  double min_step = 1.0 / 256;
  /// Run the sweep for every candidate even when no objective needs it (its lines then gate).
  bool sweep = false;
  /// The adversarial W_ℓ1 search in every candidate's certify (off: faster; findings only).
  bool adversarial = false;
  /// No candidate starts after this (none: no deadline).
  std::optional<std::chrono::steady_clock::time_point> deadline;
  design::DesignOptions design;
  SetBundleOptions sets;
  /// After each candidate: (done, budget, accepted so far, the best objective so far). Called
  /// from the worker threads one at a time; may be empty.
  std::function<void(int, int, int, std::optional<double>)> progress;
};

enum class Status { Accepted, Rejected, Invalid, Error, NotRun };
/// "accepted", "rejected" (a gate line failed), "invalid" (the problem check refused the values),
/// "error" (a limit or a numerical failure), "not_run" (the deadline came first).
std::string status_name(Status s);

struct Candidate {
  int index = 0;
  std::string stage;  ///< "shipped", "global" or "local"
  /// One value per varied key (Options::vary order), exact, as written into the problem file;
  /// none for the shipped design's keys that it does not define (e.g. poles of a first-order filter).
  std::vector<std::optional<Rational>> values;
  bool in_box = true;  ///< every value defined and inside its range (the shipped design may not be)
  Status status = Status::NotRun;
  std::string reason;  ///< why it is not accepted ("" when accepted)
  std::string failed_line;  ///< the name of the gate line that failed (rejected candidates)
  /// One per objective, when the candidate's certify run computed it (also for rejected ones).
  std::vector<std::optional<double>> objectives;
  /// For the table: λθ, γ0*, vol K_H of both models (when their tube fits), the grid fraction.
  std::optional<double> lambda_theta, gamma0_star, kh_rmpc, kh_rmpc_l1;
  std::size_t checks = 0, failed = 0, findings = 0;
  double seconds = 0;
};

struct Result {
  Options options;
  std::vector<Candidate> candidates;  ///< in evaluation order (index = position)
  std::optional<int> best;            ///< the single-objective optimum among the accepted (in the box)
  std::vector<int> pareto;            ///< two objectives: the non-dominated accepted, by the first objective
  bool stopped_by_deadline = false;
  /// Candidates of the last batch that had not started when the deadline came: not evaluated and
  /// not listed (a candidate that started and was stopped is listed, as not_run).
  int not_started = 0;
  double seconds = 0;
  std::size_t accepted() const;
};

/// The design space's values for a key in `p`, when `p` defines it.
std::optional<Rational> value_of(const Problem& p, const io::TuneKey& key);

/// `base` with the values set (nullopt: left as it is). Not validated. Poles set the all-pole
/// filter Π (1 − p_i)/(z − p_i) as a state-space cascade (every pole index 0..m−1 must be given).
Problem apply(const Problem& base, const std::vector<io::TuneRange>& vary,
              const std::vector<std::optional<Rational>>& values);

/// The checks of a set of ranges on `base` (a pole index list without gaps, no key twice, no scale
/// and diagonal of the same matrix at once) as InputError naming `where`.
void check_space(const Problem& base, const std::vector<io::TuneRange>& vary, const std::string& file,
                 const std::string& where);

/// The search. Throws InputError for bad options (no key, a budget < 1, a model or objective that
/// does not fit the problem); a candidate's failure is its status, never an exception.
Result search(const Problem& base, const Options& options);

/// The certify options a candidate of `options` is gated with.
certify::Options candidate_certify_options(const Options& options);

/// Whether `line` concerns the chosen model or both (Gate::Model keeps those).
bool gate_keeps(const eval::CheckLine& line, const std::string& model_key);
/// The first line that fails the gate, when one does.
const eval::CheckLine* first_gate_failure(const std::vector<eval::CheckLine>& lines, Gate gate,
                                          const std::string& model_key);

/// The objective's value in a certify report, when it was computed.
std::optional<double> objective_value(Objective o, const certify::Report& report, const std::string& model_key);

}  // namespace tubecert::tune
