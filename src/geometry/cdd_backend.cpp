// cddlib wrappers in GMP rational mode (GMPRATIONAL is defined by the Tubecert::cddgmp
// target; mytype is mpq_t). cddlib encodes an H-row a x <= b as [b, -a] (b - a x >= 0) and a
// V-row (point v) as [1, v].
#include "cdd_backend.h"

#include <setoper.h>
#include <cdd.h>

#include <stdexcept>
#include <string>

namespace tubecert::geometry_detail {

std::mutex& cdd_mutex() {
  static std::mutex m;
  return m;
}

void ensure_cdd_initialised() {
  static std::once_flag once;
  std::call_once(once, [] { dd_set_global_constants(); });
}

namespace {

struct MatrixGuard {
  dd_MatrixPtr p = nullptr;
  explicit MatrixGuard(dd_MatrixPtr q) : p(q) {}
  ~MatrixGuard() {
    if (p) dd_FreeMatrix(p);
  }
  MatrixGuard(const MatrixGuard&) = delete;
  MatrixGuard& operator=(const MatrixGuard&) = delete;
};

struct PolyGuard {
  dd_PolyhedraPtr p = nullptr;
  explicit PolyGuard(dd_PolyhedraPtr q) : p(q) {}
  ~PolyGuard() {
    if (p) dd_FreePolyhedra(p);
  }
  PolyGuard(const PolyGuard&) = delete;
  PolyGuard& operator=(const PolyGuard&) = delete;
};

struct LpGuard {
  dd_LPPtr p = nullptr;
  explicit LpGuard(dd_LPPtr q) : p(q) {}
  ~LpGuard() {
    if (p) dd_FreeLPData(p);
  }
  LpGuard(const LpGuard&) = delete;
  LpGuard& operator=(const LpGuard&) = delete;
};

inline void put(mytype dst, const Rational& q) { mpq_set(dst, q.get_mpq_t()); }
inline Rational get(const mytype src) { return Rational(src); }

/// H-matrix [b, -A] (plus, when `pad` is set, the trivial row 1 >= 0 so that it is never empty).
dd_MatrixPtr make_h_matrix(const QMatrix& A, const QVector& b, bool pad) {
  const long m = static_cast<long>(A.rows()), n = static_cast<long>(A.cols());
  const long rows = m + (pad ? 1 : 0);
  dd_MatrixPtr M = dd_CreateMatrix(rows, n + 1);
  if (!M) throw std::runtime_error("cddlib: could not allocate a matrix");
  M->representation = dd_Inequality;
  M->numbtype = dd_Rational;
  for (long i = 0; i < m; ++i) {
    put(M->matrix[i][0], b(i));
    for (long j = 0; j < n; ++j) {
      Rational neg = -A(i, j);
      put(M->matrix[i][j + 1], neg);
    }
  }
  if (pad) {
    mpq_set_si(M->matrix[m][0], 1, 1);
    for (long j = 0; j < n; ++j) mpq_set_si(M->matrix[m][j + 1], 0, 1);
  }
  return M;
}

std::string error_text(dd_ErrorType err) { return "cddlib error code " + std::to_string(static_cast<int>(err)); }

}  // namespace

CddVertices cdd_h_to_v(const QMatrix& A, const QVector& b) {
  ensure_cdd_initialised();
  std::lock_guard<std::mutex> lock(cdd_mutex());
  const long n = static_cast<long>(A.cols());
  MatrixGuard M(make_h_matrix(A, b, /*pad=*/true));
  dd_ErrorType err = dd_NoError;
  PolyGuard poly(dd_DDMatrix2Poly(M.p, &err));
  if (err != dd_NoError || !poly.p) throw std::runtime_error("cdd_h_to_v: " + error_text(err));
  MatrixGuard G(dd_CopyGenerators(poly.p));
  if (!G.p) throw std::runtime_error("cdd_h_to_v: no generator output");
  CddVertices out;
  std::vector<long> vertex_rows;
  bool has_ray = set_card(G.p->linset) > 0;
  for (long r = 0; r < G.p->rowsize; ++r) {
    if (mpq_sgn(G.p->matrix[r][0]) == 0)
      has_ray = true;
    else
      vertex_rows.push_back(r);
  }
  out.vertices.resize(static_cast<Eigen::Index>(vertex_rows.size()), n);
  for (size_t k = 0; k < vertex_rows.size(); ++k) {
    const long r = vertex_rows[k];
    Rational lead = get(G.p->matrix[r][0]);
    for (long j = 0; j < n; ++j) out.vertices(static_cast<Eigen::Index>(k), j) = get(G.p->matrix[r][j + 1]) / lead;
  }
  // No vertex: the set is empty (cddlib may still report the rays of the recession cone).
  out.unbounded = !vertex_rows.empty() && has_ray;
  return out;
}

CddFacets cdd_v_to_h(const QMatrix& V) {
  if (V.rows() == 0) throw std::invalid_argument("cdd_v_to_h: empty point set");
  ensure_cdd_initialised();
  std::lock_guard<std::mutex> lock(cdd_mutex());
  const long k = static_cast<long>(V.rows()), n = static_cast<long>(V.cols());
  MatrixGuard M(dd_CreateMatrix(k, n + 1));
  if (!M.p) throw std::runtime_error("cddlib: could not allocate a matrix");
  M.p->representation = dd_Generator;
  M.p->numbtype = dd_Rational;
  for (long i = 0; i < k; ++i) {
    mpq_set_si(M.p->matrix[i][0], 1, 1);
    for (long j = 0; j < n; ++j) put(M.p->matrix[i][j + 1], V(i, j));
  }
  dd_ErrorType err = dd_NoError;
  PolyGuard poly(dd_DDMatrix2Poly(M.p, &err));
  if (err != dd_NoError || !poly.p) throw std::runtime_error("cdd_v_to_h: " + error_text(err));
  MatrixGuard H(dd_CopyInequalities(poly.p));
  if (!H.p) throw std::runtime_error("cdd_v_to_h: no inequality output");
  std::vector<long> ineq, eq;
  for (long r = 0; r < H.p->rowsize; ++r) {
    bool zero_normal = true;
    for (long j = 1; j <= n && zero_normal; ++j) zero_normal = mpq_sgn(H.p->matrix[r][j]) == 0;
    if (zero_normal) continue;  // 0 <= c (trivial, c >= 0 for a non-empty V)
    (set_member(r + 1, H.p->linset) ? eq : ineq).push_back(r);
  }
  CddFacets out;
  auto fill = [&](const std::vector<long>& rows, QMatrix& A, QVector& b) {
    A.resize(static_cast<Eigen::Index>(rows.size()), n);
    b.resize(static_cast<Eigen::Index>(rows.size()));
    for (size_t t = 0; t < rows.size(); ++t) {
      const long r = rows[t];
      const auto i = static_cast<Eigen::Index>(t);
      b(i) = get(H.p->matrix[r][0]);
      for (long j = 0; j < n; ++j) A(i, j) = -get(H.p->matrix[r][j + 1]);
    }
  };
  fill(ineq, out.A, out.b);
  fill(eq, out.E, out.f);
  return out;
}

LpResult cdd_lp_maximize(const QMatrix& A, const QVector& b, const QVector& c) {
  ensure_cdd_initialised();
  std::lock_guard<std::mutex> lock(cdd_mutex());
  const long n = static_cast<long>(A.cols());
  MatrixGuard M(make_h_matrix(A, b, /*pad=*/true));
  M.p->objective = dd_LPmax;
  mpq_set_si(M.p->rowvec[0], 0, 1);
  for (long j = 0; j < n; ++j) put(M.p->rowvec[j + 1], c(j));
  dd_ErrorType err = dd_NoError;
  LpGuard lp(dd_Matrix2LP(M.p, &err));
  if (err != dd_NoError || !lp.p) throw std::runtime_error("cdd_lp_maximize: " + error_text(err));
  bool ok = dd_LPSolve(lp.p, dd_DualSimplex, &err);
  if (!ok || err != dd_NoError || lp.p->LPS == dd_LPSundecided) {
    // Fall back to the criss-cross method on a fresh copy of the problem.
    LpGuard lp2(dd_Matrix2LP(M.p, &err));
    if (err != dd_NoError || !lp2.p) throw std::runtime_error("cdd_lp_maximize: " + error_text(err));
    err = dd_NoError;
    ok = dd_LPSolve(lp2.p, dd_CrissCross, &err);
    if (!ok || err != dd_NoError) throw std::runtime_error("cdd_lp_maximize: LP failed, " + error_text(err));
    std::swap(lp.p, lp2.p);
  }
  LpResult out;
  switch (lp.p->LPS) {
    case dd_Optimal: {
      out.status = LpResult::Status::Optimal;
      out.value = get(lp.p->optvalue);
      out.x.resize(n);
      for (long j = 0; j < n; ++j) out.x(j) = get(lp.p->sol[j + 1]);
      break;
    }
    case dd_Inconsistent:
    case dd_StrucInconsistent:
      out.status = LpResult::Status::Infeasible;
      break;
    case dd_DualInconsistent:
    case dd_StrucDualInconsistent:
    case dd_Unbounded:
      // Dual infeasible: the primal is unbounded if it is feasible; the caller decides
      // (lp.cpp checks feasibility separately).
      out.status = LpResult::Status::Unbounded;
      break;
    default:
      throw std::runtime_error("cdd_lp_maximize: undecided LP status " + std::to_string(static_cast<int>(lp.p->LPS)));
  }
  return out;
}

}  // namespace tubecert::geometry_detail
