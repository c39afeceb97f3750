// The design search of tubecert::tune (tune/tune.h): candidates, the gate, the global and the
// local stage.
#include <algorithm>
#include <cmath>
#include <map>
#include <mutex>
#include <new>

#include "tubecert/control/controllers.h"
#include "tubecert/geometry/sum_volume.h"
#include "tubecert/limits.h"
#include "tubecert/tune/tune.h"
#include "parallel_for.h"
#include "tune/space_internal.h"

namespace tubecert::tune {

// ---- objectives --------------------------------------------------------------------------------

std::string objective_name(Objective o) {
  switch (o) {
    case Objective::KhVolume: return "kh_volume";
    case Objective::FeasibleFraction: return "feasible_fraction";
    case Objective::Gamma0: return "gamma0";
    case Objective::ModelingError: return "modeling_error";
    case Objective::WL1: return "w_l1";
  }
  return "";
}

std::optional<Objective> parse_objective(const std::string& name) {
  for (Objective o : {Objective::KhVolume, Objective::FeasibleFraction, Objective::Gamma0, Objective::ModelingError,
                      Objective::WL1})
    if (objective_name(o) == name) return o;
  return std::nullopt;
}

bool maximised(Objective o) { return o == Objective::KhVolume || o == Objective::FeasibleFraction; }

bool needs_sweep(Objective o) { return o == Objective::FeasibleFraction; }

namespace {
std::string controller_title(const std::string& model_key) { return model_key == "rmpc" ? "RMPC" : "RMPC-L1"; }
control::ControllerKind controller_kind(const std::string& model_key) {
  return model_key == "rmpc" ? control::ControllerKind::Rmpc : control::ControllerKind::RmpcL1;
}
}  // namespace

std::string objective_title(Objective o, const std::string& model_key) {
  switch (o) {
    case Objective::KhVolume: return "vol K_H (" + controller_title(model_key) + ")";
    case Objective::FeasibleFraction: return "plant-feasible grid fraction (" + controller_title(model_key) + ")";
    case Objective::Gamma0: return "gamma0* (M13)";
    case Objective::ModelingError: return "modeling-error bound (M18)";
    case Objective::WL1: return "W_l1 estimate max ||w(k)||inf (M21b)";
  }
  return "";
}

std::string status_name(Status s) {
  switch (s) {
    case Status::Accepted: return "accepted";
    case Status::Rejected: return "rejected";
    case Status::Invalid: return "invalid";
    case Status::Error: return "error";
    case Status::NotRun: return "not_run";
  }
  return "";
}

std::size_t Result::accepted() const {
  return static_cast<std::size_t>(std::count_if(candidates.begin(), candidates.end(),
                                                [](const Candidate& c) { return c.status == Status::Accepted; }));
}

// ---- the gate ----------------------------------------------------------------------------------

bool gate_keeps(const eval::CheckLine& line, const std::string& model_key) {
  const std::string& n = line.name;
  const auto starts = [&](const char* prefix) { return n.rfind(prefix, 0) == 0; };
  // Whose line it is: the sets, sweep and trajectory lines name their model; W_ℓ1 and E_u belong
  // to the ℓ1 model, a given W to the model without the ℓ1 layer; the rest (the premises of the
  // theory, proofs-check, run logs) to both.
  std::string owner;
  if (starts("sets rmpc_l1:") || starts("sweep RMPC-L1:") || starts("trajectory RMPC-L1 ") || starts("W_l1") ||
      starts("E_u"))
    owner = "rmpc_l1";
  else if (starts("sets rmpc:") || starts("sweep RMPC:") || starts("trajectory RMPC ") || starts("W "))
    owner = "rmpc";
  return owner.empty() || owner == model_key;
}

const eval::CheckLine* first_gate_failure(const std::vector<eval::CheckLine>& lines, Gate gate,
                                          const std::string& model_key) {
  for (const eval::CheckLine& c : lines) {
    if (c.holds || c.finding_only) continue;
    if (gate == Gate::All || gate_keeps(c, model_key)) return &c;
  }
  return nullptr;
}

namespace {

std::optional<double> kh_volume(const certify::Report& rep, design::ModelId which, bool compute_enclosure) {
  if (!rep.sets[which].fits()) return std::nullopt;
  if (rep.metrics) {
    const bool rmpc = which == design::ModelId::Rmpc;
    const auto& bounds = rmpc ? rep.metrics->K_H_bounds_rmpc : rep.metrics->K_H_bounds_rmpc_l1;
    if (bounds) return bounds->lo;  // n >= 3: the proven lower end
    const auto& area = rmpc ? rep.metrics->area_K_H_rmpc : rep.metrics->area_K_H_rmpc_l1;
    if (area) return area;
  }
  const SetBundle& b = rep.sets[which].sets;
  if (b.explicit_sets) return to_double(b.K_H.volume());
  if (compute_enclosure && b.Z_zonotope && !b.K_bar.empty()) return sum_volume(b.K_bar.back(), *b.Z_zonotope).lo;
  return std::nullopt;
}

}  // namespace

std::optional<double> objective_value(Objective o, const certify::Report& rep, const std::string& model_key) {
  switch (o) {
    case Objective::KhVolume: return kh_volume(rep, model_key == "rmpc" ? design::ModelId::Rmpc : design::ModelId::RmpcL1, true);
    case Objective::FeasibleFraction: {
      if (!rep.sweep || rep.sweep->n_grid <= 0) return std::nullopt;
      const eval::ControllerSweep* s = rep.sweep->find(controller_kind(model_key));
      if (!s) return std::nullopt;
      const auto feasible = std::count_if(s->points.begin(), s->points.end(),
                                          [](const eval::PointOutcome& p) { return p.feasible; });
      return static_cast<double>(feasible) / static_cast<double>(rep.sweep->n_grid);
    }
    case Objective::Gamma0: return rep.bounds.gamma0_star.value;
    case Objective::ModelingError: return rep.bounds.modeling_error.total.value;
    case Objective::WL1: return rep.disturbance.experiment.inf;
  }
  return std::nullopt;
}

certify::Options candidate_certify_options(const Options& o) {
  certify::Options co;
  co.design = o.design;
  co.sets = o.sets;
  co.adversarial = o.adversarial;
  bool sweep = o.sweep;
  for (Objective ob : o.objectives) sweep = sweep || needs_sweep(ob);
  co.sweep = sweep;
  // The model gate reads only the chosen model's lines: its tube controller alone is swept.
  if (o.gate == Gate::Model) co.tube_controllers = {controller_kind(o.model)};
  co.threads = o.threads == 1 ? o.sweep_threads : 1;
  return co;
}

// ---- the search --------------------------------------------------------------------------------

namespace {

using Clock = std::chrono::steady_clock;
const char* const kNotStarted = "the search's time limit was reached before this candidate started";
using Values = std::vector<std::optional<Rational>>;

std::string values_key(const Values& v) {
  std::string s;
  for (const auto& x : v) s += (x ? x->get_str() : std::string("-")) + ";";
  return s;
}

// SplitMix64 (Steele, Lea, Flood 2014): the seed's stream of shifts.
struct SplitMix64 {
  std::uint64_t state;
  std::uint64_t next() {
    std::uint64_t z = (state += 0x9e3779b97f4a7c15ULL);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
  }
  double uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }
};

constexpr int kPrimes[] = {2, 3, 5, 7, 11, 13, 17, 19, 23, 29, 31, 37, 41, 43, 47, 53, 59, 61, 67, 71, 73, 79, 83, 89, 97};

double radical_inverse(std::uint64_t i, int base) {
  double f = 1, r = 0;
  while (i > 0) {
    f /= base;
    r += f * static_cast<double>(i % static_cast<std::uint64_t>(base));
    i /= static_cast<std::uint64_t>(base);
  }
  return r;
}

// Whether a is better than b for objective o (both present).
bool better(Objective o, double a, double b) { return maximised(o) ? a > b : a < b; }

class Searcher {
 public:
  Searcher(const Problem& base, const Options& o) : base_(base), o_(o), co_(candidate_certify_options(o)) {
    res_.options = o;
    threads_ = tubecert::detail::resolve_threads(o.threads);
  }

