// The tubecert program: wires io and the library stages; each subcommand is a cmd_*.cpp.
#include <fmt/core.h>

#include <algorithm>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <new>
#include <optional>
#include <exception>
#include <filesystem>
#include <iostream>
#include <stdexcept>

#include "cli/command.h"
#include "cli/exit_status.h"
#include "cli/memory_guard.h"
#include "cli/mpi_sweep.h"
#include "cli/options.h"
#include "io/json_util.h"
#include "tubecert/error.h"
#include "tubecert/io/user_number.h"
#include "tubecert/budget.h"
#include "tubecert/limits.h"
#include "tubecert/problem.h"

namespace tubecert::cli {
std::vector<Command>& registry() {
  static std::vector<Command> commands;
  return commands;
}

void require_planar_for_svg(const Problem& p, const std::string& svg_dir) {
  if (!svg_dir.empty() && p.n() != 2)
    throw InputError(p.source_file, "--svg", "a 2-D problem (the figures draw the plane; reproduce draws n-D slices)",
                     "n = " + std::to_string(p.n()));
}

void write_result(const GlobalOptions& g, const std::string& file_name, const std::string& text) {
  if (g.out_dir.empty()) return;
  g.outputs->stage(std::filesystem::path(g.out_dir) / file_name, text, "--out");
}

}  // namespace tubecert::cli

namespace {

// With --json, every outcome is one JSON object on stdout: a failure that ends the run early
// (bad input, a limit, an internal error) is {"error": {kind, message, file, key}, "exit_status"}
// so that a CI script can always parse stdout. The message also goes to stderr as before.
int report_error(bool json, const char* kind, const std::string& prefix, const std::string& message, int status,
                 const std::string& file = "", const std::string& key = "") {
  std::cerr << "tubecert: " << prefix << message << "\n";
  if (json) {
    nlohmann::json j;
    j["error"] = {{"kind", kind}, {"message", message}, {"file", file}, {"key", key}};
    j["exit_status"] = status;
    std::cout << tubecert::io::dump_json(j, 2) << "\n";
    std::cout.flush();
  }
  return status;
}

int report_error(bool json, const tubecert::cli::ErrorOutcome& o) {
  return report_error(json, o.kind.c_str(), o.prefix, o.message, o.status, o.file, o.key);
}

// --json among the words, for the outcomes before (or without) a complete parse.
bool argv_has_json(int argc, char** argv) {
  return std::any_of(argv + 1, argv + argc, [](const char* w) { return std::strcmp(w, "--json") == 0; });
}

// The options before (or after) the command, into `global`; --no-plant-input-tube into its flag.
void add_global_options(CLI::App& app, tubecert::cli::GlobalOptions& global, bool& no_plant_input_tube) {
  using namespace tubecert::cli;
  app.add_flag("--json", global.json, "Print one JSON object on stdout instead of the text report");
  app.add_option("--out", global.out_dir, "Also write the JSON result to DIR/<command>.json. Every file of a run appears only when the run finishes (exit 0 or 1); a failed run writes nothing");
  app.add_option("--tightening-bit-budget", global.tightening_bit_budget,
                 "n >= 3: keep X_bar, V_bar and U_bar exact while their offsets need at most this many bits; longer "
                 "ones are rounded inwards to multiples of 2^-40, a certified inner approximation that the sets and "
                 "sweep reports declare (0: always round)")
      ->check(at_least(0))
      ->capture_default_str();
  app.add_flag("--no-plant-input-tube", no_plant_input_tube,
               "Leave the plant-input bound U out of the tube sets (docs/method.md \"The plant input in the tube\"): "
               "the tube then covers only the outer signal v in V, and the run certificate u(k) in U fails where "
               "the plant input leaves U");
  app.set_version_flag("--version", "tubecert " TUBECERT_VERSION);
  app.add_option("--memory-limit", global.memory_limit_gib,
                 "Address-space limit in GiB (0: none); an allocation past it ends the run with exit status 3")
      ->check(at_least(0))
      ->capture_default_str();
  app.add_option("--time-limit", global.budget.seconds,
                 "Wall-clock budget in seconds; every long stage reads the clock (the problem check, the (M21b) "
                 "experiment, mRPI, terminal sets, Pre, exact n-D hulls, the W_l1 estimators, the sweep's runs, "
                 "proofs-check); when reached the run stops with exit status 3 and a message naming the stage and "
                 "what makes it cheaper (0: no limit)")
      ->check(at_least(0))
      ->capture_default_str();

  tubecert::SizeLimits& size_limits = global.budget.sizes;  // defaults in limits.h; docs/reliability.md "Limits"
  const auto size_option = [&app](const char* name, std::int64_t& value, const char* what) {
    app.add_option(name, value,
                   std::string("Limit on the ") + what +
                       " (0: none); an exact computation that would form more stops the run with exit status 3 "
                       "and a message naming the limit and the stage")
        ->check(at_least(0))
        ->capture_default_str();
  };
  size_option("--max-facets", size_limits.max_facets, "facets of any one polytope");
  size_option("--max-vertices", size_limits.max_vertices, "vertices of any one polytope");
  size_option("--max-bits", size_limits.max_bits, "bits of any one numerator or denominator in a set");

  app.add_option("--max-mrpi-terms", global.max_mrpi_terms,
                 "Limit on the terms s of the mRPI index search (M20); past it the run stops with exit status 3, "
                 "naming alpha, M(s) and the spectral radius of A_K")
      ->check(CLI::Range(1, 1000000))
      ->capture_default_str();
  app.add_option("--max-invariant-steps", global.max_invariant_steps,
                 "Limit on the Gilbert-Tan steps of each terminal set; past it the run stops with exit status 3")
      ->check(CLI::Range(0, 1000000))
      ->capture_default_str();
}

// An unknown command gets its own message (CLI11 would say "A subcommand is required"): its exit
// status, or none when the first word that is not a global option names a command.
std::optional<int> refuse_unknown_command(int argc, char** argv, const CLI::App& app,
                                          const std::vector<tubecert::cli::Command>& commands) {
  using namespace tubecert::cli;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg.rfind("-", 0) == 0) {
      const CLI::Option* o = arg.rfind("--", 0) == 0 && arg.find('=') == std::string::npos
                                 ? app.get_option_no_throw(arg)
                                 : nullptr;
      if (!o && arg.rfind("--", 0) == 0 && arg.find('=') == std::string::npos) break;  // CLI11 says what it is
      if (o && o->get_items_expected_max() != 0) ++i;  // a global option's value
      continue;
    }
    std::string names;
    bool known = false;
    for (const Command& c : commands) {
      names += (names.empty() ? "" : ", ") + c.name;
      known = known || c.name == arg;
    }
    if (known) break;
    return report_error(argv_has_json(argc, argv), "usage", "error: ",
                        "unknown command '" + tubecert::io::printable(arg, 60) + "' (the commands: " + names +
                            "; see --help)",
                        kBadInput);
  }
  return std::nullopt;
}

