// Certified ℓ1 norms (tubecert/lti/l1_norm.h) against closed forms computed in exact rational
// arithmetic from the very doubles the system holds, and against independent long-double sums
// with their own tail bounds. Every case checks lower <= exact <= value and that the reported
// error bound covers value − exact.
#include <boost/test/unit_test.hpp>

#include <cmath>
#include <random>

#include "tubecert/geometry/rational.h"
#include "tubecert/lti/l1_norm.h"
#include "tubecert/lti/transfer_function.h"

using namespace tubecert;
using namespace tubecert::lti;
using Eigen::MatrixXd;

namespace {

MatrixXd m1(double x) { return MatrixXd::Constant(1, 1, x); }

StateSpace first_order(double a, double b, double c, double d) {
  return StateSpace(m1(a), m1(b), m1(c), m1(d));
}

// |d| + |cb| / (1 − |a|), exactly, for the stored doubles.
Rational first_order_norm(double a, double b, double c, double d) {
  const Rational A = from_double(a), B = from_double(b), C = from_double(c), D = from_double(d);
  return Rational(abs(D) + abs(C * B) / (1 - abs(A)));
}

// The certified interval contains `exact`, its width is error_bound, within the tolerance.
void check_encloses(const L1NormResult& r, const Rational& exact, double tol) {
  BOOST_TEST_CONTEXT("value " << r.value << " lower " << r.lower << " exact " << to_double(exact)
                              << " error_bound " << r.error_bound) {
    BOOST_TEST(from_double(r.lower) <= exact);
    BOOST_TEST(exact <= from_double(r.value));
    BOOST_TEST(from_double(r.value) - exact <= from_double(r.error_bound));
    BOOST_TEST(r.error_bound <= tol);
    BOOST_TEST(r.lower <= r.value);
  }
}

// Independent reference for a system whose A is r·(orthogonal): |cᵀA^k b| <= ‖c‖‖b‖ r^k, so the
// tail after K taps is at most ‖c‖‖b‖ r^K / (1 − r). Returns the long-double sum and its error.
struct Reference {
  long double sum, err;
};
Reference normal_reference(const MatrixXd& A, const MatrixXd& B, const MatrixXd& C, double d, double r) {
  using LD = long double;
  const int n = static_cast<int>(A.rows());
  std::vector<LD> x(B.data(), B.data() + n), y(n);
  LD sum = std::abs(static_cast<LD>(d)), cn = 0, bn = 0;
  for (int i = 0; i < n; ++i) {
    cn += static_cast<LD>(C(0, i)) * C(0, i);
    bn += static_cast<LD>(B(i, 0)) * B(i, 0);
  }
  const LD scale = std::sqrt(cn * bn);
  long long K = 0;
  LD rk = 1;
  while (scale * rk / (1 - r) > 1e-22L) {
    LD t = 0;
    for (int i = 0; i < n; ++i) t += static_cast<LD>(C(0, i)) * x[i];
    sum += std::abs(t);
    for (int i = 0; i < n; ++i) {
      y[i] = 0;
      for (int j = 0; j < n; ++j) y[i] += static_cast<LD>(A(i, j)) * x[j];
    }
    x = y;
    rk *= r;
    ++K;
  }
  // Rounding of K taps and sums in long double: generously 4 (n + K) u_L · sum.
  const LD err = 1e-22L + 4 * (n + K) * (std::numeric_limits<LD>::epsilon() / 2) * sum * 10;
  return {sum, err};
}

void check_against_reference(const L1NormResult& r, const Reference& ref) {
  BOOST_TEST_CONTEXT("value " << r.value << " lower " << r.lower << " ref " << static_cast<double>(ref.sum)
                              << " ± " << static_cast<double>(ref.err)) {
    BOOST_TEST(static_cast<long double>(r.lower) <= ref.sum + ref.err);
    BOOST_TEST(static_cast<long double>(r.value) >= ref.sum - ref.err);
    BOOST_TEST(static_cast<long double>(r.value) - (ref.sum - ref.err) <=
               static_cast<long double>(r.error_bound) + 2 * ref.err);
  }
}

MatrixXd rotation(double r, double theta) {
  MatrixXd A(2, 2);
  A << r * std::cos(theta), -r * std::sin(theta), r * std::sin(theta), r * std::cos(theta);
  return A;
}

}  // namespace

