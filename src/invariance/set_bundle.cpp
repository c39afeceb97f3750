// The SetBundle stage: every set of the tube MPC for one model, with certificates.
#include "tubecert/invariance/set_bundle.h"

#include <algorithm>
#include <chrono>
#include <optional>
#include <stdexcept>
#include <string>

#include "tubecert/geometry/lp.h"
#include "tubecert/geometry/polytope_text.h"
#include "tubecert/invariance/pre.h"
#include "tubecert/invariance/tightening.h"
#include "tubecert/limits.h"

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
  if (m.plant_input) {
    const PlantInputModel& pi = *m.plant_input;
    if (pi.Px.rows() != 1 || pi.Px.cols() != n) fail("plant_input.Px must be 1 x n");
    if (pi.Pv.rows() != 1 || pi.Pv.cols() != m.B.cols()) fail("plant_input.Pv must be 1 x m");
    if (pi.U.dim() != 1 || pi.U.is_empty()) fail("plant_input.U must be a non-empty interval");
    if (pi.E && (pi.E->dim() != 1 || pi.E->is_empty())) fail("plant_input.E must be a non-empty interval");
  }
}

// The rows a (P_x x̄ + P_v v̄) <= b on the pair (x̄, v̄) of Ū's canonical rows a ū <= b.
MixedRows plant_input_rows(const Polytope& U_plant_bar, const PlantInputModel& pi) {
  return MixedRows{U_plant_bar.A() * pi.Px, U_plant_bar.A() * pi.Pv, U_plant_bar.b()};
}

// The map z ↦ (P_x + P_v K) z of the plant input's tube part.
QMatrix plant_gain(const SetModel& m) { return m.plant_input->Px + m.plant_input->Pv * m.K; }

// Name of the plant-input tightening certificate: "Ū ⊕ (K − k_mᵀ) Z [⊕ E_u] ⊆ U".
std::string plant_tightening_name(const PlantInputModel& pi) {
  return "Ū ⊕ (" + pi.gain_text + ") Z" + (pi.E ? " ⊕ " + pi.error_text : std::string()) + " ⊆ U";
}

std::string jtext(int j) { return std::to_string(j); }

// The stored Ū_plant of a bundle whose model has a plant input.
const Polytope& plant_set(const SetBundle& s) {
  if (!s.U_plant_bar) throw std::invalid_argument("certify_set_bundle: the model has a plant input, the sets have no Ū");
  return *s.U_plant_bar;
}

// Before any set: Z ⊇ W (the i = 0 term of (M20), scaled by (1 − α)⁻¹ >= 1, and 0 ∈ A_K^i W),
// and U ⊖ T for an interval T is empty iff T is wider than U. So when (P_x + P_v K) W ⊕ E is
// already wider than U, no Z can fit: the finding comes with these numbers, without the mRPI
// search.
void check_plant_input_fits_before_Z(const SetModel& model) {
  const PlantInputModel& pi = *model.plant_input;
  const QVector g = plant_gain(model).row(0).transpose();
  const QVector one = QVector::Constant(1, Rational(1));
  Rational hi = model.W.support(g), lo = -model.W.support(QVector(-g));
  if (pi.E) {
    hi += pi.E->support(one);
    lo -= pi.E->support(QVector(-one));
  }
  if (hi - lo > pi.U.support(one) + pi.U.support(QVector(-one)))
    throw InvarianceError("U ⊖ ((" + pi.gain_text + ") Z" + (pi.E ? " ⊕ " + pi.error_text : std::string()) +
                          ") is empty before any set is computed: already (" + pi.gain_text + ") W" +
                          (pi.E ? " ⊕ " + pi.error_text : std::string()) + " spans [" + to_decimal_string(lo, 6) +
                          ", " + to_decimal_string(hi, 6) + "], wider than U = " + box_text(pi.U) +
                          ", and Z contains W");
}

