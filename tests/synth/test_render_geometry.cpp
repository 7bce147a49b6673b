// The demo renderer's parts on scenes small enough to reason about: the description's geometry, rays that hit a
// known face at a known depth, a tiny image of a flat quad with the expected pixels, shading and shadows,
// deterministic textures that do not repeat, and descriptions with errors refused by name.
#include <cmath>
#include <cstdio>
#include <string>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>

#include "synth/core/format_error.h"
#include "synth/render/image_renderer.h"
#include "synth/render/procedural_texture.h"
#include "synth/render/raycaster.h"
#include "synth/render/scene_description.h"
#include "synth/render/trajectory.h"
#include "tests/support/temp_dir.h"

namespace sppnet::test {
namespace {

using namespace synth::render;

// A description with the given light and objects, and paths that keep clear of them.
std::string description(const std::string& light, const std::string& objects) {
  return R"({"name": "unit", "kind": "outdoor", "texel_size": 0.05, "clearance": 0.5,
             "light": )" + light + R"(, "sky": {"horizon": [0.8, 0.8, 0.8], "zenith": [0.2, 0.4, 1.0]},
             "objects": [)" + objects + R"(],
             "train_path": {"center": [0, 0], "radii": [1, 1], "height": 0, "frames": 4},
             "test_path": {"offset": 0.2, "turn_deg": 20, "frames": 2}})";
}

// A 2 m × 2 m flat quad facing −x at x = 5 (u along +y, v up), colour exact in 8 bits.
const char* kWall = R"({"name": "wall", "quad": {"corner": [5, -1, -1], "u": [0, 2, 0], "v": [0, 0, 2]},
                        "material": "flat", "color": [0.2, 0.4, 0.6]})";

TEST(RenderDescription, BoxFacesAndSolid) {
  const SceneDescription d = parse_scene_description(
      description(R"({"sun": [0, 0, 1]})",
                  R"({"name": "b", "box": {"center": [1, 2, 3], "size": [2, 4, 6], "yaw_deg": 90}, "material": "stone",
                      "faces": ["+x", "+z"]})"),
      "unit.json");
  ASSERT_EQ(d.surfaces.size(), 2u);
  EXPECT_EQ(d.surfaces[0].name, "b/+x");
  // Yawed by 90°: the box's +x face now faces +y, at y = 2 + 1; it is 4 m wide (the box's y) and 6 m tall.
  EXPECT_NEAR(d.surfaces[0].normal().dot(Eigen::Vector3d::UnitY()), 1, 1e-12);
  EXPECT_NEAR(d.surfaces[0].distance_to({1, 10, 3}), 7, 1e-9);
  EXPECT_NEAR(d.surfaces[0].u.norm(), 4, 1e-12);
  EXPECT_NEAR(d.surfaces[0].v.z(), 6, 1e-12);
  EXPECT_EQ(d.surfaces[1].name, "b/+z");
  EXPECT_NEAR(d.surfaces[1].corner.z(), 6, 1e-12);
  ASSERT_EQ(d.solids.size(), 1u);
  EXPECT_TRUE(d.solids[0].contains({1, 2, 3}));
  EXPECT_TRUE(d.solids[0].contains({2.9, 2, 3}));   // the yawed box is 4 m along x
  EXPECT_FALSE(d.solids[0].contains({1, 3.5, 3}));  // and 2 m along y
}

