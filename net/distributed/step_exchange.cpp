#include "net/distributed/step_exchange.h"

#include <algorithm>
#include <span>

#include "net/distributed/batch_moments.h"

namespace sppnet::net::distributed {

void StepExchange::combine_moments(rt::Buffer& moments, uint32_t ch, uint32_t stride) {
  const auto t0 = synth::Clock::now();
  host_.resize(3 * size_t(stride));
  moments.download(std::span<float>(host_));
  gathered_.resize(host_.size() * size_t(ranks_.size()));
  ranks_.allgather(host_, gathered_);
  distributed::combine_moments(gathered_, uint32_t(ranks_.size()), ch, stride, host_);
  moments.upload(std::span<const float>(host_));
  add_time(t0);
}

void StepExchange::sum_ranges(rt::Buffer& grads, const std::vector<FloatRange>& ranges) {
  const auto t0 = synth::Clock::now();
  host_.clear();
  for (const FloatRange& r : ranges) {
    host_.resize(host_.size() + r.count);
    grads.download(std::span<float>(host_.end() - r.count, host_.end()), r.offset);
  }
  ranks_.allreduce_sum(std::span<float>(host_));
  size_t at = 0;
  for (const FloatRange& r : ranges) {
    grads.upload(std::span<const float>(host_.data() + at, r.count), r.offset);
    at += r.count;
  }
  add_time(t0);
}

void StepExchange::sum_gradients(rt::Buffer& grads, uint32_t floats, const std::vector<FloatRange>& summed,
                                 rt::Buffer& loss) {
  const auto t0 = synth::Clock::now();
  host_.resize(size_t(floats) + 3);
  grads.download(std::span<float>(host_.data(), floats));
  loss.download(std::span<float>(host_.data() + floats, 3));
  if (ranks_.rank() != 0)
    for (const FloatRange& r : summed) std::fill_n(host_.begin() + r.offset, r.count, 0.f);
  ranks_.allreduce_sum(std::span<float>(host_));
  grads.upload(std::span<const float>(host_.data(), floats));
  loss.upload(std::span<const float>(host_.data() + floats, 3));
  add_time(t0);
}

void StepExchange::sum_loss(rt::Buffer& loss) {
  const auto t0 = synth::Clock::now();
  float v[3];
  loss.download(std::span<float>(v, 3));
  ranks_.allreduce_sum(std::span<float>(v, 3));
  loss.upload(std::span<const float>(v, 3));
  add_time(t0);
}

double StepExchange::take_seconds() {
  const double s = seconds_;
  seconds_ = 0;
  return s;
}

}  // namespace sppnet::net::distributed
