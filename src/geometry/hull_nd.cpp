// Exact vertex/facet enumeration in dimension >= 2 (hull_nd.h): quickhull in integer
// homogeneous arithmetic, facet enumeration of the polar for vertex enumeration.
#include "hull_nd.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <stdexcept>
#include <string>
#include <unordered_map>
#include <unordered_set>

#include "polytope_nd.h"
#include "tubecert/exact/linear_algebra.h"
#include "tubecert/geometry/lp.h"
#include "tubecert/limits.h"

namespace tubecert::geometry_detail {

namespace {

using exact::IntMatrix;
using exact::IntRow;
// Fraction-free (Bareiss) elimination: the one implementation in exact/linear_algebra.h.
using exact::bareiss_determinant;
using exact::bareiss_rank;

/// Divides a vector by the gcd of its entries (content), keeping signs.
void make_primitive(IntRow& v) {
  mpz_class g = 0;
  for (const auto& x : v) mpz_gcd(g.get_mpz_t(), g.get_mpz_t(), x.get_mpz_t());
  if (g > 1)
    for (auto& x : v) mpz_divexact(x.get_mpz_t(), x.get_mpz_t(), g.get_mpz_t());
}

/// Homogeneous integer coordinates [X_1..X_n, W] of each row of V (W > 0, v = X / W).
IntMatrix homogeneous_points(const QMatrix& V) {
  const Eigen::Index k = V.rows(), n = V.cols();
  IntMatrix P(static_cast<std::size_t>(k), IntRow(static_cast<std::size_t>(n + 1)));
  for (Eigen::Index i = 0; i < k; ++i) {
    mpz_class W = 1;
    for (Eigen::Index j = 0; j < n; ++j) mpz_lcm(W.get_mpz_t(), W.get_mpz_t(), V(i, j).get_den_mpz_t());
    auto& row = P[static_cast<std::size_t>(i)];
    for (Eigen::Index j = 0; j < n; ++j) row[static_cast<std::size_t>(j)] = V(i, j).get_num() * (W / V(i, j).get_den());
    row[static_cast<std::size_t>(n)] = W;
  }
  return P;
}

// ---- bit sets over the input points -------------------------------------------------------

using Bits = std::vector<std::uint64_t>;

inline void set_bit(Bits& s, std::size_t i) { s[i >> 6] |= std::uint64_t{1} << (i & 63); }
inline bool has_bit(const Bits& s, std::size_t i) { return (s[i >> 6] >> (i & 63)) & 1U; }
inline std::size_t count(const Bits& s) {
  std::size_t c = 0;
  for (auto w : s) c += static_cast<std::size_t>(__builtin_popcountll(w));
  return c;
}
inline Bits meet(const Bits& a, const Bits& b) {
  Bits r(a.size());
  for (std::size_t w = 0; w < a.size(); ++w) r[w] = a[w] & b[w];
  return r;
}

struct BitsHash {
  std::size_t operator()(const Bits& s) const {
    std::size_t h = 1469598103934665603ULL;
    for (auto w : s) h = (h ^ w) * 1099511628211ULL;
    return h;
  }
};

/// Verifies that `facets` (faces of dimension d−1 of a d-dimensional face) is the complete
/// facet list of that face, by the recursive ridge argument (see hull_nd.h): a non-empty set
/// S of true facets of a face F is complete iff for every R ∈ S the intersections R ∩ R'
/// (R' ∈ S) of dimension d−2 form the complete facet list of R. (If G ∉ S, some R ∈ S is
/// adjacent to G, and the ridge R ∩ G lies only in R and G, so R's list misses it.)
/// A face proven complete is remembered with its facet list; meeting it again in another
/// context, the list found there must be the same.
struct FaceChecker {
  const IntMatrix& P;
  std::unordered_map<Bits, std::vector<Bits>, BitsHash> verified;
  // The affine dimension of a point set depends on the set only: a ridge is met from both of
  // its facets and a lower face from every face above it, so each exact rank (Bareiss on the
  // points' big homogeneous integers, most of the check's time) is computed once.
  std::unordered_map<Bits, long, BitsHash> dims;

