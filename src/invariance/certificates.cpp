// Exact certificates (docs/method.md §6). See include/tubecert/invariance/certificates.h.
#include "tubecert/invariance/certificates.h"

#include "tubecert/geometry/polytope_text.h"

#include <cmath>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "invariance/elimination.h"
#include "invariance/pre_margin.h"
#include "invariance/repeated_lp.h"
#include "tubecert/exact/affine_rows.h"
#include "tubecert/geometry/filtered_rows.h"
#include "tubecert/geometry/lp.h"
#include "tubecert/invariance/mrpi.h"
#include "tubecert/limits.h"

namespace tubecert {
namespace {

constexpr int kWhereDigits = 6;  // significant digits of the numbers quoted in `where`

std::string vec_text(const QVector& v) {
  std::ostringstream o;
  o << "[";
  for (Eigen::Index i = 0; i < v.size(); ++i) o << (i ? ", " : "") << to_decimal_string(v(i), kWhereDigits);
  o << "]";
  return o.str();
}

std::string row_text(const Polytope& P, Eigen::Index i, const std::string& label) {
  // Named by the inequality, not by a row index whose order the user cannot know.
  // A 1-D set is an input bound: of the outer signal v (V, V̄) or of the plant input u.
  const std::string var = P.dim() != 1 ? "x" : (label.rfind("V", 0) == 0 ? "v" : "u");
  return label + ": " + row_inequality_text(P, i, var, kWhereDigits);
}

// The certificates solve one exact LP per vertex or row of a set; with a Z of many mRPI terms
// (a slow pole) each can take seconds, so every loop reads the clock (--time-limit).
void check_clock(const std::string& name, const char* item, Eigen::Index k, Eigen::Index count) {
  if (time_limit_reached())
    check_time_limit("the certificate " + name + " at " + item + " " + std::to_string(k + 1) + " of " +
                     std::to_string(count));
}

Certificate vacuous(std::string name) {
  return {std::move(name), true, Rational(0), "inner set empty (vacuous)"};
}

Certificate outer_empty(std::string name, const std::string& label) {
  return {std::move(name), false, Rational(-1), label + " is empty but the inner set is not"};
}

// The rows of P tight at its vertices, decided exactly: each slack b_i − a_iᵀv is evaluated in
// double with the proven bound of FilteredRows (geometry/filtered_rows.h: the rows and the vertex
// rounded to nearest, |v − ṽ| <= 2u|ṽ| + floor), and only a slack the bound cannot separate
// from 0 is evaluated exactly. So the result is exactly {i : a_iᵀv = b_i}, as comparing every
// product in rationals would give (a slow-pole K_H has hundreds of facets and vertices with
// rationals of thousands of bits: those comparisons were most of `sets` on the pendulum).
class TightRows {
 public:
  explicit TightRows(const Polytope& P)
      : P_(P), A_(P.A_double()), absA_(A_.cwiseAbs()), b_(P.b_double()), V_(P.vertices_double()) {}

  // The indices i with a_iᵀv = b_i for vertex k of P (v = P.vertices().row(k)).
  std::vector<Eigen::Index> at(Eigen::Index k) const {
    const Eigen::Index n = A_.cols();
    const double c = 2.0 * static_cast<double>(n + 4) * kUnitRoundoff;
    const double floor = static_cast<double>(n + 1) * kUnderflowFloor;
    const Eigen::VectorXd y = V_.row(k).transpose();
    const Eigen::VectorXd ay = y.cwiseAbs();
    const Eigen::VectorXd r = ay * (2 * kUnitRoundoff) + Eigen::VectorXd::Constant(n, kUnderflowFloor);
    std::vector<Eigen::Index> tight;
    for (Eigen::Index i = 0; i < A_.rows(); ++i) {
      const double s = b_(i) - A_.row(i).dot(y);
      const double e = c * (std::abs(b_(i)) + absA_.row(i).dot(ay)) + floor + (1 + c) * absA_.row(i).dot(r);
      if (std::isfinite(s) && std::isfinite(e) && std::abs(s) > e) continue;  // proven not 0
      if (P_.A().row(i).dot(P_.vertices().row(k)) == P_.b()(i)) tight.push_back(i);
    }
    return tight;
  }

