// Floating-point LP through cddlib's ddf_* functions (double precision), serialised by the
// same mutex as every other cddlib call. (mpq_get_d truncates; a proposal needs no rounding.)
#include "cdd_float.h"

#include <setoper.h>
#include <cdd_f.h>

#include <mutex>

#include "cdd_backend.h"

namespace tubecert::geometry_detail {

bool float_lp_basis(const QMatrix& A, const QVector& b, const QVector& c, std::vector<Eigen::Index>& tight_rows) {
  static std::once_flag once;
  std::lock_guard<std::mutex> lock(cdd_mutex());
  std::call_once(once, [] { ddf_set_global_constants(); });
  const long m = static_cast<long>(A.rows()), n = static_cast<long>(A.cols());
  ddf_MatrixPtr M = ddf_CreateMatrix(m + 1, n + 1);
  if (!M) return false;
  M->representation = ddf_Inequality;
  M->numbtype = ddf_Real;
  for (long i = 0; i < m; ++i) {
    M->matrix[i][0][0] = mpq_get_d(b(i).get_mpq_t());
    for (long j = 0; j < n; ++j) M->matrix[i][j + 1][0] = -mpq_get_d(A(i, j).get_mpq_t());
  }
  M->matrix[m][0][0] = 1.0;  // 1 >= 0, so the matrix is never empty
  for (long j = 0; j < n; ++j) M->matrix[m][j + 1][0] = 0.0;
  M->objective = ddf_LPmax;
  M->rowvec[0][0] = 0.0;
  for (long j = 0; j < n; ++j) M->rowvec[j + 1][0] = mpq_get_d(c(j).get_mpq_t());
  ddf_ErrorType err = ddf_NoError;
  ddf_LPPtr lp = ddf_Matrix2LP(M, &err);
  bool ok = false;
  if (lp && err == ddf_NoError) {
    ok = ddf_LPSolve(lp, ddf_DualSimplex, &err) && err == ddf_NoError && lp->LPS == ddf_Optimal;
    if (ok) {
      tight_rows.clear();
      // cddlib's columns are 1-based (column rhscol holds b); nbindex[j] > 0 is the (1-based)
      // row that is non-basic, i.e. tight, in column j.
      for (long j = 1; j <= lp->d; ++j) {
        if (j == lp->rhscol) continue;
        const long r = lp->nbindex[j];
        if (r >= 1 && r <= m) tight_rows.push_back(static_cast<Eigen::Index>(r - 1));
      }
    }
  }
  if (lp) ddf_FreeLPData(lp);
  ddf_FreeMatrix(M);
  return ok;
}

}  // namespace tubecert::geometry_detail
