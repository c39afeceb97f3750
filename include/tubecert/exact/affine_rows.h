// The affine functions r_i(x) = b_i − a_iᵀx of a system A x <= b, evaluated exactly at many
// rational points (a margin per row, e.g. the right-hand sides g − F A v of the Pre
// certificate's LP at every vertex v).
//
// A rational dot product costs a gcd per term. Here each row is kept once as the primitive
// integer row q_i·[b_i, −a_i] (q_i > 0 clears its denominators) and each point x as
// homogeneous integers [W, X] with x = X / W (W the lcm of its denominators), so
//   r_i(x) = (q_i b_i W − q_i a_iᵀ X) / (q_i W):
// one integer dot product and one fraction per row, with the same exact value.
#pragma once

#include <vector>

#include <gmpxx.h>

#include "tubecert/geometry/rational.h"

namespace tubecert::exact {

class AffineRows {
 public:
  AffineRows() = default;
  /// The rows of A x <= b (A m×n, b with m entries; std::invalid_argument otherwise).
  AffineRows(const QMatrix& A, const QVector& b);

  Eigen::Index rows() const { return static_cast<Eigen::Index>(scale_.size()); }
  Eigen::Index cols() const { return n_; }

  /// b − A x, exactly (x must have cols() entries).
  QVector evaluate(const QVector& x) const;

 private:
  Eigen::Index n_ = 0;
  std::vector<mpz_class> coef_;   // row-major m × (n + 1): [q_i b_i, −q_i a_i]
  std::vector<mpz_class> scale_;  // q_i
};

}  // namespace tubecert::exact
