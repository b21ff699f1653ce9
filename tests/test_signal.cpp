// Splines against analytic derivatives, the zero-lag filter's gain, the Fourier default gait.
#include <hexo/gait.hpp>
#include <hexo/signal.hpp>

#include "shipped.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <numbers>

using namespace hexo;
constexpr double kPi = std::numbers::pi;

TEST_CASE("periodic cubic spline of the default gait matches the Fourier series and its derivatives", "[signal][spline]") {
  const Fourier6& knee = DefaultGaitSeries::knee();
  const double T = DefaultGaitSeries::period;
  const int n = 1000;
  std::vector<double> x, y;
  for (int k = 0; k <= n; ++k) x.push_back(T * k / n), y.push_back(knee.value(static_cast<double>(k % n) / n));
  const CubicSpline s(x, y, CubicSpline::End::Periodic);
  double max_e0 = 0, max_e1 = 0, max_e2 = 0, peak2 = 0;
  for (int k = 0; k < 3 * n; ++k) {
    const double t = T * (k + 0.37) / (3 * n), phi = t / T;
    max_e0 = std::max(max_e0, std::abs(s.value(t) - knee.value(phi)));
    max_e1 = std::max(max_e1, std::abs(s.d1(t) - knee.d1(phi) / T));
    max_e2 = std::max(max_e2, std::abs(s.d2(t) - knee.d2(phi) / (T * T)));
    peak2 = std::max(peak2, std::abs(knee.d2(phi) / (T * T)));
  }
  // cubic-spline error orders: value h^4, slope h^3, curvature h^2 (h = 1.2 ms)
  CHECK(max_e0 < 1e-7);
  CHECK(max_e1 < 1e-4);
  CHECK(max_e2 < 1e-3 * peak2);
  // periodic: wraps outside one period
  CHECK(s.value(T + 0.1) == Approx(s.value(0.1)).epsilon(1e-12));
}

TEST_CASE("not-a-knot spline reproduces a cubic exactly, and the natural spline has zero end curvature", "[signal][spline]") {
  std::vector<double> x{0, 0.3, 0.5, 1.1, 1.6, 2.0}, y;
  auto f = [](double t) { return 1 - 2 * t + 0.5 * t * t - 0.7 * t * t * t; };
  for (double t : x) y.push_back(f(t));
  const CubicSpline s(x, y, CubicSpline::End::NotAKnot);
  for (double t : {0.1, 0.77, 1.3, 1.95}) {
    CHECK(s.value(t) == Approx(f(t)).epsilon(1e-12));
    CHECK(s.d1(t) == Approx(-2 + t - 2.1 * t * t).epsilon(1e-10));
    CHECK(s.d2(t) == Approx(1 - 4.2 * t).epsilon(1e-10).margin(1e-10));
  }
  const CubicSpline nat(x, y, CubicSpline::End::Natural);
  CHECK(nat.d2(0.0) == Approx(0).margin(1e-12));
  CHECK(nat.d2(2.0) == Approx(0).margin(1e-12));
}

TEST_CASE("spline values and derivatives at the knots, without the search, equal the general evaluation", "[signal][spline]") {
  std::vector<double> x, y;
  for (int i = 0; i < 30; ++i) x.push_back(0.1 * i + 0.01 * std::sin(i)), y.push_back(std::cos(3 * x.back()));
  for (CubicSpline::End e : {CubicSpline::End::Natural, CubicSpline::End::NotAKnot}) {
    const CubicSpline s(x, y, e, "test");
    for (size_t i = 0; i < s.knots(); ++i) {
      double a0, a1, a2, b0, b1, b2;
      s.eval3AtKnot(i, a0, a1, a2);
      s.eval3(x[i], b0, b1, b2);
      CHECK(a0 == Approx(b0).margin(1e-13));
      CHECK(a1 == Approx(b1).margin(1e-11));
      CHECK(a2 == Approx(b2).margin(1e-10));
    }
  }
}

