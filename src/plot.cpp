// Line plots with cairo (include/hexo/plot.hpp): one drawing routine for PNG and SVG surfaces.
#include <hexo/plot.hpp>

#include "png_writer.hpp"

#include <cairo-svg.h>
#include <cairo.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <numbers>
#include <stdexcept>

namespace hexo::plot {

Axes& Axes::line(std::string label, std::vector<double> x, std::vector<double> y, Color c, Dash d, double width) {
  if (x.size() != y.size()) throw std::invalid_argument("plot: series '" + label + "': x and y differ in length");
  series.push_back({std::move(label), std::move(x), std::move(y), c, width, d});
  return *this;
}
Axes& Axes::span(double x0, double x1, std::string label, Color c) {
  spans.push_back({x0, x1, c, std::move(label)});
  return *this;
}
Axes& Axes::band(double lo, double hi, std::string label, Color c) {
  bands.push_back({lo, hi, c, std::move(label)});
  return *this;
}
Axes& Axes::hline(double y, std::string label, Color c, Dash d) {
  hlines.push_back({y, c, d, std::move(label)});
  return *this;
}

Figure::Figure(std::string title_, int rows_, int cols_, double width_, double height_)
    : title(std::move(title_)), rows(rows_), cols(cols_), width(width_), height(height_), axes(static_cast<size_t>(rows_ * cols_)) {}
Axes& Figure::at(int row, int col) { return axes.at(static_cast<size_t>(row * cols + col)); }

std::vector<double> niceTicks(double lo, double hi, int target) {
  std::vector<double> out;
  if (!(hi > lo) || !std::isfinite(lo) || !std::isfinite(hi)) return out;
  // step = {1, 2, 5} x 10^k, the smallest that gives at most `target` intervals
  const double raw = (hi - lo) / std::max(1, target);
  const double p = std::pow(10.0, std::floor(std::log10(raw)));
  double step = 10 * p;
  for (double m : {1.0, 2.0, 5.0})
    if (m * p >= raw) {
      step = m * p;
      break;
    }
  for (int tries = 0; tries < 4; ++tries) {
    out.clear();
    const double first = std::ceil(lo / step - 1e-9) * step;
    for (int i = 0;; ++i) {
      const double v = first + i * step;
      if (v > hi + 1e-9 * step) break;
      out.push_back(std::abs(v) < 1e-9 * step ? 0.0 : v);
    }
    if (out.size() >= 3) break;
    // fewer than three ticks: the next smaller nice step (5 -> 2 -> 1 -> 0.5 x 10^k)
    const double e = std::pow(10.0, std::floor(std::log10(step) + 1e-9)), m = std::round(step / e);
    step = m == 5 ? 2 * e : (m == 2 ? e : 0.5 * e);
  }
  return out;
}

namespace {

constexpr const char* kFont = "DejaVu Sans";
constexpr double kTitleSize = 13, kLabelSize = 11.5, kTickSize = 10.5, kLegendSize = 10.5, kFigTitleSize = 15;

void setColor(cairo_t* cr, const Color& c) { cairo_set_source_rgba(cr, c.r, c.g, c.b, c.a); }
void setDash(cairo_t* cr, Dash d, double width) {
  if (d == Dash::Dashed) {
    const double pat[2] = {5 * std::max(1.0, width / 1.6), 3.5 * std::max(1.0, width / 1.6)};
    cairo_set_dash(cr, pat, 2, 0);
  } else if (d == Dash::Dotted) {
    const double pat[2] = {1.2, 2.8};
    cairo_set_dash(cr, pat, 2, 0);
  } else {
    cairo_set_dash(cr, nullptr, 0, 0);
  }
}
void font(cairo_t* cr, double size, bool bold = false) {
  cairo_select_font_face(cr, kFont, CAIRO_FONT_SLANT_NORMAL, bold ? CAIRO_FONT_WEIGHT_BOLD : CAIRO_FONT_WEIGHT_NORMAL);
  cairo_set_font_size(cr, size);
}
double textWidth(cairo_t* cr, const std::string& s) {
  cairo_text_extents_t e;
  cairo_text_extents(cr, s.c_str(), &e);
  return e.x_advance;
}
/// Text anchored at (x, y): ax 0 left, 0.5 centre, 1 right; ay 0 baseline-top... ay 0.5 middle, 1 bottom (of the cap height).
void text(cairo_t* cr, const std::string& s, double x, double y, double ax, double ay, double angle = 0) {
  cairo_font_extents_t fe;
  cairo_font_extents(cr, &fe);
  const double w = textWidth(cr, s), h = fe.ascent * 0.75;  // about the cap height
  cairo_save(cr);
  cairo_translate(cr, x, y);
  cairo_rotate(cr, angle);
  cairo_move_to(cr, -ax * w, (1 - ay) * h);
  cairo_show_text(cr, s.c_str());
  cairo_restore(cr);
}
std::string tickLabel(double v, double step) {
  const int dec = std::clamp(static_cast<int>(-std::floor(std::log10(step) + 1e-9)), 0, 6);
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", dec, v);
  std::string s(buf);
  if (s.find_first_not_of("-0.") == std::string::npos) s = dec ? "0." + std::string(static_cast<size_t>(dec), '0') : "0";  // no "-0"
  // a real minus sign (U+2212), as in print
  if (!s.empty() && s[0] == '-') s = "\u2212" + s.substr(1);
  return s;
}

struct LegendEntry {
  enum Kind { Line, Patch } kind;
  std::string label;
  Color color;
  Dash dash;
  double width;
};
std::vector<LegendEntry> legendOf(const Axes& ax) {
  std::vector<LegendEntry> out;
  auto have = [&](const std::string& l) { return std::any_of(out.begin(), out.end(), [&](const LegendEntry& e) { return e.label == l; }); };
  for (const Series& s : ax.series)
    if (!s.label.empty() && !have(s.label)) out.push_back({LegendEntry::Line, s.label, s.color, s.dash, s.width});
  for (const HLine& h : ax.hlines)
    if (!h.label.empty() && !have(h.label)) out.push_back({LegendEntry::Line, h.label, h.color, h.dash, 1.3});
  for (const Band& b : ax.bands)
    if (!b.label.empty() && !have(b.label)) out.push_back({LegendEntry::Patch, b.label, b.color, Dash::Solid, 0});
  for (const Span& s : ax.spans)
    if (!s.label.empty() && !have(s.label)) out.push_back({LegendEntry::Patch, s.label, s.color, Dash::Solid, 0});
  return out;
}

constexpr double kSwatch = 22, kEntryGap = 14, kLegendRow = 15;

/// Lays the legend out in rows that fit `width`; returns the rows' entry index ranges.
std::vector<std::pair<size_t, size_t>> legendRows(cairo_t* cr, const std::vector<LegendEntry>& es, double width) {
  font(cr, kLegendSize);
  std::vector<std::pair<size_t, size_t>> rows;
  double x = 0;
  size_t first = 0;
  for (size_t i = 0; i < es.size(); ++i) {
    const double w = kSwatch + 5 + textWidth(cr, es[i].label) + kEntryGap;
    if (x > 0 && x + w > width) rows.push_back({first, i}), first = i, x = 0;
    x += w;
  }
  if (first < es.size()) rows.push_back({first, es.size()});
  return rows;
}

std::pair<double, double> dataRange(const Axes& ax, bool xdir) {
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (const Series& s : ax.series)
    for (double v : xdir ? s.x : s.y)
      if (std::isfinite(v)) lo = std::min(lo, v), hi = std::max(hi, v);
  if (!xdir) {
    for (const Band& b : ax.bands) lo = std::min({lo, b.lo, b.hi}), hi = std::max({hi, b.lo, b.hi});
    for (const HLine& h : ax.hlines) lo = std::min(lo, h.y), hi = std::max(hi, h.y);
  }
  if (!std::isfinite(lo)) lo = 0, hi = 1;
  if (hi - lo < 1e-12 * std::max(1.0, std::abs(lo))) {
    const double d = std::max(1.0, std::abs(lo) * 0.1);
    lo -= d, hi += d;
  } else if (!xdir) {
    const double pad = 0.06 * (hi - lo);
    lo -= pad, hi += pad;
  }
  return {lo, hi};
}

void drawAxes(cairo_t* cr, const Axes& ax, double x0, double y0, double w, double h) {
  // ---- layout: title, legend, plot area (left: tick labels and y label; bottom: ticks and x label)
  const std::vector<LegendEntry> legend = legendOf(ax);
  const double left = 62, right = ax.y2_factor != 0 ? 58 : 14, bottom = ax.xlabel.empty() ? 24 : 42;
  const auto rows = legendRows(cr, legend, w - left - right);
  const double top = (ax.title.empty() ? 6 : 22) + kLegendRow * static_cast<double>(rows.size()) + 6;
  const double px = x0 + left, py = y0 + top, pw = w - left - right, ph = h - top - bottom;
  if (pw < 20 || ph < 20) return;

  const auto [xlo, xhi] = ax.xlim ? *ax.xlim : dataRange(ax, true);
  const auto [ylo, yhi] = ax.ylim ? *ax.ylim : dataRange(ax, false);
  auto X = [&, xlo = xlo, xhi = xhi](double v) { return px + (v - xlo) / (xhi - xlo) * pw; };
  auto Y = [&, ylo = ylo, yhi = yhi](double v) { return py + ph - (v - ylo) / (yhi - ylo) * ph; };

  // ---- title
  if (!ax.title.empty()) {
    font(cr, kTitleSize, true);
    cairo_set_source_rgb(cr, 0.1, 0.1, 0.1);
    text(cr, ax.title, px + pw / 2, y0 + 10, 0.5, 0.5);
  }
  // ---- legend
  font(cr, kLegendSize);
  for (size_t r = 0; r < rows.size(); ++r) {
    double lx = px;
    const double ly = y0 + (ax.title.empty() ? 6 : 22) + kLegendRow * (static_cast<double>(r) + 0.5);
    for (size_t i = rows[r].first; i < rows[r].second; ++i) {
      const LegendEntry& e = legend[i];
      if (e.kind == LegendEntry::Line) {
        setColor(cr, e.color);
        cairo_set_line_width(cr, e.width);
        setDash(cr, e.dash, e.width);
        cairo_move_to(cr, lx, ly);
        cairo_line_to(cr, lx + kSwatch, ly);
        cairo_stroke(cr);
      } else {
        Color c = e.color;
        c.a = std::min(1.0, c.a * 2);
        setColor(cr, c);
        cairo_rectangle(cr, lx, ly - 5, kSwatch, 10);
        cairo_fill(cr);
      }
      cairo_set_source_rgb(cr, 0.15, 0.15, 0.15);
      text(cr, e.label, lx + kSwatch + 5, ly, 0, 0.5);
      lx += kSwatch + 5 + textWidth(cr, e.label) + kEntryGap;
    }
  }
  // ---- plot area: background, spans, bands, grid
  cairo_set_source_rgb(cr, 1, 1, 1);
  cairo_rectangle(cr, px, py, pw, ph);
  cairo_fill(cr);
  cairo_save(cr);
  cairo_rectangle(cr, px, py, pw, ph);
  cairo_clip(cr);
  for (const Span& s : ax.spans) {
    setColor(cr, s.color);
    cairo_rectangle(cr, X(s.x0), py, X(s.x1) - X(s.x0), ph);
    cairo_fill(cr);
  }
  for (const Band& b : ax.bands) {
    setColor(cr, b.color);
    cairo_rectangle(cr, px, Y(std::max(b.lo, b.hi)), pw, std::abs(Y(b.lo) - Y(b.hi)));
    cairo_fill(cr);
  }
  const std::vector<double> xt = niceTicks(xlo, xhi, std::max(3, static_cast<int>(pw / 80)));
  const std::vector<double> yt = niceTicks(ylo, yhi, std::max(3, static_cast<int>(ph / 45)));
  cairo_set_source_rgba(cr, 0, 0, 0, 0.09);
  cairo_set_line_width(cr, 1);
  setDash(cr, Dash::Solid, 1);
  for (double v : xt) cairo_move_to(cr, std::round(X(v)) + 0.5, py), cairo_line_to(cr, std::round(X(v)) + 0.5, py + ph);
  for (double v : yt) cairo_move_to(cr, px, std::round(Y(v)) + 0.5), cairo_line_to(cr, px + pw, std::round(Y(v)) + 0.5);
  cairo_stroke(cr);
  if (ylo < 0 && yhi > 0) {  // the zero line, a little darker
    cairo_set_source_rgba(cr, 0, 0, 0, 0.35);
    cairo_move_to(cr, px, std::round(Y(0)) + 0.5), cairo_line_to(cr, px + pw, std::round(Y(0)) + 0.5);
    cairo_stroke(cr);
  }
  // ---- lines and series
  for (const HLine& l : ax.hlines) {
    setColor(cr, l.color);
    cairo_set_line_width(cr, 1.3);
    setDash(cr, l.dash, 1.3);
    cairo_move_to(cr, px, Y(l.y)), cairo_line_to(cr, px + pw, Y(l.y));
    cairo_stroke(cr);
  }
  cairo_set_line_join(cr, CAIRO_LINE_JOIN_ROUND);
  for (const Series& s : ax.series) {
    setColor(cr, s.color);
    cairo_set_line_width(cr, s.width);
    setDash(cr, s.dash, s.width);
    bool pen = false;
    for (size_t i = 0; i < s.x.size(); ++i) {
      if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i])) {
        pen = false;
        continue;
      }
      // far outside the axes cairo's fixed point overflows: clamp to a margin around the plot
      const double cx = std::clamp(X(s.x[i]), px - 1e4, px + pw + 1e4), cy = std::clamp(Y(s.y[i]), py - 1e4, py + ph + 1e4);
      if (pen) cairo_line_to(cr, cx, cy);
      else cairo_move_to(cr, cx, cy);
      pen = true;
    }
    cairo_stroke(cr);
  }
  cairo_restore(cr);
  // ---- frame, ticks, labels
  setDash(cr, Dash::Solid, 1);
  cairo_set_source_rgb(cr, 0.25, 0.25, 0.25);
  cairo_set_line_width(cr, 1);
  cairo_rectangle(cr, std::round(px) + 0.5, std::round(py) + 0.5, std::round(pw), std::round(ph));
  cairo_stroke(cr);
  font(cr, kTickSize);
  const double xstep = xt.size() > 1 ? xt[1] - xt[0] : 1, ystep = yt.size() > 1 ? yt[1] - yt[0] : 1;
  for (double v : xt) {
    cairo_move_to(cr, std::round(X(v)) + 0.5, py + ph), cairo_line_to(cr, std::round(X(v)) + 0.5, py + ph + 4);
    cairo_stroke(cr);
    text(cr, tickLabel(v, xstep), X(v), py + ph + 7, 0.5, 0);
  }
  for (double v : yt) {
    cairo_move_to(cr, px - 4, std::round(Y(v)) + 0.5), cairo_line_to(cr, px, std::round(Y(v)) + 0.5);
    cairo_stroke(cr);
    text(cr, tickLabel(v, ystep), px - 7, Y(v), 1, 0.5);
  }
  if (ax.y2_factor != 0) {
    // the right scale: its own nice ticks, placed where y2 / factor falls on the left scale
    const double a = ylo * ax.y2_factor, b = yhi * ax.y2_factor;
    const std::vector<double> t2 = niceTicks(std::min(a, b), std::max(a, b), std::max(3, static_cast<int>(ph / 45)));
    const double step2 = t2.size() > 1 ? t2[1] - t2[0] : 1;
    for (double v : t2) {
      const double yy = Y(v / ax.y2_factor);
      cairo_move_to(cr, px + pw, std::round(yy) + 0.5), cairo_line_to(cr, px + pw + 4, std::round(yy) + 0.5);
      cairo_stroke(cr);
      text(cr, tickLabel(v, step2), px + pw + 7, yy, 0, 0.5);
    }
    font(cr, kLabelSize);
    text(cr, ax.y2label, x0 + w - 8, py + ph / 2, 0.5, 0.5, std::numbers::pi / 2);
  }
  font(cr, kLabelSize);
  cairo_set_source_rgb(cr, 0.1, 0.1, 0.1);
  if (!ax.xlabel.empty()) text(cr, ax.xlabel, px + pw / 2, py + ph + 30, 0.5, 0.5);
  if (!ax.ylabel.empty()) text(cr, ax.ylabel, x0 + 12, py + ph / 2, 0.5, 0.5, -std::numbers::pi / 2);
}

