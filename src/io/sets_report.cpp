// The sets report (include/tubecert/io/sets_report.h).
#include "tubecert/io/sets_report.h"

#include <fmt/core.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <sstream>

#include "io/json_util.h"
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

nlohmann::json model_json(const design::TubeSets& r, bool exact) {
  const SetBundle& s = r.sets;
  nlohmann::json j;
  j["B"] = io::to_json_vector(to_double(QVector(r.model.B.col(0))));
  j["K"] = io::to_json_vector(Eigen::VectorXd(r.model.K_double.row(0).transpose()));
  j["K_note"] = "LQR gain dlqr(A_m, B, Q, R) in double, u = K x, used as the exact rational value of those doubles";
  j["closed_loop_spectral_radius"] = r.model.closed_loop_radius;
  j["W"] = set_json(r.model.W, exact);
  j["W"]["source"] = r.model.W_source;
  j["W"]["key"] = r.model.W_key;
  j["Z"] = set_json(s.Z, exact);
  j["X_bar"] = set_json(s.X_bar, exact);
  j["U_bar"] = set_json(s.U_bar, exact);
  j["Xf_bar"] = set_json(s.Xf_bar, exact);
  j["Xf_bar"]["gilbert_tan_steps"] = s.Xf_bar_iterations;
  j["Xf_nominal"] = set_json(s.Xf_nominal, exact);
  j["Xf_nominal"]["gilbert_tan_steps"] = s.Xf_nominal_iterations;
  nlohmann::json kb = nlohmann::json::array();
  for (const Polytope& k : s.K_bar) kb.push_back(set_json(k, exact));
  j["K_bar"] = kb;
  j["K_H"] = set_json(s.K_H, exact);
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
  t += fmt::format("K = {} (LQR gain for (A_m, B, Q, R) in double, u = K x, taken exactly); "
                   "spectral radius of A_K {:.4g}\n",
                   vector_text(r.model.K.row(0).transpose(), 8), r.model.closed_loop_radius);
  t += fmt::format("W = {}   source: {}\n", box_text(r.model.W, 8), r.model.W_source);
  t += fmt::format("mRPI (M20): eps = {}, s = {}, alpha = {}, M(s) = {}, achieved precision {}\n",
                   to_decimal_string(s.mrpi.epsilon, 6), s.mrpi.s, to_decimal_string(s.mrpi.alpha, 6),
                   to_decimal_string(s.mrpi.M, 6), to_decimal_string(s.mrpi.achieved_precision, 6));
  t += fmt::format("  {:<12} {:>6} {:>8}   {:<14} {}\n", "set", "facets", "vertices",
                   r.model.X.dim() == 2 ? "area" : "volume", "bounding box");
  t += set_line("Z", s.Z);
  t += set_line("X_bar", s.X_bar);
  t += set_line("U_bar", s.U_bar);
  t += set_line("Xf_bar", s.Xf_bar);
  t += set_line("Xf_nominal", s.Xf_nominal);
  for (std::size_t j = 0; j < s.K_bar.size(); ++j) t += set_line("K_bar[" + std::to_string(j) + "]", s.K_bar[j]);
  t += set_line("K_H", s.K_H);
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

double nice_step(double range) {
  const double raw = range / 8;
  const double p = std::pow(10.0, std::floor(std::log10(raw)));
  for (double m : {1.0, 2.0, 2.5, 5.0, 10.0})
    if (m * p >= raw) return m * p;
  return 10 * p;
}

std::string svg_figure_impl(const Problem& p, const design::TubeSets& r) {
  const SetBundle& s = r.sets;
  const Eigen::MatrixXd XV = r.model.X.vertices_double();
  double xlo = XV.col(0).minCoeff(), xhi = XV.col(0).maxCoeff();
  double ylo = XV.col(1).minCoeff(), yhi = XV.col(1).maxCoeff();
  const double padx = 0.06 * (xhi - xlo), pady = 0.06 * (yhi - ylo);
  xlo -= padx, xhi += padx, ylo -= pady, yhi += pady;
  const double W = 760, left = 70, right = 220, top = 50, bottom = 60;
  const double plot_w = W - left - right;
  const double scale = plot_w / (xhi - xlo);  // equal scale on both axes
  const double plot_h = scale * (yhi - ylo);
  const double Hh = top + plot_h + bottom;
  auto px = [&](double x) { return left + (x - xlo) * scale; };
  auto py = [&](double y) { return top + (yhi - y) * scale; };
  std::ostringstream o;
  o << fmt::format("<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{:.0f}\" height=\"{:.0f}\" "
                   "viewBox=\"0 0 {:.0f} {:.0f}\" font-family=\"sans-serif\" font-size=\"13\">\n",
                   W, Hh, W, Hh);
  o << fmt::format("<rect width=\"{:.0f}\" height=\"{:.0f}\" fill=\"white\"/>\n", W, Hh);
  o << fmt::format("<text x=\"{:.1f}\" y=\"24\" font-size=\"16\">{}: {} (exact sets)</text>\n", left,
                   p.name, r.model.key == "rmpc" ? "RMPC" : "RMPC-l1");
  // Grid and ticks.
  const double sx = nice_step(xhi - xlo), sy = nice_step(yhi - ylo);
  o << "<g stroke=\"#e4e4e4\" stroke-width=\"1\">\n";
  for (double x = std::ceil(xlo / sx) * sx; x <= xhi + 1e-12; x += sx)
    o << fmt::format("<line x1=\"{:.2f}\" y1=\"{:.2f}\" x2=\"{:.2f}\" y2=\"{:.2f}\"/>\n", px(x), py(ylo), px(x), py(yhi));
  for (double y = std::ceil(ylo / sy) * sy; y <= yhi + 1e-12; y += sy)
    o << fmt::format("<line x1=\"{:.2f}\" y1=\"{:.2f}\" x2=\"{:.2f}\" y2=\"{:.2f}\"/>\n", px(xlo), py(y), px(xhi), py(y));
  o << "</g>\n";
  o << fmt::format("<rect x=\"{:.2f}\" y=\"{:.2f}\" width=\"{:.2f}\" height=\"{:.2f}\" fill=\"none\" stroke=\"#444\"/>\n",
                   left, top, plot_w, plot_h);
  o << "<g fill=\"#333\" text-anchor=\"middle\">\n";
  for (double x = std::ceil(xlo / sx) * sx; x <= xhi + 1e-12; x += sx)
    o << fmt::format("<text x=\"{:.2f}\" y=\"{:.2f}\">{:g}</text>\n", px(x), top + plot_h + 18, std::abs(x) < 1e-12 ? 0.0 : x);
  o << "</g>\n<g fill=\"#333\" text-anchor=\"end\">\n";
  for (double y = std::ceil(ylo / sy) * sy; y <= yhi + 1e-12; y += sy)
    o << fmt::format("<text x=\"{:.2f}\" y=\"{:.2f}\">{:g}</text>\n", left - 6, py(y) + 4, std::abs(y) < 1e-12 ? 0.0 : y);
  o << "</g>\n";
  o << fmt::format("<text x=\"{:.2f}\" y=\"{:.2f}\" text-anchor=\"middle\">x1</text>\n", left + plot_w / 2, top + plot_h + 42);
  o << fmt::format("<text x=\"20\" y=\"{:.2f}\" text-anchor=\"middle\" transform=\"rotate(-90 20 {:.2f})\">x2</text>\n",
                   top + plot_h / 2, top + plot_h / 2);
  // Axes through the origin.
  if (xlo < 0 && xhi > 0)
    o << fmt::format("<line x1=\"{:.2f}\" y1=\"{:.2f}\" x2=\"{:.2f}\" y2=\"{:.2f}\" stroke=\"#999\" stroke-width=\"1\"/>\n",
                     px(0), py(ylo), px(0), py(yhi));
  if (ylo < 0 && yhi > 0)
    o << fmt::format("<line x1=\"{:.2f}\" y1=\"{:.2f}\" x2=\"{:.2f}\" y2=\"{:.2f}\" stroke=\"#999\" stroke-width=\"1\"/>\n",
                     px(xlo), py(0), px(xhi), py(0));
  struct Layer {
    std::string label;
    const Polytope* P;
    std::string fill, stroke, dash;
    double opacity;
  };
  const std::vector<Layer> layers{
      {"X (state constraints)", &r.model.X, "none", "#222222", "", 0},
      {"X̄ = X ⊖ Z", &s.X_bar, "none", "#1f5fbf", "6 4", 0},
      {"K_H = K̄_H ⊕ Z (H = " + std::to_string(r.model.H) + ")", &s.K_H, "#4caf50", "#2e7d32", "", 0.35},
      {"X̄f (terminal set)", &s.Xf_bar, "#ff9800", "#e65100", "", 0.55},
      {"Z (tube cross-section)", &s.Z, "#e53935", "#b71c1c", "", 0.6},
  };
  for (const Layer& l : layers) {
    if (l.P->is_empty() || l.P->num_vertices() < 3) continue;
    const Eigen::MatrixXd V = l.P->vertices_double();  // counter-clockwise in 2-D
    o << "<polygon points=\"";
    for (Eigen::Index k = 0; k < V.rows(); ++k) o << fmt::format("{}{:.2f},{:.2f}", k ? " " : "", px(V(k, 0)), py(V(k, 1)));
    o << fmt::format("\" fill=\"{}\" fill-opacity=\"{:.2f}\" stroke=\"{}\" stroke-width=\"1.6\"{}/>\n", l.fill,
                     l.opacity, l.stroke, l.dash.empty() ? "" : " stroke-dasharray=\"" + l.dash + "\"");
  }
  // Legend.
  const double lx = left + plot_w + 16;
  double ly = top + 10;
  o << fmt::format("<text x=\"{:.2f}\" y=\"{:.2f}\" font-weight=\"bold\">Legend</text>\n", lx, ly);
  ly += 14;
  for (const Layer& l : layers) {
    o << fmt::format("<rect x=\"{:.2f}\" y=\"{:.2f}\" width=\"22\" height=\"12\" fill=\"{}\" fill-opacity=\"{:.2f}\" "
                     "stroke=\"{}\" stroke-width=\"1.6\"{}/>\n",
                     lx, ly, l.fill == "none" ? "white" : l.fill, l.fill == "none" ? 1.0 : l.opacity, l.stroke,
                     l.dash.empty() ? "" : " stroke-dasharray=\"" + l.dash + "\"");
    o << fmt::format("<text x=\"{:.2f}\" y=\"{:.2f}\" font-size=\"11\">{}</text>\n", lx + 28, ly + 10, l.label);
    ly += 22;
  }
  ly += 8;
  o << fmt::format("<text x=\"{:.2f}\" y=\"{:.2f}\" font-size=\"11\">area K_H = {:.4g}</text>\n", lx, ly,
                   to_double(s.K_H.volume()));
  o << fmt::format("<text x=\"{:.2f}\" y=\"{:.2f}\" font-size=\"11\">mRPI: s = {}, α = {:.3g}</text>\n", lx, ly + 16,
                   s.mrpi.s, to_double(s.mrpi.alpha));
  o << fmt::format("<text x=\"{:.2f}\" y=\"{:.2f}\" font-size=\"11\">certificates: {}</text>\n", lx, ly + 32,
                   s.all_certificates_hold() ? "all hold" : "FAILED");
  o << "</svg>\n";
  return o.str();
}


}  // namespace

