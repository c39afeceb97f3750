#include "tubecert/geometry/rational.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <stdexcept>

namespace tubecert {

namespace {
bool all_digits(std::string_view s) {
  if (s.empty()) return false;
  for (char ch : s)
    if (ch < '0' || ch > '9') return false;
  return true;
}
}  // namespace

std::optional<Rational> parse_decimal(std::string_view text) {
  // Trim blanks.
  while (!text.empty() && (text.front() == ' ' || text.front() == '\t')) text.remove_prefix(1);
  while (!text.empty() && (text.back() == ' ' || text.back() == '\t')) text.remove_suffix(1);
  if (text.empty()) return std::nullopt;

  bool negative = false;
  std::string_view s = text;
  if (s.front() == '+' || s.front() == '-') {
    negative = s.front() == '-';
    s.remove_prefix(1);
  }
  if (s.empty()) return std::nullopt;

  // Fraction p/q.
  if (auto slash = s.find('/'); slash != std::string_view::npos) {
    std::string_view p = s.substr(0, slash), q = s.substr(slash + 1);
    if (!all_digits(p) || !all_digits(q)) return std::nullopt;
    // Base 10 explicitly: GMP's default base 0 would read "010" as octal.
    mpz_class num(std::string(p), 10), den(std::string(q), 10);
    if (den == 0) return std::nullopt;
    Rational r(num, den);
    r.canonicalize();
    return negative ? Rational(-r) : r;
  }

  // Mantissa [digits][.digits] and optional exponent.
  std::string_view mant = s, expo;
  if (auto e = s.find_first_of("eE"); e != std::string_view::npos) {
    mant = s.substr(0, e);
    expo = s.substr(e + 1);
    if (expo.empty()) return std::nullopt;
  }
  std::string_view ip = mant, fp;
  if (auto dot = mant.find('.'); dot != std::string_view::npos) {
    ip = mant.substr(0, dot);
    fp = mant.substr(dot + 1);
    if (!fp.empty() && !all_digits(fp)) return std::nullopt;
  }
  if (!ip.empty() && !all_digits(ip)) return std::nullopt;
  if (ip.empty() && fp.empty()) return std::nullopt;

  long exponent = 0;
  if (!expo.empty()) {
    bool eneg = false;
    if (expo.front() == '+' || expo.front() == '-') {
      eneg = expo.front() == '-';
      expo.remove_prefix(1);
    }
    if (!all_digits(expo) || expo.size() > 6) return std::nullopt;
    exponent = std::stol(std::string(expo));
    if (eneg) exponent = -exponent;
  }
  std::string digits = std::string(ip) + std::string(fp);
  exponent -= static_cast<long>(fp.size());
  mpz_class num(digits.empty() ? std::string("0") : digits, 10);
  mpz_class scale;
  mpz_ui_pow_ui(scale.get_mpz_t(), 10, static_cast<unsigned long>(exponent < 0 ? -exponent : exponent));
  Rational r = exponent >= 0 ? Rational(num * scale) : Rational(num, scale);
  r.canonicalize();
  return negative ? Rational(-r) : r;
}

Rational from_double(double x) {
  if (!std::isfinite(x)) throw std::invalid_argument("from_double: value is not finite");
  Rational r(x);  // mpq_set_d is exact
  r.canonicalize();
  return r;
}

double to_double(const Rational& q) {
  // mpq_get_d truncates towards zero, so the nearest double is d or its neighbour away from
  // zero, a: compare |q| with their midpoint, in integers (no gcd). d = m·2^e with an integer
  // m < 2^53 and 2^e the spacing at d, so the midpoint is (2m + 1)·2^(e−1). On a tie d is
  // kept (the nearer-or-equal candidate first, as the comparison of the two errors did before).
  const double d = q.get_d();
  if (!std::isfinite(d)) return d;
  const int s = sgn(q);
  if (s == 0) return 0.0;
  const double a = std::nextafter(d, s > 0 ? INFINITY : -INFINITY);
  if (!std::isfinite(a)) return d;
  // The spacing of the doubles at d is 2^e: e = E − 53 for |d| = f·2^E, f in [0.5, 1), and
  // 2^−1074 for the subnormals (and 0).
  int e = -1074;
  if (d != 0) {
    int E = 0;
    (void)std::frexp(d, &E);
    e = std::max(E - 53, -1074);
  }
  const auto m = static_cast<std::uint64_t>(std::ldexp(std::abs(d), -e));  // exact: |d| = m·2^e
  // |q| = |N| / D against (2m + 1)·2^(e−1): compare |N|·2^(1−e) with (2m + 1)·D (e <= 1), or
  // |N| with (2m + 1)·D·2^(e−1) (e > 1).
  mpz_class lhs = abs(q.get_num()), rhs;
  mpz_class M(static_cast<double>(m));  // m < 2^53: exact as a double (unsigned long may be 32 bits)
  M = 2 * M + 1;
  rhs = M * q.get_den();
  const int shift = 1 - e;
  if (shift >= 0) mpz_mul_2exp(lhs.get_mpz_t(), lhs.get_mpz_t(), static_cast<mp_bitcnt_t>(shift));
  else mpz_mul_2exp(rhs.get_mpz_t(), rhs.get_mpz_t(), static_cast<mp_bitcnt_t>(-shift));
  return cmp(lhs, rhs) > 0 ? a : d;
}

std::string to_decimal_string(const Rational& q, int digits) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*g", digits, to_double(q));
  return buf;
}

