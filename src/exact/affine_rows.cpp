// Exact evaluation of affine rows in integer arithmetic (include/tubecert/exact/affine_rows.h).
#include "tubecert/exact/affine_rows.h"

#include <stdexcept>
#include <string>

namespace tubecert::exact {

AffineRows::AffineRows(const QMatrix& A, const QVector& b) : n_(A.cols()) {
  if (b.size() != A.rows())
    throw std::invalid_argument("AffineRows: b has " + std::to_string(b.size()) + " entries, A has " +
                                std::to_string(A.rows()) + " rows");
  const std::size_t w = static_cast<std::size_t>(n_ + 1);
  coef_.resize(static_cast<std::size_t>(A.rows()) * w);
  scale_.resize(static_cast<std::size_t>(A.rows()));
  for (Eigen::Index i = 0; i < A.rows(); ++i) {
    mpz_class q = b(i).get_den();
    for (Eigen::Index j = 0; j < n_; ++j) mpz_lcm(q.get_mpz_t(), q.get_mpz_t(), A(i, j).get_den_mpz_t());
    mpz_class* row = &coef_[static_cast<std::size_t>(i) * w];
    row[0] = b(i).get_num() * (q / b(i).get_den());
    for (Eigen::Index j = 0; j < n_; ++j) row[j + 1] = -(A(i, j).get_num() * (q / A(i, j).get_den()));
    scale_[static_cast<std::size_t>(i)] = std::move(q);
  }
}

QVector AffineRows::evaluate(const QVector& x) const {
  if (x.size() != n_)
    throw std::invalid_argument("AffineRows::evaluate: the point has " + std::to_string(x.size()) + " entries, not " +
                                std::to_string(n_));
  const std::size_t w = static_cast<std::size_t>(n_ + 1);
  std::vector<mpz_class> h(w);  // [W, X]
  h[0] = 1;
  for (Eigen::Index j = 0; j < n_; ++j) mpz_lcm(h[0].get_mpz_t(), h[0].get_mpz_t(), x(j).get_den_mpz_t());
  for (Eigen::Index j = 0; j < n_; ++j) h[static_cast<std::size_t>(j + 1)] = x(j).get_num() * (h[0] / x(j).get_den());
  QVector r(rows());
  mpz_class s;
  for (Eigen::Index i = 0; i < rows(); ++i) {
    const mpz_class* row = &coef_[static_cast<std::size_t>(i) * w];
    s = 0;
    for (std::size_t k = 0; k < w; ++k) mpz_addmul(s.get_mpz_t(), row[k].get_mpz_t(), h[k].get_mpz_t());
    Rational& v = r(i);
    mpz_swap(mpq_numref(v.get_mpq_t()), s.get_mpz_t());
    mpz_mul(mpq_denref(v.get_mpq_t()), scale_[static_cast<std::size_t>(i)].get_mpz_t(), h[0].get_mpz_t());
    v.canonicalize();
  }
  return r;
}

}  // namespace tubecert::exact