  long affine_dim(const Bits& s) {
    if (auto it = dims.find(s); it != dims.end()) return it->second;
    IntMatrix M;
    for (std::size_t i = 0; i < P.size(); ++i)
      if (has_bit(s, i)) M.push_back(P[i]);
    const long d = bareiss_rank(std::move(M)) - 1;
    dims.emplace(s, d);
    return d;
  }

  bool complete(long d, const std::vector<Bits>& facets) {
    if (d <= 0) return true;
    // The face lattice of a hull in many dimensions is large (a 12-D box has 4096 vertices):
    // its check reads the clock like the hull itself.
    if (time_limit_reached())
      check_time_limit("the check of an exact hull's face lattice (faces of dimension " + std::to_string(d) + ")",
                       "a polytope with fewer vertices and facets (a box in n states has 2^n vertices)");
    if (d == 1) return facets.size() == 2;  // a segment has its two end points
    // Point → facets through it, so that only facets sharing >= d−1 points are paired.
    const std::size_t F = facets.size();
    std::vector<std::vector<std::size_t>> pts(F);
    std::unordered_map<std::size_t, std::vector<std::size_t>> through;
    for (std::size_t a = 0; a < F; ++a)
      for (std::size_t w = 0; w < facets[a].size(); ++w)
        for (std::uint64_t word = facets[a][w]; word != 0; word &= word - 1) {
          const std::size_t i = w * 64 + static_cast<std::size_t>(__builtin_ctzll(word));
          pts[a].push_back(i);
          through[i].push_back(a);
        }
    std::vector<std::size_t> shared(F, 0), touched;
    for (std::size_t a = 0; a < F; ++a) {
      const Bits& R = facets[a];
      touched.clear();
      for (std::size_t i : pts[a])
        for (std::size_t b : through[i])
          if (b != a && shared[b]++ == 0) touched.push_back(b);
      std::vector<Bits> sub;
      for (std::size_t b : touched) {
        const bool enough = shared[b] >= static_cast<std::size_t>(d - 1);  // a (d−2)-face has >= d−1 points
        shared[b] = 0;
        if (!enough) continue;
        Bits X = meet(R, facets[b]);
        if (std::find(sub.begin(), sub.end(), X) != sub.end()) continue;
        if (affine_dim(X) != d - 2) continue;
        sub.push_back(std::move(X));
      }
      std::sort(sub.begin(), sub.end());
      if (auto it = verified.find(R); it != verified.end()) {
        if (it->second != sub) return false;
        continue;
      }
      if (sub.empty() || !complete(d - 1, sub)) return false;
      verified.emplace(R, std::move(sub));
    }
    return true;
  }
};

}  // namespace

namespace {

/// One simplex of the triangulated boundary during quickhull.
struct Simplex {
  std::vector<std::size_t> v;        // n point indices
  std::vector<std::size_t> nb;       // nb[i]: the simplex across the ridge without v[i]
  IntRow h;                          // [a_1..a_n, c]: a·x <= c inside, primitive
  std::vector<std::size_t> outside;  // points strictly beyond h assigned to this simplex
  bool alive = true;
};

/// Sign of a·x − c at the homogeneous point p = [X, W] (W > 0): > 0 beyond, 0 on, < 0 below.
int side(const IntRow& h, const IntRow& p, mpz_class& t, mpz_class& u) {
  const std::size_t n = p.size() - 1;
  t = 0;
  for (std::size_t j = 0; j < n; ++j) {
    u = h[j] * p[j];
    t += u;
  }
  u = h[n] * p[n];
  return cmp(t, u);
}

/// The value a·X − c·W (W times the signed distance-like a·x − c) at p = [X, W].
void side_value(const IntRow& h, const IntRow& p, mpz_class& out, mpz_class& u) {
  const std::size_t n = p.size() - 1;
  out = 0;
  for (std::size_t j = 0; j < n; ++j) {
    u = h[j] * p[j];
    out += u;
  }
  u = h[n] * p[n];
  out -= u;
}

/// Primitive hyperplane [a, c] through n homogeneous points (a·X = c·W on each), oriented so
/// that the interior point q is strictly below. Empty if the points are dependent or q lies on it.
IntRow hyperplane(const IntMatrix& P, const std::vector<std::size_t>& idx, const IntRow& q) {
  const std::size_t n = idx.size();
  IntRow h(n + 1);
  IntMatrix minor(n, IntRow(n));
  for (std::size_t j = 0; j <= n; ++j) {
    for (std::size_t i = 0; i < n; ++i) {
      std::size_t c = 0;
      for (std::size_t l = 0; l <= n; ++l)
        if (l != j) minor[i][c++] = P[idx[i]][l];
    }
    h[j] = bareiss_determinant(minor);
    if (j % 2 == 1) h[j] = -h[j];
  }
  // h·[X, W] = 0 on the points; as a x <= c: a = h[0..n), c = −h[n].
  h[n] = -h[n];
  make_primitive(h);
  mpz_class t, u;
  const int s = side(h, q, t, u);
  if (s == 0) return {};
  if (s > 0)
    for (auto& x : h) x = -x;
  return h;
}

/// Compares how far beyond h the points p and q lie: the sign of
/// (a·x_p − c) − (a·x_q − c), with a·x − c = side / W.
int compare_beyond(const IntRow& h, const IntRow& p, const IntRow& q) {
  const std::size_t n = p.size() - 1;
  mpz_class sp = 0, sq = 0, t;
  for (std::size_t j = 0; j < n; ++j) {
    sp += h[j] * p[j];
    sq += h[j] * q[j];
  }
  sp -= h[n] * p[n];
  sq -= h[n] * q[n];
  t = sp * q[n];
  mpz_class r = sq * p[n];
  return cmp(t, r);
}

}  // namespace

namespace {

/// The check of a claimed hull (hull_nd.h, certify_hull): P the homogeneous points, `used` the
/// indices (into P) of the points checked, N the dimension.
std::optional<CertifiedHull> certify(const IntMatrix& P, const std::vector<IntRow>& facets,
                                     const std::vector<std::size_t>& used, std::size_t N) {
  const auto n = static_cast<Eigen::Index>(N);
  mpz_class t1, t2;
  // Incidences over the checked points.
  IntMatrix PU;
  for (std::size_t i : used) PU.push_back(P[i]);
  const std::size_t words = (used.size() + 63) / 64;
  std::vector<Bits> bits(facets.size(), Bits(words, 0));
  for (std::size_t f = 0; f < facets.size(); ++f)
    for (std::size_t i = 0; i < used.size(); ++i) {
      const int sd = side(facets[f], PU[i], t1, t2);
      if (sd > 0) return std::nullopt;  // a point beyond a facet
      if (sd == 0) set_bit(bits[f], i);
    }
  // Independent consistency check of the face structure (hull_nd.h).
  FaceChecker checker{PU, {}, {}};
  if (!checker.complete(n, bits)) return std::nullopt;
  CertifiedHull H;
  const auto m = static_cast<Eigen::Index>(facets.size());
  H.A.resize(m, n);
  H.b.resize(m);
  for (Eigen::Index f = 0; f < m; ++f) {
    for (Eigen::Index j = 0; j < n; ++j) H.A(f, j) = Rational(facets[static_cast<std::size_t>(f)][static_cast<std::size_t>(j)]);
    H.b(f) = Rational(facets[static_cast<std::size_t>(f)][N]);
  }
  // Extreme points: the facets through the point meet only in that point.
  for (std::size_t i = 0; i < used.size(); ++i) {
    Bits X;
    std::size_t through = 0;
    for (std::size_t f = 0; f < facets.size(); ++f)
      if (has_bit(bits[f], i)) {
        X = through == 0 ? bits[f] : meet(X, bits[f]);
        ++through;
      }
    if (through >= N && count(X) == 1) H.vertex_rows.push_back(static_cast<Eigen::Index>(used[i]));
  }
  return H;
}

}  // namespace

std::optional<CertifiedHull> certify_hull(const QMatrix& V, const std::vector<IntFacet>& facets,
                                          const std::vector<Eigen::Index>& points) {
  const std::size_t N = static_cast<std::size_t>(V.cols());
  if (N < 2) throw std::invalid_argument("certify_hull: dimension must be >= 2");
  for (const IntFacet& f : facets)
    if (f.size() != N + 1)
      throw std::invalid_argument("certify_hull: a facet row has " + std::to_string(f.size()) +
                                  " entries, expected n + 1 = " + std::to_string(N + 1));
  std::vector<std::size_t> used;
  for (Eigen::Index i : points) {
    if (i < 0 || i >= V.rows()) throw std::invalid_argument("certify_hull: point index out of range");
    used.push_back(static_cast<std::size_t>(i));
  }
  return certify(homogeneous_points(V), facets, used, N);
}

bool face_structure_closed(const QMatrix& V, const std::vector<std::vector<Eigen::Index>>& facets, long d) {
  const IntMatrix P = homogeneous_points(V);
  const std::size_t words = (P.size() + 63) / 64;
  std::vector<Bits> bits;
  for (const auto& f : facets) {
    Bits s(words, 0);
    for (Eigen::Index i : f) {
      if (i < 0 || i >= V.rows()) throw std::invalid_argument("face_structure_closed: point index out of range");
      set_bit(s, static_cast<std::size_t>(i));
    }
    bits.push_back(std::move(s));
  }
  FaceChecker checker{P, {}, {}};
  return checker.complete(d, bits);
}

namespace {

// n + 1 affinely independent points of V, taken greedily (lexicographic extremes first, so that
// the simplex is not tiny); nullopt when V is not full-dimensional.
std::optional<std::vector<std::size_t>> initial_simplex(const QMatrix& V, const IntMatrix& P) {
  const std::size_t N = static_cast<std::size_t>(V.cols()), K = static_cast<std::size_t>(V.rows());
  std::vector<std::size_t> order(K);
  for (std::size_t i = 0; i < K; ++i) order[i] = i;
  {
    std::size_t lo = 0, hi = 0;
    for (std::size_t i = 1; i < K; ++i) {
      if (row_less(V, static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(lo))) lo = i;
      if (row_less(V, static_cast<Eigen::Index>(hi), static_cast<Eigen::Index>(i))) hi = i;
    }
    std::swap(order[0], order[lo]);
    const std::size_t hpos = static_cast<std::size_t>(std::find(order.begin(), order.end(), hi) - order.begin());
    std::swap(order[1], order[hpos]);
  }
  std::vector<std::size_t> simplex;
  IntMatrix B;
  for (std::size_t i : order) {
    B.push_back(P[i]);
    if (bareiss_rank(B) == static_cast<long>(B.size()))
      simplex.push_back(i);
    else
      B.pop_back();
    if (simplex.size() == N + 1) break;
  }
  if (simplex.size() != N + 1) return std::nullopt;
  return simplex;
}

// Quickhull over the homogeneous points P: the boundary as simplices (a triangulation of the
// facets) with their neighbours across each ridge, and the points still outside each.
class Quickhull {
 public:
  Quickhull(const IntMatrix& P, std::size_t N) : P_(P), N_(N) {}

