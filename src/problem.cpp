// The Problem type: small members, defaults and semantic validation (see problem.h).
#include "tubecert/problem.h"

#include <stdexcept>

namespace tubecert {

namespace {
std::string input_error_message(const std::string& file, const std::string& key,
                                const std::string& expected, const std::string& got) {
  std::string msg;
  if (!file.empty()) msg += file + ": ";
  if (!key.empty()) msg += key + ": ";
  msg += "expected " + expected + ", got " + got;
  return msg;
}
}  // namespace

InputError::InputError(std::string file, std::string key, std::string expected, std::string got)
    : std::runtime_error(input_error_message(file, key, expected, got)),
      file_(std::move(file)),
      key_(std::move(key)),
      expected_(std::move(expected)),
      got_(std::move(got)) {}

Rational Interval::max_abs() const {
  Rational a = abs(lo), b = abs(hi);
  return a > b ? a : b;
}

HalfspaceSet HalfspaceSet::from_box(const QVector& lo, const QVector& hi) {
  if (lo.size() != hi.size())
    throw std::invalid_argument("HalfspaceSet::from_box: lo and hi differ in length");
  const Eigen::Index n = lo.size();
  HalfspaceSet s;
  s.A = QMatrix::Zero(2 * n, n);
  s.b = QVector(2 * n);
  for (Eigen::Index i = 0; i < n; ++i) {
    s.A(i, i) = 1;
    s.b(i) = hi(i);
    s.A(n + i, i) = -1;
    s.b(n + i) = -lo(i);
  }
  s.box_lo = lo;
  s.box_hi = hi;
  return s;
}

FilterSpec FilterSpec::first_order(const Rational& omega) {
  // (M7): u_a(k) = (1−ω) u_a(k−1) + ω v(k), realised with s(k) = u_a(k−1):
  //   s(k+1) = u_a(k) = (1−ω) s(k) + ω v(k),  u_a(k) = (1−ω) s(k) + ω v(k).
  FilterSpec f;
  f.kind = Kind::FirstOrder;
  f.omega = omega;
  f.Ac = QMatrix::Constant(1, 1, Rational(1) - omega);
  f.bc = QVector::Constant(1, omega);
  f.cc = QVector::Constant(1, Rational(1) - omega);
  f.dc = omega;
  return f;
}

QMatrix Problem::A_m() const {
  if (b.size() != A.rows() || k_m.size() != A.cols())
    throw std::invalid_argument("Problem::A_m: b or k_m does not match A");
  QMatrix Am = A;
  for (Eigen::Index i = 0; i < A.rows(); ++i)
    for (Eigen::Index j = 0; j < A.cols(); ++j) Am(i, j) -= b(i) * k_m(j);
  return Am;
}

Rational Problem::L_theta() const {
  // (M2): Σ_i max(|θ_i,min|, |θ_i,max|)
  if (theta_lo.size() != theta_hi.size())
    throw std::invalid_argument("Problem::L_theta: theta_lo and theta_hi differ in length");
  Rational sum = 0;
  for (Eigen::Index i = 0; i < theta_lo.size(); ++i) sum += Interval{theta_lo(i), theta_hi(i)}.max_abs();
  return sum;
}

Rational Problem::L_xi() const { return Xi.max_abs(); }  // (M2)

}  // namespace tubecert
