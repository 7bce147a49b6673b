#pragma once
// The trained model the verbs that predict (`eval`, `localize`) read: where it is by default, reading it with the
// errors a user sees, the line that says what it is, and its configuration as JSON.
#include <cstdio>
#include <string>

#include <nlohmann/json.hpp>

#include "net/checkpoint.h"
#include "net/model_config.h"

namespace sppnet::apps {

// WS/models/model.sppc: where `train` writes a workspace's model unless told otherwise.
std::string default_model_path(const std::string& workspace);

// Reads the model `model` names, default_model_path(workspace) when empty (`model` is then set to it), for
// prediction. No file is std::invalid_argument advising `sppnet train` or --model; a bad file, and one whose
// parameters or batch-norm statistics are not all finite (a diverged run), is net::CheckpointError naming it.
// The model's regression frame is folded into its translation output (net::fold_pose_frame; the returned frame is
// then the identity), so any Predictor built from it predicts world coordinates.
net::Checkpoint load_model(const std::string& workspace, std::string& model);

// "model: PATH (grid 16, width 1, pooling spp; trained 3 epochs)", and a note when the model's grid, which is the
// one used, is not the workspace's.
void print_model(FILE* out, const std::string& path, const net::Checkpoint& model, int workspace_grid);

// {"grid", "width", "pooling", "bin_pooling", "finest_level"}.
nlohmann::json config_json(const net::ModelConfig& config);

}  // namespace sppnet::apps
