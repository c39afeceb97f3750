// The seven controllers of docs/method.md §4 (include/tubecert/control/controllers.h).
#include "tubecert/control/controllers.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <optional>
#include <tuple>
#include <stdexcept>
#include <utility>

#include "tubecert/control/exact_plan.h"
#include "tubecert/limits.h"
#include "tubecert/mpc/sparse_mpc.h"
#include "tubecert/sim/plant.h"

namespace tubecert::control {

const char* name(ControllerKind kind) {
  switch (kind) {
    case ControllerKind::Lqr: return "LQR";
    case ControllerKind::Mpc: return "MPC";
    case ControllerKind::Rmpc: return "RMPC";
    case ControllerKind::L1ac: return "L1AC";
    case ControllerKind::LqrL1: return "LQR-L1";
    case ControllerKind::MpcL1: return "MPC-L1";
    case ControllerKind::RmpcL1: return "RMPC-L1";
  }
  return "?";
}

std::optional<ControllerKind> parse_controller(std::string_view text) {
  std::string t;
  for (char c : text) t += c == '_' ? '-' : static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  for (ControllerKind k : kAllControllers)
    if (t == name(k)) return k;
  return std::nullopt;
}

bool has_l1_layer(ControllerKind k) {
  return k == ControllerKind::L1ac || k == ControllerKind::LqrL1 || k == ControllerKind::MpcL1 ||
         k == ControllerKind::RmpcL1;
}

design::ModelId model_of(ControllerKind k) { return has_l1_layer(k) ? design::ModelId::RmpcL1 : design::ModelId::Rmpc; }

ControllerKind tube_controller(design::ModelId m) {
  return m == design::ModelId::Rmpc ? ControllerKind::Rmpc : ControllerKind::RmpcL1;
}

bool is_tube(ControllerKind k) { return k == ControllerKind::Rmpc || k == ControllerKind::RmpcL1; }

namespace {

bool is_mpc(ControllerKind k) { return k == ControllerKind::Mpc || k == ControllerKind::MpcL1; }
bool is_lqr(ControllerKind k) { return k == ControllerKind::Lqr || k == ControllerKind::LqrL1; }
std::size_t slot(ControllerKind k) { return static_cast<std::size_t>(k); }

// Rows in double, each moved inwards by `backoff` (a distance: constraint_backoff times the
// suite's unit).
mpc::HRows backed_off(mpc::HRows r, double backoff) {
  for (Eigen::Index i = 0; i < r.A.rows(); ++i) r.b(i) -= backoff * r.A.row(i).norm();
  return r;
}

// The rows of an exact polytope in double, backed off.
mpc::HRows backed_off_rows(const Polytope& P, double backoff) { return backed_off({P.A_double(), P.b_double()}, backoff); }

// The interval [lo, hi] shrunk by `backoff` at each end, by at most a quarter of its width so
// that a non-empty interval stays non-empty (a narrow V̄ or Ū relative to the unit).
std::pair<double, double> backed_off_interval(double lo, double hi, double backoff) {
  const double b = hi > lo ? std::min(backoff, (hi - lo) / 4) : 0.0;
  return {lo + b, hi - b};
}

// The QP `qp` in units of `unit` (a power of two, so exactly): z = unit · z̃. H, C and E stay,
// g, d, f and the bounds are divided by the unit.
mpc::Qp in_unit(mpc::Qp qp, double unit) {
  qp.g /= unit;
  qp.d /= unit;
  qp.f /= unit;
  qp.lo /= unit;
  qp.hi /= unit;
  return qp;
}

// A result for the QP in units of `unit` mapped back to the QP itself (exactly): z and the
// multipliers times the unit, the objective times its square; the active set and a Farkas
// certificate are the same for both.
void from_unit(mpc::QpResult& r, double unit) {
  r.z *= unit;
  r.lambda_rows *= unit;
  r.lambda_bounds *= unit;
  r.lambda_eq *= unit;
  r.objective *= unit * unit;
}

// The sets in units of `unit` (every offset divided by it; exact for a power of two).
mpc::MpcSets sets_in_unit(mpc::MpcSets s, double unit) {
  s.state.b /= unit;
  s.v_lo /= unit;
  s.v_hi /= unit;
  s.terminal.b /= unit;
  s.box_lo /= unit;
  s.box_hi /= unit;
  s.mixed.b /= unit;
  return s;
}

mpc::TubeSet tube_in_unit(mpc::TubeSet Z, double unit) {
  if (Z.rows) Z.rows->b /= unit;
  if (Z.zonotope) {
    Z.zonotope->c /= unit;
    Z.zonotope->G /= unit;
  }
  return Z;
}

// v = K x.
class LqrOuter final : public sim::OuterController {
 public:
  explicit LqrOuter(Eigen::RowVectorXd K) : K_(std::move(K)) {}
  sim::OuterDecision decide(const Eigen::VectorXd& x) override {
    sim::OuterDecision d;
    d.v = K_.dot(x);
    return d;
  }

