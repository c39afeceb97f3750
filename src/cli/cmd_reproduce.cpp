// tubecert reproduce FILE --out DIR: the whole evaluation of docs/method.md §5 with its report
// (docs/evaluation.md): bounds, disturbance sets, sets with certificates, proofs-check, the
// sweep, the metrics, the trajectories, the figures, DIR/report.{json,md,html}.
#include <fmt/format.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <set>
#include <nlohmann/json.hpp>

#include "cli/command.h"
#include "cli/evaluation.h"
#include "io/text_escape.h"
#include "tubecert/adaptive/bounds.h"
#include "tubecert/certify/certify.h"
#include "tubecert/io/bounds_report.h"
#include "tubecert/io/disturbance_report.h"
#include "tubecert/io/problem_file.h"
#include "tubecert/io/sets_report.h"
#include "tubecert/io/simulate_report.h"
#include "tubecert/proofs_check/engine.h"
#include "tubecert/proofs_check/report.h"
#include "io/json_envelope.h"
#include "io/report_values.h"
#include "proofs_check/report_value.h"
#include "io/json_util.h"

namespace tubecert::cli {
namespace {

struct ReproduceArgs {
  std::string file;
  SweepArgs sweep;
  bool no_adversarial = false;
  std::vector<std::string> slices;  ///< --slice i,j (1-based axes), each occurrence one pair
};

// The --slice pairs as 0-based (i, j), i < j, each once; InputError for anything else.
std::vector<std::pair<int, int>> parse_slices(const std::vector<std::string>& texts, const Problem& p) {
  std::vector<std::pair<int, int>> out;
  const std::string expected = fmt::format("two different axes i,j between 1 and n = {}, e.g. --slice 1,3", p.n());
  for (const std::string& t : texts) {
    int i = 0, j = 0;
    char comma = 0, extra = 0;
    if (std::sscanf(t.c_str(), "%d %c %d %c", &i, &comma, &j, &extra) != 3 || comma != ',' || i < 1 || j < 1 || i > p.n() ||
        j > p.n() || i == j)
      throw InputError("", "--slice", expected, t);
    if (p.n() < 3) throw InputError("", "--slice", "a problem with n >= 3 states (a 2-D problem is drawn whole)", t);
    const std::pair<int, int> pair{std::min(i, j) - 1, std::max(i, j) - 1};
    if (std::find(out.begin(), out.end(), pair) == out.end()) out.push_back(pair);
  }
  return out;
}

// A figure or page that an earlier run left in the same directory and this run does not
// write (another dimension, no metrics) would stand next to this report as if it were its
// own: it goes when this run's files are published.
void remove_stale_report_files(const GlobalOptions& g, const std::vector<io::Figure>& figures, bool pages) {
  if (g.out_dir.empty()) return;
  std::set<std::string> written = {"report.json"};
  for (const io::Figure& f : figures) written.insert(f.file_name);
  if (pages) written.insert({"report.md", "report.html"});
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator(g.out_dir, ec)) {
    const std::string name = entry.path().filename().string();
    const bool ours = (name.rfind("eval_", 0) == 0 && name.size() > 4 && name.ends_with(".svg")) ||
                      name == "report.md" || name == "report.html";
    if (ours && !written.count(name)) g.outputs->stage_removal(entry.path());
  }
}

// The text summary: the comparison, the lines that do not hold, the counts and the stage times.
void print_reproduce_text(const GlobalOptions& g, const io::Evaluation& e, const certify::Report& rep,
                          std::size_t n_figures) {
  const std::vector<io::CheckLine>& lines = rep.checks;
  if (e.metrics) std::cout << io::comparison_text(e) << "\n";
  for (const io::CheckLine& c : lines)
    if (!c.holds) std::cout << (c.finding_only ? "FINDING  " : "FAIL     ") << c.name << ": " << c.detail << "\n";
  std::cout << fmt::format("{} checks: {} failed, {} findings\n", lines.size(), eval::count_failed(lines),
                           eval::count_findings(lines));
  double total = 0;
  std::cout << "wall time per stage:";
  for (const auto& [stage, s] : e.timings) {
    std::cout << fmt::format(" {} {:.2f} s;", stage, s);
    total += s;
  }
  std::cout << fmt::format(" total {:.2f} s", total);
  if (rep.sweep) std::cout << fmt::format(" ({} QPs, {} threads)", rep.sweep->qp_count, rep.sweep->threads_used);
  std::cout << "\nwrote " << io::text_escape((std::filesystem::path(g.out_dir) / "report.html").string())
            << ", report.md, report.json and " << n_figures << " figures\n";
}

std::function<int(const GlobalOptions&)> setup_reproduce(CLI::App& app) {
  auto a = std::make_shared<ReproduceArgs>();
  CLI::App* sub = app.add_subcommand(
      "reproduce",
      "Everything, with the report: the bounds, the disturbance sets, the exact sets with their certificates, "
      "proofs-check, the grid sweep of the seven controllers, the metrics (M22)-(M24), the trajectory comparison, the "
      "figures, and DIR/report.json (every number), DIR/report.md, DIR/report.html (self-contained). Needs --out DIR. "
      "Exit 1 if a check fails (the random/adversarial W_l1 estimators are findings and do not fail it).");
  sub->add_option("file", a->file, "Problem file (YAML)")->required();
  a->sweep.add_to(sub);
  sub->add_flag("--no-adversarial", a->no_adversarial, "Skip the adversarial W_l1 search (the slowest stage)");
  sub->add_option("--slice", a->slices,
                  "n >= 3: draw the controllable sets on the slice through axes i and j (1-based, e.g. 1,3; the other "
                  "coordinates at the grid value nearest 0); repeat for more slices (default: 1,2)")
      ->allow_extra_args(false);
  return [a](const GlobalOptions& g) {
    if (g.out_dir.empty()) throw InputError("", "--out", "a directory for the report (reproduce writes files)", "none");
    StageTimer problem_timer;
    using nlohmann::json;
    json report;
    const Problem p = io::load_problem(a->file);
    const std::vector<std::pair<int, int>> slices = parse_slices(a->slices, p);
    // The envelope (docs/json.md); each part below is the object of its own command, with its own.
    io::put_envelope(report, "reproduce", p);
    const std::pair<std::string, double> problem_stage{"problem", problem_timer.mark("problem")};
    certify::Options o;
    o.grid_step = a->sweep.step(p);
    o.grid = a->sweep.grid_options();
    o.design = design_options(g);
    o.sets = set_bundle_options(g);
    o.adversarial = !a->no_adversarial;
    o.sweep_all_controllers = true;  // the comparison of the seven
    o.trajectories = true;
    o.threads = a->sweep.threads_within(g);
    o.progress = progress_bar("sweep");
    const certify::Report rep = certify::certify(p, o);
    const std::vector<io::CheckLine>& lines = rep.checks;
    const design::Design& d = *rep.design;
    report["bounds"] = io::bounds_report_value(p, rep.bounds);
    report["disturbance"] = io::disturbance_report_value(p, d.loop, rep.disturbance);
    // A model whose tube does not fit is a finding (a failing line with its numbers) and a
    // stand-in: its tube controller did not run, everything else did.
    report["sets"] = io::sets_report_value(d, rep.sets, false, stage_seconds(rep.timings, "sets"));
    report["proofs_check"] = proofs::proofs_report_value(rep.proofs);

    io::Evaluation e;
    e.design = &d;
    e.bounds = &rep.bounds;
    e.disturbance = &rep.disturbance;
    e.slices = slices;
    e.problem_file = a->file;
    e.version = TUBECERT_VERSION;
    e.unavailable = rep.unavailable;
    e.trajectories = rep.trajectories;
    if (p.trajectory_x0) report["trajectories"] = io::simulate_report_value(p, e.trajectories, rep.unavailable);
    if (rep.metrics) {
      e.sets = &rep.sets;
      e.grid = &rep.grid;
      e.sweep = &*rep.sweep;
      e.metrics = &*rep.metrics;
    }
    e.checks = lines;
    std::vector<io::Figure> figures;
    StageTimer timer;
    if (e.metrics) figures = io::evaluation_figures(e);
    timer.mark("figures");
    e.timings = rep.timings;
    e.timings.insert(e.timings.begin(), problem_stage);
    e.timings.push_back(timer.stages().back());
    report["comparison"] = e.metrics ? io::comparison_value(e, true) : json(nullptr);
    if (!report.contains("trajectories")) report["trajectories"] = nullptr;  // no evaluation.trajectory_x0
    report["checks"] = checks_json(lines);
    report["timings"] = timings_json(e.timings);

    for (const io::Figure& f : figures) write_result(g, f.file_name, f.svg);
    write_result(g, "report.json", io::dump_json(report, 2) + "\n");
    if (e.metrics) {
      write_result(g, "report.md", io::report_markdown(e, figures));
      write_result(g, "report.html", io::report_html(e, figures));
    }
    remove_stale_report_files(g, figures, e.metrics != nullptr);

    const bool pass = rep.passed();
    if (g.json) std::cout << io::dump_json(report, 2) << "\n";
    else print_reproduce_text(g, e, rep, figures.size());
    return pass ? int(kOk) : int(kCertificateFailed);
  };
}

}  // namespace
TUBECERT_REGISTER_COMMAND("reproduce", setup_reproduce);
}  // namespace tubecert::cli
