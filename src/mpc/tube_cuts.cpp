// Z's facet rows on demand for the tube RMPC QP (include/tubecert/mpc/tube_cuts.h).
#include "tubecert/mpc/tube_cuts.h"

#include <Eigen/Geometry>
#include <Eigen/LU>
#include <Eigen/QR>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace tubecert::mpc {

namespace {
constexpr double kEps = std::numeric_limits<double>::epsilon();
constexpr int kExtraCuts = 3;  // n >= 4: rows added per round after the one that cuts e off
// Generators whose cross product (or cofactor normal) is below this fraction of the product of
// their norms are taken as dependent: no row from them. Only a choice of candidates; every row
// kept has its own support bound, so soundness does not rest on it.
constexpr double kDependentRelTol = 1e-12;
// A basis of the oracle whose LU has a reciprocal condition below this is refused: the search
// restarts from a cold basis, and if that fails too the answer is Undecided (the λ form decides).
constexpr double kMinRcond = 1e-12;
// The oracle's optimality test on the dual multipliers: |μ| <= 1 + this (a tolerance of the
// floating-point search only; "inside" is decided by the certified distance bound).
constexpr double kMultiplierSlack = 1e-12;
// TubeCutSolver::solve: at most this many rounds (QP solves) before IterationLimit.
constexpr int kMaxRounds = 200;
}

std::shared_ptr<const ZonotopeFacets> ZonotopeFacets::of(const Eigen::MatrixXd& G) {
  if (G.rows() < 3 || !G.allFinite()) return nullptr;
  // A flat Z (G of rank < n) has no bounded facet description: for n = 3 every cross product is
  // the one plane normal, and the rows would leave Z unbounded inside that plane.
  if (Eigen::FullPivLU<Eigen::MatrixXd>(G).rank() < G.rows()) return nullptr;
  auto out = std::make_shared<ZonotopeFacets>();
  out->G_ = G;
  out->S_ = G.cwiseAbs().rowwise().sum();
  if (G.rows() != 3) return out;  // n >= 4: the oracle, no table
  const Eigen::Index q = G.cols();
  // S_j = Σ_k |G_jk|: Σ_k Σ_j |G_jk||a_j| = Σ_j |a_j| S_j bounds the terms of the support.
  const Eigen::Vector3d S = G.cwiseAbs().rowwise().sum();
  std::vector<Eigen::Vector3d> normals;
  normals.reserve(static_cast<std::size_t>(q * (q - 1) / 2));
  for (Eigen::Index i = 0; i < q; ++i) {
    const Eigen::Vector3d gi = G.col(i);
    for (Eigen::Index j = i + 1; j < q; ++j) {
      const Eigen::Vector3d gj = G.col(j);
      const Eigen::Vector3d a = gi.cross(gj);
      const double na = a.norm();
      if (!(na > kDependentRelTol * gi.norm() * gj.norm()) || !(na > 0)) continue;  // parallel (or zero) generators
      normals.push_back(a / na);
    }
  }
  if (normals.empty()) return nullptr;
  const Eigen::Index F = static_cast<Eigen::Index>(normals.size());
  out->A_.resize(F, 3);
  for (Eigen::Index r = 0; r < F; ++r) out->A_.row(r) = normals[static_cast<std::size_t>(r)].transpose();
  out->h_.resize(F);
  // h = Σ_k |g_kᵀa| in blocks (A_block · G), plus the bound on its rounding: each g_kᵀa has
  // an error of at most γ_3 Σ_j |G_jk||a_j| and the sum of q terms γ_q times the sum of the
  // terms, so 2(q + 6)u · Σ_j |a_j| S_j covers both (and the rounding of this bound itself).
  const Eigen::Index block = 2048;
  Eigen::MatrixXd P;
  for (Eigen::Index r0 = 0; r0 < F; r0 += block) {
    const Eigen::Index nb = std::min(block, F - r0);
    P.noalias() = out->A_.middleRows(r0, nb) * G;
    for (Eigen::Index r = 0; r < nb; ++r) {
      const double h = P.row(r).cwiseAbs().sum();
      const double s = out->A_.row(r0 + r).cwiseAbs().dot(S.transpose());
      out->h_(r0 + r) = h + 2.0 * static_cast<double>(q + 6) * kEps * s + std::numeric_limits<double>::denorm_min();
    }
  }
  out->build_cells();
  return out;
}