  Result run() {
    const auto start = Clock::now();
    const int budget = o_.budget;
    // The shipped design.
    {
      Values v;
      bool in_box = true;
      for (const io::TuneRange& r : o_.vary) {
        v.push_back(value_of(base_, r.key));
        in_box = in_box && v.back() && *v.back() >= r.lo && *v.back() <= r.hi;
      }
      evaluate_batch({{"shipped", v, in_box}});
    }
    const bool pareto = o_.objectives.size() == 2;
    const int after_shipped = budget - 1;
    const int n_global =
        pareto ? after_shipped : std::max(std::min(after_shipped, 1), static_cast<int>(after_shipped * o_.global_fraction));
    global_stage(n_global);
    if (!pareto) local_stage();
    // Whatever budget the local stage left (it stops when its step is small): more global points.
    if (remaining() > 0 && !deadline_passed()) global_stage(remaining());
    if (remaining() > 0 && deadline_passed()) res_.stopped_by_deadline = true;
    finish();
    res_.seconds = std::chrono::duration<double>(Clock::now() - start).count();
    return std::move(res_);
  }

 private:
  struct Request {
    std::string stage;
    Values values;
    bool in_box = true;
  };

  int remaining() const { return o_.budget - static_cast<int>(res_.candidates.size()); }
  bool deadline_passed() const { return o_.deadline && Clock::now() >= *o_.deadline; }