BOOST_AUTO_TEST_SUITE(lti_l1_norm)

BOOST_AUTO_TEST_CASE(first_order_closed_form_positive_and_negative_poles) {
  const double tol = 1e-9;
  for (double a : {0.0625, 0.5, 0.9, 0.99, -0.3, -0.7, -0.95}) {
    for (double d : {0.0, 0.25, -1.5}) {
      const double b = 0.75, c = -1.3;
      BOOST_TEST_CONTEXT("a = " << a << ", d = " << d) {
        const auto r = l1_norm(first_order(a, b, c, d));
        check_encloses(r, first_order_norm(a, b, c, d), tol);
        BOOST_TEST(r.row_norms.size() == 1u);
        BOOST_TEST(!r.exact);
        BOOST_TEST(r.rho < 1.0);
        BOOST_TEST(r.rho >= std::abs(a));  // a contraction factor can't beat the pole
        BOOST_TEST(!r.tail_bound.empty());
      }
    }
  }
}

BOOST_AUTO_TEST_CASE(loose_tolerance_error_bound_still_covers_exact) {
  // Few taps: the tail bound carries the certificate. Exact must stay in [lower, value].
  for (double tol : {1e-2, 1e-4, 1e-6}) {
    for (double a : {0.8, -0.8, 0.97}) {
      L1NormOptions opt;
      opt.tolerance = tol;
      const auto r = l1_norm(first_order(a, 2.0, 0.5, 0.0), opt);
      check_encloses(r, first_order_norm(a, 2.0, 0.5, 0.0), tol);
      BOOST_TEST(r.tail > 0.0);
    }
  }
}

BOOST_AUTO_TEST_CASE(fir_shift_register_is_exact) {
  // y(k) = 0.5 u(k) + 1.25 u(k−1) − 2 u(k−2) + 0.125 u(k−3) − 0.1 u(k−4): shift register.
  const std::vector<double> taps{1.25, -2.0, 0.125, -0.1};
  const int n = static_cast<int>(taps.size());
  MatrixXd A = MatrixXd::Zero(n, n), B = MatrixXd::Zero(n, 1), C(1, n);
  for (int i = 1; i < n; ++i) A(i, i - 1) = 1.0;
  B(0, 0) = 1.0;
  for (int i = 0; i < n; ++i) C(0, i) = taps[static_cast<std::size_t>(i)];
  const StateSpace g(A, B, C, m1(0.5));
  const auto r = l1_norm(g);
  Rational exact = abs(from_double(0.5));
  for (double t : taps) exact += abs(from_double(t));
  check_encloses(r, exact, 1e-15);
  BOOST_TEST(r.exact);
  BOOST_TEST(r.terms == n + 1);
  BOOST_TEST(r.error_bound <= 2 * std::numeric_limits<double>::epsilon() * r.value);
}

BOOST_AUTO_TEST_CASE(static_gain_and_empty_systems) {
  MatrixXd D(2, 3);
  D << 1, -2, 0.5, -0.25, 0, 4;
  const auto r = l1_norm(StateSpace::gain(D));
  BOOST_TEST(r.exact);
  BOOST_TEST(r.value == 4.25);
  BOOST_TEST(r.lower == 4.25);
  BOOST_TEST(r.row_norms[0] == 3.5);
  BOOST_TEST(r.row_norms[1] == 4.25);
  const auto e = l1_norm(StateSpace(m1(0.5), MatrixXd(1, 0), MatrixXd(2, 1), MatrixXd(2, 0)));
  BOOST_TEST(e.value == 0.0);
  BOOST_TEST(e.row_norms.size() == 2u);
}