namespace {

constexpr int kCellsPerSide = 12;  // cells per face of the cube map: 3 · 12² = 432 cells

constexpr int kCells = 3 * kCellsPerSide * kCellsPerSide;
// A cell's bound is raised by this fraction of its terms' magnitudes to cover the rounding of the
// bound and of its rows' values (a few units of 2^−53 of them: most_violated).
constexpr double kBoundRoundingMargin = 1e-12;
// Below this ‖e‖₂, its square may underflow: ‖e‖₁ (>= ‖e‖₂) stands for it.
constexpr double kNormUnderflow = 1e-150;

// a·e as the table's scan evaluates it (one expression, so every caller rounds the same way).
inline double row_dot(double a0, double a1, double a2, const Eigen::Vector3d& e) {
  return (a0 * e(0) + a1 * e(1)) + a2 * e(2);
}

}  // namespace

double ZonotopeFacets::row_value(Eigen::Index i, const Eigen::Vector3d& e) const {
  return row_dot(A_(i, 0), A_(i, 1), A_(i, 2), e);
}

// A normal a and −a give the same |aᵀe|, so each is folded to u = ±a with its largest entry
// (in magnitude, the first of equal ones) positive, and u is placed on the face of the cube map
// of that entry, in a cell of the grid over the other two entries divided by it (both in
// [−1, 1]). The cell's centre is its folded normals' normalised mean.
void ZonotopeFacets::build_cells() {
  const Eigen::Index F = A_.rows();
  const int side = kCellsPerSide, nc = kCells;
  std::vector<int> cell_of(static_cast<std::size_t>(F));
  std::vector<Eigen::Vector3d> folded(static_cast<std::size_t>(F));
  std::vector<Eigen::Index> count(static_cast<std::size_t>(nc), 0);
  for (Eigen::Index i = 0; i < F; ++i) {
    Eigen::Vector3d u = A_.row(i).transpose();
    int k = 0;
    for (int j = 1; j < 3; ++j)
      if (std::abs(u(j)) > std::abs(u(k))) k = j;
    if (u(k) < 0) u = -u;
    const auto bin = [&](double t) { return std::clamp(static_cast<int>((t + 1) / 2 * side), 0, side - 1); };
    const int c = (k * side + bin(u((k + 1) % 3) / u(k))) * side + bin(u((k + 2) % 3) / u(k));
    cell_of[static_cast<std::size_t>(i)] = c;
    folded[static_cast<std::size_t>(i)] = u;
    ++count[static_cast<std::size_t>(c)];
  }
  Cells& C = cells_;
  C.begin.assign(static_cast<std::size_t>(nc) + 1, 0);
  for (int c = 0; c < nc; ++c) C.begin[static_cast<std::size_t>(c) + 1] = C.begin[static_cast<std::size_t>(c)] + count[static_cast<std::size_t>(c)];
  std::vector<Eigen::Index> at(C.begin.begin(), C.begin.end() - 1);
  C.a0.resize(static_cast<std::size_t>(F));
  C.a1.resize(static_cast<std::size_t>(F));
  C.a2.resize(static_cast<std::size_t>(F));
  C.h.resize(static_cast<std::size_t>(F));
  C.row.resize(static_cast<std::size_t>(F));
  C.centre.assign(static_cast<std::size_t>(nc), Eigen::Vector3d::Zero());
  for (Eigen::Index i = 0; i < F; ++i) {  // rows in table order within each cell
    const auto c = static_cast<std::size_t>(cell_of[static_cast<std::size_t>(i)]);
    const auto r = static_cast<std::size_t>(at[c]++);
    C.a0[r] = A_(i, 0);
    C.a1[r] = A_(i, 1);
    C.a2[r] = A_(i, 2);
    C.h[r] = h_(i);
    C.row[r] = i;
    C.centre[c] += folded[static_cast<std::size_t>(i)];
  }
  C.radius.assign(static_cast<std::size_t>(nc), 0);
  C.h_min.assign(static_cast<std::size_t>(nc), std::numeric_limits<double>::infinity());
  for (std::size_t c = 0; c < static_cast<std::size_t>(nc); ++c) {
    if (C.begin[c] == C.begin[c + 1]) continue;
    C.centre[c].normalize();
    for (auto r = static_cast<std::size_t>(C.begin[c]); r < static_cast<std::size_t>(C.begin[c + 1]); ++r) {
      const Eigen::Vector3d u = folded[static_cast<std::size_t>(C.row[r])];
      C.radius[c] = std::max(C.radius[c], (u - C.centre[c]).norm());
      C.h_min[c] = std::min(C.h_min[c], C.h[r]);
    }
  }
}