// The exit status of a failed parse (or of --help and --version, which CLI11 prints).
int parse_error_status(const CLI::App& app, const CLI::ParseError& e, int argc, char** argv) {
  using namespace tubecert::cli;
  // --help and --version print through CLI11; an error gets our prefix, its value shown safely.
  const int rc = e.get_exit_code() == 0 ? app.exit(e) : 1;
  if (rc != 0) {
    report_error(argv_has_json(argc, argv), "usage", "error: ",
                 tubecert::io::printable(e.what(), 300) + " (see tubecert --help)", kBadInput);
  }
  std::cout.flush();
  if (!std::cout) {
    std::cerr << "tubecert: error: cannot write to standard output\n";
    return kBadInput;
  }
  return rc == 0 ? kOk : kBadInput;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace tubecert::cli;
  CLI::App app{
      "tubecert — offline bounds, sets and certificates for tube MPC over an l1 adaptive loop.\n"
      "Each command reads a problem file (YAML, see docs/problem-file.md; the reference\n"
      "example is examples/reference.yaml).\n"
      "Exit status: 0 all certificates hold, 1 a certificate failed, 2 bad input or usage,\n"
      "3 internal or numerical failure.",
      "tubecert"};
  app.require_subcommand(1);
  app.fallthrough();  // global options may also follow the subcommand
  GlobalOptions global;
  tubecert::io::OutputFiles outputs;  // published only when the command finishes
  global.outputs = &outputs;
  bool no_plant_input_tube = false;
  add_global_options(app, global, no_plant_input_tube);

  auto& commands = registry();
  std::sort(commands.begin(), commands.end(),
            [](const Command& a, const Command& b) { return a.name < b.name; });
  std::vector<std::pair<CLI::App*, std::function<int(const GlobalOptions&)>>> runners;
  for (auto& c : commands) {
    auto run = c.setup(app);
    runners.emplace_back(app.get_subcommand(c.name), std::move(run));
  }
  // One policy for every option value of every command (cli/options.h): never empty, numbers
  // by the problem file's rule, integers that fit.
  apply_option_policy(app);

  if (const std::optional<int> refused = refuse_unknown_command(argc, argv, app, commands)) return *refused;

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return parse_error_status(app, e, argc, argv);
  }
  global.plant_input_tube = !no_plant_input_tube;

  if (global.memory_limit_gib > 0 && !install_memory_limit(global.memory_limit_gib * 1073741824.0, global.json)) {
    // Past the limit every allocation fails; the run ends with exit 3 (cli/memory_guard.h).
    return report_error(global.json, "usage", "error: ",
                        std::string("--memory-limit: cannot set the limit: ") + std::strerror(errno), kBadInput);
  }
  // The run's budget (--time-limit, --max-*), in force from here to the end of the command.
  const tubecert::BudgetScope budget(global.budget);
  tubecert::io::install_signal_cleanup();  // SIGINT, SIGTERM, SIGHUP, SIGPIPE: no temporary left, exit 128 + signal
  try {
    for (auto& [sub, run] : runners)
      if (sub && sub->parsed()) {
        if (launched_ranks().size > 1) {
          try {
            refuse_under_launcher(sub->get_name());
          } catch (const tubecert::Error&) {  // bad input: one message, from rank 0
            const ErrorOutcome o = classify_exception(std::current_exception(), out_of_memory_message());
            return launched_ranks().rank == 0 ? report_error(global.json, o) : o.status;
          }
        }
        const int status = run(global);
        std::cout.flush();
        if (!std::cout) {  // e.g. > /dev/full: the report was not delivered, so neither is anything else
          std::cerr << "tubecert: error: cannot write to standard output (no file of this run was written)\n";
          return kBadInput;
        }
        if (status == kOk || status == kCertificateFailed) outputs.commit();  // a finding is a result too
        return status;
      }
    return report_error(global.json, "usage", "", "no command given (see --help)", kBadInput);
  } catch (const std::exception&) {
    // Every kind of failure, mapped in one place (cli/exit_status.h): bad input 2, a limit 3
    // (the memory limit among them), an output that cannot be written 2, internal 3.
    return report_error(global.json,
                        classify_exception(std::current_exception(),
                                           global.memory_limit_gib > 0
                                               ? out_of_memory_message()
                                               : "out of memory; nothing was written (a coarser grid, fewer steps or "
                                                 "a larger mrpi_epsilon need less, or set --memory-limit)"));
  }
}
