#include "apps/evaluation/pnp_baseline.h"

#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <opencv2/core/eigen.hpp>

namespace sppnet::apps {

PnpLocalization localize_with_pnp(const MapMatcher& matcher, const synth::Map& map, const synth::View& view,
                                  const PnpOptions& options) {
  PnpLocalization out;
  const std::vector<DescriptorMatch> matches = matcher.match(view);
  out.matches = matches.size();
  // P3P needs four points; fewer than min_inliers could never pass anyway.
  if (matches.size() < std::max<std::size_t>(options.min_inliers, 4)) return out;

  std::vector<cv::Point3d> world;
  std::vector<cv::Point2d> pixels;
  for (const DescriptorMatch& m : matches) {
    const Eigen::Vector3d& X = map.points[m.point].xyz;
    const synth::Keypoint& k = view.keypoints[m.keypoint];
    world.emplace_back(X.x(), X.y(), X.z());
    // Keypoints and the principal point share the corner convention, so pixels go in unchanged.
    pixels.emplace_back(k.x, k.y);
  }
  const synth::Intrinsics& K = view.intrinsics;
  const cv::Matx33d camera(K.fx, 0, K.cx, 0, K.fy, K.cy, 0, 0, 1);
  // OpenCV's (k1, k2, p1, p2) model with no tangential terms is the workspace's radial model exactly.
  const cv::Vec4d distortion(K.k1, K.k2, 0, 0);
  cv::Mat rvec, tvec;
  std::vector<int> inliers;
  const bool found = cv::solvePnPRansac(world, pixels, camera, distortion, rvec, tvec, false, options.iterations,
                                        float(options.reprojection_px), options.confidence, inliers,
                                        cv::SOLVEPNP_P3P);
  out.inliers = found ? inliers.size() : 0;
  if (!found || inliers.size() < options.min_inliers) return out;

  std::vector<cv::Point3d> world_in;
  std::vector<cv::Point2d> pixels_in;
  for (int i : inliers) {
    world_in.push_back(world[std::size_t(i)]);
    pixels_in.push_back(pixels[std::size_t(i)]);
  }
  cv::solvePnPRefineLM(world_in, pixels_in, camera, distortion, rvec, tvec);

  cv::Matx33d R_cv;
  cv::Rodrigues(rvec, R_cv);
  Eigen::Matrix3d R;
  cv::cv2eigen(cv::Mat(R_cv), R);
  const Eigen::Vector3d t(tvec.at<double>(0), tvec.at<double>(1), tvec.at<double>(2));
  // OpenCV's rvec/tvec map world to camera, x_cam = R·X + t: the workspace's (q, t).
  out.pose = synth::Pose::from_qt(Eigen::Quaterniond(R), t);
  out.localized = true;
  return out;
}

std::vector<PnpLocalization> localize_views_with_pnp(const MapMatcher& matcher, const synth::Map& map,
                                                     std::span<const synth::View* const> views,
                                                     const PnpOptions& options) {
  std::vector<PnpLocalization> out(views.size());
  // Each view writes only its own slot, and neither the matcher nor RANSAC (seeded per call) shares state that
  // depends on the order views run in.
  cv::parallel_for_(cv::Range(0, int(views.size())), [&](const cv::Range& r) {
    for (int i = r.start; i < r.end; ++i) out[std::size_t(i)] = localize_with_pnp(matcher, map, *views[std::size_t(i)], options);
  });
  return out;
}

}  // namespace sppnet::apps