// For a row a = ±u of cell k, |aᵀe| = |uᵀe| <= |cᵀe| + ‖u − c‖₂‖e‖₂ <= |cᵀe| + ρ‖e‖₂, so its
// violation is at most |cᵀe| + ρ‖e‖₂ − min h. The computed values differ from the exact ones by
// a few units of rounding of M = (1 + ρ)‖e‖₂ + |h|; a cell is skipped only when its bound plus
// kBoundRoundingMargin·M (10⁻¹² M: thousands of those units) is below the best computed violation already found, so no
// row it holds could have reached that value: the answer is the full scan's, ties included.
// (‖e‖₂ is taken as ‖e‖₁ where its square would underflow.)
double ZonotopeFacets::most_violated(const Eigen::Vector3d& e, Eigen::Index& id) const {
  if (dim() != 3) throw std::logic_error("ZonotopeFacets::most_violated: n = 3 only");
  const Cells& C = cells_;
  const std::size_t nc = C.centre.size();
  double norm_e = e.norm();
  if (norm_e < kNormUnderflow) norm_e = e.lpNorm<1>();
  std::array<double, kCells> bound;
  bound.fill(-std::numeric_limits<double>::infinity());
  std::size_t first = 0;
  for (std::size_t c = 0; c < nc; ++c) {
    if (C.begin[c] == C.begin[c + 1]) continue;
    const double ce = std::abs(C.centre[c].dot(e)), reach = C.radius[c] * norm_e;
    bound[c] = ce + reach - C.h_min[c] + kBoundRoundingMargin * (ce + reach + norm_e + std::abs(C.h_min[c]));
    if (!(bound[c] <= bound[first])) first = c;  // the largest bound (NaN bounds: every cell is scanned)
  }
  double worst = -std::numeric_limits<double>::infinity(), v_best = 0;
  Eigen::Index best = std::numeric_limits<Eigen::Index>::max();
  const auto scan = [&](std::size_t c) {
    for (auto r = static_cast<std::size_t>(C.begin[c]); r < static_cast<std::size_t>(C.begin[c + 1]); ++r) {
      const double v = row_dot(C.a0[r], C.a1[r], C.a2[r], e);
      const double viol = std::abs(v) - C.h[r];
      if (viol > worst || (viol == worst && C.row[r] < best)) {
        worst = viol;
        best = C.row[r];
        v_best = v;
      }
    }
  };
  scan(first);
  for (std::size_t c = 0; c < nc; ++c)
    if (c != first && C.begin[c] != C.begin[c + 1] && !(bound[c] < worst)) scan(c);
  if (best == std::numeric_limits<Eigen::Index>::max()) best = 0;  // e not finite: no row compares
  id = 2 * best + (v_best < 0 ? 1 : 0);
  return worst;
}

// The same bound as the table's, for any n: each g_kᵀa (n terms) has an error of at most
// γ_n Σ_j |G_jk||a_j|, the sum of the q magnitudes γ_q times their sum, and both are at most
// (n + q + 1)u (1 + O(u)) Σ_j |a_j| S_j; the computed S_j and Σ_j |a_j| S_j are low by at most a
// relative γ_(q + n), and the final addition rounds by u: 2(q + n + 3)u Σ_j |a_j| Ŝ_j covers it
// all for (q + n)u < 1/4. Each of the q·n products can also lose up to the smallest subnormal by
// underflow, which the last term covers.
double ZonotopeFacets::support_bound(const Eigen::Ref<const Eigen::VectorXd>& a) const {
  const Eigen::Index q = G_.cols(), n = G_.rows();
  const double h = (G_.transpose() * a).cwiseAbs().sum();
  const double s = a.cwiseAbs().dot(S_);
  return h + 2.0 * static_cast<double>(q + n + 3) * kEps * s +
         static_cast<double>(q * n + 1) * std::numeric_limits<double>::denorm_min();
}

// The generalised cross product of the n − 1 generators: a_i = (−1)^i det(G_B without row i),
// the cofactors of the first column of det[x, G_B], so that g_kᵀa = det[g_k, G_B] = 0 for
// k ∈ B. In double, then scaled to unit 2-norm: the row's validity does not rest on this
// (support_bound is an upper bound for the a actually computed).
double ZonotopeFacets::facet(std::span<const Eigen::Index> span, Eigen::VectorXd& normal) const {
  const Eigen::Index n = G_.rows();
  if (static_cast<Eigen::Index>(span.size()) != n - 1) return -1;
  Eigen::MatrixXd B(n, n - 1);
  for (Eigen::Index t = 0; t < n - 1; ++t) B.col(t) = G_.col(span[static_cast<std::size_t>(t)]);
  normal.resize(n);
  Eigen::MatrixXd minor(n - 1, n - 1);
  for (Eigen::Index i = 0; i < n; ++i) {
    if (i > 0) minor.topRows(i) = B.topRows(i);
    if (i < n - 1) minor.bottomRows(n - 1 - i) = B.bottomRows(n - 1 - i);
    const double det = n - 1 == 3 ? minor.topLeftCorner<3, 3>().determinant() : minor.determinant();
    normal(i) = (i % 2 == 0 ? 1.0 : -1.0) * det;
  }
  const double na = normal.norm();
  // Dependent generators: the cofactors vanish (up to rounding, relative to the generators).
  double scale = 1;
  for (Eigen::Index t = 0; t < n - 1; ++t) scale *= B.col(t).norm();
  if (!(na > kDependentRelTol * scale) || !std::isfinite(na)) return -1;
  normal /= na;
  return support_bound(normal);
}

