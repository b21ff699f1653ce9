// The recursion's sines and cosines (include/hexo/rnea.hpp, detail::sinCosAll): sincos.hpp's kernel
// on packs of kSinCosLanes angles. Eight lanes, not four: the wearer's seven angles in one pack took
// the single Newton-Euler call from 195 to 180 ns (docs/performance.md, "Eight angles a pack").
// Most likely because a pack's kernel is a chain of dependent products and sums some 90 cycles
// long, and the 217 instructions of a four-lane pack nearly fill the processor's reorder window, so
// that the second pack could hardly start before the first retired; one pack of eight interleaves
// four independent SSE2 chains. Each lane gets the bits of sinCos on its double.
#include <hexo/pack.hpp>
#include <hexo/rnea.hpp>
#include <hexo/sincos.hpp>

#include <cstring>

namespace hexo::detail {

void sinCosPacks(const double* x, int n, double* s, double* c) {
  constexpr int L = kSinCosLanes;
  Pack<L> xp, sp, cp;
  for (int i0 = 0; i0 < n; i0 += L) {
    if (i0 + L <= n) {
      std::memcpy(xp.v.data(), x + i0, sizeof xp.v);
    } else {
      xp = Pack<L>(0.0);
      for (int l = 0; i0 + l < n; ++l) xp[l] = x[i0 + l];
    }
    sinCos(xp, sp, cp);
    std::memcpy(s + i0, sp.v.data(), sizeof sp.v);
    std::memcpy(c + i0, cp.v.data(), sizeof cp.v);
  }
}

}  // namespace hexo::detail
