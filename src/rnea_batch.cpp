// The batch recursion's pass of two lanes (include/hexo/rnea_batch.hpp; four lanes: src/rnea_batch4.cpp),
// compiled for the x86-64 baseline and for x86-64-v3 (src/rnea_batch_clones.hpp). The v3 clone fuses
// products and sums (FMA): its lanes differ from the single call by round-off (test_rnea.cpp, 1e-12);
// the baseline clone computes the single call's bits.
#include <hexo/rnea_batch.hpp>

#include "rnea_batch_clones.hpp"

namespace hexo::detail {

HEXO_BATCH_CLONES const VecX<Pack<2>>& rneaPass(const Model& model, Workspace<Pack<2>>& ws, const VecX<Pack<2>>& q,
                                                const VecX<Pack<2>>& qd, const VecX<Pack<2>>& qdd) {
  return rnea<Pack<2>>(model, ws, q, qd, qdd);
}

}  // namespace hexo::detail