  // Evaluates the requests that are new (a repeat returns the earlier candidate), at most the
  // remaining budget, in parallel; returns each request's candidate index (-1: over the budget).
  std::vector<int> evaluate_batch(const std::vector<Request>& requests) {
    std::vector<int> index(requests.size(), -1);
    std::vector<std::size_t> fresh;
    for (std::size_t k = 0; k < requests.size(); ++k) {
      const std::string key = values_key(requests[k].values);
      if (const auto it = seen_.find(key); it != seen_.end()) {
        index[k] = it->second;
        continue;
      }
      if (remaining() - static_cast<int>(fresh.size()) <= 0) continue;
      const int id = static_cast<int>(res_.candidates.size() + fresh.size());
      seen_[key] = id;
      index[k] = id;
      fresh.push_back(k);
    }
    const std::size_t first = res_.candidates.size();
    res_.candidates.resize(first + fresh.size());
    tubecert::detail::parallel_for(static_cast<int>(fresh.size()), threads_, [&](int j) {
      const Request& rq = requests[fresh[static_cast<std::size_t>(j)]];
      Candidate c = evaluate(static_cast<int>(first) + j, rq);
      const std::lock_guard<std::mutex> lock(progress_mutex_);
      res_.candidates[first + static_cast<std::size_t>(j)] = std::move(c);
      report_progress(res_.candidates[first + static_cast<std::size_t>(j)]);
    });
    if (std::any_of(res_.candidates.begin() + static_cast<std::ptrdiff_t>(first), res_.candidates.end(),
                    [](const Candidate& c) { return c.status == Status::NotRun; }))
      res_.stopped_by_deadline = true;
    // Those that never started are dropped from the list (and counted); the search ends here,
    // so the others are renumbered in order.
    if (res_.stopped_by_deadline) {
      std::vector<Candidate> kept;
      std::vector<int> new_index(res_.candidates.size(), -1);
      for (Candidate& c : res_.candidates) {
        if (c.status == Status::NotRun && c.reason == kNotStarted) {
          ++res_.not_started;
          continue;
        }
        new_index[static_cast<std::size_t>(c.index)] = static_cast<int>(kept.size());
        c.index = static_cast<int>(kept.size());
        kept.push_back(std::move(c));
      }
      res_.candidates = std::move(kept);
      for (int& i : index) i = i < 0 ? -1 : new_index[static_cast<std::size_t>(i)];
      seen_.clear();
    }
    return index;
  }

