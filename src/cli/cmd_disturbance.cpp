// tubecert disturbance FILE: W (M21a) and W_ℓ1 by the experiment (M21b), a randomised
// estimate and an adversarial search (docs/disturbance.md).
#include <fmt/format.h>

#include <iostream>
#include <memory>
#include <string>

#include "cli/command.h"
#include "cli/options.h"
#include "tubecert/design/design.h"
#include "tubecert/eval/disturbance.h"
#include "tubecert/io/disturbance_report.h"
#include "tubecert/io/problem_file.h"

namespace tubecert::cli {
namespace {

// The adversarial search keeps all the candidates of one target while it screens them (to
// sort them and start from the best): each is z = (θ, ξ, x0, r(0..k)), at most 2n + 1 + steps
// doubles, plus about 8 words of bookkeeping (its vector's header and heap block, its score,
// its place in the order; measured: 2·10⁷ candidates of 6 doubles took 2.16 GB, 108 bytes
// each). At most kMaxScreenedWords words per target: 160 MB, whatever the steps.
constexpr long long kScreenedWordsOverhead = 8;
constexpr long long kMaxScreenedWords = 20000000;

struct DisturbanceArgs {
  std::string file;
  int steps = 0;
  int runs = eval::RandomOptions{}.runs;
  std::uint64_t seed = eval::RandomOptions{}.seed;
  double beta = eval::RandomOptions{}.beta;
  double switch_probability = eval::RandomOptions{}.switch_probability;
  int starts = eval::AdversarialOptions{}.starts;
  int screen = eval::AdversarialOptions{}.screen_samples;
  int adv_iterations = 0;  // 0: the method's default
  int adv_steps = 0;
  std::string method = "auto";
  bool no_random = false, no_adversarial = false, strict = false;
};

std::function<int(const GlobalOptions&)> setup_disturbance(CLI::App& app) {
  auto a = std::make_shared<DisturbanceArgs>();
  CLI::App* sub = app.add_subcommand(
      "disturbance",
      "Disturbance sets: W of the plant (M21a, exact) and the l1 loop's model-error set W_l1 by the experiment "
      "(M21b), a randomised estimate and an adversarial search (docs/disturbance.md)");
  sub->add_option("file", a->file, "Problem file (YAML)")->required();
  // Each run keeps its steps (the argmax scenarios, the adversarial layouts): kMaxRunSteps.
  sub->add_option("--steps", a->steps,
                  fmt::format("Steps per run for every estimator (default: the problem's N; at most {})", kMaxRunSteps))
      ->check(run_steps());
  sub->add_option("--runs", a->runs, "Runs of the randomised estimate (M)")->check(greater_than(0))->capture_default_str();
  sub->add_option("--seed", a->seed, "Seed of the randomised estimate and of the adversarial starts")->capture_default_str();
  sub->add_option("--beta", a->beta, "Confidence parameter of the scenario statement (0 < beta < 1)")
      ->check(between(0, 1))
      ->capture_default_str();
  sub->add_option("--switch-prob", a->switch_probability,
                  "Per-step probability that a random reference switches to a new level")
      ->check(between(0, 1))
      ->capture_default_str();
  sub->add_option("--starts", a->starts,
                  "Adversarial: local searches per target (0: the method's default, 8 for lbfgs, 2 for ipopt and pattern)")
      ->check(at_least(0))
      ->capture_default_str();
  sub->add_option("--screen", a->screen, "Adversarial: random candidates screened per target")
      ->check(at_least(0))
      ->capture_default_str();
  sub->add_option("--adv-iter", a->adv_iterations,
                  fmt::format("Adversarial: iteration limit per local search of lbfgs or ipopt (0: {} for lbfgs, {} for ipopt)",
                              eval::AdversarialOptions{}.lbfgs_max_iterations, eval::AdversarialOptions{}.max_iterations))
      ->check(at_least(0))
      ->capture_default_str();
  sub->add_option("--adv-steps", a->adv_steps, fmt::format("Adversarial: steps k searched (default: as --steps; at most {})", kMaxRunSteps))
      ->check(run_steps());
  sub->add_option("--method", a->method, "Adversarial local search: auto (= lbfgs: projected L-BFGS with exact gradients, in parallel), lbfgs, ipopt or pattern")
      ->check(one_of({"auto", "lbfgs", "ipopt", "pattern"}))
      ->capture_default_str();
  sub->add_flag("--no-random", a->no_random, "Skip the randomised estimate");
  sub->add_flag("--no-adversarial", a->no_adversarial, "Skip the adversarial search");
  sub->add_flag("--strict", a->strict, "Exit with status 1 when a stronger estimate finds an error outside the experiment's box");
  return [a](const GlobalOptions& g) {
    const Problem p = io::load_problem(a->file);
    eval::DisturbanceOptions opt;
    opt.experiment.steps = a->steps;
    opt.random.steps = a->steps;
    opt.random.runs = a->runs;
    opt.random.seed = a->seed;
    if (!(a->beta > 0 && a->beta < 1)) throw InputError("", "--beta", "a number strictly between 0 and 1", std::to_string(a->beta));
    opt.random.beta = a->beta;
    opt.random.switch_probability = a->switch_probability;
    opt.adversarial.steps = a->adv_steps > 0 ? a->adv_steps : a->steps;
    opt.adversarial.seed = a->seed;
    opt.adversarial.starts = a->starts;
    opt.adversarial.screen_samples = a->screen;
    {
      // The screened candidates of a target are kept together: bounded up front (kMaxScreenedWords).
      const long long steps = opt.adversarial.steps > 0 ? opt.adversarial.steps : p.N;
      const long long words = 2 * static_cast<long long>(p.n()) + 1 + steps + kScreenedWordsOverhead;
      if (static_cast<long long>(a->screen) * words > kMaxScreenedWords)
        throw InputError("", "--screen",
                         fmt::format("at most {} candidates per target at {} steps (--screen × (2n + 1 + steps + {}) "
                                     "<= {}: the candidates of a target, {} words each with their bookkeeping, are "
                                     "kept while they are screened: at most {} MB)",
                                     kMaxScreenedWords / words, steps, kScreenedWordsOverhead, kMaxScreenedWords, words,
                                     kMaxScreenedWords * 8 / 1000000),
                         std::to_string(a->screen));
    }
    if (a->adv_iterations > 0) opt.adversarial.max_iterations = opt.adversarial.lbfgs_max_iterations = a->adv_iterations;
    opt.adversarial.switch_probability = a->switch_probability;
    if (a->method == "ipopt") {
      if (!eval::ipopt_available())
        throw InputError("", "--method", "auto, lbfgs or pattern (this tubecert was built without Ipopt)", "ipopt");
      opt.adversarial.method = eval::AdversarialOptions::Method::Ipopt;
    } else if (a->method == "lbfgs") {
      opt.adversarial.method = eval::AdversarialOptions::Method::QuasiNewton;
    } else if (a->method == "pattern") {
      opt.adversarial.method = eval::AdversarialOptions::Method::PatternSearch;
    }
    opt.run_random = !a->no_random;
    opt.run_adversarial = !a->no_adversarial;
    const design::Design d = design::make_design(p, design::DesignOptions::loop_only());
    const eval::DisturbanceReport rep = eval::estimate_disturbances(p, d.loop, opt);
    const std::string json = io::disturbance_report_json(p, d.loop, rep) + "\n";
    write_result(g, "disturbance.json", json);
    std::cout << (g.json ? json : io::disturbance_report_text(p, d.loop, rep));
    const bool finding = rep.random_outside_experiment() || rep.adversarial_outside_experiment();
    return (a->strict && finding) ? kCertificateFailed : kOk;
  };
}

}  // namespace
TUBECERT_REGISTER_COMMAND("disturbance", setup_disturbance);
}  // namespace tubecert::cli
