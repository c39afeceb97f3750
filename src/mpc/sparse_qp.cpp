// The sparse QP backend (sparse_qp.h): a Mehrotra interior point whose KKT systems are
// factorised by SuiteSparse LDL in an AMD ordering, a polish on the identified active set,
// and an elastic LP whose multipliers are the Farkas certificate of an infeasible problem.
#include "tubecert/mpc/sparse_qp.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

extern "C" {
#include <amd.h>
#include <ldl.h>
}

namespace tubecert::mpc {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

[[noreturn]] void fail(const std::string& message) { throw std::invalid_argument("sparse QP: " + message); }

double inf_norm(const Eigen::VectorXd& v) { return v.size() == 0 ? 0.0 : v.lpNorm<Eigen::Infinity>(); }

bool all_finite(const SparseMatrixD& M) {
  for (Eigen::Index k = 0; k < M.nonZeros(); ++k)
    if (!std::isfinite(M.valuePtr()[k])) return false;
  return true;
}

// One KKT matrix of a fixed pattern,
//     [ H + δ_p I   Gᵀ       Eᵀ  ]
//     [ G           diag(γ)  0   ]
//     [ E           0        ε_E ]
// stored with both triangles (LDL reads the upper triangle of the permuted matrix), with its
// AMD ordering and symbolic LDLᵀ factorisation. γ (the G block's diagonal) changes per
// factorisation; `reg` is what the factorised matrix has in addition to the exact one (the
// regularisation that iterative refinement removes).
class Kkt {
 public:
  int nw = 0, mi = 0, p = 0, N = 0;

  void build(const SparseMatrixD& H, const SparseMatrixD& G, const SparseMatrixD& E, double dp, double dd) {
    nw = static_cast<int>(H.rows());
    mi = static_cast<int>(G.rows());
    p = static_cast<int>(E.rows());
    N = nw + mi + p;
    dp_ = dp;
    dd_ = dd;
    std::vector<Eigen::Triplet<double, int>> t;
    t.reserve(static_cast<std::size_t>(H.nonZeros() + 2 * G.nonZeros() + 2 * E.nonZeros() + N));
    for (int c = 0; c < H.outerSize(); ++c)
      for (SparseMatrixD::InnerIterator it(H, c); it; ++it) t.emplace_back(it.row(), it.col(), it.value());
    for (int j = 0; j < nw; ++j) t.emplace_back(j, j, dp);
    for (int c = 0; c < G.outerSize(); ++c)
      for (SparseMatrixD::InnerIterator it(G, c); it; ++it) {
        t.emplace_back(nw + it.row(), it.col(), it.value());
        t.emplace_back(it.col(), nw + it.row(), it.value());
      }
    for (int r = 0; r < mi; ++r) t.emplace_back(nw + r, nw + r, 0.0);
    for (int c = 0; c < E.outerSize(); ++c)
      for (SparseMatrixD::InnerIterator it(E, c); it; ++it) {
        t.emplace_back(nw + mi + it.row(), it.col(), it.value());
        t.emplace_back(it.col(), nw + mi + it.row(), it.value());
      }
    for (int r = 0; r < p; ++r) t.emplace_back(nw + mi + r, nw + mi + r, -dd);
    K_.resize(N, N);
    K_.setFromTriplets(t.begin(), t.end());
    K_.makeCompressed();
    diag_.assign(static_cast<std::size_t>(N), -1);
    for (int c = 0; c < N; ++c)
      for (int k = K_.outerIndexPtr()[c]; k < K_.outerIndexPtr()[c + 1]; ++k)
        if (K_.innerIndexPtr()[k] == c) diag_[static_cast<std::size_t>(c)] = k;
    reg_ = Eigen::VectorXd::Zero(N);
    reg_.head(nw).setConstant(dp);
    reg_.tail(p).setConstant(-dd);
    hdiag_ = Eigen::VectorXd::Zero(nw);
    for (int c = 0; c < H.outerSize(); ++c)
      for (SparseMatrixD::InnerIterator it(H, c); it; ++it)
        if (it.row() == it.col()) hdiag_(c) += it.value();

    // AMD ordering and the symbolic factorisation (once per pattern).
    P_.resize(static_cast<std::size_t>(N));
    Pinv_.resize(static_cast<std::size_t>(N));
    if (N > 0) {
      const int status = amd_order(N, K_.outerIndexPtr(), K_.innerIndexPtr(), P_.data(), nullptr, nullptr);
      if (status != AMD_OK) fail(fmt::format("AMD ordering failed (status {})", status));
    }
    Lp_.assign(static_cast<std::size_t>(N) + 1, 0);
    Parent_.resize(static_cast<std::size_t>(N));
    Lnz_.resize(static_cast<std::size_t>(N));
    Flag_.resize(static_cast<std::size_t>(N));
    Pattern_.resize(static_cast<std::size_t>(N));
    D_.resize(static_cast<std::size_t>(N));
    Y_.resize(static_cast<std::size_t>(N));
    work_.resize(static_cast<std::size_t>(N));
    if (N > 0)
      ldl_symbolic(N, K_.outerIndexPtr(), K_.innerIndexPtr(), Lp_.data(), Parent_.data(), Lnz_.data(), Flag_.data(),
                   P_.data(), Pinv_.data());
    Li_.resize(static_cast<std::size_t>(std::max(Lp_[static_cast<std::size_t>(N)], 1)));
    Lx_.resize(Li_.size());
  }

