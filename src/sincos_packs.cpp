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

namespace {
// two lanes built in a register and stored at once (an array of two doubles was stored lane by lane)
#if defined(__GNUC__)
typedef double Pair __attribute__((vector_size(16)));
#else
struct Pair {
  double a, b;
};
#endif
}  // namespace

void sinCosPacks(const double* x, int n, double* s, double* c) {
  constexpr int L = kSinCosLanes;
  Pack<L> xp, sp, cp;
  for (int i0 = 0; i0 < n; i0 += L) {
    if (i0 + L <= n) {
      std::memcpy(xp.v.data(), x + i0, sizeof xp.v);
    } else {
      // the last, part-filled pack, two lanes a 16-byte store: the kernel reads it 16 bytes at a
      // time, and a load that spans two 8-byte stores waits for them to retire
      const int rem = n - i0;
      for (int l = 0; l < L; l += 2) {
        const Pair pair = {l < rem ? x[i0 + l] : 0.0, l + 1 < rem ? x[i0 + l + 1] : 0.0};
        std::memcpy(xp.v.data() + l, &pair, sizeof pair);
      }
    }
    sinCos(xp, sp, cp);
    std::memcpy(s + i0, sp.v.data(), sizeof sp.v);
    std::memcpy(c + i0, cp.v.data(), sizeof cp.v);
  }
}

}  // namespace hexo::detail
