#pragma once
// Which map points a new pose sees, and through which observation (paper §4.2).
//
// A point X is projected when it is in front of the camera and its pixel lies inside the image. It is kept when
// one of its observations (training view j, keypoint of SIFT scale s_j at depth z_j) passes both criteria:
//   - relative scale: s_X = s_j · (f_new / f_j) · (z_j / z_new) lies in [min_scale, max_scale] pixels. This is our
//     reading of the paper's terse "relative scale w.r.t. the observed image": the size in pixels that the
//     keypoint seen in image j would have in the new view (z = depth along the optical axis, f = focal length,
//     mean of fx and fy). With the paper's [1.25, 120] it keeps what SIFT could detect in the new view.
//   - viewing angle: the directions from X to the two camera centres are within max_angle of each other.
// Of the observations that pass, the one whose camera centre is nearest to the new centre gives the descriptor
// and orientation ("copied from the nearest observed image"), or with SelectionOptions::random_observation one of
// them drawn uniformly from the view's seed and the point; the keypoint's scale is s_X (of that observation). With
// SelectionOptions::transfer_orientation the orientation is instead that observation's carried into the new view:
// the direction it points in image j, taken as a 3-D direction parallel to image j's plane at X, projected into the
// new image at X (exact for a roll about the optical axis, first order for the rest of a change of view).
//
// The points are bucketed in a uniform grid; a pose tests each bucket's box against its view frustum and its
// farthest useful depth (max over the bucket of s_j·f·z_j / min_scale), so only nearby visible buckets are
// projected point by point.
#include <cstdint>
#include <functional>
#include <vector>

#include <Eigen/Core>

#include "synth/core/scene.h"
#include "synth/synthesis/synthesis_options.h"

namespace sppnet::synth {

struct VisiblePoint {
  uint32_t point = 0;
  uint32_t track_index = 0;   // the chosen observation
  float x = 0, y = 0, scale = 0, orientation = 0;
};

// How many of `pts` fall in each cell of a `grid` × `grid` division of the image, row by row.
std::vector<uint32_t> points_per_cell(const std::vector<VisiblePoint>& pts, const Intrinsics& K, uint32_t grid);

class MapVisibility {
 public:
  MapVisibility(const Map& map, const SelectionOptions& options);

  // The kept points of `pose`, in point order. `occluded(point)`, when given, is asked last for each point that
  // passes both criteria and removes it when true. `seed` decides the random observations (random_observation).
  std::vector<VisiblePoint> visible(const Intrinsics& K, const Pose& pose,
                                    const std::function<bool(uint32_t)>& occluded = {}, uint64_t seed = 0) const;

  // Whether X (world) projects inside the image of (K, pose), in front of the camera.
  static bool in_frustum(const Intrinsics& K, const Pose& pose, const Eigen::Vector3d& X);

  std::size_t buckets() const { return buckets_.size(); }

 private:
  struct Obs {
    Eigen::Vector3f centre;   // observing camera centre
    Eigen::Vector3f dir;      // unit, from the point to that centre
    float scale_depth = 0;    // s_j · z_j / f_j: times f_new / z_new gives s_X
    float orientation = 0;
    Eigen::Vector3f along;    // world direction of the keypoint's orientation, parallel to its image's plane
    uint32_t track_index = 0;
  };
  struct Bucket {
    Eigen::Vector3f lo, hi;
    float max_scale_depth = 0;
    std::vector<uint32_t> points;
  };
  const Map& map_;
  SelectionOptions opt_;
  std::vector<uint32_t> obs_begin_;   // per point, into obs_ (size points + 1)
  std::vector<Obs> obs_;
  std::vector<Bucket> buckets_;
};

}  // namespace sppnet::synth
