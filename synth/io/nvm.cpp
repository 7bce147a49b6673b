#include "synth/io/nvm.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>
#include <unordered_map>

#include "synth/core/conventions.h"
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
  v.name = std::string(tok.image_name("the image name"));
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
  std::tie(K.k1, K.k2) = nvm_radial_to_k1k2(radial);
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
      // The measurement as written; its origin is settled once the whole file is read (settle_origin).
      Keypoint k;
      k.x = meas[0];
      k.y = meas[1];
      v.keypoints.push_back(k);
    }
    p.track.push_back(Observation{static_cast<uint32_t>(img), it->second});
  }
  m.points.push_back(std::move(p));
}

// The pixel a raw measurement denotes under a reading: VisualSFM's is relative to the principal point (the image
// centre or FixedK's, which read_camera put in cx, cy), COLMAP's export's is already a pixel.
Eigen::Vector2d pixel_under(NvmOrigin origin, const Keypoint& raw, const Intrinsics& K) {
  if (origin == NvmOrigin::corner) return {raw.x, raw.y};
  return nvm_measurement_to_pixel(raw.x, raw.y, Eigen::Vector2d(K.cx, K.cy));
}

double median_of(std::vector<double> v) {
  if (v.empty()) return std::numeric_limits<double>::quiet_NaN();
  const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  return *mid;
}

// Median distance between each raw measurement, read with `origin`, and its point projected by its camera.
double median_reprojection_px(const std::vector<Map>& models, NvmOrigin origin) {
  std::vector<double> d;
  for (const Map& m : models)
    for (const MapPoint& p : m.points)
      for (const Observation& o : p.track) {
        const View& v = m.views[o.view];
        if (const auto px = project(v.intrinsics, v.pose, p.xyz))
          d.push_back((*px - pixel_under(origin, v.keypoints[o.keypoint], v.intrinsics)).norm());
      }
  return median_of(std::move(d));
}

std::string px_text(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g px", v);
  return buf;
}

// Decides the file's origin (unless given), then moves every keypoint to our pixel convention.
NvmReading settle_origin(std::vector<Map>& models, NvmOrigin wanted, const std::string& path) {
  NvmReading r;
  bool negative = false;
  for (const Map& m : models)
    for (const View& v : m.views) {
      r.measurements += v.keypoints.size();
      for (const Keypoint& k : v.keypoints) negative = negative || k.x < 0 || k.y < 0;
    }
  if (wanted == NvmOrigin::corner && negative) {
    // Pixels from the corner are never negative: the file cannot be read so, whatever the option says.
    throw FormatError::whole_file(path, "measurements from the image corner (--nvm-origin corner: never negative)",
                                  "negative measurements (VisualSFM's, from the image centre: --nvm-origin centre)");
  }
  if (wanted != NvmOrigin::detect) {
    r.origin = wanted;
    r.reason = "given";
  } else if (negative) {
    // Pixels from the corner are never negative: only VisualSFM's centred measurements can be.
    r.origin = NvmOrigin::centre;
    r.reason = "negative measurements";
  } else {
    const double centre = median_reprojection_px(models, NvmOrigin::centre);
    const double corner = median_reprojection_px(models, NvmOrigin::corner);
    if (std::isnan(centre) || std::isnan(corner)) {
      r.origin = NvmOrigin::centre;  // nothing to compare: VisualSFM's convention, the format's own
      r.reason = "no point in front of its cameras to compare readings; VisualSFM's convention";
    } else {
      r.origin = corner < centre ? NvmOrigin::corner : NvmOrigin::centre;
      r.reason = "reprojection: " + px_text(corner < centre ? corner : centre) + " against " +
                 px_text(corner < centre ? centre : corner) + " read from the " +
                 (corner < centre ? "centre" : "corner");
    }
  }
  r.median_reprojection_px = median_reprojection_px(models, r.origin);
  for (Map& m : models)
    for (View& v : m.views)
      for (Keypoint& k : v.keypoints) {
        const Eigen::Vector2d px = pixel_under(r.origin, k, v.intrinsics);
        k.x = px.x();
        k.y = px.y();
      }
  return r;
}

}  // namespace

NvmOrigin parse_nvm_origin(const std::string& name) {
  if (name == "detect") return NvmOrigin::detect;
  if (name == "centre" || name == "center") return NvmOrigin::centre;
  if (name == "corner") return NvmOrigin::corner;
  throw std::invalid_argument("NVM measurement origin: expected detect, centre or corner, found '" + name + "'");
}

const char* nvm_origin_name(NvmOrigin origin) {
  switch (origin) {
    case NvmOrigin::detect: return "detect";
    case NvmOrigin::centre: return "centre";
    case NvmOrigin::corner: return "corner";
  }
  return "?";
}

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

std::vector<Map> read_nvm_models(const std::string& path, const ImageSizeFn& image_size, NvmOrigin origin,
                                 NvmReading* reading) {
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
  const NvmReading settled = settle_origin(models, origin, path);
  if (reading) *reading = settled;
  return models;
}

Map read_nvm(const std::string& path, const ImageSizeFn& image_size, NvmOrigin origin, NvmReading* reading) {
  std::vector<Map> models = read_nvm_models(path, image_size, origin, reading);
  if (models.empty()) throw FormatError::whole_file(path, "at least one model", "none");
  return std::move(models.front());
}

}  // namespace sppnet::synth::io