TEST_CASE("quintic spline: reproduces a cubic, is C4 at the knots, converges at h^6 on a periodic signal", "[signal][spline]") {
  SECTION("a cubic polynomial, non-uniform knots: exact (its clamped ends come from the not-a-knot cubic)") {
    std::vector<double> x{0, 0.3, 0.5, 1.1, 1.6, 2.0, 2.2}, y;
    auto f = [](double t) { return 1 - 2 * t + 0.5 * t * t - 0.7 * t * t * t; };
    for (double t : x) y.push_back(f(t));
    const QuinticSpline s(x, y, false, "cubic");
    for (double t : {0.1, 0.77, 1.3, 1.95, 2.1}) {
      double v, d1, d2;
      s.eval3(t, v, d1, d2);
      CHECK(v == Approx(f(t)).epsilon(1e-12));
      CHECK(d1 == Approx(-2 + t - 2.1 * t * t).epsilon(1e-10));
      CHECK(d2 == Approx(1 - 4.2 * t).epsilon(1e-10).margin(1e-10));
      CHECK(s.derivative(t, 3) == Approx(-4.2).epsilon(1e-8));
      CHECK(s.derivative(t, 4) == Approx(0).margin(1e-6));
    }
  }
  SECTION("third and fourth derivatives continuous at every knot; the fifth jumps") {
    std::vector<double> x, y;
    for (int i = 0; i < 25; ++i) x.push_back(0.1 * i + 0.02 * std::sin(3.0 * i)), y.push_back(std::exp(-x.back()) * std::cos(5 * x.back()));
    for (bool periodic : {false, true}) {
      std::vector<double> yy = y;
      if (periodic) yy.back() = yy.front();
      const QuinticSpline s(x, yy, periodic, "smooth");
      double jump5 = 0;
      for (size_t i = 1; i + 1 < x.size(); ++i) {
        const double e = 1e-9, l = x[i] - e, r = x[i] + e;
        for (int k = 0; k <= 4; ++k) {
          const double a = s.derivative(l, k), b = s.derivative(r, k);
          // a jump would be of the size of the derivative itself (up to 5^4 = 625 here)
          CHECK(a == Approx(b).epsilon(1e-6).margin(1e-5 * std::pow(5.0, k)));
        }
        jump5 = std::max(jump5, std::abs(s.derivative(l, 5) - s.derivative(r, 5)));
        CHECK(s.value(x[i]) == Approx(yy[i]).margin(1e-13));
      }
      CHECK(jump5 > 1.0);  // only C4: the fifth derivative is piecewise constant
      if (periodic) {      // every derivative matches across the ends
        const double P = x.back() - x.front();
        for (int k = 1; k <= 4; ++k)
          CHECK(s.derivative(x.front() + 1e-9, k) == Approx(s.derivative(x.front() + P - 1e-9, k)).epsilon(1e-6).margin(1e-5 * std::pow(5.0, k)));
      }
    }
  }
  SECTION("the default gait's knee: error falls by about 2^6 per halving of the spacing") {
    const Fourier6& knee = DefaultGaitSeries::knee();
    const double T = DefaultGaitSeries::period;
    double err[2] = {0, 0}, err2[2] = {0, 0};
    for (int r = 0; r < 2; ++r) {
      const int n = 50 << r;
      std::vector<double> x, y;
      for (int k = 0; k <= n; ++k) x.push_back(T * k / n), y.push_back(knee.value(static_cast<double>(k % n) / n));
      const QuinticSpline s(x, y, true, "knee");
      for (int k = 0; k < 2000; ++k) {
        const double t = T * (k + 0.37) / 2000, phi = t / T;
        double v, d1, d2;
        s.eval3(t, v, d1, d2);
        err[r] = std::max(err[r], std::abs(v - knee.value(phi)));
        err2[r] = std::max(err2[r], std::abs(d2 - knee.d2(phi) / (T * T)));
      }
    }
    // value h^6, curvature h^4
    CHECK(err[0] / err[1] > 40);
    CHECK(err[0] / err[1] < 100);
    CHECK(err2[0] / err2[1] > 10);
    CHECK(QuinticSpline({0, 1, 2, 3, 4}, {0, 1, 4, 9, 0}, true).value(4.5) == Approx(QuinticSpline({0, 1, 2, 3, 4}, {0, 1, 4, 9, 0}, true).value(0.5)));
  }
  CHECK_THROWS_WITH(QuinticSpline({0, 1, 2}, {0, 1, 2}, false), Catch::Contains("at least 4"));
  CHECK_THROWS_WITH(QuinticSpline({0, 1, 1, 2}, {0, 1, 2, 3}, false), Catch::Contains("strictly increasing"));
  CHECK_THROWS_WITH(QuinticSpline({0, 1, 2, 3}, {0, 1, 2, 3}, true), Catch::Contains("y[last] = y[0]"));
}

