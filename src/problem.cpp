// The Problem type: small members, defaults and semantic validation (see problem.h).
#include "tubecert/problem.h"

#include <fmt/format.h>

#include <stdexcept>

#include "tubecert/exact/charpoly.h"
#include "tubecert/geometry/lp.h"
#include "tubecert/io/user_number.h"
#include "tubecert/limits.h"

namespace tubecert {

std::string input_error_message(const std::string& file, const std::string& key, const std::string& expected,
                                const std::string& got) {
  std::string msg;
  if (!file.empty()) msg += io::printable(file, 200) + ": ";
  if (!key.empty()) msg += io::printable(key, 200) + ": ";
  msg += "expected " + expected + ", got " + io::printable(got, 200);  // a user's bytes, shown safely
  return msg;
}

InputError::InputError(std::string file, std::string key, std::string expected, std::string got)
    : Error(ErrorKind::BadInput, input_error_message(file, key, expected, got), file, key),  // copies: the
      // message is formed from file and key in the same call
      expected_(std::move(expected)),
      got_(std::move(got)) {}

Rational Interval::max_abs() const {
  Rational a = abs(lo), b = abs(hi);
  return a > b ? a : b;
}

bool HalfspaceSet::contains(const QVector& x) const {
  for (Eigen::Index i = 0; i < A.rows(); ++i)
    if (A.row(i).dot(x) > b(i)) return false;
  return true;
}

HalfspaceSet HalfspaceSet::from_box(const QVector& lo, const QVector& hi) {
  if (lo.size() != hi.size())
    throw std::invalid_argument("HalfspaceSet::from_box: lo and hi differ in length");
  const Eigen::Index n = lo.size();
  HalfspaceSet s;
  s.A = QMatrix::Zero(2 * n, n);
  s.b = QVector(2 * n);
  for (Eigen::Index i = 0; i < n; ++i) {
    s.A(i, i) = 1;
    s.b(i) = hi(i);
    s.A(n + i, i) = -1;
    s.b(n + i) = -lo(i);
  }
  s.box_lo = lo;
  s.box_hi = hi;
  return s;
}

FilterSpec FilterSpec::first_order(const Rational& omega) {
  // (M7): u_a(k) = (1−ω) u_a(k−1) + ω v(k), realised with s(k) = u_a(k−1):
  //   s(k+1) = u_a(k) = (1−ω) s(k) + ω v(k),  u_a(k) = (1−ω) s(k) + ω v(k).
  FilterSpec f;
  f.kind = Kind::FirstOrder;
  f.omega = omega;
  f.Ac = QMatrix::Constant(1, 1, Rational(1) - omega);
  f.bc = QVector::Constant(1, omega);
  f.cc = QVector::Constant(1, Rational(1) - omega);
  f.dc = omega;
  return f;
}

QMatrix Problem::A_m() const {
  if (b.size() != A.rows() || k_m.size() != A.cols())
    throw std::invalid_argument("Problem::A_m: b or k_m does not match A");
  QMatrix Am = A;
  for (Eigen::Index i = 0; i < A.rows(); ++i)
    for (Eigen::Index j = 0; j < A.cols(); ++j) Am(i, j) -= b(i) * k_m(j);
  return Am;
}

Rational Problem::L_theta() const {
  // (M2): Σ_i max(|θ_i,min|, |θ_i,max|)
  if (theta_lo.size() != theta_hi.size())
    throw std::invalid_argument("Problem::L_theta: theta_lo and theta_hi differ in length");
  Rational sum = 0;
  for (Eigen::Index i = 0; i < theta_lo.size(); ++i) sum += Interval{theta_lo(i), theta_hi(i)}.max_abs();
  return sum;
}

Rational Problem::L_xi() const { return Xi.max_abs(); }  // (M2)


// ---------------------------------------------------------------------------------------
// Exact helpers (private).
namespace {

std::string num(const Rational& q) { return to_decimal_string(q, 10); }

std::string vec_str(const QVector& v) {
  std::string s = "[";
  for (Eigen::Index i = 0; i < v.size(); ++i) s += (i ? ", " : "") + num(v(i));
  return s + "]";
}

std::string shape(const QMatrix& m) { return fmt::format("a {}×{} matrix", m.rows(), m.cols()); }
std::string length(const QVector& v) { return fmt::format("length {}", v.size()); }

/// Rank by fraction-exact Gaussian elimination.
Eigen::Index exact_rank(QMatrix M) {
  Eigen::Index rank = 0;
  for (Eigen::Index col = 0; col < M.cols() && rank < M.rows(); ++col) {
    check_time_limit("an exact rank (column " + std::to_string(col + 1) + " of " + std::to_string(M.cols()) + ")");
    Eigen::Index piv = -1;
    for (Eigen::Index r = rank; r < M.rows(); ++r)
      if (M(r, col) != 0) {
        piv = r;
        break;
      }
    if (piv < 0) continue;
    M.row(piv).swap(M.row(rank));
    for (Eigen::Index r = rank + 1; r < M.rows(); ++r) {
      if (M(r, col) == 0) continue;
      const Rational f = M(r, col) / M(rank, col);
      for (Eigen::Index c = col; c < M.cols(); ++c) M(r, c) -= f * M(rank, c);
    }
    ++rank;
  }
  return rank;
}

/// Solves M x = rhs exactly; std::nullopt when M is singular.
std::optional<QVector> exact_solve(QMatrix M, QVector rhs) {
  const Eigen::Index n = M.rows();
  for (Eigen::Index col = 0; col < n; ++col) {
    Eigen::Index piv = -1;
    for (Eigen::Index r = col; r < n; ++r)
      if (M(r, col) != 0) {
        piv = r;
        break;
      }
    if (piv < 0) return std::nullopt;
    M.row(piv).swap(M.row(col));
    std::swap(rhs(piv), rhs(col));
    for (Eigen::Index r = 0; r < n; ++r) {
      if (r == col || M(r, col) == 0) continue;
      const Rational f = M(r, col) / M(col, col);
      for (Eigen::Index c = col; c < n; ++c) M(r, c) -= f * M(col, c);
      rhs(r) -= f * rhs(col);
    }
  }
  QVector x(n);
  for (Eigen::Index i = 0; i < n; ++i) x(i) = rhs(i) / M(i, i);
  return x;
}

bool all_zero(const QMatrix& M) {
  for (Eigen::Index i = 0; i < M.rows(); ++i)
    for (Eigen::Index j = 0; j < M.cols(); ++j)
      if (M(i, j) != 0) return false;
  return true;
}

bool is_symmetric(const QMatrix& M) {
  if (M.rows() != M.cols()) return false;
  for (Eigen::Index i = 0; i < M.rows(); ++i)
    for (Eigen::Index j = i + 1; j < M.cols(); ++j)
      if (M(i, j) != M(j, i)) return false;
  return true;
}

/// Exact definiteness of a symmetric matrix by symmetric Gaussian elimination (LDLᵀ without
/// pivoting). Positive definite iff every pivot is > 0 (Sylvester). Positive semidefinite iff
/// every pivot is >= 0 and a zero pivot has a zero remaining row (a PSD matrix with a zero
/// diagonal entry has that whole row zero).
bool is_positive_semidefinite(QMatrix M, bool strict) {
  const Eigen::Index n = M.rows();
  for (Eigen::Index k = 0; k < n; ++k) {
    if (M(k, k) < 0) return false;
    if (M(k, k) == 0) {
      if (strict) return false;
      for (Eigen::Index j = k + 1; j < n; ++j)
        if (M(k, j) != 0) return false;
      continue;
    }
    for (Eigen::Index i = k + 1; i < n; ++i) {
      if (M(i, k) == 0) continue;
      const Rational f = M(i, k) / M(k, k);
      for (Eigen::Index j = k; j < n; ++j) M(i, j) -= f * M(k, j);
    }
  }
  return true;
}

// ---- exact LPs (tubecert::lp_feasible: cddlib's GMP-rational simplex, serialised) -----

/// True iff the rows of A positively span R^n, i.e. {d : A d ≤ 0} = {0}, i.e. every
/// non-empty {x : A x ≤ b} is bounded. Criterion: rank A = n and some λ > 0 has Aᵀλ = 0
/// (scaled: λ ≥ 1), an exact LP feasibility question.
bool positively_spanning(const QMatrix& A) {
  const Eigen::Index m = A.rows(), n = A.cols();
  if (exact_rank(A) < n) return false;
  // Variables λ ∈ R^m:  −λ_i ≤ −1,  Aᵀλ ≤ 0,  −Aᵀλ ≤ 0.
  QMatrix G = QMatrix::Zero(m + 2 * n, m);
  QVector h = QVector::Zero(m + 2 * n);
  for (Eigen::Index i = 0; i < m; ++i) {
    G(i, i) = -1;
    h(i) = -1;
  }
  for (Eigen::Index j = 0; j < n; ++j)
    for (Eigen::Index i = 0; i < m; ++i) {
      G(m + j, i) = A(i, j);
      G(m + n + j, i) = -A(i, j);
    }
  return lp_feasible(G, h);
}

// ---- the checks ------------------------------------------------------------------------

class Checker {
 public:
  explicit Checker(const Problem& p) : p_(p), n_(p.A.rows()) {}