  // Sets the G block's diagonal to gexact − δ_d·mask (gexact the exact value, mask 0 or 1:
  // whether the row is regularised) and factorises. A zero or non-finite pivot (a
  // quasi-definite matrix has none in exact arithmetic; rounding can make one when W spans
  // many orders of magnitude) is retried with δ_p and δ_d multiplied by 100, up to three
  // times; refinement then removes the larger regularisation. False when all attempts fail.
  bool factor(const Eigen::VectorXd& gexact, const Eigen::VectorXd& mask) {
    double dp = dp_, dd = dd_;
    for (int attempt = 0; attempt < 4; ++attempt, dp *= 100, dd *= 100) {
      for (int j = 0; j < nw; ++j) K_.valuePtr()[diag_[static_cast<std::size_t>(j)]] = hdiag_(j) + dp;
      for (int r = 0; r < mi; ++r)
        K_.valuePtr()[diag_[static_cast<std::size_t>(nw + r)]] = gexact(r) - dd * mask(r);
      for (int r = 0; r < p; ++r) K_.valuePtr()[diag_[static_cast<std::size_t>(nw + mi + r)]] = -dd;
      reg_.head(nw).setConstant(dp);
      reg_.segment(nw, mi) = -dd * mask;
      reg_.tail(p).setConstant(-dd);
      if (N == 0) return true;
      const int d = ldl_numeric(N, K_.outerIndexPtr(), K_.innerIndexPtr(), K_.valuePtr(), Lp_.data(), Parent_.data(),
                                Lnz_.data(), Li_.data(), Lx_.data(), D_.data(), Y_.data(), Pattern_.data(),
                                Flag_.data(), P_.data(), Pinv_.data());
      bool ok = d == N;
      for (int k = 0; ok && k < N; ++k) ok = std::isfinite(D_[static_cast<std::size_t>(k)]);
      if (ok) return true;
    }
    return false;
  }

  // x = (factorised K)⁻¹ b, then refinement against the exact matrix (K − diag(reg)).
  void solve(const Eigen::VectorXd& b, Eigen::VectorXd& x, int refinement_steps) {
    x.resize(N);
    triangular_solve(b, x);
    const double bnorm = inf_norm(b);
    for (int step = 0; step < refinement_steps; ++step) {
      res_.noalias() = K_ * x;
      res_ -= reg_.cwiseProduct(x);
      res_ = b - res_;
      if (inf_norm(res_) <= 1e-15 * (1.0 + bnorm)) break;
      triangular_solve(res_, corr_);
      x += corr_;
    }
  }

  Eigen::Index factor_nonzeros() const { return N > 0 ? Lp_[static_cast<std::size_t>(N)] : 0; }
  double primal_regularisation() const { return dp_; }
  double dual_regularisation() const { return dd_; }

 private:
  void triangular_solve(const Eigen::VectorXd& b, Eigen::VectorXd& x) {
    x.resize(N);
    if (N == 0) return;
    ldl_perm(N, work_.data(), const_cast<double*>(b.data()), P_.data());
    ldl_lsolve(N, work_.data(), Lp_.data(), Li_.data(), Lx_.data());
    ldl_dsolve(N, work_.data(), D_.data());
    ldl_ltsolve(N, work_.data(), Lp_.data(), Li_.data(), Lx_.data());
    ldl_permt(N, x.data(), work_.data(), P_.data());
  }

  SparseMatrixD K_;
  std::vector<int> diag_;
  Eigen::VectorXd reg_, res_, corr_, hdiag_;
  double dp_ = 0, dd_ = 0;
  std::vector<int> P_, Pinv_, Lp_, Parent_, Lnz_, Flag_, Pattern_, Li_;
  std::vector<double> Lx_, D_, Y_, work_;
};

// The same Newton systems with the inequality block eliminated: with W̃ = W + δ_d I,
//     dy = W̃⁻¹ (G dw − r2),   [ H + δ_p I + Gᵀ W̃⁻¹ G   Eᵀ   ] [dw]   [ r1 + Gᵀ W̃⁻¹ r2 ]
//                              [ E                     −δ_d I ] [dμ] = [ r3             ]
// (exact block elimination of the regularised full system, so the two give the same step up
// to rounding). Its dimension is nw + p instead of nw + mi + p; a row of G couples only the
// variables it touches, so the pattern of GᵀG is that of the stage blocks. Refinement is
// against the unregularised full system, as for Kkt. Used for the main interior point; the
// polish (W = 0 on active rows) and the elastic LP use the full Kkt.
class ReducedKkt {
 public:
  void build(const SparseMatrixD& H, const SparseMatrixD& G, const SparseMatrixD& E, double dp, double dd) {
    nw_ = static_cast<int>(H.rows());
    mi_ = static_cast<int>(G.rows());
    p_ = static_cast<int>(E.rows());
    N_ = nw_ + p_;
    dp_ = dp;
    dd_ = dd;
    // Rows of G as (column, value) lists.
    const SparseMatrixD Gr = G;  // column-major: gather by row
    row_start_.assign(static_cast<std::size_t>(mi_) + 1, 0);
    for (int c = 0; c < Gr.outerSize(); ++c)
      for (SparseMatrixD::InnerIterator it(Gr, c); it; ++it) ++row_start_[static_cast<std::size_t>(it.row()) + 1];
    for (int r = 0; r < mi_; ++r) row_start_[static_cast<std::size_t>(r) + 1] += row_start_[static_cast<std::size_t>(r)];
    row_col_.resize(static_cast<std::size_t>(row_start_.back()));
    row_val_.resize(row_col_.size());
    std::vector<int> fillp(row_start_.begin(), row_start_.end() - 1);
    for (int c = 0; c < Gr.outerSize(); ++c)
      for (SparseMatrixD::InnerIterator it(Gr, c); it; ++it) {
        const int k = fillp[static_cast<std::size_t>(it.row())]++;
        row_col_[static_cast<std::size_t>(k)] = c;
        row_val_[static_cast<std::size_t>(k)] = it.value();
      }
    std::vector<Eigen::Triplet<double, int>> t;
    for (int c = 0; c < H.outerSize(); ++c)
      for (SparseMatrixD::InnerIterator it(H, c); it; ++it) t.emplace_back(it.row(), it.col(), it.value());
    for (int j = 0; j < nw_; ++j) t.emplace_back(j, j, dp);
    for (int c = 0; c < E.outerSize(); ++c)
      for (SparseMatrixD::InnerIterator it(E, c); it; ++it) {
        t.emplace_back(nw_ + it.row(), it.col(), it.value());
        t.emplace_back(it.col(), nw_ + it.row(), it.value());
      }
    for (int r = 0; r < p_; ++r) t.emplace_back(nw_ + r, nw_ + r, -dd);
    for (int r = 0; r < mi_; ++r)
      for (int a = row_start_[static_cast<std::size_t>(r)]; a < row_start_[static_cast<std::size_t>(r) + 1]; ++a)
        for (int b = row_start_[static_cast<std::size_t>(r)]; b < row_start_[static_cast<std::size_t>(r) + 1]; ++b)
          t.emplace_back(row_col_[static_cast<std::size_t>(a)], row_col_[static_cast<std::size_t>(b)], 0.0);
    K_.resize(N_, N_);
    K_.setFromTriplets(t.begin(), t.end());
    K_.makeCompressed();
    base_.assign(K_.valuePtr(), K_.valuePtr() + K_.nonZeros());
    auto position = [&](int i, int j) {
      const int* begin = K_.innerIndexPtr() + K_.outerIndexPtr()[j];
      const int* end = K_.innerIndexPtr() + K_.outerIndexPtr()[j + 1];
      return static_cast<int>(std::lower_bound(begin, end, i) - K_.innerIndexPtr());
    };
    pair_pos_.clear();
    for (int r = 0; r < mi_; ++r)
      for (int a = row_start_[static_cast<std::size_t>(r)]; a < row_start_[static_cast<std::size_t>(r) + 1]; ++a)
        for (int b = row_start_[static_cast<std::size_t>(r)]; b < row_start_[static_cast<std::size_t>(r) + 1]; ++b)
          pair_pos_.push_back(position(row_col_[static_cast<std::size_t>(a)], row_col_[static_cast<std::size_t>(b)]));
    diag_.resize(static_cast<std::size_t>(N_));
    for (int j = 0; j < N_; ++j) diag_[static_cast<std::size_t>(j)] = position(j, j);
    P_.resize(static_cast<std::size_t>(N_));
    Pinv_.resize(static_cast<std::size_t>(N_));
    if (N_ > 0) {
      const int status = amd_order(N_, K_.outerIndexPtr(), K_.innerIndexPtr(), P_.data(), nullptr, nullptr);
      if (status != AMD_OK) fail(fmt::format("AMD ordering failed (status {})", status));
    }
    Lp_.assign(static_cast<std::size_t>(N_) + 1, 0);
    Parent_.resize(static_cast<std::size_t>(N_));
    Lnz_.resize(static_cast<std::size_t>(N_));
    Flag_.resize(static_cast<std::size_t>(N_));
    Pattern_.resize(static_cast<std::size_t>(N_));
    D_.resize(static_cast<std::size_t>(N_));
    Y_.resize(static_cast<std::size_t>(N_));
    work_.resize(static_cast<std::size_t>(N_));
    if (N_ > 0)
      ldl_symbolic(N_, K_.outerIndexPtr(), K_.innerIndexPtr(), Lp_.data(), Parent_.data(), Lnz_.data(), Flag_.data(),
                   P_.data(), Pinv_.data());
    Li_.resize(static_cast<std::size_t>(std::max(Lp_[static_cast<std::size_t>(N_)], 1)));
    Lx_.resize(Li_.size());
  }

