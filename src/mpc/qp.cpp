// The QP value type: validation, KKT and certificate residuals, and the exact check of a
// claimed infeasibility (qp.h).
#include "tubecert/mpc/qp.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include <Eigen/LU>

#include "tubecert/geometry/lp.h"
#include "tubecert/geometry/rational.h"

namespace tubecert::mpc {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

[[noreturn]] void fail(const std::string& what) { throw std::invalid_argument("QP: " + what); }

template <class M>
void check_finite(const M& x, const char* name) {
  for (Eigen::Index j = 0; j < x.cols(); ++j)
    for (Eigen::Index i = 0; i < x.rows(); ++i)
      if (!std::isfinite(x(i, j)))
        fail(fmt::format("{}({}, {}) must be finite, got {}", name, i, j, x(i, j)));
}

void check_size(Eigen::Index got, Eigen::Index expected, const char* name, const char* why) {
  if (got != expected) fail(fmt::format("{} must have {} entries ({}), got {}", name, expected, why, got));
}

double lo_of(const Qp& qp, Eigen::Index j) { return qp.lo.size() ? qp.lo(j) : -kInf; }
double hi_of(const Qp& qp, Eigen::Index j) { return qp.hi.size() ? qp.hi(j) : kInf; }

}  // namespace

const char* to_string(CertificateProof proof) {
  switch (proof) {
    case CertificateProof::None: return "none";
    case CertificateProof::AsGiven: return "as-given";
    case CertificateProof::BoundRepair: return "bound-repair";
    case CertificateProof::KernelProjection: return "kernel-projection";
  }
  return "unknown";
}

const char* to_string(QpStatus status) {
  switch (status) {
    case QpStatus::Solved: return "solved";
    case QpStatus::Infeasible: return "infeasible";
    case QpStatus::IterationLimit: return "iteration-limit";
    case QpStatus::NumericalFailure: return "numerical-failure";
  }
  return "unknown";
}

void check_qp_matrices(const Eigen::MatrixXd& H, const Eigen::MatrixXd& C, const Eigen::MatrixXd& E,
                       const Eigen::VectorXd& lo, const Eigen::VectorXd& hi) {
  const Eigen::Index n = H.rows();
  if (n < 1 || H.cols() != n)
    fail(fmt::format("H must be square with at least one row, got {}x{}", H.rows(), H.cols()));
  check_finite(H, "H");
  if (C.rows() > 0 && C.cols() != n)
    fail(fmt::format("C must have n = {} columns (one per variable), got {}x{}", n, C.rows(), C.cols()));
  check_finite(C, "C");
  if (E.rows() > 0 && E.cols() != n)
    fail(fmt::format("E must have n = {} columns (one per variable), got {}x{}", n, E.rows(), E.cols()));
  check_finite(E, "E");
  if (lo.size() != 0 && lo.size() != n)
    fail(fmt::format("lo must have n = {} entries or be empty (no lower bounds), got {}", n, lo.size()));
  if (hi.size() != 0 && hi.size() != n)
    fail(fmt::format("hi must have n = {} entries or be empty (no upper bounds), got {}", n, hi.size()));
  for (Eigen::Index j = 0; j < lo.size(); ++j)
    if (std::isnan(lo(j)) || lo(j) == kInf)
      fail(fmt::format("lo({}) must be a number or -inf, got {}", j, lo(j)));
  for (Eigen::Index j = 0; j < hi.size(); ++j)
    if (std::isnan(hi(j)) || hi(j) == -kInf)
      fail(fmt::format("hi({}) must be a number or +inf, got {}", j, hi(j)));
}