std::string sets_report_json(const design::Design& d, const std::vector<design::TubeSets>& sets, bool exact,
                             double seconds, int indent) {
  const Problem& p = d.problem;
  bool all = true;
  for (const design::TubeSets& t : sets) all = all && t.sets.all_certificates_hold();
  nlohmann::json j;
  j["problem"] = p.name;
  j["file"] = p.source_file;
  j["numbers"] = "sets computed and certified in exact rational arithmetic; decimals are the nearest doubles; "
                 "K is a double LQR gain taken exactly";
  j["input_constraint"] = {{"V", {to_double(p.V.lo), to_double(p.V.hi)}},
                           {"note", "the MPC layer constrains its own signal v to V (METHOD §4)"}};
  for (const design::TubeSets& t : sets) j[t.model.key] = model_json(t, exact);
  j["all_certificates_hold"] = all;
  j["seconds"] = seconds;
  return j.dump(indent);
}

std::string sets_report_text(const design::Design& d, const std::vector<design::TubeSets>& sets, double seconds) {
  const Problem& p = d.problem;
  bool all = true;
  for (const design::TubeSets& t : sets) all = all && t.sets.all_certificates_hold();
  std::string s = fmt::format("tubecert sets: {} ({})\n", p.name, p.source_file);
  s += "Sets computed and certified in exact rational arithmetic; K is the double LQR gain taken "
       "exactly as the rational it is.\n";
  s += fmt::format("X = {}; MPC input constraint V = [{}, {}] on the outer signal v (METHOD §4)\n",
                   box_text(design::to_polytope(p.X)), to_decimal_string(p.V.lo), to_decimal_string(p.V.hi));
  if (!p.k_m.isZero()) s += "Note: k_m != 0, so the tube guarantees cover v in V, not the plant input u in U.\n";
  for (const design::TubeSets& t : sets) s += model_text(t);
  s += fmt::format("\n{} ({:.3f} s)\n", all ? "All certificates hold." : "SOME CERTIFICATES FAIL.", seconds);
  return s;
}

