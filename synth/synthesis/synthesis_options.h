#pragma once
// Every setting of view synthesis (paper §4), with the paper's values as defaults. Distances are in metres and
// converted to model units with the scene's metres_per_unit by the synthesizer.
#include <cstdint>

namespace sppnet::synth {

// How candidate poses are drawn around each training pose (§4.1).
struct AugmentationOptions {
  bool outdoor = true;            // outdoor: shifts along the fitted ground plane, turns about its normal
  uint32_t per_pose = 50;         // candidates per training pose
  double shift_m = 2.5;           // outdoor: uniform in [−shift, shift] along each in-plane axis; indoor 0.25 per axis
  double turn_deg = 30.0;         // uniform in [−turn, turn] about the plane normal (outdoor) or a random axis
};

struct PruningOptions {
  double duplicate_m = 0.1;       // a candidate within this distance …
  double duplicate_deg = 1.0;     // … and this angle of a training pose or a kept candidate is a repeat
  double near_radius_m = 1.0;     // more than near_points map points inside the frustum and within this radius
  uint32_t near_points = 25;      //   of the centre: inside or too near the cloud
};

struct SelectionOptions {
  double min_scale_px = 1.25;     // relative scale s_X of a projected point, see view_projection.h
  double max_scale_px = 120.0;
  double max_angle_deg = 20.0;    // an observing direction within this angle of the new one
  uint32_t spread_bins = 4;       // the image is split into spread_bins × spread_bins bins …
  uint32_t min_filled_bins = 4;   // … of which at least this many must hold a projected point
  // A projected point's (and a homography keypoint's) orientation: false, copied from the observation as the
  // paper's "copied from the nearest observed image" reads; true, that orientation carried through the change of
  // view, so that a view rolled about its axis rolls its keypoints' orientations as a real image's would
  // (map_visibility.h; not in the paper: `synth --orientation transfer`).
  bool transfer_orientation = false;
  // Which passing observation gives a projected point's descriptor and orientation: false, the one whose camera is
  // nearest (the paper's); true, one drawn at random per view, so that the views around a training image do not all
  // carry that image's own descriptors (the model could read which image a view came from off them and answer that
  // image's pose; not in the paper: `synth --descriptor-from random`).
  bool random_observation = false;
};

struct RealismOptions {
  bool descriptor_noise = true;   // Gaussian, diagonal covariance of each point's track descriptors
  bool pixel_noise = true;        // Gaussian, σ = pixel_sigma
  double pixel_sigma = 1.0;
  bool outliers = true;           // random pixels with descriptors of random map points …
  double outlier_fraction = 0.25; // … this share of the projected points; and as many of the source image's
                                  //   unmatched keypoints moved by a homography
  // Instead of outlier_fraction, the training images' own share (realism.h, outlier_fraction_of_training; not in
  // the paper): the paper's fixed 25 % can make synthetic views far noisier than the scene's real images.
  bool outlier_fraction_from_training = false;
  uint32_t homography_min_inliers = 50;
  // How the source image's unmatched keypoints reach the new view: false, by one homography of the whole image
  // (the paper's); true, each through the plane of its nearest keypoints that are map points, with the projection's
  // scale, angle and occlusion tests (surface_transfer.h; not in the paper: `synth --unmatched-transfer surface`).
  bool unmatched_through_surfaces = false;
  // With unmatched_through_surfaces: every one the new view sees (true: `synth --unmatched-count all`), or at most
  // as many as the random outliers (false, the paper's count).
  bool unmatched_all = false;
  // The random outliers copy a random training keypoint that is in no map point's track, instead of a map point's
  // observation (the paper's): an off-path real image holds many features the map never triangulated, and their
  // descriptors are unlike any map point's (not in the paper; `synth --outlier-descriptors unmatched`).
  bool unmatched_outlier_descriptors = false;
  // Cells of an uncovered_grid × uncovered_grid division with no projected point get keypoints copying training
  // keypoints that no map point holds (realism.h, add_uncovered_keypoints; not in the paper). 0: off.
  uint32_t uncovered_grid = 0;
  // The fill copies the unmatched keypoints of the view's source image (features of the same place the map
  // lacks), or, false, of any training image: those tie the view to places it is not (`synth --fill-from any`).
  // A source image with none falls back to any.
  bool uncovered_from_source = true;
  // Where the fill goes: false, at random in each uncovered cell; true, only in the uncovered cells where the
  // copied image holds unmatched keypoints in the same cell, at their positions, so that blank surfaces stay blank
  // (`synth --fill-at source-keypoints`; not in the paper).
  bool uncovered_at_source_keypoints = false;
};

struct OcclusionOptions {
  bool enabled = true;            // occlusion rays against the cloud's surface proxy, and the inside test
  uint32_t neighbours = 8;        // disc normal and radius from this many nearest map points
  double radius_factor = 0.75;    // disc radius = factor × mean distance to those neighbours
  uint32_t inside_rays = 32;      // a fan of rays from a candidate's centre …
  double inside_back_fraction = 0.5;  // … more than this share of whose hits are back faces: inside a structure
};

struct SynthesisOptions {
  AugmentationOptions augmentation;
  PruningOptions pruning;
  SelectionOptions selection;
  RealismOptions realism;
  OcclusionOptions occlusion;
  double metres_per_unit = 1.0;   // the scene's (scene.json)
  uint64_t seed = 1;
  uint32_t threads = 0;           // 0: every core
  // Sharding (several processes or machines): only the candidates that pass the repeat test and whose position
  // among them is ≡ shard (mod shards) go through steps 3–7. The union of all shards, in candidate order, is the
  // one-process result (synth/synthesis/synthesis_shard.h merges them).
  uint32_t shard = 0, shards = 1;
};

// The paper's settings for a scene: outdoor ranges (shifts along the ground plane, ±2.5 m) or indoor ones (±0.25 m
// per axis), and the scene's scale. What `synth` uses unless told otherwise, and `eval --views synthetic-test`.
inline SynthesisOptions synthesis_options_for(bool outdoor, double metres_per_unit) {
  SynthesisOptions o;
  o.augmentation.outdoor = outdoor;
  o.augmentation.shift_m = outdoor ? 2.5 : 0.25;
  o.metres_per_unit = metres_per_unit;
  return o;
}

}  // namespace sppnet::synth
