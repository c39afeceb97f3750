// The design space of tubecert::tune (tune/tune.h): the values of the varied keys in a problem,
// and a problem with other values.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <set>

#include "tubecert/tune/tune.h"
#include "tune/space_internal.h"

namespace tubecert::tune {

namespace {

// The all-pole cascade Π (1 − p_i)/(z − p_i) as a state space: s_1(k+1) = p_1 s_1 + (1 − p_1) v,
// s_{j+1}(k+1) = p_{j+1} s_{j+1} + (1 − p_{j+1}) s_j, u_a = s_m. C(1) = 1 exactly.
FilterSpec pole_cascade(const std::vector<Rational>& poles) {
  const Eigen::Index m = static_cast<Eigen::Index>(poles.size());
  FilterSpec f;
  f.kind = FilterSpec::Kind::StateSpace;
  f.Ac = QMatrix::Zero(m, m);
  f.bc = QVector::Zero(m);
  f.cc = QVector::Zero(m);
  f.dc = 0;
  for (Eigen::Index j = 0; j < m; ++j) {
    f.Ac(j, j) = poles[static_cast<std::size_t>(j)];
    if (j > 0) f.Ac(j, j - 1) = 1 - poles[static_cast<std::size_t>(j)];
  }
  f.bc(0) = 1 - poles[0];
  f.cc(m - 1) = 1;
  return f;
}

// The poles of a filter of that form, when it is one.
std::optional<std::vector<Rational>> cascade_poles(const FilterSpec& f) {
  if (f.kind != FilterSpec::Kind::StateSpace || f.dc != 0) return std::nullopt;
  const Eigen::Index m = f.Ac.rows();
  std::vector<Rational> p;
  for (Eigen::Index j = 0; j < m; ++j) p.push_back(f.Ac(j, j));
  const FilterSpec g = pole_cascade(p);
  if (g.Ac != f.Ac || g.bc != f.bc || g.cc != f.cc) return std::nullopt;
  return p;
}

}  // namespace

std::optional<Rational> value_of(const Problem& p, const io::TuneKey& key) {
  const Eigen::Index i = key.index;
  const Eigen::Index n = p.n();
  switch (key.kind) {
    case io::TuneKeyKind::Omega:
      if (p.filter.kind == FilterSpec::Kind::FirstOrder) return p.filter.omega;
      return std::nullopt;
    case io::TuneKeyKind::FilterPole: {
      const auto poles = cascade_poles(p.filter);
      if (!poles || i >= static_cast<Eigen::Index>(poles->size())) return std::nullopt;
      return (*poles)[static_cast<std::size_t>(i)];
    }
    case io::TuneKeyKind::LyapunovScale:
    case io::TuneKeyKind::QScale: return Rational(1);
    case io::TuneKeyKind::LyapunovDiag:
      if (i < n && p.lyap_R.rows() == n) return p.lyap_R(i, i);
      return std::nullopt;
    case io::TuneKeyKind::QDiag:
      if (i < n && p.Q.rows() == n) return p.Q(i, i);
      return std::nullopt;
    case io::TuneKeyKind::CbarCoefficient:
      if (i < p.cbar.size()) return p.cbar(i);
      return std::nullopt;
    case io::TuneKeyKind::R: return p.R;
    case io::TuneKeyKind::Horizon: return Rational(p.H);
    case io::TuneKeyKind::MrpiEpsilon: return p.mrpi_epsilon;
  }
  return std::nullopt;
}

Problem apply(const Problem& base, const std::vector<io::TuneRange>& vary,
              const std::vector<std::optional<Rational>>& values) {
  Problem p = base;
  std::vector<std::pair<int, Rational>> poles;
  for (std::size_t k = 0; k < vary.size() && k < values.size(); ++k) {
    if (!values[k]) continue;
    const Rational& v = *values[k];
    const Eigen::Index i = vary[k].key.index;
    switch (vary[k].key.kind) {
      case io::TuneKeyKind::Omega: p.filter = FilterSpec::first_order(v); break;
      case io::TuneKeyKind::FilterPole: poles.emplace_back(vary[k].key.index, v); break;
      case io::TuneKeyKind::LyapunovScale: p.lyap_R = base.lyap_R * v; break;
      case io::TuneKeyKind::LyapunovDiag: p.lyap_R(i, i) = v; break;
      case io::TuneKeyKind::QScale: p.Q = base.Q * v; break;
      case io::TuneKeyKind::QDiag: p.Q(i, i) = v; break;
      case io::TuneKeyKind::CbarCoefficient: p.cbar(i) = v; break;
      case io::TuneKeyKind::R: p.R = v; break;
      case io::TuneKeyKind::Horizon: p.H = static_cast<int>(v.get_num().get_si()); break;
      case io::TuneKeyKind::MrpiEpsilon: p.mrpi_epsilon = v; break;
    }
  }
  if (!poles.empty()) {
    std::sort(poles.begin(), poles.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
    std::vector<Rational> ps;
    for (const auto& [idx, v] : poles) ps.push_back(v);
    p.filter = pole_cascade(ps);
  }
  return p;
}

void check_space(const Problem& base, const std::vector<io::TuneRange>& vary, const std::string& file,
                 const std::string& where) {
  const auto fail = [&](const std::string& expected, const std::string& got) {
    throw InputError(file, where, expected, got);
  };
  if (vary.empty())
    fail("at least one key to vary (--vary KEY=LO:HI, or the problem file's tune.vary)", "none");
  std::set<int> poles;
  bool omega = false, q_scale = false, q_diag = false, l_scale = false, l_diag = false;
  for (std::size_t a = 0; a < vary.size(); ++a) {
    const io::TuneRange& r = vary[a];
    for (std::size_t b = 0; b < a; ++b)
      if (vary[b].key == r.key) fail("each key once", r.key.name() + " twice");
    io::check_tune_range(r, base.n(), file, where + " " + r.key.name());
    switch (r.key.kind) {
      case io::TuneKeyKind::FilterPole: poles.insert(r.key.index); break;
      case io::TuneKeyKind::Omega: omega = true; break;
      case io::TuneKeyKind::QScale: q_scale = true; break;
      case io::TuneKeyKind::QDiag: q_diag = true; break;
      case io::TuneKeyKind::LyapunovScale: l_scale = true; break;
      case io::TuneKeyKind::LyapunovDiag: l_diag = true; break;
      default: break;
    }
  }
  if (!poles.empty()) {
    const int m = static_cast<int>(poles.size());
    if (*poles.begin() != 0 || *poles.rbegin() != m - 1)
      fail("the poles l1.filter.poles[0] … [m−1] of the all-pole filter, each with a range (the filter's order m is "
           "their number)",
           "the indices " + [&] {
             std::string s;
             for (int i : poles) s += (s.empty() ? "" : ", ") + std::to_string(i);
             return s;
           }());
  }
  if (omega && !poles.empty())
    fail("either the first-order filter's omega or the poles of an all-pole filter", "both");
  if (q_scale && q_diag) fail("either mpc.Q (a factor) or entries mpc.Q.diag[i]", "both");
  if (l_scale && l_diag) fail("either l1.lyapunov_R (a factor) or entries l1.lyapunov_R.diag[i]", "both");
}

namespace detail {

Rational round_value(const io::TuneRange& r, double v) {
  if (r.key.integer()) {
    Rational q(static_cast<long>(std::llround(v)));
    return std::clamp(q, r.lo, r.hi);
  }
  if (!std::isfinite(v)) return r.lo;
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.4e", v);  // 5 significant digits
  std::optional<Rational> q = parse_decimal(buf);
  if (!q) return r.lo;
  return std::clamp(*q, r.lo, r.hi);
}

Rational value_at(const io::TuneRange& r, double u) {
  u = std::clamp(u, 0.0, 1.0);
  const double lo = to_double(r.lo), hi = to_double(r.hi);
  double v;
  if (r.effective_scale() == io::TuneScale::Log)
    v = std::exp(std::log(lo) + u * (std::log(hi) - std::log(lo)));
  else
    v = lo + u * (hi - lo);
  if (u == 0.0) return r.lo;
  if (u == 1.0) return r.hi;
  return round_value(r, v);
}

double unit_of(const io::TuneRange& r, const Rational& value) {
  const double lo = to_double(r.lo), hi = to_double(r.hi), v = to_double(value);
  double u;
  if (r.effective_scale() == io::TuneScale::Log)
    u = v > 0 ? (std::log(v) - std::log(lo)) / (std::log(hi) - std::log(lo)) : 0.0;
  else
    u = (v - lo) / (hi - lo);
  return std::clamp(u, 0.0, 1.0);
}

}  // namespace detail

}  // namespace tubecert::tune
