// A small SVG writer for the report figures (internal to src/io): one axis implementation
// for the sets, simulate and evaluation figures.
//
// Coordinates. A Frame maps data coordinates to pixels inside its pixel box; data y grows
// upwards, pixel y downwards. With log_y the y axis is log10 (ylo > 0 required). An
// equal-scale frame gets the height that makes one data unit equally long on both axes.
//
// Text. Every string given to Document::text, legend and paragraph is XML-escaped here
// (io::xml_escape of io/text_escape.h: entities, and visible escapes for the control
// characters XML 1.0 cannot hold); markup given to Document::raw is written as it is.
//
// Ids. SVG ids (clip paths) are document-wide in an HTML page that inlines several SVGs, so
// each Document takes a prefix that its ids start with; give each figure its own.
#pragma once

#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "tubecert/control/controllers.h"

namespace tubecert::io::svg {

/// The colour of a controller; one fixed palette in control::kAllControllers order.
const std::string& controller_colour(control::ControllerKind kind);

/// A 1-2-2.5-5 × 10^k step that cuts `range` into about `target` intervals (at most).
double nice_step(double range, int target);
/// The multiples of nice_step(hi − lo, target) in [lo, hi].
std::vector<double> linear_ticks(double lo, double hi, int target);
/// The powers of ten in [lo, hi] (0 < lo < hi); every k-th when there are more than `max`.
std::vector<double> log_ticks(double lo, double hi, int max);
/// A tick value as short text ("%g", with −0 written as 0).
std::string tick_label(double value);
/// A power of ten as 10 with a superscript exponent ("10⁻⁶").
std::string power_of_ten_label(double value);

/// [lo, hi] widened by `fraction` of its length at each end.
std::pair<double, double> padded(double lo, double hi, double fraction);

struct Box {
  double x = 0, y = 0, w = 0, h = 0;
};

struct Frame {
  Box box;
  double xlo = 0, xhi = 1, ylo = 0, yhi = 1;
  bool log_y = false;
  /// Pixels per unit of y over pixels per unit of x: 1 for an equal-scale frame; otherwise the
  /// state-plane figure says on its axes that the scales differ (scale_note).
  double y_stretch = 1;

  double px(double x) const;
  double py(double y) const;
  /// Width w at (x, y); the height follows from the data box with equal scales.
  static Frame equal_scale(double x, double y, double w, double xlo, double xhi, double ylo, double yhi);
  /// Equal scales when that gives a height between min_ratio·w and max_ratio·w; otherwise the
  /// height is clamped to the nearer bound (a box of sides 1 and 4 gives no 4:1 figure) and
  /// y_stretch records the distortion.
  static Frame legible(double x, double y, double w, double xlo, double xhi, double ylo, double yhi,
                       double min_ratio = 0.4, double max_ratio = 1.0);
};

/// "" for an equal-scale frame; otherwise a line for the axes ("not to scale: a unit of x2 is
/// drawn 0.25 times as long as a unit of x1").
std::string scale_note(const Frame& frame, const std::string& x_name, const std::string& y_name);

/// Presentation attributes of a shape.
struct Style {
  std::string fill = "none";
  double fill_opacity = 1;
  std::string stroke = "#000000";
  double stroke_width = 1;
  double stroke_opacity = 1;
  std::string dash;  ///< stroke-dasharray ("" solid)
  /// fill=… stroke=… as SVG attributes (opacities and dash only when not the default).
  std::string attributes() const;
};

struct AxisOptions {
  std::string title;             ///< above the frame, bold
  std::string x_label, y_label;  ///< with units where there are any
  int x_ticks = 6, y_ticks = 6;  ///< target number of tick intervals
  bool x_tick_labels = true;     ///< off for a categorical x axis the caller labels itself
  bool origin_axes = false;      ///< grey lines x = 0 and y = 0 when inside the frame
  double font_size = 11;
  std::string note;              ///< a smaller line under the x label (e.g. scale_note)
};

struct LegendEntry {
  /// box, line, small square, open circle, cross (×), filled dot, line with an arrowhead
  enum class Kind { Swatch, Line, Marker, Circle, Cross, Dot, Arrow };
  std::string label;
  Style style;
  Kind kind = Kind::Swatch;
};

/// A vertical run of equally spaced points x = const, y = y_first + i·spacing, i < count.
struct PointRun {
  double x = 0, y_first = 0;
  long count = 0;
};

/// Lines of at most max_chars characters (UTF-8 code points), broken at spaces.
std::vector<std::string> wrap(std::string_view text, std::size_t max_chars);
/// The pixel height of paragraph(…, width, text, font_size).
double paragraph_height(double width, std::string_view text, double font_size);

class Document {
 public:
  Document(double width, double height, std::string id_prefix, double font_size = 13);

