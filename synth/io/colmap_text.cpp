// COLMAP's TEXT model: one camera per line; two lines per image (pose line, then the points2D line, which is
// empty for an image without features); one point per line. `#` lines are comments.
#include <limits>
#include <string>

#include "synth/core/conventions.h"
#include "synth/io/colmap_model.h"
#include "synth/io/text_lines.h"

namespace sppnet::synth::io {

namespace {

constexpr int64_t kU32Max = std::numeric_limits<uint32_t>::max();
constexpr int64_t kI64Max = std::numeric_limits<int64_t>::max();

std::vector<ColmapCamera> read_cameras(const std::string& path) {
  TextLines in(path);
  std::vector<ColmapCamera> out;
  std::string_view line;
  while (in.next_content(line)) {
    Tokens tok(in, line);
    ColmapCamera c;
    c.where = std::to_string(in.line_number());
    c.id = static_cast<uint32_t>(tok.integer("CAMERA_ID", 0, kU32Max));
    c.model = std::string(tok.word("the camera MODEL"));
    const int n = colmap_param_count(c.model);
    if (n < 0) tok.fail("a COLMAP camera model", quote_found(c.model));
    c.width = static_cast<uint64_t>(tok.integer("WIDTH", 1, kI64Max));
    c.height = static_cast<uint64_t>(tok.integer("HEIGHT", 1, kI64Max));
    if (static_cast<int>(tok.remaining()) != n) {
      tok.fail(std::to_string(n) + " parameters for " + c.model, std::to_string(tok.remaining()));
    }
    for (int i = 0; i < n; ++i) c.params.push_back(tok.number("a camera parameter"));
    out.push_back(std::move(c));
  }
  return out;
}

std::vector<ColmapImage> read_images(const std::string& path) {
  TextLines in(path);
  std::vector<ColmapImage> out;
  std::string_view line;
  while (in.next_content(line)) {
    Tokens tok(in, line);
    ColmapImage im;
    im.where = std::to_string(in.line_number());
    im.id = static_cast<uint32_t>(tok.integer("IMAGE_ID", 0, kU32Max));
    const auto q = tok.numbers<4>("the quaternion QW QX QY QZ");
    const auto t = tok.numbers<3>("the translation TX TY TZ");
    im.q = quaternion_wxyz(q[0], q[1], q[2], q[3]);
    im.t = Eigen::Vector3d(t[0], t[1], t[2]);
    im.camera_id = static_cast<uint32_t>(tok.integer("CAMERA_ID", 0, kU32Max));
    im.name = std::string(tok.image_name("the image NAME"));
    tok.expect_end("the image NAME");
    // The points line follows directly, blank or not; only end of file means it is missing.
    if (!in.next(line)) in.fail("the POINTS2D line of image " + std::to_string(im.id), "end of file");
    Tokens pts(in, line);
    if (pts.remaining() % 3 != 0) {
      pts.fail("POINTS2D as triples (X Y POINT3D_ID)", std::to_string(pts.remaining()) + " numbers");
    }
    while (!pts.empty()) {
      ColmapPoint2D p;
      const auto xy = pts.numbers<2>("a point2D X Y");
      p.x = xy[0];
      p.y = xy[1];
      p.point3d_id = pts.integer("POINT3D_ID (-1 when untriangulated)", -1, kI64Max);
      im.points2d.push_back(p);
    }
    out.push_back(std::move(im));
  }
  return out;
}

std::vector<ColmapPoint3D> read_points(const std::string& path) {
  TextLines in(path);
  std::vector<ColmapPoint3D> out;
  std::string_view line;
  while (in.next_content(line)) {
    Tokens tok(in, line);
    ColmapPoint3D p;
    p.where = std::to_string(in.line_number());
    p.id = static_cast<uint64_t>(tok.integer("POINT3D_ID", 0, kI64Max));
    const auto xyz = tok.numbers<3>("the position X Y Z");
    p.xyz = Eigen::Vector3d(xyz[0], xyz[1], xyz[2]);
    for (auto& ch : p.rgb) ch = static_cast<uint8_t>(tok.integer("a colour channel R G B", 0, 255));
    p.error = tok.number("ERROR");
    if (tok.remaining() % 2 != 0) {
      tok.fail("TRACK as pairs (IMAGE_ID POINT2D_IDX)", std::to_string(tok.remaining()) + " numbers");
    }
    while (!tok.empty()) {
      ColmapTrackElement e;
      e.image_id = static_cast<uint32_t>(tok.integer("a track IMAGE_ID", 0, kU32Max));
      e.point2d_idx = static_cast<uint32_t>(tok.integer("a track POINT2D_IDX", 0, kU32Max));
      p.track.push_back(e);
    }
    out.push_back(std::move(p));
  }
  return out;
}

}  // namespace

ColmapModel read_colmap_text(const std::string& dir) {
  ColmapModel m;
  m.cameras_file = dir + "/cameras.txt";
  m.images_file = dir + "/images.txt";
  m.points_file = dir + "/points3D.txt";
  m.cameras = read_cameras(m.cameras_file);
  m.images = read_images(m.images_file);
  m.points = read_points(m.points_file);
  return m;
}

}  // namespace sppnet::synth::io
