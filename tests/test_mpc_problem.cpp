// The condensed MPC / RMPC problems of docs/method.md §3 (tubecert/mpc/mpc_problem.h): the condensed
// maps against step-by-step simulation, every QP row against the set rows on the simulated
// trajectory, LQR = unconstrained MPC with the Riccati terminal cost, RMPC with a tiny Z =
// nominal MPC, rows vs zonotope form of the same Z, size checks, and the reference QP solved
// at many states by the active-set solver (KKT residuals, Ipopt agreement).
#include <boost/test/unit_test.hpp>

#include <Eigen/Dense>
#include <chrono>
#include <cmath>
#include <functional>
#include <limits>
#include <optional>
#include <ostream>
#include <random>
#include <string>

#include "mpc_test_util.h"
#include "tubecert/lti/riccati.h"
#include "tubecert/mpc/active_set_solver.h"
#include "tubecert/mpc/ipopt_qp.h"
#include "tubecert/mpc/mpc_problem.h"
#include "tubecert/mpc/qp.h"

using tubecert_test::append_row;
using tubecert_test::box;
using tubecert_test::rel_diff;

// Allocation counter for the no-allocation test of the per-step calls: on glibc the program's
// own malloc/calloc/realloc take precedence over the C library's for every caller (Eigen and
// operator new included); these forward to glibc's allocator and count the calls.
// Not under AddressSanitizer: its start-up calls malloc before its shadow memory exists (the
// instrumented counter then faults before main), and its operator new does not go through
// malloc, so the count would not mean anything there (docs/reliability.md "Sanitizers").
#if defined(__SANITIZE_ADDRESS__)
#define TUBECERT_TEST_UNDER_ASAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define TUBECERT_TEST_UNDER_ASAN 1
#endif
#endif
#if defined(__GLIBC__) && !defined(TUBECERT_TEST_UNDER_ASAN)
#include <atomic>
#include <cstddef>
extern "C" void* __libc_malloc(std::size_t);
extern "C" void* __libc_calloc(std::size_t, std::size_t);
extern "C" void* __libc_realloc(void*, std::size_t);

namespace {
std::atomic<long> g_allocations{0};
}
extern "C" void* malloc(std::size_t n) noexcept {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  return __libc_malloc(n);
}
extern "C" void* calloc(std::size_t k, std::size_t n) noexcept {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  return __libc_calloc(k, n);
}
extern "C" void* realloc(void* p, std::size_t n) noexcept {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  return __libc_realloc(p, n);
}
#define TUBECERT_TEST_COUNTS_ALLOCATIONS 1
#endif

using namespace tubecert::mpc;

// Boost.Test prints the operands of a failed comparison.
namespace tubecert::mpc {
std::ostream& operator<<(std::ostream& os, TubeForm f) { return os << to_string(f); }
std::ostream& operator<<(std::ostream& os, QpStatus s) { return os << to_string(s); }
std::ostream& operator<<(std::ostream& os, MpcKind k) { return os << to_string(k); }
}  // namespace tubecert::mpc
using Eigen::MatrixXd;
using Eigen::VectorXd;

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();




// The reference example (docs/reference-example.md): A, b, Q, R, H = 9, LQR gain and P_f by lti::dlqr.
struct Reference {
  PredictionModel model;
  MatrixXd K;
  MpcSets sets;  // X = {|x1| <= 5, |x2| <= 2}, |v| <= 5, a terminal box |x_i| <= 1
  Reference() {
    model.A.resize(2, 2);
    model.A << 1, 0.5, -0.5, -0.2;
    model.B.resize(2, 1);
    model.B << 0.5, 0.5;
    model.Q = MatrixXd::Zero(2, 2);
    model.Q(0, 0) = 1;
    model.Q(1, 1) = 0.1;
    model.R = 0.055;
    model.horizon = 9;
    const auto lqr = tubecert::lti::dlqr(model.A, model.B, model.Q, MatrixXd::Constant(1, 1, model.R));
    model.P_f = lqr.P;
    K = lqr.K;
    sets.state = box(Eigen::Vector2d(5, 2));
    sets.v_lo = -5;
    sets.v_hi = 5;
    sets.terminal = box(Eigen::Vector2d(1, 1));
  }
};

// x̄_{i+1} = A x̄_i + B v_i, column i = x̄_i.
MatrixXd simulate(const PredictionModel& m, const VectorXd& x0, const VectorXd& v) {
  MatrixXd X(x0.size(), v.size() + 1);
  X.col(0) = x0;
  for (Eigen::Index i = 0; i < v.size(); ++i) X.col(i + 1) = m.A * X.col(i) + m.B.col(0) * v(i);
  return X;
}

