#pragma once
// The frame positions are regressed in (issue: training that converges in a demo's budget). The network's
// translation output starts near 0 and Adam moves each weight by about lr per step, so regressing world
// coordinates of a scene 10 m from its origin (or a COLMAP/UTM frame) spends thousands of steps before the
// position term even reaches the mean. Training regresses (c − centre) / scale instead, centre and scale from the
// training cameras (as MapNet does); the checkpoint keeps them and prediction maps back to world coordinates.
// The scale is one number for all axes, so the loss stays a (scaled) Euclidean distance.
#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "net/model_config.h"
#include "net/view_source.h"

namespace sppnet::net {

struct PoseFrame {
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  double scale = 1.0;  // world units per regressed unit, > 0

  bool is_identity() const { return centre.isZero(0) && scale == 1.0; }
  Eigen::Vector3d to_frame(const Eigen::Vector3d& c) const { return (c - centre) / scale; }
  Eigen::Vector3d to_world(const Eigen::Vector3d& t) const { return centre + scale * t; }
  bool operator==(const PoseFrame&) const = default;
};

// Centre: the mean camera centre of the first `count` views of `views` (all when count is 0 or more than there
// are); scale: the root-mean-square distance of those centres from it (1 when they all coincide, so a one-pose
// scene keeps world units). Throws std::invalid_argument for no views or a non-finite centre.
PoseFrame fit_pose_frame(const ViewSource& views, std::size_t count = 0);

// Folds `frame` into the translation output layer (pose_t) of `params` (laid out for `config`): W ← scale·W,
// b ← scale·b + centre, so the network then regresses world coordinates directly. Exact up to float32 rounding of
// the new weights; far from the origin (|centre| ≫ scale) the outputs round at float32's resolution of |centre|.
void fold_pose_frame(const ModelConfig& config, std::vector<float>& params, const PoseFrame& frame);

// The position term's learned log-variance s_T (Kendall's loss L_t·e^(−s_T) + s_T) for a frame: the frame divides
// every position error by `scale`, so s_T − ln(scale) weighs it exactly as s_T weighs world-unit errors — same loss
// up to a constant, same gradients of s_T. Training from initial parameters applies this, so the normalised frame
// changes how the output is conditioned, not the paper's balance between the position and rotation terms (with
// s_T = 0 in a frame of scale 7 the rotation term would weigh 7× more against position than in the paper).
float position_log_variance_in_frame(float world_log_variance, const PoseFrame& frame);

// "centre (x, y, z), scale s" for messages and reports.
std::string describe_frame(const PoseFrame& frame);

}  // namespace sppnet::net