  [[noreturn]] void fail(const std::string& key, const std::string& expected,
                         const std::string& got) const {
    throw InputError(p_.source_file, key, expected, got);
  }

  /// The weights the tube MPCs can use (docs/problem-file.md, "mpc"). Q ⪰ 0 must make
  /// (A_m, Q) observable: with A_m Schur stable, the nominal cost Σ x̄ᵢᵀQx̄ᵢ + R vᵢ² + x̄_HᵀP_f x̄_H
  /// is strictly convex in the tube problem's x̄0 exactly then (an unobservable direction is in
  /// the kernel of P_f as well, so the cost does not see it: Q = 0 is the extreme case). And
  /// R / max_i Q_ii must be at most 10^10: above it the QP's Hessian, R on the inputs against
  /// Q's part on x̄0, is too ill-conditioned for the solver (the reference example fails from
  /// about 10^14). No lower limit: the Riccati solver and the QPs work down to the smallest R.
  void check_mpc_weights(const QMatrix& Am) const {
    QMatrix O(n_ * n_, n_);
    QMatrix QA = p_.Q;
    for (Eigen::Index k = 0; k < n_; ++k) {
      O.middleRows(k * n_, n_) = QA;
      if (k + 1 < n_) QA = QA * Am;
    }
    const Eigen::Index rank = exact_rank(O);
    if (rank < n_)
      fail("mpc.Q",
           "a weight with (A_m, Q) observable, rank [Q; Q A_m; ...; Q A_m^(n-1)] = n (the tube MPCs' cost must be "
           "strictly convex in the nominal start x̄0; e.g. Q positive definite)",
           fmt::format("rank {} of {}{}", rank, n_, all_zero(p_.Q) ? " (Q = 0)" : ""));
    Rational qmax(0);
    for (Eigen::Index i = 0; i < n_; ++i) qmax = std::max(qmax, p_.Q(i, i));
    if (p_.R > Rational(10000000000) * qmax)
      fail("mpc.R",
           fmt::format("a number at most 1e10 times the largest diagonal entry of mpc.Q ({}), so that the MPC "
                       "QPs stay well-conditioned (docs/problem-file.md)",
                       num(qmax)),
           num(p_.R));
  }