FacetSeparator::FacetSeparator(std::shared_ptr<const ZonotopeFacets> Z) : Z_(std::move(Z)) {
  if (!Z_) throw std::invalid_argument("FacetSeparator: needs a zonotope's facets (ZonotopeFacets::of)");
  n_ = Z_->dim();
  q_ = Z_->generators().cols();
  sign_.assign(static_cast<std::size_t>(q_), 1);
  v_.setZero(q_);
  w_.setZero(q_);
  s_.setZero(q_);
  lambda_.setZero(q_);
  a_.setZero(n_);
  u_.setZero(n_);
  rhs_.setZero(n_);
  M_.setZero(n_, n_);
  col_abs_ = Z_->generators().cwiseAbs().colwise().sum().transpose();
}

// M = D [g_B1ᵀ; ...; g_B(n−1)ᵀ; eᵀ] with D scaling every row to unit 2-norm (so that rcond
// measures the angles, not the lengths), factored once per vertex.
bool FacetSeparator::factor() {
  const Eigen::MatrixXd& G = Z_->generators();
  if (static_cast<Eigen::Index>(basis_.size()) != n_ - 1) return false;
  row_scale_.resize(n_);
  for (Eigen::Index t = 0; t < n_; ++t) {
    if (t < n_ - 1)
      M_.row(t) = G.col(basis_[static_cast<std::size_t>(t)]).transpose();
    else
      M_.row(t) = e_.transpose();
    const double r = M_.row(t).norm();
    if (!(r > 0) || !std::isfinite(r)) return false;
    row_scale_(t) = 1 / r;
    M_.row(t) *= row_scale_(t);
  }
  lu_.compute(M_);
  const double rc = lu_.rcond();
  return rc > kMinRcond && std::isfinite(rc);
}

// n − 1 generators that are, with e, as independent as a greedy choice makes them: Gram–Schmidt
// from e/‖e‖, each time the generator with the largest component outside the span so far.
bool FacetSeparator::cold_basis() {
  const Eigen::MatrixXd& G = Z_->generators();
  Eigen::MatrixXd Q(n_, n_);
  Q.col(0) = e_ / e_.norm();
  basis_.clear();
  std::vector<char> used(static_cast<std::size_t>(q_), 0);
  Eigen::MatrixXd R = G - Q.col(0) * (Q.col(0).transpose() * G);
  for (Eigen::Index t = 1; t < n_; ++t) {
    Eigen::Index best = -1;
    double bn = 0;
    for (Eigen::Index k = 0; k < q_; ++k) {
      if (used[static_cast<std::size_t>(k)]) continue;
      const double r = R.col(k).norm();
      if (r > bn) {
        bn = r;
        best = k;
      }
    }
    if (best < 0 || !(bn > 0)) return false;
    used[static_cast<std::size_t>(best)] = 1;
    basis_.push_back(best);
    Q.col(t) = R.col(best) / bn;
    R -= Q.col(t) * (Q.col(t).transpose() * R);
  }
  std::fill(sign_.begin(), sign_.end(), static_cast<signed char>(1));
  for (Eigen::Index b : basis_) sign_[static_cast<std::size_t>(b)] = 0;
  return true;
}

