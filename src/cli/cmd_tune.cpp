// tubecert tune FILE --vary KEYS --objective NAME [--budget N] [--out DIR]: the design search
// under certificates (docs/tune.md). The search is tune::search; this file resolves the options
// against the problem file's tune: section, bounds the search by --time-limit, runs the full
// certify on the chosen design and writes the outputs.
#include <fmt/format.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>

#include "cli/command.h"
#include "cli/evaluation.h"
#include "cli/options.h"
#include "io/json_envelope.h"
#include "io/json_util.h"
#include "tubecert/io/tune_section.h"
#include "tubecert/io/user_number.h"
#include "tubecert/limits.h"
#include "tubecert/tune/report.h"
#include "tubecert/tune/tune.h"

namespace tubecert::cli {
namespace {

struct TuneArgs {
  std::string file;
  std::vector<std::string> vary;  // --vary, repeatable, each a comma-separated list
  std::string objective;          // --objective NAME or NAME,NAME
  std::string model;              // --model
  std::string gate = "model";     // --gate model|all
  std::int64_t budget = 0;        // 0: not given
  bool budget_given = false;
  std::int64_t seed = 0;
  bool seed_given = false;
  int threads = 0;
  bool sweep = false;
  bool adversarial = false;
  std::vector<std::string> argv;  // the invocation, for the tuned file's header
};

// The share of --time-limit the search may use; the rest is for the full certify run.
constexpr double kSearchShare = 0.75;

std::string status_word(const eval::CheckLine& c) { return c.holds ? "PASS" : c.finding_only ? "FINDING" : "FAIL"; }

// The full run as `tubecert certify` prints it.
std::string certify_text(const certify::Report& rep) {
  std::string s;
  for (const eval::CheckLine& c : rep.checks) s += fmt::format("{:<8} {}: {}\n", status_word(c), c.name, c.detail);
  s += fmt::format("certify {}: {} checks, {} failed, {} findings (findings fail only with --strict); ",
                   rep.passed() ? "PASSED" : "FAILED", rep.checks.size(), eval::count_failed(rep.checks),
                   eval::count_findings(rep.checks));
  for (const auto& [stage, sec] : rep.timings) s += fmt::format("{} {:.2f} s ", stage, sec);
  return s + "\n";
}

// The full run as `tubecert certify --json` writes it (docs/schema/certify.schema.json).
std::string certify_json(const certify::Report& rep, const std::string& problem_file) {
  nlohmann::json j;
  io::put_envelope(j, "certify", rep.problem.name, problem_file);
  j["strict"] = rep.strict;
  j["passed"] = rep.passed();
  nlohmann::json checks = nlohmann::json::array();
  for (const eval::CheckLine& c : rep.checks)
    checks.push_back({{"name", c.name}, {"holds", c.holds}, {"finding_only", c.finding_only}, {"detail", c.detail}});
  j["checks"] = checks;
  nlohmann::json t = nlohmann::json::object();
  for (const auto& [stage, sec] : rep.timings) t[stage] = sec;
  j["timings"] = t;
  return io::dump_json(j, 2) + "\n";
}

// The progress line on stderr, when it is a terminal.
std::function<void(int, int, int, std::optional<double>)> progress_line() {
  if (!isatty(STDERR_FILENO)) return {};
  return [](int done, int total, int accepted, std::optional<double> best) {
    std::fprintf(stderr, "\rtune: %d/%d candidates, %d accepted, best %s   ", done, total, accepted,
                 best ? fmt::format("{:.6g}", *best).c_str() : "-");
    if (done >= total) std::fprintf(stderr, "\n");
    std::fflush(stderr);
  };
}

// The ranges of the search: --vary (with ranges, or keys whose ranges the tune: section gives),
// else the tune: section's.
std::vector<io::TuneRange> resolve_vary(const TuneArgs& a, const io::ProblemWithTune& pt) {
  std::vector<io::TuneRange> out;
  if (a.vary.empty()) {
    if (pt.tune.vary.empty())
      throw InputError("", "--vary",
                       "the keys to vary: --vary KEY=LO:HI (e.g. --vary omega=0.5:1.5,mpc.R=0.01:1), or a tune.vary "
                       "section in the problem file (docs/problem-file.md \"tune\")",
                       "neither");
    return pt.tune.vary;
  }
  for (const std::string& text : a.vary) {
    for (const io::VaryItem& item : io::parse_vary_option(text, pt.problem.n())) {
      for (const io::TuneRange& r : out)
        if (r.key == item.key) throw InputError("", "--vary", "each key once", item.key.name() + " twice");
      if (item.range) {
        out.push_back(*item.range);
        continue;
      }
      const io::TuneRange* from_file = nullptr;
      for (const io::TuneRange& r : pt.tune.vary)
        if (r.key == item.key) from_file = &r;
      if (!from_file)
        throw InputError("", "--vary " + item.key.name(),
                         "a range: KEY=LO:HI on the command line, or the key in the problem file's tune.vary", "none");
      out.push_back(*from_file);
    }
  }
  return out;
}

std::vector<tune::Objective> resolve_objectives(const TuneArgs& a, const io::ProblemWithTune& pt) {
  std::vector<std::string> names;
  if (!a.objective.empty()) {
    std::size_t start = 0;
    while (true) {
      const std::size_t comma = a.objective.find(',', start);
      names.push_back(a.objective.substr(start, comma == std::string::npos ? std::string::npos : comma - start));
      if (comma == std::string::npos) break;
      start = comma + 1;
    }
  } else if (!pt.tune.objectives.empty()) {
    names = pt.tune.objectives;
  } else {
    names = {"kh_volume"};
  }
  std::string known;
  for (const std::string& k : io::tune_objective_names()) known += (known.empty() ? "" : ", ") + k;
  if (names.size() > 2)
    throw InputError("", "--objective", "one objective, or two separated by a comma (the Pareto front)",
                     "'" + a.objective + "'");
  std::vector<tune::Objective> out;
  for (const std::string& n : names) {
    const auto o = tune::parse_objective(n);
    if (!o) throw InputError("", "--objective", "one of " + known, "'" + io::printable(n, 60) + "'");
    for (tune::Objective e : out)
      if (e == *o) throw InputError("", "--objective", "two different objectives", "'" + n + "' twice");
    out.push_back(*o);
  }
  return out;
}

// The command line that reproduces this search (the tuned file's provenance comment).
std::string command_line(const TuneArgs& a, const tune::Options& o) {
  std::string cmd = "tubecert tune " + a.file;
  for (const std::string& v : a.vary) cmd += " --vary " + v;
  cmd += " --objective ";
  for (std::size_t k = 0; k < o.objectives.size(); ++k) cmd += (k ? "," : "") + tune::objective_name(o.objectives[k]);
  cmd += " --model " + o.model + " --budget " + std::to_string(o.budget) + " --seed " + std::to_string(o.seed);
  if (o.gate == tune::Gate::All) cmd += " --gate all";
  if (o.sweep) cmd += " --sweep";
  if (o.adversarial) cmd += " --adversarial";
  return cmd;
}

// The full certify run of candidate `idx` (problem `q`): the defaults of `tubecert certify`, the
// gate read on its lines, the objectives on its report.
tune::FinalRun full_certify(const Problem& q, const tune::Options& o, int idx) {
  certify::Options co;
  co.design = o.design;
  co.sets = o.sets;
  co.progress = progress_bar(fmt::format("tune: full certify of candidate {}: sweep", idx));
  const auto t0 = std::chrono::steady_clock::now();
  tune::FinalRun fr;
  fr.candidate = idx;
  fr.report = certify::certify(q, co);
  fr.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (const eval::CheckLine* f = tune::first_gate_failure(fr.report.checks, o.gate, o.model)) fr.gate_failure = *f;
  fr.gate_passed = !fr.gate_failure;
  for (tune::Objective ob : o.objectives) fr.objectives.push_back(tune::objective_value(ob, fr.report, o.model));
  return fr;
}

std::function<int(const GlobalOptions&)> setup_tune(CLI::App& app) {
  auto a = std::make_shared<TuneArgs>();
  CLI::App* sub = app.add_subcommand(
      "tune",
      "The design search under certificates (docs/tune.md): vary problem-file keys over ranges (the filter omega or "
      "poles, the Lyapunov R, cbar, the LQR weights Q and R, the horizon H, mrpi_epsilon), gate every candidate by "
      "certify's checks of the chosen model (the premises lambda_theta < 1 and A2, the tube fits, every set "
      "certificate, the plant input in the tube; with the sweep its runs), and optimise vol K_H, the plant-feasible "
      "grid fraction, gamma0*, the (M18) bound or the W_l1 estimate (or the Pareto front of two). A Halton global "
      "stage and a compass refinement, parallel over candidates, the same result for any --threads. The chosen "
      "design gets the full certify run. The search uses at most 75 % of --time-limit, the full run the rest. With --out DIR: tuned.yaml, certify.txt, certify.json, candidates.csv, "
      "tune.json, tune.svg. Exit 0 when the chosen design passes the gate on its full run, 1 when no candidate is "
      "accepted or the full run fails the gate.");
  sub->add_option("file", a->file, "Problem file (YAML); its tune: section gives defaults")->required();
  sub->add_option("--vary", a->vary,
                  "Keys to vary, comma-separated: KEY=LO:HI[:lin|log], or KEY alone with its range in the problem "
                  "file's tune.vary (repeatable). Keys: " +
                      io::tune_key_list());
  sub->add_option("--objective", a->objective,
                  "kh_volume (max vol K_H of --model), feasible_fraction (max plant-feasible grid fraction of the "
                  "sweep), gamma0 (min gamma0*), modeling_error (min the (M18) bound), w_l1 (min the (M21b) W_l1 "
                  "estimate); two names separated by a comma: the Pareto front (default: the tune: section's, else "
                  "kh_volume)");
  sub->add_option("--model", a->model, "The tube model of the objective and of the gate: rmpc or rmpc_l1 (default: the tune: section's, else rmpc_l1)")
      ->check(one_of({"rmpc", "rmpc_l1"}));
  sub->add_option("--gate", a->gate,
                  "model: a candidate must pass the lines of --model and the premises of the theory; all: every line of "
                  "the certify run")
      ->check(one_of({"model", "all"}))
      ->capture_default_str();
  sub->add_option("--budget", a->budget, "Candidates to evaluate, the shipped design included (default: the tune: section's, else 60)")
      ->each([a](const std::string&) { a->budget_given = true; });
  sub->add_option("--seed", a->seed, "Seed of the global stage's shift (default: the tune: section's, else 1)")
      ->each([a](const std::string&) { a->seed_given = true; });
  sub->add_option("--threads", a->threads, "Candidates evaluated at once (0: all cores; at most 1024)")
      ->check(CLI::Range(0, 1024))
      ->capture_default_str();
  sub->add_flag("--sweep", a->sweep, "Gate every candidate with the sweep too (its trajectory certificates and validation)");
  sub->add_flag("--adversarial", a->adversarial,
                "Run the adversarial W_l1 search in every candidate (slow; it gives findings only, which never reject)");
  return [a](const GlobalOptions& g) {
    const auto t_start = std::chrono::steady_clock::now();
    const io::ProblemWithTune pt = io::load_problem_with_tune(a->file);
    const Problem& p = pt.problem;
    tune::Options o;
    o.vary = resolve_vary(*a, pt);
    o.objectives = resolve_objectives(*a, pt);
    o.model = !a->model.empty() ? a->model : pt.tune.model ? *pt.tune.model : "rmpc_l1";
    o.gate = a->gate == "all" ? tune::Gate::All : tune::Gate::Model;
    if (a->budget_given && a->budget < 1)
      throw InputError("", "--budget",
                       "a budget of at least 1 (the number of candidate designs evaluated, the shipped one included)",
                       std::to_string(a->budget));
    if (a->budget_given && a->budget > 100000)
      throw InputError("", "--budget", "at most 100000 candidates", std::to_string(a->budget));
    o.budget = a->budget_given ? static_cast<int>(a->budget) : pt.tune.budget ? static_cast<int>(*pt.tune.budget) : 60;
    if (a->seed_given && a->seed < 0) throw InputError("", "--seed", "a non-negative integer", std::to_string(a->seed));
    o.seed = a->seed_given ? static_cast<std::uint64_t>(a->seed) : pt.tune.seed ? static_cast<std::uint64_t>(*pt.tune.seed) : 1;
    o.threads = a->threads;
    o.sweep = a->sweep;
    o.adversarial = a->adversarial;
    o.design = design_options(g);
    o.sets = set_bundle_options(g);
    tune::check_space(p, o.vary, "", "--vary");
    o.progress = progress_line();

    // The search within kSearchShare of --time-limit: no candidate starts after it, and the
    // process-wide budget stops one that runs past it; the rest is for the full certify run.
    if (g.budget.seconds > 0) {
      o.deadline = t_start + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                 std::chrono::duration<double>(kSearchShare * g.budget.seconds));
      set_time_limit(kSearchShare * g.budget.seconds);
    }
    const tune::Result r = tune::search(p, o);
    if (g.budget.seconds > 0) {
      const double spent = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
      set_time_limit(std::max(1.0, g.budget.seconds - spent));
    }

    // The chosen design: its full certify run (the defaults of `tubecert certify`).
    std::vector<int> chosen;
    if (r.best) chosen.push_back(*r.best);
    for (int i : r.pareto) chosen.push_back(i);
    std::vector<tune::FinalRun> finals;
    std::vector<std::string> files;
    const std::string out_dir = g.out_dir;
    const auto out_path = [&](const std::string& name) {
      return (std::filesystem::path(out_dir) / name).string();
    };
    const tune::Provenance from{a->file, command_line(*a, o)};
    const auto t_final = std::chrono::steady_clock::now();
    for (int idx : chosen) {
      const tune::Candidate& c = r.candidates[static_cast<std::size_t>(idx)];
      Problem q = tune::apply(p, o.vary, c.values);
      const bool pareto = o.objectives.size() == 2;
      const std::string name = pareto ? fmt::format("pareto-{}.yaml", idx) : "tuned.yaml";
      q.source_file = out_dir.empty() ? name : out_path(name);
      tune::FinalRun fr = full_certify(q, o, idx);
      if (!out_dir.empty()) {
        write_result(g, name, tune::tuned_problem_file(p, r, idx, from));
        const std::string stem = pareto ? fmt::format("certify-{}", idx) : "certify";
        write_result(g, stem + ".txt", certify_text(fr.report));
        write_result(g, stem + ".json", certify_json(fr.report, q.source_file));
        files.push_back(out_path(name));
        files.push_back(out_path(stem + ".txt"));
        files.push_back(out_path(stem + ".json"));
      }
      finals.push_back(std::move(fr));
    }
    const double final_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_final).count();
    if (!out_dir.empty()) {
      for (const char* f : {"candidates.csv", "tune.svg", "tune.json"}) files.push_back(out_path(f));
      write_result(g, "candidates.csv", tune::candidates_csv(r));
      write_result(g, "tune.svg", tune::figure_svg(p, r));
    }
    const std::vector<std::pair<std::string, double>> timings = {{"search", r.seconds}, {"full_certify", final_seconds}};
    const std::string json = tune::result_json(p, r, finals, from, timings, files);
    write_result(g, "tune.json", json);
    if (g.json) {
      std::cout << json;
    } else {
      std::cout << tune::summary_text(p, r, finals, files);
      if (out_dir.empty())  // with --out it is certify.txt
        for (const tune::FinalRun& fr : finals)
          std::cout << fmt::format("\nFull certify run of candidate {}:\n", fr.candidate) << certify_text(fr.report);
    }
    bool ok = !finals.empty();
    for (const tune::FinalRun& fr : finals) ok = ok && fr.gate_passed;
    return ok ? int(kOk) : int(kCertificateFailed);
  };
}

}  // namespace
TUBECERT_REGISTER_COMMAND("tune", setup_tune);
}  // namespace tubecert::cli
