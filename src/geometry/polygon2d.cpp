// Exact planar kernel (see polygon2d.h). All predicates are exact sign tests on rationals.
#include "polygon2d.h"

#include <algorithm>
#include <stdexcept>

namespace tubecert::geometry_detail::planar {

namespace {

/// 0 for polar angles in [0, π), 1 for [π, 2π). The zero vector is never passed.
inline int half(const Rational& x, const Rational& y) { return (sgn(y) < 0 || (sgn(y) == 0 && sgn(x) < 0)) ? 1 : 0; }

/// Sign of (angle(u) − angle(w)) for polar angles in [0, 2π); u, w non-zero.
inline int compare_angle(const Rational& ux, const Rational& uy, const Rational& wx, const Rational& wy) {
  const int hu = half(ux, uy), hw = half(wx, wy);
  if (hu != hw) return hu < hw ? -1 : 1;
  // Same half-plane: u before w iff cross(u, w) > 0.
  const int c = sgn(ux * wy - uy * wx);
  return -c;
}

/// cross(a − o, b − o).
inline int orient(const Pt& o, const Pt& a, const Pt& b) {
  return sgn((a.x - o.x) * (b.y - o.y) - (a.y - o.y) * (b.x - o.x));
}

inline bool lower_than(const Pt& a, const Pt& b) { return a.y < b.y || (a.y == b.y && a.x < b.x); }

}  // namespace

void rotate_to_lowest(Polygon& P) {
  if (P.size() < 2) return;
  std::size_t best = 0;
  for (std::size_t i = 1; i < P.size(); ++i)
    if (lower_than(P[i], P[best])) best = i;
  if (best != 0) std::rotate(P.begin(), P.begin() + static_cast<std::ptrdiff_t>(best), P.end());
}

void dedupe_cyclic(Polygon& P) {
  if (P.size() < 2) return;
  Polygon out;
  out.reserve(P.size());
  for (auto& p : P)
    if (out.empty() || !(out.back() == p)) out.push_back(std::move(p));
  while (out.size() > 1 && out.back() == out.front()) out.pop_back();
  P = std::move(out);
}

Polygon convex_hull(std::vector<Pt> pts) {
  std::sort(pts.begin(), pts.end(), [](const Pt& a, const Pt& b) { return a.x < b.x || (a.x == b.x && a.y < b.y); });
  pts.erase(std::unique(pts.begin(), pts.end()), pts.end());
  if (pts.size() <= 1) return pts;
  Polygon h;
  h.reserve(2 * pts.size());
  // Lower chain left to right, then upper chain right to left; collinear points dropped.
  for (const Pt& p : pts) {
    while (h.size() >= 2 && orient(h[h.size() - 2], h[h.size() - 1], p) <= 0) h.pop_back();
    h.push_back(p);
  }
  const std::size_t lower_size = h.size() + 1;
  for (std::size_t i = pts.size() - 1; i-- > 0;) {
    const Pt& p = pts[i];
    while (h.size() >= lower_size && orient(h[h.size() - 2], h[h.size() - 1], p) <= 0) h.pop_back();
    h.push_back(p);
  }
  h.pop_back();  // the first point again
  rotate_to_lowest(h);
  return h;
}

std::size_t support_index(const Polygon& P, const Rational& ax, const Rational& ay) {
  const std::size_t k = P.size();
  if (k == 0) throw std::invalid_argument("support_index: empty polygon");
  if (k == 1 || (sgn(ax) == 0 && sgn(ay) == 0)) return 0;
  // t = a rotated by +90°. The maximiser is the start of the first edge whose angle
  // exceeds angle(t) (cyclically); edges angles increase strictly from e_0.
  const Rational tx = -ay;
  const Rational& ty = ax;
  std::size_t lo = 0, hi = k;
  Rational ex, ey;
  while (lo < hi) {
    const std::size_t mid = (lo + hi) / 2;
    const Pt& p = P[mid];
    const Pt& q = P[mid + 1 == k ? 0 : mid + 1];
    ex = q.x - p.x;
    ey = q.y - p.y;
    if (compare_angle(ex, ey, tx, ty) <= 0)
      lo = mid + 1;
    else
      hi = mid;
  }
  return lo == k ? 0 : lo;
}

Polygon clip(const Polygon& P, const Rational& ax, const Rational& ay, const Rational& c) {
  const std::size_t k = P.size();
  if (k == 0) return {};
  std::vector<Rational> s(k);
  std::vector<int> sg(k);
  bool any_out = false, any_in = false;
  for (std::size_t i = 0; i < k; ++i) {
    s[i] = ax * P[i].x + ay * P[i].y - c;
    sg[i] = sgn(s[i]);
    any_out = any_out || sg[i] > 0;
    any_in = any_in || sg[i] <= 0;
  }
  if (!any_out) return P;
  if (!any_in) return {};
  Polygon out;
  out.reserve(k + 1);
  for (std::size_t i = 0; i < k; ++i) {
    const std::size_t j = i + 1 == k ? 0 : i + 1;
    if (sg[i] <= 0) out.push_back(P[i]);
    if ((sg[i] < 0 && sg[j] > 0) || (sg[i] > 0 && sg[j] < 0)) {
      Rational t = s[i] / (s[i] - s[j]);
      out.push_back(Pt{P[i].x + t * (P[j].x - P[i].x), P[i].y + t * (P[j].y - P[i].y)});
    }
  }
  dedupe_cyclic(out);
  rotate_to_lowest(out);
  return out;
}

Polygon clip_all(Polygon P, const QMatrix& A, const QVector& b) {
  for (Eigen::Index i = 0; i < A.rows() && !P.empty(); ++i) {
    const Rational& ax = A(i, 0);
    const Rational& ay = A(i, 1);
    if (sgn(ax) == 0 && sgn(ay) == 0) {
      if (sgn(b(i)) < 0) return {};
      continue;
    }
    const Pt& v = P[support_index(P, ax, ay)];
    if (ax * v.x + ay * v.y <= b(i)) continue;  // redundant for the current polygon
    P = clip(P, ax, ay, b(i));
  }
  return P;
}

namespace {

/// Upper bound on d·x over {A x <= b} for an axis direction d, from the two row normals
/// that bracket d in angle (d = λ a_i + μ a_j with λ, μ >= 0 gives d·x <= λ b_i + μ b_j).
/// `rx(i)`, `ry(i)` give row i's normal in the frame where d points along +x.
/// Returns false if no such pair exists (the normals miss an open half-plane around d).
template <class RX, class RY>
bool axis_bound(const QMatrix& A, const QVector& b, RX rx, RY ry, Rational& bound) {
  std::ptrdiff_t parallel = -1, after = -1, before = -1;
  Rational best_parallel;
  for (Eigen::Index i = 0; i < A.rows(); ++i) {
    const Rational x = rx(i), y = ry(i);
    const int sx = sgn(x), sy = sgn(y);
    if (sx == 0 && sy == 0) continue;
    if (sy == 0 && sx > 0) {  // along d
      Rational v = b(i) / x;
      if (parallel < 0 || v < best_parallel) {
        parallel = i;
        best_parallel = v;
      }
      continue;
    }
    if (sy > 0) {  // angle in (0, π): keep the smallest angle
      if (after < 0 || compare_angle(x, y, rx(after), ry(after)) < 0) after = i;
    } else {       // angle in [π, 2π): keep the largest angle
      if (before < 0 || compare_angle(x, y, rx(before), ry(before)) > 0) before = i;
    }
  }
  if (parallel >= 0) {
    bound = best_parallel;
    return true;
  }
  if (after < 0 || before < 0) return false;
  const Rational r1x = rx(after), r1y = ry(after), r2x = rx(before), r2y = ry(before);
  const Rational det = r1x * r2y - r1y * r2x;
  if (sgn(det) >= 0) return false;  // the cone from `before` to `after` through d is >= π
  const Rational lambda = r2y / det, mu = -r1y / det;
  bound = lambda * b(after) + mu * b(before);
  return true;
}

}  // namespace

std::optional<Polygon> halfplane_intersection(const QMatrix& A, const QVector& b) {
  if (A.cols() != 2) throw std::invalid_argument("halfplane_intersection: A must have 2 columns");
  for (Eigen::Index i = 0; i < A.rows(); ++i)
    if (sgn(A(i, 0)) == 0 && sgn(A(i, 1)) == 0 && sgn(b(i)) < 0) return Polygon{};
  Rational xmax, xmin_neg, ymax, ymin_neg;
  // Frames: +x: (a_x, a_y); −x: (−a_x, −a_y); +y: (a_y, −a_x); −y: (−a_y, a_x).
  const bool ok = axis_bound(A, b, [&](Eigen::Index i) { return A(i, 0); }, [&](Eigen::Index i) { return A(i, 1); }, xmax) &&
                  axis_bound(A, b, [&](Eigen::Index i) { return Rational(-A(i, 0)); },
                             [&](Eigen::Index i) { return Rational(-A(i, 1)); }, xmin_neg) &&
                  axis_bound(A, b, [&](Eigen::Index i) { return A(i, 1); }, [&](Eigen::Index i) { return Rational(-A(i, 0)); }, ymax) &&
                  axis_bound(A, b, [&](Eigen::Index i) { return Rational(-A(i, 1)); }, [&](Eigen::Index i) { return A(i, 0); },
                             ymin_neg);
  if (!ok) return std::nullopt;
  const Rational xmin = -xmin_neg, ymin = -ymin_neg;
  if (xmin > xmax || ymin > ymax) return Polygon{};
  Polygon box = convex_hull({Pt{xmin, ymin}, Pt{xmax, ymin}, Pt{xmax, ymax}, Pt{xmin, ymax}});
  return clip_all(std::move(box), A, b);
}

Polygon minkowski_sum(const Polygon& P, const Polygon& Q) {
  if (P.empty() || Q.empty()) return {};
  const std::size_t kp = P.size(), kq = Q.size();
  if (kp == 1 || kq == 1) {
    const Polygon& big = kp == 1 ? Q : P;
    const Pt& t = kp == 1 ? P[0] : Q[0];
    Polygon out;
    out.reserve(big.size());
    for (const Pt& p : big) out.push_back(Pt{p.x + t.x, p.y + t.y});
    return out;
  }
  Polygon out;
  out.reserve(kp + kq);
  Pt cur{P[0].x + Q[0].x, P[0].y + Q[0].y};
  std::size_t i = 0, j = 0;
  Rational px, py, qx, qy;
  while (i < kp || j < kq) {
    out.push_back(cur);
    if (i < kp) {
      const Pt& a = P[i];
      const Pt& c = P[i + 1 == kp ? 0 : i + 1];
      px = c.x - a.x;
      py = c.y - a.y;
    }
    if (j < kq) {
      const Pt& a = Q[j];
      const Pt& c = Q[j + 1 == kq ? 0 : j + 1];
      qx = c.x - a.x;
      qy = c.y - a.y;
    }
    int cmp;
    if (i == kp)
      cmp = 1;
    else if (j == kq)
      cmp = -1;
    else
      cmp = compare_angle(px, py, qx, qy);
    if (cmp < 0) {
      cur.x += px;
      cur.y += py;
      ++i;
    } else if (cmp > 0) {
      cur.x += qx;
      cur.y += qy;
      ++j;
    } else {
      cur.x += px + qx;
      cur.y += py + qy;
      ++i;
      ++j;
    }
  }
  return out;
}

Rational twice_area(const Polygon& P) {
  Rational s = 0;
  const std::size_t k = P.size();
  if (k < 3) return s;
  for (std::size_t i = 1; i + 1 < k; ++i)
    s += (P[i].x - P[0].x) * (P[i + 1].y - P[0].y) - (P[i].y - P[0].y) * (P[i + 1].x - P[0].x);
  return s;
}

namespace {

inline Rational max_abs(const Rational& a, const Rational& b) {
  Rational x = abs(a), y = abs(b);
  return x < y ? y : x;
}

}  // namespace

void facets(const Polygon& P, QMatrix& A, QVector& b, Eigen::Index& n_eq) {
  const std::size_t k = P.size();
  if (k == 0) {
    A = QMatrix::Zero(1, 2);
    b.resize(1);
    b(0) = -1;
    n_eq = 0;
    return;
  }
  if (k == 1) {
    A = QMatrix::Zero(4, 2);
    b.resize(4);
    A(0, 0) = 1;
    b(0) = P[0].x;
    A(1, 0) = -1;
    b(1) = -P[0].x;
    A(2, 1) = 1;
    b(2) = P[0].y;
    A(3, 1) = -1;
    b(3) = -P[0].y;
    n_eq = 2;
    return;
  }
  if (k == 2) {
    // Affine hull: the line through p0, p1 (d = p1 − p0, d_y >= 0, and d_x > 0 if d_y = 0).
    const Pt& p0 = P[0];
    const Pt& p1 = P[1];
    const Rational dx = p1.x - p0.x, dy = p1.y - p0.y;
    A = QMatrix::Zero(4, 2);
    b.resize(4);
    n_eq = 1;
    if (sgn(dy) != 0) {
      // Normal (dy, −dx) scaled to pivot 1 in column 0: x − (dx/dy) y = p0.x − (dx/dy) p0.y.
      const Rational e1 = -dx / dy;
      A(0, 0) = 1;
      A(0, 1) = e1;
      b(0) = p0.x + e1 * p0.y;
      A(1, 0) = -1;
      A(1, 1) = -e1;
      b(1) = -b(0);
      // Facets relative to the line, normals reduced to zero in column 0: ±y.
      A(2, 1) = 1;
      b(2) = p1.y;
      A(3, 1) = -1;
      b(3) = -p0.y;
    } else {
      A(0, 1) = 1;
      b(0) = p0.y;
      A(1, 1) = -1;
      b(1) = -p0.y;
      A(2, 0) = 1;
      b(2) = p1.x;
      A(3, 0) = -1;
      b(3) = -p0.x;
    }
    return;
  }
  A.resize(static_cast<Eigen::Index>(k), 2);
  b.resize(static_cast<Eigen::Index>(k));
  n_eq = 0;
  for (std::size_t i = 0; i < k; ++i) {
    const Pt& p = P[i];
    const Pt& q = P[i + 1 == k ? 0 : i + 1];
    const Rational ex = q.x - p.x, ey = q.y - p.y;
    const Rational m = max_abs(ex, ey);
    const auto r = static_cast<Eigen::Index>(i);
    A(r, 0) = ey / m;  // outward normal of a counter-clockwise edge: (e_y, −e_x)
    A(r, 1) = -ex / m;
    b(r) = A(r, 0) * p.x + A(r, 1) * p.y;
  }
}

Polygon from_rows(const QMatrix& V) {
  Polygon P;
  P.reserve(static_cast<std::size_t>(V.rows()));
  for (Eigen::Index i = 0; i < V.rows(); ++i) P.push_back(Pt{V(i, 0), V(i, 1)});
  return P;
}

QMatrix to_rows(const Polygon& P) {
  QMatrix V(static_cast<Eigen::Index>(P.size()), 2);
  for (std::size_t i = 0; i < P.size(); ++i) {
    V(static_cast<Eigen::Index>(i), 0) = P[i].x;
    V(static_cast<Eigen::Index>(i), 1) = P[i].y;
  }
  return V;
}

}  // namespace tubecert::geometry_detail::planar