  // The boundary of the initial simplex, its interior point q (the centroid) and the points
  // outside it; false when a hyperplane cannot be formed.
  bool start(const std::vector<std::size_t>& simplex) {
    const std::size_t N = N_;
    q_.assign(N + 1, mpz_class(0));
    {
      mpz_class L = 1;
      for (std::size_t i : simplex) mpz_lcm(L.get_mpz_t(), L.get_mpz_t(), P_[i][N].get_mpz_t());
      for (std::size_t i : simplex) {
        const mpz_class f = L / P_[i][N];
        for (std::size_t j = 0; j < N; ++j) q_[j] += P_[i][j] * f;
      }
      q_[N] = L * static_cast<unsigned long>(N + 1);
    }
    for (std::size_t i = 0; i <= N; ++i) {
      Simplex s;
      for (std::size_t j = 0; j <= N; ++j)
        if (j != i) s.v.push_back(simplex[j]);
      s.h = hyperplane(P_, s.v, q_);
      if (s.h.empty()) return false;
      s.nb.resize(N);
      F_.push_back(std::move(s));
    }
    // F[i] omits simplex[i]; its ridge without simplex[j] is shared with F[j].
    for (std::size_t i = 0; i <= N; ++i)
      for (std::size_t t = 0; t < N; ++t) {
        const std::size_t vj = F_[i].v[t];
        F_[i].nb[t] = static_cast<std::size_t>(std::find(simplex.begin(), simplex.end(), vj) - simplex.begin());
      }
    std::vector<char> in_simplex(P_.size(), 0);
    for (std::size_t i : simplex) in_simplex[i] = 1;
    for (std::size_t i = 0; i < P_.size(); ++i) {
      if (in_simplex[i]) continue;
      for (auto& s : F_)
        if (side(s.h, P_[i], t1_, t2_) > 0) {
          s.outside.push_back(i);
          break;
        }
    }
    return true;
  }

