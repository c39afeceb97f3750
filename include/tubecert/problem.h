// The problem a user describes in a problem file (docs/problem-file.md), as exact data.
//
// Everything here is exact (Rational): problem files are read from their decimal text, so
// "0.2" is 1/5. Stages that work in double convert with to_double() at their boundary.
// A Problem that came out of io::load_problem() has passed validate_problem(): dimensions
// agree, sets are non-empty and bounded, A_m = A - b k_mᵀ is Schur stable, (A, b) is
// controllable, the filter is stable with C(1) = 1, the true parameters lie in Θ×Ξ.
#pragma once

#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "tubecert/error.h"
#include "tubecert/geometry/rational.h"

namespace tubecert {

/// Bad input (ErrorKind::BadInput, exit status 2): names the file, the key path inside it, what
/// was expected and what came. what() is the full one-line message.
class InputError : public Error {
 public:
  InputError(std::string file, std::string key, std::string expected, std::string got);
  const std::string& expected() const { return expected_; }
  const std::string& got() const { return got_; }

 private:
  std::string expected_, got_;
};

/// The one-line message of an InputError: "file: key: expected …, got …" (file and key left
/// out when empty; the user's bytes shown printable). io::OutputError words its message the same way.
std::string input_error_message(const std::string& file, const std::string& key, const std::string& expected,
                                const std::string& got);

/// A closed interval [lo, hi], lo <= hi.
struct Interval {
  Rational lo, hi;
  Rational max_abs() const;  // max(|lo|, |hi|)
};

/// A polytope {x : A x <= b} in exact data (rows of A are the facet normals).
/// `box_lo/box_hi` are set when the user gave the set as a box (then A = [I; -I]).
struct HalfspaceSet {
  QMatrix A;
  QVector b;
  std::optional<QVector> box_lo, box_hi;
  Eigen::Index dim() const { return A.cols(); }
  /// A x <= b, exactly (x of length dim()).
  bool contains(const QVector& x) const;
  static HalfspaceSet from_box(const QVector& lo, const QVector& hi);
};

/// The ℓ1 filter C(z) as a state-space realisation (A_c, b_c, c_c, d_c):
///   s(k+1) = A_c s(k) + b_c v(k),   u_a(k) = c_cᵀ s(k) + d_c v(k),   s(0) = 0.
/// A first-order filter (M7) C(z) = ω / (1 + (ω−1) z⁻¹) is realised with s(k) = u_a(k−1):
///   A_c = [1−ω], b_c = [ω], c_c = [1−ω], d_c = ω.
struct FilterSpec {
  enum class Kind { FirstOrder, StateSpace };
  Kind kind = Kind::FirstOrder;
  Rational omega;  // only for FirstOrder
  QMatrix Ac;
  QVector bc;
  QVector cc;
  Rational dc;
  static FilterSpec first_order(const Rational& omega);
  Eigen::Index order() const { return Ac.rows(); }
  bool strictly_proper() const { return dc == 0; }
};

struct Problem {
  std::string name;         // problem.name, or the file stem
  std::string source_file;  // path it was read from ("" when built in code)

  // Plant (M1) and ℓ1 static feedback (M3).
  QMatrix A;     // n×n
  QVector b;     // n
  QVector c;     // n (output y = cᵀx, used by k_g (M4))
  QVector k_m;   // n, u = −k_mᵀx + u_a
  Eigen::Index n() const { return A.rows(); }
  QMatrix A_m() const;  // A − b k_mᵀ

  // Constraints.
  HalfspaceSet X;  // states
  Interval U;      // plant input u
  Interval V;      // bound on the outer controller's signal v (defaults to U)

  // Uncertainty (M2) and the values used in simulations.
  QVector theta_lo, theta_hi;  // Θ box, n each
  Interval Xi;                 // Ξ
  QVector theta_true;
  Rational xi_true;

  // ℓ1 layer.
  FilterSpec filter;
  QVector rho_hat0;  // n+1, [θ̂0; ξ̂0]
  QMatrix lyap_R;    // R in P = A_mᵀPA_m + R + I (default I)
  QVector cbar;      // monic c̄ of degree n−1, coefficients highest degree first (length n,
                     // cbar(0) = 1); default z^{n−1} = [1, 0, …, 0]

  // MPC / LQR layer and evaluation.
  QMatrix Q;           // n×n stage weight
  Rational R = 1;      // input weight
  int N = 15;          // simulation length
  int H = 9;           // prediction horizon
  Rational grid_step = Rational(1, 20);  // δ
  std::vector<Rational> sublevels = {10, 20, 30, 40, 50, 60};  // ζ values (M23)
  Rational mrpi_epsilon = Rational(1, 20000);  // ε of (M20)
  int ball_sides = 32;              // polygon used for B(δ) in (M22)
  std::optional<QVector> trajectory_x0;
  Rational r_max;  // reference step size for (M21b); defaults to V.max_abs() (r is the outer signal, r ∈ V)

  // Disturbance sets given explicitly by the user (otherwise computed by the toolkit).
  std::optional<HalfspaceSet> W_given, W_l1_given;
  /// The ℓ1 layer's input error set E_u ∋ u_a − k_g r (disturbance.E_u), otherwise estimated
  /// by the (M21b) experiment (docs/method.md "The plant input in the tube").
  std::optional<Interval> E_u_given;

  Rational L_theta() const;  // (M2)
  Rational L_xi() const;     // (M2)
};

/// Fills the defaults of docs/problem-file.md into the fields a caller left unset, so a
/// Problem built in code gets the same defaults as one read from a file (n = A.rows()):
///   c = e1, k_m = 0, rho_hat0 = 0, Q = I, lyap_R = I, cbar = z^{n−1}   when of size 0;
///   V = U                  when V is [0, 0] (never valid: 0 must be interior to V);
///   r_max = V.max_abs()    when r_max is 0 (never valid: r_max must be positive).
/// The scalar defaults (R, N, H, grid_step, sublevels, mrpi_epsilon, ball_sides) are the
/// member initialisers above. Fields already set are left alone.
void fill_defaults(Problem& p);

/// The largest state dimension a problem may have (docs/problem-file.md "Validation"). The
/// toolkit's exact sets are practical up to about 6 states (examples/six_state.yaml, with 104
/// vertices; a 7-state chain already needs hulls of millions of facets in the metrics), and
/// validation's exact linear algebra stays fast well beyond; 12 leaves room for experiments
/// without letting a small file (n = 150, n = 2000 through YAML aliases) keep the problem
/// check busy for minutes.
inline constexpr long kMaxStates = 12;
/// The largest simulation length mpc.N (every run keeps its steps), prediction horizon mpc.H
/// (the exact Pre recursion runs H times) and evaluation.ball_sides (B(δ)'s polygon: at 4096
/// sides its area is within 4·10⁻⁷ of the disc's, so more change no reported digit).
inline constexpr long kMaxSimulationSteps = 200000;
inline constexpr long kMaxHorizon = 1000;
inline constexpr long kMaxBallSides = 4096;

/// Checks the semantic conditions listed in the header comment (the full list, with the
/// key path each one reports, is in docs/problem-file.md "Validation"). Throws InputError
/// with the key path (e.g. "plant.k_m") of the offending entry; p.source_file is the file
/// part of the message (omitted when empty). Exact wherever the question is exact: Schur
/// stability by Schur–Cohn on the exact characteristic polynomial, emptiness/boundedness
/// of polytopes by exact LP, definiteness by exact LDLᵀ.
void validate_problem(const Problem& p);

}  // namespace tubecert
