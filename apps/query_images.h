#pragma once
// Query images as the verbs that read them (`localize`, `viz`) turn them into views the predictor takes: SIFT
// extracted as the workspace's import extracted it, the images checked against the workspace's camera, each view
// named (and so seeded) as below.
#include <cstdio>
#include <string>
#include <vector>

#include "synth/features/sift.h"
#include "synth/scene.h"
#include "synth/workspace.h"

namespace sppnet::apps {

// One query image as the predictor takes it: the workspace's camera and the image's SIFT. Its name seeds the grid
// encoder: the workspace's name for the image when it is one of its views (synth/view_lookup.h), so the pose is
// the one `sppnet eval` predicts for that view; else its file name, so an image gives the same pose wherever it
// lies. `workspace_view` says which.
struct Query {
  synth::View view;
  bool workspace_view = false;
};

// The SIFT options for the workspace's query images: `sift` with the max-features the workspace's import kept
// (scene.json records it) unless `max_features_given`. Writes a note to `notes` when the workspace's keypoints are
// COLMAP's, which OpenCV's SIFT matches only roughly.
synth::SiftOptions query_sift_options(const synth::Workspace& ws, synth::SiftOptions sift, bool max_features_given,
                                      FILE* notes);

// Reads and extracts every image (a bad one is a synth::FormatError naming it and, for a wrong size, both sizes).
std::vector<Query> read_queries(const synth::Workspace& ws, const std::vector<std::string>& images,
                                const synth::SiftOptions& sift);

}  // namespace sppnet::apps
