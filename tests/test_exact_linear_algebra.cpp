// Exact linear algebra (exact/linear_algebra.h) and characteristic polynomials / Schur–Cohn
// (exact/charpoly.h) against answers known by hand or in closed form.
#include <boost/test/unit_test.hpp>

#include <algorithm>
#include <random>
#include <vector>

#include "test_polytope_util.h"
#include "tubecert/exact/affine_rows.h"
#include "tubecert/exact/charpoly.h"
#include "tubecert/exact/linear_algebra.h"

using namespace tubecert;
using namespace tubecert::test;

namespace {

exact::IntMatrix int_mat(std::initializer_list<std::initializer_list<long>> rows) {
  exact::IntMatrix M;
  for (const auto& r : rows) {
    exact::IntRow row;
    for (long v : r) row.emplace_back(v);
    M.push_back(std::move(row));
  }
  return M;
}

QMatrix to_q(const exact::IntMatrix& M) {
  const Eigen::Index rows = static_cast<Eigen::Index>(M.size());
  const Eigen::Index cols = rows == 0 ? 0 : static_cast<Eigen::Index>(M[0].size());
  QMatrix Q(rows, cols);
  for (Eigen::Index i = 0; i < rows; ++i)
    for (Eigen::Index j = 0; j < cols; ++j) Q(i, j) = Rational(M[static_cast<std::size_t>(i)][static_cast<std::size_t>(j)]);
  return Q;
}

exact::IntMatrix to_int(const QMatrix& Q) {
  exact::IntMatrix M(static_cast<std::size_t>(Q.rows()), exact::IntRow(static_cast<std::size_t>(Q.cols())));
  for (Eigen::Index i = 0; i < Q.rows(); ++i)
    for (Eigen::Index j = 0; j < Q.cols(); ++j) {
      BOOST_REQUIRE(Q(i, j).get_den() == 1);
      M[static_cast<std::size_t>(i)][static_cast<std::size_t>(j)] = Q(i, j).get_num();
    }
  return M;
}

Eigen::Index rref_rank(const QMatrix& M) {
  QMatrix E = M;
  QVector f = QVector::Zero(M.rows());
  return static_cast<Eigen::Index>(exact::rref(E, f).size());
}

mpz_class binomial(unsigned long n, unsigned long k) {
  mpz_class r;
  mpz_bin_uiui(r.get_mpz_t(), n, k);
  return r;
}

QMatrix hilbert(Eigen::Index n) {
  QMatrix H(n, n);
  for (Eigen::Index i = 0; i < n; ++i)
    for (Eigen::Index j = 0; j < n; ++j) H(i, j) = qq(1, static_cast<long>(i + j + 1));
  return H;
}

// (H_n⁻¹)_ij = (−1)^{i+j} (i+j−1) C(n+i−1, n−j) C(n+j−1, n−i) C(i+j−2, i−1)², 1-based.
Rational hilbert_inverse_entry(unsigned long n, unsigned long i, unsigned long j) {
  mpz_class v = (i + j - 1) * binomial(n + i - 1, n - j) * binomial(n + j - 1, n - i);
  const mpz_class c = binomial(i + j - 2, i - 1);
  v *= c * c;
  if ((i + j) % 2 == 1) v = -v;
  return Rational(v);
}

// Monic polynomial (highest degree first) with the given real roots, times `lead`.
QVector from_roots(const std::vector<Rational>& roots, const Rational& lead = 1) {
  std::vector<Rational> p{lead};
  for (const Rational& r : roots) {
    std::vector<Rational> next(p.size() + 1, Rational(0));
    for (std::size_t i = 0; i < p.size(); ++i) {
      next[i] += p[i];
      next[i + 1] -= r * p[i];
    }
    p = std::move(next);
  }
  QVector v(static_cast<Eigen::Index>(p.size()));
  for (std::size_t i = 0; i < p.size(); ++i) v(static_cast<Eigen::Index>(i)) = p[i];
  return v;
}

QVector multiply(const QVector& a, const QVector& b) {
  QVector c = QVector::Zero(a.size() + b.size() - 1);
  for (Eigen::Index i = 0; i < a.size(); ++i)
    for (Eigen::Index j = 0; j < b.size(); ++j) c(i + j) += a(i) * b(j);
  return c;
}

// The companion matrix of the monic p = [1, a_1, …, a_n]: first row −a, ones below the
// diagonal; det(zI − C) = p(z).
QMatrix companion(const QVector& p) {
  const Eigen::Index n = p.size() - 1;
  QMatrix C = QMatrix::Zero(n, n);
  for (Eigen::Index j = 0; j < n; ++j) C(0, j) = -p(j + 1);
  for (Eigen::Index i = 1; i < n; ++i) C(i, i - 1) = 1;
  return C;
}

}  // namespace