BOOST_AUTO_TEST_CASE(max_over_rows_for_a_column_system) {
  // Two outputs: row 1 = Σ 0.5^k = 2, row 2 = 0.5 Σ 0.8^k = 2.5 (alternating signs).
  MatrixXd A(2, 2), B(2, 1), C(2, 2), D = MatrixXd::Zero(2, 1);
  A << 0.5, 0, 0, -0.8;
  B << 1, 1;
  C << 1, 0, 0, 0.5;
  const auto r = l1_norm(StateSpace(A, B, C, D));
  check_encloses(r, Rational(5, 2), 1e-9);
  BOOST_TEST(std::abs(r.row_norms[0] - 2.0) < 1e-9);
  BOOST_TEST(std::abs(r.row_norms[1] - 2.5) < 1e-9);
  BOOST_TEST(r.row_norms[0] >= 2.0);
  BOOST_TEST(r.row_norms[1] >= 2.5);
  BOOST_TEST(r.row_lower[0] <= 2.0);
  BOOST_TEST(r.row_lower[1] <= 2.5);
  // Swapping the rows does not change the norm; a row system sums over the inputs instead:
  // one output, two inputs: Σ_j = 2 + 2.5 = 4.5.
  MatrixXd Bt(2, 2), Ct(1, 2);
  Bt << 1, 0, 0, 0.5;
  Ct << 1, 1;
  const auto rt = l1_norm(StateSpace(A, Bt, Ct, MatrixXd::Zero(1, 2)));
  check_encloses(rt, Rational(9, 2), 1e-9);
}

BOOST_AUTO_TEST_CASE(biproper_first_order_filter_M7) {
  // C(z) = ω / (1 + (ω − 1) z⁻¹): impulse ω (1 − ω)^k. Norm 1 for 0 < ω <= 1, ω/(2 − ω) above.
  for (double w : {0.1, 0.5, 0.95, 1.0, 1.5, 1.9}) {
    BOOST_TEST_CONTEXT("omega = " << w) {
      const StateSpace f = realize(TransferFunction::from_z_inverse({w}, {1.0, w - 1.0}));
      const auto r = l1_norm(f);
      // The realisation holds doubles; its exact norm from the stored entries:
      const Rational exact = first_order_norm(f.A(0, 0), f.B(0, 0), f.C(0, 0), f.D(0, 0));
      check_encloses(r, exact, 1e-9);
      const double ideal = w <= 1.0 ? 1.0 : w / (2.0 - w);
      BOOST_TEST(std::abs(r.value - ideal) <= 1e-9);
      // The (M7) realisation of problem.h (A_c = 1−ω, b_c = ω, c_c = 1−ω, d_c = ω): same norm.
      const auto r2 = l1_norm(first_order(1.0 - w, w, 1.0 - w, w));
      BOOST_TEST(std::abs(r2.value - ideal) <= 1e-9);
      if (w == 1.0) BOOST_TEST(r.exact);  // A = 0: nilpotent, FIR
    }
  }
}

BOOST_AUTO_TEST_CASE(second_order_complex_poles_vs_long_double_sum) {
  for (double rad : {0.5, 0.95, 0.999}) {
    BOOST_TEST_CONTEXT("radius " << rad) {
      const MatrixXd A = rotation(rad, 0.7);
      MatrixXd B(2, 1), C(1, 2);
      B << 1.0, 0.3;
      C << 0.2, 1.0;
      const auto r = l1_norm(StateSpace(A, B, C, m1(0.1)));
      // A is only numerically r·rotation; use the reference's bound with a slightly larger r.
      const double r_bound = A.norm() / std::sqrt(2.0) * (1 + 1e-15);
      check_against_reference(r, normal_reference(A, B, C, 0.1, r_bound));
      BOOST_TEST(r.error_bound <= std::max(1e-9, 1e-12 * r.value));
    }
  }
}

