#pragma once
// The paper's comparison as the demo makes it (and as any workflow that trains both kinds of model can): a
// real-only and a real+synthetic model of the same workspace, their medians side by side, where each one's error
// comes from (its fit on its own training images, synthetic views at the test poses, the real test images), and
// the same comparison over several pairs of models from consecutive training seeds, since one pair is one draw.
// It runs the eval verb's `run_eval` quietly, each evaluation with its own CSVs in `reports`.
#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "apps/eval.h"

namespace sppnet::apps {

// {"real": {"median_m", "median_deg"}, "synthetic": {…}} of an eval document of the real-only model and the
// real+synthetic one, in that order.
nlohmann::json pair_medians(const nlohmann::json& eval_doc);

// The mean of each median over `medians` (null where any is not a number: a model that localised no view).
nlohmann::json mean_of(const std::vector<nlohmann::json>& medians);

// 1 − synthetic/real of `key` ("median_m" or "median_deg"); NaN where either is not a positive number.
double reduction(const nlohmann::json& real, const nlohmann::json& synthetic, const char* key);

// "2.04 m, 11.8°", or "–" when a median is not a number.
std::string median_text(const nlohmann::json& medians);

// `request` again without its baseline, quietly, on `views` with `encodings` keypoint choices, its CSV at `csv`.
nlohmann::json quiet_eval(const EvalRequest& request, const std::string& views, uint32_t encodings,
                          const std::filesystem::path& csv);

// Where the error comes from: {"train", "synthetic_train", "synthetic_test", "test", "test_map_matched"}, each
// pair_medians of the pair in `request.models` (real-only first) on those views (synthetic_train: a sample of the
// workspace's synthetic training views, eval --views synthetic; test_map_matched: the real test images with only
// their keypoints that match a map point, eval --keypoints map-matched, null unless `map_descriptors`), and
// "realism": how much the synthetic views at the test poses look like the real images there
// (apps/evaluation/realism_report.h); `test_doc` is the pair's evaluation on the test views.
nlohmann::json diagnose(const EvalRequest& request, uint32_t encodings, const std::filesystem::path& reports,
                        const nlohmann::json& test_doc, bool map_descriptors);
void print_diagnosis(const nlohmann::json& diagnosis);

// The pair of every training seed on the test path. `model_of(name, seed)` is the model file of "real" or
// "synthetic" trained with `seed`; the first seed's pair is the one `first_doc` evaluated.
struct SeedComparison {
  nlohmann::json per_seed = nlohmann::json::array();  // [{"training_seed", "real", "synthetic"}, …]
  nlohmann::json mean_real, mean_synthetic;
  double position_reduction = 0, rotation_reduction = 0;  // of the means
  nlohmann::json json() const;  // {"per_seed", "mean", "median_position_reduction", "median_rotation_reduction"}
};
SeedComparison compare_seeds(const EvalRequest& request, const std::vector<uint64_t>& training_seeds,
                             const std::function<std::string(const char* name, uint64_t seed)>& model_of,
                             uint32_t encodings, const std::filesystem::path& reports,
                             const nlohmann::json& first_doc);
void print_seed_comparison(const SeedComparison& c);

}  // namespace sppnet::apps