  // W: the exact (positive) diagonal of the inequality block. Retries like Kkt::factor.
  bool factor(const Eigen::VectorXd& W) {
    W_ = W;
    double dp = dp_, dd = dd_;
    for (int attempt = 0; attempt < 4; ++attempt, dp *= 100, dd *= 100) {
      std::copy(base_.begin(), base_.end(), K_.valuePtr());
      for (int j = 0; j < nw_; ++j) K_.valuePtr()[diag_[static_cast<std::size_t>(j)]] += dp - dp_;
      for (int r = 0; r < p_; ++r) K_.valuePtr()[diag_[static_cast<std::size_t>(nw_ + r)]] = -dd;
      theta_.resize(mi_);
      std::size_t k = 0;
      for (int r = 0; r < mi_; ++r) {
        const double th = 1.0 / (W(r) + dd);
        theta_(r) = th;
        for (int a = row_start_[static_cast<std::size_t>(r)]; a < row_start_[static_cast<std::size_t>(r) + 1]; ++a)
          for (int b = row_start_[static_cast<std::size_t>(r)]; b < row_start_[static_cast<std::size_t>(r) + 1]; ++b)
            K_.valuePtr()[pair_pos_[k++]] += th * row_val_[static_cast<std::size_t>(a)] * row_val_[static_cast<std::size_t>(b)];
      }
      cur_dp_ = dp;
      cur_dd_ = dd;
      if (N_ == 0) return true;
      const int d = ldl_numeric(N_, K_.outerIndexPtr(), K_.innerIndexPtr(), K_.valuePtr(), Lp_.data(), Parent_.data(),
                                Lnz_.data(), Li_.data(), Lx_.data(), D_.data(), Y_.data(), Pattern_.data(),
                                Flag_.data(), P_.data(), Pinv_.data());
      bool ok = d == N_ && theta_.allFinite();
      for (int j = 0; ok && j < N_; ++j) ok = std::isfinite(D_[static_cast<std::size_t>(j)]);
      if (ok) return true;
    }
    return false;
  }

  // The full system's solution x = (dw, dy, dμ) for b = (r1, r2, r3), refined against the
  // exact full matrix [H Gᵀ Eᵀ; G −W 0; E 0 0] (H, G, E as given here).
  void solve(const SparseMatrixD& H, const SparseMatrixD& G, const SparseMatrixD& Gt, const SparseMatrixD& E,
             const SparseMatrixD& Et, const Eigen::VectorXd& b, Eigen::VectorXd& x, int refinement_steps,
             double stop) {
    x.resize(nw_ + mi_ + p_);
    eliminate_and_solve(G, Gt, b, x);
    const double bnorm = inf_norm(b);
    for (int step = 0; step < refinement_steps; ++step) {
      res_.resize(b.size());
      const auto xw = x.head(nw_);
      const auto xy = x.segment(nw_, mi_);
      const auto xm = x.tail(p_);
      res_.head(nw_).noalias() = H * xw;
      res_.head(nw_).noalias() += Gt * xy;
      res_.head(nw_).noalias() += Et * xm;
      res_.segment(nw_, mi_).noalias() = G * xw;
      res_.segment(nw_, mi_) -= W_.cwiseProduct(xy);
      res_.tail(p_).noalias() = E * xw;
      res_ = b - res_;
      if (inf_norm(res_) <= stop * (1.0 + bnorm)) break;
      eliminate_and_solve(G, Gt, res_, corr_);
      x += corr_;
    }
  }

  Eigen::Index factor_nonzeros() const { return N_ > 0 ? Lp_[static_cast<std::size_t>(N_)] : 0; }
  int dimension() const { return N_; }

