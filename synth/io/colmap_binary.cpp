// COLMAP's BINARY model, little endian throughout:
//   cameras.bin   u64 n, then n × (u32 camera_id, i32 model_id, u64 width, u64 height, f64 params[model])
//   images.bin    u64 n, then n × (u32 image_id, f64 qw qx qy qz, f64 tx ty tz, u32 camera_id, name NUL,
//                                 u64 m, m × (f64 x, f64 y, i64 point3D_id))
//   points3D.bin  u64 n, then n × (u64 point3D_id, f64 x y z, u8 r g b, f64 error,
//                                 u64 k, k × (u32 image_id, u32 point2D_idx))
#include <string>

#include "synth/core/conventions.h"
#include "synth/core/byte_reader.h"
#include "synth/core/format_error.h"
#include "synth/io/colmap_model.h"
#include "synth/io/dataset_names.h"

namespace sppnet::synth::io {

namespace {

// Every file is a u64 count of records, then the records. `read_one` reads one record's fields; the record's
// place ("image 3 of 10") names it in every error and in its `where`. `min_bytes` is the least a record takes, so a
// count the file cannot hold fails before anything is allocated.
template <class Record, class ReadOne>
std::vector<Record> read_records(const std::string& path, const char* kind, const char* plural, uint64_t min_bytes,
                                 ReadOne read_one) {
  ByteReader in(path);
  const uint64_t n = in.u64((std::string("the number of ") + plural).c_str());
  in.check_count(n, min_bytes, plural);
  std::vector<Record> out;
  out.reserve(n);
  for (uint64_t i = 0; i < n; ++i) {
    const std::string where = std::string(kind) + " " + std::to_string(i + 1) + " of " + std::to_string(n);
    in.set_record(where);
    Record r;
    r.where = where;
    read_one(in, r);
    out.push_back(std::move(r));
  }
  in.set_record("");
  in.expect_end(std::to_string(n) + " " + plural);
  return out;
}

std::vector<ColmapCamera> read_cameras(const std::string& path) {
  return read_records<ColmapCamera>(path, "camera", "cameras", 24, [](ByteReader& in, ColmapCamera& c) {
    c.id = in.u32("camera_id");
    const int32_t model_id = in.i32("model_id");
    c.model = colmap_model_name(model_id);
    if (c.model.empty()) in.fail("a COLMAP camera model id (0 to 10)", std::to_string(model_id));
    c.width = in.u64("width");
    c.height = in.u64("height");
    const int params = colmap_param_count(c.model);
    for (int k = 0; k < params; ++k) c.params.push_back(in.finite_f64("a camera parameter"));
  });
}

std::vector<ColmapImage> read_images(const std::string& path) {
  const uint64_t min_bytes = 4 + 7 * 8 + 4 + 1 + 8;
  return read_records<ColmapImage>(path, "image", "images", min_bytes, [](ByteReader& in, ColmapImage& im) {
    im.id = in.u32("image_id");
    double q[4], t[3];
    for (double& v : q) v = in.finite_f64("the quaternion qvec");
    for (double& v : t) v = in.finite_f64("the translation tvec");
    im.q = quaternion_wxyz(q[0], q[1], q[2], q[3]);
    im.t = Eigen::Vector3d(t[0], t[1], t[2]);
    im.camera_id = in.u32("camera_id");
    im.name = in.cstring("the image name");
    if (const std::string reason = outside_dataset_reason(im.name); !reason.empty()) {
      in.fail(kNameInsideDataset, quote_found(im.name) + ", " + reason);
    }
    const uint64_t m = in.u64("the number of points2D");
    in.check_count(m, 24, "points2D");
    im.points2d.resize(m);
    for (ColmapPoint2D& p : im.points2d) {
      p.x = in.finite_f64("a point2D x");
      p.y = in.finite_f64("a point2D y");
      p.point3d_id = in.i64("a point3D_id");
      if (p.point3d_id < -1) in.fail("a point3D_id of -1 or more", std::to_string(p.point3d_id));
    }
  });
}

std::vector<ColmapPoint3D> read_points(const std::string& path) {
  const uint64_t min_bytes = 8 + 3 * 8 + 3 + 8 + 8;
  return read_records<ColmapPoint3D>(path, "point", "points", min_bytes, [](ByteReader& in, ColmapPoint3D& p) {
    p.id = in.u64("point3D_id");
    for (int k = 0; k < 3; ++k) p.xyz[k] = in.finite_f64("the position xyz");
    for (auto& ch : p.rgb) ch = in.u8("the colour rgb");
    p.error = in.finite_f64("the reprojection error");
    const uint64_t k = in.u64("the track length");
    in.check_count(k, 8, "track elements");
    p.track.resize(k);
    for (ColmapTrackElement& e : p.track) {
      e.image_id = in.u32("a track image_id");
      e.point2d_idx = in.u32("a track point2D_idx");
    }
  });
}

}  // namespace

ColmapModel read_colmap_binary(const std::string& dir) {
  ColmapModel m;
  m.cameras_file = dir + "/cameras.bin";
  m.images_file = dir + "/images.bin";
  m.points_file = dir + "/points3D.bin";
  m.cameras = read_cameras(m.cameras_file);
  m.images = read_images(m.images_file);
  m.points = read_points(m.points_file);
  return m;
}

}  // namespace sppnet::synth::io