  // Adds points until none is outside; false on an inconsistent horizon (cannot happen). The
  // boundary can grow far beyond the facets the caller's limits allow (an n-D hull of many grid
  // points): its simplices are counted against --max-facets (each facet is one or more of them),
  // and the clock is read as the hull grows, not only when it is done.
  bool grow(Eigen::Index n, Eigen::Index k) {
    std::vector<std::size_t> work;
    for (std::size_t f = 0; f < F_.size(); ++f)
      if (!F_[f].outside.empty()) work.push_back(f);
    std::int64_t live = static_cast<std::int64_t>(F_.size());
    const std::string what = "the triangulated boundary of a convex hull in R^" + std::to_string(n) +
                             " being built (quickhull; each boundary simplex counted as a facet)";
    while (!work.empty()) {
      if (time_limit_reached())
        check_time_limit("an exact convex hull in R^" + std::to_string(n) + " of " + std::to_string(k) + " points");
      check_facet_count(live, what);
      const std::size_t f0 = work.back();
      work.pop_back();
      if (!F_[f0].alive || F_[f0].outside.empty()) continue;
      const std::int64_t added = add_farthest(f0, work);
      if (added == kInconsistent) return false;
      live += added;
    }
    return true;
  }

  // The distinct hyperplanes of the boundary simplices, and the points they use (sorted).
  void facets(std::vector<IntRow>& facets, std::vector<std::size_t>& used) const {
    std::vector<char> u(P_.size(), 0);
    for (const auto& s : F_)
      if (s.alive) {
        facets.push_back(s.h);
        for (std::size_t i : s.v) u[i] = 1;
      }
    std::sort(facets.begin(), facets.end());
    facets.erase(std::unique(facets.begin(), facets.end()), facets.end());
    for (std::size_t i = 0; i < P_.size(); ++i)
      if (u[i]) used.push_back(i);
  }

