// The one-input closed form of the K ⊆ Pre(S) margin LP (src/invariance/pre_margin.h) against
// the exact LP it replaces, on random instances and on planted degenerate ones: rows with
// a_k = 0 that bind (a plateau of optimal inputs), many rows through one optimal point (ties),
// duplicated rows, one-sided inputs (the LP unbounded) and thresholds at, just below and
// just above the optimum. Then certify_subset_of_pre (which uses the closed form for m = 1)
// against a reference copy of its earlier loop (one exact LP per vertex): every field of the
// certificate must be the same.
#include <boost/test/unit_test.hpp>

#include <optional>
#include <random>
#include <string>
#include <vector>

#include "invariance/pre_margin.h"
#include "tubecert/geometry/lp.h"
#include "tubecert/geometry/polytope.h"
#include "tubecert/geometry/polytope_text.h"
#include "tubecert/invariance/certificates.h"
#include "tubecert/invariance/pre.h"

using namespace tubecert;
using invariance_detail::OneInputPreMargin;
using Kind = OneInputPreMargin::Result::Kind;

namespace {

Rational q(long p, long d = 1) {
  Rational r(p, d);
  r.canonicalize();
  return r;
}

/// The LP the closed form replaces: max t s.t. a_k u + t <= β_k − α_kᵀ v.
LpResult reference_lp(const QMatrix& alpha, const QVector& a, const QVector& beta, const QVector& v) {
  QMatrix L(a.size(), 2);
  L.col(0) = a;
  L.col(1).setConstant(Rational(1));
  QVector c = QVector::Zero(2);
  c(1) = 1;
  return lp_maximize(L, QVector(beta - alpha * v), c);
}

struct Tally {
  int exact = 0, at_least = 0, undecided = 0;
};

/// Checks one instance at several thresholds around the LP optimum; the closed form must never
/// contradict the LP.
void check_instance(const QMatrix& alpha, const QVector& a, const QVector& beta, const QVector& v, Tally& tally) {
  const OneInputPreMargin form(alpha, a, beta);
  const LpResult lp = reference_lp(alpha, a, beta, v);
  if (lp.status != LpResult::Status::Optimal) {  // one-sided input: t is unbounded
    BOOST_TEST((lp.status == LpResult::Status::Unbounded));
    const OneInputPreMargin::Result r = form.evaluate(v, Rational(0));
    BOOST_TEST((r.kind != Kind::Exact));  // no finite value may be claimed
    return;
  }
  const Rational tiny = q(1, 1000000000) * q(1, 1000000000) * q(1, 1000000000);
  for (const Rational& threshold : {Rational(lp.value - 1), Rational(lp.value - tiny), lp.value,
                                    Rational(lp.value + tiny), Rational(lp.value + 1)}) {
    const OneInputPreMargin::Result r = form.evaluate(v, threshold);
    switch (r.kind) {
      case Kind::Exact:
        ++tally.exact;
        BOOST_TEST(r.value == lp.value);
        break;
      case Kind::AtLeast:
        ++tally.at_least;
        BOOST_TEST(lp.value >= threshold);
        break;
      case Kind::Undecided:
        ++tally.undecided;
        break;
    }
  }
}

/// Rows of an input interval [lo, hi] (α = 0): u <= hi, −u <= −lo.
void add_interval_rows(std::vector<std::vector<Rational>>& rows, const Rational& lo, const Rational& hi, Eigen::Index n) {
  std::vector<Rational> up(static_cast<std::size_t>(n) + 2, Rational(0)), down = up;
  up[static_cast<std::size_t>(n)] = 1;
  up[static_cast<std::size_t>(n) + 1] = hi;
  down[static_cast<std::size_t>(n)] = -1;
  down[static_cast<std::size_t>(n) + 1] = -lo;
  rows.push_back(up);
  rows.push_back(down);
}

/// rows: [α (n), a, β] each.
void split(const std::vector<std::vector<Rational>>& rows, Eigen::Index n, QMatrix& alpha, QVector& a, QVector& beta) {
  const auto R = static_cast<Eigen::Index>(rows.size());
  alpha.resize(R, n);
  a.resize(R);
  beta.resize(R);
  for (Eigen::Index k = 0; k < R; ++k) {
    const auto& row = rows[static_cast<std::size_t>(k)];
    for (Eigen::Index j = 0; j < n; ++j) alpha(k, j) = row[static_cast<std::size_t>(j)];
    a(k) = row[static_cast<std::size_t>(n)];
    beta(k) = row[static_cast<std::size_t>(n) + 1];
  }
}

}  // namespace

