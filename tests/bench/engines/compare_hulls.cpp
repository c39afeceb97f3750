// Exact hull engines compared (issue 11, item 8; the table is in docs/geometry.md, "Exact hull
// engines compared"). Not a test and not built by CI: tests/bench/engines/CMakeLists.txt
// builds it only when lrslib, Normaliz, PPL and CGAL are all installed:
//
//   apt-get install -y liblrs-dev libnormaliz-dev libppl-dev libcgal-dev libcdd-dev
//   cmake -S . -B build-engines -G Ninja -DCMAKE_BUILD_TYPE=Release
//   ninja -C build-engines -j1 compare_hulls
//   build-engines/tests/bench/engines/compare_hulls [--cap S] [--reps N] [--only SUBSTR]... [--list] [--split]
// (--only: the cases whose name contains SUBSTR; --split: also time tubecert's certificate alone;
// --engine: only the engines of that name, e.g. --engine lrslib --engine "CGAL Triangulation")
//
// The inputs are the recorded hard cases of the set engine, computed with tubecert itself:
//   * V→H of the candidate points of the Minkowski sums that build an mRPI set Z: the step
//     F_k = F_{k−1} ⊕ A_K^{k−1} W, whose candidates are all sums of a vertex of F_{k−1} and a
//     vertex of the box A_K^{k−1} W (what Polytope::minkowski_sum hands to the hull), for the
//     4-state chain examples/double_integrator4.yaml (4-D) and examples/three_state.yaml (3-D),
//     A_K = A_m + b K and W of the design's RMPC model;
//   * V→H of a 4-D K_H-like sum: the vertices of the Pre set K̄_4 of examples/two_mass_drive.yaml
//     plus those of W or F_2;
//   * H→V (vertex enumeration) of the 4-D Pre sets K̄_j of the two-mass drive.
// Every engine gets the same exact input: the points as rationals (homogeneous integer rows
// [X, W], W > 0, for the engines that take integers), the inequalities as primitive integer
// rows. Each engine runs in a forked child, single-threaded, killed when one repetition runs
// over `cap` seconds of wall time, under an 8 GiB address-space limit; the best wall time of `reps` repetitions is reported (one
// repetition only when the first took longer than 20 s). The output of every engine is
// normalised (facets a·x <= c as primitive integer rows, vertices as primitive [X, W]) and
// compared, as a sorted set, with the output of tubecert's own engine; each row in the
// symmetric difference is then checked against the input (is it a facet / a vertex?), so a
// disagreement says which side is wrong.
#include <fmt/core.h>
#include <gmpxx.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <map>
#include <optional>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

// --- tubecert ---------------------------------------------------------------------------------
#include "geometry/cdd_backend.h"
#include "geometry/hull_nd.h"
#include "geometry/polytope_nd.h"
#include "tubecert/design/design.h"
#include "tubecert/geometry/polytope.h"
#include "tubecert/invariance/mrpi.h"
#include "tubecert/invariance/set_bundle.h"
#include "tubecert/io/problem_file.h"

// --- Normaliz ---------------------------------------------------------------------------------
#include <libnormaliz/libnormaliz.h>
#include <libnormaliz/cone.h>

// --- PPL --------------------------------------------------------------------------------------
#include <ppl.hh>

// --- CGAL -------------------------------------------------------------------------------------
#include <CGAL/Convex_hull_d.h>
#include <CGAL/Epeck_d.h>
#include <CGAL/Exact_predicates_exact_constructions_kernel.h>
#include <CGAL/Homogeneous_d.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/Triangulation.h>
#include <CGAL/convex_hull_3.h>

using namespace tubecert;
namespace gd = tubecert::geometry_detail;