 private:
  Eigen::RowVectorXd K_;
};

// Nominal MPC or tube RMPC: one condensed problem, its own solver state and warm start.
class MpcOuter final : public sim::OuterController {
 public:
  // `unit_problem` is `problem` in units of `unit` (the sparse backend solves it); `unit` is
  // the suite's unit (ControllerSuite::unit()).
  MpcOuter(std::shared_ptr<const mpc::MpcProblem> problem, std::shared_ptr<const mpc::MpcProblem> unit_problem,
           double unit, const ControllerOptions& options, std::shared_ptr<const ExactTubePlanner> exact = nullptr,
           std::shared_ptr<const mpc::ZonotopeFacets> facets = nullptr)
      : problem_(std::move(problem)), unit_problem_(std::move(unit_problem)), exact_(std::move(exact)),
        unit_(unit), options_(sized(options, *problem_, unit)), solver_(options_.qp.active_set) {
    if (options_.backend == mpc::Backend::ActiveSet)
      solver_.setup(problem_->hessian(), problem_->constraint_matrix(), problem_->equality_matrix(),
                    problem_->lower_bounds(), problem_->upper_bounds());
    if (options_.backend == mpc::Backend::ActiveSet && facets)
      cuts_ = std::make_unique<mpc::TubeCutSolver>(*problem_, std::move(facets), options_.qp.active_set);
    if (options_.backend == mpc::Backend::Sparse)
      sparse_ = std::make_unique<mpc::SparseMpcSolver>(unit_problem_ ? *unit_problem_ : *problem_, options_.qp.sparse);
    g_.setZero(problem_->num_variables());
    d_.setZero(problem_->num_rows());
    f_.setZero(problem_->num_equalities());
  }

  void reset() override {
    warm_.clear();
    cut_warm_.clear();
    if (cuts_) cuts_->reset();  // the facet pool too: a run must not depend on the runs before it
  }

  sim::OuterDecision decide(const Eigen::VectorXd& x) override {
    sim::OuterDecision dec = decide_by_qp(x);
    if (dec.solved || !exact_) return dec;
    // The backed-off QP gave no plan: the exact tube QP decides (control/exact_plan.h).
    const ExactPlanOutcome o = exact_->plan(x);
    if (!o.in_K_H) {
      dec.qp_status = "infeasible";
      dec.infeasibility_verified = true;
      dec.infeasibility_exact = true;
      dec.detail = o.detail;
      return dec;
    }
    if (!o.plan) {  // x ∈ K_H, so the QP is feasible: neither solver nor plan is a verdict
      dec.qp_status = dec.qp_status == "infeasible" ? mpc::to_string(mpc::QpStatus::NumericalFailure) : dec.qp_status;
      dec.infeasibility_verified = false;
      dec.infeasibility_exact = false;
      dec.detail = o.detail;
      return dec;
    }
    const ExactPlan& p = *o.plan;
    sim::OuterDecision e;
    e.qp_status = "solved";
    e.qp_iterations = dec.qp_iterations;
    e.detail = o.detail;
    // The applied v as a double: the nearest one, moved one step towards v̄_0 when rounding left
    // v̄_0 + K (x − x̄0) (v̄_0 lies inside V̄ and the segment between them inside V).
    e.v = to_double(p.applied);
    if (from_double(e.v) != p.applied) {
      const double towards = to_double(p.v[0]);
      if ((from_double(e.v) > p.applied) == (towards < e.v)) e.v = std::nextafter(e.v, towards);
    }
    e.has_plan = true;
    e.x0_star = to_double(p.xbar0);
    e.v0_star = to_double(p.v[0]);
    e.x0_star_exact = p.xbar0;
    e.v0_star_exact = p.v[0];
    if (options_.record == sim::RecordLevel::Full)
      for (const QVector& xb : p.xbar) e.predicted.push_back(to_double(xb));
    warm_.clear();
    return e;
  }

