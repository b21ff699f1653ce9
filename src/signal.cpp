#include <hexo/errors.hpp>
#include <hexo/signal.hpp>


#include <algorithm>
#include <cmath>
#include <numbers>

namespace hexo {

namespace {
constexpr double kTwoPi = 2 * std::numbers::pi;

/// Thomas algorithm: lo[i] x[i-1] + di[i] x[i] + up[i] x[i+1] = r[i] (lo[0], up[n-1] unused).
std::vector<double> solveTridiagonal(std::vector<double> lo, std::vector<double> di, std::vector<double> up, std::vector<double> r) {
  const size_t n = di.size();
  for (size_t i = 1; i < n; ++i) {
    const double w = lo[i] / di[i - 1];
    di[i] -= w * up[i - 1];
    r[i] -= w * r[i - 1];
  }
  std::vector<double> x(n);
  x[n - 1] = r[n - 1] / di[n - 1];
  for (size_t i = n - 1; i-- > 0;) x[i] = (r[i] - up[i] * x[i + 1]) / di[i];
  return x;
}

/// Cyclic tridiagonal: as above plus lo[0] x[n-1] and up[n-1] x[0] (Sherman-Morrison).
std::vector<double> solveCyclicTridiagonal(const std::vector<double>& lo, std::vector<double> di, const std::vector<double>& up,
                                           const std::vector<double>& r) {
  const size_t n = di.size();
  const double alpha = up[n - 1], beta = lo[0], gamma = -di[0];
  di[0] -= gamma;
  di[n - 1] -= alpha * beta / gamma;
  const std::vector<double> x = solveTridiagonal(lo, di, up, r);
  std::vector<double> u(n, 0.0);
  u[0] = gamma, u[n - 1] = alpha;
  const std::vector<double> z = solveTridiagonal(lo, di, up, u);
  const double f = (x[0] + beta * x[n - 1] / gamma) / (1 + z[0] + beta * z[n - 1] / gamma);
  std::vector<double> out(n);
  for (size_t i = 0; i < n; ++i) out[i] = x[i] - f * z[i];
  return out;
}
}  // namespace

CubicSpline::CubicSpline(std::vector<double> x, std::vector<double> y, End end, const std::string& what)
    : x_(std::move(x)), y_(std::move(y)), end_(end) {
  const size_t n = x_.size();
  if (y_.size() != n) throw InputError(what + ": " + std::to_string(n) + " x values but " + std::to_string(y_.size()) + " y values");
  if (n < 4) throw InputError(what + ": a cubic spline needs at least 4 samples, got " + std::to_string(n));
  for (size_t i = 0; i < n; ++i) {
    if (!std::isfinite(x_[i]) || !std::isfinite(y_[i]))
      throw InputError(what + ": sample " + std::to_string(i) + " is not a finite number");
    if (i > 0 && !(x_[i] > x_[i - 1]))
      throw InputError(what + ": x must be strictly increasing, but x[" + std::to_string(i) + "] = " + std::to_string(x_[i]) +
                       " follows " + std::to_string(x_[i - 1]));
  }
  if (end == End::Periodic && std::abs(y_[n - 1] - y_[0]) > 1e-9 * (1 + std::abs(y_[0])))
    throw InputError(what + ": a periodic spline needs y[last] = y[0]");
  // Unknowns M_0..M_{n-1}; row i for interior knots:
  //   h_{i-1} M_{i-1} + 2 (h_{i-1} + h_i) M_i + h_i M_{i+1} = 6 [(y_{i+1}-y_i)/h_i - (y_i-y_{i-1})/h_{i-1}]
  // solved as a tridiagonal system (Thomas), cyclic for a periodic spline (Sherman-Morrison).
  const int N = static_cast<int>(n);
  auto h = [&](int i) { return x_[static_cast<size_t>(i + 1)] - x_[static_cast<size_t>(i)]; };
  auto slope = [&](int i) { return (y_[static_cast<size_t>(i + 1)] - y_[static_cast<size_t>(i)]) / h(i); };
  M_.assign(n, 0.0);
  switch (end) {
    case End::Natural: {
      // M_0 = M_{n-1} = 0; interior rows 1..n-2
      std::vector<double> lo, di, up, rhs;
      for (int i = 1; i < N - 1; ++i)
        lo.push_back(h(i - 1)), di.push_back(2 * (h(i - 1) + h(i))), up.push_back(h(i)), rhs.push_back(6 * (slope(i) - slope(i - 1)));
      const std::vector<double> m = solveTridiagonal(lo, di, up, rhs);
      std::copy(m.begin(), m.end(), M_.begin() + 1);
      break;
    }
    case End::NotAKnot: {
      // third derivative continuous at x_1 and x_{n-2}:
      //   M_0 = ((h0 + h1) M_1 - h0 M_2) / h1,  M_{n-1} = ((h_{n-3} + h_{n-2}) M_{n-2} - h_{n-2} M_{n-3}) / h_{n-3}
      // substituted into rows 1 and n-2 leaves a tridiagonal system in M_1..M_{n-2}
      std::vector<double> lo, di, up, rhs;
      for (int i = 1; i < N - 1; ++i)
        lo.push_back(h(i - 1)), di.push_back(2 * (h(i - 1) + h(i))), up.push_back(h(i)), rhs.push_back(6 * (slope(i) - slope(i - 1)));
      const int m = N - 2;
      const double h0 = h(0), h1 = h(1), ha = h(N - 3), hb = h(N - 2);
      di[0] += h0 * (h0 + h1) / h1, up[0] -= h0 * h0 / h1;
      di[static_cast<size_t>(m - 1)] += hb * (ha + hb) / ha, lo[static_cast<size_t>(m - 1)] -= hb * hb / ha;
      const std::vector<double> inner = solveTridiagonal(lo, di, up, rhs);
      std::copy(inner.begin(), inner.end(), M_.begin() + 1);
      M_[0] = ((h0 + h1) * M_[1] - h0 * M_[2]) / h1;
      M_[n - 1] = ((ha + hb) * M_[n - 2] - hb * M_[n - 3]) / ha;
      break;
    }
    case End::Periodic: {
      // unknowns M_0..M_{n-2} (M_{n-1} = M_0); row 0 wraps through knot n-2: a cyclic tridiagonal system
      const int m = N - 1;
      std::vector<double> lo(static_cast<size_t>(m)), di(static_cast<size_t>(m)), up(static_cast<size_t>(m)), rhs(static_cast<size_t>(m));
      for (int i = 0; i < m; ++i) {
        const int ip = i == 0 ? m - 1 : i - 1;  // previous interval
        lo[static_cast<size_t>(i)] = h(ip), di[static_cast<size_t>(i)] = 2 * (h(ip) + h(i)), up[static_cast<size_t>(i)] = h(i);
        rhs[static_cast<size_t>(i)] = 6 * (slope(i) - slope(ip));
      }
      const std::vector<double> all = solveCyclicTridiagonal(lo, di, up, rhs);
      std::copy(all.begin(), all.end(), M_.begin());
      M_[n - 1] = M_[0];
      break;
    }
  }
  for (double v : M_)
    if (!std::isfinite(v)) throw InputError(what + ": spline system is singular");
}

CubicSpline sampledSpline(std::vector<double> t, std::vector<double> y, double period, const std::string& what) {
  if (period > 0) {
    if (t.empty() || !(period > t.back() - t.front())) throw InputError(what + ": period must exceed the sampled time span");
    t.push_back(t.front() + period);
    y.push_back(y.front());
    return CubicSpline(std::move(t), std::move(y), CubicSpline::End::Periodic, what);
  }
  return CubicSpline(std::move(t), std::move(y), CubicSpline::End::NotAKnot, what);
}

void CubicSpline::eval3AtKnot(size_t i, double& y, double& yd, double& ydd) const {
  HEXO_ASSERT(i < x_.size(), "knot index");
  y = y_[i], ydd = M_[i];
  if (i + 1 < x_.size()) {
    const double h = x_[i + 1] - x_[i];
    yd = (y_[i + 1] - y_[i]) / h - h * (2 * M_[i] + M_[i + 1]) / 6;
  } else {
    const double h = x_[i] - x_[i - 1];
    yd = (y_[i] - y_[i - 1]) / h + h * (M_[i - 1] + 2 * M_[i]) / 6;
  }
}

size_t CubicSpline::interval(double& x) const {
  if (end_ == End::Periodic) {
    const double P = x_.back() - x_.front();
    x = x_.front() + std::fmod(std::fmod(x - x_.front(), P) + P, P);
  }
  const auto it = std::upper_bound(x_.begin(), x_.end(), x);
  size_t i = it == x_.begin() ? 0 : static_cast<size_t>(it - x_.begin()) - 1;
  return std::min(i, x_.size() - 2);
}

void CubicSpline::eval3(double x, double& y, double& yd, double& ydd) const {
  const size_t i = interval(x);
  const double h = x_[i + 1] - x_[i], A = x_[i + 1] - x, B = x - x_[i];
  const double Mi = M_[i], Mj = M_[i + 1];
  const double ci = y_[i] / h - Mi * h / 6, cj = y_[i + 1] / h - Mj * h / 6;
  y = Mi * A * A * A / (6 * h) + Mj * B * B * B / (6 * h) + ci * A + cj * B;
  yd = -Mi * A * A / (2 * h) + Mj * B * B / (2 * h) - ci + cj;
  ydd = (Mi * A + Mj * B) / h;
}

double CubicSpline::eval(double x, int order) const {
  double y, yd, ydd;
  eval3(x, y, yd, ydd);
  return order == 0 ? y : (order == 1 ? yd : ydd);
}

std::vector<double> lowpassFiltFilt(const std::vector<double>& x, double fs, double fc, int order, int pad) {
  if (!(fs > 0 && fc > 0 && fc < fs / 2)) throw InputError("low-pass filter: cut-off must be in (0, fs/2)");
  if (order < 1 || order > 8) throw InputError("low-pass filter: order must be 1..8");
  const int n = static_cast<int>(x.size());
  if (n < 2) return x;
  const int p = std::min(pad < 0 ? n : pad, n - 1);
  // odd reflection about each end keeps value and slope continuous
  std::vector<double> s;
  s.reserve(static_cast<size_t>(n + 2 * p));
  for (int i = p; i >= 1; --i) s.push_back(2 * x.front() - x[static_cast<size_t>(i)]);
  s.insert(s.end(), x.begin(), x.end());
  for (int i = 1; i <= p; ++i) s.push_back(2 * x.back() - x[static_cast<size_t>(n - 1 - i)]);

  // Butterworth sections by the bilinear transform with pre-warping, K = tan(pi fc / fs):
  //   pair k: damping d = 2 sin((2k-1) pi / 2N),  H = K^2 (1 + 2z^-1 + z^-2) / ((1 + dK + K^2) + 2(K^2-1) z^-1 + (1 - dK + K^2) z^-2)
  //   odd N adds H = K (1 + z^-1) / ((1 + K) + (K - 1) z^-1)
  const double K = std::tan(std::numbers::pi * fc / fs);
  auto run = [&](std::vector<double>& v) {
    for (int k = 1; k <= order / 2; ++k) {
      const double d = 2 * std::sin((2 * k - 1) * std::numbers::pi / (2 * order));
      const double a0 = 1 + d * K + K * K, b0 = K * K / a0, a1 = 2 * (K * K - 1) / a0, a2 = (1 - d * K + K * K) / a0;
      double x1 = v[0], x2 = v[0], y1 = v[0], y2 = v[0];  // start at rest on the first value
      for (double& xi : v) {
        const double yi = b0 * (xi + 2 * x1 + x2) - a1 * y1 - a2 * y2;
        x2 = x1, x1 = xi, y2 = y1, y1 = yi;
        xi = yi;
      }
    }
    if (order % 2) {
      const double b0 = K / (1 + K), a1 = (K - 1) / (K + 1);
      double x1 = v[0], y1 = v[0];
      for (double& xi : v) {
        const double yi = b0 * (xi + x1) - a1 * y1;
        x1 = xi, y1 = yi;
        xi = yi;
      }
    }
  };
  run(s);
  std::reverse(s.begin(), s.end());
  run(s);
  std::reverse(s.begin(), s.end());
  return std::vector<double>(s.begin() + p, s.begin() + p + n);
}

namespace {
/// cos(2 pi k phi), sin(2 pi k phi) for k = 1..6 from one sine and cosine, by the angle-addition
/// recurrence c_{k+1} = c_k c_1 - s_k s_1, s_{k+1} = s_k c_1 + c_k s_1 (a few ulp of error by k = 6;
/// 6 sin/cos pairs per call had made the Fourier series the costliest part of a gait's kinematics).
void harmonics(double phi, std::array<double, 6>& c, std::array<double, 6>& s) {
  const double th = kTwoPi * (phi - std::floor(phi));
  c[0] = std::cos(th), s[0] = std::sin(th);
  for (size_t k = 1; k < 6; ++k) c[k] = c[k - 1] * c[0] - s[k - 1] * s[0], s[k] = s[k - 1] * c[0] + c[k - 1] * s[0];
}
}  // namespace

void Fourier6::eval3(double phi, double& y, double& yd, double& ydd) const {
  std::array<double, 6> c, s;
  harmonics(phi, c, s);
  y = a0, yd = 0, ydd = 0;
  for (size_t k = 0; k < 6; ++k) {
    const double w = kTwoPi * static_cast<double>(k + 1);
    y += a[k] * c[k] + b[k] * s[k];
    yd += w * (-a[k] * s[k] + b[k] * c[k]);
    ydd -= w * w * (a[k] * c[k] + b[k] * s[k]);
  }
}
double Fourier6::value(double phi) const {
  double y, yd, ydd;
  eval3(phi, y, yd, ydd);
  return y;
}
double Fourier6::d1(double phi) const {
  double y, yd, ydd;
  eval3(phi, y, yd, ydd);
  return yd;
}
double Fourier6::d2(double phi) const {
  double y, yd, ydd;
  eval3(phi, y, yd, ydd);
  return ydd;
}
Fourier6 Fourier6::fit(const std::vector<double>& y) {
  const size_t n = y.size();
  if (n < 13) throw InputError("Fourier fit: needs at least 13 samples per period, got " + std::to_string(n));
  Fourier6 f;
  std::array<double, 6> c, s;
  for (size_t i = 0; i < n; ++i) {
    f.a0 += y[i] / static_cast<double>(n);
    harmonics(static_cast<double>(i) / static_cast<double>(n), c, s);
    for (size_t k = 0; k < 6; ++k) {
      f.a[k] += 2 * y[i] * c[k] / static_cast<double>(n);
      f.b[k] += 2 * y[i] * s[k] / static_cast<double>(n);
    }
  }
  return f;
}

}  // namespace hexo