  void vector_length(const QVector& v, Eigen::Index len, const std::string& key) const {
    if (v.size() != len) fail(key, fmt::format("a vector of length {}", len), length(v));
  }

  void square(const QMatrix& M, Eigen::Index size, const std::string& key) const {
    if (M.rows() != size || M.cols() != size) fail(key, fmt::format("a {0}×{0} matrix", size), shape(M));
  }

  /// An H-polytope in R^n (or a box): the right shape, non-empty, bounded; `origin` says
  /// what is required of 0: interior (X), member (W), or nothing.
  enum class Origin { Interior, Member };
  void polytope(const HalfspaceSet& S, Eigen::Index dim, const std::string& key, Origin origin) const {
    if (S.box_lo || S.box_hi) {
      if (!S.box_lo || !S.box_hi) fail(key, "a box with both lo and hi", "only one of them");
      vector_length(*S.box_lo, dim, key + ".lo");
      vector_length(*S.box_hi, dim, key + ".hi");
      for (Eigen::Index i = 0; i < dim; ++i)
        if ((*S.box_lo)(i) > (*S.box_hi)(i))
          fail(key, "a box with lo <= hi in every coordinate",
               fmt::format("lo[{0}] = {1} > hi[{0}] = {2}", i, num((*S.box_lo)(i)), num((*S.box_hi)(i))));
    }
    if (S.A.rows() == 0) fail(key + ".A", "at least one inequality", "none");
    if (S.A.cols() != dim)
      fail(key + ".A", fmt::format("a matrix with {} columns (one per state)", dim), shape(S.A));
    if (S.b.size() != S.A.rows())
      fail(key + ".b", fmt::format("a vector of length {} (one entry per row of A)", S.A.rows()), length(S.b));
    for (Eigen::Index i = 0; i < S.A.rows(); ++i) {
      if (all_zero(S.A.row(i)) && S.b(i) < 0)
        fail(key, "a non-empty set", fmt::format("row {} reads 0 <= {}", i, num(S.b(i))));
    }
    if (!lp_feasible(S.A, S.b)) fail(key, "a non-empty set", "an empty set (the inequalities A x <= b are infeasible; exact LP)");
    if (!positively_spanning(S.A))
      fail(key, "a bounded set", "an unbounded set (the rows of A do not positively span the space; exact LP)");
    for (Eigen::Index i = 0; i < S.A.rows(); ++i) {
      const bool zero_row = all_zero(S.A.row(i));
      if (origin == Origin::Interior && !zero_row && S.b(i) <= 0)
        fail(key, "the origin in the interior of the set (docs/method.md §1)",
             fmt::format("inequality {} of A x <= b has b[{}] = {} <= 0 (0 is not interior)", i, i, num(S.b(i))));
      if (origin == Origin::Member && S.b(i) < 0)
        fail(key, "a set containing the origin (docs/method.md §3)",
             fmt::format("inequality {} of A x <= b has b[{}] = {} < 0 (0 is outside)", i, i, num(S.b(i))));
    }
  }