 private:
  void eliminate_and_solve(const SparseMatrixD& G, const SparseMatrixD& Gt, const Eigen::VectorXd& b,
                           Eigen::VectorXd& x) {
    x.resize(nw_ + mi_ + p_);
    rhs_.resize(N_);
    tmp_ = theta_.cwiseProduct(b.segment(nw_, mi_));
    rhs_.head(nw_) = b.head(nw_);
    rhs_.head(nw_).noalias() += Gt * tmp_;
    rhs_.tail(p_) = b.tail(p_);
    if (N_ > 0) {
      ldl_perm(N_, work_.data(), rhs_.data(), P_.data());
      ldl_lsolve(N_, work_.data(), Lp_.data(), Li_.data(), Lx_.data());
      ldl_dsolve(N_, work_.data(), D_.data());
      ldl_ltsolve(N_, work_.data(), Lp_.data(), Li_.data(), Lx_.data());
      ldl_permt(N_, rhs_.data(), work_.data(), P_.data());
    }
    x.head(nw_) = rhs_.head(nw_);
    x.tail(p_) = rhs_.tail(p_);
    tmp_.noalias() = G * x.head(nw_);
    x.segment(nw_, mi_) = theta_.cwiseProduct(tmp_ - b.segment(nw_, mi_));
  }

  int nw_ = 0, mi_ = 0, p_ = 0, N_ = 0;
  double dp_ = 0, dd_ = 0, cur_dp_ = 0, cur_dd_ = 0;
  SparseMatrixD K_;
  std::vector<double> base_;
  std::vector<int> row_start_, row_col_, pair_pos_, diag_;
  std::vector<double> row_val_;
  Eigen::VectorXd W_, theta_, res_, corr_, rhs_, tmp_;
  std::vector<int> P_, Pinv_, Lp_, Parent_, Lnz_, Flag_, Pattern_, Li_;
  std::vector<double> Lx_, D_, Y_, work_;
};

// A problem as the interior point sees it: minimise ½wᵀHw + qᵀw s.t. G w <= h, E w = f.
struct IpmProblem {
  SparseMatrixD H, G, Gt, E, Et;
  Kkt kkt;                // the full KKT matrix (polish, elastic phase)
  bool reduced = false;   // the interior point's steps by ReducedKkt
  ReducedKkt rkkt;
  int nw = 0, mi = 0, p = 0;

  void build(SparseMatrixD H_, SparseMatrixD G_, SparseMatrixD E_, const SparseQpOptions& o, bool use_reduced) {
    H = std::move(H_);
    G = std::move(G_);
    E = std::move(E_);
    Gt = G.transpose();
    Et = E.transpose();
    nw = static_cast<int>(H.rows());
    mi = static_cast<int>(G.rows());
    p = static_cast<int>(E.rows());
    kkt.build(H, G, E, o.primal_regularisation, o.dual_regularisation);
    reduced = use_reduced;
    if (reduced) rkkt.build(H, G, E, o.primal_regularisation, o.dual_regularisation);
  }