// The simplex on min Σ_k |g_kᵀa| s.t. eᵀa = 1. At the vertex of the basis B (g_kᵀa = 0 for
// k ∈ B, eᵀa = 1) the nonbasic generators have the signs s_k of g_kᵀa, and the multipliers
// (μ, ρ) solve G_B μ − ρ e = −Σ_(k ∉ B) s_k g_k: that is G λ = ρ e with λ_k = s_k (k ∉ B) and
// λ_B = μ, and ρ = Σ_k |g_kᵀa| (multiply by aᵀ). The vertex is optimal when ‖μ‖∞ <= 1 (a
// subgradient of the objective is then a multiple of e). Otherwise the edge d that frees the
// generator B_t with the largest |μ_t| (g_(B_t)ᵀd = sign μ_t, the other basic rows and eᵀd
// zero) has the slope 1 − |μ_t| < 0; along it each nonbasic k whose g_kᵀa moves towards zero is
// a kink at θ_k = |g_kᵀa| / |g_kᵀd| that adds 2 |g_kᵀd| to the slope. The step goes to the kink
// where the slope turns non-negative (the exact minimum on the edge), the kinks before it flip
// their signs, and that generator replaces B_t.
bool FacetSeparator::optimise(int max_steps) {
  const Eigen::MatrixXd& G = Z_->generators();
  for (int step = 0;; ++step) {
    rhs_.setZero();
    rhs_(n_ - 1) = row_scale_(n_ - 1);
    a_ = lu_.solve(rhs_);
    v_.noalias() = G.transpose() * a_;
    const double amax = a_.cwiseAbs().maxCoeff();
    for (Eigen::Index k = 0; k < q_; ++k) {
      signed char& sg = sign_[static_cast<std::size_t>(k)];
      if (sg == 0) {
        s_(k) = 0;
        continue;
      }
      // A g_kᵀa at rounding level keeps the side the last step gave it (ties of a degenerate
      // vertex).
      if (std::abs(v_(k)) > 16 * kEps * col_abs_(k) * amax) sg = v_(k) > 0 ? 1 : -1;
      s_(k) = sg;
    }
    u_.noalias() = G * s_;
    // Mᵀ (μ; −ρ) = −u with M = D⁻¹ M̃:  M̃ᵀ z = −u, (μ; −ρ) = D z.
    rhs_ = lu_.transpose().solve(-u_);
    rhs_ = rhs_.cwiseProduct(row_scale_);
    rho_ = -rhs_(n_ - 1);
    Eigen::Index t = 0;
    for (Eigen::Index i = 1; i < n_ - 1; ++i)
      if (std::abs(rhs_(i)) > std::abs(rhs_(t))) t = i;
    const double mu = rhs_(t);
    for (Eigen::Index i = 0; i < n_ - 1; ++i) lambda_(basis_[static_cast<std::size_t>(i)]) = rhs_(i);
    if (!std::isfinite(rho_) || !std::isfinite(mu)) return false;
    if (std::abs(mu) <= 1 + kMultiplierSlack) return true;
    if (step >= max_steps) return false;
    const double sigma = mu > 0 ? 1 : -1;
    rhs_.setZero();
    rhs_(t) = sigma * row_scale_(t);
    const Eigen::VectorXd d = lu_.solve(rhs_);
    w_.noalias() = G.transpose() * d;
    double slope = s_.dot(w_) + 1;
    if (!(slope < 0)) return true;  // optimal to rounding: the certificate or the facet decides
    kinks_.clear();
    for (Eigen::Index k = 0; k < q_; ++k) {
      const double sw = s_(k) * w_(k);
      if (!(sw < 0)) continue;  // basic (s = 0), or moving away from its kink
      kinks_.emplace_back(std::max(0.0, s_(k) * v_(k)) / -sw, k);
    }
    const auto later = [](const std::pair<double, Eigen::Index>& x, const std::pair<double, Eigen::Index>& y) {
      return x.first > y.first || (x.first == y.first && x.second > y.second);
    };
    std::make_heap(kinks_.begin(), kinks_.end(), later);
    Eigen::Index enter = -1;
    while (!kinks_.empty()) {
      std::pop_heap(kinks_.begin(), kinks_.end(), later);
      const Eigen::Index k = kinks_.back().second;
      kinks_.pop_back();
      slope += 2 * std::abs(w_(k));
      if (slope >= 0) {
        enter = k;
        break;
      }
      sign_[static_cast<std::size_t>(k)] = static_cast<signed char>(-sign_[static_cast<std::size_t>(k)]);
    }
    if (enter < 0) return false;  // unbounded below: not for G of rank n (rounding)
    const Eigen::Index leave = basis_[static_cast<std::size_t>(t)];
    sign_[static_cast<std::size_t>(leave)] = static_cast<signed char>(sigma);
    sign_[static_cast<std::size_t>(enter)] = 0;
    basis_[static_cast<std::size_t>(t)] = enter;
    ++res_.steps;
    if (!factor()) return false;
  }
}

// dist(e, Z) <= ‖e − G λc‖₂ for any λc in [−1, 1]^q. The residual r̂ = fl(e − fl(G λc)) differs
// from the exact one by at most γ_q Σ_k |G_ik||λc_k| + u(|e_i| + Σ_k |G_ik|(1 + γ_q)) <=
// 2(q + 2)u (|e_i| + Ŝ_i) in each coordinate (Ŝ_i the computed Σ_k |G_ik|, low by at most γ_q),
// plus the underflow of q + 1 operations; so ‖r‖₂ <= ‖|r̂| + δ‖₂, whose computed value is
// inflated by 2(n + 3)u for the rounding of the n additions, squares and sums and the square
// root. Returns that bound (+inf for a λc outside the cube).
double FacetSeparator::distance_bound(const Eigen::VectorXd& lc) const {
  if (!(lc.cwiseAbs().maxCoeff() <= 1)) return std::numeric_limits<double>::infinity();
  const Eigen::MatrixXd& G = Z_->generators();
  const Eigen::VectorXd r = e_ - G * lc;
  const double qd = static_cast<double>(q_);
  const Eigen::VectorXd delta =
      (2 * (qd + 2) * kEps) * (e_.cwiseAbs() + Z_->row_abs_sums()) +
      Eigen::VectorXd::Constant(n_, (qd + 2) * std::numeric_limits<double>::denorm_min());
  const double bound = (r.cwiseAbs() + delta).norm() * (1 + 2.0 * static_cast<double>(n_ + 3) * kEps);
  return std::isfinite(bound) ? bound : std::numeric_limits<double>::infinity();
}

