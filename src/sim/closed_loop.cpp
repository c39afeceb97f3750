// Closed-loop runs with exact trajectory certificates (include/tubecert/sim/closed_loop.h).
#include "tubecert/sim/closed_loop.h"

#include <cmath>
#include <map>
#include <stdexcept>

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

// The certificates of a run, in a fixed order, aggregated step by step.
class CertificateLog {
 public:
  void declare(const std::string& name) {
    index_[name] = certs_.size();
    certs_.push_back({name});
  }
  // Records one evaluation: `margin` (exact) at step k; a failing step counts only when
  // `premise` holds (otherwise it is recorded in premise_failed_steps).
  void add(const std::string& name, const Rational& margin, int k, const std::string& where, bool premise = true) {
    RunCertificate& c = certs_[index_.at(name)];
    if (!premise) {
      ++c.premise_failed_steps;
      return;
    }
    const bool first = c.evaluations == 0;
    ++c.evaluations;
    if (first || margin < worst_[name]) {
      worst_[name] = margin;
      c.margin = to_double(margin);
      c.step = k;
      c.where = where;
    }
    if (margin < 0) c.holds = false;
  }
  std::vector<RunCertificate> take() { return std::move(certs_); }

 private:
  std::vector<RunCertificate> certs_;
  std::map<std::string, std::size_t> index_;
  std::map<std::string, Rational> worst_;
};

// Margin of y in P with the row that attains it.
Rational set_margin(const Polytope& P, const QVector& y, std::string* where, const std::string& label) {
  Eigen::Index row = -1;
  const Rational m = point_margin(P, y, &row);
  *where = label + " row " + std::to_string(row);
  return m;
}

// Margin of t in [lo, hi]: the distance to the nearer end (negative outside).
Rational interval_margin(const Interval& I, const Rational& t, std::string* where) {
  const Rational to_hi = I.hi - t, to_lo = t - I.lo;
  *where = to_hi <= to_lo ? "upper bound" : "lower bound";
  return to_hi <= to_lo ? to_hi : to_lo;
}

const char* kXinX = "x(k) ∈ X";
const char* kUinU = "u(k) ∈ U";  // a verdict (feasible), not a certificate: the tube covers v
const char* kVinV = "v(k) ∈ V";
const char* kWinW = "w(k) ∈ W";
const char* kTube0 = "x(k) − x̄0*(k) ∈ Z";
const char* kNominalInXbar = "x̄0*(k) ∈ X̄";
const char* kTubeClaim = "x(k+1) − x̄1*(k) ∈ Z";

}  // namespace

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
  // Certificates are the tube's claims (METHOD §6): only tube runs have them. The other
  // controllers promise nothing, so a violation there is a verdict (infeasible), not a finding.
  CertificateLog log;
  const bool certify = spec.tube.has_value();
  if (certify)
    for (const char* c : {kXinX, kVinV, kWinW, kTube0, kNominalInXbar, kTubeClaim}) log.declare(c);
  if (certify && !spec.W) throw std::invalid_argument("run_closed_loop: a tube run needs its W");

  std::optional<adaptive::L1Controller> inner;
  if (spec.l1) inner.emplace(*spec.l1);
  if (outer) outer->reset();
  const bool full = spec.record == RecordLevel::Full;
  std::string where;
  bool u_ok = true, v_ok = true;

  QVector x_q = exact(x0);
  if (certify) log.add(kXinX, set_margin(spec.X, x_q, &where, "X"), 0, where);
  for (int k = 0; k < spec.N; ++k) {
    const Eigen::VectorXd x = run.x.back();
    OuterDecision dec;
    if (outer) {
      dec = outer->decide(x);
      if (!dec.solved) {
        Violation viol{k, "QP", 0, dec.qp_status + (dec.infeasibility_verified ? " (verified exactly)" : "") +
                                       (dec.detail.empty() ? "" : ": " + dec.detail)};
        run.violation = viol;
        run.violation_outer = viol;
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

    // Exact quantities of the step.
    const QVector xn_q = exact(x_next);
    const Rational u_q = from_double(u), v_q = from_double(v);
    const QVector w_q = xn_q - (spec.A * x_q + spec.B.col(0) * v_q);

    const Rational mu = interval_margin(spec.U, u_q, &where);
    if (mu < 0 && u_ok) {
      u_ok = false;
      run.violation = Violation{k, kUinU, -to_double(mu), where};
    }
    const Rational mv = interval_margin(spec.V, v_q, &where);
    if (certify) log.add(kVinV, mv, k, where);
    if (mv < 0 && v_ok) {
      v_ok = false;
      run.violation_outer = Violation{k, kVinV, -to_double(mv), where};
    }
    bool w_in_W = true;
    if (spec.W) {
      std::string w_where;
      const Rational mw = set_margin(*spec.W, w_q, &w_where, "W");
      if (certify) log.add(kWinW, mw, k, w_where);
      w_in_W = mw >= 0;
    }
    if (certify && dec.has_plan) {
      const QVector x0s = exact(dec.x0_star);
      log.add(kTube0, set_margin(spec.tube->Z, QVector(x_q - x0s), &where, "Z"), k, where);
      log.add(kNominalInXbar, set_margin(spec.tube->X_bar, x0s, &where, "X̄"), k, where);
      const QVector x1s = spec.A * x0s + spec.B.col(0) * from_double(dec.v0_star);
      log.add(kTubeClaim, set_margin(spec.tube->Z, QVector(xn_q - x1s), &where, "Z"), k, where, w_in_W);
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
      s.w = to_double(w_q);
      run.steps.push_back(std::move(s));
    }
    run.x.push_back(x_next);
    x_q = xn_q;
    const Rational mx = set_margin(spec.X, x_q, &where, "X");
    if (certify) log.add(kXinX, mx, k + 1, where, w_in_W);  // x(k+1) ∈ X rests on w(k) ∈ W
    if (mx < 0 || !x_next.allFinite()) {
      const Violation viol{k, "x(k+1) ∈ X", -to_double(mx), where};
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