void drawFigure(cairo_t* cr, const Figure& fig) {
  cairo_set_source_rgb(cr, 1, 1, 1);
  cairo_paint(cr);
  double top = 8;
  if (!fig.title.empty()) {
    font(cr, kFigTitleSize, true);
    cairo_set_source_rgb(cr, 0.05, 0.05, 0.05);
    text(cr, fig.title, fig.width / 2, 18, 0.5, 0.5);
    top = 34;
  }
  const double bottom = fig.note.empty() ? 6 : 24;
  const double cw = (fig.width - 8) / fig.cols, ch = (fig.height - top - bottom) / fig.rows;
  for (int r = 0; r < fig.rows; ++r)
    for (int c = 0; c < fig.cols; ++c) drawAxes(cr, fig.axes[static_cast<size_t>(r * fig.cols + c)], 4 + c * cw, top + r * ch, cw, ch - 4);
  if (!fig.note.empty()) {
    font(cr, 10);
    cairo_set_source_rgb(cr, 0.35, 0.35, 0.35);
    text(cr, fig.note, 10, fig.height - 12, 0, 0.5);
  }
}

struct SurfaceDeleter {
  void operator()(cairo_surface_t* s) const { cairo_surface_destroy(s); }
};
struct ContextDeleter {
  void operator()(cairo_t* c) const { cairo_destroy(c); }
};

}  // namespace

