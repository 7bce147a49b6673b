// SIFT extraction on images drawn here: features found, our conventions applied, reproducible whatever the
// thread count, images checked; and the association of measured observations with extracted keypoints.
#include <cmath>
#include <filesystem>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "synth/core/conventions.h"
#include "synth/sfm/image_size.h"
#include "synth/sfm/sift.h"
#include "synth/io/keypoint_association.h"
#include "tests/support/synthetic_image.h"
#include "tests/support/temp_dir.h"

namespace sppnet::synth {
namespace {

using test::expect_format_error;
using test::TempDir;

constexpr int kW = 320, kH = 240;

TEST(Sift, FindsFeaturesInOurConventions) {
  const auto k = extract_sift(test::synthetic_image(kW, kH, 1), SiftOptions{});
  ASSERT_GT(k.size(), 50u);
  for (const Keypoint& p : k) {
    EXPECT_GE(p.x, 0);
    EXPECT_LE(p.x, kW);
    EXPECT_GE(p.y, 0);
    EXPECT_LE(p.y, kH);
    EXPECT_GT(p.scale, 0.5);
    EXPECT_GT(p.orientation, -M_PI);
    EXPECT_LE(p.orientation, M_PI);
    int sum = 0;
    for (uint8_t b : p.descriptor) sum += b;
    EXPECT_GT(sum, 0);
  }
  EXPECT_TRUE(std::is_sorted(k.begin(), k.end(), [](const Keypoint& a, const Keypoint& b) { return a.y < b.y; }));
}

TEST(Sift, MaxFeaturesKeepsTheStrongest) {
  const auto all = extract_sift(test::synthetic_image(kW, kH, 1), SiftOptions{0, 1});
  const auto some = extract_sift(test::synthetic_image(kW, kH, 1), SiftOptions{40, 1});
  EXPECT_GT(all.size(), some.size());
  EXPECT_GE(some.size(), 40u);  // OpenCV keeps ties at the cut
  EXPECT_LE(some.size(), 45u);
}

// A Gaussian blob centred on OpenCV's pixel (100, 80), i.e. our (100.5, 80.5): SIFT's position must say so.
TEST(Sift, PixelCentresAreAtHalfIntegers) {
  cv::Mat img(200, 240, CV_32FC1);
  for (int r = 0; r < img.rows; ++r) {
    for (int c = 0; c < img.cols; ++c) {
      const double d2 = (c - 100) * (c - 100) + (r - 80) * (r - 80);
      img.at<float>(r, c) = static_cast<float>(40 + 180 * std::exp(-d2 / (2 * 5.0 * 5.0)));
    }
  }
  cv::Mat gray;
  img.convertTo(gray, CV_8UC1);
  const auto k = extract_sift(gray, SiftOptions{});
  ASSERT_FALSE(k.empty());
  const long i = nearest_keypoint(k, 100.5, 80.5, 3.0);
  ASSERT_GE(i, 0);
  EXPECT_NEAR(k[static_cast<std::size_t>(i)].x, 100.5, 0.05);
  EXPECT_NEAR(k[static_cast<std::size_t>(i)].y, 80.5, 0.05);
  // σ of a blob detection is about the blob's σ/√2 … σ (scale-normalised DoG peaks there).
  EXPECT_GT(k[static_cast<std::size_t>(i)].scale, 2.0);
  EXPECT_LT(k[static_cast<std::size_t>(i)].scale, 8.0);
}

TEST(Sift, ConversionsOfAngleAndDescriptor) {
  EXPECT_NEAR(opencv_angle_to_orientation(90), M_PI / 2, 1e-12);
  EXPECT_NEAR(opencv_angle_to_orientation(270), -M_PI / 2, 1e-12);
  EXPECT_NEAR(opencv_angle_to_orientation(180), M_PI, 1e-12);
  EXPECT_EQ(opencv_size_to_scale(6), 3);
  float raw[128] = {};
  raw[0] = 254.6f;
  raw[1] = 300.f;
  raw[2] = -2.f;
  raw[3] = 10.49f;
  const auto d = descriptor_to_uint8(raw);
  EXPECT_EQ(d[0], 255);
  EXPECT_EQ(d[1], 255);
  EXPECT_EQ(d[2], 0);
  EXPECT_EQ(d[3], 10);
  EXPECT_NEAR(colmap_affine_to_scale(2 * std::cos(0.3), -2 * std::sin(0.3), 2 * std::sin(0.3), 2 * std::cos(0.3)),
              2, 1e-12);
  EXPECT_NEAR(colmap_affine_to_orientation(std::cos(-2.0), std::sin(-2.0)), -2.0, 1e-12);
}

std::vector<View> write_views(const TempDir& dir, int count) {
  std::vector<View> views;
  std::filesystem::create_directories(dir.file("seq"));
  for (int i = 0; i < count; ++i) {
    View v;
    v.name = "seq/img" + std::to_string(i) + ".png";
    v.intrinsics = {kW, kH, 300, 300, kW / 2.0, kH / 2.0, 0, 0};
    cv::imwrite(dir.file(v.name), test::synthetic_image(kW, kH, 10 + static_cast<unsigned>(i)));
    views.push_back(v);
  }
  return views;
}

TEST(Sift, SameResultForAnyThreadCount) {
  TempDir dir;
  const auto views = write_views(dir, 5);
  std::size_t calls = 0, last = 0;
  const auto one = extract_sift_for_views(views, dir.path(), SiftOptions{0, 1}, [&](std::size_t done, std::size_t total) {
    ++calls;
    last = done;
    EXPECT_EQ(total, 5u);
  });
  EXPECT_EQ(calls, 5u);
  EXPECT_EQ(last, 5u);
  const auto three = extract_sift_for_views(views, dir.path(), SiftOptions{0, 3});
  ASSERT_EQ(one.size(), 5u);
  EXPECT_EQ(one, three);
  for (const auto& k : one) EXPECT_GT(k.size(), 20u);
}

TEST(Sift, MissingAndMisSizedImagesAreNamed) {
  TempDir dir;
  auto views = write_views(dir, 3);
  views[1].name = "seq/none.png";
  const FormatError missing = expect_format_error([&] { extract_sift_for_views(views, dir.path(), SiftOptions{0, 2}); });
  EXPECT_EQ(missing.file(), dir.file("seq/none.png"));
  views = write_views(dir, 2);
  views[1].intrinsics.width = 100;
  const FormatError sized = expect_format_error([&] { extract_sift_for_views(views, dir.path(), SiftOptions{}); });
  EXPECT_EQ(sized.file(), dir.file("seq/img1.png"));
  EXPECT_EQ(sized.found(), "320x240");
}

TEST(Sift, QueryImagesAsViewsAndCheckedFirst) {
  TempDir dir;
  const auto views = write_views(dir, 3);
  std::vector<std::string> paths;
  for (const View& v : views) paths.push_back(dir.file(v.name));
  // The same keypoints as a workspace's views get, whatever the thread count.
  EXPECT_EQ(extract_sift_for_images(paths, views[0].intrinsics, SiftOptions{0, 2}),
            extract_sift_for_views(views, dir.path(), SiftOptions{0, 1}));
  std::size_t calls = 0;
  const auto kept = extract_sift_for_images(paths, views[0].intrinsics, SiftOptions{50, 1},
                                            [&](std::size_t, std::size_t total) {
                                              ++calls;
                                              EXPECT_EQ(total, 3u);
                                            });
  EXPECT_EQ(calls, 3u);
  EXPECT_EQ(kept, extract_sift_for_views(views, dir.path(), SiftOptions{50, 1})) << "--max-features as import's";

  // A wrong size is named with both sizes, even as the last image; a missing or undecodable file is named.
  cv::imwrite(dir.file("small.png"), test::synthetic_image(100, 50, 3));
  paths.push_back(dir.file("small.png"));
  const FormatError sized = expect_format_error([&] { extract_sift_for_images(paths, views[0].intrinsics, {}); });
  EXPECT_EQ(sized.file(), dir.file("small.png"));
  EXPECT_EQ(sized.expected(), "320x240 pixels (the camera's size; images are not rescaled)");
  EXPECT_EQ(sized.found(), "100x50");
  paths.back() = dir.file("none.png");
  EXPECT_EQ(expect_format_error([&] { extract_sift_for_images(paths, views[0].intrinsics, {}); }).file(),
            dir.file("none.png"));
  paths.back() = dir.write("junk.png", "not an image");
  EXPECT_EQ(expect_format_error([&] { extract_sift_for_images(paths, views[0].intrinsics, {}); }).file(),
            dir.file("junk.png"));
}

TEST(Sift, ImageSizesFromHeaders) {
  TempDir dir;
  const cv::Mat img = test::synthetic_image(123, 45, 2);
  cv::imwrite(dir.file("a.png"), img);
  cv::imwrite(dir.file("a.jpg"), img);
  cv::imwrite(dir.file("a.bmp"), img);
  for (const char* f : {"a.png", "a.jpg", "a.bmp"}) {
    const auto s = read_image_size(dir.file(f));
    ASSERT_TRUE(s) << f;
    EXPECT_EQ(*s, std::make_pair(123, 45)) << f;
  }
  EXPECT_FALSE(read_image_size(dir.file("none.png")));
  dir.write("junk.png", "not an image at all");
  EXPECT_FALSE(read_image_size(dir.file("junk.png")));
}

// Observations measured ≤ 1 px from extracted keypoints find them; one 10 px from everything does not.
TEST(Association, NearestKeypointWithinTheRadius) {
  const auto extracted = extract_sift(test::synthetic_image(kW, kH, 4), SiftOptions{});
  ASSERT_GT(extracted.size(), 20u);
  Map m;
  m.views.resize(2);
  std::vector<uint32_t> expected;
  MapPoint p;
  for (uint32_t i = 0; i < 20; i += 2) {
    Keypoint measured;
    // Off by at most 0.5 px in x and y; keypoints closer than that to another one are skipped.
    measured.x = extracted[i].x + 0.3;
    measured.y = extracted[i].y - 0.4;
    if (nearest_keypoint(extracted, measured.x, measured.y, kAssociationRadiusPx) != i) continue;
    p.track.push_back({0, static_cast<uint32_t>(m.views[0].keypoints.size())});
    m.views[0].keypoints.push_back(measured);
    expected.push_back(i);
  }
  ASSERT_GE(expected.size(), 5u);
  Keypoint lost;
  lost.x = -10;
  lost.y = -10;
  m.views[1].keypoints.push_back(lost);
  p.track.push_back({1, 0});
  m.points.push_back(p);

  const AssociationCounts n = associate_observations(m, {extracted, {extracted[0]}});
  EXPECT_EQ(n.observations, expected.size() + 1);
  EXPECT_EQ(n.matched, expected.size());
  ASSERT_EQ(m.points[0].track.size(), expected.size());
  for (std::size_t j = 0; j < expected.size(); ++j) EXPECT_EQ(m.points[0].track[j], (Observation{0, expected[j]}));
  EXPECT_EQ(m.views[0].keypoints, extracted);
  EXPECT_THROW(associate_observations(m, {}), std::invalid_argument);
}

}  // namespace
}  // namespace sppnet::synth