double direct_cost(const PredictionModel& m, const MatrixXd& X, const VectorXd& v) {
  double J = 0;
  for (Eigen::Index i = 0; i < v.size(); ++i) J += X.col(i).dot(m.Q * X.col(i)) + m.R * v(i) * v(i);
  const Eigen::Index H = v.size();
  return J + X.col(H).dot(m.P_f * X.col(H));
}

VectorXd random_vector(std::mt19937& gen, Eigen::Index n, double scale) {
  std::normal_distribution<double> N(0.0, scale);
  VectorXd v(n);
  for (Eigen::Index i = 0; i < n; ++i) v(i) = N(gen);
  return v;
}

VectorXd random_state_in_X(std::mt19937& gen) {
  std::uniform_real_distribution<double> u1(-5, 5), u2(-2, 2);
  return Eigen::Vector2d(u1(gen), u2(gen));
}

// A tube setting for the reference example: box Z with centre (0.05, -0.03) (off the origin,
// so that the sign of the centre is tested) and half-widths (0.3, 0.2), X̄ roughly X ⊖ Z,
// V̄ = [-4.5, 4.5] (an assumed K Z bound; these tests need consistent sizes, not the exact set).
struct TubeSetting {
  VectorXd centre = Eigen::Vector2d(0.05, -0.03);
  VectorXd half = Eigen::Vector2d(0.3, 0.2);
  MpcSets sets;
  TubeSetting() {
    sets.state = box(Eigen::Vector2d(4.7, 1.8));
    sets.v_lo = -4.5;
    sets.v_hi = 4.5;
    sets.terminal = box(Eigen::Vector2d(0.8, 0.8));
  }
  // The same box as rows {e : ±(e − centre) <= half} and as the zonotope centre + diag(half) λ.
  TubeSet rows() const {
    HRows Z = box(half);
    Z.b.head(2) += centre;
    Z.b.tail(2) -= centre;
    return TubeSet::from_rows(Z);
  }
  TubeSet zonotope() const { return TubeSet::from_zonotope(Zonotope{centre, half.asDiagonal().toDenseMatrix()}); }
};

// Value of set row r of S at point x: a_rᵀ x − b_r.
double set_row_value(const HRows& S, int r, const VectorXd& x) { return S.A.row(r).dot(x) - S.b(r); }

bool message_contains(const std::invalid_argument& e, const std::string& what) {
  const std::string m = e.what();
  if (m.find(what) == std::string::npos) {
    BOOST_TEST_MESSAGE("message '" << m << "' does not name '" << what << "'");
    return false;
  }
  return true;
}

}  // namespace

BOOST_AUTO_TEST_SUITE(mpc_problem)

BOOST_AUTO_TEST_CASE(condensing_matches_simulation_and_direct_cost) {
  const Reference ref;
  const TubeSetting ts;
  std::mt19937 gen(20240611);
  std::vector<std::pair<std::string, MpcProblem>> problems;
  problems.emplace_back("nominal", MpcProblem::nominal(ref.model, ref.sets));
  MpcProblemOptions rows_opt, zono_opt;
  rows_opt.tube_form = TubeForm::Rows;
  zono_opt.tube_form = TubeForm::Zonotope;
  TubeSet both = ts.rows();
  both.zonotope = ts.zonotope().zonotope;
  problems.emplace_back("tube-rows", MpcProblem::tube(ref.model, ts.sets, both, ref.K, rows_opt));
  problems.emplace_back("tube-zonotope", MpcProblem::tube(ref.model, ts.sets, both, ref.K, zono_opt));
  BOOST_TEST(problems[1].second.tube_form() == TubeForm::Rows);
  BOOST_TEST(problems[2].second.tube_form() == TubeForm::Zonotope);
  BOOST_TEST(problems[2].second.num_lambda() == 2);
  BOOST_TEST(problems[2].second.regularisation() > 0);
  BOOST_TEST(problems[1].second.regularisation() == 0);

  for (const auto& [name, p] : problems) {
    BOOST_TEST_CONTEXT(name) {
      Qp qp = p.make_qp();
      for (int trial = 0; trial < 200; ++trial) {
        const VectorXd x = random_state_in_X(gen);
        const VectorXd z = random_vector(gen, p.num_variables(), 2.0);
        p.fill(x, qp);
        const VectorXd xbar0 = p.kind() == MpcKind::Tube ? VectorXd(z.head(2)) : x;
        const VectorXd v = z.segment(p.input_offset(), p.horizon());
        const MatrixXd X = simulate(ref.model, xbar0, v);
        BOOST_TEST(rel_diff(p.trajectory(z, x), X) <= 1e-12);
        const double J = direct_cost(ref.model, X, v);
        double qp_obj = 0.5 * z.dot(qp.H * z) + qp.g.dot(z) + p.objective_constant(x);
        if (p.num_lambda() > 0) qp_obj -= 0.5 * p.regularisation() * z.tail(p.num_lambda()).squaredNorm();
        BOOST_TEST(std::abs(qp_obj - J) <= 1e-12 * std::max(1.0, J));
        BOOST_TEST(std::abs(p.cost(z, x) - J) <= 1e-12 * std::max(1.0, J));

        const MpcSolution s = p.decode(z, x);
        BOOST_TEST(rel_diff(s.xbar0, xbar0) == 0);
        BOOST_TEST(rel_diff(s.v, v) == 0);
        BOOST_TEST(rel_diff(s.trajectory, X) <= 1e-12);
        const double u = p.kind() == MpcKind::Tube ? v(0) + ref.K.row(0).dot(x - xbar0) : v(0);
        BOOST_TEST(std::abs(s.applied_input - u) <= 1e-13 * std::max(1.0, std::abs(u)));
        BOOST_TEST(s.applied_input == p.applied_input(z, x));
      }
    }
  }
}