 private:
  // The tube QP with Z's facet rows on demand (mpc/tube_cuts.h): a decision when it solves or
  // proves infeasibility, nullopt otherwise (the λ form then decides; `iterations` is what
  // this cost). The facet rows are valid inequalities of the QP's Z, so the QP over the facets
  // used is a relaxation of the λ form: a proof that it is infeasible is one for the λ form, and
  // a solution that meets every facet of Z (to the feasibility tolerance) is the λ form's
  // feasible set's optimum of J.
  std::optional<sim::OuterDecision> decide_by_cuts(const Eigen::VectorXd& x, int& iterations) {
    const mpc::QpResult& r = cuts_->solve(g_, d_, f_, options_.warm_start ? std::span<const mpc::ActiveConstraint>(cut_warm_)
                                                                          : std::span<const mpc::ActiveConstraint>());
    iterations = r.iterations;
    sim::OuterDecision dec;
    dec.qp_iterations = iterations;
    if (r.status == mpc::QpStatus::Solved) {
      dec.qp_status = "solved";
      plan_from(cuts_->full_z(), x, dec);
      cut_warm_ = r.active_set;
      return dec;
    }
    cut_warm_.clear();
    if (r.status != mpc::QpStatus::Infeasible) return std::nullopt;
    const mpc::Qp qp = cuts_->make_qp();
    const char* what = " for the QP as solved (over its rows and the facet rows of Z used, valid inequalities of Z: a "
                       "proof for the QP with Z's generators too), whose rows are backed off by constraint_backoff: not "
                       "a proof about the exact tube QP";
    dec.solved = false;
    dec.qp_status = "infeasible";
    dec.infeasibility_verified = true;
    if (r.has_farkas && options_.fast_infeasibility_proofs && mpc::farkas_proves_infeasible(qp, r.farkas)) {
      dec.detail = std::string("the solver's Farkas certificate proves it (floating point with bounded rounding)") + what;
      return dec;
    }
    mpc::Farkas none{Eigen::VectorXd::Zero(qp.num_rows()), Eigen::VectorXd::Zero(qp.num_variables()),
                     Eigen::VectorXd::Zero(qp.num_variables()), Eigen::VectorXd::Zero(qp.num_equalities())};
    const mpc::InfeasibilityVerdict verdict = mpc::verify_infeasibility(qp, r.has_farkas ? r.farkas : none);
    if (!verdict.infeasible) return std::nullopt;
    dec.detail = std::string(r.has_farkas && verdict.certificate_proves
                                 ? "the exact LP and the solver's Farkas certificate both prove it"
                                 : "the exact LP proves it") +
                 what;
    return dec;
  }

