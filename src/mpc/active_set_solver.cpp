// The dual active-set method of Goldfarb and Idnani for the QP of qp.h (active_set_solver.h).
//
// Notation (docs/qp.md has the derivation). Every constraint is written n_iᵀ z <= b_i:
// a row of C (n = c_i, b = d_i), an upper bound (n = e_j, b = hi_j), a lower bound
// (n = -e_j, b = -lo_j), an equality (n = e_i, b = f_i, held with equality, free multiplier).
// H = L Lᵀ. With the q active normals as columns of N, L⁻¹N = Q [R; 0] (Q orthogonal, R upper
// triangular q×q) and J = L⁻ᵀ Q = [J₁ J₂] (J₁: first q columns). Then JᵀHJ = I, JᵀN = [R; 0],
// J₂ spans the null space of Nᵀ in the H-metric, and for a normal n the vector d = Jᵀn splits
// into d₁ (q entries, the part in the span of N) and d₂ (the rest).
//
// The minimiser on the active manifold {Nᵀz = b_A}: z = J₁ R⁻ᵀ b_A − J₂ J₂ᵀ g, with
// multipliers u = −R⁻¹ (R⁻ᵀ b_A + J₁ᵀ g) (stationarity H z + g + N u = 0).
// Raising the multiplier of a violated constraint p by t keeps stationarity and the active
// constraints if z moves by t·zdir, zdir = −J₂ d₂, and the active multipliers by −t·r,
// r = R⁻¹ d₁; p's violation falls by t‖d₂‖². Full step t₂ = violation / ‖d₂‖²; partial step
// t₁ = min over active inequalities with r_j > 0 of u_j / r_j (that multiplier reaches 0 and
// the constraint is dropped). When d₂ = 0 and no r_j > 0, n_p = N r with r_j <= 0 on the
// active inequalities: y = (1 on p, −r on the active set) is a Farkas certificate, since
// yᵀb = b_p − rᵀb_A = b_p − n_pᵀz < 0 (the active constraints are tight at z).
#include "tubecert/mpc/active_set_solver.h"

#include <fmt/format.h>

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace tubecert::mpc {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

inline double dot(const double* a, const double* b, Eigen::Index n) {
  double s = 0;
  for (Eigen::Index k = 0; k < n; ++k) s += a[k] * b[k];
  return s;
}

// Applies the plane rotation [c s; −s c] to the pair of vectors (x, y): x ← c x + s y,
// y ← −s x + c y.
inline void rotate(double* x, double* y, Eigen::Index n, double c, double s) {
  for (Eigen::Index k = 0; k < n; ++k) {
    const double a = x[k], b = y[k];
    x[k] = c * a + s * b;
    y[k] = c * b - s * a;
  }
}

}  // namespace

void ActiveSetOptions::validate() const {
  auto positive = [](double v, const char* name) {
    if (!(v > 0) || !std::isfinite(v))
      throw std::invalid_argument(fmt::format("ActiveSetOptions.{} must be finite and > 0, got {}", name, v));
  };
  auto nonnegative = [](double v, const char* name) {
    if (!(v >= 0) || !std::isfinite(v))
      throw std::invalid_argument(fmt::format("ActiveSetOptions.{} must be finite and >= 0, got {}", name, v));
  };
  positive(feasibility_tolerance, "feasibility_tolerance");
  positive(dependence_tolerance, "dependence_tolerance");
  nonnegative(dual_step_tolerance, "dual_step_tolerance");
  nonnegative(symmetry_tolerance, "symmetry_tolerance");
  nonnegative(definiteness_tolerance, "definiteness_tolerance");
  if (max_iterations < 1)
    throw std::invalid_argument(fmt::format("ActiveSetOptions.max_iterations must be >= 1, got {}", max_iterations));
}

ActiveSetSolver::ActiveSetSolver(const ActiveSetOptions& options) : options_(options) { options_.validate(); }

void ActiveSetSolver::setup(const Qp& qp) {
  qp.validate();
  setup(qp.H, qp.C, qp.E, qp.lo, qp.hi);
}