TEST_CASE("splines solved together on one system equal the ones solved alone", "[signal][spline]") {
  std::vector<double> x;
  std::vector<std::vector<double>> ys(3);
  for (int i = 0; i < 40; ++i) {
    x.push_back(0.05 * i + 0.01 * std::sin(1.7 * i));
    ys[0].push_back(std::cos(3 * x.back())), ys[1].push_back(x.back() * x.back()), ys[2].push_back(std::exp(-x.back()));
  }
  for (CubicSpline::End e : {CubicSpline::End::Natural, CubicSpline::End::NotAKnot, CubicSpline::End::Periodic}) {
    std::vector<std::vector<double>> yy = ys;
    if (e == CubicSpline::End::Periodic)
      for (auto& y : yy) y.back() = y.front();
    const std::vector<CubicSpline> together = CubicSpline::several(x, yy, e, {"a", "b", "c"});
    REQUIRE(together.size() == 3);
    for (size_t j = 0; j < 3; ++j) {
      const CubicSpline alone(x, yy[j], e, "alone");
      for (double t = x.front(); t < x.back(); t += 0.0137) {
        double a0, a1, a2, b0, b1, b2;
        together[j].eval3(t, a0, a1, a2);
        alone.eval3(t, b0, b1, b2);
        CHECK(a0 == Approx(b0).margin(1e-12));
        CHECK(a2 == Approx(b2).margin(1e-9));
      }
    }
  }
  // and through sampledSplines, closing a periodic loop: the same as sampledSpline
  const std::vector<double> t{0, 0.1, 0.2, 0.3, 0.4, 0.5};
  const std::vector<double> y{0, 1, 0.5, -0.2, -1, -0.3};
  const std::vector<CubicSpline> s = sampledSplines(t, {y, y}, 0.6, {"p", "q"});
  const CubicSpline one = sampledSpline(t, y, 0.6, "p");
  CHECK(s[1].value(0.55) == Approx(one.value(0.55)).margin(1e-12));
  CHECK(s[0].value(0.65) == Approx(one.value(0.05)).margin(1e-12));  // wraps
  CHECK_THROWS_WITH(CubicSpline::several(x, ys, CubicSpline::End::Natural, {"only one name"}), Catch::Contains("one name per series"));
}

TEST_CASE("splines on shared knots: the interval found once gives each spline's own evaluation, to the bit", "[signal][spline]") {
  // KinematicsSource evaluates the exo's six delayed angles this way (src/gait.cpp)
  std::vector<double> x;
  std::vector<std::vector<double>> ys(2);
  for (int i = 0; i < 30; ++i) {
    x.push_back(0.04 * i + 0.005 * std::sin(2.3 * i));
    ys[0].push_back(std::sin(4 * x.back())), ys[1].push_back(std::cos(5 * x.back()));
  }
  for (auto& y : ys) y.back() = y.front();
  for (CubicSpline::End e : {CubicSpline::End::NotAKnot, CubicSpline::End::Periodic}) {
    const std::vector<CubicSpline> s = CubicSpline::several(x, ys, e, {"a", "b"});
    REQUIRE(s[0].sameKnots(s[1]));
    int checked = 0;
    // inside, outside on both sides (a periodic spline wraps, the other extends its end cubics), and at knots
    for (double t = x.front() - 0.3; t < x.back() + 0.3; t += 0.0113) {
      double tw = t;
      const size_t i = s[0].locate(tw);
      for (const CubicSpline& sp : s) {
        double a0, a1, a2, b0, b1, b2;
        sp.eval3In(i, tw, a0, a1, a2);
        sp.eval3(t, b0, b1, b2);
        CHECK((a0 == b0 && a1 == b1 && a2 == b2));
        ++checked;
      }
    }
    CHECK(checked > 200);
  }
  // splines solved apart do not share their knots, though the knots are equal
  const CubicSpline a(x, ys[0], CubicSpline::End::NotAKnot), b(x, ys[1], CubicSpline::End::NotAKnot);
  CHECK_FALSE(a.sameKnots(b));
  CHECK_FALSE(CubicSpline::several(x, ys, CubicSpline::End::NotAKnot, {"a", "b"})[0].sameKnots(CubicSpline::several(x, ys, CubicSpline::End::Periodic, {"a", "b"})[0]));
}