namespace {

using IntRow = std::vector<mpz_class>;
using Rows = std::vector<IntRow>;

// ------------------------------------------------------------------------------------------
// Exact helpers on integer rows.

/// Divides by the gcd of all entries (the zero row stays zero).
void make_primitive(IntRow& r) {
  mpz_class g = 0;
  for (const mpz_class& x : r) mpz_gcd(g.get_mpz_t(), g.get_mpz_t(), x.get_mpz_t());
  if (g > 1)
    for (mpz_class& x : r) mpz_divexact(x.get_mpz_t(), x.get_mpz_t(), g.get_mpz_t());
}

/// A rational point as a primitive homogeneous row [X_1, …, X_d, W], W > 0.
IntRow homogeneous(const QMatrix& V, Eigen::Index i) {
  const Eigen::Index d = V.cols();
  mpz_class L = 1;
  for (Eigen::Index j = 0; j < d; ++j) mpz_lcm(L.get_mpz_t(), L.get_mpz_t(), V(i, j).get_den_mpz_t());
  IntRow r(static_cast<std::size_t>(d + 1));
  for (Eigen::Index j = 0; j < d; ++j) r[static_cast<std::size_t>(j)] = V(i, j).get_num() * (L / V(i, j).get_den());
  r[static_cast<std::size_t>(d)] = L;
  make_primitive(r);
  return r;
}

/// Integer row [a, c] of a·x <= c from rationals (scaled by the lcm of the denominators, made
/// primitive).
IntRow integer_inequality(const QMatrix& A, const QVector& b, Eigen::Index i) {
  const Eigen::Index d = A.cols();
  mpz_class L = b(i).get_den();
  for (Eigen::Index j = 0; j < d; ++j) mpz_lcm(L.get_mpz_t(), L.get_mpz_t(), A(i, j).get_den_mpz_t());
  IntRow r(static_cast<std::size_t>(d + 1));
  for (Eigen::Index j = 0; j < d; ++j) r[static_cast<std::size_t>(j)] = A(i, j).get_num() * (L / A(i, j).get_den());
  r[static_cast<std::size_t>(d)] = b(i).get_num() * (L / b(i).get_den());
  make_primitive(r);
  return r;
}

mpz_class dot(const IntRow& a, const IntRow& b) {
  mpz_class s = 0;
  for (std::size_t j = 0; j < a.size(); ++j) s += a[j] * b[j];
  return s;
}

/// h·[x, 1] >= 0 on the polytope (h of length d+1) → the facet row [a, c] of a·x <= c,
/// a = −h_x, c = h_{d}, primitive. `interior` (homogeneous) must satisfy it strictly; `bad`
/// counts the rows for which it does not (an engine output on the wrong side).
IntRow facet_from_geq(IntRow h, const IntRow& interior, long* bad) {
  if (sgn(dot(h, interior)) <= 0 && bad) ++*bad;
  const std::size_t d = h.size() - 1;
  for (std::size_t j = 0; j < d; ++j) h[j] = -h[j];
  make_primitive(h);
  return h;
}

/// A hyperplane h (h·[X, W] = 0 on the facet) of unknown orientation, oriented by the interior
/// point, as the facet row [a, c].
IntRow facet_oriented(IntRow h, const IntRow& interior) {
  if (sgn(dot(h, interior)) < 0)
    for (mpz_class& x : h) x = -x;
  return facet_from_geq(std::move(h), interior, nullptr);
}

/// Determinant of a small integer matrix by fraction-free elimination.
mpz_class int_det(std::vector<IntRow> M) {
  const std::size_t n = M.size();
  mpz_class prev = 1;
  int sign = 1;
  for (std::size_t k = 0; k < n; ++k) {
    std::size_t p = k;
    while (p < n && M[p][k] == 0) ++p;
    if (p == n) return 0;
    if (p != k) {
      std::swap(M[p], M[k]);
      sign = -sign;
    }
    for (std::size_t i = k + 1; i < n; ++i) {
      for (std::size_t j = k + 1; j < n; ++j) {
        M[i][j] = M[i][j] * M[k][k] - M[i][k] * M[k][j];
        mpz_divexact(M[i][j].get_mpz_t(), M[i][j].get_mpz_t(), prev.get_mpz_t());
      }
      M[i][k] = 0;
    }
    prev = M[k][k];
  }
  return sign * M[n - 1][n - 1];
}

/// The hyperplane through d homogeneous points in Rᵈ (rows of length d+1): the generalised
/// cross product (signed maximal minors).
IntRow hyperplane_through(const std::vector<IntRow>& P) {
  const std::size_t d = P.size();
  IntRow h(d + 1);
  for (std::size_t k = 0; k <= d; ++k) {
    std::vector<IntRow> M(d, IntRow(d));
    for (std::size_t i = 0; i < d; ++i)
      for (std::size_t j = 0, c = 0; j <= d; ++j)
        if (j != k) M[i][c++] = P[i][j];
    h[k] = ((k % 2) ? -1 : 1) * int_det(std::move(M));
  }
  return h;
}

std::size_t bits(const mpz_class& x) { return x == 0 ? 0 : mpz_sizeinbase(x.get_mpz_t(), 2); }

// ------------------------------------------------------------------------------------------
// Cases.

struct Case {
  std::string name;
  std::string family;
  bool v_to_h = true;
  int dim = 0;
  QMatrix V;           // V→H: the points (distinct)
  Rows hom;            // V→H: the same as primitive homogeneous rows
  QMatrix A;           // H→V: A x <= b
  QVector b;
  Rows ineq;           // H→V: primitive rows [a, c]
  IntRow interior;     // a strictly interior point, homogeneous
  std::string note;    // how the input was made
};

QMatrix unique_rows(const QMatrix& V) { return gd::sorted_unique_rows(V); }

void finish_v_case(Case& c) {
  c.v_to_h = true;
  c.dim = static_cast<int>(c.V.cols());
  c.hom.clear();
  for (Eigen::Index i = 0; i < c.V.rows(); ++i) c.hom.push_back(homogeneous(c.V, i));
  QMatrix centre(1, c.V.cols());
  for (Eigen::Index j = 0; j < c.V.cols(); ++j) {
    Rational s = 0;
    for (Eigen::Index i = 0; i < c.V.rows(); ++i) s += c.V(i, j);
    centre(0, j) = s / Rational(static_cast<long>(c.V.rows()));
  }
  c.interior = homogeneous(centre, 0);
}

void finish_h_case(Case& c, const QVector& interior_point) {
  c.v_to_h = false;
  c.dim = static_cast<int>(c.A.cols());
  c.ineq.clear();
  for (Eigen::Index i = 0; i < c.A.rows(); ++i) c.ineq.push_back(integer_inequality(c.A, c.b, i));
  QMatrix centre(1, c.A.cols());
  centre.row(0) = interior_point.transpose();
  c.interior = homogeneous(centre, 0);
}

/// All sums of a row of P and a row of Q, duplicates removed.
QMatrix all_sums(const QMatrix& P, const QMatrix& Q) {
  QMatrix S(P.rows() * Q.rows(), P.cols());
  Eigen::Index r = 0;
  for (Eigen::Index i = 0; i < P.rows(); ++i)
    for (Eigen::Index j = 0; j < Q.rows(); ++j) S.row(r++) = P.row(i) + Q.row(j);
  return unique_rows(S);
}

QMatrix power(const QMatrix& A, int k) {
  QMatrix R = QMatrix::Identity(A.rows(), A.cols());
  for (int i = 0; i < k; ++i) R = R * A;
  return R;
}

/// The mRPI chain step F_k = F_{k−1} ⊕ A_K^{k−1} W as a hull input.
Case chain_case(const std::string& family, const std::string& label, const QMatrix& AK, const Polytope& W, int k) {
  const Polytope F = mrpi_partial_sum(AK, W, k - 1);
  const QMatrix term = W.vertices() * power(AK, k - 1).transpose();
  Case c;
  c.family = family;
  c.name = fmt::format("{} F_{} candidates", label, k);
  c.V = all_sums(F.vertices(), term);
  c.note = fmt::format("V(F_{}) ({} vertices) + V(A_K^{} W) ({} vertices)", k - 1, F.num_vertices(), k - 1, term.rows());
  finish_v_case(c);
  return c;
}

SetModel rmpc_model(const std::string& example) {
  const Problem p = io::load_problem(std::string(TUBECERT_SOURCE_DIR) + "/examples/" + example);
  const design::Design d = design::make_design(p);
  return d.rmpc.set_model();
}

// ------------------------------------------------------------------------------------------
// Engines. Each returns the raw output as rows (facets [a, c] or vertices [X, W]) and counts
// the rows that were on the wrong side of the interior point.

struct Output {
  Rows rows;
  long raw = 0;  // rows as the engine returned them (before removing duplicates)
  long bad = 0;  // facets with the interior point on the wrong side
  std::string declined;  // non-empty: the engine declined or failed (message)
};

// tubecert's own engine (hull_nd.cpp), certificate included.
Output ours_v(const Case& c) {
  Output o;
  auto h = gd::certified_hull(c.V);
  if (!h) {
    o.declined = "declined (certified_hull returned nullopt)";
    return o;
  }
  for (Eigen::Index i = 0; i < h->A.rows(); ++i) o.rows.push_back(integer_inequality(h->A, h->b, i));
  o.raw = static_cast<long>(o.rows.size());
  return o;
}

// The same, split: the time of the independent check (certify_hull, hull_nd.h) alone, run on
// the quickhull's own facets and extreme points, is reported in the note.
Output ours_v_split(const Case& c) {
  Output o = ours_v(c);
  if (!o.declined.empty()) return o;
  auto h = gd::certified_hull(c.V);
  std::vector<gd::IntFacet> facets;
  for (Eigen::Index i = 0; i < h->A.rows(); ++i) facets.push_back(integer_inequality(h->A, h->b, i));
  const auto t0 = std::chrono::steady_clock::now();
  auto checked = gd::certify_hull(c.V, facets, h->vertex_rows);
  const double t = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  o.declined = fmt::format("the certificate alone (certify_hull on the {} extreme points) took {:.3f} s{}",
                           h->vertex_rows.size(), t, checked ? "" : " and FAILED");
  return o;
}

Output ours_h(const Case& c) {
  Output o;
  auto V = gd::certified_vertices(c.A, c.b);
  if (!V) {
    o.declined = "declined (certified_vertices returned nullopt)";
    return o;
  }
  for (Eigen::Index i = 0; i < V->rows(); ++i) o.rows.push_back(homogeneous(*V, i));
  o.raw = static_cast<long>(o.rows.size());
  return o;
}

// cddlib, double description in GMP rationals (the library's fallback).
Output cdd_v(const Case& c) {
  Output o;
  const gd::CddFacets f = gd::cdd_v_to_h(c.V);
  if (f.E.rows() > 0) o.declined = "cdd reported an affine hull (lower-dimensional)";
  for (Eigen::Index i = 0; i < f.A.rows(); ++i) o.rows.push_back(integer_inequality(f.A, f.b, i));
  o.raw = static_cast<long>(o.rows.size());
  return o;
}

Output cdd_h(const Case& c) {
  Output o;
  const gd::CddVertices v = gd::cdd_h_to_v(c.A, c.b);
  for (Eigen::Index i = 0; i < v.vertices.rows(); ++i) o.rows.push_back(homogeneous(v.vertices, i));
  o.raw = static_cast<long>(o.rows.size());
  return o;
}

// lrslib: defined at the end of this file, after its header (whose many short macros —
// reverse, resize, update, copy(a,b), zero(a), … — must not reach any other code).
Output lrs_run_case(const Case& c);

// Normaliz 3.9, Cone<mpz_class>.
Output normaliz_run(const Case& c) {
  Output o;
  const std::size_t d = static_cast<std::size_t>(c.dim);
  if (c.v_to_h) {
    // The cone over the polytope: generators [X, W]; support hyperplanes λ with λ·[X, W] >= 0.
    libnormaliz::Cone<mpz_class> C(libnormaliz::Type::cone, c.hom);
    C.compute(libnormaliz::ConeProperty::SupportHyperplanes);
    for (const auto& h : C.getSupportHyperplanes()) {
      o.rows.push_back(facet_from_geq(IntRow(h.begin(), h.end()), c.interior, &o.bad));
      ++o.raw;
    }
  } else {
    // inhom_inequalities [a', b']: a'·x + b' >= 0, here [−a, c].
    std::vector<std::vector<mpz_class>> in;
    for (const IntRow& r : c.ineq) {
      std::vector<mpz_class> row(d + 1);
      for (std::size_t j = 0; j < d; ++j) row[j] = -r[j];
      row[d] = r[d];
      in.push_back(std::move(row));
    }
    libnormaliz::Cone<mpz_class> C(libnormaliz::Type::inhom_inequalities, in);
    C.compute(libnormaliz::ConeProperty::VerticesOfPolyhedron);
    for (const auto& v : C.getVerticesOfPolyhedron()) {  // [X, W], W the denominator
      IntRow r(v.begin(), v.end());
      make_primitive(r);
      o.rows.push_back(std::move(r));
      ++o.raw;
    }
    if (C.isComputed(libnormaliz::ConeProperty::ExtremeRays) && !C.getExtremeRays().empty())
      o.declined = "Normaliz returned rays";
  }
  return o;
}

// PPL 1.2, C_Polyhedron (double description, Chernikova).
namespace PPL = Parma_Polyhedra_Library;

Output ppl_run(const Case& c) {
  Output o;
  const std::size_t d = static_cast<std::size_t>(c.dim);
  if (c.v_to_h) {
    PPL::Generator_System gs;
    for (const IntRow& p : c.hom) {
      PPL::Linear_Expression e;
      for (std::size_t j = 0; j < d; ++j) PPL::add_mul_assign(e, PPL::Coefficient(p[j]), PPL::Variable(static_cast<PPL::dimension_type>(j)));
      gs.insert(PPL::point(e, PPL::Coefficient(p[d])));
    }
    PPL::C_Polyhedron ph(gs);
    for (const PPL::Constraint& k : ph.minimized_constraints()) {
      if (k.is_equality()) {
        o.declined = "PPL returned an equality (lower-dimensional)";
        continue;
      }
      IntRow h(d + 1);
      bool trivial = true;
      for (std::size_t j = 0; j < d; ++j) {
        h[j] = mpz_class(k.coefficient(PPL::Variable(static_cast<PPL::dimension_type>(j))));
        if (h[j] != 0) trivial = false;
      }
      if (trivial) continue;  // 1 >= 0
      h[d] = mpz_class(k.inhomogeneous_term());
      o.rows.push_back(facet_from_geq(std::move(h), c.interior, &o.bad));
      ++o.raw;
    }
  } else {
    PPL::Constraint_System cs;
    for (const IntRow& r : c.ineq) {
      PPL::Linear_Expression e(PPL::Coefficient(r[d]));
      for (std::size_t j = 0; j < d; ++j) {
        const mpz_class a = -r[j];
        PPL::add_mul_assign(e, PPL::Coefficient(a), PPL::Variable(static_cast<PPL::dimension_type>(j)));
      }
      cs.insert(e >= 0);
    }
    PPL::C_Polyhedron ph(cs);
    for (const PPL::Generator& g : ph.minimized_generators()) {
      if (!g.is_point()) {
        o.declined = "PPL returned a ray or line";
        continue;
      }
      IntRow r(d + 1);
      for (std::size_t j = 0; j < d; ++j) r[j] = mpz_class(g.coefficient(PPL::Variable(static_cast<PPL::dimension_type>(j))));
      r[d] = mpz_class(g.divisor());
      make_primitive(r);
      o.rows.push_back(std::move(r));
      ++o.raw;
    }
  }
  return o;
}

// CGAL 5.5.
template <class ET>
ET to_et(const mpq_class& q) {
  if constexpr (std::is_same_v<ET, mpq_class>) return q;
  else return ET(q.get_mpq_t());
}
mpq_class to_mpq(const mpq_class& q) { return q; }
[[maybe_unused]] mpq_class to_mpq(const CGAL::Gmpq& q) { return mpq_class(q.mpq()); }

/// A rational hyperplane Σ h_j x_j + h_d = 0 as an integer row (scaled by the lcm).
IntRow integer_hyperplane(const std::vector<mpq_class>& h) {
  mpz_class L = 1;
  for (const mpq_class& x : h) mpz_lcm(L.get_mpz_t(), L.get_mpz_t(), x.get_den_mpz_t());
  IntRow r(h.size());
  for (std::size_t j = 0; j < h.size(); ++j) r[j] = h[j].get_num() * (L / h[j].get_den());
  return r;
}

// 3-D: convex_hull_3 with the exact-constructions kernel; facets are the distinct supporting
// planes of the triangles (coplanar triangles merged by removing duplicate planes).
using K3 = CGAL::Exact_predicates_exact_constructions_kernel;
Output cgal_hull3(const Case& c) {
  Output o;
  using ET = K3::FT::ET;
  std::vector<K3::Point_3> pts;
  pts.reserve(static_cast<std::size_t>(c.V.rows()));
  for (Eigen::Index i = 0; i < c.V.rows(); ++i)
    pts.emplace_back(K3::FT(to_et<ET>(c.V(i, 0))), K3::FT(to_et<ET>(c.V(i, 1))), K3::FT(to_et<ET>(c.V(i, 2))));
  CGAL::Surface_mesh<K3::Point_3> sm;
  CGAL::convex_hull_3(pts.begin(), pts.end(), sm);
  for (auto f : sm.faces()) {
    const auto h = sm.halfedge(f);
    const K3::Plane_3 pl(sm.point(sm.source(h)), sm.point(sm.target(h)), sm.point(sm.target(sm.next(h))));
    IntRow r = integer_hyperplane({to_mpq(CGAL::exact(pl.a())), to_mpq(CGAL::exact(pl.b())), to_mpq(CGAL::exact(pl.c())),
                                   to_mpq(CGAL::exact(pl.d()))});
    o.rows.push_back(facet_oriented(std::move(r), c.interior));
    ++o.raw;
  }
  return o;
}

// d-D: the Triangulation package (Epeck_d); the hull facets are the finite facets of the full
// cells at the infinite vertex, their hyperplanes from the exact vertex coordinates.
using KD = CGAL::Epeck_d<CGAL::Dynamic_dimension_tag>;
Output cgal_triangulation(const Case& c) {
  Output o;
  using Tri = CGAL::Triangulation<KD>;
  using ETd = std::decay_t<decltype(CGAL::exact(std::declval<KD::FT>()))>;
  const int d = c.dim;
  std::vector<KD::Point_d> pts;
  pts.reserve(static_cast<std::size_t>(c.V.rows()));
  for (Eigen::Index i = 0; i < c.V.rows(); ++i) {
    std::vector<KD::FT> x;
    for (int j = 0; j < d; ++j) x.emplace_back(to_et<ETd>(c.V(i, j)));
    pts.emplace_back(x.begin(), x.end());
  }
  Tri T(d);
  T.insert(pts.begin(), pts.end());
  for (auto fc = T.full_cells_begin(); fc != T.full_cells_end(); ++fc) {
    if (!T.is_infinite(fc)) continue;
    const int inf = fc->index(T.infinite_vertex());
    std::vector<IntRow> simplex;
    for (int i = 0; i <= d; ++i) {
      if (i == inf) continue;
      const KD::Point_d& p = fc->vertex(i)->point();
      std::vector<mpq_class> x;
      for (int j = 0; j < d; ++j) x.push_back(to_mpq(CGAL::exact(p[j])));
      QMatrix row(1, d);
      for (int j = 0; j < d; ++j) row(0, j) = x[static_cast<std::size_t>(j)];
      simplex.push_back(homogeneous(row, 0));
    }
    o.rows.push_back(facet_oriented(hyperplane_through(simplex), c.interior));
    ++o.raw;
  }
  return o;
}

// d-D: the older Convex_hull_d (deprecated in CGAL 5.5, still shipped) over Homogeneous_d<Gmpz>,
// which takes the homogeneous integer points directly.
using KH = CGAL::Homogeneous_d<CGAL::Gmpz>;
Output cgal_convex_hull_d(const Case& c) {
  Output o;
  const int d = c.dim;
  CGAL::Convex_hull_d<KH> H(d);
  for (const IntRow& p : c.hom) {
    std::vector<CGAL::Gmpz> x;
    for (const mpz_class& v : p) x.emplace_back(v.get_mpz_t());
    H.insert(KH::Point_d(d, x.begin(), x.end()));
  }
  for (auto f = H.facets_begin(); f != H.facets_end(); ++f) {
    const KH::Hyperplane_d h = H.hyperplane_supporting(f);  // interior on the negative side
    IntRow r(static_cast<std::size_t>(d + 1));
    for (int j = 0; j <= d; ++j) r[static_cast<std::size_t>(j)] = -mpz_class(h.coefficient(j).mpz());
    o.rows.push_back(facet_from_geq(std::move(r), c.interior, &o.bad));
    ++o.raw;
  }
  return o;
}

bool split_check = false;  // --split: also time tubecert's certificate on its own

struct Engine {
  std::string name;
  std::function<bool(const Case&)> applies;
  std::function<Output(const Case&)> run;
};

std::vector<Engine> engines() {
  return {
      {"tubecert", [](const Case&) { return true; }, [](const Case& c) { return c.v_to_h ? ours_v(c) : ours_h(c); }},
      {"tubecert check", [](const Case& c) { return split_check && c.v_to_h; }, ours_v_split},
      {"cddlib", [](const Case&) { return true; }, [](const Case& c) { return c.v_to_h ? cdd_v(c) : cdd_h(c); }},
      {"lrslib", [](const Case&) { return true; }, lrs_run_case},
      {"Normaliz", [](const Case&) { return true; }, normaliz_run},
      {"PPL", [](const Case&) { return true; }, ppl_run},
      {"CGAL convex_hull_3", [](const Case& c) { return c.v_to_h && c.dim == 3; }, cgal_hull3},
      {"CGAL Triangulation", [](const Case& c) { return c.v_to_h && c.dim >= 4; }, cgal_triangulation},
      {"CGAL Convex_hull_d", [](const Case& c) { return c.v_to_h && c.dim >= 4; }, cgal_convex_hull_d},
  };
}

// ------------------------------------------------------------------------------------------
// Running an engine in a child process.

struct Result {
  std::string status;        // "ok", "timeout", "skipped", "n/a", or an error
  std::vector<double> wall;  // seconds per completed repetition
  double cpu = 0;            // CPU seconds of the first repetition
  Rows rows;                 // normalised, sorted, unique
  long raw = 0, bad = 0;
  std::string declined;
  double best() const { return wall.empty() ? 0 : *std::min_element(wall.begin(), wall.end()); }
};

double cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

Result run_in_child(const Engine& e, const Case& c, int cap, int reps) {
  const std::string base = fmt::format("/tmp/compare_hulls.{}", getpid());
  const std::string tfile = base + ".times", ofile = base + ".out";
  std::remove(tfile.c_str());
  std::remove(ofile.c_str());
  std::fflush(stdout);
  const pid_t pid = fork();
  if (pid == 0) {
    rlimit lim{};
    lim.rlim_cur = lim.rlim_max = 8UL << 30;
    setrlimit(RLIMIT_AS, &lim);
    // lrslib prints banners on stdout: keep the child's stdout out of the table.
    if (FILE* devnull = std::fopen("/dev/null", "w")) dup2(fileno(devnull), STDOUT_FILENO);
    FILE* tf = std::fopen(tfile.c_str(), "w");
    try {
      for (int r = 0; r < reps; ++r) {
        const double c0 = cpu_seconds();
        const auto t0 = std::chrono::steady_clock::now();
        Output o = e.run(c);
        const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        const double cpu = cpu_seconds() - c0;
        std::fprintf(tf, "T %.6f %.6f\n", wall, cpu);
        std::fflush(tf);
        if (r == 0) {
          std::sort(o.rows.begin(), o.rows.end());
          o.rows.erase(std::unique(o.rows.begin(), o.rows.end()), o.rows.end());
          std::ofstream of(ofile);
          of << o.raw << ' ' << o.bad << ' ' << o.rows.size() << '\n' << (o.declined.empty() ? "-" : o.declined) << '\n';
          for (const IntRow& row : o.rows) {
            for (const mpz_class& x : row) of << x.get_str(16) << ' ';
            of << '\n';
          }
        }
        if (wall > 20) break;
      }
      std::fprintf(tf, "END\n");
    } catch (const std::exception& ex) {
      std::fprintf(tf, "ERR %s\n", ex.what());
    } catch (...) {
      std::fprintf(tf, "ERR unknown exception\n");
    }
    std::fclose(tf);
    std::fflush(nullptr);
    _exit(0);
  }
  // The parent keeps the time: lrslib installs its own SIGALRM handler (checkpoints), so an
  // alarm() in the child would not stop it. Each repetition gets `cap` seconds of wall time;
  // the child is killed (SIGKILL) when one runs over.
  int st = 0;
  bool killed = false;
  {
    auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(cap);
    std::size_t seen = 0;
    for (;;) {
      const pid_t w = waitpid(pid, &st, WNOHANG);
      if (w == pid) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
      std::size_t lines = 0;
      {
        std::ifstream tf(tfile);
        std::string l;
        while (std::getline(tf, l)) ++lines;
      }
      if (lines > seen) {
        seen = lines;
        deadline = std::chrono::steady_clock::now() + std::chrono::seconds(cap);
      }
      if (std::chrono::steady_clock::now() > deadline) {
        kill(pid, SIGKILL);
        waitpid(pid, &st, 0);
        killed = true;
        break;
      }
    }
  }
  Result res;
  bool ended = false;
  std::string err;
  {
    std::ifstream tf(tfile);
    std::string tag;
    while (tf >> tag) {
      if (tag == "T") {
        double w = 0, cpu = 0;
        tf >> w >> cpu;
        if (res.wall.empty()) res.cpu = cpu;
        res.wall.push_back(w);
      } else if (tag == "END") {
        ended = true;
      } else if (tag == "ERR") {
        std::getline(tf, err);
      }
    }
  }
  {
    std::ifstream of(ofile);
    std::size_t n = 0;
    if (of >> res.raw >> res.bad >> n) {
      std::string line;
      std::getline(of, line);
      std::getline(of, res.declined);
      if (res.declined == "-") res.declined.clear();
      for (std::size_t i = 0; i < n; ++i) {
        std::getline(of, line);
        std::istringstream ls(line);
        IntRow r;
        std::string tok;
        while (ls >> tok) r.emplace_back(tok, 16);
        res.rows.push_back(std::move(r));
      }
    }
  }
  std::remove(tfile.c_str());
  std::remove(ofile.c_str());
  if (!err.empty()) res.status = "error:" + err;
  else if (killed) res.status = res.wall.empty() ? "timeout" : "ok (later repetition timed out)";
  else if (WIFSIGNALED(st)) res.status = fmt::format("crashed (signal {})", WTERMSIG(st));
  else if (!ended) res.status = "no result";
  else res.status = "ok";
  return res;
}

// ------------------------------------------------------------------------------------------
// Judging a row in the symmetric difference.

/// Is [a, c] a facet of conv(points)? All points satisfy a·x <= c, and the points on it have
/// affine rank d−1 (homogeneous rank d).
std::string judge_facet(const Case& c, const IntRow& f) {
  IntRow h = f;  // [a, c] → h·[X, W] = a·X − c W
  h.back() = -h.back();
  std::vector<Eigen::Index> on;
  long outside = 0;
  for (std::size_t i = 0; i < c.hom.size(); ++i) {
    const int s = sgn(dot(h, c.hom[i]));
    if (s > 0) ++outside;
    if (s == 0) on.push_back(static_cast<Eigen::Index>(i));
  }
  if (outside > 0) return fmt::format("not valid: {} input points violate it", outside);
  QMatrix M(static_cast<Eigen::Index>(on.size()), c.dim + 1);
  for (std::size_t r = 0; r < on.size(); ++r)
    for (int j = 0; j <= c.dim; ++j)
      M(static_cast<Eigen::Index>(r), j) = Rational(c.hom[static_cast<std::size_t>(on[r])][static_cast<std::size_t>(j)]);
  const Eigen::Index rank = on.empty() ? 0 : gd::exact_rank(M);
  if (rank == c.dim) return fmt::format("a true facet ({} points on it)", on.size());
  return fmt::format("valid but not a facet (rank of the points on it {} < {})", rank, c.dim);
}

/// Is the point [X, W] a vertex of {a_i·x <= c_i}? Feasible, and the tight rows have rank d.
std::string judge_vertex(const Case& c, const IntRow& v) {
  std::vector<std::size_t> tight;
  long violated = 0;
  for (std::size_t i = 0; i < c.ineq.size(); ++i) {
    IntRow h = c.ineq[i];
    h.back() = -h.back();
    const int s = sgn(dot(h, v));
    if (s > 0) ++violated;
    if (s == 0) tight.push_back(i);
  }
  if (violated > 0) return fmt::format("infeasible: violates {} inequalities", violated);
  QMatrix M(static_cast<Eigen::Index>(tight.size()), c.dim);
  for (std::size_t r = 0; r < tight.size(); ++r)
    for (int j = 0; j < c.dim; ++j) M(static_cast<Eigen::Index>(r), j) = Rational(c.ineq[tight[r]][static_cast<std::size_t>(j)]);
  const Eigen::Index rank = tight.empty() ? 0 : gd::exact_rank(M);
  if (rank == c.dim) return fmt::format("a true vertex ({} tight rows)", tight.size());
  return fmt::format("feasible but not a vertex (rank of its tight rows {} < {})", rank, c.dim);
}

std::string row_text(const IntRow& r) {
  std::string s = "[";
  for (std::size_t j = 0; j < r.size(); ++j) {
    const std::string x = r[j].get_str();
    s += (j ? ", " : "") + (x.size() > 24 ? x.substr(0, 10) + "…(" + std::to_string(x.size()) + " digits)" : x);
  }
  return s + "]";
}

std::string fmt_time(const Result& r, int cap) {
  if (r.status == "n/a") return "—";
  if (r.status == "not run") return "not run";
  if (r.status == "timeout") return fmt::format("> {} s", cap);
  if (r.status == "skipped") return fmt::format("> {} s *", cap);  // * not run: timed out on a smaller input
  if (r.status.rfind("ok", 0) != 0) return r.status;
  const double t = r.best();
  return t < 1 ? fmt::format("{:.3f} s", t) : fmt::format("{:.2f} s", t);
}

}  // namespace