BOOST_AUTO_TEST_CASE(random_instances_agree_with_the_exact_lp) {
  std::mt19937_64 rng(2027);
  std::uniform_int_distribution<long> num(-40, 40), den(1, 13), coin(0, 9);
  Tally tally;
  for (int trial = 0; trial < 300; ++trial) {
    const Eigen::Index n = 1 + trial % 4;
    std::vector<std::vector<Rational>> rows;
    const int R = 3 + trial % 25;
    for (int k = 0; k < R; ++k) {
      std::vector<Rational> row;
      for (Eigen::Index j = 0; j < n; ++j) row.push_back(q(num(rng), den(rng)));
      // a_k = 0 for about one row in five; otherwise small rationals of both signs
      row.push_back(coin(rng) < 2 ? Rational(0) : q(num(rng), den(rng)));
      row.push_back(q(num(rng), den(rng)));
      rows.push_back(row);
    }
    add_interval_rows(rows, q(-num(rng) * num(rng), 7) - 1, q(num(rng) * num(rng), 7) + 1, n);
    if (trial % 7 == 0) rows.push_back(rows[0]);  // a duplicated row
    QMatrix alpha;
    QVector a, beta;
    split(rows, n, alpha, a, beta);
    QVector v(n);
    for (Eigen::Index j = 0; j < n; ++j) v(j) = q(num(rng) * 1000 + num(rng), den(rng) * 977);
    check_instance(alpha, a, beta, v, tally);
  }
  BOOST_TEST_MESSAGE("exact " << tally.exact << ", at least " << tally.at_least << ", undecided " << tally.undecided);
  // The closed form must carry the bulk (an Undecided is sound but slow).
  BOOST_TEST(tally.undecided * 20 < tally.exact + tally.at_least);
  BOOST_TEST(tally.exact > 0);
  BOOST_TEST(tally.at_least > 0);
}

BOOST_AUTO_TEST_CASE(planted_degenerate_optima) {
  // Lines through one point (u0, t0): a_k u + t = r_k there, plus rows slack by a planted amount.
  std::mt19937_64 rng(77);
  std::uniform_int_distribution<long> num(-30, 30), den(1, 11);
  Tally tally;
  for (int trial = 0; trial < 200; ++trial) {
    const Eigen::Index n = 1 + trial % 3;
    const Rational u0 = q(num(rng), den(rng)), t0 = q(num(rng), den(rng));
    QVector v(n);
    for (Eigen::Index j = 0; j < n; ++j) v(j) = q(num(rng), den(rng));
    std::vector<std::vector<Rational>> rows;
    auto add = [&](const Rational& ak, const Rational& slack) {  // r_k − a_k u0 − t0 = slack
      std::vector<Rational> row;
      Rational av = 0;
      for (Eigen::Index j = 0; j < n; ++j) {
        row.push_back(q(num(rng), den(rng)));
        av += row.back() * v(j);
      }
      row.push_back(ak);
      row.push_back(Rational(ak * u0 + t0 + slack + av));  // β = r + αᵀv
      rows.push_back(row);
    };
    const int mode = trial % 4;
    const int tight = 2 + trial % 5;
    for (int k = 0; k < tight; ++k) {  // several rows of each sign through the point: ties
      add(q(1 + k, 1 + k % 3), 0);
      add(q(-1 - k, 2 + k % 2), 0);
    }
    if (mode == 1) add(0, 0);           // a zero row through the peak as well
    if (mode == 2) add(0, q(-1, 3));    // a zero row below the peak binds: a plateau of optima
    if (mode == 3) {                    // rows barely slack (far below double precision)
      const Rational tiny = q(1, 1000000007) * q(1, 1000000007) * q(1, 1000000007);
      add(q(3, 2), tiny);
      add(q(-5, 3), tiny);
      add(0, tiny);
    }
    for (int k = 0; k < 6; ++k) add(q(num(rng), den(rng)), q(1 + k, 3));  // clearly slack rows
    add_interval_rows(rows, u0 - 50, u0 + 50, n);
    QMatrix alpha;
    QVector a, beta;
    split(rows, n, alpha, a, beta);
    check_instance(alpha, a, beta, v, tally);
    // The optimum is planted: t0, or t0 − 1/3 on the plateau.
    const OneInputPreMargin::Result r = OneInputPreMargin(alpha, a, beta).evaluate(v, Rational(t0 + 100));
    if (r.kind == Kind::Exact) BOOST_TEST(r.value == (mode == 2 ? Rational(t0 - q(1, 3)) : t0));
  }
  BOOST_TEST_MESSAGE("exact " << tally.exact << ", at least " << tally.at_least << ", undecided " << tally.undecided);
  BOOST_TEST(tally.undecided * 20 < tally.exact + tally.at_least);
}

