// Closed-loop runs with exact trajectory certificates (include/tubecert/sim/closed_loop.h).
#include "tubecert/sim/closed_loop.h"

#include <cmath>
#include <algorithm>
#include <stdexcept>

#include "tubecert/geometry/polytope_text.h"
#include "tubecert/invariance/certificates.h"

namespace tubecert::sim {

bool ClosedLoopRun::all_certificates_hold() const {
  for (const RunCertificate& c : certificates)
    if (!c.holds) return false;
  return true;
}

const RunCertificate* ClosedLoopRun::certificate(const std::string& name) const {
  for (const RunCertificate& c : certificates)
    if (c.name == name) return &c;
  return nullptr;
}

namespace {

QVector exact(const Eigen::VectorXd& x) { return from_double(x); }

// One evaluation of a membership: its verdict, its margin (exact, or the filter's estimate)
// and where the margin is attained.
struct Eval {
  bool holds = true;
  double margin = 0;
  std::optional<Rational> exact;  // the exact margin when it was computed
  const char* label = "";
  Eigen::Index row = -1;          // -1: an interval (side in `side`)
  const char* side = "";
  const Polytope* set = nullptr;  // the set of `row`, to name the row by its inequality
  std::string where() const {
    if (row < 0) return side;
    if (set && row < set->A().rows()) return std::string(label) + ": " + row_inequality_text(*set, row);
    return std::string(label) + " row " + std::to_string(row);
  }
};

// The certificates of a run, in a fixed order, aggregated step by step.
class CertificateLog {
 public:
  void declare(const char* name) { certs_.push_back({name}), worst_.emplace_back(); }
  // Records one evaluation at step k; a failing step counts only when `premise` holds
  // (otherwise it is recorded in premise_failed_steps).
  void add(std::size_t id, const Eval& e, int k, bool premise = true) {
    RunCertificate& c = certs_[id];
    if (!premise) {
      ++c.premise_failed_steps;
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
      c.where = e.where();
    }
    if (!e.holds) c.holds = false;
  }
  std::vector<RunCertificate> take() { return std::move(certs_); }

