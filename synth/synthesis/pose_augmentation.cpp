#include "synth/synthesis/pose_augmentation.h"

#include <cmath>
#include <random>
#include <stdexcept>

namespace sppnet::synth {

namespace {

uint64_t splitmix(uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

double uniform(std::mt19937_64& rng, double lo, double hi) {
  // From the raw 53 bits, not std::uniform_real_distribution, whose algorithm differs between libraries.
  return lo + (hi - lo) * double(rng() >> 11) * 0x1.0p-53;
}

// A candidate turns in place: the new world→camera rotation is R·Rot(axis, −angle), i.e. the camera's frame is
// turned by +angle about the world axis.
Pose turned(const Pose& p, const Eigen::Vector3d& axis, double angle_rad) {
  Pose out;
  out.c = p.c;
  const Eigen::Quaterniond turn(Eigen::AngleAxisd(angle_rad, axis.normalized()));
  out.q = (p.q * turn.conjugate()).normalized();
  return out;
}

}  // namespace

uint64_t candidate_seed(uint64_t seed, uint32_t view, uint32_t k) {
  return splitmix(splitmix(seed ^ 0x5851F42D4C957F2Dull) ^ (uint64_t(view) << 32 | k));
}

Eigen::Vector3d mean_camera_up(const std::vector<View>& views) {
  Eigen::Vector3d up = Eigen::Vector3d::Zero();
  for (const View& v : views) up += -(v.pose.rotation().transpose() * Eigen::Vector3d::UnitY());
  return up.norm() > 0 ? Eigen::Vector3d(up.normalized()) : Eigen::Vector3d::UnitZ();
}

Plane ground_plane(const std::vector<View>& views, double metres_per_unit) {
  std::vector<Eigen::Vector3d> centres;
  for (const View& v : views) centres.push_back(v.pose.c);
  return fit_plane_robust(centres, 0.5 / metres_per_unit, mean_camera_up(views));
}

std::vector<Candidate> augment_poses(const std::vector<View>& views, const AugmentationOptions& o,
                                     double metres_per_unit, uint64_t seed) {
  if (views.empty()) throw std::invalid_argument("pose augmentation: expected training views, found none");
  const double shift = o.shift_m / metres_per_unit;
  const double turn = o.turn_deg * M_PI / 180.0;
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ(), e1 = Eigen::Vector3d::UnitX(), e2 = Eigen::Vector3d::UnitY();
  if (o.outdoor) {
    normal = ground_plane(views, metres_per_unit).normal;
    e1 = normal.unitOrthogonal();
    e2 = normal.cross(e1);
  }
  std::vector<Candidate> out;
  out.reserve(views.size() * o.per_pose);
  for (uint32_t p = 0; p < views.size(); ++p) {
    for (uint32_t k = 0; k < o.per_pose; ++k) {
      Candidate c;
      c.source = p;
      c.index = k;
      c.seed = candidate_seed(seed, p, k);
      std::mt19937_64 rng(c.seed);
      Eigen::Vector3d axis = normal, delta;
      if (o.outdoor) {
        delta = uniform(rng, -shift, shift) * e1 + uniform(rng, -shift, shift) * e2;
      } else {
        delta = {uniform(rng, -shift, shift), uniform(rng, -shift, shift), uniform(rng, -shift, shift)};
        // A uniform direction on the sphere: z uniform in [−1, 1], azimuth uniform.
        const double z = uniform(rng, -1, 1), phi = uniform(rng, 0, 2 * M_PI), r = std::sqrt(1 - z * z);
        axis = {r * std::cos(phi), r * std::sin(phi), z};
      }
      c.pose = turned(views[p].pose, axis, uniform(rng, -turn, turn));
      c.pose.c += delta;
      out.push_back(c);
    }
  }
  return out;
}

}  // namespace sppnet::synth
