#include "synth/io/map_store.h"

#include "synth/core/format_error.h"

namespace sppnet::synth {

namespace {
constexpr std::size_t kMinPointBytes = 3 * 8 + 3 + 4;
constexpr std::size_t kObservationBytes = 8;
}  // namespace

void write_map_points(const std::string& path, const std::vector<MapPoint>& points) {
  ByteWriter out = begin_checked_file(kMapFileKind);
  out.u64(points.size());
  for (const MapPoint& p : points) {
    for (double x : {p.xyz.x(), p.xyz.y(), p.xyz.z()}) out.f64(x);
    for (uint8_t ch : p.rgb) out.u8(ch);
    out.u32(static_cast<uint32_t>(p.track.size()));
    for (const Observation& o : p.track) {
      out.u32(o.view);
      out.u32(o.keypoint);
    }
  }
  finish_checked_file(out, path);
}

std::vector<MapPoint> read_map_points(const std::string& path) {
  ByteReader in = open_checked_file(path, kMapFileKind);
  const uint64_t count = in.u64("the point count");
  in.check_count(count, kMinPointBytes, "points");
  std::vector<MapPoint> points(count);
  for (uint64_t i = 0; i < count; ++i) {
    in.set_record("point " + std::to_string(i + 1) + " of " + std::to_string(count));
    MapPoint& p = points[i];
    double xyz[3];
    for (double& x : xyz) x = in.finite_f64("the point position");
    p.xyz = Eigen::Vector3d(xyz[0], xyz[1], xyz[2]);
    for (uint8_t& ch : p.rgb) ch = in.u8("a colour channel");
    const uint32_t length = in.u32("the track length");
    in.check_count(length, kObservationBytes, "observations");
    p.track.resize(length);
    for (Observation& o : p.track) {
      o.view = in.u32("an observation's view");
      o.keypoint = in.u32("an observation's keypoint");
    }
  }
  in.set_record("");
  in.expect_end(std::to_string(count) + " points");
  return points;
}

void check_map_references(const std::vector<MapPoint>& points, const std::vector<View>& views,
                          const std::string& path) {
  for (std::size_t i = 0; i < points.size(); ++i) {
    for (const Observation& o : points[i].track) {
      const std::string record = "point " + std::to_string(i + 1) + " of " + std::to_string(points.size());
      if (o.view >= views.size()) {
        throw FormatError::at_record(path, record, "view indices below " + std::to_string(views.size()),
                                     std::to_string(o.view));
      }
      if (o.keypoint >= views[o.view].keypoints.size()) {
        throw FormatError::at_record(path, record,
                                     "keypoint indices below " + std::to_string(views[o.view].keypoints.size()) +
                                         " for view " + std::to_string(o.view),
                                     std::to_string(o.keypoint));
      }
    }
  }
}

}  // namespace sppnet::synth