BOOST_AUTO_TEST_CASE(every_row_is_a_set_row_on_the_trajectory) {
  const Reference ref;
  TubeSetting ts;
  std::mt19937 gen(7);
  // A slanted row, a zero row that always holds (removed) and a zero row that never holds
  // (kept: it makes every QP infeasible, which is the right answer for an empty set).
  MpcSets nom_sets = ref.sets;
  nom_sets.state = append_row(append_row(nom_sets.state, Eigen::RowVector2d(1, 1), 6), Eigen::RowVector2d(0, 0), 1);
  nom_sets.terminal = append_row(nom_sets.terminal, Eigen::RowVector2d(0, 0), -1);
  ts.sets.state = append_row(ts.sets.state, Eigen::RowVector2d(0, 0), 0.5);
  ts.sets.terminal = append_row(ts.sets.terminal, Eigen::RowVector2d(2, -1), 1.5);

  MpcProblemOptions zono_opt;
  zono_opt.tube_form = TubeForm::Zonotope;
  struct Case {
    std::string name;
    MpcProblem p;
    const MpcSets* sets;
    std::optional<HRows> Zrows;
    std::optional<Zonotope> Zzono;
  };
  std::vector<Case> cases;
  cases.push_back({"nominal", MpcProblem::nominal(ref.model, nom_sets), &nom_sets, std::nullopt, std::nullopt});
  cases.push_back({"tube-rows", MpcProblem::tube(ref.model, ts.sets, ts.rows(), ref.K), &ts.sets, ts.rows().rows,
                   std::nullopt});
  cases.push_back({"tube-zonotope", MpcProblem::tube(ref.model, ts.sets, ts.zonotope(), ref.K, zono_opt), &ts.sets,
                   std::nullopt, ts.zonotope().zonotope});
  const int H = ref.model.horizon;

  for (const Case& c : cases) {
    BOOST_TEST_CONTEXT(c.name) {
      const MpcProblem& p = c.p;
      const bool tube = p.kind() == MpcKind::Tube;
      // Expected count: stages 1..H (nominal) or 0..H (tube) of S_x, S_f once, Z's rows; minus
      // the identically satisfied zero rows (one per stage of S_x).
      const Eigen::Index stages = tube ? H + 1 : H;
      const Eigen::Index zrows = c.Zrows ? c.Zrows->A.rows() : 0;
      BOOST_TEST(p.removed_rows() == stages);
      BOOST_TEST(p.num_rows() == stages * (c.sets->state.A.rows() - 1) + c.sets->terminal.A.rows() + zrows);
      BOOST_TEST(static_cast<Eigen::Index>(p.row_origins().size()) == p.num_rows());
      BOOST_TEST(p.num_equalities() == (c.Zzono ? 2 : 0));

      Qp qp = p.make_qp();
      for (int trial = 0; trial < 100; ++trial) {
        const VectorXd x = random_vector(gen, 2, 3.0);
        const VectorXd z = random_vector(gen, p.num_variables(), 2.0);
        p.fill(x, qp);
        const VectorXd xbar0 = tube ? VectorXd(z.head(2)) : x;
        const MatrixXd X = simulate(ref.model, xbar0, z.segment(p.input_offset(), H));
        const VectorXd slack = qp.C * z - qp.d;
        for (Eigen::Index r = 0; r < p.num_rows(); ++r) {
          const RowOrigin o = p.row_origins()[r];
          double direct = 0;
          switch (o.kind) {
            case RowOrigin::Kind::State:
              BOOST_TEST((o.stage >= (tube ? 0 : 1) && o.stage <= H));
              direct = set_row_value(c.sets->state, o.set_row, X.col(o.stage));
              break;
            case RowOrigin::Kind::Terminal:
              BOOST_TEST(o.stage == H);
              direct = set_row_value(c.sets->terminal, o.set_row, X.col(H));
              break;
            case RowOrigin::Kind::Tube:
              BOOST_TEST_REQUIRE(c.Zrows.has_value());
              direct = set_row_value(*c.Zrows, o.set_row, x - xbar0);
              break;
            case RowOrigin::Kind::Mixed:  // the cases here have no mixed (plant-input) rows
              BOOST_FAIL("row " << r << ": a mixed row in a case without the plant input in the tube");
              break;
          }
          BOOST_TEST(std::abs(slack(r) - direct) <= 1e-12 * std::max(1.0, X.cwiseAbs().maxCoeff()),
                     "row " << r << " (stage " << o.stage << ", set row " << o.set_row << "): " << slack(r)
                            << " vs " << direct);
        }
        if (c.Zzono) {
          // E z − f = x̄0 + G λ − (x − c): zero exactly when x − x̄0 = c + G λ.
          const VectorXd lambda = z.tail(p.num_lambda());
          const VectorXd expected = xbar0 + c.Zzono->G * lambda - (x - c.Zzono->c);
          BOOST_TEST(rel_diff(qp.E * z - qp.f, expected) <= 1e-14);
        }
      }
      // Simple bounds: v_i in S_v, x̄0 free, λ in [-1, 1].
      for (Eigen::Index j = 0; j < p.num_variables(); ++j) {
        const bool is_v = j >= p.input_offset() && j < p.input_offset() + H;
        const bool is_lambda = p.num_lambda() > 0 && j >= p.lambda_offset();
        const double lo = is_v ? c.sets->v_lo : is_lambda ? -1 : -kInf;
        const double hi = is_v ? c.sets->v_hi : is_lambda ? 1 : kInf;
        BOOST_TEST(qp.lo(j) == lo);
        BOOST_TEST(qp.hi(j) == hi);
      }
      // Every row of S_x appears at every stage (bar the removed zero row), S_f at H.
      int count_state = 0, count_terminal = 0;
      for (const RowOrigin& o : p.row_origins()) {
        count_state += o.kind == RowOrigin::Kind::State;
        count_terminal += o.kind == RowOrigin::Kind::Terminal;
      }
      BOOST_TEST(count_state == stages * (c.sets->state.A.rows() - 1));
      BOOST_TEST(count_terminal == c.sets->terminal.A.rows());
    }
  }
}