BOOST_AUTO_TEST_CASE(one_sided_input_is_never_claimed_finite) {
  // No row with a negative input coefficient: t* = +∞ unless a zero row caps it; the closed
  // form leaves both to the LP.
  QMatrix alpha = QMatrix::Zero(3, 1);
  QVector a(3), beta(3);
  a << q(1), q(2), q(0);
  beta << q(1), q(3), q(5);
  Tally tally;
  check_instance(alpha, a, beta, QVector::Constant(1, q(1, 3)), tally);
  QMatrix alpha2 = alpha.topRows(2);
  QVector a2 = a.head(2), beta2 = beta.head(2);
  check_instance(alpha2, a2, beta2, QVector::Constant(1, q(1, 3)), tally);
  const OneInputPreMargin::Result r = OneInputPreMargin(alpha, a, beta).evaluate(QVector::Constant(1, q(0)), q(0));
  BOOST_TEST((r.kind == Kind::Undecided));
}

BOOST_AUTO_TEST_CASE(wrong_sizes_throw) {
  BOOST_CHECK_THROW(OneInputPreMargin(QMatrix::Zero(2, 1), QVector::Zero(3), QVector::Zero(2)), std::invalid_argument);
  const OneInputPreMargin f(QMatrix::Zero(2, 2), QVector::Zero(2), QVector::Zero(2));
  BOOST_CHECK_THROW(f.evaluate(QVector::Zero(3), Rational(0)), std::invalid_argument);
}

namespace {

std::string vec_text(const QVector& v) {  // as certificates.cpp quotes a point
  std::string s = "[";
  for (Eigen::Index i = 0; i < v.size(); ++i) s += (i ? ", " : "") + to_decimal_string(v(i), 6);
  return s + "]";
}

/// certify_subset_of_pre's loop before the closed form: one exact LP per vertex of K.
Certificate reference_subset_of_pre(const std::string& name, const Polytope& K, const Polytope& S, const QMatrix& A,
                                    const QMatrix& B, const Polytope& U, const Polytope& within) {
  if (K.is_empty()) return certify_subset_of_pre(name, K, S, A, B, U, within);  // vacuous
  Certificate c = certify_subset(name, K, within, "the bounding set");
  const Eigen::Index rs = S.A().rows(), ru = U.A().rows();
  QMatrix L(rs + ru, 2);
  L.block(0, 0, rs, 1) = S.A() * B;
  L.block(rs, 0, ru, 1) = U.A();
  L.col(1).setConstant(Rational(1));
  QVector obj = QVector::Zero(2);
  obj(1) = 1;
  for (Eigen::Index k = 0; k < K.vertices().rows(); ++k) {
    const QVector v = K.vertices().row(k).transpose();
    QVector rhs(rs + ru);
    rhs.head(rs) = S.b() - S.A() * (A * v);
    rhs.tail(ru) = U.b();
    const LpResult r = lp_maximize(L, rhs, obj);
    BOOST_REQUIRE(r.optimal());
    if (r.value < c.margin) {
      c.margin = r.value;
      c.where = "vertex " + vec_text(v) + " of the inner set: the best input " + vec_text(QVector(r.x.head(1))) +
                " keeps A x + B u in S and u in U with slack " + to_decimal_string(r.value, 6);
    }
  }
  c.holds = c.margin >= 0;
  return c;
}

// A random one-input instance of the Pre tests: x+ = A x + B u (A near I), S a hull of random
// points plus the unit box, U = [−1/2, 1], X = [−3, 3]ⁿ, pre = Pre(S) ∩ X and it scaled by 11/10
// and 9/10; nullopt when pre is empty. Draws from rng in a fixed order.
struct PreCase {
  QMatrix A, B;
  Polytope S, U, X, pre, grown, shrunk;
};

std::optional<PreCase> random_pre_case(std::mt19937_64& rng, std::uniform_int_distribution<long>& num,
                                       std::uniform_int_distribution<long>& den, int trial) {
  const Eigen::Index n = 2 + trial % 2;
  QMatrix A(n, n), B(n, 1);
  for (Eigen::Index i = 0; i < n; ++i) {
    for (Eigen::Index j = 0; j < n; ++j) A(i, j) = q(num(rng), 10 * den(rng)) + (i == j ? Rational(1) : Rational(0));
    B(i, 0) = q(num(rng), den(rng));
  }
  if (B.isZero()) B(0, 0) = 1;
  QMatrix P(4 + trial % 6, n);
  for (Eigen::Index i = 0; i < P.rows(); ++i)
    for (Eigen::Index j = 0; j < n; ++j) P(i, j) = q(num(rng), den(rng));
  const Polytope S = Polytope::from_vertices(P).minkowski_sum(Polytope::box(QVector::Constant(n, q(-1)), QVector::Constant(n, q(1))));
  const Polytope U = Polytope::box(QVector::Constant(1, q(-1, 2)), QVector::Constant(1, q(1)));
  const Polytope X = Polytope::box(QVector::Constant(n, q(-3)), QVector::Constant(n, q(3)));
  const Polytope pre = pre_set(S, A, B, U, X);
  if (pre.is_empty()) return std::nullopt;
  const Polytope grown = pre.linear_map(QMatrix(QMatrix::Identity(n, n) * q(11, 10)));
  const Polytope shrunk = pre.linear_map(QMatrix(QMatrix::Identity(n, n) * q(9, 10)));
  return PreCase{A, B, S, U, X, pre, grown, shrunk};
}

}  // namespace