BOOST_AUTO_TEST_SUITE(exact_linear_algebra)

BOOST_AUTO_TEST_CASE(determinants_by_hand) {
  struct Case {
    exact::IntMatrix M;
    long det;
  };
  const std::vector<Case> cases = {
      {int_mat({{1, 2}, {3, 4}}), -2},
      {int_mat({{0, 1}, {1, 0}}), -1},                                     // one swap
      {int_mat({{2, -1, 0}, {-1, 2, -1}, {0, -1, 2}}), 4},                  // tridiagonal: n + 1
      {int_mat({{1, 1, 1}, {1, 2, 4}, {1, 3, 9}}), 2},                       // Vandermonde (2−1)(3−1)(3−2)
      {int_mat({{2, 0, 1}, {1, 3, 2}, {1, 1, 1}}), 0},                       // 2·1 − 0 + 1·(1 − 3)
      {int_mat({{0, 0, 0, 3}, {0, 0, 2, 0}, {0, 5, 0, 0}, {7, 0, 0, 0}}), 210},  // reversal: even
      {int_mat({{0, 0, 3}, {0, 2, 0}, {5, 0, 0}}), -30},                    // reversal of 3: odd
      {int_mat({{6, 1, 1}, {4, -2, 5}, {2, 8, 7}}), -306},  // 6(−14−40) − 1(28−10) + 1(32+4)
  };
  for (std::size_t k = 0; k < cases.size(); ++k) {
    BOOST_TEST_CONTEXT("case " << k) {
      BOOST_TEST(exact::bareiss_determinant(cases[k].M) == mpz_class(cases[k].det));
      BOOST_TEST(exact::determinant(to_q(cases[k].M)) == Rational(cases[k].det));
    }
  }
  BOOST_TEST(exact::determinant(QMatrix(0, 0)) == 1);
  BOOST_TEST(exact::bareiss_determinant({}) == 1);
  BOOST_TEST(exact::determinant(mat({{qq(1, 2), q(7), q(9)}, {q(0), qq(2, 3), q(-4)}, {q(0), q(0), qq(3, 4)}})) ==
             qq(1, 4));
  BOOST_CHECK_THROW(exact::determinant(QMatrix::Zero(2, 3)), std::invalid_argument);
  BOOST_CHECK_THROW(exact::bareiss_determinant(int_mat({{1, 2}})), std::invalid_argument);
}

BOOST_AUTO_TEST_CASE(hilbert_inverse_in_closed_form) {
  for (Eigen::Index n = 1; n <= 7; ++n) {
    const QMatrix H = hilbert(n);
    const auto inv = exact::inverse(H);
    BOOST_TEST_REQUIRE(inv.has_value());
    for (Eigen::Index j = 0; j < n; ++j) {
      // Column j also by a square solve with e_j.
      QVector e = QVector::Zero(n);
      e(j) = 1;
      const auto col = exact::solve_square(H, e);
      BOOST_TEST_REQUIRE(col.has_value());
      for (Eigen::Index i = 0; i < n; ++i) {
        const Rational want = hilbert_inverse_entry(static_cast<unsigned long>(n), static_cast<unsigned long>(i + 1),
                                                    static_cast<unsigned long>(j + 1));
        BOOST_TEST_CONTEXT("n=" << n << " (" << i << "," << j << ")") {
          BOOST_TEST((*inv)(i, j) == want);
          BOOST_TEST((*col)(i) == want);
        }
      }
    }
  }
  // det H_3 = 1/2160, det H_4 = 1/6048000 (c_n⁴ / c_{2n} with c_n = 1!·2!⋯(n−1)!).
  BOOST_TEST(exact::determinant(hilbert(3)) == qq(1, 2160));
  BOOST_TEST(exact::determinant(hilbert(4)) == qq(1, 6048000));
  // (H_4⁻¹)_44 = 2800 by hand: 7·C(7,0)·C(7,0)·C(6,3)² = 7·400.
  BOOST_TEST((*exact::inverse(hilbert(4)))(3, 3) == 2800);
}