 private:
  static constexpr std::int64_t kInconsistent = std::numeric_limits<std::int64_t>::min();

  // The farthest point outside simplex f0 replaces the simplices it sees by the cone from it over
  // their horizon; the new simplices with outside points go on `work`. Returns the change in the
  // number of live simplices.
  std::int64_t add_farthest(std::size_t f0, std::vector<std::size_t>& work) {
    const std::size_t N = N_;
    std::vector<Simplex>& F = F_;
    const IntMatrix& P = P_;
    mpz_class& t1 = t1_;
    mpz_class& t2 = t2_;
    std::vector<int>& mark = mark_;
    // The farthest outside point.
    std::size_t p = F[f0].outside[0];
    for (std::size_t c : F[f0].outside)
      if (compare_beyond(F[f0].h, P[c], P[p]) > 0) p = c;
    // Visible simplices (strictly beyond), by search from f0.
    mark.assign(F.size(), 0);
    std::vector<std::size_t> visible{f0}, stack{f0};
    mark[f0] = 1;
    std::vector<std::pair<std::size_t, std::size_t>> horizon;  // (visible simplex, ridge index)
    while (!stack.empty()) {
      const std::size_t g = stack.back();
      stack.pop_back();
      for (std::size_t r = 0; r < N; ++r) {
        const std::size_t nb = F[g].nb[r];
        if (mark[nb] == 0) {
          mark[nb] = side(F[nb].h, P[p], t1, t2) > 0 ? 1 : 2;
          if (mark[nb] == 1) {
            visible.push_back(nb);
            stack.push_back(nb);
          }
        }
        if (mark[nb] == 2) horizon.emplace_back(g, r);
      }
    }
    // The cone from p over the horizon.
    std::map<std::vector<std::size_t>, std::pair<std::size_t, std::size_t>> open_ridges;
    std::vector<std::size_t> created;
    mpz_class sg, sn;
    for (auto [g, r] : horizon) {
      Simplex s;
      for (std::size_t t = 0; t < N; ++t)
        if (t != r) s.v.push_back(F[g].v[t]);
      s.v.push_back(p);
      s.nb.assign(N, 0);
      const std::size_t other = F[g].nb[r];
      // The hyperplanes through the horizon ridge form a pencil spanned by those of the visible
      // simplex g and its neighbour: h = s_g(p)·h_other − s_other(p)·h_g vanishes at p, and it is
      // oriented (q below) because s_g(p) > 0 >= s_other(p) and q is below both.
      side_value(F[g].h, P[p], sg, t1);
      side_value(F[other].h, P[p], sn, t1);
      s.h.resize(N + 1);
      for (std::size_t j = 0; j <= N; ++j) {
        s.h[j] = sg * F[other].h[j];
        t1 = sn * F[g].h[j];
        s.h[j] -= t1;
      }
      make_primitive(s.h);
      s.nb[N - 1] = other;  // across the horizon ridge (the ridge without p)
      const std::size_t id = F.size();
      for (std::size_t t = 0; t < N; ++t)
        if (F[other].nb[t] == g) F[other].nb[t] = id;
      // Ridges through p: match with the other new simplices.
      for (std::size_t t = 0; t + 1 < N; ++t) {
        std::vector<std::size_t> key;
        for (std::size_t l = 0; l < N; ++l)
          if (l != t) key.push_back(s.v[l]);
        std::sort(key.begin(), key.end());
        auto it = open_ridges.find(key);
        if (it == open_ridges.end()) {
          open_ridges.emplace(std::move(key), std::make_pair(id, t));
        } else {
          s.nb[t] = it->second.first;
          F[it->second.first].nb[it->second.second] = id;
          open_ridges.erase(it);
        }
      }
      F.push_back(std::move(s));
      mark.push_back(0);
      created.push_back(id);
    }
    if (!open_ridges.empty()) return kInconsistent;
    // Hand the outside points of the removed simplices to the new ones.
    for (std::size_t g : visible) {
      F[g].alive = false;
      for (std::size_t c : F[g].outside) {
        if (c == p) continue;
        for (std::size_t id : created)
          if (side(F[id].h, P[c], t1, t2) > 0) {
            F[id].outside.push_back(c);
            break;
          }
      }
      F[g].outside.clear();
      F[g].outside.shrink_to_fit();
    }
    for (std::size_t id : created)
      if (!F[id].outside.empty()) work.push_back(id);
    return static_cast<std::int64_t>(created.size()) - static_cast<std::int64_t>(visible.size());
  }

