// The batch recursion's passes (include/hexo/rnea_batch.hpp), one function per pack width, each
// compiled for the x86-64 baseline and for x86-64-v3 (AVX2 and FMA), with GCC's `target_clones`:
// the loader picks the clone the CPU can run, so the shipped build stays portable without -march.
// `flatten` inlines the whole recursion into each clone, so the v3 clone's packs are 256-bit
// operations (the out-of-line instances of the templates stay at the baseline). The v3 clone fuses
// products and sums (FMA): its lanes differ from the single call by round-off (test_rnea.cpp,
// 1e-12); the baseline clone computes the single call's bits. Clang (the fuzzing build) does not
// take `flatten` beside `target_clones`: there, and off x86-64, one baseline build.
#include <hexo/rnea_batch.hpp>

#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__) && defined(__ELF__)
#define HEXO_BATCH_CLONES __attribute__((target_clones("arch=x86-64-v3", "default"), flatten))
#else
#define HEXO_BATCH_CLONES __attribute__((flatten))
#endif

namespace hexo::detail {

HEXO_BATCH_CLONES const VecX<Pack<2>>& rneaPass(const Model& model, Workspace<Pack<2>>& ws, const VecX<Pack<2>>& q,
                                                const VecX<Pack<2>>& qd, const VecX<Pack<2>>& qdd) {
  return rnea<Pack<2>>(model, ws, q, qd, qdd);
}
HEXO_BATCH_CLONES const VecX<Pack<4>>& rneaPass(const Model& model, Workspace<Pack<4>>& ws, const VecX<Pack<4>>& q,
                                                const VecX<Pack<4>>& qd, const VecX<Pack<4>>& qdd) {
  return rnea<Pack<4>>(model, ws, q, qd, qdd);
}

}  // namespace hexo::detail