BOOST_AUTO_TEST_CASE(singular_and_misuse) {
  const QMatrix S = mat({{q(1), q(2)}, {q(2), q(4)}});
  BOOST_TEST(!exact::solve_square(S, vec({q(1), q(2)})).has_value());
  BOOST_TEST(!exact::inverse(S).has_value());
  BOOST_TEST(exact::determinant(S) == 0);
  BOOST_CHECK_THROW(exact::solve_square(QMatrix::Zero(2, 3), QVector::Zero(2)), std::invalid_argument);
  BOOST_CHECK_THROW(exact::solve_square(QMatrix::Identity(2, 2), QVector::Zero(3)), std::invalid_argument);
  // E x = f inconsistent: x1 + x2 = 1, 2 x1 + 2 x2 = 3.
  QMatrix E = S;
  QVector f = vec({q(1), q(3)});
  BOOST_CHECK_THROW(exact::rref(E, f), std::logic_error);
  // Consistent: the zero row is dropped, the pivot row is scaled to 1.
  E = S;
  f = vec({q(1), q(2)});
  const auto piv = exact::rref(E, f);
  BOOST_TEST(piv.size() == 1u);
  BOOST_TEST(piv[0] == 0);
  BOOST_TEST(E.rows() == 1);
  BOOST_TEST(E(0, 0) == 1);
  BOOST_TEST(E(0, 1) == 2);
  BOOST_TEST(f(0) == 1);
  BOOST_TEST(exact::rank(QMatrix(0, 3)) == 0);
  BOOST_TEST(exact::rank(QMatrix(3, 0)) == 0);
  BOOST_TEST(exact::bareiss_rank({}) == 0);
}

BOOST_AUTO_TEST_CASE(rref_of_a_known_system) {
  // x + 2y + 3z = 6, 2x + 4y + 7z = 13, x + 2y + 4z = 7: RREF [1 2 0 | 3; 0 0 1 | 1], pivots 0, 2.
  QMatrix E = mat({{q(1), q(2), q(3)}, {q(2), q(4), q(7)}, {q(1), q(2), q(4)}});
  QVector f = vec({q(6), q(13), q(7)});
  const auto piv = exact::rref(E, f);
  BOOST_TEST_REQUIRE(piv.size() == 2u);
  BOOST_TEST(piv[0] == 0);
  BOOST_TEST(piv[1] == 2);
  BOOST_TEST((E == mat({{q(1), q(2), q(0)}, {q(0), q(0), q(1)}})));
  BOOST_TEST((f == vec({q(3), q(1)})));
}

BOOST_AUTO_TEST_CASE(planted_rank) {
  // M = B C with B (m×r) holding I_r in its first r rows and C (r×n) holding I_r in its first
  // r columns: rank exactly r. Rows and columns then shuffled.
  std::mt19937 g(11);
  std::uniform_int_distribution<long> d(-4, 4);
  for (int trial = 0; trial < 40; ++trial) {
    const Eigen::Index m = 1 + trial % 6, n = 1 + (trial / 6) % 6;
    const Eigen::Index r = trial % (std::min(m, n) + 1);
    QMatrix B = QMatrix::Zero(m, r), C = QMatrix::Zero(r, n);
    for (Eigen::Index i = 0; i < m; ++i)
      for (Eigen::Index j = 0; j < r; ++j) B(i, j) = i < r ? Rational(i == j ? 1 : 0) : Rational(d(g));
    for (Eigen::Index i = 0; i < r; ++i)
      for (Eigen::Index j = 0; j < n; ++j) C(i, j) = j < r ? Rational(i == j ? 1 : 0) : Rational(d(g));
    QMatrix M = B * C;
    std::vector<Eigen::Index> rp(static_cast<std::size_t>(m)), cp(static_cast<std::size_t>(n));
    for (Eigen::Index i = 0; i < m; ++i) rp[static_cast<std::size_t>(i)] = i;
    for (Eigen::Index j = 0; j < n; ++j) cp[static_cast<std::size_t>(j)] = j;
    std::shuffle(rp.begin(), rp.end(), g);
    std::shuffle(cp.begin(), cp.end(), g);
    QMatrix P(m, n);
    for (Eigen::Index i = 0; i < m; ++i)
      for (Eigen::Index j = 0; j < n; ++j) P(i, j) = M(rp[static_cast<std::size_t>(i)], cp[static_cast<std::size_t>(j)]);
    BOOST_TEST_CONTEXT("m=" << m << " n=" << n << " r=" << r) {
      BOOST_TEST(exact::rank(P) == r);
      BOOST_TEST(rref_rank(P) == r);
      BOOST_TEST(exact::bareiss_rank(to_int(P)) == static_cast<long>(r));
      // Scaling by a rational does not change the rank.
      BOOST_TEST(exact::rank(qq(3, 7) * P) == r);
      if (m == n) BOOST_TEST((exact::determinant(P) == 0) == (r < n));
    }
  }
}