TEST(RenderRayCaster, HitsTheKnownFaceAtTheKnownDepth) {
  const SceneDescription d = parse_scene_description(
      description(R"({"sun": [0, 0, 1]})",
                  R"({"name": "cube", "box": {"center": [10, 0, 0], "size": [2, 2, 2]}, "material": "stone"})"),
      "unit.json");
  const RayCaster caster(d.surfaces, 1);
  const auto hit = caster.intersect({0, 0.3f, -0.2f}, {1, 0, 0});
  ASSERT_TRUE(hit);
  EXPECT_EQ(d.surfaces[std::size_t(hit->surface)].name, "cube/-x");
  EXPECT_NEAR(hit->distance, 9.0, 1e-5);
  const auto from_above = caster.intersect({10.5f, 0.5f, 20}, {0, 0, -1});
  ASSERT_TRUE(from_above);
  EXPECT_EQ(d.surfaces[std::size_t(from_above->surface)].name, "cube/+z");
  EXPECT_NEAR(from_above->distance, 19.0, 1e-5);
  EXPECT_FALSE(caster.intersect({0, 0, 0}, {-1, 0, 0}));
  EXPECT_FALSE(caster.intersect({0, 1.5f, 0}, {1, 0, 0}));  // passes beside the cube
  EXPECT_TRUE(caster.occluded({0, 0, 0}, {1, 0, 0}));
  EXPECT_FALSE(caster.occluded({0, 0, 0}, {1, 0, 0}, 0, 8.5f));  // stops short of it

  // The packet calls agree with the single-ray ones.
  const Eigen::Vector3f o[4] = {{0, 0, 0}, {0, 0, 0}, {10.5f, 0.5f, 20}, {0, 0, 0}};
  const Eigen::Vector3f dir[4] = {{1, 0, 0}, {-1, 0, 0}, {0, 0, -1}, {1, 0, 0}};
  const bool valid[4] = {true, true, true, false};
  std::optional<RayHit> hits[4];
  caster.intersect4(o, dir, valid, hits);
  ASSERT_TRUE(hits[0] && hits[2]);
  EXPECT_NEAR(hits[0]->distance, 9.0, 1e-5);
  EXPECT_FALSE(hits[1]);
  EXPECT_EQ(hits[2]->surface, from_above->surface);
  EXPECT_FALSE(hits[3]);
  // And the 8-wide ones, shadow rays included.
  const Eigen::Vector3f o8[8] = {o[0], o[1], o[2], o[3], o[0], o[1], o[2], o[3]};
  const Eigen::Vector3f d8[8] = {dir[0], dir[1], dir[2], dir[3], dir[0], dir[1], dir[2], dir[3]};
  const bool valid8[8] = {true, true, true, false, true, true, false, true};
  std::optional<RayHit> hits8[8];
  caster.intersect8(o8, d8, valid8, hits8);
  ASSERT_TRUE(hits8[0] && hits8[2] && hits8[4]);
  EXPECT_EQ(hits8[0]->distance, hits8[4]->distance);
  EXPECT_EQ(hits8[2]->surface, from_above->surface);
  EXPECT_FALSE(hits8[1] || hits8[3] || hits8[5] || hits8[6]);
  EXPECT_TRUE(hits8[7]);  // valid here, unlike ray 3 of the 4-wide packet
  const float far8[8] = {8.5f, 20, 100, 100, 100, 100, 100, 100};
  bool blocked[8];
  caster.occluded8(o8, d8, far8, valid8, blocked);
  EXPECT_FALSE(blocked[0]);  // stops short of the cube
  EXPECT_FALSE(blocked[1]);
  EXPECT_TRUE(blocked[2]);
  EXPECT_FALSE(blocked[3]);  // not valid
  EXPECT_TRUE(blocked[4]);
  EXPECT_FALSE(blocked[6]);  // not valid
  EXPECT_TRUE(blocked[7]);
}

