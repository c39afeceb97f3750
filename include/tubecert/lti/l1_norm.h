// Certified ℓ1 norms (the ℓ∞-induced gain, docs/method.md §0) of stable discrete-time LTI systems.
//
// ‖G‖ℓ1 = max over output rows i of Σ_j Σ_{k>=0} |G_ij(k)|, G(0) = D, G(k) = C A^{k−1} B.
//
// The result is an interval [lower, value] that is PROVEN to contain the exact norm of the
// system whose matrices are the given doubles:
//   - the taps are generated in extended precision (long double) and summed;
//   - the remaining tail after K taps is bounded by a contraction certificate
//     ‖A x‖_P <= ρ‖x‖_P (contraction.h): Σ_{k>=K} |c_iᵀA^k b_j| <= ‖c_i‖_{P⁻¹} ‖A^K b_j‖_P / (1 − ρ);
//   - every rounding error is bounded: the propagation error e_k of A^k b_j obeys
//     ‖e_{k+1}‖_P <= ρ‖e_k‖_P + γ_n ‖A‖_F √λmax(P) ‖x̂_k‖₂, each computed tap carries
//     γ_n ‖c_i‖₂‖x̂_k‖₂, the sums of N nonnegative terms carry γ_N (Higham), all in the
//     precision of long double, and a final relative slack covers the arithmetic of the bounds.
// A nilpotent A (A^n = 0, checked in exact rational arithmetic) is a finite impulse response;
// its taps are then computed and summed exactly and the interval is [round-down, round-up] of
// the exact value. docs/lti.md explains the method.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "tubecert/lti/errors.h"
#include "tubecert/lti/state_space.h"
#include "tubecert/lti/transfer_function.h"

namespace tubecert::lti {

/// L1NormOptions::max_terms was reached before the norm (or the free-response peak) was
/// certified: the CertificationError a caller can turn into a limit naming its stage. It carries
/// the numbers that say why: `rho`, the certified contraction factor of the tail bound
/// (‖A x‖_P <= rho ‖x‖_P), `spectral_radius` of A (the modulus of the slowest pole, <= rho), and
/// `taps_needed`, the number of taps after which the geometric tail bound would fall below the
/// tolerance (a prediction from rho; infinite when it cannot). Its kind is ErrorKind::Limit.
class TapLimitError : public CertificationError {
 public:
  TapLimitError(const std::string& what, double rho, double spectral_radius, double taps_needed)
      : CertificationError(what, ErrorKind::Limit), rho_(rho), spectral_radius_(spectral_radius), taps_needed_(taps_needed) {}
  double rho() const { return rho_; }
  double spectral_radius() const { return spectral_radius_; }
  double taps_needed() const { return taps_needed_; }

 private:
  double rho_, spectral_radius_, taps_needed_;
};

struct L1NormOptions {
  /// Certified when error_bound = value − lower <= max(tolerance, relative_tolerance · value),
  /// and the same holds for every row (row_norms[i] − row_lower[i]).
  double tolerance = 1e-9;
  /// See tolerance; it matters only for norms above tolerance / relative_tolerance (= 1000 with
  /// the defaults), where an absolute 1e-9 would be below what double data can resolve.
  double relative_tolerance = 1e-12;
  /// Cap on impulse-response taps; exceeding it is an error (TapLimitError), never a truncation.
  int max_terms = 10'000'000;
  /// Nilpotent A with at most this many states is detected and summed exactly (rationals).
  int exact_fir_max_states = 64;
  /// Passed to certify_contraction().
  double contraction_slack = 1e-3;

  /// Throws std::invalid_argument naming the first invalid field.
  void validate() const;
};

struct L1NormResult {
  double value = 0;              // the reported norm (the certified upper bound)
  double lower = 0;              // a proven lower bound (the partial sum, minus rounding)
  double error_bound = 0;        // value − lower (rounded up): the certified accuracy
  std::vector<double> row_norms; // per output row: Σ_j Σ_k |h_ij(k)| (upper bounds)
  std::vector<double> row_lower; // per output row: proven lower bounds; every row is certified
                                 // to the same tolerance as the norm (row_norms − row_lower)
  int terms = 0;                 // taps summed (including h(0) = D)
  std::string tail_bound;        // human-readable description of the tail bound used
  bool exact = false;            // true when the value was computed exactly (gain or FIR)
  double rho = 0;                // certified contraction factor used (0 for gain/FIR)
  double tail = 0;               // the proven bound on the tail beyond `terms` taps (max over rows)
  double rounding = 0;           // the bound on all rounding errors (max over rows)
};

/// ‖G‖ℓ1 = max over output rows i of Σ_j Σ_{k≥0} |G_ij(k)| (docs/method.md §0, the ℓ∞-induced gain).
/// Sums the impulse response until a PROVEN bound on the remaining tail is below the tolerance.
/// Throws UnstableError (derived from std::domain_error) when A is not Schur stable, and
/// CertificationError when the norm cannot be certified (max_terms reached, rounding bound above
/// the tolerance, no contraction certificate); it never returns a silently truncated sum.
/// p = 0 or m = 0 gives 0. std::invalid_argument for bad options.
L1NormResult l1_norm(const StateSpace& g, const L1NormOptions& opt = {});

/// ℓ1 norm of a proper SISO transfer function (through realize(); ImproperError if improper).
/// The certificate is for the realisation; for a denominator that is not monic, realize()
/// divides by its leading coefficient, an O(u) relative change of the data it does not cover.
L1NormResult l1_norm(const TransferFunction& tf, const L1NormOptions& opt = {});

/// The ℓ1 norm of the two-sided impulse response of a possibly improper SISO transfer function
/// (docs/method.md (M16)–(M17): H1 is improper when the filter has direct feedthrough). With
/// d = max(0, −relative degree), the response has d non-causal taps (at times −d..−1) and the
/// causal ones; the sum of all their absolute values equals the ℓ1 norm of the proper
/// z^{−d}·tf, which is what is certified (same options, same guarantees as l1_norm()).
struct TwoSidedL1Result {
  L1NormResult norm;
  int non_causal_taps = 0;  // d; 0 for a proper tf
};
TwoSidedL1Result l1_norm_two_sided(const TransferFunction& tf, const L1NormOptions& opt = {});

/// sup_{k>=0} ‖A^k x0‖∞, the free-response peak of (M12), certified the same way: the
/// iteration stops once the proven bound on ‖A^k x0‖∞ for all later k is below the maximum
/// found. value is a proven upper bound, lower a proven lower bound; `terms` = steps examined,
/// `row_norms` holds the per-component peaks (upper bounds), `tail_bound` describes the proof.
/// One difference from l1_norm(): when the bound on the rounding errors alone exceeds the
/// tolerance (a slow A, e.g. an eigenvalue 0.9999: the errors grow like 1/(1 − rho)²), the
/// result is returned at the accuracy reached as soon as no later step can raise the bound
/// (every component's tail bound is below its peak): error_bound is then above the tolerance
/// and says so; value and lower stay proven. Throws as l1_norm() otherwise.
L1NormResult free_response_peak(const Eigen::MatrixXd& A, const Eigen::VectorXd& x0,
                                const L1NormOptions& opt = {});

}  // namespace tubecert::lti
