// Closed-loop runs with exact trajectory certificates (include/tubecert/sim/closed_loop.h).
#include "tubecert/sim/closed_loop.h"

#include <cmath>
#include <algorithm>
#include <stdexcept>

#include "tubecert/sim/run_certificates.h"
#include "tubecert/sim/run_log.h"

namespace tubecert::sim {

bool ClosedLoopRun::all_certificates_hold() const { return all_hold(certificates); }

const RunCertificate* ClosedLoopRun::certificate(const std::string& name) const {
  for (const RunCertificate& c : certificates)
    if (c.name == name) return &c;
  return nullptr;
}

IntervalEnds::IntervalEnds(const Interval& I) : of(I), lo(to_double(I.lo)), hi(to_double(I.hi)), prepared(true) {
  exact = std::isfinite(lo) && std::isfinite(hi) && from_double(lo) == I.lo && from_double(hi) == I.hi;
}

std::shared_ptr<const RunFilters> prepare_filters(const ClosedLoopSpec& spec) {
  auto f = std::make_shared<RunFilters>();
  f->U = IntervalEnds(spec.U);
  f->V = IntervalEnds(spec.V);
  if (spec.input_error) {
    f->E = IntervalEnds(spec.input_error->E);
    f->k_g_of = spec.input_error->k_g;
    f->k_g = to_double(spec.input_error->k_g);
  }
  f->X = FilteredRows(spec.X);
  if (spec.W) f->W = FilteredRows(*spec.W);
  if (spec.tube) {
    if (!spec.tube->Z_member) f->Z = FilteredRows(spec.tube->Z);
    f->X_bar = FilteredRows(spec.tube->X_bar);
  }
  f->A = to_double(spec.A);
  f->B = to_double(spec.B);
  f->absA = f->A.cwiseAbs();
  f->absB = f->B.col(0).cwiseAbs();
  return f;
}

namespace {

// The spec's dimensions and the preconditions of a run (std::invalid_argument: a caller's bug).
void check_spec(const ClosedLoopSpec& spec, const OuterController* outer, const Eigen::VectorXd& x0) {
  const Eigen::Index n = spec.plant.n();
  if (x0.size() != n || spec.k_m.size() != n || spec.X.dim() != n || spec.A.rows() != n || spec.A.cols() != n ||
      spec.B.rows() != n || spec.B.cols() != 1 || spec.Q.rows() != n || spec.Q.cols() != n)
    throw std::invalid_argument("run_closed_loop: x0, k_m, X, A, B, Q must agree with the plant's n = " +
                                std::to_string(n));
  if (spec.l1 && spec.l1->n() != n) throw std::invalid_argument("run_closed_loop: the l1 design has another n");
  if (spec.tube && !outer) throw std::invalid_argument("run_closed_loop: a tube run needs its RMPC controller");
  if (spec.N < 0) throw std::invalid_argument("run_closed_loop: N must be >= 0");
}

// The run ends at step k with `viol`; an earlier violation (u(k) ∉ U, v(k) ∉ V) stays the first.
void end_with(ClosedLoopRun& run, const Violation& viol) {
  if (!run.violation) run.violation = viol;
  if (!run.violation_outer) run.violation_outer = viol;
}

// The record of step k with the decision's QP status (the rest is filled by the caller).
StepRecord step_record(int k, const Eigen::VectorXd& x, const OuterDecision& dec) {
  StepRecord s;
  s.k = k;
  s.x = x;
  s.qp_status = dec.qp_status;
  s.qp_iterations = dec.qp_iterations;
  return s;
}

// The outer controller found no input at step k: the run ends there, with the refusal's proof
// status in the violation.
void end_at_refusal(ClosedLoopRun& run, RunLog* log, bool full, int k, const Eigen::VectorXd& x,
                    const OuterDecision& dec) {
  const Violation viol{k, "QP",
                       0,
                       dec.qp_status + (!dec.infeasibility_verified ? ""
                                        : dec.infeasibility_exact ? " (proven for the tube QP itself)"
                                                                  : " (proven for the QP as solved)") +
                           (dec.detail.empty() ? "" : ": " + dec.detail),
                       dec.infeasibility_verified};
  end_with(run, viol);
  if (log) log->notes.push_back("the run ended at k = " + std::to_string(k) + ": QP " + viol.detail);
  if (full) run.steps.push_back(step_record(k, x, dec));
}

// Step k into the run log: the inputs, u_a, the plan, the next state.
void log_step(RunLog& log, int k, double u, double v, const double* u_a, const NominalPlan* plan,
              const Eigen::VectorXd& x_next) {
  log.u.push_back(u);
  log.v.push_back(v);
  if (u_a) log.u_a.push_back(*u_a);
  if (plan) {
    log.xbar.push_back(plan->x0_star);
    log.vbar.push_back(*plan->v0_star);
    log.xbar_exact.push_back(plan->x0_star_exact);
    log.vbar_exact.push_back(plan->x0_star_exact ? plan->v0_star_exact : std::nullopt);
  }
  log.k.push_back(k + 1);
  log.x.push_back(x_next);
}

// A plan the log cannot hold in the same columns at every step (it should not happen: every
// step of a tube run has one) leaves the nominal columns out; so do exact columns never filled.
void finish_log(RunLog& log) {
  if (log.xbar.size() != log.u.size()) {
    log.xbar.clear(), log.vbar.clear(), log.xbar_exact.clear(), log.vbar_exact.clear();
  }
  bool any = false;
  for (const auto& q : log.xbar_exact) any = any || q.has_value();
  if (!any) log.xbar_exact.clear(), log.vbar_exact.clear();
}

}  // namespace

ClosedLoopRun run_closed_loop(const ClosedLoopSpec& spec, OuterController* outer, const Eigen::VectorXd& x0) {
  return run_closed_loop(spec, outer, x0, nullptr);
}

ClosedLoopRun run_closed_loop(const ClosedLoopSpec& spec, OuterController* outer, const Eigen::VectorXd& x0,
                              RunLog* log) {
  check_spec(spec, outer, x0);
  const Eigen::Index n = spec.plant.n();

  ClosedLoopRun run;
  run.x0 = x0;
  run.x.reserve(std::min<std::size_t>(static_cast<std::size_t>(spec.N) + 1, 1024));  // no regrowth for usual N
  run.x.push_back(x0);
  // Certificates are the tube's claims (docs/method.md §6): only tube runs have them. The other
  // controllers promise nothing, so a violation there is a verdict (infeasible), not a finding.
  const bool certify = spec.tube.has_value();
  const std::shared_ptr<const RunFilters> filters = spec.filters ? spec.filters : prepare_filters(spec);
  RunCertifier certifier(spec, *filters, certify);  // the per-step certificates (sim/run_certificates.h)
  if (log) {
    *log = RunLog{};
    log->n = n;
    log->k.push_back(0);
    log->x.push_back(x0);
  }

  std::optional<adaptive::L1Controller> inner;
  if (spec.l1) inner.emplace(*spec.l1);
  if (outer) outer->reset();
  const bool full = spec.record == RecordLevel::Full;
  bool u_ok = true, v_ok = true;

  certifier.initial_state(x0);
  Eigen::VectorXd x(n), Qx(n);  // x(k), copied into the same storage at every step
  for (int k = 0; k < spec.N; ++k) {
    x = run.x.back();
    OuterDecision dec;
    if (outer) {
      dec = outer->decide(x);
      if (!dec.solved) {
        end_at_refusal(run, log, full, k, x, dec);
        break;
      }
    }
    const double v = dec.v;
    const double u = inner ? inner->step(x, v) : -spec.k_m.dot(x) + v;
    Eigen::VectorXd x_next = spec.plant.next(x, u);
    run.u.push_back(u);
    run.v.push_back(v);
    Qx.noalias() = spec.Q * x;
    const double xQx = x.dot(Qx);
    run.cost += xQx + spec.R * u * u;
    run.cost_outer += xQx + spec.R * v * v;

    std::optional<NominalPlan> plan;
    if (certify && dec.has_plan)
      plan = NominalPlan{dec.x0_star, dec.v0_star, dec.x0_star_exact, dec.v0_star_exact};
    const double u_a = inner ? inner->u_a() : 0;
    StepInput in;
    in.k = k;
    in.x = &x;
    in.u = u;
    in.v = v;
    in.x_next = &x_next;
    in.plan = plan ? &*plan : nullptr;
    in.u_a = inner ? &u_a : nullptr;
    const StepVerdicts sv = certifier.step(in);
    if (log) log_step(*log, k, u, v, inner ? &u_a : nullptr, plan ? &*plan : nullptr, x_next);

    if (!sv.u.holds && u_ok) {
      u_ok = false;
      run.violation = Violation{k, kCertUinU, -sv.u.margin, sv.u.where()};
    }
    if (!sv.v.holds && v_ok) {
      v_ok = false;
      run.violation_outer = Violation{k, kCertVinV, -sv.v.margin, sv.v.where()};
    }
    if (full) {
      StepRecord s = step_record(k, x, dec);
      s.u = u;
      s.v = v;
      s.has_plan = dec.has_plan;
      s.x0_star = dec.x0_star;
      s.predicted = std::move(dec.predicted);
      if (sv.finite_next) s.w = certifier.model_error(x, v, x_next);
      if (inner) s.rho_hat = inner->rho_hat();
      run.steps.push_back(std::move(s));
    }
    run.x.push_back(std::move(x_next));
    if (!sv.finite_next) {
      end_with(run, Violation{k, "x(k+1) ∈ X", INFINITY, "a non-finite state"});
      break;
    }
    if (!sv.x_next.holds) {
      end_with(run, Violation{k, "x(k+1) ∈ X", -sv.x_next.margin, sv.x_next.where()});
      break;
    }
    if (k + 1 == spec.N) run.completed = true;
  }
  if (spec.N == 0) run.completed = true;
  run.feasible = run.completed && !run.violation;
  run.feasible_outer = run.completed && !run.violation_outer;
  if (run.completed) run.final_error = run.x.back().norm();
  run.certificates = certifier.take(spec.record == RecordLevel::Full);
  if (log) finish_log(*log);
  return run;
}

}  // namespace tubecert::sim
