// Cross-file checks of a COLMAP model and its conversion to a Map. Both layouts end here, so text and binary
// models of the same reconstruction give identical Maps.
#include <algorithm>
#include <filesystem>
#include <string>
#include <unordered_map>

#include "synth/core/conventions.h"
#include "synth/core/format_error.h"
#include "synth/io/colmap_model.h"

namespace sppnet::synth::io {

namespace {

template <typename T>
std::vector<const T*> sorted_by_id(const std::vector<T>& items) {
  std::vector<const T*> out;
  out.reserve(items.size());
  for (const T& t : items) out.push_back(&t);
  std::sort(out.begin(), out.end(), [](const T* a, const T* b) { return a->id < b->id; });
  return out;
}

// Duplicate ids would make references ambiguous; report the second occurrence.
template <typename T>
void check_unique(const std::vector<const T*>& sorted, const std::string& file, const char* kind) {
  for (std::size_t i = 1; i < sorted.size(); ++i) {
    if (sorted[i]->id == sorted[i - 1]->id) {
      throw FormatError(file, sorted[i]->where, std::string("unique ") + kind + " ids",
                        "id " + std::to_string(sorted[i]->id) + " twice");
    }
  }
}

}  // namespace

Map colmap_to_map(const ColmapModel& model) {
  const auto cameras = sorted_by_id(model.cameras);
  const auto images = sorted_by_id(model.images);
  const auto points = sorted_by_id(model.points);
  check_unique(cameras, model.cameras_file, "camera");
  check_unique(images, model.images_file, "image");
  check_unique(points, model.points_file, "point");

  std::unordered_map<uint32_t, Intrinsics> intrinsics;
  for (const ColmapCamera* c : cameras) intrinsics.emplace(c->id, colmap_intrinsics(*c, model.cameras_file));
  std::unordered_map<uint64_t, bool> point_exists;
  for (const ColmapPoint3D* p : points) point_exists.emplace(p->id, true);

  Map map;
  std::unordered_map<uint32_t, uint32_t> view_of_image;
  std::unordered_map<std::string, uint32_t> image_of_name;  // a name is how images, lists and databases meet
  for (const ColmapImage* im : images) {
    auto fail = [&](const std::string& expected, const std::string& found) {
      throw FormatError(model.images_file, im->where, expected + " (image " + std::to_string(im->id) + ")", found);
    };
    if (const auto [it, fresh] = image_of_name.try_emplace(im->name, im->id); !fresh) {
      fail("unique image names", quote_found(im->name) + " again (image " + std::to_string(it->second) + ")");
    }
    const auto K = intrinsics.find(im->camera_id);
    if (K == intrinsics.end()) fail("a CAMERA_ID defined in cameras", std::to_string(im->camera_id));
    if (!is_unit_quaternion(im->q)) fail("a unit quaternion", "norm " + std::to_string(im->q.norm()));
    View v;
    v.name = im->name;
    v.intrinsics = K->second;
    v.pose = pose_from_colmap(im->q, im->t);
    v.keypoints.reserve(im->points2d.size());
    for (const ColmapPoint2D& p : im->points2d) {
      if (p.point3d_id >= 0 && !point_exists.count(static_cast<uint64_t>(p.point3d_id))) {
        fail("POINT3D_IDs defined in points3D or -1", std::to_string(p.point3d_id));
      }
      Keypoint k;
      k.x = p.x;
      k.y = p.y;
      v.keypoints.push_back(k);
    }
    view_of_image.emplace(im->id, static_cast<uint32_t>(map.views.size()));
    map.views.push_back(std::move(v));
  }

  map.points.reserve(points.size());
  for (const ColmapPoint3D* p : points) {
    auto fail = [&](const std::string& expected, const std::string& found) {
      throw FormatError(model.points_file, p->where, expected + " (point " + std::to_string(p->id) + ")", found);
    };
    MapPoint mp;
    mp.xyz = p->xyz;
    mp.rgb = p->rgb;
    mp.track.reserve(p->track.size());
    for (const ColmapTrackElement& e : p->track) {
      const auto view = view_of_image.find(e.image_id);
      if (view == view_of_image.end()) fail("track IMAGE_IDs defined in images", std::to_string(e.image_id));
      const ColmapImage& im = *images[view->second];
      if (e.point2d_idx >= im.points2d.size()) {
        fail("a POINT2D_IDX below " + std::to_string(im.points2d.size()) + " for image " + std::to_string(im.id),
             std::to_string(e.point2d_idx));
      }
      // Both files record the observation; disagreement means one of them is corrupt.
      const int64_t back = im.points2d[e.point2d_idx].point3d_id;
      if (back != static_cast<int64_t>(p->id)) {
        fail("point2D " + std::to_string(e.point2d_idx) + " of image " + std::to_string(im.id) +
                 " to name this point in images",
             "POINT3D_ID " + std::to_string(back));
      }
      mp.track.push_back(Observation{view->second, e.point2d_idx});
    }
    map.points.push_back(std::move(mp));
  }
  return map;
}

Map read_colmap(const std::string& dir) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (fs::exists(fs::path(dir) / "cameras.bin", ec)) return colmap_to_map(read_colmap_binary(dir));
  if (fs::exists(fs::path(dir) / "cameras.txt", ec)) return colmap_to_map(read_colmap_text(dir));
  throw FormatError::whole_file(dir, "a COLMAP model folder (cameras.bin or cameras.txt)", "neither");
}

}  // namespace sppnet::synth::io