  void input_interval(const Interval& I, const std::string& key) const {
    if (I.lo > I.hi) fail(key, "an interval with lo <= hi", fmt::format("[{}, {}]", num(I.lo), num(I.hi)));
    if (!(I.lo < 0 && 0 < I.hi))
      fail(key, "an interval with 0 in its interior (lo < 0 < hi; docs/method.md §1)",
           fmt::format("[{}, {}]", num(I.lo), num(I.hi)));
  }

  bool in_X(const QVector& x) const { return p_.X.contains(x); }

  /// The floor of mpc.mrpi_epsilon (docs/problem-file.md "Validation"): ε >= 2^-52 r, r the
  /// half-width of the largest cube about the origin inside X (r = min_i b_i / ‖a_i‖₁, exact;
  /// 2 on the reference example, so the floor is 4.4e-16 there). Z reaches the controllers'
  /// double-precision QPs and runs through X ⊖ Z and the input bounds, whose offsets lie at X's
  /// scale, where doubles of magnitude r are 2^-53 r to 2^-52 r apart: a finer precision of Z is
  /// below what they resolve, while the number s of mRPI terms, and the exact sum's cost, keep
  /// growing like log ε / log ρ(A_K) (ε = 1e-300 on the reference: s = 344, minutes of exact
  /// Minkowski sums). The floor scales with the units of X, as ε does.
  void mrpi_epsilon_floor() const {
    constexpr int kMrpiEpsilonFloorBits = 52;  // the double's fraction bits: 2^-52 is its relative spacing
    Rational r = -1;
    for (Eigen::Index i = 0; i < p_.X.A.rows(); ++i) {
      Rational l1 = 0;
      for (Eigen::Index j = 0; j < p_.X.A.cols(); ++j) l1 += abs(p_.X.A(i, j));
      if (l1 == 0) continue;  // 0 <= b_i: no constraint
      const Rational ri = p_.X.b(i) / l1;
      if (r < 0 || ri < r) r = ri;
    }
    if (r <= 0) return;  // X is validated before: bounded with 0 interior, so r > 0 here
    Rational least = r;
    for (int k = 0; k < kMrpiEpsilonFloorBits; ++k) least /= 2;
    if (p_.mrpi_epsilon < least)
      fail("mpc.mrpi_epsilon",
           fmt::format("a number at least {} = 2^-52 · {}, the half-width of the largest cube about the origin "
                       "inside constraints.X (a finer precision of Z (M20) is below what a double resolves at "
                       "X's scale, and every halving of ε costs more exact mRPI terms)",
                       to_decimal_string(least, 3), num(r)),
           num(p_.mrpi_epsilon));
  }