  void report_progress(const Candidate& c) {
    ++done_;
    if (c.status == Status::Accepted) {
      ++accepted_;
      const Objective ob = o_.objectives[0];
      if (c.objectives[0] && (!best_so_far_ || better(ob, *c.objectives[0], *best_so_far_)))
        best_so_far_ = c.objectives[0];
    }
    if (o_.progress) o_.progress(done_, o_.budget, accepted_, best_so_far_);
  }

  Candidate evaluate(int index, const Request& rq) const {
    Candidate c;
    c.index = index;
    c.stage = rq.stage;
    c.values = rq.values;
    c.in_box = rq.in_box;
    c.objectives.assign(o_.objectives.size(), std::nullopt);
    if (deadline_passed()) {
      c.status = Status::NotRun;
      c.reason = kNotStarted;
      return c;
    }
    const auto t0 = Clock::now();
    try {
      Problem p = apply(base_, o_.vary, rq.values);
      p.source_file.clear();  // the messages of a candidate name the key, not the original file
      validate_problem(p);
      const certify::Report rep = certify::certify(p, co_);
      c.lambda_theta = rep.bounds.lambda_theta;
      c.gamma0_star = rep.bounds.gamma0_star.value;
      c.kh_rmpc = kh_volume(rep, design::ModelId::Rmpc, false);
      c.kh_rmpc_l1 = kh_volume(rep, design::ModelId::RmpcL1, false);
      for (std::size_t k = 0; k < o_.objectives.size(); ++k)
        c.objectives[k] = objective_value(o_.objectives[k], rep, o_.model);
      c.checks = rep.checks.size();
      c.failed = eval::count_failed(rep.checks);
      c.findings = eval::count_findings(rep.checks);
      if (const eval::CheckLine* f = first_gate_failure(rep.checks, o_.gate, o_.model)) {
        c.status = Status::Rejected;
        c.reason = f->name + ": " + f->detail;
        c.failed_line = f->name;
      } else if (std::any_of(c.objectives.begin(), c.objectives.end(), [](const auto& v) { return !v; })) {
        c.status = Status::Rejected;
        c.reason = "the objective was not computed";
      } else {
        c.status = Status::Accepted;
      }
    } catch (const InputError& e) {
      c.status = Status::Invalid;
      c.reason = e.what();
    } catch (const LimitError& e) {
      c.status = deadline_passed() || time_limit_reached() ? Status::NotRun : Status::Error;
      c.reason = std::string(c.status == Status::NotRun ? "stopped by the time limit: " : "limit: ") + e.what();
    } catch (const std::bad_alloc&) {
      throw;  // the memory limit ends the run
    } catch (const std::exception& e) {
      c.status = Status::Error;
      c.reason = e.what();
    }
    c.seconds = std::chrono::duration<double>(Clock::now() - t0).count();
    return c;
  }

  std::vector<double> unit_point(std::uint64_t i) {
    if (shift_.empty()) {
      SplitMix64 g{o_.seed};
      for (std::size_t d = 0; d < o_.vary.size(); ++d) shift_.push_back(g.uniform());
    }
    std::vector<double> u(o_.vary.size());
    for (std::size_t d = 0; d < u.size(); ++d) {
      const double h = radical_inverse(i, kPrimes[d % (sizeof kPrimes / sizeof kPrimes[0])]);
      u[d] = std::fmod(h + shift_[d], 1.0);
    }
    return u;
  }

