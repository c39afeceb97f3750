// The verdict for Python (certify/certify.h): tubecert.certify runs every stage of
// `tubecert certify` through certify::certify and returns its check lines, its verdict and
// the products the stages computed. Attribute names are the keys of `certify --json`.
#include <chrono>
#include <exception>
#include <mutex>
#include <string>

#include "common.h"
#include "tubecert/certify/certify.h"
#include "tubecert/io/bounds_report.h"
#include "tubecert/io/disturbance_report.h"
#include "tubecert/proofs_check/report.h"

namespace tubecert::python {
namespace {

/// What certify() returned, with the Python objects that view its products.
struct PyCertifyReport {
  std::shared_ptr<certify::Report> report;
  py::object problem;  // the Problem passed in
  py::object design;   // a Design
  py::object sets;     // a TubeSets, or None when the design has no tube models
};

/// The sweep's progress, forwarded to a Python callable (or none: then only Ctrl-C is looked
/// for). certify::certify calls it from the thread that runs the sweep's region (the calling
/// thread, eval/sweep.h), without the GIL: it takes a mutex (one call at a time), then the GIL.
/// A Python exception of the callable, or a pending KeyboardInterrupt, is kept (it is a Python
/// object: destroyed or rethrown with the GIL held) and the sweep is stopped by a plain C++
/// exception, ProgressStopped, which run_sweep rethrows after its parallel region; run_certify
/// then raises the kept Python exception.
struct ProgressStopped : std::exception {
  const char* what() const noexcept override { return "stopped by the progress callback or Ctrl-C"; }
};

struct ProgressForward {
  py::object fn;  // touched only with the GIL held; None: only the signal check
  std::mutex mutex;
  std::chrono::steady_clock::time_point last{};
  bool stopped = false;
  std::exception_ptr error;  // destroyed or rethrown with the GIL held

