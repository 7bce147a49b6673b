#pragma once
// A hand-written SVG of error CDFs (what `sppnet eval` writes to WS/reports/eval_cdf.svg): panels side by side,
// each with its axes (0 to a round number above the largest error; 0–100 % of frames), tick labels, the curve as
// one <polyline class="cdf"> of exactly the given points, and the median as a dashed vertical line with a label.
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "apps/pose_metrics.h"

namespace sppnet::apps {

struct CdfPanel {
  std::string title;             // "position error"
  std::string unit;              // "m", "°"; the x axis reads "title (unit)"
  std::vector<CdfPoint> curve;   // cdf_points(); drawn in this order
  double median = 0;             // not drawn when non-finite
};

// One standalone SVG document; `caption` heads it (and is its <title>). Text is XML-escaped.
std::string cdf_plot_svg(std::span<const CdfPanel> panels, std::string_view caption);

// & < > " ' as entities.
std::string xml_escape(std::string_view text);

// Round tick values 0, s, 2s, … up to the first at or above `max` (s = 1, 2 or 5 × 10ᵏ, about 4 to 8 ticks);
// 0 to 1 when `max` is not a positive finite number.
std::vector<double> axis_ticks(double max);

}  // namespace sppnet::apps