BOOST_AUTO_TEST_CASE(certify_subset_of_pre_keeps_its_margin_on_random_sets) {
  // K = Pre(S) ∩ X (margin 0 or from X), K shrunk (margin > 0 possible), K enlarged (< 0).
  std::mt19937_64 rng(31);
  std::uniform_int_distribution<long> num(-9, 9), den(1, 7);
  int compared = 0, negative = 0;
  for (int trial = 0; trial < 24; ++trial) {
    const std::optional<PreCase> c = random_pre_case(rng, num, den, trial);
    if (!c) continue;
    const QMatrix &A = c->A, &B = c->B;
    const Polytope &S = c->S, &U = c->U, &X = c->X, &pre = c->pre, &grown = c->grown, &shrunk = c->shrunk;
    for (const Polytope* K : {&pre, &grown, &shrunk}) {
      const Certificate got = certify_subset_of_pre("K ⊆ Pre", *K, S, A, B, U, X);
      const Certificate want = reference_subset_of_pre("K ⊆ Pre", *K, S, A, B, U, X);
      BOOST_TEST(got.holds == want.holds);
      BOOST_TEST(got.margin == want.margin);
      BOOST_TEST(got.where == want.where);
      ++compared;
      if (want.margin < 0) ++negative;
    }
  }
  BOOST_TEST(compared > 30);
  BOOST_TEST(negative > 0);
}

BOOST_AUTO_TEST_CASE(certify_subset_of_pre_of_an_empty_set_is_vacuous) {
  const Polytope S = Polytope::box(QVector::Constant(2, q(-1)), QVector::Constant(2, q(1)));
  const Polytope U = Polytope::box(QVector::Constant(1, q(-1)), QVector::Constant(1, q(1)));
  const QMatrix A = QMatrix::Identity(2, 2), B = QMatrix::Constant(2, 1, q(1));
  const Certificate c = certify_subset_of_pre("K ⊆ Pre", Polytope::empty(2), S, A, B, U, S);
  BOOST_TEST(c.holds);
  BOOST_TEST(c.margin == 0);
}

// ---- Pre(S) ∩ within ⊆ K: many maxima over one lifted polytope (invariance/repeated_lp.h) ----

#include "invariance/repeated_lp.h"

namespace {

/// Random objectives over {z : L z <= b}: every proven maximum must equal the exact LP's.
/// Returns the number proven.
int check_repeated(const QMatrix& L, const QVector& b, std::mt19937_64& rng, int objectives) {
  std::uniform_int_distribution<long> num(-9, 9), den(1, 5);
  invariance_detail::RepeatedLp fast(L, b);
  int proven = 0;
  for (int k = 0; k < objectives; ++k) {
    QVector c(L.cols());
    for (Eigen::Index j = 0; j < c.size(); ++j) c(j) = q(num(rng), den(rng));
    if (k % 5 == 4) c.setZero();  // every point is optimal
    if (k % 7 == 6) c = L.row(k % L.rows()).transpose();  // a facet normal: a whole optimal face
    const std::optional<Rational> got = fast.maximize(c);
    const LpResult lp = lp_maximize(L, b, c);
    BOOST_REQUIRE(lp.optimal());
    if (got) {
      ++proven;
      BOOST_TEST(*got == lp.value);
    }
    if (k % 3 == 0) fast.seed(lp.x);  // as the certificate does after an LP
  }
  return proven;
}

}  // namespace