void check_qp_vectors(Eigen::Index n, Eigen::Index m, Eigen::Index p, const Eigen::Ref<const Eigen::VectorXd>& g,
                      const Eigen::Ref<const Eigen::VectorXd>& d, const Eigen::Ref<const Eigen::VectorXd>& f) {
  check_size(g.size(), n, "g", "one per variable");
  check_size(d.size(), m, "d", "one per row of C");
  check_size(f.size(), p, "f", "one per row of E");
  // One pass each; the error path (formatting) is only taken on misuse.
  for (Eigen::Index i = 0; i < n; ++i)
    if (!std::isfinite(g(i))) fail(fmt::format("g({}) must be finite, got {}", i, g(i)));
  for (Eigen::Index i = 0; i < m; ++i)
    if (!std::isfinite(d(i))) fail(fmt::format("d({}) must be finite, got {}", i, d(i)));
  for (Eigen::Index i = 0; i < p; ++i)
    if (!std::isfinite(f(i))) fail(fmt::format("f({}) must be finite, got {}", i, f(i)));
}

void Qp::validate() const {
  check_qp_matrices(H, C, E, lo, hi);
  check_qp_vectors(H.rows(), C.rows(), E.rows(), g, d, f);
}

double scaled_primal_violation(const Qp& qp, const Eigen::VectorXd& z) {
  const Eigen::Index n = qp.num_variables();
  if (z.size() != n || z.hasNaN()) return kInf;
  double worst = 0;
  auto scaled = [](double residual, double norm) { return norm > 0 ? residual / norm : residual; };
  for (Eigen::Index i = 0; i < qp.num_rows(); ++i)
    worst = std::max(worst, scaled(qp.C.row(i).dot(z) - qp.d(i), qp.C.row(i).norm()));
  for (Eigen::Index i = 0; i < qp.num_equalities(); ++i)
    worst = std::max(worst, scaled(std::abs(qp.E.row(i).dot(z) - qp.f(i)), qp.E.row(i).norm()));
  for (Eigen::Index j = 0; j < n; ++j) worst = std::max({worst, z(j) - hi_of(qp, j), lo_of(qp, j) - z(j)});
  return worst;
}

KktResiduals kkt_residuals(const Qp& qp, const QpResult& r) {
  qp.validate();
  const Eigen::Index n = qp.num_variables(), m = qp.num_rows(), p = qp.num_equalities();
  check_size(r.z.size(), n, "result.z", "one per variable");
  check_size(r.lambda_rows.size(), m, "result.lambda_rows", "one per row of C");
  check_size(r.lambda_bounds.size(), n, "result.lambda_bounds", "one per variable");
  check_size(r.lambda_eq.size(), p, "result.lambda_eq", "one per row of E");
  KktResiduals k;
  Eigen::VectorXd grad = qp.H * r.z + qp.g + r.lambda_bounds;
  if (m) grad += qp.C.transpose() * r.lambda_rows;
  if (p) grad += qp.E.transpose() * r.lambda_eq;
  k.stationarity = grad.size() ? grad.lpNorm<Eigen::Infinity>() : 0.0;
  for (Eigen::Index i = 0; i < m; ++i) {
    const double slack = qp.d(i) - qp.C.row(i).dot(r.z);
    k.primal = std::max(k.primal, -slack);
    k.dual_sign = std::max(k.dual_sign, -r.lambda_rows(i));
    k.complementarity = std::max(k.complementarity, std::abs(r.lambda_rows(i)) * std::abs(slack));
  }
  for (Eigen::Index j = 0; j < n; ++j) {
    const double lo = lo_of(qp, j), hi = hi_of(qp, j), z = r.z(j), l = r.lambda_bounds(j);
    k.primal = std::max({k.primal, z - hi, lo - z});
    if (l > 0) {
      if (hi == kInf) k.dual_sign = std::max(k.dual_sign, l);
      else k.complementarity = std::max(k.complementarity, l * std::abs(hi - z));
    } else if (l < 0) {
      if (lo == -kInf) k.dual_sign = std::max(k.dual_sign, -l);
      else k.complementarity = std::max(k.complementarity, -l * std::abs(z - lo));
    }
  }
  for (Eigen::Index i = 0; i < p; ++i) k.primal = std::max(k.primal, std::abs(qp.E.row(i).dot(r.z) - qp.f(i)));
  return k;
}

