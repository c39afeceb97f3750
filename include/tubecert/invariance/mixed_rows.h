// Rows that couple the state and the input of x+ = A x + B u:
//   {(x, u) : P_x x + P_u u <= p}     (P_x r×n, P_u r×m, p r entries; r = 0: no rows).
// Pre, the controllable sets and their certificates take them as one more constraint of the
// lifted polytope {(x, u) : A x + B u ∈ S, u ∈ U, x ∈ within}. In tubecert they carry the
// plant input of a tube whose model input is not the plant input (k_m ≠ 0, or the ℓ1 layer):
// docs/method.md, "The plant input in the tube".
#pragma once

#include "tubecert/geometry/rational.h"

namespace tubecert {

struct MixedRows {
  QMatrix Px;  ///< r×n
  QMatrix Pu;  ///< r×m
  QVector p;   ///< r
  bool empty() const { return p.size() == 0; }
  Eigen::Index rows() const { return p.size(); }
};

}  // namespace tubecert
