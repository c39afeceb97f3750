// The per-step trajectory certificates (include/tubecert/sim/run_certificates.h), shared by
// run_closed_loop and check_run_log.
#include "tubecert/sim/run_certificates.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "tubecert/geometry/polytope_text.h"
#include "tubecert/invariance/certificates.h"

namespace tubecert::sim {

std::string Membership::where() const {
  if (row < 0) return side;
  if (set && row < set->A().rows()) return std::string(label) + ": " + row_inequality_text(*set, row);
  return std::string(label) + " row " + std::to_string(row);
}

namespace {

QVector exact(const Eigen::VectorXd& x) { return from_double(x); }

// The certificates of a run, in a fixed order, aggregated step by step.
class CertificateLog {
 public:
  void declare(const char* name) {
    RunCertificate c;
    c.name = name;
    c.holds = true;  // until a step fails (evaluations == 0: vacuous)
    certs_.push_back(std::move(c)), worst_.emplace_back(), worst_at_.emplace_back(), steps_.emplace_back();
  }
  // Records one evaluation at step k; a failing step counts only when `premise` holds
  // (otherwise it is recorded in premise_failed_steps).
  void add(std::size_t id, const Membership& e, int k, bool premise = true) {
    RunCertificate& c = certs_[id];
    CertificateSteps& s = steps_[id];
    if (!premise) {
      ++c.premise_failed_steps;
      if (s.first_premise_failed_step < 0) s.first_premise_failed_step = k;
      return;
    }
    const bool first = c.evaluations == 0;
    ++c.evaluations;
    std::optional<Rational>& w = worst_[id];
    // Compare exactly when both margins are exact, by the double values otherwise.
    const bool worse = first || (e.exact && w ? *e.exact < *w : e.margin < c.margin);
    if (worse) {
      w = e.exact;
      c.margin = e.margin;
      c.margin_exact = e.exact.has_value();
      c.step = k;
      // Where the worst margin is, as text only at the end (take): a row's inequality in decimals
      // costs more than the step's tests.
      Membership& at = worst_at_[id];
      at.label = e.label, at.row = e.row, at.side = e.side, at.set = e.set;
    }
    if (!e.holds) {
      c.holds = false;
      ++s.failing_steps;
      if (s.first_failing_step < 0) s.first_failing_step = k;
    }
  }
  // The margin a new evaluation must be below to become the worst (infinite before the first):
  // a membership test need not find a margin that is not.
  double margin_to_beat(std::size_t id) const {
    return certs_[id].evaluations == 0 ? INFINITY : certs_[id].margin;
  }
  // `texts`: the where-text of every evaluated certificate; otherwise of those that fail only.
  std::vector<RunCertificate> take(bool texts) {
    for (std::size_t id = 0; id < certs_.size(); ++id)
      if (certs_[id].evaluations > 0 && (texts || !certs_[id].holds)) certs_[id].where = worst_at_[id].where();
    return std::move(certs_);
  }
  const std::vector<CertificateSteps>& steps() const { return steps_; }

