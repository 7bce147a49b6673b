#include "synth/render/dataset_files.h"

#include <charconv>
#include <fstream>

#include "synth/core/format_error.h"

namespace sppnet::synth::render {

namespace {

void write_text(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out.write(text.data(), std::streamsize(text.size()));
  out.close();
  if (!out) throw FormatError::whole_file(path, "a file that can be written", "a write error");
}

std::string numbers(std::initializer_list<double> values) {
  std::string s;
  for (double v : values) s += " " + exact_number(v);
  return s;
}

}  // namespace

std::string exact_number(double v) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

void write_colmap_text_model(const std::string& dir, const Intrinsics& K, const std::vector<NamedPose>& images) {
  write_text(dir + "/cameras.txt", "# Camera list with one line of data per camera:\n"
                                   "#   CAMERA_ID, MODEL, WIDTH, HEIGHT, PARAMS[]\n"
                                   "# Number of cameras: 1\n"
                                   "1 PINHOLE " + std::to_string(K.width) + " " + std::to_string(K.height) +
                                       numbers({K.fx, K.fy, K.cx, K.cy}) + "\n");
  std::string text = "# Image list with two lines of data per image:\n"
                     "#   IMAGE_ID, QW, QX, QY, QZ, TX, TY, TZ, CAMERA_ID, NAME\n"
                     "#   POINTS2D[] as (X, Y, POINT3D_ID)\n"
                     "# Number of images: " + std::to_string(images.size()) + ", mean observations per image: 0\n";
  for (std::size_t i = 0; i < images.size(); ++i) {
    const Pose& p = images[i].pose;
    const Eigen::Vector3d t = p.translation();
    text += std::to_string(i + 1) + numbers({p.q.w(), p.q.x(), p.q.y(), p.q.z(), t.x(), t.y(), t.z()}) + " 1 " +
            images[i].name + "\n\n";  // the points2D line: empty, the renders carry no features
  }
  write_text(dir + "/images.txt", text);
  write_text(dir + "/points3D.txt", "# 3D point list with one line of data per point:\n"
                                    "#   POINT3D_ID, X, Y, Z, R, G, B, ERROR, TRACK[] as (IMAGE_ID, POINT2D_IDX)\n"
                                    "# Number of points: 0, mean track length: 0\n");
}

void write_cambridge_list(const std::string& path, const std::vector<NamedPose>& images) {
  std::string text = "Visual Landmark Dataset V1\nImageFile, Camera Position [X Y Z W P Q R]\n\n";
  for (const NamedPose& im : images) {
    const Pose& p = im.pose;
    text += im.name + numbers({p.c.x(), p.c.y(), p.c.z(), p.q.w(), p.q.x(), p.q.y(), p.q.z()}) + "\n";
  }
  write_text(path, text);
}

}  // namespace sppnet::synth::render
