// The design stage: Problem → Design (include/tubecert/design/design.h).
#include "tubecert/design/design.h"

#include <fmt/core.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <utility>

#include "tubecert/adaptive/l1_controller.h"
#include "tubecert/exact/charpoly.h"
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
  m.plant_input = plant_input;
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

// x rounded to `bits` significant bits (to nearest; 0 or non-finite x unchanged; bits = 0 keeps x).
double round_significant_bits(double x, int bits) {
  if (bits <= 0 || x == 0 || !std::isfinite(x)) return x;
  int e = 0;
  std::frexp(x, &e);  // |x| in [2^(e−1), 2^e)
  return std::ldexp(std::nearbyint(std::ldexp(x, bits - e)), e - bits);
}

TubeModel make_model(const Problem& p, std::string key, const QVector& B, const Polytope& W, std::string W_source,
                     std::string W_key, int gain_bits) {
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
  for (Eigen::Index j = 0; j < m.K_double.size(); ++j)
    m.K_double.data()[j] = round_significant_bits(m.K_double.data()[j], gain_bits);
  m.gain_significant_bits = gain_bits;
  m.K = from_double(Eigen::MatrixXd(m.K_double));  // the (rounded) double gain, taken exactly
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

// A computed box [lo, hi] that cannot serve (M20) (flat, or 0 not interior) widened to the
// smallest outer box that can (DesignOptions::flat_box_margin). Returns η (0: unchanged) and
// the box; `what` names the set for W_source.
Rational widen_flat_box(QVector& lo, QVector& hi, const Rational& margin) {
  bool interior = true;
  Rational scale = 0;
  for (Eigen::Index i = 0; i < lo.size(); ++i) {
    interior = interior && lo(i) < 0 && hi(i) > 0;
    const Rational a = abs(lo(i)), b = abs(hi(i));
    if (a > scale) scale = a;
    if (b > scale) scale = b;
  }
  if (interior) return Rational(0);
  const Rational eta = scale > 0 ? margin * scale : margin;
  for (Eigen::Index i = 0; i < lo.size(); ++i) {
    if (lo(i) > -eta) lo(i) = -eta;
    if (hi(i) < eta) hi(i) = eta;
  }
  return eta;
}

std::string widened_text(const Rational& eta, const QVector& lo, const QVector& hi) {
  return fmt::format("; widened to the outer box {} so that (M20) applies (the box was flat or did not hold the origin "
                     "in its interior; eta = {} = flat_box_margin x its largest halfwidth)",
                     box_text(Polytope::box(lo, hi)), to_decimal_string(eta, 6));
}

// The plant input of both tube models (TubeModel::plant_input), DesignOptions::plant_input_in_tube.
void set_plant_inputs(const Problem& p, Design& d, bool on) {
  const Polytope U = to_polytope(p.U);
  const QMatrix Px = QMatrix(-p.k_m.transpose());
  for (TubeModel* m : {&d.rmpc, &d.rmpc_l1}) {
    m->U = U;
    m->plant_input.reset();
  }
  const bool km_zero = p.k_m.isZero();
  const bool V_in_U = p.U.lo <= p.V.lo && p.V.hi <= p.U.hi;
  if (!on) {
    const std::string off = "not in the tube (plant_input_in_tube off): the tube covers the outer signal v in V only; "
                            "the run certificate u(k) in U is checked at every step";
    d.rmpc.plant_input_note = km_zero && V_in_U ? "u = v in V, inside U (k_m = 0)" : off;
    d.rmpc_l1.plant_input_note = off;
    return;
  }
  if (km_zero && V_in_U) {
    d.rmpc.plant_input_note = "u = v in V, inside U (k_m = 0): the tube's V-tightening covers the plant input";
  } else {
    PlantInputModel pi;
    pi.Px = Px;
    pi.Pv = QMatrix::Constant(1, 1, Rational(1));
    pi.U = U;
    pi.gain_text = km_zero ? "K" : "K − k_mᵀ";
    d.rmpc.plant_input = pi;
    d.rmpc.plant_input_note = "in the tube: −k_m^T x̄ + v̄ ∈ U ⊖ (K − k_m^T) Z";
  }
  PlantInputModel pl;
  pl.Px = Px;
  pl.Pv = QMatrix::Constant(1, 1, d.k_g);
  pl.U = U;
  pl.gain_text = km_zero ? "k_g K" : "k_g K − k_mᵀ";
  pl.error_text = "E_u";
  if (d.rmpc_l1.E_u && !d.rmpc_l1.E_u->is_empty() &&
      !(d.rmpc_l1.E_u->support(QVector::Constant(1, Rational(1))) == 0 &&
        d.rmpc_l1.E_u->support(QVector::Constant(1, Rational(-1))) == 0))
    pl.E = d.rmpc_l1.E_u;
  d.rmpc_l1.plant_input = pl;
  d.rmpc_l1.plant_input_note = "in the tube: −k_m^T x̄ + k_g v̄ ∈ U ⊖ ((k_g K − k_m^T) Z ⊕ E_u)";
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
  Rational W_margin = 0, W_l1_margin = 0;
  if (p.W_given) {
    W = to_polytope(*p.W_given);
    W_source = "given in the problem file (disturbance.W)";
  } else {
    const eval::WBox wb = eval::compute_W(p);
    QVector lo = wb.lo, hi = wb.hi;
    W_source = "(M21a): bounding box of b(theta^T x + xi) over the vertices of Theta, X, Xi (exact)";
    W_margin = widen_flat_box(lo, hi, options.flat_box_margin);
    if (W_margin > 0) W_source += ", " + box_text(Polytope::box(wb.lo, wb.hi)) + widened_text(W_margin, lo, hi);
    W = Polytope::box(lo, hi);
  }
  // W_ℓ1 and E_u: given, or the experiment (M21b), which records both.
  if (!p.W_l1_given || !p.E_u_given) d.W_l1_experiment.emplace(eval::run_experiment(d.loop, options.experiment));
  Polytope W_l1;
  std::string W_l1_source;
  if (p.W_l1_given) {
    W_l1 = to_polytope(*p.W_l1_given);
    W_l1_source = "given in the problem file (disturbance.W_l1)";
  } else {
    const eval::ExperimentResult& ex = *d.W_l1_experiment;
    const Rational w = from_double(ex.inf);
    QVector lo = QVector::Constant(p.n(), Rational(-w)), hi = QVector::Constant(p.n(), w);
    W_l1_source = fmt::format(
        "(M21b) experiment: {} simulated runs of {} steps (vertices of X and of Theta x Xi, r = +/-{:g}); "
        "max ||w(k)||_inf = {:.17g} taken exactly; an experiment, not a guarantee (see tubecert disturbance)",
        ex.runs, ex.steps, ex.r_max, ex.inf);
    if (p.r_max > p.V.max_abs())
      W_l1_source += fmt::format("; r_max = {} exceeds the bound {} of V: the experiment steps outside V, where the "
                                 "outer signal r = v never goes",
                                 to_decimal_string(p.r_max, 6), to_decimal_string(p.V.max_abs(), 6));
    W_l1_margin = widen_flat_box(lo, hi, options.flat_box_margin);
    if (W_l1_margin > 0) W_l1_source += widened_text(W_l1_margin, lo, hi);
    W_l1 = Polytope::box(lo, hi);
  }
  if (options.gain_significant_bits < 0 || options.gain_significant_bits > 53)
    throw std::invalid_argument("DesignOptions::gain_significant_bits must be in [0, 53], got " +
                                std::to_string(options.gain_significant_bits));
  d.rmpc = make_model(p, "rmpc", p.b, W, W_source, "disturbance.W", options.gain_significant_bits);
  d.rmpc.W_margin = W_margin;
  d.rmpc_l1 = make_model(p, "rmpc_l1", d.b_l1, W_l1, W_l1_source, "disturbance.W_l1", options.gain_significant_bits);
  d.rmpc_l1.W_margin = W_l1_margin;

  // E_u: given, or the experiment's symmetric box [−max |e_u(k)|, max |e_u(k)|].
  if (p.E_u_given) {
    d.rmpc_l1.E_u = to_polytope(*p.E_u_given);
    d.rmpc_l1.E_u_source = "given in the problem file (disturbance.E_u)";
  } else {
    const eval::ExperimentResult& ex = *d.W_l1_experiment;
    const Rational e = from_double(ex.e_u.max_abs());
    QVector lo = QVector::Constant(1, Rational(-e)), hi = QVector::Constant(1, e);
    d.rmpc_l1.E_u = Polytope::box(lo, hi);
    d.rmpc_l1.E_u_source = fmt::format(
        "(M21b) experiment, the same runs as W_l1: max |u_a(k) - k_g r(k)| = {:.17g} taken exactly; an experiment, "
        "not a guarantee (see tubecert disturbance)",
        ex.e_u.max_abs());
  }
  set_plant_inputs(p, d, options.plant_input_in_tube);
  d.has_tube_models = true;
  return d;
}

}  // namespace tubecert::design