TEST(RenderImage, FlatQuadAndSkyWhereExpected) {
  // Ambient 1: the quad shows its albedo exactly, whatever the light.
  const SceneDescription d = parse_scene_description(description(R"({"sun": [0, 0, 1], "ambient": 1})", kWall), "unit.json");
  const ImageRenderer renderer(d, 7, 2);
  const synth::Intrinsics K = demo_intrinsics(64, 48);
  EXPECT_DOUBLE_EQ(K.fx, 52.5);
  EXPECT_DOUBLE_EQ(K.cx, 32);
  // At the origin looking along +x: the quad spans ±1 m at 5 m, i.e. ±10.5 px about the centre.
  const RenderedImage im = renderer.render(K, look_pose({0, 0, 0}, 0, 0, 0));
  ASSERT_EQ(im.bgr.cols, 64);
  ASSERT_EQ(im.bgr.rows, 48);
  const cv::Vec3b centre = im.bgr.at<cv::Vec3b>(24, 32);
  EXPECT_EQ(centre, cv::Vec3b(153, 102, 51));  // B G R of (0.2, 0.4, 0.6)
  EXPECT_EQ(im.bgr.at<cv::Vec3b>(24 - 9, 32 + 9), cv::Vec3b(153, 102, 51));
  // Beyond the quad's edge (≥ 11 px off centre): sky, lighter towards the horizon than the zenith's blue.
  const cv::Vec3b sky = im.bgr.at<cv::Vec3b>(24, 32 + 14);
  EXPECT_NE(sky, centre);
  EXPECT_NEAR(sky[2], 0.8 * 255, 2);  // the rays run just below level: horizon colour
  const cv::Vec3b high = im.bgr.at<cv::Vec3b>(0, 0);
  EXPECT_GT(high[0], high[2]);  // above the horizon: bluer
  EXPECT_GT(im.sky_fraction, 0.5);
  EXPECT_LT(im.sky_fraction, 0.95);

  // Turned away: sky only.
  EXPECT_DOUBLE_EQ(renderer.render(K, look_pose({0, 0, 0}, M_PI, 0, 0)).sky_fraction, 1.0);
}

TEST(RenderImage, EdgesFallOnThePixelsTheyProjectTo) {
  // Pixel (0, 0) is the top-left corner of the top-left pixel: a quad whose right edge projects to u = 40 and whose
  // bottom edge projects to v = 30 covers pixels 39 and 29 whole and 40 and 30 not at all (samples at ±0.25 px);
  // half a pixel of convention error would mix them.
  const double right = 8 * 5 / 52.5, bottom = 6 * 5 / 52.5;  // X_cam = −y, Y_cam = −z at depth 5
  char quad[256];
  std::snprintf(quad, sizeof quad,
                R"({"name": "q", "quad": {"corner": [5, %.17g, %.17g], "u": [0, %.17g, 0], "v": [0, 0, %.17g]},
                    "material": "flat", "color": [0.2, 0.4, 0.6]})",
                -right, -bottom, 1 + right, 1 + bottom);
  const SceneDescription d = parse_scene_description(description(R"({"sun": [0, 0, 1], "ambient": 1})", quad), "unit.json");
  const RenderedImage im = ImageRenderer(d, 7, 1).render(demo_intrinsics(64, 48), look_pose({0, 0, 0}, 0, 0, 0));
  const cv::Vec3b albedo(153, 102, 51);
  EXPECT_EQ(im.bgr.at<cv::Vec3b>(20, 39), albedo);
  EXPECT_NE(im.bgr.at<cv::Vec3b>(20, 40), albedo);
  EXPECT_EQ(im.bgr.at<cv::Vec3b>(20, 40), im.bgr.at<cv::Vec3b>(20, 41));  // sky, unmixed
  EXPECT_EQ(im.bgr.at<cv::Vec3b>(29, 30), albedo);
  EXPECT_NE(im.bgr.at<cv::Vec3b>(30, 30), albedo);
  EXPECT_EQ(im.bgr.at<cv::Vec3b>(30, 30), im.bgr.at<cv::Vec3b>(31, 30));  // below the horizon: one colour
}