TEST_CASE("bad spline input is rejected", "[signal][errors]") {
  CHECK_THROWS_WITH(CubicSpline({0, 1, 2}, {0, 1, 2}), Catch::Contains("at least 4"));
  CHECK_THROWS_WITH(CubicSpline({0, 1, 1, 2}, {0, 1, 2, 3}), Catch::Contains("strictly increasing"));
  CHECK_THROWS_WITH(CubicSpline({0, 1, 2, 3}, {0, NAN, 2, 3}), Catch::Contains("not a finite number"));
}

TEST_CASE("zero-lag Butterworth: passes slow signals without lag, removes fast ones", "[signal][filter]") {
  const double fs = 100, fc = 6;
  std::vector<double> slow, fast;
  for (int k = 0; k < 400; ++k) {
    slow.push_back(std::sin(2 * kPi * 1.0 * k / fs));
    fast.push_back(std::sin(2 * kPi * 30.0 * k / fs));
  }
  for (int order : {2, 3, 4}) {
    const auto a = lowpassFiltFilt(slow, fs, fc, order), b = lowpassFiltFilt(fast, fs, fc, order);
    double e = 0, m = 0;
    for (int k = 50; k < 350; ++k) e = std::max(e, std::abs(a[static_cast<size_t>(k)] - slow[static_cast<size_t>(k)])), m = std::max(m, std::abs(b[static_cast<size_t>(k)]));
    // |H(1 Hz)|^2 of a 6 Hz Butterworth is 1 - O((1/6)^(2N)); forward-backward has no phase lag
    CHECK(e < 2e-3);
    CHECK(m < 0.02);  // 30 Hz: |H|^2 = 1 / (1 + 5^(2N)) < 1.6e-3
  }
}