 private:
  std::vector<RunCertificate> certs_;
  std::vector<std::optional<Rational>> worst_;
  std::vector<Membership> worst_at_;  // label, row, side and set of the worst margin (no margin)
  std::vector<CertificateSteps> steps_;
};

// y ∈ P: by the filter first when allowed (y known as ỹ ± r), exactly when it cannot decide
// or when exact margins are asked for. `exact_y` gives the exact point.
template <class ExactPoint>
Membership member(const Polytope& P, const FilteredRows& F, const char* label, bool exact_margins,
                  const Eigen::VectorXd& y, const Eigen::VectorXd& r, ExactPoint exact_y) {
  Membership e;
  e.label = label;
  if (!exact_margins && y.allFinite()) {
    const FilteredRows::Margin m = F.margin(y, r);
    if (m.decided()) {
      e.holds = m.proves_inside();
      e.margin = m.estimate;
      e.row = m.row;
      e.set = &P;
      return e;
    }
  }
  Eigen::Index row = -1;
  e.set = &P;
  const Rational q = point_margin(P, exact_y(), &row);
  e.holds = q >= 0;
  e.exact = q;
  e.margin = to_double(q);
  e.row = row;
  return e;
}

// y ∈ Z for the tube's Z: when Z is kept as a zonotope, by its candidate-normal rows or by
// linear programming (geometry/zonotope_membership.h), otherwise as a Polytope by member().
// The verdict is exact; the margin is an estimate even when exact margins are asked for: the
// rows' exact minimum would evaluate every row the filter cannot separate from it, and near a
// vertex of a zonotope with hundreds of generators those are many rows of thousand-bit
// integers (seconds per step). `to_beat` is the certificate's worst margin so far: the rows
// look for the margin only below it (a step at or above it does not become the worst, so the
// log is the same as with every margin found).
template <class ExactPoint>
Membership member_Z(const TubeSpec& tube, const FilteredRows& F, bool exact_margins, const Eigen::VectorXd& y,
                    const Eigen::VectorXd& r, ExactPoint exact_y, double to_beat) {
  if (!tube.Z_member) return member(tube.Z, F, "Z", exact_margins, y, r, exact_y);
  Membership e;
  e.label = "Z";
  const ZonotopeMembership::Decision d =
      tube.Z_member->decide(y, r, [&] { return QVector(exact_y()); }, true, false, to_beat);
  e.holds = d.holds;
  e.margin = d.margin;
  e.exact = d.exact_margin;
  e.row = static_cast<Eigen::Index>(d.row);
  if (e.row < 0) e.side = "Z (by LP)";
  return e;
}

// The margin of an exact t in the interval I: the distance to the nearer end (negative outside).
Membership interval_margin(const Interval& I, const Rational& t) {
  Membership e;
  const Rational to_hi = I.hi - t, to_lo = t - I.lo;
  e.side = to_hi <= to_lo ? "upper bound" : "lower bound";
  e.exact = to_hi <= to_lo ? to_hi : to_lo;
  e.margin = to_double(*e.exact);
  e.holds = *e.exact >= 0;
  return e;
}

// An interval with its ends as doubles (IntervalEnds). When they are the ends exactly, a double t
// is compared exactly in double; otherwise in double with the ends' rounding as a radius, and in
// rationals when that cannot decide (or exact margins are asked for).
struct FastInterval {
  const Interval* I;
  std::optional<IntervalEnds> own;  // only when the filters' ends are not this interval's
  const IntervalEnds* e;
  FastInterval(const Interval& i, const IntervalEnds& prepared)
      : I(&i), e(prepared.of_interval(i) ? &prepared : nullptr) {
    if (!e) e = &own.emplace(i);
  }
  FastInterval(const FastInterval&) = delete;
  FastInterval& operator=(const FastInterval&) = delete;
  // Margin of t in [lo, hi]: the distance to the nearer end (negative outside). The double
  // differences below are rounded, their signs are exact (Sterbenz / monotonic rounding).
  Membership margin(double t, bool exact_margins) const {
    Membership m;
    if (!std::isfinite(t)) {  // a blown-up signal is in no bounded interval
      m.holds = false;
      m.margin = -INFINITY;
      m.side = "a non-finite value";
      return m;
    }
    if (e->exact && !exact_margins) {
      const double to_hi = e->hi - t, to_lo = t - e->lo;
      m.side = to_hi <= to_lo ? "upper bound" : "lower bound";
      m.margin = std::min(to_hi, to_lo);
      m.holds = t <= e->hi && t >= e->lo;
      return m;
    }
    if (std::optional<Membership> f = margin(t, 0, exact_margins)) return *f;
    return interval_margin(*I, from_double(t));
  }
  // The same for a t known as t̃ ± r (r >= 0) when exact margins are not asked for: decided in
  // double when it can be, nullopt otherwise (the caller decides exactly). An end known as the
  // double ẽ within ρ (0 when exact, else u|ẽ| + 2⁻¹⁰²²: ẽ is the nearest double) and t̃ within r
  // put the exact distance d within r' = r + ρ of d̃ = ẽ − t̃; the rounded fl(d̃) = d̃(1 + δ),
  // |δ| <= u, with |fl(d̃)| >= 2r' then has the sign of d, since |d̃| >= 2r'/(1 + u) > r' (r' > 0),
  // or r' = 0 and the sign of fl(d̃) is d̃'s.
  std::optional<Membership> margin(double t, double r, bool exact_margins) const {
    if (exact_margins || !std::isfinite(t) || !std::isfinite(r) || !std::isfinite(e->lo) || !std::isfinite(e->hi))
      return std::nullopt;
    const double to_hi = e->hi - t, to_lo = t - e->lo;
    const double r_hi = 2 * (r + end_radius(e->hi)), r_lo = 2 * (r + end_radius(e->lo));
    const bool inside = to_hi >= r_hi && to_lo >= r_lo;
    const bool outside = (to_hi < 0 && -to_hi >= r_hi) || (to_lo < 0 && -to_lo >= r_lo);
    if (!inside && !outside) return std::nullopt;
    Membership m;
    m.side = to_hi <= to_lo ? "upper bound" : "lower bound";
    m.margin = std::min(to_hi, to_lo);
    m.holds = inside;
    return m;
  }
  double end_radius(double end) const { return e->exact ? 0.0 : kUnitRoundoff * std::abs(end) + kUnderflowFloor; }
};

enum CertId : std::size_t { cX, cV, cW, cTube0, cNominal, cClaim, cU, cE };

// y = x_next − (Ã x + B̃ v) in double with the radius of its rounding: per component j,
// the n+2 terms |x_next_j|, |Ã_jk x_k|, |B̃_j v| summed (S_j) and r_j = 2(n+4)u S_j + floor
// (n+1 products and sums, γ_{n+2}, plus u for rounding the exact A, B to double).
// `t` is scratch (the products go there first, as a temporary would).
void model_step(const RunFilters& f, const Eigen::VectorXd& x_next, const Eigen::VectorXd& x, double v,
                Eigen::VectorXd& y, Eigen::VectorXd& r, Eigen::VectorXd& t) {
  const Eigen::Index n = x.size();
  t.noalias() = f.A * x;
  y = x_next - (t + f.B.col(0) * v);
  if (f.absA.rows() == n && f.absA.cols() == n && f.absB.size() == n) {
    t.noalias() = f.absA * x.cwiseAbs();
    r = x_next.cwiseAbs() + t + f.absB * std::abs(v);
  } else {  // filters not from prepare_filters
    r = x_next.cwiseAbs() + f.A.cwiseAbs() * x.cwiseAbs() + f.B.col(0).cwiseAbs() * std::abs(v);
  }
  r = r * (2.0 * static_cast<double>(n + 4) * kUnitRoundoff) +
      Eigen::VectorXd::Constant(n, static_cast<double>(n + 2) * kUnderflowFloor);
}

}  // namespace

struct RunCertifier::Impl {
  const ClosedLoopSpec& spec;
  const RunFilters& F;
  bool certify, check_e;
  FastInterval U, V;
  std::optional<FastInterval> E;  // with check_e
  double k_g = 0;                 // input_error's k_g, nearest double (with check_e)
  CertificateLog log;
  Eigen::VectorXd y, r, t;
  Impl(const ClosedLoopSpec& s, const RunFilters& f, bool c)
      : spec(s), F(f), certify(c), check_e(c && s.input_error && s.l1), U(s.U, f.U), V(s.V, f.V) {
    if (!check_e) return;
    E.emplace(s.input_error->E, f.E);
    k_g = E->e == &f.E && f.k_g_of == s.input_error->k_g ? f.k_g : to_double(s.input_error->k_g);
  }
};

RunCertifier::RunCertifier(const ClosedLoopSpec& spec, const RunFilters& filters, bool certify)
    : impl_(std::make_unique<Impl>(spec, filters, certify)) {
  if (certify) {
    if (!spec.tube) throw std::invalid_argument("RunCertifier: the certificates need the tube sets");
    if (!spec.W) throw std::invalid_argument("run_closed_loop: a tube run needs its W");
    for (const char* c : {kCertXinX, kCertVinV, kCertWinW, kCertTube0, kCertNominalInXbar, kCertTubeClaim, kCertUinU})
      impl_->log.declare(c);
    if (impl_->check_e) impl_->log.declare(kCertEinE);
  }
}

RunCertifier::~RunCertifier() = default;

Membership RunCertifier::initial_state(const Eigen::VectorXd& x0) {
  Impl& m = *impl_;
  const Eigen::VectorXd none;
  Membership e = member(m.spec.X, m.F.X, "X", m.spec.exact_margins, x0, none, [&] { return exact(x0); });
  if (m.certify) m.log.add(cX, e, 0);
  return e;
}

Eigen::VectorXd RunCertifier::model_error(const Eigen::VectorXd& x, double v, const Eigen::VectorXd& x_next) const {
  const ClosedLoopSpec& spec = impl_->spec;
  return to_double(QVector(exact(x_next) - (spec.A * exact(x) + spec.B.col(0) * from_double(v))));
}

StepVerdicts RunCertifier::step(const StepInput& in) {
  Impl& m = *impl_;
  const ClosedLoopSpec& spec = m.spec;
  const RunFilters& F = m.F;
  const bool ex = spec.exact_margins;
  const Eigen::VectorXd& x = *in.x;
  const Eigen::Index n = x.size();
  const int k = in.k;
  const double u = in.u, v = in.v;
  const Eigen::VectorXd none;
  Eigen::VectorXd& y = m.y;
  Eigen::VectorXd& r = m.r;
  StepVerdicts out;

  out.u = m.U.margin(u, ex);
  bool e_in_E = true;
  if (m.check_e) {
    // e_u(k) = u_a(k) − k_g v(k), exact from the doubles, in E_u = [lo, hi].
    if (!in.u_a && !in.u_a_exact) throw std::invalid_argument("RunCertifier: e_u(k) needs u_a(k)");
    std::optional<Membership> me;
    if ((in.u_a && !std::isfinite(*in.u_a)) || !std::isfinite(v)) {  // a blown-up signal: in no bounded E_u
      me.emplace();
      me->holds = false;
      me->margin = -INFINITY;
      me->side = "a non-finite value";
    } else if (in.u_a) {
      // ẽ = fl(u_a − fl(k̃_g v)) is within 4u(|u_a| + |k̃_g v|) + (4 + |v|)·2⁻¹⁰²² of the exact
      // e_u: k_g's rounding (u|k̃_g| relative, or 2⁻¹⁰⁷⁵ absolute below the normal range, times
      // |v|), the product's and the difference's (u|k̃_g v| each, the last also u|u_a|, and the
      // product's underflow).
      const double ua = *in.u_a, kv = m.k_g * v;
      me = m.E->margin(ua - kv,
                       4 * kUnitRoundoff * (std::abs(ua) + std::abs(kv)) + (4 + std::abs(v)) * kUnderflowFloor, ex);
    }
    if (!me) {
      const Rational ua = in.u_a ? from_double(*in.u_a) : *in.u_a_exact;
      me = interval_margin(spec.input_error->E, ua - spec.input_error->k_g * from_double(v));
    }
    m.log.add(cE, *me, k);
    e_in_E = me->holds;
  }
  if (m.certify) m.log.add(cU, out.u, k, e_in_E);
  out.v = m.V.margin(v, ex);
  if (m.certify) m.log.add(cV, out.v, k);

  // A non-finite state (the plant blew up): w(k) is not in any bounded W, and nothing about
  // x(k+1) holds.
  const bool has_next = in.x_next != nullptr;
  const bool finite_next = has_next && in.x_next->allFinite();
  out.finite_next = finite_next;
  Membership not_finite;
  not_finite.holds = false;
  not_finite.margin = -INFINITY;
  not_finite.side = "a non-finite x(k+1)";
  // w(k) = x(k+1) − (A x(k) + B v(k)), exact on demand.
  auto w_exact = [&] {
    return QVector(exact(*in.x_next) - (spec.A * exact(x) + spec.B.col(0) * from_double(v)));
  };
  bool w_in_W = true;
  if (spec.W && has_next) {
    Membership mw = not_finite;
    if (finite_next) {
      model_step(F, *in.x_next, x, v, y, r, m.t);
      mw = member(*spec.W, F.W, "W", ex, y, r, w_exact);
    }
    if (m.certify) m.log.add(cW, mw, k);
    w_in_W = mw.holds;
  }
  out.w_in_W = w_in_W;
  if (m.certify && in.plan) {
    const NominalPlan& plan = *in.plan;
    const Eigen::VectorXd& x0s = plan.x0_star;
    // An exact plan is checked as the rationals it is (the filter would see its doubles).
    const bool exact_plan = plan.x0_star_exact.has_value();
    const bool ex_plan = ex || exact_plan;
    auto x0q = [&] { return exact_plan ? *plan.x0_star_exact : QVector(exact(x0s)); };
    y = x - x0s;  // one rounding per component
    r = y.cwiseAbs() * (2 * kUnitRoundoff) + Eigen::VectorXd::Constant(n, kUnderflowFloor);
    m.log.add(cTube0,
              member_Z(*spec.tube, F.Z, ex_plan, y, r, [&] { return QVector(exact(x) - x0q()); }, m.log.margin_to_beat(cTube0)),
              k);
    m.log.add(cNominal, member(spec.tube->X_bar, F.X_bar, "X̄", ex_plan, x0s, none, x0q), k);
    // x(k+1) − x̄1*(k), x̄1* = A x̄0* + B ū0*: the same form as w(k).
    if (plan.v0_star && has_next) {
      const Rational v0q = exact_plan && plan.v0_star_exact ? *plan.v0_star_exact : from_double(*plan.v0_star);
      Membership claim = not_finite;
      if (finite_next) {
        model_step(F, *in.x_next, x0s, *plan.v0_star, y, r, m.t);
        claim = member_Z(
            *spec.tube, F.Z, ex_plan, y, r,
            [&] { return QVector(exact(*in.x_next) - (spec.A * x0q() + spec.B.col(0) * v0q)); },
            m.log.margin_to_beat(cClaim));
      }
      m.log.add(cClaim, claim, k, w_in_W);
    }
  }
  if (finite_next) {
    const Eigen::VectorXd& xn = *in.x_next;
    out.x_next = member(spec.X, F.X, "X", ex, xn, none, [&] { return exact(xn); });
    out.x_next_evaluated = true;
    if (m.certify) m.log.add(cX, out.x_next, k + 1, w_in_W);  // x(k+1) ∈ X rests on w(k) ∈ W
  }
  return out;
}

std::vector<RunCertificate> RunCertifier::take(bool texts) { return impl_->log.take(texts); }

const std::vector<CertificateSteps>& RunCertifier::steps() const { return impl_->log.steps(); }

}  // namespace tubecert::sim
