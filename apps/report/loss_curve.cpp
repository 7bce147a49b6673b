#include "apps/report/loss_curve.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "apps/report/svg_plot.h"

namespace sppnet::apps {

namespace {

constexpr double kPanelWidth = 420, kPanelHeight = 300, kCaptionHeight = 28;
constexpr double kLeft = 62, kRight = 16, kTop = 34, kBottom = 46;
constexpr double kPlotWidth = kPanelWidth - kLeft - kRight, kPlotHeight = kPanelHeight - kTop - kBottom;

std::string coord(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.2f", v);
  return b;
}

std::string label(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.4g", std::abs(v) < 1e-12 ? 0.0 : v);
  return b;
}

// Round ticks covering [lo, hi] (lo may be negative): steps of 1, 2 or 5 × 10ᵏ, about 4 to 8 of them.
std::vector<double> ticks_between(double lo, double hi) {
  if (!(std::isfinite(lo) && std::isfinite(hi)) || hi <= lo) {
    const double mid = std::isfinite(lo) ? lo : 0;
    lo = mid - 1, hi = mid + 1;
  }
  const double raw = (hi - lo) / 6, mag = std::pow(10.0, std::floor(std::log10(raw)));
  const double step = raw / mag <= 1 ? mag : raw / mag <= 2 ? 2 * mag : raw / mag <= 5 ? 5 * mag : 10 * mag;
  std::vector<double> t;
  for (double v = std::floor(lo / step) * step; v < hi + step * 0.999; v += step) t.push_back(v);
  return t;
}

struct Series {
  const char* name;
  const char* colour;
  double LossPoint::*value;
};

std::string panel(const std::vector<LossPoint>& pts, const std::vector<Series>& series, const std::string& title,
                  double x0, double y0) {
  double lo = INFINITY, hi = -INFINITY, last_step = 1;
  for (const LossPoint& p : pts) {
    for (const Series& s : series) lo = std::min(lo, p.*s.value), hi = std::max(hi, p.*s.value);
    last_step = std::max(last_step, p.step);
  }
  const std::vector<double> yt = ticks_between(lo, hi), xt = axis_ticks(last_step);
  const double px = x0 + kLeft, py = y0 + kTop + kPlotHeight;
  auto sx = [&](double step) { return px + std::clamp(step / xt.back(), 0.0, 1.0) * kPlotWidth; };
  auto sy = [&](double v) { return py - std::clamp((v - yt.front()) / (yt.back() - yt.front()), 0.0, 1.0) * kPlotHeight; };

  std::string s = "<g class=\"panel\">\n";
  s += "<text x=\"" + coord(px + kPlotWidth / 2) + "\" y=\"" + coord(y0 + kTop - 12) +
       "\" text-anchor=\"middle\" class=\"title\">" + xml_escape(title) + "</text>\n";
  s += "<rect x=\"" + coord(px) + "\" y=\"" + coord(py - kPlotHeight) + "\" width=\"" + coord(kPlotWidth) +
       "\" height=\"" + coord(kPlotHeight) + "\" class=\"frame\"/>\n";
  for (double v : xt) {
    s += "<line x1=\"" + coord(sx(v)) + "\" y1=\"" + coord(py) + "\" x2=\"" + coord(sx(v)) + "\" y2=\"" +
         coord(py + 4) + "\" class=\"tick\"/>\n";
    s += "<text x=\"" + coord(sx(v)) + "\" y=\"" + coord(py + 16) + "\" text-anchor=\"middle\">" + label(v) +
         "</text>\n";
  }
  for (double v : yt) {
    s += "<line x1=\"" + coord(px - 4) + "\" y1=\"" + coord(sy(v)) + "\" x2=\"" + coord(px + kPlotWidth) +
         "\" y2=\"" + coord(sy(v)) + "\" class=\"grid\"/>\n";
    s += "<text x=\"" + coord(px - 7) + "\" y=\"" + coord(sy(v) + 4) + "\" text-anchor=\"end\">" + label(v) +
         "</text>\n";
  }
  s += "<text x=\"" + coord(px + kPlotWidth / 2) + "\" y=\"" + coord(py + 36) +
       "\" text-anchor=\"middle\">step</text>\n";
  double legend_y = py - kPlotHeight + 14;
  for (const Series& ser : series) {
    s += "<polyline class=\"curve\" data-series=\"" + std::string(ser.name) + "\" stroke=\"" + ser.colour +
         "\" points=\"";
    for (size_t i = 0; i < pts.size(); ++i) s += (i ? " " : "") + coord(sx(pts[i].step)) + "," + coord(sy(pts[i].*ser.value));
    s += "\"/>\n";
    s += "<text x=\"" + coord(px + kPlotWidth - 8) + "\" y=\"" + coord(legend_y) + "\" text-anchor=\"end\" fill=\"" +
         ser.colour + "\">" + xml_escape(ser.name) + "</text>\n";
    legend_y += 13;
  }
  return s + "</g>\n";
}

}  // namespace

std::vector<LossPoint> read_loss_log(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::invalid_argument(path + ": expected a training log, found a missing or unreadable file");
  std::string line;
  std::getline(in, line);
  std::vector<std::string> columns;
  std::stringstream hs(line);
  for (std::string c; std::getline(hs, c, ',');) columns.push_back(c);
  auto column = [&](const char* name) {
    const auto at = std::find(columns.begin(), columns.end(), name);
    if (at == columns.end()) {
      throw std::invalid_argument(path + ": expected a column '" + name + "' in the header, found '" + line + "'");
    }
    return size_t(at - columns.begin());
  };
  const size_t step = column("step"), loss = column("loss"), t = column("t_term"), q = column("q_term");
  std::vector<LossPoint> pts;
  for (int number = 2; std::getline(in, line); ++number) {
    std::vector<std::string> f;
    std::stringstream ls(line);
    for (std::string c; std::getline(ls, c, ',');) f.push_back(c);
    auto value = [&](size_t i) {
      char* end = nullptr;
      const double v = i < f.size() ? std::strtod(f[i].c_str(), &end) : 0;
      if (i >= f.size() || end == f[i].c_str() || *end != '\0') {
        throw std::invalid_argument(path + ": line " + std::to_string(number) + ": expected " +
                                    std::to_string(columns.size()) + " numbers, found '" + line + "'");
      }
      return v;
    };
    pts.push_back({value(step), value(loss), value(t), value(q)});
  }
  return pts;
}

std::string loss_curve_svg(const std::vector<LossPoint>& points, std::string_view caption) {
  const double width = 2 * kPanelWidth, height = kPanelHeight + kCaptionHeight;
  std::string s = "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" + coord(width) + "\" height=\"" +
                  coord(height) + "\" viewBox=\"0 0 " + coord(width) + " " + coord(height) + "\">\n";
  s += "<title>" + xml_escape(caption) + "</title>\n";
  s += "<style>text{font:11px sans-serif}.title{font-weight:bold}.frame{fill:none;stroke:#444}"
       ".grid{stroke:#ddd}.tick{stroke:#444}.curve{fill:none;stroke-width:1.5}</style>\n";
  s += "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n";
  s += "<text x=\"" + coord(width / 2) + "\" y=\"18\" text-anchor=\"middle\" class=\"title\">" + xml_escape(caption) +
       "</text>\n";
  s += panel(points, {{"loss", "#1f77b4", &LossPoint::loss}}, "total loss", 0, kCaptionHeight);
  s += panel(points, {{"t term", "#ff7f0e", &LossPoint::t_term}, {"q term", "#2ca02c", &LossPoint::q_term}},
             "position and rotation terms", kPanelWidth, kCaptionHeight);
  return s + "</svg>\n";
}

}  // namespace sppnet::apps
