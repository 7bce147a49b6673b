#include "net/predictor.h"

#include <algorithm>
#include <stdexcept>
#include <string>

#include "net/grid_encoder.h"

namespace sppnet::net {

uint64_t prediction_seed(uint64_t seed, const std::string& view_name) {
  SplitMix64 g{seed ^ synth::name_hash(view_name)};  // the name's hash, mixed with the seed
  return g.next();
}

Predictor::Predictor(rt::Context& ctx, const ModelConfig& config, const NetworkState& state,
                     const PredictOptions& options)
    : opt_(options), config_(config) {
  config_.validate();
  if (opt_.batch == 0) throw std::invalid_argument("predict: batch must be at least 1 view");
  if (opt_.encodings == 0) throw std::invalid_argument("predict: expected at least 1 encoding per view, found 0");
  NetworkOptions no;
  no.config = config_;
  no.batch = opt_.batch;
  net_ = std::make_unique<Network>(ctx, no);
  NetworkState s = state;
  if (s.adam_m.empty()) s.adam_m.assign(s.params.size(), 0.f);  // inference never reads the optimizer state
  if (s.adam_v.empty()) s.adam_v.assign(s.params.size(), 0.f);
  net_->upload_state(s);
  const size_t cells = size_t(opt_.batch) * config_.grid * config_.grid;
  cells_.resize(cells * Network::kInputStride);
  chosen_.resize(cells);
  t_zero_.assign(size_t(opt_.batch) * 3, 0.f);
  q_zero_.assign(size_t(opt_.batch) * 4, 0.f);
}

Predictor::Predictor(rt::Context& ctx, const Checkpoint& model, const PredictOptions& options)
    : Predictor(ctx, model.config, model.state, options) {
  frame_ = model.frame;
  descriptors_ = model.descriptors;
  descriptors_.validate();
}

Predictor::~Predictor() = default;

int64_t Predictor::units_per_view() const {
  int64_t units = 0;
  for (const BranchShape& b : model_branches(config_)) units += (int64_t(1) << (2 * b.level)) * b.channels;
  return units;
}

std::vector<Prediction> Predictor::predict(std::span<const synth::View* const> views) {
  const uint32_t grid = uint32_t(config_.grid), cells = grid * grid, B = opt_.batch;
  std::vector<Prediction> out;
  out.reserve(views.size());
  std::vector<GridInput> inputs(B);
  std::vector<uint64_t> seeds(B, 0);
  static const std::vector<synth::Keypoint> kNone;
  for (size_t first = 0; first < views.size(); first += B) {
    const size_t n = std::min<size_t>(B, views.size() - first);
    for (size_t i = 0; i < B; ++i) {
      if (i < n) {
        const synth::View& v = *views[first + i];
        if (v.intrinsics.width <= 0 || v.intrinsics.height <= 0)
          throw std::invalid_argument("predict: view '" + v.name + "' has an image size of " +
                                      std::to_string(v.intrinsics.width) + "x" + std::to_string(v.intrinsics.height) +
                                      ", expected a positive width and height");
        inputs[i] = {&v.keypoints, v.intrinsics.width, v.intrinsics.height};
      } else {
        inputs[i] = {&kNone, 1, 1};  // padding: an empty view
      }
    }
    // Sums over the encodings, in the world frame (centres) and aligned with the first (quaternions).
    std::vector<Eigen::Vector3d> centre_sum(n, Eigen::Vector3d::Zero());
    std::vector<Eigen::Vector4d> quaternion_sum(n, Eigen::Vector4d::Zero());
    const size_t batch_begin = out.size();
    for (uint32_t k = 0; k < opt_.encodings; ++k) {
      for (size_t i = 0; i < n; ++i) seeds[i] = prediction_seed(opt_.seed + k, views[first + i]->name);
      const bool contributions = opt_.contributions && k == 0;
      encode_batch(inputs, grid, seeds, cells_.data(), chosen_.data());
      descriptors_.apply(cells_.data(), chosen_.data(), size_t(B) * cells);
      net_->upload_batch(cells_.data(), t_zero_.data(), q_zero_.data());
      net_->recording(contributions ? Network::Pass::InferWithContributions : Network::Pass::Infer).run();
      net_->download_poses(t_, q_);
      for (size_t i = 0; i < n; ++i) {
        Eigen::Vector4d q(q_[i * 4], q_[i * 4 + 1], q_[i * 4 + 2], q_[i * 4 + 3]);  // w x y z
        if (k > 0 && q.dot(quaternion_sum[i]) < 0) q = -q;
        quaternion_sum[i] += q;
        centre_sum[i] += frame_.to_world(Eigen::Vector3d(t_[i * 3], t_[i * 3 + 1], t_[i * 3 + 2]));
      }
      if (k > 0) continue;
      std::vector<int32_t> counts;
      if (contributions) counts = net_->download_contributions();
      for (size_t i = 0; i < n; ++i) {
        const synth::View& v = *views[first + i];
        Prediction p;
        const int32_t* chosen = &chosen_[i * cells];
        for (uint32_t c = 0; c < cells; ++c) p.filled_cells += chosen[c] >= 0;
        if (contributions) {
          p.keypoint_units.assign(v.keypoints.size(), 0);
          for (uint32_t c = 0; c < cells; ++c) {
            const int32_t units = counts[i * cells + c];
            if (chosen[c] >= 0)
              p.keypoint_units[size_t(chosen[c])] = units;
            else
              p.empty_cell_units += units;
          }
        }
        out.push_back(std::move(p));
      }
    }
    const double encodings = double(opt_.encodings);
    for (size_t i = 0; i < n; ++i) {
      Prediction& p = out[batch_begin + i];
      const Eigen::Vector4d& s = quaternion_sum[i];
      Eigen::Quaterniond q(s[0], s[1], s[2], s[3]);
      if (q.w() < 0) q.coeffs() = -q.coeffs();
      p.pose.q = q.norm() > 0 ? q.normalized() : Eigen::Quaterniond::Identity();
      p.pose.c = centre_sum[i] / encodings;
    }
  }
  return out;
}

Prediction Predictor::predict(const synth::View& view) {
  const synth::View* one[] = {&view};
  return std::move(predict(std::span<const synth::View* const>(one)).front());
}

}  // namespace sppnet::net