  void run() const {
    const Problem& p = p_;
    // ---- plant (M1), (M3), (M4)
    if (p.A.rows() == 0 || p.A.rows() != p.A.cols())
      fail("plant.A", "a non-empty square matrix", shape(p.A));
    if (n_ > kMaxStates)
      fail("plant.A", fmt::format("at most {} states (the toolkit's limit: docs/problem-file.md)", kMaxStates),
           fmt::format("n = {}", n_));
    vector_length(p.b, n_, "plant.b");
    vector_length(p.c, n_, "plant.c");
    vector_length(p.k_m, n_, "plant.k_m");
    {
      QMatrix ctrb(n_, n_);
      QVector col = p.b;
      for (Eigen::Index j = 0; j < n_; ++j) {
        ctrb.col(j) = col;
        col = p.A * col;
      }
      const Eigen::Index r = exact_rank(ctrb);
      if (r < n_)
        fail("plant.b", fmt::format("(A, b) controllable (rank [b, Ab, …, A^{}b] = {}; docs/method.md §1)", n_ - 1, n_),
             fmt::format("rank {}", r));
    }
    const QMatrix Am = p.A_m();
    if (!is_schur_stable(Am)) {
      const bool km_zero = all_zero(p.k_m);
      fail(km_zero ? "plant.A" : "plant.k_m",
           "A_m = A − b k_mᵀ Schur stable, all eigenvalues strictly inside the unit circle (M3)",
           fmt::format("a matrix that is not (exact Schur–Cohn test; spectral radius ≈ {:.6g})",
                       spectral_radius_double(Am)));
    }
    {
      // k_g = 1 / (cᵀ (I − A_m)⁻¹ b) (M4) must exist. I − A_m is invertible since A_m is Schur.
      auto x = exact_solve(QMatrix::Identity(n_, n_) - Am, p.b);
      if (!x || p.c.dot(*x) == 0)
        fail("plant.c", "cᵀ(I − A_m)⁻¹b ≠ 0 so that k_g of (M4) exists", "cᵀ(I − A_m)⁻¹b = 0");
    }

    // ---- constraints
    polytope(p.X, n_, "constraints.X", Origin::Interior);
    input_interval(p.U, "constraints.U");
    input_interval(p.V, "constraints.V");

    // ---- uncertainty (M2)
    vector_length(p.theta_lo, n_, "uncertainty.theta.lo");
    vector_length(p.theta_hi, n_, "uncertainty.theta.hi");
    for (Eigen::Index i = 0; i < n_; ++i)
      if (p.theta_lo(i) > p.theta_hi(i))
        fail("uncertainty.theta", "a box with lo <= hi in every coordinate",
             fmt::format("lo[{0}] = {1} > hi[{0}] = {2}", i, num(p.theta_lo(i)), num(p.theta_hi(i))));
    if (p.Xi.lo > p.Xi.hi)
      fail("uncertainty.xi", "an interval with lo <= hi", fmt::format("[{}, {}]", num(p.Xi.lo), num(p.Xi.hi)));
    vector_length(p.theta_true, n_, "uncertainty.theta_true");
    for (Eigen::Index i = 0; i < n_; ++i)
      if (p.theta_true(i) < p.theta_lo(i) || p.theta_true(i) > p.theta_hi(i))
        fail(fmt::format("uncertainty.theta_true[{}]", i), "a value inside Θ (uncertainty.theta)",
             fmt::format("{} outside [{}, {}]", num(p.theta_true(i)), num(p.theta_lo(i)), num(p.theta_hi(i))));
    if (p.xi_true < p.Xi.lo || p.xi_true > p.Xi.hi)
      fail("uncertainty.xi_true", "a value inside Ξ (uncertainty.xi)",
           fmt::format("{} outside [{}, {}]", num(p.xi_true), num(p.Xi.lo), num(p.Xi.hi)));

    // ---- ℓ1 layer
    filter(p.filter);
    vector_length(p.rho_hat0, n_ + 1, "l1.rho_hat0");
    for (Eigen::Index i = 0; i <= n_; ++i) {
      const Rational lo = i < n_ ? p.theta_lo(i) : p.Xi.lo, hi = i < n_ ? p.theta_hi(i) : p.Xi.hi;
      if (p.rho_hat0(i) < lo || p.rho_hat0(i) > hi)
        fail(fmt::format("l1.rho_hat0[{}]", i), "an initial estimate inside Θ×Ξ (M5)",
             fmt::format("{} outside [{}, {}]", num(p.rho_hat0(i)), num(lo), num(hi)));
    }
    square(p.lyap_R, n_, "l1.lyapunov_R");
    if (!is_symmetric(p.lyap_R)) fail("l1.lyapunov_R", "a symmetric matrix (M11)", "a non-symmetric one");
    if (!is_positive_semidefinite(p.lyap_R, /*strict=*/true))
      fail("l1.lyapunov_R", "a positive definite matrix (M11)", "a matrix that is not positive definite (exact LDLᵀ)");
    vector_length(p.cbar, n_, "l1.cbar");
    if (p.cbar(0) != 1)
      fail("l1.cbar", "a monic polynomial (leading coefficient 1; M16)", fmt::format("leading coefficient {}", num(p.cbar(0))));
    if (!is_schur_polynomial(p.cbar))
      fail("l1.cbar", "all roots of c̄ strictly inside the unit circle (M16)",
           "a polynomial with a root on or outside it (exact Schur–Cohn test)");

    // ---- MPC layer
    square(p.Q, n_, "mpc.Q");
    if (!is_symmetric(p.Q)) fail("mpc.Q", "a symmetric matrix", "a non-symmetric one");
    if (!is_positive_semidefinite(p.Q, /*strict=*/false))
      fail("mpc.Q", "a positive semidefinite matrix", "a matrix with a negative eigenvalue (exact LDLᵀ)");
    if (p.R <= 0) fail("mpc.R", "a positive number", num(p.R));
    check_mpc_weights(p.A_m());
    // Upper bounds: every run keeps its N steps, and the exact Pre recursion runs H times.
    if (p.N < 1 || p.N > kMaxSimulationSteps)
      fail("mpc.N", fmt::format("an integer from 1 to {} (every run keeps its steps)", kMaxSimulationSteps),
           std::to_string(p.N));
    if (p.H < 1 || p.H > kMaxHorizon)
      fail("mpc.H", fmt::format("an integer from 1 to {} (the exact Pre recursion (M24) runs H times)", kMaxHorizon),
           std::to_string(p.H));
    if (p.mrpi_epsilon <= 0) fail("mpc.mrpi_epsilon", "a positive number (M20)", num(p.mrpi_epsilon));
    mrpi_epsilon_floor();

    // ---- evaluation
    if (p.grid_step <= 0) fail("evaluation.grid_step", "a positive number", num(p.grid_step));
    if (p.sublevels.empty()) fail("evaluation.sublevels", "a non-empty list", "an empty list");
    for (std::size_t i = 0; i < p.sublevels.size(); ++i) {
      if (p.sublevels[i] <= 0)
        fail(fmt::format("evaluation.sublevels[{}]", i), "a positive number (M23)", num(p.sublevels[i]));
      if (i > 0 && p.sublevels[i] <= p.sublevels[i - 1])
        fail(fmt::format("evaluation.sublevels[{}]", i), "strictly increasing levels",
             fmt::format("{} after {}", num(p.sublevels[i]), num(p.sublevels[i - 1])));
    }
    if (p.ball_sides < 3 || p.ball_sides > kMaxBallSides)
      fail("evaluation.ball_sides",
           fmt::format("an integer from 3 to {} (M22; with {} sides the polygon's area is within 4e-7 of the disc's)",
                       kMaxBallSides, kMaxBallSides),
           std::to_string(p.ball_sides));
    if (p.trajectory_x0) {
      vector_length(*p.trajectory_x0, n_, "evaluation.trajectory_x0");
      if (!in_X(*p.trajectory_x0))
        fail("evaluation.trajectory_x0", "an initial state inside X", vec_str(*p.trajectory_x0) + " outside X");
    }

    // ---- disturbance
    if (p.r_max <= 0) fail("disturbance.r_max", "a positive number (M21b)", num(p.r_max));
    if (p.W_given) polytope(*p.W_given, n_, "disturbance.W", Origin::Member);
    if (p.W_l1_given) polytope(*p.W_l1_given, n_, "disturbance.W_l1", Origin::Member);
    if (p.E_u_given && p.E_u_given->lo > p.E_u_given->hi)
      fail("disturbance.E_u", "an interval with lo <= hi",
           fmt::format("[{}, {}]", num(p.E_u_given->lo), num(p.E_u_given->hi)));
  }

