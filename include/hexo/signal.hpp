// Signals: cubic and quintic splines (values and two derivatives), zero-lag Butterworth low-pass,
// and truncated Fourier series.
#pragma once

#include <array>
#include <memory>
#include <string>
#include <vector>

namespace hexo {

/// Interpolating cubic spline through (x_i, y_i), C2 everywhere, in the second-derivative
/// form (de Boor, "A Practical Guide to Splines", ch. IV):
///   S(x) = M_i (x_{i+1}-x)^3/(6h) + M_{i+1} (x-x_i)^3/(6h) + (y_i/h - M_i h/6)(x_{i+1}-x) + (y_{i+1}/h - M_{i+1} h/6)(x-x_i)
/// End conditions: natural (S'' = 0), not-a-knot (S''' continuous at x_1 and x_{n-2}; ADAMS's
/// CUBSPL-like default for data) or periodic (y_0 = y_{n-1}, S' and S'' match across the ends).
/// Outside [x_0, x_{n-1}] a periodic spline wraps; the others extend their end cubic.
/// Evaluation allocates nothing.
class CubicSpline {
 public:
  enum class End { Natural, NotAKnot, Periodic };
  CubicSpline() = default;
  /// Throws InputError (naming `what`) for fewer than 4 points, x not strictly increasing,
  /// non-finite values, or a periodic spline whose ends differ.
  CubicSpline(std::vector<double> x, std::vector<double> y, End end = End::NotAKnot, const std::string& what = "spline");
  /// Splines through several series on the same knots, with one elimination of their common system
  /// (each equal to its own constructor's to round-off; the knots are held once, shared); `what`
  /// names each series.
  static std::vector<CubicSpline> several(const std::vector<double>& x, std::vector<std::vector<double>> ys, End end,
                                          const std::vector<std::string>& what);

  double value(double x) const { return eval(x, 0); }
  double d1(double x) const { return eval(x, 1); }
  double d2(double x) const { return eval(x, 2); }
  /// Value and derivatives at once.
  void eval3(double x, double& y, double& yd, double& ydd) const;
  /// eval3 in two steps, for several splines on the same knots (sameKnots) at one x: the interval
  /// that holds x (x wrapped into the knots' span when periodic), found once, then each spline's
  /// value and derivatives there; the same numbers as eval3.
  size_t locate(double& x) const { return interval(x); }
  void eval3In(size_t i, double x, double& y, double& yd, double& ydd) const;
  /// The same knots and end condition (CubicSpline::several's splines): locate's interval holds for both.
  bool sameKnots(const CubicSpline& o) const { return x_ == o.x_ && end_ == o.end_; }
  /// The same at knot i (no search):  y = y_i, y' = (y_{i+1} - y_i)/h_i - h_i (2 M_i + M_{i+1})/6, y'' = M_i
  /// (the last knot uses the interval on its left).
  void eval3AtKnot(size_t i, double& y, double& yd, double& ydd) const;
  size_t knots() const { return x_ ? x_->size() : 0; }
  double knot(size_t i) const { return (*x_)[i]; }
  double xmin() const { return x_->front(); }
  double xmax() const { return x_->back(); }
  bool empty() const { return knots() == 0; }