BOOST_AUTO_TEST_CASE(repeated_maxima_agree_with_the_exact_lp) {
  std::mt19937_64 rng(4242);
  std::uniform_int_distribution<long> num(-20, 20), den(1, 9);
  int proven = 0, asked = 0;
  for (int trial = 0; trial < 40; ++trial) {
    const Eigen::Index d = 2 + trial % 4;
    // A random polytope in a box, with duplicated and scaled rows now and then.
    const Eigen::Index r = 4 + trial % 9;
    QMatrix L(r + 2 * d + 2, d);
    QVector b(r + 2 * d + 2);
    for (Eigen::Index i = 0; i < r; ++i) {
      for (Eigen::Index j = 0; j < d; ++j) L(i, j) = q(num(rng), den(rng));
      b(i) = q(std::abs(num(rng)) + 1, den(rng));
    }
    for (Eigen::Index j = 0; j < d; ++j) {
      L.row(r + 2 * j).setZero();
      L.row(r + 2 * j + 1).setZero();
      L(r + 2 * j, j) = 1;
      L(r + 2 * j + 1, j) = -1;
      b(r + 2 * j) = b(r + 2 * j + 1) = 3;
    }
    L.row(r + 2 * d) = L.row(0);
    b(r + 2 * d) = b(0);
    L.row(r + 2 * d + 1) = L.row(1) * q(2);
    b(r + 2 * d + 1) = b(1) * q(2);
    invariance_detail::RepeatedLp unseeded(L, b);
    BOOST_TEST(!unseeded.maximize(QVector::Ones(d)).has_value());  // no seed: nothing claimed
    asked += 30;
    proven += check_repeated(L, b, rng, 30);
  }
  BOOST_TEST_MESSAGE("proven " << proven << " of " << asked);
  BOOST_TEST(proven * 10 > asked * 7);
}

BOOST_AUTO_TEST_CASE(repeated_maxima_on_degenerate_vertices) {
  // The cross-polytope |z|_1 <= 1 (2^d rows, each vertex on 2^(d−1) of them) and a pyramid
  // over a box whose apex lies on many facets.
  std::mt19937_64 rng(99);
  int proven = 0, asked = 0;
  for (Eigen::Index d = 2; d <= 5; ++d) {
    const Eigen::Index R = Eigen::Index(1) << d;
    QMatrix L(R, d);
    QVector b = QVector::Ones(R);
    for (Eigen::Index i = 0; i < R; ++i)
      for (Eigen::Index j = 0; j < d; ++j) L(i, j) = ((i >> j) & 1) ? q(1) : q(-1);
    asked += 40;
    proven += check_repeated(L, b, rng, 40);
    // pyramid: z_d >= 0 and z_d + |z_j| ... rows ±z_j + z_d <= 1 for j < d, −z_d <= 0
    QMatrix P = QMatrix::Zero(2 * (d - 1) + 1, d);
    QVector pb = QVector::Ones(2 * (d - 1) + 1);
    for (Eigen::Index j = 0; j + 1 < d; ++j) {
      P(2 * j, j) = 1;
      P(2 * j + 1, j) = -1;
      P(2 * j, d - 1) = P(2 * j + 1, d - 1) = 1;
    }
    P(2 * (d - 1), d - 1) = -1;
    pb(2 * (d - 1)) = 0;
    asked += 40;
    proven += check_repeated(P, pb, rng, 40);
  }
  BOOST_TEST_MESSAGE("proven " << proven << " of " << asked);
  BOOST_TEST(proven * 2 > asked);
}

