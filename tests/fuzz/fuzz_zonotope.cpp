// libFuzzer harness: zonotopes (geometry/zonotope.h) and their two exact membership tests, the
// rows (geometry/zonotope_rows.h) and the LP (geometry/zonotope_lp.h), against the Polytope engine.
//
// The bytes decode into a zonotope Z in 2-D or 3-D (centre and 1–6 generators, entries p/d with
// p in [−6, 6], d in [1, 4]; zero, repeated and parallel generators and rank-deficient sets all
// occur), optionally a polytope P (the hull of 1–6 small integer points), and probe points: a
// few decoded ones, each vertex of the set, and each vertex moved 2^−70 of its offset from an
// interior point outwards and inwards (closer than any double resolves).
//
// Oracles (K = Z, or P ⊕ Z; K_ref its exact H-form by Zonotope::to_polytope and minkowski_sum):
//   support, volume   h_Z(a) = h_{K_ref}(a) on K_ref's facet normals and the probe directions;
//                     vol Z = vol of Z.to_polytope()
//   rows              ZonotopeSumRows(Z) / (P, Z) is refused with std::invalid_argument exactly
//                     when Z is flat (rank G < n); otherwise for every probe point y:
//                     the verdict (filter first, and with the exact margin) equals y ∈ K_ref, and
//                     inside K the exact margin is K_ref's ℓ1 distance to the boundary,
//                     min_i (b_i − a_iᵀy)/‖a_i‖∞; outside it is negative
//   LP                ZonotopeSumLp is refused exactly when Z is flat; otherwise its verdict
//                     equals y ∈ K_ref and on_boundary(y) equals "inside with ℓ1 margin 0"
//   sum volume        with P: sum_volume(P, Z) is exact and equals vol K_ref; its interval path
//                     and its reduction (a budget too small for all generators) enclose it
#include <cstddef>
#include <cstdint>
#include <exception>
#include <optional>
#include <string>
#include <vector>

#include "../test_polytope_util.h"
#include "fuzz_util.h"
#include "tubecert/exact/linear_algebra.h"
#include "tubecert/geometry/sum_volume.h"
#include "tubecert/geometry/zonotope.h"
#include "tubecert/geometry/zonotope_lp.h"
#include "tubecert/geometry/zonotope_rows.h"

using namespace tubecert;
using tubecert_fuzz::ByteReader;