TEST_CASE("zero-lag Butterworth on samples with frames missing: filtered on a uniform grid, as the full recording is", "[signal][filter]") {
  // 200 Hz of a walking-like signal (1 Hz and 3 Hz, under the 6 Hz cut-off), then frames dropped: 3 at
  // 0.75 s and 4 at 1.30 s, as a capture system drops them (noise above the cut-off would add what no
  // filter can know: what the dropped frames held of it)
  const double fs = 200, fc = 6;
  auto signal = [](double t) { return std::sin(2 * kPi * t) + 0.3 * std::sin(2 * kPi * 3 * t + 1); };
  std::vector<double> t_full, x_full, t, x;
  for (int k = 0; k < 400; ++k) {
    const double tk = k / fs;
    t_full.push_back(tk), x_full.push_back(signal(tk));
    if ((k >= 150 && k < 153) || (k >= 260 && k < 264)) continue;
    t.push_back(tk), x.push_back(signal(tk));
  }
  // uniform samples: lowpassFiltFilt's own numbers, to the bit
  CHECK(uniformlySampled(t_full));
  CHECK(lowpassFiltFiltAt(t_full, x_full, fc, 3, 200) == lowpassFiltFilt(x_full, fs, fc, 3, 200));
  size_t widest = 0;
  CHECK_FALSE(uniformlySampled(t, &widest));
  CHECK(t[widest] == Approx(259 / fs));  // the 4-frame gap
  CHECK(medianStep(t) == Approx(1 / fs).epsilon(1e-12));
  CHECK(filterRate(t) == Approx(fs).epsilon(1e-9));
  const std::vector<double> full = lowpassFiltFilt(x_full, fs, fc, 3, 200);
  const std::vector<double> gaps = lowpassFiltFiltAt(t, x, fc, 3, 200 * 393 / 399);
  // the samples filtered as if uniform (the rate from their count over the span, as before): the gaps'
  // jumps read as fast changes
  const std::vector<double> naive = lowpassFiltFilt(x, (static_cast<double>(t.size()) - 1) / (t.back() - t.front()), fc, 3, 200);
  double off = 0, off_naive = 0, off_signal = 0;
  for (size_t i = 0, k = 0; i < t.size(); ++i) {
    while (t_full[k] < t[i] - 1e-12) ++k;
    if (t[i] < 0.25 || t[i] > 1.75) continue;  // away from the ends' padding
    off = std::max(off, std::abs(gaps[i] - full[k]));
    off_naive = std::max(off_naive, std::abs(naive[i] - full[k]));
    off_signal = std::max(off_signal, std::abs(gaps[i] - signal(t[i])));
  }
  INFO("largest difference from the full recording's filter: " << off << " (filtered as uniform: " << off_naive << "), from the signal: " << off_signal);
  // a cubic spline across 20 ms of a signal of 1 and 3 Hz misses it by about h^4 |x''''| / 384 < 1e-6
  CHECK(off < 1e-4);
  CHECK(off_naive > 0.03);  // as if uniform: the samples after a gap shifted by up to 7 steps, 35 ms
  // the signal itself: the 3 Hz part attenuated by |H(3 Hz)|^2 = 1 / (1 + (3/6)^6) = 0.985 (forward and
  // backward), 0.3 * 0.015 = 0.0046
  CHECK(off_signal < 6e-3);
}

TEST_CASE("default gait: samples follow the published Fourier table, left = right half a cycle later", "[gait]") {
  const Gait g = defaultGait(100);
  REQUIRE(g.angles.rows() == 100);
  const double d = kPi / 180;
  // the table's a0 is the mean over the cycle
  CHECK(g.angles.col(2).mean() == Approx(-22.6660 * d).epsilon(1e-9));
  // pitch is the pelvis tilt about its mean: zero mean
  CHECK(g.angles.col(0).mean() == Approx(0).margin(1e-12));
  // hip angle = hip flexion + mean pelvis tilt (docs/inverse_dynamics.md): mean -0.2886 + 7.7815 deg
  CHECK(g.angles.col(1).mean() == Approx((-0.2886 + 7.7815) * d).epsilon(1e-9));
  for (int k = 0; k < 50; ++k)
    for (int c : {1, 2, 3}) CHECK(g.angles(k + 50, c + 3) == Approx(g.angles(k, c)).margin(1e-12));
  // the pitch: the table's tilt made half-cycle periodic (the mean of itself and its half-cycle
  // shift, its even harmonics), about its mean
  double tilt0 = 0;  // at heel strike: a0 + a2 + a4 + a6 of the table, less its mean a0
  for (double a : {0.6480, -0.0175, -0.0236}) tilt0 += a;
  CHECK(g.angles(0, 0) == Approx(tilt0 * d).epsilon(1e-12));
  for (int k = 0; k < 50; ++k) CHECK(g.angles(k + 50, 0) == Approx(g.angles(k, 0)).margin(1e-12));
  // right knee at heel strike: a0 + sum a_k
  double knee0 = -22.6660;
  for (double a : {-1.1741, 21.3337, 2.5064, 1.7486, 0.6158, -0.2966}) knee0 += a;
  CHECK(g.angles(0, 2) == Approx(knee0 * d).epsilon(1e-12));
}

