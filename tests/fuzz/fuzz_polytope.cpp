// libFuzzer harness: the exact polytope layer (geometry/polytope.h) and Pre (invariance/pre.h).
//
// The bytes decode into small integer data in 2-D or 3-D: two sets P and Q, each given either
// by a few random half-spaces a x <= b (entries in [-8, 8]) cut by a box |x_j| <= r_j (so the
// set is bounded; it may be empty, a point, a segment, a flat polygon) or by a few random
// integer points; a small integer matrix M; a small system x+ = F x + G u with u ∈ [-w, w].
// Everything is exact, so every identity below must hold exactly; a violation aborts with a
// message naming it. No exception may escape either: every call gets valid arguments.
//
// Oracles (P, Q the sets, V(P) the vertex rows):
//   canonical forms   H -> V -> H and V -> H -> V give identical A(), b(), vertices();
//                     remove_redundancy() changes nothing; emptiness agrees with an exact LP
//   facets            every facet row has max-norm 1, is attained (h_P(a) = b) by at least
//                     affine_dim vertices and not by all; every vertex satisfies the input rows
//   volume            vol(2P) = 2ⁿ vol(P), vol(P + t) = vol(P), vol > 0 iff full-dimensional,
//                     vol(M P) = |det M| vol(P); in 2-D vol(P × [0, 1]) = area(P) (3-D engine)
//   projection        P × [0, 1] projected back is P (2-D); in 3-D the projection of the
//                     H-only and of the V-only description agree and hold every projected vertex
//   Minkowski sum     P ⊕ Q holds every v_i + w_j, each of its vertices is such a sum,
//                     h_{P⊕Q}(a) = h_P(a) + h_Q(a) on the facet normals of P, Q and P ⊕ Q
//   difference        (P ⊕ Q) ⊖ Q = P;  (P ⊖ Q) ⊕ Q ⊆ P;  v + w ∈ P for v ∈ V(P ⊖ Q), w ∈ V(Q)
//   hull, ∩           P, Q ⊆ hull(P, Q) whose vertices are vertices of P or Q;
//                     P ∩ Q ⊆ P, Q and equals intersect_halfspaces(Q.A(), Q.b())
//   containment       containment_margin(Q).holds = P.contains(Q) = (margin >= 0)
//   linear map        M P holds M v_i, its vertices are images of vertices; preimage back is
//                     P when M is invertible; a 1×n map gives [min aᵀv, max aᵀv]
//   Pre               elimination, vertices of the lifted set and (F invertible) F⁻¹(S ⊕ −G U)
//                     give the same set
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <exception>
#include <string>
#include <vector>

#include "fuzz_util.h"
#include "tubecert/geometry/lp.h"
#include "tubecert/geometry/polytope.h"
#include "tubecert/invariance/pre.h"