 private:
  std::vector<RunCertificate> certs_;
  std::vector<std::optional<Rational>> worst_;
};

// y ∈ P: by the filter first when allowed (y known as ỹ ± r), exactly when it cannot decide
// or when exact margins are asked for. `exact_y` gives the exact point.
template <class ExactPoint>
Eval member(const Polytope& P, const FilteredRows& F, const char* label, bool exact_margins,
            const Eigen::VectorXd& y, const Eigen::VectorXd& r, ExactPoint exact_y) {
  Eval e;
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
// integers (seconds per step).
template <class ExactPoint>
Eval member_Z(const TubeSpec& tube, const FilteredRows& F, bool exact_margins, const Eigen::VectorXd& y,
              const Eigen::VectorXd& r, ExactPoint exact_y) {
  if (!tube.Z_member) return member(tube.Z, F, "Z", exact_margins, y, r, exact_y);
  Eval e;
  e.label = "Z";
  const ZonotopeMembership::Decision d = tube.Z_member->decide(y, r, [&] { return QVector(exact_y()); }, true);
  e.holds = d.holds;
  e.margin = d.margin;
  e.exact = d.exact_margin;
  e.row = static_cast<Eigen::Index>(d.row);
  if (e.row < 0) e.side = "Z (by LP)";
  return e;
}

// The margin of an exact t in the interval I: the distance to the nearer end (negative outside).
Eval interval_margin(const Interval& I, const Rational& t) {
  Eval e;
  const Rational to_hi = I.hi - t, to_lo = t - I.lo;
  e.side = to_hi <= to_lo ? "upper bound" : "lower bound";
  e.exact = to_hi <= to_lo ? to_hi : to_lo;
  e.margin = to_double(*e.exact);
  e.holds = *e.exact >= 0;
  return e;
}

// An interval with its ends as doubles when they are exactly doubles (then a double t is
// compared exactly in double); exact rational comparison otherwise.
struct FastInterval {
  const Interval* I;
  double lo, hi;
  bool exact_ends;
  explicit FastInterval(const Interval& i) : I(&i), lo(to_double(i.lo)), hi(to_double(i.hi)) {
    exact_ends = from_double(lo) == i.lo && from_double(hi) == i.hi;
  }
  // Margin of t in [lo, hi]: the distance to the nearer end (negative outside). The double
  // differences below are rounded, their signs are exact (Sterbenz / monotonic rounding).
  Eval margin(double t, bool exact_margins) const {
    Eval e;
    if (!std::isfinite(t)) {  // a blown-up signal is in no bounded interval
      e.holds = false;
      e.margin = -INFINITY;
      e.side = "a non-finite value";
      return e;
    }
    if (exact_ends && !exact_margins) {
      const double to_hi = hi - t, to_lo = t - lo;
      e.side = to_hi <= to_lo ? "upper bound" : "lower bound";
      e.margin = std::min(to_hi, to_lo);
      e.holds = t <= hi && t >= lo;
      return e;
    }
    return interval_margin(*I, from_double(t));
  }
};

const char* kXinX = "x(k) ∈ X";
const char* kUinU = "u(k) ∈ U";  // the plant input: a verdict (feasible) and, for tube runs, a certificate
const char* kVinV = "v(k) ∈ V";
const char* kWinW = "w(k) ∈ W";
const char* kTube0 = "x(k) − x̄0*(k) ∈ Z";
const char* kNominalInXbar = "x̄0*(k) ∈ X̄";
const char* kTubeClaim = "x(k+1) − x̄1*(k) ∈ Z";
const char* kEinE = "e_u(k) ∈ E_u";
enum CertId : std::size_t { cX, cV, cW, cTube0, cNominal, cClaim, cU, cE };

// y = x_next − (Ã x + B̃ v) in double with the radius of its rounding: per component j,
// the n+2 terms |x_next_j|, |Ã_jk x_k|, |B̃_j v| summed (S_j) and r_j = 2(n+4)u S_j + floor
// (n+1 products and sums, γ_{n+2}, plus u for rounding the exact A, B to double).
void model_step(const RunFilters& f, const Eigen::VectorXd& x_next, const Eigen::VectorXd& x, double v,
                Eigen::VectorXd& y, Eigen::VectorXd& r) {
  const Eigen::Index n = x.size();
  y = x_next - (f.A * x + f.B.col(0) * v);
  r = x_next.cwiseAbs() + f.A.cwiseAbs() * x.cwiseAbs() + f.B.col(0).cwiseAbs() * std::abs(v);
  r = r * (2.0 * static_cast<double>(n + 4) * kUnitRoundoff) +
      Eigen::VectorXd::Constant(n, static_cast<double>(n + 2) * kUnderflowFloor);
}

}  // namespace

std::shared_ptr<const RunFilters> prepare_filters(const ClosedLoopSpec& spec) {
  auto f = std::make_shared<RunFilters>();
  f->X = FilteredRows(spec.X);
  if (spec.W) f->W = FilteredRows(*spec.W);
  if (spec.tube) {
    if (!spec.tube->Z_member) f->Z = FilteredRows(spec.tube->Z);
    f->X_bar = FilteredRows(spec.tube->X_bar);
  }
  f->A = to_double(spec.A);
  f->B = to_double(spec.B);
  return f;
}

ClosedLoopRun run_closed_loop(const ClosedLoopSpec& spec, OuterController* outer, const Eigen::VectorXd& x0) {
  const Eigen::Index n = spec.plant.n();
  if (x0.size() != n || spec.k_m.size() != n || spec.X.dim() != n || spec.A.rows() != n || spec.A.cols() != n ||
      spec.B.rows() != n || spec.B.cols() != 1 || spec.Q.rows() != n || spec.Q.cols() != n)
    throw std::invalid_argument("run_closed_loop: x0, k_m, X, A, B, Q must agree with the plant's n = " +
                                std::to_string(n));
  if (spec.l1 && spec.l1->n() != n) throw std::invalid_argument("run_closed_loop: the l1 design has another n");
  if (spec.tube && !outer) throw std::invalid_argument("run_closed_loop: a tube run needs its RMPC controller");
  if (spec.N < 0) throw std::invalid_argument("run_closed_loop: N must be >= 0");

  ClosedLoopRun run;
  run.x0 = x0;
  run.x.push_back(x0);
  // Certificates are the tube's claims (docs/method.md §6): only tube runs have them. The other
  // controllers promise nothing, so a violation there is a verdict (infeasible), not a finding.
  CertificateLog log;
  const bool certify = spec.tube.has_value();
  if (certify)
    for (const char* c : {kXinX, kVinV, kWinW, kTube0, kNominalInXbar, kTubeClaim, kUinU}) log.declare(c);
  const bool check_e = certify && spec.input_error && spec.l1;
  if (check_e) log.declare(kEinE);
  if (certify && !spec.W) throw std::invalid_argument("run_closed_loop: a tube run needs its W");
  const std::shared_ptr<const RunFilters> filters = spec.filters ? spec.filters : prepare_filters(spec);
  const RunFilters& F = *filters;
  const bool ex = spec.exact_margins;
  const FastInterval U(spec.U), V(spec.V);
  const Eigen::VectorXd none;

  std::optional<adaptive::L1Controller> inner;
  if (spec.l1) inner.emplace(*spec.l1);
  if (outer) outer->reset();
  const bool full = spec.record == RecordLevel::Full;
  bool u_ok = true, v_ok = true;
  Eigen::VectorXd y, r;

  if (certify) log.add(cX, member(spec.X, F.X, "X", ex, x0, none, [&] { return exact(x0); }), 0);
  for (int k = 0; k < spec.N; ++k) {
    const Eigen::VectorXd x = run.x.back();
    OuterDecision dec;
    if (outer) {
      dec = outer->decide(x);
      if (!dec.solved) {
        Violation viol{k, "QP", 0, dec.qp_status + (!dec.infeasibility_verified ? ""
                                        : dec.infeasibility_exact ? " (proven for the tube QP itself)"
                                                                  : " (proven for the QP as solved)") +
                                       (dec.detail.empty() ? "" : ": " + dec.detail),
                       dec.infeasibility_verified};
        if (!run.violation) run.violation = viol;  // an earlier u(k) ∉ U stays the first violation
        if (!run.violation_outer) run.violation_outer = viol;
        if (full) {
          StepRecord s;
          s.k = k;
          s.x = x;
          s.qp_status = dec.qp_status;
          s.qp_iterations = dec.qp_iterations;
          run.steps.push_back(std::move(s));
        }
        break;
      }
    }
    const double v = dec.v;
    const double u = inner ? inner->step(x, v) : -spec.k_m.dot(x) + v;
    const Eigen::VectorXd x_next = spec.plant.next(x, u);
    run.u.push_back(u);
    run.v.push_back(v);
    run.cost += x.dot(spec.Q * x) + spec.R * u * u;
    run.cost_outer += x.dot(spec.Q * x) + spec.R * v * v;

    // w(k) = x(k+1) − (A x(k) + B v(k)), exact on demand.
    auto w_exact = [&] { return QVector(exact(x_next) - (spec.A * exact(x) + spec.B.col(0) * from_double(v))); };

    const Eval mu = U.margin(u, ex);
    bool e_in_E = true;
    if (check_e) {
      // e_u(k) = u_a(k) − k_g v(k), exact from the doubles, in E_u = [lo, hi].
      const Eval me =
          interval_margin(spec.input_error->E, from_double(inner->u_a()) - spec.input_error->k_g * from_double(v));
      log.add(cE, me, k);
      e_in_E = me.holds;
    }
    if (certify) log.add(cU, mu, k, e_in_E);
    if (!mu.holds && u_ok) {
      u_ok = false;
      run.violation = Violation{k, kUinU, -mu.margin, mu.where()};
    }
    const Eval mv = V.margin(v, ex);
    if (certify) log.add(cV, mv, k);
    if (!mv.holds && v_ok) {
      v_ok = false;
      run.violation_outer = Violation{k, kVinV, -mv.margin, mv.where()};
    }
    // A non-finite state (the plant blew up): w(k) is not in any bounded W, and nothing about
    // x(k+1) holds; the run ends below.
    const bool finite_next = x_next.allFinite();
    Eval not_finite;
    not_finite.holds = false;
    not_finite.margin = -INFINITY;
    not_finite.side = "a non-finite x(k+1)";
    bool w_in_W = true;
    if (spec.W) {
      Eval mw = not_finite;
      if (finite_next) {
        model_step(F, x_next, x, v, y, r);
        mw = member(*spec.W, F.W, "W", ex, y, r, w_exact);
      }
      if (certify) log.add(cW, mw, k);
      w_in_W = mw.holds;
    }
    if (certify && dec.has_plan) {
      const Eigen::VectorXd& x0s = dec.x0_star;
      // An exact plan is checked as the rationals it is (the filter would see its doubles).
      const bool exact_plan = dec.x0_star_exact.has_value();
      const bool ex_plan = ex || exact_plan;
      auto x0q = [&] { return exact_plan ? *dec.x0_star_exact : QVector(exact(x0s)); };
      const Rational v0q = exact_plan && dec.v0_star_exact ? *dec.v0_star_exact : from_double(dec.v0_star);
      y = x - x0s;  // one rounding per component
      r = y.cwiseAbs() * (2 * kUnitRoundoff) + Eigen::VectorXd::Constant(n, kUnderflowFloor);
      log.add(cTube0, member_Z(*spec.tube, F.Z, ex_plan, y, r, [&] { return QVector(exact(x) - x0q()); }), k);
      log.add(cNominal, member(spec.tube->X_bar, F.X_bar, "X̄", ex_plan, x0s, none, x0q), k);
      // x(k+1) − x̄1*(k), x̄1* = A x̄0* + B ū0*: the same form as w(k).
      Eval claim = not_finite;
      if (finite_next) {
        model_step(F, x_next, x0s, dec.v0_star, y, r);
        claim = member_Z(*spec.tube, F.Z, ex_plan, y, r, [&] {
          return QVector(exact(x_next) - (spec.A * x0q() + spec.B.col(0) * v0q));
        });
      }
      log.add(cClaim, claim, k, w_in_W);
    }
    if (full) {
      StepRecord s;
      s.k = k;
      s.x = x;
      s.u = u;
      s.v = v;
      s.qp_status = dec.qp_status;
      s.qp_iterations = dec.qp_iterations;
      s.has_plan = dec.has_plan;
      s.x0_star = dec.x0_star;
      s.predicted = std::move(dec.predicted);
      if (finite_next) s.w = to_double(w_exact());
      run.steps.push_back(std::move(s));
    }
    run.x.push_back(x_next);
    if (!finite_next) {
      const Violation viol{k, "x(k+1) ∈ X", INFINITY, "a non-finite state"};
      if (!run.violation) run.violation = viol;
      if (!run.violation_outer) run.violation_outer = viol;
      break;
    }
    const Eval mx = member(spec.X, F.X, "X", ex, x_next, none, [&] { return exact(x_next); });
    if (certify) log.add(cX, mx, k + 1, w_in_W);  // x(k+1) ∈ X rests on w(k) ∈ W
    if (!mx.holds) {
      const Violation viol{k, "x(k+1) ∈ X", -mx.margin, mx.where()};
      if (!run.violation) run.violation = viol;
      if (!run.violation_outer) run.violation_outer = viol;
      break;
    }
    if (k + 1 == spec.N) run.completed = true;
  }
  if (spec.N == 0) run.completed = true;
  run.feasible = run.completed && !run.violation;
  run.feasible_outer = run.completed && !run.violation_outer;
  if (run.completed) run.final_error = run.x.back().norm();
  run.certificates = log.take();
  return run;
}

}  // namespace tubecert::sim
