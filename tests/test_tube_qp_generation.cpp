// The tube RMPC QP with Z's facet rows generated on demand (mpc/tube_cuts.h) against the QP
// with one λ per generator (MpcProblem's zonotope form), on examples/three_state (n = 3, 333 and
// 198 generators): the same feasibility and the same optimum (within the λ form's
// regularisation bound) on random states, infeasibility proven over the facets used (a proof for
// the λ form, whose exact LP agrees), the boundary of the QP's feasible region found at the same
// place by both, and the controllers' runs with and without the facet rows.
#include <boost/test/unit_test.hpp>

#include <random>

#include "test_polytope_util.h"
#include "tubecert/control/controllers.h"
#include "tubecert/design/tube_sets.h"
#include "tubecert/io/problem_file.h"
#include "tubecert/mpc/tube_cuts.h"

using namespace tubecert;
using control::ControllerKind;

namespace {

struct Example {
  design::Design d;
  std::vector<design::TubeSets> sets;
};

const Example& three_state() {
  static const Example f = [] {
    Example t{design::make_design(io::load_problem(std::string(TUBECERT_SOURCE_DIR) + "/examples/three_state.yaml")), {}};
    t.sets = design::compute_tube_sets(t.d);
    return t;
  }();
  return f;
}

const control::ControllerSuite& suite() {
  static const control::ControllerSuite s(three_state().d, three_state().sets, [] {
    control::ControllerOptions o;
    o.record = sim::RecordLevel::Summary;
    return o;
  }());
  return s;
}

mpc::ActiveSetOptions solver_options() {
  mpc::ActiveSetOptions o;
  o.max_iterations = 20000;
  return o;
}

// Both forms at one state.
struct Both {
  mpc::QpStatus lambda_status, cut_status;
  Eigen::VectorXd y_lambda, y_cut;  // (x̄0, v)
  double J_lambda = 0, J_cut = 0;
  bool cut_infeasibility_proven = false;
};

struct Forms {
  const mpc::MpcProblem& p;
  mpc::ActiveSetSolver lambda;
  mpc::TubeCutSolver cut;
  Eigen::VectorXd g, d, f;
  explicit Forms(const mpc::MpcProblem& prob)
      : p(prob), lambda(solver_options()), cut(prob, mpc::ZonotopeFacets::of(prob.tube_zonotope().G), solver_options()) {
    lambda.setup(p.hessian(), p.constraint_matrix(), p.equality_matrix(), p.lower_bounds(), p.upper_bounds());
    g.resize(p.num_variables());
    d.resize(p.num_rows());
    f.resize(p.num_equalities());
  }
  Both at(const Eigen::VectorXd& x) {
    p.fill(x, g, d, f);
    Both b;
    const Eigen::Index ny = p.state_dim() + p.horizon();
    const mpc::QpResult& rl = lambda.solve(g, d, f);
    b.lambda_status = rl.status;
    if (rl.status == mpc::QpStatus::Solved) {
      b.y_lambda = rl.z.head(ny);
      b.J_lambda = p.cost(rl.z, x);
    }
    const mpc::QpResult& rc = cut.solve(g, d, f);
    b.cut_status = rc.status;
    if (rc.status == mpc::QpStatus::Solved) {
      b.y_cut = rc.z;
      b.J_cut = p.cost(cut.full_z(), x);
    } else if (rc.status == mpc::QpStatus::Infeasible) {
      const mpc::Qp qp = cut.make_qp();
      b.cut_infeasibility_proven = (rc.has_farkas && mpc::farkas_proves_infeasible(qp, rc.farkas)) ||
                                   mpc::verify_infeasibility(qp, rc.farkas).infeasible;
    }
    return b;
  }
  mpc::QpStatus cut_at(const Eigen::VectorXd& x) {
    p.fill(x, g, d, f);
    return cut.solve(g, d, f).status;
  }
};

Eigen::VectorXd random_state(std::mt19937& rng, const Polytope& X, double spread) {
  const auto [lo, hi] = X.bounding_box();
  Eigen::VectorXd x(lo.size());
  for (Eigen::Index j = 0; j < x.size(); ++j) {
    const double a = to_double(lo(j)), b = to_double(hi(j)), m = (a + b) / 2, r = (b - a) / 2 * spread;
    x(j) = std::uniform_real_distribution<double>(m - r, m + r)(rng);
  }
  return x;
}

}  // namespace

