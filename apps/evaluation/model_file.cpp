#include "apps/evaluation/model_file.h"

#include <filesystem>
#include <stdexcept>

#include "net/pose_frame.h"

namespace sppnet::apps {

namespace fs = std::filesystem;

std::string default_model_path(const std::string& workspace) {
  return (fs::path(workspace) / "models" / "model.sppc").string();
}

net::Checkpoint load_model(const std::string& workspace, std::string& model) {
  if (model.empty()) model = default_model_path(workspace);
  if (!fs::exists(model)) {
    throw std::invalid_argument(model + ": expected a model file, found none (train one: sppnet train " + workspace +
                                ", or name one with --model)");
  }
  if (fs::is_directory(model)) {
    throw std::invalid_argument(model + ": expected a model file, found a folder");
  }
  net::Checkpoint c = net::read_checkpoint(model);
  if (!net::has_finite_weights(c.state)) {
    throw net::CheckpointError(model, "finite parameters", "NaN or infinite values (training diverged; retrain it)");
  }
  net::fold_pose_frame(c.config, c.state.params, c.frame);
  c.frame = {};
  return c;
}

void print_model(FILE* out, const std::string& path, const net::Checkpoint& model, int workspace_grid) {
  std::fprintf(out, "model: %s (%s; trained %u epoch%s)\n", path.c_str(), net::describe_config(model.config).c_str(),
               model.epoch, model.epoch == 1 ? "" : "s");
  if (model.config.grid != workspace_grid) {
    std::fprintf(out, "note: the model's grid %d is used; the workspace's is %d\n", model.config.grid,
                 workspace_grid);
  }
}

nlohmann::json config_json(const net::ModelConfig& config) {
  return {{"grid", config.grid}, {"width", config.parameter_multiplier}, {"pooling", net::pooling_name(config.pooling)},
          {"bin_pooling", net::bin_pooling_name(config.bin_pooling)}, {"finest_level", config.finest_level}};
}

}  // namespace sppnet::apps