  sim::OuterDecision decide_by_qp(const Eigen::VectorXd& x) {
    sim::OuterDecision dec;
    problem_->fill(x, g_, d_, f_);
    int cut_iterations = 0;
    if (cuts_)
      if (std::optional<sim::OuterDecision> c = decide_by_cuts(x, cut_iterations)) return std::move(*c);
    mpc::QpResult res = solve(x, options_.warm_start);
    int iterations = cut_iterations + res.iterations;
    if (res.status == mpc::QpStatus::Infeasible && res.has_farkas && options_.fast_infeasibility_proofs &&
        mpc::farkas_proves_infeasible(problem_->make_qp(x), res.farkas)) {
      dec.solved = false;
      dec.qp_status = "infeasible";
      dec.qp_iterations = iterations;
      dec.infeasibility_verified = true;
      dec.detail = "the solver's Farkas certificate proves it (floating point with bounded rounding) for the QP as "
                   "solved, whose rows are backed off by constraint_backoff: not a proof about the exact tube QP";
      warm_.clear();
      return dec;
    }
    if (res.status == mpc::QpStatus::Infeasible) {
      const mpc::Qp qp = problem_->make_qp(x);
      mpc::Farkas none{Eigen::VectorXd::Zero(qp.num_rows()), Eigen::VectorXd::Zero(qp.num_variables()),
                       Eigen::VectorXd::Zero(qp.num_variables()), Eigen::VectorXd::Zero(qp.num_equalities())};
      const mpc::InfeasibilityVerdict verdict = mpc::verify_infeasibility(qp, res.has_farkas ? res.farkas : none);
      if (verdict.infeasible) {
        dec.solved = false;
        dec.qp_status = "infeasible";
        dec.qp_iterations = iterations;
        dec.infeasibility_verified = true;
        dec.detail = std::string(res.has_farkas && verdict.certificate_proves
                                     ? "the exact LP and the solver's Farkas certificate both prove it"
                                     : "the exact LP proves it") +
                     " for the QP as solved, whose rows are backed off by constraint_backoff: not a proof about the "
                     "exact tube QP";
        warm_.clear();
        return dec;
      }
      res = retry(x, std::move(res), iterations);  // the exact LP found a point: the solver was wrong
    } else if (res.status != mpc::QpStatus::Solved) {
      res = retry(x, std::move(res), iterations);
    }
    dec.qp_iterations = iterations;
    dec.qp_status = res.status == mpc::QpStatus::Solved ? "solved" : mpc::to_string(res.status);
    if (res.status != mpc::QpStatus::Solved) {
      dec.solved = false;
      dec.detail = std::string("the QP solvers gave no solution (") + res.detail + ")";
      warm_.clear();
      return dec;
    }
    plan_from(res.z, x, dec);
    warm_ = res.active_set;
    return dec;
  }

  // The plan of a solved QP (variables z at state x) into the decision: v, x̄0*, v̄0* and, with
  // full records, the predicted nominal trajectory (decode's; a summary takes the same entries
  // of z without forming it).
  void plan_from(const Eigen::VectorXd& z, const Eigen::VectorXd& x, sim::OuterDecision& dec) {
    dec.has_plan = true;
    if (options_.record != sim::RecordLevel::Full) {
      dec.v = problem_->applied_input(z, x);
      dec.x0_star = problem_->kind() == mpc::MpcKind::Tube ? Eigen::VectorXd(z.head(x.size())) : x;
      dec.v0_star = z(problem_->input_offset());
      return;
    }
    problem_->decode(z, x, sol_);
    dec.v = sol_.applied_input;
    dec.x0_star = sol_.xbar0;
    dec.v0_star = sol_.v(0);
    dec.predicted.reserve(sol_.trajectory.cols());
    for (Eigen::Index i = 0; i < sol_.trajectory.cols(); ++i) dec.predicted.push_back(sol_.trajectory.col(i));
  }

