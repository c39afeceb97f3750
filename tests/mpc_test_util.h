// Small helpers shared by the MPC/QP tests and the sparse-QP benchmark: a relative
// difference that fails on non-finite numbers, box rows and one appended row.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <limits>

#include "tubecert/mpc/mpc_problem.h"

namespace tubecert_test {

/// ‖a − b‖∞ / max(1, ‖a‖∞, ‖b‖∞); +inf on a size mismatch or when either holds a NaN or an
/// infinity (so a comparison against it fails instead of passing silently).
inline double rel_diff(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  if (a.rows() != b.rows() || a.cols() != b.cols()) return kInf;
  if (!a.allFinite() || !b.allFinite()) return kInf;
  if (a.size() == 0) return 0;
  const double scale = std::max({1.0, a.cwiseAbs().maxCoeff(), b.cwiseAbs().maxCoeff()});
  return (a - b).cwiseAbs().maxCoeff() / scale;
}
inline double rel_diff(double a, double b) {
  return rel_diff(Eigen::MatrixXd::Constant(1, 1, a), Eigen::MatrixXd::Constant(1, 1, b));
}

/// The box |x_i| <= half_i as rows.
inline tubecert::mpc::HRows box(const Eigen::VectorXd& half) {
  const Eigen::Index n = half.size();
  tubecert::mpc::HRows S;
  S.A.resize(2 * n, n);
  S.A << Eigen::MatrixXd::Identity(n, n), -Eigen::MatrixXd::Identity(n, n);
  S.b.resize(2 * n);
  S.b << half, half;
  return S;
}

/// S with the row a x <= b appended.
inline tubecert::mpc::HRows append_row(tubecert::mpc::HRows S, const Eigen::RowVectorXd& a, double b) {
  S.A.conservativeResize(S.A.rows() + 1, Eigen::NoChange);
  S.A.bottomRows(1) = a;
  S.b.conservativeResize(S.b.size() + 1);
  S.b(S.b.size() - 1) = b;
  return S;
}

}  // namespace tubecert_test
