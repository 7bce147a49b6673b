#include "tests/support/colmap_writer.h"

#include <cstdio>
#include <cstring>
#include <fstream>

namespace sppnet::test {

std::string exact_text(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

namespace {

std::string fmt(double v) { return exact_text(v); }

int32_t model_id(const std::string& name) {
  for (int32_t id = 0; id < 16; ++id) {
    if (synth::io::colmap_model_name(id) == name) return id;
  }
  return -1;
}

class LittleEndian {
 public:
  explicit LittleEndian(const std::string& path) : out_(path, std::ios::binary) {}
  void u(uint64_t v, int bytes) {
    for (int i = 0; i < bytes; ++i) out_.put(static_cast<char>((v >> (8 * i)) & 0xff));
  }
  void d(double v) {
    uint64_t bits;
    static_assert(sizeof bits == sizeof v);
    std::memcpy(&bits, &v, sizeof v);
    u(bits, 8);
  }
  void s(const std::string& str) {
    out_.write(str.data(), static_cast<std::streamsize>(str.size()));
    out_.put('\0');
  }

 private:
  std::ofstream out_;
};

}  // namespace

void write_colmap_text(const synth::io::ColmapModel& m, const std::string& dir) {
  std::ofstream cams(dir + "/cameras.txt");
  cams << "# Camera list with one line of data per camera:\n#   CAMERA_ID, MODEL, WIDTH, HEIGHT, PARAMS[]\n"
       << "# Number of cameras: " << m.cameras.size() << "\n";
  for (const auto& c : m.cameras) {
    cams << c.id << " " << c.model << " " << c.width << " " << c.height;
    for (double p : c.params) cams << " " << fmt(p);
    cams << "\n";
  }
  std::ofstream ims(dir + "/images.txt");
  ims << "# Image list with two lines of data per image:\n"
      << "#   IMAGE_ID, QW, QX, QY, QZ, TX, TY, TZ, CAMERA_ID, NAME\n#   POINTS2D[] as (X, Y, POINT3D_ID)\n"
      << "# Number of images: " << m.images.size() << ", mean observations per image: 1\n";
  for (const auto& im : m.images) {
    ims << im.id << " " << fmt(im.q.w()) << " " << fmt(im.q.x()) << " " << fmt(im.q.y()) << " " << fmt(im.q.z())
        << " " << fmt(im.t.x()) << " " << fmt(im.t.y()) << " " << fmt(im.t.z()) << " " << im.camera_id << " "
        << im.name << "\n";
    for (std::size_t i = 0; i < im.points2d.size(); ++i) {
      const auto& p = im.points2d[i];
      ims << (i ? " " : "") << fmt(p.x) << " " << fmt(p.y) << " " << p.point3d_id;
    }
    ims << "\n";
  }
  std::ofstream pts(dir + "/points3D.txt");
  pts << "# 3D point list with one line of data per point:\n"
      << "#   POINT3D_ID, X, Y, Z, R, G, B, ERROR, TRACK[] as (IMAGE_ID, POINT2D_IDX)\n"
      << "# Number of points: " << m.points.size() << ", mean track length: 2\n";
  for (const auto& p : m.points) {
    pts << p.id << " " << fmt(p.xyz.x()) << " " << fmt(p.xyz.y()) << " " << fmt(p.xyz.z()) << " " << int(p.rgb[0])
        << " " << int(p.rgb[1]) << " " << int(p.rgb[2]) << " " << fmt(p.error);
    for (const auto& e : p.track) pts << " " << e.image_id << " " << e.point2d_idx;
    pts << "\n";
  }
}

void write_colmap_binary(const synth::io::ColmapModel& m, const std::string& dir) {
  LittleEndian cams(dir + "/cameras.bin");
  cams.u(m.cameras.size(), 8);
  for (const auto& c : m.cameras) {
    cams.u(c.id, 4);
    cams.u(static_cast<uint32_t>(model_id(c.model)), 4);
    cams.u(c.width, 8);
    cams.u(c.height, 8);
    for (double p : c.params) cams.d(p);
  }
  LittleEndian ims(dir + "/images.bin");
  ims.u(m.images.size(), 8);
  for (const auto& im : m.images) {
    ims.u(im.id, 4);
    for (double v : {im.q.w(), im.q.x(), im.q.y(), im.q.z(), im.t.x(), im.t.y(), im.t.z()}) ims.d(v);
    ims.u(im.camera_id, 4);
    ims.s(im.name);
    ims.u(im.points2d.size(), 8);
    for (const auto& p : im.points2d) {
      ims.d(p.x);
      ims.d(p.y);
      ims.u(static_cast<uint64_t>(p.point3d_id), 8);
    }
  }
  LittleEndian pts(dir + "/points3D.bin");
  pts.u(m.points.size(), 8);
  for (const auto& p : m.points) {
    pts.u(p.id, 8);
    for (int k = 0; k < 3; ++k) pts.d(p.xyz[k]);
    for (uint8_t ch : p.rgb) pts.u(ch, 1);
    pts.d(p.error);
    pts.u(p.track.size(), 8);
    for (const auto& e : p.track) {
      pts.u(e.image_id, 4);
      pts.u(e.point2d_idx, 4);
    }
  }
}

synth::io::ColmapModel small_colmap_model() {
  using synth::io::ColmapCamera;
  using synth::io::ColmapImage;
  using synth::io::ColmapPoint3D;
  synth::io::ColmapModel m;
  m.cameras.push_back(ColmapCamera{7, "RADIAL", 640, 480, {512.25, 320.5, 239.75, -0.0125, 0.003}, ""});
  m.cameras.push_back(ColmapCamera{2, "PINHOLE", 800, 600, {600.5, 601.25, 400.125, 299.875}, ""});
  const Eigen::Quaterniond q1(Eigen::AngleAxisd(0.3, Eigen::Vector3d(0.1, 1, 0.2).normalized()));
  const Eigen::Quaterniond q2(Eigen::AngleAxisd(-0.2, Eigen::Vector3d(1, 0.3, 0).normalized()));
  ColmapImage a{5, q1, {0.1, -0.2, 1.5}, 7, "images/a.jpg", {{10.5, 20.25, 11}, {30, 40, -1}, {50.75, 60.5, 3}}, ""};
  ColmapImage b{1, q2, {-0.3, 0.4, 2.0}, 2, "images/b.jpg", {{100.5, 200.5, 3}, {300.25, 400.125, 11}, {1, 2, 40}}, ""};
  ColmapImage c{9, Eigen::Quaterniond::Identity(), {0, 0, 0}, 2, "images/c.jpg", {}, ""};
  m.images = {a, b, c};
  m.points.push_back(ColmapPoint3D{11, {0.5, -0.25, 4.0}, {255, 0, 17}, 0.75, {{5, 0}, {1, 1}}, ""});
  m.points.push_back(ColmapPoint3D{3, {-1.5, 0.125, 6.5}, {1, 2, 3}, 1.25, {{1, 0}, {5, 2}}, ""});
  m.points.push_back(ColmapPoint3D{40, {2.0, 1.0, 9.0}, {9, 8, 7}, 0.5, {{1, 2}}, ""});
  return m;
}

}  // namespace sppnet::test
