// The size limits of limits.h (issue 12, item 2): a set that grows past --max-facets,
// --max-vertices or --max-bits stops the computation with LimitError (exit status 3 in the
// CLI), naming the limit, the value reached and the stage; exactly at the limit it goes on.
#include <boost/test/unit_test.hpp>

#include <filesystem>
#include <string>
#include <vector>

#include "cli_run.h"
#include "tubecert/geometry/polytope.h"
#include "tubecert/invariance/certificates.h"
#include "tubecert/invariance/mrpi.h"
#include "tubecert/limits.h"

using namespace tubecert;

namespace {

/// Sets the process-wide size limits for one test and restores the defaults after it.
struct LimitsGuard {
  explicit LimitsGuard(const SizeLimits& l) { set_size_limits(l); }
  ~LimitsGuard() { set_size_limits(SizeLimits{}); }
};

QVector vec(std::initializer_list<Rational> xs) {
  QVector v(static_cast<Eigen::Index>(xs.size()));
  Eigen::Index i = 0;
  for (const Rational& x : xs) v(i++) = x;
  return v;
}

/// The message of the LimitError that f throws (fails the test if it throws none).
template <class F>
std::string limit_message(F&& f) {
  try {
    f();
  } catch (const LimitError& e) {
    return e.what();
  }
  BOOST_ERROR("expected a LimitError");
  return "";
}

bool has(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

const std::string kRef = std::string(TUBECERT_SOURCE_DIR) + "/examples/reference.yaml";

}  // namespace

BOOST_AUTO_TEST_CASE(a_square_has_four_facets_and_four_vertices_exactly_at_the_limit) {
  const QVector lo = vec({-1, -1}), hi = vec({1, 1});
  {
    SizeLimits l;
    l.max_facets = 4;
    l.max_vertices = 4;
    const LimitsGuard g(l);
    const Polytope P = Polytope::box(lo, hi);
    BOOST_TEST(P.num_facets() == 4);
    BOOST_TEST(P.num_vertices() == 4);
  }
  SizeLimits l;
  l.max_facets = 3;
  const LimitsGuard g(l);
  const std::string m = limit_message([&] { Polytope::box(lo, hi).A(); });
  BOOST_TEST(has(m, "max_facets = 3 (--max-facets)"), m);
  BOOST_TEST(has(m, "a polytope in R^2 with 4 facets"), m);
}

BOOST_AUTO_TEST_CASE(the_vertex_limit_stops_the_hull_of_a_cube) {
  // conv of the 8 corners of a cube and its centre: 8 vertices.
  QMatrix V(9, 3);
  for (int i = 0; i < 8; ++i)
    for (int j = 0; j < 3; ++j) V(i, j) = (i >> j) & 1 ? 1 : -1;
  V.row(8).setZero();
  {
    SizeLimits l;
    l.max_vertices = 8;
    const LimitsGuard g(l);
    BOOST_TEST(Polytope::from_vertices(V).num_vertices() == 8);
  }
  SizeLimits l;
  l.max_vertices = 7;
  const LimitsGuard g(l);
  const std::string m = limit_message([&] { Polytope::from_vertices(V).vertices(); });
  BOOST_TEST(has(m, "max_vertices = 7"), m);
  BOOST_TEST(has(m, "R^3 with 8 vertices"), m);
}

BOOST_AUTO_TEST_CASE(the_bit_limit_counts_numerators_and_denominators) {
  // 2^100 has 101 bits; 1/2^100 has a 101-bit denominator.
  mpz_class big;
  mpz_ui_pow_ui(big.get_mpz_t(), 2, 100);
  const Rational B(big);
  const Rational tiny = 1 / B;
  for (const Rational& x : {B, tiny}) {
    {
      SizeLimits l;
      l.max_bits = 101;
      const LimitsGuard g(l);
      BOOST_TEST(Polytope::box(vec({0, 0}), vec({x, 1})).num_vertices() == 4);
    }
    SizeLimits l;
    l.max_bits = 100;
    const LimitsGuard g(l);
    const std::string m = limit_message([&] { Polytope::box(vec({0, 0}), vec({x, 1})).vertices(); });
    BOOST_TEST(has(m, "max_bits = 100 (--max-bits)"), m);
    BOOST_TEST(has(m, "with 101 bits in one number"), m);
  }
  BOOST_TEST(max_bit_length(vec({B, tiny, Rational(-3, 1)})) == 101);
  BOOST_TEST(max_bit_length(QVector(0)) == 0);
}

BOOST_AUTO_TEST_CASE(the_mrpi_search_stops_when_the_powers_of_A_K_grow_too_long) {
  // A_K = [[1/2, 1/3], [0, 1/3]]: the denominators of A_K^k grow like 6^k.
  QMatrix A_K(2, 2);
  A_K << Rational(1, 2), Rational(1, 3), 0, Rational(1, 3);
  const Polytope W = Polytope::box(vec({-1, -1}), vec({1, 1}));
  const Rational eps(1, 1000000);
  MrpiOptions o;
  o.explicit_form = false;
  const MrpiResult free_run = mrpi_outer_approximation(A_K, W, eps, o);  // the defaults leave room
  BOOST_TEST(free_run.s > 5);
  SizeLimits l;
  l.max_bits = 20;
  const LimitsGuard g(l);
  const std::string m = limit_message([&] {
    const LimitStage outer("model test");
    const LimitStage inner("the mRPI set Z (M20)");
    mrpi_outer_approximation(A_K, W, eps, o);
  });
  BOOST_TEST(has(m, "max_bits = 20"), m);
  BOOST_TEST(has(m, "a power of A_K"), m);
  BOOST_TEST(has(m, "in model test, the mRPI set Z (M20)"), m);  // the open stages, outermost first
  BOOST_TEST(LimitStage::current().empty());                     // closed again by the unwinding
}

BOOST_AUTO_TEST_CASE(zero_means_no_limit) {
  SizeLimits l;
  l.max_facets = l.max_vertices = l.max_bits = 0;
  const LimitsGuard g(l);
  mpz_class big;
  mpz_ui_pow_ui(big.get_mpz_t(), 2, 300000);  // past every default
  BOOST_TEST(Polytope::box(vec({0, 0}), vec({Rational(big), 1})).num_vertices() == 4);
}

BOOST_AUTO_TEST_CASE(the_cli_reports_a_reached_limit_with_exit_3_and_writes_nothing) {
  const auto out = tubecert_test::fresh_temp_dir("test_limits", "out");
  const auto r = tubecert_test::run_shell(std::string(TUBECERT_CLI) + " --max-facets 5 --out " + out.string() +
                                          " sets " + kRef + " 2>&1 >/dev/null");
  BOOST_TEST(r.status == 3);
  BOOST_TEST(has(r.out, "max_facets = 5 (--max-facets)"), r.out);
  BOOST_TEST(has(r.out, "in model rmpc, the mRPI set Z (M20)"), r.out);  // Z of the first model has 8 facets
  BOOST_TEST(has(r.out, "raise --max-facets"), r.out);
  BOOST_TEST(std::filesystem::is_empty(out));
  // Bad values are usage errors; 0 lifts the limit.
  for (const char* bad : {"--max-facets -1", "--max-vertices nan", "--max-bits 1e400", "--max-bits 1.5"})
    BOOST_TEST(tubecert_test::run_cli(std::string(bad) + " sets " + kRef).status == 2, bad);
  BOOST_TEST(tubecert_test::run_cli("--max-facets 0 --max-vertices 0 --max-bits 0 sets " + kRef).status == 0);
}

BOOST_AUTO_TEST_CASE(the_iteration_limits_are_global_options) {
  // The reference needs s = 7 mRPI terms and one Gilbert–Tan step for X̄f (its `sets` report):
  // 3 terms and 0 steps are too few; the messages name the options to raise.
  auto r = tubecert_test::run_shell(std::string(TUBECERT_CLI) + " --max-mrpi-terms 3 sets " + kRef + " 2>&1 >/dev/null");
  BOOST_TEST(r.status == 3);
  BOOST_TEST(has(r.out, "tubecert: limit:"), r.out);
  BOOST_TEST(has(r.out, "max_terms = 3"), r.out);
  BOOST_TEST(has(r.out, "--max-mrpi-terms"), r.out);
  r = tubecert_test::run_shell(std::string(TUBECERT_CLI) + " --max-invariant-steps 0 sets " + kRef + " 2>&1 >/dev/null");
  BOOST_TEST(r.status == 3);
  BOOST_TEST(has(r.out, "max_iterations = 0"), r.out);
  BOOST_TEST(has(r.out, "--max-invariant-steps"), r.out);
  // Exactly enough is enough: s = 7 terms, one step.
  BOOST_TEST(tubecert_test::run_cli("--max-mrpi-terms 7 --max-invariant-steps 1 sets " + kRef).status == 0);
  for (const char* bad : {"--max-mrpi-terms 0", "--max-invariant-steps -3", "--max-mrpi-terms nan"})
    BOOST_TEST(tubecert_test::run_cli(std::string(bad) + " sets " + kRef).status == 2, bad);
}

BOOST_AUTO_TEST_CASE(the_explicit_Z_is_refused_before_it_is_formed_when_its_facet_bound_is_past_the_limit) {
  // A_K = 0 in R^3 and a box W: s = 1, Z = W, three generators, 2·C(3, 2) = 6 facets (a cube).
  const QMatrix A_K = QMatrix::Zero(3, 3);
  const Polytope W = Polytope::box(vec({-1, -1, -1}), vec({1, 1, 1}));
  MrpiOptions o;
  o.explicit_form = true;
  {
    SizeLimits l;
    l.max_facets = 6;
    const LimitsGuard g(l);
    const MrpiResult r = mrpi_outer_approximation(A_K, W, Rational(1, 100), o);
    BOOST_TEST(r.s == 1);
    BOOST_TEST(r.Z.num_facets() == 6);
  }
  SizeLimits l;
  l.max_facets = 5;
  const LimitsGuard g(l);
  const std::string m = limit_message([&] { mrpi_outer_approximation(A_K, W, Rational(1, 100), o); });
  BOOST_TEST(has(m, "a zonotope with 3 generators in R^3"), m);
  BOOST_TEST(has(m, "would have up to 6 facets"), m);
  o.explicit_form = false;  // the generator form needs no H-form
  BOOST_TEST(mrpi_outer_approximation(A_K, W, Rational(1, 100), o).Z_zonotope.has_value());
}

// The set certificates solve one exact LP per vertex or row; with a Z of hundreds of mRPI terms
// (tests/data/probe2/limits_slow_pole.yaml) `sets --time-limit 60` ran past 120 s in
// K_H ⊆ K̄_{H-1} ⊕ Z without reading the clock. Each loop now does, naming the certificate.
BOOST_AUTO_TEST_CASE(the_set_certificates_read_the_clock) {
  struct TimeGuard {
    ~TimeGuard() { set_time_limit(0); }
  } restore;
  const Polytope S = Polytope::box(vec({-1, -1}), vec({1, 1})), T = Polytope::box(vec({-2, -2}), vec({2, 2}));
  const QMatrix A = QMatrix::Identity(2, 2) / Rational(2);
  const QMatrix B = QMatrix::Constant(2, 1, Rational(1));
  const Polytope U = Polytope::box(vec({-1}), vec({1}));
  const auto all = [&] {
    return std::vector<Certificate>{
        certify_subset_of_sum("T ⊆ S ⊕ S", T, S, S),
        certify_sum_subset("S ⊕ S ⊆ T", {MappedPolytope{QMatrix(), S}, MappedPolytope{QMatrix(), S}}, T, "T"),
        certify_subset_of_pre("S ⊆ Pre(T)", S, T, A, B, U, T),
        certify_pre_subset_of("Pre(S) ⊆ T", S, A, B, U, T, T)};
  };
  // Without a budget every one is decided (and holds).
  for (const Certificate& c : all()) BOOST_TEST(c.holds, c.name);
  set_time_limit(1e-6);
  while (!time_limit_reached()) {
  }
  BOOST_TEST(has(limit_message([&] { certify_subset_of_sum("T ⊆ S ⊕ S", T, S, S); }),
                 "the certificate T ⊆ S ⊕ S at vertex 1 of 4"));
  BOOST_TEST(has(limit_message([&] {
                   certify_sum_subset("S ⊕ S ⊆ T", {MappedPolytope{QMatrix(), S}, MappedPolytope{QMatrix(), S}}, T, "T");
                 }),
                 "the certificate S ⊕ S ⊆ T at row 1 of 4"));
  BOOST_TEST(has(limit_message([&] { certify_subset_of_pre("S ⊆ Pre(T)", S, T, A, B, U, T); }),
                 "the certificate S ⊆ Pre(T) at vertex 1 of 4"));
  BOOST_TEST(has(limit_message([&] { certify_pre_subset_of("Pre(S) ⊆ T", S, A, B, U, T, T); }),
                 "the certificate Pre(S) ⊆ T at row 1 of 4"));
}