 private:
  const Polytope& P_;
  Eigen::MatrixXd A_, absA_;
  Eigen::VectorXd b_;
  Eigen::MatrixXd V_;
};

}  // namespace

Certificate certify_subset(std::string name, const Polytope& inner, const Polytope& outer,
                           const std::string& outer_label) {
  if (inner.dim() != outer.dim())
    throw std::invalid_argument("certify_subset(" + name + "): inner is in R^" + std::to_string(inner.dim()) +
                                ", outer in R^" + std::to_string(outer.dim()));
  if (inner.is_empty()) return vacuous(std::move(name));
  if (outer.is_empty()) return outer_empty(std::move(name), outer_label);
  const ContainmentMargin m = outer.containment_margin(inner);
  Certificate c{std::move(name), m.margin >= 0, m.margin, ""};
  c.where = row_text(outer, m.row, outer_label) + "; worst point " + vec_text(m.witness);
  return c;
}

Certificate certify_sum_subset(std::string name, const std::vector<MappedPolytope>& terms,
                               const Polytope& outer, const std::string& outer_label) {
  return certify_sum_subset(std::move(name), terms, std::vector<MappedZonotope>{}, outer, outer_label);
}

Certificate certify_sum_subset(std::string name, const std::vector<MappedPolytope>& terms,
                               const std::vector<Zonotope>& zonotopes, const Polytope& outer,
                               const std::string& outer_label) {
  std::vector<MappedZonotope> mapped;
  for (const Zonotope& z : zonotopes) mapped.push_back({QMatrix(), &z});
  return certify_sum_subset(std::move(name), terms, mapped, outer, outer_label);
}

Certificate certify_sum_subset(std::string name, const std::vector<MappedPolytope>& terms,
                               const std::vector<MappedZonotope>& zonotopes, const Polytope& outer,
                               const std::string& outer_label) {
  const Eigen::Index n = outer.dim();
  if (terms.empty() && zonotopes.empty()) throw std::invalid_argument("certify_sum_subset(" + name + "): no terms");
  for (const MappedPolytope& t : terms) {
    const bool identity = t.M.size() == 0;
    const Eigen::Index rows = identity ? t.P.dim() : t.M.rows();
    if (rows != n || (!identity && t.M.cols() != t.P.dim()))
      throw std::invalid_argument("certify_sum_subset(" + name + "): a term does not map into R^" +
                                  std::to_string(n));
  }
  for (const MappedZonotope& z : zonotopes) {
    if (!z.Z) throw std::invalid_argument("certify_sum_subset(" + name + "): a zonotope term has no zonotope");
    const bool identity = z.M.size() == 0;
    if ((identity ? z.Z->dim() : z.M.rows()) != n || (!identity && z.M.cols() != z.Z->dim()))
      throw std::invalid_argument("certify_sum_subset(" + name + "): a zonotope term is not in R^" + std::to_string(n));
  }
  for (const MappedPolytope& t : terms)
    if (t.P.is_empty()) return vacuous(std::move(name));
  if (outer.is_empty()) return outer_empty(std::move(name), outer_label);
  const QMatrix& F = outer.A();
  const QVector& g = outer.b();
  Certificate c{std::move(name), true, Rational(0), ""};
  Eigen::Index worst = -1;
  QVector worst_point;
  for (Eigen::Index i = 0; i < F.rows(); ++i) {
    check_clock(c.name, "row", i, F.rows());
    const QVector f = F.row(i).transpose();
    Rational slack = g(i);
    QVector point = QVector::Zero(n);
    for (const MappedPolytope& t : terms) {
      const bool identity = t.M.size() == 0;
      const QVector dir = identity ? f : QVector(t.M.transpose() * f);  // h_{MP}(f) = h_P(Mᵀf)
      const QVector v = t.P.support_vertex(dir);
      slack -= dir.dot(v);
      point += identity ? v : QVector(t.M * v);
    }
    for (const MappedZonotope& z : zonotopes) {
      const bool identity = z.M.size() == 0;
      const QVector dir = identity ? f : QVector(z.M.transpose() * f);  // h_{MZ}(f) = h_Z(Mᵀf)
      const QVector v = z.Z->support_point(dir);
      slack -= dir.dot(v);
      point += identity ? v : QVector(z.M * v);
    }
    if (worst < 0 || slack < c.margin) {
      c.margin = slack;
      worst = i;
      worst_point = point;
    }
  }
  c.holds = c.margin >= 0;
  c.where = row_text(outer, worst, outer_label) + "; worst point " + vec_text(worst_point);
  return c;
}

Certificate certify_mrpi_premise(std::string name, const QMatrix& A_K, const Polytope& W, int s,
                                 const Rational& alpha, const Zonotope& Z) {
  Certificate c{std::move(name), false, Rational(-1), ""};
  const std::optional<Zonotope> box = Zonotope::from_box_polytope(W);
  if (!box) throw std::invalid_argument("certify_mrpi_premise(" + c.name + "): W is not a box");
  if (A_K.rows() != A_K.cols() || A_K.rows() != W.dim() || Z.dim() != W.dim())
    throw std::invalid_argument("certify_mrpi_premise(" + c.name + "): A_K, W and Z must share the dimension");
  if (s < 1 || alpha < 0 || alpha >= 1) {
    c.where = "alpha = " + to_decimal_string(alpha, 6) + ", s = " + std::to_string(s) +
              ": the construction needs s >= 1 and 0 <= alpha < 1";
    return c;
  }
  if (!Z.same_representation(mrpi_zonotope(A_K, *box, s, alpha))) {
    c.where = "Z is not (1 - alpha)^-1 (+)_{i<s} A_K^i W for s = " + std::to_string(s) + ", alpha = " +
              to_decimal_string(alpha, 6) + " (a generator or the centre differs)";
    return c;
  }
  QMatrix P = QMatrix::Identity(A_K.rows(), A_K.rows());
  for (int i = 0; i < s; ++i) P = (A_K * P).eval();
  const QMatrix Pt = P.transpose();
  Eigen::Index worst = -1;
  for (Eigen::Index i = 0; i < W.A().rows(); ++i) {
    const Rational slack = alpha * W.b()(i) - box->support(QVector(Pt * W.A().row(i).transpose()));
    if (worst < 0 || slack < c.margin) {
      c.margin = slack;
      worst = i;
    }
  }
  c.holds = c.margin >= 0;
  c.where = "A_K^s W ⊆ alpha W with s = " + std::to_string(s) + ", alpha = " + to_decimal_string(alpha, 6) +
            "; tightest at " + row_text(W, worst, "W");
  return c;
}

Rational point_margin(const Polytope& P, const QVector& x, Eigen::Index* worst_row) {
  if (x.size() != P.dim())
    throw std::invalid_argument("point_margin: x has " + std::to_string(x.size()) +
                                " entries, the set is in R^" + std::to_string(P.dim()));
  if (P.is_empty()) {
    if (worst_row) *worst_row = -1;
    return Rational(-1);
  }
  const QMatrix& F = P.A();
  const QVector& g = P.b();
  Rational best;
  Eigen::Index arg = -1;
  for (Eigen::Index i = 0; i < F.rows(); ++i) {
    Rational s = g(i) - F.row(i).dot(x.transpose());
    if (arg < 0 || s < best) {
      best = s;
      arg = i;
    }
  }
  if (worst_row) *worst_row = arg;
  return best;
}

Certificate certify_point(std::string name, const QVector& x, const Polytope& P,
                          const std::string& set_label) {
  Eigen::Index row = -1;
  Rational m = point_margin(P, x, &row);
  Certificate c{std::move(name), m >= 0, m, ""};
  c.where = (row < 0 ? set_label + " is empty" : row_text(P, row, set_label)) + "; point " + vec_text(x);
  return c;
}

Certificate certify_point(std::string name, const Eigen::VectorXd& x, const Polytope& P,
                          const std::string& set_label) {
  return certify_point(std::move(name), from_double(x), P, set_label);
}

Certificate certify_subset_of_pre(std::string name, const Polytope& K, const Polytope& S,
                                  const QMatrix& A, const QMatrix& B, const Polytope& U,
                                  const Polytope& within, const MixedRows& mixed) {
  invariance_detail::check_pre_dimensions("certify_subset_of_pre", S, A, B, U, &within, &mixed);
  if (K.dim() != A.rows()) throw std::invalid_argument("certify_subset_of_pre: K has the wrong dimension");
  if (K.is_empty()) return vacuous(std::move(name));
  Certificate c = certify_subset(name, K, within, "the bounding set");
  const Eigen::Index m = B.cols();
  const QMatrix& F = S.A();
  const QMatrix& G = U.A();
  const Eigen::Index rs = F.rows(), ru = G.rows(), rm = mixed.rows();
  // Variables (u, t): F B u + t·1 <= g − F A v,  G u + t·1 <= h,  P_u u + t·1 <= p − P_x v.
  QMatrix L = QMatrix::Zero(rs + ru + rm, m + 1);
  L.block(0, 0, rs, m) = F * B;
  L.block(rs, 0, ru, m) = G;
  if (rm > 0) L.block(rs + ru, 0, rm, m) = mixed.Pu;
  L.col(m).setConstant(Rational(1));
  QVector c_obj = QVector::Zero(m + 1);
  c_obj(m) = 1;
  const QMatrix FA = F * A;
  const exact::AffineRows slack_of_S(FA, S.b());  // v ↦ g − F A v, in integers
  // One input: the LP's closed form, proven exactly (invariance/pre_margin.h). It decides most
  // vertices without the LP: those it proves cannot lower the margin (t* >= the margin so far)
  // and those whose exact t* it proves and finds no lower. A vertex that lowers the margin is
  // still solved by the LP, whose optimal input the `where` text quotes (the input need not be
  // unique), and the two values must agree.
  std::optional<invariance_detail::OneInputPreMargin> closed_form;
  if (m == 1) {
    QMatrix alpha = QMatrix::Zero(rs + ru + rm, A.cols());
    alpha.topRows(rs) = FA;
    if (rm > 0) alpha.bottomRows(rm) = mixed.Px;
    QVector beta(rs + ru + rm);
    beta.head(rs) = S.b();
    beta.segment(rs, ru) = U.b();
    if (rm > 0) beta.tail(rm) = mixed.p;
    closed_form.emplace(alpha, QVector(L.col(0)), beta);
  }
  const QMatrix& V = K.vertices();
  for (Eigen::Index k = 0; k < V.rows(); ++k) {
    check_clock(c.name, "vertex", k, V.rows());
    const QVector v = V.row(k).transpose();
    using Kind = invariance_detail::OneInputPreMargin::Result::Kind;
    invariance_detail::OneInputPreMargin::Result fast;
    if (closed_form) {
      fast = closed_form->evaluate(v, c.margin);
      if (fast.kind == Kind::AtLeast || (fast.kind == Kind::Exact && !(fast.value < c.margin))) continue;
    }
    QVector rhs(rs + ru + rm);
    rhs.head(rs) = slack_of_S.evaluate(v);
    rhs.segment(rs, ru) = U.b();
    if (rm > 0) rhs.tail(rm) = mixed.p - mixed.Px * v;
    LpResult r = lp_maximize(L, rhs, c_obj);
    if (r.status != LpResult::Status::Optimal)  // cannot happen for non-empty bounded S, U
      throw std::logic_error("certify_subset_of_pre: margin LP not optimal");
    if (fast.kind == Kind::Exact && fast.value != r.value)
      throw std::logic_error("certify_subset_of_pre: the closed form and the LP disagree");
    if (r.value < c.margin) {
      c.margin = r.value;
      c.where = "vertex " + vec_text(v) + " of the inner set: the best input " +
                vec_text(QVector(r.x.head(m))) + " keeps A x + B u in S and u in U" +
                (rm > 0 ? " (and the mixed state-input rows)" : "") + " with slack " +
                to_decimal_string(r.value, kWhereDigits);
    }
  }
  c.holds = c.margin >= 0;
  return c;
}

Certificate certify_pre_subset_of(std::string name, const Polytope& S, const QMatrix& A,
                                  const QMatrix& B, const Polytope& U, const Polytope& within,
                                  const Polytope& K, const MixedRows& mixed) {
  invariance_detail::check_pre_dimensions("certify_pre_subset_of", S, A, B, U, &within, &mixed);
  if (K.dim() != A.rows()) throw std::invalid_argument("certify_pre_subset_of: K has the wrong dimension");
  const Eigen::Index n = A.rows(), m = B.cols();
  const invariance_detail::HSystem L = invariance_detail::lifted_pre_system(S, A, B, U, &within, &mixed);
  if (S.is_empty() || U.is_empty() || within.is_empty() || !lp_feasible(L.A, L.b))
    return vacuous(std::move(name));
  if (K.is_empty()) return outer_empty(std::move(name), "the claimed set");
  Certificate c{std::move(name), true, Rational(0), ""};
  Eigen::Index worst = -1;
  // All rows share the lifted polytope: a warm-started floating-point simplex whose basis is
  // proven exactly gives most maxima (invariance/repeated_lp.h). A row that sets the margin is
  // still solved by the exact LP, whose optimal point the `where` text quotes (it need not be
  // unique), and the two values must agree; its point seeds the next walk.
  invariance_detail::RepeatedLp fast(L.A, L.b);
  for (Eigen::Index i = 0; i < K.A().rows(); ++i) {
    check_clock(c.name, "row", i, K.A().rows());
    QVector obj = QVector::Zero(n + m);
    obj.head(n) = K.A().row(i).transpose();
    const std::optional<Rational> proven = fast.maximize(obj);
    if (proven && worst >= 0 && !(K.b()(i) - *proven < c.margin)) continue;
    LpResult r = lp_maximize(L.A, L.b, obj);
    if (r.status != LpResult::Status::Optimal)  // bounded because `within` is bounded
      throw std::logic_error("certify_pre_subset_of: LP over the lifted polytope not optimal");
    if (proven && *proven != r.value)
      throw std::logic_error("certify_pre_subset_of: the proven basis and the LP disagree");
    fast.seed(r.x);
    const Rational slack = K.b()(i) - r.value;
    if (worst < 0 || slack < c.margin) {
      c.margin = slack;
      worst = i;
      c.where = row_text(K, i, "the claimed set") + "; worst point " + vec_text(QVector(r.x.head(n))) +
                " with input " + vec_text(QVector(r.x.tail(m)));
    }
  }
  c.holds = c.margin >= 0;
  return c;
}

Certificate certify_subset_of_sum(std::string name, const Polytope& P, const Polytope& Q1,
                                  const Polytope& Q2) {
  const Eigen::Index n = P.dim();
  if (Q1.dim() != n || Q2.dim() != n)
    throw std::invalid_argument("certify_subset_of_sum(" + name + "): the sets live in different spaces");
  if (P.is_empty()) return vacuous(std::move(name));
  if (Q1.is_empty() || Q2.is_empty()) return outer_empty(std::move(name), "the sum");
  const QMatrix& F1 = Q1.A();
  const QMatrix& F2 = Q2.A();
  // Variables (q, t): F1 q + t <= g1,  −F2 q + t <= g2 − F2 v.
  QMatrix L(F1.rows() + F2.rows(), n + 1);
  L.block(0, 0, F1.rows(), n) = F1;
  L.block(F1.rows(), 0, F2.rows(), n) = -F2;
  L.col(n).setConstant(Rational(1));
  QVector obj = QVector::Zero(n + 1);
  obj(n) = 1;
  Certificate c{std::move(name), true, Rational(0), ""};
  bool first = true;
  const QMatrix& V = P.vertices();
  const QMatrix& PA = P.A();
  const TightRows tight(P);
  for (Eigen::Index k = 0; k < V.rows(); ++k) {
    check_clock(c.name, "vertex", k, V.rows());
    const QVector v = V.row(k).transpose();
    // Fast path: with c the sum of P's normals tight at v (a direction in the normal cone
    // of v), v = argmax_{Q1} cᵀx + argmax_{Q2} cᵀx proves v ∈ Q1 ⊕ Q2 on its boundary, where
    // the LP below would give exactly t* = 0 (every split of a boundary point of the sum
    // has its parts on the boundaries of Q1 and Q2). Otherwise the LP decides.
    QVector dir = QVector::Zero(n);
    for (Eigen::Index i : tight.at(k)) dir += PA.row(i).transpose();
    if (!dir.isZero()) {
      const QVector q1 = Q1.support_vertex(dir);
      const QVector q2 = Q2.support_vertex(dir);
      if (q1 + q2 == v) {
        if (first || c.margin > 0) {
          first = false;
          c.margin = 0;
          c.where = "vertex " + vec_text(v) + " of the inner set = " + vec_text(q1) + " + " + vec_text(q2) +
                    " (vertices of the two summands), on the boundary of the sum";
        }
        continue;
      }
    }
    QVector rhs(F1.rows() + F2.rows());
    rhs.head(F1.rows()) = Q1.b();
    rhs.tail(F2.rows()) = Q2.b() - F2 * v;
    LpResult r = lp_maximize(L, rhs, obj);
    if (r.status != LpResult::Status::Optimal)
      throw std::logic_error("certify_subset_of_sum: margin LP not optimal");
    if (first || r.value < c.margin) {
      first = false;
      c.margin = r.value;
      c.where = "vertex " + vec_text(v) + " of the inner set, split as " + vec_text(QVector(r.x.head(n))) +
                " + the rest, slack " + to_decimal_string(r.value, kWhereDigits);
    }
  }
  c.holds = c.margin >= 0;
  return c;
}

}  // namespace tubecert
