// The double instances of the recursion's passes (include/hexo/rnea.hpp, declared there `extern
// template`), compiled with the straight-line vectorizer off (CMakeLists.txt: -fno-tree-slp-vectorize
// for GCC, -fno-slp-vectorize for Clang). Measured on BM_RneaHuman (docs/performance.md): GCC paired
// the passes' scalars into 2-lane SSE operations whose 16-byte stores and 8-byte reloads (and the
// reverse) of the same body's vectors could not be forwarded, 14 % of a call.
#include <hexo/rnea.hpp>

namespace hexo {

template void forwardKinematics<double>(const Model&, Workspace<double>&, const Eigen::Ref<const VecX<double>>&,
                                        const Eigen::Ref<const VecX<double>>&, const Eigen::Ref<const VecX<double>>&);
template void bodyPoses<double>(const Model&, Workspace<double>&, const Eigen::Ref<const VecX<double>>&);
template void forwardMotion<double>(const Model&, Workspace<double>&, const Eigen::Ref<const VecX<double>>&,
                                    const Eigen::Ref<const VecX<double>>&);
template const VecX<double>& backwardPass<double>(const Model&, Workspace<double>&);
template const VecX<double>& rnea<double>(const Model&, Workspace<double>&, const Eigen::Ref<const VecX<double>>&,
                                          const Eigen::Ref<const VecX<double>>&, const Eigen::Ref<const VecX<double>>&);

}  // namespace hexo
