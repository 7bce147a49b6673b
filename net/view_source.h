#pragma once
// The views a trainer draws its batches from: real views held in memory, synthetic views rebuilt on demand from
// a compact store (synth/synthesis/synthetic_store.h, through an adapter in apps/), or both one after the other. Keeping
// this an interface lets training on ~61 000 synthetic views of ~1 000 keypoints stay within a few GiB: only a
// batch of views is ever materialised.
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "synth/core/scene.h"

namespace sppnet::net {

class ViewSource {
 public:
  virtual ~ViewSource() = default;
  virtual std::size_t size() const = 0;
  // The label of view i (cheap: no keypoints are built).
  virtual synth::Pose pose(std::size_t i) const = 0;
  // View i with its keypoints and intrinsics: either a stored view, or one built into `scratch` and returned.
  // Safe to call from several threads at once when each passes its own scratch.
  virtual const synth::View& view(std::size_t i, synth::View& scratch) const = 0;
  // view() in two parts, for a caller that reads the descriptors of only some keypoints (the trainer's grid
  // encoder keeps at most one per cell): view_geometry gives view i, whose descriptors may be unspecified when it
  // is built into `scratch`, and complete_descriptors then makes those of the listed keypoints (negative entries
  // skipped) in `scratch` what view() gives. A view of the source's own (not `scratch`) must come complete. The
  // default is view() and nothing left to do.
  virtual const synth::View& view_geometry(std::size_t i, synth::View& scratch) const { return view(i, scratch); }
  virtual void complete_descriptors(std::size_t /*i*/, synth::View& /*scratch*/,
                                    std::span<const int32_t> /*keypoints*/) const {}
};

// Views already in memory (the workspace's real training views). `views` must outlive the source.
class InMemoryViews final : public ViewSource {
 public:
  explicit InMemoryViews(const std::vector<synth::View>& views) : views_(views) {}
  std::size_t size() const override { return views_.size(); }
  synth::Pose pose(std::size_t i) const override { return views_[i].pose; }
  const synth::View& view(std::size_t i, synth::View&) const override { return views_[i]; }

 private:
  const std::vector<synth::View>& views_;
};

// `source`'s views `times` times over, in order (view i is source view i mod its size): the real views repeated
// so that they are a larger share of each epoch beside many synthetic ones (train --real-share). Every repeat is
// encoded afresh, with its own keypoint draw per cell. `source` must outlive it.
class RepeatedViews final : public ViewSource {
 public:
  RepeatedViews(const ViewSource& source, std::size_t times) : s_(source), times_(times) {}
  std::size_t size() const override { return s_.size() * times_; }
  synth::Pose pose(std::size_t i) const override { return s_.pose(i % s_.size()); }
  const synth::View& view(std::size_t i, synth::View& scratch) const override { return s_.view(i % s_.size(), scratch); }
  const synth::View& view_geometry(std::size_t i, synth::View& scratch) const override {
    return s_.view_geometry(i % s_.size(), scratch);
  }
  void complete_descriptors(std::size_t i, synth::View& scratch, std::span<const int32_t> keypoints) const override {
    s_.complete_descriptors(i % s_.size(), scratch, keypoints);
  }

 private:
  const ViewSource& s_;
  std::size_t times_;
};

// How many times the real views are repeated so that they make about `share` of an epoch beside `synthetic`
// views: round(share·synthetic / ((1 − share)·real)), at least 1 (share 0: once, the paper's natural share).
std::size_t real_repeats_for_share(double share, std::size_t real, std::size_t synthetic);

// `first`'s views, then `second`'s (real + synthetic). Both must outlive it.
class ConcatenatedViews final : public ViewSource {
 public:
  ConcatenatedViews(const ViewSource& first, const ViewSource& second) : a_(first), b_(second) {}
  std::size_t size() const override { return a_.size() + b_.size(); }
  synth::Pose pose(std::size_t i) const override { return i < a_.size() ? a_.pose(i) : b_.pose(i - a_.size()); }
  const synth::View& view(std::size_t i, synth::View& scratch) const override {
    return i < a_.size() ? a_.view(i, scratch) : b_.view(i - a_.size(), scratch);
  }
  const synth::View& view_geometry(std::size_t i, synth::View& scratch) const override {
    return i < a_.size() ? a_.view_geometry(i, scratch) : b_.view_geometry(i - a_.size(), scratch);
  }
  void complete_descriptors(std::size_t i, synth::View& scratch, std::span<const int32_t> keypoints) const override {
    if (i < a_.size()) a_.complete_descriptors(i, scratch, keypoints);
    else b_.complete_descriptors(i - a_.size(), scratch, keypoints);
  }

 private:
  const ViewSource& a_;
  const ViewSource& b_;
};

}  // namespace sppnet::net