  mpc::QpResult solve(const Eigen::VectorXd& x, bool warm) {
    if (options_.backend == mpc::Backend::Ipopt) return ipopt(x);
    if (options_.backend == mpc::Backend::Sparse) {  // no warm start; in the unit problem's units
      mpc::QpResult res = unit_problem_ ? sparse_->solve(x / unit_) : sparse_->solve(x);
      if (unit_problem_) from_unit(res, unit_);
      check_plan(problem_->make_qp(x), res,
                 "the sparse interior point's solution violates the QP's constraints beyond the active-set "
                 "feasibility tolerance");
      return res;
    }
    return solver_.solve(g_, d_, f_, warm ? std::span<const mpc::ActiveConstraint>(warm_)
                                          : std::span<const mpc::ActiveConstraint>());
  }
  // The active-set step cap raised to 4 steps per constraint of the problem: with Z in
  // generator form every λ bound may be added and dropped (two_mass_drive's RMPC QP has 704
  // λ's and 92 rows, and hit the default cap of 1000 steps; Ipopt's approximate answer was then
  // taken, a plan outside the tube by 4.6e-8).
  // The feasibility tolerance is a distance in the unit (ControllerSuite::unit()): with a
  // power-of-two unit the active-set solver then takes every step it would take on the QP in
  // units of the unit (the two differ by an exact scaling of z, g, d, f and the bounds).
  static ControllerOptions sized(ControllerOptions o, const mpc::MpcProblem& p, double unit) {
    const Eigen::Index constraints = p.num_rows() + 2 * p.num_variables() + p.num_equalities();
    o.qp.active_set.max_iterations =
        static_cast<int>(std::max<Eigen::Index>(o.qp.active_set.max_iterations, 4 * constraints));
    o.qp.active_set.feasibility_tolerance *= unit;
    return o;
  }
  // Ipopt's and the sparse interior point's "solved" are to their own tolerances, looser than
  // the active-set solver's, which stops only when z meets every row to
  // ActiveSetOptions::feasibility_tolerance (the constraint backoff is sized against it). Their
  // plan is taken only when it meets the same measure (a plan a few 1e-8 outside its rows once
  // put a run outside its tube, which only the exact certificate then caught).
  // `refusal` is the (static) detail of a refused plan.
  void check_plan(const mpc::Qp& qp, mpc::QpResult& res, const char* refusal) const {
    if (res.status != mpc::QpStatus::Solved ||
        mpc::scaled_primal_violation(qp, res.z) <= options_.qp.active_set.feasibility_tolerance)
      return;
    res.status = mpc::QpStatus::NumericalFailure;
    res.detail = refusal;
  }
  mpc::QpResult ipopt(const Eigen::VectorXd& x) const {
    // Ipopt's tolerances are absolute: it solves the QP in units of the unit.
    const mpc::Qp qp = problem_->make_qp(x);
    mpc::QpResult res = mpc::solve_qp(in_unit(qp, unit_), mpc::Backend::Ipopt, options_.qp);
    from_unit(res, unit_);
    check_plan(qp, res, "Ipopt's solution violates the QP's constraints beyond the active-set feasibility tolerance");
    return res;
  }
  // After a failed (or wrongly infeasible) solve `res`: a cold active-set start, then Ipopt when
  // available and not the backend that just failed (the other backends are deterministic, so
  // repeating them gains nothing). `iterations` grows by what the retries cost.
  mpc::QpResult retry(const Eigen::VectorXd& x, mpc::QpResult res, int& iterations) {
    if (options_.backend == mpc::Backend::ActiveSet) {
      res = solve(x, false);
      iterations += res.iterations;
    }
    if (res.status != mpc::QpStatus::Solved && options_.backend != mpc::Backend::Ipopt && mpc::ipopt_qp_available()) {
      res = ipopt(x);
      iterations += res.iterations;
    }
    return res;
  }

