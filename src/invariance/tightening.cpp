// Constraint tightening X ⊖ Z, U ⊖ K Z and the admissible set {x ∈ X : K x ∈ U} (METHOD §3).
#include "tubecert/invariance/tightening.h"

#include <stdexcept>
#include <string>

namespace tubecert {

Polytope tighten_state_constraints(const Polytope& X, const Polytope& Z) {
  if (X.dim() != Z.dim())
    throw std::invalid_argument("tighten_state_constraints: X is in R^" + std::to_string(X.dim()) +
                                ", Z in R^" + std::to_string(Z.dim()));
  if (Z.is_empty()) throw std::invalid_argument("tighten_state_constraints: Z is empty");
  return X.pontryagin_difference(Z).remove_redundancy();
}

Polytope tighten_input_constraints(const Polytope& U, const QMatrix& K, const Polytope& Z) {
  if (K.rows() != U.dim() || K.cols() != Z.dim())
    throw std::invalid_argument("tighten_input_constraints: K is " + std::to_string(K.rows()) + "x" +
                                std::to_string(K.cols()) + ", expected " + std::to_string(U.dim()) +
                                "x" + std::to_string(Z.dim()) + " (U in R^m, Z in R^n)");
  if (Z.is_empty()) throw std::invalid_argument("tighten_input_constraints: Z is empty");
  return U.pontryagin_difference(Z.linear_map(K)).remove_redundancy();
}

Polytope admissible_set(const Polytope& X, const QMatrix& K, const Polytope& U) {
  if (K.rows() != U.dim() || K.cols() != X.dim())
    throw std::invalid_argument("admissible_set: K is " + std::to_string(K.rows()) + "x" +
                                std::to_string(K.cols()) + ", expected " + std::to_string(U.dim()) +
                                "x" + std::to_string(X.dim()));
  // K x ∈ U  ⇔  (G K) x <= h  for U = {G u <= h}.
  return X.intersect_halfspaces(U.A() * K, U.b()).remove_redundancy();
}

}  // namespace tubecert
