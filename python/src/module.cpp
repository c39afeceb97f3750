// The module tubecert._tubecert: conversions, the exception classes, and the registration of
// every part (problem.cpp, sets.cpp, sim.cpp, certify.cpp). docs/python.md describes the Python API.
#include <cmath>
#include <limits>
#include <string>

#include <pybind11/eval.h>

#include "common.h"
#include "tubecert/invariance/errors.h"
#include "tubecert/limits.h"

namespace tubecert::python {

// ---- numbers ---------------------------------------------------------------------------------

namespace {
py::object fraction_class() {
  static py::handle cls = py::object(py::module_::import("fractions").attr("Fraction")).release();
  return py::reinterpret_borrow<py::object>(cls);
}

py::object big_int(const mpz_class& z) {
  const std::string text = z.get_str(16);
  PyObject* o = PyLong_FromString(text.c_str(), nullptr, 16);
  if (!o) throw py::error_already_set();
  return py::reinterpret_steal<py::object>(o);
}

mpz_class from_py_int(py::handle h) {
  const std::string text = py::str(h);
  return mpz_class(text, 10);
}
}  // namespace

py::object to_fraction(const Rational& q) {
  return fraction_class()(big_int(q.get_num()), big_int(q.get_den()));
}

Rational to_rational(py::handle h, const std::string& what) {
  if (py::isinstance<py::bool_>(h)) throw py::type_error(what + ": expected a number, got a bool");
  if (py::isinstance<py::int_>(h)) return Rational(from_py_int(h));
  if (py::isinstance(h, fraction_class())) {
    Rational q(from_py_int(h.attr("numerator")), from_py_int(h.attr("denominator")));
    q.canonicalize();
    return q;
  }
  if (py::isinstance<py::str>(h)) {
    const std::string text = py::str(h);
    if (auto q = parse_decimal(text)) return *q;
    throw py::value_error(what + ": expected a number, got \"" + text + "\"");
  }
  if (py::isinstance<py::float_>(h) || py::hasattr(h, "__float__")) {
    // NumPy integer scalars are exact integers; anything else with __float__ is its double.
    if (py::hasattr(h, "dtype") && py::str(h.attr("dtype").attr("kind")).cast<std::string>() == "i")
      return Rational(from_py_int(py::int_(py::reinterpret_borrow<py::object>(h))));
    const double x = py::float_(py::reinterpret_borrow<py::object>(h));
    if (!std::isfinite(x)) throw py::value_error(what + ": expected a finite number, got " + std::string(py::repr(h)));
    return from_double(x);
  }
  throw py::type_error(what + ": expected a number (int, float, fractions.Fraction or str), got " +
                       std::string(py::str(h.get_type().attr("__name__"))));
}

QVector to_qvector(py::handle h, Eigen::Index n, const std::string& what) {
  py::object seq = py::reinterpret_borrow<py::object>(h);
  if (py::hasattr(seq, "tolist") && !py::isinstance<py::str>(seq)) seq = seq.attr("tolist")();
  if (!py::isinstance<py::sequence>(seq) || py::isinstance<py::str>(seq))
    throw py::type_error(what + ": expected a sequence of numbers");
  py::sequence s = seq.cast<py::sequence>();
  if (n >= 0 && static_cast<Eigen::Index>(s.size()) != n)
    throw py::value_error(what + ": expected " + std::to_string(n) + " numbers, got " + std::to_string(s.size()));
  QVector v(static_cast<Eigen::Index>(s.size()));
  for (std::size_t i = 0; i < s.size(); ++i) v(i) = to_rational(s[i], what + "[" + std::to_string(i) + "]");
  return v;
}

py::list fraction_list(const QVector& v) {
  py::list l;
  for (Eigen::Index i = 0; i < v.size(); ++i) l.append(to_fraction(v(i)));
  return l;
}

py::list fraction_rows(const QMatrix& m) {
  py::list rows;
  for (Eigen::Index i = 0; i < m.rows(); ++i) {
    py::list r;
    for (Eigen::Index j = 0; j < m.cols(); ++j) r.append(to_fraction(m(i, j)));
    rows.append(r);
  }
  return rows;
}

// ---- arrays ----------------------------------------------------------------------------------

py::array_t<double> array(const Eigen::VectorXd& v) {
  py::array_t<double> a(static_cast<py::ssize_t>(v.size()));
  auto w = a.mutable_unchecked<1>();
  for (Eigen::Index i = 0; i < v.size(); ++i) w(i) = v(i);
  return a;
}

py::array_t<double> array(const Eigen::MatrixXd& m) {
  py::array_t<double> a({static_cast<py::ssize_t>(m.rows()), static_cast<py::ssize_t>(m.cols())});
  auto w = a.mutable_unchecked<2>();
  for (Eigen::Index i = 0; i < m.rows(); ++i)
    for (Eigen::Index j = 0; j < m.cols(); ++j) w(i, j) = m(i, j);
  return a;
}

py::array_t<double> stack(const std::vector<Eigen::VectorXd>& rows, Eigen::Index n) {
  py::array_t<double> a({static_cast<py::ssize_t>(rows.size()), static_cast<py::ssize_t>(n)});
  auto w = a.mutable_unchecked<2>();
  for (std::size_t i = 0; i < rows.size(); ++i)
    for (Eigen::Index j = 0; j < n; ++j)
      w(static_cast<py::ssize_t>(i), j) = j < rows[i].size() ? rows[i](j) : std::nan("");
  return a;
}

bool MemberCache::contains(const Zonotope& Z, const Polytope* P, const QVector& x) {
  std::lock_guard<std::mutex> lock(mutex);
  if (!member) member = P ? std::make_unique<ZonotopeMembership>(*P, Z) : std::make_unique<ZonotopeMembership>(Z);
  // The nearest doubles and a bound on their distance from x, for the engine's filter; the
  // verdict is decided exactly on x.
  const Eigen::VectorXd y = to_double(x);
  Eigen::VectorXd r(y.size());
  for (Eigen::Index i = 0; i < y.size(); ++i) {
    const Rational d = abs(x(i) - from_double(y(i)));
    const double dd = to_double(d);
    r(i) = d == 0 ? 0.0 : std::nextafter(dd, std::numeric_limits<double>::infinity());
  }
  return member->decide(y, r, [&x] { return x; }, false).holds;
}

const control::ControllerSuite& SetsHolder::suite() const {
  std::lock_guard<std::mutex> lock(mutex);
  if (!suite_) suite_ = std::make_unique<control::ControllerSuite>(*design, sets);
  return *suite_;
}

}  // namespace tubecert::python

