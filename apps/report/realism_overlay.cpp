#include "apps/report/realism_overlay.h"

#include <cmath>
#include <stdexcept>

#include <opencv2/imgproc.hpp>

#include "apps/evaluation/realism_report.h"
#include "apps/report/contribution_plot.h"

namespace sppnet::apps {

namespace {

cv::Point pixel_of(const synth::Keypoint& k) { return {int(std::floor(k.x)), int(std::floor(k.y))}; }

cv::Scalar scalar(const cv::Vec3b& c) { return {double(c[0]), double(c[1]), double(c[2])}; }

}  // namespace

cv::Mat plot_realism_overlay(const RealismOverlayInput& in) {
  if (!in.image || in.image->empty() || !in.real || !in.synthetic) throw std::invalid_argument("realism overlay: no input");
  cv::Mat grey;
  if (in.image->channels() == 3) {
    cv::cvtColor(*in.image, grey, cv::COLOR_BGR2GRAY);
  } else {
    grey = *in.image;
  }
  cv::Mat base;
  cv::cvtColor(grey * 0.6, base, cv::COLOR_GRAY2BGR);
  cv::Mat out(base.rows + kStripHeight, base.cols, CV_8UC3, cv::Scalar(255, 255, 255));
  base.copyTo(out(cv::Rect(0, 0, base.cols, base.rows)));
  cv::Mat canvas = out(cv::Rect(0, 0, base.cols, base.rows));
  for (const synth::Keypoint& k : *in.real) cv::circle(canvas, pixel_of(k), 3, cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
  std::size_t i = 0;
  for (int kind = 0; kind < 4; ++kind) {
    for (uint32_t n = 0; n < in.kinds[kind] && i < in.synthetic->keypoints.size(); ++n, ++i)
      cv::circle(canvas, pixel_of(in.synthetic->keypoints[i]), 2, scalar(kOverlayKindColours[kind]), cv::FILLED,
                 cv::LINE_AA);
  }
  const int font = cv::FONT_HERSHEY_SIMPLEX;
  cv::putText(out, in.title, {4, base.rows + 15}, font, 0.4, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  int x = 4;
  cv::circle(out, {x + 4, base.rows + 30}, 3, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  cv::putText(out, "real", {x + 12, base.rows + 34}, font, 0.4, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  x += 56;
  for (int kind = 0; kind < 4; ++kind) {
    cv::circle(out, {x + 4, base.rows + 30}, 3, scalar(kOverlayKindColours[kind]), cv::FILLED, cv::LINE_AA);
    const std::string label = kRealismKindNames[kind];
    cv::putText(out, label, {x + 12, base.rows + 34}, font, 0.4, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
    x += 20 + 8 * int(label.size());
  }
  return out;
}

}  // namespace sppnet::apps