BOOST_AUTO_TEST_CASE(fill_paths_agree_and_qp_validates) {
  const Reference ref;
  const TubeSetting ts;
  MpcProblemOptions zono_opt;
  zono_opt.tube_form = TubeForm::Zonotope;
  const MpcProblem p = MpcProblem::tube(ref.model, ts.sets, ts.zonotope(), ref.K, zono_opt);
  const VectorXd x = Eigen::Vector2d(1.5, -0.7);
  Qp qp = p.make_qp(x);
  BOOST_CHECK_NO_THROW(qp.validate());
  VectorXd g(p.num_variables()), d(p.num_rows()), f(p.num_equalities());
  p.fill(x, g, d, f);
  BOOST_TEST(rel_diff(g, qp.g) == 0);
  BOOST_TEST(rel_diff(d, qp.d) == 0);
  BOOST_TEST(rel_diff(f, qp.f) == 0);
  // The affine maps as documented.
  BOOST_TEST(rel_diff(d, p.row_offset() + p.row_state_map() * x) <= 1e-15);
  BOOST_TEST(rel_diff(f, p.equality_offset() + p.equality_state_map() * x) <= 1e-15);
  BOOST_TEST(rel_diff(g, p.gradient_map() * x) <= 1e-15);
  // A Qp with wrong-sized vectors is resized by fill.
  Qp empty = p.make_qp();
  empty.g.resize(0);
  empty.d.resize(1);
  p.fill(x, empty);
  BOOST_TEST(rel_diff(empty.d, qp.d) == 0);
  BOOST_TEST(rel_diff(empty.g, qp.g) == 0);
}

