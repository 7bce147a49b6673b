#pragma once
// A small scene of textured planes rendered from known cameras, written as `sppnet scene render` writes a demo
// place: DIR/images/{train,test}/frame-NNNNN.png, DIR/sparse/ (COLMAP text model of every image, exact poses, one
// PINHOLE camera, no points), DIR/dataset_train.txt and dataset_test.txt (Cambridge-style), DIR/render.json.
// The planes are warped textures (one homography per plane and view), so every pixel is where the pose says.
#include <string>
#include <vector>

#include <Eigen/Core>

#include "synth/core/scene.h"
#include "synth/io/workspace.h"

namespace sppnet::test {

// A textured rectangle: texture pixel corner (u, v) lies at origin + u·du + v·dv (world units).
struct TexturedPlane {
  Eigen::Vector3d origin, du, dv;
  int width = 0, height = 0;  // texture pixels
  // Distance of X to the rectangle (its plane within its bounds, else the nearest edge).
  double distance(const Eigen::Vector3d& X) const;
};

struct KnownPoseScene {
  static constexpr int kWidth = 320, kHeight = 240;
  static constexpr double kFocal = 260;

  std::vector<TexturedPlane> planes;
  std::vector<synth::Pose> train_poses, test_poses;
  synth::Intrinsics camera;
  std::string root;

  // Renders `train` training views along a path and `test` views off it into `dir`, and writes every file.
  KnownPoseScene(const std::string& dir, int train = 6, int test = 2);

  static std::string train_name(int i);  // "images/train/frame-00000.png"
  static std::string test_name(int i);   // "images/test/frame-00000.png"

  // Distance of X to the nearest plane.
  double distance_to_scene(const Eigen::Vector3d& X) const;
};

// A COLMAP text model in `model_dir` of `views` of `scene` (names relative to scene/images), with the points of
// `mapped` (the scene's map, `sppnet map` of it) when `with_points`: what COLMAP would give for the scene.
void write_colmap_model(const KnownPoseScene& scene, const synth::Workspace& mapped, const std::string& model_dir,
                        const std::vector<synth::View>& views, bool with_points);

}  // namespace sppnet::test
