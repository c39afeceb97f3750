// A Problem written as a problem file (io/problem_writer.h).
#include "tubecert/io/problem_writer.h"

#include <cstdio>
#include <sstream>

namespace tubecert::io {

namespace {

// The decimal expansion of q when its denominator is 2^a 5^b, else "".
std::string terminating_decimal(const Rational& q) {
  mpz_class den = q.get_den();
  int twos = 0, fives = 0;
  while (mpz_divisible_ui_p(den.get_mpz_t(), 2)) den /= 2, ++twos;
  while (mpz_divisible_ui_p(den.get_mpz_t(), 5)) den /= 5, ++fives;
  if (den != 1) return "";
  const int k = std::max(twos, fives);
  mpz_class scale = 1;
  for (int i = 0; i < k; ++i) scale *= 10;
  const mpz_class n = q.get_num() * scale / q.get_den();  // exact: 10^k q is an integer
  const bool negative = n < 0;
  std::string d = mpz_class(abs(n)).get_str();
  if (k > 0) {
    if (static_cast<int>(d.size()) <= k) d.insert(0, static_cast<std::size_t>(k + 1) - d.size(), '0');
    d.insert(d.size() - static_cast<std::size_t>(k), ".");
  }
  return (negative ? "-" : "") + d;
}

// A YAML double-quoted scalar: the text with \ and " escaped and every control character as \xNN.
std::string quoted(const std::string& s) {
  std::string out = "\"";
  for (unsigned char c : s) {
    if (c == '"' || c == '\\') {
      out += '\\';
      out += static_cast<char>(c);
    } else if (c < 0x20 || c == 0x7f) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\x%02x", c);
      out += buf;
    } else {
      out += static_cast<char>(c);
    }
  }
  return out + "\"";
}

std::string num(const Rational& q) { return exact_number_text(q); }

std::string vec(const QVector& v) {
  std::string s = "[";
  for (Eigen::Index i = 0; i < v.size(); ++i) s += (i ? ", " : "") + num(v(i));
  return s + "]";
}

std::string mat(const QMatrix& m) {
  std::string s = "[";
  for (Eigen::Index i = 0; i < m.rows(); ++i) s += (i ? ", " : "") + vec(QVector(m.row(i).transpose()));
  return s + "]";
}

// A weight matrix: {diag: [...]} when diagonal, else the rows.
std::string weight(const QMatrix& m) {
  bool diagonal = m.rows() == m.cols();
  for (Eigen::Index i = 0; i < m.rows() && diagonal; ++i)
    for (Eigen::Index j = 0; j < m.cols(); ++j)
      if (i != j && m(i, j) != 0) diagonal = false;
  if (!diagonal) return mat(m);
  return "{diag: " + vec(QVector(m.diagonal())) + "}";
}

std::string polytope(const HalfspaceSet& s) {
  if (s.box_lo && s.box_hi) return "{box: {lo: " + vec(*s.box_lo) + ", hi: " + vec(*s.box_hi) + "}}";
  return "{A: " + mat(s.A) + ", b: " + vec(s.b) + "}";
}

std::string interval(const Interval& i) { return "{lo: " + num(i.lo) + ", hi: " + num(i.hi) + "}"; }

}  // namespace

std::string exact_number_text(const Rational& q, std::size_t max_chars) {
  const std::string d = terminating_decimal(q);
  if (!d.empty() && d.size() <= max_chars) return d;
  if (!d.empty()) {
    // A long terminating decimal (1e-50, 2.5e+60) as an integer mantissa with an exponent: the
    // same value in fewer characters (the reader's limit is 64).
    std::string digits;
    long exponent = 0;
    const std::size_t point = d.find('.');
    const bool negative = d[0] == '-';
    const std::string body = d.substr(negative ? 1 : 0);
    const std::size_t bp = body.find('.');
    digits = bp == std::string::npos ? body : body.substr(0, bp) + body.substr(bp + 1);
    if (point != std::string::npos) exponent = -static_cast<long>(body.size() - bp - 1);
    while (digits.size() > 1 && digits.back() == '0') digits.pop_back(), ++exponent;
    const std::size_t lead = digits.find_first_not_of('0');
    digits = lead == std::string::npos ? "0" : digits.substr(lead);
    return (negative ? "-" : "") + digits + "e" + std::to_string(exponent);
  }
  return q.get_str();  // "p/q", or "p" for an integer
}

