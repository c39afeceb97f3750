// The outputs of `tubecert tune` (tune/report.h).
#include "tubecert/tune/report.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "io/json_envelope.h"
#include "io/json_util.h"
#include "io/svg_plot.h"
#include "tubecert/io/problem_writer.h"

namespace tubecert::tune {

namespace {

std::string value_text(const std::optional<Rational>& v) { return v ? io::exact_number_text(*v) : std::string("—"); }

std::string number_text(const std::optional<double>& v) { return v ? fmt::format("{:.8g}", *v) : std::string("—"); }

std::string scale_name(io::TuneScale s) { return s == io::TuneScale::Log ? "log" : "lin"; }

std::string gate_text(const Options& o) {
  std::string s = o.gate == Gate::All ? "every line of the certify run"
                                      : "the lines of " + std::string(o.model == "rmpc" ? "RMPC" : "RMPC-L1") +
                                            " and the premises of the theory";
  bool sweep = o.sweep;
  for (Objective ob : o.objectives) sweep = sweep || needs_sweep(ob);
  s += sweep ? ", with the sweep" : ", without the sweep";
  s += o.adversarial ? ", with the adversarial search" : ", without the adversarial search";
  return s;
}

std::string csv_field(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string out = "\"";
  for (char c : s) out += c == '"' ? std::string("\"\"") : c == '\n' ? std::string(" ") : std::string(1, c);
  return out + "\"";
}

nlohmann::json opt_number(const std::optional<double>& v) {
  return v && std::isfinite(*v) ? nlohmann::json(*v) : nlohmann::json(nullptr);
}

}  // namespace

std::optional<Improvement> improvement(const Result& r, int index, std::size_t k) {
  if (r.candidates.empty() || index < 0 || static_cast<std::size_t>(index) >= r.candidates.size()) return std::nullopt;
  const auto& a = r.candidates[static_cast<std::size_t>(index)].objectives;
  const auto& s = r.candidates[0].objectives;
  if (k >= a.size() || !a[k] || !s[k]) return std::nullopt;
  Improvement im;
  const double sign = maximised(r.options.objectives[k]) ? 1 : -1;
  im.absolute = sign * (*a[k] - *s[k]);
  if (*s[k] != 0) im.relative = im.absolute / std::abs(*s[k]);
  return im;
}

std::string tuned_problem_file(const Problem& base, const Result& r, int index, const Provenance& from) {
  const Candidate& c = r.candidates[static_cast<std::size_t>(index)];
  const Options& o = r.options;
  std::vector<std::string> h;
  h.push_back(fmt::format("Tuned by tubecert tune (tubecert {}) from {}:", io::tubecert_version(), from.problem_file));
  if (!from.command_line.empty()) h.push_back("  " + from.command_line);
  h.push_back(fmt::format("Candidate {} of {} evaluated ({} stage), accepted by the gate: {}.", c.index,
                          r.candidates.size(), c.stage, gate_text(o)));
  for (std::size_t k = 0; k < o.objectives.size(); ++k) {
    std::string line = fmt::format("Objective {} = {} ({}); the shipped design: {}", objective_title(o.objectives[k], o.model),
                                   number_text(c.objectives[k]), maximised(o.objectives[k]) ? "maximised" : "minimised",
                                   number_text(r.candidates[0].objectives[k]));
    if (const auto im = improvement(r, index, k); im && im->relative)
      line += fmt::format(" ({:+.4g} %)", 100 * *im->relative);
    h.push_back(line + ".");
  }
  std::string changed;
  for (std::size_t d = 0; d < o.vary.size(); ++d)
    changed += fmt::format("{}{} {} -> {}", changed.empty() ? "" : "; ", o.vary[d].key.name(),
                           value_text(r.candidates[0].values[d]), value_text(c.values[d]));
  h.push_back("Changed: " + changed + ".");
  h.push_back("Every other value is the original's, written out with its default where the original left it out");
  h.push_back("(the original's comments, plant.sample_time and its tune: section are not copied).");
  h.push_back("The full certify run of this file is certify.txt and certify.json beside it; the chosen design is");
  h.push_back("certified, not proven optimal (docs/tune.md).");
  Problem p = apply(base, o.vary, c.values);
  return io::problem_yaml(p, h);
}

std::string candidates_csv(const Result& r) {
  const Options& o = r.options;
  std::ostringstream s;
  s << "index,stage,status,in_box";
  for (const io::TuneRange& v : o.vary) s << "," << csv_field(v.key.name());
  for (Objective ob : o.objectives) s << "," << objective_name(ob);
  s << ",lambda_theta,gamma0_star,kh_rmpc,kh_rmpc_l1,checks,failed,findings,reason\n";
  for (const Candidate& c : r.candidates) {
    s << c.index << "," << c.stage << "," << status_name(c.status) << "," << (c.in_box ? "true" : "false");
    for (const auto& v : c.values) s << "," << (v ? io::exact_number_text(*v) : "");
    for (const auto& v : c.objectives) s << "," << (v ? fmt::format("{:.17g}", *v) : "");
    for (const auto& v : {c.lambda_theta, c.gamma0_star, c.kh_rmpc, c.kh_rmpc_l1})
      s << "," << (v ? fmt::format("{:.17g}", *v) : "");
    s << "," << c.checks << "," << c.failed << "," << c.findings << "," << csv_field(c.reason) << "\n";
  }
  return s.str();
}

std::string result_json(const Problem& base, const Result& r, const std::vector<FinalRun>& finals,
                        const Provenance& from, const std::vector<std::pair<std::string, double>>& timings,
                        const std::vector<std::string>& files) {
  const Options& o = r.options;
  nlohmann::json j;
  io::put_envelope(j, "tune", base.name, from.problem_file);
  nlohmann::json objectives = nlohmann::json::array();
  for (Objective ob : o.objectives)
    objectives.push_back({{"name", objective_name(ob)},
                          {"title", objective_title(ob, o.model)},
                          {"direction", maximised(ob) ? "max" : "min"}});
  j["objectives"] = objectives;
  j["model"] = o.model;
  j["gate"] = o.gate == Gate::All ? "all" : "model";
  bool sweep = o.sweep;
  for (Objective ob : o.objectives) sweep = sweep || needs_sweep(ob);
  j["candidate_sweep"] = sweep;
  j["candidate_adversarial"] = o.adversarial;
  j["budget"] = o.budget;
  j["seed"] = o.seed;
  nlohmann::json vary = nlohmann::json::array();
  for (std::size_t d = 0; d < o.vary.size(); ++d) {
    const io::TuneRange& v = o.vary[d];
    const auto shipped = r.candidates.empty() ? std::optional<Rational>() : r.candidates[0].values[d];
    vary.push_back({{"key", v.key.name()},
                    {"lo", io::exact_number_text(v.lo)},
                    {"hi", io::exact_number_text(v.hi)},
                    {"scale", scale_name(v.effective_scale())},
                    {"shipped", shipped ? nlohmann::json(io::exact_number_text(*shipped)) : nlohmann::json(nullptr)}});
  }
  j["vary"] = vary;
  nlohmann::json cands = nlohmann::json::array();
  std::map<std::string, int> counts = {{"accepted", 0}, {"rejected", 0}, {"invalid", 0}, {"error", 0}, {"not_run", 0}};
  for (const Candidate& c : r.candidates) {
    nlohmann::json values = nlohmann::json::array(), numbers = nlohmann::json::array(), obj = nlohmann::json::array();
    for (const auto& v : c.values) {
      values.push_back(v ? nlohmann::json(io::exact_number_text(*v)) : nlohmann::json(nullptr));
      numbers.push_back(v ? nlohmann::json(to_double(*v)) : nlohmann::json(nullptr));
    }
    for (const auto& v : c.objectives) obj.push_back(opt_number(v));
    ++counts[status_name(c.status)];
    cands.push_back({{"index", c.index},
                     {"stage", c.stage},
                     {"values", values},
                     {"values_double", numbers},
                     {"in_box", c.in_box},
                     {"status", status_name(c.status)},
                     {"reason", c.reason},
                     {"objectives", obj},
                     {"lambda_theta", opt_number(c.lambda_theta)},
                     {"gamma0_star", opt_number(c.gamma0_star)},
                     {"kh_rmpc", opt_number(c.kh_rmpc)},
                     {"kh_rmpc_l1", opt_number(c.kh_rmpc_l1)},
                     {"checks", c.checks},
                     {"failed", c.failed},
                     {"findings", c.findings}});
  }
  j["candidates"] = cands;
  nlohmann::json cj = counts;
  cj["not_started"] = r.not_started;
  j["counts"] = cj;
  j["stopped_by_deadline"] = r.stopped_by_deadline;
  j["best"] = r.best ? nlohmann::json(*r.best) : nlohmann::json(nullptr);
  j["pareto"] = r.pareto;
  nlohmann::json imp = nullptr;
  if (r.best)
    if (const auto im = improvement(r, *r.best, 0))
      imp = {{"absolute", im->absolute}, {"relative", opt_number(im->relative)}};
  j["improvement"] = imp;
  nlohmann::json fin = nlohmann::json::array();
  for (const FinalRun& f : finals) {
    const certify::Report& rep = f.report;
    nlohmann::json checks = nlohmann::json::array();
    for (const eval::CheckLine& c : rep.checks)
      checks.push_back({{"name", c.name}, {"holds", c.holds}, {"finding_only", c.finding_only}, {"detail", c.detail}});
    nlohmann::json fo = nlohmann::json::array();
    for (const auto& v : f.objectives) fo.push_back(opt_number(v));
    fin.push_back({{"candidate", f.candidate},
                   {"passed", rep.passed()},
                   {"gate_passed", f.gate_passed},
                   {"gate_failure", f.gate_failure ? nlohmann::json(f.gate_failure->name + ": " + f.gate_failure->detail)
                                                   : nlohmann::json(nullptr)},
                   {"objectives", fo},
                   {"checks", checks}});
  }
  j["final"] = fin;
  j["files"] = files;
  nlohmann::json t = nlohmann::json::object();
  for (const auto& [stage, s] : timings) t[stage] = s;
  nlohmann::json per = nlohmann::json::array();
  for (const Candidate& c : r.candidates) per.push_back(c.seconds);
  t["candidates"] = per;
  j["timings"] = t;
  return io::dump_json(j, 2) + "\n";
}

// ---- the figure ------------------------------------------------------------------------------

namespace {

namespace svg = io::svg;

svg::Style dot_style(const std::string& fill, const std::string& stroke, double width = 1) {
  svg::Style s;
  s.fill = fill;
  s.stroke = stroke;
  s.stroke_width = width;
  return s;
}

const std::string kAccepted = "#1f77b4", kRejected = "#9a9a9a", kShipped = "#ff7f0e", kBest = "#d62728";

Eigen::MatrixXd points_of(const std::vector<std::pair<double, double>>& p) {
  Eigen::MatrixXd m(static_cast<Eigen::Index>(p.size()), 2);
  for (std::size_t i = 0; i < p.size(); ++i) m(static_cast<Eigen::Index>(i), 0) = p[i].first, m(static_cast<Eigen::Index>(i), 1) = p[i].second;
  return m;
}

std::pair<double, double> data_range(const std::vector<double>& v) {
  if (v.empty()) return {0, 1};
  double lo = *std::min_element(v.begin(), v.end()), hi = *std::max_element(v.begin(), v.end());
  if (!(hi > lo)) {
    const double w = std::max(std::abs(lo) * 0.05, 1e-9);
    lo -= w, hi += w;
  }
  return svg::padded(lo, hi, 0.06);
}

}  // namespace

std::string figure_svg(const Problem& base, const Result& r) {
  const Options& o = r.options;
  const std::string legend_heading = "candidates";
  std::vector<svg::LegendEntry> legend = {
      {"accepted", dot_style(kAccepted, kAccepted), svg::LegendEntry::Kind::Dot},
      {"rejected (where its value was computed)", dot_style("none", kRejected, 1.5), svg::LegendEntry::Kind::Cross},
      {"the shipped design", dot_style("none", kShipped, 2), svg::LegendEntry::Kind::Circle},
      {o.objectives.size() == 2 ? "the Pareto front" : "the chosen design", dot_style(kBest, kBest, 2),
       o.objectives.size() == 2 ? svg::LegendEntry::Kind::Line : svg::LegendEntry::Kind::Dot}};
  std::size_t without_value = 0;
  for (const Candidate& c : r.candidates)
    if (!c.objectives[0] || (o.objectives.size() == 2 && !c.objectives[1])) ++without_value;
  const std::string note =
      o.objectives.size() == 2
          ? fmt::format("{} candidates: {} accepted; {} without a value of both objectives are not drawn (a premise "
                        "fails, the tube does not fit, invalid, error, not run)",
                        r.candidates.size(), r.accepted(), without_value)
          : fmt::format("{} candidates: {} accepted; {} without an objective value (a premise fails, the tube does not "
                        "fit, invalid, error, not run) are the crosses above each panel",
                        r.candidates.size(), r.accepted(), without_value);

  if (o.objectives.size() == 2) {
    // The candidates in the plane of the two objectives; the front joined in order.
    std::vector<double> xs, ys;
    for (const Candidate& c : r.candidates)
      if (c.objectives[0] && c.objectives[1]) xs.push_back(*c.objectives[0]), ys.push_back(*c.objectives[1]);
    const auto [xlo, xhi] = data_range(xs);
    const auto [ylo, yhi] = data_range(ys);
    svg::Frame f;
    f.box = {80, 40, 560, 400};
    f.xlo = xlo, f.xhi = xhi, f.ylo = ylo, f.yhi = yhi;
    svg::Document doc(700, 560, "tune-pareto");
    doc.set_title("tune: the Pareto front of " + objective_title(o.objectives[0], o.model) + " and " +
                  objective_title(o.objectives[1], o.model) + " — " + base.name);
    svg::AxisOptions ax;
    ax.title = "Pareto front — " + base.name;
    ax.x_label = objective_title(o.objectives[0], o.model) + (maximised(o.objectives[0]) ? " (max)" : " (min)");
    ax.y_label = objective_title(o.objectives[1], o.model) + (maximised(o.objectives[1]) ? " (max)" : " (min)");
    doc.axes(f, ax);
    doc.begin_clip(f);
    std::vector<std::pair<double, double>> acc, rej, front;
    for (const Candidate& c : r.candidates) {
      if (!c.objectives[0] || !c.objectives[1]) continue;
      (c.status == Status::Accepted ? acc : rej).emplace_back(*c.objectives[0], *c.objectives[1]);
    }
    for (int i : r.pareto)
      front.emplace_back(*r.candidates[static_cast<std::size_t>(i)].objectives[0],
                         *r.candidates[static_cast<std::size_t>(i)].objectives[1]);
    if (!rej.empty()) doc.crosses(f, points_of(rej), 7, dot_style("none", kRejected, 1.5));
    if (!acc.empty()) doc.circles(f, points_of(acc), 3.5, dot_style(kAccepted, kAccepted));
    if (front.size() >= 2) doc.polyline(f, points_of(front), dot_style("none", kBest, 2));
    if (!front.empty()) doc.circles(f, points_of(front), 5, dot_style(kBest, kBest));
    if (!r.candidates.empty() && r.candidates[0].objectives[0] && r.candidates[0].objectives[1])
      doc.circles(f, points_of({{*r.candidates[0].objectives[0], *r.candidates[0].objectives[1]}}), 8,
                  dot_style("none", kShipped, 2.5));
    doc.end_clip();
    double y = doc.legend(80, 480, legend, 2, 300, legend_heading);
    y = doc.paragraph(80, y + 6, 560, note, 10);
    doc.set_height(y + 16);
    return doc.str();
  }

  // One panel per varied key: the objective against the key's value (log10 for a log range).
  const std::size_t d_count = o.vary.size();
  const int cols = d_count == 1 ? 1 : 2;
  const int rows = static_cast<int>((d_count + static_cast<std::size_t>(cols) - 1) / static_cast<std::size_t>(cols));
  const double pw = 380, ph = 250, gx = 90, gy = 90, left = 80, top = 62;
  const double width = left + cols * pw + (cols - 1) * gx + 30;
  const double legend_y = top + rows * ph + (rows - 1) * gy + 70;
  svg::Document doc(width, legend_y + 150, "tune-objective");
  doc.set_title("tune: " + objective_title(o.objectives[0], o.model) + " against each varied key — " + base.name);
  doc.text(left, 22, objective_title(o.objectives[0], o.model) + " against each varied key — " + base.name,
           "font-size=\"14\" font-weight=\"bold\"");
  std::vector<double> ys;
  for (const Candidate& c : r.candidates)
    if (c.objectives[0]) ys.push_back(*c.objectives[0]);
  auto [ylo, yhi] = data_range(ys);
  // Values over more than a decade (γ0* near the edge of A2): a log axis.
  const bool log_y = !ys.empty() && *std::min_element(ys.begin(), ys.end()) > 0 &&
                     *std::max_element(ys.begin(), ys.end()) > 10 * *std::min_element(ys.begin(), ys.end());
  if (log_y) {
    ylo = *std::min_element(ys.begin(), ys.end()) / 1.25;
    yhi = *std::max_element(ys.begin(), ys.end()) * 1.25;
  }
  for (std::size_t d = 0; d < d_count; ++d) {
    const io::TuneRange& range = o.vary[d];
    const bool log = range.effective_scale() == io::TuneScale::Log;
    const auto xv = [&](const Rational& v) { return log ? std::log10(to_double(v)) : to_double(v); };
    svg::Frame f;
    const int col = static_cast<int>(d) % cols, row = static_cast<int>(d) / cols;
    f.box = {left + col * (pw + gx), top + row * (ph + gy), pw, ph};
    const auto [xlo, xhi] = svg::padded(xv(range.lo), xv(range.hi), 0.04);
    f.xlo = xlo, f.xhi = xhi, f.ylo = ylo, f.yhi = yhi, f.log_y = log_y;
    svg::AxisOptions ax;
    ax.x_label = (log ? "log10 " : "") + range.key.name();
    ax.y_label = objective_name(o.objectives[0]) + (maximised(o.objectives[0]) ? " (max)" : " (min)") +
                 (log_y ? ", log scale" : "");
    doc.axes(f, ax);
    doc.begin_clip(f);
    std::vector<std::pair<double, double>> acc, rej, shipped, best;
    for (const Candidate& c : r.candidates) {
      if (!c.objectives[0] || !c.values[d]) continue;
      const std::pair<double, double> pt{xv(*c.values[d]), *c.objectives[0]};
      (c.status == Status::Accepted ? acc : rej).push_back(pt);
      if (c.index == 0) shipped.push_back(pt);
      if (r.best && c.index == *r.best) best.push_back(pt);
    }
    if (!rej.empty()) doc.crosses(f, points_of(rej), 7, dot_style("none", kRejected, 1.5));
    if (!acc.empty()) doc.circles(f, points_of(acc), 3.5, dot_style(kAccepted, kAccepted));
    if (!shipped.empty()) doc.circles(f, points_of(shipped), 8, dot_style("none", kShipped, 2.5));
    if (!best.empty()) doc.circles(f, points_of(best), 5.5, dot_style(kBest, kBest));
    doc.end_clip();
    // The candidates without a value (a premise fails, the tube does not fit, invalid): a row of
    // crosses above the frame, at their value of the key.
    std::vector<std::pair<double, double>> none;
    for (const Candidate& c : r.candidates)
      if (!c.objectives[0] && c.values[d]) none.emplace_back(xv(*c.values[d]), c.index == 0 ? 1 : 0);
    if (!none.empty()) {
      const double yrow = f.box.y - 12;
      for (const auto& [x, shipped_mark] : none) {
        const double px = f.px(x);
        if (shipped_mark > 0)
          doc.raw(fmt::format("<circle cx=\"{:.1f}\" cy=\"{:.1f}\" r=\"7\" fill=\"none\" stroke=\"{}\" stroke-width=\"2\"/>\n",
                              px, yrow, kShipped));
        doc.line(px - 3.5, yrow - 3.5, px + 3.5, yrow + 3.5, dot_style("none", kRejected, 1.3));
        doc.line(px - 3.5, yrow + 3.5, px + 3.5, yrow - 3.5, dot_style("none", kRejected, 1.3));
      }
      doc.text(f.box.x - 8, yrow + 3.5, "no value", "text-anchor=\"end\" font-size=\"9\" fill=\"#555\"");
    }
    if (log) {
      // The range's ends as values, under the frame.
      doc.text(f.px(xv(range.lo)), f.box.y + f.box.h + 46, "lo " + io::exact_number_text(range.lo),
               "text-anchor=\"start\" font-size=\"10\" fill=\"#555\"");
      doc.text(f.px(xv(range.hi)), f.box.y + f.box.h + 46, "hi " + io::exact_number_text(range.hi),
               "text-anchor=\"end\" font-size=\"10\" fill=\"#555\"");
    }
  }
  double y = doc.legend(left, legend_y, legend, cols, cols == 1 ? 0 : 330, legend_heading);
  y = doc.paragraph(left, y + 6, width - left - 30, note, 10);
  doc.set_height(y + 16);
  return doc.str();
}

// ---- the text report -------------------------------------------------------------------------

std::string summary_text(const Problem& base, const Result& r, const std::vector<FinalRun>& finals,
                         const std::vector<std::string>& files) {
  const Options& o = r.options;
  std::ostringstream s;
  s << "tubecert tune — " << base.name << "\n";
  s << "Objective";
  for (std::size_t k = 0; k < o.objectives.size(); ++k)
    s << (k ? ", " : " ") << objective_title(o.objectives[k], o.model) << (maximised(o.objectives[k]) ? " (maximised)" : " (minimised)");
  s << "\nGate: " << gate_text(o) << " (findings never reject)\n";
  s << "Varied:";
  for (const io::TuneRange& v : o.vary)
    s << fmt::format(" {} in [{}, {}] ({});", v.key.name(), io::exact_number_text(v.lo), io::exact_number_text(v.hi),
                     scale_name(v.effective_scale()));
  s << "\n";
  std::map<std::string, int> counts;
  std::map<std::string, int> reasons;
  for (const Candidate& c : r.candidates) {
    ++counts[status_name(c.status)];
    if (c.status != Status::Accepted) {
      // The failing line's name; an invalid or failed candidate's message, cut.
      std::string key = !c.failed_line.empty() ? c.failed_line : c.reason;
      if (key.size() > 110) {
        std::size_t cut = 110;
        while (cut > 0 && (static_cast<unsigned char>(key[cut]) & 0xC0) == 0x80) --cut;  // not inside a character
        key = key.substr(0, cut) + "…";
      }
      ++reasons[status_name(c.status) + ": " + key];
    }
  }
  s << fmt::format("Candidates: {} evaluated of a budget of {} (seed {}): {} accepted, {} rejected, {} invalid, {} errors, {} not run{}\n",
                   r.candidates.size(), o.budget, o.seed, counts["accepted"], counts["rejected"], counts["invalid"],
                   counts["error"], counts["not_run"],
                   r.stopped_by_deadline
                       ? fmt::format(" (the time limit stopped the search; {} more planned candidates did not start)", r.not_started)
                       : "");
  if (!reasons.empty()) {
    std::vector<std::pair<int, std::string>> by;
    for (const auto& [k, n] : reasons) by.emplace_back(-n, k);
    std::sort(by.begin(), by.end());
    s << "Why candidates were not accepted (count, first failing line):\n";
    for (std::size_t i = 0; i < by.size() && i < 8; ++i) s << fmt::format("  {:>4}  {}\n", -by[i].first, by[i].second);
    if (by.size() > 8) s << fmt::format("  … {} more reasons (candidates.csv has each candidate's)\n", by.size() - 8);
  }
  const Candidate& shipped = r.candidates[0];
  s << fmt::format("Shipped design (candidate 0): {}{}\n", status_name(shipped.status),
                   shipped.reason.empty() ? "" : " — " + shipped.reason);
  const auto show = [&](const Candidate& c, const std::string& label) {
    s << label << ":";
    for (std::size_t k = 0; k < o.objectives.size(); ++k) s << " " << objective_name(o.objectives[k]) << " = " << number_text(c.objectives[k]);
    s << ";";
    for (std::size_t d = 0; d < o.vary.size(); ++d)
      s << (d ? ", " : " ") << o.vary[d].key.name() << " = " << value_text(c.values[d]);
    s << "\n";
  };
  show(shipped, "  shipped");
  if (o.objectives.size() == 1) {
    if (r.best) {
      const Candidate& b = r.candidates[static_cast<std::size_t>(*r.best)];
      show(b, fmt::format("  chosen (candidate {}, {} stage)", b.index, b.stage));
      if (const auto im = improvement(r, b.index, 0)) {
        s << fmt::format("  {} by {:.6g}{} over the shipped design\n", im->absolute >= 0 ? "better" : "worse", std::abs(im->absolute),
                         im->relative ? fmt::format(" ({:+.4g} %)", 100 * *im->relative) : "");
      }
    } else {
      s << "  no candidate in the box was accepted: nothing to choose\n";
    }
  } else {
    s << fmt::format("Pareto front: {} designs\n", r.pareto.size());
    for (int i : r.pareto) show(r.candidates[static_cast<std::size_t>(i)], fmt::format("  candidate {}", i));
  }
  for (const FinalRun& fr : finals) {
    const FinalRun* final_run = &fr;
    const certify::Report& rep = final_run->report;
    s << fmt::format("Full certify run of candidate {} (sweep and adversarial search included): certify {}: {} checks, {} failed, {} findings; "
                     "the gate {}{}\n",
                     final_run->candidate, rep.passed() ? "PASSED" : "FAILED", rep.checks.size(), eval::count_failed(rep.checks),
                     eval::count_findings(rep.checks), final_run->gate_passed ? "holds" : "FAILS",
                     final_run->gate_failure ? " at " + final_run->gate_failure->name + ": " + final_run->gate_failure->detail
                                             : std::string());
    for (std::size_t k = 0; k < o.objectives.size(); ++k)
      s << fmt::format("  {} on the full run: {}\n", objective_title(o.objectives[k], o.model), number_text(final_run->objectives[k]));
    for (const eval::CheckLine& c : rep.checks)
      if (!c.holds) s << fmt::format("  {:<8} {}: {}\n", c.finding_only ? "FINDING" : "FAIL", c.name, c.detail);
  }
  if (!files.empty()) {
    s << "Wrote:";
    for (const std::string& f : files) s << " " << f;
    s << "\n";
  } else {
    s << "(--out DIR writes the tuned problem file, its certify run, candidates.csv, tune.json and tune.svg)\n";
  }
  if (!finals.empty())
    s << "The chosen design is certified by the run above; it is the best the search found, not a proven optimum.\n";
  else
    s << "Nothing was chosen: widen or move the ranges (the reasons above say which line failed), or raise --budget.\n";
  return s.str();
}

}  // namespace tubecert::tune