  Values values_at(const std::vector<double>& u) const {
    Values v;
    for (std::size_t d = 0; d < u.size(); ++d) v.push_back(detail::value_at(o_.vary[d], u[d]));
    return v;
  }

  // `count` new Halton points (fewer when the rounding makes too many of them repeat).
  void global_stage(int count) {
    if (count <= 0 || deadline_passed()) return;
    std::vector<Request> batch;
    std::map<std::string, bool> in_batch;
    for (int tries = 0; static_cast<int>(batch.size()) < count && tries < 4 * count + 16; ++tries) {
      const Values v = values_at(unit_point(halton_next_++));
      const std::string key = values_key(v);
      if (seen_.count(key) || in_batch.count(key)) continue;
      in_batch[key] = true;
      batch.push_back({"global", v, true});
    }
    evaluate_batch(batch);
  }

  // The best accepted candidate in the box for the first objective (lowest index on ties).
  std::optional<int> best_index() const {
    std::optional<int> best;
    const Objective ob = o_.objectives[0];
    for (const Candidate& c : res_.candidates) {
      if (c.status != Status::Accepted || !c.in_box || !c.objectives[0]) continue;
      if (!best || better(ob, *c.objectives[0], *res_.candidates[static_cast<std::size_t>(*best)].objectives[0]))
        best = c.index;
    }
    return best;
  }

  // The coordinates of a candidate in the unit cube (undefined values at 0).
  std::vector<double> unit_of(const Candidate& c) const {
    std::vector<double> u(o_.vary.size(), 0.0);
    for (std::size_t d = 0; d < u.size(); ++d)
      if (c.values[d]) u[d] = detail::unit_of(o_.vary[d], *c.values[d]);
    return u;
  }

  // Compass searches while the budget lasts: the first from the best accepted candidate, each
  // further one (after the previous one's step fell below min_step) from the best accepted
  // candidate farther than 0.15 in every-coordinate distance from where the earlier ones started
  // and ended (the objectives are rugged: set volumes have kinks where a facet appears).
  void local_stage() {
    std::vector<std::vector<double>> visited;
    while (remaining() > 0 && !deadline_passed()) {
      std::optional<int> start;
      const Objective ob = o_.objectives[0];
      for (const Candidate& c : res_.candidates) {
        if (c.status != Status::Accepted || !c.in_box || !c.objectives[0]) continue;
        const std::vector<double> u = unit_of(c);
        bool far = true;
        for (const auto& v : visited) {
          double dist = 0;
          for (std::size_t d = 0; d < u.size(); ++d) dist = std::max(dist, std::abs(u[d] - v[d]));
          far = far && dist > 0.15;
        }
        if (!far) continue;
        if (!start || better(ob, *c.objectives[0], *res_.candidates[static_cast<std::size_t>(*start)].objectives[0]))
          start = c.index;
      }
      if (!start) return;
      visited.push_back(unit_of(res_.candidates[static_cast<std::size_t>(*start)]));
      const int end = compass(*start);
      visited.push_back(unit_of(res_.candidates[static_cast<std::size_t>(end)]));
    }
  }