void ActiveSetSolver::setup(const Eigen::MatrixXd& H, const Eigen::MatrixXd& C, const Eigen::MatrixXd& E,
                            const Eigen::VectorXd& lo, const Eigen::VectorXd& hi) {
  check_qp_matrices(H, C, E, lo, hi);
  const Eigen::Index n = H.rows();
  const double hmax = H.cwiseAbs().maxCoeff();
  const double asym = (H - H.transpose()).cwiseAbs().maxCoeff();
  if (asym > options_.symmetry_tolerance * hmax)
    throw std::invalid_argument(fmt::format(
        "QP: H must be symmetric (max |H_ij - H_ji| <= {} * max |H_ij| = {}), got max |H_ij - H_ji| = {}",
        options_.symmetry_tolerance, options_.symmetry_tolerance * hmax, asym));
  Eigen::LLT<Eigen::MatrixXd> llt(H);
  if (llt.info() != Eigen::Success)
    throw std::invalid_argument("QP: H must be positive definite, got a matrix whose Cholesky factorisation fails");
  const Eigen::VectorXd diag = Eigen::MatrixXd(llt.matrixL()).diagonal();
  const double dmin = diag.cwiseAbs2().minCoeff(), dmax = diag.cwiseAbs2().maxCoeff();
  if (!(dmin >= options_.definiteness_tolerance * dmax) || !(dmin > 0))
    throw std::invalid_argument(fmt::format(
        "QP: H must be positive definite with min L_ii^2 >= {} * max L_ii^2 (Cholesky H = L L^T), got "
        "min {} and max {}",
        options_.definiteness_tolerance, dmin, dmax));

  n_ = n;
  m_ = C.rows();
  p_ = E.rows();
  H_ = H;
  C_ = m_ ? C : Eigen::MatrixXd(0, n);
  E_ = p_ ? E : Eigen::MatrixXd(0, n);
  Ct_ = C_.transpose();
  Et_ = E_.transpose();
  J0_ = llt.matrixU().solve(Eigen::MatrixXd::Identity(n, n));  // Lᵀ X = I: X = L⁻ᵀ
  row_scale_.resize(m_);
  for (Eigen::Index i = 0; i < m_; ++i) {
    const double s = C_.row(i).norm();
    row_scale_(i) = s > 0 ? s : 1.0;
  }
  eq_scale_.resize(p_);
  for (Eigen::Index i = 0; i < p_; ++i) {
    const double s = E_.row(i).norm();
    eq_scale_(i) = s > 0 ? s : 1.0;
  }
  set_bounds(lo, hi);

  J_.resize(n, n);
  R_.setZero(n, n);
  z_.resize(n);
  u_.resize(n);
  d_.resize(n);
  r_.resize(n);
  zdir_.resize(n);
  h_.resize(n);
  w_.resize(n);
  Cz_.resize(m_);
  active_.assign(static_cast<std::size_t>(n), -1);
  is_active_.assign(static_cast<std::size_t>(p_ + m_ + 2 * n), 0);

  result_ = QpResult{};
  result_.z.setZero(n);
  result_.lambda_rows.setZero(m_);
  result_.lambda_bounds.setZero(n);
  result_.lambda_eq.setZero(p_);
  result_.active_set.reserve(static_cast<std::size_t>(n));
  result_.farkas.y_rows.setZero(m_);
  result_.farkas.y_upper.setZero(n);
  result_.farkas.y_lower.setZero(n);
  result_.farkas.mu_eq.setZero(p_);
}

void ActiveSetSolver::set_bounds(const Eigen::VectorXd& lo, const Eigen::VectorXd& hi) {
  if (H_.rows() == 0) throw std::invalid_argument("ActiveSetSolver: set_bounds() before setup()");
  const Eigen::Index n = H_.rows();
  check_qp_matrices(Eigen::MatrixXd::Identity(n, n), Eigen::MatrixXd(0, n), Eigen::MatrixXd(0, n), lo, hi);
  lo_ = lo.size() ? lo : Eigen::VectorXd::Constant(n, -kInf);
  hi_ = hi.size() ? hi : Eigen::VectorXd::Constant(n, kInf);
}

// ---- constraint access ----------------------------------------------------------------------------