  // The interior point's factorisation with inequality block −W and its solves.
  bool factor_step(const Eigen::VectorXd& W) {
    if (reduced) return rkkt.factor(W);
    return kkt.factor(-W, Eigen::VectorXd::Ones(mi));
  }
  void solve_step(const Eigen::VectorXd& b, Eigen::VectorXd& x, int refinement_steps) {
    // A step needs only a moderately accurate direction (the polish decides the final
    // accuracy): refine while the residual exceeds 1e-10 relative.
    if (reduced) rkkt.solve(H, G, Gt, E, Et, b, x, refinement_steps, 1e-10);
    else kkt.solve(b, x, refinement_steps);
  }
};

struct Iterate {
  Eigen::VectorXd w, s, y, mu;
};

enum class IpmEnd { Converged, Stalled, IterationLimit, NumericalFailure };

struct IpmReport {
  IpmEnd end = IpmEnd::NumericalFailure;
  int iterations = 0;
  double primal_scaled = kInf;  // the last primal residual over its scale
};

// max_i |r_i| / (1 + |a_i| + |b_i|): a residual r = a + … − b measured row by row against the
// terms it is made of (a far-away bound does not loosen the test of the other rows).
double row_relative(const Eigen::VectorXd& r, const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  double out = 0;
  for (Eigen::Index i = 0; i < r.size(); ++i) out = std::max(out, std::abs(r(i)) / (1.0 + std::abs(a(i)) + std::abs(b(i))));
  return out;
}

// Largest α in (0, 1] with v + α dv >= 0 (1 when no entry decreases).
double max_step(const Eigen::VectorXd& v, const Eigen::VectorXd& dv) {
  double a = 1.0;
  for (Eigen::Index i = 0; i < v.size(); ++i)
    if (dv(i) < 0) a = std::min(a, -v(i) / dv(i));
  return a;
}

// Mehrotra predictor–corrector from the standard starting point (the minimiser of
// ½wᵀHw + qᵀw + ½‖s‖² on G w + s = h, E w = f, shifted into the interior).
IpmReport run_ipm(IpmProblem& P, const Eigen::VectorXd& q, const Eigen::VectorXd& h, const Eigen::VectorXd& f,
                  const SparseQpOptions& o, bool watch_infeasibility, Iterate& it) {
  const int nw = P.nw, mi = P.mi, p = P.p;
  Eigen::VectorXd b(nw + mi + p), x;
  IpmReport rep;

  if (!P.factor_step(Eigen::VectorXd::Ones(mi))) return rep;
  b << -q, h, f;
  P.solve_step(b, x, o.refinement_steps);
  it.w = x.head(nw);
  it.y = x.segment(nw, mi);  // = G w − h
  it.mu = x.tail(p);
  it.s = -it.y;
  if (mi > 0) {
    const double ap = -it.s.minCoeff();
    if (ap >= 0) it.s.array() += 1.0 + ap;
    const double ad = -it.y.minCoeff();
    if (ad >= 0) it.y.array() += 1.0 + ad;
  }

  Eigen::VectorXd rd(nw), rp(mi), re(p), Hw(nw), Gw(mi), Gty(nw), Ety(nw), Ew(p);
  Eigen::VectorXd dw, dy, dmu, ds(mi), ds_a(mi), dy_a(mi), gamma(mi);
  std::vector<double> history;
  for (int k = 0;; ++k) {
    Hw.noalias() = P.H * it.w;
    Gw.noalias() = P.G * it.w;
    Gty.noalias() = P.Gt * it.y;
    Ety.noalias() = P.Et * it.mu;
    Ew.noalias() = P.E * it.w;
    rd = Hw + q + Gty + Ety;
    rp = Gw + it.s - h;
    re = Ew - f;
    const double gap = mi > 0 ? it.s.dot(it.y) : 0.0;
    const double obj = 0.5 * it.w.dot(Hw) + q.dot(it.w);
    const double sd = 1.0 + std::max({inf_norm(Hw), inf_norm(q), inf_norm(Gty), inf_norm(Ety)});
    const double pres = std::max(row_relative(rp, Gw, h), row_relative(re, Ew, f));
    rep.iterations = k;
    rep.primal_scaled = pres;
    if (!std::isfinite(obj) || !std::isfinite(gap) || !rd.allFinite() || !std::isfinite(pres)) {
      rep.end = IpmEnd::NumericalFailure;
      return rep;
    }
    if (inf_norm(rd) <= o.tolerance * sd && pres <= o.tolerance && gap <= o.tolerance * (1.0 + std::abs(obj))) {
      rep.end = IpmEnd::Converged;
      return rep;
    }
    history.push_back(pres);
    if (watch_infeasibility && pres > o.tolerance) {
      // A primal residual that no longer falls, or multipliers running away, is what an
      // infeasible problem looks like to the interior point; the elastic phase decides.
      if (k >= 8 && pres > 0.5 * history[static_cast<std::size_t>(k - 4)]) {
        rep.end = IpmEnd::Stalled;
        return rep;
      }
      if (mi > 0 && inf_norm(it.y) > 1e12) {
        rep.end = IpmEnd::Stalled;
        return rep;
      }
    }
    if (k >= o.max_iterations) {
      rep.end = IpmEnd::IterationLimit;
      return rep;
    }

    const double mu_c = mi > 0 ? gap / mi : 0.0;
    gamma = it.s.cwiseQuotient(it.y);
    if (!P.factor_step(gamma)) {
      rep.end = IpmEnd::NumericalFailure;
      return rep;
    }
    // Predictor (affine scaling): r_c = s∘y.
    b << -rd, -rp + it.s, -re;
    P.solve_step(b, x, o.refinement_steps);
    dw = x.head(nw);
    dy_a = x.segment(nw, mi);
    ds_a.noalias() = -rp - P.G * dw;
    double alpha = std::min(max_step(it.s, ds_a), max_step(it.y, dy_a));
    double sigma = 0;
    if (mi > 0) {
      const double mu_aff = (it.s + alpha * ds_a).dot(it.y + alpha * dy_a) / mi;
      sigma = std::clamp(std::pow(mu_aff / std::max(mu_c, 1e-300), 3.0), 0.0, 1.0);
    }
    // Corrector: r_c = s∘y + ds_a∘dy_a − σμ.
    Eigen::VectorXd rc = it.s.cwiseProduct(it.y) + ds_a.cwiseProduct(dy_a);
    rc.array() -= sigma * mu_c;
    b << -rd, -rp + rc.cwiseQuotient(it.y), -re;
    P.solve_step(b, x, o.refinement_steps);
    dw = x.head(nw);
    dy = x.segment(nw, mi);
    dmu = x.tail(p);
    ds.noalias() = -rp - P.G * dw;
    alpha = std::min(1.0, 0.99 * std::min(max_step(it.s, ds), max_step(it.y, dy)));
    if (mi == 0) alpha = 1.0;
    it.w += alpha * dw;
    it.s += alpha * ds;
    it.y += alpha * dy;
    it.mu += alpha * dmu;
  }
}

}  // namespace

// ---------------------------------------------------------------------------------------

void SparseQp::validate() const {
  const Eigen::Index n = H.rows();
  if (n < 1 || H.cols() != n) fail(fmt::format("H must be square with at least one row, got {}x{}", H.rows(), H.cols()));
  if (!all_finite(H)) fail("H must be finite");
  const SparseMatrixD Ht = H.transpose();
  const double scale = H.nonZeros() > 0 ? H.coeffs().cwiseAbs().maxCoeff() : 0.0;
  if (H.nonZeros() > 0 && (SparseMatrixD(H - Ht)).coeffs().cwiseAbs().maxCoeff() > 1e-12 * scale)
    fail("H must be symmetric (both triangles stored)");
  if (g.size() != n) fail(fmt::format("g must have {} entries (one per variable), got {}", n, g.size()));
  if (C.rows() > 0 && C.cols() != n) fail(fmt::format("C must have {} columns, got {}", n, C.cols()));
  if (E.rows() > 0 && E.cols() != n) fail(fmt::format("E must have {} columns, got {}", n, E.cols()));
  if (d.size() != C.rows()) fail(fmt::format("d must have {} entries (one per row of C), got {}", C.rows(), d.size()));
  if (f.size() != E.rows()) fail(fmt::format("f must have {} entries (one per row of E), got {}", E.rows(), f.size()));
  if (!all_finite(C)) fail("C must be finite");
  if (!all_finite(E)) fail("E must be finite");
  if (!g.allFinite()) fail("g must be finite");
  if (!d.allFinite()) fail("d must be finite");
  if (!f.allFinite()) fail("f must be finite");
  if (lo.size() != 0 && lo.size() != n) fail(fmt::format("lo must have {} entries or none, got {}", n, lo.size()));
  if (hi.size() != 0 && hi.size() != n) fail(fmt::format("hi must have {} entries or none, got {}", n, hi.size()));
  for (Eigen::Index j = 0; j < lo.size(); ++j)
    if (std::isnan(lo(j)) || lo(j) == kInf) fail(fmt::format("lo({}) must be a number or -inf, got {}", j, lo(j)));
  for (Eigen::Index j = 0; j < hi.size(); ++j)
    if (std::isnan(hi(j)) || hi(j) == -kInf) fail(fmt::format("hi({}) must be a number or +inf, got {}", j, hi(j)));
}

SparseQp to_sparse(const Qp& qp) {
  qp.validate();
  SparseQp s;
  s.H = qp.H.sparseView(0.0, 0.0);
  s.C = qp.C.sparseView(0.0, 0.0);
  s.E = qp.E.sparseView(0.0, 0.0);
  if (qp.C.rows() == 0) s.C.resize(0, qp.H.rows());
  if (qp.E.rows() == 0) s.E.resize(0, qp.H.rows());
  s.g = qp.g;
  s.d = qp.d;
  s.f = qp.f;
  s.lo = qp.lo;
  s.hi = qp.hi;
  return s;
}