// X̄ = X ⊖ Z, V̄ = V ⊖ K Z (and Ū_plant), rounded inwards when their offsets outgrow the budget.
void tighten(const SetModel& model, const SetBundleOptions& opt, SetBundle& s) {
  if (s.explicit_sets) {
    s.Z = s.mrpi.Z;
    s.X_bar = tighten_state_constraints(model.X, s.Z);
    s.U_bar = tighten_input_constraints(model.U, model.K, s.Z);
  } else {
    s.X_bar = tighten_state_constraints(model.X, *s.Z_zonotope);
    s.U_bar = tighten_input_constraints(model.U, model.K, *s.Z_zonotope);
  }
  if (model.plant_input) {
    // Ū_plant = U_plant ⊖ (P_x + P_v K) Z ⊖ E (the difference by a sum is the difference by each).
    const PlantInputModel& pi = *model.plant_input;
    Polytope Up = s.explicit_sets ? tighten_input_constraints(pi.U, plant_gain(model), s.Z)
                                  : tighten_input_constraints(pi.U, plant_gain(model), *s.Z_zonotope);
    if (pi.E && !Up.is_empty()) Up = tighten_state_constraints(Up, *pi.E);
    s.U_plant_bar = std::move(Up);
  }
  s.tightening_exact_bits = std::max(max_bit_length(s.X_bar.b()), max_bit_length(s.U_bar.b()));
  if (s.U_plant_bar) s.tightening_exact_bits = std::max(s.tightening_exact_bits, max_bit_length(s.U_plant_bar->b()));
  if (model.A.rows() >= 3 && opt.tightening_round_bits > 0 && s.tightening_exact_bits > opt.tightening_bit_budget) {
    s.tightening_round_bits = opt.tightening_round_bits;
    s.X_bar = round_offsets_inward(s.X_bar, s.tightening_round_bits);
    s.U_bar = round_offsets_inward(s.U_bar, s.tightening_round_bits);
    if (s.U_plant_bar) s.U_plant_bar = round_offsets_inward(*s.U_plant_bar, s.tightening_round_bits);
  }
}

// The tightened sets must not be empty (each emptiness is a finding with its numbers); then the
// plant input's rows.
void check_tightened_sets(const SetModel& model, SetBundle& s) {
  if (s.X_bar.is_empty()) {
    // The numbers behind the verdict: per row a_iᵀx <= b_i of X (named by its inequality), the support h_Z(a_i) that the
    // tightening subtracts; X̄ is empty when the tightened rows b_i − h_Z(a_i) have no common point.
    std::string rows;
    for (Eigen::Index i = 0; i < model.X.A().rows(); ++i) {
      const QVector a = model.X.A().row(i).transpose();
      rows += "; " + row_inequality_text(model.X, i) + ": h_Z(a) = " + to_decimal_string(s.Z_support(a), 6);
    }
    throw InvarianceError("X ⊖ Z is empty: the tube Z does not fit inside the state constraints X (mRPI with s = " +
                          std::to_string(s.mrpi.s) + " terms" + rows + ")");
  }
  if (s.U_bar.is_empty()) {
    const QVector k = model.K.row(0).transpose();
    const Rational up = s.Z_support(k), down = s.Z_support(QVector(-k));
    throw InvarianceError("V ⊖ K Z is empty: the ancillary feedback K Z needs more of the outer signal than V allows "
                          "(K Z spans [" + to_decimal_string(-down, 6) + ", " + to_decimal_string(up, 6) + "])");
  }
  if (s.U_plant_bar) {
    if (s.U_plant_bar->is_empty()) {
      const PlantInputModel& pi = *model.plant_input;
      const QVector g = plant_gain(model).row(0).transpose();
      const Rational up = s.Z_support(g), down = s.Z_support(QVector(-g));
      std::string e;
      if (pi.E) {
        QVector one = QVector::Constant(1, Rational(1));
        e = ", " + pi.error_text + " spans [" + to_decimal_string(-pi.E->support(QVector(-one)), 6) + ", " +
            to_decimal_string(pi.E->support(one), 6) + "]";
      }
      throw InvarianceError("U ⊖ ((" + pi.gain_text + ") Z" + (pi.E ? " ⊕ " + pi.error_text : std::string()) +
                            ") is empty: the plant input's tube part needs more than U allows ((" + pi.gain_text +
                            ") Z spans [" + to_decimal_string(-down, 6) + ", " + to_decimal_string(up, 6) + "]" + e +
                            ", U = " + box_text(pi.U) + ")");
    }
    s.plant_rows = plant_input_rows(*s.U_plant_bar, *model.plant_input);
  }
}

