// The JSON scene description (assets/courtyard.json, assets/room.json). Metres; z is up; colours RGB in 0..1.
//
//   {
//     "name": "courtyard",
//     "kind": "outdoor",                        outdoor | indoor (the workspace kind the renders make)
//     "texel_size": 0.015,                      metres per texel (textures are capped at 2048 texels a side)
//     "clearance": 1.0,                         metres every camera keeps from every surface
//     "light": {"sun": [x, y, z]} | {"lamp": [x, y, z]},  direction towards the sun, or the lamp's position;
//              optional "ambient" (0..1, default 0.4) and "shadows" (default true)
//     "sky": {"horizon": [r, g, b], "zenith": [r, g, b]},  optional
//     "objects": [
//       {"name": "hall", "box": {"center": [x, y, z], "size": [sx, sy, sz], "yaw_deg": 0},
//        "material": "facade", "color": [r, g, b],         color optional (the material's default)
//        "faces": ["+x", "-x", "+y", "-y", "+z", "-z"],    optional: the faces drawn (default all six)
//        "face_materials": {"+z": "ceiling"},              optional: another material for some faces
//        "hollow": false},                                 true: seen from inside (a room), cameras may be in it
//       {"name": "ground", "quad": {"corner": [x, y, z], "u": [..], "v": [..]}, "material": "paving"}
//     ],                                        a quad's u and v must be perpendicular; v is the texture's up
//     "train_path": {"center": [x, y], "radii": [a, b], "height": 1.6, "frames": 100,
//                    "sway_deg": 5, "pitch_deg": 3, "jitter": 0.12},
//     "test_path": {"offset": 3, "turn_deg": 25, "frames": 40}
//   }
//
// A box's side faces run their texture's u horizontally and v up (+z); its top and bottom run u along the box's
// x and v along its y. Materials: facade brick stone paving wood metal plaster floor ceiling fabric books flat.
#include "synth/render/scene_description.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include <Eigen/Geometry>
#include <nlohmann/json.hpp>

#include "synth/core/format_error.h"

namespace sppnet::synth::render {

namespace {

using nlohmann::json;

constexpr std::array<const char*, 12> kMaterialNames = {"facade", "brick", "stone",  "paving", "wood",  "metal",
                                                        "plaster", "floor", "ceiling", "fabric", "books", "flat"};
// Default albedo per material, in the order of kMaterialNames.
const std::array<Eigen::Vector3f, 12> kMaterialColors = {
    Eigen::Vector3f(0.78f, 0.72f, 0.62f), Eigen::Vector3f(0.62f, 0.33f, 0.24f), Eigen::Vector3f(0.62f, 0.6f, 0.56f),
    Eigen::Vector3f(0.55f, 0.53f, 0.5f),  Eigen::Vector3f(0.55f, 0.38f, 0.22f), Eigen::Vector3f(0.55f, 0.58f, 0.6f),
    Eigen::Vector3f(0.82f, 0.8f, 0.74f),  Eigen::Vector3f(0.6f, 0.43f, 0.27f),  Eigen::Vector3f(0.88f, 0.88f, 0.86f),
    Eigen::Vector3f(0.35f, 0.4f, 0.55f),  Eigen::Vector3f(0.3f, 0.25f, 0.2f),  Eigen::Vector3f(0.5f, 0.5f, 0.5f)};

// Where in the file a value is, e.g. `objects[3] "kiosk": box.size`, and what was wrong with it.
struct Reader {
  const std::string& source;

  [[noreturn]] void fail(const std::string& where, const std::string& expected, const std::string& found) const {
    throw FormatError::at_record(source, where, expected, found);
  }

  static std::string shown(const json& j) { return quote_found(j.dump()); }

  const json& field(const json& obj, const char* key, const std::string& where) const {
    if (!obj.is_object()) fail(where, "an object", shown(obj));
    const auto it = obj.find(key);
    if (it == obj.end()) fail(where, std::string("the field \"") + key + "\"", "none");
    return *it;
  }

  double number(const json& j, const std::string& where, double lo, double hi) const {
    if (!j.is_number()) fail(where, "a number", shown(j));
    const double v = j.get<double>();
    if (!std::isfinite(v) || v < lo || v > hi) {
      fail(where, "a number in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]", shown(j));
    }
    return v;
  }

  double number_or(const json& obj, const char* key, const std::string& where, double lo, double hi,
                   double fallback) const {
    const auto it = obj.find(key);
    return it == obj.end() ? fallback : number(*it, where + "." + key, lo, hi);
  }