int ActiveSetSolver::id_of(const ActiveConstraint& c) const {
  switch (c.kind) {
    case ActiveConstraint::Kind::Row:
      if (c.index >= 0 && c.index < m_) return static_cast<int>(p_ + c.index);
      break;
    case ActiveConstraint::Kind::Upper:
      if (c.index >= 0 && c.index < n_) return static_cast<int>(p_ + m_ + c.index);
      break;
    case ActiveConstraint::Kind::Lower:
      if (c.index >= 0 && c.index < n_) return static_cast<int>(p_ + m_ + n_ + c.index);
      break;
  }
  throw std::invalid_argument(fmt::format(
      "ActiveSetSolver: warm-start constraint {} {} out of range (the QP has {} rows and {} variables)",
      c.kind == ActiveConstraint::Kind::Row ? "row" : (c.kind == ActiveConstraint::Kind::Upper ? "upper" : "lower"),
      c.index, m_, n_));
}

ActiveConstraint ActiveSetSolver::constraint_of(int id) const {
  if (id < p_ + m_) return {ActiveConstraint::Kind::Row, static_cast<int>(id - p_)};
  if (id < p_ + m_ + n_) return {ActiveConstraint::Kind::Upper, static_cast<int>(id - p_ - m_)};
  return {ActiveConstraint::Kind::Lower, static_cast<int>(id - p_ - m_ - n_)};
}

double ActiveSetSolver::rhs(int id) const {
  if (id < p_) return fvec_[id];
  if (id < p_ + m_) return dvec_[id - p_];
  if (id < p_ + m_ + n_) return hi_(id - p_ - m_);
  return -lo_(id - p_ - m_ - n_);
}

double ActiveSetSolver::normal_dot(int id, const double* x) const {
  if (id < p_) return dot(Et_.col(id).data(), x, n_);
  if (id < p_ + m_) return dot(Ct_.col(id - p_).data(), x, n_);
  if (id < p_ + m_ + n_) return x[id - p_ - m_];
  return -x[id - p_ - m_ - n_];
}

void ActiveSetSolver::compute_d(int id) {
  const Eigen::Index n = n_;
  const double* J = J_.data();
  double* d = d_.data();
  if (id < p_ + m_) {
    const double* c = id < p_ ? Et_.col(id).data() : Ct_.col(id - p_).data();
    for (Eigen::Index k = 0; k < n; ++k) d[k] = dot(J + k * n, c, n);
  } else if (id < p_ + m_ + n_) {
    const Eigen::Index j = id - p_ - m_;
    for (Eigen::Index k = 0; k < n; ++k) d[k] = J[k * n + j];
  } else {
    const Eigen::Index j = id - p_ - m_ - n_;
    for (Eigen::Index k = 0; k < n; ++k) d[k] = -J[k * n + j];
  }
}

bool ActiveSetSolver::dependent() const {
  const double* d = d_.data();
  double all = 0, tail = 0;
  for (Eigen::Index k = 0; k < q_; ++k) all += d[k] * d[k];
  for (Eigen::Index k = q_; k < n_; ++k) tail += d[k] * d[k];
  all += tail;
  const double tol = options_.dependence_tolerance;
  return tail <= tol * tol * all;
}

// ---- factorisation updates ------------------------------------------------------------------------

void ActiveSetSolver::add_active(int id, double multiplier) {
  const Eigen::Index n = n_;
  double* J = J_.data();
  double* d = d_.data();
  // Rotate d₂ onto its first entry (bottom up), carrying J's columns along: J stays L⁻ᵀQ.
  for (Eigen::Index i = n - 1; i > q_; --i) {
    const double a = d[i - 1], b = d[i];
    if (b == 0) continue;
    const double h = std::sqrt(a * a + b * b);
    const double c = a / h, s = b / h;
    d[i - 1] = h;
    d[i] = 0;
    rotate(J + (i - 1) * n, J + i * n, n, c, s);
  }
  double* Rq = R_.data() + q_ * n;
  for (Eigen::Index k = 0; k <= q_; ++k) Rq[k] = d[k];
  active_[static_cast<std::size_t>(q_)] = id;
  u_(q_) = multiplier;
  is_active_[static_cast<std::size_t>(id)] = 1;
  ++q_;
}