  // Compass search from candidate `from`: poll ±h along every coordinate in one batch; move to
  // the best poll point that improves, otherwise halve h. Returns where it ended.
  int compass(int from) {
    std::optional<int> centre = from;
    const Objective ob = o_.objectives[0];
    double h = 0.25;
    while (remaining() > 0 && h >= o_.min_step && !deadline_passed()) {
      const Candidate& cc = res_.candidates[static_cast<std::size_t>(*centre)];
      const Values centre_values = cc.values;
      const double centre_value = *cc.objectives[0];
      std::vector<Request> polls;
      for (std::size_t d = 0; d < o_.vary.size(); ++d) {
        const io::TuneRange& r = o_.vary[d];
        for (int sign : {+1, -1}) {
          Values v = centre_values;
          if (r.key.integer()) {
            const Rational range = r.hi - r.lo;
            const long step = std::max(1L, std::lround(h * to_double(range)));
            v[d] = std::clamp(Rational(*centre_values[d] + sign * step), r.lo, r.hi);
          } else {
            v[d] = detail::value_at(r, detail::unit_of(r, *centre_values[d]) + sign * h);
          }
          if (*v[d] == *centre_values[d]) continue;
          polls.push_back({"local", v, true});
        }
      }
      if (polls.empty()) {
        h /= 2;
        continue;
      }
      const std::vector<int> ids = evaluate_batch(polls);
      std::optional<int> move;
      double move_value = centre_value;
      for (int id : ids) {
        if (id < 0) continue;
        const Candidate& c = res_.candidates[static_cast<std::size_t>(id)];
        if (c.status != Status::Accepted || !c.objectives[0]) continue;
        if (better(ob, *c.objectives[0], move_value)) {
          move = id;
          move_value = *c.objectives[0];
        }
      }
      if (move)
        centre = move;
      else
        h /= 2;
    }
    return *centre;
  }

  void finish() {
    if (o_.objectives.size() == 1) {
      res_.best = best_index();
      return;
    }
    // The Pareto front of the accepted candidates in the box.
    std::vector<int> ok;
    for (const Candidate& c : res_.candidates)
      if (c.status == Status::Accepted && c.in_box && c.objectives[0] && c.objectives[1]) ok.push_back(c.index);
    const auto dominates = [&](const Candidate& a, const Candidate& b) {
      bool strictly = false;
      for (std::size_t k = 0; k < 2; ++k) {
        const double x = *a.objectives[k], y = *b.objectives[k];
        if (better(o_.objectives[k], y, x)) return false;
        if (better(o_.objectives[k], x, y)) strictly = true;
      }
      return strictly;
    };
    for (int i : ok) {
      bool dominated = false;
      for (int j : ok)
        if (j != i && dominates(res_.candidates[static_cast<std::size_t>(j)], res_.candidates[static_cast<std::size_t>(i)]))
          dominated = true;
      if (!dominated) res_.pareto.push_back(i);
    }
    std::sort(res_.pareto.begin(), res_.pareto.end(), [&](int a, int b) {
      const double x = *res_.candidates[static_cast<std::size_t>(a)].objectives[0];
      const double y = *res_.candidates[static_cast<std::size_t>(b)].objectives[0];
      return x != y ? x < y : a < b;
    });
  }

  const Problem& base_;
  const Options& o_;
  const certify::Options co_;
  Result res_;
  int threads_ = 1;
  std::map<std::string, int> seen_;
  std::vector<double> shift_;
  std::uint64_t halton_next_ = 1;
  std::mutex progress_mutex_;
  int done_ = 0, accepted_ = 0;
  std::optional<double> best_so_far_;
};

}  // namespace

Result search(const Problem& base, const Options& o) {
  if (o.budget < 1) throw InputError("", "budget", "a budget of at least 1 candidate", std::to_string(o.budget));
  if (o.objectives.empty() || o.objectives.size() > 2)
    throw InputError("", "objective", "one objective, or two for the Pareto front",
                     std::to_string(o.objectives.size()) + " objectives");
  if (o.objectives.size() == 2 && o.objectives[0] == o.objectives[1])
    throw InputError("", "objective", "two different objectives", objective_name(o.objectives[0]) + " twice");
  if (o.model != "rmpc" && o.model != "rmpc_l1") throw InputError("", "model", "rmpc or rmpc_l1", o.model);
  if (o.vary.size() > sizeof kPrimes / sizeof kPrimes[0])
    throw InputError("", "vary", "at most 25 keys", std::to_string(o.vary.size()) + " keys");
  check_space(base, o.vary, "", "vary");
  return Searcher(base, o).run();
}

}  // namespace tubecert::tune