TEST_CASE("Fourier series: the harmonic recurrence matches direct sines and cosines, and the fit recovers the coefficients", "[signal][fourier]") {
  const Fourier6& k = DefaultGaitSeries::knee();
  double worst0 = 0, worst1 = 0, worst2 = 0;
  for (int i = 0; i <= 997; ++i) {
    const double phi = -1.3 + 3.7 * i / 997.0;  // outside [0, 1) too
    double y = k.a0, yd = 0, ydd = 0;
    for (int h = 1; h <= 6; ++h) {
      const double w = 2 * std::numbers::pi * h, c = std::cos(w * phi), s = std::sin(w * phi);
      const double ah = k.a[static_cast<size_t>(h - 1)], bh = k.b[static_cast<size_t>(h - 1)];
      y += ah * c + bh * s, yd += w * (bh * c - ah * s), ydd -= w * w * (ah * c + bh * s);
    }
    double e0, e1, e2;
    k.eval3(phi, e0, e1, e2);
    worst0 = std::max(worst0, std::abs(e0 - y)), worst1 = std::max(worst1, std::abs(e1 - yd)), worst2 = std::max(worst2, std::abs(e2 - ydd));
    CHECK(k.value(phi) == e0);
    CHECK(k.d1(phi) == e1);
    CHECK(k.d2(phi) == e2);
  }
  // degrees, degrees per cycle and per cycle^2: the series reach about 60, 600 and 6000
  CHECK(worst0 < 1e-11);
  CHECK(worst1 < 1e-9);
  CHECK(worst2 < 1e-7);
  std::vector<double> samples(40);
  for (size_t i = 0; i < samples.size(); ++i) samples[i] = k.value(static_cast<double>(i) / 40.0);
  const Fourier6 f = Fourier6::fit(samples);
  CHECK(f.a0 == Approx(k.a0).margin(1e-12));
  for (size_t h = 0; h < 6; ++h) {
    CHECK(f.a[h] == Approx(k.a[h]).margin(1e-11));
    CHECK(f.b[h] == Approx(k.b[h]).margin(1e-11));
  }
}

TEST_CASE("gait events of a recording whose segments do not fit its angles: from the feet's positions relative to the hip", "[gait][events]") {
  // The default gait (subject01's angles on Table 2's legs) as a plain recording of two cycles, no events,
  // no path: the feet's heights, centimetres off on these segments, give no walking, so the events come
  // from the feet's positions relative to the hip (Zeni et al. 2008). The oracle: the force plates' events
  // of the cycle the gait was made from (20 N; DefaultGaitSeries: left toe-off 14 %, left strike 50 %,
  // right toe-off 64 % of T = 1.235 s; right strikes at 0 and 100 %).
  const Gait one = defaultGait(500);
  Gait g;
  g.name = "two cycles";
  const double T = one.period;
  const auto n = static_cast<Eigen::Index>(one.t.size());
  g.angles.resize(2 * n, kNumAngles);
  for (Eigen::Index k = 0; k < 2 * n; ++k) {
    g.t.push_back(T * static_cast<double>(k) / static_cast<double>(n));
    g.angles.row(k) = one.angles.row(k % n);
  }
  GaitOptions opt;
  opt.fit.mode = MotionFitOptions::Mode::Off;  // the events come before the fit
  const GaitKinematics kin = gaitKinematics(test::shipped(), g, opt);
  CHECK(kin.events_detected_by == GaitKinematics::Detection::FootPositions);
  const std::array<std::pair<double, int>, 4> truth{{{0.0, 0}, {0.64, 1}, {0.50, 2}, {0.14, 3}}};  // strike r, off r, strike l, off l
  double worst = 0;
  int compared = 0;
  for (int side = 0; side < 2; ++side)
    for (size_t k = 1; k < kin.t.size(); ++k) {
      const bool now = kin.support[k].contact[static_cast<size_t>(side)], before = kin.support[k - 1].contact[static_cast<size_t>(side)];
      if (now == before) continue;
      const int kind = 2 * side + (now ? 0 : 1);
      for (const auto& [fraction, which] : truth)
        if (which == kind) {
          double d = 1e9;
          for (int c = 0; c <= 2; ++c) d = std::min(d, std::abs(kin.t[k] - (c + fraction) * T));
          worst = std::max(worst, d), ++compared;
        }
    }
  INFO("largest difference from the plates' events: " << worst * 1000 << " ms over " << compared << " events");
  CHECK(compared >= 6);
  CHECK(worst <= 0.035);  // two 60 Hz samples, as for the subject's own model by the heights (test_opensim.cpp)
}
