// Exact sets for Python: Set (a polytope), Zonotope, the sets of one tube model (ModelSets) and
// both models (TubeSets). Attribute names are the keys of `tubecert sets --json` (docs/sets.md).
#include <chrono>
#include <string>

#include "common.h"
#include "tubecert/io/sets_report.h"

namespace tubecert::python {
namespace {

using HolderPtr = std::shared_ptr<SetsHolder>;

/// One model of a SetsHolder (keeps the holder alive).
struct ModelView {
  HolderPtr holder;
  design::ModelId model = design::ModelId::Rmpc;
  const design::TubeSets& t() const { return holder->sets[model]; }
  const SetBundle& s() const { return holder->sets[model].sets; }
};

PySet make_set(const Polytope& P, std::string name) {
  PySet s;
  s.P = P;
  s.name = std::move(name);
  return s;
}

py::dict set_exact(const Polytope& P) {
  py::dict d;
  d["A"] = fraction_rows(P.A());
  d["b"] = fraction_list(P.b());
  d["vertices"] = fraction_rows(P.vertices());
  d["volume"] = to_fraction(P.volume());
  return d;
}

QVector point_arg(py::handle x, Eigen::Index n, const char* what) { return to_qvector(x, n, what); }

py::object certificate_list(const std::vector<Certificate>& certs) {
  py::list l;
  for (const Certificate& c : certs) l.append(py::cast(c));
  return l;
}

}  // namespace

namespace {

// SetCertificate and Set (an exact polytope).
void init_set_types(py::module_& m) {
  py::class_<Certificate>(m, "SetCertificate", "A certificate of the sets (docs/certificates.md): exact.")
      .def_readonly("name", &Certificate::name)
      .def_readonly("holds", &Certificate::holds)
      .def_property_readonly("margin", [](const Certificate& c) { return to_double(c.margin); },
                             "The worst slack rounded to double (>= 0 iff it holds).")
      .def_property_readonly("margin_exact", [](const Certificate& c) { return to_fraction(c.margin); })
      .def_readonly("where", &Certificate::where)
      .def("__repr__", [](const Certificate& c) {
        return std::string("<SetCertificate '") + c.name + "' " + (c.holds ? "holds" : "FAILS") + ">";
      });

  py::class_<PySet>(m, "Set",
                    "A bounded convex polytope in exact rational arithmetic (geometry/polytope.h). A, b, vertices "
                    "are the canonical forms as float64 arrays; exact() gives them as fractions.Fraction.")
      .def_readonly("name", &PySet::name)
      .def_property_readonly("dim", [](const PySet& s) { return s.P.dim(); })
      .def_property_readonly("A", [](const PySet& s) { return array(Eigen::MatrixXd(s.P.A_double())); },
                             "(facets + 2·equalities, n) float64: the canonical rows a_i (max-norm 1).")
      .def_property_readonly("b", [](const PySet& s) { return array(Eigen::VectorXd(s.P.b_double())); })
      .def_property_readonly("vertices", [](const PySet& s) { return array(Eigen::MatrixXd(s.P.vertices_double())); },
                             "(num_vertices, n) float64; in 2-D counter-clockwise from the lowest vertex.")
      .def_property_readonly("volume", [](const PySet& s) { return to_double(s.P.volume()); },
                             "n-dimensional volume (area in 2-D), the exact value rounded.")
      .def_property_readonly("facets", [](const PySet& s) { return s.P.num_facets(); })
      .def_property_readonly("num_vertices", [](const PySet& s) { return s.P.num_vertices(); })
      .def_property_readonly("is_empty", [](const PySet& s) { return s.P.is_empty(); })
      .def_property_readonly("gilbert_tan_steps", [](const PySet& s) { return s.gilbert_tan_steps; })
      .def_property_readonly("source", [](const PySet& s) { return s.source; })
      .def_property_readonly("key", [](const PySet& s) { return s.key; })
      .def("exact", [](const PySet& s) { return set_exact(s.P); },
           "{'A', 'b', 'vertices', 'volume'} as fractions.Fraction (lists of lists).")
      .def(
          "contains",
          [](const PySet& s, py::handle x) {
            const QVector q = point_arg(x, s.P.dim(), "x");
            py::gil_scoped_release release;
            return s.P.contains(q);
          },
          py::arg("x"),
          "x ∈ P, decided exactly: floats are taken as the doubles they are; Fractions and strings "
          "('0.1', '1/3') exactly.")
      .def(
          "support",
          [](const PySet& s, py::handle d) {
            const QVector q = point_arg(d, s.P.dim(), "d");
            Rational h;
            {
              py::gil_scoped_release release;
              h = s.P.support(q);
            }
            return to_fraction(h);
          },
          py::arg("d"), "h_P(d) = max over P of dᵀx, exact (a fractions.Fraction).")
      .def(
          "bounding_box",
          [](const PySet& s) {
            auto [lo, hi] = s.P.bounding_box();
            return py::make_tuple(array(Eigen::VectorXd(to_double(lo))), array(Eigen::VectorXd(to_double(hi))));
          },
          "(lo, hi) float64 arrays.")
      .def("to_mpt3", [](const PySet& s, const std::string& name, bool exact) { return s.P.to_mpt3(name, exact); },
           py::arg("name") = "P", py::arg("exact") = true, "One MPT3 Polyhedron('H', [A b]) line.")
      .def("__repr__", [](const PySet& s) {
        return "<tubecert.Set " + s.name + " in R^" + std::to_string(s.P.dim()) + ": " +
               std::to_string(s.P.num_facets()) + " facets, " + std::to_string(s.P.num_vertices()) + " vertices>";
      });
}

// Zonotope (Z in generator form, n >= 3).
void init_zonotope(py::module_& m) {
  py::class_<PyZonotope>(m, "Zonotope", "c + G [-1, 1]^g, exact (geometry/zonotope.h): Z for n >= 3.")
      .def_readonly("name", &PyZonotope::name)
      .def_property_readonly("dim", [](const PyZonotope& z) { return z.Z.dim(); })
      .def_property_readonly("centre", [](const PyZonotope& z) { return array(Eigen::VectorXd(to_double(z.Z.centre()))); })
      .def_property_readonly("center", [](const PyZonotope& z) { return array(Eigen::VectorXd(to_double(z.Z.centre()))); },
                             "The same as centre (the JSON's key).")
      .def_property_readonly("generators",
                             [](const PyZonotope& z) { return array(Eigen::MatrixXd(to_double(z.Z.generators()))); },
                             "(n, num_generators) float64, one column per generator.")
      .def_property_readonly("num_generators", [](const PyZonotope& z) { return z.Z.num_generators(); })
      .def(
          "bounding_box",
          [](const PyZonotope& z) {
            Eigen::VectorXd lo(z.Z.dim()), hi(z.Z.dim());
            for (Eigen::Index j = 0; j < z.Z.dim(); ++j) {
              QVector e = QVector::Zero(z.Z.dim());
              e(j) = 1;
              hi(j) = to_double(z.Z.support(e));
              lo(j) = -to_double(z.Z.support(QVector(-e)));
            }
            return py::make_tuple(array(lo), array(hi));
          },
          "(lo, hi) float64 arrays: the exact supports along ±e_j, rounded to nearest (the JSON's bounding_box).")
      .def_property_readonly("volume", [](const PyZonotope&) { return py::none(); },
                             "None, as in the CLI's JSON (the exact volume sums a term per n generators).")
      .def("exact",
           [](const PyZonotope& z) {
             py::dict d;
             d["centre"] = fraction_list(z.Z.centre());
             d["generators"] = fraction_rows(z.Z.generators());
             return d;
           })
      .def(
          "contains",
          [](const PyZonotope& z, py::handle x) {
            const QVector q = point_arg(x, z.Z.dim(), "x");
            py::gil_scoped_release release;
            return z.cache->contains(z.Z, nullptr, q);
          },
          py::arg("x"),
          "x ∈ Z, exact (geometry/zonotope_membership.h: candidate-normal rows or an LP; the test is "
          "built on the first call).")
      .def(
          "support",
          [](const PyZonotope& z, py::handle d) {
            const QVector q = point_arg(d, z.Z.dim(), "d");
            return to_fraction(z.Z.support(q));
          },
          py::arg("d"))
      .def("__repr__", [](const PyZonotope& z) {
        return "<tubecert.Zonotope " + z.name + " in R^" + std::to_string(z.Z.dim()) + ": " +
               std::to_string(z.Z.num_generators()) + " generators>";
      });
}

// ModelSets: the sets of one tube model, a view that keeps its holder alive.
void init_model_sets(py::module_& m) {
  py::class_<ModelView>(m, "ModelSets",
                        "The exact sets of one tube model with their certificates (keys of `sets --json`).")
      .def_property_readonly("key", [](const ModelView& v) { return v.t().model.key; })
      .def_property_readonly("fits", [](const ModelView& v) { return v.t().fits(); },
                             "False when the tube does not fit (a finding: `failure` says why; only Xf_nominal is set).")
      .def_property_readonly("failure", [](const ModelView& v) { return v.t().failure; })
      .def_property_readonly("B", [](const ModelView& v) { return array(Eigen::VectorXd(to_double(QVector(v.t().model.B.col(0))))); })
      .def_property_readonly("K", [](const ModelView& v) {
        return array(Eigen::VectorXd(v.t().model.K_double.row(0).transpose()));
      })
      .def_property_readonly("K_significant_bits", [](const ModelView& v) { return v.t().model.gain_significant_bits; })
      .def_property_readonly("closed_loop_spectral_radius", [](const ModelView& v) { return v.t().model.closed_loop_radius; })
      .def_property_readonly("W", [](const ModelView& v) {
        PySet s = make_set(v.t().model.W, "W");
        s.source = v.t().model.W_source;
        s.key = v.t().model.W_key;
        return s;
      })
      .def_property_readonly("explicit_sets", [](const ModelView& v) { return v.s().explicit_sets; })
      .def_property_readonly("Z",
                             [](const ModelView& v) -> py::object {
                               if (!v.t().fits()) return py::none();
                               if (v.s().explicit_sets) return py::cast(make_set(v.s().Z, "Z"));
                               return py::cast(PyZonotope{*v.s().Z_zonotope, "Z", v.holder->Z_member[v.model]});
                             },
                             "A Set (n <= 2) or a Zonotope (n >= 3).")
      .def_property_readonly("X_bar", [](const ModelView& v) -> py::object {
        if (!v.t().fits()) return py::none();
        return py::cast(make_set(v.s().X_bar, "X_bar"));
      })
      .def_property_readonly("U_bar", [](const ModelView& v) -> py::object {
        if (!v.t().fits()) return py::none();
        return py::cast(make_set(v.s().U_bar, "U_bar"));
      }, "V̄, the tightened bound of the outer signal v.")
      .def_property_readonly("plant_input", [](const ModelView& v) {
        py::dict d;
        d["in_tube"] = v.t().model.plant_input.has_value();
        d["note"] = v.t().model.plant_input_note;
        if (v.t().fits() && v.s().U_plant_bar) d["U_bar"] = make_set(*v.s().U_plant_bar, "U_plant_bar");
        if (v.t().model.E_u) {
          d["E_u"] = make_set(*v.t().model.E_u, "E_u");
          d["E_u_source"] = v.t().model.E_u_source;
        }
        return d;
      })
      .def_property_readonly("Xf_bar", [](const ModelView& v) -> py::object {
        if (!v.t().fits()) return py::none();
        PySet s = make_set(v.s().Xf_bar, "Xf_bar");
        s.gilbert_tan_steps = v.s().Xf_bar_iterations;
        return py::cast(s);
      })
      .def_property_readonly("Xf_nominal", [](const ModelView& v) -> py::object {
        if (!v.t().nominal_terminal_set) return py::none();
        PySet s = make_set(v.s().Xf_nominal, "Xf_nominal");
        s.gilbert_tan_steps = v.s().Xf_nominal_iterations;
        return py::cast(s);
      })
      .def_property_readonly("K_bar", [](const ModelView& v) {
        py::list l;
        for (std::size_t j = 0; j < v.s().K_bar.size(); ++j)
          l.append(make_set(v.s().K_bar[j], "K_bar[" + std::to_string(j) + "]"));
        return l;
      }, "K̄_0 … K̄_H (M24).")
      .def_property_readonly("K_H",
                             [](const ModelView& v) -> py::object {
                               if (!v.t().fits()) return py::none();
                               if (v.s().explicit_sets) return py::cast(make_set(v.s().K_H, "K_H"));
                               return py::none();
                             },
                             "K_H (M24) as a Set when explicit (n <= 2); None otherwise: then use K_H_contains.")
      .def(
          "K_H_contains",
          [](const ModelView& v, py::handle x) {
            if (!v.t().fits()) return false;
            const QVector q = to_qvector(x, v.t().model.A.rows(), "x");
            py::gil_scoped_release release;
            if (v.s().explicit_sets) return v.s().K_H.contains(q);
            if (v.s().K_bar.empty() || v.s().K_bar.back().is_empty()) return false;
            return v.holder->K_H_member[v.model]->contains(*v.s().Z_zonotope, &v.s().K_bar.back(), q);
          },
          py::arg("x"), "x ∈ K_H = K̄_H ⊕ Z, exact (in every dimension).")
      .def(
          "K_H_bounding_box",
          [](const ModelView& v) -> py::object {
            if (!v.t().fits() || v.s().K_bar.empty() || v.s().K_bar.back().is_empty()) return py::none();
            const SetBundle& b = v.s();
            const Eigen::Index n = b.X_bar.dim();
            Eigen::VectorXd lo(n), hi(n);
            {
              py::gil_scoped_release release;
              for (Eigen::Index j = 0; j < n; ++j) {
                QVector e = QVector::Zero(n);
                e(j) = 1;
                const QVector f = -e;
                hi(j) = to_double(Rational(b.K_bar.back().support(e) + b.Z_support(e)));
                lo(j) = -to_double(Rational(b.K_bar.back().support(f) + b.Z_support(f)));
              }
            }
            return py::make_tuple(array(lo), array(hi));
          },
          "(lo, hi) float64 arrays of K_H = K̄_H ⊕ Z in every dimension (exact supports rounded to nearest: "
          "the JSON's K_H.bounding_box for n >= 3); None when the tube does not fit or K_H is empty.")
      .def_property_readonly("mrpi", [](const ModelView& v) -> py::object {
        if (!v.t().fits()) return py::none();
        const MrpiResult& r = v.s().mrpi;
        py::dict d;
        d["s"] = r.s;
        d["alpha"] = to_double(r.alpha);
        d["epsilon"] = to_double(r.epsilon);
        d["M"] = to_double(r.M);
        d["achieved_precision"] = to_double(r.achieved_precision);
        return d;
      })
      .def_property_readonly("certificates", [](const ModelView& v) { return certificate_list(v.s().certificates); })
      .def_property_readonly("all_certificates_hold", [](const ModelView& v) {
        return v.t().fits() && v.s().all_certificates_hold();
      })
      .def_property_readonly("seconds", [](const ModelView& v) { return v.t().seconds; })
      .def("__repr__", [](const ModelView& v) {
        return "<tubecert.ModelSets " + v.t().model.key + (v.t().fits() ? "" : " (tube does not fit)") + ">";
      });
}

// TubeSets (both models) and tube_sets(), which computes them.
void init_tube_sets(py::module_& m) {
  py::class_<SetsHolder, HolderPtr>(m, "TubeSets",
                                    "The sets of both models, rmpc and rmpc_l1 (design::compute_tube_sets_all).")
      .def_property_readonly("design", [](const SetsHolder& h) { return std::const_pointer_cast<design::Design>(h.design); })
      .def_property_readonly("rmpc", [](const HolderPtr& h) { return ModelView{h, design::ModelId::Rmpc}; })
      .def_property_readonly("rmpc_l1", [](const HolderPtr& h) { return ModelView{h, design::ModelId::RmpcL1}; })
      .def("__getitem__",
           [](const HolderPtr& h, const std::string& key) {
             for (const design::ModelId id : design::kModelIds)
               if (key == design::model_key(id)) return ModelView{h, id};
             throw py::key_error(key);
           })
      .def("__len__", [](const SetsHolder&) { return design::kModelIds.size(); })
      .def("__iter__",
           [](const HolderPtr& h) {
             py::list l;
             for (const design::ModelId id : design::kModelIds) l.append(ModelView{h, id});
             return py::iter(l);
           })
      .def_property_readonly("all_certificates_hold",
                             [](const SetsHolder& h) {
                               bool all = true;
                               for (const design::TubeSets& t : h.sets) all = all && t.fits() && t.sets.all_certificates_hold();
                               return all;
                             })
      .def_readonly("seconds", &SetsHolder::seconds)
      .def(
          "to_json",
          [](const SetsHolder& h, bool exact) { return io::sets_report_json(*h.design, h.sets, exact, h.seconds, -1); },
          py::arg("exact") = false, "The JSON text of `tubecert sets --json` (with exact: `--exact`).")
      .def("__repr__", [](const SetsHolder& h) { return "<tubecert.TubeSets of '" + h.design->problem.name + "'>"; });

  m.def(
      "tube_sets",
      [](std::shared_ptr<design::Design> d, bool explicit_sets) {
        if (!d->has_tube_models) throw py::value_error("the design has no tube models");
        auto h = std::make_shared<SetsHolder>();
        h->design = d;
        SetBundleOptions so;
        if (explicit_sets) so.explicit_sets = ExplicitSets::Always;
        {
          py::gil_scoped_release release;
          const auto t0 = std::chrono::steady_clock::now();
          h->sets = design::compute_tube_sets_all(*d, so);
          h->seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        }
        return h;
      },
      py::arg("design"), py::arg("explicit") = false,
      py::keep_alive<0, 1>(),  // sets.design is the caller's Design (with its problem)
      "The exact sets of both models with their certificates (the CLI's `sets`). A model whose tube does not "
      "fit is a result (fits False, failure), not an exception.");
}

}  // namespace

void init_sets(py::module_& m) {
  init_set_types(m);
  init_zonotope(m);
  init_model_sets(m);
  init_tube_sets(m);
}

}  // namespace tubecert::python