namespace {

void check_certificate(const Qp& qp, const Farkas& c) {
  const Eigen::Index n = qp.num_variables(), m = qp.num_rows(), p = qp.num_equalities();
  check_size(c.y_rows.size(), m, "farkas.y_rows", "one per row of C");
  check_size(c.y_upper.size(), n, "farkas.y_upper", "one per variable");
  check_size(c.y_lower.size(), n, "farkas.y_lower", "one per variable");
  check_size(c.mu_eq.size(), p, "farkas.mu_eq", "one per row of E");
  check_finite(c.y_rows, "farkas.y_rows");
  check_finite(c.y_upper, "farkas.y_upper");
  check_finite(c.y_lower, "farkas.y_lower");
  check_finite(c.mu_eq, "farkas.mu_eq");
}

}  // namespace

bool farkas_proves_infeasible(const Qp& qp, const Farkas& c) {
  const Eigen::Index n = qp.num_variables(), m = qp.num_rows(), p = qp.num_equalities();
  if (c.y_rows.size() != m || c.mu_eq.size() != p || qp.lo.size() != n || qp.hi.size() != n) return false;
  if (!qp.lo.allFinite() || !qp.hi.allFinite() || !c.y_rows.allFinite() || !c.mu_eq.allFinite()) return false;
  constexpr double u = 0x1p-53, tiny = 0x1p-1022;
  const double k = 2.0 * static_cast<double>(m + p + n + 4) * u;
  const Eigen::VectorXd y = c.y_rows.cwiseMax(0.0);
  // ρ̃ = Cᵀy + Eᵀμ and the rounding bound of each entry.
  Eigen::VectorXd rho = Eigen::VectorXd::Zero(n), err = Eigen::VectorXd::Zero(n);
  if (m > 0) {
    rho += qp.C.transpose() * y;
    err += qp.C.cwiseAbs().transpose() * y;
  }
  if (p > 0) {
    rho += qp.E.transpose() * c.mu_eq;
    err += qp.E.cwiseAbs().transpose() * c.mu_eq.cwiseAbs();
  }
  // (The last terms cover the rounding of the interval ends ρ̃ ± e below and underflow.)
  err = err * k + rho.cwiseAbs() * (4 * u) + Eigen::VectorXd::Constant(n, static_cast<double>(m + p + 1) * tiny);
  // Lower bound of Σ_j min over ρ_j ∈ [ρ̃_j − e_j, ρ̃_j + e_j] of min(ρ_j lo_j, ρ_j hi_j).
  double lower = 0, lower_abs = 0;
  for (Eigen::Index j = 0; j < n; ++j) {
    double best = INFINITY;
    for (double r : {rho(j) - err(j), rho(j) + err(j)})
      for (double b : {qp.lo(j), qp.hi(j)}) best = std::min(best, r * b);
    lower += best;
    lower_abs += std::abs(best);
  }
  lower -= k * lower_abs + static_cast<double>(n + 1) * tiny;
  // Upper bound of dᵀy + fᵀμ.
  double gap = 0, gap_abs = 0;
  if (m > 0) {
    gap += qp.d.dot(y);
    gap_abs += qp.d.cwiseAbs().dot(y);
  }
  if (p > 0) {
    gap += qp.f.dot(c.mu_eq);
    gap_abs += qp.f.cwiseAbs().dot(c.mu_eq.cwiseAbs());
  }
  gap += k * gap_abs + static_cast<double>(m + p + 1) * tiny;
  return std::isfinite(lower) && std::isfinite(gap) && lower > gap;
}

