#include "net/network.h"

#include <algorithm>
#include <span>
#include <stdexcept>
#include <string>

#include "net/step_state.h"

namespace sppnet::net {

struct Network::CachedRecording {
  Pass pass;
  std::vector<uint32_t> plan;
  uint64_t last_use = 0;
  std::unique_ptr<rt::RecordingChain> rec;
};

namespace {

// Checked before any buffer is sized by them.
const NetworkOptions& checked(const NetworkOptions& options) {
  if (options.batch == 0) throw std::invalid_argument("network: batch must be at least 1 view");
  if (!(options.dropout >= 0.f && options.dropout < 1.f))
    throw std::invalid_argument("network: dropout must be in [0, 1)");
  if (options.global_batch && uint64_t(options.first_view) + options.batch > options.global_batch)
    throw std::invalid_argument("network: views " + std::to_string(options.first_view) + "…" +
                                std::to_string(options.first_view + options.batch) + " lie outside a global batch of " +
                                std::to_string(options.global_batch));
  return options;
}

}  // namespace

Network::Network(rt::Context& ctx, const NetworkOptions& options)
    : ctx_(ctx),
      opt_(checked(options)),
      layout_(opt_.config),
      buf_(allocate_network_buffers(ctx, opt_, layout_)),
      recorder_(ctx, opt_, layout_, buf_) {
  upload_parameters(initial_parameters(layout_, opt_.seed));
  set_step(1, 1e-3f);
}

Network::~Network() = default;

std::vector<uint32_t> Network::row_plan() const {
  std::vector<uint32_t> plan;
  for (const PartBuffers& p : buf_.parts) plan.push_back(p.rows);
  return plan;
}

rt::RecordingChain& Network::recording(Pass pass) {
  const std::vector<uint32_t> plan = row_plan();
  ++recording_uses_;
  for (CachedRecording& c : recordings_)
    if (c.pass == pass && c.plan == plan) {
      c.last_use = recording_uses_;
      return *c.rec;
    }
  constexpr size_t kKept = 8;  // command buffers and descriptor sets of a few plans; the least recently used goes
  if (recordings_.size() >= kKept)
    recordings_.erase(std::min_element(recordings_.begin(), recordings_.end(),
                                       [](auto& a, auto& b) { return a.last_use < b.last_use; }));
  auto rec = std::make_unique<rt::RecordingChain>(ctx_);
  recorder_.record(*rec, pass);
  rec->finish();
  recordings_.push_back({pass, plan, recording_uses_, std::move(rec)});
  return *recordings_.back().rec;
}

void Network::upload_batch(const float* cells, const float* t_gt, const float* q_gt) {
  const uint64_t row_floats = uint64_t(cells_per_view()) * kInputStride;
  for (PartBuffers& p : buf_.parts) {
    const float* part_cells = cells + p.first_view * row_floats;
    if (!opt_.skip_empty_cells) {
      p.input.upload(part_cells, p.views * row_floats * 4);
      continue;
    }
    compact_cells(part_cells, p.cells, kInputStride, compacted_);
    p.rows = compacted_.rows;
    p.input.upload(compacted_.x.data(), size_t(p.rows) * kInputStride * 4);
    p.cell_row->upload(std::span<const int32_t>(compacted_.cell_row));
    p.row_weight->upload(std::span<const float>(compacted_.weight));
  }
  std::vector<float> t4(size_t(opt_.batch) * 4, 0.f);
  for (uint32_t b = 0; b < opt_.batch; ++b)
    for (int i = 0; i < 3; ++i) t4[b * 4 + i] = t_gt[b * 3 + i];
  buf_.loss.t_target.upload(std::span<const float>(t4));
  buf_.loss.q_target.upload(q_gt, size_t(opt_.batch) * 16);
}

void Network::set_step(uint32_t step, float lr) {
  StepState s;
  s.step = step;
  s.lr = lr;
  buf_.step_state.upload(&s, sizeof s);
}

void Network::upload_parameters(const std::vector<float>& w) {
  if (w.size() != layout_.floats)
    throw std::invalid_argument("network: " + std::to_string(w.size()) + " parameters given, the model has " +
                                std::to_string(layout_.floats));
  buf_.parameters.params.upload(std::span<const float>(w));
}

std::vector<float> Network::download_parameters() const {
  std::vector<float> w(layout_.floats);
  buf_.parameters.params.download(std::span<float>(w));
  return w;
}

std::vector<float> Network::download_gradients() const {
  std::vector<float> g(layout_.floats);
  buf_.parameters.grads.download(std::span<float>(g));
  return g;
}

NetworkState Network::download_state() const {
  auto get = [](const rt::Buffer& b, uint32_t n) {
    std::vector<float> v(n);
    b.download(std::span<float>(v));
    return v;
  };
  const ParameterBuffers& w = buf_.parameters;
  const BatchNormBuffers& bn = buf_.batch_norm;
  return {get(w.params, layout_.floats), get(w.adam_m, layout_.floats), get(w.adam_v, layout_.floats),
          get(bn.running_mean, layout_.stat_floats), get(bn.running_var, layout_.stat_floats)};
}

void Network::upload_state(const NetworkState& s) {
  auto put = [](rt::Buffer& b, const std::vector<float>& v, uint32_t n, const char* what) {
    if (v.size() != n)
      throw std::invalid_argument(std::string("network state: ") + what + " has " + std::to_string(v.size()) +
                                  " values, the model needs " + std::to_string(n));
    b.upload(std::span<const float>(v));
  };
  ParameterBuffers& w = buf_.parameters;
  BatchNormBuffers& bn = buf_.batch_norm;
  put(w.params, s.params, layout_.floats, "parameters");
  put(w.adam_m, s.adam_m, layout_.floats, "Adam m");
  put(w.adam_v, s.adam_v, layout_.floats, "Adam v");
  put(bn.running_mean, s.running_mean, layout_.stat_floats, "running mean");
  put(bn.running_var, s.running_var, layout_.stat_floats, "running variance");
}

LossValues Network::download_loss() const {
  float v[4];
  buf_.loss.values.download(v, sizeof v);
  return {v[0], v[1], v[2]};
}

void Network::download_poses(std::vector<float>& t, std::vector<float>& q) const {
  std::vector<float> t4(size_t(opt_.batch) * 4);
  buf_.activations.pose_t.download(std::span<float>(t4));
  t.resize(size_t(opt_.batch) * 3);
  for (uint32_t b = 0; b < opt_.batch; ++b)
    for (int i = 0; i < 3; ++i) t[b * 3 + i] = t4[b * 4 + i];
  q.resize(size_t(opt_.batch) * 4);
  buf_.activations.pose_q.download(std::span<float>(q));
}

double Network::take_exchange_seconds() { return recorder_.take_exchange_seconds(); }

std::vector<int32_t> Network::download_contributions() const {
  std::vector<int32_t> counts(size_t(opt_.batch) * cells_per_view());
  for (const PartBuffers& p : buf_.parts)
    p.contributions.download(counts.data() + size_t(p.first_view) * cells_per_view(), size_t(p.cells) * 4);
  return counts;
}

}  // namespace sppnet::net
