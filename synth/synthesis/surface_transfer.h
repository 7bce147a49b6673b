#pragma once
// The source image's keypoints that no map point holds, moved to a new pose through the surface each lies on (not
// in the paper, which moves them by one homography fitted to the whole image: right only where the scene is one
// plane, and skipped under 50 shared points). A keypoint's inverse depth in its own camera is fitted as an affine
// function of its undistorted normalised pixel over its nearest keypoints of the same image that are map points —
// exact where they and it lie on one plane — and the keypoint is placed in 3-D only where those neighbours agree
// with one plane to a few per cent and it lies among them; elsewhere (a depth edge, a lone feature) it is left out.
// The 3-D places depend only on the map, so they are found once; a new pose then projects them like map points,
// with the same scale and viewing-angle criteria (map_visibility.h), and an optional occlusion test.
#include <cstdint>
#include <functional>
#include <span>
#include <vector>

#include <Eigen/Core>

#include "synth/core/scene.h"
#include "synth/synthesis/random.h"
#include "synth/synthesis/synthesis_options.h"
#include "synth/synthesis/synthetic_view.h"

namespace sppnet::synth {

struct SurfacePoint {
  uint32_t keypoint = 0;   // in its training view
  Eigen::Vector3f X;       // where it lies (world)
  float scale_depth = 0;   // s · z / f in its own image: times f_new / z_new, its scale in a new view
  float margin = 0;        // an occlusion test stops this far short of X (its neighbours' spacing: its own surface)
};

// Per training view, those of its `unmatched` keypoints (unmatched_keypoints(map)) that lie on a plane of their
// nearest tracked keypoints: at least 4 of the 6 nearest within a sixteenth of the image's larger side, every one
// used within 3 % of the fitted inverse depth, and the keypoint's own depth within the range of theirs (±25 %).
std::vector<std::vector<SurfacePoint>> surface_points(const Map& map,
                                                      const std::vector<std::vector<uint32_t>>& unmatched);

// Blocked(from, to): whether the segment meets a surface (SurfaceProxy::blocked_segment).
using SegmentBlocked = std::function<bool(const Eigen::Vector3f& from, const Eigen::Vector3f& to)>;

// Appends, as kind homography copying (source, keypoint), those of `points` (the source view's) that the pose sees:
// in front, inside the image, the relative scale within the selection's window and the directions from the point
// to the source's centre and to the new one within its max_angle, and not `blocked` when given. At most `limit`
// of them, drawn at random without replacement (0: every one). Returns how many were added.
uint32_t add_surface_keypoints(std::vector<SynthKeypoint>& kps, std::span<const SurfacePoint> points, uint32_t source,
                               const Map& map, const Intrinsics& K, const Pose& pose, const SelectionOptions& selection,
                               uint32_t limit, SynthRandom& rng, const SegmentBlocked& blocked = {});

}  // namespace sppnet::synth
