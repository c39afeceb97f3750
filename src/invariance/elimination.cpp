// Internal helpers: Fourier–Motzkin elimination and exact redundancy removal (elimination.h).
#include "invariance/elimination.h"

#include <map>
#include <stdexcept>
#include <string>
#include <vector>

#include "tubecert/geometry/lp.h"

namespace tubecert::invariance_detail {
namespace {

HSystem infeasible_system(Eigen::Index n) {
  HSystem r;
  r.A = QMatrix::Zero(1, n);
  r.b = QVector::Constant(1, Rational(-1));
  return r;
}

// Lexicographic key of a row (for de-duplication).
struct RowLess {
  bool operator()(const std::vector<Rational>& a, const std::vector<Rational>& b) const {
    for (std::size_t i = 0; i < a.size(); ++i) {
      if (a[i] < b[i]) return true;
      if (b[i] < a[i]) return false;
    }
    return false;
  }
};

}  // namespace

bool is_trivially_infeasible(const HSystem& s) {
  return s.A.rows() == 1 && s.A.row(0).isZero() && s.b(0) < 0;
}

HSystem normalise_rows(const HSystem& s) {
  const Eigen::Index n = s.A.cols();
  std::map<std::vector<Rational>, Rational, RowLess> best;  // normal -> smallest offset
  std::vector<std::vector<Rational>> order;                  // first-seen order
  for (Eigen::Index i = 0; i < s.A.rows(); ++i) {
    Rational scale = 0;
    for (Eigen::Index j = 0; j < n; ++j) {
      Rational a = abs(s.A(i, j));
      if (a > scale) scale = a;
    }
    if (scale == 0) {
      if (s.b(i) < 0) return infeasible_system(n);
      continue;  // 0 <= c, c >= 0: always true
    }
    std::vector<Rational> key(static_cast<std::size_t>(n));
    for (Eigen::Index j = 0; j < n; ++j) key[static_cast<std::size_t>(j)] = s.A(i, j) / scale;
    Rational off = s.b(i) / scale;
    auto it = best.find(key);
    if (it == best.end()) {
      best.emplace(key, off);
      order.push_back(std::move(key));
    } else if (off < it->second) {
      it->second = off;
    }
  }
  HSystem r;
  r.A.resize(static_cast<Eigen::Index>(order.size()), n);
  r.b.resize(static_cast<Eigen::Index>(order.size()));
  for (std::size_t k = 0; k < order.size(); ++k) {
    for (Eigen::Index j = 0; j < n; ++j) r.A(static_cast<Eigen::Index>(k), j) = order[k][static_cast<std::size_t>(j)];
    r.b(static_cast<Eigen::Index>(k)) = best.at(order[k]);
  }
  return r;
}

HSystem remove_redundant_rows(const HSystem& s_in) {
  HSystem s = normalise_rows(s_in);
  const Eigen::Index n = s.A.cols();
  if (is_trivially_infeasible(s)) return s;
  if (s.A.rows() == 0) return s;
  if (!lp_feasible(s.A, s.b)) return infeasible_system(n);
  std::vector<bool> keep(static_cast<std::size_t>(s.A.rows()), true);
  for (Eigen::Index i = 0; i < s.A.rows(); ++i) {
    // Rows kept so far, except i.
    std::vector<Eigen::Index> others;
    for (Eigen::Index k = 0; k < s.A.rows(); ++k)
      if (k != i && keep[static_cast<std::size_t>(k)]) others.push_back(k);
    QMatrix Ao(static_cast<Eigen::Index>(others.size()), n);
    QVector bo(static_cast<Eigen::Index>(others.size()));
    for (std::size_t k = 0; k < others.size(); ++k) {
      Ao.row(static_cast<Eigen::Index>(k)) = s.A.row(others[k]);
      bo(static_cast<Eigen::Index>(k)) = s.b(others[k]);
    }
    if (others.empty()) continue;  // the only row left is needed (the set is not all of Rⁿ)
    LpResult r = lp_maximize(Ao, bo, s.A.row(i).transpose());
    // The others are feasible (they contain the feasible full system).
    if (r.status == LpResult::Status::Optimal && r.value <= s.b(i)) keep[static_cast<std::size_t>(i)] = false;
  }
  HSystem out;
  Eigen::Index cnt = 0;
  for (bool k : keep) cnt += k ? 1 : 0;
  out.A.resize(cnt, n);
  out.b.resize(cnt);
  Eigen::Index r = 0;
  for (Eigen::Index i = 0; i < s.A.rows(); ++i)
    if (keep[static_cast<std::size_t>(i)]) {
      out.A.row(r) = s.A.row(i);
      out.b(r) = s.b(i);
      ++r;
    }
  return out;
}

namespace {

HSystem reduce(const HSystem& s, bool bounded) {
  if (!bounded) return remove_redundant_rows(s);
  HSystem ns = normalise_rows(s);
  if (is_trivially_infeasible(ns)) return ns;
  Polytope P = Polytope::from_halfspaces(ns.A, ns.b);
  if (P.is_empty()) return infeasible_system(s.A.cols());
  return {P.A(), P.b()};
}

// Eliminates the last variable of s.
HSystem eliminate_last(const HSystem& s) {
  const Eigen::Index n = s.A.cols();
  const Eigen::Index j = n - 1;
  std::vector<Eigen::Index> pos, neg, zero;
  for (Eigen::Index i = 0; i < s.A.rows(); ++i) {
    const int sg = sgn(s.A(i, j));
    (sg > 0 ? pos : sg < 0 ? neg : zero).push_back(i);
  }
  const Eigen::Index rows = static_cast<Eigen::Index>(zero.size() + pos.size() * neg.size());
  HSystem r;
  r.A.resize(rows, n - 1);
  r.b.resize(rows);
  Eigen::Index k = 0;
  for (Eigen::Index i : zero) {
    r.A.row(k) = s.A.row(i).head(n - 1);
    r.b(k) = s.b(i);
    ++k;
  }
  // a_p z <= b_p with a_pj > 0 and a_q z <= b_q with a_qj < 0 combine to
  // (−a_qj) a_p + a_pj a_q, in which the last coefficient cancels.
  for (Eigen::Index p : pos)
    for (Eigen::Index q : neg) {
      const Rational cp = -s.A(q, j), cq = s.A(p, j);
      r.A.row(k) = cp * s.A.row(p).head(n - 1) + cq * s.A.row(q).head(n - 1);
      r.b(k) = cp * s.b(p) + cq * s.b(q);
      ++k;
    }
  return r;
}

}  // namespace

HSystem fourier_motzkin(const HSystem& s_in, Eigen::Index k, bool bounded) {
  if (k < 0 || k > s_in.A.cols())
    throw std::invalid_argument("fourier_motzkin: cannot eliminate " + std::to_string(k) + " of " +
                                std::to_string(s_in.A.cols()) + " variables");
  HSystem s = normalise_rows(s_in);
  for (Eigen::Index e = 0; e < k; ++e) {
    if (is_trivially_infeasible(s)) return infeasible_system(s.A.cols() - (k - e));
    s = reduce(eliminate_last(s), bounded);
  }
  if (k == 0) s = reduce(s, bounded);
  return s;
}

void check_pre_dimensions(const char* who, const Polytope& S, const QMatrix& A, const QMatrix& B,
                          const Polytope& U, const Polytope* within, const MixedRows* mixed) {
  const Eigen::Index n = A.rows();
  auto fail = [&](const std::string& what) { throw std::invalid_argument(std::string(who) + ": " + what); };
  if (A.cols() != n || n == 0) fail("A must be square and non-empty, got " + std::to_string(A.rows()) + "x" + std::to_string(A.cols()));
  if (B.rows() != n) fail("B has " + std::to_string(B.rows()) + " rows, A has " + std::to_string(n));
  if (B.cols() == 0) fail("B has no columns (no input)");
  if (S.dim() != n) fail("S is in R^" + std::to_string(S.dim()) + ", expected R^" + std::to_string(n));
  if (U.dim() != B.cols()) fail("U is in R^" + std::to_string(U.dim()) + ", expected R^" + std::to_string(B.cols()));
  if (within && within->dim() != n) fail("the bounding set is in R^" + std::to_string(within->dim()) + ", expected R^" + std::to_string(n));
  if (mixed && !mixed->empty() &&
      (mixed->Px.rows() != mixed->rows() || mixed->Px.cols() != n || mixed->Pu.rows() != mixed->rows() ||
       mixed->Pu.cols() != B.cols()))
    fail("the mixed rows must be r x n and r x m with r offsets, got " + std::to_string(mixed->Px.rows()) + "x" +
         std::to_string(mixed->Px.cols()) + " and " + std::to_string(mixed->Pu.rows()) + "x" +
         std::to_string(mixed->Pu.cols()) + " with " + std::to_string(mixed->rows()));
}

HSystem lifted_pre_system(const Polytope& S, const QMatrix& A, const QMatrix& B, const Polytope& U,
                          const Polytope* within, const MixedRows* mixed) {
  const Eigen::Index n = A.rows(), m = B.cols();
  const QMatrix& F = S.A();
  const QMatrix& G = U.A();
  const Eigen::Index rs = F.rows(), ru = G.rows(), rw = within ? within->A().rows() : 0;
  const Eigen::Index rm = mixed ? mixed->rows() : 0;
  HSystem L;
  L.A = QMatrix::Zero(rs + ru + rw + rm, n + m);
  L.b.resize(rs + ru + rw + rm);
  L.A.block(0, 0, rs, n) = F * A;
  L.A.block(0, n, rs, m) = F * B;
  L.b.head(rs) = S.b();
  L.A.block(rs, n, ru, m) = G;
  L.b.segment(rs, ru) = U.b();
  if (within) {
    L.A.block(rs + ru, 0, rw, n) = within->A();
    L.b.segment(rs + ru, rw) = within->b();
  }
  if (rm > 0) {
    L.A.block(rs + ru + rw, 0, rm, n) = mixed->Px;
    L.A.block(rs + ru + rw, n, rm, m) = mixed->Pu;
    L.b.tail(rm) = mixed->p;
  }
  return L;
}

}  // namespace tubecert::invariance_detail
