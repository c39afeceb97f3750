// Polytope (polytope.h): canonical forms, queries and operations. Dimension 1 and 2 use the
// exact specialised kernels (intervals; polygon2d.h); dimension >= 3 uses the exact integer
// quickhull with its independent check (hull_nd.h) and polar vertex enumeration, with cddlib's
// double description in GMP rationals (cdd_backend.h) only as the fallback for lower-dimensional
// sets and inputs the check declines (docs/geometry.md).
#include "tubecert/geometry/polytope.h"

#include <algorithm>
#include <numeric>
#include <sstream>
#include <stdexcept>
#include <string>

#include "cdd_backend.h"
#include "hull_nd.h"
#include "polygon2d.h"
#include "polytope_impl.h"
#include "polytope_nd.h"
#include "tubecert/exact/linear_algebra.h"
#include "tubecert/geometry/lp.h"
#include "tubecert/limits.h"

namespace tubecert {

namespace pl = geometry_detail::planar;
using geometry_detail::affine_dimension;
using geometry_detail::canonical_h;
using geometry_detail::sorted_unique_rows;

namespace {

[[noreturn]] void misuse(const std::string& what) { throw std::invalid_argument(what); }

void require_dim(Eigen::Index got, Eigen::Index want, const char* op) {
  if (got != want)
    misuse(std::string("Polytope::") + op + ": dimension mismatch (" + std::to_string(got) + " vs " +
           std::to_string(want) + ")");
}

// GMP's arithmetic requires canonical operands (reduced, positive denominator), and
// mpq_class(p, q) does not reduce. Every number entering through the public API is
// canonicalised once (exact::canonical), so a caller's "2/4" cannot silently corrupt a result.

std::shared_ptr<Polytope::Impl> new_impl(Eigen::Index n) {
  auto p = std::make_shared<Polytope::Impl>();
  p->n = n;
  return p;
}

Rational dot_row(const QMatrix& M, Eigen::Index i, const QVector& x) {
  Rational s = 0;
  for (Eigen::Index j = 0; j < M.cols(); ++j) s += M(i, j) * x(j);
  return s;
}

/// [lo, hi] from 1-D rows a x <= b; returns false if empty. Throws if unbounded.
bool interval_from_rows(const QMatrix& A, const QVector& b, Rational& lo, Rational& hi) {
  bool has_lo = false, has_hi = false;
  for (Eigen::Index i = 0; i < A.rows(); ++i) {
    const int s = sgn(A(i, 0));
    if (s == 0) {
      if (sgn(b(i)) < 0) return false;
      continue;
    }
    Rational v = b(i) / A(i, 0);
    if (s > 0) {
      if (!has_hi || v < hi) hi = v;
      has_hi = true;
    } else {
      if (!has_lo || v > lo) lo = v;
      has_lo = true;
    }
  }
  if (!has_lo || !has_hi) misuse("Polytope::from_halfspaces: the set {A x <= b} is unbounded (only bounded polytopes are supported)");
  return lo <= hi;
}

QMatrix interval_vertices(const Rational& lo, const Rational& hi) {
  QMatrix V(lo == hi ? 1 : 2, 1);
  V(0, 0) = lo;
  if (lo != hi) V(1, 0) = hi;
  return V;
}

std::string polytope_in(Eigen::Index n) { return "a polytope in R^" + std::to_string(n); }

// The size limits of limits.h, on a canonical form as it is formed (before it is cached).
void check_vertex_form(const QMatrix& V, Eigen::Index n) {
  check_vertex_count(V.rows(), polytope_in(n));
  check_bit_length(max_bit_length(V), polytope_in(n) + "'s vertices");
}
void check_facet_form(const QMatrix& A, const QVector& b, Eigen::Index n_eq, Eigen::Index n) {
  check_facet_count(A.rows() - 2 * n_eq, polytope_in(n));
  check_bit_length(std::max(max_bit_length(A), max_bit_length(b)), polytope_in(n) + "'s inequalities");
}

/// Which H-representation to use for a membership-type test without forcing computation.
struct HView {
  const QMatrix* A;
  const QVector* b;
};

}  // namespace

// ---------------------------------------------------------------------------------------
// Impl: lazy canonical forms
// ---------------------------------------------------------------------------------------

void Polytope::Impl::install_v(QMatrix vertices, int affine_dim) {
  check_vertex_form(vertices, n);
  V = std::move(vertices);
  aff = affine_dim;
  std::call_once(v_once, [] {});
  v_ready.store(true, std::memory_order_release);
}

void Polytope::Impl::install_poly(pl::Polygon p) {
  QMatrix rows = pl::to_rows(p);
  check_vertex_form(rows, n);
  aff = p.size() >= 3 ? 2 : static_cast<int>(p.size()) - 1;
  V = std::move(rows);
  poly = std::move(p);
  std::call_once(v_once, [] {});
  v_ready.store(true, std::memory_order_release);
}

void Polytope::Impl::install_h(QMatrix A_, QVector b_, Eigen::Index n_eq_) {
  check_facet_form(A_, b_, n_eq_, n);
  A = std::move(A_);
  b = std::move(b_);
  n_eq = n_eq_;
  std::call_once(h_once, [] {});
  h_ready.store(true, std::memory_order_release);
}

void Polytope::Impl::ensure_v() {
  if (v_ready.load(std::memory_order_acquire)) return;
  std::call_once(v_once, [this] {
    compute_v();
    check_vertex_form(V, n);
    v_ready.store(true, std::memory_order_release);
  });
}

void Polytope::Impl::ensure_h() {
  if (h_ready.load(std::memory_order_acquire)) return;
  std::call_once(h_once, [this] {
    compute_h();
    check_facet_form(A, b, n_eq, n);
    h_ready.store(true, std::memory_order_release);
  });
}

void Polytope::Impl::ensure_homogeneous_vertices() {
  ensure_v();
  std::call_once(hv_once, [this] {
    const Eigen::Index k = V.rows();
    hv_X.resize(static_cast<std::size_t>(k * n));
    hv_W.resize(static_cast<std::size_t>(k));
    for (Eigen::Index i = 0; i < k; ++i) {
      mpz_class W = 1;
      for (Eigen::Index j = 0; j < n; ++j) mpz_lcm(W.get_mpz_t(), W.get_mpz_t(), V(i, j).get_den_mpz_t());
      for (Eigen::Index j = 0; j < n; ++j) hv_X[static_cast<std::size_t>(i * n + j)] = V(i, j).get_num() * (W / V(i, j).get_den());
      hv_W[static_cast<std::size_t>(i)] = std::move(W);
    }
  });
}

void Polytope::Impl::compute_v() {
  if (n == 0) {
    V.resize(0, 0);
    aff = -1;
    return;
  }
  if (n == 1) {
    Rational lo, hi;
    bool nonempty;
    if (has_src_v) {
      nonempty = src_V.rows() > 0;
      if (nonempty) {
        lo = hi = src_V(0, 0);
        for (Eigen::Index i = 1; i < src_V.rows(); ++i) {
          if (src_V(i, 0) < lo) lo = src_V(i, 0);
          if (src_V(i, 0) > hi) hi = src_V(i, 0);
        }
      }
    } else {
      nonempty = interval_from_rows(src_A, src_b, lo, hi);
    }
    if (!nonempty) {
      V.resize(0, 1);
      aff = -1;
    } else {
      V = interval_vertices(lo, hi);
      aff = lo == hi ? 0 : 1;
    }
    return;
  }
  if (n == 2) {
    pl::Polygon p;
    if (has_src_v) {
      p = pl::convex_hull(pl::from_rows(src_V));
    } else if (auto r = pl::halfplane_intersection(src_A, src_b)) {
      p = std::move(*r);
    } else {
      // Normals do not positively span R²: empty or unbounded; decide exactly with cddlib.
      auto cv = geometry_detail::cdd_h_to_v(src_A, src_b);
      if (cv.unbounded) misuse("Polytope::from_halfspaces: the set {A x <= b} is unbounded (only bounded polytopes are supported)");
      p = pl::convex_hull(pl::from_rows(cv.vertices));
    }
    aff = p.size() >= 3 ? 2 : static_cast<int>(p.size()) - 1;
    V = pl::to_rows(p);
    poly = std::move(p);
    return;
  }
  if (has_src_v) {
    if (src_V.rows() == 0) {
      V.resize(0, n);
      aff = -1;
      return;
    }
    ensure_h();
    if (has_hull_vertices) {
      V = hull_vertices;  // sorted (a subset of the sorted unique points)
      aff = static_cast<int>(n);
      return;
    }
    const QMatrix U = sorted_unique_rows(src_V);
    // A point is a vertex iff the equalities and the facets tight at it have rank n.
    std::vector<Eigen::Index> keep;
    for (Eigen::Index i = 0; i < U.rows(); ++i) {
      QMatrix act(A.rows(), n);
      Eigen::Index r = 0;
      for (Eigen::Index k = 0; k < n_eq; ++k) act.row(r++) = A.row(2 * k);
      const QVector u = U.row(i).transpose();
      for (Eigen::Index j = 2 * n_eq; j < A.rows(); ++j)
        if (dot_row(A, j, u) == b(j)) act.row(r++) = A.row(j);
      act.conservativeResize(r, n);
      if (geometry_detail::exact_rank(std::move(act)) == n) keep.push_back(i);
    }
    V.resize(static_cast<Eigen::Index>(keep.size()), n);
    for (std::size_t k = 0; k < keep.size(); ++k) V.row(static_cast<Eigen::Index>(k)) = U.row(keep[k]);
  } else if (auto cert = geometry_detail::certified_vertices(src_A, src_b)) {
    V = sorted_unique_rows(*cert);  // floating-point proposal, proven exactly
  } else {
    auto cv = geometry_detail::cdd_h_to_v(src_A, src_b);
    if (cv.unbounded) misuse("Polytope::from_halfspaces: the set {A x <= b} is unbounded (only bounded polytopes are supported)");
    V = sorted_unique_rows(cv.vertices);
  }
  aff = affine_dimension(V);
}

void Polytope::Impl::compute_h() {
  auto empty_row = [this] {
    A = QMatrix::Zero(1, n);
    b.resize(1);
    b(0) = -1;
    n_eq = 0;
  };
  if (n == 0) {
    empty_row();
    return;
  }
  if (n == 1) {
    ensure_v();
    if (V.rows() == 0) {
      empty_row();
      return;
    }
    const Rational lo = V(0, 0), hi = V(V.rows() - 1, 0);
    A.resize(2, 1);
    b.resize(2);
    A(0, 0) = 1;
    b(0) = hi;
    A(1, 0) = -1;
    b(1) = -lo;
    n_eq = lo == hi ? 1 : 0;
    return;
  }
  if (n == 2) {
    ensure_v();
    pl::facets(poly, A, b, n_eq);
    return;
  }
  QMatrix pts;
  const bool from_source = has_src_v && !v_ready.load(std::memory_order_acquire);
  if (from_source) {
    pts = sorted_unique_rows(src_V);
  } else {
    ensure_v();
    pts = V;
  }
  if (pts.rows() == 0) {
    empty_row();
    return;
  }
  if (auto cert = geometry_detail::certified_hull(pts)) {
    // Full-dimensional: floating-point proposal, proven exactly (hull_nd.h).
    canonical_h(cert->A, cert->b, QMatrix(0, n), QVector(0), A, b, n_eq);
    if (from_source) {
      hull_vertices.resize(static_cast<Eigen::Index>(cert->vertex_rows.size()), n);
      for (std::size_t r = 0; r < cert->vertex_rows.size(); ++r)
        hull_vertices.row(static_cast<Eigen::Index>(r)) = pts.row(cert->vertex_rows[r]);
      has_hull_vertices = true;
    }
    return;
  }
  auto f = geometry_detail::cdd_v_to_h(pts);
  canonical_h(f.A, f.b, std::move(f.E), std::move(f.f), A, b, n_eq);
}

// ---------------------------------------------------------------------------------------
// construction
// ---------------------------------------------------------------------------------------

Polytope::Polytope() : impl_(new_impl(0)) { impl_->install_v(QMatrix(0, 0), -1); }

Polytope::Polytope(std::shared_ptr<Impl> impl) : impl_(std::move(impl)) {}

Polytope Polytope::from_halfspaces(QMatrix A, QVector b) {
  if (A.cols() < 1) misuse("Polytope::from_halfspaces: A needs at least one column");
  if (b.size() != A.rows())
    misuse("Polytope::from_halfspaces: b has " + std::to_string(b.size()) + " entries, A has " +
           std::to_string(A.rows()) + " rows");
  auto p = new_impl(A.cols());
  p->has_src_h = true;
  p->src_A = exact::canonical(std::move(A));
  p->src_b = exact::canonical(std::move(b));
  p->ensure_v();  // decides emptiness and boundedness now (throws if unbounded)
  return Polytope(std::move(p));
}

Polytope Polytope::from_vertices(QMatrix V) {
  if (V.cols() < 1) misuse("Polytope::from_vertices: points need at least one coordinate");
  auto p = new_impl(V.cols());
  p->has_src_v = true;
  p->src_V = exact::canonical(std::move(V));
  if (p->n <= 2) p->ensure_v();
  return Polytope(std::move(p));
}

Polytope Polytope::box(const QVector& lo_in, const QVector& hi_in) {
  if (lo_in.size() != hi_in.size() || lo_in.size() < 1)
    misuse("Polytope::box: lo and hi must have the same, positive, size");
  const QVector lo = exact::canonical(lo_in), hi = exact::canonical(hi_in);
  const Eigen::Index n = lo.size();
  for (Eigen::Index j = 0; j < n; ++j)
    if (lo(j) > hi(j)) return empty(n);
  // Corners: every combination of the distinct endpoints.
  std::vector<Eigen::Index> free;
  for (Eigen::Index j = 0; j < n; ++j)
    if (lo(j) != hi(j)) free.push_back(j);
  const std::size_t count = std::size_t{1} << free.size();
  QMatrix V(static_cast<Eigen::Index>(count), n);
  for (std::size_t mask = 0; mask < count; ++mask) {
    const auto r = static_cast<Eigen::Index>(mask);
    V.row(r) = lo.transpose();
    for (std::size_t t = 0; t < free.size(); ++t)
      if (mask & (std::size_t{1} << t)) V(r, free[t]) = hi(free[t]);
  }
  if (n <= 2) return from_vertices(std::move(V));
  auto p = new_impl(n);
  const int aff = static_cast<int>(free.size());
  p->install_v(sorted_unique_rows(V), aff);
  QMatrix F(2 * static_cast<Eigen::Index>(free.size()), n), E(n - static_cast<Eigen::Index>(free.size()), n);
  QVector fb(F.rows()), ef(E.rows());
  F.setZero();
  E.setZero();
  Eigen::Index fr = 0, er = 0;
  for (Eigen::Index j = 0; j < n; ++j) {
    if (lo(j) == hi(j)) {
      E(er, j) = 1;
      ef(er++) = lo(j);
    } else {
      F(fr, j) = 1;
      fb(fr++) = hi(j);
      F(fr, j) = -1;
      fb(fr++) = -lo(j);
    }
  }
  QMatrix cA;
  QVector cb;
  Eigen::Index neq = 0;
  canonical_h(F, fb, std::move(E), std::move(ef), cA, cb, neq);
  p->install_h(std::move(cA), std::move(cb), neq);
  return Polytope(std::move(p));
}

Polytope Polytope::empty(Eigen::Index n) {
  if (n < 0) misuse("Polytope::empty: negative dimension");
  auto p = new_impl(n);
  p->install_v(QMatrix(0, n), -1);
  return Polytope(std::move(p));
}

Polytope Polytope::point(const QVector& x_in) {
  if (x_in.size() < 1) misuse("Polytope::point: the point needs at least one coordinate");
  const QVector x = exact::canonical(x_in);
  QMatrix V(1, x.size());
  V.row(0) = x.transpose();
  if (x.size() <= 2) return from_vertices(std::move(V));
  auto p = new_impl(x.size());
  p->install_v(std::move(V), 0);
  const Eigen::Index n = x.size();
  QMatrix A = QMatrix::Zero(2 * n, n);
  QVector b(2 * n);
  for (Eigen::Index j = 0; j < n; ++j) {
    A(2 * j, j) = 1;
    b(2 * j) = x(j);
    A(2 * j + 1, j) = -1;
    b(2 * j + 1) = -x(j);
  }
  p->install_h(std::move(A), std::move(b), n);
  return Polytope(std::move(p));
}

// ---------------------------------------------------------------------------------------
// representation
// ---------------------------------------------------------------------------------------

Eigen::Index Polytope::dim() const { return impl_->n; }

const QMatrix& Polytope::A() const {
  impl_->ensure_h();
  return impl_->A;
}

const QVector& Polytope::b() const {
  impl_->ensure_h();
  return impl_->b;
}

const QMatrix& Polytope::vertices() const {
  impl_->ensure_v();
  return impl_->V;
}

Eigen::Index Polytope::num_vertices() const { return vertices().rows(); }

Eigen::Index Polytope::num_facets() const {
  if (is_empty()) return 0;
  impl_->ensure_h();
  return impl_->A.rows() - 2 * impl_->n_eq;
}

Eigen::Index Polytope::num_equalities() const {
  impl_->ensure_h();
  return impl_->n_eq;
}

std::pair<QMatrix, QVector> Polytope::affine_hull() const {
  const Eigen::Index n = dim();
  if (is_empty()) {
    QVector f(1);
    f(0) = -1;
    return {QMatrix::Zero(1, n), f};
  }
  impl_->ensure_h();
  QMatrix E(impl_->n_eq, n);
  QVector f(impl_->n_eq);
  for (Eigen::Index k = 0; k < impl_->n_eq; ++k) {
    E.row(k) = impl_->A.row(2 * k);
    f(k) = impl_->b(2 * k);
  }
  return {E, f};
}

// ---------------------------------------------------------------------------------------
// queries
// ---------------------------------------------------------------------------------------

bool Polytope::is_empty() const { return vertices().rows() == 0; }

bool Polytope::is_full_dimensional() const { return affine_dim() == static_cast<int>(dim()); }

int Polytope::affine_dim() const {
  impl_->ensure_v();
  return impl_->aff;
}

namespace {

/// (h_P(a), index of a maximising vertex) for a non-empty P.
std::pair<Rational, Eigen::Index> support_of(Polytope::Impl& P, const QVector& a) {
  if (P.n == 2) {
    const std::size_t i = P.poly.size() < 4 ? pl::support_index(P.poly, a(0), a(1))
                                            : pl::support_index(P.poly, P.edge_dirs(), a(0), a(1));
    return {a(0) * P.poly[i].x + a(1) * P.poly[i].y, static_cast<Eigen::Index>(i)};
  }
  if (P.n >= 3 && P.V.rows() > 1) {
    // Integer arithmetic: with a = a' / L (a' integer) and v_i = X_i / W_i, compare
    // (a'·X_i) / W_i across vertices by cross-multiplication; no gcd until the result.
    P.ensure_homogeneous_vertices();
    const Eigen::Index n = P.n, k = P.V.rows();
    mpz_class L = 1;
    for (Eigen::Index j = 0; j < n; ++j) mpz_lcm(L.get_mpz_t(), L.get_mpz_t(), a(j).get_den_mpz_t());
    std::vector<mpz_class> ai(static_cast<std::size_t>(n));
    for (Eigen::Index j = 0; j < n; ++j) ai[static_cast<std::size_t>(j)] = a(j).get_num() * (L / a(j).get_den());
    mpz_class best_num, num, t, l, r;
    Eigen::Index best = -1;
    for (Eigen::Index i = 0; i < k; ++i) {
      num = 0;
      for (Eigen::Index j = 0; j < n; ++j) {
        t = ai[static_cast<std::size_t>(j)] * P.hv_X[static_cast<std::size_t>(i * n + j)];
        num += t;
      }
      if (best >= 0) {
        l = num * P.hv_W[static_cast<std::size_t>(best)];
        r = best_num * P.hv_W[static_cast<std::size_t>(i)];
        if (l <= r) continue;
      }
      best = i;
      best_num = num;
    }
    return {dot_row(P.V, best, a), best};
  }
  Eigen::Index best = 0;
  Rational bestv = dot_row(P.V, 0, a);
  for (Eigen::Index i = 1; i < P.V.rows(); ++i) {
    Rational v = dot_row(P.V, i, a);
    if (v > bestv) {
      bestv = std::move(v);
      best = i;
    }
  }
  return {bestv, best};
}

/// Canonical H if ready, else the source H if any, else compute the canonical one.
HView h_view(Polytope::Impl& P) {
  if (P.h_ready.load(std::memory_order_acquire)) return {&P.A, &P.b};
  if (P.has_src_h) return {&P.src_A, &P.src_b};
  P.ensure_h();
  return {&P.A, &P.b};
}

}  // namespace

Rational Polytope::support(const QVector& a) const {
  require_dim(a.size(), dim(), "support");
  if (is_empty()) misuse("Polytope::support: the support function of the empty set is -infinity");
  return support_of(*impl_, exact::canonical(a)).first;
}

QVector Polytope::support_vertex(const QVector& a) const {
  require_dim(a.size(), dim(), "support_vertex");
  if (is_empty()) misuse("Polytope::support_vertex: the empty set has no vertex");
  return impl_->V.row(support_of(*impl_, exact::canonical(a)).second).transpose();
}

bool Polytope::contains(const QVector& x_in) const {
  require_dim(x_in.size(), dim(), "contains");
  if (is_empty()) return false;
  const QVector x = exact::canonical(x_in);
  const HView h = h_view(*impl_);
  for (Eigen::Index i = 0; i < h.A->rows(); ++i)
    if (dot_row(*h.A, i, x) > (*h.b)(i)) return false;
  return true;
}

bool Polytope::contains(const Polytope& other) const {
  require_dim(other.dim(), dim(), "contains");
  if (other.is_empty()) return true;
  if (is_empty()) return false;
  const HView h = h_view(*impl_);
  QVector a(dim());
  for (Eigen::Index i = 0; i < h.A->rows(); ++i) {
    a = h.A->row(i).transpose();
    if (support_of(*other.impl_, a).first > (*h.b)(i)) return false;
  }
  return true;
}

ContainmentMargin Polytope::containment_margin(const Polytope& inner) const {
  require_dim(inner.dim(), dim(), "containment_margin");
  ContainmentMargin out;
  if (inner.is_empty()) {
    out.holds = true;
    out.margin = 0;
    out.row = -1;
    return out;
  }
  const QMatrix& A = this->A();
  const QVector& b = this->b();
  QVector a(dim());
  for (Eigen::Index i = 0; i < A.rows(); ++i) {
    a = A.row(i).transpose();
    auto [h, idx] = support_of(*inner.impl_, a);
    Rational m = b(i) - h;
    if (out.row < 0 || m < out.margin) {
      out.margin = std::move(m);
      out.row = i;
      out.witness = inner.impl_->V.row(idx).transpose();
    }
  }
  out.holds = sgn(out.margin) >= 0;
  return out;
}

bool Polytope::operator==(const Polytope& other) const {
  if (dim() != other.dim()) return false;
  const QMatrix& V1 = vertices();
  const QMatrix& V2 = other.vertices();
  if (V1.rows() != V2.rows()) return false;
  for (Eigen::Index i = 0; i < V1.rows(); ++i)
    for (Eigen::Index j = 0; j < V1.cols(); ++j)
      if (V1(i, j) != V2(i, j)) return false;
  return true;
}

Rational Polytope::volume() const {
  const Eigen::Index n = dim();
  if (n == 0 || !is_full_dimensional()) return 0;
  if (n == 1) return impl_->V(1, 0) - impl_->V(0, 0);
  Impl& I = *impl_;
  std::call_once(I.vol_once, [&] {
    I.volume = n == 2 ? pl::twice_area(I.poly) / 2 : geometry_detail::volume_nd(vertices(), A(), b());
  });
  return I.volume;
}

std::pair<QVector, QVector> Polytope::bounding_box() const {
  if (is_empty()) misuse("Polytope::bounding_box: the set is empty");
  const QMatrix& V = impl_->V;
  QVector lo = V.row(0).transpose(), hi = lo;
  for (Eigen::Index i = 1; i < V.rows(); ++i)
    for (Eigen::Index j = 0; j < V.cols(); ++j) {
      if (V(i, j) < lo(j)) lo(j) = V(i, j);
      if (V(i, j) > hi(j)) hi(j) = V(i, j);
    }
  return {lo, hi};
}

QVector Polytope::interior_point() const {
  if (is_empty()) misuse("Polytope::interior_point: the set is empty");
  const QMatrix& V = impl_->V;
  QVector c = QVector::Zero(V.cols());
  for (Eigen::Index i = 0; i < V.rows(); ++i) c += V.row(i).transpose();
  return c / Rational(static_cast<long>(V.rows()));
}

std::pair<QVector, Rational> Polytope::chebyshev_center() const {
  if (is_empty()) misuse("Polytope::chebyshev_center: the set is empty");
  if (!is_full_dimensional()) return {interior_point(), Rational(0)};
  const QMatrix& A = this->A();
  const QVector& b = this->b();
  const Eigen::Index n = dim();
  // Variables (c, r): a_iᵀc + ‖a_i‖₁ r <= b_i  ⇔  c + r[−1,1]ⁿ ⊆ {a_iᵀx <= b_i}.
  QMatrix L(A.rows(), n + 1);
  for (Eigen::Index i = 0; i < A.rows(); ++i) {
    Rational norm1 = 0;
    for (Eigen::Index j = 0; j < n; ++j) {
      L(i, j) = A(i, j);
      norm1 += abs(A(i, j));
    }
    L(i, n) = norm1;
  }
  QVector c = QVector::Zero(n + 1);
  c(n) = 1;
  LpResult r = lp_maximize(L, b, c);
  if (!r.optimal()) throw std::logic_error("Polytope::chebyshev_center: LP not optimal for a bounded non-empty set");
  return {r.x.head(n), r.x(n)};
}

// ---------------------------------------------------------------------------------------
// operations
// ---------------------------------------------------------------------------------------


namespace {

/// A Polytope from rows whose set is known to be bounded or empty (no check is needed).
/// n <= 2 is computed at once (cheap); higher dimensions lazily.
Polytope from_trusted_rows(Eigen::Index n, QMatrix A, QVector b) {
  auto p = new_impl(n);
  p->has_src_h = true;
  p->src_A = std::move(A);
  p->src_b = std::move(b);
  if (n <= 2) p->ensure_v();
  return PolytopeAccess::wrap(std::move(p));
}

Polytope from_polygon(pl::Polygon poly) {
  auto p = new_impl(2);
  p->install_poly(std::move(poly));
  return PolytopeAccess::wrap(std::move(p));
}

Polytope from_interval(bool nonempty, const Rational& lo, const Rational& hi) {
  if (!nonempty || lo > hi) return Polytope::empty(1);
  auto p = new_impl(1);
  p->install_v(interval_vertices(lo, hi), lo == hi ? 0 : 1);
  return PolytopeAccess::wrap(std::move(p));
}

/// Stacks two row blocks.
void stack(const QMatrix& A1, const QVector& b1, const QMatrix& A2, const QVector& b2, QMatrix& A, QVector& b) {
  A.resize(A1.rows() + A2.rows(), A1.cols());
  b.resize(A1.rows() + A2.rows());
  if (A1.rows() > 0) {
    A.topRows(A1.rows()) = A1;
    b.head(A1.rows()) = b1;
  }
  if (A2.rows() > 0) {
    A.bottomRows(A2.rows()) = A2;
    b.tail(A2.rows()) = b2;
  }
}

}  // namespace

Polytope Polytope::intersect(const Polytope& other) const {
  require_dim(other.dim(), dim(), "intersect");
  if (is_empty() || other.is_empty()) return empty(dim());
  if (dim() == 2) {
    if (impl_->poly.size() >= 3 && other.impl_->poly.size() >= 3) {
      // Both full-dimensional: merge the two sorted facet sequences, then one sorted pass.
      const auto lines = pl::merge_edge_lines(pl::edge_lines(impl_->poly, impl_->edge_dirs()),
                                              pl::edge_lines(other.impl_->poly, other.impl_->edge_dirs()));
      return from_polygon(pl::sorted_halfplane_intersection(lines, &impl_->poly));
    }
    // Clip the polygon with more vertices by the other's facets.
    const bool this_larger = impl_->poly.size() >= other.impl_->poly.size();
    const Polytope& big = this_larger ? *this : other;
    const Polytope& small = this_larger ? other : *this;
    return from_polygon(pl::clip_all(big.impl_->poly, small.A(), small.b()));
  }
  if (dim() == 1) {
    const Rational lo = std::max(impl_->V(0, 0), other.impl_->V(0, 0));
    const Rational hi = std::min(impl_->V(impl_->V.rows() - 1, 0), other.impl_->V(other.impl_->V.rows() - 1, 0));
    return from_interval(true, lo, hi);
  }
  const HView h1 = h_view(*impl_), h2 = h_view(*other.impl_);
  QMatrix A;
  QVector b;
  stack(*h1.A, *h1.b, *h2.A, *h2.b, A, b);
  return from_trusted_rows(dim(), std::move(A), std::move(b));
}

Polytope Polytope::intersect_halfspaces(const QMatrix& A_in, const QVector& b_in) const {
  require_dim(A_in.cols(), dim(), "intersect_halfspaces");
  if (b_in.size() != A_in.rows()) misuse("Polytope::intersect_halfspaces: b and A have different numbers of rows");
  if (is_empty()) return empty(dim());
  const QMatrix A = exact::canonical(A_in);
  const QVector b = exact::canonical(b_in);
  if (dim() == 2) return from_polygon(pl::clip_all(impl_->poly, A, b));
  QMatrix S;
  QVector t;
  const HView h = h_view(*impl_);
  stack(*h.A, *h.b, A, b, S, t);
  return from_trusted_rows(dim(), std::move(S), std::move(t));
}

Polytope Polytope::hull(const Polytope& other) const {
  require_dim(other.dim(), dim(), "hull");
  if (is_empty()) return other;
  if (other.is_empty()) return *this;
  const QMatrix& V1 = vertices();
  const QMatrix& V2 = other.vertices();
  QMatrix V(V1.rows() + V2.rows(), dim());
  V.topRows(V1.rows()) = V1;
  V.bottomRows(V2.rows()) = V2;
  return from_vertices(std::move(V));
}

Polytope Polytope::minkowski_sum(const Polytope& other) const {
  require_dim(other.dim(), dim(), "minkowski_sum");
  if (is_empty() || other.is_empty()) return empty(dim());
  if (dim() == 2) {
    if (impl_->poly.size() == 1 || other.impl_->poly.size() == 1)
      return from_polygon(pl::minkowski_sum(impl_->poly, other.impl_->poly));
    pl::EdgeDirections E;
    pl::Polygon sum = pl::minkowski_sum(impl_->poly, impl_->edge_dirs(), other.impl_->poly, other.impl_->edge_dirs(), &E);
    auto p = new_impl(2);
    const bool full = sum.size() >= 3;
    p->install_poly(std::move(sum));
    if (full) p->install_edges(std::move(E));
    return Polytope(std::move(p));
  }
  const QMatrix& V1 = vertices();
  const QMatrix& V2 = other.vertices();
  if (dim() == 1) return from_interval(true, V1(0, 0) + V2(0, 0), V1(V1.rows() - 1, 0) + V2(V2.rows() - 1, 0));
  QMatrix V(V1.rows() * V2.rows(), dim());
  Eigen::Index r = 0;
  for (Eigen::Index i = 0; i < V1.rows(); ++i)
    for (Eigen::Index j = 0; j < V2.rows(); ++j) V.row(r++) = V1.row(i) + V2.row(j);
  return from_vertices(std::move(V));
}

Polytope Polytope::pontryagin_difference(const Polytope& other) const {
  require_dim(other.dim(), dim(), "pontryagin_difference");
  if (other.is_empty()) misuse("Polytope::pontryagin_difference: P ⊖ ∅ is the whole space (unbounded)");
  if (is_empty()) return empty(dim());
  if (dim() == 2 && impl_->poly.size() >= 3) {
    // P's edge lines are sorted by angle: b_i − h_Q(a_i), then one O(m) sorted pass.
    std::vector<pl::Line> lines = pl::edge_lines(impl_->poly, impl_->edge_dirs());
    QVector a(2);
    for (auto& l : lines) {
      a(0) = l.ax;
      a(1) = l.ay;
      l.b -= support_of(*other.impl_, a).first;
    }
    return from_polygon(pl::sorted_halfplane_intersection(lines, nullptr));
  }
  const QMatrix& A = this->A();
  const QVector& b = this->b();
  QVector bq(b.size());
  QVector a(dim());
  for (Eigen::Index i = 0; i < A.rows(); ++i) {
    a = A.row(i).transpose();
    bq(i) = b(i) - support_of(*other.impl_, a).first;
  }
  if (dim() == 2) {
    // Lower-dimensional P: P ⊖ Q ⊆ P − q for any q ∈ Q; clip that by the shifted rows.
    const pl::Pt& q = other.impl_->poly[0];
    pl::Polygon start = impl_->poly;
    for (auto& v : start) {
      v.x -= q.x;
      v.y -= q.y;
    }
    return from_polygon(pl::clip_all(std::move(start), A, bq));
  }
  if (dim() == 1) {
    const QMatrix& W = other.vertices();
    return from_interval(true, impl_->V(0, 0) - W(0, 0), impl_->V(impl_->V.rows() - 1, 0) - W(W.rows() - 1, 0));
  }
  return from_trusted_rows(dim(), A, std::move(bq));
}

Polytope Polytope::linear_map(const QMatrix& M_in) const {
  if (M_in.cols() != dim())
    misuse("Polytope::linear_map: M has " + std::to_string(M_in.cols()) + " columns, the set lives in R^" +
           std::to_string(dim()));
  if (M_in.rows() < 1) misuse("Polytope::linear_map: M needs at least one row");
  if (is_empty()) return empty(M_in.rows());
  const QMatrix M = exact::canonical(M_in);
  if (dim() == 2 && M.rows() == 2) {
    const Rational det = M(0, 0) * M(1, 1) - M(0, 1) * M(1, 0);
    if (sgn(det) != 0) {
      // An invertible map keeps the vertices extreme and their cyclic order (reversed if det < 0).
      pl::Polygon out;
      out.reserve(impl_->poly.size());
      for (const auto& v : impl_->poly)
        out.push_back(pl::Pt{M(0, 0) * v.x + M(0, 1) * v.y, M(1, 0) * v.x + M(1, 1) * v.y});
      if (sgn(det) < 0) std::reverse(out.begin(), out.end());
      pl::rotate_to_lowest(out);
      return from_polygon(std::move(out));
    }
  }
  const QMatrix& V = vertices();
  QMatrix W = V * M.transpose();
  return from_vertices(std::move(W));
}

Polytope Polytope::preimage(const QMatrix& M) const {
  if (M.rows() != dim())
    misuse("Polytope::preimage: M has " + std::to_string(M.rows()) + " rows, the set lives in R^" +
           std::to_string(dim()));
  if (M.cols() < 1) misuse("Polytope::preimage: M needs at least one column");
  if (is_empty()) return empty(M.cols());
  QMatrix AM = A() * exact::canonical(M);
  try {
    return from_halfspaces(std::move(AM), b());
  } catch (const std::invalid_argument&) {
    misuse("Polytope::preimage: {x : M x ∈ P} is unbounded (M has a non-trivial kernel meeting the preimage)");
  }
}

Polytope Polytope::project(const std::vector<int>& coords) const {
  const Eigen::Index n = dim();
  if (coords.empty()) misuse("Polytope::project: no coordinates given");
  std::vector<bool> used(static_cast<std::size_t>(n), false);
  for (int c : coords) {
    if (c < 0 || c >= n) misuse("Polytope::project: coordinate " + std::to_string(c) + " out of range");
    if (used[static_cast<std::size_t>(c)]) misuse("Polytope::project: coordinate " + std::to_string(c) + " repeated");
    used[static_cast<std::size_t>(c)] = true;
  }
  const auto k = static_cast<Eigen::Index>(coords.size());
  // Fourier–Motzkin for one eliminated coordinate of a set whose vertices are not known yet.
  if (k == n - 1 && !impl_->v_ready.load(std::memory_order_acquire) &&
      (impl_->has_src_h || impl_->h_ready.load(std::memory_order_acquire))) {
    const HView h = h_view(*impl_);
    Eigen::Index e = 0;
    while (used[static_cast<std::size_t>(e)]) ++e;
    const QMatrix& A = *h.A;
    const QVector& b = *h.b;
    std::vector<Eigen::Index> zero, pos, neg;
    for (Eigen::Index i = 0; i < A.rows(); ++i) {
      const int s = sgn(A(i, e));
      (s == 0 ? zero : s > 0 ? pos : neg).push_back(i);
    }
    // Rows scaled so that the eliminated coefficient is ±1; each pos/neg pair then sums to
    // a row free of x_e (a non-negative combination, so it is implied, and FM says the
    // implied rows describe the projection exactly).
    auto scaled = [&](Eigen::Index i, QVector& row, Rational& rhs) {
      const Rational c = abs(A(i, e));
      row.resize(k);
      for (Eigen::Index t = 0; t < k; ++t) row(t) = A(i, coords[static_cast<std::size_t>(t)]) / c;
      rhs = b(i) / c;
    };
    std::vector<QVector> prow(pos.size()), nrow(neg.size());
    std::vector<Rational> prhs(pos.size()), nrhs(neg.size());
    for (std::size_t t = 0; t < pos.size(); ++t) scaled(pos[t], prow[t], prhs[t]);
    for (std::size_t t = 0; t < neg.size(); ++t) scaled(neg[t], nrow[t], nrhs[t]);
    const auto rows = static_cast<Eigen::Index>(zero.size() + pos.size() * neg.size());
    QMatrix R(rows, k);
    QVector r(rows);
    Eigen::Index q = 0;
    for (Eigen::Index i : zero) {
      for (Eigen::Index t = 0; t < k; ++t) R(q, t) = A(i, coords[static_cast<std::size_t>(t)]);
      r(q++) = b(i);
    }
    for (std::size_t s = 0; s < pos.size(); ++s)
      for (std::size_t t = 0; t < neg.size(); ++t) {
        R.row(q) = (prow[s] + nrow[t]).transpose();
        r(q++) = prhs[s] + nrhs[t];
      }
    if (pos.empty() || neg.empty()) {
      // x_e is unbounded on one side: only possible for the empty set (the set is bounded).
      if (!is_empty()) throw std::logic_error("Polytope::project: bounded set with a one-sided coordinate");
      return empty(k);
    }
    return from_trusted_rows(k, std::move(R), std::move(r));
  }
  if (is_empty()) return empty(k);
  const QMatrix& V = vertices();
  QMatrix W(V.rows(), k);
  for (Eigen::Index t = 0; t < k; ++t) W.col(t) = V.col(coords[static_cast<std::size_t>(t)]);
  return from_vertices(std::move(W));
}

Polytope Polytope::scale(const Rational& s_in) const {
  const Eigen::Index n = dim();
  const Rational s = exact::canonical(s_in);
  if (is_empty()) return empty(n);
  if (sgn(s) == 0) return point(QVector::Zero(n));
  if (n == 2) {
    pl::Polygon out = impl_->poly;
    for (auto& v : out) {
      v.x *= s;
      v.y *= s;
    }
    if (sgn(s) < 0) pl::rotate_to_lowest(out);  // a point reflection keeps the orientation
    return from_polygon(std::move(out));
  }
  QMatrix V = vertices() * s;
  auto p = new_impl(n);
  if (sgn(s) > 0) {
    p->install_v(std::move(V), impl_->aff);
    if (impl_->h_ready.load(std::memory_order_acquire)) p->install_h(impl_->A, impl_->b * s, impl_->n_eq);
  } else {
    p->install_v(sorted_unique_rows(V), impl_->aff);
  }
  return Polytope(std::move(p));
}

Polytope Polytope::translate(const QVector& t_in) const {
  require_dim(t_in.size(), dim(), "translate");
  const Eigen::Index n = dim();
  const QVector t = exact::canonical(t_in);
  if (is_empty()) return empty(n);
  if (n == 2) {
    pl::Polygon out = impl_->poly;
    for (auto& v : out) {
      v.x += t(0);
      v.y += t(1);
    }
    return from_polygon(std::move(out));
  }
  QMatrix V = vertices();
  for (Eigen::Index i = 0; i < V.rows(); ++i) V.row(i) += t.transpose();
  auto p = new_impl(n);
  p->install_v(std::move(V), impl_->aff);
  if (impl_->h_ready.load(std::memory_order_acquire)) p->install_h(impl_->A, impl_->b + impl_->A * t, impl_->n_eq);
  return Polytope(std::move(p));
}

Polytope Polytope::remove_redundancy() const {
  impl_->ensure_v();
  impl_->ensure_h();
  return *this;
}

// ---------------------------------------------------------------------------------------
// export
// ---------------------------------------------------------------------------------------

std::string Polytope::to_mpt3(const std::string& name, bool exact) const {
  auto num = [exact](const Rational& q) { return exact ? to_exact_string(q) : to_decimal_string(q, 17); };
  auto block = [&](const QMatrix& M, const QVector& v, Eigen::Index from, Eigen::Index to, Eigen::Index step) {
    std::string s = "[";
    bool first_row = true;
    for (Eigen::Index i = from; i < to; i += step) {
      if (!first_row) s += "; ";
      first_row = false;
      for (Eigen::Index j = 0; j < M.cols(); ++j) s += num(M(i, j)) + ", ";
      s += num(v(i));
    }
    return s + "]";
  };
  const QMatrix& A = this->A();
  const QVector& b = this->b();
  const Eigen::Index neq = impl_->n_eq;
  std::string out = name + " = Polyhedron(";
  if (is_empty() || neq == 0) {
    out += "'H', " + block(A, b, 0, A.rows(), 1);
  } else {
    if (A.rows() > 2 * neq) out += "'H', " + block(A, b, 2 * neq, A.rows(), 1) + ", ";
    out += "'He', " + block(A, b, 0, 2 * neq, 2);
  }
  return out + ");";
}

Eigen::MatrixXd Polytope::A_double() const { return to_double(A()); }
Eigen::VectorXd Polytope::b_double() const { return to_double(b()); }
Eigen::MatrixXd Polytope::vertices_double() const { return to_double(vertices()); }

}  // namespace tubecert