#if defined(TUBECERT_TEST_COUNTS_ALLOCATIONS)
BOOST_AUTO_TEST_CASE(per_step_calls_do_not_allocate) {
  const Reference ref;
  const TubeSetting ts;
  std::mt19937 gen(17);
  MpcProblemOptions zono_opt;
  zono_opt.tube_form = TubeForm::Zonotope;
  const MpcProblem problems[] = {MpcProblem::nominal(ref.model, ref.sets),
                                 MpcProblem::tube(ref.model, ts.sets, ts.rows(), ref.K),
                                 MpcProblem::tube(ref.model, ts.sets, ts.zonotope(), ref.K, zono_opt)};
  for (const MpcProblem& p : problems) {
    BOOST_TEST_CONTEXT(to_string(p.kind()) << "/" << to_string(p.tube_form())) {
      std::vector<VectorXd> xs, zs;
      for (int i = 0; i < 100; ++i) {
        xs.push_back(random_state_in_X(gen));
        zs.push_back(random_vector(gen, p.num_variables(), 1.0));
      }
      Qp qp = p.make_qp();
      VectorXd g(p.num_variables()), d(p.num_rows()), f(p.num_equalities());
      MatrixXd traj(2, p.horizon() + 1);
      double sink = 0;
      const long before = g_allocations.load();
      for (int i = 0; i < 100; ++i) {
        p.fill(xs[i], qp);
        p.fill(xs[i], g, d, f);
        sink += p.applied_input(zs[i], xs[i]);
        p.trajectory(zs[i], xs[i], traj);
        sink += traj(0, 0) + qp.d(0) + d(0);
      }
      const long during = g_allocations.load() - before;
      BOOST_TEST(during == 0);
      BOOST_TEST(std::isfinite(sink));
      // The counter works: a vector of the same size does allocate.
      const long before_alloc = g_allocations.load();
      VectorXd probe(p.num_rows());
      probe.setZero();
      BOOST_TEST(g_allocations.load() - before_alloc >= 1);
      BOOST_TEST(probe.size() == p.num_rows());
    }
  }
}
#endif

BOOST_AUTO_TEST_CASE(lqr_is_the_unconstrained_mpc_with_riccati_terminal_cost) {
  const Reference ref;
  std::mt19937 gen(11);
  MpcSets none;  // no rows, v unbounded
  const MpcProblem free_p = MpcProblem::nominal(ref.model, none);
  BOOST_TEST(free_p.num_rows() == 0);
  const Eigen::LLT<MatrixXd> llt(free_p.hessian());
  BOOST_TEST_REQUIRE(llt.info() == Eigen::Success);
  Qp qp = free_p.make_qp();
  for (int trial = 0; trial < 100; ++trial) {
    const VectorXd x = random_state_in_X(gen);
    free_p.fill(x, qp);
    const VectorXd z = llt.solve(-qp.g);
    const MpcSolution s = free_p.decode(z, x);
    // Principle of optimality with the DARE's P as terminal cost: v_i = K x̄_i for all i.
    BOOST_TEST(std::abs(s.applied_input - ref.K.row(0).dot(x)) <= 1e-9);
    for (int i = 0; i < ref.model.horizon; ++i)
      BOOST_TEST(std::abs(s.v(i) - ref.K.row(0).dot(s.trajectory.col(i))) <= 1e-9, "stage " << i);
    // Sanity: not trivially zero.
    BOOST_TEST(std::abs(s.applied_input) > 1e-3);
  }

  // The constrained reference problem at small states (no constraint active) with the
  // active-set solver gives the same.
  const MpcProblem p = MpcProblem::nominal(ref.model, ref.sets);
  Qp cqp = p.make_qp();
  ActiveSetSolver solver;
  solver.setup(cqp);
  for (int trial = 0; trial < 50; ++trial) {
    const VectorXd x = 0.1 * random_state_in_X(gen);
    p.fill(x, cqp);
    const QpResult& r = solver.solve(cqp.g, cqp.d, cqp.f);
    BOOST_TEST_REQUIRE(r.solved());
    BOOST_TEST(r.active_set.empty());
    const MpcSolution s = p.decode(r.z, x);
    BOOST_TEST(std::abs(s.applied_input - ref.K.row(0).dot(x)) <= 1e-9);
    for (int i = 0; i < ref.model.horizon; ++i)
      BOOST_TEST(std::abs(s.v(i) - ref.K.row(0).dot(s.trajectory.col(i))) <= 1e-9, "stage " << i);
  }
}

