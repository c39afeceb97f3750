// Benchmark: the certificates of the Pre recursion (M24) of a problem's models,
//   K̄_j ⊆ Pre(K̄_{j−1}) ∩ X̄   certify_subset_of_pre (for one input: the closed form of
//                              invariance/pre_margin.h, the LP only where it cannot decide),
//                              against the loop it replaced (one exact LP per vertex of K̄_j),
//   Pre(K̄_{j−1}) ∩ X̄ ⊆ K̄_j   certify_pre_subset_of (one exact LP per facet of K̄_j),
// and the stage times of compute_set_bundle. The two K̄_j ⊆ Pre methods must give the same
// margin exactly; a disagreement is printed and makes the exit status 1.
//
//   bench_certificates [--no-reference] [problem.yaml ...]   (default: examples/two_mass_drive.yaml)
#include <fmt/core.h>

#include <string>
#include <vector>

#include "invariance/pre_margin.h"
#include "bench_util.h"
#include "tubecert/design/tube_sets.h"
#include "tubecert/geometry/lp.h"
#include "tubecert/invariance/certificates.h"
#include "tubecert/io/problem_file.h"

using namespace tubecert;
using tubecert_bench::seconds;

namespace {


/// The margin min over the vertices of K of the LP  max t s.t. F B u + t <= g − F A v,
/// G u + t <= h, P_u u + t <= p − P_x v  (certify_subset_of_pre's loop before the closed form,
/// without the bounding set).
Rational lp_loop(const Polytope& K, const Polytope& S, const QMatrix& A, const QMatrix& B, const Polytope& U,
                 const MixedRows& mixed) {
  const Eigen::Index m = B.cols(), rs = S.A().rows(), ru = U.A().rows(), rm = mixed.rows();
  QMatrix L = QMatrix::Zero(rs + ru + rm, m + 1);
  L.block(0, 0, rs, m) = S.A() * B;
  L.block(rs, 0, ru, m) = U.A();
  if (rm > 0) L.block(rs + ru, 0, rm, m) = mixed.Pu;
  L.col(m).setConstant(Rational(1));
  QVector obj = QVector::Zero(m + 1);
  obj(m) = 1;
  const QMatrix FA = S.A() * A;
  Rational best;
  for (Eigen::Index k = 0; k < K.vertices().rows(); ++k) {
    const QVector v = K.vertices().row(k).transpose();
    QVector rhs(rs + ru + rm);
    rhs.head(rs) = S.b() - FA * v;
    rhs.segment(rs, ru) = U.b();
    if (rm > 0) rhs.tail(rm) = mixed.p - mixed.Px * v;
    const LpResult r = lp_maximize(L, rhs, obj);
    if (k == 0 || r.value < best) best = r.value;
  }
  return best;
}

/// The same minimum by the closed form alone, with the tallies of its outcomes (threshold:
/// the running minimum, as in the certificate). Undecided vertices are solved by the LP.
Rational closed_form_loop(const Polytope& K, const Polytope& S, const QMatrix& A, const QMatrix& B,
                          const Polytope& U, const MixedRows& mixed, int tally[3]) {
  const Eigen::Index rs = S.A().rows(), ru = U.A().rows(), rm = mixed.rows();
  QMatrix alpha = QMatrix::Zero(rs + ru + rm, A.cols());
  alpha.topRows(rs) = S.A() * A;
  if (rm > 0) alpha.bottomRows(rm) = mixed.Px;
  QVector a(rs + ru + rm), beta(rs + ru + rm);
  a.head(rs) = S.A() * B.col(0);
  a.segment(rs, ru) = U.A().col(0);
  if (rm > 0) a.tail(rm) = mixed.Pu.col(0);
  beta.head(rs) = S.b();
  beta.segment(rs, ru) = U.b();
  if (rm > 0) beta.tail(rm) = mixed.p;
  const invariance_detail::OneInputPreMargin form(alpha, a, beta);
  using Kind = invariance_detail::OneInputPreMargin::Result::Kind;
  Rational best;
  bool first = true;
  for (Eigen::Index k = 0; k < K.vertices().rows(); ++k) {
    const QVector v = K.vertices().row(k).transpose();
    // The first vertex has no running minimum: a threshold above any margin asks for the value.
    const auto r = form.evaluate(v, first ? Rational(1000000) : best);
    ++tally[static_cast<int>(r.kind)];
    Rational t;
    if (r.kind == Kind::AtLeast) continue;
    if (r.kind == Kind::Exact) {
      t = r.value;
    } else {
      Polytope one = Polytope::point(v);
      t = lp_loop(one, S, A, B, U, mixed);
    }
    if (first || t < best) best = t;
    first = false;
  }
  return best;
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> files;
  bool reference = true;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--no-reference") reference = false;
    else files.push_back(a);
  }
  int status = 0;
  SetBundleOptions opt;
  opt.certify = true;
  tubecert_bench::for_each_model(tubecert_bench::problem_files(files, "two_mass_drive"), opt,
                                 [&](const design::Design& d, const design::TubeSetsOutcome& o) {
    const SetModel m = o.model.set_model();
    const SetBundle& s = o.sets->sets;
    const SetBundleTimings& t = s.timings;
    fmt::print("{} / {} (n = {}, m = {}): stages mrpi {:.3f}, tightening {:.3f}, terminal {:.3f}, Pre recursion {:.3f}, "
               "K_H {:.3f}, certificates {:.3f} s\n",
               d.problem.name, o.model.key, m.A.rows(), m.B.cols(), t.mrpi, t.tightening, t.terminal_sets,
               t.controllable_sets, t.K_H, t.certificates);
    fmt::print("  j: K̄_j ⊆ Pre: certificate / closed form [exact, at least, undecided] / LP loop;  Pre ⊆ K̄_j (s)\n");
    for (std::size_t j = 1; j < s.K_bar.size(); ++j) {
      const Polytope& K = s.K_bar[j];
      const Polytope& S = s.K_bar[j - 1];
      K.vertices();
      Certificate sub, sup;
      const double t_sub = seconds([&] { sub = certify_subset_of_pre("sub", K, S, m.A, m.B, s.U_bar, s.X_bar, s.plant_rows); });
      const double t_sup = seconds([&] { sup = certify_pre_subset_of("sup", S, m.A, m.B, s.U_bar, s.X_bar, K, s.plant_rows); });
      int tally[3] = {0, 0, 0};
      Rational closed, lp;
      double t_closed = -1, t_lp = -1;
      if (m.B.cols() == 1) t_closed = seconds([&] { closed = closed_form_loop(K, S, m.A, m.B, s.U_bar, s.plant_rows, tally); });
      if (reference) t_lp = seconds([&] { lp = lp_loop(K, S, m.A, m.B, s.U_bar, s.plant_rows); });
      const bool same = !reference || m.B.cols() != 1 || closed == lp;
      if (!same) status = 1;
      fmt::print("  {}: {:7.3f} / {:7.3f} [{}, {}, {}] / {:7.3f};  {:7.3f}   ({} vertices, {} facets of K̄_{}){}\n", j,
                 t_sub, t_closed, tally[1], tally[0], tally[2], t_lp, t_sup, K.num_vertices(), S.num_facets(), j - 1,
                 same ? "" : "   DISAGREE");
    }
  });
  return status;
}
