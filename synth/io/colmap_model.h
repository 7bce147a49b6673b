#pragma once
// COLMAP sparse models (cameras, images, points3D) in the TEXT and the BINARY layout, read into the same raw
// structures, checked once (ids, references, camera models) and converted to a Map.
// COLMAP stores world→camera (q, t); its pixel convention is ours (top-left corner of the top-left pixel = 0,0).
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "synth/core/scene.h"

namespace sppnet::synth::io {

// `where` is the line ("12") or record ("image 3 of 5") the entry came from, so later checks can name it.
struct ColmapCamera {
  uint32_t id = 0;
  std::string model;  // COLMAP's name, e.g. "PINHOLE"
  uint64_t width = 0, height = 0;
  std::vector<double> params;
  std::string where;
};

struct ColmapPoint2D {
  double x = 0, y = 0;
  int64_t point3d_id = -1;  // −1: not triangulated
};

struct ColmapImage {
  uint32_t id = 0;
  Eigen::Quaterniond q = Eigen::Quaterniond::Identity();  // world→camera
  Eigen::Vector3d t = Eigen::Vector3d::Zero();
  uint32_t camera_id = 0;
  std::string name;
  std::vector<ColmapPoint2D> points2d;
  std::string where;
};

struct ColmapTrackElement {
  uint32_t image_id = 0;
  uint32_t point2d_idx = 0;
};

struct ColmapPoint3D {
  uint64_t id = 0;
  Eigen::Vector3d xyz = Eigen::Vector3d::Zero();
  std::array<uint8_t, 3> rgb{};
  double error = 0;
  std::vector<ColmapTrackElement> track;
  std::string where;
};

struct ColmapModel {
  std::vector<ColmapCamera> cameras;
  std::vector<ColmapImage> images;
  std::vector<ColmapPoint3D> points;
  std::string cameras_file, images_file, points_file;  // paths the entries came from, for messages
};

// Parse only (each file's own syntax and ranges); references are checked by colmap_to_map.
ColmapModel read_colmap_text(const std::string& dir);    // cameras.txt, images.txt, points3D.txt
ColmapModel read_colmap_binary(const std::string& dir);  // cameras.bin, images.bin, points3D.bin

// Checks ids and references, converts cameras and poses. Views are ordered by image id, points by point id;
// each view's keypoints are its points2D in order, so a track's keypoint index is COLMAP's point2D index.
Map colmap_to_map(const ColmapModel& model);

// The model in `dir`: binary when cameras.bin exists, else text.
Map read_colmap(const std::string& dir);

// Camera model name for a binary model id, empty when unknown; parameter count per model name (−1 unknown).
std::string colmap_model_name(int32_t model_id);
int colmap_param_count(const std::string& model);

// Intrinsics from one camera; FormatError (naming `file` and the camera's record) for unsupported models or
// tangential distortion.
Intrinsics colmap_intrinsics(const ColmapCamera& camera, const std::string& file);

}  // namespace sppnet::synth::io