TEST(RenderImage, LambertShadingAndHardShadows) {
  // Sun straight behind the camera (towards −x): the wall is fully lit; ambient 0.5.
  const std::string blocker =
      R"({"name": "blocker", "box": {"center": [-50, 0, 0], "size": [1, 20, 20]}, "material": "flat"})";
  const synth::Intrinsics K = demo_intrinsics(64, 48);
  const synth::Pose pose = look_pose({0, 0, 0}, 0, 0, 0);
  auto centre = [&](const std::string& light, const std::string& extra) {
    const SceneDescription d =
        parse_scene_description(description(light, std::string(kWall) + extra), "unit.json");
    return ImageRenderer(d, 7, 1).render(K, pose).bgr.at<cv::Vec3b>(24, 32);
  };
  EXPECT_EQ(centre(R"({"sun": [-1, 0, 0], "ambient": 0.5})", ""), cv::Vec3b(153, 102, 51));
  // 60° off the normal: cos = 0.5, so 0.5 + 0.5·0.5 of the albedo.
  const cv::Vec3b slanted = centre(R"({"sun": [-0.5, 0.8660254, 0], "ambient": 0.5})", "");
  EXPECT_NEAR(slanted[0], 153 * 0.75, 1.5);
  // A box between the sun and the wall: ambient only.
  const cv::Vec3b shadowed = centre(R"({"sun": [-1, 0, 0], "ambient": 0.5})", "," + blocker);
  EXPECT_NEAR(shadowed[0], 153 * 0.5, 1.5);
  const cv::Vec3b no_shadows = centre(R"({"sun": [-1, 0, 0], "ambient": 0.5, "shadows": false})", "," + blocker);
  EXPECT_EQ(no_shadows, cv::Vec3b(153, 102, 51));
  // The sun behind the wall: unlit side.
  EXPECT_NEAR(centre(R"({"sun": [1, 0, 0], "ambient": 0.5})", "")[0], 153 * 0.5, 1.5);
}

TEST(RenderTexture, DeterministicAndNotRepeating) {
  Surface s;
  s.u = Eigen::Vector3d(6, 0, 0);
  s.v = Eigen::Vector3d(0, 0, 6);
  s.material = Material::facade;
  s.color = Eigen::Vector3f(0.8f, 0.7f, 0.6f);
  double ppm = 0;
  const cv::Mat a = draw_texture(s, 0.015, 11, &ppm);
  EXPECT_NEAR(ppm, 1 / 0.015, 1e-9);
  EXPECT_EQ(a.cols, 400);
  EXPECT_EQ(cv::norm(a, draw_texture(s, 0.015, 11), cv::NORM_INF), 0);
  EXPECT_GT(cv::norm(a, draw_texture(s, 0.015, 12), cv::NORM_L1) / double(a.total()), 5);
  // Two patches of the same texture differ: nothing tiles.
  const cv::Mat p = a(cv::Rect(0, 100, 100, 100)), q = a(cv::Rect(200, 100, 100, 100));
  EXPECT_GT(cv::norm(p, q, cv::NORM_L1) / double(p.total()), 10);
  // Large surfaces get coarser texels instead of more than kMaxTextureSide.
  s.u = Eigen::Vector3d(100, 0, 0);
  s.material = Material::paving;
  const cv::Mat big = draw_texture(s, 0.015, 1, &ppm);
  EXPECT_EQ(big.cols, kMaxTextureSide);
  EXPECT_NEAR(ppm, kMaxTextureSide / 100.0, 1e-9);
}

// The FormatError of parsing `text`, for checking what it names.
synth::FormatError error_of(const std::string& text) {
  return expect_format_error([&] { parse_scene_description(text, "bad.json"); });
}

