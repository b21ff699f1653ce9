#include <hexo/errors.hpp>
#include <hexo/signal.hpp>

#include <Eigen/SparseCore>
#include <Eigen/SparseLU>


#include <algorithm>
#include <cmath>
#include <numbers>

namespace hexo {

namespace {
constexpr double kTwoPi = 2 * std::numbers::pi;

/// lo[i] x[i-1] + di[i] x[i] + up[i] x[i+1] = r[i] (lo[0], up[n-1] unused) by the Thomas algorithm,
/// eliminated once and then solved for any number of right-hand sides (the elimination's chain
/// of divisions is most of its cost).
class Tridiagonal {
 public:
  Tridiagonal(const std::vector<double>& lo, std::vector<double> di, std::vector<double> up)
      : w_(di.size(), 0.0), inv_(di.size()), up_(std::move(up)) {
    const size_t n = di.size();
    for (size_t i = 1; i < n; ++i) {
      w_[i] = lo[i] / di[i - 1];
      di[i] -= w_[i] * up_[i - 1];
    }
    for (size_t i = 0; i < n; ++i) inv_[i] = 1.0 / di[i];
  }
  std::vector<double> solve(std::vector<double> r) const {
    const size_t n = r.size();
    for (size_t i = 1; i < n; ++i) r[i] -= w_[i] * r[i - 1];
    r[n - 1] *= inv_[n - 1];
    for (size_t i = n - 1; i-- > 0;) r[i] = (r[i] - up_[i] * r[i + 1]) * inv_[i];
    return r;
  }

 private:
  std::vector<double> w_, inv_, up_;
};

/// The cyclic system: as above plus lo[0] x[n-1] and up[n-1] x[0]. Sherman-Morrison: with
/// gamma = -di[0], the tridiagonal part A' (di[0] - gamma, di[n-1] - alpha beta / gamma) and
/// u = [gamma, 0, ..., alpha], x = A'^-1 r - f A'^-1 u; A' and A'^-1 u are made once.
class CyclicTridiagonal {
 public:
  CyclicTridiagonal(const std::vector<double>& lo, std::vector<double> di, const std::vector<double>& up)
      : alpha_(up.back()), beta_(lo.front()), gamma_(-di.front()), a_(lo, modified(std::move(di), alpha_, beta_, gamma_), up) {
    std::vector<double> u(up.size(), 0.0);
    u.front() = gamma_, u.back() = alpha_;
    z_ = a_.solve(std::move(u));
  }
  std::vector<double> solve(const std::vector<double>& r) const {
    std::vector<double> x = a_.solve(r);
    const size_t n = x.size();
    const double f = (x[0] + beta_ * x[n - 1] / gamma_) / (1 + z_[0] + beta_ * z_[n - 1] / gamma_);
    for (size_t i = 0; i < n; ++i) x[i] -= f * z_[i];
    return x;
  }