// X̄f and the nominal Xf, maximal invariant (Gilbert–Tan).
void terminal_sets(const SetModel& model, const SetBundleOptions& opt, SetBundle& s) {
  Polytope admissible = admissible_set(s.X_bar, model.K, s.U_bar);
  if (s.U_plant_bar) admissible = admissible_set(admissible, plant_gain(model), *s.U_plant_bar);
  MaxInvariantResult xf = max_invariant_set(s.A_K, admissible, opt.max_invariant);
  if (xf.set.is_empty())
    throw InvarianceError(std::string("the terminal set X̄f is empty: {x ∈ X̄ : K x ∈ V̄") +
                          (s.U_plant_bar ? ", (" + model.plant_input->gain_text + ") x ∈ Ū" : std::string()) +
                          "} contains no invariant point");
  s.Xf_bar = xf.set;
  s.Xf_bar_iterations = xf.iterations;

  MaxInvariantResult xn = max_invariant_set(s.A_K, admissible_set(model.X, model.K, model.U), opt.max_invariant);
  if (xn.set.is_empty())
    throw InvarianceError("the nominal terminal set Xf is empty: {x ∈ X : K x ∈ V} contains no invariant point");
  s.Xf_nominal = xn.set;
  s.Xf_nominal_iterations = xn.iterations;
}

}  // namespace

SetBundle compute_set_bundle(const SetModel& model, const SetBundleOptions& opt) {
  check_model(model);
  SetBundle s;
  auto t0 = std::chrono::steady_clock::now();
  // Seconds since the previous lap.
  auto lap = [&t0] {
    const auto t = std::chrono::steady_clock::now();
    const double d = std::chrono::duration<double>(t - t0).count();
    t0 = t;
    return d;
  };
  s.A_K = model.A + model.B * model.K;
  if (model.plant_input) check_plant_input_fits_before_Z(model);
  MrpiOptions mo = opt.mrpi;
  mo.explicit_form = opt.explicit_sets == ExplicitSets::Always ||
                     (opt.explicit_sets == ExplicitSets::Auto && model.A.rows() <= 2);
  std::optional<LimitStage> stage;  // names the running stage in limit messages (limits.h)
  stage.emplace("the mRPI set Z (M20)");
  s.mrpi = mrpi_outer_approximation(s.A_K, model.W, model.epsilon, mo);  // (M20)
  s.timings.mrpi = lap();
  s.explicit_sets = s.mrpi.has_explicit;
  s.Z_zonotope = s.mrpi.Z_zonotope;
  stage.reset();
  stage.emplace("the tightened constraints X ⊖ Z, U ⊖ K Z");
  tighten(model, opt, s);
  s.timings.tightening = lap();
  check_tightened_sets(model, s);

  stage.reset();
  stage.emplace("the terminal sets (Gilbert–Tan)");
  terminal_sets(model, opt, s);
  s.timings.terminal_sets = lap();
  stage.reset();
  stage.emplace("the Pre recursion (M24)");
  s.K_bar = robust_controllable_sets(s.Xf_bar, model.A, model.B, s.U_bar, s.X_bar, model.H, s.plant_rows);  // (M24)
  s.timings.controllable_sets = lap();
  stage.reset();
  stage.emplace("K_H = K̄_H ⊕ Z");
  if (s.explicit_sets) s.K_H = s.K_bar.back().minkowski_sum(s.Z).remove_redundancy();
  s.timings.K_H = lap();
  stage.reset();
  stage.emplace("the certificates of the sets");
  if (opt.certify) s.certificates = certify_set_bundle(model, s);
  s.timings.certificates = lap();
  return s;
}

