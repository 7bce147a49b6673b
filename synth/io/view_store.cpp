#include "synth/io/view_store.h"

#include <cmath>

#include "synth/core/format_error.h"

namespace sppnet::synth {

namespace {

constexpr uint8_t kTrain = 1, kTest = 2, kSynthetic = 4;
// The smallest possible records, to reject garbage counts before allocating for them.
constexpr std::size_t kMinViewBytes = 1 + 8 + 6 * 8 + 7 * 8 + 1 + 8;
constexpr std::size_t kKeypointBytes = 4 * 8 + 128;

void write_view(ByteWriter& out, const View& v) {
  out.cstring(v.name);
  const Intrinsics& K = v.intrinsics;
  out.i32(K.width);
  out.i32(K.height);
  for (double x : {K.fx, K.fy, K.cx, K.cy, K.k1, K.k2}) out.f64(x);
  for (double x : {v.pose.q.w(), v.pose.q.x(), v.pose.q.y(), v.pose.q.z()}) out.f64(x);
  for (double x : {v.pose.c.x(), v.pose.c.y(), v.pose.c.z()}) out.f64(x);
  out.u8(static_cast<uint8_t>((v.train ? kTrain : 0) | (v.test ? kTest : 0) | (v.synthetic ? kSynthetic : 0)));
  out.u64(v.keypoints.size());
  for (const Keypoint& k : v.keypoints) {
    for (double x : {k.x, k.y, k.scale, k.orientation}) out.f64(x);
    out.bytes(k.descriptor.data(), k.descriptor.size());
  }
}

View read_view(ByteReader& in) {
  View v;
  v.name = in.cstring("the view name");
  Intrinsics& K = v.intrinsics;
  K.width = in.i32("the image width");
  K.height = in.i32("the image height");
  if (K.width <= 0 || K.height <= 0) {
    in.fail("a positive image size", std::to_string(K.width) + "x" + std::to_string(K.height));
  }
  for (double* x : {&K.fx, &K.fy, &K.cx, &K.cy, &K.k1, &K.k2}) *x = in.finite_f64("the intrinsics");
  double q[4], c[3];
  for (double& x : q) x = in.finite_f64("the pose quaternion");
  for (double& x : c) x = in.finite_f64("the camera centre");
  // Stored as written: no normalisation, so the round trip stays bit-exact.
  v.pose.q = Eigen::Quaterniond(q[0], q[1], q[2], q[3]);
  v.pose.c = Eigen::Vector3d(c[0], c[1], c[2]);
  const uint8_t flags = in.u8("the view flags");
  if (flags & ~(kTrain | kTest | kSynthetic)) in.fail("flags in bits 0-2", std::to_string(flags));
  v.train = flags & kTrain;
  v.test = flags & kTest;
  v.synthetic = flags & kSynthetic;
  const uint64_t count = in.u64("the keypoint count");
  in.check_count(count, kKeypointBytes, "keypoints");
  v.keypoints.resize(count);
  for (Keypoint& k : v.keypoints) {
    for (double* x : {&k.x, &k.y, &k.scale, &k.orientation}) *x = in.finite_f64("a keypoint");
    in.bytes(k.descriptor.data(), k.descriptor.size(), "a descriptor");
  }
  return v;
}

}  // namespace

void write_view_store(const std::string& path, const std::vector<View>& views) {
  ByteWriter out = begin_checked_file(kViewStoreKind);
  out.u64(views.size());
  for (const View& v : views) write_view(out, v);
  finish_checked_file(out, path);
}

std::vector<View> read_view_store(const std::string& path) {
  ByteReader in = open_checked_file(path, kViewStoreKind);
  const uint64_t count = in.u64("the view count");
  in.check_count(count, kMinViewBytes, "views");
  std::vector<View> views(count);
  for (uint64_t i = 0; i < count; ++i) {
    in.set_record("view " + std::to_string(i + 1) + " of " + std::to_string(count));
    views[i] = read_view(in);
  }
  in.set_record("");
  in.expect_end(std::to_string(count) + " views");
  return views;
}

}  // namespace sppnet::synth