namespace {

constexpr const char* kHarness = "fuzz_zonotope";

Rational small(ByteReader& in) {
  Rational r(in.in_range(-6, 6), in.in_range(1, 4));
  r.canonicalize();
  return r;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  ByteReader in(data, size);
  const int n = in.flag() ? 3 : 2;
  const int m = in.in_range(1, 6);
  QVector c(n);
  QMatrix G(n, m);
  for (int i = 0; i < n; ++i) c(i) = small(in);
  for (int j = 0; j < m; ++j) {
    const int kind = in.in_range(0, 5);  // 0: zero, 1: a multiple of the previous, else random
    for (int i = 0; i < n; ++i) G(i, j) = small(in);
    if (kind == 0) G.col(j).setZero();
    if (kind == 1 && j > 0) G.col(j) = Rational(in.in_range(-3, 3)) * G.col(j - 1);
  }
  const bool with_P = in.flag();
  const int np = in.in_range(1, 6);
  QMatrix Vp(np, n);
  for (int j = 0; j < np; ++j)
    for (int i = 0; i < n; ++i) Vp(j, i) = in.in_range(-4, 4);
  std::vector<QVector> probes;
  const int nprobe = in.in_range(0, 4);
  for (int k = 0; k < nprobe; ++k) {
    QVector y(n);
    for (int i = 0; i < n; ++i) y(i) = small(in) * 2;
    probes.push_back(y);
  }

  const std::string ctx = "n = " + std::to_string(n) + ", m = " + std::to_string(m) + (with_P ? ", with P" : "");
  try {
    const Zonotope Z(c, G);
    const Polytope Zref = Z.to_polytope();
    FUZZ_REQUIRE(Z.volume() == Zref.volume(), ctx + ": vol Z differs from the volume of its H-form");
    for (Eigen::Index i = 0; i < Zref.num_facets(); ++i) {
      const QVector a = Zref.A().row(i).transpose();
      FUZZ_REQUIRE(Z.support(a) == Zref.support(a), ctx + ": h_Z differs from its H-form's support");
    }
    const Polytope P = Polytope::from_vertices(Vp);
    const Polytope K = with_P ? P.minkowski_sum(Zref) : Zref;
    if (with_P) {
      const Rational v = K.volume();
      const SumVolume exact = sum_volume(P, Z);
      FUZZ_REQUIRE(exact.exact && *exact.exact == v, ctx + ": sum_volume differs from the volume of P ⊕ Z's H-form");
      SumVolumeOptions o;
      o.max_exact_work = 0;
      const SumVolume iv = sum_volume(P, Z, o);
      FUZZ_REQUIRE(Rational(iv.lo) <= v && v <= Rational(iv.hi), ctx + ": sum_volume's interval misses vol(P ⊕ Z)");
      o.max_work = 6;
      const SumVolume red = sum_volume(P, Z, o);
      FUZZ_REQUIRE(Rational(red.lo) <= v && v <= Rational(red.hi), ctx + ": sum_volume's reduction misses vol(P ⊕ Z)");
    }
    const bool flat = exact::rank(G) < n;
    std::optional<geometry_detail::ZonotopeSumRows> rows;
    try {
      rows.emplace(with_P ? geometry_detail::ZonotopeSumRows(P, Z) : geometry_detail::ZonotopeSumRows(Z));
      FUZZ_REQUIRE(!flat, ctx + ": rows built for a flat zonotope");
    } catch (const std::invalid_argument&) {
      FUZZ_REQUIRE(flat, ctx + ": rows refused for a full-dimensional zonotope");
    }
    std::optional<geometry_detail::ZonotopeSumLp> lp;
    try {
      lp.emplace(with_P ? geometry_detail::ZonotopeSumLp(P, Z) : geometry_detail::ZonotopeSumLp(Z));
      FUZZ_REQUIRE(!flat, ctx + ": an LP test built for a flat zonotope");
    } catch (const std::invalid_argument&) {
      FUZZ_REQUIRE(flat, ctx + ": the LP test refused a full-dimensional zonotope");
    }
    if (!rows) return 0;
    const QVector inner = K.interior_point();
    const Rational tiny = Rational(1) / Rational(mpz_class(1) << 70);
    for (Eigen::Index j = 0; j < K.num_vertices(); ++j) {
      const QVector v = K.vertices().row(j).transpose();
      probes.push_back(v);
      probes.push_back(QVector(v + tiny * (v - inner)));
      probes.push_back(QVector(v - tiny * (v - inner)));
    }
    for (const QVector& y : probes) {
      const bool in_K = K.contains(y);
      FUZZ_REQUIRE(rows->decide(y, false).holds == in_K, ctx + ": the filtered verdict differs from the H-form's");
      const geometry_detail::ZonotopeSumRows::Decision d = rows->decide(y, true);
      FUZZ_REQUIRE(d.holds == in_K && d.exact_margin.has_value(),
                   ctx + ": the exact verdict differs from the H-form's");
      if (in_K)
        FUZZ_REQUIRE(*d.exact_margin == tubecert::test::l1_margin(K, y),
                     ctx + ": the exact margin is not the l1 distance");
      else
        FUZZ_REQUIRE(*d.exact_margin < 0, ctx + ": an outside point has a margin >= 0");
      FUZZ_REQUIRE(lp->decide(y, false).holds == in_K, ctx + ": the LP verdict differs from the H-form's");
      FUZZ_REQUIRE(lp->on_boundary(y) == (in_K && *d.exact_margin == 0), ctx + ": the LP's boundary verdict is wrong");
    }
  } catch (const std::exception& e) {
    FUZZ_REQUIRE(false, ctx + ": unexpected exception: " + e.what());
  }
  return 0;
}
