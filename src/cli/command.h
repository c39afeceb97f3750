// How a tubecert subcommand plugs into the program. Each src/cli/cmd_*.cpp defines one
// command and registers it with TUBECERT_REGISTER_COMMAND; main.cpp knows none of them by
// name. Exit statuses (docs/reliability.md "Exit statuses"): 0 all certificates hold, 1 a certificate failed,
// 2 bad input or usage, 3 internal or numerical failure.
#pragma once

#include <CLI/CLI.hpp>

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "tubecert/budget.h"
#include "tubecert/design/tube_sets.h"
#include "tubecert/error.h"
#include "tubecert/io/output_files.h"

namespace tubecert::cli {

enum ExitStatus : int { kOk = 0, kCertificateFailed = 1, kBadInput = 2, kInternal = 3 };
// The statuses a command returns agree with those of the error kinds (tubecert/error.h).
static_assert(exit_status(ErrorKind::Finding) == kCertificateFailed && exit_status(ErrorKind::BadInput) == kBadInput &&
              exit_status(ErrorKind::Limit) == kInternal && exit_status(ErrorKind::Internal) == kInternal);

/// Options every command shares. Filled by main.cpp before the command runs.
struct GlobalOptions {
  bool json = false;        // --json: one JSON object on stdout instead of the text report
  std::string out_dir;      // --out DIR: where result files go ("" = none), see write_result
  /// Every file of the run is staged here; main.cpp publishes them all when the command
  /// returns kOk or kCertificateFailed, and none when it throws (io/output_files.h).
  io::OutputFiles* outputs = nullptr;
  int max_mrpi_terms = MrpiOptions{}.max_terms;                        // --max-mrpi-terms
  int max_invariant_steps = MaxInvariantOptions{}.max_iterations;      // --max-invariant-steps
  double memory_limit_gib = 0;                                         // --memory-limit (0: none)
  bool plant_input_tube = true;  // off with --no-plant-input-tube (DesignOptions::plant_input_in_tube)
  std::int64_t tightening_bit_budget = SetBundleOptions::kDefaultTighteningBitBudget;  // --tightening-bit-budget
  /// --time-limit (seconds, 0: none) and --max-facets, --max-vertices, --max-bits: main.cpp puts
  /// this budget in force (BudgetScope) for the whole command.
  Budget budget{3600, SizeLimits{}};
};

/// The design options of a command: the defaults with --no-plant-input-tube applied.
inline design::DesignOptions design_options(const GlobalOptions& g) {
  design::DesignOptions o;
  o.plant_input_in_tube = g.plant_input_tube;
  return o;
}

/// The set options of a command, with the global iteration limits applied. Every command uses
/// ExplicitSets::Auto: Z and K_H are Polytopes for n <= 2; for n >= 3 Z stays a zonotope (the
/// controllers and the certificates use its generators and its exact membership test,
/// geometry/zonotope_membership.h) unless `sets --explicit` asks for the H-forms.
inline SetBundleOptions set_bundle_options(const GlobalOptions& g) {
  SetBundleOptions o;
  o.mrpi.max_terms = g.max_mrpi_terms;
  o.max_invariant.max_iterations = g.max_invariant_steps;
  o.tightening_bit_budget = g.tightening_bit_budget;
  // Under --memory-limit one model at a time (SetBundleOptions::threads): the peak is then one
  // model's sets, and an allocation that fails does so on the one thread that computes.
  if (g.memory_limit_gib > 0) o.threads = 1;
  return o;
}

/// A command: `setup` adds its subcommand and options to the app and returns the function
/// that runs it (called only when that subcommand was chosen). Its return is the exit status.
/// Errors: throw a tubecert::Error of the kind that fits (InputError for bad input, exit 2);
/// cli/exit_status.h maps every exception to its status; one outside tubecert::Error is 3.
struct Command {
  std::string name;
  std::function<std::function<int(const GlobalOptions&)>(CLI::App& app)> setup;
};

std::vector<Command>& registry();

/// Stages `text` as DIR/<file_name> when --out DIR was given (nothing otherwise); it is
/// published with the run's other outputs when the command succeeds (g.outputs). Throws
/// io::OutputError (exit 2) when the file cannot be written.
void write_result(const GlobalOptions& g, const std::string& file_name, const std::string& text);

/// --svg draws the plane: on a problem with n != 2 it would write nothing, so it is refused
/// (InputError naming --svg) before any work.
void require_planar_for_svg(const Problem& p, const std::string& svg_dir);

struct Registrar {
  explicit Registrar(Command c) { registry().push_back(std::move(c)); }
};

}  // namespace tubecert::cli

#define TUBECERT_CONCAT_INNER(a, b) a##b
#define TUBECERT_CONCAT(a, b) TUBECERT_CONCAT_INNER(a, b)
#define TUBECERT_REGISTER_COMMAND(NAME, SETUP) \
  static ::tubecert::cli::Registrar TUBECERT_CONCAT(tubecert_registrar_, __LINE__){{NAME, SETUP}}
