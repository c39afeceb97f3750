// Exact planar kernel (see polygon2d.h). All predicates are exact sign tests on rationals.
#include "polygon2d.h"

#include <algorithm>
#include <stdexcept>
#include <string>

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

EdgeDirections edge_directions(const Polygon& P) {
  EdgeDirections E;
  const std::size_t k = P.size();
  E.x.resize(k);
  E.y.resize(k);
  Rational ex, ey;
  mpz_class d;
  for (std::size_t i = 0; i < k; ++i) {
    const Pt& p = P[i];
    const Pt& q = P[i + 1 == k ? 0 : i + 1];
    ex = q.x - p.x;
    ey = q.y - p.y;
    mpz_lcm(d.get_mpz_t(), ex.get_den_mpz_t(), ey.get_den_mpz_t());
    E.x[i] = ex.get_num() * (d / ex.get_den());
    E.y[i] = ey.get_num() * (d / ey.get_den());
  }
  return E;
}

std::size_t support_index(const Polygon& P, const EdgeDirections& E, const Rational& ax, const Rational& ay) {
  const std::size_t k = P.size();
  if (k == 0) throw std::invalid_argument("support_index: empty polygon");
  if (k == 1 || (sgn(ax) == 0 && sgn(ay) == 0)) return 0;
  // t = a rotated by +90°, as integers: (−a_y, a_x) · lcm(den).
  mpz_class d;
  mpz_lcm(d.get_mpz_t(), ax.get_den_mpz_t(), ay.get_den_mpz_t());
  const mpz_class tx = -(ay.get_num() * (d / ay.get_den()));
  const mpz_class ty = ax.get_num() * (d / ax.get_den());
  const int ht = (sgn(ty) < 0 || (sgn(ty) == 0 && sgn(tx) < 0)) ? 1 : 0;
  mpz_class c1, c2;
  std::size_t lo = 0, hi = k;
  while (lo < hi) {
    const std::size_t mid = (lo + hi) / 2;
    const mpz_class& ex = E.x[mid];
    const mpz_class& ey = E.y[mid];
    const int he = (sgn(ey) < 0 || (sgn(ey) == 0 && sgn(ex) < 0)) ? 1 : 0;
    bool le;  // angle(e) <= angle(t)
    if (he != ht) {
      le = he < ht;
    } else {
      c1 = ex * ty;
      c2 = ey * tx;
      le = c1 >= c2;  // cross(e, t) >= 0
    }
    if (le)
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

Polygon clip_lines(Polygon P, const std::vector<Line>& L) {
  for (const Line& l : L) {
    if (P.empty()) break;
    const Pt& v = P[support_index(P, l.ax, l.ay)];
    if (l.ax * v.x + l.ay * v.y <= l.b) continue;
    P = clip(P, l.ax, l.ay, l.b);
  }
  return P;
}

namespace {

/// Upper bound on d·x over the lines' set for an axis direction d, from the two normals
/// that bracket d in angle (d = λ a_i + μ a_j with λ, μ >= 0 gives d·x <= λ b_i + μ b_j).
/// `rot(l, x, y)` gives line l's normal in the frame where d points along +x.
/// Returns false if no such pair exists (the normals miss an open half-plane around d).
template <class Rot>
bool axis_bound(const std::vector<Line>& L, Rot rot, Rational& bound) {
  std::ptrdiff_t parallel = -1, after = -1, before = -1;
  Rational best_parallel, x, y, ax_, ay_, bx_, by_;
  for (std::size_t i = 0; i < L.size(); ++i) {
    rot(L[i], x, y);
    const int sx = sgn(x), sy = sgn(y);
    if (sx == 0 && sy == 0) continue;
    if (sy == 0 && sx > 0) {  // along d
      Rational v = L[i].b / x;
      if (parallel < 0 || v < best_parallel) {
        parallel = static_cast<std::ptrdiff_t>(i);
        best_parallel = v;
      }
      continue;
    }
    if (sy > 0) {  // angle in (0, π): keep the smallest angle
      if (after >= 0) rot(L[static_cast<std::size_t>(after)], ax_, ay_);
      if (after < 0 || compare_angle(x, y, ax_, ay_) < 0) after = static_cast<std::ptrdiff_t>(i);
    } else {  // angle in [π, 2π): keep the largest angle
      if (before >= 0) rot(L[static_cast<std::size_t>(before)], bx_, by_);
      if (before < 0 || compare_angle(x, y, bx_, by_) > 0) before = static_cast<std::ptrdiff_t>(i);
    }
  }
  if (parallel >= 0) {
    bound = best_parallel;
    return true;
  }
  if (after < 0 || before < 0) return false;
  const Line& la = L[static_cast<std::size_t>(after)];
  const Line& lb = L[static_cast<std::size_t>(before)];
  Rational r1x, r1y, r2x, r2y;
  rot(la, r1x, r1y);
  rot(lb, r2x, r2y);
  const Rational det = r1x * r2y - r1y * r2x;
  if (sgn(det) >= 0) return false;  // the cone from `before` to `after` through d is >= π
  const Rational lambda = r2y / det, mu = -r1y / det;
  bound = lambda * la.b + mu * lb.b;
  return true;
}

/// The robust path: a bounding box of the lines' set (or `container`), clipped by every line.
/// std::nullopt if no bounding box exists (normals not positively spanning).
std::optional<Polygon> clip_path(const std::vector<Line>& L, const Polygon* container) {
  if (container) return clip_lines(*container, L);
  Rational xmax, xmin_neg, ymax, ymin_neg;
  // Frames: +x: (a_x, a_y); −x: (−a_x, −a_y); +y: (a_y, −a_x); −y: (−a_y, a_x).
  const bool ok =
      axis_bound(L, [](const Line& l, Rational& x, Rational& y) { x = l.ax; y = l.ay; }, xmax) &&
      axis_bound(L, [](const Line& l, Rational& x, Rational& y) { x = -l.ax; y = -l.ay; }, xmin_neg) &&
      axis_bound(L, [](const Line& l, Rational& x, Rational& y) { x = l.ay; y = -l.ax; }, ymax) &&
      axis_bound(L, [](const Line& l, Rational& x, Rational& y) { x = -l.ay; y = l.ax; }, ymin_neg);
  if (!ok) return std::nullopt;
  const Rational xmin = -xmin_neg, ymin = -ymin_neg;
  if (xmin > xmax || ymin > ymax) return Polygon{};
  Polygon box = convex_hull({Pt{xmin, ymin}, Pt{xmax, ymin}, Pt{xmax, ymax}, Pt{xmin, ymax}});
  return clip_lines(std::move(box), L);
}

inline bool strictly_out(const Line& l, const Pt& p) { return l.ax * p.x + l.ay * p.y > l.b; }

/// Sign of cross(a_u, a_w): > 0 iff w's normal is less than π counter-clockwise from u's.
inline int turn(const Line& u, const Line& w) { return sgn(u.ax * w.ay - u.ay * w.ax); }

// ---- integer homogeneous arithmetic for the sorted-deque pass ---------------------------
// Rational arithmetic reduces every intermediate by a gcd, which dominates the cost. The
// deque pass instead works with integer lines A x + B y <= C (the rational line times the
// lcm of its denominators) and homogeneous integer points (X, Y, W), W > 0, where every
// predicate is a sign of an integer polynomial (no division, no gcd). Only the final
// vertices are converted back to reduced rationals.

struct ILine {
  mpz_class A, B, C;
};
struct IPt {
  mpz_class X, Y, W;  // the point (X/W, Y/W), W > 0
};

ILine to_integer(const Line& l) {
  mpz_class d;
  mpz_lcm(d.get_mpz_t(), l.ax.get_den_mpz_t(), l.ay.get_den_mpz_t());
  mpz_lcm(d.get_mpz_t(), d.get_mpz_t(), l.b.get_den_mpz_t());
  ILine out;
  out.A = l.ax.get_num() * (d / l.ax.get_den());
  out.B = l.ay.get_num() * (d / l.ay.get_den());
  out.C = l.b.get_num() * (d / l.b.get_den());
  mpz_class g;
  mpz_gcd(g.get_mpz_t(), out.A.get_mpz_t(), out.B.get_mpz_t());
  mpz_gcd(g.get_mpz_t(), g.get_mpz_t(), out.C.get_mpz_t());
  if (g > 1) {
    mpz_divexact(out.A.get_mpz_t(), out.A.get_mpz_t(), g.get_mpz_t());
    mpz_divexact(out.B.get_mpz_t(), out.B.get_mpz_t(), g.get_mpz_t());
    mpz_divexact(out.C.get_mpz_t(), out.C.get_mpz_t(), g.get_mpz_t());
  }
  return out;
}

struct Scratch {
  mpz_class t1, t2;
};

/// A X + B Y > C W.
inline bool strictly_out(const ILine& l, const IPt& p, Scratch& s) {
  s.t1 = l.A * p.X;
  s.t1 += l.B * p.Y;
  s.t2 = l.C * p.W;
  return s.t1 > s.t2;
}

inline int turn(const ILine& u, const ILine& w, Scratch& s) {
  s.t1 = u.A * w.B;
  s.t2 = u.B * w.A;
  return cmp(s.t1, s.t2);
}

/// Intersection point of two lines with turn(l1, l2) > 0 (so W > 0).
inline void meet(const ILine& l1, const ILine& l2, IPt& out) {
  out.W = l1.A * l2.B - l1.B * l2.A;
  out.X = l1.C * l2.B - l2.C * l1.B;
  out.Y = l1.A * l2.C - l2.A * l1.C;
}

/// Integer angle comparison of normals (A, B): sign of angle(u) − angle(w) in [0, 2π).
inline int compare_angle_int(const ILine& u, const ILine& w, Scratch& s) {
  const int hu = (sgn(u.B) < 0 || (sgn(u.B) == 0 && sgn(u.A) < 0)) ? 1 : 0;
  const int hw = (sgn(w.B) < 0 || (sgn(w.B) == 0 && sgn(w.A) < 0)) ? 1 : 0;
  if (hu != hw) return hu < hw ? -1 : 1;
  return -turn(u, w, s);
}

/// The certificate of a candidate polygon for ∩ lines (polygon2d.h, certify_halfplane_polygon):
/// V[j] are its vertices in counter-clockwise order, the edge V[j] → V[j+1] lying on line
/// edge[j] (as in the deque pass, where V[j] is the intersection of lines edge[j−1] and
/// edge[j]). L are the integer forms of the rational lines Lq. Returns the canonical polygon
/// if certified, std::nullopt otherwise.
std::optional<Polygon> certify_candidate(const std::vector<ILine>& L, const std::vector<Line>& Lq,
                                         const std::vector<IPt>& V, const std::vector<std::size_t>& edge,
                                         Scratch& s) {
  const std::size_t m = Lq.size();
  // Edge vectors (scaled by W_p W_q > 0); zero vectors are edges of zero length (a line
  // through a vertex): drop them, their lines are checked below like dropped lines.
  const std::size_t k0 = V.size();
  std::vector<mpz_class> dx(k0), dy(k0);
  std::vector<std::size_t> keep;
  keep.reserve(k0);
  for (std::size_t j = 0; j < k0; ++j) {
    const IPt& p = V[j];
    const IPt& q = V[j + 1 == k0 ? 0 : j + 1];
    dx[j] = q.X * p.W - p.X * q.W;
    dy[j] = q.Y * p.W - p.Y * q.W;
    if (sgn(dx[j]) != 0 || sgn(dy[j]) != 0) keep.push_back(j);
  }
  const std::size_t k = keep.size();
  if (k < 3) return std::nullopt;
  // Certificate: (1) each edge runs along its line's direction d = (−B, A) (the feasible
  // side on its left): A·dy − B·dx > 0; (2) strictly convex: consecutive edges turn left,
  // and they go round once (the edge angle wraps from [π, 2π) to [0, π) exactly once; left
  // turns alone also admit a star polygon winding twice, which the deque pass cannot produce
  // from lines sorted over one turn, but a caller's unsorted lines could).
  // After dropping zero edges the kept edges still join up (a zero edge has equal ends).
  const auto lower_half = [](const mpz_class& x, const mpz_class& y) { return sgn(y) > 0 || (sgn(y) == 0 && sgn(x) > 0); };
  std::size_t wraps = 0;
  for (std::size_t t = 0; t < k; ++t) {
    const std::size_t j = keep[t], j2 = keep[t + 1 == k ? 0 : t + 1];
    const ILine& l = L[edge[j]];
    s.t1 = l.A * dy[j];
    s.t2 = l.B * dx[j];
    if (s.t1 <= s.t2) return std::nullopt;
    s.t1 = dx[j] * dy[j2];
    s.t2 = dy[j] * dx[j2];
    if (s.t1 <= s.t2) return std::nullopt;
    if (!lower_half(dx[j], dy[j]) && lower_half(dx[j2], dy[j2])) ++wraps;
  }
  if (wraps != 1) return std::nullopt;
  Polygon P;
  P.reserve(k);
  for (std::size_t t = 0; t < k; ++t) {
    const IPt& p = V[keep[t]];
    Pt r{Rational(p.X, p.W), Rational(p.Y, p.W)};
    r.x.canonicalize();
    r.y.canonicalize();
    P.push_back(std::move(r));
  }
  // Rotate to the lowest vertex, with the edge directions alongside.
  std::size_t low = 0;
  for (std::size_t t = 1; t < k; ++t)
    if (P[t].y < P[low].y || (P[t].y == P[low].y && P[t].x < P[low].x)) low = t;
  std::rotate(P.begin(), P.begin() + static_cast<std::ptrdiff_t>(low), P.end());
  // (3) every line that is not an edge of positive length holds on P, so the intersection of
  // all lines is P exactly.
  std::vector<char> is_edge(m, 0);
  for (std::size_t j : keep) is_edge[edge[j]] = 1;
  bool all_edges = true;
  for (std::size_t i = 0; i < m && all_edges; ++i) all_edges = is_edge[i] != 0;
  if (!all_edges) {
    EdgeDirections E;
    E.x.resize(k);
    E.y.resize(k);
    for (std::size_t t = 0; t < k; ++t) {
      const std::size_t j = keep[(t + low) % k];
      E.x[t] = std::move(dx[j]);
      E.y[t] = std::move(dy[j]);
    }
    for (std::size_t i = 0; i < m; ++i) {
      if (is_edge[i]) continue;
      const Pt& v = P[support_index(P, E, Lq[i].ax, Lq[i].ay)];
      if (strictly_out(Lq[i], v)) return std::nullopt;
    }
  }
  return P;
}

/// The sorted-deque half-plane intersection with a certificate check of its output.
/// L are the integer forms of the rational lines Lq (same order). std::nullopt when it
/// cannot produce a certified full-dimensional polygon.
std::optional<Polygon> deque_path(const std::vector<ILine>& L, const std::vector<Line>& Lq) {
  const std::size_t m = Lq.size();
  if (m < 3) return std::nullopt;
  Scratch s;
  std::vector<std::size_t> dq(m);
  std::vector<IPt> pt(m);  // pt[j] = line dq[j−1] ∩ line dq[j], valid for head < j < tail
  std::size_t head = 0, tail = 0;
  for (std::size_t i = 0; i < m; ++i) {
    while (tail - head >= 2 && strictly_out(L[i], pt[tail - 1], s)) --tail;
    while (tail - head >= 2 && strictly_out(L[i], pt[head + 1], s)) ++head;
    if (tail - head >= 1) {
      if (turn(L[dq[tail - 1]], L[i], s) <= 0) return std::nullopt;
      meet(L[dq[tail - 1]], L[i], pt[tail]);
    }
    dq[tail++] = i;
  }
  while (tail - head >= 3 && strictly_out(L[dq[head]], pt[tail - 1], s)) --tail;
  while (tail - head >= 3 && strictly_out(L[dq[tail - 1]], pt[head + 1], s)) ++head;
  if (tail - head < 3) return std::nullopt;
  if (turn(L[dq[tail - 1]], L[dq[head]], s) <= 0) return std::nullopt;
  // Vertex j starts the edge on line edge[j].
  std::vector<IPt> V;
  std::vector<std::size_t> edge;
  V.reserve(tail - head);
  edge.reserve(tail - head);
  V.emplace_back();
  meet(L[dq[tail - 1]], L[dq[head]], V.back());
  edge.push_back(dq[head]);
  for (std::size_t j = head + 1; j < tail; ++j) {
    V.push_back(std::move(pt[j]));
    edge.push_back(dq[j]);
  }
  return certify_candidate(L, Lq, V, edge, s);
}

}  // namespace

Polygon sorted_halfplane_intersection(const std::vector<Line>& lines, const Polygon* container) {
  std::vector<ILine> L;
  L.reserve(lines.size());
  for (const Line& l : lines) L.push_back(to_integer(l));
  if (auto fast = deque_path(L, lines)) return std::move(*fast);
  auto slow = clip_path(lines, container);
  if (!slow) throw std::logic_error("sorted_halfplane_intersection: the lines do not bound a region");
  return std::move(*slow);
}

std::optional<Polygon> certify_halfplane_polygon(const std::vector<Line>& lines, const Polygon& vertices,
                                                 const std::vector<std::size_t>& edge_line) {
  if (vertices.size() != edge_line.size())
    throw std::invalid_argument("certify_halfplane_polygon: " + std::to_string(vertices.size()) +
                                " vertices but " + std::to_string(edge_line.size()) + " edge lines");
  for (std::size_t i : edge_line)
    if (i >= lines.size()) throw std::invalid_argument("certify_halfplane_polygon: edge line index out of range");
  std::vector<ILine> L;
  L.reserve(lines.size());
  for (const Line& l : lines) L.push_back(to_integer(l));
  const std::size_t k = vertices.size();
  std::vector<IPt> V(k);
  for (std::size_t j = 0; j < k; ++j) {
    const Pt& p = vertices[j];
    mpz_lcm(V[j].W.get_mpz_t(), p.x.get_den_mpz_t(), p.y.get_den_mpz_t());
    V[j].X = p.x.get_num() * (V[j].W / p.x.get_den());
    V[j].Y = p.y.get_num() * (V[j].W / p.y.get_den());
  }
  // Both end points of each edge on its line: true by construction in the deque pass, so it is
  // checked only here.
  Scratch s;
  for (std::size_t j = 0; j < k; ++j) {
    const ILine& l = L[edge_line[j]];
    for (const IPt* p : {&V[j], &V[j + 1 == k ? 0 : j + 1]}) {
      s.t1 = l.A * p->X;
      s.t1 += l.B * p->Y;
      s.t2 = l.C * p->W;
      if (s.t1 != s.t2) return std::nullopt;
    }
  }
  return certify_candidate(L, lines, V, edge_line, s);
}

std::optional<Polygon> halfplane_intersection(const QMatrix& A, const QVector& b) {
  if (A.cols() != 2) throw std::invalid_argument("halfplane_intersection: A must have 2 columns");
  std::vector<Line> Lq;
  std::vector<ILine> Li;
  Lq.reserve(static_cast<std::size_t>(A.rows()));
  Li.reserve(static_cast<std::size_t>(A.rows()));
  for (Eigen::Index i = 0; i < A.rows(); ++i) {
    if (sgn(A(i, 0)) == 0 && sgn(A(i, 1)) == 0) {
      if (sgn(b(i)) < 0) return Polygon{};
      continue;
    }
    Lq.push_back(Line{A(i, 0), A(i, 1), b(i)});
    Li.push_back(to_integer(Lq.back()));
  }
  Scratch s;
  std::vector<std::size_t> order(Lq.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::sort(order.begin(), order.end(),
            [&](std::size_t u, std::size_t w) { return compare_angle_int(Li[u], Li[w], s) < 0; });
  // Same direction: keep the tighter line. With (A2, B2) = t (A1, B1), t > 0, line 2 is
  // A1 x + B1 y <= C2 / t, so compare C2 |A1| with C1 |A2| (or with B when A = 0).
  std::vector<std::size_t> U;
  U.reserve(order.size());
  mpz_class l1, l2;
  for (std::size_t i : order) {
    if (!U.empty() && compare_angle_int(Li[U.back()], Li[i], s) == 0) {
      const ILine& u = Li[U.back()];
      const ILine& w = Li[i];
      const bool use_a = sgn(u.A) != 0;
      l1 = w.C * abs(use_a ? u.A : u.B);
      l2 = u.C * abs(use_a ? w.A : w.B);
      if (l1 < l2) U.back() = i;
      continue;
    }
    U.push_back(i);
  }
  // Bounded iff the normals positively span R²: every cyclic gap between consecutive normal
  // directions is < π.
  if (U.size() < 3) return std::nullopt;
  for (std::size_t t = 0; t < U.size(); ++t)
    if (turn(Li[U[t]], Li[U[t + 1 == U.size() ? 0 : t + 1]], s) <= 0) return std::nullopt;
  std::vector<Line> Sq;
  std::vector<ILine> Si;
  Sq.reserve(U.size());
  Si.reserve(U.size());
  for (std::size_t i : U) {
    Sq.push_back(std::move(Lq[i]));
    Si.push_back(std::move(Li[i]));
  }
  if (auto fast = deque_path(Si, Sq)) return fast;
  return clip_path(Sq, nullptr);
}

std::vector<Line> edge_lines(const Polygon& P, const EdgeDirections& E) {
  const std::size_t k = P.size();
  if (k < 3) throw std::invalid_argument("edge_lines: the polygon is not full-dimensional");
  std::vector<Line> L;
  L.reserve(k);
  for (std::size_t i = 0; i < k; ++i) {
    Line l{Rational(E.y[i]), Rational(-E.x[i]), Rational()};
    l.b = l.ax * P[i].x + l.ay * P[i].y;
    L.push_back(std::move(l));
  }
  return L;
}

std::vector<Line> merge_edge_lines(const std::vector<Line>& L1, const std::vector<Line>& L2) {
  // Edge lines of canonical polygons: normals (A, B) with edge directions (−B, A) at
  // increasing angles in [0, 2π). Merge on that key; equal directions keep the tighter line.
  std::vector<Line> out;
  out.reserve(L1.size() + L2.size());
  std::size_t i = 0, j = 0;
  while (i < L1.size() || j < L2.size()) {
    int c;
    if (i == L1.size())
      c = 1;
    else if (j == L2.size())
      c = -1;
    else
      c = compare_angle(Rational(-L1[i].ay), L1[i].ax, Rational(-L2[j].ay), L2[j].ax);
    if (c < 0) {
      out.push_back(L1[i++]);
    } else if (c > 0) {
      out.push_back(L2[j++]);
    } else {
      // Same direction: (A2, B2) = t (A1, B1), t > 0; line 2 reads A1 x + B1 y <= b2 / t.
      const Line& u = L1[i];
      const Line& w = L2[j];
      const Rational t = sgn(u.ax) != 0 ? w.ax / u.ax : w.ay / u.ay;
      out.push_back(w.b / t < u.b ? w : u);
      ++i;
      ++j;
    }
  }
  return out;
}

Polygon minkowski_sum(const Polygon& P, const Polygon& Q) {
  if (P.empty() || Q.empty()) return {};
  if (P.size() == 1 || Q.size() == 1) return minkowski_sum(P, EdgeDirections{}, Q, EdgeDirections{}, nullptr);
  return minkowski_sum(P, edge_directions(P), Q, edge_directions(Q), nullptr);
}

Polygon minkowski_sum(const Polygon& P, const EdgeDirections& EP, const Polygon& Q, const EdgeDirections& EQ,
                      EdgeDirections* out_edges) {
  if (out_edges) {
    out_edges->x.clear();
    out_edges->y.clear();
  }
  if (P.empty() || Q.empty()) return {};
  const std::size_t kp = P.size(), kq = Q.size();
  if (kp == 1 || kq == 1) {
    const Polygon& big = kp == 1 ? Q : P;
    const Pt& t = kp == 1 ? P[0] : Q[0];
    Polygon out;
    out.reserve(big.size());
    for (const Pt& p : big) out.push_back(Pt{p.x + t.x, p.y + t.y});
    if (out_edges) *out_edges = kp == 1 ? EQ : EP;
    return out;
  }
  // Walk both edge sequences in angular order (integer edge directions); each output vertex
  // is a sum P[i] + Q[j] of the current vertices (one rational addition per coordinate).
  Polygon out;
  out.reserve(kp + kq);
  std::size_t i = 0, j = 0;
  mpz_class c1, c2;
  while (i < kp || j < kq) {
    const Pt& p = P[i == kp ? 0 : i];
    const Pt& q = Q[j == kq ? 0 : j];
    out.push_back(Pt{p.x + q.x, p.y + q.y});
    int cmp;
    if (i == kp) {
      cmp = 1;
    } else if (j == kq) {
      cmp = -1;
    } else {
      const mpz_class &ux = EP.x[i], &uy = EP.y[i], &wx = EQ.x[j], &wy = EQ.y[j];
      const int hu = (sgn(uy) < 0 || (sgn(uy) == 0 && sgn(ux) < 0)) ? 1 : 0;
      const int hw = (sgn(wy) < 0 || (sgn(wy) == 0 && sgn(wx) < 0)) ? 1 : 0;
      if (hu != hw) {
        cmp = hu < hw ? -1 : 1;
      } else {
        c1 = ux * wy;
        c2 = uy * wx;
        cmp = c1 > c2 ? -1 : (c1 < c2 ? 1 : 0);
      }
    }
    if (out_edges) {
      // The result's edge has the direction of the edge taken (a positive multiple suffices).
      out_edges->x.push_back(cmp <= 0 ? EP.x[i] : EQ.x[j]);
      out_edges->y.push_back(cmp <= 0 ? EP.y[i] : EQ.y[j]);
    }
    if (cmp <= 0) ++i;
    if (cmp >= 0) ++j;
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
  Rational ex, ey, m;
  for (std::size_t i = 0; i < k; ++i) {
    const Pt& p = P[i];
    const Pt& q = P[i + 1 == k ? 0 : i + 1];
    ex = q.x - p.x;
    ey = q.y - p.y;
    // Outward normal of a counter-clockwise edge: (e_y, −e_x), scaled to max-norm 1 (one
    // component is then ±1 exactly, so only the other one and b need a division).
    const auto r = static_cast<Eigen::Index>(i);
    if (abs(ey) >= abs(ex)) {
      m = abs(ey);
      A(r, 0) = sgn(ey);
      A(r, 1) = -ex / m;
    } else {
      m = abs(ex);
      A(r, 0) = ey / m;
      A(r, 1) = -sgn(ex);
    }
    b(r) = (ey * p.x - ex * p.y) / m;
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