BOOST_AUTO_TEST_CASE(rmpc_with_tiny_tube_is_nominal_mpc) {
  const Reference ref;
  std::mt19937 gen(3);
  const double tiny = 1e-9;
  const MpcProblem nom = MpcProblem::nominal(ref.model, ref.sets);
  const MpcProblem tube = MpcProblem::tube(ref.model, ref.sets, TubeSet::from_rows(box(Eigen::Vector2d(tiny, tiny))), ref.K);
  Qp qn = nom.make_qp(), qt = tube.make_qp();
  ActiveSetSolver sn, st;
  sn.setup(qn);
  st.setup(qt);
  int both_solved = 0, constrained = 0;
  for (int trial = 0; trial < 200; ++trial) {
    const VectorXd x = random_state_in_X(gen);
    nom.fill(x, qn);
    tube.fill(x, qt);
    const QpResult rn = sn.solve(qn.g, qn.d, qn.f);
    const QpResult rt = st.solve(qt.g, qt.d, qt.f);
    BOOST_TEST_REQUIRE(rn.status != QpStatus::NumericalFailure);
    BOOST_TEST_REQUIRE(rt.status != QpStatus::NumericalFailure);
    BOOST_TEST(rn.solved() == rt.solved(), "x = " << x.transpose());
    if (!rn.solved() || !rt.solved()) continue;
    ++both_solved;
    constrained += !rn.active_set.empty();
    const MpcSolution a = nom.decode(rn.z, x), b = tube.decode(rt.z, x);
    BOOST_TEST((b.xbar0 - x).cwiseAbs().maxCoeff() <= tiny * (1 + 1e-6));
    BOOST_TEST(rel_diff(a.v, b.v) <= 1e-6);
    BOOST_TEST(std::abs(a.applied_input - b.applied_input) <= 1e-6);
  }
  BOOST_TEST(both_solved >= 50);
  BOOST_TEST(constrained >= 10);  // the comparison covered states with active constraints
}

BOOST_AUTO_TEST_CASE(rows_and_zonotope_forms_agree) {
  const Reference ref;
  const TubeSetting ts;
  std::mt19937 gen(5);
  MpcProblemOptions zono_opt;
  zono_opt.tube_form = TubeForm::Zonotope;
  TubeSet both = ts.rows();
  both.zonotope = ts.zonotope().zonotope;
  const MpcProblem pr = MpcProblem::tube(ref.model, ts.sets, both, ref.K);  // Auto: 4 rows <= 2 + 2·2
  const MpcProblem pz = MpcProblem::tube(ref.model, ts.sets, both, ref.K, zono_opt);
  BOOST_TEST(pr.tube_form() == TubeForm::Rows);
  BOOST_TEST(pz.tube_form() == TubeForm::Zonotope);
  const double bound = pz.regularisation_bound();
  BOOST_TEST_MESSAGE("zonotope regularisation eps = " << pz.regularisation() << ", bound on ||y_eps - y*|| = " << bound);
  BOOST_TEST(bound > 0);
  BOOST_TEST(bound < 1e-2);

  Qp qr = pr.make_qp(), qz = pz.make_qp();
  ActiveSetSolver sr, sz;
  sr.setup(qr);
  sz.setup(qz);
  int compared = 0, tube_active = 0;
  double worst = 0;
  for (int trial = 0; trial < 200; ++trial) {
    const VectorXd x = random_state_in_X(gen);
    pr.fill(x, qr);
    pz.fill(x, qz);
    const QpResult rr = sr.solve(qr.g, qr.d, qr.f);
    const QpResult rz = sz.solve(qz.g, qz.d, qz.f);
    BOOST_TEST(rr.solved() == rz.solved(), "x = " << x.transpose());
    if (!rr.solved() || !rz.solved()) continue;
    ++compared;
    const MpcSolution a = pr.decode(rr.z, x), b = pz.decode(rz.z, x);
    tube_active += ((x - a.xbar0 - ts.centre).cwiseAbs().array() > 0.99 * ts.half.array()).any();
    // y = (x̄0, v): the documented bound on the shift of the regularised optimum.
    VectorXd ya(2 + a.v.size()), yb(2 + b.v.size());
    ya << a.xbar0, a.v;
    yb << b.xbar0, b.v;
    const double diff = (ya - yb).norm();
    worst = std::max(worst, diff);
    BOOST_TEST(diff <= bound + 1e-9, "x = " << x.transpose());
    BOOST_TEST(std::abs(a.applied_input - b.applied_input) <= (1 + ref.K.norm()) * (bound + 1e-9));
    // Both x̄0 keep x − x̄0 in the box Z (to the solver's feasibility tolerance).
    BOOST_TEST(((x - b.xbar0 - ts.centre).cwiseAbs() - ts.half).maxCoeff() <= 1e-8);
  }
  BOOST_TEST_MESSAGE("largest ||y_rows - y_zonotope|| = " << worst);
  BOOST_TEST(compared >= 50);
  BOOST_TEST(tube_active >= 10);
}