int main(int argc, char** argv) {
  int cap = 120, reps = 3;
  bool list_only = false;
  std::vector<std::string> only, engine_filter;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--cap" && i + 1 < argc) cap = std::stoi(argv[++i]);
    else if (a == "--reps" && i + 1 < argc) reps = std::stoi(argv[++i]);
    else if (a == "--only" && i + 1 < argc) only.push_back(argv[++i]);
    else if (a == "--list") list_only = true;
    else if (a == "--split") split_check = true;
    else if (a == "--engine" && i + 1 < argc) engine_filter.push_back(argv[++i]);
    else {
      std::fprintf(stderr, "usage: compare_hulls [--cap S] [--reps N] [--only SUBSTR]... [--list] [--split] [--engine NAME]...\n");
      return 2;
    }
  }
  setenv("OMP_NUM_THREADS", "1", 1);
  libnormaliz::set_thread_limit(1);
  libnormaliz::setVerboseDefault(false);

  // --- inputs ---
  const auto t_in = std::chrono::steady_clock::now();
  std::vector<Case> cases;
  auto wanted = [&](const std::string& name) {
    if (only.empty()) return true;
    for (const std::string& s : only)
      if (name.find(s) != std::string::npos) return true;
    return false;
  };
  const SetModel di4 = rmpc_model("double_integrator4.yaml");
  const QMatrix AK4 = di4.A + di4.B * di4.K;
  for (int k : {4, 5, 6})
    if (wanted(fmt::format("4-D chain F_{}", k))) cases.push_back(chain_case("4-D chain", "4-D chain", AK4, di4.W, k));
  const SetModel ts3 = rmpc_model("three_state.yaml");
  const QMatrix AK3 = ts3.A + ts3.B * ts3.K;
  for (int k : {10, 15, 20})
    if (wanted(fmt::format("3-D Z F_{}", k))) cases.push_back(chain_case("3-D Z", "3-D Z", AK3, ts3.W, k));
  // K_H-like sums and Pre sets: the sets of the two-mass drive (4-D), whose Pre recursion
  // grows to K̄_4 with several hundred facets (docs/sets.md). Z stays a zonotope there.
  const std::vector<std::string> tmd_names = {"4-D K_bar_4 + W", "4-D K_bar_4 + F_2", "4-D Pre set K_bar_2 H->V",
                                              "4-D Pre set K_bar_3 H->V", "4-D Pre set K_bar_4 H->V"};
  if (std::any_of(tmd_names.begin(), tmd_names.end(), wanted)) {
    const SetModel tmd = rmpc_model("two_mass_drive.yaml");
    const QMatrix AKt = tmd.A + tmd.B * tmd.K;
    SetBundleOptions opt;
    opt.certify = false;
    const SetBundle sb = compute_set_bundle(tmd, opt);
    const Polytope& KH = sb.K_bar.back();
    for (int k : {1, 2}) {
      const std::string name = k == 1 ? "4-D K_bar_4 + W" : "4-D K_bar_4 + F_2";
      if (!wanted(name)) continue;
      const Polytope F = mrpi_partial_sum(AKt, tmd.W, k);
      Case c;
      c.family = "4-D K_bar + F";
      c.name = name;
      c.V = all_sums(KH.vertices(), F.vertices());
      c.note = fmt::format("two_mass_drive: V(K̄_{}) ({} vertices, {} facets) + V(F_{}) ({} vertices)", sb.K_bar.size() - 1,
                           KH.num_vertices(), KH.num_facets(), k, F.num_vertices());
      finish_v_case(c);
      cases.push_back(std::move(c));
    }
    for (std::size_t j = 2; j < sb.K_bar.size(); ++j) {
      const std::string name = fmt::format("4-D Pre set K_bar_{} H->V", j);
      if (!wanted(name)) continue;
      Case c;
      c.family = "4-D Pre";
      c.name = name;
      c.A = sb.K_bar[j].A();
      c.b = sb.K_bar[j].b();
      c.note = fmt::format("two_mass_drive: canonical H-form of K̄_{} ({} rows, {} vertices)", j, c.A.rows(),
                           sb.K_bar[j].num_vertices());
      finish_h_case(c, sb.K_bar[j].interior_point());
      cases.push_back(std::move(c));
    }
  }
  fmt::print("inputs built in {:.1f} s (tubecert's own engine)\n\n",
             std::chrono::duration<double>(std::chrono::steady_clock::now() - t_in).count());

  for (const Case& c : cases) {
    std::size_t maxbits = 0, sumbits = 0, n = 0;
    for (const IntRow& r : c.v_to_h ? c.hom : c.ineq)
      for (const mpz_class& x : r) {
        maxbits = std::max(maxbits, bits(x));
        sumbits += bits(x);
        ++n;
      }
    fmt::print("case {:<28} {}-D, {} {}, integer entries: max {} bits, mean {:.0f} bits; {}\n", c.name, c.dim,
               c.v_to_h ? c.V.rows() : c.A.rows(), c.v_to_h ? "points" : "inequalities", maxbits,
               n ? double(sumbits) / double(n) : 0.0, c.note);
  }
  std::fflush(stdout);
  if (list_only) return 0;

  // --- runs ---
  const std::vector<Engine> es = engines();
  // An engine that timed out is not run again on a case of the same kind (V→H or H→V) and
  // dimension with at least as many input rows.
  struct Timeout {
    std::string engine;
    bool v_to_h;
    int dim;
    Eigen::Index rows;
  };
  std::vector<Timeout> timeouts;
  auto input_rows = [](const Case& c) { return c.v_to_h ? c.V.rows() : c.A.rows(); };
  auto timed_out_before = [&](const std::string& engine, const Case& c) {
    for (const Timeout& t : timeouts)
      if (t.engine == engine && t.v_to_h == c.v_to_h && t.dim == c.dim && t.rows <= input_rows(c)) return true;
    return false;
  };
  std::vector<std::vector<Result>> table;
  for (const Case& c : cases) {
    fmt::print("\n== {} ==\n", c.name);
    std::vector<Result> results;
    std::size_t ref = es.size();  // reference: tubecert's output, else the first engine that finished
    for (std::size_t k = 0; k < es.size(); ++k) {
      const Engine& e = es[k];
      Result r;
      const bool selected =
          engine_filter.empty() || std::find(engine_filter.begin(), engine_filter.end(), e.name) != engine_filter.end();
      if (!e.applies(c)) r.status = "n/a";
      else if (!selected) r.status = "not run";
      else if (timed_out_before(e.name, c)) r.status = "skipped";
      else {
        std::fprintf(stderr, "  running %s on %s ...\n", e.name.c_str(), c.name.c_str());
        r = run_in_child(e, c, cap, reps);
      }
      if (r.status == "timeout") timeouts.push_back({e.name, c.v_to_h, c.dim, input_rows(c)});
      std::string line = fmt::format("  {:<20} {:>16}", e.name, fmt_time(r, cap));
      if (r.status.rfind("ok", 0) == 0) {
        line += fmt::format("  cpu {:.2f} s, {} reps, {} {} ({} raw)", r.cpu, r.wall.size(), r.rows.size(),
                            c.v_to_h ? "facets" : "vertices", r.raw);
        if (r.bad) line += fmt::format(", {} on the wrong side", r.bad);
        if (!r.declined.empty()) line += ", NOTE: " + r.declined;
        if (ref == es.size()) ref = k;
        else {
          const Rows& R = results[ref].rows;
          Rows only_ref, only_this;
          std::set_difference(R.begin(), R.end(), r.rows.begin(), r.rows.end(), std::back_inserter(only_ref));
          std::set_difference(r.rows.begin(), r.rows.end(), R.begin(), R.end(), std::back_inserter(only_this));
          if (only_ref.empty() && only_this.empty()) line += fmt::format(", agrees with {}", es[ref].name);
          else {
            line += fmt::format(", DISAGREES with {}: {} rows only there, {} only here", es[ref].name, only_ref.size(),
                                only_this.size());
            auto judge = [&](const IntRow& x) { return c.v_to_h ? judge_facet(c, x) : judge_vertex(c, x); };
            for (std::size_t i = 0; i < std::min<std::size_t>(3, only_ref.size()); ++i)
              line += fmt::format("\n      only in {}: {} — {}", es[ref].name, row_text(only_ref[i]), judge(only_ref[i]));
            for (std::size_t i = 0; i < std::min<std::size_t>(3, only_this.size()); ++i)
              line += fmt::format("\n      only in {}: {} — {}", e.name, row_text(only_this[i]), judge(only_this[i]));
          }
        }
      }
      fmt::print("{}\n", line);
      std::fflush(stdout);
      results.push_back(std::move(r));
    }
    table.push_back(std::move(results));
  }

  // --- Markdown table ---
  fmt::print("\n| case | input | output |");
  for (const Engine& e : es) fmt::print(" {} |", e.name);
  fmt::print("\n|---|---|---|");
  for (std::size_t k = 0; k < es.size(); ++k) fmt::print("---|");
  fmt::print("\n");
  for (std::size_t i = 0; i < cases.size(); ++i) {
    const Case& c = cases[i];
    const Result& ref = table[i][0];
    fmt::print("| {} | {}-D, {} {} | {} |", c.name, c.dim, c.v_to_h ? c.V.rows() : c.A.rows(), c.v_to_h ? "points" : "rows",
               ref.status.rfind("ok", 0) == 0 ? fmt::format("{} {}", ref.rows.size(), c.v_to_h ? "facets" : "vertices") : "?");
    for (std::size_t k = 0; k < es.size(); ++k) fmt::print(" {} |", fmt_time(table[i][k], cap));
    fmt::print("\n");
  }
  return 0;
}