void save(const Figure& fig, const std::filesystem::path& file, double scale) {
  if (fig.axes.size() != static_cast<size_t>(fig.rows * fig.cols))
    throw std::invalid_argument("plot: figure '" + fig.title + "' has " + std::to_string(fig.axes.size()) + " axes, expected rows x cols = " +
                                std::to_string(fig.rows * fig.cols));
  const std::string ext = file.extension().string();
  std::unique_ptr<cairo_surface_t, SurfaceDeleter> surface;
  if (ext == ".png") {
    surface.reset(cairo_image_surface_create(CAIRO_FORMAT_RGB24, static_cast<int>(std::lround(fig.width * scale)),
                                             static_cast<int>(std::lround(fig.height * scale))));
  } else if (ext == ".svg") {
    surface.reset(cairo_svg_surface_create(file.c_str(), fig.width, fig.height));
  } else {
    throw std::invalid_argument("plot: " + file.string() + ": unknown picture format '" + ext + "' (expected .png or .svg)");
  }
  if (cairo_surface_status(surface.get()) != CAIRO_STATUS_SUCCESS)
    throw std::runtime_error("plot: cannot create " + file.string() + ": " + cairo_status_to_string(cairo_surface_status(surface.get())));
  {
    std::unique_ptr<cairo_t, ContextDeleter> cr(cairo_create(surface.get()));
    if (ext == ".png") cairo_scale(cr.get(), scale, scale);
    drawFigure(cr.get(), fig);
    if (cairo_status(cr.get()) != CAIRO_STATUS_SUCCESS)
      throw std::runtime_error("plot: drawing " + file.string() + " failed: " + cairo_status_to_string(cairo_status(cr.get())));
  }
  if (ext == ".png") {
    cairo_surface_flush(surface.get());
    detail::writePngRgb24(file, cairo_image_surface_get_data(surface.get()), cairo_image_surface_get_width(surface.get()),
                          cairo_image_surface_get_height(surface.get()), cairo_image_surface_get_stride(surface.get()));
  } else {
    cairo_surface_finish(surface.get());
    if (cairo_surface_status(surface.get()) != CAIRO_STATUS_SUCCESS)
      throw std::runtime_error("plot: cannot write " + file.string() + ": " + cairo_status_to_string(cairo_surface_status(surface.get())));
  }
}

}  // namespace hexo::plot