Qp to_dense(const SparseQp& qp) {
  Qp d;
  d.H = Eigen::MatrixXd(qp.H);
  d.C = Eigen::MatrixXd(qp.C);
  d.E = Eigen::MatrixXd(qp.E);
  d.g = qp.g;
  d.d = qp.d;
  d.f = qp.f;
  d.lo = qp.lo;
  d.hi = qp.hi;
  return d;
}

void SparseQpOptions::validate() const {
  auto positive = [](double v, const char* name) {
    if (!std::isfinite(v) || !(v > 0)) fail(fmt::format("options.{} must be finite and > 0, got {}", name, v));
  };
  positive(tolerance, "tolerance");
  positive(primal_regularisation, "primal_regularisation");
  positive(dual_regularisation, "dual_regularisation");
  positive(infeasibility_tolerance, "infeasibility_tolerance");
  if (refinement_steps < 0) fail(fmt::format("options.refinement_steps must be >= 0, got {}", refinement_steps));
  if (max_iterations < 1) fail(fmt::format("options.max_iterations must be >= 1, got {}", max_iterations));
}

// ---------------------------------------------------------------------------------------

struct SparseQpSolver::Impl {
  SparseQpOptions opt;
  bool ready = false;
  int n = 0, m = 0, p = 0;
  // Rows of G: C's rows (scaled by sigma), then one row per finite upper, then lower bound.
  Eigen::VectorXd sigma;
  std::vector<int> upper, lower;  // variable index of each bound row
  Eigen::VectorXd lo, hi;
  int crossed = -1;  // a variable with lo > hi (the QP is infeasible by its bounds alone)
  IpmProblem main;
  // The elastic LP (built on first need: most solvers never see an infeasible problem).
  bool elastic_built = false;
  IpmProblem elastic;
  Iterate it, eit;
  Eigen::VectorXd h, q_el, h_el;
  QpResult result;
  int elastic_iterations = 0;
  bool polished = false;

  int mi() const { return m + static_cast<int>(upper.size() + lower.size()); }

  void build_elastic() {
    // Variables (w, t), t one per row of Ĝ = [G; E; −E]; rows Ĝ w − t <= ĥ and −t <= 0.
    const int nw = n, mg = mi(), mh = mg + 2 * p;
    std::vector<Eigen::Triplet<double, int>> t;
    const SparseMatrixD& G = main.G;
    const SparseMatrixD& E = main.E;
    for (int c = 0; c < G.outerSize(); ++c)
      for (SparseMatrixD::InnerIterator e(G, c); e; ++e) t.emplace_back(e.row(), e.col(), e.value());
    for (int c = 0; c < E.outerSize(); ++c)
      for (SparseMatrixD::InnerIterator e(E, c); e; ++e) {
        t.emplace_back(mg + e.row(), e.col(), e.value());
        t.emplace_back(mg + p + e.row(), e.col(), -e.value());
      }
    for (int r = 0; r < mh; ++r) {
      t.emplace_back(r, nw + r, -1.0);
      t.emplace_back(mh + r, nw + r, -1.0);
    }
    SparseMatrixD Ge(2 * mh, nw + mh);
    Ge.setFromTriplets(t.begin(), t.end());
    Ge.makeCompressed();
    SparseMatrixD He(nw + mh, nw + mh), Ee(0, nw + mh);
    elastic.build(std::move(He), std::move(Ge), std::move(Ee), opt, false);
    q_el = Eigen::VectorXd::Zero(nw + mh);
    q_el.tail(mh).setOnes();
    h_el = Eigen::VectorXd::Zero(2 * mh);
    elastic_built = true;
  }

  void fill_common(const Eigen::Ref<const Eigen::VectorXd>& g) {
    result.z = it.w;
    result.objective = 0.5 * it.w.dot(main.H * it.w) + g.dot(it.w);
    result.lambda_rows = Eigen::VectorXd::Zero(m);
    result.lambda_bounds = Eigen::VectorXd::Zero(n);
    result.lambda_eq = Eigen::VectorXd::Zero(p);
  }

  // Multipliers of G's rows (y, scaled problem) into the QpResult conventions.
  void fill_multipliers(const Eigen::VectorXd& y) {
    for (int i = 0; i < m; ++i) result.lambda_rows(i) = sigma(i) * y(i);
    for (std::size_t k = 0; k < upper.size(); ++k) result.lambda_bounds(upper[k]) += y(m + static_cast<int>(k));
    for (std::size_t k = 0; k < lower.size(); ++k)
      result.lambda_bounds(lower[k]) -= y(m + static_cast<int>(upper.size() + k));
  }

  void list_active(const std::vector<char>& active) {
    result.active_set.clear();
    for (int r = 0; r < mi(); ++r) {
      if (!active[static_cast<std::size_t>(r)]) continue;
      if (r < m) result.active_set.push_back({ActiveConstraint::Kind::Row, r});
      else if (r < m + static_cast<int>(upper.size()))
        result.active_set.push_back({ActiveConstraint::Kind::Upper, upper[static_cast<std::size_t>(r - m)]});
      else
        result.active_set.push_back(
            {ActiveConstraint::Kind::Lower, lower[static_cast<std::size_t>(r - m - static_cast<int>(upper.size()))]});
    }
  }