// ------------------------------------------------------------------------------------------
// lrslib 7.1 (reverse search), GMP arithmetic: the *_gmp symbols of Debian's liblrs.
extern "C" {
#define GMP
#define MA
#include <lrslib/lrsrestart.h>
#include <lrslib/lrslib.h>
}

namespace {

// lrslib 7.1, reverse search, GMP arithmetic.
bool lrs_ready = false;
void lrs_start() {
  if (!lrs_ready) {
    lrs_init("compare_hulls");
    lrs_ready = true;
  }
}

Output lrs_run_case(const Case& c) {
  lrs_start();
  Output o;
  const long d = c.dim;
  lrs_dat* Q = lrs_alloc_dat("compare_hulls");
  Q->m = c.v_to_h ? static_cast<long>(c.V.rows()) : static_cast<long>(c.A.rows());
  Q->n = d + 1;
  Q->hull = c.v_to_h ? TRUE : FALSE;
  Q->polytope = c.v_to_h ? TRUE : FALSE;
  Q->getvolume = FALSE;
  lrs_dic* P = lrs_alloc_dic(Q);
  lrs_mp_vector num = lrs_alloc_mp_vector(Q->n);
  lrs_mp_vector den = lrs_alloc_mp_vector(Q->n);
  lrs_mp_vector out = lrs_alloc_mp_vector(Q->n);
  if (c.v_to_h) {
    // V-representation rows [1, x_1, …, x_d] as rationals.
    for (Eigen::Index i = 0; i < c.V.rows(); ++i) {
      mpz_set_si(num[0], 1);
      mpz_set_si(den[0], 1);
      for (long j = 0; j < d; ++j) {
        mpz_set(num[j + 1], c.V(i, j).get_num_mpz_t());
        mpz_set(den[j + 1], c.V(i, j).get_den_mpz_t());
      }
      lrs_set_row_mp(P, Q, static_cast<long>(i) + 1, num, den, GE);
    }
  } else {
    // H-representation rows [c, −a]: c − a·x >= 0 (integers).
    for (std::size_t i = 0; i < c.ineq.size(); ++i) {
      const IntRow& r = c.ineq[i];
      mpz_set(num[0], r[static_cast<std::size_t>(d)].get_mpz_t());
      mpz_set_si(den[0], 1);
      for (long j = 0; j < d; ++j) {
        mpz_class a = -r[static_cast<std::size_t>(j)];
        mpz_set(num[j + 1], a.get_mpz_t());
        mpz_set_si(den[j + 1], 1);
      }
      lrs_set_row_mp(P, Q, static_cast<long>(i) + 1, num, den, GE);
    }
  }
  lrs_mp_matrix Lin = nullptr;
  if (!lrs_getfirstbasis(&P, Q, &Lin, TRUE)) {
    o.declined = "lrs_getfirstbasis failed";
    return o;
  }
  if (Q->nredundcol > 0 || Q->nlinearity > 0) o.declined = "lrs found a linearity (lower-dimensional)";
  do {
    for (long col = 0; col <= P->d; ++col) {
      if (!lrs_getsolution(P, Q, out, col)) continue;
      IntRow r(static_cast<std::size_t>(d + 1));
      if (c.v_to_h) {
        // facet output[0] + Σ output[j] x_j >= 0
        IntRow h(static_cast<std::size_t>(d + 1));
        for (long j = 0; j < d; ++j) h[static_cast<std::size_t>(j)] = mpz_class(out[j + 1]);
        h[static_cast<std::size_t>(d)] = mpz_class(out[0]);
        r = facet_from_geq(std::move(h), c.interior, &o.bad);
      } else {
        // vertex x_j = output[j] / output[0]
        if (mpz_sgn(out[0]) == 0) {
          o.declined = "lrs returned a ray";
          continue;
        }
        for (long j = 0; j < d; ++j) r[static_cast<std::size_t>(j)] = mpz_class(out[j + 1]);
        r[static_cast<std::size_t>(d)] = mpz_class(out[0]);
        if (r[static_cast<std::size_t>(d)] < 0)
          for (mpz_class& x : r) x = -x;
        make_primitive(r);
      }
      o.rows.push_back(std::move(r));
      ++o.raw;
    }
  } while (lrs_getnextbasis(&P, Q, FALSE));
  lrs_clear_mp_vector(num, Q->n);
  lrs_clear_mp_vector(den, Q->n);
  lrs_clear_mp_vector(out, Q->n);
  lrs_free_dic(P, Q);
  lrs_free_dat(Q);
  return o;
}

}  // namespace