  void operator()(std::int64_t done, std::int64_t total) {
    const std::lock_guard<std::mutex> lock(mutex);
    if (stopped) throw ProgressStopped();
    const auto now = std::chrono::steady_clock::now();
    // At most ten calls a second (the sweep reports every point), and always the last one.
    if (done < total && now - last < std::chrono::milliseconds(100)) return;
    last = now;
    py::gil_scoped_acquire gil;
    try {
      if (PyErr_CheckSignals() != 0) throw py::error_already_set();
      if (!fn.is_none()) fn(done, total);
    } catch (...) {
      error = std::current_exception();
      stopped = true;
    }
    if (stopped) throw ProgressStopped();
  }
};

py::dict check_dict(const eval::CheckLine& c) {
  py::dict d;
  d["name"] = c.name;
  d["holds"] = c.holds;
  d["finding_only"] = c.finding_only;
  d["detail"] = c.detail;
  return d;
}

std::string status_word(const eval::CheckLine& c) { return c.holds ? "PASS" : c.finding_only ? "FINDING" : "FAIL"; }

py::dict timings_dict(const certify::Report& r) {
  py::dict d;
  for (const auto& [stage, s] : r.timings) d[py::str(stage)] = s;
  return d;
}

PyCertifyReport run_certify(std::shared_ptr<Problem> problem, py::object grid_step, bool adversarial, bool sweep,
                            bool strict, int threads, py::object progress, py::object time_limit) {
  const Problem& p = *problem;
  certify::Options o;
  if (!time_limit.is_none()) {
    // This call's own budget (the size limits stay those in force); validated before any work.
    o.budget = Budget{time_limit.cast<double>(), size_limits()};
    o.budget->validate();
  }
  if (!grid_step.is_none()) {
    o.grid_step = to_rational(grid_step, "grid_step");
    o.grid.step_key = "grid_step";
  }
  o.adversarial = adversarial;
  o.sweep = sweep;
  o.strict = strict;
  o.threads = threads;
  // `o` (and with it the forwarder, which holds a Python object) outlives the GIL's release.
  // Always installed: without a callback it still looks for Ctrl-C during the sweep.
  auto forward = std::make_shared<ProgressForward>();
  forward->fn = progress;
  o.progress = [forward](std::int64_t done, std::int64_t total) { (*forward)(done, total); };
  auto report = std::make_shared<certify::Report>();
  try {
    py::gil_scoped_release release;
    *report = certify::certify(p, o);
  } catch (const ProgressStopped&) {
    // The sweep stopped at a progress report: the callback's exception or the KeyboardInterrupt.
  }
  // The report is dropped for an exception of the callback or a Ctrl-C: during the sweep they
  // stop it at its next progress report; in the stages before it (which have no report) they
  // are raised here, when certify returns.
  if (forward->error) std::rethrow_exception(forward->error);
  if (PyErr_CheckSignals() != 0) throw py::error_already_set();

  PyCertifyReport r;
  r.report = report;
  r.problem = py::cast(problem);  // the caller's object (the registered instance)
  r.design = py::cast(std::const_pointer_cast<design::Design>(report->design));
  r.design.attr("_problem") = r.problem;
  r.sets = py::none();
  if (report->design->has_tube_models) {
    auto h = std::make_shared<SetsHolder>();
    h->design = report->design;
    h->sets = std::move(report->sets);
    for (const auto& [stage, s] : report->timings)
      if (stage == "sets") h->seconds = s;
    r.sets = py::cast(h);
    py::detail::keep_alive_impl(r.sets, r.design);  // sets.design is this Design (with its problem)
  }
  return r;
}

}  // namespace

void init_certify(py::module_& m) {
  py::class_<eval::CheckLine>(m, "Check",
                              "One line of the verdict (eval/checks.h): what is checked, whether it holds, whether it "
                              "is only a finding (failing the verdict only when strict), and the detail.")
      .def_readonly("name", &eval::CheckLine::name)
      .def_readonly("holds", &eval::CheckLine::holds)
      .def_readonly("finding_only", &eval::CheckLine::finding_only)
      .def_readonly("detail", &eval::CheckLine::detail)
      .def_property_readonly("status", &status_word, "PASS, FINDING (a finding that does not hold) or FAIL, as the "
                                                     "program's text prints it.")
      .def("to_dict", &check_dict, "The line as `certify --json` writes it: name, holds, finding_only, detail.")
      .def("__repr__", [](const eval::CheckLine& c) {
        return "<tubecert.Check " + status_word(c) + " '" + c.name + "': " + c.detail + ">";
      });

  py::class_<PyCertifyReport>(m, "CertifyReport",
                              "The verdict of tubecert.certify (the keys of `certify --json`) and what its stages "
                              "computed.")
      .def_property_readonly("passed", [](const PyCertifyReport& r) { return r.report->passed(); },
                             "Every check holds, or is a finding and the run is not strict.")
      .def_property_readonly("strict", [](const PyCertifyReport& r) { return r.report->strict; })
      .def_property_readonly("checks",
                             [](const PyCertifyReport& r) {
                               py::list l;
                               for (const eval::CheckLine& c : r.report->checks) l.append(py::cast(c));
                               return l;
                             },
                             "The check lines in stage order: bounds, sets, disturbance, proofs-check, sweep.")
      .def_property_readonly("timings", [](const PyCertifyReport& r) { return timings_dict(*r.report); },
                             "Wall time of each stage in run order (seconds).")
      .def_property_readonly("n_failed", [](const PyCertifyReport& r) { return eval::count_failed(r.report->checks); },
                             "Lines that do not hold and are not findings (they fail whatever strict is).")
      .def_property_readonly("n_findings",
                             [](const PyCertifyReport& r) { return eval::count_findings(r.report->checks); },
                             "Findings that do not hold (they fail only when strict).")
      .def_readonly("problem", &PyCertifyReport::problem)
      .def_readonly("design", &PyCertifyReport::design)
      .def_readonly("sets", &PyCertifyReport::sets,
                    "The TubeSets the certificates are of (rmpc and rmpc_l1; a model whose tube does not fit has fits "
                    "False).")
      .def_property_readonly("unavailable",
                             [](const PyCertifyReport& r) {
                               py::dict d;
                               for (const auto& [k, why] : r.report->unavailable) d[control::name(k)] = why;
                               return d;
                             },
                             "The controllers of the seven that cannot run on this problem, with the reason.")
      .def("_bounds_json",
           [](const PyCertifyReport& r) { return io::bounds_report_json(r.report->problem, r.report->bounds, -1); })
      .def("_disturbance_json",
           [](const PyCertifyReport& r) {
             return io::disturbance_report_json(r.report->problem, r.report->design->loop, r.report->disturbance, -1);
           })
      .def("_proofs_check_json", [](const PyCertifyReport& r) { return proofs::proofs_report_json(r.report->proofs); })
      .def("_sweep",
           [](const PyCertifyReport& r) -> py::object {
             if (!r.report->sweep) return py::none();
             const certify::Report& c = *r.report;
             py::dict d = sweep_dict(*c.sweep, c.grid, c.metrics ? &*c.metrics : nullptr);
             return d;
           })
      .def("to_dict",
           [](const PyCertifyReport& r) {
             py::dict d;
             d["strict"] = r.report->strict;
             d["passed"] = r.report->passed();
             py::list l;
             for (const eval::CheckLine& c : r.report->checks) l.append(check_dict(c));
             d["checks"] = l;
             d["timings"] = timings_dict(*r.report);
             return d;
           },
           "The keys of `certify --json` (without the envelope): strict, passed, checks (dicts), timings.")
      .def("__repr__", [](const PyCertifyReport& r) {
        const std::vector<eval::CheckLine>& l = r.report->checks;
        return "<tubecert.CertifyReport '" + r.report->problem.name + "': " + (r.report->passed() ? "PASSED" : "FAILED") +
               ", " + std::to_string(l.size()) + " checks, " + std::to_string(eval::count_failed(l)) + " failed, " +
               std::to_string(eval::count_findings(l)) + " findings" + (r.report->strict ? " (strict)" : "") + ">";
      });

  m.def("certify", &run_certify, py::arg("problem"), py::arg("grid_step") = py::none(), py::arg("adversarial") = true,
        py::arg("sweep") = true, py::arg("strict") = false, py::arg("threads") = 0, py::arg("progress") = py::none(),
        py::arg("time_limit") = py::none(),
        "The verdict of `tubecert certify` (certify::certify): every stage, its check lines and the one pass rule. "
        "grid_step: δ of the sweep's grid (default the problem's evaluation.grid_step); adversarial=False is "
        "--no-adversarial, sweep=False --no-sweep, strict=True --strict; threads: the sweep's (0: all cores). "
        "progress(done, total) in grid points, from the calling thread with the GIL, at most ten times a second. "
        "The GIL is released during the call; Ctrl-C or an exception of progress stops the sweep at its next progress "
        "report (at most 0.1 s later) and is raised then; in the stages before the sweep it is raised when they end. "
        "time_limit: seconds this call may take (LimitError when reached; <= 0: none), in force for this call only; "
        "None: the budget of set_time_limit.");
}

}  // namespace tubecert::python