 private:
  static std::vector<double> modified(std::vector<double> di, double alpha, double beta, double gamma) {
    di.front() -= gamma;
    di.back() -= alpha * beta / gamma;
    return di;
  }
  double alpha_, beta_, gamma_;
  Tridiagonal a_;
  std::vector<double> z_;
};

/// Throws InputError for fewer than 4 samples, x not strictly increasing, non-finite values, or
/// periodic ends that differ.
void checkSamples(const std::vector<double>& x, const std::vector<double>& y, bool periodic, const char* kind, const std::string& what) {
  const size_t n = x.size();
  if (y.size() != n) throw InputError(what + ": " + std::to_string(n) + " x values but " + std::to_string(y.size()) + " y values");
  if (n < 4) throw InputError(what + ": " + kind + " needs at least 4 samples, got " + std::to_string(n));
  for (size_t i = 0; i < n; ++i) {
    if (!std::isfinite(x[i]) || !std::isfinite(y[i]))
      throw InputError(what + ": sample " + std::to_string(i) + " is not a finite number");
    if (i > 0 && !(x[i] > x[i - 1]))
      throw InputError(what + ": x must be strictly increasing, but x[" + std::to_string(i) + "] = " + std::to_string(x[i]) +
                       " follows " + std::to_string(x[i - 1]));
  }
  if (periodic && std::abs(y[n - 1] - y[0]) > 1e-9 * (1 + std::abs(y[0])))
    throw InputError(what + ": a periodic spline needs y[last] = y[0]");
}
}  // namespace

CubicSpline::CubicSpline(std::vector<double> x, std::vector<double> y, End end, const std::string& what)
    : x_(std::make_shared<const std::vector<double>>(std::move(x))), y_(std::move(y)), end_(end) {
  checkSamples(*x_, y_, end == End::Periodic, "a cubic spline", what);
  std::vector<CubicSpline*> one{this};
  solveSecondDerivatives(one, what);
}

std::vector<CubicSpline> CubicSpline::several(const std::vector<double>& x, std::vector<std::vector<double>> ys, End end,
                                              const std::vector<std::string>& what) {
  if (what.size() != ys.size()) throw InputError("splines: one name per series expected");
  std::vector<CubicSpline> out(ys.size());
  std::vector<CubicSpline*> all;
  const auto knots = std::make_shared<const std::vector<double>>(x);
  for (size_t i = 0; i < ys.size(); ++i) {
    out[i].x_ = knots, out[i].y_ = std::move(ys[i]), out[i].end_ = end;
    checkSamples(*knots, out[i].y_, end == End::Periodic, "a cubic spline", what[i]);
    all.push_back(&out[i]);
  }
  if (!all.empty()) solveSecondDerivatives(all, what.front());
  return out;
}

void CubicSpline::solveSecondDerivatives(const std::vector<CubicSpline*>& splines, const std::string& what) {
  // Every spline here has the same knots and end conditions: one system, eliminated once.
  // Unknowns M_0..M_{n-1}; row i for interior knots:
  //   h_{i-1} M_{i-1} + 2 (h_{i-1} + h_i) M_i + h_i M_{i+1} = 6 [(y_{i+1}-y_i)/h_i - (y_i-y_{i-1})/h_{i-1}]
  // solved as a tridiagonal system (Thomas), cyclic for a periodic spline (Sherman-Morrison).
  const std::vector<double>& xs = *splines.front()->x_;
  const End end = splines.front()->end_;
  const size_t n = xs.size();
  const int N = static_cast<int>(n);
  auto h = [&](int i) { return xs[static_cast<size_t>(i + 1)] - xs[static_cast<size_t>(i)]; };
  auto slopes = [&](const std::vector<double>& y, int i) { return (y[static_cast<size_t>(i + 1)] - y[static_cast<size_t>(i)]) / h(i); };
  std::vector<double> lo, di, up;
  switch (end) {
    case End::Natural:
    case End::NotAKnot: {
      // interior rows 1..n-2; natural: M_0 = M_{n-1} = 0; not-a-knot: third derivative continuous
      // at x_1 and x_{n-2},
      //   M_0 = ((h0 + h1) M_1 - h0 M_2) / h1,  M_{n-1} = ((h_{n-3} + h_{n-2}) M_{n-2} - h_{n-2} M_{n-3}) / h_{n-3},
      // substituted into rows 1 and n-2, leaves a tridiagonal system in M_1..M_{n-2}
      for (int i = 1; i < N - 1; ++i) lo.push_back(h(i - 1)), di.push_back(2 * (h(i - 1) + h(i))), up.push_back(h(i));
      const double h0 = h(0), h1 = h(1), ha = h(N - 3), hb = h(N - 2);
      if (end == End::NotAKnot) {
        const size_t m = n - 2;
        di[0] += h0 * (h0 + h1) / h1, up[0] -= h0 * h0 / h1;
        di[m - 1] += hb * (ha + hb) / ha, lo[m - 1] -= hb * hb / ha;
      }
      const Tridiagonal sys(lo, di, up);
      for (CubicSpline* s : splines) {
        std::vector<double> rhs;
        for (int i = 1; i < N - 1; ++i) rhs.push_back(6 * (slopes(s->y_, i) - slopes(s->y_, i - 1)));
        const std::vector<double> inner = sys.solve(std::move(rhs));
        s->M_.assign(n, 0.0);
        std::copy(inner.begin(), inner.end(), s->M_.begin() + 1);
        if (end == End::NotAKnot) {
          s->M_[0] = ((h0 + h1) * s->M_[1] - h0 * s->M_[2]) / h1;
          s->M_[n - 1] = ((ha + hb) * s->M_[n - 2] - hb * s->M_[n - 3]) / ha;
        }
      }
      break;
    }
    case End::Periodic: {
      // unknowns M_0..M_{n-2} (M_{n-1} = M_0); row 0 wraps through knot n-2: a cyclic tridiagonal system
      const int m = N - 1;
      for (int i = 0; i < m; ++i) {
        const int ip = i == 0 ? m - 1 : i - 1;  // previous interval
        lo.push_back(h(ip)), di.push_back(2 * (h(ip) + h(i))), up.push_back(h(i));
      }
      const CyclicTridiagonal sys(lo, di, up);
      for (CubicSpline* s : splines) {
        std::vector<double> rhs;
        for (int i = 0; i < m; ++i) rhs.push_back(6 * (slopes(s->y_, i) - slopes(s->y_, i == 0 ? m - 1 : i - 1)));
        const std::vector<double> inner = sys.solve(rhs);
        s->M_.reserve(n);  // exactly: a long recording's splines are most of its memory
        s->M_.assign(inner.begin(), inner.end());
        s->M_.push_back(inner[0]);
      }
      break;
    }
  }
  for (const CubicSpline* s : splines)
    for (double v : s->M_)
      if (!std::isfinite(v)) throw InputError(what + ": spline system is singular");
}

namespace {
/// For period > 0, closes the samples' loop with y(t_0) at t_0 + period; returns whether it did.
bool closeLoop(std::vector<double>& t, std::vector<double>& y, double period, const std::string& what) {
  if (!(period > 0)) return false;
  if (t.empty() || !(period > t.back() - t.front())) throw InputError(what + ": period must exceed the sampled time span");
  if (y.empty()) throw InputError(what + ": no samples");
  t.reserve(t.size() + 1), y.reserve(y.size() + 1);  // exactly one more, not a doubled capacity
  t.push_back(t.front() + period);
  y.push_back(y.front());
  return true;
}
}  // namespace

CubicSpline sampledSpline(std::vector<double> t, std::vector<double> y, double period, const std::string& what) {
  const bool periodic = closeLoop(t, y, period, what);
  return CubicSpline(std::move(t), std::move(y), periodic ? CubicSpline::End::Periodic : CubicSpline::End::NotAKnot, what);
}

std::vector<CubicSpline> sampledSplines(std::vector<double> t, std::vector<std::vector<double>> ys, double period,
                                        const std::vector<std::string>& what) {
  if (ys.empty()) return {};
  // the shared time vector closes its loop once; every series then closes its own the same way
  const bool periodic = closeLoop(t, ys[0], period, what.empty() ? "spline" : what[0]);
  for (size_t i = 1; i < ys.size() && periodic; ++i) {
    if (ys[i].empty()) throw InputError((i < what.size() ? what[i] : "spline") + ": no samples");
    ys[i].reserve(ys[i].size() + 1);
    ys[i].push_back(ys[i].front());
  }
  return CubicSpline::several(t, std::move(ys), periodic ? CubicSpline::End::Periodic : CubicSpline::End::NotAKnot, what);
}

void CubicSpline::eval3AtKnot(size_t i, double& y, double& yd, double& ydd) const {
  const std::vector<double>& x = *x_;
  HEXO_ASSERT(i < x.size(), "knot index");
  y = y_[i], ydd = M_[i];
  if (i + 1 < x.size()) {
    const double h = x[i + 1] - x[i];
    yd = (y_[i + 1] - y_[i]) / h - h * (2 * M_[i] + M_[i + 1]) / 6;
  } else {
    const double h = x[i] - x[i - 1];
    yd = (y_[i] - y_[i - 1]) / h + h * (M_[i - 1] + 2 * M_[i]) / 6;
  }
}

namespace {
/// The interval [x_i, x_{i+1}] that holds x (the end intervals extend outward); a periodic
/// spline first wraps x into [x_0, x_{n-1}).
size_t findInterval(const std::vector<double>& xs, bool periodic, double& x) {
  if (periodic) {
    const double P = xs.back() - xs.front();
    x = xs.front() + std::fmod(std::fmod(x - xs.front(), P) + P, P);
  }
  const auto it = std::upper_bound(xs.begin(), xs.end(), x);
  size_t i = it == xs.begin() ? 0 : static_cast<size_t>(it - xs.begin()) - 1;
  return std::min(i, xs.size() - 2);
}
}  // namespace

size_t CubicSpline::interval(double& x) const { return findInterval(*x_, end_ == End::Periodic, x); }

void CubicSpline::eval3(double x, double& y, double& yd, double& ydd) const {
  const size_t i = interval(x);
  eval3In(i, x, y, yd, ydd);
}

void CubicSpline::eval3In(size_t i, double x, double& y, double& yd, double& ydd) const {
  const std::vector<double>& xs = *x_;
  const double h = xs[i + 1] - xs[i], A = xs[i + 1] - x, B = x - xs[i];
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

namespace {
/// The quintic on [0, h] with value, first and second derivative (y0, p0, s0) at 0 and (y1, p1, s1)
/// at h, in powers of u: c0 = y0, c1 = p0, c2 = s0/2 and, with the remainders
///   A = y1 - y0 - p0 h - s0 h^2/2,  B = p1 - p0 - s0 h,  C = s1 - s0,
///   c3 = (10A - 4Bh + Ch^2/2)/h^3,  c4 = (-15A + 7Bh - Ch^2)/h^4,  c5 = (6A - 3Bh + Ch^2/2)/h^5.
std::array<double, 6> quinticHermite(double h, const std::array<double, 6>& z) {
  const double y0 = z[0], p0 = z[1], s0 = z[2], y1 = z[3], p1 = z[4], s1 = z[5];
  const double A = y1 - y0 - p0 * h - s0 * h * h / 2, B = p1 - p0 - s0 * h, C = s1 - s0;
  const double h2 = h * h, h3 = h2 * h;
  return {y0, p0, s0 / 2, (10 * A - 4 * B * h + C * h2 / 2) / h3, (-15 * A + 7 * B * h - C * h2) / (h3 * h),
          (6 * A - 3 * B * h + C * h2 / 2) / (h3 * h2)};
}

/// Third and fourth derivatives of that quintic at u = 0 and u = h: [T0, Q0, T1, Q1].
std::array<double, 4> highDerivatives(double h, const std::array<double, 6>& c) {
  return {6 * c[3], 24 * c[4], 6 * c[3] + 24 * c[4] * h + 60 * c[5] * h * h, 24 * c[4] + 120 * c[5] * h};
}
}  // namespace

QuinticSpline::QuinticSpline(std::vector<double> x, const std::vector<double>& y, bool periodic, const std::string& what)
    : x_(std::move(x)), periodic_(periodic) {
  checkSamples(x_, y, periodic, "a quintic spline", what);
  const int n = static_cast<int>(x_.size());
  const int ni = n - 1;  // intervals
  auto h = [&](int i) { return x_[static_cast<size_t>(i + 1)] - x_[static_cast<size_t>(i)]; };
  // Knot k's unknowns: p_k = y'(x_k), s_k = y''(x_k). Free knots: 1..n-2 (clamped ends), or
  // 0..n-2 (periodic; knot n-1 is knot 0). At every free knot k, between intervals L = k-1 and
  // R = k (periodic: L = n-2 for k = 0):
  //   T1_L = T0_R  and  Q1_L = Q0_R        (third and fourth derivatives continuous)
  // Each side is linear in its interval's (y, p, s) at both ends; known values go to the right.
  // Scaled by the mean spacing H (P = p H, S = s H^2, rows times H^3 and H^4), the system is banded
  // and well conditioned; a sparse LU solves it.
  std::vector<double> p(static_cast<size_t>(n), 0.0), sd(static_cast<size_t>(n), 0.0);
  const int first = periodic ? 0 : 1, last = n - 2;  // free knots first..last
  if (!periodic) {
    const CubicSpline cubic(x_, y, CubicSpline::End::NotAKnot, what);
    double v, d1, d2;
    cubic.eval3AtKnot(0, v, d1, d2), p[0] = d1, sd[0] = d2;
    cubic.eval3AtKnot(static_cast<size_t>(n - 1), v, d1, d2), p[static_cast<size_t>(n - 1)] = d1, sd[static_cast<size_t>(n - 1)] = d2;
  }
  const int nf = last - first + 1;
  const double H = (x_.back() - x_.front()) / ni;
  auto knotOf = [&](int k) { return periodic && k == n - 1 ? 0 : k; };
  auto freeIndex = [&](int k) { return k >= first && k <= last ? k - first : -1; };
  std::vector<Eigen::Triplet<double>> trip;
  Eigen::VectorXd rhs = Eigen::VectorXd::Zero(2 * nf);
  // one interval's contribution (sign +1 for its end, -1 for its start) to knot row r
  auto addInterval = [&](int i, int row, bool at_end) {
    const int k0 = i, k1 = knotOf(i + 1);
    const double hi = h(i);
    const double scale[6] = {1, H, H * H, 1, H, H * H};  // from the scaled unknowns back to (y, p, s)
    for (int e = 0; e < 6; ++e) {
      std::array<double, 6> z{};
      z[static_cast<size_t>(e)] = 1;
      const std::array<double, 4> d = highDerivatives(hi, quinticHermite(hi, z));
      const double T = at_end ? d[2] : -d[0], Q = at_end ? d[3] : -d[1];
      const double rowT = T * H * H * H, rowQ = Q * H * H * H * H;
      const int k = e < 3 ? k0 : k1, comp = e % 3;
      const int f = freeIndex(k);
      if (comp == 0 || f < 0) {  // a known value: y, or a clamped end's p or s
        const double v = comp == 0 ? y[static_cast<size_t>(k)] : (comp == 1 ? p[static_cast<size_t>(k)] : sd[static_cast<size_t>(k)]);
        rhs[2 * row] -= rowT * v, rhs[2 * row + 1] -= rowQ * v;
      } else {
        const double u = 1 / scale[e];  // p = P / H, s = S / H^2
        trip.emplace_back(2 * row, 2 * f + comp - 1, rowT * u);
        trip.emplace_back(2 * row + 1, 2 * f + comp - 1, rowQ * u);
      }
    }
  };
  for (int k = first; k <= last; ++k) {
    const int row = k - first;
    addInterval(k == 0 ? ni - 1 : k - 1, row, true);
    addInterval(k, row, false);
  }
  Eigen::SparseMatrix<double> A(2 * nf, 2 * nf);
  A.setFromTriplets(trip.begin(), trip.end());
  Eigen::SparseLU<Eigen::SparseMatrix<double>> lu;
  lu.compute(A);
  if (lu.info() != Eigen::Success) throw InputError(what + ": quintic spline system is singular");
  const Eigen::VectorXd z = lu.solve(rhs);
  for (int k = first; k <= last; ++k)
    p[static_cast<size_t>(k)] = z[2 * (k - first)] / H, sd[static_cast<size_t>(k)] = z[2 * (k - first) + 1] / (H * H);
  if (periodic) p[static_cast<size_t>(n - 1)] = p[0], sd[static_cast<size_t>(n - 1)] = sd[0];
  c_.resize(static_cast<size_t>(ni));
  for (int i = 0; i < ni; ++i) {
    const auto a = static_cast<size_t>(i), b = static_cast<size_t>(i + 1);
    c_[a] = quinticHermite(h(i), {y[a], p[a], sd[a], y[b], p[b], sd[b]});
    for (double c : c_[a])
      if (!std::isfinite(c)) throw InputError(what + ": quintic spline system is singular");
  }
}

size_t QuinticSpline::interval(double& x) const { return findInterval(x_, periodic_, x); }

void QuinticSpline::eval3(double x, double& y, double& yd, double& ydd) const {
  const size_t i = interval(x);
  const std::array<double, 6>& c = c_[i];
  const double u = x - x_[i];
  y = c[0] + u * (c[1] + u * (c[2] + u * (c[3] + u * (c[4] + u * c[5]))));
  yd = c[1] + u * (2 * c[2] + u * (3 * c[3] + u * (4 * c[4] + u * 5 * c[5])));
  ydd = 2 * c[2] + u * (6 * c[3] + u * (12 * c[4] + u * 20 * c[5]));
}

double QuinticSpline::value(double x) const {
  double y, yd, ydd;
  eval3(x, y, yd, ydd);
  return y;
}

double QuinticSpline::derivative(double x, int order) const {
  const size_t i = interval(x);
  const std::array<double, 6>& c = c_[i];
  const double u = x - x_[i];
  // d^k/du^k of sum c_j u^j = sum_{j>=k} c_j j!/(j-k)! u^(j-k)
  double sum = 0;
  for (int j = 5; j >= order; --j) {
    double f = 1;
    for (int m = j; m > j - order; --m) f *= m;
    sum = sum * u + c[static_cast<size_t>(j)] * f;
  }
  return order > 5 ? 0.0 : sum;
}

QuinticSpline sampledQuintic(std::vector<double> t, std::vector<double> y, double period, const std::string& what) {
  const bool periodic = closeLoop(t, y, period, what);
  return QuinticSpline(std::move(t), y, periodic, what);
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

double medianStep(const std::vector<double>& t) {
  if (t.size() < 2) throw InputError("medianStep: at least two samples expected");
  std::vector<double> d(t.size() - 1);
  for (size_t k = 0; k + 1 < t.size(); ++k) d[k] = t[k + 1] - t[k];
  std::nth_element(d.begin(), d.begin() + static_cast<std::ptrdiff_t>(d.size() / 2), d.end());
  return d[d.size() / 2];
}

/// How far a step may be from the median step for samples to count as uniformly spaced: the shared
/// trial's times, written to 8 decimals, are within 6e-7 of it; times rounded to 4 decimals (0.0167,
/// 0.0333, ...) are 0.3 % off, enough for their moments to move by 8.5 N m when filtered as if uniform
/// (0.14 N m on the grid; the CLI test)
constexpr double kUniformStep = 1e-5;

bool uniformlySampled(const std::vector<double>& t, size_t* widest) {
  if (t.size() < 3) return true;
  const double h = medianStep(t);
  bool uniform = true;
  double wide = 0;
  for (size_t k = 0; k + 1 < t.size(); ++k) {
    const double d = t[k + 1] - t[k];
    if (std::abs(d - h) > kUniformStep * h) uniform = false;
    if (d > wide) {
      wide = d;
      if (widest) *widest = k;
    }
  }
  return uniform;
}

std::vector<double> lowpassFiltFiltAt(const std::vector<double>& t, const std::vector<double>& x, double fc, int order, int pad) {
  const size_t n = t.size();
  if (x.size() != n) throw InputError("low-pass filter: " + std::to_string(x.size()) + " values for " + std::to_string(n) + " times");
  if (n < 2) return x;
  const double span = t.back() - t.front();
  if (uniformlySampled(t)) return lowpassFiltFilt(x, (static_cast<double>(n) - 1) / span, fc, order, pad);
  // the uniform grid: as many steps of about the median step as fit the span
  const double h = medianStep(t);
  const size_t m = static_cast<size_t>(std::llround(span / h)) + 1;
  std::vector<double> grid(m), on_grid(m);
  const CubicSpline through(t, x, CubicSpline::End::NotAKnot, "low-pass filter's samples");
  for (size_t i = 0; i < m; ++i) {
    grid[i] = i + 1 == m ? t.back() : t.front() + span * static_cast<double>(i) / static_cast<double>(m - 1);
    on_grid[i] = through.value(grid[i]);
  }
  // the padding: the same span of time on the grid
  const int grid_pad = pad < 0 ? -1 : static_cast<int>(std::llround(pad * static_cast<double>(m - 1) / static_cast<double>(n - 1)));
  const CubicSpline back(grid, lowpassFiltFilt(on_grid, (static_cast<double>(m) - 1) / span, fc, order, grid_pad), CubicSpline::End::NotAKnot,
                         "low-pass filter's grid");
  std::vector<double> y(n);
  for (size_t k = 0; k < n; ++k) y[k] = back.value(t[k]);
  return y;
}

double filterRate(const std::vector<double>& t) {
  if (t.size() < 2) throw InputError("filterRate: at least two samples expected");
  return uniformlySampled(t) ? (static_cast<double>(t.size()) - 1) / (t.back() - t.front()) : 1 / medianStep(t);
}

}  // namespace hexo