FarkasResiduals farkas_residuals(const Qp& qp, const Farkas& c) {
  qp.validate();
  check_certificate(qp, c);
  const Eigen::Index n = qp.num_variables(), m = qp.num_rows(), p = qp.num_equalities();
  FarkasResiduals res;
  Eigen::VectorXd comb = c.y_upper - c.y_lower;
  if (m) comb += qp.C.transpose() * c.y_rows;
  if (p) comb += qp.E.transpose() * c.mu_eq;
  res.combination = comb.lpNorm<Eigen::Infinity>();
  double gap = 0;
  if (m) gap += qp.d.dot(c.y_rows);
  if (p) gap += qp.f.dot(c.mu_eq);
  for (Eigen::Index j = 0; j < n; ++j) {
    if (c.y_upper(j) != 0) gap += c.y_upper(j) * hi_of(qp, j);  // +inf when hi = +inf
    if (c.y_lower(j) != 0) gap -= c.y_lower(j) * lo_of(qp, j);  // +inf when lo = -inf
  }
  res.gap = gap;
  double mn = 0;
  if (m) mn = std::min(mn, c.y_rows.minCoeff());
  mn = std::min({mn, c.y_upper.minCoeff(), c.y_lower.minCoeff()});
  res.min_multiplier = mn;
  return res;
}

