// Closed-loop runs and the grid sweep for Python (sim/closed_loop.h, eval/sweep.h,
// eval/metrics.h). Attribute names are the keys of `tubecert simulate --json` and
// `tubecert sweep --json` (docs/json.md).
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "common.h"
#include "tubecert/eval/metrics.h"
#include "tubecert/eval/sweep.h"
#include "tubecert/mpc/ipopt_qp.h"

namespace tubecert::python {
namespace {

using HolderPtr = std::shared_ptr<SetsHolder>;

struct PyRun {
  std::string controller;
  bool available = true;
  std::string unavailable_reason;
  sim::ClosedLoopRun run;
  Eigen::Index n = 0;
};

control::ControllerKind controller_kind(const std::string& name) {
  if (auto k = control::parse_controller(name)) return *k;
  throw py::value_error("controller: expected one of LQR, MPC, RMPC, L1AC, LQR-L1, MPC-L1, RMPC-L1, got '" + name + "'");
}

/// The double a run starts from: evaluation.trajectory_x0 (None) or the given point, exactly
/// inside X, by the rule of the grid and the CLI's --x0 (eval::start_inside).
Eigen::VectorXd start_point(const Problem& p, py::handle x0) {
  const Polytope X = design::to_polytope(p.X);
  if (x0.is_none()) {
    if (!p.trajectory_x0)
      throw InputError(p.source_file, "evaluation.trajectory_x0", "an initial state (give x0)", "none");
    return eval::start_inside(X, *p.trajectory_x0);
  }
  const QVector q = to_qvector(x0, p.n(), "x0");
  if (!p.X.contains(q)) throw InputError("", "x0", "an initial state inside X (constraints.X)", "a point outside X");
  return eval::start_inside(X, q);
}

py::object violation(const std::optional<sim::Violation>& v) {
  if (!v) return py::none();
  py::dict d;
  d["step"] = v->step;
  d["constraint"] = v->constraint;
  d["amount"] = v->amount;
  d["detail"] = v->detail;
  d["proven"] = v->proven;
  return d;
}

PyRun run_one(const SetsHolder& h, const std::string& name, py::handle x0) {
  const control::ControllerKind k = controller_kind(name);
  PyRun r;
  r.controller = control::name(k);
  r.n = h.design->problem.n();
  const Eigen::VectorXd start = start_point(h.design->problem, x0);
  const control::ControllerSuite* suite;
  {
    py::gil_scoped_release release;
    suite = &h.suite();
  }
  if (!suite->available(k)) {
    r.available = false;
    r.unavailable_reason = suite->unavailable_reason(k);
    r.run.x0 = start;
    return r;
  }
  py::gil_scoped_release release;
  r.run = suite->run(k, start);
  return r;
}

template <class F>
py::array_t<double> per_step(const PyRun& r, F f) {
  py::array_t<double> a(static_cast<py::ssize_t>(r.run.steps.size()));
  auto w = a.mutable_unchecked<1>();
  for (std::size_t i = 0; i < r.run.steps.size(); ++i) w(static_cast<py::ssize_t>(i)) = f(r.run.steps[i]);
  return a;
}

py::list grid_points(const eval::Grid& grid, const std::vector<std::int64_t>& ids) {
  py::list l;
  for (std::int64_t id : ids) {
    py::dict d;
    d["id"] = id;
    py::list x;
    for (Eigen::Index j = 0; j < grid.points.cols(); ++j) x.append(grid.points(id, j));
    d["x"] = x;
    l.append(d);
  }
  return l;
}

}  // namespace

py::dict metrics_dict(const eval::Metrics& m, const eval::Grid& grid) {
  py::dict d;
  d["planar"] = m.planar;
  d["measure"] = m.planar ? "area" : "volume";
  d["area_X"] = m.area_X;
  py::dict kh;
  kh["RMPC"] = m.area_K_H_rmpc;
  kh["RMPC-L1"] = m.area_K_H_rmpc_l1;
  d["K_H_area"] = kh;
  // K_H's volume proven in [lo, hi] when it is an n-D sum (K̄_H ⊕ Z, n >= 3) and not exact.
  auto enclosure = [](const std::optional<eval::Metrics::VolumeEnclosure>& b) -> py::object {
    if (!b) return py::none();
    py::dict e;
    e["lo"] = b->lo;
    e["hi"] = b->hi;
    e["method"] = b->method;
    return e;
  };
  py::dict khb;
  khb["RMPC"] = enclosure(m.K_H_bounds_rmpc);
  khb["RMPC-L1"] = enclosure(m.K_H_bounds_rmpc_l1);
  d["K_H_area_bounds"] = khb;
  d["ball_sides"] = m.ball_sides;
  py::dict cs;
  for (const eval::ControllerMetrics& c : m.controllers) {
    py::dict e;
    e["n_feasible"] = c.n_feasible;
    e["n_feasible_outer"] = c.n_feasible_outer;
    e["area"] = c.area;
    e["area_pct_of_rmpc_l1"] = c.area_pct_of_rmpc_l1;
    e["final_error_min"] = c.final_error_min;
    e["final_error_max"] = c.final_error_max;
    e["cost_max"] = c.cost_max;
    e["reference_outside_U"] = c.reference_outside_U;
    if (control::is_tube(c.kind)) {
      e["area_K_H"] = c.area_K_H;
      e["area_K_H_pct_of_rmpc_l1"] = c.area_K_H_pct_of_rmpc_l1;
      e["certificate_failures"] = c.certificate_failures;
    }
    e["approximation"] = PySet{c.approximation, std::string("K_N_delta ") + control::name(c.kind), {}, {}, {}};
    cs[control::name(c.kind)] = e;
  }
  d["controllers"] = cs;
  py::dict sub;
  for (const auto& [zeta, entries] : m.sublevel) {
    py::dict z;
    for (std::size_t i = 0; i < entries.size() && i < m.controllers.size(); ++i) {
      const eval::SublevelMetrics& s = entries[i];
      py::dict e;
      e["area"] = s.area;
      e["n_points"] = s.n_points;
      e["pct"] = s.pct;
      e["subset_of_rmpc_l1"] = s.subset_of_rmpc_l1;
      e["superset_of_rmpc_l1"] = s.superset_of_rmpc_l1;
      z[control::name(m.controllers[i].kind)] = e;
    }
    sub[py::str(zeta)] = z;
  }
  d["sublevel"] = sub;
  py::dict val;
  for (const eval::Validation& v : m.validation) {
    py::dict e;
    e["feasible_outside_K_H"] = grid_points(grid, v.feasible_outside_K_H);
    e["in_K_H_infeasible"] = grid_points(grid, v.in_K_H_infeasible);
    e["in_K_H_infeasible_on_boundary"] = v.in_K_H_infeasible_on_boundary;
    e["n_in_K_H"] = v.n_in_K_H;
    e["holds"] = v.feasible_outside_K_H.empty();
    if (v.rounding_exposed_outside_K_H >= 0) e["rounding_exposed_outside_K_H"] = v.rounding_exposed_outside_K_H;
    val[control::name(v.kind)] = e;
  }
  d["validation"] = val;
  return d;
}

py::dict sweep_dict(const eval::SweepResult& r, const eval::Grid& grid, const eval::Metrics* metrics) {
  py::dict out;
  out["grid_step"] = to_double(r.grid_step);
  out["grid_step_exact"] = to_fraction(r.grid_step);
  out["n_grid"] = r.n_grid;
  out["qp_count"] = r.qp_count;
  out["points"] = array(grid.points);
  py::dict per;
  for (const eval::ControllerSweep& c : r.controllers) {
    const std::size_t np = c.points.size();
    py::array_t<bool> feas(np), feas_o(np), certs(np);
    py::array_t<double> cost(np), cost_o(np), ferr(np);
    py::array_t<std::int64_t> steps(np), fstep(np);
    py::list failure, failed_cert;
    for (std::size_t i = 0; i < np; ++i) {
      const eval::PointOutcome& o = c.points[i];
      const auto j = static_cast<py::ssize_t>(i);
      feas.mutable_at(j) = o.feasible;
      feas_o.mutable_at(j) = o.feasible_outer;
      certs.mutable_at(j) = o.certificates_hold;
      cost.mutable_at(j) = o.cost;
      cost_o.mutable_at(j) = o.cost_outer;
      ferr.mutable_at(j) = o.final_error;
      steps.mutable_at(j) = o.steps;
      fstep.mutable_at(j) = o.failure_step;
      failure.append(o.failure);
      failed_cert.append(o.failed_certificate);
    }
    py::dict e;
    e["feasible"] = feas;
    e["feasible_outer"] = feas_o;
    e["cost"] = cost;
    e["cost_outer"] = cost_o;
    e["final_error"] = ferr;
    e["steps"] = steps;
    e["failure"] = failure;
    e["failure_step"] = fstep;
    e["certificates_hold"] = certs;
    e["failed_certificate"] = failed_cert;
    per[control::name(c.kind)] = e;
  }
  out["runs"] = per;
  if (metrics) out["metrics"] = metrics_dict(*metrics, grid);
  return out;
}

namespace {

// RunCertificate and Run (one closed-loop run with its certificates).
void init_run_types(py::module_& m) {
  py::class_<sim::RunCertificate>(m, "RunCertificate",
                                  "A trajectory certificate of a tube run, aggregated over its steps (sim/closed_loop.h).")
      .def_readonly("name", &sim::RunCertificate::name)
      .def_property_readonly("id", [](const sim::RunCertificate& c) { return c.name; }, "The same as name.")
      .def_readonly("holds", &sim::RunCertificate::holds)
      .def_property_readonly("margin", [](const sim::RunCertificate& c) -> py::object {
        if (!c.evaluations) return py::none();
        return py::float_(c.margin);
      }, "The worst margin over the steps (None when never evaluated; >= 0 iff it holds).")
      .def_readonly("margin_exact", &sim::RunCertificate::margin_exact)
      .def_readonly("step", &sim::RunCertificate::step)
      .def_readonly("where", &sim::RunCertificate::where)
      .def_readonly("evaluations", &sim::RunCertificate::evaluations)
      .def_readonly("premise_failed_steps", &sim::RunCertificate::premise_failed_steps)
      .def("__repr__", [](const sim::RunCertificate& c) {
        return "<RunCertificate '" + c.name + "' " + (c.holds ? "holds" : "FAILS") + " at k = " + std::to_string(c.step) + ">";
      });

  py::class_<PyRun>(m, "Run",
                    "One closed-loop run (the keys of `simulate --json`). Per-step arrays: u, v (steps,), "
                    "w, x0_star (steps, n; NaN rows where there is no plan), x (steps + 1, n) when completed.")
      .def_readonly("controller", &PyRun::controller)
      .def_readonly("available", &PyRun::available)
      .def_readonly("unavailable_reason", &PyRun::unavailable_reason)
      .def_property_readonly("x0", [](const PyRun& r) { return array(r.run.x0); })
      .def_property_readonly("x", [](const PyRun& r) { return stack(r.run.x, r.n); })
      .def_property_readonly("u", [](const PyRun& r) { return per_step(r, [](const sim::StepRecord& s) { return s.u; }); })
      .def_property_readonly("v", [](const PyRun& r) { return per_step(r, [](const sim::StepRecord& s) { return s.v; }); })
      .def_property_readonly("w", [](const PyRun& r) {
        std::vector<Eigen::VectorXd> rows;
        for (const sim::StepRecord& s : r.run.steps) rows.push_back(s.w);
        return stack(rows, r.n);
      })
      .def_property_readonly("x0_star", [](const PyRun& r) {
        std::vector<Eigen::VectorXd> rows;
        for (const sim::StepRecord& s : r.run.steps) rows.push_back(s.has_plan ? s.x0_star : Eigen::VectorXd());
        return stack(rows, r.n);
      }, "x̄0*(k) of the tube controllers' plans (and x(k) for the nominal MPCs); NaN where none.")
      .def_property_readonly("theta_hat", [](const PyRun& r) {
        std::vector<Eigen::VectorXd> rows;
        for (const sim::StepRecord& s : r.run.steps)
          rows.push_back(s.rho_hat.size() == r.n + 1 ? Eigen::VectorXd(s.rho_hat.head(r.n)) : Eigen::VectorXd());
        return stack(rows, r.n);
      }, "θ̂(k), the ℓ1 layer's estimate used at step k, as a (steps, n) array (NaN rows for controllers without the layer).")
      .def_property_readonly("xi_hat", [](const PyRun& r) {
        return per_step(r, [&r](const sim::StepRecord& s) {
          return s.rho_hat.size() == r.n + 1 ? s.rho_hat(r.n) : std::numeric_limits<double>::quiet_NaN();
        });
      }, "ξ̂(k), the ℓ1 layer's estimate used at step k, as a (steps,) array (NaN for controllers without the layer).")
      .def_property_readonly("qp_status", [](const PyRun& r) {
        py::list l;
        for (const sim::StepRecord& s : r.run.steps) l.append(s.qp_status.empty() ? py::object(py::none()) : py::str(s.qp_status));
        return l;
      })
      .def_property_readonly("qp_iterations", [](const PyRun& r) {
        py::array_t<std::int64_t> a(static_cast<py::ssize_t>(r.run.steps.size()));
        auto w = a.mutable_unchecked<1>();
        for (std::size_t i = 0; i < r.run.steps.size(); ++i) w(static_cast<py::ssize_t>(i)) = r.run.steps[i].qp_iterations;
        return a;
      })
      .def_property_readonly("predicted", [](const PyRun& r) {
        py::list l;
        for (const sim::StepRecord& s : r.run.steps) l.append(stack(s.predicted, r.n));
        return l;
      }, "Per step, the plan x̄0*, …, x̄H* as an (H + 1, n) array (empty without a plan).")
      .def_property_readonly("completed", [](const PyRun& r) { return r.run.completed; })
      .def_property_readonly("feasible", [](const PyRun& r) { return r.run.feasible; })
      .def_property_readonly("feasible_outer", [](const PyRun& r) { return r.run.feasible_outer; })
      .def_property_readonly("violation", [](const PyRun& r) { return violation(r.run.violation); })
      .def_property_readonly("violation_outer", [](const PyRun& r) { return violation(r.run.violation_outer); })
      .def_property_readonly("cost", [](const PyRun& r) { return r.run.cost; })
      .def_property_readonly("cost_outer", [](const PyRun& r) { return r.run.cost_outer; })
      .def_property_readonly("final_error", [](const PyRun& r) -> py::object {
        if (!r.run.completed) return py::none();
        return py::float_(r.run.final_error);
      })
      .def_property_readonly("certificates", [](const PyRun& r) { return r.run.certificates; })
      .def_property_readonly("all_certificates_hold", [](const PyRun& r) { return r.run.all_certificates_hold(); })
      .def("__repr__", [](const PyRun& r) {
        if (!r.available) return "<tubecert.Run " + r.controller + ": not available>";
        return "<tubecert.Run " + r.controller + ": " + std::to_string(r.run.steps.size()) + " steps, " +
               (r.run.feasible ? "feasible" : "infeasible") +
               (r.run.certificates.empty() ? std::string() : r.run.all_certificates_hold() ? ", certificates hold" : ", A CERTIFICATE FAILS") +
               ">";
      });
}

// simulate() and simulate_l1(): runs of the controllers and of the l1 loop alone.
void init_simulate(py::module_& m) {
  m.def(
      "simulate",
      [](HolderPtr sets, py::object controller, py::object x0) -> py::object {
        if (controller.is_none() || (py::isinstance<py::str>(controller) && (py::str(controller).cast<std::string>() == "all"))) {
          py::dict out;
          for (control::ControllerKind k : control::kAllControllers) out[control::name(k)] = run_one(*sets, control::name(k), x0);
          return out;
        }
        if (py::isinstance<py::str>(controller)) return py::cast(run_one(*sets, controller.cast<std::string>(), x0));
        py::dict out;
        for (py::handle c : controller) {
          const std::string name = py::str(c);
          PyRun r = run_one(*sets, name, x0);
          out[py::str(r.controller)] = std::move(r);
        }
        return out;
      },
      py::arg("sets"), py::arg("controller") = "all", py::arg("x0") = py::none(),
      "Closed-loop runs (the CLI's `simulate`): controller a name (a Run), a list of names or 'all' (a dict "
      "name -> Run, in the order LQR, MPC, RMPC, L1AC, LQR-L1, MPC-L1, RMPC-L1). x0: numbers (floats are the "
      "doubles they are, Fractions and strings exact), default the problem's evaluation.trajectory_x0. A "
      "controller that cannot run is a Run with available False and the reason.");

  // ---- the sweep -------------------------------------------------------------------------------
  m.def(
      "_sweep",
      [](HolderPtr h, py::object grid_step, py::object controllers, int threads, py::object progress, int chunks) {
        const Problem& p = h->design->problem;
        const Rational step = grid_step.is_none() ? p.grid_step : to_rational(grid_step, "grid_step");
        eval::GridOptions go;
        if (!grid_step.is_none()) go.step_key = "grid_step";
        std::vector<control::ControllerKind> kinds;
        if (controllers.is_none()) kinds.assign(control::kAllControllers.begin(), control::kAllControllers.end());
        else
          for (py::handle c : controllers) kinds.push_back(controller_kind(py::str(c)));
        std::unique_ptr<control::ControllerSuite> suite;
        eval::Grid grid;
        {
          py::gil_scoped_release release;
          control::ControllerOptions co;
          co.record = sim::RecordLevel::Summary;
          co.exact_margins = false;  // as the CLI's sweep: verdicts by the certified filter
          suite = std::make_unique<control::ControllerSuite>(*h->design, h->sets, co);
          grid = eval::make_grid(h->design->rmpc.X, step, go);
        }
        eval::SweepOptions so;
        so.controllers = suite->available_of(kinds);
        so.threads = threads;
        // The grid in interleaved shards (the same result as unsplit: eval/sweep.h), so that
        // Ctrl-C and the progress callback are served between shards, with the GIL held.
        const int count = static_cast<int>(std::max<Eigen::Index>(1, std::min<Eigen::Index>(chunks, grid.size())));
        std::vector<eval::SweepResult> parts;
        for (int i = 0; i < count; ++i) {
          so.shard = eval::Shard{i, count};
          {
            py::gil_scoped_release release;
            parts.push_back(eval::run_sweep(*suite, grid, so));
          }
          if (PyErr_CheckSignals() != 0) throw py::error_already_set();
          if (!progress.is_none()) progress(i + 1, count);
        }
        eval::SweepResult r;
        std::optional<eval::Metrics> metrics;
        {
          py::gil_scoped_release release;
          r = count == 1 ? std::move(parts.front()) : eval::merge_shards(std::move(parts));
          metrics = eval::compute_metrics(r, grid, h->sets, p);
        }
        py::dict out = sweep_dict(r, grid, &*metrics);
        py::dict unavailable;
        for (control::ControllerKind k : kinds)
          if (!suite->available(k)) unavailable[control::name(k)] = suite->unavailable_reason(k);
        out["unavailable"] = unavailable;
        return out;
      },
      py::arg("sets"), py::arg("grid_step") = py::none(), py::arg("controllers") = py::none(), py::arg("threads") = 0,
      py::arg("progress") = py::none(), py::arg("chunks") = 32);
}

}  // namespace

void init_sim(py::module_& m) {
  init_run_types(m);
  init_simulate(m);
}

}  // namespace tubecert::python
