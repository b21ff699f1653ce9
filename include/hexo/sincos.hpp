// sin and cos of one angle together, inline and without branches, for the recursion's joint transforms
// (rnea.hpp) on double and, lane by lane, on Pack<W> (pack.hpp), where the loop over the lanes
// vectorizes (libm's sincos is a call per lane that no compiler vectorizes, and on one double it was
// 30 % of a Newton-Euler call).
//
// The method is fdlibm's (Sun Microsystems 1993, k_sin.c / k_cos.c / e_rem_pio2.c, which glibc's and
// musl's sin and cos still follow for |x| < 2^20 pi/2):
//   n = round(x / (pi/2)),   r = x - n pi/2   (Cody-Waite: pi/2 = P1 + P2 + P3, each n Pi exact),
//   sin r = r + r^3 (S1 + r^2 S2 + ... + r^12 S6),   cos r = 1 - r^2/2 + r^4 (C1 + ... + r^10 C6)
//   on |r| <= pi/4, and by the quadrant n mod 4:
//     sin x = [sin r, cos r, -sin r, -cos r][n mod 4],   cos x = [cos r, -sin r, -cos r, sin r][n mod 4].
// Error within about 1 ulp of the exact value (fdlibm's bound for these kernels, < 1 ulp), against
// libm's at most 1 ulp: the two differ by at most a couple of ulp (test_rnea.cpp checks 1e6 angles).
// Beyond |x| > 1e5 (never a joint angle) the reduction would lose digits: those angles go to libm.
#pragma once

#include <cmath>

namespace hexo {
namespace detail {

/// The branch-free kernel for |x| <= kSinCosMax, on double or on a pack of doubles (pack.hpp): only
/// additions and products, the same for every x, so that on a pack every step is one SIMD
/// operation over the lanes (SSE2 has no rounding instruction and no 64-bit compare: the rounding
/// is by adding and taking away 1.5 * 2^52, the quadrant's choice by products with exact 0 and +-1).
inline constexpr double kSinCosMax = 1e5;
template <class S> inline void sinCosKernel(const S& x, S& s_out, S& c_out) {
  constexpr double kTwoOverPi = 6.36619772367581382433e-01;
  constexpr double kRound = 6755399441055744.0;  // 1.5 * 2^52: (y + kRound) - kRound rounds |y| < 2^51 to an integer
  // pi/2 in three parts of 33 bits each (fdlibm's pio2_1, pio2_2, pio2_3): n P1 and n P2 exact for |n| < 2^20
  constexpr double P1 = 1.57079632673412561417e+00, P2 = 6.07710050630396597660e-11, P3 = 2.02226624871116645580e-21;
  constexpr double S1 = -1.66666666666666324348e-01, S2 = 8.33333333332248946124e-03, S3 = -1.98412698298579493134e-04,
                   S4 = 2.75573137070700676789e-06, S5 = -2.50507602534068634195e-08, S6 = 1.58969099521155010221e-10;
  constexpr double C1 = 4.16666666666666019037e-02, C2 = -1.38888888888741095749e-03, C3 = 2.48015872894767294178e-05,
                   C4 = -2.75573143513906633035e-07, C5 = 2.08757232129817482790e-09, C6 = -1.13596475577881948265e-11;
  const S n = (x * kTwoOverPi + kRound) - kRound;  // n = round(x / (pi/2))
  const S r = ((x - n * P1) - n * P2) - n * P3;     // the first difference exact (Sterbenz)
  const S z = r * r;
  // k_sin.c: sin r = r + r z (S1 + z (S2 + ...))
  const S sp = r + r * z * (S1 + z * (S2 + z * (S3 + z * (S4 + z * (S5 + z * S6)))));
  // k_cos.c: cos r = w + (((1 - w) - z/2) + z^2 (C1 + z (C2 + ...))), w = 1 - z/2 (the tail keeps the rounding of 1 - z/2)
  const S hz = 0.5 * z, w = 1.0 - hz;
  const S cp = w + (((1.0 - w) - hz) + z * z * (C1 + z * (C2 + z * (C3 + z * (C4 + z * (C5 + z * C6))))));
  // the quadrant m = n - 4 round(n/4) in {-2, -1, 0, 1, 2}, and d = m - 2 round(m/2) (ties to even:
  // d = m for odd m, else 0); (1 - d^2)(1 - m^2/2) is the sign of an even quadrant (+1 for m = 0,
  // -1 for m = +-2) and 0 for an odd one:
  //   sin x = (1 - d^2)(1 - m^2/2) sin r + d cos r,   cos x = (1 - d^2)(1 - m^2/2) cos r - d sin r
  // (every factor exact, one of the two terms an exact zero)
  const S m = n - 4.0 * (((0.25 * n) + kRound) - kRound);
  const S d = m - 2.0 * (((0.5 * m) + kRound) - kRound);
  const S even = (1.0 - d * d) * (1.0 - 0.5 * (m * m));
  s_out = even * sp + d * cp;
  c_out = even * cp - d * sp;
}

}  // namespace detail

/// s = sin x, c = cos x (to about 1 ulp; libm beyond |x| > 1e5 and for non-finite x).
inline void sinCos(double x, double& s, double& c) {
  if (std::abs(x) <= detail::kSinCosMax) {
    detail::sinCosKernel(x, s, c);
  } else {
    s = std::sin(x), c = std::cos(x);
  }
}
/// Any other scalar (long double, automatic differentiation): its own sin and cos.
template <class S> inline void sinCos(const S& x, S& s, S& c) {
  using std::cos;
  using std::sin;
  s = sin(x);
  c = cos(x);
}

}  // namespace hexo
