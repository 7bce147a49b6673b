#include "apps/evaluation/pose_metrics.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <stdexcept>

namespace sppnet::apps {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// The values sorted, non-finite ones (NaN included) as +∞ so that they sort last and compare as failures.
std::vector<double> sorted_errors(std::span<const double> values) {
  std::vector<double> v(values.begin(), values.end());
  for (double& x : v) {
    if (!std::isfinite(x)) x = kInf;
  }
  std::sort(v.begin(), v.end());
  return v;
}

}  // namespace

double median(std::span<const double> values) {
  if (values.empty()) throw std::invalid_argument("median of no values");
  const std::vector<double> v = sorted_errors(values);
  const std::size_t n = v.size();
  return n % 2 == 1 ? v[n / 2] : (v[n / 2 - 1] + v[n / 2]) / 2;
}

double mean(std::span<const double> values) {
  if (values.empty()) throw std::invalid_argument("mean of no values");
  double sum = 0;
  for (double x : values) sum += std::isfinite(x) ? x : kInf;
  return sum / double(values.size());
}

PoseMetrics pose_metrics(std::span<const double> position_m, std::span<const double> rotation_deg,
                         std::span<const Threshold> thresholds) {
  if (position_m.size() != rotation_deg.size()) {
    throw std::invalid_argument("pose metrics: " + std::to_string(position_m.size()) + " position errors but " +
                                std::to_string(rotation_deg.size()) + " rotation errors");
  }
  if (position_m.empty()) throw std::invalid_argument("pose metrics: no frames");
  PoseMetrics m;
  m.views = position_m.size();
  m.median_position_m = median(position_m);
  m.median_rotation_deg = median(rotation_deg);
  m.mean_position_m = mean(position_m);
  m.mean_rotation_deg = mean(rotation_deg);
  for (const Threshold& t : thresholds) {
    Accuracy a{t, 0, 0};
    for (std::size_t i = 0; i < m.views; ++i) {
      // NaN compares false: a frame with a NaN error is never accurate.
      a.frames += position_m[i] <= t.position_m && rotation_deg[i] <= t.rotation_deg;
    }
    a.fraction = double(a.frames) / double(m.views);
    m.accuracy.push_back(a);
  }
  return m;
}

std::vector<CdfPoint> cdf_points(std::span<const double> errors) {
  const std::vector<double> v = sorted_errors(errors);
  const double n = double(v.size());
  std::vector<CdfPoint> out{{0, 0}};
  for (std::size_t i = 0; i < v.size() && std::isfinite(v[i]); ++i) {
    out.push_back({v[i], double(i) / n});
    out.push_back({v[i], double(i + 1) / n});
  }
  return out;
}

}  // namespace sppnet::apps
