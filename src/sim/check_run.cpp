// A logged run certified against a tube model (include/tubecert/sim/check_run.h).
#include "tubecert/sim/check_run.h"

#include <stdexcept>

#include "tubecert/geometry/polytope_text.h"
#include "tubecert/geometry/zonotope_membership.h"
#include "tubecert/invariance/certificates.h"
#include "tubecert/limits.h"

namespace tubecert::sim {

bool CheckRunResult::all_certificates_hold() const { return all_hold(certificates); }

namespace {

// x(0) ∈ K_H: exact on K_H's rows when it is a Polytope (n <= 2); K̄_H ⊕ Z by its
// candidate-normal rows or by LP when Z is a zonotope (the margin is then an estimate).
RunCertificate x0_in_K_H(const SetBundle& sets, const Eigen::VectorXd& x0, int k0) {
  RunCertificate c;
  c.name = kCertX0inKH;
  c.step = k0;
  c.evaluations = 1;
  if (sets.explicit_sets) {
    Eigen::Index row = -1;
    const Rational m = point_margin(sets.K_H, from_double(x0), &row);
    c.holds = m >= 0;
    c.margin = to_double(m);
    c.margin_exact = true;
    c.where = row >= 0 && row < sets.K_H.A().rows() ? "K_H: " + row_inequality_text(sets.K_H, row) : "K_H is empty";
    return c;
  }
  if (!sets.Z_zonotope || sets.K_bar.empty()) throw std::invalid_argument("check_run_log: K_H has no representation");
  const LimitStage stage("the membership test of K_H = K_bar_H + Z for x(0)");
  const ZonotopeMembership member(sets.K_bar.back(), *sets.Z_zonotope);
  const ZonotopeMembership::Decision d = member.decide(x0, Eigen::VectorXd(), [&] { return QVector(from_double(x0)); }, true);
  c.holds = d.holds;
  c.margin = d.margin;
  c.margin_exact = false;
  c.where = member.method() == ZonotopeMembership::Method::kLp ? "K_H = K̄_H ⊕ Z (by LP)"
                                                                 : "K_H = K̄_H ⊕ Z (by its candidate rows)";
  return c;
}

}  // namespace

CheckRunResult check_run_log(const ClosedLoopSpec& spec, const RunLog& log, const CheckRunOptions& options) {
  const Eigen::Index n = spec.plant.n();
  if (!spec.tube || !spec.W) throw std::invalid_argument("check_run_log: the spec of a tube controller is needed");
  if (log.n != n) throw std::invalid_argument("check_run_log: the log has n = " + std::to_string(log.n) +
                                              ", the problem " + std::to_string(n));
  if (log.rows() == 0) throw std::invalid_argument("check_run_log: an empty log");
  if (log.steps() > log.rows() || log.steps() + 1 < log.rows())
    throw std::invalid_argument("check_run_log: a log has an input on every row but perhaps the last");
  if (log.v.size() != log.steps())
    throw std::invalid_argument("check_run_log: the log needs v(k) at every step");
  const bool nominal = log.has_nominal();
  const bool with_vbar = nominal && log.has_vbar();
  const bool check_e = spec.input_error && spec.l1;
  if ((nominal && log.xbar.size() != log.steps()) || (with_vbar && log.vbar.size() != log.steps()) ||
      (log.has_u_a() && log.u_a.size() != log.steps()) ||
      (!log.xbar_exact.empty() && log.xbar_exact.size() != log.steps()) ||
      (!log.vbar_exact.empty() && log.vbar_exact.size() != log.steps()))
    throw std::invalid_argument("check_run_log: a column of the log has another length than u");
  if (check_e && !log.has_u_a() && options.k_m.size() != n)
    throw std::invalid_argument("check_run_log: u_a(k) = u(k) + k_m'x(k) needs the exact k_m");

  CheckRunResult res;
  res.rows = log.rows();
  res.steps = log.steps();
  res.first_k = log.k.front();
  const std::shared_ptr<const RunFilters> filters = spec.filters ? spec.filters : prepare_filters(spec);
  RunCertifier certifier(spec, *filters, true);
  const int k0 = static_cast<int>(log.k.front());

  auto violate = [&](std::optional<Violation>& slot, int k, const char* what, const Membership& m) {
    if (!slot) slot = Violation{k, what, -m.margin, m.where()};
  };
  const Membership m0 = certifier.initial_state(log.x.front());
  if (!m0.holds) {
    violate(res.violation, k0, "x(0) ∈ X", m0);
    violate(res.violation_outer, k0, "x(0) ∈ X", m0);
  }
  RecursiveFeasibility& rf = res.recursive_feasibility;
  NominalPlan plan;
  Rational ua_exact;
  for (std::size_t i = 0; i < log.steps(); ++i) {
    if ((i & 4095) == 4095) check_time_limit("check-run: step " + std::to_string(i) + " of " + std::to_string(log.steps()),
                                             "a shorter log");
    const int k = static_cast<int>(log.k[i]);
    const Eigen::VectorXd& x = log.x[i];
    StepInput in;
    in.k = k;
    in.x = &x;
    in.u = log.u[i];
    in.v = log.v[i];
    in.x_next = i + 1 < log.rows() ? &log.x[i + 1] : nullptr;
    if (nominal) {
      plan.x0_star = log.xbar[i];
      plan.v0_star = with_vbar ? std::optional<double>(log.vbar[i]) : std::nullopt;
      const bool xq = !log.xbar_exact.empty() && log.xbar_exact[i];
      const bool vq = with_vbar && !log.vbar_exact.empty() && log.vbar_exact[i];
      // A plan with an exact entry is checked as the rationals it is (the decimal entries as
      // the doubles they are), as simulate checks an exact plan.
      plan.x0_star_exact = xq ? log.xbar_exact[i] : vq ? std::optional<QVector>(from_double(log.xbar[i])) : std::nullopt;
      plan.v0_star_exact = vq ? log.vbar_exact[i] : (xq && with_vbar) ? std::optional<Rational>(from_double(log.vbar[i]))
                                                                       : std::nullopt;
      in.plan = &plan;
    }
    if (log.has_u_a()) {
      in.u_a = &log.u_a[i];
    } else if (check_e) {
      ua_exact = from_double(log.u[i]) + (from_double(x).transpose() * options.k_m)(0);
      in.u_a_exact = &ua_exact;
    }
    const StepVerdicts sv = certifier.step(in);
    res.cost += x.dot(spec.Q * x) + spec.R * in.u * in.u;
    res.cost_outer += x.dot(spec.Q * x) + spec.R * in.v * in.v;
    if (!sv.u.holds) violate(res.violation, k, kCertUinU, sv.u);
    if (!sv.v.holds) violate(res.violation_outer, k, kCertVinV, sv.v);
    if (sv.x_next_evaluated && !sv.x_next.holds) {
      violate(res.violation, k, "x(k+1) ∈ X", sv.x_next);
      violate(res.violation_outer, k, "x(k+1) ∈ X", sv.x_next);
    }
    if (in.x_next && !sv.w_in_W && rf.first_w_outside < 0) rf.first_w_outside = k;
  }
  res.feasible = !res.violation;
  res.feasible_outer = !res.violation_outer;
  res.certificate_steps = certifier.steps();
  res.certificates = certifier.take();

  // Keep the certificates this log can have; say why the others are not checked.
  std::vector<RunCertificate> kept;
  std::vector<CertificateSteps> kept_steps;
  for (std::size_t c = 0; c < res.certificates.size(); ++c) {
    const std::string& name = res.certificates[c].name;
    std::string why;
    if ((name == kCertTube0 || name == kCertNominalInXbar) && !nominal)
      why = "the log has no nominal columns xbar1..xbarn";
    else if (name == kCertTubeClaim && !nominal)
      why = "the log has no nominal columns xbar1..xbarn and vbar";
    else if (name == kCertTubeClaim && !with_vbar)
      why = "the log has no vbar column (the planned successor A_m x̄(k) + B v̄(k) needs it)";
    if (!why.empty()) {
      res.not_checked.emplace_back(name, why);
      continue;
    }
    kept.push_back(std::move(res.certificates[c]));
    kept_steps.push_back(res.certificate_steps[c]);
  }
  res.certificates = std::move(kept);
  res.certificate_steps = std::move(kept_steps);

  if (!nominal && options.sets) {
    RunCertificate c = x0_in_K_H(*options.sets, log.x.front(), k0);
    CertificateSteps s;
    if (!c.holds) s.first_failing_step = k0, s.failing_steps = 1;
    rf.evaluated = true;
    rf.x0_in_K_H = c.holds;
    rf.all_w_in_W = rf.first_w_outside < 0;
    // Feasible at x(k) while w(0..k−1) ∈ W: through the first step whose w leaves W, or the last row.
    const std::int64_t last = log.k.back();
    rf.covered_through = !c.holds ? -1 : rf.first_w_outside >= 0 ? rf.first_w_outside : last;
    res.certificates.push_back(std::move(c));
    res.certificate_steps.push_back(s);
  } else if (!nominal) {
    res.not_checked.emplace_back(kCertX0inKH, "K_H was not given");
  } else {
    res.not_checked.emplace_back(kCertX0inKH, "the log has nominal columns: their tube is checked step by step instead");
  }
  return res;
}

}  // namespace tubecert::sim
