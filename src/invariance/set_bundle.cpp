// The SetBundle stage: every set of the tube MPC for one model, with certificates.
#include "tubecert/invariance/set_bundle.h"

#include <stdexcept>
#include <string>

#include "tubecert/invariance/pre.h"
#include "tubecert/invariance/tightening.h"

namespace tubecert {
namespace {

void check_model(const SetModel& m) {
  const Eigen::Index n = m.A.rows();
  auto fail = [](const std::string& what) { throw std::invalid_argument("SetModel: " + what); };
  if (n == 0 || m.A.cols() != n) fail("A must be square and non-empty");
  if (m.B.rows() != n || m.B.cols() == 0) fail("B must be n x m with m >= 1");
  if (m.K.rows() != m.B.cols() || m.K.cols() != n) fail("K must be m x n");
  if (m.W.dim() != n || m.X.dim() != n) fail("W and X must live in R^n");
  if (m.U.dim() != m.B.cols()) fail("U must live in R^m");
  if (m.H < 0) fail("H must be >= 0, got " + std::to_string(m.H));
  if (m.epsilon <= 0) fail("epsilon must be > 0");
  if (m.X.is_empty()) fail("X is empty");
  if (m.U.is_empty()) fail("U is empty");
}

std::string jtext(int j) { return std::to_string(j); }

}  // namespace

SetBundle compute_set_bundle(const SetModel& model, const SetBundleOptions& opt) {
  check_model(model);
  SetBundle s;
  s.A_K = model.A + model.B * model.K;
  s.mrpi = mrpi_outer_approximation(s.A_K, model.W, model.epsilon, opt.mrpi);  // (M20)
  s.Z = s.mrpi.Z;
  s.X_bar = tighten_state_constraints(model.X, s.Z);
  s.U_bar = tighten_input_constraints(model.U, model.K, s.Z);
  if (s.X_bar.is_empty()) {
    // The numbers behind the verdict: per row a_iᵀx <= b_i of X, the support h_Z(a_i) that the
    // tightening subtracts; X̄ is empty when the tightened rows b_i − h_Z(a_i) have no common point.
    std::string rows;
    for (Eigen::Index i = 0; i < model.X.A().rows(); ++i) {
      const QVector a = model.X.A().row(i).transpose();
      rows += "; row " + std::to_string(i) + ": b = " + to_decimal_string(model.X.b()(i), 6) +
              ", h_Z(a) = " + to_decimal_string(s.Z.support(a), 6);
    }
    throw InvarianceError("X ⊖ Z is empty: the tube Z does not fit inside the state constraints X (mRPI with s = " +
                          std::to_string(s.mrpi.s) + " terms" + rows + ")");
  }
  if (s.U_bar.is_empty()) {
    const QVector k = model.K.row(0).transpose();
    const Rational up = s.Z.support(k), down = s.Z.support(QVector(-k));
    throw InvarianceError("U ⊖ K Z is empty: the ancillary feedback K Z needs more input than U allows (K Z spans [" +
                          to_decimal_string(-down, 6) + ", " + to_decimal_string(up, 6) + "])");
  }

  MaxInvariantResult xf = max_invariant_set(s.A_K, admissible_set(s.X_bar, model.K, s.U_bar), opt.max_invariant);
  if (xf.set.is_empty())
    throw InvarianceError("the terminal set X̄f is empty: {x ∈ X̄ : K x ∈ Ū} contains no invariant point");
  s.Xf_bar = xf.set;
  s.Xf_bar_iterations = xf.iterations;

  MaxInvariantResult xn = max_invariant_set(s.A_K, admissible_set(model.X, model.K, model.U), opt.max_invariant);
  if (xn.set.is_empty())
    throw InvarianceError("the nominal terminal set Xf is empty: {x ∈ X : K x ∈ U} contains no invariant point");
  s.Xf_nominal = xn.set;
  s.Xf_nominal_iterations = xn.iterations;

  s.K_bar = robust_controllable_sets(s.Xf_bar, model.A, model.B, s.U_bar, s.X_bar, model.H);  // (M24)
  s.K_H = s.K_bar.back().minkowski_sum(s.Z).remove_redundancy();
  if (opt.certify) s.certificates = certify_set_bundle(model, s);
  return s;
}

std::vector<Certificate> certify_set_bundle(const SetModel& model, const SetBundle& s) {
  check_model(model);
  const QMatrix A_K = model.A + model.B * model.K;  // recomputed, not taken from `s`
  std::vector<Certificate> c;
  // Z is RPI.
  c.push_back(certify_sum_subset("A_K Z ⊕ W ⊆ Z", {{A_K, s.Z}, {QMatrix(), model.W}}, s.Z, "Z"));
  // Tightening.
  c.push_back(certify_sum_subset("X̄ ⊕ Z ⊆ X", {{QMatrix(), s.X_bar}, {QMatrix(), s.Z}}, model.X, "X"));
  c.push_back(certify_sum_subset("Ū ⊕ K Z ⊆ U", {{QMatrix(), s.U_bar}, {model.K, s.Z}}, model.U, "U"));
  // Terminal set of the tube MPC.
  c.push_back(certify_sum_subset("A_K X̄f ⊆ X̄f", {{A_K, s.Xf_bar}}, s.Xf_bar, "X̄f"));
  c.push_back(certify_subset("X̄f ⊆ X̄", s.Xf_bar, s.X_bar, "X̄"));
  c.push_back(certify_sum_subset("K X̄f ⊆ Ū", {{model.K, s.Xf_bar}}, s.U_bar, "Ū"));
  // Terminal set of the nominal MPC.
  c.push_back(certify_sum_subset("A_K Xf ⊆ Xf", {{A_K, s.Xf_nominal}}, s.Xf_nominal, "Xf"));
  c.push_back(certify_subset("Xf ⊆ X", s.Xf_nominal, model.X, "X"));
  c.push_back(certify_sum_subset("K Xf ⊆ U", {{model.K, s.Xf_nominal}}, model.U, "U"));
  // The recursion (M24), two-sided, independent of the elimination that produced it.
  if (!s.K_bar.empty()) {
    c.push_back(certify_subset("K̄_0 ⊆ X̄f", s.K_bar[0], s.Xf_bar, "X̄f"));
    c.push_back(certify_subset("X̄f ⊆ K̄_0", s.Xf_bar, s.K_bar[0], "K̄_0"));
  }
  for (std::size_t j = 1; j < s.K_bar.size(); ++j) {
    const int ji = static_cast<int>(j);
    c.push_back(certify_subset_of_pre("K̄_" + jtext(ji) + " ⊆ Pre(K̄_" + jtext(ji - 1) + ") ∩ X̄",
                                      s.K_bar[j], s.K_bar[j - 1], model.A, model.B, s.U_bar, s.X_bar));
    c.push_back(certify_pre_subset_of("Pre(K̄_" + jtext(ji - 1) + ") ∩ X̄ ⊆ K̄_" + jtext(ji),
                                      s.K_bar[j - 1], model.A, model.B, s.U_bar, s.X_bar, s.K_bar[j]));
  }
  if (!s.K_bar.empty()) {
    const std::string h = "K̄_" + jtext(static_cast<int>(s.K_bar.size()) - 1);
    c.push_back(certify_sum_subset(h + " ⊕ Z ⊆ K_H", {{QMatrix(), s.K_bar.back()}, {QMatrix(), s.Z}}, s.K_H, "K_H"));
    c.push_back(certify_subset_of_sum("K_H ⊆ " + h + " ⊕ Z", s.K_H, s.K_bar.back(), s.Z));
  }
  return c;
}

}  // namespace tubecert