BOOST_AUTO_TEST_CASE(rho_close_to_one_jordan_block) {
  // A = [[λ, 1], [0, λ]], b = e2, c = e1: taps h(k) = (k−1) λ^{k−2}; Σ = 1 / (1 − λ)².
  for (double lambda : {0.9, 0.99, 0.995}) {
    BOOST_TEST_CONTEXT("lambda " << lambda) {
      MatrixXd A(2, 2), B(2, 1), C(1, 2);
      A << lambda, 1, 0, lambda;
      B << 0, 1;
      C << 1, 0;
      const auto r = l1_norm(StateSpace(A, B, C, m1(0.0)));
      const Rational L = from_double(lambda);
      const Rational exact = 1 / ((1 - L) * (1 - L));
      check_encloses(r, exact, std::max(1e-9, 1e-12 * to_double(exact)));
      BOOST_TEST(r.terms < 10'000'000);
    }
  }
  // A first-order pole at 0.999 (norm 1000 |cb|).
  const auto r = l1_norm(first_order(0.999, 1.0, 1.0, 0.0));
  check_encloses(r, first_order_norm(0.999, 1.0, 1.0, 0.0), 1e-12 * 1000 * 1.01);
}

BOOST_AUTO_TEST_CASE(random_mimo_systems_vs_brute_force) {
  std::mt19937 gen(20240611);
  std::normal_distribution<double> N(0.0, 1.0);
  for (int trial = 0; trial < 12; ++trial) {
    const int n = 2 + trial % 5, m = 1 + trial % 3, p = 1 + (trial / 3) % 3;
    MatrixXd A(n, n), B(n, m), C(p, n), D(p, m);
    for (auto* M : {&A, &B, &C, &D})
      for (Eigen::Index i = 0; i < M->size(); ++i) M->data()[i] = N(gen);
    A *= 0.8 / spectral_radius(A);
    const StateSpace g(A, B, C, D);
    const auto r = l1_norm(g);
    // Brute force in long double: 3000 taps; 0.8^3000 times any transient is far below 1e-30.
    using LD = long double;
    Eigen::Matrix<LD, -1, -1> X = B.cast<LD>(), AL = A.cast<LD>(), CL = C.cast<LD>();
    std::vector<LD> rows(static_cast<std::size_t>(p), 0);
    for (int i = 0; i < p; ++i)
      for (int j = 0; j < m; ++j) rows[static_cast<std::size_t>(i)] += std::abs(static_cast<LD>(D(i, j)));
    for (int k = 0; k < 3000; ++k) {
      const Eigen::Matrix<LD, -1, -1> T = CL * X;
      for (int i = 0; i < p; ++i)
        for (int j = 0; j < m; ++j) rows[static_cast<std::size_t>(i)] += std::abs(T(i, j));
      X = AL * X;
    }
    const LD ref = *std::max_element(rows.begin(), rows.end());
    const LD slop = 1e-15L * ref;  // long-double rounding of 3000 taps: ~1e-16 relative
    BOOST_TEST_CONTEXT("trial " << trial << " n=" << n << " m=" << m << " p=" << p) {
      BOOST_TEST(static_cast<LD>(r.lower) <= ref + slop);
      BOOST_TEST(static_cast<LD>(r.value) >= ref - slop);
      BOOST_TEST(r.error_bound <= 1e-9);
      for (int i = 0; i < p; ++i)
        BOOST_TEST(static_cast<LD>(r.row_norms[static_cast<std::size_t>(i)]) >= rows[static_cast<std::size_t>(i)] - slop);
    }
  }
}

