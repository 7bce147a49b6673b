#include "synth/io/nvm.h"

#include <limits>
#include <unordered_map>

#include "synth/conventions.h"
#include "synth/io/text_lines.h"

namespace sppnet::synth::io {

namespace {

// Generous bounds that still stop a garbage count from meaning "read forever".
constexpr int64_t kMaxCount = std::numeric_limits<int32_t>::max();
constexpr int kMaxImageSide = 1 << 16;

struct FixedK {
  double fx, cx, fy, cy, r;
};

struct Header {
  std::optional<FixedK> fixed;
};

Header read_header(TextLines& in) {
  std::string_view line;
  if (!in.next_content(line)) throw FormatError::at_line(in.path(), 1, "the header NVM_V3", "an empty file");
  Tokens tok(in, line);
  const std::string_view magic = tok.word("the header NVM_V3");
  if (magic != "NVM_V3") tok.fail("the header NVM_V3 (NVM_V3_R9T and other variants are not supported)",
                                  quote_found(magic));
  Header h;
  if (!tok.empty()) {
    const std::string_view k = tok.word("FixedK");
    if (k != "FixedK") tok.fail("FixedK or end of line after NVM_V3", quote_found(k));
    const auto v = tok.numbers<5>("FixedK (fx cx fy cy r)");
    if (!(v[0] > 0 && v[2] > 0)) tok.fail("positive focal lengths in FixedK", quote_found(line));
    h.fixed = FixedK{v[0], v[1], v[2], v[3], v[4]};
  }
  tok.expect_end("the header");
  return h;
}

View read_camera(TextLines& in, const Header& h, const ImageSizeFn& image_size, int64_t index, int64_t count) {
  const std::string what = "camera " + std::to_string(index + 1) + " of " + std::to_string(count);
  Tokens tok(in, in.require_content(what + " (name focal qw qx qy qz cx cy cz r 0)"));
  View v;
  v.name = std::string(tok.word("the image name"));
  const double focal = tok.number("the focal length");
  if (!(focal > 0)) tok.fail("a positive focal length", std::to_string(focal));
  const auto q = tok.numbers<4>("the quaternion (qw qx qy qz)");
  const auto c = tok.numbers<3>("the camera centre");
  const double r = tok.number("the radial distortion");
  tok.integer("the 0 that ends a camera line", 0, 0);
  tok.expect_end("the camera");

  const Eigen::Quaterniond quat = quaternion_wxyz(q[0], q[1], q[2], q[3]);
  if (!is_unit_quaternion(quat)) {
    in.fail("a unit quaternion for " + v.name, "norm " + std::to_string(quat.norm()));
  }
  v.pose = pose_from_nvm(quat, Eigen::Vector3d(c[0], c[1], c[2]));

  const auto size = image_size ? image_size(v.name) : std::nullopt;
  if (!size) in.fail("an image size for " + v.name + " from the caller (NVM stores none)", "none");
  if (size->first <= 0 || size->second <= 0 || size->first > kMaxImageSide || size->second > kMaxImageSide) {
    in.fail("a plausible image size for " + v.name,
            std::to_string(size->first) + "x" + std::to_string(size->second));
  }
  Intrinsics& K = v.intrinsics;
  K.width = size->first;
  K.height = size->second;
  // FixedK: one calibration for all cameras, principal point given; otherwise the centre of each image.
  const double f_x = h.fixed ? h.fixed->fx : focal, f_y = h.fixed ? h.fixed->fy : focal;
  const double radial = h.fixed ? h.fixed->r : r;
  K.fx = f_x;
  K.fy = f_y;
  K.cx = h.fixed ? h.fixed->cx : K.width / 2.0;
  K.cy = h.fixed ? h.fixed->cy : K.height / 2.0;
  std::tie(K.k1, K.k2) = nvm_radial_to_k1k2(radial, 0.5 * (f_x + f_y));
  return v;
}

void read_point(TextLines& in, Map& m, std::vector<std::unordered_map<int64_t, uint32_t>>& feature_to_keypoint,
                int64_t index, int64_t count) {
  const std::string what = "point " + std::to_string(index + 1) + " of " + std::to_string(count);
  Tokens tok(in, in.require_content(what + " (x y z r g b n measurements)"));
  MapPoint p;
  const auto xyz = tok.numbers<3>("the point position");
  p.xyz = Eigen::Vector3d(xyz[0], xyz[1], xyz[2]);
  for (auto& ch : p.rgb) ch = static_cast<uint8_t>(tok.integer("a colour channel", 0, 255));
  const int64_t n = tok.integer("the number of measurements", 0, kMaxCount);
  // Each measurement is four tokens: checking up front reports a wrong count as such, not as a missing number.
  if (static_cast<std::size_t>(n) * 4 != tok.remaining()) {
    tok.fail(std::to_string(n) + " measurements (" + std::to_string(n * 4) + " numbers) for " + what,
             std::to_string(tok.remaining()) + " numbers");
  }
  const int64_t views = static_cast<int64_t>(m.views.size());
  p.track.reserve(static_cast<std::size_t>(n));
  for (int64_t i = 0; i < n; ++i) {
    const int64_t img = tok.integer("a camera index", 0, views - 1);
    const int64_t feat = tok.integer("a feature index", 0, kMaxCount);
    const auto meas = tok.numbers<2>("the measurement (x y)");
    View& v = m.views[static_cast<std::size_t>(img)];
    auto& lookup = feature_to_keypoint[static_cast<std::size_t>(img)];
    auto [it, fresh] = lookup.try_emplace(feat, static_cast<uint32_t>(v.keypoints.size()));
    if (fresh) {
      Keypoint k;
      const Eigen::Vector2d px =
          nvm_measurement_to_pixel(meas[0], meas[1], Eigen::Vector2d(v.intrinsics.cx, v.intrinsics.cy));
      k.x = px.x();
      k.y = px.y();
      v.keypoints.push_back(k);
    }
    p.track.push_back(Observation{static_cast<uint32_t>(img), it->second});
  }
  m.points.push_back(std::move(p));
}

}  // namespace

ImageSizeFn same_size_for_all(int width, int height) {
  return [=](const std::string&) { return std::optional<std::pair<int, int>>({width, height}); };
}

ImageSizeFn sizes_by_name(std::map<std::string, std::pair<int, int>> sizes) {
  return [sizes = std::move(sizes)](const std::string& name) -> std::optional<std::pair<int, int>> {
    const auto it = sizes.find(name);
    if (it == sizes.end()) return std::nullopt;
    return it->second;
  };
}

std::vector<Map> read_nvm_models(const std::string& path, const ImageSizeFn& image_size) {
  TextLines in(path);
  const Header header = read_header(in);
  std::vector<Map> models;
  std::string_view line;
  while (in.next_content(line)) {
    Tokens count_tok(in, line);
    const int64_t cameras = count_tok.integer("the number of cameras of a model", 0, kMaxCount);
    count_tok.expect_end("the number of cameras");
    if (cameras == 0) break;  // VisualSFM ends the model list with an empty model
    Map m;
    for (int64_t i = 0; i < cameras; ++i) m.views.push_back(read_camera(in, header, image_size, i, cameras));
    Tokens points_tok(in, in.require_content("the number of points"));
    const int64_t points = points_tok.integer("the number of points", 0, kMaxCount);
    points_tok.expect_end("the number of points");
    std::vector<std::unordered_map<int64_t, uint32_t>> feature_to_keypoint(m.views.size());
    for (int64_t i = 0; i < points; ++i) read_point(in, m, feature_to_keypoint, i, points);
    models.push_back(std::move(m));
  }
  return models;
}

Map read_nvm(const std::string& path, const ImageSizeFn& image_size) {
  std::vector<Map> models = read_nvm_models(path, image_size);
  if (models.empty()) throw FormatError::whole_file(path, "at least one model", "none");
  return std::move(models.front());
}

}  // namespace sppnet::synth::io
