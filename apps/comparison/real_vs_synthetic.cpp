#include "apps/comparison/real_vs_synthetic.h"

#include <cmath>
#include <cstdio>
#include <utility>

namespace sppnet::apps {

namespace fs = std::filesystem;

namespace {

nlohmann::json number_or_null(double x) { return std::isfinite(x) ? nlohmann::json(x) : nlohmann::json(); }

// Synthetic training views the diagnosis predicts: enough for a median within a few per cent, few enough to cost
// the demo seconds (a workspace holds thousands).
constexpr uint32_t kDiagnosisSyntheticViews = 200;

}  // namespace

nlohmann::json pair_medians(const nlohmann::json& doc) {
  const auto of = [](const nlohmann::json& m) {
    return nlohmann::json{{"median_m", m["median_m"]}, {"median_deg", m["median_deg"]}};
  };
  return {{"real", of(doc["models"][0])}, {"synthetic", of(doc["models"][1])}};
}

nlohmann::json mean_of(const std::vector<nlohmann::json>& medians) {
  nlohmann::json out;
  for (const char* key : {"median_m", "median_deg"}) {
    double sum = 0;
    bool all = !medians.empty();
    for (const nlohmann::json& m : medians) {
      all = all && m[key].is_number();
      if (all) sum += m[key].get<double>();
    }
    out[key] = all ? nlohmann::json(sum / double(medians.size())) : nlohmann::json();
  }
  return out;
}

double reduction(const nlohmann::json& real, const nlohmann::json& synthetic, const char* key) {
  if (!real[key].is_number() || !synthetic[key].is_number()) return NAN;
  const double r = real[key].get<double>(), s = synthetic[key].get<double>();
  return r > 0 ? 1.0 - s / r : NAN;
}

std::string median_text(const nlohmann::json& m) {
  if (!m["median_m"].is_number() || !m["median_deg"].is_number()) return "–";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.2f m, %.1f°", m["median_m"].get<double>(), m["median_deg"].get<double>());
  return buf;
}

nlohmann::json quiet_eval(const EvalRequest& e, const std::string& views, uint32_t encodings, const fs::path& csv) {
  EvalRequest q = e;
  q.baseline.clear();
  q.views = views;
  q.encodings = encodings;
  q.csv = csv.string();
  q.notes = nullptr;
  q.print_table = false;
  return run_eval(q);
}

nlohmann::json diagnose(const EvalRequest& e, uint32_t encodings, const fs::path& reports,
                        const nlohmann::json& test_doc, bool map_descriptors) {
  const nlohmann::json at_test_poses = quiet_eval(e, kViewsSyntheticTest, encodings, reports / "eval_synthetic-test.csv");
  EvalRequest sample = e;
  sample.max_views = kDiagnosisSyntheticViews;
  // What the keypoints that no map point explains cost each model: a synthetic-trained one is misled by them where
  // a real-only one is not (BENCHMARKS.md, 2026-12-24).
  nlohmann::json map_matched = nullptr;
  if (map_descriptors) {
    EvalRequest matched = e;
    matched.keypoints = kKeypointsMapMatched;
    map_matched = pair_medians(quiet_eval(matched, "test", encodings, reports / "eval_map-matched.csv"));
  }
  return {{"train", pair_medians(quiet_eval(e, "train", encodings, reports / "eval_train.csv"))},
          {"synthetic_train", pair_medians(quiet_eval(sample, kViewsSynthetic, encodings, reports / "eval_synthetic.csv"))},
          {"synthetic_test", pair_medians(at_test_poses)},
          {"test", pair_medians(test_doc)},
          {"test_map_matched", map_matched},
          {"realism", at_test_poses.value("realism", nlohmann::json())}};
}

void print_diagnosis(const nlohmann::json& diagnosis) {
  // The cells hold one "°" (two bytes, one column) each, the header none.
  std::printf("\nwhere the error comes from (medians):              %-17s %s\n", "real-only", "real+synthetic");
  for (const auto& [key, what] : {std::pair{"train", "real training images (the fit)"},
                                  {"synthetic_train", "synthetic training views (the fit on them)"},
                                  {"synthetic_test", "synthetic views at the test poses"},
                                  {"test", "real test images (the table)"},
                                  {"test_map_matched", "real test images, map-matched keypoints only"}}) {
    if (diagnosis[key].is_null()) continue;  // no map descriptors to match
    std::printf("  %-48s %-18s %s\n", what, median_text(diagnosis[key]["real"]).c_str(),
                median_text(diagnosis[key]["synthetic"]).c_str());
  }
}

nlohmann::json SeedComparison::json() const {
  return {{"per_seed", per_seed},
          {"mean", {{"real", mean_real}, {"synthetic", mean_synthetic}}},
          {"median_position_reduction", number_or_null(position_reduction)},
          {"median_rotation_reduction", number_or_null(rotation_reduction)}};
}

SeedComparison compare_seeds(const EvalRequest& e, const std::vector<uint64_t>& training_seeds,
                             const std::function<std::string(const char*, uint64_t)>& model_of, uint32_t encodings,
                             const fs::path& reports, const nlohmann::json& first_doc) {
  SeedComparison c;
  std::vector<nlohmann::json> real_medians, synthetic_medians;
  for (const uint64_t t : training_seeds) {
    nlohmann::json m = pair_medians(first_doc);
    if (t != training_seeds.front()) {
      EvalRequest pair = e;
      pair.models = {model_of("real", t), model_of("synthetic", t)};
      m = pair_medians(quiet_eval(pair, "test", encodings, reports / ("eval_seed-" + std::to_string(t) + ".csv")));
    }
    c.per_seed.push_back({{"training_seed", t}, {"real", m["real"]}, {"synthetic", m["synthetic"]}});
    real_medians.push_back(m["real"]);
    synthetic_medians.push_back(m["synthetic"]);
  }
  c.mean_real = mean_of(real_medians);
  c.mean_synthetic = mean_of(synthetic_medians);
  c.position_reduction = reduction(c.mean_real, c.mean_synthetic, "median_m");
  c.rotation_reduction = reduction(c.mean_real, c.mean_synthetic, "median_deg");
  return c;
}

void print_seed_comparison(const SeedComparison& c) {
  const nlohmann::json& first = c.per_seed.front();
  const nlohmann::json& last = c.per_seed.back();
  std::printf("\nover %zu pairs of models (training seeds %llu to %llu; one pair is one draw):\n", c.per_seed.size(),
              (unsigned long long)first["training_seed"].get<uint64_t>(),
              (unsigned long long)last["training_seed"].get<uint64_t>());
  for (const nlohmann::json& p : c.per_seed) {
    std::printf("  seed %-4llu real-only %-18s real+synthetic %s\n",
                (unsigned long long)p["training_seed"].get<uint64_t>(), median_text(p["real"]).c_str(),
                median_text(p["synthetic"]).c_str());
  }
  std::printf("  mean      real-only %-18s real+synthetic %s: median position error %+.0f %%, median rotation "
              "error %+.0f %%\n",
              median_text(c.mean_real).c_str(), median_text(c.mean_synthetic).c_str(), -100 * c.position_reduction,
              -100 * c.rotation_reduction);
}

}  // namespace sppnet::apps