  int count(const json& j, const std::string& where) const {
    if (!j.is_number_integer() || j.get<long long>() < 1 || j.get<long long>() > 100000) {
      fail(where, "a frame count from 1 to 100000", shown(j));
    }
    return j.get<int>();
  }

  template <int N>
  Eigen::Matrix<double, N, 1> vec(const json& j, const std::string& where, double lo = -1e6, double hi = 1e6) const {
    if (!j.is_array() || j.size() != N) fail(where, std::to_string(N) + " numbers", shown(j));
    Eigen::Matrix<double, N, 1> v;
    for (int i = 0; i < N; ++i) v[i] = number(j[i], where + "[" + std::to_string(i) + "]", lo, hi);
    return v;
  }

  Eigen::Vector3f color(const json& j, const std::string& where) const { return vec<3>(j, where, 0, 1).cast<float>(); }

  std::string text(const json& j, const std::string& where) const {
    if (!j.is_string()) fail(where, "a string", shown(j));
    return j.get<std::string>();
  }

  Material material(const json& j, const std::string& where) const {
    const std::string name = text(j, where);
    try {
      return parse_material(name);
    } catch (const std::invalid_argument&) {
      std::string all;
      for (const char* m : kMaterialNames) all += std::string(all.empty() ? "" : " ") + m;
      fail(where, "a material (" + all + ")", quote_found(name));
    }
  }
};

Eigen::Vector3f default_color(Material m) { return kMaterialColors[std::size_t(m)]; }

// A box's faces in its own frame (before yaw): which axis the face is normal to, and its sign.
struct FaceSpec {
  const char* name;
  int axis;
  int sign;
};
constexpr std::array<FaceSpec, 6> kFaces = {{{"+x", 0, 1}, {"-x", 0, -1}, {"+y", 1, 1}, {"-y", 1, -1},
                                              {"+z", 2, 1}, {"-z", 2, -1}}};

// The rectangle of one face of an axis-aligned box of half size h at the origin: side faces run u horizontally
// (counter-clockwise seen from outside) and v up; top and bottom run u along x and v along y.
void face_rectangle(const FaceSpec& f, const Eigen::Vector3d& h, Eigen::Vector3d& corner, Eigen::Vector3d& u,
                    Eigen::Vector3d& v) {
  const double s = f.sign;
  if (f.axis == 2) {
    corner = Eigen::Vector3d(-h.x(), -h.y(), s * h.z());
    u = Eigen::Vector3d(2 * h.x(), 0, 0);
    v = Eigen::Vector3d(0, 2 * h.y(), 0);
    return;
  }
  v = Eigen::Vector3d(0, 0, 2 * h.z());
  if (f.axis == 0) {  // normal ±x: u runs along ±y
    corner = Eigen::Vector3d(s * h.x(), -s * h.y(), -h.z());
    u = Eigen::Vector3d(0, 2 * s * h.y(), 0);
  } else {  // normal ±y: u runs along ∓x
    corner = Eigen::Vector3d(s * h.x(), s * h.y(), -h.z());
    u = Eigen::Vector3d(-2 * s * h.x(), 0, 0);
  }
}

void add_box(const Reader& r, const json& obj, const json& box, const std::string& where, const std::string& name,
             Material material, const Eigen::Vector3f& color, SceneDescription& out) {
  const Eigen::Vector3d center = r.vec<3>(r.field(box, "center", where + ".box"), where + ".box.center");
  const Eigen::Vector3d size = r.vec<3>(r.field(box, "size", where + ".box"), where + ".box.size", 1e-3, 1e4);
  const double yaw = r.number_or(box, "yaw_deg", where + ".box", -360, 360, 0) * std::numbers::pi / 180;
  const Eigen::Matrix3d R = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const Eigen::Vector3d half = size / 2;

  std::vector<std::string> faces;
  if (const auto it = obj.find("faces"); it != obj.end()) {
    if (!it->is_array() || it->empty()) r.fail(where + ".faces", "a list of faces (+x -x +y -y +z -z)", Reader::shown(*it));
    for (std::size_t i = 0; i < it->size(); ++i) {
      const std::string f = r.text((*it)[i], where + ".faces[" + std::to_string(i) + "]");
      if (std::none_of(kFaces.begin(), kFaces.end(), [&](const FaceSpec& s) { return f == s.name; })) {
        r.fail(where + ".faces[" + std::to_string(i) + "]", "one of +x -x +y -y +z -z", quote_found(f));
      }
      faces.push_back(f);
    }
  }
  const json* face_materials = nullptr;
  if (const auto it = obj.find("face_materials"); it != obj.end()) {
    if (!it->is_object()) r.fail(where + ".face_materials", "an object of face → material", Reader::shown(*it));
    for (const auto& [key, value] : it->items()) {
      if (std::none_of(kFaces.begin(), kFaces.end(), [&](const FaceSpec& s) { return key == s.name; })) {
        r.fail(where + ".face_materials", "faces named +x -x +y -y +z -z", quote_found(key));
      }
      r.material(value, where + ".face_materials." + key);
    }
    face_materials = &*it;
  }

  bool hollow = false;
  if (const auto it = obj.find("hollow"); it != obj.end()) {
    if (!it->is_boolean()) r.fail(where + ".hollow", "true or false", Reader::shown(*it));
    hollow = it->get<bool>();
  }

  for (const FaceSpec& f : kFaces) {
    if (!faces.empty() && std::find(faces.begin(), faces.end(), f.name) == faces.end()) continue;
    Surface s;
    s.name = name + "/" + f.name;
    face_rectangle(f, half, s.corner, s.u, s.v);
    if (hollow && f.axis != 2) {  // seen from inside: u runs the other way, so text on the walls reads right
      s.corner += s.u;
      s.u = -s.u;
    }
    s.corner = center + R * s.corner;
    s.u = R * s.u;
    s.v = R * s.v;
    s.material = material;
    s.color = color;
    if (face_materials && face_materials->contains(f.name)) {
      s.material = r.material((*face_materials)[f.name], where + ".face_materials." + f.name);
      if (!obj.contains("color")) s.color = default_color(s.material);
    }
    out.surfaces.push_back(s);
  }

  if (!hollow) out.solids.push_back({name, center, half, yaw});
}

void add_quad(const Reader& r, const json& quad, const std::string& where, const std::string& name, Material material,
              const Eigen::Vector3f& color, SceneDescription& out) {
  Surface s;
  s.name = name;
  s.corner = r.vec<3>(r.field(quad, "corner", where + ".quad"), where + ".quad.corner");
  s.u = r.vec<3>(r.field(quad, "u", where + ".quad"), where + ".quad.u");
  s.v = r.vec<3>(r.field(quad, "v", where + ".quad"), where + ".quad.v");
  if (s.u.norm() < 1e-3 || s.v.norm() < 1e-3) r.fail(where + ".quad", "edges u and v of at least 1 mm", "a shorter one");
  if (std::abs(s.u.normalized().dot(s.v.normalized())) > 1e-6) {
    r.fail(where + ".quad", "perpendicular edges u and v (a rectangle)",
           "an angle of " + std::to_string(std::acos(s.u.normalized().dot(s.v.normalized())) * 180 / std::numbers::pi) +
               "°");
  }
  s.material = material;
  s.color = color;
  out.surfaces.push_back(s);
}

void read_objects(const Reader& r, const json& objects, SceneDescription& out) {
  if (!objects.is_array() || objects.empty()) r.fail("objects", "a non-empty list of objects", Reader::shown(objects));
  for (std::size_t i = 0; i < objects.size(); ++i) {
    const json& obj = objects[i];
    std::string where = "objects[" + std::to_string(i) + "]";
    const std::string name = r.text(r.field(obj, "name", where), where + ".name");
    where += " \"" + name + "\"";
    const Material material = r.material(r.field(obj, "material", where), where + ".material");
    const Eigen::Vector3f color =
        obj.contains("color") ? r.color(obj["color"], where + ".color") : default_color(material);
    const bool is_box = obj.contains("box"), is_quad = obj.contains("quad");
    if (is_box == is_quad) r.fail(where, "exactly one of \"box\" and \"quad\"", is_box ? "both" : "neither");
    if (is_box) {
      add_box(r, obj, obj["box"], where, name, material, color, out);
    } else {
      add_quad(r, obj["quad"], where, name, material, color, out);
    }
  }
}

void read_light(const Reader& r, const json& j, SceneDescription& out) {
  const bool sun = j.is_object() && j.contains("sun"), lamp = j.is_object() && j.contains("lamp");
  if (sun == lamp) r.fail("light", "exactly one of \"sun\" and \"lamp\"", Reader::shown(j));
  out.light.is_sun = sun;
  if (sun) {
    const Eigen::Vector3d d = r.vec<3>(j["sun"], "light.sun");
    if (d.norm() < 1e-9) r.fail("light.sun", "a direction towards the sun", "a zero vector");
    out.light.direction = d.normalized();
  } else {
    out.light.position = r.vec<3>(j["lamp"], "light.lamp");
  }
  out.light.ambient = r.number_or(j, "ambient", "light", 0, 1, out.light.ambient);
  if (const auto it = j.find("shadows"); it != j.end()) {
    if (!it->is_boolean()) r.fail("light.shadows", "true or false", Reader::shown(*it));
    out.light.shadows = it->get<bool>();
  }
}

void read_paths(const Reader& r, const json& root, SceneDescription& out) {
  const json& t = r.field(root, "train_path", "the description");
  TrainPath& p = out.train_path;
  p.center = r.vec<2>(r.field(t, "center", "train_path"), "train_path.center");
  p.radii = r.vec<2>(r.field(t, "radii", "train_path"), "train_path.radii", 0.05, 1e4);
  p.height = r.number(r.field(t, "height", "train_path"), "train_path.height", -1e4, 1e4);
  p.frames = r.count(r.field(t, "frames", "train_path"), "train_path.frames");
  p.sway_deg = r.number_or(t, "sway_deg", "train_path", 0, 90, p.sway_deg);
  p.pitch_deg = r.number_or(t, "pitch_deg", "train_path", -80, 80, p.pitch_deg);
  p.jitter = r.number_or(t, "jitter", "train_path", 0, 10, p.jitter);

  const json& s = r.field(root, "test_path", "the description");
  TestPath& q = out.test_path;
  q.offset = r.number(r.field(s, "offset", "test_path"), "test_path.offset", 0, 1e4);
  q.turn_deg = r.number(r.field(s, "turn_deg", "test_path"), "test_path.turn_deg", -180, 180);
  q.frames = r.count(r.field(s, "frames", "test_path"), "test_path.frames");
  const double limit = max_test_offset(p);
  if (q.offset >= limit) {
    r.fail("test_path.offset", "an offset below 0.9·b²/a = " + std::to_string(limit) +
                                   " m (the ellipse's tightest curvature)",
           std::to_string(q.offset));
  }
}

}  // namespace

double max_test_offset(const TrainPath& path) {
  // The test path is the training ellipse's parallel curve: beyond the ellipse's tightest radius of curvature
  // (b²/a) it would fold over itself.
  const double a = path.radii.maxCoeff(), b = path.radii.minCoeff();
  return 0.9 * b * b / a;
}

Material parse_material(const std::string& name) {
  for (std::size_t i = 0; i < kMaterialNames.size(); ++i) {
    if (name == kMaterialNames[i]) return Material(i);
  }
  throw std::invalid_argument("unknown material '" + name + "'");
}

const char* material_name(Material m) { return kMaterialNames[std::size_t(m)]; }

double Surface::distance_to(const Eigen::Vector3d& p) const {
  const Eigen::Vector3d d = p - corner;
  const double s = std::clamp(d.dot(u) / u.squaredNorm(), 0.0, 1.0);
  const double t = std::clamp(d.dot(v) / v.squaredNorm(), 0.0, 1.0);
  return (corner + s * u + t * v - p).norm();
}

bool Solid::contains(const Eigen::Vector3d& p) const {
  const Eigen::Vector3d local = Eigen::AngleAxisd(-yaw, Eigen::Vector3d::UnitZ()) * (p - center);
  return (local.cwiseAbs() - half_size).maxCoeff() < 0;
}

SceneDescription parse_scene_description(std::string_view json_text, const std::string& source) {
  json root;
  try {
    root = json::parse(json_text);
  } catch (const json::parse_error& e) {
    throw FormatError::whole_file(source, "a JSON scene description", e.what());
  }
  const Reader r{source};
  SceneDescription out;
  out.source = source;
  out.name = r.text(r.field(root, "name", "the description"), "name");
  const std::string kind = r.text(r.field(root, "kind", "the description"), "kind");
  if (kind != "outdoor" && kind != "indoor") r.fail("kind", "outdoor or indoor", quote_found(kind));
  out.outdoor = kind == "outdoor";
  out.texel_size = r.number(r.field(root, "texel_size", "the description"), "texel_size", 1e-4, 1);
  out.clearance = r.number(r.field(root, "clearance", "the description"), "clearance", 0, 100);
  read_light(r, r.field(root, "light", "the description"), out);
  if (const auto it = root.find("sky"); it != root.end()) {
    out.sky.horizon = r.color(r.field(*it, "horizon", "sky"), "sky.horizon");
    out.sky.zenith = r.color(r.field(*it, "zenith", "sky"), "sky.zenith");
  }
  read_objects(r, r.field(root, "objects", "the description"), out);
  read_paths(r, root, out);
  return out;
}

}  // namespace sppnet::synth::render
