#include "synth/synthesis/synthetic_store.h"

#include <bit>
#include <cmath>

#include "synth/core/fingerprint.h"

namespace sppnet::synth {

namespace {

constexpr std::size_t kKeypointBytes = 1 + 4 + 4 + 4 * 4;
constexpr std::size_t kMinViewBytes = 4 + 4 + 7 * 8 + 8 + 1 + 4;

struct Fingerprint {
  uint64_t points = 0, observations = 0, views = 0;
};

Fingerprint fingerprint(const Map& map) {
  Fingerprint f;
  f.points = map.points.size();
  for (const MapPoint& p : map.points) f.observations += p.track.size();
  f.views = map.views.size();
  return f;
}

float read_f32(ByteReader& in, const char* what) {
  const float v = std::bit_cast<float>(in.u32(what));
  if (!std::isfinite(v)) in.fail(std::string("a finite ") + what, "a NaN or infinity");
  return v;
}

void check_reference(ByteReader& in, const Map& map, const SynthKeypoint& k) {
  if (k.kind == SynthKeypointKind::projected) {
    const ObservationRef o = k.observation();
    if (o.point >= map.points.size() || o.track_index >= map.points[o.point].track.size())
      in.fail("a map point and track index in the map", std::to_string(o.point) + "/" + std::to_string(o.track_index));
  } else if (const KeypointRef c = k.copied(); c.view >= map.views.size() || c.keypoint >= map.views[c.view].keypoints.size()) {
    in.fail("a training view and keypoint in the map", std::to_string(c.view) + "/" + std::to_string(c.keypoint));
  }
}

}  // namespace

uint64_t map_content_fingerprint(const Map& map) {
  Fnv1a f;
  for (const MapPoint& p : map.points) {
    for (int i = 0; i < 3; ++i) f.value(p.xyz[i]);
    for (const Observation& o : p.track) {
      f.value(o.view);
      f.value(o.keypoint);
    }
  }
  for (const View& v : map.views) f.add(v.name.data(), v.name.size());
  return f.h;
}

void write_synthetic_views(const std::string& path, const Map& map, const std::vector<SyntheticView>& views) {
  ByteWriter out = begin_checked_file(kSynthStoreKind);
  out.u64(map_content_fingerprint(map));
  write_synthetic_view_payload(out, map, views);
  finish_checked_file(out, path);
}

std::vector<SyntheticView> read_synthetic_views(const std::string& path, const Map& map) {
  uint32_t version = 0;
  ByteReader in = open_checked_file(path, kSynthStoreKind, &version);
  if (version >= 2 && in.u64("the map's fingerprint") != map_content_fingerprint(map))
    in.fail("synthetic views of this workspace's map (run sppnet synth again)", "views of another map");
  std::vector<SyntheticView> views = read_synthetic_view_payload(in, map);
  in.expect_end(std::to_string(views.size()) + " synthetic views");
  return views;
}

void write_synthetic_view_payload(ByteWriter& out, const Map& map, const std::vector<SyntheticView>& views) {
  const Fingerprint f = fingerprint(map);
  out.u64(f.points);
  out.u64(f.observations);
  out.u64(f.views);
  out.u64(views.size());
  for (const SyntheticView& v : views) {
    out.u32(v.source);
    out.u32(v.candidate);
    for (double x : {v.pose.q.w(), v.pose.q.x(), v.pose.q.y(), v.pose.q.z()}) out.f64(x);
    for (int i = 0; i < 3; ++i) out.f64(v.pose.c[i]);
    out.u64(v.seed);
    out.u8(v.descriptor_noise ? 1 : 0);
    out.u32(uint32_t(v.keypoints.size()));
    for (const SynthKeypoint& k : v.keypoints) {
      out.u8(uint8_t(k.kind));
      out.u32(k.stored_reference(0));
      out.u32(k.stored_reference(1));
      for (float x : {k.x, k.y, k.scale, k.orientation}) out.u32(std::bit_cast<uint32_t>(x));
    }
  }
}

std::vector<SyntheticView> read_synthetic_view_payload(ByteReader& in, const Map& map) {
  const Fingerprint f = fingerprint(map);
  const uint64_t points = in.u64("the map's point count"), observations = in.u64("the map's observation count"),
                 train = in.u64("the map's training view count");
  if (points != f.points || observations != f.observations || train != f.views) {
    in.fail("synthetic views of this workspace's map (" + std::to_string(f.points) + " points, " +
                std::to_string(f.observations) + " observations, " + std::to_string(f.views) +
                " training views; run sppnet synth again)",
            "views of a map of " + std::to_string(points) + " points, " + std::to_string(observations) +
                " observations, " + std::to_string(train) + " training views");
  }
  const uint64_t count = in.u64("the view count");
  in.check_count(count, kMinViewBytes, "views");
  std::vector<SyntheticView> views(count);
  for (uint64_t i = 0; i < count; ++i) {
    in.set_record("synthetic view " + std::to_string(i + 1) + " of " + std::to_string(count));
    SyntheticView& v = views[i];
    v.source = in.u32("the source view");
    if (v.source >= map.views.size()) in.fail("a training view index", std::to_string(v.source));
    v.candidate = in.u32("the candidate index");
    double q[4], c[3];
    for (double& x : q) x = in.finite_f64("the pose quaternion");
    for (double& x : c) x = in.finite_f64("the camera centre");
    v.pose.q = Eigen::Quaterniond(q[0], q[1], q[2], q[3]);
    v.pose.c = Eigen::Vector3d(c[0], c[1], c[2]);
    v.seed = in.u64("the noise seed");
    const uint8_t noise = in.u8("the descriptor-noise flag");
    if (noise > 1) in.fail("a descriptor-noise flag 0 or 1", std::to_string(noise));
    v.descriptor_noise = noise == 1;
    const uint32_t n = in.u32("the keypoint count");
    in.check_count(n, kKeypointBytes, "keypoints");
    v.keypoints.resize(n);
    for (SynthKeypoint& k : v.keypoints) {
      const uint8_t kind = in.u8("a keypoint kind");
      if (kind > 2) in.fail("a keypoint kind 0, 1 or 2", std::to_string(kind));
      k.kind = SynthKeypointKind(kind);
      const uint32_t first = in.u32("a keypoint reference");
      k.set_stored_reference(first, in.u32("a keypoint reference"));
      check_reference(in, map, k);
      k.x = read_f32(in, "keypoint x");
      k.y = read_f32(in, "keypoint y");
      k.scale = read_f32(in, "keypoint scale");
      k.orientation = read_f32(in, "keypoint orientation");
    }
  }
  in.set_record("");
  return views;
}

}  // namespace sppnet::synth
