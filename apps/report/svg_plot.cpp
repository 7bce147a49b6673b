#include "apps/report/svg_plot.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iterator>

namespace sppnet::apps {

namespace {

// Panel geometry in SVG user units (pixels).
constexpr double kPanelWidth = 360, kPanelHeight = 280, kCaptionHeight = 28;
constexpr double kLeft = 58, kRight = 18, kTop = 34, kBottom = 46;  // margins of the plot area within a panel
constexpr double kPlotWidth = kPanelWidth - kLeft - kRight, kPlotHeight = kPanelHeight - kTop - kBottom;

std::string num(double v) {  // SVG coordinates: two decimals are far below a pixel
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.2f", v);
  return buf;
}

std::string label(double v) {  // tick and median labels: short, no float noise (0.30000000000000004 → 0.3)
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.4g", v);
  return buf;
}

std::string text(double x, double y, std::string_view anchor, std::string_view s, std::string_view cls = "") {
  std::string out = "<text x=\"" + num(x) + "\" y=\"" + num(y) + "\" text-anchor=\"" + std::string(anchor) + "\"";
  if (!cls.empty()) out += " class=\"" + std::string(cls) + "\"";
  return out + ">" + xml_escape(s) + "</text>\n";
}

std::string line(double x1, double y1, double x2, double y2, std::string_view cls) {
  return "<line x1=\"" + num(x1) + "\" y1=\"" + num(y1) + "\" x2=\"" + num(x2) + "\" y2=\"" + num(y2) +
         "\" class=\"" + std::string(cls) + "\"/>\n";
}

// Distinguishable colours (matplotlib's first eight), one per curve in order.
constexpr const char* kPalette[] = {"#1f77b4", "#ff7f0e", "#2ca02c", "#d62728",
                                    "#9467bd", "#8c564b", "#e377c2", "#7f7f7f"};
constexpr double kLabelStep = 13;  // vertical distance of stacked median labels and legend rows

std::string colour(std::size_t curve) { return kPalette[curve % std::size(kPalette)]; }

std::string panel_svg(const CdfPanel& p, double x0, double y0) {
  double largest = 0;
  for (const CdfCurve& c : p.curves) {
    for (const CdfPoint& pt : c.points) largest = std::max(largest, pt.error);
  }
  const std::vector<double> ticks = axis_ticks(largest);
  const double x_max = ticks.back();
  // Plot area: left edge px, bottom edge py; data → SVG with y growing downwards.
  const double px = x0 + kLeft, py = y0 + kTop + kPlotHeight;
  auto sx = [&](double e) { return px + std::clamp(e / x_max, 0.0, 1.0) * kPlotWidth; };
  auto sy = [&](double f) { return py - std::clamp(f, 0.0, 1.0) * kPlotHeight; };

  std::string s = "<g class=\"panel\">\n";
  s += text(px + kPlotWidth / 2, y0 + kTop - 12, "middle", p.title + " CDF", "title");
  for (int i = 0; i <= 4; ++i) {  // y: 0 %, 25 %, … 100 % of frames, with grid lines
    const double f = i / 4.0;
    s += line(px, sy(f), px + kPlotWidth, sy(f), i == 0 ? "axis" : "grid");
    s += line(px - 4, sy(f), px, sy(f), "axis");
    s += text(px - 7, sy(f) + 4, "end", std::to_string(i * 25) + "%");
  }
  for (double t : ticks) {
    s += line(sx(t), py, sx(t), py + 4, "axis");
    s += text(sx(t), py + 17, "middle", label(t));
  }
  s += line(px, py, px, sy(1), "axis");
  s += text(px + kPlotWidth / 2, py + 36, "middle", p.title + " (" + p.unit + ")");
  const double ly = y0 + kTop + kPlotHeight / 2, lx = x0 + 16;
  s += "<text x=\"" + num(lx) + "\" y=\"" + num(ly) + "\" text-anchor=\"middle\" transform=\"rotate(-90 " + num(lx) +
       " " + num(ly) + ")\">frames within error</text>\n";

  const bool named = p.curves.size() > 1;
  for (std::size_t c = 0; c < p.curves.size(); ++c) {
    const CdfCurve& curve = p.curves[c];
    // An inline style: it outranks the stylesheet's .cdf rule, which gives only width and fill.
    const std::string stroke = "stroke:" + colour(c);
    s += "<polyline class=\"cdf\" points=\"";
    for (std::size_t i = 0; i < curve.points.size(); ++i) {
      if (i) s += ' ';
      s += num(sx(curve.points[i].error)) + "," + num(sy(curve.points[i].fraction));
    }
    s += "\" style=\"" + stroke + "\"/>\n";
    if (!std::isfinite(curve.median)) continue;
    const double mx = sx(curve.median);
    s += "<line x1=\"" + num(mx) + "\" y1=\"" + num(py) + "\" x2=\"" + num(mx) + "\" y2=\"" + num(sy(1)) +
         "\" class=\"median\" style=\"" + stroke + "\"/>\n";
    // A CDF stays ≤ 50 % left of its median and ≥ 50 % right of it: the label goes in the empty quarter, right of
    // the line near the bottom, or (a median in the right half, so the label fits) left of it near the top.
    // Several curves' labels stack so that equal medians stay readable.
    const bool right_half = mx > px + kPlotWidth / 2;
    const double offset = kLabelStep * double(c);
    const std::string what = (named ? curve.name + ": " : std::string()) + "median " + label(curve.median) + " " + p.unit;
    s += "<text x=\"" + num(right_half ? mx - 4 : mx + 4) + "\" y=\"" +
         num(right_half ? sy(1) + 14 + offset : sy(0) - 8 - offset) + "\" text-anchor=\"" +
         (right_half ? "end" : "start") + "\" class=\"median-label\" style=\"fill:" + colour(c) + "\">" +
         xml_escape(what) + "</text>\n";
  }
  if (named) {  // lower right, above the bottom median labels' rows
    const double right = px + kPlotWidth - 6;
    double y = py - 8 - kLabelStep * double(p.curves.size());
    for (std::size_t c = 0; c < p.curves.size(); ++c, y -= kLabelStep) {
      s += "<line x1=\"" + num(right - 18) + "\" y1=\"" + num(y - 4) + "\" x2=\"" + num(right) + "\" y2=\"" +
           num(y - 4) + "\" class=\"legend\" style=\"stroke:" + colour(c) + "\"/>\n";
      s += text(right - 22, y, "end", p.curves[c].name, "legend-label");
    }
  }
  return s + "</g>\n";
}

}  // namespace

std::string xml_escape(std::string_view text) {
  std::string out;
  out.reserve(text.size());
  for (char c : text) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      case '\'': out += "&apos;"; break;
      default: out += c;
    }
  }
  return out;
}

