// The tube RMPC QP with Z's facet rows generated on demand (mpc/tube_cuts.h) against the QP
// with one λ per generator (MpcProblem's zonotope form), on examples/three_state (n = 3, 333 and
// 198 generators, the enumerated facet table) and examples/two_mass_drive (n = 4, 704 and 1144
// generators, the facet oracle): the same feasibility and the same optimum (within the λ form's
// regularisation bound) on random states, infeasibility proven over the facets used (a proof for
// the λ form, whose exact LP agrees), the boundary of the QP's feasible region found at the same
// place by both, and the controllers' runs with and without the facet rows. The oracle itself
// against all C(q, 3) facets of random 4-D zonotopes (enumerated here in long double).
#include <boost/test/unit_test.hpp>

#include <algorithm>
#include <random>

#include "reference_fixture.h"
#include "test_polytope_util.h"
#include "tubecert/control/controllers.h"
#include "tubecert/design/tube_sets.h"
#include "tubecert/io/problem_file.h"
#include "tubecert/mpc/tube_cuts.h"

using namespace tubecert;
using control::ControllerKind;

namespace {

using tubecert_test::three_state;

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

// Along the ray t·dir from the origin, the boundary of the QP's feasible region by bisection on
// the cut form; 1e-6 inside both forms solve, 1e-6 outside both are infeasible (the cut form's
// verdict proven).
void check_boundary_along(Forms& forms, const Eigen::VectorXd& dir) {
  double in = 0, out = 1;
  while (forms.cut_at(out * dir) == mpc::QpStatus::Solved) out *= 2;
  for (int i = 0; i < 40; ++i) {
    const double mid = (in + out) / 2;
    (forms.cut_at(mid * dir) == mpc::QpStatus::Solved ? in : out) = mid;
  }
  BOOST_TEST_CONTEXT("ray " << dir.transpose() << " boundary at " << in) {
    const Both inside = forms.at(in * (1 - 1e-6) * dir), outside = forms.at(out * (1 + 1e-6) * dir);
    BOOST_TEST((inside.cut_status == mpc::QpStatus::Solved));
    BOOST_TEST((inside.lambda_status == mpc::QpStatus::Solved));
    BOOST_TEST((outside.cut_status == mpc::QpStatus::Infeasible));
    BOOST_TEST((outside.lambda_status == mpc::QpStatus::Infeasible));
    BOOST_TEST(outside.cut_infeasibility_proven);
  }
}

// Runs of controller k from `runs` random states (spread of X's box) with the facet rows (`with`)
// and with the λ form (`without`): the same verdicts, certificates and costs.
void check_runs_agree(const control::ControllerSuite& with, const control::ControllerSuite& without, ControllerKind k,
                      unsigned seed, int runs, double spread) {
  const Polytope& X = with.spec(k).X;
  std::mt19937 rng(seed);
  for (int t = 0; t < runs; ++t) {
    const Eigen::VectorXd x0 = random_state(rng, X, spread);
    const sim::ClosedLoopRun a = with.run(k, x0), b = without.run(k, x0);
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

namespace {

// Every row of the table in order: the largest |a_iᵀe| − h_i (a_iᵀe by row_value, the expression
// most_violated uses), the first i among equal values, and its signed id.
std::pair<double, Eigen::Index> scan_every_row(const mpc::ZonotopeFacets& Z, const Eigen::Vector3d& e) {
  double worst = -std::numeric_limits<double>::infinity();
  Eigen::Index best = 0;
  double v_best = 0;
  for (Eigen::Index i = 0; i < Z.size(); ++i) {
    const double v = Z.row_value(i, e);
    if (std::abs(v) - Z.support(i) > worst) {
      worst = std::abs(v) - Z.support(i);
      best = i;
      v_best = v;
    }
  }
  return {worst, 2 * best + (v_best < 0 ? 1 : 0)};
}

void check_against_every_row(const mpc::ZonotopeFacets& Z, const Eigen::Vector3d& e) {
  Eigen::Index id = -1;
  const double v = Z.most_violated(e, id);
  const auto [v_all, id_all] = scan_every_row(Z, e);
  BOOST_TEST_CONTEXT("e = " << e.transpose()) {
    BOOST_TEST((v == v_all || (std::isnan(v) && std::isnan(v_all))));  // bit for bit
    BOOST_TEST(id == id_all);
  }
}

}  // namespace

// The table's most violated row is found by scanning only the cells of normals whose bound can
// reach the best value: it must be the scan of every row, value, row and sign, at points deep
// inside, on and just outside Z, far outside, and on rows that tie.
BOOST_AUTO_TEST_CASE(the_cells_find_the_most_violated_row_of_the_full_scan) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1, 1);
  std::vector<Eigen::MatrixXd> Gs{suite().problem(ControllerKind::Rmpc)->tube_zonotope().G};
  Eigen::MatrixXd R(3, 40);
  for (Eigen::Index k = 0; k < R.cols(); ++k) R.col(k) = Eigen::Vector3d(u(rng), u(rng), 0.01 * u(rng));  // a flat Z
  Gs.push_back(R);
  // Small integer generators, many of them coplanar: equal normals and supports, so rows tie.
  Eigen::MatrixXd T(3, 9);
  T << 1, 0, 1, 1, 0, 2, 1, 0, 1,
       0, 1, 1, -1, 1, 0, 0, 2, 1,
       0, 0, 0, 0, 1, 1, 1, 1, 2;
  Gs.push_back(T);
  for (const Eigen::MatrixXd& G : Gs) {
    const auto Z = mpc::ZonotopeFacets::of(G);
    BOOST_REQUIRE(Z);
    for (int t = 0; t < 300; ++t) {
      Eigen::Vector3d a(u(rng), u(rng), u(rng));
      const Eigen::Vector3d support_point = G * (G.transpose() * a).cwiseSign();
      for (double scale : {0.0, 0.3, 0.999, 1.0, 1.001, 1.5, 1e6}) {
        check_against_every_row(*Z, scale * support_point);
      }
      check_against_every_row(*Z, Eigen::Vector3d(u(rng), u(rng), u(rng)) * std::pow(10.0, 4 * u(rng)));
    }
    // Far out along a row's own normal: that row (or one as far) wins, wherever it lies in its
    // cell, also when another cell's centre is closer to e (a bound without the cell's radius
    // would skip the row's cell then).
    for (Eigen::Index i = 0; i < Z->size(); i += 1 + Z->size() / 400)
      for (double scale : {1e2, 1e6}) check_against_every_row(*Z, scale * Z->normal(i));
    // Along the coordinate axes and diagonals (ties between rows of equal normals).
    for (const Eigen::Vector3d& d : {Eigen::Vector3d(1, 0, 0), Eigen::Vector3d(0, 0, 1), Eigen::Vector3d(1, 1, 1),
                                     Eigen::Vector3d(-1, 1, 0), Eigen::Vector3d(0, -2, 1)})
      for (double scale : {0.5, 1.0, 2.0, 10.0}) check_against_every_row(*Z, scale * d);
    // Points that are not finite, tiny and huge ones.
    const double inf = std::numeric_limits<double>::infinity(), nan = std::numeric_limits<double>::quiet_NaN();
    for (const Eigen::Vector3d& e : {Eigen::Vector3d(inf, 0, 0), Eigen::Vector3d(-inf, inf, 1), Eigen::Vector3d(nan, 0, 0),
                                     Eigen::Vector3d(nan, nan, nan), Eigen::Vector3d(1e-200, -3e-200, 2e-200),
                                     Eigen::Vector3d(5e-324, 0, 0), Eigen::Vector3d(1e300, -1e300, 1e300)})
      check_against_every_row(*Z, e);
  }
  // Rows of different cells tie: the unit cube's rows e_3, −e_2, e_1 (g_1 × g_2, g_1 × g_3,
  // g_2 × g_3), each with the same h (1 and its rounding allowance); at (2, 0, 2) rows 0 and 2
  // violate by the same amount, and the first is reported.
  {
    const auto cube = mpc::ZonotopeFacets::of(Eigen::Matrix3d::Identity());
    BOOST_REQUIRE(cube);
    BOOST_TEST_REQUIRE(cube->support(0) == cube->support(2));
    Eigen::Index id = -1;
    BOOST_TEST(cube->most_violated(Eigen::Vector3d(2, 0, 2), id) == 2 - cube->support(0));
    BOOST_TEST(id == 0);
    BOOST_TEST(cube->most_violated(Eigen::Vector3d(-2, 0, -2), id) == 2 - cube->support(0));
    BOOST_TEST(id == 1);  // row 0 again, with the sign −e_3
    check_against_every_row(*cube, Eigen::Vector3d(2, 0, 2));
  }
  // Equal rows tie: the first of them is reported (g_1 × g_2 and g_1 × g_3 of T are both e_3).
  Eigen::Index id = -1;
  const auto Z = mpc::ZonotopeFacets::of(T);
  Z->most_violated(Eigen::Vector3d(0, 0, 100), id);
  BOOST_TEST(id == scan_every_row(*Z, Eigen::Vector3d(0, 0, 100)).second);
  BOOST_TEST(id / 2 == 0);  // the table's first row is g_1 × g_2 = e_3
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
      BOOST_TEST_CONTEXT(control::name(k)) { check_boundary_along(forms, dir); }
    }
  }
}

