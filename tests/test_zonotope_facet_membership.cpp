// The rows of a 3-D zonotope with many generators (geometry/zonotope_rows.h): the normals formed
// in double with their error bound δ (the exact product only for nearly parallel pairs) and the
// k-d tree of normal directions that lets a point scan only some of the rows. Cross-checked on
// points on and near ∂Z — on facets, edges and vertices, 10⁻⁹ inside and outside along a facet
// normal, as doubles with a radius — of random and degenerate zonotopes (coplanar, parallel,
// nearly parallel and very unequal generators):
//   - the verdict against the LP engine (geometry/zonotope_lp.h, an independent exact method);
//   - verdict, margin estimate and its row, exact margin and its row against the same rows
//     scanned in full (without the tree), which must be identical, not merely close;
//   - the margin estimate against the exact margin (inside: the ℓ1 distance to ∂Z) and the LP's;
//   - a margin cutoff changes nothing below it and gives a value at or above it otherwise.
#include <boost/test/unit_test.hpp>

#include <Eigen/Geometry>
#include <random>

#include "test_polytope_util.h"
#include "tubecert/geometry/zonotope_lp.h"
#include "tubecert/geometry/zonotope_membership.h"
#include "tubecert/geometry/zonotope_rows.h"

using namespace tubecert;
using tubecert::test::qq;

