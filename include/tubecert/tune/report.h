// What `tubecert tune` writes (docs/tune.md "Output"): the tuned problem file, the table of
// every candidate (JSON, CSV), the figure (objective against each varied key; the Pareto front
// of two objectives) and the text summary.
#pragma once

#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "tubecert/certify/certify.h"
#include "tubecert/tune/tune.h"

namespace tubecert::tune {

/// The full certify run of the chosen design (the defaults of `tubecert certify`).
struct FinalRun {
  int candidate = -1;
  certify::Report report;
  /// The gate of the search on the full run (its sweep and adversarial search included).
  bool gate_passed = false;
  std::optional<eval::CheckLine> gate_failure;  ///< the first line that fails the gate
  std::vector<std::optional<double>> objectives;  ///< the objectives on the full run
  double seconds = 0;
};

/// Where the result came from, for the file header and the JSON.
struct Provenance {
  std::string problem_file;  ///< the path as given
  std::string command_line;  ///< the invocation, for the header of the tuned file
};

/// The candidate `index` as a problem file, with a header saying where it came from.
std::string tuned_problem_file(const Problem& base, const Result& r, int index, const Provenance& from);

/// Every candidate, one row each: index, stage, status, in the box, the values, the objectives,
/// λθ, γ0*, both vol K_H, the counts of lines, the reason.
std::string candidates_csv(const Result& r);

/// The tune object (docs/schema/tune.schema.json), with the full certify run of each chosen design
/// (`finals`: the best, or every design of the Pareto front). `timings`: wall seconds by stage; the
/// candidates' own times go there too, so that the rest is the same for any thread count.
std::string result_json(const Problem& base, const Result& r, const std::vector<FinalRun>& finals,
                        const Provenance& from, const std::vector<std::pair<std::string, double>>& timings,
                        const std::vector<std::string>& files);

/// The figure (SVG): one panel per varied key with the objective against it, or for two
/// objectives the candidates in the objectives' plane with the Pareto front.
std::string figure_svg(const Problem& base, const Result& r);

/// The text report: the objective of the shipped and of the chosen design and by how much it
/// moved, the values, the counts of candidates by status with the most frequent reasons, and
/// the verdict of the full certify run.
std::string summary_text(const Problem& base, const Result& r, const std::vector<FinalRun>& finals,
                         const std::vector<std::string>& files);

/// The improvement of candidate `index` over the shipped design (index 0) for objective k: the
/// difference (in the direction of the objective, positive = better) and relative to |shipped|.
struct Improvement {
  double absolute = 0;
  std::optional<double> relative;
};
std::optional<Improvement> improvement(const Result& r, int index, std::size_t k = 0);

}  // namespace tubecert::tune