  void filter(const FilterSpec& f) const {
    std::string key = f.kind == FilterSpec::Kind::FirstOrder ? "l1.filter.first_order" : "l1.filter.state_space";
    if (f.kind == FilterSpec::Kind::FirstOrder) {
      // (M7): the pole is 1 − ω, stable iff |1 − ω| < 1 iff 0 < ω < 2.
      if (!(f.omega > 0 && f.omega < 2))
        fail(key + ".omega", "0 < ω < 2 (the filter pole 1 − ω strictly inside the unit circle; M7)", num(f.omega));
      const FilterSpec ref = FilterSpec::first_order(f.omega);
      if (f.Ac != ref.Ac || f.bc != ref.bc || f.cc != ref.cc || f.dc != ref.dc)
        fail(key, "the realisation FilterSpec::first_order(omega) (M7)", "different matrices");
    }
    const Eigen::Index k = f.Ac.rows();
    if (k == 0 || f.Ac.cols() != k) fail(key + ".A", "a non-empty square matrix", shape(f.Ac));
    vector_length(f.bc, k, key + ".b");
    vector_length(f.cc, k, key + ".c");
    if (!is_schur_stable(f.Ac))
      fail(key + ".A", "a Schur stable filter matrix A_c (C(z) BIBO stable; M6)",
           fmt::format("a matrix that is not (exact Schur–Cohn test; spectral radius ≈ {:.6g})",
                       spectral_radius_double(f.Ac)));
    // C(1) = c_cᵀ (I − A_c)⁻¹ b_c + d_c must be exactly 1 (M6). I − A_c is invertible (Schur).
    auto x = exact_solve(QMatrix::Identity(k, k) - f.Ac, f.bc);
    const Rational c1 = f.cc.dot(*x) + f.dc;
    if (c1 != 1) fail(key, "a filter with unit DC gain C(1) = 1 (M6)", "C(1) = " + to_exact_string(c1));
  }

 private:
  const Problem& p_;
  Eigen::Index n_;
};

}  // namespace

void fill_defaults(Problem& p) {
  const Eigen::Index n = p.A.rows();
  if (p.c.size() == 0 && n > 0) {
    p.c = QVector::Zero(n);
    p.c(0) = 1;
  }
  if (p.k_m.size() == 0) p.k_m = QVector::Zero(n);
  if (p.rho_hat0.size() == 0) p.rho_hat0 = QVector::Zero(n + 1);
  if (p.Q.size() == 0) p.Q = QMatrix::Identity(n, n);
  if (p.lyap_R.size() == 0) p.lyap_R = QMatrix::Identity(n, n);
  if (p.cbar.size() == 0 && n > 0) {
    p.cbar = QVector::Zero(n);
    p.cbar(0) = 1;
  }
  if (p.V.lo == 0 && p.V.hi == 0) p.V = p.U;
  if (p.r_max == 0) p.r_max = p.V.max_abs();
}

void validate_problem(const Problem& p) {
  const LimitStage stage("the problem check");  // under --time-limit like every stage
  Checker(p).run();
}

}  // namespace tubecert