std::vector<double> axis_ticks(double max) {
  if (!(std::isfinite(max) && max > 0)) return {0, 0.25, 0.5, 0.75, 1};
  const double raw = max / 6, magnitude = std::pow(10.0, std::floor(std::log10(raw)));
  double step = 10 * magnitude;
  for (double m : {1.0, 2.0, 5.0}) {
    if (m * magnitude >= raw) {
      step = m * magnitude;
      break;
    }
  }
  const int n = int(std::ceil(max / step * (1 - 1e-12)));  // a max on a tick gets no extra one
  std::vector<double> ticks;
  for (int i = 0; i <= n; ++i) ticks.push_back(i * step);
  return ticks;
}

std::string cdf_plot_svg(std::span<const CdfPanel> panels, std::string_view caption) {
  const double width = kPanelWidth * double(std::max<std::size_t>(panels.size(), 1));
  const double height = kCaptionHeight + kPanelHeight;
  std::string s = "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n";
  s += "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" + num(width) + "\" height=\"" + num(height) +
       "\" viewBox=\"0 0 " + num(width) + " " + num(height) + "\" font-family=\"sans-serif\" font-size=\"11\">\n";
  s += "<title>" + xml_escape(caption) + "</title>\n";
  s += "<style>.axis{stroke:#000;stroke-width:1}.grid{stroke:#ddd;stroke-width:1}"
       ".cdf{fill:none;stroke-width:1.5}.median{stroke-width:1;stroke-dasharray:4 3}.legend{stroke-width:2}"
       ".title{font-size:13px;font-weight:bold}.caption{font-size:12px}</style>\n";
  s += "<rect width=\"100%\" height=\"100%\" fill=\"#fff\"/>\n";
  s += text(width / 2, 18, "middle", caption, "caption");
  for (std::size_t i = 0; i < panels.size(); ++i) s += panel_svg(panels[i], kPanelWidth * double(i), kCaptionHeight);
  return s + "</svg>\n";
}

}  // namespace sppnet::apps
