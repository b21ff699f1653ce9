// The batch recursion's pass of four lanes (include/hexo/rnea_batch.hpp), compiled as the two-lane one
// (src/rnea_batch.cpp, src/rnea_batch_clones.hpp), in a file of its own for its flags (CMakeLists.txt):
// GCC copies a 32-byte pack 16 bytes at a time by default (the pack's alignment, and the generic
// tuning's 128-bit limit on piecewise moves), and the v3 clone then reads the pack back as one 32-byte
// operand, which the core cannot forward from two 16-byte stores: the load waits for the stores to
// retire (16 % of the pass on one load, by `perf annotate`). `-mmove-max=256 -mstore-max=256` let the
// copies be 32-byte moves: BM_RneaHumanExoBatch<4> 182 -> 144 ns a sample (docs/performance.md). The
// two-lane pass is slower with them (290 -> 316 ns), so it keeps the defaults.
#include <hexo/rnea_batch.hpp>

#include "rnea_batch_clones.hpp"

namespace hexo::detail {

HEXO_BATCH_CLONES const VecX<Pack<4>>& rneaPass(const Model& model, Workspace<Pack<4>>& ws, const VecX<Pack<4>>& q,
                                                const VecX<Pack<4>>& qd, const VecX<Pack<4>>& qdd) {
  return rnea<Pack<4>>(model, ws, q, qd, qdd);
}

}  // namespace hexo::detail
