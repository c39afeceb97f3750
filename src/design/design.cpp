// The design stage: Problem → Design (include/tubecert/design/design.h).
#include "tubecert/design/design.h"

#include <fmt/core.h>

#include <stdexcept>
#include <utility>

#include "tubecert/adaptive/l1_controller.h"
#include "tubecert/geometry/exact_poly.h"
#include "tubecert/geometry/polytope_text.h"
#include "tubecert/lti/riccati.h"

namespace tubecert::design {

Polytope to_polytope(const HalfspaceSet& set) { return Polytope::from_halfspaces(set.A, set.b); }

Polytope to_polytope(const Interval& interval) {
  QVector lo(1), hi(1);
  lo(0) = interval.lo;
  hi(0) = interval.hi;
  return Polytope::box(lo, hi);
}

SetModel TubeModel::set_model() const {
  SetModel m;
  m.A = A;
  m.B = B;
  m.K = K;
  m.W = W;
  m.X = X;
  m.U = V;
  m.H = H;
  m.epsilon = epsilon;
  return m;
}

namespace {

// The (M20) precondition on W (mrpi_disturbance_defect), as bad input naming the file's key.
void check_disturbance_set(const Problem& p, const Polytope& W, const std::string& key, const std::string& source) {
  const std::string defect = mrpi_disturbance_defect(W);
  if (!defect.empty())
    throw InputError(p.source_file, key, "a disturbance set with the origin in its interior ((M20) divides by its offsets)",
                     source + " gives " + box_text(W) + ": " + defect + "; give " + key +
                         " explicitly as a full-dimensional set around 0");
}

TubeModel make_model(const Problem& p, std::string key, const QVector& B, const Polytope& W, std::string W_source,
                     std::string W_key) {
  TubeModel m;
  m.key = std::move(key);
  m.title = m.key == "rmpc" ? "RMPC model (A_m, b, W)" : "RMPC-l1 model (A_m, b_l1, W_l1)";
  m.A = p.A_m();
  m.B = QMatrix(B);
  m.A_double = to_double(m.A);
  m.B_double = to_double(m.B);
  Eigen::MatrixXd R(1, 1);
  R(0, 0) = to_double(p.R);
  const lti::LqrResult lqr = lti::dlqr(m.A_double, m.B_double, to_double(p.Q), R);
  m.K_double = lqr.K;
  m.K = from_double(Eigen::MatrixXd(lqr.K));  // the double gain, taken exactly
  m.P_f = lqr.P;
  m.closed_loop_radius = lqr.closed_loop_radius;
  m.W = W.remove_redundancy();
  m.W_source = std::move(W_source);
  m.W_key = std::move(W_key);
  m.X = to_polytope(p.X);
  m.V = to_polytope(p.V);
  m.H = p.H;
  m.epsilon = p.mrpi_epsilon;
  check_disturbance_set(p, m.W, m.W_key, m.W_source);
  if (!is_schur_stable(QMatrix(m.A + m.B * m.K)))
    throw std::runtime_error("the LQR gain for " + m.key + ", taken exactly, does not make A_m + B K Schur stable");
  return m;
}

}  // namespace

Design make_design(const Problem& problem, const DesignOptions& options) {
  Design d;
  d.problem = problem;
  const Problem& p = d.problem;
  d.loop = eval::DisturbanceSetup::from_problem(p);
  d.k_g = adaptive::exact_k_g(p);
  d.b_l1 = adaptive::exact_b_l1(p);
  if (!options.tube_models) return d;

  // W: given, or (M21a).
  Polytope W;
  std::string W_source;
  if (p.W_given) {
    W = to_polytope(*p.W_given);
    W_source = "given in the problem file (disturbance.W)";
  } else {
    const eval::WBox wb = eval::compute_W(p);
    W = Polytope::box(wb.lo, wb.hi);
    W_source = "(M21a): bounding box of b(theta^T x + xi) over the vertices of Theta, X, Xi (exact)";
  }
  // W_ℓ1: given, or the experiment (M21b).
  Polytope W_l1;
  std::string W_l1_source;
  if (p.W_l1_given) {
    W_l1 = to_polytope(*p.W_l1_given);
    W_l1_source = "given in the problem file (disturbance.W_l1)";
  } else {
    const eval::ExperimentResult& ex = d.W_l1_experiment.emplace(eval::run_experiment(d.loop, options.experiment));
    const Rational w = from_double(ex.inf);
    W_l1 = Polytope::box(QVector::Constant(p.n(), Rational(-w)), QVector::Constant(p.n(), w));
    W_l1_source = fmt::format(
        "(M21b) experiment: {} simulated runs of {} steps (vertices of X and of Theta x Xi, r = +/-{:g}); "
        "max ||w(k)||_inf = {:.17g} taken exactly; an experiment, not a guarantee (see tubecert disturbance)",
        ex.runs, ex.steps, ex.r_max, ex.inf);
  }
  d.rmpc = make_model(p, "rmpc", p.b, W, W_source, "disturbance.W");
  d.rmpc_l1 = make_model(p, "rmpc_l1", d.b_l1, W_l1, W_l1_source, "disturbance.W_l1");
  d.has_tube_models = true;
  return d;
}

}  // namespace tubecert::design
