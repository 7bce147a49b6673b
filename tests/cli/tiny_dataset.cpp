#include "tiny_dataset.h"

#include <cstdio>
#include <filesystem>
#include <fstream>

#include <opencv2/imgcodecs.hpp>

#include "tests/support/colmap_writer.h"
#include "tests/support/synthetic_image.h"
#include "synth/sfm/sift.h"

namespace sppnet::test {

namespace {
std::string fmt(double v) { return exact_text(v); }
constexpr double kFocal = 300;
}  // namespace

TinyDataset::TinyDataset(const std::string& dir) : root(dir) {
  std::filesystem::create_directories(std::filesystem::path(dir) / "seq1");
  for (int i = 0; i < kImages; ++i) {
    names.push_back("seq1/frame0000" + std::to_string(i + 1) + ".png");
    const cv::Mat img = synthetic_image(kWidth, kHeight, 100 + static_cast<unsigned>(i));
    cv::imwrite((std::filesystem::path(dir) / names.back()).string(), img);
    keypoints.push_back(synth::extract_sift(img, synth::SiftOptions{}));
    poses.push_back(synth::Pose::from_qc(Eigen::Quaterniond(Eigen::AngleAxisd(0.1 * i, Eigen::Vector3d::UnitY())),
                                         Eigen::Vector3d(0.5 * i, 0, 0)));
  }
}

namespace {
// A COLMAP text model of the first names.size() frames (all of them see every point).
void write_colmap_model(const TinyDataset& d, const std::vector<std::string>& names, const std::string& model_dir) {
  constexpr int kWidth = TinyDataset::kWidth, kHeight = TinyDataset::kHeight;
  const int images = static_cast<int>(names.size());
  constexpr int kPoints = TinyDataset::kPoints;
  const auto& poses = d.poses;
  auto measurement = [&](int i, int j) { return d.measurement(i, j); };
  std::filesystem::create_directories(model_dir);
  synth::io::ColmapModel m;
  m.cameras.push_back({1, "PINHOLE", kWidth, kHeight, {kFocal, kFocal, kWidth / 2.0, kHeight / 2.0}, ""});
  for (int i = 0; i < images; ++i) {
    synth::io::ColmapImage im;
    im.id = static_cast<uint32_t>(i + 1);
    im.q = poses[i].q;
    im.t = poses[i].translation();
    im.camera_id = 1;
    im.name = names[i];
    for (int j = 0; j < kPoints; ++j) im.points2d.push_back({measurement(i, j).x, measurement(i, j).y, j + 1});
    m.images.push_back(im);
  }
  for (int j = 0; j < kPoints; ++j) {
    synth::io::ColmapPoint3D p;
    p.id = static_cast<uint64_t>(j + 1);
    p.xyz = Eigen::Vector3d(0.1 * j, -0.05 * j, 5);
    for (int i = 0; i < images; ++i) p.track.push_back({static_cast<uint32_t>(i + 1), static_cast<uint32_t>(j)});
    m.points.push_back(p);
  }
  test::write_colmap_text(m, model_dir);
}
}  // namespace

void TinyDataset::write_colmap_text(const std::string& model_dir) const { write_colmap_model(*this, names, model_dir); }

std::string TinyDataset::seven_scenes_name(int image) {
  return image < 2 ? "seq-01/frame-00000" + std::to_string(image) + ".color.png" : "seq-02/frame-000000.color.png";
}

void TinyDataset::write_seven_scenes(const std::string& model_dir, bool training_frames_only) const {
  namespace fs = std::filesystem;
  const fs::path dir(root);
  std::ofstream(dir / "TrainSplit.txt") << "sequence1\n";
  std::ofstream(dir / "TestSplit.txt") << "sequence2\n";
  fs::create_directories(dir / "seq-01");
  fs::create_directories(dir / "seq-02");
  std::vector<std::string> seven;
  for (int i = 0; i < kImages; ++i) {
    seven.push_back(seven_scenes_name(i));
    fs::copy_file(dir / names[i], dir / seven.back(), fs::copy_options::overwrite_existing);
    const std::string pose = seven.back().substr(0, seven.back().size() - 10) + ".pose.txt";
    std::ofstream out(dir / pose);
    const Eigen::Matrix4d T = poses[i].camera_to_world();
    for (int r = 0; r < 4; ++r) out << fmt(T(r, 0)) << "\t" << fmt(T(r, 1)) << "\t" << fmt(T(r, 2)) << "\t" << fmt(T(r, 3)) << "\t\n";
  }
  if (training_frames_only) seven.pop_back();
  write_colmap_model(*this, seven, model_dir);
}

void TinyDataset::write_nvm(const std::string& path, const std::string& extension) const {
  std::ofstream out(path);
  out << "NVM_V3\n\n" << kImages << "\n";
  for (int i = 0; i < kImages; ++i) {
    const synth::Pose& p = poses[i];
    const std::string name = names[i].substr(0, names[i].size() - 4) + extension;
    out << name << " " << fmt(kFocal) << " " << fmt(p.q.w()) << " " << fmt(p.q.x()) << " " << fmt(p.q.y()) << " "
        << fmt(p.q.z()) << " " << fmt(p.c.x()) << " " << fmt(p.c.y()) << " " << fmt(p.c.z()) << " 0 0\n";
  }
  out << kPoints << "\n";
  for (int j = 0; j < kPoints; ++j) {
    out << fmt(0.1 * j) << " " << fmt(-0.05 * j) << " 5 10 20 30 " << kImages;
    // NVM measurements are relative to the image centre.
    for (int i = 0; i < kImages; ++i) {
      out << " " << i << " " << j << " " << fmt(measurement(i, j).x - kWidth / 2.0) << " "
          << fmt(measurement(i, j).y - kHeight / 2.0);
    }
    out << "\n";
  }
  out << "\n0\n";
}

void TinyDataset::write_cambridge(const std::string& scene_dir) const {
  write_nvm((std::filesystem::path(scene_dir) / "reconstruction.nvm").string(), ".jpg");
  auto list = [&](const std::string& file, int first, int last) {
    std::ofstream out(std::filesystem::path(scene_dir) / file);
    out << "Visual Landmark Dataset V1\nImageFile, Camera Position [X Y Z W P Q R]\n\n";
    for (int i = first; i < last; ++i) {
      const synth::Pose& p = poses[i];
      out << names[i] << " " << fmt(p.c.x()) << " " << fmt(p.c.y()) << " " << fmt(p.c.z()) << " " << fmt(p.q.w())
          << " " << fmt(p.q.x()) << " " << fmt(p.q.y()) << " " << fmt(p.q.z()) << "\n";
    }
  };
  list("dataset_train.txt", 0, 2);
  list("dataset_test.txt", 2, 3);
}

}  // namespace sppnet::test
