#include "known_pose_scene.h"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <stdexcept>

#include <Eigen/Geometry>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "tests/support/colmap_writer.h"
#include "tests/support/mapping_fixture.h"

namespace sppnet::test {

namespace fs = std::filesystem;

double TexturedPlane::distance(const Eigen::Vector3d& X) const {
  // du and dv are orthogonal, so clamping each coordinate finds the nearest point of the rectangle.
  const Eigen::Vector3d d = X - origin;
  const double u = std::clamp(d.dot(du) / du.squaredNorm(), 0.0, double(width));
  const double v = std::clamp(d.dot(dv) / dv.squaredNorm(), 0.0, double(height));
  return (X - (origin + u * du + v * dv)).norm();
}

namespace {

// Noise at two scales under discs and bars of random colour: texture that does not repeat, so SIFT finds
// distinctive features everywhere on it.
cv::Mat make_texture(int width, int height, uint64_t seed) {
  cv::RNG rng(seed);
  cv::Mat coarse(std::max(2, height / 12), std::max(2, width / 12), CV_8UC3), fine(height, width, CV_8UC3);
  rng.fill(coarse, cv::RNG::UNIFORM, 0, 256);
  rng.fill(fine, cv::RNG::UNIFORM, 0, 256);
  cv::resize(coarse, coarse, {width, height}, 0, 0, cv::INTER_CUBIC);
  cv::GaussianBlur(fine, fine, {0, 0}, 1.2);
  cv::Mat texture;
  cv::addWeighted(coarse, 0.55, fine, 0.45, 0, texture);
  for (int i = 0; i < width * height / 2500; ++i) {
    const cv::Scalar colour(rng.uniform(0, 256), rng.uniform(0, 256), rng.uniform(0, 256));
    const cv::Point at(rng.uniform(0, width), rng.uniform(0, height));
    const int size = rng.uniform(3, 22);
    if (i % 2) {
      cv::circle(texture, at, size, colour, cv::FILLED, cv::LINE_AA);
    } else {
      cv::rectangle(texture, at, at + cv::Point(size, rng.uniform(3, 22)), colour, cv::FILLED, cv::LINE_AA);
    }
  }
  return texture;
}

TexturedPlane rectangle(const Eigen::Vector3d& corner, const Eigen::Vector3d& right, const Eigen::Vector3d& down,
                        int width, int height) {
  return {corner, right / width, down / height, width, height};
}


cv::Mat render(const std::vector<TexturedPlane>& planes, const std::vector<cv::Mat>& textures, const synth::Pose& pose,
               const synth::Intrinsics& camera, uint64_t noise_seed) {
  Eigen::Matrix3d K;
  K << camera.fx, 0, camera.cx, 0, camera.fy, camera.cy, 0, 0, 1;
  // OpenCV puts pixel centres at integers, we put them at +0.5: shift into and out of our convention.
  Eigen::Matrix3d to_ours = Eigen::Matrix3d::Identity(), to_opencv = Eigen::Matrix3d::Identity();
  to_ours.col(2) << 0.5, 0.5, 1;
  to_opencv.col(2) << -0.5, -0.5, 1;
  const Eigen::Matrix3d R = pose.rotation();
  const Eigen::Vector3d t = pose.translation();
  cv::Mat image(camera.height, camera.width, CV_8UC3, cv::Scalar(96, 112, 128));
  for (std::size_t p = 0; p < planes.size(); ++p) {  // back to front
    Eigen::Matrix3d m;
    m.col(0) = R * planes[p].du;
    m.col(1) = R * planes[p].dv;
    m.col(2) = R * planes[p].origin + t;
    const Eigen::Matrix3d h = to_opencv * K * m * to_ours;
    cv::Mat hcv(3, 3, CV_64F);
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) hcv.at<double>(r, c) = h(r, c);
    }
    cv::Mat warped, mask;
    cv::warpPerspective(textures[p], warped, hcv, image.size(), cv::INTER_LINEAR, cv::BORDER_CONSTANT);
    cv::warpPerspective(cv::Mat(textures[p].size(), CV_8U, cv::Scalar(255)), mask, hcv, image.size(),
                        cv::INTER_NEAREST, cv::BORDER_CONSTANT);
    warped.copyTo(image, mask);
  }
  cv::Mat noise(image.size(), CV_16SC3), out;
  cv::RNG(noise_seed).fill(noise, cv::RNG::NORMAL, 0, 1.5);
  image.convertTo(out, CV_16SC3);
  out += noise;
  out.convertTo(image, CV_8UC3);
  return image;
}

std::string frame_name(const char* split, int i) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "images/%s/frame-%05d.png", split, i);
  return buf;
}

void write_list(const std::string& path, const std::vector<std::string>& names, const std::vector<synth::Pose>& poses) {
  std::ofstream out(path);
  out << "Visual Landmark Dataset V1\nImageFile, Camera Position [X Y Z W P Q R]\n\n";
  for (std::size_t i = 0; i < names.size(); ++i) {
    const synth::Pose& p = poses[i];
    out << names[i] << " " << exact_text(p.c.x()) << " " << exact_text(p.c.y()) << " " << exact_text(p.c.z()) << " "
        << exact_text(p.q.w()) << " " << exact_text(p.q.x()) << " " << exact_text(p.q.y()) << " "
        << exact_text(p.q.z()) << "\n";
  }
}

}  // namespace

std::string KnownPoseScene::train_name(int i) { return frame_name("train", i); }
std::string KnownPoseScene::test_name(int i) { return frame_name("test", i); }

