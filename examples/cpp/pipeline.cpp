// The library from a user's side: load a problem, derive the design and the tube sets, run the
// two tube controllers from the problem's trajectory_x0 with their certificates, then the whole
// verdict of `tubecert certify`. Built against the installed package by tests/package (which
// checks that the certificates it prints are the ones `tubecert simulate` prints).
//
//   pipeline PROBLEM.yaml [--no-sweep]
#include <cstdio>
#include <cstring>
#include <exception>

#include "tubecert/certify/certify.h"
#include "tubecert/control/controllers.h"
#include "tubecert/design/design.h"
#include "tubecert/design/tube_sets.h"
#include "tubecert/error.h"
#include "tubecert/eval/sweep.h"
#include "tubecert/io/problem_file.h"

namespace tc = tubecert;

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: pipeline PROBLEM.yaml [--no-sweep]\n");
    return 2;
  }
  try {
    // 1. The problem file (validated: bad input throws tc::InputError with file, key, expected, got).
    const tc::Problem problem = tc::io::load_problem(argv[1]);
    // 2. The design: the ℓ1 loop, the two tube models (gains, W, W_ℓ1).
    const tc::design::Design design = tc::design::make_design(problem);
    // 3. The exact sets of both models (sets.rmpc, sets.rmpc_l1; one whose tube does not fit is a stand-in).
    const tc::design::ModelSets sets = tc::design::compute_tube_sets_all(design);
    // 4. One run of each tube controller, with the trajectory certificates decided exactly.
    const tc::control::ControllerSuite suite(design, sets);
    if (problem.trajectory_x0) {
      const Eigen::VectorXd x0 = tc::eval::start_inside(tc::design::to_polytope(problem.X), *problem.trajectory_x0);
      for (tc::control::ControllerKind kind : suite.available_of({tc::control::ControllerKind::Rmpc,
                                                                   tc::control::ControllerKind::RmpcL1})) {
        const tc::sim::ClosedLoopRun run = suite.run(kind, x0);
        std::printf("%s certificates:\n", tc::control::name(kind));
        for (const tc::sim::RunCertificate& c : run.certificates)
          std::printf("  [%s] %s margin %.4g at k = %d\n", c.holds ? " ok " : "FAIL", c.name.c_str(), c.margin, c.step);
      }
    }
    // 5. The verdict of `tubecert certify` (the same stages, lines and pass rule).
    tc::certify::Options options;
    options.sweep = !(argc > 2 && std::strcmp(argv[2], "--no-sweep") == 0);
    const tc::certify::Report report = tc::certify::certify(problem, options);
    for (const tc::eval::CheckLine& line : report.checks)
      if (!line.holds) std::printf("%s %s: %s\n", line.finding_only ? "FINDING" : "FAIL", line.name.c_str(), line.detail.c_str());
    std::printf("certify %s: %zu checks, %zu failed, %zu findings\n", report.passed() ? "PASSED" : "FAILED",
                report.checks.size(), tc::eval::count_failed(report.checks), tc::eval::count_findings(report.checks));
    return report.passed() ? 0 : 1;
  } catch (const tc::Error& e) {
    std::fprintf(stderr, "pipeline: %s: %s\n", tc::error_kind_name(e.kind()), e.what());
    return tc::exit_status(e.kind());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "pipeline: internal error: %s\n", e.what());
    return 3;
  }
}