std::vector<Certificate> certify_set_bundle(const SetModel& model, const SetBundle& s) {
  check_model(model);
  const QMatrix A_K = model.A + model.B * model.K;  // recomputed, not taken from `s`
  std::vector<Certificate> c;
  if (s.explicit_sets) {
    // Z is RPI, facet by facet.
    c.push_back(certify_sum_subset("A_K Z ⊕ W ⊆ Z", {{A_K, s.Z}, {QMatrix(), model.W}}, s.Z, "Z"));
    // Tightening.
    c.push_back(certify_sum_subset("X̄ ⊕ Z ⊆ X", {{QMatrix(), s.X_bar}, {QMatrix(), s.Z}}, model.X, "X"));
    c.push_back(certify_sum_subset("V̄ ⊕ K Z ⊆ V", {{QMatrix(), s.U_bar}, {model.K, s.Z}}, model.U, "V"));
    if (model.plant_input) {
      std::vector<MappedPolytope> terms{{QMatrix(), plant_set(s)}, {plant_gain(model), s.Z}};
      if (model.plant_input->E) terms.push_back({QMatrix(), *model.plant_input->E});
      c.push_back(certify_sum_subset(plant_tightening_name(*model.plant_input), terms, model.plant_input->U, "U"));
    }
  } else {
    if (!s.Z_zonotope) throw std::invalid_argument("certify_set_bundle: Z has neither an explicit nor a generator form");
    const Zonotope& Z = *s.Z_zonotope;
    // Z is RPI, through the premise of its construction (M20).
    c.push_back(certify_mrpi_premise("A_K Z ⊕ W ⊆ Z", A_K, model.W, s.mrpi.s, s.mrpi.alpha, Z));
    c.push_back(certify_sum_subset("X̄ ⊕ Z ⊆ X", {{QMatrix(), s.X_bar}}, {Z}, model.X, "X"));
    // K Z and the plant gain's image are not formed: their supports are Z's (h_{KZ}(f) = h_Z(Kᵀf)).
    c.push_back(certify_sum_subset("V̄ ⊕ K Z ⊆ V", {{QMatrix(), s.U_bar}}, std::vector<MappedZonotope>{{model.K, &Z}},
                                   model.U, "V"));
    if (model.plant_input) {
      std::vector<MappedPolytope> terms{{QMatrix(), plant_set(s)}};
      if (model.plant_input->E) terms.push_back({QMatrix(), *model.plant_input->E});
      c.push_back(certify_sum_subset(plant_tightening_name(*model.plant_input), terms,
                                     std::vector<MappedZonotope>{{plant_gain(model), &Z}}, model.plant_input->U, "U"));
    }
  }
  // Terminal set of the tube MPC.
  c.push_back(certify_sum_subset("A_K X̄f ⊆ X̄f", {{A_K, s.Xf_bar}}, s.Xf_bar, "X̄f"));
  c.push_back(certify_subset("X̄f ⊆ X̄", s.Xf_bar, s.X_bar, "X̄"));
  c.push_back(certify_sum_subset("K X̄f ⊆ V̄", {{model.K, s.Xf_bar}}, s.U_bar, "V̄"));
  if (model.plant_input)
    c.push_back(certify_sum_subset("(" + model.plant_input->gain_text + ") X̄f ⊆ Ū", {{plant_gain(model), s.Xf_bar}},
                                   plant_set(s), "Ū"));
  // Terminal set of the nominal MPC.
  c.push_back(certify_sum_subset("A_K Xf ⊆ Xf", {{A_K, s.Xf_nominal}}, s.Xf_nominal, "Xf"));
  c.push_back(certify_subset("Xf ⊆ X", s.Xf_nominal, model.X, "X"));
  c.push_back(certify_sum_subset("K Xf ⊆ V", {{model.K, s.Xf_nominal}}, model.U, "V"));
  // The recursion (M24), two-sided, independent of the elimination that produced it. The
  // plant-input rows are rebuilt from the stored Ū_plant (not taken from s.plant_rows).
  const MixedRows rows = model.plant_input ? plant_input_rows(plant_set(s), *model.plant_input) : MixedRows{};
  if (!s.K_bar.empty()) {
    c.push_back(certify_subset("K̄_0 ⊆ X̄f", s.K_bar[0], s.Xf_bar, "X̄f"));
    c.push_back(certify_subset("X̄f ⊆ K̄_0", s.Xf_bar, s.K_bar[0], "K̄_0"));
  }
  for (std::size_t j = 1; j < s.K_bar.size(); ++j) {
    const int ji = static_cast<int>(j);
    c.push_back(certify_subset_of_pre("K̄_" + jtext(ji) + " ⊆ Pre(K̄_" + jtext(ji - 1) + ") ∩ X̄",
                                      s.K_bar[j], s.K_bar[j - 1], model.A, model.B, s.U_bar, s.X_bar, rows));
    c.push_back(certify_pre_subset_of("Pre(K̄_" + jtext(ji - 1) + ") ∩ X̄ ⊆ K̄_" + jtext(ji),
                                      s.K_bar[j - 1], model.A, model.B, s.U_bar, s.X_bar, s.K_bar[j], rows));
  }
  if (!s.K_bar.empty() && s.explicit_sets) {
    const std::string h = "K̄_" + jtext(static_cast<int>(s.K_bar.size()) - 1);
    c.push_back(certify_sum_subset(h + " ⊕ Z ⊆ K_H", {{QMatrix(), s.K_bar.back()}, {QMatrix(), s.Z}}, s.K_H, "K_H"));
    c.push_back(certify_subset_of_sum("K_H ⊆ " + h + " ⊕ Z", s.K_H, s.K_bar.back(), s.Z));
  }
  return c;
}

