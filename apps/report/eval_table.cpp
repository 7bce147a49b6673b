#include "apps/report/eval_table.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include <opencv2/core/utility.hpp>

namespace sppnet::apps {

namespace {

nlohmann::json finite_or_null(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

std::string accuracy_key(const Threshold& t) {
  char key[48];
  std::snprintf(key, sizeof key, "%gm_%gdeg", t.position_m, t.rotation_deg);
  return key;
}

// The position error along the true camera's axes over the localized views: per axis the median of |error| (how
// far off) and the mean (which way off, e.g. pulled along the optical axis towards the training path).
nlohmann::json camera_axes_json(const ErrorSeries& s) {
  nlohmann::json median_abs = nlohmann::json::array(), signed_mean = nlohmann::json::array();
  for (int axis = 0; axis < 3; ++axis) {
    std::vector<double> magnitude, value;
    for (const Eigen::Vector3d& e : s.camera_error_m) {
      if (!e.allFinite()) continue;
      magnitude.push_back(std::abs(e[axis]));
      value.push_back(e[axis]);
    }
    median_abs.push_back(value.empty() ? nlohmann::json(nullptr) : nlohmann::json(median(magnitude)));
    signed_mean.push_back(value.empty() ? nlohmann::json(nullptr) : nlohmann::json(mean(value)));
  }
  return {{"median_abs", median_abs}, {"mean", signed_mean}};
}

// Median and mean of a per-view count.
nlohmann::json count_summary(const std::vector<PnpLocalization>& results, size_t PnpLocalization::*field) {
  std::vector<double> v;
  for (const PnpLocalization& r : results) v.push_back(double(r.*field));
  return {{"median", median(v)}, {"mean", mean(v)}};
}

std::string number(double v, const char* format) {
  if (!std::isfinite(v)) return "inf";
  char buf[32];
  std::snprintf(buf, sizeof buf, format, v);
  return buf;
}

}  // namespace

// The statistics every row shares (models and the baseline).
nlohmann::json metrics_json(const ErrorSeries& s, double seconds) {
  const PoseMetrics& m = s.metrics;
  nlohmann::json acc = nlohmann::json::object(), accuracy = nlohmann::json::array();
  for (const Accuracy& a : m.accuracy) {
    acc[accuracy_key(a.threshold)] = a.fraction;
    accuracy.push_back({{"position_m", a.threshold.position_m},
                        {"rotation_deg", a.threshold.rotation_deg},
                        {"frames", a.frames},
                        {"fraction", a.fraction}});
  }
  return {{"name", s.name},
          {"views", m.views},
          {"median_m", finite_or_null(m.median_position_m)},
          {"median_deg", finite_or_null(m.median_rotation_deg)},
          {"mean_m", finite_or_null(m.mean_position_m)},
          {"mean_deg", finite_or_null(m.mean_rotation_deg)},
          {"acc", acc},
          {"accuracy", accuracy},
          {"camera_axes_m", camera_axes_json(s)},
          {"seconds", seconds},
          {"views_per_s", double(m.views) / seconds}};
}

nlohmann::json baseline_json(const ErrorSeries& s, const std::vector<PnpLocalization>& results, double seconds,
                             std::size_t map_descriptors, double index_seconds, const PnpOptions& options) {
  std::size_t localized = 0;
  for (const PnpLocalization& p : results) localized += p.localized;
  nlohmann::json out = metrics_json(s, seconds);
  out["localized"] = localized;
  out["failures"] = results.size() - localized;
  out["matches_per_view"] = count_summary(results, &PnpLocalization::matches);
  out["inliers_per_view"] = count_summary(results, &PnpLocalization::inliers);
  out["map_descriptors"] = map_descriptors;
  out["index_seconds"] = index_seconds;
  out["threads"] = cv::getNumThreads();
  out["settings"] = {{"ratio", options.matching.ratio},
                     {"kd_trees", options.matching.trees},
                     {"checks", options.matching.checks},
                     {"reprojection_px", options.reprojection_px},
                     {"ransac_iterations", options.iterations},
                     {"confidence", options.confidence},
                     {"min_inliers", options.min_inliers}};
  return out;
}

void print_eval_table(const std::vector<TableRow>& rows, const nlohmann::json& doc) {
  const std::vector<Accuracy>& thresholds = rows.front().series.metrics.accuracy;
  int name_width = 16;  // wider for long model names, so that the columns stay aligned
  for (const TableRow& row : rows) name_width = std::max(name_width, int(row.series.name.size()));
  std::printf("%-*s %21s %21s  %s\n", name_width, "", "position error (m)", "rotation error (deg)",
              "frames within (position and rotation, inclusive)");
  std::printf("%-*s %10s %10s %10s %10s", name_width, "", "median", "mean", "median", "mean");
  for (const Accuracy& a : thresholds) {
    char bounds[48];
    std::snprintf(bounds, sizeof bounds, "%g m, %g deg", a.threshold.position_m, a.threshold.rotation_deg);
    std::printf(" %13s", bounds);
  }
  std::printf(" %10s\n", "views/s");
  for (const TableRow& row : rows) {
    const PoseMetrics& m = row.series.metrics;
    std::printf("%-*s %10s %10s %10s %10s", name_width, row.series.name.c_str(), number(m.median_position_m, "%.4f").c_str(),
                number(m.mean_position_m, "%.4f").c_str(), number(m.median_rotation_deg, "%.3f").c_str(),
                number(m.mean_rotation_deg, "%.3f").c_str());
    for (const Accuracy& a : m.accuracy) std::printf(" %11.1f %%", 100 * a.fraction);
    std::printf(" %10.1f\n", row.json["views_per_s"].get<double>());
  }
  std::printf("position error along the true camera's axes, median |error| (mean error):\n");
  for (const TableRow& row : rows) {
    const nlohmann::json& axes = row.json["camera_axes_m"];
    std::printf("  %-*s", name_width, row.series.name.c_str());
    const char* axis_names[] = {"x (right)", "y (down)", "z (forward)"};
    for (int axis = 0; axis < 3; ++axis) {
      const nlohmann::json &m = axes["median_abs"][axis], &e = axes["mean"][axis];
      std::printf("  %s %s m (%s)", axis_names[axis], m.is_number() ? number(m.get<double>(), "%.3f").c_str() : "-",
                  e.is_number() ? number(e.get<double>(), "%+.3f").c_str() : "-");
    }
    std::printf("\n");
  }
  for (const nlohmann::json& m : doc["models"]) {
    std::printf("%s: %s, batch %u (views/s after a warm-up batch); per-frame errors: %s\n",
                m["name"].get<std::string>().c_str(), m["model"].get<std::string>().c_str(),
                m["batch"].get<unsigned>(), m["csv"].get<std::string>().c_str());
  }
  if (doc.contains("baseline")) {
    const nlohmann::json& b = doc["baseline"];
    std::printf("%s: descriptor matching and PnP RANSAC; %zu of %zu views not localized (fewer than %zu matches or "
                "inliers), counted with infinite errors; per view %g matches, %g inliers (median); per-frame: %s\n",
                b["name"].get<std::string>().c_str(), b["failures"].get<size_t>(), b["views"].get<size_t>(),
                b["settings"]["min_inliers"].get<size_t>(), b["matches_per_view"]["median"].get<double>(),
                b["inliers_per_view"]["median"].get<double>(), b["csv"].get<std::string>().c_str());
  }
  std::printf("CDF plot: %s\n", doc["svg"].get<std::string>().c_str());
}

std::string eval_table_markdown(const nlohmann::json& doc) {
  const auto number = [](const nlohmann::json& v, const char* format) {
    if (!v.is_number()) return std::string("∞");
    char b[32];
    std::snprintf(b, sizeof b, format, v.get<double>());
    return std::string(b);
  };
  std::string out = "| " + doc.value("view_set", std::string("test")) + " views (" +
                    std::to_string(doc.value("views", 0)) + ") | median position (m) | median rotation (°) | "
                    "mean position (m) | mean rotation (°) | within 0.25 m, 2° | within 0.5 m, 5° | within 5 m, 10° |\n"
                    "| --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: |\n";
  std::vector<nlohmann::json> rows(doc["models"].begin(), doc["models"].end());
  if (doc.contains("baseline")) rows.push_back(doc["baseline"]);
  for (const nlohmann::json& r : rows) {
    out += "| " + r.value("name", std::string()) + " | " + number(r["median_m"], "%.3f") + " | " +
           number(r["median_deg"], "%.2f") + " | " + number(r["mean_m"], "%.3f") + " | " +
           number(r["mean_deg"], "%.2f");
    for (const char* key : {"0.25m_2deg", "0.5m_5deg", "5m_10deg"})
      out += " | " + number(nlohmann::json(100 * r["acc"].value(key, 0.0)), "%.1f %%");
    out += " |\n";
  }
  return out;
}

}  // namespace sppnet::apps