BOOST_AUTO_TEST_CASE(bareiss_vs_rref_random) {
  std::mt19937 g(2024);
  std::uniform_int_distribution<long> d(-3, 3), zero(0, 2), dim(1, 7);
  for (int trial = 0; trial < 300; ++trial) {
    const Eigen::Index m = dim(g), n = dim(g);
    exact::IntMatrix M(static_cast<std::size_t>(m), exact::IntRow(static_cast<std::size_t>(n)));
    for (auto& row : M)
      for (auto& x : row) x = zero(g) == 0 ? 0 : d(g);  // sparse: many rank-deficient cases
    const QMatrix Q = to_q(M);
    BOOST_TEST_CONTEXT("trial " << trial) {
      const long br = exact::bareiss_rank(M);
      BOOST_TEST(br == static_cast<long>(rref_rank(Q)));
      BOOST_TEST(br == static_cast<long>(exact::rank(Q)));
      if (m == n) BOOST_TEST(Rational(exact::bareiss_determinant(M)) == exact::determinant(Q));
    }
  }
}

BOOST_AUTO_TEST_CASE(canonical_entries) {
  Rational half(2, 4);  // not reduced
  BOOST_TEST(exact::canonical(half).get_den() == 2);
  QMatrix M(1, 2);
  M(0, 0) = Rational(-6, 4);  // (a negative denominator is not a valid mpq_class state)
  M(0, 1) = Rational(50, 130);
  const QMatrix C = exact::canonical(M);
  BOOST_TEST(C(0, 0) == qq(-3, 2));
  BOOST_TEST(C(0, 1) == qq(5, 13));
  BOOST_TEST(C(0, 0).get_den() == 2);
  QVector v(1);
  v(0) = Rational(9, 3);
  BOOST_TEST(exact::canonical(v)(0) == 3);
}

BOOST_AUTO_TEST_SUITE_END()

BOOST_AUTO_TEST_SUITE(exact_charpoly)

BOOST_AUTO_TEST_CASE(companion_matrices) {
  const std::vector<QVector> polys = {
      vec({q(1), q(-3)}),
      vec({q(1), qq(-1, 2), q(3), qq(7, 5)}),
      vec({q(1), q(0), q(0), q(0), q(-1)}),
      vec({q(1), q(2), qq(-5, 3), q(0), qq(1, 9), q(-4)}),
  };
  for (const QVector& p : polys) {
    const QMatrix C = companion(p);
    BOOST_TEST_CONTEXT("degree " << p.size() - 1) {
      BOOST_TEST((exact::characteristic_polynomial(C) == p));
      // The forwarding header keeps the old name in namespace tubecert.
      BOOST_TEST((tubecert::characteristic_polynomial(C) == p));
      // The adjugate coefficients: (zI − A) Σ z^{n−1−k} B_k = det(zI − A) I, i.e.
      // B_0 = I, B_k − A B_{k−1} = c_k I (k < n) and −A B_{n−1} = c_n I.
      const auto fl = exact::faddeev_leverrier(C);
      const Eigen::Index n = C.rows();
      BOOST_TEST_REQUIRE(fl.adjugate.size() == static_cast<std::size_t>(n));
      BOOST_TEST((fl.adjugate[0] == QMatrix::Identity(n, n)));
      for (Eigen::Index k = 1; k < n; ++k)
        BOOST_TEST((fl.adjugate[static_cast<std::size_t>(k)] - C * fl.adjugate[static_cast<std::size_t>(k - 1)] ==
                    p(k) * QMatrix::Identity(n, n)));
      BOOST_TEST((-(C * fl.adjugate.back()) == p(n) * QMatrix::Identity(n, n)));
      // p(z) = 0 at a root we know: the first polynomial has the root 3.
      if (p.size() == 2) BOOST_TEST(exact::evaluate_polynomial(p, 3) == 0);
    }
  }
  BOOST_TEST((exact::characteristic_polynomial(QMatrix(0, 0)) == vec({q(1)})));
  BOOST_CHECK_THROW(exact::characteristic_polynomial(QMatrix::Zero(2, 3)), std::invalid_argument);
}

