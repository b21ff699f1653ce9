// Line plots for hexo's results, drawn with cairo: one drawing routine, written out as PNG or SVG.
//
// A Figure is a grid of Axes; each Axes holds line series, shaded x-intervals (support phases),
// horizontal bands (the paper's error bands, OpenSim's residual guidance) and horizontal lines.
// Ticks are "nice" numbers (1, 2, 5 x 10^k) over the data's range; a second y scale on the right
// (e.g. N m/kg beside N m) is the left one times a factor. Sizes are in points (1 pt = 1 px in a
// PNG at scale 1).
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace hexo::plot {

struct Color {
  double r = 0, g = 0, b = 0, a = 1;
};
/// The palette of every hexo picture: the wearer blue, the exo orange (renders use the same two).
namespace colors {
inline constexpr Color human{0.12, 0.38, 0.71};
inline constexpr Color exo{0.90, 0.45, 0.05};
inline constexpr Color reference{0.35, 0.35, 0.35};
inline constexpr Color green{0.17, 0.60, 0.20};
inline constexpr Color red{0.80, 0.15, 0.15};
inline constexpr Color purple{0.55, 0.30, 0.70};
inline constexpr Color support{0.5, 0.5, 0.5, 0.18};  // shaded double support
inline constexpr Color band{0.20, 0.65, 0.30, 0.15};  // a tolerance band
}  // namespace colors

enum class Dash { Solid, Dashed, Dotted };

struct Series {
  std::string label;  // empty: not in the legend
  std::vector<double> x, y;  // same length; a NaN y breaks the line (e.g. a foot off the ground)
  Color color;
  double width = 1.6;  // pt
  Dash dash = Dash::Solid;
};

/// A shaded x-interval [x0, x1] (e.g. a double-support phase). Spans with the same label share one legend entry.
struct Span {
  double x0 = 0, x1 = 0;
  Color color = colors::support;
  std::string label;
};

/// A horizontal band y in [lo, hi] across the axes (e.g. the paper's hip band, -0.5 to 1.5 deg).
struct Band {
  double lo = 0, hi = 0;
  Color color = colors::band;
  std::string label;
};

/// A horizontal line at y (e.g. OpenSim's residual guidance).
struct HLine {
  double y = 0;
  Color color = colors::red;
  Dash dash = Dash::Dashed;
  std::string label;
};

struct Axes {
  std::string title;
  std::string xlabel, ylabel;  // with units, e.g. "time (s)", "moment (N m)"
  std::vector<Series> series;
  std::vector<Span> spans;
  std::vector<Band> bands;
  std::vector<HLine> hlines;
  std::optional<std::pair<double, double>> xlim, ylim;  // unset: the data's range (with the bands and lines), padded
  // a second y scale on the right: y2 = y * y2_factor (e.g. 1 / body mass for N m/kg); 0: none
  double y2_factor = 0;
  std::string y2label;

  Axes& line(std::string label, std::vector<double> x, std::vector<double> y, Color c, Dash d = Dash::Solid, double width = 1.6);
  Axes& span(double x0, double x1, std::string label = "", Color c = colors::support);
  Axes& band(double lo, double hi, std::string label, Color c = colors::band);
  Axes& hline(double y, std::string label, Color c = colors::red, Dash d = Dash::Dashed);
};

struct Figure {
  std::string title;
  std::string note;  // one line under the plots (where the data came from, what is shaded)
  int rows = 1, cols = 1;
  double width = 960, height = 600;  // pt
  std::vector<Axes> axes;            // rows x cols, row by row

  Figure(std::string title_, int rows_, int cols_, double width_ = 960, double height_ = 600);
  Axes& at(int row, int col);
};

/// Nice tick values covering [lo, hi], about `target` of them (1, 2 or 5 times a power of ten apart).
std::vector<double> niceTicks(double lo, double hi, int target = 6);

/// Writes the figure as PNG (`scale` pixels per point) or SVG, by the file's extension (.png, .svg).
/// Throws std::runtime_error naming the file when cairo cannot write it, std::invalid_argument for
/// another extension or an axes count that is not rows x cols.
void save(const Figure& fig, const std::filesystem::path& file, double scale = 1.0);

}  // namespace hexo::plot
