// Internal: the shared, immutable state behind a Polytope (see polytope.h).
//
// The source data given at construction (`src_*`) may be redundant. The canonical forms are
// computed on first use under std::call_once; `*_ready` flags let cheap paths check whether a
// form is already available without computing it. In 2-D the canonical polygon is also kept
// as a planar::Polygon (for the O(log k) support query and the planar algorithms).
#pragma once

#include <atomic>
#include <mutex>

#include "polygon2d.h"
#include "tubecert/geometry/polytope.h"

namespace tubecert {

struct Polytope::Impl {
  Eigen::Index n = 0;

  bool has_src_h = false;
  QMatrix src_A;
  QVector src_b;
  bool has_src_v = false;
  QMatrix src_V;

  std::once_flag v_once;
  std::atomic<bool> v_ready{false};
  QMatrix V;                                  // canonical vertices
  int aff = -1;                               // affine dimension
  geometry_detail::planar::Polygon poly;     // n == 2 only

  // n == 2: integer edge directions of `poly`, for fast repeated support queries.
  std::once_flag e_once;
  geometry_detail::planar::EdgeDirections edges;
  const geometry_detail::planar::EdgeDirections& edge_dirs() {
    std::call_once(e_once, [this] { edges = geometry_detail::planar::edge_directions(poly); });
    return edges;
  }

  std::once_flag h_once;
  std::atomic<bool> h_ready{false};
  QMatrix A;
  QVector b;
  Eigen::Index n_eq = 0;
  // n >= 3: the vertices in homogeneous integer form (row i = X_i / W_i), for support queries
  // without rational arithmetic; filled on first use.
  std::once_flag hv_once;
  std::vector<mpz_class> hv_X, hv_W;
  void ensure_homogeneous_vertices();

  // The volume, computed on first use (Polytope::volume): the reports ask for it more than once
  // per set, and in 2-D with long rationals one evaluation costs milliseconds.
  std::once_flag vol_once;
  Rational volume;

  // n >= 3 from points: the extreme points found by the certified hull (set by compute_h).
  bool has_hull_vertices = false;
  QMatrix hull_vertices;

  void ensure_v();
  void ensure_h();
  /// Installs canonical vertices at construction time (no other thread sees *this yet).
  void install_v(QMatrix vertices, int affine_dim);
  void install_poly(geometry_detail::planar::Polygon p);
  /// Installs known edge directions of `poly` (construction time only).
  void install_edges(geometry_detail::planar::EdgeDirections e) {
    edges = std::move(e);
    std::call_once(e_once, [] {});
  }
  void install_h(QMatrix A_, QVector b_, Eigen::Index n_eq_);

 private:
  void compute_v();
  void compute_h();
};

/// Lets the implementation files wrap an Impl into a Polytope and reach a Polytope's Impl.
struct PolytopeAccess {
  static Polytope wrap(std::shared_ptr<Polytope::Impl> p) { return Polytope(std::move(p)); }
  static Polytope::Impl& impl(const Polytope& P) { return *P.impl_; }
};

}  // namespace tubecert