// Two candidates λc from the optimal vertex: (1) the LP's own G λ = ρ e scaled, λ/ρ clipped to
// the cube (e well inside Z: then λ/ρ is in the cube already); (2) the point of the optimal
// facet, Σ_(k ∉ B) s_k g_k + G_B μ, nearest e (μ by least squares, clipped): e just outside or
// inside that facet, as the QP's iterate is when it meets the pool's rows only to the tolerance
// (the radial candidate's residual is then about (gauge − 1)‖e‖, the facet's the distance).
bool FacetSeparator::certify_inside(double tol, double& bound) {
  bound = std::numeric_limits<double>::infinity();
  Eigen::VectorXd lc(q_);
  if (rho_ > 0) {
    for (Eigen::Index k = 0; k < q_; ++k) {
      const signed char sg = sign_[static_cast<std::size_t>(k)];
      lc(k) = std::clamp((sg != 0 ? static_cast<double>(sg) : lambda_(k)) / rho_, -1.0, 1.0);
    }
    bound = distance_bound(lc);
    if (bound <= tol) return true;
  }
  const Eigen::MatrixXd& G = Z_->generators();
  Eigen::MatrixXd GB(n_, n_ - 1);
  for (Eigen::Index k = 0; k < q_; ++k) lc(k) = sign_[static_cast<std::size_t>(k)];
  for (Eigen::Index t = 0; t < n_ - 1; ++t) GB.col(t) = G.col(basis_[static_cast<std::size_t>(t)]);
  const Eigen::VectorXd mu = GB.colPivHouseholderQr().solve(Eigen::VectorXd(e_ - G * lc));
  for (Eigen::Index t = 0; t < n_ - 1; ++t)
    lc(basis_[static_cast<std::size_t>(t)]) = std::isfinite(mu(t)) ? std::clamp(mu(t), -1.0, 1.0) : 0.0;
  bound = std::min(bound, distance_bound(lc));
  return bound <= tol;
}

const FacetSeparator::Result& FacetSeparator::separate(const Eigen::Ref<const Eigen::VectorXd>& e, double tol) {
  res_ = Result{};
  res_.violation = std::numeric_limits<double>::quiet_NaN();
  if (e.size() != n_) throw std::invalid_argument("FacetSeparator::separate: e has the wrong size");
  e_ = e;
  const double en = e_.norm();
  if (!std::isfinite(en)) return res_;
  // c ∈ Z, so dist(e, Z) <= ‖e‖₂ (computed to a relative (n/2 + 1)u).
  const double near = en * (1 + 2.0 * static_cast<double>(n_ + 3) * kEps);
  if (near <= tol) {
    res_.answer = Answer::Inside;
    res_.violation = near;
    return res_;
  }
  const int max_steps = 100 + static_cast<int>(q_);
  bool ok = factor() && optimise(max_steps);  // warm: the last optimal vertex
  if (!ok) {
    res_.steps = 0;
    ok = cold_basis() && factor() && optimise(max_steps);
  }
  total_steps_ += res_.steps;
  if (!ok) return res_;
  res_.gauge = 1 / rho_;
  std::vector<Eigen::Index> span = basis_;
  std::sort(span.begin(), span.end());
  Eigen::VectorXd a;
  const double h = Z_->facet(span, a);
  if (h >= 0) {
    double t = a.dot(e_);
    res_.side = 1;
    if (t < 0) {
      a = -a;
      t = -t;
      res_.side = -1;
    }
    res_.violation = t - h;
    if (res_.violation > tol) {
      res_.answer = Answer::Violated;
      res_.span = std::move(span);
      res_.normal = std::move(a);
      res_.support = h;
      return res_;
    }
  }
  double bound = 0;
  if (certify_inside(tol, bound)) {
    res_.answer = Answer::Inside;
    res_.violation = bound;
  }
  return res_;
}