namespace {

using tubecert::Polytope;
using tubecert::QMatrix;
using tubecert::QVector;
using tubecert::Rational;
using tubecert_fuzz::ByteReader;
using tubecert_fuzz::same;

constexpr const char* kHarness = "fuzz_polytope";

std::string str(const QMatrix& M) {
  std::string s = "[";
  for (Eigen::Index i = 0; i < M.rows(); ++i) {
    s += i ? "; " : "";
    for (Eigen::Index j = 0; j < M.cols(); ++j) s += (j ? " " : "") + M(i, j).get_str();
  }
  return s + "]";
}

/// The decoded description of one set: H rows (before the box) or points, for messages and
/// for the checks against the input.
struct SetInput {
  bool from_points = false;
  QMatrix A;  // H rows including the box rows (from_points = false)
  QVector b;
  QMatrix V;  // the points (from_points = true)
  std::string describe() const {
    return from_points ? "conv" + str(V) : "{x : A x <= b}, [A b] = " + str((QMatrix(A.rows(), A.cols() + 1) << A, b).finished());
  }
};

SetInput read_set(ByteReader& in, int n) {
  SetInput s;
  s.from_points = in.flag();
  if (s.from_points) {
    const int k = in.in_range(1, 6);
    s.V.resize(k, n);
    for (int i = 0; i < k; ++i)
      for (int j = 0; j < n; ++j) s.V(i, j) = in.in_range(-8, 8);
    return s;
  }
  const int m = in.in_range(0, 4);
  s.A = QMatrix::Zero(m + 2 * n, n);
  s.b.resize(m + 2 * n);
  for (int i = 0; i < m; ++i) {
    for (int j = 0; j < n; ++j) s.A(i, j) = in.in_range(-8, 8);
    s.b(i) = in.in_range(-8, 8);
  }
  for (int j = 0; j < n; ++j) {  // the bounding box -r_lo <= x_j <= r_hi
    s.A(m + 2 * j, j) = 1;
    s.b(m + 2 * j) = in.in_range(0, 8);
    s.A(m + 2 * j + 1, j) = -1;
    s.b(m + 2 * j + 1) = in.in_range(0, 8);
  }
  return s;
}

Polytope build(const SetInput& s) {
  return s.from_points ? Polytope::from_vertices(s.V) : Polytope::from_halfspaces(s.A, s.b);
}

bool is_row_of(const QVector& x, const QMatrix& M) {
  for (Eigen::Index i = 0; i < M.rows(); ++i)
    if (same(M.row(i).transpose(), x)) return true;
  return false;
}

Rational power(const Rational& x, int k) {
  Rational r = 1;
  for (int i = 0; i < k; ++i) r *= x;
  return r;
}

Rational det(const QMatrix& M) {  // 2×2 or 3×3, exactly
  if (M.rows() == 2) return M(0, 0) * M(1, 1) - M(0, 1) * M(1, 0);
  return M(0, 0) * (M(1, 1) * M(2, 2) - M(1, 2) * M(2, 1)) - M(0, 1) * (M(1, 0) * M(2, 2) - M(1, 2) * M(2, 0)) +
         M(0, 2) * (M(1, 0) * M(2, 1) - M(1, 1) * M(2, 0));
}

// ---- one set on its own ------------------------------------------------------------------
void check_single(const SetInput& in, const Polytope& P, const std::string& name) {
  const std::string ctx = name + " = " + in.describe();
  const int n = static_cast<int>(P.dim());
  const QMatrix& V = P.vertices();

  // Emptiness against an exact LP (or the point list).
  const bool nonempty = in.from_points ? true : tubecert::lp_feasible(in.A, in.b);
  FUZZ_REQUIRE(P.is_empty() == !nonempty, ctx + ": is_empty() disagrees with the exact LP");
  FUZZ_REQUIRE(V.rows() == 0 || !P.is_empty(), ctx + ": an empty set with vertices");

  // The canonical forms survive both round trips.
  const Polytope PV = Polytope::from_vertices(V);
  FUZZ_REQUIRE(same(PV.vertices(), V), ctx + ": H->V->(conv)->V changed the vertices");
  FUZZ_REQUIRE(same(PV.A(), P.A()) && same(PV.b(), P.b()), ctx + ": H of conv(vertices) differs from H of the set");
  const Polytope PH = Polytope::from_halfspaces(P.A(), P.b());
  FUZZ_REQUIRE(same(PH.vertices(), V), ctx + ": V of the canonical H-representation differs from V");
  FUZZ_REQUIRE(same(PH.A(), P.A()) && same(PH.b(), P.b()),
               ctx + ": the canonical H-representation is not a fixed point");
  const Polytope PR = P.remove_redundancy();
  FUZZ_REQUIRE(same(PR.A(), P.A()) && same(PR.vertices(), V),
               ctx + ": remove_redundancy() changed the canonical forms");
  FUZZ_REQUIRE(PV == P && PH == P, ctx + ": operator== says a round trip changed the set");

  if (P.is_empty()) {
    FUZZ_REQUIRE(P.affine_dim() == -1 && P.volume() == 0, ctx + ": empty set with affine_dim != -1 or volume != 0");
    return;
  }

  // Every vertex satisfies the input (and P's own rows); the input points are in P.
  if (!in.from_points) {
    const QMatrix AV = in.A * V.transpose();
    for (Eigen::Index i = 0; i < AV.rows(); ++i)
      for (Eigen::Index k = 0; k < AV.cols(); ++k)
        FUZZ_REQUIRE(AV(i, k) <= in.b(i),
                     ctx + ": vertex " + std::to_string(k) + " violates input row " + std::to_string(i));
    for (Eigen::Index i = 0; i < in.A.rows(); ++i)
      FUZZ_REQUIRE(P.support(in.A.row(i).transpose()) <= in.b(i), ctx + ": h_P exceeds an input row's bound");
  } else {
    for (Eigen::Index i = 0; i < in.V.rows(); ++i)
      FUZZ_REQUIRE(P.contains(QVector(in.V.row(i).transpose())), ctx + ": an input point is not in conv(points)");
    for (Eigen::Index k = 0; k < V.rows(); ++k)
      FUZZ_REQUIRE(is_row_of(V.row(k).transpose(), in.V), ctx + ": a vertex that is not one of the input points");
  }

  // The facets: max-norm 1, tight, supported by >= affine_dim vertices but not by all.
  const int d = P.affine_dim();
  const Eigen::Index eq = 2 * P.num_equalities();
  FUZZ_REQUIRE(P.num_equalities() == n - d, ctx + ": num_equalities() != n - affine_dim()");
  FUZZ_REQUIRE(P.A().rows() == eq + P.num_facets(), ctx + ": A() rows != equality rows + facets");
  for (Eigen::Index r = 0; r < P.A().rows(); ++r) {
    const QVector a = P.A().row(r).transpose();
    FUZZ_REQUIRE(P.support(a) == P.b()(r), ctx + ": canonical row " + std::to_string(r) + " is not tight");
    if (r < eq) {
      // The affine hull: pairs (e, f), (−e, −f) with e a row of a reduced row echelon form.
      if (r % 2 == 1)
        FUZZ_REQUIRE(same(a, QVector(-P.A().row(r - 1).transpose())) && P.b()(r) == -P.b()(r - 1),
                     ctx + ": equality rows " + std::to_string(r - 1) + ", " + std::to_string(r) + " are not a ± pair");
      continue;
    }
    Rational maxabs = 0;  // facet rows (not the equality pairs) are scaled to max-norm 1
    for (Eigen::Index j = 0; j < n; ++j) maxabs = std::max(maxabs, Rational(abs(a(j))));
    FUZZ_REQUIRE(maxabs == 1, ctx + ": facet row " + std::to_string(r) + " does not have max-norm 1");
    int on = 0;
    for (Eigen::Index k = 0; k < V.rows(); ++k) on += (V.row(k).dot(a) == P.b()(r)) ? 1 : 0;
    FUZZ_REQUIRE(on >= d && on < V.rows(), ctx + ": row " + std::to_string(r) + " is not a facet (" +
                                               std::to_string(on) + " of " + std::to_string(V.rows()) +
                                               " vertices on it)");
  }
  FUZZ_REQUIRE(V.rows() >= d + 1, ctx + ": fewer than affine_dim + 1 vertices");

  // Volume identities.
  const Rational vol = P.volume();
  FUZZ_REQUIRE((vol > 0) == P.is_full_dimensional(), ctx + ": volume > 0 does not match full dimension");
  FUZZ_REQUIRE(P.scale(2).volume() == power(2, n) * vol, ctx + ": vol(2P) != 2^n vol(P)");
  QVector t(n);
  for (int j = 0; j < n; ++j) {
    t(j) = Rational(2 * j + 1, 3);
    t(j).canonicalize();  // 3/3 must read 1 (rational.h's trap)
  }
  FUZZ_REQUIRE(P.translate(t).volume() == vol, ctx + ": translation changed the volume");
  FUZZ_REQUIRE(P.scale(-1).scale(-1) == P, ctx + ": -(-P) != P");

  // Bounding box and the interior point.
  const auto [lo, hi] = P.bounding_box();
  for (int j = 0; j < n; ++j) {
    QVector e = QVector::Zero(n);
    e(j) = 1;
    FUZZ_REQUIRE(P.support(e) == hi(j) && -P.support(QVector(-e)) == lo(j), ctx + ": bounding_box() is not tight");
  }
  FUZZ_REQUIRE(P.contains(P.interior_point()), ctx + ": interior_point() is not in P");

  if (n == 2) {
    // P × [0, 1] in 3-D: the general engine must agree with the planar one.
    QMatrix A3 = QMatrix::Zero(P.A().rows() + 2, 3);
    QVector b3(P.A().rows() + 2);
    A3.topLeftCorner(P.A().rows(), 2) = P.A();
    b3.head(P.A().rows()) = P.b();
    A3(P.A().rows(), 2) = 1;
    b3(P.A().rows()) = 1;
    A3(P.A().rows() + 1, 2) = -1;
    b3(P.A().rows() + 1) = 0;
    const Polytope prism = Polytope::from_halfspaces(A3, b3);
    FUZZ_REQUIRE(prism.volume() == vol, ctx + ": vol(P × [0, 1]) in 3-D != area(P) in 2-D");
    FUZZ_REQUIRE(prism.num_vertices() == 2 * V.rows(), ctx + ": P × [0, 1] does not have twice P's vertices");
    FUZZ_REQUIRE(prism.project({0, 1}) == P, ctx + ": projecting P × [0, 1] does not give P back");
  } else {
    // Projection onto (x0, x1) and onto (x2, x0): from H alone (elimination) and from V alone.
    for (const std::vector<int>& coords : {std::vector<int>{0, 1}, std::vector<int>{2, 0}}) {
      const Polytope from_h = Polytope::from_halfspaces(P.A(), P.b()).project(coords);
      const Polytope from_v = Polytope::from_vertices(V).project(coords);
      FUZZ_REQUIRE(from_h == from_v, ctx + ": the projection from H and from V differ");
      QMatrix Vp(V.rows(), 2);
      Vp.col(0) = V.col(coords[0]);
      Vp.col(1) = V.col(coords[1]);
      for (Eigen::Index k = 0; k < Vp.rows(); ++k)
        FUZZ_REQUIRE(from_h.contains(QVector(Vp.row(k).transpose())),
                     ctx + ": a projected vertex is not in the projection");
      for (Eigen::Index k = 0; k < from_h.vertices().rows(); ++k)
        FUZZ_REQUIRE(is_row_of(from_h.vertices().row(k).transpose(), Vp),
                     ctx + ": a vertex of the projection is not a projected vertex");
    }
  }
}

// ---- two sets ------------------------------------------------------------------------------
void check_pair(const Polytope& P, const Polytope& Q, const std::string& ctx) {
  const Polytope S = P.minkowski_sum(Q);
  if (P.is_empty() || Q.is_empty()) {
    FUZZ_REQUIRE(S.is_empty(), ctx + ": P ⊕ Q is not empty with an empty operand");
  } else {
    const QMatrix& VP = P.vertices();
    const QMatrix& VQ = Q.vertices();
    QMatrix sums(VP.rows() * VQ.rows(), P.dim());
    for (Eigen::Index i = 0; i < VP.rows(); ++i)
      for (Eigen::Index j = 0; j < VQ.rows(); ++j) sums.row(i * VQ.rows() + j) = VP.row(i) + VQ.row(j);
    for (Eigen::Index k = 0; k < sums.rows(); ++k)
      FUZZ_REQUIRE(S.contains(QVector(sums.row(k).transpose())), ctx + ": a vertex sum is not in P ⊕ Q");
    for (Eigen::Index k = 0; k < S.vertices().rows(); ++k)
      FUZZ_REQUIRE(is_row_of(S.vertices().row(k).transpose(), sums), ctx + ": a vertex of P ⊕ Q is not a vertex sum");
    for (const QMatrix* rows : {&P.A(), &Q.A(), &S.A()})
      for (Eigen::Index r = 0; r < rows->rows(); ++r) {
        const QVector a = rows->row(r).transpose();
        FUZZ_REQUIRE(S.support(a) == P.support(a) + Q.support(a), ctx + ": h_{P⊕Q} != h_P + h_Q");
      }
    FUZZ_REQUIRE(S.affine_dim() >= std::max(P.affine_dim(), Q.affine_dim()), ctx + ": dim(P ⊕ Q) < max(dim P, dim Q)");
  }

  if (!Q.is_empty()) {
    const Polytope back = S.pontryagin_difference(Q);
    FUZZ_REQUIRE(back == P, ctx + ": (P ⊕ Q) ⊖ Q != P");
    const Polytope D = P.pontryagin_difference(Q);
    if (!D.is_empty()) {
      FUZZ_REQUIRE(P.contains(D.minkowski_sum(Q)), ctx + ": (P ⊖ Q) ⊕ Q is not inside P");
      for (Eigen::Index i = 0; i < D.vertices().rows(); ++i)
        for (Eigen::Index j = 0; j < Q.vertices().rows(); ++j)
          FUZZ_REQUIRE(P.contains(QVector((D.vertices().row(i) + Q.vertices().row(j)).transpose())),
                       ctx + ": v + w is not in P for a vertex v of P ⊖ Q and w of Q");
    }
  }

  const Polytope Hl = P.hull(Q);
  FUZZ_REQUIRE(Hl.contains(P) && Hl.contains(Q), ctx + ": hull(P, Q) does not contain P and Q");
  for (Eigen::Index k = 0; k < Hl.vertices().rows(); ++k) {
    const QVector v = Hl.vertices().row(k).transpose();
    FUZZ_REQUIRE(is_row_of(v, P.vertices()) || is_row_of(v, Q.vertices()),
                 ctx + ": a hull vertex is not a vertex of P or Q");
  }

  const Polytope I = P.intersect(Q);
  FUZZ_REQUIRE(P.contains(I) && Q.contains(I), ctx + ": P ∩ Q is not inside both");
  FUZZ_REQUIRE(I == P.intersect_halfspaces(Q.A(), Q.b()), ctx + ": intersect() != intersect_halfspaces()");
  for (Eigen::Index k = 0; k < I.vertices().rows(); ++k) {
    const QVector v = I.vertices().row(k).transpose();
    FUZZ_REQUIRE(P.contains(v) && Q.contains(v), ctx + ": a vertex of P ∩ Q is outside P or Q");
  }

  const tubecert::ContainmentMargin cm = P.containment_margin(Q);
  const bool inside = P.contains(Q);
  FUZZ_REQUIRE(cm.holds == inside, ctx + ": containment_margin().holds != contains()");
  if (!Q.is_empty()) {
    FUZZ_REQUIRE(cm.holds == (cm.margin >= 0), ctx + ": holds does not match the sign of the margin");
    FUZZ_REQUIRE(cm.row >= 0 && cm.row < P.A().rows() && cm.witness.size() == P.dim(),
                 ctx + ": margin row/witness malformed");
    FUZZ_REQUIRE(P.b()(cm.row) - P.A().row(cm.row).dot(cm.witness) == cm.margin,
                 ctx + ": the margin is not attained at its row and witness");
  }
}

// ---- linear maps -------------------------------------------------------------------------
void check_linear_map(const Polytope& P, const QMatrix& M, const std::string& ctx0) {
  const std::string ctx = ctx0 + ", M = " + str(M);
  const Polytope MP = P.linear_map(M);
  if (P.is_empty()) {
    FUZZ_REQUIRE(MP.is_empty(), ctx + ": M·∅ is not empty");
    return;
  }
  const QMatrix images = P.vertices() * M.transpose();
  for (Eigen::Index k = 0; k < images.rows(); ++k)
    FUZZ_REQUIRE(MP.contains(QVector(images.row(k).transpose())), ctx + ": M v is not in M P");
  for (Eigen::Index k = 0; k < MP.vertices().rows(); ++k)
    FUZZ_REQUIRE(is_row_of(MP.vertices().row(k).transpose(), images),
                 ctx + ": a vertex of M P is not an image of a vertex");
  const Rational dm = det(M);
  FUZZ_REQUIRE(MP.volume() == abs(dm) * P.volume(), ctx + ": vol(M P) != |det M| vol(P)");
  if (dm != 0) FUZZ_REQUIRE(MP.preimage(M) == P, ctx + ": preimage(M) of M P is not P (M invertible)");

  // A 1×n map: the interval [min aᵀv, max aᵀv].
  const QMatrix a = M.topRows(1);
  const Polytope seg = P.linear_map(a);
  const QVector av = P.vertices() * a.transpose();
  FUZZ_REQUIRE(same(seg.bounding_box().first, QVector::Constant(1, av.minCoeff())) &&
                   same(seg.bounding_box().second, QVector::Constant(1, av.maxCoeff())),
               ctx + ": the 1-D image is not [min aᵀv, max aᵀv]");
}

// ---- Pre --------------------------------------------------------------------------------------
void check_pre(const Polytope& S, const QMatrix& F, const QMatrix& G, int w, const Polytope& within,
               const std::string& ctx0) {
  const std::string ctx = ctx0 + ", F = " + str(F) + ", G = " + str(G) + ", U = [-" + std::to_string(w) + ", " +
                          std::to_string(w) + "], within = " + str(within.vertices());
  const Polytope U = Polytope::box(QVector::Constant(1, -w), QVector::Constant(1, w));
  const Polytope by_elim = tubecert::pre_set(S, F, G, U, within);
  const Polytope by_vert = tubecert::pre_set_by_vertices(S, F, G, U, within);
  FUZZ_REQUIRE(by_elim == by_vert, ctx + ": Pre by elimination != Pre by the vertices of the lifted set");
  if (det(F) != 0) {
    const Polytope by_inv = tubecert::pre_set_by_inverse(S, F, G, U).intersect(within);
    FUZZ_REQUIRE(by_elim == by_inv, ctx + ": Pre by elimination != F⁻¹(S ⊕ −G U) ∩ within");
  }
  // Membership by definition: x ∈ Pre(S) iff F x + G u ∈ S for some u ∈ U, iff
  // F x ∈ S ⊕ (−G U). Every vertex of the computed set must pass that test.
  const Polytope shifted = S.minkowski_sum(U.linear_map(-G));
  for (Eigen::Index k = 0; k < by_elim.vertices().rows(); ++k) {
    const QVector x = by_elim.vertices().row(k).transpose();
    FUZZ_REQUIRE(within.contains(x), ctx + ": a vertex of Pre(S) ∩ within is outside within");
    FUZZ_REQUIRE(shifted.contains(QVector(F * x)), ctx + ": a vertex x of Pre(S) has F x outside S ⊕ (−G U)");
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  ByteReader in(data, size);
  const int n = in.flag() ? 3 : 2;
  const SetInput pin = read_set(in, n);
  const SetInput qin = read_set(in, n);
  QMatrix M(n, n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) M(i, j) = in.in_range(-3, 3);
  QMatrix F(n, n), G(n, 1);
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) F(i, j) = in.in_range(-2, 2);
    G(i, 0) = in.in_range(-2, 2);
  }
  const int w = in.in_range(0, 3);
  const int r = in.in_range(1, 6);

  const std::string ctx = "P = " + pin.describe() + ", Q = " + qin.describe();
  try {
    const Polytope P = build(pin);
    const Polytope Q = build(qin);
    check_single(pin, P, "P");
    check_single(qin, Q, "Q");
    check_pair(P, Q, ctx);
    check_linear_map(P, M, ctx);
    if (!P.is_empty()) {
      const Polytope within = Polytope::box(QVector::Constant(n, -r), QVector::Constant(n, r));
      check_pre(P, F, G, w, within, ctx);
    }
  } catch (const std::exception& e) {
    FUZZ_REQUIRE(false, ctx + ": unexpected exception: " + e.what());
  }
  return 0;
}