  std::shared_ptr<const mpc::MpcProblem> problem_;
  std::shared_ptr<const mpc::MpcProblem> unit_problem_;  // Backend::Sparse with unit != 1 only
  std::shared_ptr<const ExactTubePlanner> exact_;  // tube RMPC with explicit sets: the exact fallback
  double unit_ = 1;
  ControllerOptions options_;
  mpc::ActiveSetSolver solver_;
  std::unique_ptr<mpc::SparseMpcSolver> sparse_;  // Backend::Sparse only
  std::unique_ptr<mpc::TubeCutSolver> cuts_;       // ControllerOptions::tube_facet_cuts (n = 3, Z a zonotope)
  std::vector<mpc::ActiveConstraint> cut_warm_;
  Eigen::VectorXd g_, d_, f_;
  std::vector<mpc::ActiveConstraint> warm_;
  mpc::MpcSolution sol_;
};

}  // namespace

void ControllerOptions::validate() const {
  if (!(std::isfinite(constraint_backoff) && constraint_backoff >= 0))
    throw std::invalid_argument("ControllerOptions::constraint_backoff: expected a finite number >= 0, got " +
                                std::to_string(constraint_backoff));
  problem.validate();
  qp.active_set.validate();
}

ControllerSuite::ControllerSuite(const design::Design& design, const design::ModelSets& sets,
                                 const ControllerOptions& options)
    : options_(options) {
  options_.validate();
  if (!design.has_tube_models)
    throw std::invalid_argument("ControllerSuite: needs a design with its tube models");
  // Z kept as a zonotope (n >= 3): its exact membership test (rows or LP) decides the run
  // certificates, one per model, shared by the controllers that use it.
  design::PerModel<std::shared_ptr<const ZonotopeMembership>> Z_member;
  for (const design::ModelId id : design::kModelIds) {
    const SetBundle& b = sets[id].sets;
    failures_[id] = sets[id].failure;
    if (b.explicit_sets || !sets[id].fits()) continue;
    if (!b.Z_zonotope)
      throw std::invalid_argument("ControllerSuite: the " + sets[id].model.key + " sets have neither Z's H-form nor its generators");
    const LimitStage stage("model " + sets[id].model.key + ", the membership test of Z for the run certificates");
    Z_member[id] = std::make_shared<const ZonotopeMembership>(*b.Z_zonotope);
  }
  const Problem& p = design.problem;
  const sim::Plant plant = sim::Plant::from_problem(p);
  // The unit of the QPs' tolerances (unit()): the power of four L with s/8 < L <= s/2, s the
  // largest |coordinate| of X's bounding box and of V (a power of two, so that scaling by it is
  // exact; of four, so that L = 1 for every s in [2, 8), i.e. for every shipped example). The
  // back-off is a distance of constraint_backoff units; the feasibility tolerance too
  // (MpcOuter::sized).
  {
    const auto [qlo, qhi] = sets.rmpc.model.X.bounding_box();
    const Eigen::VectorXd xlo = to_double(qlo), xhi = to_double(qhi);
    double size = std::max(std::abs(to_double(p.V.lo)), std::abs(to_double(p.V.hi)));
    for (Eigen::Index j = 0; j < xlo.size(); ++j) size = std::max({size, std::abs(xlo(j)), std::abs(xhi(j))});
    int e = 0;
    std::frexp(size / 2, &e);  // size/2 = f · 2^e with f in [1/2, 1): 2^(e−1) <= size/2 < 2^e
    const int k = e - 1;       // floor(log2(size/2)), rounded down to an even number
    unit_ = std::ldexp(1.0, 2 * static_cast<int>(std::floor(k / 2.0)));
    if (!(std::isfinite(unit_) && unit_ > 0)) unit_ = 1;
  }
  const double beta = options_.constraint_backoff;  // relative: the zonotope's shrink factor 1 − β
  const double bo = beta * unit_;                    // a distance: the rows' and intervals' back-off
  for (ControllerKind k : kAllControllers) {
    const design::TubeSets& ts = sets[model_of(k)];
    const design::TubeModel& m = ts.model;
    // A model whose tube does not fit (a stand-in of compute_tube_sets_all) has no tube
    // controller, and no nominal MPC when it has no nominal terminal set either.
    available_[slot(k)] = (!is_tube(k) || ts.fits()) && (!is_mpc(k) || ts.nominal_terminal_set);
    const bool with_tube = is_tube(k) && available_[slot(k)];
    std::optional<sim::ClosedLoopSpec::InputError> input_error;
    if (is_tube(k) && has_l1_layer(k) && m.plant_input && m.plant_input->E) {
      auto [elo, ehi] = m.plant_input->E->bounding_box();
      input_error = sim::ClosedLoopSpec::InputError{Interval{elo(0), ehi(0)}, design.k_g};
    }
    // Every member named (designated initialisers), so that a member added to ClosedLoopSpec
    // without a default is a warning here rather than a silently default one.
    sim::ClosedLoopSpec s{
        .plant = plant,
        .k_m = to_double(p.k_m),
        .l1 = has_l1_layer(k) ? std::optional<adaptive::L1Design>(design.loop.design) : std::nullopt,
        .X = m.X,
        .U = p.U,
        .V = p.V,
        .Q = to_double(p.Q),
        .R = to_double(p.R),
        .N = p.N,
        .A = m.A,
        .B = m.B,
        .W = with_tube ? std::optional<Polytope>(m.W) : std::nullopt,
        .tube = with_tube ? std::optional<sim::TubeSpec>(
                                sim::TubeSpec{ts.sets.Z, ts.sets.X_bar, Z_member[model_of(k)]})
                          : std::nullopt,
        .input_error = input_error,
        .record = options_.record,
        .exact_margins = options_.exact_margins,
        .filters = nullptr,
    };
    s.filters = sim::prepare_filters(s);
    specs_.push_back(std::move(s));  // kAllControllers is in enum order
    gains_[slot(k)] = m.K_double;
    if (!available_[slot(k)]) continue;

    if (is_mpc(k) || is_tube(k)) {
      mpc::PredictionModel pm{m.A_double, m.B_double, to_double(p.Q), to_double(p.R), m.P_f, m.H};
      mpc::MpcSets ms;
      if (is_tube(k)) {
        auto [lo, hi] = ts.sets.U_bar.bounding_box();
        ms.state = backed_off_rows(ts.sets.X_bar, bo);
        std::tie(ms.v_lo, ms.v_hi) = backed_off_interval(to_double(lo(0)), to_double(hi(0)), bo);
        ms.terminal = backed_off_rows(ts.sets.Xf_bar, bo);
        if (!ts.sets.plant_rows.empty()) {
          // The plant input in the tube: rows over (x̄_i, v_i), backed off like the others.
          const MixedRows& pr = ts.sets.plant_rows;
          QMatrix M(pr.rows(), pr.Px.cols() + 1);
          M << pr.Px, pr.Pu;
          ms.mixed = backed_off({to_double(M), to_double(pr.p)}, bo);
        }
        // A box around X̄, twice as wide and never active, so that every variable is bounded.
        auto [xlo, xhi] = ts.sets.X_bar.bounding_box();
        const Eigen::VectorXd lo_d = to_double(xlo), hi_d = to_double(xhi);
        const Eigen::VectorXd pad = (hi_d - lo_d).cwiseAbs() + Eigen::VectorXd::Constant(lo_d.size(), unit_);
        ms.box_lo = lo_d - pad;
        ms.box_hi = hi_d + pad;
        // Z's H-form with every row backed off, or (Z kept as a zonotope) its generators
        // scaled by 1 − β (unit-free): an inner zonotope, c + (1 − β) G λ, whose distance to Z's
        // boundary absorbs the rounding of the QP's solution.
        const mpc::TubeSet Z =
            ts.sets.explicit_sets
                ? mpc::TubeSet::from_rows(backed_off_rows(ts.sets.Z, bo))
                : mpc::TubeSet::from_zonotope(mpc::Zonotope{to_double(ts.sets.Z_zonotope->centre()),
                                                            (1 - beta) * to_double(ts.sets.Z_zonotope->generators())});
        problems_[slot(k)] = std::make_shared<const mpc::MpcProblem>(
            mpc::MpcProblem::tube(pm, ms, Z, m.K_double, options_.problem));
        if (options_.tube_facet_cuts && options_.backend == mpc::Backend::ActiveSet &&
            problems_[slot(k)]->tube_form() == mpc::TubeForm::Zonotope && problems_[slot(k)]->state_dim() >= 3 &&
            problems_[slot(k)]->state_dim() <= 4)
          facets_[slot(k)] = mpc::ZonotopeFacets::of(problems_[slot(k)]->tube_zonotope().G);
        if (options_.backend == mpc::Backend::Sparse && unit_ != 1)
          unit_problems_[slot(k)] = std::make_shared<const mpc::MpcProblem>(mpc::MpcProblem::tube(
              pm, sets_in_unit(ms, unit_), tube_in_unit(Z, unit_), m.K_double, options_.problem));
        // "x ∉ K_H, so the tube QP is infeasible" rests on the sets being what they claim: the
        // planner is used only when every set certificate was evaluated and holds.
        // With Z a zonotope the fallback is taken where the sets are exact (X̄, V̄, Ū not rounded):
        // there K_H reaches X's faces and the backed-off QP refuses its boundary. Rounded sets
        // lie strictly inside, where no refusal was seen (three_state, six_state), and deciding
        // every refused point outside K_H exactly costs (six_state at grid step 2: sweep stage
        // 18.1 s with it, 11.8 s without). There a refusal stays "proven for the QP as solved".
        const bool planner_form = ts.sets.explicit_sets || (ts.sets.Z_zonotope && ts.sets.tightening_round_bits == 0);
        if (planner_form && options_.exact_fallback && !ts.sets.certificates.empty() &&
            ts.sets.all_certificates_hold() && ts.sets.K_bar.size() >= 2)
          planners_[slot(k)] = std::make_shared<const ExactTubePlanner>(ts.sets, m.A, m.B, m.K, m.plant_input);
      } else {
        ms.state = backed_off_rows(m.X, bo);
        std::tie(ms.v_lo, ms.v_hi) = backed_off_interval(to_double(p.V.lo), to_double(p.V.hi), bo);
        ms.terminal = backed_off_rows(ts.sets.Xf_nominal, bo);
        problems_[slot(k)] = std::make_shared<const mpc::MpcProblem>(mpc::MpcProblem::nominal(pm, ms, options_.problem));
        if (options_.backend == mpc::Backend::Sparse && unit_ != 1)
          unit_problems_[slot(k)] = std::make_shared<const mpc::MpcProblem>(
              mpc::MpcProblem::nominal(pm, sets_in_unit(ms, unit_), options_.problem));
      }
    }
  }
}

const sim::ClosedLoopSpec& ControllerSuite::spec(ControllerKind kind) const { return specs_[slot(kind)]; }

const mpc::MpcProblem* ControllerSuite::problem(ControllerKind kind) const { return problems_[slot(kind)].get(); }

void ControllerSuite::require_available(ControllerKind kind) const {
  if (!available(kind))
    throw std::invalid_argument(std::string("ControllerSuite: ") + name(kind) + " is not available: " +
                                unavailable_reason(kind));
}

std::unique_ptr<sim::OuterController> ControllerSuite::make_outer(ControllerKind kind) const {
  require_available(kind);
  if (is_lqr(kind)) return std::make_unique<LqrOuter>(gains_[slot(kind)].row(0));
  if (problems_[slot(kind)])
    return std::make_unique<MpcOuter>(problems_[slot(kind)], unit_problems_[slot(kind)], unit_, options_,
                                      planners_[slot(kind)], facets_[slot(kind)]);
  return nullptr;
}

std::string ControllerSuite::unavailable_reason(ControllerKind kind) const {
  if (available(kind)) return "";
  return is_tube(kind) ? failures_[model_of(kind)] : "no nominal terminal set: {x ∈ X : K x ∈ V} contains no invariant point";
}

std::vector<ControllerKind> ControllerSuite::available_of(const std::vector<ControllerKind>& kinds) const {
  std::vector<ControllerKind> out;
  for (ControllerKind k : kinds)
    if (available(k)) out.push_back(k);
  return out;
}

sim::ClosedLoopRun ControllerSuite::run(ControllerKind kind, const Eigen::VectorXd& x0) const {
  std::unique_ptr<sim::OuterController> outer = make_outer(kind);
  return sim::run_closed_loop(specs_[slot(kind)], outer.get(), x0);
}

}  // namespace tubecert::control