Rational SetBundle::Z_support(const QVector& a) const {
  if (explicit_sets) return Z.support(a);
  if (!Z_zonotope) throw std::logic_error("SetBundle: Z has neither an explicit nor a generator form");
  return Z_zonotope->support(a);
}

bool SetBundle::K_H_contains(const QVector& x) const {
  if (explicit_sets) return K_H.contains(x);
  if (!Z_zonotope || K_bar.empty()) throw std::logic_error("SetBundle: K_H has no representation");
  const Polytope& Kb = K_bar.back();
  if (Kb.is_empty()) return false;
  // x − c − G λ ∈ K̄_H and −1 <= λ <= 1, in the variables λ:  −F G λ <= g − F (x − c).
  const QMatrix& F = Kb.A();
  const QMatrix& G = Z_zonotope->generators();
  const Eigen::Index m = G.cols(), r = F.rows();
  QMatrix A(r + 2 * m, m);
  QVector b(r + 2 * m);
  A.topRows(r) = -(F * G);
  b.head(r) = Kb.b() - F * QVector(x - Z_zonotope->centre());
  A.bottomRows(2 * m).setZero();
  for (Eigen::Index j = 0; j < m; ++j) {
    A(r + j, j) = 1;
    A(r + m + j, j) = -1;
  }
  b.tail(2 * m).setOnes();
  if (m == 0) return Kb.contains(QVector(x - Z_zonotope->centre()));
  return lp_feasible(A, b);
}

}  // namespace tubecert