  // The equality-constrained KKT system of the rows with y > s; accepted only when it is no
  // worse than the interior-point point (see the header).
  bool polish(const Eigen::VectorXd& q, const Eigen::VectorXd& f, std::vector<char>& active) {
    const int mg = mi(), nw = n;
    active.assign(static_cast<std::size_t>(mg), 0);
    Eigen::VectorXd gamma(mg), reg_rows(mg), b(nw + mg + p), x;
    for (int r = 0; r < mg; ++r) {
      const bool a = it.y(r) > it.s(r);
      active[static_cast<std::size_t>(r)] = a;
      // Inactive rows: a huge negative pivot decouples y_r (≈ 1e-14 · g_rᵀw, then set to 0).
      gamma(r) = a ? 0.0 : -1e14;
      reg_rows(r) = a ? 1.0 : 0.0;
    }
    if (!main.kkt.factor(gamma, reg_rows)) return false;
    b.head(nw) = -q;
    for (int r = 0; r < mg; ++r) b(nw + r) = active[static_cast<std::size_t>(r)] ? h(r) : 0.0;
    b.tail(p) = f;
    main.kkt.solve(b, x, std::max(opt.refinement_steps, 3));
    Eigen::VectorXd w = x.head(nw), y = x.segment(nw, mg), mu = x.tail(p);
    for (int r = 0; r < mg; ++r)
      if (!active[static_cast<std::size_t>(r)]) y(r) = 0;
    if (!w.allFinite() || !y.allFinite() || !mu.allFinite()) return false;
    const Eigen::VectorXd Gw = main.G * w, Hw = main.H * w, Gty = main.Gt * y, Ety = main.Et * mu;
    const Eigen::VectorXd rd = Hw + q + Gty + Ety;
    const double sd = 1.0 + std::max({inf_norm(Hw), inf_norm(q), inf_norm(Gty), inf_norm(Ety)});
    double viol = 0;
    for (int r = 0; r < mg; ++r) viol = std::max(viol, (Gw(r) - h(r)) / (1.0 + std::abs(h(r))));
    const Eigen::VectorXd Ew = main.E * w;
    const double eviol = row_relative(Ew - f, Ew, f);
    const double yneg = mg > 0 ? std::max(0.0, -y.minCoeff()) : 0.0;
    const double tol = 10 * opt.tolerance;
    if (inf_norm(rd) > tol * sd || viol > tol || eviol > tol || yneg > tol * (1.0 + inf_norm(y))) return false;
    it.w = w;
    it.y = y.cwiseMax(0.0);
    it.mu = mu;
    it.s = (h - Gw).cwiseMax(0.0);
    return true;
  }

  // The elastic phase: true (and result filled as Infeasible) when it proves infeasibility.
  bool elastic_phase(const Eigen::VectorXd& f) {
    if (!elastic_built) build_elastic();
    const int mg = mi(), mh = mg + 2 * p;
    h_el.head(mg) = h;
    h_el.segment(mg, p) = f;
    h_el.segment(mg + p, p) = -f;
    h_el.segment(mh, mh).setZero();
    const IpmReport rep = run_ipm(elastic, q_el, h_el, Eigen::VectorXd(), opt, false, eit);
    elastic_iterations = rep.iterations;
    if (rep.end != IpmEnd::Converged) return false;
    const double tstar = eit.w.tail(mh).sum();
    const Eigen::VectorXd y = eit.y.head(mg).cwiseMax(0.0);
    const Eigen::VectorXd mu = eit.y.segment(mg, p) - eit.y.segment(mg + p, p);
    // The scale of the certificate's gap: the terms it sums (rows far from the certificate,
    // e.g. a huge bound with y ≈ 0, do not count).
    const double scale = 1.0 + h.cwiseAbs().dot(y) + f.cwiseAbs().dot(mu.cwiseAbs());
    if (!(tstar > opt.infeasibility_tolerance * scale)) return false;
    const double gap = h.dot(y) + f.dot(mu);
    if (!(gap < -0.5 * opt.infeasibility_tolerance * scale)) return false;
    Farkas& F = result.farkas;
    F.y_rows.resize(m);
    for (int i = 0; i < m; ++i) F.y_rows(i) = sigma(i) * y(i);
    F.y_upper = Eigen::VectorXd::Zero(n);
    F.y_lower = Eigen::VectorXd::Zero(n);
    for (std::size_t k = 0; k < upper.size(); ++k) F.y_upper(upper[k]) += y(m + static_cast<int>(k));
    for (std::size_t k = 0; k < lower.size(); ++k) F.y_lower(lower[k]) += y(m + static_cast<int>(upper.size() + k));
    F.mu_eq = mu;
    result.has_farkas = true;
    result.status = QpStatus::Infeasible;
    result.detail = "infeasible: the elastic LP's least total violation is positive; its multipliers are the certificate";
    return true;
  }
};

SparseQpSolver::SparseQpSolver(const SparseQpOptions& options) : impl_(std::make_unique<Impl>()) {
  options.validate();
  impl_->opt = options;
}
SparseQpSolver::~SparseQpSolver() = default;
SparseQpSolver::SparseQpSolver(SparseQpSolver&&) noexcept = default;
SparseQpSolver& SparseQpSolver::operator=(SparseQpSolver&&) noexcept = default;

int SparseQpSolver::elastic_iterations() const { return impl_->elastic_iterations; }
bool SparseQpSolver::polished() const { return impl_->polished; }
Eigen::Index SparseQpSolver::kkt_dimension() const {
  return impl_->main.reduced ? impl_->main.rkkt.dimension() : impl_->main.kkt.N;
}
Eigen::Index SparseQpSolver::factor_nonzeros() const {
  return impl_->main.reduced ? impl_->main.rkkt.factor_nonzeros() : impl_->main.kkt.factor_nonzeros();
}

