// The sets report (include/tubecert/io/sets_report.h).
#include "tubecert/io/sets_report.h"

#include <fmt/core.h>

#include <cmath>
#include <nlohmann/json.hpp>

#include "io/json_envelope.h"
#include "io/json_util.h"
#include "io/report_values.h"
#include "io/svg_plot.h"
#include "io/text_escape.h"
#include "tubecert/geometry/polytope_text.h"

namespace tubecert::io {
namespace {

nlohmann::json exact_matrix(const QMatrix& M) {
  nlohmann::json a = nlohmann::json::array();
  for (Eigen::Index i = 0; i < M.rows(); ++i) {
    nlohmann::json row = nlohmann::json::array();
    for (Eigen::Index j = 0; j < M.cols(); ++j) row.push_back(to_exact_string(M(i, j)));
    a.push_back(row);
  }
  return a;
}

nlohmann::json exact_vector(const QVector& v) {
  nlohmann::json a = nlohmann::json::array();
  for (Eigen::Index i = 0; i < v.size(); ++i) a.push_back(to_exact_string(v(i)));
  return a;
}

nlohmann::json set_json(const Polytope& P, bool exact) {
  nlohmann::json j;
  j["A"] = io::to_json_matrix(P.A_double());
  j["b"] = io::to_json_vector(P.b_double());
  j["vertices"] = io::to_json_matrix(P.vertices_double());
  j["volume"] = to_double(P.volume());
  j["facets"] = P.num_facets();
  j["num_vertices"] = P.num_vertices();
  if (exact) {
    nlohmann::json e;
    e["A"] = exact_matrix(P.A());
    e["b"] = exact_vector(P.b());
    e["vertices"] = exact_matrix(P.vertices());
    e["volume"] = to_exact_string(P.volume());
    j["exact"] = e;
  }
  return j;
}

// The bounding box of a set known by its support function: [−h(−e_j), h(e_j)] per axis.
template <class Support>
std::pair<Eigen::VectorXd, Eigen::VectorXd> support_box(Eigen::Index n, Support h) {
  Eigen::VectorXd lo(n), hi(n);
  for (Eigen::Index j = 0; j < n; ++j) {
    QVector e = QVector::Zero(n);
    e(j) = 1;
    hi(j) = to_double(h(e));
    lo(j) = -to_double(h(QVector(-e)));
  }
  return {lo, hi};
}

constexpr const char* kImplicitVolume =
    "not computed: the set is kept implicit (n >= 3; --explicit forms it and its exact volume)";
constexpr const char* kImplicitKHVolume =
    "not computed by sets: the set is kept implicit (n >= 3); sweep, certify and reproduce report a proven "
    "enclosure of its volume, --explicit forms the set and its exact volume";

// Z in generator form (SetBundle::explicit_sets false).
nlohmann::json zonotope_json(const Zonotope& Z, bool exact) {
  nlohmann::json j;
  j["form"] = "zonotope";
  j["centre"] = io::to_json_vector(to_double(Z.centre()));
  j["generators"] = io::to_json_matrix(to_double(Z.generators()));  // n rows, one column per generator
  j["num_generators"] = Z.num_generators();
  const auto [lo, hi] = support_box(Z.dim(), [&](const QVector& a) { return Z.support(a); });
  j["bounding_box"] = {{"lo", io::to_json_vector(lo)}, {"hi", io::to_json_vector(hi)}};
  j["volume"] = nullptr;
  j["volume_note"] = kImplicitVolume;
  if (exact) j["exact"] = {{"centre", exact_vector(Z.centre())}, {"generators", exact_matrix(Z.generators())}};
  return j;
}

nlohmann::json implicit_K_H_json(const SetBundle& s) {
  nlohmann::json j;
  j["form"] = "sum";
  j["terms"] = {"K_bar[" + std::to_string(s.K_bar.size() - 1) + "]", "Z"};
  const auto [lo, hi] = support_box(s.X_bar.dim(), [&](const QVector& a) {
    return s.K_bar.back().is_empty() ? Rational(0) : Rational(s.K_bar.back().support(a) + s.Z_support(a));
  });
  if (!s.K_bar.back().is_empty()) j["bounding_box"] = {{"lo", io::to_json_vector(lo)}, {"hi", io::to_json_vector(hi)}};
  j["empty"] = s.K_bar.back().is_empty();
  j["volume"] = nullptr;
  j["volume_note"] = kImplicitKHVolume;
  return j;
}

nlohmann::json model_json(const design::TubeSets& r, bool exact) {
  const SetBundle& s = r.sets;
  nlohmann::json j;
  j["B"] = io::to_json_vector(to_double(QVector(r.model.B.col(0))));
  j["K"] = io::to_json_vector(Eigen::VectorXd(r.model.K_double.row(0).transpose()));
  j["K_note"] = r.model.gain_significant_bits > 0
                    ? fmt::format("LQR gain dlqr(A_m, B, Q, R) in double, rounded to {} significant bits, u = K x; the "
                                  "sets use exactly these doubles, as the controllers do",
                                  r.model.gain_significant_bits)
                    : std::string("LQR gain dlqr(A_m, B, Q, R) in double, u = K x, used as the exact rational value of "
                                  "those doubles");
  j["K_significant_bits"] = r.model.gain_significant_bits;
  if (!s.explicit_sets || s.tightening_round_bits > 0) {
    j["tightening_round_bits"] = s.tightening_round_bits;
    j["tightening_exact_bits"] = s.tightening_exact_bits;
  }
  j["closed_loop_spectral_radius"] = r.model.closed_loop_radius;
  j["W"] = set_json(r.model.W, exact);
  j["W"]["source"] = r.model.W_source;
  j["W"]["key"] = r.model.W_key;
  j["Z"] = s.explicit_sets ? set_json(s.Z, exact) : zonotope_json(*s.Z_zonotope, exact);
  j["explicit_sets"] = s.explicit_sets;
  j["X_bar"] = set_json(s.X_bar, exact);
  j["U_bar"] = set_json(s.U_bar, exact);  // the tightened bound of the outer signal v (V̄)
  j["plant_input"] = {{"in_tube", r.model.plant_input.has_value()}, {"note", r.model.plant_input_note}};
  if (s.U_plant_bar) j["plant_input"]["U_bar"] = set_json(*s.U_plant_bar, exact);
  if (r.model.E_u) {
    j["plant_input"]["E_u"] = set_json(*r.model.E_u, exact);
    j["plant_input"]["E_u_source"] = r.model.E_u_source;
  }
  j["Xf_bar"] = set_json(s.Xf_bar, exact);
  j["Xf_bar"]["gilbert_tan_steps"] = s.Xf_bar_iterations;
  j["Xf_nominal"] = set_json(s.Xf_nominal, exact);
  j["Xf_nominal"]["gilbert_tan_steps"] = s.Xf_nominal_iterations;
  nlohmann::json kb = nlohmann::json::array();
  for (const Polytope& k : s.K_bar) kb.push_back(set_json(k, exact));
  j["K_bar"] = kb;
  j["K_H"] = s.explicit_sets ? set_json(s.K_H, exact) : implicit_K_H_json(s);
  nlohmann::json m;
  m["s"] = s.mrpi.s;
  m["alpha"] = to_double(s.mrpi.alpha);
  m["epsilon"] = to_double(s.mrpi.epsilon);
  m["M"] = to_double(s.mrpi.M);
  m["achieved_precision"] = to_double(s.mrpi.achieved_precision);
  if (exact) {
    m["exact"] = {{"alpha", to_exact_string(s.mrpi.alpha)},
                  {"epsilon", to_exact_string(s.mrpi.epsilon)},
                  {"M", to_exact_string(s.mrpi.M)},
                  {"achieved_precision", to_exact_string(s.mrpi.achieved_precision)}};
  }
  j["mrpi"] = m;
  nlohmann::json certs = nlohmann::json::array();
  for (const Certificate& c : s.certificates) {
    nlohmann::json cj{{"name", c.name}, {"holds", c.holds}, {"margin", to_double(c.margin)}, {"where", c.where}};
    if (exact) cj["margin_exact"] = to_exact_string(c.margin);
    certs.push_back(cj);
  }
  j["certificates"] = certs;
  j["all_certificates_hold"] = s.all_certificates_hold();
  j["seconds"] = r.seconds;
  return j;
}

// Columns on a terminal: UTF-8 code points, not counting combining marks (the bar of X̄).
std::size_t display_width(const std::string& s) {
  std::size_t w = 0;
  for (std::size_t i = 0; i < s.size();) {
    const unsigned char c = static_cast<unsigned char>(s[i]);
    const std::size_t len = c < 0x80 ? 1 : (c >> 5) == 0x6 ? 2 : (c >> 4) == 0xE ? 3 : 4;
    unsigned cp = c;
    if (len == 2 && i + 1 < s.size()) cp = ((c & 0x1Fu) << 6) | (static_cast<unsigned char>(s[i + 1]) & 0x3Fu);
    if (!(cp >= 0x300 && cp <= 0x36F)) ++w;
    i += len;
  }
  return w;
}

std::string pad_right(const std::string& s, std::size_t width) {
  const std::size_t w = display_width(s);
  return w >= width ? s : s + std::string(width - w, ' ');
}

std::string set_line(const std::string& name, const Polytope& P) {
  if (P.is_empty()) return fmt::format("  {:<12} empty\n", name);
  if (P.dim() == 1) return fmt::format("  {:<12} {}\n", name, box_text(P));
  return fmt::format("  {:<12} {:>6} {:>8}   {:<14.8g} {}\n", name, P.num_facets(), P.num_vertices(),
                     to_double(P.volume()), box_text(P, 4));
}

std::string model_text(const design::TubeSets& r) {
  const SetBundle& s = r.sets;
  std::string t;
  t += fmt::format("\n== {} ==\n", r.model.title);
  t += fmt::format("B = {}\n", vector_text(QVector(r.model.B.col(0)), 8));
  t += fmt::format("K = {} (LQR gain for (A_m, B, Q, R) in double{}, u = K x, taken exactly); "
                   "spectral radius of A_K {:.4g}\n",
                   vector_text(r.model.K.row(0).transpose(), 8),
                   r.model.gain_significant_bits > 0
                       ? fmt::format(" rounded to {} significant bits", r.model.gain_significant_bits)
                       : std::string(),
                   r.model.closed_loop_radius);
  if (s.tightening_round_bits > 0)
    t += fmt::format("X_bar, V_bar{0}: offsets rounded down to multiples of 2^-{1}, since the exact ones need {2} bits "
                     "(more than the budget, --tightening-bit-budget): inner approximations, certified, so K_H is an "
                     "inner approximation of the exact K_H; it contains the exact K_H of the problem with every offset "
                     "of X, V{3} reduced by 2^-{1}, and misses lattice points on X's faces that the exact K_H holds\n",
                     s.U_plant_bar ? " and U_bar(u)" : "", s.tightening_round_bits, s.tightening_exact_bits,
                     s.U_plant_bar ? " and U" : "");
  else if (r.model.X.dim() >= 3)
    t += fmt::format("X_bar, V_bar{}: exact (offsets of at most {} bits)\n", s.U_plant_bar ? " and U_bar(u)" : "",
                     s.tightening_exact_bits);
  t += fmt::format("W = {}   source: {}\n", box_text(r.model.W, 8), r.model.W_source);
  t += "plant input u: " + r.model.plant_input_note + "\n";
  if (r.model.E_u && r.model.plant_input)
    t += fmt::format("E_u = {}   source: {}\n", box_text(*r.model.E_u, 8), r.model.E_u_source);
  t += fmt::format("mRPI (M20): eps = {}, s = {}, alpha = {}, M(s) = {}, achieved precision {}\n",
                   to_decimal_string(s.mrpi.epsilon, 6), s.mrpi.s, to_decimal_string(s.mrpi.alpha, 6),
                   to_decimal_string(s.mrpi.M, 6), to_decimal_string(s.mrpi.achieved_precision, 6));
  t += fmt::format("  {:<12} {:>6} {:>8}   {:<14} {}\n", "set", "facets", "vertices",
                   r.model.X.dim() == 2 ? "area" : "volume", "bounding box");
  auto box_of = [](const std::pair<Eigen::VectorXd, Eigen::VectorXd>& b) {
    std::string out;
    for (Eigen::Index j = 0; j < b.first.size(); ++j)
      out += fmt::format("{}[{:.4g}, {:.4g}]", j ? " x " : "", b.first(j), b.second(j));
    return out;
  };
  if (s.explicit_sets) {
    t += set_line("Z", s.Z);
  } else {
    const Zonotope& Z = *s.Z_zonotope;
    t += fmt::format("  {:<12} zonotope, {} generators (H-form not formed)   {}\n", "Z", Z.num_generators(),
                     box_of(support_box(Z.dim(), [&](const QVector& a) { return Z.support(a); })));
  }
  t += set_line("X_bar", s.X_bar);
  t += set_line("V_bar", s.U_bar);
  if (s.U_plant_bar) t += set_line("U_bar(u)", *s.U_plant_bar);
  t += set_line("Xf_bar", s.Xf_bar);
  t += set_line("Xf_nominal", s.Xf_nominal);
  for (std::size_t j = 0; j < s.K_bar.size(); ++j) t += set_line("K_bar[" + std::to_string(j) + "]", s.K_bar[j]);
  if (s.explicit_sets) {
    t += set_line("K_H", s.K_H);
  } else if (s.K_bar.back().is_empty()) {
    t += fmt::format("  {:<12} empty\n", "K_H");
  } else {
    t += fmt::format("  {:<12} K_bar[{}] + Z, kept as the sum                {}\n", "K_H", s.K_bar.size() - 1,
                     box_of(support_box(s.X_bar.dim(), [&](const QVector& a) {
                       return Rational(s.K_bar.back().support(a) + s.Z_support(a));
                     })));
  }
  t += fmt::format("  (Gilbert-Tan steps: Xf_bar {}, Xf_nominal {}; computed and certified in {:.3f} s)\n",
                   s.Xf_bar_iterations, s.Xf_nominal_iterations, r.seconds);
  int fails = 0;
  for (const Certificate& c : s.certificates) fails += c.holds ? 0 : 1;
  t += fmt::format("Certificates (exact): {} hold, {} fail\n", s.certificates.size() - fails, fails);
  for (const Certificate& c : s.certificates) {
    t += fmt::format("  [{}] {} margin {}\n", c.holds ? " ok " : "FAIL", pad_right(c.name, 30),
                     to_decimal_string(c.margin, 6));
    if (!c.holds) t += "         at " + c.where + "\n";
  }
  return t;
}

std::string svg_figure_impl(const Problem& p, const design::TubeSets& r) {
  const SetBundle& s = r.sets;
  const Eigen::MatrixXd XV = r.model.X.vertices_double();
  const auto [xlo, xhi] = svg::padded(XV.col(0).minCoeff(), XV.col(0).maxCoeff(), 0.06);
  const auto [ylo, yhi] = svg::padded(XV.col(1).minCoeff(), XV.col(1).maxCoeff(), 0.06);
  const double W = 760, left = 70, right = 220, top = 50, bottom = 60;
  const svg::Frame f = svg::Frame::equal_scale(left, top, W - left - right, xlo, xhi, ylo, yhi);
  svg::Document o(W, top + f.box.h + bottom, "sets-" + r.model.key);
  o.text(left, 24, fmt::format("{}: {} (exact sets)", p.name, r.model.key == "rmpc" ? "RMPC" : "RMPC-l1"),
         "font-size=\"16\"");
  svg::AxisOptions axes;
  axes.x_label = "state x1";
  axes.y_label = "state x2";
  axes.x_ticks = axes.y_ticks = 8;
  axes.origin_axes = true;
  axes.font_size = 12;
  o.axes(f, axes);
  struct Layer {
    std::string label;
    const Polytope* P;
    svg::Style style;
  };
  auto style = [](std::string fill, double opacity, std::string stroke, std::string dash) {
    svg::Style st;
    st.fill = std::move(fill), st.fill_opacity = opacity, st.stroke = std::move(stroke), st.stroke_width = 1.6;
    st.dash = std::move(dash);
    return st;
  };
  const std::vector<Layer> layers{
      {"X (state constraints)", &r.model.X, style("none", 1, "#222222", "")},
      {"X̄ = X ⊖ Z", &s.X_bar, style("none", 1, "#1f5fbf", "6 4")},
      {"K_H = K̄_H ⊕ Z (H = " + std::to_string(r.model.H) + ")", &s.K_H, style("#4caf50", 0.35, "#2e7d32", "")},
      {"X̄f (terminal set)", &s.Xf_bar, style("#ff9800", 0.55, "#e65100", "")},
      {"Z (tube cross-section)", &s.Z, style("#e53935", 0.6, "#b71c1c", "")},
  };
  std::vector<svg::LegendEntry> legend;
  for (const Layer& l : layers) {
    legend.push_back({l.label, l.style, svg::LegendEntry::Kind::Swatch});
    if (l.P->is_empty() || l.P->num_vertices() < 3) continue;
    o.polygon(f, l.P->vertices_double(), l.style);  // counter-clockwise in 2-D
  }
  const double lx = left + f.box.w + 16;
  double ly = o.legend(lx, top, legend, 1, 0, "Legend") + 8;
  o.text(lx, ly, fmt::format("area K_H = {:.4g}", to_double(s.K_H.volume())), "font-size=\"11\"");
  o.text(lx, ly + 16, fmt::format("mRPI: s = {}, α = {:.3g}", s.mrpi.s, to_double(s.mrpi.alpha)), "font-size=\"11\"");
  o.text(lx, ly + 32, fmt::format("certificates: {}", s.all_certificates_hold() ? "all hold" : "FAILED"),
         "font-size=\"11\"");
  return o.str();
}

}  // namespace

namespace {

nlohmann::json sets_value(const design::Design& d, const std::vector<design::TubeSets>& sets, bool exact, double seconds,
                          const std::vector<std::pair<std::string, std::string>>& findings) {
  const Problem& p = d.problem;
  bool all = findings.empty();
  for (const design::TubeSets& t : sets) all = all && t.sets.all_certificates_hold();
  nlohmann::json j;
  put_envelope(j, "sets", p);
  j["numbers"] = "sets computed and certified in exact rational arithmetic; decimals are the nearest doubles; "
                 "K is a double LQR gain (see K_note) taken exactly";
  j["input_constraint"] = {{"V", {to_double(p.V.lo), to_double(p.V.hi)}},
                           {"note", "the MPC layer constrains its own signal v to V (docs/method.md §4)"}};
  for (const design::TubeSets& t : sets) j[t.model.key] = model_json(t, exact);
  // A model whose tube does not fit has no sets: its entry says so, with the reason.
  for (const auto& [key, reason] : findings) j[key] = {{"sets", nullptr}, {"finding", reason}};
  j["all_certificates_hold"] = all;
  j["seconds"] = seconds;
  return j;
}

}  // namespace

std::string sets_report_json(const design::Design& d, const std::vector<design::TubeSets>& sets, bool exact,
                             double seconds, const std::vector<std::pair<std::string, std::string>>& findings,
                             int indent) {
  return dump_json(sets_value(d, sets, exact, seconds, findings), indent);
}

nlohmann::json sets_report_value(const design::Design& d, const design::ModelSets& sets, bool exact, double seconds) {
  std::vector<design::TubeSets> fitting;
  std::vector<std::pair<std::string, std::string>> findings;
  for (const design::TubeSets& t : sets)
    if (t.fits()) fitting.push_back(t);
    else findings.emplace_back(t.model.key, t.failure);
  return sets_value(d, fitting, exact, seconds, findings);
}

std::string sets_report_json(const design::Design& d, const design::ModelSets& sets, bool exact, double seconds,
                             int indent) {
  return dump_json(sets_report_value(d, sets, exact, seconds), indent);
}

std::string sets_report_text(const design::Design& d, const std::vector<design::TubeSets>& sets, double seconds,
                             const std::vector<std::pair<std::string, std::string>>& findings) {
  const Problem& p = d.problem;
  bool all = true;
  for (const design::TubeSets& t : sets) all = all && t.sets.all_certificates_hold();
  std::string s = fmt::format("tubecert sets: {} ({})\n", text_escape(p.name), text_escape(p.source_file));
  s += "Sets computed and certified in exact rational arithmetic; K is the double LQR gain (rounded as "
       "stated below) taken exactly as the rational it is.\n";
  s += fmt::format("X = {}; MPC input constraint V = [{}, {}] on the outer signal v (docs/method.md §4)\n",
                   box_text(design::to_polytope(p.X)), to_decimal_string(p.V.lo), to_decimal_string(p.V.hi));
  if (!p.k_m.isZero()) s += "Note: k_m != 0, so the plant input u = -k_m^T x + (v or u_a) is not the outer signal v.\n";
  for (const design::TubeSets& t : sets) s += model_text(t);
  for (const auto& [key, reason] : findings) s += fmt::format("\n== {}: no sets ==\nFINDING: {}\n", key, reason);
  std::string verdict = all ? "All certificates hold." : "SOME CERTIFICATES FAIL.";
  if (!findings.empty())
    verdict = sets.empty() ? std::string("FINDING: no model has sets (above).")
                           : fmt::format("FINDING: {} of the 2 models have no sets (above); {}", findings.size(),
                                         all ? "the certificates of the other hold." : "and some certificates fail.");
  s += fmt::format("\n{} ({:.3f} s)\n", verdict, seconds);
  return s;
}

std::string sets_report_mpt3(const std::vector<design::TubeSets>& sets, bool exact) {
  std::string out = exact ? "% MPT3, exact rationals\n" : "% MPT3, 17-digit decimals (--exact for fractions)\n";
  for (const design::TubeSets& t : sets) {
    const SetBundle& s = t.sets;
    const std::string& k = t.model.key;
    out += t.model.W.to_mpt3(k + "_W", exact) + "\n";
    if (s.explicit_sets) {
      out += s.Z.to_mpt3(k + "_Z", exact) + "\n";
    } else {
      // MPT3 has no zonotope class: the generator form as matrices, Z = c + G [-1, 1]^m.
      const Zonotope& Z = *s.Z_zonotope;
      auto mat = [&](const QMatrix& M) {
        std::string o = "[";
        for (Eigen::Index i = 0; i < M.rows(); ++i) {
          for (Eigen::Index j = 0; j < M.cols(); ++j)
            o += (j ? " " : "") + (exact ? to_exact_string(M(i, j)) : to_decimal_string(M(i, j), 17));
          o += i + 1 < M.rows() ? "; " : "";
        }
        return o + "]";
      };
      out += "% " + k + "_Z is the zonotope c + G*[-1,1]^m (its H-form is not formed; --explicit forms it)\n";
      out += k + "_Z_c = " + mat(QMatrix(Z.centre())) + ";\n" + k + "_Z_G = " + mat(Z.generators()) + ";\n";
    }
    out += s.X_bar.to_mpt3(k + "_X_bar", exact) + "\n";
    out += s.U_bar.to_mpt3(k + "_U_bar", exact) + "\n" + s.Xf_bar.to_mpt3(k + "_Xf_bar", exact) + "\n";
    out += s.Xf_nominal.to_mpt3(k + "_Xf_nominal", exact) + "\n";
    for (std::size_t j = 0; j < s.K_bar.size(); ++j)
      out += s.K_bar[j].to_mpt3(k + "_K_bar_" + std::to_string(j), exact) + "\n";
    if (s.explicit_sets) out += s.K_H.to_mpt3(k + "_K_H", exact) + "\n";
    else out += "% " + k + "_K_H = " + k + "_K_bar_" + std::to_string(s.K_bar.size() - 1) + " + " + k + "_Z (Minkowski sum, not formed)\n";
  }
  return out;
}

std::string sets_figure_svg(const design::Design& d, const design::TubeSets& sets) {
  return svg_figure_impl(d.problem, sets);
}

}  // namespace tubecert::io
