// A pack of W doubles that behaves as one scalar: the recursion's templates (rnea.hpp) instantiated
// on it run W independent samples in one pass (rneaBatch). Every operation is lane by lane, in
// loops of fixed length that the compiler turns into SIMD instructions (SSE2 at the project's
// flags: two lanes per instruction; AVX2 in the batch's clone, src/rnea_batch.cpp); sin and cos call
// the scalar functions lane by lane, sinCos (the recursion's) runs sincos.hpp's kernel on all lanes
// at once. Each lane
// computes exactly what the double recursion computes, in the same order (IEEE, no reassociation):
// results equal the single call's to the last bit wherever the compiler contracts no differently.
#pragma once

#include <hexo/sincos.hpp>

#include <Eigen/Core>

#include <array>
#include <cmath>

namespace hexo {

template <int W> struct Pack {
  static_assert(W == 1 || W == 2 || W == 4 || W == 8, "a pack of 1, 2, 4 or 8 lanes");
  // a std::array of lanes, each operator a loop over them that GCC's vectorizers make SIMD (GCC's
  // vector extension instead, tried: the fit's packs, src/motion_fit.cpp, at the baseline's SSE2
  // ran 30 % slower, the 256-bit vectors split by the compiler through memory)
  alignas(16) std::array<double, W> v{};

  Pack() = default;
  Pack(double x) { v.fill(x); }  // NOLINT(google-explicit-constructor): a constant, as S(1.0) in the templates
  double& operator[](int i) { return v[static_cast<size_t>(i)]; }
  double operator[](int i) const { return v[static_cast<size_t>(i)]; }

#define HEXO_PACK_ASSIGN(op)                                                    \
  Pack& operator op(const Pack & o) {                                           \
    for (int i = 0; i < W; ++i) v[static_cast<size_t>(i)] op o.v[static_cast<size_t>(i)]; \
    return *this;                                                               \
  }
  HEXO_PACK_ASSIGN(+=)
  HEXO_PACK_ASSIGN(-=)
  HEXO_PACK_ASSIGN(*=)
  HEXO_PACK_ASSIGN(/=)
#undef HEXO_PACK_ASSIGN
};

#define HEXO_PACK_BINARY(op)                                                          \
  template <int W> inline Pack<W> operator op(const Pack<W>& a, const Pack<W>& b) {   \
    Pack<W> r;                                                                        \
    for (int i = 0; i < W; ++i) r.v[static_cast<size_t>(i)] = a.v[static_cast<size_t>(i)] op b.v[static_cast<size_t>(i)]; \
    return r;                                                                         \
  }                                                                                   \
  template <int W> inline Pack<W> operator op(const Pack<W>& a, double b) { return a op Pack<W>(b); } \
  template <int W> inline Pack<W> operator op(double a, const Pack<W>& b) { return Pack<W>(a) op b; }
HEXO_PACK_BINARY(+)
HEXO_PACK_BINARY(-)
HEXO_PACK_BINARY(*)
HEXO_PACK_BINARY(/)
#undef HEXO_PACK_BINARY

template <int W> inline Pack<W> operator-(const Pack<W>& a) {
  Pack<W> r;
  for (int i = 0; i < W; ++i) r.v[static_cast<size_t>(i)] = -a.v[static_cast<size_t>(i)];
  return r;
}
template <int W> inline Pack<W> sin(const Pack<W>& a) {
  Pack<W> r;
  for (int i = 0; i < W; ++i) r.v[static_cast<size_t>(i)] = std::sin(a.v[static_cast<size_t>(i)]);
  return r;
}
template <int W> inline Pack<W> cos(const Pack<W>& a) {
  Pack<W> r;
  for (int i = 0; i < W; ++i) r.v[static_cast<size_t>(i)] = std::cos(a.v[static_cast<size_t>(i)]);
  return r;
}

/// Both at once: sincos.hpp's branch-free kernel on the packs (each of its steps one operation over
/// the lanes, so it vectorizes); a lane beyond the kernel's range goes to libm.
template <int W> inline void sinCos(const Pack<W>& x, Pack<W>& s, Pack<W>& c) {
  detail::sinCosKernel(x, s, c);
  bool far = false;
  for (int i = 0; i < W; ++i) far |= !(std::abs(x[i]) <= detail::kSinCosMax);
  if (far)
    for (int i = 0; i < W; ++i)
      if (!(std::abs(x[i]) <= detail::kSinCosMax)) s[i] = std::sin(x[i]), c[i] = std::cos(x[i]);
}

}  // namespace hexo

namespace Eigen {
template <int W> struct NumTraits<hexo::Pack<W>> : GenericNumTraits<double> {
  using Real = hexo::Pack<W>;
  using NonInteger = hexo::Pack<W>;
  using Nested = hexo::Pack<W>;
  using Literal = double;
  enum { IsComplex = 0, IsInteger = 0, IsSigned = 1, RequireInitialization = 1, ReadCost = W, AddCost = W, MulCost = W };
};
}  // namespace Eigen