TubeCutSolver::TubeCutSolver(const MpcProblem& p, std::shared_ptr<const ZonotopeFacets> facets,
                             const ActiveSetOptions& options)
    : facets_(std::move(facets)), options_(options), solver_(options) {
  if (p.kind() != MpcKind::Tube || p.tube_form() != TubeForm::Zonotope || !facets_ || facets_->dim() != p.state_dim())
    throw std::invalid_argument("TubeCutSolver: needs a tube problem with Z in zonotope form and its facets");
  n_ = p.state_dim();
  ny_ = n_ + p.horizon();
  m0_ = p.num_rows();
  const Eigen::Index nz = p.num_variables();
  if (p.lambda_offset() != ny_ || nz != ny_ + p.num_lambda())
    throw std::invalid_argument("TubeCutSolver: unexpected variable layout");
  // The λ's appear only in the equalities x̄0 + Gλ = x − c: the other rows must not touch them.
  if (p.num_lambda() > 0 && p.constraint_matrix().rightCols(p.num_lambda()).cwiseAbs().maxCoeff() != 0)
    throw std::invalid_argument("TubeCutSolver: a row of the problem involves λ");
  H_ = p.hessian().topLeftCorner(ny_, ny_);
  C_ = p.constraint_matrix().leftCols(ny_);
  E_.resize(0, ny_);
  lo_ = p.lower_bounds().size() ? Eigen::VectorXd(p.lower_bounds().head(ny_)) : Eigen::VectorXd();
  hi_ = p.upper_bounds().size() ? Eigen::VectorXd(p.upper_bounds().head(ny_)) : Eigen::VectorXd();
  g_.setZero(ny_);
  d_.setZero(m0_);
  f_.resize(0);
  z_full_.setZero(nz);
  in_pool_.assign(static_cast<std::size_t>(2 * facets_->size()), 0);
  pool_A_.resize(0, n_);
  pool_h_.resize(0);
  if (!facets_->enumerated()) separator_ = std::make_unique<FacetSeparator>(facets_);
  solver_.setup(H_, C_, E_, lo_, hi_);
}

double TubeCutSolver::most_violated_facet(const Eigen::Ref<const Eigen::Vector3d>& e, Eigen::Index& id) {
  if (!facets_->enumerated()) throw std::logic_error("TubeCutSolver::most_violated_facet: n = 3 only");
  return facets_->most_violated(e, id);
}

// The pool's row k, s aᵀ(f − x̄0) <= h, as −s aᵀ x̄0 <= h − s aᵀf, the offset rounded outwards:
// the rounding of aᵀf (γ_n Σ|a_j f_j|) and of the two subtractions is covered by
// (2n + 2)u (h + Σ|a_j f_j|) (8u for n = 3, where the table's normal is used as it is stored).
double TubeCutSolver::facet_offset(Eigen::Index k, const Eigen::Ref<const Eigen::VectorXd>& f) const {
  if (facets_->enumerated()) {
    const Eigen::Index id = pool_[static_cast<std::size_t>(k)];
    const Eigen::Index i = id / 2;
    const double s = id % 2 == 0 ? 1.0 : -1.0;
    const Eigen::Vector3d a = facets_->normal(i);
    const double h = facets_->support(i);
    const double t = s * a.dot(f.head<3>());
    const double mag = h + a.cwiseAbs().dot(f.head<3>().cwiseAbs());
    return (h - t) + 8 * kEps * mag;
  }
  const auto a = pool_A_.row(k);
  const double h = pool_h_(k);
  const double t = a.dot(f.head(n_).transpose());
  const double mag = h + a.cwiseAbs().dot(f.head(n_).cwiseAbs().transpose());
  return (h - t) + static_cast<double>(2 * n_ + 2) * kEps * mag;
}

void TubeCutSolver::reset() {
  C_.conservativeResize(m0_, Eigen::NoChange);
  d_.conservativeResize(m0_);
  for (Eigen::Index id : pool_) in_pool_[static_cast<std::size_t>(id)] = 0;
  pool_.clear();
  pooled_spans_.clear();
  pool_A_.resize(0, n_);
  pool_h_.resize(0);
  if (separator_) separator_ = std::make_unique<FacetSeparator>(facets_);  // its basis too
  solver_.setup(H_, C_, E_, lo_, hi_);
}

void TubeCutSolver::add_row(const Eigen::Ref<const Eigen::VectorXd>& a, double h) {
  const Eigen::Index r = C_.rows();
  C_.conservativeResize(r + 1, Eigen::NoChange);
  C_.row(r).setZero();
  C_.row(r).head(n_) = -a.transpose();
  const Eigen::Index k = pool_A_.rows();
  pool_A_.conservativeResize(k + 1, Eigen::NoChange);
  pool_A_.row(k) = a.transpose();
  pool_h_.conservativeResize(k + 1);
  pool_h_(k) = h;
}

void TubeCutSolver::add_facet(Eigen::Index id) {
  const double s = id % 2 == 0 ? 1.0 : -1.0;
  pool_.push_back(id);
  in_pool_[static_cast<std::size_t>(id)] = 1;
  add_row(s * facets_->normal(id / 2), facets_->support(id / 2));
  solver_.setup(H_, C_, E_, lo_, hi_);
}