  double width() const { return width_; }
  /// The <title> element (the figure's name for a reader and for assistive technology; the
  /// report page gives the caption in its figcaption).
  void set_title(std::string title) { title_ = std::move(title); }
  double height() const { return height_; }
  void set_height(double height) { height_ = height; }

  /// Markup written as it is.
  void raw(std::string_view markup);
  /// One <text> element; `attributes` is markup (e.g. text-anchor="end"), `text` is escaped.
  void text(double x, double y, std::string_view text, std::string_view attributes = "");
  /// Frame, grid, ticks, tick labels, axis labels and title.
  void axes(const Frame& frame, const AxisOptions& options);
  /// Clip what follows to the frame's box until end_clip().
  void begin_clip(const Frame& frame);
  void end_clip();

  /// A polygon through the rows of V (n×2, in order), shifted by (dx, dy) in data
  /// coordinates; one row is drawn as a dot, two as a segment.
  void polygon(const Frame& frame, const Eigen::MatrixXd& V, const Style& style, double dx = 0, double dy = 0);
  void polyline(const Frame& frame, const Eigen::MatrixXd& P, const Style& style);
  void line(double x1, double y1, double x2, double y2, const Style& style);  ///< in pixels
  /// A circle of radius r pixels at every row of P.
  void circles(const Frame& frame, const Eigen::MatrixXd& P, double r, const Style& style,
               std::string_view attributes = "");
  /// A cross (×) of `size` pixels at every row of P, all in one <path>.
  void crosses(const Frame& frame, const Eigen::MatrixXd& P, double size, const Style& style,
               std::string_view attributes = "");
  /// An arrowhead at the middle of every segment P(i) → P(i+1) at least min_length pixels
  /// long, pointing along it: the direction of travel of a path.
  void arrows(const Frame& frame, const Eigen::MatrixXd& P, const std::string& colour, double size = 7,
              double min_length = 18);
  /// A filled square of side `size` pixels at every row of P, all in one <path>.
  void squares(const Frame& frame, const Eigen::MatrixXd& P, double size, const std::string& colour);
  /// Equally spaced points as small squares, each run one dashed segment (a lattice of
  /// thousands of points stays a few kilobytes). `spacing` is in data units of y.
  void point_runs(const Frame& frame, const std::vector<PointRun>& runs, double spacing, double size,
                  const std::string& colour);

  /// The entries from (x, y) down, in `columns` columns of `column_width` pixels, under an
  /// optional bold heading. Returns the y below the last row.
  double legend(double x, double y, const std::vector<LegendEntry>& entries, int columns = 1,
                double column_width = 0, std::string_view heading = "");
  /// `text` wrapped to `width` pixels from baseline y; returns the y below the last line.
  double paragraph(double x, double y, double width, std::string_view text, double font_size = 11);

  /// The document (<svg …> … </svg>).
  std::string str() const;

 private:
  double width_, height_, font_size_;
  std::string id_prefix_;
  std::string title_;
  std::string body_;
  int clips_ = 0;
};

}  // namespace tubecert::io::svg
