#pragma once
// A demo place as `sppnet scene render` draws it: textured rectangles (boxes are six of them), one light, a sky
// gradient and the two camera paths, read from a JSON description (assets/*.json; format in
// scene_description.cpp). World units are metres, z is up.
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

namespace sppnet::synth::render {

// How a surface's texture is drawn (procedural_texture.h); `flat` is one colour, for tests and masks.
enum class Material { facade, brick, stone, paving, wood, metal, plaster, floor, ceiling, fabric, books, flat };

Material parse_material(const std::string& name);  // std::invalid_argument for an unknown name
const char* material_name(Material m);

// A textured rectangle: p(s, t) = corner + s·u + t·v for s, t in [0, 1]; u ⟂ v. The texture's rows run along −v
// (v is "up" in the texture, so text on walls stands upright) and its columns along u.
struct Surface {
  std::string name;  // "<object>" or "<object>/<face>", for messages
  Eigen::Vector3d corner = Eigen::Vector3d::Zero();
  Eigen::Vector3d u = Eigen::Vector3d::UnitX(), v = Eigen::Vector3d::UnitY();
  Material material = Material::flat;
  Eigen::Vector3f color{0.5f, 0.5f, 0.5f};  // base albedo, RGB in 0..1

  Eigen::Vector3d normal() const { return u.cross(v).normalized(); }
  double distance_to(const Eigen::Vector3d& p) const;  // Euclidean distance from p to the rectangle
};

// The inside of a solid box, which no camera may enter.
struct Solid {
  std::string name;
  Eigen::Vector3d center = Eigen::Vector3d::Zero();
  Eigen::Vector3d half_size = Eigen::Vector3d::Zero();
  double yaw = 0;  // radians about +z

  bool contains(const Eigen::Vector3d& p) const;
};

// A sun (directional, `direction` points towards it) outdoors, or a lamp (point light at `position`) indoors.
struct Light {
  bool is_sun = true;
  Eigen::Vector3d direction = Eigen::Vector3d::UnitZ();
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  double ambient = 0.4;  // share of the albedo every surface gets unlit, 0..1
  bool shadows = true;
};

struct Sky {
  Eigen::Vector3f horizon{0.8f, 0.85f, 0.9f}, zenith{0.4f, 0.55f, 0.8f};  // RGB in 0..1
};

// The training path: an ellipse about `center` at `height`, the camera looking out along the ellipse's normal
// (towards the walls), swaying by up to `sway_deg` in yaw, tilted `pitch_deg` up, with a smooth jitter of up to
// `jitter` metres sideways and `jitter`/2 in height.
struct TrainPath {
  Eigen::Vector2d center = Eigen::Vector2d::Zero();
  Eigen::Vector2d radii{1, 1};
  double height = 1.6;
  int frames = 100;
  double sway_deg = 5;
  double pitch_deg = 0;
  double jitter = 0.1;
};

// The test path leaves the training path: the ellipse's parallel curve `offset` metres further in, the camera
// turned `turn_deg` in yaw from the training path's outward view, with the training path's jitter. So every test
// pose is at least offset − 2·jitter from every training pose.
struct TestPath {
  double offset = 3;
  double turn_deg = 25;
  int frames = 40;
};

struct SceneDescription {
  std::string name;
  std::string source;          // the file (or preset) it was read from, for messages
  bool outdoor = true;         // "kind": "outdoor" | "indoor"
  double texel_size = 0.015;   // metres per texel at full resolution
  double clearance = 1.0;      // no camera closer than this to any surface
  Light light;
  Sky sky;
  std::vector<Surface> surfaces;
  std::vector<Solid> solids;
  TrainPath train_path;
  TestPath test_path;
};

// The largest inward offset of a test path (exclusive): 0.9·b²/a of the training ellipse.
double max_test_offset(const TrainPath& path);

// Parses the JSON text; every error is a FormatError naming `source` and the offending field.
SceneDescription parse_scene_description(std::string_view json_text, const std::string& source);

}  // namespace sppnet::synth::render
