#pragma once
// A hand-written SVG of error CDFs (what `sppnet eval` writes beside its CSV, e.g. WS/reports/eval_cdf.svg): panels
// side by side, each with its axes (0 to a round number above the largest error of any curve; 0–100 % of frames),
// tick labels, each curve as one <polyline class="cdf"> of exactly the given points in its own colour, and each
// curve's median as a dashed vertical line in that colour with a label. With several curves (models and the
// baseline), a legend in the lower right of every panel names them and the median labels carry the names.
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "apps/evaluation/pose_metrics.h"

namespace sppnet::apps {

struct CdfCurve {
  std::string name;              // legend entry; unused when a panel has one curve
  std::vector<CdfPoint> points;  // cdf_points(); drawn in this order
  double median = 0;             // not drawn when non-finite
};

struct CdfPanel {
  std::string title;             // "position error"
  std::string unit;              // "m", "deg"; the x axis reads "title (unit)"
  std::vector<CdfCurve> curves;  // drawn in this order, coloured from a fixed palette (cycling after 8)
};

// One standalone SVG document; `caption` heads it (and is its <title>). Text is XML-escaped.
std::string cdf_plot_svg(std::span<const CdfPanel> panels, std::string_view caption);

// & < > " ' as entities.
std::string xml_escape(std::string_view text);

// Round tick values 0, s, 2s, … up to the first at or above `max` (s = 1, 2 or 5 × 10ᵏ, about 4 to 8 ticks);
// 0 to 1 when `max` is not a positive finite number.
std::vector<double> axis_ticks(double max);

}  // namespace sppnet::apps