std::string to_exact_string(const Rational& q) { return q.get_str(); }

std::string to_directed_decimal(double x, int digits, bool up) {
  if (std::isnan(x)) return "nan";
  if (std::isinf(x)) return x > 0 ? "inf" : "-inf";
  if (x == 0) return "0";
  if (digits < 1) digits = 1;
  // M = floor or ceil of x·10^k, k chosen so that M has about `digits` digits (an estimate of
  // the exponent off by one only changes the digit count, never the direction).
  const int e = static_cast<int>(std::floor(std::log10(std::fabs(x))));
  const int k = digits - 1 - e;
  mpz_class ten_k = 1;
  for (int i = 0; i < std::abs(k); ++i) ten_k *= 10;
  const Rational scaled = k >= 0 ? Rational(from_double(x) * Rational(ten_k)) : Rational(from_double(x) / Rational(ten_k));
  mpz_class M;
  if (up) {
    mpz_cdiv_q(M.get_mpz_t(), scaled.get_num_mpz_t(), scaled.get_den_mpz_t());
  } else {
    mpz_fdiv_q(M.get_mpz_t(), scaled.get_num_mpz_t(), scaled.get_den_mpz_t());
  }
  const bool negative = M < 0;
  std::string d = mpz_class(abs(M)).get_str();
  if (k <= 0) {
    d.append(static_cast<std::size_t>(-k), '0');
  } else {
    if (static_cast<int>(d.size()) <= k) d.insert(0, static_cast<std::size_t>(k + 1) - d.size(), '0');
    d.insert(d.size() - static_cast<std::size_t>(k), ".");
    while (d.back() == '0') d.pop_back();
    if (d.back() == '.') d.pop_back();
  }
  return (negative ? "-" : "") + d;
}

Eigen::MatrixXd to_double(const QMatrix& m) {
  Eigen::MatrixXd out(m.rows(), m.cols());
  for (Eigen::Index i = 0; i < m.rows(); ++i)
    for (Eigen::Index j = 0; j < m.cols(); ++j) out(i, j) = to_double(m(i, j));
  return out;
}
Eigen::VectorXd to_double(const QVector& v) {
  Eigen::VectorXd out(v.size());
  for (Eigen::Index i = 0; i < v.size(); ++i) out(i) = to_double(v(i));
  return out;
}
QMatrix from_double(const Eigen::MatrixXd& m) {
  QMatrix out(m.rows(), m.cols());
  for (Eigen::Index i = 0; i < m.rows(); ++i)
    for (Eigen::Index j = 0; j < m.cols(); ++j) out(i, j) = from_double(m(i, j));
  return out;
}
QVector from_double(const Eigen::VectorXd& v) {
  QVector out(v.size());
  for (Eigen::Index i = 0; i < v.size(); ++i) out(i) = from_double(v(i));
  return out;
}

namespace {
template <class M>
std::int64_t max_bits_of(const M& m) {
  std::size_t r = 0;
  for (Eigen::Index j = 0; j < m.cols(); ++j)
    for (Eigen::Index i = 0; i < m.rows(); ++i)
      r = std::max({r, mpz_sizeinbase(m(i, j).get_num_mpz_t(), 2), mpz_sizeinbase(m(i, j).get_den_mpz_t(), 2)});
  return static_cast<std::int64_t>(r);
}
}  // namespace

std::int64_t max_bit_length(const QMatrix& m) { return max_bits_of(m); }
std::int64_t max_bit_length(const QVector& v) { return max_bits_of(v); }

}  // namespace tubecert