namespace {

const char* kErrors = R"(
class TubecertError(Exception):
    """Base class of the errors tubecert raises."""

class InputError(TubecertError, ValueError):
    """Bad input (the CLI's exit status 2): the same message, file and key path as the CLI.

    Attributes: message (the full line), file, key (e.g. "plant.A[1][0]"), expected, got.
    """
    def __init__(self, message, file="", key="", expected="", got=""):
        super().__init__(message)
        self.message = message
        self.file = file
        self.key = key
        self.expected = expected
        self.got = got

class LimitError(TubecertError, RuntimeError):
    """A limit was reached (time, size, iterations: the CLI's exit status 3); nothing was delivered."""
)";

}  // namespace

PYBIND11_MODULE(_tubecert, m) {
  namespace py = pybind11;
  using namespace tubecert;
  m.doc() = "tubecert: exact tube sets and certificates for robust adaptive MPC (docs/python.md)";
  m.attr("__version__") = TUBECERT_VERSION;

  py::dict scope;
  scope["__name__"] = "tubecert";
  py::exec(kErrors, py::globals(), scope);
  static py::handle tubecert_error = py::object(scope["TubecertError"]).inc_ref();
  static py::handle input_error = py::object(scope["InputError"]).inc_ref();
  static py::handle limit_error = py::object(scope["LimitError"]).inc_ref();
  m.attr("TubecertError") = tubecert_error;
  m.attr("InputError") = input_error;
  m.attr("LimitError") = limit_error;
  (void)tubecert_error;

  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const InputError& e) {
      py::object inst =
          py::reinterpret_borrow<py::object>(input_error)(e.what(), e.file(), e.key(), e.expected(), e.got());
      PyErr_SetObject(input_error.ptr(), inst.ptr());
    } catch (const IterationLimitError& e) {  // a LimitError in newer trees, an InvarianceError in older ones
      PyErr_SetString(limit_error.ptr(), e.what());
    } catch (const LimitError& e) {
      PyErr_SetString(limit_error.ptr(), e.what());
    }
  });

  m.def("ipopt_available", &eval::ipopt_available, "Whether the library was built with Ipopt.");
  m.def("set_time_limit", &set_time_limit, py::arg("seconds"),
        "The process-wide budget of the long exact computations, from now (<= 0: none; the CLI's --time-limit).");

  tubecert::python::init_problem(m);
  tubecert::python::init_sets(m);
  tubecert::python::init_sim(m);
  tubecert::python::init_certify(m);
}
