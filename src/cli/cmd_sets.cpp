// tubecert sets FILE: the polytopic sets of the tube MPC for both prediction models
// (docs/method.md §3, (M20), (M24)) with their certificates (§6). docs/sets.md, docs/certificates.md.
// The models come from the design stage (design/design.h), the sets from
// design::compute_tube_sets, the report from io/sets_report.h.
#include <chrono>
#include <filesystem>
#include <iostream>
#include <memory>
#include <string>

#include "cli/command.h"
#include "io/text_escape.h"
#include "tubecert/design/tube_sets.h"
#include "tubecert/io/problem_file.h"
#include "tubecert/io/sets_report.h"

namespace tubecert::cli {
namespace {

struct SetsArgs {
  std::string file;
  bool exact = false;
  std::string svg_dir;
  bool mpt3 = false;
  bool explicit_sets = false;
};

std::function<int(const GlobalOptions&)> setup_sets(CLI::App& app) {
  auto args = std::make_shared<SetsArgs>();
  CLI::App* sub = app.add_subcommand(
      "sets",
      "Exact tube-MPC sets for the models (b, W) and (b_l1, W_l1): mRPI outer approximation Z (M20), "
      "tightened X_bar, U_bar, terminal sets, robust controllable sets K_bar_j and K_H (M24), each "
      "with its certificates (docs/method.md §6). Exit 1 if a certificate fails.");
  sub->add_option("file", args->file, "Problem file (YAML)")->required();
  sub->add_flag("--exact", args->exact,
                "With --json: add every set as exact rationals under \"exact\"; with --mpt3: print fractions");
  sub->add_option("--svg", args->svg_dir, "Write one SVG figure per model into DIR (2-D problems)");
  sub->add_flag("--mpt3", args->mpt3, "Print every set as an MPT3 Polyhedron('H', [A b]) line");
  sub->add_flag("--explicit", args->explicit_sets,
                "Also for n >= 3: form Z and K_H as polytopes (H- and V-form, exact volumes, facet-by-facet Z "
                "certificate). Without it Z stays a zonotope and K_H the sum K_bar_H + Z for n >= 3 "
                "(docs/sets.md); the cost of the H-form grows like (n s)^(n-1)");
  return [args](const GlobalOptions& g) {
    // --exact changes the JSON and the MPT3 lines only: alone it would be dropped without a word.
    if (args->exact && !g.json && g.out_dir.empty() && !args->mpt3)
      throw InputError("", "--exact", "--json, --out DIR or --mpt3 with it (it changes only those outputs)",
                       "none of them");
    const Problem p = io::load_problem(args->file);
    require_planar_for_svg(p, args->svg_dir);
    const auto t_start = std::chrono::steady_clock::now();
    const design::Design d = design::make_design(p, design_options(g));
    // Each model on its own (an IterationLimitError is a numerical failure, exit 3): a model
    // whose tube does not fit is a finding about the design, reported with its numbers, and
    // does not hide the other model's sets.
    std::vector<design::TubeSets> sets;
    std::vector<std::pair<std::string, std::string>> findings;  // model key, reason
    SetBundleOptions so = set_bundle_options(g);
    if (args->explicit_sets) so.explicit_sets = ExplicitSets::Always;
    for (design::TubeSetsOutcome& o : design::compute_tube_sets_each(d, so)) {
      if (o.sets) {
        sets.push_back(std::move(*o.sets));
      } else {
        findings.emplace_back(o.model.key, o.failure);
        std::cerr << "tubecert: finding: " << io::text_escape(args->file) << ": " << o.failure << "\n";
      }
    }
    const double total = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
    bool all = findings.empty();
    for (const design::TubeSets& t : sets) all = all && t.sets.all_certificates_hold();

    const std::string json = io::sets_report_json(d, sets, args->exact, total, findings) + "\n";
    write_result(g, "sets.json", json);
    std::vector<std::filesystem::path> figures;
    if (!args->svg_dir.empty()) {
      for (const design::TubeSets& t : sets) {
        figures.push_back(std::filesystem::path(args->svg_dir) / ("sets_" + t.model.key + ".svg"));
        g.outputs->stage(figures.back(), io::sets_figure_svg(d, t), "--svg");
      }
    }
    std::cout << (g.json ? json : io::sets_report_text(d, sets, total, findings));
    if (args->mpt3) (g.json ? std::cerr : std::cout) << io::sets_report_mpt3(sets, args->exact);
    if (!g.json)
      for (const auto& f : figures) std::cout << "wrote " << io::text_escape(f.string()) << "\n";
    return all ? int(kOk) : int(kCertificateFailed);
  };
}

}  // namespace
TUBECERT_REGISTER_COMMAND("sets", setup_sets);
}  // namespace tubecert::cli