TEST(RenderDescription, ErrorsNameTheFieldAndTheFile) {
  const synth::FormatError material = error_of(description(
      R"({"sun": [0, 0, 1]})", R"({"name": "w", "quad": {"corner": [0, 0, 0], "u": [1, 0, 0], "v": [0, 1, 0]},
                                   "material": "glass"})"));
  EXPECT_EQ(material.file(), "bad.json");
  EXPECT_NE(std::string(material.what()).find("objects[0] \"w\".material"), std::string::npos) << material.what();
  EXPECT_NE(std::string(material.what()).find("\"glass\""), std::string::npos) << material.what();

  const synth::FormatError skew = error_of(description(
      R"({"sun": [0, 0, 1]})", R"({"name": "w", "quad": {"corner": [0, 0, 0], "u": [1, 0, 0], "v": [1, 1, 0]},
                                   "material": "flat"})"));
  EXPECT_NE(std::string(skew.what()).find("perpendicular"), std::string::npos) << skew.what();

  EXPECT_NE(std::string(error_of(description(R"({"sun": [0, 0, 1], "lamp": [0, 0, 1]})", kWall)).what()).find("light"),
            std::string::npos);
  EXPECT_NE(std::string(error_of("{\"name\": 1}").what()).find("a string"), std::string::npos);
  EXPECT_NE(std::string(error_of("not json").what()).find("JSON"), std::string::npos);
  const synth::FormatError size = error_of(description(
      R"({"sun": [0, 0, 1]})", R"({"name": "b", "box": {"center": [0, 0, 0], "size": [1, -1, 1]}, "material": "flat"})"));
  EXPECT_NE(std::string(size.what()).find("box.size[1]"), std::string::npos) << size.what();

  // A test offset beyond the ellipse's tightest curvature would fold the test path over itself.
  std::string folded = description(R"({"sun": [0, 0, 1]})", kWall);
  folded.replace(folded.find("\"offset\": 0.2"), 13, "\"offset\": 0.95");
  EXPECT_NE(std::string(error_of(folded).what()).find("test_path.offset"), std::string::npos);
}

TEST(RenderTrajectory, CamerasInsideGeometryAreRefused) {
  // The unit paths circle the origin at radius 1; a box there swallows them.
  const SceneDescription d = parse_scene_description(
      description(R"({"sun": [0, 0, 1]})",
                  R"({"name": "block", "box": {"center": [0, 0, 0], "size": [4, 4, 4]}, "material": "flat"})"),
      "unit.json");
  const synth::FormatError e = expect_format_error([&] { check_clearance(d, train_poses(d, 4, 1), "train_path"); });
  EXPECT_NE(std::string(e.what()).find("train_path frame 0"), std::string::npos) << e.what();
  EXPECT_NE(std::string(e.what()).find("\"block\""), std::string::npos) << e.what();
  // A wall 0.3 m from the path is closer than the clearance (0.5 m).
  const SceneDescription near = parse_scene_description(
      description(R"({"sun": [0, 0, 1]})", R"({"name": "near", "quad": {"corner": [1.3, -5, -1], "u": [0, 10, 0],
                                                "v": [0, 0, 2]}, "material": "flat"})"),
      "unit.json");
  EXPECT_NE(std::string(expect_format_error([&] { check_clearance(near, train_poses(near, 4, 1), "train_path"); }).what())
                .find("\"near\""),
            std::string::npos);
}

TEST(RenderTrajectory, LookPoseAxes) {
  // Looking along +y, level: camera z is +y and, seen from above with +y ahead, +x is on the right.
  const synth::Pose p = look_pose({1, 2, 3}, M_PI / 2, 0, 0);
  const Eigen::Matrix3d R = p.rotation();
  EXPECT_NEAR((R.row(2) - Eigen::RowVector3d(0, 1, 0)).norm(), 0, 1e-12);
  EXPECT_NEAR((R.row(0) - Eigen::RowVector3d(1, 0, 0)).norm(), 0, 1e-12);
  EXPECT_NEAR((R.row(1) - Eigen::RowVector3d(0, 0, -1)).norm(), 0, 1e-12);  // image down is world down
  EXPECT_NEAR((p.to_camera({1, 7, 3}) - Eigen::Vector3d(0, 0, 5)).norm(), 0, 1e-12);
  // Pitched up 45°: the point ahead at 45° elevation is on the optical axis.
  const synth::Pose up = look_pose({0, 0, 0}, 0, M_PI / 4, 0);
  EXPECT_NEAR((up.to_camera({1, 0, 1}) - Eigen::Vector3d(0, 0, std::sqrt(2.0))).norm(), 0, 1e-12);
}

}  // namespace
}  // namespace sppnet::test