void ActiveSetSolver::drop_active(int k) {
  const Eigen::Index n = n_;
  double* R = R_.data();
  double* J = J_.data();
  is_active_[static_cast<std::size_t>(active_[static_cast<std::size_t>(k)])] = 0;
  // Shift the later columns of R (and the ids, multipliers) one place left: R becomes upper
  // Hessenberg from column k on; rotations of rows (j, j+1) restore the triangle.
  for (int j = k; j + 1 < q_; ++j) {
    active_[static_cast<std::size_t>(j)] = active_[static_cast<std::size_t>(j + 1)];
    u_(j) = u_(j + 1);
    const double* src = R + (j + 1) * n;
    double* dst = R + j * n;
    for (int i = 0; i <= j + 1; ++i) dst[i] = src[i];
  }
  --q_;
  for (int j = k; j < q_; ++j) {
    const double a = R[j * n + j], b = R[j * n + j + 1];
    if (b == 0) continue;
    const double h = std::sqrt(a * a + b * b);
    const double c = a / h, s = b / h;
    R[j * n + j] = h;
    R[j * n + j + 1] = 0;
    for (int l = j + 1; l < q_; ++l) {
      const double x = R[l * n + j], y = R[l * n + j + 1];
      R[l * n + j] = c * x + s * y;
      R[l * n + j + 1] = c * y - s * x;
    }
    rotate(J + j * n, J + (j + 1) * n, n, c, s);
  }
}

// ---- primal-dual pair and steps -------------------------------------------------------------------

void ActiveSetSolver::compute_primal_dual() {
  const Eigen::Index n = n_;
  const double* J = J_.data();
  const double* R = R_.data();
  double* h = h_.data();
  double* w = w_.data();
  double* u = u_.data();
  for (Eigen::Index k = 0; k < n; ++k) h[k] = dot(J + k * n, g_, n);
  for (int i = 0; i < q_; ++i) {  // w₁ = R⁻ᵀ b_A
    double s = rhs(active_[static_cast<std::size_t>(i)]);
    for (int k = 0; k < i; ++k) s -= R[i * n + k] * w[k];
    w[i] = s / R[i * n + i];
  }
  for (int i = q_ - 1; i >= 0; --i) {  // R x = w₁ + h₁, u = −x
    double s = w[i] + h[i];
    for (int k = i + 1; k < q_; ++k) s += R[k * n + i] * u[k];
    u[i] = -s / R[i * n + i];
  }
  double* z = z_.data();
  for (Eigen::Index k = 0; k < n; ++k) z[k] = 0;
  for (Eigen::Index i = 0; i < n; ++i) {  // z = J₁ w₁ − J₂ h₂
    const double a = i < q_ ? w[i] : -h[i];
    const double* Ji = J + i * n;
    for (Eigen::Index k = 0; k < n; ++k) z[k] += a * Ji[k];
  }
}

bool ActiveSetSolver::drop_negative_multiplier() {
  int worst = -1;
  double most = 0;
  for (int k = q_eq_; k < q_; ++k)
    if (u_(k) < most) {
      most = u_(k);
      worst = k;
    }
  if (worst < 0) return false;
  drop_active(worst);
  return true;
}

void ActiveSetSolver::compute_step() {
  const Eigen::Index n = n_;
  const double* J = J_.data();
  const double* R = R_.data();
  const double* d = d_.data();
  double* zd = zdir_.data();
  double* r = r_.data();
  double t = 0;
  for (Eigen::Index k = 0; k < n; ++k) zd[k] = 0;
  for (Eigen::Index i = q_; i < n; ++i) {
    t += d[i] * d[i];
    const double* Ji = J + i * n;
    const double a = d[i];
    for (Eigen::Index k = 0; k < n; ++k) zd[k] -= a * Ji[k];
  }
  d2norm2_ = t;
  for (int i = q_ - 1; i >= 0; --i) {
    double s = d[i];
    for (int k = i + 1; k < q_; ++k) s -= R[k * n + i] * r[k];
    r[i] = s / R[i * n + i];
  }
}

