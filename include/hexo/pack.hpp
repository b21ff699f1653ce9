// A pack of W doubles that behaves as one scalar: the recursion's templates (rnea.hpp) instantiated
// on it run W independent samples in one pass (rneaBatch). Every operation is lane by lane, one
// operation of the compiler's vector extension that becomes SIMD instructions (SSE2 at the project's
// flags: two lanes per instruction; four in the batch's AVX2 clone, src/rnea_batch.cpp); sin and cos call
// the scalar functions lane by lane, sinCos (the recursion's) runs sincos.hpp's kernel on all lanes
// at once. Each lane
// computes exactly what the double recursion computes, in the same order (IEEE, no reassociation):
// results equal the single call's to the last bit wherever the compiler contracts no differently.
#pragma once

#include <hexo/sincos.hpp>

#include <Eigen/Core>

#include <cmath>

namespace hexo {

namespace detail {
/// W doubles as one vector of GCC's and Clang's vector extension (a size that depends on a template
/// parameter is not taken by the attribute, hence one specialization per width). Aligned to 16
/// bytes, not to their size: Eigen's allocator (VecX<Pack<W>>) and operator new promise 16, and an
/// AVX2 load of a 32-byte vector assumed aligned to 32 faulted on them.
template <int W> struct PackVector;
template <> struct PackVector<1> { typedef double type __attribute__((vector_size(8))); };
template <> struct PackVector<2> { typedef double type __attribute__((vector_size(16))); };
template <> struct PackVector<4> { typedef double type __attribute__((vector_size(32), aligned(16))); };
}  // namespace detail

template <int W> struct Pack {
  static_assert(W == 1 || W == 2 || W == 4, "a pack of 1, 2 or 4 lanes");  // 8 spilled: 16 AVX2 registers hold 8 such packs
  // GCC's and Clang's vector extension: every operator below is one operation on the whole vector
  // (two SSE2 instructions for four lanes at the baseline, one AVX2 instruction in the AVX2 clone,
  // src/rnea_batch.cpp), whatever the compiler's loop and SLP vectorizers make of the code around it
  // (a std::array of lanes was split into scalars in parts of the recursion).
  using Vector = typename detail::PackVector<W>::type;
  Vector v{};

  Pack() = default;
  Pack(double x) : v(Vector{} + x) {}  // NOLINT(google-explicit-constructor): a constant, as S(1.0) in the templates
  // lane i (the vector types alias their element type)
  double& operator[](int i) { return reinterpret_cast<double*>(&v)[i]; }
  double operator[](int i) const { return v[i]; }

#define HEXO_PACK_ASSIGN(op)                \
  Pack& operator op(const Pack & o) {       \
    v op o.v;                               \
    return *this;                           \
  }
  HEXO_PACK_ASSIGN(+=)
  HEXO_PACK_ASSIGN(-=)
  HEXO_PACK_ASSIGN(*=)
  HEXO_PACK_ASSIGN(/=)
#undef HEXO_PACK_ASSIGN
};

namespace detail {
template <int W> inline Pack<W> packOf(const typename Pack<W>::Vector& v) {
  Pack<W> r;
  r.v = v;
  return r;
}
}  // namespace detail

#define HEXO_PACK_BINARY(op)                                                                                          \
  template <int W> inline Pack<W> operator op(const Pack<W>& a, const Pack<W>& b) { return detail::packOf<W>(a.v op b.v); } \
  template <int W> inline Pack<W> operator op(const Pack<W>& a, double b) { return detail::packOf<W>(a.v op b); }          \
  template <int W> inline Pack<W> operator op(double a, const Pack<W>& b) { return detail::packOf<W>(a op b.v); }
HEXO_PACK_BINARY(+)
HEXO_PACK_BINARY(-)
HEXO_PACK_BINARY(*)
HEXO_PACK_BINARY(/)
#undef HEXO_PACK_BINARY

template <int W> inline Pack<W> operator-(const Pack<W>& a) { return detail::packOf<W>(-a.v); }
template <int W> inline Pack<W> sin(const Pack<W>& a) {
  Pack<W> r;
  for (int i = 0; i < W; ++i) r[i] = std::sin(a[i]);
  return r;
}
template <int W> inline Pack<W> cos(const Pack<W>& a) {
  Pack<W> r;
  for (int i = 0; i < W; ++i) r[i] = std::cos(a[i]);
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