BOOST_AUTO_TEST_CASE(the_facet_rows_are_the_zonotope) {
  // Points c + Gλ (‖λ‖∞ <= 1) meet every row; the same scaled out by 1 % beyond a support point
  // violate one (the rows describe Z, not a larger set).
  const mpc::MpcProblem* p = suite().problem(ControllerKind::Rmpc);
  BOOST_REQUIRE(p);
  const Eigen::MatrixXd& G = p->tube_zonotope().G;
  mpc::TubeCutSolver cut(*p, mpc::ZonotopeFacets::of(G), solver_options());
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1, 1);
  Eigen::Index id = 0;
  for (int t = 0; t < 200; ++t) {
    Eigen::VectorXd lam(G.cols());
    for (Eigen::Index k = 0; k < lam.size(); ++k) lam(k) = u(rng);
    BOOST_TEST(cut.most_violated_facet(G * lam, id) <= 1e-12);
    // A support point in a random direction, then 1 % further out.
    Eigen::Vector3d a(u(rng), u(rng), u(rng));
    const Eigen::VectorXd s = G * (G.transpose() * a).cwiseSign();
    BOOST_TEST(cut.most_violated_facet(s, id) <= 1e-12);
    BOOST_TEST(cut.most_violated_facet(1.01 * s, id) > 0);
  }
}

BOOST_AUTO_TEST_CASE(the_same_feasibility_and_optimum_as_the_lambda_form_on_random_states) {
  for (ControllerKind k : {ControllerKind::Rmpc, ControllerKind::RmpcL1}) {
    const mpc::MpcProblem* p = suite().problem(k);
    BOOST_REQUIRE(p);
    BOOST_REQUIRE((p->tube_form() == mpc::TubeForm::Zonotope));
    Forms forms(*p);
    const Polytope& X = suite().spec(k).X;
    std::mt19937 rng(k == ControllerKind::Rmpc ? 11 : 12);
    int solved = 0, infeasible = 0;
    const double bound = p->regularisation_bound();
    const double J_slack = p->regularisation() * static_cast<double>(p->num_lambda()) / 2;
    for (int t = 0; t < 40; ++t) {
      const Eigen::VectorXd x = random_state(rng, X, 1.1);
      const Both b = forms.at(x);
      BOOST_TEST_CONTEXT(control::name(k) << " at " << x.transpose()) {
        BOOST_TEST((b.cut_status == b.lambda_status));
        if (b.lambda_status == mpc::QpStatus::Solved && b.cut_status == mpc::QpStatus::Solved) {
          ++solved;
          BOOST_TEST((b.y_cut - b.y_lambda).norm() <= bound + 1e-7);
          // The cut form minimises J exactly over the same set: not above the λ form's J, and
          // the λ form at most ε q / 2 above it (both to the solvers' tolerance).
          BOOST_TEST(b.J_cut <= b.J_lambda + 1e-7 * (1 + std::abs(b.J_lambda)));
          BOOST_TEST(b.J_lambda - b.J_cut <= J_slack + 1e-7 * (1 + std::abs(b.J_lambda)));
        }
        if (b.cut_status == mpc::QpStatus::Infeasible) {
          ++infeasible;
          BOOST_TEST(b.cut_infeasibility_proven);
        }
      }
    }
    BOOST_TEST_MESSAGE(control::name(k) << ": " << solved << " solved, " << infeasible << " infeasible, pool "
                                        << forms.cut.pool_size() << " facets");
    BOOST_TEST(solved > 5);
    BOOST_TEST(infeasible > 5);
  }
}

BOOST_AUTO_TEST_CASE(a_planted_infeasible_point_is_proven_for_the_lambda_form) {
  // Far outside X: the QP over the facets used is infeasible and its proof checks; the λ form (the
  // full problem) is infeasible too, by its own Farkas certificate.
  const mpc::MpcProblem* p = suite().problem(ControllerKind::Rmpc);
  Forms forms(*p);
  const auto [lo, hi] = suite().spec(ControllerKind::Rmpc).X.bounding_box();
  const Eigen::VectorXd x = 3 * to_double(hi);
  const Both b = forms.at(x);
  BOOST_TEST((b.cut_status == mpc::QpStatus::Infeasible));
  BOOST_TEST(b.cut_infeasibility_proven);
  BOOST_TEST((b.lambda_status == mpc::QpStatus::Infeasible));
  BOOST_TEST((forms.lambda.solve(forms.g, forms.d, forms.f).status == mpc::QpStatus::Infeasible));
  BOOST_TEST(mpc::farkas_proves_infeasible(p->make_qp(x), forms.lambda.solve(forms.g, forms.d, forms.f).farkas));
}