int ActiveSetSolver::most_violated(double* violation) {
  const double tol = options_.feasibility_tolerance;
  double best = tol;
  int best_id = -1;
  if (m_) {
    Cz_.noalias() = C_ * z_;
    const unsigned char* act = is_active_.data() + p_;
    for (Eigen::Index i = 0; i < m_; ++i) {
      if (act[i]) continue;
      const double v = (Cz_(i) - dvec_[i]) / row_scale_(i);
      if (v > best) {
        best = v;
        best_id = static_cast<int>(p_ + i);
      }
    }
  }
  const unsigned char* up = is_active_.data() + p_ + m_;
  const unsigned char* low = up + n_;
  for (Eigen::Index j = 0; j < n_; ++j) {
    const double zj = z_(j);
    if (!up[j] && zj - hi_(j) > best) {
      best = zj - hi_(j);
      best_id = static_cast<int>(p_ + m_ + j);
    }
    if (!low[j] && lo_(j) - zj > best) {
      best = lo_(j) - zj;
      best_id = static_cast<int>(p_ + m_ + n_ + j);
    }
  }
  *violation = best;
  return best_id;
}

// ---- results --------------------------------------------------------------------------------------

const QpResult& ActiveSetSolver::finish(QpStatus status, int iterations, const char* detail) {
  QpResult& res = result_;
  res.z = z_;
  res.lambda_rows.setZero();
  res.lambda_bounds.setZero();
  res.lambda_eq.setZero();
  res.active_set.clear();
  for (int k = 0; k < q_; ++k) {
    const int id = active_[static_cast<std::size_t>(k)];
    const double u = u_(k);
    if (id < p_) res.lambda_eq(id) = u;
    else if (id < p_ + m_) res.lambda_rows(id - p_) = u;
    else if (id < p_ + m_ + n_) res.lambda_bounds(id - p_ - m_) = u;
    else res.lambda_bounds(id - p_ - m_ - n_) = -u;
    if (k >= q_eq_) res.active_set.push_back(constraint_of(id));
  }
  w_.noalias() = H_ * z_;
  res.objective = 0.5 * z_.dot(w_) + dot(g_, z_.data(), n_);
  if (status == QpStatus::Solved && !(std::isfinite(res.objective) && z_.allFinite())) {
    status = QpStatus::NumericalFailure;
    detail = "a non-finite number appeared in the iterate";
  }
  res.status = status;
  res.iterations = iterations;
  res.has_farkas = false;
  res.detail = detail;
  return res;
}

// y = (1 on p_id, −r on the active set), with r = R⁻¹ d₁ from the last compute_step() (or
// computed by the caller for an equality).
const QpResult& ActiveSetSolver::finish_infeasible(int p_id, int iterations) {
  finish(QpStatus::Infeasible, iterations, "a violated constraint is a combination of the active ones (GI exit)");
  Farkas& F = result_.farkas;
  F.y_rows.setZero();
  F.y_upper.setZero();
  F.y_lower.setZero();
  F.mu_eq.setZero();
  auto put = [&](int id, double y) {
    if (id < p_) F.mu_eq(id) += y;
    else if (id < p_ + m_) F.y_rows(id - p_) += std::max(y, 0.0);
    else if (id < p_ + m_ + n_) F.y_upper(id - p_ - m_) += std::max(y, 0.0);
    else F.y_lower(id - p_ - m_ - n_) += std::max(y, 0.0);
  };
  put(p_id, 1.0);
  for (int k = 0; k < q_; ++k) put(active_[static_cast<std::size_t>(k)], -r_(k));
  result_.has_farkas = true;
  return result_;
}

// ---- the solve ------------------------------------------------------------------------------------

const QpResult& ActiveSetSolver::solve(const Qp& qp, std::span<const ActiveConstraint> warm_start) {
  setup(qp);
  return solve(qp.g, qp.d, qp.f, warm_start);
}

const QpResult& ActiveSetSolver::solve(const Eigen::Ref<const Eigen::VectorXd>& g,
                                       const Eigen::Ref<const Eigen::VectorXd>& d,
                                       const Eigen::Ref<const Eigen::VectorXd>& f,
                                       std::span<const ActiveConstraint> warm_start) {
  if (!is_setup()) throw std::invalid_argument("ActiveSetSolver: solve() before setup()");
  check_qp_vectors(n_, m_, p_, g, d, f);
  for (const ActiveConstraint& c : warm_start) (void)id_of(c);  // throws when out of range
  g_ = g.data();
  dvec_ = d.data();
  fvec_ = f.data();
  const QpResult& res = run(warm_start);
  if (res.status == QpStatus::NumericalFailure && !warm_start.empty()) return run({});
  return res;
}

