// tubecert simulate FILE --controller NAME|all [--x0 …]: closed-loop runs of the seven
// controllers of docs/method.md §4 with the trajectory certificates of §6 (docs/controllers.md).
#include <filesystem>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "cli/command.h"
#include "cli/evaluation.h"
#include "cli/options.h"
#include "io/text_escape.h"
#include "tubecert/control/controllers.h"
#include "tubecert/design/tube_sets.h"
#include "tubecert/io/problem_file.h"
#include "tubecert/io/run_log_file.h"
#include "tubecert/io/simulate_report.h"
#include "tubecert/sim/run_log.h"

namespace tubecert::cli {
namespace {

struct SimulateArgs {
  std::string file;
  std::string controller = "all";
  std::string x0;
  std::string backend = "active-set";
  bool cold = false;
  std::string svg_dir;
};

std::function<int(const GlobalOptions&)> setup_simulate(CLI::App& app) {
  auto a = std::make_shared<SimulateArgs>();
  CLI::App* sub = app.add_subcommand(
      "simulate",
      "Closed-loop runs of LQR, MPC, RMPC, L1AC, LQR-L1, MPC-L1 and RMPC-L1 (docs/method.md §4) on the plant with the true "
      "theta, xi: feasibility both ways (plant input in U, outer signal in V), final error, cost, and for RMPC and "
      "RMPC-L1 the trajectory certificates of §6 in exact arithmetic. Exit 1 if a certificate fails.");
  sub->add_option("file", a->file, "Problem file (YAML)")->required();
  sub->add_option("--controller", a->controller,
                  "LQR, MPC, RMPC, L1AC, LQR-L1, MPC-L1, RMPC-L1 or all (case-insensitive)")
      ->capture_default_str();
  sub->add_option("--x0", a->x0, "Initial state in X, comma-separated (default: evaluation.trajectory_x0)");
  sub->add_option("--backend", a->backend, "QP solver of the MPC layers: active-set (dense, condensed; the fast path), sparse (interior point on the "
                  "non-condensed QP with SuiteSparse LDL; docs/qp.md) or ipopt (the reference)")
      ->check(one_of({"active-set", "sparse", "ipopt"}))
      ->capture_default_str();
  sub->add_flag("--cold", a->cold, "Solve every QP from scratch (no warm start from the previous step)");
  sub->add_option("--svg", a->svg_dir, "Write the trajectory figure simulate.svg into DIR (2-D problems)");
  sub->footer("With --out DIR, each run is also written as DIR/simulate-NAME.csv, a run log that check-run reads "
              "(docs/check-run.md).");
  return [a](const GlobalOptions& g) {
    const Problem p = io::load_problem(a->file);
    require_planar_for_svg(p, a->svg_dir);
    std::vector<control::ControllerKind> kinds;
    if (a->controller == "all" || a->controller == "ALL") {
      kinds.assign(control::kAllControllers.begin(), control::kAllControllers.end());
    } else if (auto k = control::parse_controller(a->controller)) {
      kinds.push_back(*k);
    } else {
      throw InputError("", "--controller", "one of LQR, MPC, RMPC, L1AC, LQR-L1, MPC-L1, RMPC-L1, all", a->controller);
    }
    const Eigen::VectorXd x0 = initial_state(a->x0, p);
    if (a->backend == "ipopt" && !mpc::ipopt_qp_available())
      throw InputError("", "--backend", "active-set (this tubecert was built without Ipopt)", "ipopt");

    const design::Design d = design::make_design(p, design_options(g));
    // A model whose tube does not fit is a finding (exit 1); its tube controller does not run.
    const design::ModelSets sets = design::compute_tube_sets_all(d, set_bundle_options(g));
    bool all_hold = true;
    for (const design::TubeSets& t : sets)
      if (!t.fits()) {
        std::cerr << "tubecert: finding: " << io::text_escape(a->file) << ": " << t.failure
                  << " (its tube controller does not run)\n";
        all_hold = false;
      }
    control::ControllerOptions opt;
    opt.backend = a->backend == "ipopt"    ? mpc::Backend::Ipopt
                  : a->backend == "sparse" ? mpc::Backend::Sparse
                                           : mpc::Backend::ActiveSet;
    opt.warm_start = !a->cold;
    const control::ControllerSuite suite(d, sets, opt);
    for (control::ControllerKind k : kinds)
      if (!suite.available(k))
        std::cerr << "tubecert: " << control::name(k) << " does not run: " << suite.unavailable_reason(k) << "\n";
    kinds = suite.available_of(kinds);
    std::vector<io::NamedRun> runs;
    for (control::ControllerKind k : kinds) {
      if (g.out_dir.empty()) {
        runs.emplace_back(k, suite.run(k, x0));
      } else {
        // --out also writes each run as a run log (docs/check-run.md) that check-run reads back:
        // the same run as suite.run, with the log filled on the way.
        sim::RunLog log;
        const std::unique_ptr<sim::OuterController> outer = suite.make_outer(k);
        runs.emplace_back(k, sim::run_closed_loop(suite.spec(k), outer.get(), x0, &log));
        log.controller = control::name(k);
        log.model = control::has_l1_layer(k) ? "rmpc_l1" : "rmpc";
        write_result(g, std::string("simulate-") + control::name(k) + ".csv",
                     io::run_log_csv(log, "tubecert simulate, problem " + p.name + " (" + a->file + "), controller " +
                                              control::name(k)));
      }
      all_hold = all_hold && runs.back().second.all_certificates_hold();
    }
    // One controller or all: the same shape ({"controllers": {NAME: run}}, docs/json.md); the
    // controllers that cannot run are under "unavailable" with the reason.
    const std::string json = io::simulate_report_json(p, runs, io::unavailable_controllers(suite)) + "\n";
    write_result(g, "simulate.json", json);
    if (kinds.empty()) {  // the controller asked for needs a tube that does not fit: a finding
      if (g.json) std::cout << json;
      else
        for (const io::CheckLine& c : eval::tube_fit_checks(sets)) std::cout << "[FAIL] " << c.name << ": " << c.detail << "\n";
      return int(kCertificateFailed);
    }
    std::filesystem::path figure;
    if (!a->svg_dir.empty()) {
      figure = std::filesystem::path(a->svg_dir) / "simulate.svg";
      g.outputs->stage(figure, io::simulate_figure_svg(d, sets, runs), "--svg");
    }
    std::cout << (g.json ? json : io::simulate_report_text(d, runs));
    if (!g.json && !figure.empty()) std::cout << "wrote " << io::text_escape(figure.string()) << "\n";
    return all_hold ? int(kOk) : int(kCertificateFailed);
  };
}

}  // namespace
TUBECERT_REGISTER_COMMAND("simulate", setup_simulate);
}  // namespace tubecert::cli
