#include "apps/report/contribution_plot.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>

#include <opencv2/imgproc.hpp>

namespace sppnet::apps {

namespace {

// Anchors of the ramp, RGB, at t = 0, 0.25, 0.5, 0.75, 1.
constexpr std::array<std::array<double, 3>, 5> kRamp{{
    {68, 1, 84}, {59, 82, 139}, {33, 145, 140}, {94, 201, 98}, {253, 231, 37}}};

int marker_radius(int32_t units, int32_t max_units, int max_radius) {
  const double share = max_units > 0 ? std::sqrt(double(std::max(units, 0)) / max_units) : 0.0;
  return std::max(2, int(std::lround(max_radius * share)));
}

cv::Point pixel_of(const synth::Keypoint& k) { return {int(std::floor(k.x)), int(std::floor(k.y))}; }

bool inside(const cv::Mat& m, cv::Point p) { return p.x >= 0 && p.y >= 0 && p.x < m.cols && p.y < m.rows; }

void draw_grid(cv::Mat& canvas, uint32_t grid) {
  cv::Mat lines = canvas.clone();
  const cv::Scalar white(255, 255, 255);
  for (uint32_t i = 1; i < grid; ++i) {
    const int x = int(std::lround(double(i) * canvas.cols / grid)), y = int(std::lround(double(i) * canvas.rows / grid));
    cv::line(lines, {x, 0}, {x, canvas.rows - 1}, white, 1, cv::LINE_8);
    cv::line(lines, {0, y}, {canvas.cols - 1, y}, white, 1, cv::LINE_8);
  }
  cv::addWeighted(canvas, 0.75, lines, 0.25, 0, canvas);
}

void draw_strip(cv::Mat& strip, const std::string& title, int32_t min_units, int32_t max_units, bool any) {
  strip.setTo(cv::Scalar(255, 255, 255));
  const int font = cv::FONT_HERSHEY_SIMPLEX;
  const double scale = 0.4;
  const cv::Scalar black(0, 0, 0);
  cv::putText(strip, title, {4, 14}, font, scale, black, 1, cv::LINE_AA);
  const std::string lo = any ? std::to_string(min_units) : "-";
  std::string hi = any ? std::to_string(max_units) + " units" : "-";
  int base = 0;
  const int lo_w = cv::getTextSize(lo, font, scale, 1, &base).width;
  if (strip.cols - lo_w - cv::getTextSize(hi, font, scale, 1, &base).width < 80 && any) hi = std::to_string(max_units);
  const int hi_w = cv::getTextSize(hi, font, scale, 1, &base).width;
  const int x0 = 4 + lo_w + 4, x1 = strip.cols - 4 - hi_w - 4, y0 = 22, y1 = 36;
  cv::putText(strip, lo, {4, y1 - 2}, font, scale, black, 1, cv::LINE_AA);
  cv::putText(strip, hi, {x1 + 4, y1 - 2}, font, scale, black, 1, cv::LINE_AA);
  for (int x = x0; x < x1; ++x) {
    const cv::Vec3b c = contribution_colour(double(x - x0) / std::max(1, x1 - x0 - 1));
    cv::line(strip, {x, y0}, {x, y1}, cv::Scalar(c[0], c[1], c[2]), 1, cv::LINE_8);
  }
}

}  // namespace

cv::Vec3b contribution_colour(double t) {
  t = std::isnan(t) ? 0.0 : std::clamp(t, 0.0, 1.0);
  const double at = t * double(kRamp.size() - 1);
  const std::size_t i = std::min<std::size_t>(std::size_t(at), kRamp.size() - 2);
  const double f = at - double(i);
  cv::Vec3b bgr;
  for (int c = 0; c < 3; ++c) {
    const double v = kRamp[i][std::size_t(c)] * (1 - f) + kRamp[i + 1][std::size_t(c)] * f;
    bgr[2 - c] = cv::saturate_cast<uint8_t>(std::lround(v));
  }
  return bgr;
}

cv::Mat plot_contributions(const ContributionPlotInput& in) {
  if (!in.image || in.image->empty() || in.image->depth() != CV_8U ||
      (in.image->channels() != 1 && in.image->channels() != 3))
    throw std::invalid_argument("contribution plot: expected a non-empty 8-bit grey or BGR image");
  if (in.units.size() != in.keypoints.size() || in.kept.size() != in.keypoints.size())
    throw std::invalid_argument("contribution plot: " + std::to_string(in.keypoints.size()) + " keypoints, " +
                                std::to_string(in.units.size()) + " units, " + std::to_string(in.kept.size()) +
                                " kept flags");
  if (in.grid == 0) throw std::invalid_argument("contribution plot: grid must be positive");
  const cv::Mat& image = *in.image;
  cv::Mat out(image.rows + kStripHeight, image.cols, CV_8UC3);
  cv::Mat canvas = out.rowRange(0, image.rows);
  if (image.channels() == 1)
    cv::cvtColor(image, canvas, cv::COLOR_GRAY2BGR);
  else
    image.copyTo(canvas);
  if (in.grid_lines) draw_grid(canvas, in.grid);

  std::vector<std::size_t> kept;
  for (std::size_t k = 0; k < in.keypoints.size(); ++k) {
    if (in.kept[k]) {
      kept.push_back(k);
    } else if (const cv::Point p = pixel_of(in.keypoints[k]); inside(canvas, p)) {
      canvas.at<cv::Vec3b>(p) = kDroppedColour;
    }
  }
  int32_t lo = 0, hi = 0;
  if (!kept.empty()) {
    lo = hi = in.units[kept[0]];
    for (std::size_t k : kept) lo = std::min(lo, in.units[k]), hi = std::max(hi, in.units[k]);
  }
  const int max_radius =
      std::max(3, int(std::min(double(image.cols) / in.grid, double(image.rows) / in.grid) / 2));
  std::stable_sort(kept.begin(), kept.end(), [&](std::size_t a, std::size_t b) { return in.units[a] > in.units[b]; });
  for (std::size_t k : kept) {
    const int32_t u = in.units[k];
    const cv::Vec3b c = contribution_colour(hi > lo ? double(u - lo) / double(hi - lo) : 1.0);
    const int r = marker_radius(u, hi, max_radius);
    const cv::Point p = pixel_of(in.keypoints[k]);
    cv::circle(canvas, p, r, cv::Scalar(c[0], c[1], c[2]), cv::FILLED, cv::LINE_8);
    if (r >= 4) cv::circle(canvas, p, r, cv::Scalar(0, 0, 0), 1, cv::LINE_8);
  }
  cv::Mat strip = out.rowRange(image.rows, out.rows);
  draw_strip(strip, in.title, lo, hi, !kept.empty());
  return out;
}

}  // namespace sppnet::apps