BOOST_AUTO_TEST_CASE(just_inside_and_just_outside_the_feasible_region) {
  // Along rays from the origin, the boundary of the QP's feasible region (K_H of the QP as solved)
  // by bisection on the cut form; 1e-6 inside both forms solve, 1e-6 outside both are infeasible
  // (the cut form's verdict proven).
  for (ControllerKind k : {ControllerKind::Rmpc, ControllerKind::RmpcL1}) {
    Forms forms(*suite().problem(k));
    std::mt19937 rng(5);
    std::normal_distribution<double> nd;
    for (int t = 0; t < 3; ++t) {
      Eigen::VectorXd dir(3);
      for (Eigen::Index j = 0; j < 3; ++j) dir(j) = nd(rng);
      double in = 0, out = 1;
      while (forms.cut_at(out * dir) == mpc::QpStatus::Solved) out *= 2;
      for (int i = 0; i < 40; ++i) {
        const double mid = (in + out) / 2;
        (forms.cut_at(mid * dir) == mpc::QpStatus::Solved ? in : out) = mid;
      }
      BOOST_TEST_CONTEXT(control::name(k) << " ray " << dir.transpose() << " boundary at " << in) {
        const Both inside = forms.at(in * (1 - 1e-6) * dir), outside = forms.at(out * (1 + 1e-6) * dir);
        BOOST_TEST((inside.cut_status == mpc::QpStatus::Solved));
        BOOST_TEST((inside.lambda_status == mpc::QpStatus::Solved));
        BOOST_TEST((outside.cut_status == mpc::QpStatus::Infeasible));
        BOOST_TEST((outside.lambda_status == mpc::QpStatus::Infeasible));
        BOOST_TEST(outside.cut_infeasibility_proven);
      }
    }
  }
}

BOOST_AUTO_TEST_CASE(runs_with_and_without_the_facet_rows_agree) {
  control::ControllerOptions off;
  off.record = sim::RecordLevel::Summary;
  off.tube_facet_cuts = false;
  const control::ControllerSuite lambda_suite(three_state().d, three_state().sets, off);
  for (ControllerKind k : {ControllerKind::Rmpc, ControllerKind::RmpcL1}) {
    const Polytope& X = suite().spec(k).X;
    std::mt19937 rng(k == ControllerKind::Rmpc ? 21 : 22);
    for (int t = 0; t < 3; ++t) {
      const Eigen::VectorXd x0 = random_state(rng, X, 0.8);
      const sim::ClosedLoopRun a = suite().run(k, x0), b = lambda_suite.run(k, x0);
      BOOST_TEST_CONTEXT(control::name(k) << " from " << x0.transpose()) {
        BOOST_TEST(a.completed == b.completed);
        BOOST_TEST(a.feasible == b.feasible);
        BOOST_TEST(a.feasible_outer == b.feasible_outer);
        BOOST_TEST(a.certificates.size() == b.certificates.size());
        for (std::size_t i = 0; i < std::min(a.certificates.size(), b.certificates.size()); ++i)
          BOOST_TEST(a.certificates[i].holds == b.certificates[i].holds, a.certificates[i].name);
        if (a.completed && b.completed) BOOST_TEST(std::abs(a.cost - b.cost) <= 1e-6 * (1 + std::abs(b.cost)));
      }
    }
  }
}

BOOST_AUTO_TEST_CASE(a_flat_zonotope_gets_no_facet_rows) {
  // Generators in the plane x3 = 0: every cross product is ±e3, and rows of that normal alone
  // would leave Z unbounded inside the plane; the facet table refuses (the λ form then decides).
  Eigen::MatrixXd G(3, 4);
  G << 1, 0, 1, 2, 0, 1, 1, -1, 0, 0, 0, 0;
  BOOST_TEST(mpc::ZonotopeFacets::of(G) == nullptr);
  G(2, 3) = 0.5;  // one generator out of the plane: full rank, facets exist
  BOOST_TEST(mpc::ZonotopeFacets::of(G) != nullptr);
}