namespace {

QVector cross(const QVector& u, const QVector& v) {
  QVector a(3);
  a(0) = u(1) * v(2) - u(2) * v(1);
  a(1) = u(2) * v(0) - u(0) * v(2);
  a(2) = u(0) * v(1) - u(1) * v(0);
  return a;
}

Rational dot(const QVector& a, const QVector& b) {
  Rational s = 0;
  for (Eigen::Index k = 0; k < a.size(); ++k) s += a(k) * b(k);
  return s;
}

Rational inf_norm(const QVector& a) {
  Rational m = 0;
  for (Eigen::Index k = 0; k < a.size(); ++k) m = std::max(m, Rational(abs(a(k))));
  return m;
}

int sign(const Rational& x) { return x > 0 ? 1 : (x < 0 ? -1 : 0); }

// Points on ∂Z and near it: for random non-parallel generator pairs (i, j) with the facet
// normal a = ±g_i × g_j, the face point c + Σ_k sign(g_kᵀa) g_k + s_i g_i + s_j g_j with s in
// (−1, 1) (on the facet), one of them ±1 (an edge), both (a vertex), each also moved by 10⁻⁹
// along ±a / ‖a‖∞.
std::vector<QVector> boundary_points(std::mt19937& rng, const Zonotope& Z, int count) {
  const QMatrix& G = Z.generators();
  const Eigen::Index g = G.cols();
  std::uniform_int_distribution<Eigen::Index> pick(0, g - 1);
  std::uniform_int_distribution<int> s(-99, 99), coin(0, 1);
  const Rational tiny = qq(1, 1000000000);
  std::vector<QVector> pts;
  while (static_cast<int>(pts.size()) < count) {
    const Eigen::Index i = pick(rng), j = pick(rng);
    if (i == j) continue;
    QVector a = cross(G.col(i), G.col(j));
    if (inf_norm(a) == 0) continue;
    if (coin(rng)) a = -a;
    QVector x = Z.centre();
    for (Eigen::Index k = 0; k < g; ++k)
      if (k != i && k != j) x += Rational(sign(dot(G.col(k), a))) * G.col(k);
    const int kind = static_cast<int>(pts.size() / 3) % 3;  // facet, edge, vertex
    const Rational si = kind >= 1 ? Rational(coin(rng) ? 1 : -1) : qq(s(rng), 100);
    const Rational sj = kind == 2 ? Rational(coin(rng) ? 1 : -1) : qq(s(rng), 100);
    x += si * G.col(i) + sj * G.col(j);
    const QVector step = a * (tiny / inf_norm(a));
    pts.push_back(x);
    pts.push_back(QVector(x - step));
    pts.push_back(QVector(x + step));
  }
  return pts;
}

// The same points computed in double (within rounding of ∂Z, not on it), for `huge` below.
std::vector<QVector> boundary_points_in_double(std::mt19937& rng, const Zonotope& Z, int count) {
  const Eigen::MatrixXd G = to_double(Z.generators());
  const Eigen::VectorXd c = to_double(Z.centre());
  const Eigen::Index g = G.cols();
  std::uniform_int_distribution<Eigen::Index> pick(0, g - 1);
  std::uniform_int_distribution<int> s(-99, 99), coin(0, 1);
  std::vector<QVector> pts;
  while (static_cast<int>(pts.size()) < count) {
    const Eigen::Index i = pick(rng), j = pick(rng);
    if (i == j) continue;
    Eigen::Vector3d a = Eigen::Vector3d(G.col(i)).cross(Eigen::Vector3d(G.col(j)));
    if (a.cwiseAbs().maxCoeff() == 0) continue;
    if (coin(rng)) a = -a;
    a /= a.cwiseAbs().maxCoeff();
    Eigen::VectorXd x = c;
    for (Eigen::Index k = 0; k < g; ++k)
      if (k != i && k != j) x += (G.col(k).dot(a) >= 0 ? 1.0 : -1.0) * G.col(k);
    const int kind = static_cast<int>(pts.size() / 3) % 3;
    const double si = kind >= 1 ? (coin(rng) ? 1.0 : -1.0) : s(rng) / 100.0;
    const double sj = kind == 2 ? (coin(rng) ? 1.0 : -1.0) : s(rng) / 100.0;
    x += si * G.col(i) + sj * G.col(j);
    pts.push_back(from_double(x));
    pts.push_back(from_double(Eigen::VectorXd(x - 1e-9 * a)));
    pts.push_back(from_double(Eigen::VectorXd(x + 1e-9 * a)));
  }
  return pts;
}

// Random points of Z's bounding box and of the segment from the centre to a boundary point.
std::vector<QVector> other_points(std::mt19937& rng, const Zonotope& Z, const std::vector<QVector>& boundary, int count) {
  std::vector<QVector> pts;
  std::uniform_int_distribution<int> t(0, 1000);
  const Eigen::VectorXd c = to_double(Z.centre());
  Eigen::VectorXd w(3);
  for (Eigen::Index k = 0; k < 3; ++k) {
    QVector e = QVector::Zero(3);
    e(k) = 1;
    w(k) = to_double(Z.support(e) - dot(Z.centre(), e));
  }
  for (int m = 0; m < count; ++m) {
    QVector y(3);
    for (Eigen::Index k = 0; k < 3; ++k) y(k) = from_double(c(k) + w(k) * (t(rng) / 500.0 - 1));
    pts.push_back(y);
    const QVector& b = boundary[static_cast<std::size_t>(m) % boundary.size()];
    pts.push_back(QVector(Z.centre() + (b - Z.centre()) * qq(t(rng), 1000)));
  }
  return pts;
}

struct Checked {
  int points = 0, inside = 0, scanned_part = 0;
};

// Every check of the header on one zonotope. `huge` is for three_state's Z (hundreds of
// generators with thousand-bit entries): its exact boundary points are then rationals of
// hundreds of thousands of bits, so the points are rounded to doubles first (as the run
// certificates' points are), and the LP is left out within 10⁻¹⁰ (relative) of ∂Z, where it
// falls to its exact simplex (minutes there).
Checked check_zonotope(const Zonotope& Z, std::mt19937& rng, int boundary_count, int other_count, bool huge = false) {
  const bool lp_near_boundary = !huge;
  const geometry_detail::ZonotopeSumRows rows(Z);
  BOOST_REQUIRE(rows.cells() > 0);
  const geometry_detail::ZonotopeSumRows full = rows.without_cells();
  BOOST_REQUIRE(full.cells() == 0);
  const geometry_detail::ZonotopeSumLp lp(Z);
  const ZonotopeMembership chosen(Z);
  BOOST_TEST((chosen.method() == ZonotopeMembership::Method::kRows));
  std::vector<QVector> pts = huge ? boundary_points_in_double(rng, Z, boundary_count) : boundary_points(rng, Z, boundary_count);
  const std::vector<QVector> more = other_points(rng, Z, pts, other_count);
  pts.insert(pts.end(), more.begin(), more.end());
  if (huge)
    for (QVector& y : pts) y = from_double(to_double(y));
  const double scale =
      to_double(Z.generators()).cwiseAbs().rowwise().sum().maxCoeff() + to_double(Z.centre()).cwiseAbs().maxCoeff();
  Checked out;
  for (const QVector& y : pts) {
    BOOST_TEST_CONTEXT("y = " << to_double(y).transpose()) {
      const geometry_detail::ZonotopeSumRows::Decision ae = rows.decide(y, true), be = full.decide(y, true);
      BOOST_REQUIRE(ae.exact_margin.has_value());
      BOOST_REQUIRE(be.exact_margin.has_value());
      const bool use_lp = lp_near_boundary || std::abs(to_double(*ae.exact_margin)) > 1e-10 * scale;
      const bool in = use_lp ? lp.decide(y, false).holds : *be.exact_margin >= 0;
      const geometry_detail::ZonotopeSumRows::Decision a = rows.decide(y, false), b = full.decide(y, false);
      BOOST_TEST(a.holds == in);
      BOOST_TEST(b.holds == in);
      BOOST_TEST(a.margin == b.margin);
      BOOST_TEST(a.row == b.row);
      out.scanned_part += a.rows_scanned < rows.rows();
      BOOST_TEST((*ae.exact_margin == *be.exact_margin));
      BOOST_TEST(ae.row == be.row);
      BOOST_TEST(ae.holds == in);
      BOOST_TEST((*ae.exact_margin >= 0) == in);
      // The estimate is the exact margin of its own row up to rounding, and no row is smaller.
      BOOST_TEST(std::abs(a.margin - to_double(*ae.exact_margin)) <= 1e-12 * scale);
      if (in && use_lp) {
        const geometry_detail::ZonotopeSumLp::Decision l = lp.decide(to_double(y), [&] { return y; }, true);
        BOOST_TEST(std::abs(l.margin - a.margin) <= 1e-7 * scale);
      }
      // The same point as a double with a radius (how the run certificates ask).
      const Eigen::VectorXd yd = to_double(y);
      const Eigen::VectorXd r = yd.cwiseAbs() * 0x1p-52 + Eigen::VectorXd::Constant(3, 0x1p-1022);
      const QVector yq = from_double(yd);
      const geometry_detail::ZonotopeSumRows::Decision ad = rows.decide(yd, r, [&] { return yq; }, false);
      const geometry_detail::ZonotopeSumRows::Decision bd = full.decide(yd, r, [&] { return yq; }, false);
      if (use_lp) BOOST_TEST(ad.holds == lp.decide(yq, false).holds);
      else BOOST_TEST(ad.holds == full.decide(yq, true).holds);
      BOOST_TEST(ad.holds == bd.holds);
      BOOST_TEST(ad.margin == bd.margin);
      BOOST_TEST(ad.row == bd.row);
      BOOST_TEST(chosen.decide(yd, r, [&] { return yq; }, true).holds == ad.holds);
      // A cutoff: below it the same margin and row, otherwise a value at or above it.
      for (double cut : {a.margin / 2, a.margin, a.margin * 2 + 1e-9 * scale, -1e-9 * scale}) {
        const geometry_detail::ZonotopeSumRows::Decision c = rows.decide(y, false, cut);
        BOOST_TEST(c.holds == in);
        if (a.margin < cut) {
          BOOST_TEST(c.margin == a.margin);
          BOOST_TEST(c.row == a.row);
        } else {
          BOOST_TEST(c.margin >= cut);
        }
      }
      ++out.points;
      out.inside += in;
    }
  }
  return out;
}

Zonotope make(const std::vector<std::array<Rational, 3>>& gens, const QVector& c) {
  QMatrix G(3, static_cast<Eigen::Index>(gens.size()));
  for (std::size_t j = 0; j < gens.size(); ++j)
    for (Eigen::Index k = 0; k < 3; ++k) G(k, static_cast<Eigen::Index>(j)) = gens[j][static_cast<std::size_t>(k)];
  return Zonotope(c, G);
}

QVector centre(long a, long b, long c) {
  QVector v(3);
  v << qq(a, 3), qq(b, 7), qq(c, 5);
  return v;
}

std::array<Rational, 3> random_generator(std::mt19937& rng) {
  std::uniform_int_distribution<int> v(-40, 40), d(1, 9);
  for (;;) {
    std::array<Rational, 3> g{qq(v(rng), d(rng)), qq(v(rng), d(rng)), qq(v(rng), d(rng))};
    if (g[0] != 0 || g[1] != 0 || g[2] != 0) return g;
  }
}

}  // namespace