BOOST_AUTO_TEST_CASE(schur_cohn_planted_roots) {
  const QVector quarter_i = vec({q(1), q(0), qq(1, 4)});  // roots ±i/2
  const QVector inside = multiply(from_roots({qq(1, 2), qq(-1, 3), qq(9, 10)}), quarter_i);
  BOOST_TEST(exact::is_schur_polynomial(inside));
  BOOST_TEST(exact::is_schur_polynomial(from_roots({qq(99, 100), qq(-99, 100)}, q(-5))));
  BOOST_TEST(exact::is_schur_polynomial(vec({q(3)})));  // no roots
  // One root outside, or on the unit circle: not stable.
  BOOST_TEST(!exact::is_schur_polynomial(multiply(inside, from_roots({qq(101, 100)}))));
  BOOST_TEST(!exact::is_schur_polynomial(multiply(inside, from_roots({q(-1)}))));
  BOOST_TEST(!exact::is_schur_polynomial(multiply(inside, vec({q(1), q(1), q(1)}))));  // cube roots of 1
  BOOST_TEST(!exact::is_schur_polynomial(multiply(inside, vec({q(1), q(0), q(1)}))));  // ±i
  BOOST_TEST(!exact::is_schur_polynomial(multiply(inside, vec({q(1), q(0), qq(5, 4)}))));  // |±i√5/2| > 1
  BOOST_TEST(!exact::is_schur_polynomial(from_roots({qq(1, 10), q(2)}, qq(1, 7))));
  // The same decisions through the companion matrix.
  BOOST_TEST(exact::is_schur_stable(companion(inside)));
  BOOST_TEST(!exact::is_schur_stable(companion(multiply(inside, from_roots({qq(-101, 100)})))));
  BOOST_TEST(exact::is_schur_stable(QMatrix(0, 0)));
  BOOST_TEST(tubecert::is_schur_stable(companion(inside)));
  BOOST_CHECK_THROW(exact::is_schur_polynomial(QVector(0)), std::invalid_argument);
  BOOST_CHECK_THROW(exact::is_schur_polynomial(vec({q(0), q(1)})), std::invalid_argument);
}

BOOST_AUTO_TEST_SUITE_END()

BOOST_AUTO_TEST_CASE(affine_rows_equal_b_minus_A_x) {
  // The integer evaluation of exact::AffineRows against plain rational arithmetic, on random
  // fractions with large and mixed denominators, zero rows and entries, and a non-canonical
  // input (2/4): the values are identical and canonical.
  std::mt19937 g(77);
  std::uniform_int_distribution<long> num(-1000000, 1000000), den(1, 999983), pick(0, 4);
  auto frac = [&] {
    if (pick(g) == 0) return Rational(0);
    Rational r(num(g), den(g));
    r.canonicalize();
    return r;
  };
  for (int trial = 0; trial < 40; ++trial) {
    const Eigen::Index m = 1 + trial % 7, n = 1 + trial % 5;
    QMatrix A(m, n);
    QVector b(m), x(n);
    for (Eigen::Index i = 0; i < m; ++i) {
      b(i) = frac();
      for (Eigen::Index j = 0; j < n; ++j) A(i, j) = trial % 6 == 0 && i == 0 ? Rational(0) : frac();
    }
    for (Eigen::Index j = 0; j < n; ++j) x(j) = frac();
    const exact::AffineRows rows(A, b);
    const QVector got = rows.evaluate(x);
    const QVector want = b - A * x;
    BOOST_REQUIRE(got.size() == m);
    for (Eigen::Index i = 0; i < m; ++i) {
      BOOST_TEST((got(i) == want(i)));
      BOOST_TEST(mpz_cmp_ui(got(i).get_den_mpz_t(), 1) >= 0);
      mpz_class gcd;
      mpz_gcd(gcd.get_mpz_t(), got(i).get_num_mpz_t(), got(i).get_den_mpz_t());
      BOOST_TEST((gcd == 1));
    }
  }
  QMatrix A(1, 2);
  A(0, 0) = Rational(2, 4);  // not canonical
  A(0, 1) = Rational(-1, 3);
  QVector b(1), x(2);
  b(0) = Rational(1, 6);
  x << Rational(3), Rational(1, 2);
  BOOST_TEST((exact::AffineRows(A, b).evaluate(x)(0) == Rational(-7, 6)));  // 1/6 − 3/2 + 1/6
  BOOST_CHECK_THROW(exact::AffineRows(A, QVector(2)), std::invalid_argument);
  BOOST_CHECK_THROW(exact::AffineRows(A, b).evaluate(QVector(3)), std::invalid_argument);
}