const QpResult& ActiveSetSolver::run(std::span<const ActiveConstraint> warm_start) {
  J_ = J0_;
  q_ = 0;
  std::fill(is_active_.begin(), is_active_.end(), 0);
  const double tol = options_.feasibility_tolerance;
  const double dual_tol = options_.dual_step_tolerance;
  const int max_it = options_.max_iterations;
  int it = 0;
  result_.warm_start_used = 0;

  // Equalities first; a dependent one must be consistent with the earlier ones.
  for (int i = 0; i < p_; ++i) {
    compute_d(i);
    if (!dependent()) {
      add_active(i, 0.0);
      continue;
    }
    // e_i = Σ r_k e_{active k}: it holds wherever the others do iff f_i = Σ r_k f_{active k}.
    compute_step();
    double implied = 0;
    for (int k = 0; k < q_; ++k) implied += r_(k) * fvec_[active_[static_cast<std::size_t>(k)]];
    const double res = implied - fvec_[i];
    if (std::abs(res) > tol * eq_scale_(i)) {
      q_eq_ = q_;
      compute_primal_dual();
      finish_infeasible(i, 0);
      if (res < 0) result_.farkas.mu_eq *= -1.0;  // make the gap −|res| < 0
      result_.detail = "the equality rows are inconsistent";
      return result_;
    }
  }
  q_eq_ = q_;

  // Warm start: the given constraints that are independent of the ones already taken.
  for (const ActiveConstraint& c : warm_start) {
    const int id = id_of(c);
    if (is_active_[static_cast<std::size_t>(id)] || q_ == n_) continue;
    if ((c.kind == ActiveConstraint::Kind::Upper && hi_(c.index) == kInf) ||
        (c.kind == ActiveConstraint::Kind::Lower && lo_(c.index) == -kInf))
      continue;
    compute_d(id);
    if (dependent()) continue;
    add_active(id, 0.0);
  }
  compute_primal_dual();
  // A start needs multipliers >= 0 on the active inequalities: drop the negative ones.
  while (drop_negative_multiplier()) {
    ++it;
    compute_primal_dual();
  }
  result_.warm_start_used = q_ - q_eq_;

  for (;;) {
    double violation = 0;
    const int p = most_violated(&violation);
    if (p < 0) return finish(QpStatus::Solved, it, "");
    if (!std::isfinite(violation)) return finish(QpStatus::NumericalFailure, it, "a non-finite constraint value");
    double up = 0;  // the multiplier of p, raised from 0
    for (;;) {
      if (it >= max_it) return finish(QpStatus::IterationLimit, it, "ActiveSetOptions.max_iterations reached");
      compute_d(p);
      compute_step();
      const bool dep = dependent();
      // Partial step: the first active inequality whose multiplier reaches 0.
      double t1 = kInf;
      int block = -1;
      if (q_ > q_eq_) {
        double rmax = 0;
        for (int k = 0; k < q_; ++k) rmax = std::max(rmax, std::abs(r_(k)));
        const double rtol = dual_tol * std::max(1.0, rmax);
        for (int k = q_eq_; k < q_; ++k)
          if (r_(k) > rtol) {
            const double t = u_(k) / r_(k);
            if (t < t1) {
              t1 = t;
              block = k;
            }
          }
      }
      const double t2 = dep ? kInf : (normal_dot(p, z_.data()) - rhs(p)) / d2norm2_;
      if (block < 0 && dep) return finish_infeasible(p, it);
      ++it;
      if (dep || t1 < t2) {  // partial step (dual only when dependent), drop the blocking one
        if (!dep) z_.noalias() += t1 * zdir_;
        for (int k = 0; k < q_; ++k) u_(k) -= t1 * r_(k);
        up += t1;
        drop_active(block);
        continue;
      }
      if (!std::isfinite(t2) || !(t2 >= 0))
        return finish(QpStatus::NumericalFailure, it, "a non-finite or negative primal step");
      z_.noalias() += t2 * zdir_;
      for (int k = 0; k < q_; ++k) u_(k) -= t2 * r_(k);
      up += t2;
      add_active(p, up);  // d_ is still Jᵀn_p for the current J
      break;
    }
  }
}

}  // namespace tubecert::mpc
