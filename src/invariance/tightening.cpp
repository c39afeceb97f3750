// Constraint tightening X ⊖ Z, U ⊖ K Z and the admissible set {x ∈ X : K x ∈ U} (docs/method.md §3).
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

namespace {

// P ⊖ Z row by row on P's canonical rows: a_iᵀx <= b_i − h_Z(a_i).
Polytope minus_zonotope(const Polytope& P, const Zonotope& Z) {
  if (P.is_empty()) return P;
  QVector b = P.b();
  for (Eigen::Index i = 0; i < b.size(); ++i) b(i) -= Z.support(QVector(P.A().row(i).transpose()));
  return Polytope::from_halfspaces(P.A(), b).remove_redundancy();
}

}  // namespace

Polytope tighten_state_constraints(const Polytope& X, const Zonotope& Z) {
  if (X.dim() != Z.dim())
    throw std::invalid_argument("tighten_state_constraints: X is in R^" + std::to_string(X.dim()) +
                                ", Z in R^" + std::to_string(Z.dim()));
  return minus_zonotope(X, Z);
}

Polytope tighten_input_constraints(const Polytope& U, const QMatrix& K, const Zonotope& Z) {
  if (K.rows() != U.dim() || K.cols() != Z.dim())
    throw std::invalid_argument("tighten_input_constraints: K is " + std::to_string(K.rows()) + "x" +
                                std::to_string(K.cols()) + ", expected " + std::to_string(U.dim()) +
                                "x" + std::to_string(Z.dim()) + " (U in R^m, Z in R^n)");
  // U ⊖ K Z row by row, with h_{KZ}(a) = h_Z(Kᵀa) exactly: the same offsets as forming K Z
  // (whose generators, products of big rationals, cost more than the supports themselves).
  if (U.is_empty()) return U;
  QVector b = U.b();
  for (Eigen::Index i = 0; i < b.size(); ++i) b(i) -= Z.support(QVector(K.transpose() * U.A().row(i).transpose()));
  return Polytope::from_halfspaces(U.A(), b).remove_redundancy();
}

Polytope round_offsets_inward(const Polytope& P, int bits) {
  if (bits < 1 || bits > 1000) throw std::invalid_argument("round_offsets_inward: bits must be in [1, 1000], got " + std::to_string(bits));
  if (P.is_empty()) return P;
  mpz_class scale = 1;
  scale <<= bits;
  QVector b = P.b();
  for (Eigen::Index i = 0; i < b.size(); ++i) {
    mpz_class q;
    const Rational scaled = b(i) * Rational(scale);
    mpz_fdiv_q(q.get_mpz_t(), scaled.get_num_mpz_t(), scaled.get_den_mpz_t());  // floor
    b(i) = Rational(q, scale);
    b(i).canonicalize();
  }
  return Polytope::from_halfspaces(P.A(), b).remove_redundancy();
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
