// Benchmark of the certified ℓ1 norm (not run by ctest): taps, contraction factor, tail and
// rounding bounds, and wall time on hard cases (poles near the unit circle, Jordan blocks,
// larger random systems) and on the reference example's G = H(1 − C) of (M10).
//   build-dir/tests/bench_lti_l1_norm
#include <chrono>
#include <cmath>
#include <cstdio>
#include <random>

#include "tubecert/lti/l1_norm.h"

using namespace tubecert::lti;
using Eigen::MatrixXd;

namespace {

MatrixXd m1(double x) { return MatrixXd::Constant(1, 1, x); }

void run(const char* name, const StateSpace& g, const L1NormOptions& o = {}) {
  const auto t0 = std::chrono::steady_clock::now();
  try {
    const auto r = l1_norm(g, o);
    const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    std::printf("%-30s value=%.15g err=%.3g taps=%d rho=%.8f tail=%.2g rounding=%.2g %.1f ms\n", name,
                r.value, r.error_bound, r.terms, r.rho, r.tail, r.rounding, ms);
  } catch (const std::exception& e) {
    std::printf("%-30s THROWS %s\n", name, e.what());
  }
}

}  // namespace

int main() {
  char name[64];
  for (double a : {0.5, 0.9, 0.99, 0.999, 0.9999, -0.999}) {
    std::snprintf(name, sizeof name, "first-order a=%g", a);
    run(name, StateSpace(m1(a), m1(1), m1(1), m1(0)));
  }
  for (double l : {0.9, 0.99, 0.995, 0.999}) {
    MatrixXd A(2, 2), B(2, 1), C(1, 2);
    A << l, 1, 0, l;
    B << 0, 1;
    C << 1, 0;
    std::snprintf(name, sizeof name, "jordan2 l=%g (exact %g)", l, 1 / ((1 - l) * (1 - l)));
    run(name, StateSpace(A, B, C, m1(0)));
  }
  for (double r : {0.95, 0.999, 0.9999}) {
    MatrixXd A(2, 2), B(2, 1), C(1, 2);
    A << r * std::cos(0.7), -r * std::sin(0.7), r * std::sin(0.7), r * std::cos(0.7);
    B << 1, 0.3;
    C << 0.2, 1;
    std::snprintf(name, sizeof name, "rotation r=%g", r);
    run(name, StateSpace(A, B, C, m1(0.1)));
  }
  std::mt19937 gen(1);
  std::normal_distribution<double> N;
  for (int n : {5, 10, 20, 40})
    for (double rad : {0.9, 0.99}) {
      MatrixXd A(n, n), B(n, 2), C(3, n);
      for (auto* M : {&A, &B, &C})
        for (Eigen::Index i = 0; i < M->size(); ++i) M->data()[i] = N(gen);
      A *= rad / spectral_radius(A);
      std::snprintf(name, sizeof name, "random n=%d rho(A)=%g", n, rad);
      run(name, StateSpace(A, B, C, MatrixXd::Zero(3, 2)));
    }
  {
    // Reference example (docs/reference-example.md): H(z) = (zI − A)⁻¹ b (state output), C(z) of (M7) with ω = 0.95.
    MatrixXd A(2, 2), b(2, 1);
    A << 1, 0.5, -0.5, -0.2;
    b << 0.5, 0.5;
    const StateSpace H(A, b, MatrixXd::Identity(2, 2), MatrixXd::Zero(2, 1));
    const double w = 0.95;
    const StateSpace Cf(m1(1 - w), m1(w), m1(1 - w), m1(w));
    run("reference G = H(1 - C)", series(parallel(StateSpace::gain(m1(1)), Cf, -1.0), H));
  }
  L1NormOptions few;
  few.max_terms = 1000;
  run("a=0.999, max_terms=1000", StateSpace(m1(0.999), m1(1), m1(1), m1(0)), few);
  return 0;
}