  const IntMatrix& P_;
  const std::size_t N_;
  IntRow q_;
  std::vector<Simplex> F_;
  std::vector<int> mark_;  // 1 visible, 2 not visible (for the current point)
  mpz_class t1_, t2_;
};

}  // namespace

std::optional<CertifiedHull> certified_hull(const QMatrix& V) {
  const Eigen::Index k = V.rows(), n = V.cols();
  if (n < 2 || k < n + 1) return std::nullopt;
  const IntMatrix P = homogeneous_points(V);
  const std::size_t N = static_cast<std::size_t>(n);
  const std::optional<std::vector<std::size_t>> simplex = initial_simplex(V, P);
  if (!simplex) return std::nullopt;  // not full-dimensional
  Quickhull hull(P, N);
  if (!hull.start(*simplex) || !hull.grow(n, k)) return std::nullopt;
  std::vector<IntRow> facets;
  std::vector<std::size_t> used;
  hull.facets(facets, used);
  // The independent check, over the points used by the triangulation (every extreme point is
  // among them).
  return certify(P, facets, used, N);
}

std::optional<QMatrix> certified_vertices(const QMatrix& A, const QVector& b) {
  const Eigen::Index m = A.rows(), n = A.cols();
  if (n < 2 || m < n + 1) return std::nullopt;
  // An interior point x0: max t s.t. a_i·x + t‖a_i‖₁ <= b_i, t <= 1 (exact LP).
  QMatrix L(m + 1, n + 1);
  QVector lb(m + 1);
  for (Eigen::Index i = 0; i < m; ++i) {
    Rational norm1 = 0;
    for (Eigen::Index j = 0; j < n; ++j) {
      L(i, j) = A(i, j);
      norm1 += abs(A(i, j));
    }
    if (sgn(norm1) == 0) return std::nullopt;  // zero rows: the exact path handles them
    L(i, n) = norm1;
    lb(i) = b(i);
  }
  L.row(m).setZero();
  L(m, n) = 1;
  lb(m) = 1;
  QVector c = QVector::Zero(n + 1);
  c(n) = 1;
  const LpResult r = lp_maximize(L, lb, c);
  if (!r.optimal() || sgn(r.value) <= 0) return std::nullopt;  // empty or lower-dimensional
  const QVector x0 = r.x.head(n);
  // Polar: with β_i = b_i − a_i·x0 > 0, P − x0 = {y : d_i·y <= 1}, d_i = a_i / β_i; its
  // vertices are the facets g·d <= c (c > 0) of conv{d_i}, as y = g / c.
  QMatrix D(m, n);
  for (Eigen::Index i = 0; i < m; ++i) {
    Rational beta = b(i);
    for (Eigen::Index j = 0; j < n; ++j) beta -= A(i, j) * x0(j);
    for (Eigen::Index j = 0; j < n; ++j) D(i, j) = A(i, j) / beta;
  }
  const QMatrix Du = sorted_unique_rows(D);
  auto H = certified_hull(Du);
  if (!H) return std::nullopt;  // normals not spanning: unbounded (the exact path says so)
  QMatrix out(H->A.rows(), n);
  for (Eigen::Index f = 0; f < H->A.rows(); ++f) {
    if (sgn(H->b(f)) <= 0) return std::nullopt;  // the origin is not interior: unbounded
    for (Eigen::Index j = 0; j < n; ++j) out(f, j) = x0(j) + H->A(f, j) / H->b(f);
  }
  return out;
}

}  // namespace tubecert::geometry_detail