 private:
  double eval(double x, int order) const;
  size_t interval(double& x) const;
  static void solveSecondDerivatives(const std::vector<CubicSpline*>& splines, const std::string& what);
  std::shared_ptr<const std::vector<double>> x_;  // the knots (shared by CubicSpline::several's splines)
  std::vector<double> y_, M_;
  End end_ = End::NotAKnot;
};

/// A spline through samples y(t): periodic (closing the loop with y(t_0) at t_0 + period) when
/// period > 0, not-a-knot otherwise.
CubicSpline sampledSpline(std::vector<double> t, std::vector<double> y, double period, const std::string& what);
/// The same for several series on the same samples, solved together (CubicSpline::several).
std::vector<CubicSpline> sampledSplines(std::vector<double> t, std::vector<std::vector<double>> ys, double period,
                                        const std::vector<std::string>& what);

/// Interpolating quintic spline through (x_i, y_i), C4 everywhere: on each interval a quintic in
/// Hermite form (value, first and second derivative at both ends), with the knots' first and
/// second derivatives chosen so that the third and fourth derivatives are continuous as well.
/// Ends: periodic (y_0 = y_{n-1}; every derivative matches across the ends), or clamped to the
/// first and second derivatives of the not-a-knot cubic spline through the same samples (so a
/// cubic polynomial is reproduced exactly).
/// What it is for: a motion drive of the forward model. A cubic spline's third derivative jumps
/// at every knot, and a multistep integrator that follows it cuts its order and step at each one
/// (docs/performance.md); a quintic moves the jump to the fifth derivative.
/// Outside [x_0, x_{n-1}] a periodic spline wraps; the other extends its end quintic.
/// Evaluation allocates nothing.
class QuinticSpline {
 public:
  QuinticSpline() = default;
  /// Throws InputError (naming `what`) as CubicSpline does.
  QuinticSpline(std::vector<double> x, const std::vector<double>& y, bool periodic, const std::string& what = "spline");

  double value(double x) const;
  /// Value and derivatives at once.
  void eval3(double x, double& y, double& yd, double& ydd) const;
  /// Derivative of order 0..5 (for tests: 3 and 4 are continuous, 5 is piecewise constant).
  double derivative(double x, int order) const;
  bool empty() const { return x_.empty(); }

 private:
  size_t interval(double& x) const;
  std::vector<double> x_;
  std::vector<std::array<double, 6>> c_;  // per interval: power-basis coefficients in (x - x_i)
  bool periodic_ = false;
};

/// sampledSpline's quintic twin: periodic when period > 0, clamped to the cubic's end derivatives otherwise.
QuinticSpline sampledQuintic(std::vector<double> t, std::vector<double> y, double period, const std::string& what);

/// Zero-lag low-pass: an order-N Butterworth IIR run forward then backward, after padding both
/// ends with an odd reflection of `pad` samples (the data length if pad < 0, as OpenSim pads
/// half the signal on each side). Cut-off `fc` Hz at sampling rate `fs` Hz; N in 1..8.
std::vector<double> lowpassFiltFilt(const std::vector<double>& x, double fs, double fc, int order, int pad = -1);

/// The same for samples at times `t` (strictly increasing). Uniformly spaced samples (every step within
/// 1e-5 of the median step) are filtered as they are, at fs = (n - 1) / (t_{n-1} - t_0). Others (dropped
/// frames, a clock that jitters) are first taken onto a uniform grid at the median step by a not-a-knot
/// cubic spline, filtered there, and the filtered signal is splined back to `t`: a recursive filter run
/// across a gap as if it were one step would read the gap's jump as a fast change. `pad` is in samples
/// of `t` (on the grid: the same span of time). Throws InputError as lowpassFiltFilt.
std::vector<double> lowpassFiltFiltAt(const std::vector<double>& t, const std::vector<double>& x, double fc, int order, int pad = -1);
/// Whether samples at times `t` are uniformly spaced as lowpassFiltFiltAt takes them (every step within
/// 1e-5 of the median step); otherwise `widest` (when given) gets the index k of the widest step t[k] to t[k+1].
bool uniformlySampled(const std::vector<double>& t, size_t* widest = nullptr);
/// The median step of samples at times `t` (s; at least two samples).
double medianStep(const std::vector<double>& t);
/// The rate lowpassFiltFiltAt filters samples at times `t` at (Hz): (n - 1) / span when uniformly sampled, else 1 / medianStep.
double filterRate(const std::vector<double>& t);

/// q(phi) = a0 + sum_{k=1..6} a_k cos(2 pi k phi) + b_k sin(2 pi k phi); derivatives are per unit phase.
struct Fourier6 {
  double a0 = 0;
  std::array<double, 6> a{}, b{};
  /// Value and first two derivatives with respect to the phase phi (one period = 1).
  void eval3(double phi, double& y, double& yd, double& ydd) const;
  double value(double phi) const;
  double d1(double phi) const;
  double d2(double phi) const;
  /// Least-squares projection of uniformly spaced samples over one period (y_k at phi = k/n, k < n).
  static Fourier6 fit(const std::vector<double>& y);
};

}  // namespace hexo
