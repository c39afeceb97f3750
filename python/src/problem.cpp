// Problems, bounds, disturbance estimates and the design stage, for Python.
#include <string>

#include "common.h"
#include "tubecert/adaptive/bounds.h"
#include "tubecert/eval/disturbance.h"
#include "tubecert/io/bounds_report.h"
#include "tubecert/io/disturbance_report.h"
#include "tubecert/io/problem_file.h"
#include "tubecert/io/run_log_file.h"
#include "tubecert/io/user_number.h"

namespace tubecert::python {
namespace {

using ProblemPtr = std::shared_ptr<Problem>;
using DesignPtr = std::shared_ptr<design::Design>;

py::dict interval_dict(const Interval& i) {
  py::dict d;
  d["lo"] = to_fraction(i.lo);
  d["hi"] = to_fraction(i.hi);
  return d;
}

py::dict halfspace_dict(const HalfspaceSet& s) {
  py::dict d;
  if (s.box_lo && s.box_hi) {
    py::dict box;
    box["lo"] = fraction_list(*s.box_lo);
    box["hi"] = fraction_list(*s.box_hi);
    d["box"] = box;
  } else {
    d["A"] = fraction_rows(s.A);
    d["b"] = fraction_list(s.b);
  }
  return d;
}

/// plant.sample_time of a Problem object: the library keeps it out of the Problem (only
/// check-run reads it), so load and from_dict store it in the object's __dict__ as
/// "_sample_time" (a Fraction, or absent).
py::object sample_time_of(py::handle self) {
  py::object d = py::reinterpret_borrow<py::object>(self).attr("__dict__");
  if (d.contains("_sample_time")) return d["_sample_time"];
  return py::none();
}

/// The problem as a dict with the problem file's keys (docs/problem-file.md), every number an
/// exact fractions.Fraction (integers: int). Problem.from_dict reads it back to the same problem.
py::dict problem_dict(py::object self) {
  const Problem& p = self.cast<const Problem&>();
  py::dict d;
  d["name"] = p.name;
  py::dict plant;
  plant["A"] = fraction_rows(p.A);
  plant["b"] = fraction_list(p.b);
  plant["c"] = fraction_list(p.c);
  plant["k_m"] = fraction_list(p.k_m);
  py::object ts = sample_time_of(self);
  if (!ts.is_none()) plant["sample_time"] = ts;
  d["plant"] = plant;
  py::dict constraints;
  constraints["X"] = halfspace_dict(p.X);
  constraints["U"] = interval_dict(p.U);
  constraints["V"] = interval_dict(p.V);
  d["constraints"] = constraints;
  py::dict unc;
  py::dict theta;
  theta["lo"] = fraction_list(p.theta_lo);
  theta["hi"] = fraction_list(p.theta_hi);
  unc["theta"] = theta;
  unc["xi"] = interval_dict(p.Xi);
  unc["theta_true"] = fraction_list(p.theta_true);
  unc["xi_true"] = to_fraction(p.xi_true);
  d["uncertainty"] = unc;
  py::dict l1;
  py::dict filter;
  if (p.filter.kind == FilterSpec::Kind::FirstOrder) {
    py::dict fo;
    fo["omega"] = to_fraction(p.filter.omega);
    filter["first_order"] = fo;
  } else {
    py::dict ss;
    ss["A"] = fraction_rows(p.filter.Ac);
    ss["b"] = fraction_list(p.filter.bc);
    ss["c"] = fraction_list(p.filter.cc);
    ss["d"] = to_fraction(p.filter.dc);
    filter["state_space"] = ss;
  }
  l1["filter"] = filter;
  l1["rho_hat0"] = fraction_list(p.rho_hat0);
  l1["lyapunov_R"] = fraction_rows(p.lyap_R);
  l1["cbar"] = fraction_list(p.cbar);
  d["l1"] = l1;
  py::dict mpc;
  mpc["Q"] = fraction_rows(p.Q);
  mpc["R"] = to_fraction(p.R);
  mpc["N"] = p.N;
  mpc["H"] = p.H;
  mpc["mrpi_epsilon"] = to_fraction(p.mrpi_epsilon);
  d["mpc"] = mpc;
  py::dict ev;
  ev["grid_step"] = to_fraction(p.grid_step);
  py::list zetas;
  for (const Rational& z : p.sublevels) zetas.append(to_fraction(z));
  ev["sublevels"] = zetas;
  ev["ball_sides"] = p.ball_sides;
  if (p.trajectory_x0) ev["trajectory_x0"] = fraction_list(*p.trajectory_x0);
  d["evaluation"] = ev;
  py::dict dist;
  dist["r_max"] = to_fraction(p.r_max);
  if (p.W_given) dist["W"] = halfspace_dict(*p.W_given);
  if (p.W_l1_given) dist["W_l1"] = halfspace_dict(*p.W_l1_given);
  if (p.E_u_given) dist["E_u"] = interval_dict(*p.E_u_given);
  d["disturbance"] = dist;
  return d;
}

py::array_t<double> qarray(const QMatrix& m) { return array(Eigen::MatrixXd(to_double(m))); }
py::array_t<double> qarray(const QVector& v) { return array(Eigen::VectorXd(to_double(v))); }

PySet make_set(const Polytope& P, std::string name) {
  PySet s;
  s.P = P;
  s.name = std::move(name);
  return s;
}

}  // namespace

namespace {

// Problem and the functions that load or check one, and the bounds and disturbance stages.
void init_problem_stage(py::module_& m) {
  py::class_<Problem, ProblemPtr>(m, "Problem",
                                  "A validated problem (docs/problem-file.md), exact. tubecert.load(path) or "
                                  "Problem.from_dict(d) make one; to_dict() gives its keys back.",
                                  py::dynamic_attr())
      .def_readonly("name", &Problem::name)
      .def_readonly("source_file", &Problem::source_file)
      .def_property_readonly("n", [](const Problem& p) { return p.n(); }, "State dimension.")
      .def_property_readonly("A", [](const Problem& p) { return qarray(p.A); })
      .def_property_readonly("b", [](const Problem& p) { return qarray(p.b); })
      .def_property_readonly("c", [](const Problem& p) { return qarray(p.c); })
      .def_property_readonly("k_m", [](const Problem& p) { return qarray(p.k_m); })
      .def_property_readonly("A_m", [](const Problem& p) { return qarray(p.A_m()); })
      .def_readonly("N", &Problem::N)
      .def_readonly("H", &Problem::H)
      .def_property_readonly("trajectory_x0",
                             [](const Problem& p) -> py::object {
                               if (!p.trajectory_x0) return py::none();
                               return qarray(*p.trajectory_x0);
                             })
      .def_property_readonly("X",
                             [](const Problem& p) { return make_set(design::to_polytope(p.X), "X"); },
                             "The state constraint X as a set.")
      .def_property_readonly("sample_time", [](py::object self) { return sample_time_of(self); },
                             "plant.sample_time as a Fraction (seconds), None when the file or dict has none.")
      .def("to_dict", &problem_dict,
           "The problem file's keys with every number an exact fractions.Fraction (integers as int); "
           "Problem.from_dict reads it back. Defaults are written out.")
      .def("__repr__", [](const Problem& p) {
        return "<tubecert.Problem '" + p.name + "' n=" + std::to_string(p.n()) +
               (p.source_file.empty() ? std::string() : " from " + p.source_file) + ">";
      });

  m.def(
      "load",
      [](const std::string& path) {
        ProblemPtr p;
        std::optional<Rational> ts;
        {
          py::gil_scoped_release release;
          p = std::make_shared<Problem>(io::load_problem(path));
          ts = io::read_sample_time(path);  // a file load_problem accepted: a valid number or none
        }
        py::object o = py::cast(p);
        if (ts) o.attr("_sample_time") = to_fraction(*ts);
        return o;
      },
      py::arg("path"), "Reads and validates a problem file (YAML). Raises tubecert.InputError.");
  m.def(
      "_user_number",
      [](const std::string& text) {
        const io::UserNumber u = io::read_user_number(text);
        if (!u.value) throw py::value_error("expected " + u.expected + ", got \"" + text + "\"");
        return to_fraction(*u.value);
      },
      py::arg("text"), "A number as a problem file reads it (\"0.1\" is 1/10).");
  m.def(
      "_parse_problem",
      [](const std::string& text, const std::string& file) {
        py::gil_scoped_release release;
        return std::make_shared<Problem>(io::parse_problem(text, file));
      },
      py::arg("text"), py::arg("file"));

  // ---- bounds, disturbance: the library's own JSON reporters, read back in Python ------------
  m.def(
      "_bounds_json",
      [](const Problem& p, py::object gamma0, py::object r_inf, double l1_tolerance) {
        BoundsOptions opt;
        opt.l1_tolerance = l1_tolerance;
        if (!gamma0.is_none()) opt.gamma0 = gamma0.cast<double>();
        if (!r_inf.is_none()) opt.r_inf = r_inf.cast<double>();
        py::gil_scoped_release release;
        const TheoremBounds b = compute_bounds(p, opt);
        return io::bounds_report_json(p, b, -1);
      },
      py::arg("problem"), py::arg("gamma0") = py::none(), py::arg("r_inf") = py::none(),
      py::arg("l1_tolerance") = BoundsOptions{}.l1_tolerance);

  m.def(
      "_disturbance_json",
      [](const Problem& p, bool random, bool adversarial, int runs, std::uint64_t seed, int steps) {
        eval::DisturbanceOptions opt;
        opt.experiment.steps = steps;
        opt.random.steps = steps;
        opt.random.runs = runs;
        opt.random.seed = seed;
        opt.adversarial.steps = steps;
        opt.adversarial.seed = seed;
        opt.run_random = random;
        opt.run_adversarial = adversarial;
        py::gil_scoped_release release;
        const design::Design d = design::make_design(p, design::DesignOptions::loop_only());
        const eval::DisturbanceReport rep = eval::estimate_disturbances(p, d.loop, opt);
        return io::disturbance_report_json(p, d.loop, rep, -1);
      },
      py::arg("problem"), py::arg("random") = true, py::arg("adversarial") = true,
      py::arg("runs") = eval::RandomOptions{}.runs, py::arg("seed") = eval::RandomOptions{}.seed,
      py::arg("steps") = 0);
}

// TubeModel, Design and make_design() (the design stage).
void init_design_stage(py::module_& m) {
  py::class_<design::TubeModel>(m, "TubeModel", "One prediction model of the design (design/design.h).")
      .def_readonly("key", &design::TubeModel::key)
      .def_readonly("title", &design::TubeModel::title)
      .def_property_readonly("A", [](const design::TubeModel& t) { return qarray(t.A); })
      .def_property_readonly("B", [](const design::TubeModel& t) { return qarray(t.B); })
      .def_property_readonly("K", [](const design::TubeModel& t) { return array(t.K_double); })
      .def_property_readonly("K_exact", [](const design::TubeModel& t) { return fraction_rows(t.K); })
      .def_readonly("K_significant_bits", &design::TubeModel::gain_significant_bits)
      .def_property_readonly("P_f", [](const design::TubeModel& t) { return array(t.P_f); })
      .def_readonly("closed_loop_spectral_radius", &design::TubeModel::closed_loop_radius)
      .def_property_readonly("W",
                             [](const design::TubeModel& t) {
                               PySet s = make_set(t.W, "W");
                               s.source = t.W_source;
                               s.key = t.W_key;
                               return s;
                             })
      .def_readonly("W_source", &design::TubeModel::W_source)
      .def_readonly("W_key", &design::TubeModel::W_key)
      .def_property_readonly("X", [](const design::TubeModel& t) { return make_set(t.X, "X"); })
      .def_property_readonly("V", [](const design::TubeModel& t) { return make_set(t.V, "V"); })
      .def_property_readonly("U", [](const design::TubeModel& t) { return make_set(t.U, "U"); })
      .def_readonly("H", &design::TubeModel::H)
      .def_property_readonly("epsilon", [](const design::TubeModel& t) { return to_fraction(t.epsilon); })
      .def_property_readonly("E_u",
                             [](const design::TubeModel& t) -> py::object {
                               if (!t.E_u) return py::none();
                               return py::cast(make_set(*t.E_u, "E_u"));
                             })
      .def_readonly("E_u_source", &design::TubeModel::E_u_source)
      .def_readonly("plant_input_note", &design::TubeModel::plant_input_note)
      .def("__repr__", [](const design::TubeModel& t) { return "<tubecert.TubeModel " + t.key + ">"; });

  py::class_<design::Design, DesignPtr>(m, "Design",
                                        "Everything a problem implies before any set is computed (design/design.h).",
                                        py::dynamic_attr())
      .def_property_readonly(
          "problem",
          [](py::object self) -> py::object {
            // The Problem the design was made from (kept by design() and certify()), else a copy.
            py::object d = self.attr("__dict__");
            if (d.contains("_problem")) return d["_problem"];
            return py::cast(std::make_shared<Problem>(self.cast<const design::Design&>().problem));
          },
          "The Problem the design was made from.")
      .def_property_readonly("k_g", [](const design::Design& d) { return to_double(d.k_g); })
      .def_property_readonly("k_g_exact", [](const design::Design& d) { return to_fraction(d.k_g); })
      .def_property_readonly("b_l1", [](const design::Design& d) { return qarray(d.b_l1); })
      .def_readonly("has_tube_models", &design::Design::has_tube_models)
      .def_property_readonly(
          "rmpc", [](const design::Design& d) -> const design::TubeModel& { return d.rmpc; },
          py::return_value_policy::reference_internal)
      .def_property_readonly(
          "rmpc_l1", [](const design::Design& d) -> const design::TubeModel& { return d.rmpc_l1; },
          py::return_value_policy::reference_internal)
      .def("__repr__", [](const design::Design& d) { return "<tubecert.Design of '" + d.problem.name + "'>"; });

  m.def(
      "design",
      [](ProblemPtr problem, bool plant_input_in_tube, int gain_significant_bits) {
        const Problem& p = *problem;
        design::DesignOptions o;
        o.plant_input_in_tube = plant_input_in_tube;
        o.gain_significant_bits = gain_significant_bits;
        DesignPtr d;
        {
          py::gil_scoped_release release;
          d = std::make_shared<design::Design>(design::make_design(p, o));
        }
        py::object out = py::cast(d);
        out.attr("_problem") = py::cast(problem);  // the caller's object (the registered instance)
        return out;
      },
      py::arg("problem"), py::arg("plant_input_in_tube") = true,
      py::arg("gain_significant_bits") = design::DesignOptions{}.gain_significant_bits,
      "The design stage (design::make_design): the l1 loop, both tube models with their gains, W and W_l1. "
      "plant_input_in_tube=False is the CLI's --no-plant-input-tube.");
}

}  // namespace

void init_problem(py::module_& m) {
  init_problem_stage(m);
  init_design_stage(m);
}

}  // namespace tubecert::python
