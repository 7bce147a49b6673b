#include "synth/render/trajectory.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>
#include <stdexcept>

#include "synth/core/format_error.h"

namespace sppnet::synth::render {

namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kDeg = kPi / 180;

// Phases of the jitter's sines: the only randomness of a path, so a seed fixes it.
struct Phases {
  double v[8];
  Phases(uint64_t seed, uint64_t stream) {
    std::mt19937_64 rng(seed * 0x9E3779B97F4A7C15ull + stream);
    for (double& p : v) p = double(rng() >> 11) * 0x1p-53 * 2 * kPi;
  }
};

// A smooth periodic wobble in [−1, 1] of the path parameter θ.
double wobble(double theta, int f1, int f2, double p1, double p2) {
  return 0.6 * std::sin(f1 * theta + p1) + 0.4 * std::sin(f2 * theta + p2);
}

// θ of `frames` points spaced equally by arc length along the ellipse, starting at arc fraction `start` (0..1).
std::vector<double> equal_arc_angles(const Eigen::Vector2d& radii, int frames, double start) {
  constexpr int kSteps = 4096;
  std::vector<double> arc(kSteps + 1, 0);
  for (int i = 1; i <= kSteps; ++i) {
    const double a = 2 * kPi * (i - 0.5) / kSteps;
    arc[std::size_t(i)] = arc[std::size_t(i - 1)] + std::hypot(radii.x() * std::sin(a), radii.y() * std::cos(a)) * 2 * kPi / kSteps;
  }
  std::vector<double> out;
  std::size_t j = 0;
  for (int k = 0; k < frames; ++k) {
    const double target = std::fmod(start + double(k) / frames, 1.0) * arc.back();
    j = std::size_t(std::lower_bound(arc.begin(), arc.end(), target) - arc.begin());
    if (j == 0) j = 1;
    const double f = (target - arc[j - 1]) / std::max(1e-12, arc[j] - arc[j - 1]);
    out.push_back(2 * kPi * (double(j - 1) + f) / kSteps);
  }
  return out;
}

// The path: the ellipse moved `inward` towards its centre along its normal, turned `turn` radians.
std::vector<Pose> loop_poses(const TrainPath& path, double inward, double turn, int frames, double start,
                             const Phases& ph) {
  if (frames < 1) throw std::invalid_argument("a camera path needs at least one frame, not " + std::to_string(frames));
  std::vector<Pose> poses;
  for (double theta : equal_arc_angles(path.radii, frames, start)) {
    const double a = path.radii.x(), b = path.radii.y();
    const Eigen::Vector2d on(a * std::cos(theta), b * std::sin(theta));
    const Eigen::Vector2d normal = Eigen::Vector2d(b * std::cos(theta), a * std::sin(theta)).normalized();
    const double side = path.jitter * wobble(theta, 2, 5, ph.v[0], ph.v[1]);
    const double up = 0.5 * path.jitter * wobble(theta, 3, 7, ph.v[2], ph.v[3]);
    const Eigen::Vector2d xy = path.center + on + (side - inward) * normal;
    const double yaw = std::atan2(normal.y(), normal.x()) + turn + path.sway_deg * kDeg * wobble(theta, 3, 4, ph.v[4], ph.v[5]);
    const double pitch = path.pitch_deg * kDeg + 1.5 * kDeg * std::sin(4 * theta + ph.v[6]);
    const double roll = 1.0 * kDeg * std::sin(3 * theta + ph.v[7]);
    poses.push_back(look_pose(Eigen::Vector3d(xy.x(), xy.y(), path.height + up), yaw, pitch, roll));
  }
  return poses;
}

}  // namespace

Pose look_pose(const Eigen::Vector3d& centre, double yaw, double pitch, double roll) {
  const Eigen::Vector3d forward(std::cos(pitch) * std::cos(yaw), std::cos(pitch) * std::sin(yaw), std::sin(pitch));
  const Eigen::Vector3d right0 = forward.cross(Eigen::Vector3d::UnitZ()).normalized();
  const Eigen::Vector3d down0 = forward.cross(right0);
  // Roll turns the image clockwise about the viewing direction.
  const Eigen::Vector3d right = std::cos(roll) * right0 + std::sin(roll) * down0;
  const Eigen::Vector3d down = forward.cross(right);
  Eigen::Matrix3d R;  // world → camera: its rows are the camera's axes in the world
  R.row(0) = right.transpose();
  R.row(1) = down.transpose();
  R.row(2) = forward.transpose();
  Pose p;
  p.q = Eigen::Quaterniond(R).normalized();
  if (p.q.w() < 0) p.q.coeffs() *= -1;  // one sign for files and comparisons
  p.c = centre;
  return p;
}

std::vector<Pose> train_poses(const SceneDescription& scene, int frames, uint64_t seed) {
  return loop_poses(scene.train_path, 0, 0, frames, 0, Phases(seed, 1));
}

std::vector<Pose> test_poses(const SceneDescription& scene, int frames, uint64_t seed) {
  // Start half a step along, so no test frame sits beside a training frame's parameter by construction either.
  return loop_poses(scene.train_path, scene.test_path.offset, scene.test_path.turn_deg * kDeg, frames,
                    0.5 / frames, Phases(seed, 2));
}

void check_clearance(const SceneDescription& scene, const std::vector<Pose>& poses, const std::string& path_name) {
  for (std::size_t i = 0; i < poses.size(); ++i) {
    const Eigen::Vector3d& c = poses[i].c;
    const std::string where = path_name + " frame " + std::to_string(i);
    for (const Solid& s : scene.solids) {
      if (s.contains(c)) {
        throw FormatError::at_record(scene.source, where, "cameras outside every solid box", "one inside \"" + s.name + "\"");
      }
    }
    for (const Surface& s : scene.surfaces) {
      const double d = s.distance_to(c);
      if (d < scene.clearance) {
        throw FormatError::at_record(scene.source, where,
                                     "cameras at least " + std::to_string(scene.clearance) + " m from every surface",
                                     std::to_string(d) + " m from \"" + s.name + "\"");
      }
    }
  }
}

}  // namespace sppnet::synth::render