bool TubeCutSolver::add_oracle_facet(const FacetSeparator::Result& s) {
  std::vector<Eigen::Index> key = s.span;
  key.push_back(s.side);
  if (!pooled_spans_.emplace(std::move(key), 1).second) return false;
  add_row(s.normal, s.support);
  return true;
}

const QpResult& TubeCutSolver::solve(const Eigen::Ref<const Eigen::VectorXd>& g, const Eigen::Ref<const Eigen::VectorXd>& d,
                                     const Eigen::Ref<const Eigen::VectorXd>& f, std::span<const ActiveConstraint> warm) {
  if (g.size() != z_full_.size() || d.size() != m0_ || f.size() != n_)
    throw std::invalid_argument("TubeCutSolver::solve: g, d, f must be those of the λ problem");
  g_ = g.head(ny_);
  const auto fill_offsets = [&] {
    d_.resize(C_.rows());
    d_.head(m0_) = d;
    for (Eigen::Index k = 0; k < pool_A_.rows(); ++k) d_(m0_ + k) = facet_offset(k, f);
  };
  fill_offsets();
  warm_.assign(warm.begin(), warm.end());
  const double tol = options_.feasibility_tolerance;
  int iterations = 0;
  rounds_ = 0;
  last_violation_ = 0;
  for (;;) {
    ++rounds_;
    const QpResult& r = solver_.solve(g_, d_, f_, warm_);
    iterations += r.iterations;
    result_ = r;
    result_.iterations = iterations;
    if (r.status != QpStatus::Solved) return result_;
    if (!separator_) {
      const Eigen::Vector3d e = f.head<3>() - r.z.head<3>();
      Eigen::Index id = 0;
      last_violation_ = most_violated_facet(e, id);
      if (last_violation_ <= tol) break;
      if (in_pool_[static_cast<std::size_t>(id)] || rounds_ > kMaxRounds) {
        // A pooled row violated beyond the solver's tolerance (rounding of the offset only moves it
        // outwards), or too many rounds: not an answer.
        result_.status = in_pool_[static_cast<std::size_t>(id)] ? QpStatus::NumericalFailure : QpStatus::IterationLimit;
        result_.detail = "Z's facet rows on demand: no convergence";
        return result_;
      }
      warm_ = r.active_set;  // read before setup() invalidates the result
      add_facet(id);
    } else {
      // The oracle at the computed e = fl(f − x̄0*), which is off the exact one by at most
      // u‖e‖₂: the distance certificate is asked for with the tolerance less twice that.
      const Eigen::VectorXd e = f.head(n_) - r.z.head(n_);
      const FacetSeparator::Result& s = separator_->separate(e, tol - 2 * kEps * e.norm());
      last_violation_ = s.violation;
      if (s.answer == FacetSeparator::Answer::Inside) break;
      const bool violated = s.answer == FacetSeparator::Answer::Violated;
      if (!violated || rounds_ > kMaxRounds || !add_oracle_facet(s)) {
        // The oracle could not decide, a pooled row violated beyond the solver's tolerance, or
        // too many rounds: not an answer.
        result_.status = violated && rounds_ > kMaxRounds ? QpStatus::IterationLimit : QpStatus::NumericalFailure;
        result_.detail = violated ? "Z's facet rows on demand: no convergence"
                                  : "Z's facet rows on demand: the facet oracle did not decide";
        return result_;
      }
      // More rows in the same round: the next iterate lies about on the new row's hyperplane,
      // near e moved onto it; where that point is outside Z the oracle's facet there is the
      // likely next cut. Each is a valid row (pooled unless it is already); only the first had
      // to be violated by e. One setup of the solver for all of them.
      Eigen::VectorXd point = e - s.violation * s.normal;
      for (int extra = 0; extra < kExtraCuts; ++extra) {
        const FacetSeparator::Result& t = separator_->separate(point, tol);
        if (t.answer != FacetSeparator::Answer::Violated) break;
        point -= t.violation * t.normal;
        add_oracle_facet(t);
      }
      warm_ = r.active_set;  // read before setup() invalidates the result
      solver_.setup(H_, C_, E_, lo_, hi_);
    }
    fill_offsets();
  }
  z_full_.setZero();
  z_full_.head(ny_) = result_.z;
  return result_;
}

Qp TubeCutSolver::make_qp() const {
  Qp qp;
  qp.H = H_;
  qp.g = g_;
  qp.C = C_;
  qp.d = d_;  // the λ problem's offsets and the pool's facet offsets (solve() keeps them sized)
  qp.lo = lo_;
  qp.hi = hi_;
  qp.E = E_;
  qp.f = f_;
  return qp;
}

}  // namespace tubecert::mpc