BOOST_AUTO_TEST_CASE(unstable_systems_throw) {
  BOOST_CHECK_THROW(l1_norm(first_order(1.0, 1, 1, 0)), UnstableError);
  BOOST_CHECK_THROW(l1_norm(first_order(-1.2, 1, 1, 0)), UnstableError);
  MatrixXd B(2, 1), C(1, 2);
  B << 1, 0;
  C << 1, 0;
  BOOST_CHECK_THROW(l1_norm(StateSpace(rotation(1.0, 0.3), B, C, m1(0))), UnstableError);
  BOOST_CHECK_THROW(l1_norm(StateSpace(rotation(1.0, 0.3), B, C, m1(0))), std::domain_error);
}

BOOST_AUTO_TEST_CASE(too_few_terms_is_an_error_not_a_truncation) {
  L1NormOptions opt;
  opt.max_terms = 100;
  BOOST_CHECK_THROW(l1_norm(first_order(0.999, 1, 1, 0), opt), CertificationError);
  opt.max_terms = 10'000'000;
  opt.tolerance = 0.0;
  BOOST_CHECK_THROW(l1_norm(first_order(0.5, 1, 1, 0), opt), std::invalid_argument);
  // Asking for more accuracy than double data allows is refused, not faked.
  opt.tolerance = 1e-30;
  opt.relative_tolerance = 0.0;
  BOOST_CHECK_THROW(l1_norm(first_order(0.5, 1, 1, 0), opt), CertificationError);
}

BOOST_AUTO_TEST_CASE(transfer_function_overload) {
  // (0.5 z⁻¹) / (1 − 0.6 z⁻¹): norm 0.5 / 0.4 = 1.25.
  const auto r = l1_norm(TransferFunction::from_z_inverse({0.0, 0.5}, {1.0, -0.6}));
  BOOST_TEST(std::abs(r.value - 1.25) <= 1e-9);
  BOOST_CHECK_THROW(l1_norm(TransferFunction(Polynomial({1.0, 0.0, 0.0}), Polynomial({1.0, 0.5}))),
                    ImproperError);
}

BOOST_AUTO_TEST_CASE(free_response_peak_closed_forms) {
  // Non-normal: A = [[0.5, 2], [0, 0.5]], x0 = e2: x_k = (2k 0.5^{k−1}, 0.5^k); peak of the
  // first component is 2 at k = 1 and k = 2.
  MatrixXd A(2, 2);
  A << 0.5, 2, 0, 0.5;
  Eigen::VectorXd x0(2);
  x0 << 0, 1;
  const auto r = free_response_peak(A, x0);
  BOOST_TEST(r.lower <= 2.0);
  BOOST_TEST(r.value >= 2.0);
  BOOST_TEST(r.value - r.lower <= 1e-9);
  // Scalar: sup |a^k x0| = |x0|.
  Eigen::VectorXd s(1);
  s << -3.0;
  const auto rs = free_response_peak(m1(-0.9), s);
  BOOST_TEST(rs.lower <= 3.0);
  BOOST_TEST(rs.value >= 3.0);
  BOOST_TEST(rs.value - 3.0 <= 1e-9);
  // Rotation by 45° with radius 0.99 from (1, 0): ‖x_k‖∞ = 0.99^k max(|cos|, |sin|)(k π/4);
  // the peak is 1 at k = 0.
  const auto rr = free_response_peak(rotation(0.99, M_PI / 4), Eigen::Vector2d(1, 0));
  BOOST_TEST(rr.lower <= 1.0);
  BOOST_TEST(rr.value >= 1.0);
  BOOST_TEST(rr.value - 1.0 <= 1e-9);
  // Nilpotent: exact.
  MatrixXd Nn(2, 2);
  Nn << 0, 3, 0, 0;
  const auto rn = free_response_peak(Nn, Eigen::Vector2d(0.5, 1.0));
  BOOST_TEST(rn.exact);
  BOOST_TEST(rn.value == 3.0);
  BOOST_CHECK_THROW(free_response_peak(m1(1.5), s), UnstableError);
}

BOOST_AUTO_TEST_SUITE_END()
