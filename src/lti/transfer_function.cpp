// Polynomials, SISO transfer functions, realisations (include/tubecert/lti/transfer_function.h).
#include "tubecert/lti/transfer_function.h"

#include <Eigen/Dense>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <string>

namespace tubecert::lti {
namespace {

// Ascending-power working form (c[i] is the coefficient of z^i) and back.
std::vector<double> ascending(const Polynomial& p) {
  return std::vector<double>(p.coeffs.rbegin(), p.coeffs.rend());
}
Polynomial from_ascending(std::vector<double> c) {
  std::reverse(c.begin(), c.end());
  return Polynomial(std::move(c));
}

}  // namespace

Polynomial Polynomial::from_roots(const std::vector<std::complex<double>>& roots) {
  std::vector<std::complex<double>> c{1.0};  // ascending
  for (const auto& r : roots) {
    std::vector<std::complex<double>> next(c.size() + 1, 0.0);
    for (std::size_t i = 0; i < c.size(); ++i) {
      next[i + 1] += c[i];
      next[i] -= r * c[i];
    }
    c = std::move(next);
  }
  std::vector<double> re(c.size());
  for (std::size_t i = 0; i < c.size(); ++i) re[i] = c[i].real();
  return from_ascending(std::move(re));
}

int Polynomial::degree() const {
  for (std::size_t i = 0; i < coeffs.size(); ++i)
    if (coeffs[i] != 0.0) return static_cast<int>(coeffs.size() - 1 - i);
  return -1;
}

double Polynomial::coefficient(int power) const {
  if (power < 0 || power >= static_cast<int>(coeffs.size())) return 0.0;
  return coeffs[coeffs.size() - 1 - static_cast<std::size_t>(power)];
}

double Polynomial::leading() const {
  const int d = degree();
  return d < 0 ? 0.0 : coefficient(d);
}

std::complex<double> Polynomial::eval(std::complex<double> z) const {
  std::complex<double> acc = 0.0;
  for (double c : coeffs) acc = acc * z + c;
  return acc;
}

double Polynomial::eval(double z) const {
  double acc = 0.0;
  for (double c : coeffs) acc = acc * z + c;
  return acc;
}

std::vector<std::complex<double>> Polynomial::roots() const {
  const int d = degree();
  if (d <= 0) return {};
  const Polynomial m = monic();
  Eigen::MatrixXd comp = Eigen::MatrixXd::Zero(d, d);
  for (int j = 0; j < d; ++j) comp(0, j) = -m.coefficient(d - 1 - j);
  for (int i = 1; i < d; ++i) comp(i, i - 1) = 1.0;
  Eigen::EigenSolver<Eigen::MatrixXd> es(comp, false);
  if (es.info() != Eigen::Success)
    throw std::runtime_error("Polynomial::roots: eigenvalue iteration did not converge");
  std::vector<std::complex<double>> r(static_cast<std::size_t>(d));
  for (int i = 0; i < d; ++i) r[static_cast<std::size_t>(i)] = es.eigenvalues()(i);
  return r;
}

Polynomial Polynomial::trim(double abs_tolerance) const {
  std::size_t first = 0;
  while (first < coeffs.size() && std::abs(coeffs[first]) <= abs_tolerance) ++first;
  return Polynomial(std::vector<double>(coeffs.begin() + static_cast<std::ptrdiff_t>(first), coeffs.end()));
}

Polynomial Polynomial::monic() const {
  const double l = leading();
  if (l == 0.0) throw std::invalid_argument("Polynomial::monic: zero polynomial");
  Polynomial t = trim();
  for (double& c : t.coeffs) c /= l;
  return t;
}

Polynomial Polynomial::operator+(const Polynomial& o) const {
  std::vector<double> a = ascending(*this), b = ascending(o);
  if (a.size() < b.size()) a.resize(b.size(), 0.0);
  for (std::size_t i = 0; i < b.size(); ++i) a[i] += b[i];
  return from_ascending(std::move(a)).trim();
}

Polynomial Polynomial::operator-() const {
  Polynomial r = *this;
  for (double& c : r.coeffs) c = -c;
  return r;
}

Polynomial Polynomial::operator-(const Polynomial& o) const { return *this + (-o); }

Polynomial Polynomial::operator*(const Polynomial& o) const {
  if (coeffs.empty() || o.coeffs.empty()) return Polynomial();
  const std::vector<double> a = ascending(*this), b = ascending(o);
  std::vector<double> c(a.size() + b.size() - 1, 0.0);
  for (std::size_t i = 0; i < a.size(); ++i)
    for (std::size_t j = 0; j < b.size(); ++j) c[i + j] += a[i] * b[j];
  return from_ascending(std::move(c)).trim();
}

Polynomial Polynomial::operator*(double s) const {
  Polynomial r = *this;
  for (double& c : r.coeffs) c *= s;
  return r.trim();
}

Polynomial characteristic_polynomial(const Eigen::MatrixXd& A) {
  if (A.rows() != A.cols()) throw std::invalid_argument("characteristic_polynomial: A must be square");
  if (!A.allFinite()) throw std::invalid_argument("characteristic_polynomial: A must be finite");
  const Eigen::Index n = A.rows();
  bool hessenberg = true;
  for (Eigen::Index j = 0; j < n && hessenberg; ++j)
    for (Eigen::Index i = j + 2; i < n; ++i)
      if (A(i, j) != 0.0) { hessenberg = false; break; }
  const Eigen::MatrixXd H =
      hessenberg ? A : Eigen::MatrixXd(Eigen::HessenbergDecomposition<Eigen::MatrixXd>(A).matrixH());
  // La Budde: p_0 = 1, p_i = (z − h_ii) p_{i−1} − Σ_{m=1}^{i−1} h_{i−m,i} (Π_{j=i−m+1}^{i} h_{j,j−1}) p_{i−m−1}
  // (1-based indices; p_i = det(zI − H[1..i, 1..i])). Ascending coefficient vectors.
  auto h = [&](Eigen::Index a, Eigen::Index b) { return H(a - 1, b - 1); };
  std::vector<std::vector<double>> p(static_cast<std::size_t>(n) + 1);
  p[0] = {1.0};
  for (Eigen::Index i = 1; i <= n; ++i) {
    const auto& prev = p[static_cast<std::size_t>(i - 1)];
    std::vector<double> cur(static_cast<std::size_t>(i) + 1, 0.0);
    for (std::size_t t = 0; t < prev.size(); ++t) {
      cur[t + 1] += prev[t];
      cur[t] -= h(i, i) * prev[t];
    }
    double prod = 1.0;
    for (Eigen::Index m = 1; m <= i - 1; ++m) {
      prod *= h(i - m + 1, i - m);
      const double coef = h(i - m, i) * prod;
      if (coef == 0.0) continue;
      const auto& q = p[static_cast<std::size_t>(i - m - 1)];
      for (std::size_t t = 0; t < q.size(); ++t) cur[t] -= coef * q[t];
    }
    p[static_cast<std::size_t>(i)] = std::move(cur);
  }
  return from_ascending(p[static_cast<std::size_t>(n)]);
}

TransferFunction TransferFunction::from_z_inverse(const std::vector<double>& b,
                                                  const std::vector<double>& a) {
  if (a.empty() || std::all_of(a.begin(), a.end(), [](double x) { return x == 0.0; }))
    throw std::invalid_argument("TransferFunction::from_z_inverse: zero denominator");
  const std::size_t L = std::max(a.size(), b.size());
  std::vector<double> num(b), den(a);
  num.resize(L, 0.0);  // z^{L−1} (b0 + b1 z⁻¹ + …) has b0 as its leading coefficient
  den.resize(L, 0.0);
  if (num.empty()) num = {0.0};
  return TransferFunction(Polynomial(std::move(num)), Polynomial(std::move(den)));
}

TransferFunction to_transfer_function(const StateSpace& g, int output, int input) {
  if (output < 0 || output >= g.outputs() || input < 0 || input >= g.inputs())
    throw std::invalid_argument("to_transfer_function: index (" + std::to_string(output) + ", " +
                                std::to_string(input) + ") out of range for a " +
                                std::to_string(g.outputs()) + "x" + std::to_string(g.inputs()) +
                                " system");
  const Eigen::Index n = g.states();
  const Polynomial den = characteristic_polynomial(g.A);  // monic, coeffs[0] = 1, size n + 1
  // Markov parameters h_0 = d, h_k = cᵀ A^{k−1} b.
  std::vector<double> h(static_cast<std::size_t>(n) + 1);
  h[0] = g.D(output, input);
  Eigen::VectorXd x = g.B.col(input);
  const Eigen::RowVectorXd c = g.C.row(output);
  for (Eigen::Index k = 1; k <= n; ++k) {
    h[static_cast<std::size_t>(k)] = c.dot(x);
    x = g.A * x;
  }
  // Coefficient of z^{n−i} in num = Σ_{l=0}^{i} a_l h_{i−l}.
  std::vector<double> num(static_cast<std::size_t>(n) + 1, 0.0);
  for (std::size_t i = 0; i <= static_cast<std::size_t>(n); ++i)
    for (std::size_t l = 0; l <= i; ++l) num[i] += den.coeffs[l] * h[i - l];
  Polynomial N = Polynomial(std::move(num)).trim();
  if (N.coeffs.empty()) N = Polynomial::constant(0.0);
  return TransferFunction(std::move(N), den);
}

StateSpace realize(const TransferFunction& tf) {
  const int n = tf.den.degree();
  if (n < 0) throw std::invalid_argument("realize: zero denominator");
  const int dn = tf.num.degree();
  if (dn > n)
    throw ImproperError("realize: transfer function is not proper: relative degree -" +
                        std::to_string(dn - n));
  const double lead = tf.den.leading();
  // Monic den a_0 = 1, a_1..a_n; num padded to b_0..b_n (z^n .. z^0), both divided by lead.
  std::vector<double> a(static_cast<std::size_t>(n) + 1), b(static_cast<std::size_t>(n) + 1);
  for (int i = 0; i <= n; ++i) {
    a[static_cast<std::size_t>(i)] = tf.den.coefficient(n - i) / lead;
    b[static_cast<std::size_t>(i)] = tf.num.coefficient(n - i) / lead;
  }
  a[0] = 1.0;
  const double d = b[0];
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(n, n), B = Eigen::MatrixXd::Zero(n, 1),
                  C(1, n), D(1, 1);
  for (int j = 0; j < n; ++j) {
    A(0, j) = -a[static_cast<std::size_t>(j) + 1];
    C(0, j) = b[static_cast<std::size_t>(j) + 1] - d * a[static_cast<std::size_t>(j) + 1];
  }
  for (int i = 1; i < n; ++i) A(i, i - 1) = 1.0;
  if (n > 0) B(0, 0) = 1.0;
  D(0, 0) = d;
  return StateSpace(std::move(A), std::move(B), std::move(C), std::move(D));
}

}  // namespace tubecert::lti
