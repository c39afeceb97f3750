// The SVG writer of the report figures (src/io/svg_plot.h).
#include "io/svg_plot.h"

#include <fmt/core.h>

#include <algorithm>
#include <array>
#include <cmath>

#include "io/text_escape.h"

namespace tubecert::io::svg {

const std::string& controller_colour(control::ControllerKind kind) {
  // LQR, MPC, RMPC, L1AC, LQR-L1, MPC-L1, RMPC-L1 (the tab10 colours; RMPC red, RMPC-L1 green
  // as the X̄ outlines of the simulate figure).
  static const std::array<std::string, 7> kPalette{"#1f77b4", "#ff7f0e", "#d62728", "#9467bd",
                                                   "#8c564b", "#17becf", "#2ca02c"};
  for (std::size_t i = 0; i < control::kAllControllers.size(); ++i)
    if (control::kAllControllers[i] == kind) return kPalette[i];
  return kPalette[0];
}

double nice_step(double range, int target) {
  if (!(range > 0) || !std::isfinite(range)) return 1;
  const double raw = range / std::max(target, 1);
  const double p = std::pow(10.0, std::floor(std::log10(raw)));
  for (double m : {1.0, 2.0, 2.5, 5.0, 10.0})
    if (m * p >= raw * (1 - 1e-12)) return m * p;
  return 10 * p;
}

std::vector<double> linear_ticks(double lo, double hi, int target) {
  const double s = nice_step(hi - lo, target);
  std::vector<double> t;
  // Integer multiples (no accumulated rounding); a tolerance keeps ticks on the ends.
  const double eps = 1e-9 * s;
  for (long k = static_cast<long>(std::ceil((lo - eps) / s)); k * s <= hi + eps; ++k) t.push_back(k * s);
  return t;
}

std::vector<double> log_ticks(double lo, double hi, int max) {
  std::vector<double> t;
  if (!(lo > 0) || !(hi > lo)) return t;
  const int a = static_cast<int>(std::ceil(std::log10(lo) - 1e-9)), b = static_cast<int>(std::floor(std::log10(hi) + 1e-9));
  const int count = b - a + 1;
  const int every = count > max ? (count + max - 1) / std::max(max, 1) : 1;
  for (int k = a; k <= b; ++k)
    if ((k - a) % every == 0) t.push_back(std::pow(10.0, k));
  return t;
}

std::string tick_label(double value) { return fmt::format("{:g}", value == 0 || std::abs(value) < 1e-12 ? 0.0 : value); }

std::string power_of_ten_label(double value) {
  static const char* kDigits[10] = {"⁰", "¹", "²", "³", "⁴", "⁵", "⁶", "⁷", "⁸", "⁹"};
  const int k = static_cast<int>(std::lround(std::log10(value)));
  if (k == 0) return "1";
  if (k == 1) return "10";
  std::string s = "10";
  if (k < 0) s += "⁻";
  for (char c : std::to_string(std::abs(k))) s += kDigits[c - '0'];
  return s;
}

std::pair<double, double> padded(double lo, double hi, double fraction) {
  const double d = fraction * (hi - lo);
  return {lo - d, hi + d};
}

double Frame::px(double x) const { return box.x + (x - xlo) / (xhi - xlo) * box.w; }

double Frame::py(double y) const {
  if (log_y) {
    const double l = std::log10(std::max(y, 1e-300)), a = std::log10(ylo), b = std::log10(yhi);
    return box.y + (b - l) / (b - a) * box.h;
  }
  return box.y + (yhi - y) / (yhi - ylo) * box.h;
}

Frame Frame::equal_scale(double x, double y, double w, double xlo, double xhi, double ylo, double yhi) {
  Frame f;
  f.box = {x, y, w, w * (yhi - ylo) / (xhi - xlo)};
  f.xlo = xlo, f.xhi = xhi, f.ylo = ylo, f.yhi = yhi;
  return f;
}

Frame Frame::legible(double x, double y, double w, double xlo, double xhi, double ylo, double yhi, double min_ratio,
                     double max_ratio) {
  Frame f = equal_scale(x, y, w, xlo, xhi, ylo, yhi);
  const double ratio = f.box.h / f.box.w;
  if (!(ratio >= min_ratio && ratio <= max_ratio) && std::isfinite(ratio) && ratio > 0) {
    const double h = w * std::clamp(ratio, min_ratio, max_ratio);
    f.y_stretch = h / f.box.h;
    f.box.h = h;
  }
  return f;
}

std::string scale_note(const Frame& f, const std::string& x_name, const std::string& y_name) {
  if (std::abs(f.y_stretch - 1) < 1e-9) return "";
  return fmt::format("not to scale: a unit of {} is drawn {:.3g} times as long as a unit of {}", y_name, f.y_stretch,
                     x_name);
}

std::string Style::attributes() const {
  std::string s = fmt::format("fill=\"{}\" stroke=\"{}\" stroke-width=\"{:g}\"", fill, stroke, stroke_width);
  if (fill != "none" && fill_opacity != 1) s += fmt::format(" fill-opacity=\"{:.2f}\"", fill_opacity);
  if (stroke_opacity != 1) s += fmt::format(" stroke-opacity=\"{:.2f}\"", stroke_opacity);
  if (!dash.empty()) s += fmt::format(" stroke-dasharray=\"{}\"", dash);
  return s;
}

namespace {

// Display columns of UTF-8 text: code points, not counting combining marks (the bar of X̄).
std::size_t columns_of(std::string_view s) {
  std::size_t n = 0;
  for (std::size_t i = 0; i < s.size(); ++i) {
    const unsigned char c = static_cast<unsigned char>(s[i]);
    if ((c & 0xC0) == 0x80) continue;
    if ((c == 0xCC || c == 0xCD) && i + 1 < s.size()) {
      const unsigned cp = ((c & 0x1Fu) << 6) | (static_cast<unsigned char>(s[i + 1]) & 0x3Fu);
      if (cp >= 0x300 && cp <= 0x36F) continue;
    }
    ++n;
  }
  return n;
}

// Average advance of a sans-serif character, in em (a slight overestimate keeps lines inside).
constexpr double kCharWidthEm = 0.55;
constexpr double kLineHeightEm = 1.35;

std::string points_attribute(const Frame& f, const Eigen::MatrixXd& P, double dx, double dy) {
  std::string s;
  for (Eigen::Index i = 0; i < P.rows(); ++i)
    s += fmt::format("{}{:.2f},{:.2f}", i ? " " : "", f.px(P(i, 0) + dx), f.py(P(i, 1) + dy));
  return s;
}

}  // namespace

std::vector<std::string> wrap(std::string_view text, std::size_t max_chars) {
  std::vector<std::string> lines;
  std::string line;
  std::size_t i = 0;
  while (i < text.size()) {
    std::size_t j = text.find(' ', i);
    if (j == std::string_view::npos) j = text.size();
    const std::string_view word = text.substr(i, j - i);
    if (!line.empty() && columns_of(line) + 1 + columns_of(word) > max_chars) {
      lines.push_back(line);
      line.clear();
    }
    if (!word.empty()) line += (line.empty() ? "" : " ") + std::string(word);
    i = j + 1;
  }
  if (!line.empty()) lines.push_back(line);
  return lines;
}

double paragraph_height(double width, std::string_view text, double font_size) {
  const auto max_chars = static_cast<std::size_t>(std::max(10.0, width / (kCharWidthEm * font_size)));
  return static_cast<double>(wrap(text, max_chars).size()) * kLineHeightEm * font_size;
}

Document::Document(double width, double height, std::string id_prefix, double font_size)
    : width_(width), height_(height), font_size_(font_size), id_prefix_(std::move(id_prefix)) {}

void Document::raw(std::string_view markup) { body_ += markup; }

void Document::text(double x, double y, std::string_view text, std::string_view attributes) {
  body_ += fmt::format("<text x=\"{:.1f}\" y=\"{:.1f}\"{}{}>{}</text>\n", x, y, attributes.empty() ? "" : " ",
                       attributes, xml_escape(text));
}

void Document::axes(const Frame& f, const AxisOptions& o) {
  const Box& b = f.box;
  // At least four labelled ticks on a linear axis (a short axis with the default target gets
  // three, too few to read a scale from).
  auto ticks = [](double lo, double hi, int target) {
    std::vector<double> t = linear_ticks(lo, hi, target);
    for (int k = 2; t.size() < 4 && k <= 4; k *= 2) t = linear_ticks(lo, hi, target * k);
    return t;
  };
  const std::vector<double> xt = ticks(f.xlo, f.xhi, o.x_ticks);
  const std::vector<double> yt = f.log_y ? log_ticks(f.ylo, f.yhi, o.y_ticks) : ticks(f.ylo, f.yhi, o.y_ticks);
  body_ += fmt::format("<rect x=\"{:.1f}\" y=\"{:.1f}\" width=\"{:.1f}\" height=\"{:.1f}\" fill=\"white\"/>\n", b.x, b.y,
                       b.w, b.h);
  body_ += "<g stroke=\"#e4e4e4\" stroke-width=\"1\">\n";
  if (o.x_tick_labels)
    for (double x : xt)
      body_ += fmt::format("<line x1=\"{0:.2f}\" y1=\"{1:.2f}\" x2=\"{0:.2f}\" y2=\"{2:.2f}\"/>\n", f.px(x), b.y, b.y + b.h);
  for (double y : yt)
    body_ += fmt::format("<line x1=\"{0:.2f}\" y1=\"{2:.2f}\" x2=\"{1:.2f}\" y2=\"{2:.2f}\"/>\n", b.x, b.x + b.w, f.py(y));
  body_ += "</g>\n";
  if (o.origin_axes) {
    if (f.xlo < 0 && f.xhi > 0)
      body_ += fmt::format("<line x1=\"{0:.2f}\" y1=\"{1:.2f}\" x2=\"{0:.2f}\" y2=\"{2:.2f}\" stroke=\"#999\"/>\n", f.px(0),
                           b.y, b.y + b.h);
    if (!f.log_y && f.ylo < 0 && f.yhi > 0)
      body_ += fmt::format("<line x1=\"{0:.2f}\" y1=\"{2:.2f}\" x2=\"{1:.2f}\" y2=\"{2:.2f}\" stroke=\"#999\"/>\n", b.x,
                           b.x + b.w, f.py(0));
  }
  body_ += fmt::format("<rect x=\"{:.1f}\" y=\"{:.1f}\" width=\"{:.1f}\" height=\"{:.1f}\" fill=\"none\" stroke=\"#444\"/>\n",
                       b.x, b.y, b.w, b.h);
  body_ += fmt::format("<g fill=\"#333\" font-size=\"{:g}\">\n", o.font_size);
  if (o.x_tick_labels)
    for (double x : xt)
      text(f.px(x), b.y + b.h + o.font_size + 4, tick_label(x), "text-anchor=\"middle\"");
  for (double y : yt)
    text(b.x - 5, f.py(y) + o.font_size / 3, f.log_y ? power_of_ten_label(y) : tick_label(y), "text-anchor=\"end\"");
  body_ += "</g>\n";
  const double label_size = o.font_size + 1;
  if (!o.x_label.empty())
    text(b.x + b.w / 2, b.y + b.h + 2 * o.font_size + 12, o.x_label,
         fmt::format("text-anchor=\"middle\" font-size=\"{:g}\"", label_size));
  if (!o.note.empty())
    text(b.x + b.w / 2, b.y + b.h + 2 * o.font_size + 12 + label_size + 4, o.note,
         fmt::format("text-anchor=\"middle\" font-size=\"{:g}\" fill=\"#555\" font-style=\"italic\"", o.font_size - 1));
  if (!o.y_label.empty()) {
    const double lx = b.x - 4.2 * o.font_size, ly = b.y + b.h / 2;
    text(lx, ly, o.y_label,
         fmt::format("text-anchor=\"middle\" font-size=\"{0:g}\" transform=\"rotate(-90 {1:.1f} {2:.1f})\"", label_size, lx,
                     ly));
  }
  if (!o.title.empty())
    text(b.x, b.y - 8, o.title, fmt::format("font-size=\"{:g}\" font-weight=\"bold\"", o.font_size + 2));
}

void Document::begin_clip(const Frame& f) {
  const std::string id = fmt::format("{}-clip{}", id_prefix_, clips_++);
  body_ += fmt::format("<clipPath id=\"{}\"><rect x=\"{:.1f}\" y=\"{:.1f}\" width=\"{:.1f}\" height=\"{:.1f}\"/></clipPath>\n",
                       id, f.box.x, f.box.y, f.box.w, f.box.h);
  body_ += fmt::format("<g clip-path=\"url(#{})\">\n", id);
}

void Document::end_clip() { body_ += "</g>\n"; }

void Document::polygon(const Frame& f, const Eigen::MatrixXd& V, const Style& style, double dx, double dy) {
  if (V.rows() == 0) return;
  if (V.rows() == 1) {
    Style dot = style;
    dot.fill = style.stroke;
    dot.fill_opacity = 1;
    body_ += fmt::format("<circle cx=\"{:.2f}\" cy=\"{:.2f}\" r=\"{:g}\" {}/>\n", f.px(V(0, 0) + dx), f.py(V(0, 1) + dy),
                         std::max(2.0, style.stroke_width), dot.attributes());
    return;
  }
  const char* element = V.rows() == 2 ? "polyline" : "polygon";
  body_ += fmt::format("<{} points=\"{}\" {}/>\n", element, points_attribute(f, V, dx, dy), style.attributes());
}

void Document::polyline(const Frame& f, const Eigen::MatrixXd& P, const Style& style) {
  if (P.rows() == 0) return;
  Style s = style;
  s.fill = "none";
  body_ += fmt::format("<polyline points=\"{}\" {}/>\n", points_attribute(f, P, 0, 0), s.attributes());
}

void Document::line(double x1, double y1, double x2, double y2, const Style& style) {
  body_ += fmt::format("<line x1=\"{:.2f}\" y1=\"{:.2f}\" x2=\"{:.2f}\" y2=\"{:.2f}\" {}/>\n", x1, y1, x2, y2,
                       style.attributes());
}

void Document::circles(const Frame& f, const Eigen::MatrixXd& P, double r, const Style& style,
                       std::string_view attributes) {
  const std::string a = style.attributes();
  for (Eigen::Index i = 0; i < P.rows(); ++i)
    body_ += fmt::format("<circle cx=\"{:.2f}\" cy=\"{:.2f}\" r=\"{:g}\" {}{}{}/>\n", f.px(P(i, 0)), f.py(P(i, 1)), r, a,
                         attributes.empty() ? "" : " ", attributes);
}

void Document::crosses(const Frame& f, const Eigen::MatrixXd& P, double size, const Style& style,
                       std::string_view attributes) {
  if (P.rows() == 0) return;
  const double h = size / 2;
  std::string d;
  for (Eigen::Index i = 0; i < P.rows(); ++i) {
    const double x = f.px(P(i, 0)), y = f.py(P(i, 1));
    d += fmt::format("M{:.1f} {:.1f}l{:g} {:g}M{:.1f} {:.1f}l{:g} {:g}", x - h, y - h, size, size, x - h, y + h, size, -size);
  }
  Style s = style;
  s.fill = "none";
  body_ += fmt::format("<path d=\"{}\" {}{}{}/>\n", d, s.attributes(), attributes.empty() ? "" : " ", attributes);
}

void Document::arrows(const Frame& f, const Eigen::MatrixXd& P, const std::string& colour, double size,
                      double min_length) {
  std::string d;
  for (Eigen::Index i = 0; i + 1 < P.rows(); ++i) {
    const double x1 = f.px(P(i, 0)), y1 = f.py(P(i, 1)), x2 = f.px(P(i + 1, 0)), y2 = f.py(P(i + 1, 1));
    const double dx = x2 - x1, dy = y2 - y1, len = std::hypot(dx, dy);
    if (!(len >= min_length)) continue;
    const double ux = dx / len, uy = dy / len;  // along the segment
    const double mx = (x1 + x2) / 2 + ux * size / 2, my = (y1 + y2) / 2 + uy * size / 2;  // the tip
    const double bx = mx - ux * size, by = my - uy * size;
    d += fmt::format("M{:.1f} {:.1f}L{:.1f} {:.1f}L{:.1f} {:.1f}z", mx, my, bx - uy * size * 0.45, by + ux * size * 0.45,
                     bx + uy * size * 0.45, by - ux * size * 0.45);
  }
  if (!d.empty()) body_ += fmt::format("<path class=\"arrow\" d=\"{}\" fill=\"{}\" stroke=\"none\"/>\n", d, colour);
}

void Document::squares(const Frame& f, const Eigen::MatrixXd& P, double size, const std::string& colour) {
  if (P.rows() == 0) return;
  // Absolute move to each square's corner, then three relative sides and a close.
  std::string d;
  d.reserve(static_cast<std::size_t>(P.rows()) * 24);
  for (Eigen::Index i = 0; i < P.rows(); ++i)
    d += fmt::format("M{:.1f} {:.1f}h{:g}v{:g}h{:g}z", f.px(P(i, 0)) - size / 2, f.py(P(i, 1)) - size / 2, size, size,
                     -size);
  body_ += fmt::format("<path fill=\"{}\" stroke=\"none\" d=\"{}\"/>\n", colour, d);
}

void Document::point_runs(const Frame& f, const std::vector<PointRun>& runs, double spacing, double size,
                          const std::string& colour) {
  if (runs.empty()) return;
  // One pixel period of the lattice along y; the dash is the square, the gap the rest.
  const double period = std::abs(f.py(0) - f.py(spacing));
  const double s = std::min(size, 0.8 * period);
  std::string d;
  for (const PointRun& r : runs) {
    if (r.count <= 0) continue;
    const double x = f.px(r.x), y_start = f.py(r.y_first) + s / 2;
    // Upwards (towards smaller pixel y) over count periods, ending after the last dash.
    const double length = static_cast<double>(r.count - 1) * period + s;
    d += fmt::format("M{:.2f} {:.2f}v{:.2f}", x, y_start, -length);
  }
  body_ += fmt::format("<path fill=\"none\" stroke=\"{}\" stroke-width=\"{:.2f}\" stroke-dasharray=\"{:.4f} {:.4f}\" d=\"{}\"/>\n",
                       colour, s, s, period - s, d);
}

double Document::legend(double x, double y, const std::vector<LegendEntry>& entries, int columns, double column_width,
                        std::string_view heading) {
  const double row = font_size_ + 8, fs = font_size_ - 2;
  if (!heading.empty()) {
    text(x, y + fs, heading, "font-weight=\"bold\"");
    y += row + 2;
  }
  columns = std::max(columns, 1);
  for (std::size_t i = 0; i < entries.size(); ++i) {
    const LegendEntry& e = entries[i];
    const double ex = x + static_cast<double>(i % columns) * column_width;
    const double ey = y + static_cast<double>(i / columns) * row;
    switch (e.kind) {
      case LegendEntry::Kind::Swatch: {
        Style s = e.style;
        if (s.fill == "none") s.fill = "white", s.fill_opacity = 1;
        body_ += fmt::format("<rect x=\"{:.1f}\" y=\"{:.1f}\" width=\"22\" height=\"12\" {}/>\n", ex, ey, s.attributes());
        break;
      }
      case LegendEntry::Kind::Line:
        line(ex, ey + 6, ex + 22, ey + 6, e.style);
        break;
      case LegendEntry::Kind::Marker:
        body_ += fmt::format("<rect x=\"{:.1f}\" y=\"{:.1f}\" width=\"6\" height=\"6\" {}/>\n", ex + 8, ey + 3,
                             e.style.attributes());
        break;
      case LegendEntry::Kind::Circle:
        body_ += fmt::format("<circle cx=\"{:.1f}\" cy=\"{:.1f}\" r=\"4\" {}/>\n", ex + 11, ey + 6, e.style.attributes());
        break;
      case LegendEntry::Kind::Cross: {
        Style s = e.style;
        s.fill = "none";
        body_ += fmt::format("<path d=\"M{0:.1f} {1:.1f}l8 8M{0:.1f} {2:.1f}l8 -8\" {3}/>\n", ex + 7, ey + 2, ey + 10,
                             s.attributes());
        break;
      }
      case LegendEntry::Kind::Dot:
        body_ += fmt::format("<circle cx=\"{:.1f}\" cy=\"{:.1f}\" r=\"3\" fill=\"{}\" stroke=\"none\"/>\n", ex + 11, ey + 6,
                             e.style.fill == "none" ? e.style.stroke : e.style.fill);
        break;
      case LegendEntry::Kind::Arrow:
        line(ex, ey + 6, ex + 22, ey + 6, e.style);
        body_ += fmt::format("<path d=\"M{:.1f} {:.1f}l-8 -4v8z\" fill=\"{}\" stroke=\"none\"/>\n", ex + 16, ey + 6,
                             e.style.stroke);
        break;
    }
    text(ex + 28, ey + 10, e.label, fmt::format("font-size=\"{:g}\"", fs));
  }
  const auto rows = (entries.size() + static_cast<std::size_t>(columns) - 1) / static_cast<std::size_t>(columns);
  return y + static_cast<double>(rows) * row;
}

double Document::paragraph(double x, double y, double width, std::string_view text_, double font_size) {
  const auto max_chars = static_cast<std::size_t>(std::max(10.0, width / (kCharWidthEm * font_size)));
  const double lh = kLineHeightEm * font_size;
  for (const std::string& l : wrap(text_, max_chars)) {
    text(x, y, l, fmt::format("font-size=\"{:g}\" fill=\"#222\"", font_size));
    y += lh;
  }
  return y;
}

std::string Document::str() const {
  return fmt::format("<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{0:.0f}\" height=\"{1:.0f}\" viewBox=\"0 0 "
                     "{0:.0f} {1:.0f}\" font-family=\"sans-serif\" font-size=\"{2:g}\">\n{4}"
                     "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n{3}</svg>\n",
                     width_, height_, font_size_, body_,
                     title_.empty() ? std::string() : "<title>" + xml_escape(title_) + "</title>\n");
}

}  // namespace tubecert::io::svg
