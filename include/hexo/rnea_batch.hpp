// Newton-Euler over W samples at once: the recursion of rnea.hpp instantiated on Pack<W>
// (pack.hpp), one sample per lane. The same model, the same code path, W states.
#pragma once

#include <hexo/pack.hpp>
#include <hexo/rnea.hpp>

namespace hexo {

/// tau_k = rnea(q_k, qd_k, qdd_k) for the W samples k of a block. Allocates nothing after
/// construction (the workspace and the packed states are its own).
template <int W> class RneaBatch {
 public:
  explicit RneaBatch(const Model& model) : model_(&model), ws_(model), q_(model.nv()), qd_(model.nv()), qdd_(model.nv()) {}

  /// q, qd, qdd: (nv x W), column k the state of sample k; tau: (nv x W), column k its torques.
  void compute(const Eigen::Ref<const Eigen::MatrixXd>& q, const Eigen::Ref<const Eigen::MatrixXd>& qd,
               const Eigen::Ref<const Eigen::MatrixXd>& qdd, Eigen::Ref<Eigen::MatrixXd> tau) {
    const int nv = model_->nv();
    HEXO_ASSERT(q.rows() == nv && qd.rows() == nv && qdd.rows() == nv && tau.rows() == nv && q.cols() == W && qd.cols() == W &&
                    qdd.cols() == W && tau.cols() == W,
                "batch state size");
    for (int i = 0; i < nv; ++i)
      for (int k = 0; k < W; ++k) q_[i][k] = q(i, k), qd_[i][k] = qd(i, k), qdd_[i][k] = qdd(i, k);
    const VecX<Pack<W>>& t = rnea<Pack<W>>(*model_, ws_, q_, qd_, qdd_);
    for (int i = 0; i < nv; ++i)
      for (int k = 0; k < W; ++k) tau(i, k) = t[i][k];
  }
  /// The workspace of the last call (its lanes are the samples).
  const Workspace<Pack<W>>& workspace() const { return ws_; }

 private:
  const Model* model_;
  Workspace<Pack<W>> ws_;
  VecX<Pack<W>> q_, qd_, qdd_;
};

}  // namespace hexo