std::string problem_yaml(const Problem& p, const std::vector<std::string>& header) {
  std::ostringstream o;
  for (const std::string& h : header) {
    std::istringstream lines(h);
    std::string line;
    bool any = false;
    while (std::getline(lines, line)) {
      o << (line.empty() ? "#" : "# " + line) << "\n";
      any = true;
    }
    if (!any) o << "#\n";
  }
  o << "name: " << quoted(p.name) << "\n\n";
  o << "plant:\n";
  o << "  A: " << mat(p.A) << "\n";
  o << "  b: " << vec(p.b) << "\n";
  o << "  c: " << vec(p.c) << "\n";
  o << "  k_m: " << vec(p.k_m) << "\n\n";
  o << "constraints:\n";
  o << "  X: " << polytope(p.X) << "\n";
  o << "  U: " << interval(p.U) << "\n";
  o << "  V: " << interval(p.V) << "\n\n";
  o << "uncertainty:\n";
  o << "  theta: {lo: " << vec(p.theta_lo) << ", hi: " << vec(p.theta_hi) << "}\n";
  o << "  xi: " << interval(p.Xi) << "\n";
  o << "  theta_true: " << vec(p.theta_true) << "\n";
  o << "  xi_true: " << num(p.xi_true) << "\n\n";
  o << "l1:\n";
  if (p.filter.kind == FilterSpec::Kind::FirstOrder) {
    o << "  filter: {first_order: {omega: " << num(p.filter.omega) << "}}\n";
  } else {
    o << "  filter:\n    state_space:\n";
    o << "      A: " << mat(p.filter.Ac) << "\n";
    o << "      b: " << vec(p.filter.bc) << "\n";
    o << "      c: " << vec(p.filter.cc) << "\n";
    o << "      d: " << num(p.filter.dc) << "\n";
  }
  o << "  rho_hat0: " << vec(p.rho_hat0) << "\n";
  o << "  lyapunov_R: " << weight(p.lyap_R) << "\n";
  o << "  cbar: " << vec(p.cbar) << "\n\n";
  o << "mpc:\n";
  o << "  Q: " << weight(p.Q) << "\n";
  o << "  R: " << num(p.R) << "\n";
  o << "  N: " << p.N << "\n";
  o << "  H: " << p.H << "\n";
  o << "  mrpi_epsilon: " << num(p.mrpi_epsilon) << "\n\n";
  o << "evaluation:\n";
  o << "  grid_step: " << num(p.grid_step) << "\n";
  {
    QVector z(static_cast<Eigen::Index>(p.sublevels.size()));
    for (std::size_t i = 0; i < p.sublevels.size(); ++i) z(static_cast<Eigen::Index>(i)) = p.sublevels[i];
    o << "  sublevels: " << vec(z) << "\n";
  }
  o << "  ball_sides: " << p.ball_sides << "\n";
  if (p.trajectory_x0) o << "  trajectory_x0: " << vec(*p.trajectory_x0) << "\n";
  o << "\n";
  o << "disturbance:\n";
  o << "  r_max: " << num(p.r_max) << "\n";
  if (p.W_given) o << "  W: " << polytope(*p.W_given) << "\n";
  if (p.W_l1_given) o << "  W_l1: " << polytope(*p.W_l1_given) << "\n";
  if (p.E_u_given) o << "  E_u: " << interval(*p.E_u_given) << "\n";
  return o.str();
}

}  // namespace tubecert::io
