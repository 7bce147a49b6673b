#include "net/pose_loss.h"

#include <stdexcept>
#include <string>

namespace sppnet::net {
namespace {
struct LossPush {
  uint32_t batch, s_off, ds_off;
  float total;
  uint32_t constants;
};

void require(const rt::Buffer* b, uint64_t floats, const char* what) {
  if (!b) throw std::invalid_argument(std::string("pose_loss: no ") + what + " buffer");
  if (floats * 4 > b->bytes())
    throw std::invalid_argument(std::string("pose_loss: ") + what + " buffer '" + b->name() + "' needs " +
                                std::to_string(floats) + " floats");
}
}  // namespace

void PoseLossKernel::record(rt::Recording& rec, uint32_t batch, const PoseLossBuffers& b, LossNorm norm,
                            const LossShare& share) {
  if (batch == 0) throw std::invalid_argument("pose_loss: empty batch");
  if (share.global_batch && share.global_batch < batch)
    throw std::invalid_argument("pose_loss: a global batch of " + std::to_string(share.global_batch) +
                                " views is smaller than this share of " + std::to_string(batch));
  for (auto [buf, what] : {std::pair{b.t, "t"}, {b.q, "q"}, {b.t_gt, "t_gt"}, {b.q_gt, "q_gt"}, {b.dt, "dt"},
                           {b.dq, "dq"}})
    require(buf, uint64_t(batch) * 4, what);
  require(b.s, b.s_off + 2, "s");
  require(b.ds, b.ds_off + 2, "ds");
  require(b.loss, 3, "loss");
  auto& k = kernels_[norm == LossNorm::L1];
  if (!k) k = std::make_unique<rt::Kernel>(ctx_, rt::KernelDesc{"pose_loss", 9, 0, sizeof(LossPush),
                                                                 {{0, uint32_t(norm == LossNorm::L1)}}});
  rec.dispatch(*k, {b.t, b.q, b.t_gt, b.q_gt, b.s, b.dt, b.dq, b.ds, b.loss}, LossPush{batch, b.s_off, b.ds_off, float(share.global_batch ? share.global_batch : batch),
                        uint32_t(share.adds_constants)},
               {1, 1, 1}, "pose_loss");
}

}  // namespace sppnet::net
