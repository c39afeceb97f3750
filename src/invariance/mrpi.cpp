// ε-outer approximation of the minimal RPI set, (M20). See include/tubecert/invariance/mrpi.h.
#include "tubecert/invariance/mrpi.h"

#include <algorithm>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "tubecert/exact/charpoly.h"
#include "tubecert/limits.h"

namespace tubecert {

std::string mrpi_disturbance_defect(const Polytope& W) {
  if (W.is_empty()) return "W is empty";
  if (!W.is_full_dimensional())
    return "W is lower-dimensional (affine dimension " + std::to_string(W.affine_dim()) + " in R^" +
           std::to_string(W.dim()) + "); (M20) needs the origin in the interior of W (it divides by the offsets g_i > 0)";
  const QVector& g = W.b();
  for (Eigen::Index i = 0; i < g.size(); ++i)
    if (g(i) <= 0)
      return "the origin is not in the interior of W (row " + std::to_string(i) + " of W has offset " +
             to_decimal_string(g(i)) + " <= 0); (M20) needs g_i > 0";
  return "";
}

namespace {

void check_inputs(const QMatrix& A_K, const Polytope& W) {
  if (A_K.rows() != A_K.cols())
    throw std::invalid_argument("mrpi: A_K must be square, got " + std::to_string(A_K.rows()) + "x" +
                                std::to_string(A_K.cols()));
  if (A_K.rows() == 0) throw std::invalid_argument("mrpi: A_K is empty (n = 0)");
  if (W.dim() != A_K.rows())
    throw std::invalid_argument("mrpi: W lives in R^" + std::to_string(W.dim()) + " but A_K is " +
                                std::to_string(A_K.rows()) + "x" + std::to_string(A_K.rows()));
  if (const std::string defect = mrpi_disturbance_defect(W); !defect.empty())
    throw std::invalid_argument("mrpi: " + defect);
  if (!is_schur_stable(A_K))
    throw std::invalid_argument("mrpi: A_K = A + B K is not Schur stable (spectral radius about " +
                                std::to_string(spectral_radius_double(A_K)) +
                                "); no bounded RPI set exists");
}

// α°(s) = max_i h_W((A_K^s)ᵀ f_i) / g_i for P = A_K^s.
Rational alpha_of_power(const QMatrix& P, const Polytope& W) {
  const QMatrix& F = W.A();
  const QVector& g = W.b();
  Rational alpha = 0;  // h_W >= 0 because 0 ∈ W
  const QMatrix Pt = P.transpose();
  for (Eigen::Index i = 0; i < F.rows(); ++i) {
    QVector a = Pt * F.row(i).transpose();
    Rational v = W.support(a) / g(i);
    if (v > alpha) alpha = v;
  }
  return alpha;
}

/// The running sums of (M20), one term at a time (serves both the search and
/// mrpi_alpha_and_M): after next() has been called s times, P = A_K^s and plus/minus hold
/// Σ_{i<s} h_W(±(A_K^i)ᵀ e_j), so alpha() = α°(s) and M() = M(s).
class AlphaMSums {
 public:
  AlphaMSums(const QMatrix& A_K, const Polytope& W)
      : A_K_(A_K),
        W_(W),
        P_(QMatrix::Identity(A_K.rows(), A_K.rows())),
        plus_(QVector::Zero(A_K.rows())),
        minus_(QVector::Zero(A_K.rows())) {}

  /// Adds the term i = s (the current P = A_K^s) to the sums; then P = A_K^{s+1}.
  void next() {
    for (Eigen::Index j = 0; j < P_.rows(); ++j) {
      QVector r = P_.row(j).transpose();  // (A_K^i)ᵀ e_j
      plus_(j) += W_.support(r);
      minus_(j) += W_.support(QVector(-r));
    }
    P_ = (A_K_ * P_).eval();
    check_bit_length(max_bit_length(P_), "a power of A_K in the mRPI index search (M20)");
  }

  Rational M() const {
    Rational m = 0;
    for (Eigen::Index j = 0; j < plus_.size(); ++j) {
      if (plus_(j) > m) m = plus_(j);
      if (minus_(j) > m) m = minus_(j);
    }
    return m;
  }

  Rational alpha() const { return alpha_of_power(P_, W_); }