BOOST_AUTO_TEST_CASE(runs_with_and_without_the_facet_rows_agree) {
  control::ControllerOptions off;
  off.record = sim::RecordLevel::Summary;
  off.tube_facet_cuts = false;
  const control::ControllerSuite lambda_suite(three_state().d, three_state().sets, off);
  check_runs_agree(suite(), lambda_suite, ControllerKind::Rmpc, 21, 3, 0.8);
  check_runs_agree(suite(), lambda_suite, ControllerKind::RmpcL1, 22, 3, 0.8);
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

// ---------------------------------------------------------------------------------------------
// n = 4: the facet oracle (FacetSeparator) and the QP in y on two_mass_drive.

namespace {

const tubecert_test::ExampleFixture& two_mass_drive() {
  static const tubecert_test::ExampleFixture f = tubecert_test::load_example("two_mass_drive");
  return f;
}

const control::ControllerSuite& suite4() {
  static const control::ControllerSuite s(two_mass_drive().d, two_mass_drive().sets, [] {
    control::ControllerOptions o;
    o.record = sim::RecordLevel::Summary;
    return o;
  }());
  return s;
}

using LVec = Eigen::Matrix<long double, Eigen::Dynamic, 1>;

// Σ_k |g_kᵀa| in long double (64-bit significand): an independent value of the support.
long double support_ld(const Eigen::MatrixXd& G, const Eigen::VectorXd& a) {
  long double h = 0;
  for (Eigen::Index k = 0; k < G.cols(); ++k) {
    long double t = 0;
    for (Eigen::Index j = 0; j < G.rows(); ++j) t += static_cast<long double>(G(j, k)) * a(j);
    h += t < 0 ? -t : t;
  }
  return h;
}

// Every facet of a 4-D zonotope by enumeration: for each triple of generators the normal of the
// hyperplane they span (cofactors in long double) and its support, both signs in one row.
struct AllFacets {
  std::vector<LVec> normals;
  std::vector<long double> supports;
  explicit AllFacets(const Eigen::MatrixXd& G) {
    const Eigen::Index q = G.cols();
    for (Eigen::Index i = 0; i < q; ++i)
      for (Eigen::Index j = i + 1; j < q; ++j)
        for (Eigen::Index k = j + 1; k < q; ++k) {
          Eigen::Matrix<long double, 4, 3> B;
          B << G.col(i).cast<long double>(), G.col(j).cast<long double>(), G.col(k).cast<long double>();
          LVec a(4);
          for (int r = 0; r < 4; ++r) {
            Eigen::Matrix<long double, 3, 3> m;
            for (int rr = 0, o = 0; rr < 4; ++rr)
              if (rr != r) m.row(o++) = B.row(rr);
            a(r) = (r % 2 == 0 ? 1 : -1) * m.determinant();
          }
          const long double na = a.norm();
          if (!(na > 1e-9L * B.col(0).norm() * B.col(1).norm() * B.col(2).norm())) continue;
          a /= na;
          long double h = 0;
          for (Eigen::Index c = 0; c < q; ++c) h += std::abs(a.dot(G.col(c).cast<long double>()));
          normals.push_back(a);
          supports.push_back(h);
        }
  }
  // The largest |aᵀe| − h (a distance) and the largest |aᵀe| / h (the gauge of e).
  std::pair<long double, long double> at(const Eigen::VectorXd& e) const {
    long double worst = -1e300L, gauge = 0;
    const LVec el = e.cast<long double>();
    for (std::size_t f = 0; f < normals.size(); ++f) {
      const long double t = std::abs(normals[f].dot(el));
      worst = std::max(worst, t - supports[f]);
      gauge = std::max(gauge, t / supports[f]);
    }
    return {worst, gauge};
  }
};

// What a Violated answer must be: n − 1 = 3 distinct generators that span the row's hyperplane,
// a unit normal, a valid support bound, violated by more than tol, and (the LP's optimum) the
// facet of the largest |aᵀe| / h.
void check_violated(const mpc::FacetSeparator::Result& r, const Eigen::MatrixXd& G, const Eigen::VectorXd& e,
                    double tol, long double gauge) {
  BOOST_TEST(r.span.size() == 3u);
  BOOST_TEST(std::is_sorted(r.span.begin(), r.span.end()));
  BOOST_TEST((std::adjacent_find(r.span.begin(), r.span.end()) == r.span.end()));
  BOOST_TEST(std::abs(r.normal.norm() - 1) <= 1e-14);
  for (Eigen::Index k : r.span) BOOST_TEST(std::abs(G.col(k).dot(r.normal)) <= 1e-12 * G.col(k).norm());
  BOOST_TEST(static_cast<long double>(r.support) >= support_ld(G, r.normal));
  BOOST_TEST(r.normal.dot(e) - r.support > tol);
  BOOST_TEST(r.violation > tol);
  if (gauge > 0) BOOST_TEST(static_cast<long double>(r.normal.dot(e) / r.support) >= gauge * (1 - 1e-9L));
}

}  // namespace

BOOST_AUTO_TEST_CASE(the_oracle_against_all_facets_of_random_4d_zonotopes) {
  // Random 4-D generator sets (5 to 24 generators) and points: inside (c + 0.99 Gλ, a random
  // λ in the cube or a support point), just outside (1.01 × a support point) and far away. The
  // oracle warm-starts from call to call, as in the loop. Every answer is checked against the
  // enumeration: Inside only where no facet is violated by more than tol, Violated with the
  // facet of the largest gauge, never Undecided at these points.
  std::mt19937 rng(41);
  std::normal_distribution<double> nd;
  std::uniform_real_distribution<double> u(-1, 1);
  const double tol = 1e-9;
  int inside = 0, violated = 0;
  for (int q : {5, 8, 13, 24}) {
    for (int trial = 0; trial < 3; ++trial) {
      Eigen::MatrixXd G(4, q);
      for (Eigen::Index j = 0; j < 4; ++j)
        for (Eigen::Index k = 0; k < q; ++k) G(j, k) = nd(rng) * (1 + j);  // unequal axis scales
      const auto Z = mpc::ZonotopeFacets::of(G);
      BOOST_REQUIRE(Z);
      BOOST_TEST(!Z->enumerated());
      const AllFacets all(G);
      mpc::FacetSeparator sep(Z);
      for (int t = 0; t < 40; ++t) {
        Eigen::VectorXd lam(q), a(4);
        for (Eigen::Index k = 0; k < q; ++k) lam(k) = u(rng);
        for (Eigen::Index j = 0; j < 4; ++j) a(j) = nd(rng);
        const Eigen::VectorXd support = G * (G.transpose() * a).cwiseSign();
        const int kind = t % 4;
        const Eigen::VectorXd e = kind == 0   ? Eigen::VectorXd(0.99 * G * lam)
                                  : kind == 1 ? Eigen::VectorXd(0.99 * support)
                                  : kind == 2 ? Eigen::VectorXd(1.01 * support)
                                              : Eigen::VectorXd(3 * support + G * lam);
        const auto [worst, gauge] = all.at(e);
        const mpc::FacetSeparator::Result& r = sep.separate(e, tol);
        BOOST_TEST_CONTEXT("q = " << q << " trial " << trial << " point " << t << " kind " << kind) {
          BOOST_TEST((r.answer != mpc::FacetSeparator::Answer::Undecided));
          if (kind <= 1) BOOST_TEST((r.answer == mpc::FacetSeparator::Answer::Inside));
          if (kind >= 2) BOOST_TEST((r.answer == mpc::FacetSeparator::Answer::Violated));
          if (r.answer == mpc::FacetSeparator::Answer::Inside) {
            ++inside;
            BOOST_TEST(worst <= static_cast<long double>(tol));
            BOOST_TEST(r.violation <= tol);
          }
          if (r.answer == mpc::FacetSeparator::Answer::Violated) {
            ++violated;
            BOOST_TEST(worst > static_cast<long double>(tol));
            check_violated(r, G, e, tol, gauge);
            BOOST_TEST(std::abs(r.gauge - static_cast<double>(gauge)) <= 1e-9 * static_cast<double>(gauge));
          }
        }
      }
    }
  }
  BOOST_TEST(inside > 100);
  BOOST_TEST(violated > 100);
}

BOOST_AUTO_TEST_CASE(the_oracle_on_two_mass_drives_z) {
  // Z of both tube controllers (704 and 1144 generators): points c + Gλ are inside, 0.999 ×
  // support points inside and 1.001 × support points cut off by a valid facet spanned by three
  // generators, whose row holds at every sampled point of Z. Near a vertex of Z the LP is highly
  // degenerate and the oracle may answer Undecided (the controller then solves the λ form): that
  // is allowed at a few of these points, a wrong answer nowhere.
  for (ControllerKind k : {ControllerKind::Rmpc, ControllerKind::RmpcL1}) {
    const mpc::MpcProblem* p = suite4().problem(k);
    BOOST_REQUIRE(p);
    BOOST_REQUIRE((p->tube_form() == mpc::TubeForm::Zonotope));
    const Eigen::MatrixXd& G = p->tube_zonotope().G;
    BOOST_REQUIRE(G.rows() == 4);
    const auto Z = mpc::ZonotopeFacets::of(G);
    BOOST_REQUIRE(Z);
    mpc::FacetSeparator sep(Z);
    std::mt19937 rng(k == ControllerKind::Rmpc ? 51 : 52);
    std::normal_distribution<double> nd;
    std::uniform_real_distribution<double> u(-1, 1);
    const double tol = 1e-9;
    std::vector<Eigen::VectorXd> samples;
    int undecided = 0;
    for (int t = 0; t < 60; ++t) {
      Eigen::VectorXd lam(G.cols()), a(4);
      for (Eigen::Index i = 0; i < lam.size(); ++i) lam(i) = u(rng);
      for (Eigen::Index j = 0; j < 4; ++j) a(j) = nd(rng);
      const Eigen::VectorXd support = G * (G.transpose() * a).cwiseSign();
      samples.push_back(G * lam);
      samples.push_back(support);
      BOOST_TEST_CONTEXT(control::name(k) << " point " << t) {
        BOOST_TEST((sep.separate(G * lam, tol).answer == mpc::FacetSeparator::Answer::Inside));
        const auto in = sep.separate(0.999 * support, tol).answer;
        undecided += in == mpc::FacetSeparator::Answer::Undecided;
        BOOST_TEST((in != mpc::FacetSeparator::Answer::Violated));
        const Eigen::VectorXd out = 1.001 * support;
        const mpc::FacetSeparator::Result& r = sep.separate(out, tol);
        undecided += r.answer == mpc::FacetSeparator::Answer::Undecided;
        BOOST_TEST((r.answer != mpc::FacetSeparator::Answer::Inside));
        if (r.answer == mpc::FacetSeparator::Answer::Violated) {
          check_violated(r, G, out, tol, 0);
          for (const Eigen::VectorXd& s : samples) BOOST_TEST(r.normal.dot(s) <= r.support);
        }
      }
    }
    BOOST_TEST_MESSAGE(control::name(k) << ": " << sep.total_steps() << " simplex steps for 180 calls, " << undecided
                                        << " undecided of the 120 near support points");
    BOOST_TEST(undecided <= 3);
  }
}

namespace {
// Both forms on the 4-D problem, with the same checks as on three_state.
void same_as_lambda_form(ControllerKind k, int states, unsigned seed, double spread) {
  const mpc::MpcProblem* p = suite4().problem(k);
  BOOST_REQUIRE(p);
  Forms forms(*p);
  BOOST_REQUIRE(forms.cut.separator());
  const Polytope& X = suite4().spec(k).X;
  std::mt19937 rng(seed);
  int solved = 0, infeasible = 0;
  const double bound = p->regularisation_bound();
  const double J_slack = p->regularisation() * static_cast<double>(p->num_lambda()) / 2;
  for (int t = 0; t < states; ++t) {
    const Eigen::VectorXd x = random_state(rng, X, spread);
    const Both b = forms.at(x);
    BOOST_TEST_CONTEXT(control::name(k) << " at " << x.transpose()) {
      BOOST_TEST((b.cut_status == b.lambda_status));
      if (b.lambda_status == mpc::QpStatus::Solved && b.cut_status == mpc::QpStatus::Solved) {
        ++solved;
        BOOST_TEST((b.y_cut - b.y_lambda).norm() <= bound + 1e-7);
        BOOST_TEST(b.J_cut <= b.J_lambda + 1e-7 * (1 + std::abs(b.J_lambda)));
        BOOST_TEST(b.J_lambda - b.J_cut <= J_slack + 1e-7 * (1 + std::abs(b.J_lambda)));
        // Every row of the pool is a valid inequality of Z and the solution meets all of them.
        const Eigen::VectorXd e = forms.f.head(4) - b.y_cut.head(4);
        for (Eigen::Index r = 0; r < forms.cut.pool_size(); ++r)
          BOOST_TEST(forms.cut.pool_normal(r).dot(e) - forms.cut.pool_support(r) <= 1e-9);
        BOOST_TEST(forms.cut.last_violation() <= 1e-9);
      }
      if (b.cut_status == mpc::QpStatus::Infeasible) {
        ++infeasible;
        BOOST_TEST(b.cut_infeasibility_proven);
      }
    }
  }
  for (Eigen::Index r = 0; r < forms.cut.pool_size(); ++r)
    BOOST_TEST(static_cast<long double>(forms.cut.pool_support(r)) >=
               support_ld(p->tube_zonotope().G, forms.cut.pool_normal(r)));
  BOOST_TEST_MESSAGE(control::name(k) << " (n = 4): " << solved << " solved, " << infeasible << " infeasible, pool "
                                      << forms.cut.pool_size() << " facets, "
                                      << forms.cut.separator()->total_steps() << " oracle steps");
  BOOST_TEST(solved > states / 5);
  BOOST_TEST(infeasible > states / 5);
}
}  // namespace

BOOST_AUTO_TEST_CASE(n4_the_same_feasibility_and_optimum_as_the_lambda_form_on_random_states) {
  same_as_lambda_form(ControllerKind::Rmpc, 30, 61, 1.1);
  same_as_lambda_form(ControllerKind::RmpcL1, 30, 62, 1.1);
}

// reset() returns the solver to its state after construction: after solves at other states have
// filled the pool, a solve equals a fresh solver's bit for bit (a sweep's runs rely on it to be
// the same whatever ran before them on the thread), for the table (n = 3) and the oracle (n = 4).
BOOST_AUTO_TEST_CASE(after_reset_a_solve_is_that_of_a_fresh_solver) {
  for (const control::ControllerSuite* s : {&suite(), &suite4()}) {
    const mpc::MpcProblem* p = s->problem(ControllerKind::Rmpc);
    BOOST_REQUIRE(p);
    const Polytope& X = s->spec(ControllerKind::Rmpc).X;
    std::mt19937 rng(static_cast<unsigned>(p->state_dim()));
    Forms used(*p);
    for (int t = 0; t < 12; ++t) used.cut_at(random_state(rng, X, 1.0));
    BOOST_TEST_REQUIRE(used.cut.pool_size() > 0);
    used.cut.reset();
    BOOST_TEST(used.cut.pool_size() == 0);
    int compared = 0;
    for (int t = 0; t < 6; ++t) {
      const Eigen::VectorXd x = random_state(rng, X, 0.9);
      Forms fresh(*p);
      const mpc::QpStatus a = fresh.cut_at(x);
      used.cut.reset();
      const mpc::QpStatus b = used.cut_at(x);
      BOOST_TEST_CONTEXT("n = " << p->state_dim() << " at " << x.transpose()) {
        BOOST_TEST((a == b));
        BOOST_TEST(fresh.cut.pool_size() == used.cut.pool_size());
        BOOST_TEST(fresh.cut.rounds() == used.cut.rounds());
        if (a == mpc::QpStatus::Solved && b == mpc::QpStatus::Solved) {
          ++compared;
          BOOST_TEST((fresh.cut.result().z.array() == used.cut.result().z.array()).all());
        }
      }
    }
    BOOST_TEST(compared > 0);
  }
}

BOOST_AUTO_TEST_CASE(n4_a_planted_infeasible_point_is_proven_and_the_boundary_agrees) {
  const mpc::MpcProblem* p = suite4().problem(ControllerKind::Rmpc);
  Forms forms(*p);
  const auto [lo, hi] = suite4().spec(ControllerKind::Rmpc).X.bounding_box();
  const Both far = forms.at(3 * to_double(hi));
  BOOST_TEST((far.cut_status == mpc::QpStatus::Infeasible));
  BOOST_TEST(far.cut_infeasibility_proven);
  BOOST_TEST((far.lambda_status == mpc::QpStatus::Infeasible));
  // Along two rays, 1e-6 inside and outside the boundary found by bisection on the cut form.
  std::mt19937 rng(7);
  std::normal_distribution<double> nd;
  for (int t = 0; t < 2; ++t) {
    Eigen::VectorXd dir(4);
    for (Eigen::Index j = 0; j < 4; ++j) dir(j) = nd(rng) * to_double(hi(j));
    check_boundary_along(forms, dir);
  }
}

BOOST_AUTO_TEST_CASE(n4_runs_with_and_without_the_facet_rows_agree) {
  control::ControllerOptions off;
  off.record = sim::RecordLevel::Summary;
  off.tube_facet_cuts = false;
  const control::ControllerSuite lambda_suite(two_mass_drive().d, two_mass_drive().sets, off);
  check_runs_agree(suite4(), lambda_suite, ControllerKind::Rmpc, 71, 2, 0.5);
  check_runs_agree(suite4(), lambda_suite, ControllerKind::RmpcL1, 72, 2, 0.5);
}

BOOST_AUTO_TEST_CASE(a_flat_4d_zonotope_gets_no_oracle) {
  Eigen::MatrixXd G(4, 5);
  G << 1, 0, 0, 1, 2, 0, 1, 0, 1, -1, 0, 0, 1, 1, 0, 0, 0, 0, 0, 0;
  BOOST_TEST(mpc::ZonotopeFacets::of(G) == nullptr);
  G(3, 4) = 0.5;
  const auto Z = mpc::ZonotopeFacets::of(G);
  BOOST_REQUIRE(Z);
  BOOST_TEST(!Z->enumerated());
  BOOST_TEST(Z->size() == 0);
}
