// Shared pieces of the Python bindings (python/src/*.cpp): conversions between the library's
// exact and double matrices and Python (fractions.Fraction, NumPy arrays), and the objects
// that keep a design and its sets alive while Python holds views of them.
#pragma once

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <Eigen/Core>
#include <array>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "tubecert/control/controllers.h"
#include "tubecert/design/design.h"
#include "tubecert/design/tube_sets.h"
#include "tubecert/eval/metrics.h"
#include "tubecert/eval/sweep.h"
#include "tubecert/geometry/polytope.h"
#include "tubecert/geometry/rational.h"
#include "tubecert/geometry/zonotope.h"
#include "tubecert/geometry/zonotope_membership.h"
#include "tubecert/problem.h"

namespace tubecert::python {

namespace py = pybind11;

// ---- numbers ---------------------------------------------------------------------------------

/// q as a fractions.Fraction (exact).
py::object to_fraction(const Rational& q);
/// A Python number as the rational it is: int, fractions.Fraction, float (the double's exact
/// value), a NumPy scalar, or a str read like a problem file's number ("0.2" is 1/5, "1/3").
/// Throws py::type_error / py::value_error naming `what`.
Rational to_rational(py::handle h, const std::string& what);
/// A sequence of numbers as a QVector of length n (n < 0: any length).
QVector to_qvector(py::handle h, Eigen::Index n, const std::string& what);

py::list fraction_list(const QVector& v);
py::list fraction_rows(const QMatrix& m);

// ---- arrays (always float64, C order, owning their data) -------------------------------------

py::array_t<double> array(const Eigen::VectorXd& v);
py::array_t<double> array(const Eigen::MatrixXd& m);
/// rows stacked into a (rows.size(), n) array (n when rows is empty).
py::array_t<double> stack(const std::vector<Eigen::VectorXd>& rows, Eigen::Index n);

// ---- sets ------------------------------------------------------------------------------------

/// A polytope as Python sees it (geometry/polytope.h; copies share the exact forms), with the
/// extra keys the CLI's JSON gives some sets.
struct PySet {
  Polytope P;
  std::string name;
  std::optional<int> gilbert_tan_steps;       // Xf_bar, Xf_nominal
  std::optional<std::string> source, key;     // W
};

/// An exact membership test of Z or P ⊕ Z (geometry/zonotope_membership.h), built on first use.
struct MemberCache {
  std::mutex mutex;
  std::unique_ptr<ZonotopeMembership> member;
  /// x ∈ (P ⊕) Z, exact. Builds the test under the mutex the first time.
  bool contains(const Zonotope& Z, const Polytope* P, const QVector& x);
};

/// A zonotope (Z for n >= 3, geometry/zonotope.h).
struct PyZonotope {
  Zonotope Z;
  std::string name;
  std::shared_ptr<MemberCache> cache = std::make_shared<MemberCache>();
};

// ---- shared objects --------------------------------------------------------------------------

/// A design and its sets, shared by every Python object that views them.
struct SetsHolder {
  std::shared_ptr<const design::Design> design;
  design::ModelSets sets;  // compute_tube_sets_all
  double seconds = 0;
  /// The seven controllers with the default options, built on first use (under `mutex`).
  const control::ControllerSuite& suite() const;
  mutable std::mutex mutex;
  mutable std::unique_ptr<control::ControllerSuite> suite_;
  /// Per model: membership in Z and in K_H = K̄_H ⊕ Z when they are kept implicit (n >= 3).
  design::PerModel<std::shared_ptr<MemberCache>> Z_member{std::make_shared<MemberCache>(), std::make_shared<MemberCache>()};
  design::PerModel<std::shared_ptr<MemberCache>> K_H_member{std::make_shared<MemberCache>(), std::make_shared<MemberCache>()};
};

// ---- the sweep's results (sim.cpp; also certify.cpp) ------------------------------------------

/// The metrics with the keys of `sweep --json` (each K_{N,δ} as a Set).
py::dict metrics_dict(const eval::Metrics& m, const eval::Grid& grid);
/// A sweep as tubecert.sweep returns it (before the Record): grid_step, n_grid, qp_count,
/// points, per-controller arrays under runs, and metrics when given.
py::dict sweep_dict(const eval::SweepResult& r, const eval::Grid& grid, const eval::Metrics* metrics);

void init_problem(py::module_& m);
void init_sets(py::module_& m);
void init_sim(py::module_& m);
void init_certify(py::module_& m);

}  // namespace tubecert::python