double KnownPoseScene::distance_to_scene(const Eigen::Vector3d& X) const {
  double best = std::numeric_limits<double>::infinity();
  for (const TexturedPlane& p : planes) best = std::min(best, p.distance(X));
  return best;
}

KnownPoseScene::KnownPoseScene(const std::string& dir, int train, int test) : root(dir) {
  camera.width = kWidth;
  camera.height = kHeight;
  camera.fx = camera.fy = kFocal;
  camera.cx = kWidth / 2.0;
  camera.cy = kHeight / 2.0;
  // Back to front: a wall, the floor before it, two panels standing in the room (x right, y down, z forward).
  planes.push_back(rectangle({-8, -4, 10}, {16, 0, 0}, {0, 5.5, 0}, 1280, 440));
  planes.push_back(rectangle({-8, 1.5, 10}, {16, 0, 0}, {0, 0, -7}, 1280, 560));
  planes.push_back(rectangle({-3, -1.8, 6.5}, {2.4, 0, 0}, {0, 2.8, 0}, 480, 560));
  planes.push_back(rectangle({0.9, -1.2, 5}, {1.6, 0, 0}, {0, 2.2, 0}, 400, 550));
  std::vector<cv::Mat> textures;
  for (std::size_t p = 0; p < planes.size(); ++p) textures.push_back(make_texture(planes[p].width, planes[p].height, 11 + p));

  for (int i = 0; i < train; ++i) {
    const double s = train > 1 ? double(i) / (train - 1) - 0.5 : 0;  // −0.5 … 0.5
    train_poses.push_back(look_at({2.4 * s, 0.1 * s, 0.2 * s * s}, {0, 0, 8}));
  }
  for (int i = 0; i < test; ++i) {
    const double s = test > 1 ? double(i) / (test - 1) - 0.5 : 0;
    test_poses.push_back(look_at({1.6 * s + 0.2, -0.3, 0.6}, {0.8 * s, 0.4, 8}));  // off the path, turned
  }

  fs::create_directories(fs::path(dir) / "images/train");
  fs::create_directories(fs::path(dir) / "images/test");
  fs::create_directories(fs::path(dir) / "sparse");
  synth::io::ColmapModel model;
  synth::io::ColmapCamera cam;
  cam.id = 1;
  cam.model = "PINHOLE";
  cam.width = kWidth;
  cam.height = kHeight;
  cam.params = {camera.fx, camera.fy, camera.cx, camera.cy};
  model.cameras.push_back(cam);
  std::vector<std::string> train_names, test_names;
  auto add = [&](const std::string& name, const synth::Pose& pose, uint64_t seed) {
    if (!cv::imwrite((fs::path(dir) / name).string(), render(planes, textures, pose, camera, seed))) {
      throw std::runtime_error("cannot write " + name);
    }
    synth::io::ColmapImage im;
    im.id = static_cast<uint32_t>(model.images.size() + 1);
    im.q = pose.q;
    im.t = pose.translation();
    im.camera_id = 1;
    im.name = name.substr(std::string("images/").size());
    model.images.push_back(im);
  };
  for (int i = 0; i < train; ++i) {
    train_names.push_back(train_name(i));
    add(train_names.back(), train_poses[i], 100 + i);
  }
  for (int i = 0; i < test; ++i) {
    test_names.push_back(test_name(i));
    add(test_names.back(), test_poses[i], 200 + i);
  }
  write_colmap_text(model, (fs::path(dir) / "sparse").string());
  write_list((fs::path(dir) / "dataset_train.txt").string(), train_names, train_poses);
  write_list((fs::path(dir) / "dataset_test.txt").string(), test_names, test_poses);
  std::ofstream((fs::path(dir) / "render.json").string()) << "{\"kind\": \"indoor\", \"metres_per_unit\": 0.5}\n";
}

void write_colmap_model(const KnownPoseScene& scene, const synth::Workspace& mapped, const std::string& model_dir,
                        const std::vector<synth::View>& views, bool with_points) {
  synth::io::ColmapModel m;
  synth::io::ColmapCamera cam;
  cam.id = 1;
  cam.model = "PINHOLE";
  cam.width = KnownPoseScene::kWidth;
  cam.height = KnownPoseScene::kHeight;
  cam.params = {scene.camera.fx, scene.camera.fy, scene.camera.cx, scene.camera.cy};
  m.cameras.push_back(cam);
  for (std::size_t i = 0; i < views.size(); ++i) {
    synth::io::ColmapImage im;
    im.id = static_cast<uint32_t>(i + 1);
    im.q = views[i].pose.q;
    im.t = views[i].pose.translation();
    im.camera_id = 1;
    im.name = views[i].name.substr(std::string("images/").size());
    if (with_points) {
      for (const synth::Keypoint& k : views[i].keypoints) im.points2d.push_back({k.x, k.y, -1});
    }
    m.images.push_back(im);
  }
  if (with_points) {
    for (std::size_t j = 0; j < mapped.map.points.size(); ++j) {
      synth::io::ColmapPoint3D p;
      p.id = j + 1;
      p.xyz = mapped.map.points[j].xyz;
      for (const synth::Observation& o : mapped.map.points[j].track) {
        m.images[o.view].points2d[o.keypoint].point3d_id = static_cast<int64_t>(j + 1);
        p.track.push_back({o.view + 1, o.keypoint});
      }
      m.points.push_back(p);
    }
  }
  std::filesystem::create_directories(model_dir);
  write_colmap_text(m, model_dir);
}

}  // namespace sppnet::test