 private:
  const QMatrix& A_K_;
  const Polytope& W_;
  QMatrix P_;
  QVector plus_, minus_;
};

}  // namespace

bool mrpi_stopping_rule_holds(const Rational& alpha, const Rational& M, const Rational& epsilon) {
  // α°(s) <= ε / (ε + M(s))  ⇔  α°(s) (ε + M(s)) <= ε   (ε + M > 0)
  return alpha * (epsilon + M) <= epsilon;
}

std::pair<Rational, Rational> mrpi_alpha_and_M(const QMatrix& A_K, const Polytope& W, int s) {
  check_inputs(A_K, W);
  if (s < 1) throw std::invalid_argument("mrpi_alpha_and_M: s must be >= 1, got " + std::to_string(s));
  AlphaMSums sums(A_K, W);
  for (int i = 0; i < s; ++i) sums.next();
  return {sums.alpha(), sums.M()};
}

Polytope mrpi_partial_sum(const QMatrix& A_K, const Polytope& W, int s, bool reduce) {
  if (s < 1) throw std::invalid_argument("mrpi_partial_sum: s must be >= 1, got " + std::to_string(s));
  if (A_K.rows() != A_K.cols() || A_K.rows() != W.dim())
    throw std::invalid_argument("mrpi_partial_sum: A_K must be square of W's dimension");
  Polytope F = reduce ? W.remove_redundancy() : W;
  QMatrix P = QMatrix::Identity(A_K.rows(), A_K.rows());
  for (int i = 1; i < s; ++i) {
    if (time_limit_reached()) check_time_limit("the mRPI sum (M20) at term " + std::to_string(i) + " of " + std::to_string(s));
    P = (A_K * P).eval();
    F = F.minkowski_sum(W.linear_map(P));
    // In 2-D the canonical polygon (its vertices) is the reduced form the next sum works on; its
    // rows are left until someone asks for them (each step's rows cost exact divisions of
    // rationals that grow with i: most of the mRPI stage of a slow pole).
    if (reduce) {
      if (F.dim() == 2) (void)F.vertices();
      else F = F.remove_redundancy();
    }
  }
  return F;
}

Zonotope mrpi_zonotope(const QMatrix& A_K, const Zonotope& W, int s, const Rational& alpha) {
  if (s < 1) throw std::invalid_argument("mrpi_zonotope: s must be >= 1, got " + std::to_string(s));
  if (alpha < 0 || alpha >= 1) throw std::invalid_argument("mrpi_zonotope: alpha must be in [0, 1)");
  if (A_K.rows() != A_K.cols() || A_K.rows() != W.dim())
    throw std::invalid_argument("mrpi_zonotope: A_K must be square of W's dimension");
  const Eigen::Index n = W.dim(), q = W.num_generators();
  const Rational scale = Rational(1) / (1 - alpha);
  QVector c = QVector::Zero(n);
  QMatrix G(n, q * s);
  QVector Pc = W.centre();     // A_K^i c_W
  QMatrix PG = W.generators(); // A_K^i G_W
  for (int i = 0; i < s; ++i) {
    if (time_limit_reached()) check_time_limit("the mRPI generators (M20) at term " + std::to_string(i) + " of " + std::to_string(s));
    c += Pc;
    G.middleCols(q * i, q) = scale * PG;
    if (i + 1 < s) {
      Pc = (A_K * Pc).eval();
      PG = (A_K * PG).eval();
      check_bit_length(std::max(max_bit_length(Pc), max_bit_length(PG)), "the mRPI generators (M20)");
    }
  }
  return Zonotope(QVector(scale * c), G);
}

MrpiResult mrpi_outer_approximation(const QMatrix& A_K, const Polytope& W_in, const Rational& epsilon,
                                    const MrpiOptions& opt) {
  check_inputs(A_K, W_in);
  if (epsilon <= 0)
    throw std::invalid_argument("mrpi: epsilon must be > 0, got " + to_decimal_string(epsilon));
  if (opt.max_terms < 1)
    throw std::invalid_argument("MrpiOptions::max_terms must be >= 1, got " +
                                std::to_string(opt.max_terms));
  const Polytope W = W_in.remove_redundancy();

  // Incremental search: after the s-th call of next(), the sums hold α°(s) and M(s).
  AlphaMSums sums(A_K, W);
  Rational last_alpha, last_M;
  for (int s = 1; s <= opt.max_terms; ++s) {
    if (time_limit_reached()) check_time_limit("the mRPI index search (M20) at s = " + std::to_string(s));
    sums.next();
    const Rational M = sums.M();
    const Rational alpha = sums.alpha();
    last_alpha = alpha;
    last_M = M;
    if (mrpi_stopping_rule_holds(alpha, M, epsilon)) {
      MrpiResult r;
      r.s = s;
      r.alpha = alpha;
      r.M = M;
      r.epsilon = epsilon;
      r.achieved_precision = alpha * M / (1 - alpha);
      const std::optional<Zonotope> box = Zonotope::from_box_polytope(W);
      if (box) r.Z_zonotope = mrpi_zonotope(A_K, *box, s, alpha);
      r.has_explicit = opt.explicit_form || !box;
      if (r.has_explicit && box && W.dim() >= 3) {
        // A zonotope with g generators in Rⁿ has at most 2·C(g, n−1) facets (exactly that many
        // for generators in general position): refuse before the sums if that is past the limit.
        const Eigen::Index g = r.Z_zonotope->num_generators(), n = W.dim();
        double bound = 2;
        for (Eigen::Index k = 0; k < n - 1; ++k) bound = bound * static_cast<double>(g - k) / static_cast<double>(k + 1);
        constexpr std::int64_t kMax = std::numeric_limits<std::int64_t>::max();
        check_facet_bound(bound >= static_cast<double>(kMax) ? kMax : static_cast<std::int64_t>(bound),
                          "the H-form of Z (M20), a zonotope with " + std::to_string(g) + " generators in R^" +
                              std::to_string(n) + " (only the closed-loop commands and `sets --explicit` form it),");
      }
      if (r.has_explicit) {
        r.F_s = mrpi_partial_sum(A_K, W, s, opt.reduce_partial_sums);
        r.Z = (alpha == 0 ? r.F_s : r.F_s.scale(Rational(1) / (1 - alpha))).remove_redundancy();
      }
      return r;
    }
  }
  throw IterationLimitError(
      "mrpi: no s <= MrpiOptions::max_terms = " + std::to_string(opt.max_terms) +
      " satisfies alpha(s) <= eps/(eps + M(s)) (M20); at s = " + std::to_string(opt.max_terms) +
      ": alpha = " + to_decimal_string(last_alpha, 6) + ", M = " + to_decimal_string(last_M, 6) +
      ", eps = " + to_decimal_string(epsilon, 6) +
      "; raise max_terms (--max-mrpi-terms) or epsilon (A_K has spectral radius about " +
      std::to_string(spectral_radius_double(A_K)) + ")");
}

}  // namespace tubecert