namespace {

/// certify_pre_subset_of's loop before the warm-started path: one exact LP per row of K.
Certificate reference_pre_subset_of(const std::string& name, const Polytope& S, const QMatrix& A, const QMatrix& B,
                                    const Polytope& U, const Polytope& within, const Polytope& K) {
  const Eigen::Index n = A.rows();
  const Eigen::Index rs = S.A().rows(), ru = U.A().rows(), rw = within.A().rows();
  QMatrix L = QMatrix::Zero(rs + ru + rw, n + 1);
  QVector b(rs + ru + rw);
  L.block(0, 0, rs, n) = S.A() * A;
  L.block(0, n, rs, 1) = S.A() * B;
  b.head(rs) = S.b();
  L.block(rs, n, ru, 1) = U.A();
  b.segment(rs, ru) = U.b();
  L.block(rs + ru, 0, rw, n) = within.A();
  b.tail(rw) = within.b();
  Certificate c{name, true, Rational(0), ""};
  Eigen::Index worst = -1;
  for (Eigen::Index i = 0; i < K.A().rows(); ++i) {
    QVector obj = QVector::Zero(n + 1);
    obj.head(n) = K.A().row(i).transpose();
    const LpResult r = lp_maximize(L, b, obj);
    BOOST_REQUIRE(r.optimal());
    const Rational slack = K.b()(i) - r.value;
    if (worst < 0 || slack < c.margin) {
      c.margin = slack;
      worst = i;
      c.where = "the claimed set: " + row_inequality_text(K, i, "x", 6) + "; worst point " + vec_text(QVector(r.x.head(n))) +
                " with input " + vec_text(QVector(r.x.tail(1)));
    }
  }
  c.holds = c.margin >= 0;
  return c;
}

}  // namespace

BOOST_AUTO_TEST_CASE(certify_pre_subset_of_keeps_its_margin_and_point_on_random_sets) {
  std::mt19937_64 rng(57);
  std::uniform_int_distribution<long> num(-9, 9), den(1, 7);
  int compared = 0, negative = 0, positive = 0;
  for (int trial = 0; trial < 24; ++trial) {
    const std::optional<PreCase> c = random_pre_case(rng, num, den, trial);
    if (!c) continue;
    const QMatrix &A = c->A, &B = c->B;
    const Polytope &S = c->S, &U = c->U, &X = c->X, &pre = c->pre, &grown = c->grown, &shrunk = c->shrunk;
    for (const Polytope* K : {&pre, &grown, &shrunk}) {
      const Certificate got = certify_pre_subset_of("Pre ⊆ K", S, A, B, U, X, *K);
      const Certificate want = reference_pre_subset_of("Pre ⊆ K", S, A, B, U, X, *K);
      BOOST_TEST(got.holds == want.holds);
      BOOST_TEST(got.margin == want.margin);
      BOOST_TEST(got.where == want.where);  // the same worst row, point and input
      ++compared;
      if (want.margin < 0) ++negative;
      if (want.margin > 0) ++positive;
    }
  }
  BOOST_TEST(compared > 30);
  BOOST_TEST(negative > 0);
  BOOST_TEST(positive > 0);
}

// ---- M·Z ⊆ outer without forming M·Z (certify_sum_subset with MappedZonotope terms) ----------

#include "tubecert/geometry/zonotope.h"

BOOST_AUTO_TEST_CASE(mapped_zonotope_terms_give_the_formed_images_certificate) {
  std::mt19937_64 rng(8);
  std::uniform_int_distribution<long> num(-9, 9), den(1, 7);
  for (int trial = 0; trial < 30; ++trial) {
    const Eigen::Index n = 2 + trial % 3, g = 3 + trial % 5, m = 1 + trial % 2;
    QMatrix G(n, g), M(m, n);
    QVector c(n);
    for (Eigen::Index i = 0; i < n; ++i) {
      c(i) = q(num(rng), den(rng));
      for (Eigen::Index j = 0; j < g; ++j) G(i, j) = q(num(rng), den(rng));
    }
    if (trial % 4 == 0) G.col(0).setZero();  // a generator that maps to 0
    for (Eigen::Index i = 0; i < m; ++i)
      for (Eigen::Index j = 0; j < n; ++j) M(i, j) = q(num(rng), den(rng));
    const Zonotope Z(c, G);
    const Rational w = q(std::abs(num(rng)) + 1, 2) * (trial % 3 == 0 ? q(1, 20) : q(8));  // too small or large
    const Polytope outer = Polytope::box(QVector::Constant(m, Rational(-w)), QVector::Constant(m, w));
    const Polytope inner = Polytope::box(QVector::Constant(m, q(-1, 10)), QVector::Constant(m, q(1, 10)));
    const Certificate formed = certify_sum_subset("t", {{QMatrix(), inner}}, std::vector<Zonotope>{Z.map(M)}, outer, "V");
    const Certificate mapped =
        certify_sum_subset("t", {{QMatrix(), inner}}, std::vector<MappedZonotope>{{M, &Z}}, outer, "V");
    BOOST_TEST(formed.holds == mapped.holds);
    BOOST_TEST(formed.margin == mapped.margin);
    BOOST_TEST(formed.where == mapped.where);
  }
}