void SparseQpSolver::setup(const SparseMatrixD& H, const SparseMatrixD& C, const SparseMatrixD& E,
                           const Eigen::VectorXd& lo, const Eigen::VectorXd& hi) {
  Impl& s = *impl_;
  s.ready = false;
  {
    SparseQp check;
    check.H = H;
    check.C = C;
    check.E = E;
    check.lo = lo;
    check.hi = hi;
    check.g = Eigen::VectorXd::Zero(H.rows());
    check.d = Eigen::VectorXd::Zero(C.rows());
    check.f = Eigen::VectorXd::Zero(E.rows());
    check.validate();
  }
  s.n = static_cast<int>(H.rows());
  s.m = static_cast<int>(C.rows());
  s.p = static_cast<int>(E.rows());
  s.lo = lo.size() ? lo : Eigen::VectorXd::Constant(s.n, -kInf);
  s.hi = hi.size() ? hi : Eigen::VectorXd::Constant(s.n, kInf);
  s.crossed = -1;
  s.upper.clear();
  s.lower.clear();
  for (int j = 0; j < s.n; ++j) {
    if (s.lo(j) > s.hi(j) && s.crossed < 0) s.crossed = j;
    if (std::isfinite(s.hi(j))) s.upper.push_back(j);
  }
  for (int j = 0; j < s.n; ++j)
    if (std::isfinite(s.lo(j))) s.lower.push_back(j);

  // Row scaling of C to unit 2-norms (a zero row keeps scale 1).
  Eigen::VectorXd norm2 = Eigen::VectorXd::Zero(s.m);
  for (int c = 0; c < C.outerSize(); ++c)
    for (SparseMatrixD::InnerIterator e(C, c); e; ++e) norm2(e.row()) += e.value() * e.value();
  s.sigma.resize(s.m);
  for (int i = 0; i < s.m; ++i) s.sigma(i) = norm2(i) > 0 ? 1.0 / std::sqrt(norm2(i)) : 1.0;

  std::vector<Eigen::Triplet<double, int>> t;
  for (int c = 0; c < C.outerSize(); ++c)
    for (SparseMatrixD::InnerIterator e(C, c); e; ++e) t.emplace_back(e.row(), e.col(), s.sigma(e.row()) * e.value());
  int r = s.m;
  for (int j : s.upper) t.emplace_back(r++, j, 1.0);
  for (int j : s.lower) t.emplace_back(r++, j, -1.0);
  SparseMatrixD G(r, s.n);
  G.setFromTriplets(t.begin(), t.end());
  G.makeCompressed();
  SparseMatrixD Ec = E;
  if (Ec.rows() == 0) Ec.resize(0, s.n);
  Ec.makeCompressed();
  SparseMatrixD Hc = H;
  Hc.makeCompressed();
  s.main.build(std::move(Hc), std::move(G), std::move(Ec), s.opt, s.opt.reduced_kkt);
  s.elastic_built = false;
  s.h.resize(s.mi());
  s.ready = true;
}

const QpResult& SparseQpSolver::solve(const Eigen::Ref<const Eigen::VectorXd>& g,
                                      const Eigen::Ref<const Eigen::VectorXd>& d,
                                      const Eigen::Ref<const Eigen::VectorXd>& f) {
  Impl& s = *impl_;
  if (!s.ready) fail("solve() called before setup()");
  check_qp_vectors(s.n, s.m, s.p, g, d, f);
  QpResult& R = s.result;
  R = QpResult{};
  s.elastic_iterations = 0;
  s.polished = false;
  const Eigen::VectorXd q = g, fv = f;

  if (s.crossed >= 0) {
    // lo_j > hi_j: y_upper_j = y_lower_j = 1 combine to 0 with gap hi_j − lo_j < 0.
    R.status = QpStatus::Infeasible;
    R.z = Eigen::VectorXd::Zero(s.n);
    R.lambda_rows = Eigen::VectorXd::Zero(s.m);
    R.lambda_bounds = Eigen::VectorXd::Zero(s.n);
    R.lambda_eq = Eigen::VectorXd::Zero(s.p);
    R.has_farkas = true;
    R.farkas.y_rows = Eigen::VectorXd::Zero(s.m);
    R.farkas.y_upper = Eigen::VectorXd::Zero(s.n);
    R.farkas.y_lower = Eigen::VectorXd::Zero(s.n);
    R.farkas.mu_eq = Eigen::VectorXd::Zero(s.p);
    R.farkas.y_upper(s.crossed) = 1;
    R.farkas.y_lower(s.crossed) = 1;
    R.detail = "infeasible: a lower bound exceeds its upper bound";
    return R;
  }

  for (int i = 0; i < s.m; ++i) s.h(i) = s.sigma(i) * d(i);
  int r = s.m;
  for (int j : s.upper) s.h(r++) = s.hi(j);
  for (int j : s.lower) s.h(r++) = -s.lo(j);

  IpmReport rep = run_ipm(s.main, q, s.h, fv, s.opt, true, s.it);
  R.iterations = rep.iterations;
  if (rep.end == IpmEnd::Stalled) {
    if (s.elastic_phase(fv)) {
      s.fill_common(g);
      R.status = QpStatus::Infeasible;
      s.fill_multipliers(s.it.y);
      R.lambda_eq = s.it.mu;
      return R;
    }
    // Feasible (or undecided): continue from scratch without the watch.
    rep = run_ipm(s.main, q, s.h, fv, s.opt, false, s.it);
    R.iterations += rep.iterations;
  } else if (rep.end == IpmEnd::IterationLimit) {
    if (s.elastic_phase(fv)) {
      s.fill_common(g);
      s.fill_multipliers(s.it.y);
      R.lambda_eq = s.it.mu;
      return R;
    }
  }

  switch (rep.end) {
    case IpmEnd::Converged: {
      std::vector<char> active;
      if (s.opt.polish && s.polish(q, fv, active)) {
        s.polished = true;
      } else {
        active.assign(static_cast<std::size_t>(s.mi()), 0);
        for (int k = 0; k < s.mi(); ++k) active[static_cast<std::size_t>(k)] = s.it.y(k) > s.it.s(k);
      }
      s.fill_common(g);
      s.fill_multipliers(s.it.y);
      R.lambda_eq = s.it.mu;
      s.list_active(active);
      R.status = QpStatus::Solved;
      R.detail = s.polished ? "solved (interior point, polished on its active set)" : "solved (interior point)";
      break;
    }
    case IpmEnd::IterationLimit:
    case IpmEnd::Stalled:
      s.fill_common(g);
      s.fill_multipliers(s.it.y);
      R.lambda_eq = s.it.mu;
      R.status = QpStatus::IterationLimit;
      R.detail = "iteration limit of the interior point (the elastic phase did not prove infeasibility)";
      break;
    case IpmEnd::NumericalFailure:
      if (s.it.w.size() == s.n) {
        s.fill_common(g);
      } else {
        R.z = Eigen::VectorXd::Zero(s.n);
        R.lambda_rows = Eigen::VectorXd::Zero(s.m);
        R.lambda_bounds = Eigen::VectorXd::Zero(s.n);
        R.lambda_eq = Eigen::VectorXd::Zero(s.p);
      }
      R.status = QpStatus::NumericalFailure;
      R.detail = "numerical failure of the interior point (a zero or non-finite pivot or iterate)";
      break;
  }
  return R;
}

const QpResult& SparseQpSolver::solve(const SparseQp& qp) {
  qp.validate();
  setup(qp);
  return solve(qp.g, qp.d, qp.f);
}

QpResult solve_sparse_qp(const SparseQp& qp, const SparseQpOptions& options) {
  SparseQpSolver solver(options);
  return solver.solve(qp);
}

}  // namespace tubecert::mpc
