// tubecert sets FILE: the polytopic sets of the tube MPC for both prediction models
// (METHOD §3, (M20), (M24)) with their certificates (§6). docs/sets.md, docs/certificates.md.
//
// Models (METHOD §4): "rmpc" is (A_m, b, W), "rmpc_l1" is (A_m, b_ℓ1, W_ℓ1). The input
// constraint of the MPC layer is V (the bound on the outer signal v; defaults to U).
// K = the LQR gain dlqr(A_m, B, Q, R) in double, taken exactly (u = K x).
// W: disturbance.W of the problem file if given, else (M21a). W_ℓ1: disturbance.W_l1 if
// given, else the experiment (M21b) — the box {‖w‖∞ <= max recorded ‖w(k)‖∞}, the double
// maximum taken exactly.
#include <fmt/core.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "cli/command.h"
#include "io/json_util.h"
#include "tubecert/adaptive/l1_controller.h"
#include "tubecert/eval/disturbance.h"
#include "tubecert/geometry/exact_poly.h"
#include "tubecert/invariance/set_bundle.h"
#include "tubecert/io/problem_file.h"
#include "tubecert/lti/riccati.h"

namespace tubecert::cli {
namespace {

struct SetsArgs {
  std::string file;
  bool exact = false;
  std::string svg_dir;
  bool mpt3 = false;
};

// One prediction model with where its data came from.
struct ModelRun {
  std::string key;    // "rmpc" / "rmpc_l1"
  std::string title;  // for the text report
  SetModel model;
  Eigen::MatrixXd K_double;
  double closed_loop_radius = 0;
  std::string W_source;
  std::string W_key;  // problem-file key of the W used / that would override it
  SetBundle sets;
  double seconds = 0;
};

Polytope to_polytope(const HalfspaceSet& h) { return Polytope::from_halfspaces(h.A, h.b); }

Polytope interval(const Interval& I) {
  QVector lo(1), hi(1);
  lo(0) = I.lo;
  hi(0) = I.hi;
  return Polytope::box(lo, hi);
}

std::string vec_text(const QVector& v, int digits = 6) {
  std::string s = "[";
  for (Eigen::Index i = 0; i < v.size(); ++i) s += (i ? ", " : "") + to_decimal_string(v(i), digits);
  return s + "]";
}

std::string box_text(const Polytope& P, int digits = 6) {
  if (P.is_empty()) return "empty";
  auto [lo, hi] = P.bounding_box();
  std::string s;
  for (Eigen::Index i = 0; i < lo.size(); ++i)
    s += (i ? " x " : "") + std::string("[") + to_decimal_string(lo(i), digits) + ", " +
         to_decimal_string(hi(i), digits) + "]";
  return s;
}

// The disturbance set of a model, checked for (M20)'s precondition with a user-facing message.
void check_W(const Problem& p, const Polytope& W, const std::string& key, const std::string& source) {
  bool ok = !W.is_empty() && W.is_full_dimensional();
  if (ok)
    for (Eigen::Index i = 0; i < W.b().size(); ++i)
      if (W.b()(i) <= 0) ok = false;
  if (!ok)
    throw InputError(p.source_file, key,
                     "a disturbance set with the origin in its interior ((M20) divides by its offsets)",
                     source + " gives " + box_text(W) +
                         (W.is_full_dimensional() ? "" : " (lower-dimensional)") +
                         "; give " + key + " explicitly as a full-dimensional set around 0");
}

ModelRun make_run(const Problem& p, const std::string& key, const QVector& B, const Polytope& W,
                  std::string W_source, std::string W_key) {
  ModelRun r;
  r.key = key;
  r.title = key == "rmpc" ? "RMPC model (A_m, b, W)" : "RMPC-l1 model (A_m, b_l1, W_l1)";
  const QMatrix A_m = p.A_m();
  Eigen::MatrixXd R(1, 1);
  R(0, 0) = to_double(p.R);
  lti::LqrResult lqr = lti::dlqr(to_double(A_m), to_double(QMatrix(B)), to_double(p.Q), R);
  r.K_double = lqr.K;
  r.closed_loop_radius = lqr.closed_loop_radius;
  r.model.A = A_m;
  r.model.B = B;
  r.model.K = from_double(Eigen::MatrixXd(lqr.K));  // the double gain, taken exactly
  r.model.W = W.remove_redundancy();
  r.model.X = to_polytope(p.X);
  r.model.U = interval(p.V);
  r.model.H = p.H;
  r.model.epsilon = p.mrpi_epsilon;
  r.W_source = std::move(W_source);
  r.W_key = std::move(W_key);
  check_W(p, r.model.W, r.W_key, r.W_source);
  if (!is_schur_stable(QMatrix(r.model.A + r.model.B * r.model.K)))
    throw std::runtime_error("the LQR gain for " + key + ", taken exactly, does not make A_m + B K Schur stable");
  return r;
}

// ---- JSON ----------------------------------------------------------------------------------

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

nlohmann::json model_json(const ModelRun& r, bool exact) {
  const SetBundle& s = r.sets;
  nlohmann::json j;
  j["B"] = io::to_json_vector(to_double(QVector(r.model.B.col(0))));
  j["K"] = io::to_json_vector(Eigen::VectorXd(r.K_double.row(0).transpose()));
  j["K_note"] = "LQR gain dlqr(A_m, B, Q, R) in double, u = K x, used as the exact rational value of those doubles";
  j["closed_loop_spectral_radius"] = r.closed_loop_radius;
  j["W"] = set_json(r.model.W, exact);
  j["W"]["source"] = r.W_source;
  j["W"]["key"] = r.W_key;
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

// ---- text ----------------------------------------------------------------------------------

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

std::string model_text(const ModelRun& r) {
  const SetBundle& s = r.sets;
  std::string t;
  t += fmt::format("\n== {} ==\n", r.title);
  t += fmt::format("B = {}\n", vec_text(QVector(r.model.B.col(0)), 8));
  t += fmt::format("K = {} (LQR gain for (A_m, B, Q, R) in double, u = K x, taken exactly); "
                   "spectral radius of A_K {:.4g}\n",
                   vec_text(r.model.K.row(0).transpose(), 8), r.closed_loop_radius);
  t += fmt::format("W = {}   source: {}\n", box_text(r.model.W, 8), r.W_source);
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

// ---- SVG -----------------------------------------------------------------------------------

double nice_step(double range) {
  const double raw = range / 8;
  const double p = std::pow(10.0, std::floor(std::log10(raw)));
  for (double m : {1.0, 2.0, 2.5, 5.0, 10.0})
    if (m * p >= raw) return m * p;
  return 10 * p;
}

std::string svg_figure(const Problem& p, const ModelRun& r) {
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
                   p.name, r.key == "rmpc" ? "RMPC" : "RMPC-l1");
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

void write_atomically(const std::filesystem::path& path, const std::string& text) {
  const std::filesystem::path tmp = path.string() + ".tmp";
  {
    std::ofstream f(tmp, std::ios::binary);
    if (!f) throw InputError(path.string(), "", "a writable file", "cannot open for writing");
    f << text;
    if (!f) throw InputError(path.string(), "", "a writable file", "write failed");
  }
  std::filesystem::rename(tmp, path);
}

// ---- the command ---------------------------------------------------------------------------

std::function<int(const GlobalOptions&)> setup_sets(CLI::App& app) {
  auto args = std::make_shared<SetsArgs>();
  CLI::App* sub = app.add_subcommand(
      "sets",
      "Exact tube-MPC sets for the models (b, W) and (b_l1, W_l1): mRPI outer approximation Z (M20), "
      "tightened X_bar, U_bar, terminal sets, robust controllable sets K_bar_j and K_H (M24), each "
      "with its certificates (METHOD §6). Exit 1 if a certificate fails.");
  sub->add_option("file", args->file, "Problem file (YAML)")->required();
  sub->add_flag("--exact", args->exact,
                "With --json: add every set as exact rationals under \"exact\"; with --mpt3: print fractions");
  sub->add_option("--svg", args->svg_dir, "Write one SVG figure per model into DIR (2-D problems)");
  sub->add_flag("--mpt3", args->mpt3, "Print every set as an MPT3 Polyhedron('H', [A b]) line");
  return [args](const GlobalOptions& g) {
    Problem p = io::load_problem(args->file);
    const auto t_start = std::chrono::steady_clock::now();
    // W (M21a) or disturbance.W.
    Polytope W;
    std::string W_source;
    if (p.W_given) {
      W = to_polytope(*p.W_given);
      W_source = "given in the problem file (disturbance.W)";
    } else {
      eval::WBox wb = eval::compute_W(p);
      W = Polytope::box(wb.lo, wb.hi);
      W_source = "(M21a): bounding box of b(theta^T x + xi) over the vertices of Theta, X, Xi (exact)";
    }
    // W_l1 (M21b) or disturbance.W_l1.
    Polytope W_l1;
    std::string W_l1_source;
    if (p.W_l1_given) {
      W_l1 = to_polytope(*p.W_l1_given);
      W_l1_source = "given in the problem file (disturbance.W_l1)";
    } else {
      eval::ExperimentResult ex = eval::run_experiment(eval::DisturbanceSetup::from_problem(p));
      const Rational w = from_double(ex.inf);
      W_l1 = Polytope::box(QVector::Constant(p.n(), Rational(-w)), QVector::Constant(p.n(), w));
      W_l1_source = fmt::format(
          "(M21b) experiment: {} simulated runs of {} steps (vertices of X and of Theta x Xi, r = +/-{:g}); "
          "max ||w(k)||_inf = {:.17g} taken exactly; an experiment, not a guarantee (see tubecert disturbance)",
          ex.runs, ex.steps, ex.r_max, ex.inf);
    }
    std::vector<ModelRun> runs;
    runs.push_back(make_run(p, "rmpc", p.b, W, W_source, "disturbance.W"));
    runs.push_back(make_run(p, "rmpc_l1", adaptive::exact_b_l1(p), W_l1, W_l1_source, "disturbance.W_l1"));
    for (ModelRun& r : runs) {
      const auto t0 = std::chrono::steady_clock::now();
      try {
        r.sets = compute_set_bundle(r.model);
      } catch (const IterationLimitError&) {
        throw;  // an iteration cap is a numerical failure (exit 3), not a finding
      } catch (const InvarianceError& e) {
        std::cerr << "tubecert: finding: " << args->file << ": " << r.key << ": " << e.what() << "\n";
        return int(kCertificateFailed);
      }
      r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    }
    const double total = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
    bool all = true;
    for (const ModelRun& r : runs) all = all && r.sets.all_certificates_hold();

    nlohmann::json j;
    j["problem"] = p.name;
    j["file"] = args->file;
    j["numbers"] = "sets computed and certified in exact rational arithmetic; decimals are the nearest doubles; "
                   "K is a double LQR gain taken exactly";
    j["input_constraint"] = {{"V", {to_double(p.V.lo), to_double(p.V.hi)}},
                             {"note", "the MPC layer constrains its own signal v to V (METHOD §4)"}};
    for (const ModelRun& r : runs) j[r.key] = model_json(r, args->exact);
    j["all_certificates_hold"] = all;
    j["seconds"] = total;
    write_result(g, "sets.json", j.dump(2) + "\n");
    if (g.json) {
      std::cout << j.dump(2) << "\n";
    } else {
      std::cout << fmt::format("tubecert sets: {} ({})\n", p.name, args->file);
      std::cout << "Sets computed and certified in exact rational arithmetic; K is the double LQR gain taken "
                   "exactly as the rational it is.\n";
      std::cout << fmt::format("X = {}; MPC input constraint V = [{}, {}] on the outer signal v (METHOD §4)\n",
                               box_text(to_polytope(p.X)), to_decimal_string(p.V.lo), to_decimal_string(p.V.hi));
      if (!p.k_m.isZero())
        std::cout << "Note: k_m != 0, so the tube guarantees cover v in V, not the plant input u in U.\n";
      for (const ModelRun& r : runs) std::cout << model_text(r);
      std::cout << fmt::format("\n{} ({:.3f} s)\n", all ? "All certificates hold." : "SOME CERTIFICATES FAIL.", total);
    }
    if (args->mpt3) {
      std::ostream& out = g.json ? std::cerr : std::cout;
      out << (args->exact ? "% MPT3, exact rationals\n" : "% MPT3, 17-digit decimals (--exact for fractions)\n");
      for (const ModelRun& r : runs) {
        const SetBundle& s = r.sets;
        out << r.model.W.to_mpt3(r.key + "_W", args->exact) << "\n";
        out << s.Z.to_mpt3(r.key + "_Z", args->exact) << "\n" << s.X_bar.to_mpt3(r.key + "_X_bar", args->exact) << "\n";
        out << s.U_bar.to_mpt3(r.key + "_U_bar", args->exact) << "\n" << s.Xf_bar.to_mpt3(r.key + "_Xf_bar", args->exact) << "\n";
        out << s.Xf_nominal.to_mpt3(r.key + "_Xf_nominal", args->exact) << "\n";
        for (std::size_t j = 0; j < s.K_bar.size(); ++j)
          out << s.K_bar[j].to_mpt3(r.key + "_K_bar_" + std::to_string(j), args->exact) << "\n";
        out << s.K_H.to_mpt3(r.key + "_K_H", args->exact) << "\n";
      }
    }
    if (!args->svg_dir.empty()) {
      if (p.n() != 2) {
        std::cerr << "tubecert: note: --svg draws 2-D problems only (this one has n = " << p.n() << ")\n";
      } else {
        std::filesystem::create_directories(args->svg_dir);
        for (const ModelRun& r : runs) {
          const std::filesystem::path f = std::filesystem::path(args->svg_dir) / ("sets_" + r.key + ".svg");
          write_atomically(f, svg_figure(p, r));
          if (!g.json) std::cout << "wrote " << f.string() << "\n";
        }
      }
    }
    return all ? int(kOk) : int(kCertificateFailed);
  };
}

}  // namespace
TUBECERT_REGISTER_COMMAND("sets", setup_sets);
}  // namespace tubecert::cli