BOOST_AUTO_TEST_CASE(random_zonotopes) {
  std::mt19937 rng(71);
  int scanned_part = 0, points = 0;
  for (int trial = 0; trial < 2; ++trial) {
    std::vector<std::array<Rational, 3>> gens;
    for (int j = 0; j < 70 + 10 * trial; ++j) gens.push_back(random_generator(rng));
    const Checked c = check_zonotope(make(gens, centre(1, -2, 3)), rng, 90, 30);
    scanned_part += c.scanned_part;
    points += c.points;
    BOOST_TEST(c.inside > 0);
    BOOST_TEST(c.inside < c.points);
  }
  // The tree is not a full scan in disguise: most points scan only part of the rows.
  BOOST_TEST(scanned_part > points / 2);
}

BOOST_AUTO_TEST_CASE(coplanar_parallel_and_nearly_parallel_generators) {
  std::mt19937 rng(72);
  std::vector<std::array<Rational, 3>> gens;
  // 25 generators in the plane x3 = 0 (the facets they span are polygons of many edges) and
  // 15 in the plane x1 = x2.
  for (int j = 0; j < 25; ++j) {
    std::array<Rational, 3> g = random_generator(rng);
    g[2] = 0;
    if (g[0] == 0 && g[1] == 0) g[0] = 1;
    gens.push_back(g);
  }
  for (int j = 0; j < 15; ++j) {
    std::array<Rational, 3> g = random_generator(rng);
    g[1] = g[0];
    gens.push_back(g);
  }
  // Parallel copies (equal, opposite, multiples): their pairs have no normal.
  for (int j = 0; j < 10; ++j) {
    const std::array<Rational, 3> g = gens[static_cast<std::size_t>(3 * j)];
    const Rational f = j % 3 == 0 ? Rational(1) : (j % 3 == 1 ? Rational(-1) : qq(5, 2));
    gens.push_back({g[0] * f, g[1] * f, g[2] * f});
  }
  // Nearly parallel: a generator tilted by 2⁻⁶⁰ (the double product cannot be trusted there,
  // the exact one decides), and by 10⁻³⁰⁰ relative, far below double precision.
  for (int j = 0; j < 10; ++j) {
    std::array<Rational, 3> g = gens[static_cast<std::size_t>(40 + j % 10)];
    mpz_class p300;
    mpz_ui_pow_ui(p300.get_mpz_t(), 10, 300);
    const Rational eps = j % 2 == 0 ? Rational(1) / Rational(mpz_class(1) << 60) : Rational(1) / Rational(p300);
    g[0] += eps * (g[1] + 1);
    gens.push_back(g);
  }
  // Random ones to fill up to more than kCellRows rows.
  for (int j = 0; j < 25; ++j) gens.push_back(random_generator(rng));
  const Zonotope Z = make(gens, centre(-2, 5, 1));
  // Exactly the pairs with a non-zero exact cross product give rows (two each).
  std::int64_t pairs = 0;
  for (Eigen::Index i = 0; i < Z.num_generators(); ++i)
    for (Eigen::Index j = i + 1; j < Z.num_generators(); ++j)
      pairs += inf_norm(cross(Z.generators().col(i), Z.generators().col(j))) != 0;
  BOOST_TEST(geometry_detail::ZonotopeSumRows(Z).rows() == 2 * pairs);
  const Checked c = check_zonotope(Z, rng, 120, 30);
  BOOST_TEST(c.inside > 0);
  BOOST_TEST(c.inside < c.points);
}

BOOST_AUTO_TEST_CASE(very_unequal_generators) {
  // A needle: 40 long generators and 60 of them 10⁻⁶ as long (three_state's Z is of this
  // kind: its widened W gives tiny generators), so that many rows are nearly tight at once.
  std::mt19937 rng(73);
  std::vector<std::array<Rational, 3>> gens;
  for (int j = 0; j < 40; ++j) {
    std::array<Rational, 3> g = random_generator(rng);
    g[0] = g[0] * 50 + 200;
    gens.push_back(g);
  }
  for (int j = 0; j < 60; ++j) {
    std::array<Rational, 3> g = random_generator(rng);
    for (Rational& x : g) x *= qq(1, 1000000);
    gens.push_back(g);
  }
  const Checked c = check_zonotope(make(gens, centre(0, 1, -1)), rng, 90, 20);
  BOOST_TEST(c.inside > 0);
}