std::string sets_report_mpt3(const std::vector<design::TubeSets>& sets, bool exact) {
  std::string out = exact ? "% MPT3, exact rationals\n" : "% MPT3, 17-digit decimals (--exact for fractions)\n";
  for (const design::TubeSets& t : sets) {
    const SetBundle& s = t.sets;
    const std::string& k = t.model.key;
    out += t.model.W.to_mpt3(k + "_W", exact) + "\n";
    out += s.Z.to_mpt3(k + "_Z", exact) + "\n" + s.X_bar.to_mpt3(k + "_X_bar", exact) + "\n";
    out += s.U_bar.to_mpt3(k + "_U_bar", exact) + "\n" + s.Xf_bar.to_mpt3(k + "_Xf_bar", exact) + "\n";
    out += s.Xf_nominal.to_mpt3(k + "_Xf_nominal", exact) + "\n";
    for (std::size_t j = 0; j < s.K_bar.size(); ++j)
      out += s.K_bar[j].to_mpt3(k + "_K_bar_" + std::to_string(j), exact) + "\n";
    out += s.K_H.to_mpt3(k + "_K_H", exact) + "\n";
  }
  return out;
}

std::string sets_figure_svg(const design::Design& d, const design::TubeSets& sets) {
  return svg_figure_impl(d.problem, sets);
}

}  // namespace tubecert::io
