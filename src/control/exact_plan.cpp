// The exact tube plan (include/tubecert/control/exact_plan.h).
#include "tubecert/control/exact_plan.h"

#include <stdexcept>

#include "tubecert/geometry/lp.h"

namespace tubecert::control {

namespace {

// Narrows [lo, hi] (nullopt: unbounded) by the rows c v <= r.
void narrow(std::optional<Rational>& lo, std::optional<Rational>& hi, const Rational& c, const Rational& r,
            bool& empty) {
  if (c == 0) {
    if (r < 0) empty = true;
    return;
  }
  const Rational t = r / c;
  if (c > 0) {
    if (!hi || t < *hi) hi = t;
  } else if (!lo || t > *lo) {
    lo = t;
  }
}

}  // namespace

ExactTubePlanner::ExactTubePlanner(const SetBundle& sets, const QMatrix& A, const QMatrix& B, const QMatrix& K,
                                   const std::optional<PlantInputModel>& plant_input)
    : s_(sets), A_(A), B_(B), K_(K) {
  if (sets.U_plant_bar && !plant_input)
    throw std::invalid_argument("ExactTubePlanner: the sets carry the plant input; its map P_x, P_v is needed");
  if (plant_input) {
    plant_px_ = plant_input->Px.row(0).transpose();
    plant_pv_ = plant_input->Pv(0, 0);
  }
  if (!sets.explicit_sets && !sets.Z_zonotope)
    throw std::invalid_argument("ExactTubePlanner: needs Z and K_H as polytopes, or Z as a zonotope");
  if (sets.K_bar.size() < 2) throw std::invalid_argument("ExactTubePlanner: needs K̄_0..K̄_H with H >= 1");
  if (B.cols() != 1 || K.rows() != 1 || A.rows() != B.rows() || K.cols() != A.cols())
    throw std::invalid_argument("ExactTubePlanner: A n×n, B n×1 and K 1×n expected");
  if (sets.explicit_sets) K_H_rows_ = FilteredRows(sets.K_H);
  X_bar_rows_ = FilteredRows(sets.X_bar);
  Xf_bar_rows_ = FilteredRows(sets.Xf_bar);
}

ExactPlanOutcome ExactTubePlanner::plan(const Eigen::VectorXd& x) const {
  std::optional<bool> in_K_H;
  if (s_.explicit_sets && x.allFinite()) {
    const FilteredRows::Margin m = K_H_rows_.margin(x);
    if (m.decided()) in_K_H = m.proves_inside();
  }
  return plan(QVector(from_double(x)), in_K_H);
}

ExactPlanOutcome ExactTubePlanner::plan(const QVector& x) const { return plan(x, std::nullopt); }

const geometry_detail::ZonotopeSumLp& ExactTubePlanner::sum_lp() const {
  std::call_once(sum_lp_once_, [&] { sum_lp_ = std::make_unique<geometry_detail::ZonotopeSumLp>(s_.K_bar.back(), *s_.Z_zonotope); });
  return *sum_lp_;
}

ExactPlanOutcome ExactTubePlanner::plan(const QVector& x, std::optional<bool> in_K_H) const {
  const SetBundle& s = s_;
  ExactPlanOutcome out;
  const int H = static_cast<int>(s.K_bar.size()) - 1;
  ExactPlan p;
  if (s.explicit_sets) {
    out.in_K_H = in_K_H ? *in_K_H : s.K_H.contains(x);
    if (!out.in_K_H) {
      out.detail = "x ∉ K_H (exact membership): the tube QP itself is infeasible, K_H being its feasible set (M24)";
      return out;
    }
    const std::optional<QVector> xbar0 = largest_slack_start(x);
    if (!xbar0) {
      out.detail = "x ∈ K_H but no point of K̄_H ∩ (x − Z) was found (the sets disagree with K_H = K̄_H ⊕ Z)";
      return out;
    }
    p.xbar0 = *xbar0;
  } else {
    // x = x̄0 + c + G λ with x̄0 ∈ K̄_H and ‖λ‖∞ <= 1 exists iff x ∈ K̄_H ⊕ Z = K_H.
    std::optional<geometry_detail::ZonotopeSumLp::Representation> rep = sum_lp().represent(x);
    out.in_K_H = rep.has_value();
    if (!rep) {
      out.detail =
          "x ∉ K_H (exact: no x̄0 ∈ K̄_H with x − x̄0 ∈ Z, by the exact simplex over K̄_H's vertices and Z's "
          "generators): the tube QP itself is infeasible, K_H being its feasible set (M24)";
      return out;
    }
    p.xbar0 = std::move(rep->point);
    p.z_weights = std::move(rep->lambda);
  }
  p.xbar.push_back(p.xbar0);
  for (int i = 0; i < H; ++i) {
    const QVector& xi = p.xbar.back();
    const Polytope& next = s.K_bar[static_cast<std::size_t>(H - 1 - i)];
    std::optional<Rational> lo, hi;
    bool empty = false;
    const QVector Ax = A_ * xi;
    for (Eigen::Index r = 0; r < next.A().rows(); ++r)
      narrow(lo, hi, next.A().row(r).dot(B_.col(0)), next.b()(r) - next.A().row(r).dot(Ax), empty);
    for (Eigen::Index r = 0; r < s.U_bar.A().rows(); ++r) narrow(lo, hi, s.U_bar.A()(r, 0), s.U_bar.b()(r), empty);
    const MixedRows& m = s.plant_rows;
    for (Eigen::Index r = 0; r < m.rows(); ++r) narrow(lo, hi, m.Pu(r, 0), m.p(r) - m.Px.row(r).dot(xi), empty);
    if (empty || !lo || !hi || *lo > *hi) {
      out.detail = "x ∈ K_H but stage " + std::to_string(i) + " of the plan has no admissible input";
      return out;
    }
    const Rational v = (*lo + *hi) / 2;
    p.v.push_back(v);
    p.xbar.push_back(QVector(Ax + B_.col(0) * v));
  }
  p.applied = p.v.empty() ? Rational(0) : p.v[0];
  p.applied += K_.row(0).dot(QVector(x - p.xbar0));
  const std::string failed = verify(x, p);
  if (!failed.empty()) {
    out.detail = "x ∈ K_H but the exact plan fails " + failed;
    return out;
  }
  out.plan = std::move(p);
  out.detail = "the backed-off QP failed; x ∈ K_H and an exact plan meets every constraint of the tube QP";
  return out;
}

std::optional<QVector> ExactTubePlanner::largest_slack_start(const QVector& x) const {
  const SetBundle& s = s_;
  const Eigen::Index n = x.size();
  // x̄0: max t s.t. F x̄ + t <= g (K̄_H), −A_Z x̄ + t <= b_Z − A_Z x (x − x̄ ∈ Z), t <= 1.
  const Polytope& KH = s.K_bar.back();
  const QMatrix& F = KH.A();
  const QMatrix& AZ = s.Z.A();
  const Eigen::Index r1 = F.rows(), r2 = AZ.rows();
  QMatrix L = QMatrix::Zero(r1 + r2 + 1, n + 1);
  QVector rhs(r1 + r2 + 1);
  L.block(0, 0, r1, n) = F;
  rhs.head(r1) = KH.b();
  L.block(r1, 0, r2, n) = -AZ;
  rhs.segment(r1, r2) = s.Z.b() - AZ * x;
  L.col(n).head(r1 + r2).setConstant(Rational(1));
  L(r1 + r2, n) = 1;
  rhs(r1 + r2) = 1;
  QVector c = QVector::Zero(n + 1);
  c(n) = 1;
  const LpResult lp = lp_maximize(L, rhs, c);
  if (!lp.optimal() || lp.value < 0) return std::nullopt;
  return QVector(lp.x.head(n));
}

bool ExactTubePlanner::in_Z(const QVector& d, const QVector& weights) const {
  if (s_.explicit_sets) return s_.Z.contains(d);
  const Zonotope& Z = *s_.Z_zonotope;
  if (weights.size() == 0) return geometry_detail::ZonotopeSumLp(Z).represent(d).has_value();  // a plan without its witness
  if (weights.size() != Z.num_generators()) return false;
  for (Eigen::Index j = 0; j < weights.size(); ++j)
    if (weights(j) > 1 || weights(j) < -1) return false;
  return QVector(Z.centre() + Z.generators() * weights) == d;
}

std::string ExactTubePlanner::verify(const QVector& x, const ExactPlan& p) const {
  const SetBundle& s = s_;
  const std::size_t H = s.K_bar.size() - 1;
  if (p.xbar.size() != H + 1 || p.v.size() != H) return "its length (H + 1 states, H inputs)";
  if (p.xbar[0] != p.xbar0 || !in_Z(QVector(x - p.xbar0), p.z_weights)) return "x − x̄0 ∈ Z";
  for (std::size_t i = 0; i <= H; ++i)
    if (!filtered_contains_exact(s.X_bar, X_bar_rows_, p.xbar[i]).holds) return "x̄_" + std::to_string(i) + " ∈ X̄";
  if (!filtered_contains_exact(s.Xf_bar, Xf_bar_rows_, p.xbar[H]).holds) return "x̄_H ∈ X̄f";
  for (std::size_t i = 0; i < H; ++i) {
    if (p.xbar[i + 1] != QVector(A_ * p.xbar[i] + B_.col(0) * p.v[i])) return "the dynamics at stage " + std::to_string(i);
    if (!s.U_bar.contains(QVector::Constant(1, p.v[i]))) return "v̄_" + std::to_string(i) + " ∈ V̄";
    // The nominal plant input ū_i = P_x x̄_i + P_v v̄_i against Ū itself (not the rows derived
    // from it that built the plan).
    if (s.U_plant_bar) {
      const Rational u = plant_px_.dot(p.xbar[i]) + plant_pv_ * p.v[i];
      if (!s.U_plant_bar->contains(QVector::Constant(1, u))) return "the plant input at stage " + std::to_string(i);
    }
  }
  if (p.applied != p.v[0] + K_.row(0).dot(QVector(x - p.xbar0))) return "the applied input v̄_0 + K (x − x̄0)";
  return "";
}

}  // namespace tubecert::control
