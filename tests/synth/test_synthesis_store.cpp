// The synthesizer as a whole: determinism, bad input, the compact store and the views rebuilt from it.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <iterator>
#include <vector>

#include "synth/core/format_error.h"
#include "synth/synthesis/synthesizer.h"
#include "synth/synthesis/synthetic_store.h"
#include "synth/synthesis/synthetic_view_builder.h"
#include "tests/synth/synthesis_fixture.h"
#include "tests/support/temp_dir.h"

namespace sppnet::synth {
namespace {

using test::camera_at;
using test::corridor;
using test::MapBuilder;
using test::small_run;

TEST(Synthesizer, TheSameSeedGivesTheSameViewsWhateverTheThreadCount) {
  const Map map = corridor();
  SynthesisSummary s1, s2;
  const auto one = synthesize_views(map, small_run(1), &s1);
  const auto two = synthesize_views(map, small_run(2), &s2);
  ASSERT_GT(one.size(), 10u);
  EXPECT_EQ(one, two);
  EXPECT_EQ(s1.kept, one.size());
  EXPECT_EQ(s1.candidates, 6u * 12u);
  EXPECT_EQ(s1.candidates, s1.removed_duplicate + s1.removed_near_cloud + s1.removed_inside + s1.removed_spread + s1.kept);
  EXPECT_GT(s1.homography_views, 0u);
  SynthesisOptions other = small_run(2);
  other.seed = 6;
  EXPECT_NE(synthesize_views(map, other), one);
}

TEST(Synthesizer, RepeatsOfTrainingPosesArePruned) {
  Map map = corridor();
  SynthesisOptions o = small_run(2);
  o.augmentation.shift_m = 0.01;  // every candidate within 1 cm …
  o.augmentation.turn_deg = 0.5;  // … and 0.5° of its training pose
  SynthesisSummary s;
  EXPECT_TRUE(synthesize_views(map, o, &s).empty());
  EXPECT_EQ(s.removed_duplicate, s.candidates);
}

TEST(Synthesizer, BadInputIsRefusedWithAClearMessage) {
  auto message = [](const Map& m) {
    try {
      synthesize_views(m, small_run(1));
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  Map no_views = corridor();
  no_views.views.clear();
  EXPECT_NE(message(no_views).find("expected training views"), std::string::npos);
  Map no_points = corridor();
  no_points.points.clear();
  EXPECT_NE(message(no_points).find("expected map points"), std::string::npos);
  Map no_descriptors = corridor();
  for (View& v : no_descriptors.views)
    for (Keypoint& k : v.keypoints) k.descriptor.fill(0);
  EXPECT_NE(message(no_descriptors).find("SIFT descriptors"), std::string::npos);
  Map no_scales = corridor();
  for (View& v : no_scales.views)
    for (Keypoint& k : v.keypoints) k.scale = 0;
  EXPECT_NE(message(no_scales).find("SIFT scales"), std::string::npos);
}

// The corridor's synthetic views written to a store in a temporary folder.
struct WrittenStore {
  test::TempDir dir;
  Map map = corridor();
  std::vector<SyntheticView> views = synthesize_views(map, small_run(2));
  std::string path = dir.file("synth.views");
  WrittenStore() { write_synthetic_views(path, map, views); }
};

TEST(SyntheticStore, RoundTripsExactlyAndRefusesAnotherMapOrDamage) {
  const WrittenStore store;
  const auto& [dir, map, views, path] = store;
  EXPECT_EQ(read_synthetic_views(path, map), views);

  Map other = map;
  other.points.pop_back();
  EXPECT_THROW(read_synthetic_views(path, other), FormatError);

  std::fstream f(path, std::ios::in | std::ios::out | std::ios::binary);
  f.seekp(100);
  f.put('\x7f');
  f.close();
  try {
    read_synthetic_views(path, map);
    FAIL() << "damage not noticed";
  } catch (const FormatError& e) {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos);
  }
}

// The same counts are not the same map: views of a map whose points moved are refused. A store of version 1 (counts
// only, before the map's fingerprint) is still read.
TEST(SyntheticStore, AnotherMapOfTheSameCountsIsRefusedAndVersionOneIsStillRead) {
  const WrittenStore store;
  const auto& [dir, map, views, path] = store;
  Map moved = map;
  for (MapPoint& p : moved.points) p.xyz.x() += 3;
  EXPECT_EQ(test::expect_format_error([&] { read_synthetic_views(path, moved); }).found(), "views of another map");

  // Version 1: the same bytes without the 8-byte fingerprint after the header, size and CRC-32 made to match.
  std::ifstream in(path, std::ios::binary);
  std::vector<unsigned char> d{std::istreambuf_iterator<char>(in), {}};
  d.erase(d.begin() + 16, d.begin() + 24);
  d[4] = 1;
  for (int i = 0; i < 8; ++i) d[8 + i] = static_cast<unsigned char>(uint64_t(d.size()) >> (8 * i));
  const uint32_t crc = crc32_of(d.data(), d.size() - 4);
  for (int i = 0; i < 4; ++i) d[d.size() - 4 + i] = static_cast<unsigned char>(crc >> (8 * i));
  std::ofstream(dir.file("v1.views"), std::ios::binary).write(reinterpret_cast<const char*>(d.data()), std::streamsize(d.size()));
  EXPECT_EQ(read_synthetic_views(dir.file("v1.views"), map), views);
}

// Geometry first, then the descriptors of some keypoints: those are what build() makes, and so is the geometry.
TEST(SyntheticViewBuilder, GeometryThenChosenDescriptorsIsTheWholeBuild) {
  const Map map = corridor();
  const std::vector<SyntheticView> views = synthesize_views(map, small_run(1));
  ASSERT_GT(views.size(), 3u);
  const SyntheticViewBuilder builder(map);
  for (std::size_t v = 0; v < 3; ++v) {
    ASSERT_TRUE(views[v].descriptor_noise);
    View whole, lazy;
    builder.build(views[v], whole);
    builder.build_geometry(views[v], lazy);
    std::vector<int32_t> some;
    for (int32_t k = int32_t(v); k < int32_t(whole.keypoints.size()); k += 7) some.push_back(k);
    some.push_back(-1);  // an empty cell: skipped
    builder.build_descriptors(views[v], lazy, some);
    ASSERT_EQ(lazy.keypoints.size(), whole.keypoints.size());
    EXPECT_EQ(lazy.name, whole.name);
    EXPECT_EQ(lazy.pose.c, whole.pose.c);
    EXPECT_EQ(lazy.intrinsics, whole.intrinsics);
    for (std::size_t k = 0; k < whole.keypoints.size(); ++k) {
      EXPECT_EQ(lazy.keypoints[k].x, whole.keypoints[k].x);
      EXPECT_EQ(lazy.keypoints[k].scale, whole.keypoints[k].scale);
      EXPECT_EQ(lazy.keypoints[k].orientation, whole.keypoints[k].orientation);
    }
    for (const int32_t k : some) {
      if (k < 0) continue;
      EXPECT_EQ(lazy.keypoints[size_t(k)].descriptor, whole.keypoints[size_t(k)].descriptor) << k;
    }
  }
}

TEST(SyntheticViewBuilder, DescriptorNoiseHasEachTracksDiagonalCovariance) {
  // One point seen by four cameras whose descriptors differ by ±d_c per dimension: σ_c = d_c.
  MapBuilder b;
  for (int i = 0; i < 4; ++i) b.add_camera(camera_at({0.1 * i, 0, 0}));
  ASSERT_EQ(b.add_point({0, 0, 5}, 4.0, 0), 0u);
  for (int i = 0; i < 4; ++i) {
    auto& d = b.map.views[i].keypoints[0].descriptor;
    for (int c = 0; c < 128; ++c) d[c] = uint8_t(100 + (i % 2 ? 1 : -1) * (c % 16));
  }
  const SyntheticViewBuilder builder(b.map);
  for (int c = 0; c < 128; ++c) EXPECT_NEAR(builder.sigma()[0][c], float(c % 16), 1e-4);

  SyntheticView s;
  s.descriptor_noise = true;
  SynthKeypoint k;
  k.set_observation({0, 0});
  k.x = 320;
  k.y = 240;
  s.keypoints.assign(1, k);
  std::array<double, 128> sum{}, sum2{};
  const int n = 4000;
  View v;
  for (int i = 0; i < n; ++i) {
    s.seed = uint64_t(i) + 1;
    builder.build(s, v);
    for (int c = 0; c < 128; ++c) {
      const double x = v.keypoints[0].descriptor[c];
      sum[c] += x;
      sum2[c] += x * x;
    }
  }
  const auto& base = b.map.views[0].keypoints[0].descriptor;  // track index 0's descriptor: the mean is its value
  for (int c = 0; c < 128; ++c) {
    const double mean = sum[c] / n, sd = std::sqrt(sum2[c] / n - mean * mean), sigma = c % 16;
    EXPECT_NEAR(mean, base[c], 0.1 + 4 * sigma / std::sqrt(n)) << c;
    // Rounding to integers adds 1/12 of variance.
    EXPECT_NEAR(sd, std::sqrt(sigma * sigma + (sigma > 0 ? 1.0 / 12 : 0)), 0.06 * sigma + 0.02) << c;
  }
  // The same seed rebuilds the same view; without noise it is the copied descriptor.
  View again;
  builder.build(s, again);
  EXPECT_EQ(again, v);
  s.descriptor_noise = false;
  builder.build(s, v);
  EXPECT_EQ(v.keypoints[0].descriptor, base);
}

}  // namespace
}  // namespace sppnet::synth
