// Newton-Euler over W samples at once: the recursion of rnea.hpp instantiated on Pack<W>
// (pack.hpp), one sample per lane. The same model, the same code path, W states.
#pragma once

#include <hexo/pack.hpp>
#include <hexo/rnea.hpp>

#include <algorithm>
#include <cstring>

namespace hexo {

namespace detail {
/// rnea<Pack<W>>() for W = 2 and 4, compiled twice (src/rnea_batch.cpp): for the x86-64 baseline
/// (SSE2: two lanes an instruction) and for x86-64-v3 (AVX2 and FMA: four), the one this CPU runs
/// chosen when the program loads (GCC's function multiversioning, `target_clones`; one baseline
/// build with other compilers). The v3 clone fuses products and sums: its lanes equal the single
/// call's to round-off, the baseline's to the bit.
const VecX<Pack<2>>& rneaPass(const Model& model, Workspace<Pack<2>>& ws, const VecX<Pack<2>>& q, const VecX<Pack<2>>& qd,
                              const VecX<Pack<2>>& qdd);
const VecX<Pack<4>>& rneaPass(const Model& model, Workspace<Pack<4>>& ws, const VecX<Pack<4>>& q, const VecX<Pack<4>>& qd,
                              const VecX<Pack<4>>& qdd);
/// Any other W: the header's instance, at the baseline.
template <int W>
const VecX<Pack<W>>& rneaPass(const Model& model, Workspace<Pack<W>>& ws, const VecX<Pack<W>>& q, const VecX<Pack<W>>& qd,
                              const VecX<Pack<W>>& qdd) {
  return rnea<Pack<W>>(model, ws, q, qd, qdd);
}
}  // namespace detail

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
    const VecX<Pack<W>>& t = detail::rneaPass(*model_, ws_, q_, qd_, qdd_);
    for (int i = 0; i < nv; ++i)
      for (int k = 0; k < W; ++k) tau(i, k) = t[i][k];
  }
  /// Rows [first, first + count) of state tables laid out as GaitKinematics keeps them (n x nv, a
  /// sample a row, column-major: one coordinate's samples side by side, so that its W lanes are one
  /// copy); count <= W, the lanes beyond count repeat the last of them. Their torques go to the same
  /// rows of tau (n x nv).
  void computeRows(const Eigen::Ref<const Eigen::MatrixXd>& q, const Eigen::Ref<const Eigen::MatrixXd>& qd,
                   const Eigen::Ref<const Eigen::MatrixXd>& qdd, Eigen::Index first, int count, Eigen::Ref<Eigen::MatrixXd> tau) {
    const int nv = model_->nv();
    HEXO_ASSERT(q.cols() == nv && qd.cols() == nv && qdd.cols() == nv && tau.cols() == nv && q.rows() == qd.rows() &&
                    q.rows() == qdd.rows() && q.rows() == tau.rows() && count >= 1 && count <= W && first >= 0 && first + count <= q.rows(),
                "batch table size");
    auto lanes = [&](const Eigen::Ref<const Eigen::MatrixXd>& x, int i, Pack<W>& p) {
      const double* from = x.data() + i * x.outerStride() + first;
      if (count == W) {
        std::memcpy(p.v.data(), from, sizeof(double) * W);
      } else {
        for (int k = 0; k < W; ++k) p[k] = from[std::min(k, count - 1)];
      }
    };
    for (int i = 0; i < nv; ++i) lanes(q, i, q_[i]), lanes(qd, i, qd_[i]), lanes(qdd, i, qdd_[i]);
    const VecX<Pack<W>>& t = detail::rneaPass(*model_, ws_, q_, qd_, qdd_);
    for (int i = 0; i < nv; ++i) {
      double* to = tau.data() + i * tau.outerStride() + first;
      if (count == W) {
        std::memcpy(to, t[i].v.data(), sizeof(double) * W);
      } else {
        for (int k = 0; k < count; ++k) to[k] = t[i][k];
      }
    }
  }
  /// Every row of the tables (as computeRows), W at a time: tau_k = rnea(q_k, qd_k, qdd_k) for each
  /// sample k of a cycle.
  void computeTable(const Eigen::Ref<const Eigen::MatrixXd>& q, const Eigen::Ref<const Eigen::MatrixXd>& qd,
                    const Eigen::Ref<const Eigen::MatrixXd>& qdd, Eigen::Ref<Eigen::MatrixXd> tau) {
    for (Eigen::Index first = 0; first < q.rows(); first += W)
      computeRows(q, qd, qdd, first, static_cast<int>(std::min<Eigen::Index>(W, q.rows() - first)), tau);
  }
  /// The workspace of the last call (its lanes are the samples).
  const Workspace<Pack<W>>& workspace() const { return ws_; }

 private:
  const Model* model_;
  Workspace<Pack<W>> ws_;
  VecX<Pack<W>> q_, qd_, qdd_;
};

}  // namespace hexo