BOOST_AUTO_TEST_CASE(wrong_sizes_throw_naming_the_field) {
  const Reference ref;
  const TubeSetting ts;
  using Check = std::function<void()>;
  auto expect = [](const Check& f, const std::string& field) {
    BOOST_TEST_CONTEXT(field) {
      BOOST_CHECK_EXCEPTION(f(), std::invalid_argument,
                            [&](const std::invalid_argument& e) { return message_contains(e, field); });
    }
  };
  auto nominal_with = [&](const std::function<void(PredictionModel&, MpcSets&)>& edit) {
    return [&, edit] {
      PredictionModel m = ref.model;
      MpcSets s = ref.sets;
      edit(m, s);
      (void)MpcProblem::nominal(m, s);
    };
  };
  expect(nominal_with([](PredictionModel& m, MpcSets&) { m.A = MatrixXd::Identity(2, 3); }), "model.A");
  expect(nominal_with([](PredictionModel& m, MpcSets&) { m.B = MatrixXd::Ones(2, 2); }), "model.B");
  expect(nominal_with([](PredictionModel& m, MpcSets&) { m.B = MatrixXd::Ones(3, 1); }), "model.B");
  expect(nominal_with([](PredictionModel& m, MpcSets&) { m.Q = MatrixXd::Identity(3, 3); }), "model.Q");
  expect(nominal_with([](PredictionModel& m, MpcSets&) { m.Q(0, 1) = 0.5; }), "model.Q");
  expect(nominal_with([](PredictionModel& m, MpcSets&) { m.P_f = MatrixXd::Identity(2, 1); }), "model.P_f");
  expect(nominal_with([](PredictionModel& m, MpcSets&) { m.R = 0; }), "model.R");
  expect(nominal_with([](PredictionModel& m, MpcSets&) { m.horizon = 0; }), "model.horizon");
  expect(nominal_with([](PredictionModel& m, MpcSets&) { m.A(1, 1) = std::nan(""); }), "model.A");
  expect(nominal_with([](PredictionModel&, MpcSets& s) { s.state.A = MatrixXd::Ones(4, 3); }), "sets.state.A");
  expect(nominal_with([](PredictionModel&, MpcSets& s) { s.state.b = VectorXd::Ones(3); }), "sets.state.b");
  expect(nominal_with([](PredictionModel&, MpcSets& s) { s.terminal.A = MatrixXd::Ones(4, 1); }), "sets.terminal.A");
  expect(nominal_with([](PredictionModel&, MpcSets& s) { s.terminal.b = VectorXd::Ones(5); }), "sets.terminal.b");
  expect(nominal_with([](PredictionModel&, MpcSets& s) { s.v_lo = 1, s.v_hi = -1; }), "sets.v_lo");
  expect(nominal_with([](PredictionModel&, MpcSets& s) { s.v_hi = std::nan(""); }), "sets.v_hi");

  auto tube_with = [&](const std::function<void(TubeSet&, MatrixXd&)>& edit) {
    return [&, edit] {
      TubeSet Z = ts.rows();
      Z.zonotope = ts.zonotope().zonotope;
      MatrixXd K = ref.K;
      edit(Z, K);
      MpcProblemOptions o;
      o.tube_form = TubeForm::Zonotope;
      if (!Z.zonotope) o.tube_form = TubeForm::Auto;
      (void)MpcProblem::tube(ref.model, ts.sets, Z, K, o);
    };
  };
  expect(tube_with([](TubeSet&, MatrixXd& K) { K = MatrixXd::Ones(2, 1); }), "K");
  expect(tube_with([](TubeSet& Z, MatrixXd&) { Z.rows->A = MatrixXd::Ones(4, 3); }), "Z.rows.A");
  expect(tube_with([](TubeSet& Z, MatrixXd&) { Z.rows->b = VectorXd::Ones(2); }), "Z.rows.b");
  expect(tube_with([](TubeSet& Z, MatrixXd&) { Z.zonotope->c = VectorXd::Zero(3); }), "Z.zonotope.c");
  expect(tube_with([](TubeSet& Z, MatrixXd&) { Z.zonotope->G = MatrixXd::Ones(3, 2); }), "Z.zonotope.G");
  expect(tube_with([](TubeSet& Z, MatrixXd&) { Z.rows.reset(), Z.zonotope.reset(); }), "Z must be given");
  // Asking for a form that is not given.
  expect([&] {
    MpcProblemOptions o;
    o.tube_form = TubeForm::Zonotope;
    (void)MpcProblem::tube(ref.model, ts.sets, ts.rows(), ref.K, o);
  }, "Z.zonotope is not given");
  expect([&] {
    MpcProblemOptions o;
    o.zonotope_regularisation = 0;
    (void)MpcProblem::nominal(ref.model, ref.sets, o);
  }, "zonotope_regularisation");
  // The per-step calls.
  const MpcProblem p = MpcProblem::tube(ref.model, ts.sets, ts.rows(), ref.K);
  Qp qp = p.make_qp();
  expect([&] { p.fill(VectorXd::Zero(3), qp); }, "x must have n = 2");
  expect([&] {
    VectorXd g(p.num_variables() + 1), d(p.num_rows()), f(0);
    p.fill(VectorXd::Zero(2), g, d, f);
  }, "g must have");
  expect([&] {
    VectorXd g(p.num_variables()), d(p.num_rows() - 1), f(0);
    p.fill(VectorXd::Zero(2), g, d, f);
  }, "d must have");
  expect([&] { (void)p.decode(VectorXd::Zero(p.num_variables() - 1), VectorXd::Zero(2)); }, "z must have");
  expect([&] { (void)p.applied_input(VectorXd::Zero(p.num_variables()), VectorXd::Zero(1)); }, "x must have");
}

