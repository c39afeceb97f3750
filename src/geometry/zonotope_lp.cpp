// Membership in Z or P ⊕ Z by linear programming, exact verdicts (include/tubecert/geometry/zonotope_lp.h).
#include "tubecert/geometry/zonotope_lp.h"

#include <fmt/core.h>

#include <Eigen/LU>
#include <Eigen/QR>
#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <stdexcept>

#include "tubecert/exact/linear_algebra.h"
#include "tubecert/limits.h"

// The engines behind ZonotopeMembership (geometry/zonotope_membership.h), the public interface:
// namespace geometry_detail, for the library and its tests.
namespace tubecert::geometry_detail {

namespace {

template <class T>
using Mat = Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic>;
template <class T>
using Vec = Eigen::Matrix<T, Eigen::Dynamic, 1>;

// ---- a bounded-variable primal simplex, in double or in exact rationals -----------------------
//   minimise cᵀz  subject to  M z = b,  l <= z <= u   (every bound finite, l <= u).
// Revised form with the m×m basis inverted afresh at each pivot (m is n or n + 1 here, at most a
// handful) and the basic values recomputed from the nonbasic ones, so that nothing drifts in
// double. Phase 1 starts from artificial columns ±e_i, each capped at its starting value (the
// capped problem still reaches 0 when the system is feasible). Entering variable by Dantzig's
// rule, by Bland's (smallest index, ties in the ratio test by smallest index) once 2m + 5
// degenerate pivots have come in a row: in exact arithmetic this terminates.

template <class T>
struct BoundedLp {
  Mat<T> M;
  Vec<T> b, l, u, c;
};

enum class SimplexStatus { kOptimal, kInfeasible, kFailed };

template <class T>
struct SimplexOutcome {
  SimplexStatus status = SimplexStatus::kFailed;
  Vec<T> z;   // the structural values
  Vec<T> pi;  // the duals of the final basis (phase 2)
};

struct DoubleArith {
  using T = double;
  static constexpr bool kExact = false;
  static constexpr double kPivotTol = 1e-11, kDualTol = 1e-10, kFeasTol = 1e-9;
  static std::optional<Mat<double>> inverse(const Mat<double>& B) {
    Eigen::PartialPivLU<Mat<double>> lu(B);
    if (!(lu.rcond() > 1e-13)) return std::nullopt;
    return Mat<double>(lu.inverse());
  }
  static bool is_zero(double x) { return x == 0; }
  static double abs(double x) { return std::abs(x); }
  static void check_time() {}
  static void times(const Mat<double>& M, const Vec<double>& z, Vec<double>& out) { out.noalias() = M * z; }
  static void transpose_times(const Mat<double>& M, const Vec<double>& v, Vec<double>& out) { out.noalias() = M.transpose() * v; }
};

struct ExactArith {
  using T = Rational;
  static constexpr bool kExact = true;
  static inline const Rational kPivotTol = 0, kDualTol = 0, kFeasTol = 0;
  static std::optional<QMatrix> inverse(const QMatrix& B) { return exact::inverse(B); }
  static bool is_zero(const Rational& x) { return sgn(x) == 0; }
  static Rational abs(const Rational& x) { return ::abs(x); }
  static void check_time() { check_time_limit("the exact simplex of a zonotope membership"); }
  // The products with the zero entries skipped (most of z is 0 or ±1, M has a 0/1 row).
  static void times(const QMatrix& M, const QVector& z, QVector& out) {
    out = QVector::Zero(M.rows());
    for (Eigen::Index j = 0; j < M.cols(); ++j) {
      if (sgn(z(j)) == 0) continue;
      for (Eigen::Index i = 0; i < M.rows(); ++i)
        if (sgn(M(i, j)) != 0) out(i) += M(i, j) * z(j);
    }
  }
  static void transpose_times(const QMatrix& M, const QVector& v, QVector& out) {
    out.resize(M.cols());
    for (Eigen::Index j = 0; j < M.cols(); ++j) {
      Rational s = 0;
      for (Eigen::Index i = 0; i < M.rows(); ++i)
        if (sgn(M(i, j)) != 0 && sgn(v(i)) != 0) s += M(i, j) * v(i);
      out(j) = s;
    }
  }
};

template <class Arith>
SimplexOutcome<typename Arith::T> bounded_simplex(const BoundedLp<typename Arith::T>& lp, const std::vector<char>& start_upper,
                                                  std::int64_t max_pivots) {
  using T = typename Arith::T;
  const Eigen::Index m = lp.M.rows(), N = lp.M.cols(), NT = N + m;
  std::vector<T> lo(NT), hi(NT), z(NT), cost(NT, T(0));
  std::vector<int> art_sign(m, 1);
  std::vector<char> basic(NT, 0), upper(NT, 0);
  std::vector<Eigen::Index> basis(m);
  for (Eigen::Index j = 0; j < N; ++j) {
    lo[j] = lp.l(j);
    hi[j] = lp.u(j);
    upper[j] = !start_upper.empty() && start_upper[j];
    z[j] = upper[j] ? hi[j] : lo[j];
  }
  for (Eigen::Index i = 0; i < m; ++i) {
    T r = lp.b(i);
    for (Eigen::Index j = 0; j < N; ++j)
      if (!Arith::is_zero(z[j]) && !Arith::is_zero(lp.M(i, j))) r -= lp.M(i, j) * z[j];
    art_sign[i] = r < 0 ? -1 : 1;
    z[N + i] = Arith::abs(r);
    lo[N + i] = 0;
    hi[N + i] = z[N + i];
    basis[i] = N + i;
    basic[N + i] = 1;
    cost[N + i] = 1;
  }
  auto column = [&](Eigen::Index j) -> Vec<T> {
    if (j < N) return lp.M.col(j);
    Vec<T> e = Vec<T>::Zero(m);
    e(j - N) = art_sign[j - N];
    return e;
  };
  SimplexOutcome<T> out;
  std::int64_t pivots = 0;
  Vec<T> pi(m), xB(m), rhs(m), w(m), zN(N), price(N);
  Mat<T> B(m, m);
  for (int phase = 1; phase <= 2; ++phase) {
    if (phase == 2) {
      for (Eigen::Index j = 0; j < N; ++j) cost[j] = lp.c(j);
      for (Eigen::Index i = 0; i < m; ++i) {
        cost[N + i] = 0;
        hi[N + i] = 0;
        if (!basic[N + i]) z[N + i] = 0, upper[N + i] = 0;
      }
    }
    int degenerate = 0;
    bool bland = false;
    for (;;) {
      if (++pivots > max_pivots) return out;  // kFailed
      if ((pivots & 15) == 0) Arith::check_time();
      for (Eigen::Index i = 0; i < m; ++i) B.col(i) = column(basis[i]);
      const auto Binv = Arith::inverse(B);
      if (!Binv) return out;
      for (Eigen::Index j = 0; j < N; ++j) zN(j) = basic[j] ? T(0) : z[j];
      Arith::times(lp.M, zN, rhs);
      rhs = lp.b - rhs;
      for (Eigen::Index i = 0; i < m; ++i) {
        const Eigen::Index j = N + i;
        if (!basic[j] && !Arith::is_zero(z[j])) rhs(i) -= art_sign[i] > 0 ? T(z[j]) : T(-z[j]);
      }
      xB = (*Binv) * rhs;
      Vec<T> cB(m);
      for (Eigen::Index i = 0; i < m; ++i) z[basis[i]] = xB(i), cB(i) = cost[basis[i]];
      pi = Binv->transpose() * cB;
      // Pricing: the improving nonbasic variables, the best first (Dantzig) or by index (Bland).
      Arith::transpose_times(lp.M, pi, price);
      std::vector<std::pair<T, Eigen::Index>> candidates;
      for (Eigen::Index j = 0; j < NT; ++j) {
        if (basic[j] || !(lo[j] < hi[j])) continue;
        const T d = cost[j] - (j < N ? T(price(j)) : art_sign[j - N] > 0 ? T(pi(j - N)) : T(-pi(j - N)));
        const bool improving = upper[j] ? d > Arith::kDualTol : d < -Arith::kDualTol;
        if (improving) candidates.emplace_back(Arith::abs(d), j);
      }
      if (candidates.empty()) break;  // optimal for this phase
      if (!bland) {
        // The largest first, the others after it in index order.
        const auto best = std::max_element(candidates.begin(), candidates.end(),
                                           [](const auto& x, const auto& y) { return x.first < y.first; });
        std::rotate(candidates.begin(), best, best + 1);
      }
      // A bound flip keeps the basis, so the reduced costs stay valid: the candidates flip one
      // after the other (x_B updated) until one changes the basis.
      for (const auto& cand : candidates) {
        const Eigen::Index enter = cand.second;
        // Ratio test: the entering variable moves by θ in direction dir, x_B by −θ dir w.
        w = (*Binv) * column(enter);
        const int dir = upper[enter] ? -1 : 1;
        T theta = hi[enter] - lo[enter];
        Eigen::Index leave = -1;
        bool leave_upper = false;
        T leave_pivot = 0;
        for (Eigen::Index i = 0; i < m; ++i) {
          const T delta = dir > 0 ? T(w(i)) : T(-w(i));
          T ratio;
          bool to_upper;
          const Eigen::Index k = basis[i];
          if (delta > Arith::kPivotTol) ratio = (xB(i) - lo[k]) / delta, to_upper = false;
          else if (delta < -Arith::kPivotTol) ratio = (hi[k] - xB(i)) / (-delta), to_upper = true;
          else continue;
          if (ratio < 0) ratio = 0;
          const T ap = Arith::abs(delta);
          bool take;
          if (ratio < theta) take = true;
          else if (ratio == theta && leave >= 0) take = bland ? k < basis[leave] : ap > leave_pivot;
          else take = false;
          if (take) theta = ratio, leave = i, leave_upper = to_upper, leave_pivot = ap;
        }
        if (leave < 0) {
          upper[enter] = !upper[enter];
          z[enter] = upper[enter] ? hi[enter] : lo[enter];
          for (Eigen::Index i = 0; i < m; ++i) xB(i) -= (dir > 0 ? T(w(i)) : T(-w(i))) * theta;
          continue;
        }
        const Eigen::Index k = basis[leave];
        basic[k] = 0;
        upper[k] = leave_upper;
        z[k] = leave_upper ? hi[k] : lo[k];
        if (k >= N && !leave_upper) hi[k] = 0;  // an artificial at 0 stays out
        basis[leave] = enter;
        basic[enter] = 1;
        upper[enter] = 0;
        degenerate = Arith::is_zero(theta) ? degenerate + 1 : 0;
        if (degenerate > 2 * m + 5) bland = true;
        break;
      }
    }
    if (phase == 1) {
      T infeasibility = 0, scale = 1;
      for (Eigen::Index i = 0; i < m; ++i) infeasibility += z[N + i], scale = std::max(scale, T(Arith::abs(lp.b(i))));
      if (infeasibility > Arith::kFeasTol * scale) {
        out.status = SimplexStatus::kInfeasible;
        return out;
      }
    }
  }
  out.status = SimplexStatus::kOptimal;
  out.z.resize(N);
  for (Eigen::Index j = 0; j < N; ++j) out.z(j) = z[j];
  out.pi = pi;
  return out;
}

std::int64_t pivot_cap(Eigen::Index m, Eigen::Index N) { return 50 * static_cast<std::int64_t>(m + N) + 200; }

// mpz += M * s for a signed 64-bit s.
void addmul(mpz_class& acc, const mpz_class& M, std::int64_t s) {
  if (s >= 0) mpz_addmul_ui(acc.get_mpz_t(), M.get_mpz_t(), static_cast<unsigned long>(s));
  else mpz_submul_ui(acc.get_mpz_t(), M.get_mpz_t(), static_cast<unsigned long>(-(s + 1)) + 1UL);
}

constexpr int kWeightBits = 60;  // weights fixed at multiples of 2^−60

}  // namespace

ZonotopeSumLp::ZonotopeSumLp(const Zonotope& Z) { build(nullptr, Z); }

ZonotopeSumLp::ZonotopeSumLp(const Polytope& P, const Zonotope& Z) {
  if (P.dim() != Z.dim())
    throw std::invalid_argument(fmt::format("ZonotopeSumLp: P is in R^{}, Z in R^{}", P.dim(), Z.dim()));
  if (P.is_empty()) throw std::invalid_argument("ZonotopeSumLp: P is empty");
  build(&P, Z);
}

void ZonotopeSumLp::build(const Polytope* P, const Zonotope& Z) {
  n_ = Z.dim();
  g_ = Z.num_generators();
  if (n_ < 1) throw std::invalid_argument("ZonotopeSumLp: needs n >= 1");
  if (exact::rank(Z.generators()) != n_)
    throw std::invalid_argument(fmt::format("ZonotopeSumLp: the zonotope is flat (its {} generators have rank < n = {})", g_, n_));
  const QMatrix V = P ? P->vertices() : QMatrix(0, n_);
  p_ = V.rows();
  const Eigen::Index m = n_ + (p_ > 0 ? 1 : 0), N = p_ + g_;
  const QMatrix& G = Z.generators();
  c_ = Z.centre();
  D_ = 1;
  for (Eigen::Index i = 0; i < G.size(); ++i) mpz_lcm(D_.get_mpz_t(), D_.get_mpz_t(), G.data()[i].get_den_mpz_t());
  for (Eigen::Index i = 0; i < V.size(); ++i) mpz_lcm(D_.get_mpz_t(), D_.get_mpz_t(), V.data()[i].get_den_mpz_t());
  Mi_.assign(static_cast<std::size_t>(m * N), mpz_class(0));
  auto at = [&](Eigen::Index r, Eigen::Index j) -> mpz_class& { return Mi_[static_cast<std::size_t>(j * m + r)]; };
  for (Eigen::Index j = 0; j < p_; ++j) {
    for (Eigen::Index k = 0; k < n_; ++k) at(k, j) = V(j, k).get_num() * (D_ / V(j, k).get_den());
    at(n_, j) = 1;
  }
  for (Eigen::Index i = 0; i < g_; ++i)
    for (Eigen::Index k = 0; k < n_; ++k) at(k, p_ + i) = G(k, i).get_num() * (D_ / G(k, i).get_den());

  Md_ = Eigen::MatrixXd::Zero(m, N);
  const Eigen::MatrixXd Vd = to_double(V), Gd = to_double(G);
  if (p_ > 0) {
    Md_.topLeftCorner(n_, p_) = Vd.transpose();
    Md_.row(n_).head(p_).setOnes();
  }
  Md_.topRightCorner(n_, g_) = Gd;
  cd_ = to_double(c_);
  qd_ = cd_;
  if (p_ > 0) qd_ += Vd.colwise().mean().transpose();
  const Eigen::VectorXd half = Gd.cwiseAbs().rowwise().sum();
  box_lo_ = cd_ - half;
  box_hi_ = cd_ + half;
  if (p_ > 0) {
    box_lo_ += Vd.colwise().minCoeff().transpose();
    box_hi_ += Vd.colwise().maxCoeff().transpose();
  }
  // The representation basis: n generators, well conditioned, by pivoted QR.
  Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(Gd);
  rep_basis_.clear();
  for (Eigen::Index k = 0; k < n_; ++k) rep_basis_.push_back(qr.colsPermutation().indices()(k));
  QMatrix Gb(n_, n_);
  auto fill = [&] {
    for (Eigen::Index k = 0; k < n_; ++k)
      for (Eigen::Index r = 0; r < n_; ++r) Gb(r, k) = Rational(at(r, p_ + rep_basis_[static_cast<std::size_t>(k)]));
  };
  fill();
  if (exact::rank(Gb) != n_) {
    // Pivoted QR in double picked a dependent set (nearly parallel generators): take the
    // first independent columns exactly instead.
    QMatrix E = G;
    const exact::Elimination el = exact::eliminate(E, exact::EliminationForm::kEchelon);
    rep_basis_.assign(el.pivots.begin(), el.pivots.end());
    fill();
  }
  const Rational det = exact::determinant(Gb);
  const QMatrix adj = Rational(det) * *exact::inverse(Gb);
  rep_det_ = det.get_num();  // an integer matrix has an integer determinant and adjugate
  rep_adj_.resize(static_cast<std::size_t>(n_ * n_));
  for (Eigen::Index r = 0; r < n_; ++r)
    for (Eigen::Index k = 0; k < n_; ++k) rep_adj_[static_cast<std::size_t>(r * n_ + k)] = adj(r, k).get_num();
  if (P) build_rows(*P, Gd);
}

void ZonotopeSumLp::build_rows(const Polytope& P, const Eigen::MatrixXd& Gd) {
  PA_ = P.A();
  Pb_ = P.b();
  const Eigen::Index rows = PA_.rows();
  PF_.assign(static_cast<std::size_t>(rows * n_), mpz_class(0));
  PL_.assign(static_cast<std::size_t>(rows), mpz_class(1));
  for (Eigen::Index i = 0; i < rows; ++i) {
    mpz_class& L = PL_[static_cast<std::size_t>(i)];
    for (Eigen::Index k = 0; k < n_; ++k) mpz_lcm(L.get_mpz_t(), L.get_mpz_t(), PA_(i, k).get_den_mpz_t());
    for (Eigen::Index k = 0; k < n_; ++k)
      PF_[static_cast<std::size_t>(i * n_ + k)] = PA_(i, k).get_num() * (L / PA_(i, k).get_den());
  }
  // Estimates only (they choose which rows are evaluated exactly): k + cᵀf + Σ|gᵀf| in double.
  PAd_ = to_double(PA_);
  Poff_d_ = to_double(Pb_) + PAd_ * cd_ + (PAd_ * Gd).cwiseAbs().rowwise().sum();
}

namespace {

// The ray shot from o along d in double: max t s.t. o + t d ∈ P ⊕ Z, with t capped where the
// ray leaves the bounding box (plus slack). Returns t (NaN when the simplex failed or o is
// outside) and the weights and duals.
struct RayShot {
  double t = std::numeric_limits<double>::quiet_NaN();
  Eigen::VectorXd z, pi;
  bool capped = false;
};

RayShot ray_shot(const Eigen::MatrixXd& Md, Eigen::Index n, Eigen::Index p, const Eigen::VectorXd& cd,
                 const Eigen::VectorXd& box_lo, const Eigen::VectorXd& box_hi, const Eigen::VectorXd& o,
                 const Eigen::VectorXd& d) {
  const Eigen::Index m = Md.rows(), N = Md.cols();
  double cap = INFINITY;
  for (Eigen::Index k = 0; k < n; ++k) {
    if (d(k) > 0) cap = std::min(cap, (box_hi(k) - o(k)) / d(k));
    else if (d(k) < 0) cap = std::min(cap, (box_lo(k) - o(k)) / d(k));
  }
  RayShot shot;
  if (!std::isfinite(cap)) cap = 0;  // d = 0: t is free, 0 will do
  cap = std::max(cap, 0.0) * 1.5 + 1;
  BoundedLp<double> lp;
  lp.M.resize(m, N + 1);
  lp.M.leftCols(N) = Md;
  lp.M.col(N).setZero();
  lp.M.col(N).head(n) = -d;
  lp.b.resize(m);
  lp.b.head(n) = o - cd;
  if (m > n) lp.b(n) = 1;
  lp.l.resize(N + 1);
  lp.u.resize(N + 1);
  lp.l.head(p).setZero();
  lp.u.head(p).setOnes();
  lp.l.segment(p, N - p).setConstant(-1);
  lp.u.segment(p, N - p).setOnes();
  lp.l(N) = 0;
  lp.u(N) = cap;
  lp.c = Eigen::VectorXd::Zero(N + 1);
  lp.c(N) = -1;
  // Start at the support point of the set in direction d (λ_i = sign g_iᵀd, the vertex
  // furthest along d): the exit point of the ray lies on a face not far from it.
  std::vector<char> start(static_cast<std::size_t>(N + 1), 0);
  const Eigen::VectorXd along = Md.topRows(n).transpose() * d;
  Eigen::Index best = 0;
  for (Eigen::Index j = 0; j < p; ++j)
    if (along(j) > along(best)) best = j;
  if (p > 0) start[static_cast<std::size_t>(best)] = 1;
  for (Eigen::Index j = p; j < N; ++j) start[static_cast<std::size_t>(j)] = along(j) > 0;
  const SimplexOutcome<double> r = bounded_simplex<DoubleArith>(lp, start, pivot_cap(m, N + 1));
  if (r.status != SimplexStatus::kOptimal) return shot;
  shot.t = r.z(N);
  shot.capped = shot.t >= cap * (1 - 1e-12);
  shot.z = r.z.head(N);
  shot.pi = r.pi;
  return shot;
}

// What the exact proofs make of a ray shot from q towards y (d = y − q, in double). t > 1:
// y's weights (1 − 1/t) z_q + z*/t, with z_q q's own weights (the vertex mean, λ = 0), proven
// inside (strictly with `strict`); t < 1: the dual normal, oriented along d, proven outside.
// `weights` are also the best guess when nothing is proven (t clamped to >= 1).
struct ShotProof {
  enum class Verdict { kInside, kOutside, kNeither } verdict = Verdict::kNeither;
  Eigen::VectorXd weights;
  double violation = 0;  // outside: (aᵀy − h(a))/‖a‖∞
  double t = std::numeric_limits<double>::quiet_NaN();
};

ShotProof prove_from_shot(const ZonotopeSumLp& lp, const RayShot& shot, Eigen::Index p, const Eigen::VectorXd& d,
                          const QVector& y, bool strict) {
  ShotProof r;
  if (!std::isfinite(shot.t) || shot.capped) return r;
  r.t = shot.t;
  const Eigen::Index n = d.size();
  Eigen::VectorXd zq = Eigen::VectorXd::Zero(shot.z.size());
  if (p > 0) zq.head(p).setConstant(1.0 / static_cast<double>(p));
  const double t = std::max(shot.t, 1.0);
  r.weights = (1 - 1 / t) * zq + shot.z / t;
  // Near t = 1 a proof may still succeed (each is exact whatever the doubles); when it does not,
  // decide() goes on to the steps after 3.
  if (shot.t >= 1) {
    if (lp.prove_inside(r.weights, y, strict)) r.verdict = ShotProof::Verdict::kInside;
  } else {
    Eigen::VectorXd a = shot.pi.head(n);
    if (a.dot(d) < 0) a = -a;
    if (lp.prove_outside(a, y, &r.violation)) r.verdict = ShotProof::Verdict::kOutside;
  }
  return r;
}

}  // namespace

bool ZonotopeSumLp::prove_inside(const Eigen::VectorXd& weights, const QVector& y, bool strict) const {
  if (weights.size() != p_ + g_ || y.size() != n_) throw std::invalid_argument("ZonotopeSumLp::prove_inside: wrong sizes");
  const Eigen::Index m = n_ + (p_ > 0 ? 1 : 0), N = p_ + g_;
  // Basic: the representation generators and (with P) the largest vertex weight μ_j; the
  // others fixed at their weights on the 2^−60 grid, kept within their bounds.
  std::vector<char> in_basis(static_cast<std::size_t>(N), 0);
  for (Eigen::Index k : rep_basis_) in_basis[static_cast<std::size_t>(p_ + k)] = 1;
  Eigen::Index jmax = -1;
  if (p_ > 0) {
    weights.head(p_).maxCoeff(&jmax);
    in_basis[static_cast<std::size_t>(jmax)] = 1;
  }
  const double one = std::ldexp(1.0, kWeightBits);
  std::vector<mpz_class> acc(static_cast<std::size_t>(n_), mpz_class(0));
  mpz_class mu_fixed = 0;  // Σ of the fixed μ, over 2^60
  for (Eigen::Index j = 0; j < N; ++j) {
    if (in_basis[static_cast<std::size_t>(j)]) continue;
    const double wj = weights(j);
    if (!std::isfinite(wj)) return false;
    const std::int64_t q = std::llround(std::clamp(wj, j < p_ ? 0.0 : -1.0, 1.0) * one);
    if (q == 0) continue;
    for (Eigen::Index r = 0; r < n_; ++r) {
      const mpz_class& M = Mi_[static_cast<std::size_t>(j * m + r)];
      if (sgn(M) != 0) addmul(acc[static_cast<std::size_t>(r)], M, q);
    }
    if (j < p_) mu_fixed += q;
  }
  // Over one denominator den: T = D (y − c), R_top = T − acc / 2^60, μ_j = 1 − mu_fixed / 2^60.
  std::vector<Rational> T(static_cast<std::size_t>(n_));
  mpz_class den = 1;
  mpz_mul_2exp(den.get_mpz_t(), den.get_mpz_t(), kWeightBits);
  for (Eigen::Index k = 0; k < n_; ++k) {
    T[static_cast<std::size_t>(k)] = Rational(D_) * (y(k) - c_(k));
    mpz_lcm(den.get_mpz_t(), den.get_mpz_t(), T[static_cast<std::size_t>(k)].get_den_mpz_t());
  }
  mpz_class grid = den;  // den / 2^60
  mpz_fdiv_q_2exp(grid.get_mpz_t(), grid.get_mpz_t(), kWeightBits);
  std::vector<mpz_class> rhs(static_cast<std::size_t>(n_));
  for (Eigen::Index k = 0; k < n_; ++k) {
    const Rational& t = T[static_cast<std::size_t>(k)];
    rhs[static_cast<std::size_t>(k)] = t.get_num() * (den / t.get_den()) - acc[static_cast<std::size_t>(k)] * grid;
  }
  if (p_ > 0) {
    // μ_j · den, which must lie in [0, den]; its column moves to the right-hand side.
    mpz_class one60 = 1;
    mpz_mul_2exp(one60.get_mpz_t(), one60.get_mpz_t(), kWeightBits);
    const mpz_class mu = (one60 - mu_fixed) * grid;
    if (sgn(mu) < 0 || mu > den) return false;
    for (Eigen::Index k = 0; k < n_; ++k) rhs[static_cast<std::size_t>(k)] -= Mi_[static_cast<std::size_t>(jmax * m + k)] * mu;
  }
  // λ_B = adj(G_B) rhs / (det · den), each within [−1, 1].
  const mpz_class bound = abs(rep_det_) * den;
  mpz_class v;
  for (Eigen::Index r = 0; r < n_; ++r) {
    v = 0;
    for (Eigen::Index k = 0; k < n_; ++k)
      mpz_addmul(v.get_mpz_t(), rep_adj_[static_cast<std::size_t>(r * n_ + k)].get_mpz_t(), rhs[static_cast<std::size_t>(k)].get_mpz_t());
    if (strict ? abs(v) >= bound : abs(v) > bound) return false;
  }
  return true;
}

bool ZonotopeSumLp::prove_outside(const Eigen::VectorXd& a, const QVector& y, double* violation) const {
  const Eigen::Index m = n_ + (p_ > 0 ? 1 : 0);
  const double amax = a.cwiseAbs().maxCoeff();
  if (!(amax > 0) || !std::isfinite(amax)) return false;
  int e = 0;
  std::frexp(amax, &e);
  std::vector<std::int64_t> A(static_cast<std::size_t>(n_));
  std::int64_t Amax = 0;
  for (Eigen::Index k = 0; k < n_; ++k) {
    A[static_cast<std::size_t>(k)] = std::llround(std::ldexp(a(k), 52 - e));
    Amax = std::max(Amax, std::abs(A[static_cast<std::size_t>(k)]));
  }
  // D·h(A) − D·cᵀA = max_j (D v_j)ᵀA + Σ_i |(D g_i)ᵀA|, all integers.
  auto dot = [&](Eigen::Index j) {
    mpz_class s = 0;
    for (Eigen::Index k = 0; k < n_; ++k) {
      const mpz_class& M = Mi_[static_cast<std::size_t>(j * m + k)];
      if (sgn(M) != 0) addmul(s, M, A[static_cast<std::size_t>(k)]);
    }
    return s;
  };
  mpz_class h = 0;
  for (Eigen::Index i = 0; i < g_; ++i) h += abs(dot(p_ + i));
  if (p_ > 0) {
    mpz_class best = dot(0);
    for (Eigen::Index j = 1; j < p_; ++j) best = std::max(best, dot(j));
    h += best;
  }
  Rational lhs = 0;
  for (Eigen::Index k = 0; k < n_; ++k) lhs += (y(k) - c_(k)) * Rational(mpz_class(static_cast<long>(A[static_cast<std::size_t>(k)])));
  lhs *= Rational(D_);
  const Rational excess = lhs - Rational(h);
  if (sgn(excess) <= 0) return false;
  if (violation) *violation = to_double(excess / (Rational(D_) * Rational(mpz_class(static_cast<long>(Amax)))));
  return true;
}

bool ZonotopeSumLp::prove_outside_by_rows(const Eigen::VectorXd& y_approx, const QVector& y, double* violation) const {
  if (PA_.rows() == 0 || y_approx.size() != n_ || y.size() != n_ || !y_approx.allFinite()) return false;
  const Eigen::VectorXd s = PAd_ * y_approx - Poff_d_;  // > 0: the row looks violated
  std::vector<Eigen::Index> near;
  for (Eigen::Index i = 0; i < s.size(); ++i)
    if (s(i) > -kRowScreen * (1 + std::abs(Poff_d_(i)))) near.push_back(i);
  const std::size_t tries = std::min<std::size_t>(near.size(), kRowTries);
  std::partial_sort(near.begin(), near.begin() + static_cast<std::ptrdiff_t>(tries), near.end(),
                    [&](Eigen::Index a, Eigen::Index b) { return s(a) > s(b); });
  const Eigen::Index m = n_ + (p_ > 0 ? 1 : 0);
  mpz_class dot, sum;
  for (std::size_t t = 0; t < tries; ++t) {
    const Eigen::Index i = near[t];
    const mpz_class* F = &PF_[static_cast<std::size_t>(i * n_)];
    const mpz_class& L = PL_[static_cast<std::size_t>(i)];
    // D·L·h_Z(f) − D·L·cᵀf = Σ_g |(D g)ᵀF|, an integer; y is outside iff
    // excess = D (Fᵀ(y − c) − L k) − Σ_g |(D g)ᵀF| > 0.
    sum = 0;
    for (Eigen::Index g = 0; g < g_; ++g) {
      dot = 0;
      for (Eigen::Index k = 0; k < n_; ++k) {
        const mpz_class& M = Mi_[static_cast<std::size_t>((p_ + g) * m + k)];
        if (sgn(M) != 0) mpz_addmul(dot.get_mpz_t(), M.get_mpz_t(), F[k].get_mpz_t());
      }
      mpz_abs(dot.get_mpz_t(), dot.get_mpz_t());
      sum += dot;
    }
    Rational lhs = -Rational(L) * Pb_(i);
    for (Eigen::Index k = 0; k < n_; ++k) lhs += Rational(F[k]) * (y(k) - c_(k));
    const Rational excess = Rational(D_) * lhs - Rational(sum);
    if (sgn(excess) <= 0) continue;
    if (violation) {
      Rational fmax = 0;
      for (Eigen::Index k = 0; k < n_; ++k) fmax = std::max(fmax, Rational(abs(PA_(i, k))));
      *violation = to_double(excess / (Rational(D_) * Rational(L) * fmax));
    }
    return true;
  }
  return false;
}

bool ZonotopeSumLp::exact_contains(const QVector& y, const Eigen::VectorXd& hint) const {
  return exact_weights(y, hint).has_value();
}

std::optional<QVector> ZonotopeSumLp::exact_weights(const QVector& y, const Eigen::VectorXd& hint) const {
  const Eigen::Index m = n_ + (p_ > 0 ? 1 : 0), N = p_ + g_;
  BoundedLp<Rational> lp;
  lp.M.resize(m, N);
  for (Eigen::Index j = 0; j < N; ++j)
    for (Eigen::Index r = 0; r < m; ++r) lp.M(r, j) = Rational(Mi_[static_cast<std::size_t>(j * m + r)]);
  lp.b.resize(m);
  for (Eigen::Index r = 0; r < n_; ++r) lp.b(r) = Rational(D_) * (y(r) - c_(r));
  if (p_ > 0) lp.b(n_) = 1;
  lp.l.resize(N);
  lp.u.resize(N);
  for (Eigen::Index j = 0; j < N; ++j) lp.l(j) = j < p_ ? 0 : -1, lp.u(j) = 1;
  lp.c = QVector::Zero(N);
  std::vector<char> start(static_cast<std::size_t>(N), 0);
  if (hint.size() == N)
    for (Eigen::Index j = 0; j < N; ++j) start[static_cast<std::size_t>(j)] = j < p_ ? hint(j) > 0.5 : hint(j) > 0;
  const SimplexOutcome<Rational> r = bounded_simplex<ExactArith>(lp, start, std::numeric_limits<std::int64_t>::max());
  if (r.status == SimplexStatus::kFailed)
    throw std::logic_error("ZonotopeSumLp: the exact simplex found a singular basis");  // B is kept nonsingular
  if (r.status != SimplexStatus::kOptimal) return std::nullopt;
  return QVector(r.z);
}

std::optional<QVector> ZonotopeSumLp::crossover_weights(const QVector& y, const Eigen::VectorXd& yd,
                                                        Eigen::VectorXd& vertex) const {
  const Eigen::Index m = n_ + (p_ > 0 ? 1 : 0), N = p_ + g_;
  // A vertex of {z : M z = y − c, bounds} in double: phase 1 of the bounded simplex.
  BoundedLp<double> lp;
  lp.M = Md_;
  lp.b.resize(m);
  lp.b.head(n_) = yd - cd_;
  if (p_ > 0) lp.b(n_) = 1;
  lp.l.resize(N);
  lp.u.setOnes(N);
  for (Eigen::Index j = 0; j < N; ++j) lp.l(j) = j < p_ ? 0.0 : -1.0;
  lp.c.setZero(N);
  const SimplexOutcome<double> d = bounded_simplex<DoubleArith>(lp, {}, pivot_cap(m, N));
  if (d.status != SimplexStatus::kOptimal) return std::nullopt;
  vertex = d.z;
  // The basis: the weights strictly inside their bounds first, then the others by their
  // distance from a bound (largest first), taken while independent (pivoted QR in double).
  std::vector<Eigen::Index> order(static_cast<std::size_t>(N));
  Eigen::VectorXd room(N);
  for (Eigen::Index j = 0; j < N; ++j) {
    order[static_cast<std::size_t>(j)] = j;
    room(j) = std::min(d.z(j) - lp.l(j), lp.u(j) - d.z(j));
  }
  // Ties (weights at a bound) by their value above the lower bound: a vertex weight μ_j = 1
  // comes before the vertices at 0 (one μ is needed for the row 1ᵀμ = 1).
  std::stable_sort(order.begin(), order.end(), [&](Eigen::Index a, Eigen::Index b) {
    if (room(a) != room(b)) return room(a) > room(b);
    return d.z(a) - lp.l(a) > d.z(b) - lp.l(b);
  });
  std::vector<Eigen::Index> basis;
  Eigen::MatrixXd Q(m, 0);
  for (Eigen::Index j : order) {
    if (static_cast<Eigen::Index>(basis.size()) == m) break;
    Eigen::VectorXd col = Md_.col(j);
    const double norm = col.norm();
    if (!(norm > 0)) continue;
    for (Eigen::Index k = 0; k < Q.cols(); ++k) col -= Q.col(k).dot(col) * Q.col(k);
    if (col.norm() <= 1e-9 * norm) continue;
    Q.conservativeResize(m, Q.cols() + 1);
    Q.col(Q.cols() - 1) = col / col.norm();
    basis.push_back(j);
  }
  if (static_cast<Eigen::Index>(basis.size()) != m) return std::nullopt;
  // The others at their nearest bound, exactly; the basic weights solved for exactly.
  std::vector<char> is_basic(static_cast<std::size_t>(N), 0);
  for (Eigen::Index j : basis) is_basic[static_cast<std::size_t>(j)] = 1;
  QVector z = QVector::Zero(N);
  QVector rhs(m);
  for (Eigen::Index r = 0; r < n_; ++r) rhs(r) = Rational(D_) * (y(r) - c_(r));
  if (p_ > 0) rhs(n_) = 1;
  for (Eigen::Index j = 0; j < N; ++j) {
    if (is_basic[static_cast<std::size_t>(j)]) continue;
    const bool up = lp.u(j) - d.z(j) < d.z(j) - lp.l(j);
    const int bound = up ? 1 : j < p_ ? 0 : -1;
    if (bound == 0) continue;
    z(j) = bound;
    for (Eigen::Index r = 0; r < m; ++r) {
      const mpz_class& M = Mi_[static_cast<std::size_t>(j * m + r)];
      if (sgn(M) != 0) rhs(r) -= bound > 0 ? Rational(M) : Rational(-M);
    }
  }
  QMatrix B(m, m);
  for (Eigen::Index k = 0; k < m; ++k)
    for (Eigen::Index r = 0; r < m; ++r) B(r, k) = Rational(Mi_[static_cast<std::size_t>(basis[static_cast<std::size_t>(k)] * m + r)]);
  const std::optional<QVector> zB = exact::solve_square(B, rhs);
  if (!zB) return std::nullopt;
  for (Eigen::Index k = 0; k < m; ++k) {
    const Eigen::Index j = basis[static_cast<std::size_t>(k)];
    if ((*zB)(k) > 1 || (*zB)(k) < (j < p_ ? 0 : -1)) return std::nullopt;
    z(j) = (*zB)(k);
  }
  return z;
}

std::optional<ZonotopeSumLp::Representation> ZonotopeSumLp::represent(const QVector& y) const {
  if (y.size() != n_) throw std::invalid_argument("ZonotopeSumLp::represent: the point has the wrong size");
  const Eigen::VectorXd yd = to_double(y);
  // First a crossover from a vertex found in double (one exact square solve); where it does not
  // give weights within their bounds, the exact simplex decides.
  // The exact simplex starts with the nonbasic weights at the bounds nearest that vertex. Before
  // both, a point clearly outside is proven so by a ray shot's separating normal (step 3).
  std::optional<QVector> z;
  Eigen::VectorXd vertex;
  if (yd.allFinite()) {
    const Eigen::VectorXd d = yd - qd_;
    if (prove_from_shot(*this, ray_shot(Md_, n_, p_, cd_, box_lo_, box_hi_, qd_, d), p_, d, y, false).verdict ==
        ShotProof::Verdict::kOutside)
      return std::nullopt;
    z = crossover_weights(y, yd, vertex);
  }
  if (!z) z = exact_weights(y, vertex);
  if (!z) return std::nullopt;
  const Eigen::Index m = n_ + (p_ > 0 ? 1 : 0);
  Representation rep;
  rep.lambda = z->tail(g_);
  rep.point = QVector::Zero(n_);
  for (Eigen::Index j = 0; j < p_; ++j) {
    if ((*z)(j) == 0) continue;
    for (Eigen::Index k = 0; k < n_; ++k) rep.point(k) += (*z)(j) * Rational(Mi_[static_cast<std::size_t>(j * m + k)]);
  }
  rep.point /= Rational(D_);
  return rep;
}

ZonotopeSumLp::Decision ZonotopeSumLp::decide(const Eigen::VectorXd& y, const std::function<QVector()>& exact_y,
                                              bool want_margin) const {
  if (y.size() != n_) throw std::invalid_argument("ZonotopeSumLp::decide: the point has the wrong size");
  Decision dec;
  if (!y.allFinite()) {
    dec.holds = false;
    dec.margin = -INFINITY;
    dec.path = Path::kNonFinite;
    return dec;
  }
  const QVector yq = exact_y();
  const Eigen::VectorXd d = y - qd_;
  const ShotProof proof = prove_from_shot(*this, ray_shot(Md_, n_, p_, cd_, box_lo_, box_hi_, qd_, d), p_, d, yq, false);
  double outside_margin = 0;
  if (proof.verdict == ShotProof::Verdict::kInside) {
    dec.holds = true;
    dec.path = Path::kRepresentation;
  } else if (proof.verdict == ShotProof::Verdict::kOutside) {
    dec.holds = false;
    dec.path = Path::kSeparation;
    outside_margin = -proof.violation;
  } else if (double excess = 0; prove_outside_by_rows(y, yq, &excess)) {
    dec.holds = false;
    dec.path = Path::kSeparation;
    outside_margin = -excess;
  } else if (Eigen::VectorXd vertex; crossover_weights(yq, y, vertex)) {
    dec.holds = true;
    dec.path = Path::kCrossover;
  } else {
    dec.holds = exact_contains(yq, vertex.size() > 0 ? vertex : proof.weights);
    dec.path = Path::kExactSimplex;
    if (std::isfinite(proof.t)) outside_margin = -(1 - std::min(proof.t, 1.0)) * d.lpNorm<1>();
  }
  if (want_margin) {
    if (!dec.holds) dec.margin = std::min(outside_margin, 0.0);
    else {
      double best = INFINITY;
      for (Eigen::Index k = 0; k < n_ && best > 0; ++k)
        for (double s : {1.0, -1.0}) {
          Eigen::VectorXd e = Eigen::VectorXd::Zero(n_);
          e(k) = s;
          const RayShot r = ray_shot(Md_, n_, p_, cd_, box_lo_, box_hi_, y, e);
          best = std::min(best, std::isfinite(r.t) ? r.t : 0.0);
        }
      dec.margin = std::isfinite(best) ? best : 0.0;
    }
  }
  return dec;
}

ZonotopeSumLp::Decision ZonotopeSumLp::decide(const QVector& y, bool want_margin) const {
  return decide(to_double(y), [&] { return y; }, want_margin);
}

double ZonotopeSumLp::ray(const Eigen::VectorXd& o, const Eigen::VectorXd& d) const {
  if (o.size() != n_ || d.size() != n_) throw std::invalid_argument("ZonotopeSumLp::ray: wrong sizes");
  if (!o.allFinite() || !d.allFinite()) return std::numeric_limits<double>::quiet_NaN();
  const RayShot shot = ray_shot(Md_, n_, p_, cd_, box_lo_, box_hi_, o, d);
  return shot.capped ? std::numeric_limits<double>::quiet_NaN() : shot.t;
}

bool ZonotopeSumLp::on_boundary(const QVector& y) const {
  if (y.size() != n_) throw std::invalid_argument("ZonotopeSumLp::on_boundary: the point has the wrong size");
  // Exact ray shot from the exact interior point q = c + mean of the vertices: y is on the
  // boundary iff max {t : q + t (y − q) ∈ set} = 1.
  const Eigen::Index m = n_ + (p_ > 0 ? 1 : 0), N = p_ + g_;
  QVector q = c_;
  if (p_ > 0) {
    for (Eigen::Index k = 0; k < n_; ++k) {
      mpz_class s = 0;
      for (Eigen::Index j = 0; j < p_; ++j) s += Mi_[static_cast<std::size_t>(j * m + k)];
      Rational mean(s, D_ * p_);
      mean.canonicalize();
      q(k) += mean;
    }
  }
  const QVector d = y - q;
  if (d.isZero()) return false;
  // Fast path: a ray shot in double and an exact proof that y is interior (its representation
  // with the solved λ's strictly inside their bounds) or outside; the exact shot otherwise.
  const Eigen::VectorXd dd = to_double(d);
  const ShotProof proof = prove_from_shot(*this, ray_shot(Md_, n_, p_, cd_, box_lo_, box_hi_, to_double(q), dd), p_, dd, y, true);
  if (proof.verdict != ShotProof::Verdict::kNeither) return false;
  BoundedLp<Rational> lp;
  lp.M.resize(m, N + 1);
  for (Eigen::Index j = 0; j < N; ++j)
    for (Eigen::Index r = 0; r < m; ++r) lp.M(r, j) = Rational(Mi_[static_cast<std::size_t>(j * m + r)]);
  for (Eigen::Index r = 0; r < m; ++r) lp.M(r, N) = r < n_ ? Rational(-Rational(D_) * d(r)) : Rational(0);
  lp.b.resize(m);
  for (Eigen::Index r = 0; r < n_; ++r) lp.b(r) = Rational(D_) * (q(r) - c_(r));
  if (p_ > 0) lp.b(n_) = 1;
  lp.l.resize(N + 1);
  lp.u.resize(N + 1);
  for (Eigen::Index j = 0; j < N; ++j) lp.l(j) = j < p_ ? 0 : -1, lp.u(j) = 1;
  lp.l(N) = 0;
  lp.u(N) = 2;
  lp.c = QVector::Zero(N + 1);
  lp.c(N) = -1;
  const SimplexOutcome<Rational> r = bounded_simplex<ExactArith>(lp, {}, std::numeric_limits<std::int64_t>::max());
  if (r.status != SimplexStatus::kOptimal) throw std::logic_error("ZonotopeSumLp::on_boundary: the ray shot from an interior point failed");
  return r.z(N) == 1;
}

}  // namespace tubecert::geometry_detail