InfeasibilityVerdict verify_infeasibility(const Qp& qp, const Farkas& c) {
  qp.validate();
  check_certificate(qp, c);
  const Eigen::Index n = qp.num_variables(), m = qp.num_rows(), p = qp.num_equalities();
  InfeasibilityVerdict v;
  v.residuals = farkas_residuals(qp, c);

  // ---- the verdict: exact LP feasibility of the constraint rows ----------------------------
  Eigen::Index nb = 0;
  for (Eigen::Index j = 0; j < n; ++j) nb += (hi_of(qp, j) < kInf) + (lo_of(qp, j) > -kInf);
  const Eigen::Index rows = m + 2 * p + nb;
  QMatrix A = QMatrix::Zero(rows, n);
  QVector b(rows);
  Eigen::Index k = 0;
  for (Eigen::Index i = 0; i < m; ++i, ++k) {
    for (Eigen::Index j = 0; j < n; ++j) A(k, j) = from_double(qp.C(i, j));
    b(k) = from_double(qp.d(i));
  }
  for (Eigen::Index i = 0; i < p; ++i, k += 2) {  // E z = f as E z <= f and -E z <= -f
    for (Eigen::Index j = 0; j < n; ++j) {
      A(k, j) = from_double(qp.E(i, j));
      A(k + 1, j) = -A(k, j);
    }
    b(k) = from_double(qp.f(i));
    b(k + 1) = -b(k);
  }
  for (Eigen::Index j = 0; j < n; ++j) {
    if (hi_of(qp, j) < kInf) {
      A(k, j) = 1;
      b(k++) = from_double(hi_of(qp, j));
    }
    if (lo_of(qp, j) > -kInf) {
      A(k, j) = -1;
      b(k++) = -from_double(lo_of(qp, j));
    }
  }
  v.infeasible = !lp_feasible(A, b);

  // ---- the certificate itself as an exact proof -----------------------------------------------
  v.exact_gap = std::numeric_limits<double>::quiet_NaN();
  if (v.residuals.min_multiplier < 0) {
    v.detail = "the certificate has a negative multiplier on an inequality row or bound";
    return v;
  }
  for (Eigen::Index j = 0; j < n; ++j)
    if ((c.y_upper(j) != 0 && hi_of(qp, j) == kInf) || (c.y_lower(j) != 0 && lo_of(qp, j) == -kInf)) {
      v.detail = "the certificate puts a multiplier on an infinite bound";
      return v;
    }
  // The support: every row with a nonzero multiplier, as (normal, right-hand side, y, free).
  struct Entry {
    QVector a;
    Rational b, y;
    bool free;
  };
  std::vector<Entry> S;
  auto unit = [n](Eigen::Index j, int sign) {
    QVector e = QVector::Zero(n);
    e(j) = sign;
    return e;
  };
  for (Eigen::Index i = 0; i < m; ++i)
    if (c.y_rows(i) != 0)
      S.push_back({from_double(Eigen::VectorXd(qp.C.row(i).transpose())), from_double(qp.d(i)),
                   from_double(c.y_rows(i)), false});
  for (Eigen::Index i = 0; i < p; ++i)
    if (c.mu_eq(i) != 0)
      S.push_back({from_double(Eigen::VectorXd(qp.E.row(i).transpose())), from_double(qp.f(i)),
                   from_double(c.mu_eq(i)), true});
  for (Eigen::Index j = 0; j < n; ++j) {
    if (c.y_upper(j) != 0) S.push_back({unit(j, 1), from_double(hi_of(qp, j)), from_double(c.y_upper(j)), false});
    if (c.y_lower(j) != 0) S.push_back({unit(j, -1), -from_double(lo_of(qp, j)), from_double(c.y_lower(j)), false});
  }
  QVector r = QVector::Zero(n);
  Rational gap = 0;
  for (const Entry& e : S) {
    r += e.y * e.a;
    gap += e.y * e.b;
  }
  // (0) As given.
  if (r.isZero()) {
    v.exact_gap = to_double(gap);
    if (gap < 0) {
      v.certificate_proves = true;
      v.proof = CertificateProof::AsGiven;
    } else {
      v.detail = "the certificate's exact gap is not negative";
    }
    return v;
  }
  // (1) Absorb the residual into finite bounds.
  bool repairable = true;
  Rational repaired = gap;
  for (Eigen::Index j = 0; j < n && repairable; ++j) {
    if (r(j) < 0) {  // add −r_j to y_upper_j
      if (hi_of(qp, j) == kInf) repairable = false;
      else repaired -= r(j) * from_double(hi_of(qp, j));
    } else if (r(j) > 0) {  // add r_j to y_lower_j
      if (lo_of(qp, j) == -kInf) repairable = false;
      else repaired -= r(j) * from_double(lo_of(qp, j));
    }
  }
  if (repairable) {
    v.exact_gap = to_double(repaired);
    if (repaired < 0) {
      v.certificate_proves = true;
      v.proof = CertificateProof::BoundRepair;
      return v;
    }
  }
  // (2) Project y onto the exact kernel of the support's normals: y' = K (KᵀK)⁻¹ Kᵀ y.
  const Eigen::Index s = static_cast<Eigen::Index>(S.size());
  QMatrix M(n, s);
  QVector ys(s);
  for (Eigen::Index k = 0; k < s; ++k) {
    M.col(k) = S[static_cast<std::size_t>(k)].a;
    ys(k) = S[static_cast<std::size_t>(k)].y;
  }
  Eigen::FullPivLU<QMatrix> lu(M);
  if (lu.rank() == s) {
    v.detail = repairable ? "the exact gap after absorbing the residual into the bounds is not negative"
                          : "the residual needs infinite bounds to be absorbed, and the support's normals are "
                            "exactly independent";
    return v;
  }
  const QMatrix K = lu.kernel();
  const QMatrix G = K.transpose() * K;
  const QVector x = Eigen::FullPivLU<QMatrix>(G).solve(QVector(K.transpose() * ys));
  const QVector yp = K * x;
  Rational pgap = 0;
  bool signs = true;
  for (Eigen::Index k = 0; k < s; ++k) {
    const Entry& e = S[static_cast<std::size_t>(k)];
    if (!e.free && yp(k) < 0) signs = false;
    pgap += yp(k) * e.b;
  }
  v.exact_gap = to_double(pgap);
  if (signs && pgap < 0) {
    v.certificate_proves = true;
    v.proof = CertificateProof::KernelProjection;
  } else {
    v.detail = "neither absorbing the residual into the bounds nor projecting onto the exact kernel of the "
               "support gives a valid certificate";
  }
  return v;
}

}  // namespace tubecert::mpc