BOOST_AUTO_TEST_CASE(reference_qp_at_many_states_kkt_and_ipopt) {
  const Reference ref;
  const TubeSetting ts;
  std::mt19937 gen(99);
  const MpcProblem nom = MpcProblem::nominal(ref.model, ref.sets);
  const MpcProblem tube = MpcProblem::tube(ref.model, ts.sets, ts.rows(), ref.K);
  MpcProblemOptions zono_opt;
  zono_opt.tube_form = TubeForm::Zonotope;
  const MpcProblem tube_z = MpcProblem::tube(ref.model, ts.sets, ts.zonotope(), ref.K, zono_opt);
  for (const MpcProblem* p : {&nom, &tube, &tube_z}) {
    const std::string name = std::string(to_string(p->kind())) + "/" + to_string(p->tube_form());
    BOOST_TEST_CONTEXT(name) {
      Qp qp = p->make_qp();
      ActiveSetSolver solver;
      solver.setup(qp);
      std::vector<ActiveConstraint> warm;
      int solved = 0, infeasible = 0, ipopt_checked = 0;
      double solve_seconds = 0;
      for (int trial = 0; trial < 400; ++trial) {
        const VectorXd x = random_state_in_X(gen);
        const auto t0 = std::chrono::steady_clock::now();
        p->fill(x, qp);
        const QpResult& r = solver.solve(qp.g, qp.d, qp.f, warm);
        solve_seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        BOOST_TEST_REQUIRE((r.status == QpStatus::Solved || r.status == QpStatus::Infeasible),
                           "x = " << x.transpose() << ": " << to_string(r.status) << " " << r.detail);
        if (r.solved()) {
          ++solved;
          warm = r.active_set;
          const KktResiduals k = kkt_residuals(qp, r);
          const double scale = 1 + qp.g.cwiseAbs().maxCoeff() + qp.d.cwiseAbs().maxCoeff();
          BOOST_TEST(k.stationarity <= 1e-9 * scale, "x = " << x.transpose());
          BOOST_TEST(k.primal <= 1e-8, "x = " << x.transpose());
          BOOST_TEST(k.dual_sign <= 1e-9 * scale, "x = " << x.transpose());
          BOOST_TEST(k.complementarity <= 1e-8 * scale, "x = " << x.transpose());
        } else {
          ++infeasible;
          warm.clear();
          // The first few infeasible states: the solver's certificate, decided exactly.
          if (infeasible <= 3) {
            BOOST_TEST(r.has_farkas, "x = " << x.transpose() << ": " << r.detail);
            if (r.has_farkas) {
              const InfeasibilityVerdict v = verify_infeasibility(qp, r.farkas);
              BOOST_TEST(v.infeasible, "x = " << x.transpose());
              BOOST_TEST(v.certificate_proves, "x = " << x.transpose() << ": " << v.detail);
            }
          }
        }
        if (trial % 40 == 0 && ipopt_qp_available()) {
          ++ipopt_checked;
          const QpResult ri = solve_qp_ipopt(qp);
          BOOST_TEST(ri.solved() == r.solved(), "x = " << x.transpose() << ": ipopt " << to_string(ri.status));
          if (ri.solved() && r.solved()) {
            BOOST_TEST(rel_diff(ri.z, r.z) <= 1e-6, "x = " << x.transpose());
            BOOST_TEST(std::abs(ri.objective - r.objective) <= 1e-6 * std::max(1.0, std::abs(r.objective)));
          }
        }
      }
      BOOST_TEST_MESSAGE(name << ": " << solved << " solved, " << infeasible << " infeasible, " << ipopt_checked
                              << " compared with Ipopt; fill + warm-started solve "
                              << 1e6 * solve_seconds / 400 << " us per state on average");
      BOOST_TEST(solved >= 100);
      BOOST_TEST(infeasible >= 1);  // the sample reaches outside the feasible region
    }
  }
}

BOOST_AUTO_TEST_SUITE_END()
