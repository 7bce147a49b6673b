// The CDF plot of `sppnet eval`: a well-formed SVG document, one polyline of exactly the given points per curve and
// panel, a colour, median and legend entry per curve when there are several, escaped text, round axis ticks.
#include <cmath>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "apps/report/svg_plot.h"

namespace sppnet::apps {
namespace {

// Well-formed enough for a hand-written document: one declaration, balanced start/end tags, quoted attributes,
// no raw '<' or stray '&' in text. Returns what is wrong, or "" when nothing is.
std::string xml_problem(const std::string& s) {
  std::vector<std::string> open;
  std::size_t i = 0;
  if (s.rfind("<?xml ", 0) == 0) i = s.find("?>") + 2;
  const std::regex entity("^&(amp|lt|gt|quot|apos);");
  const std::regex tag(R"(^<(/?)([A-Za-z][\w:-]*)((\s+[\w:-]+="[^"<&]*(&(amp|lt|gt|quot|apos);[^"<&]*)*")*)\s*(/?)>)");
  while (i < s.size()) {
    if (s[i] == '&') {
      if (!std::regex_search(s.begin() + long(i), s.end(), entity)) return "stray & at " + std::to_string(i);
      ++i;
    } else if (s[i] == '<') {
      std::smatch m;
      if (!std::regex_search(s.cbegin() + long(i), s.cend(), m, tag)) return "bad tag at " + std::to_string(i);
      const bool closing = m[1] == "/", empty = m[7] == "/";
      if (closing) {
        if (open.empty() || open.back() != m[2]) return "unbalanced </" + m[2].str() + ">";
        open.pop_back();
      } else if (!empty) {
        open.push_back(m[2]);
      }
      i += std::size_t(m.length(0));
    } else {
      ++i;
    }
  }
  return open.empty() ? "" : "unclosed <" + open.back() + ">";
}

std::vector<std::size_t> polyline_point_counts(const std::string& svg) {
  std::vector<std::size_t> counts;
  const std::regex poly(R"re(<polyline class="cdf" points="([^"]*)")re");
  for (auto it = std::sregex_iterator(svg.begin(), svg.end(), poly); it != std::sregex_iterator(); ++it) {
    std::istringstream in((*it)[1].str());
    std::size_t n = 0;
    for (std::string xy; in >> xy; ++n) EXPECT_TRUE(std::regex_match(xy, std::regex(R"(-?\d+\.\d+,-?\d+\.\d+)"))) << xy;
    counts.push_back(n);
  }
  return counts;
}

CdfPanel panel(const std::string& title, const std::string& unit, std::vector<double> errors) {
  return {title, unit, {{"", cdf_points(errors), median(errors)}}};
}

TEST(SvgPlot, TwoPanelsWellFormedWithExactPointCounts) {
  const CdfPanel panels[] = {panel("position error", "m", {0.1, 0.4, 0.2}),
                             panel("rotation error", "deg", {1, 2, 3, 4, 50})};
  const std::string svg = cdf_plot_svg(panels, "scene: 5 test views");
  EXPECT_EQ(xml_problem(svg), "") << svg;
  EXPECT_NE(svg.find("<svg xmlns=\"http://www.w3.org/2000/svg\""), std::string::npos);
  EXPECT_EQ(polyline_point_counts(svg), (std::vector<std::size_t>{7, 11}));  // 2n + 1 each
  EXPECT_NE(svg.find(">median 0.2 m</text>"), std::string::npos) << svg;
  EXPECT_NE(svg.find(">median 3 deg</text>"), std::string::npos) << svg;
  EXPECT_NE(svg.find(">position error (m)</text>"), std::string::npos);
  EXPECT_NE(svg.find(">100%</text>"), std::string::npos);
  EXPECT_NE(svg.find(">50</text>"), std::string::npos) << "the rotation axis reaches the largest error";
}

TEST(SvgPlot, SeveralCurvesColouredNamedAndSharingTheAxis) {
  CdfPanel p{"position error", "m", {}};
  p.curves.push_back({"real", cdf_points(std::vector<double>{1, 2, 3}), 2});
  p.curves.push_back({"pnp", cdf_points(std::vector<double>{0.01, 40, INFINITY}), 40});  // one failure
  const CdfPanel panels[] = {p};
  const std::string svg = cdf_plot_svg(panels, "scene: 3 test views");
  EXPECT_EQ(xml_problem(svg), "") << svg;
  EXPECT_EQ(polyline_point_counts(svg), (std::vector<std::size_t>{7, 5}));  // the failure is not drawn
  const std::regex stroke(R"re(<polyline class="cdf" points="[^"]*" style="stroke:(#[0-9a-f]{6})")re");
  std::vector<std::string> colours;
  for (auto it = std::sregex_iterator(svg.begin(), svg.end(), stroke); it != std::sregex_iterator(); ++it) {
    colours.push_back((*it)[1]);
  }
  ASSERT_EQ(colours.size(), 2u) << svg;
  EXPECT_NE(colours[0], colours[1]);
  EXPECT_NE(svg.find(">real: median 2 m</text>"), std::string::npos) << svg;
  EXPECT_NE(svg.find(">pnp: median 40 m</text>"), std::string::npos) << svg;
  EXPECT_NE(svg.find("class=\"legend-label\">real</text>"), std::string::npos) << svg;
  EXPECT_NE(svg.find("class=\"legend-label\">pnp</text>"), std::string::npos) << svg;
  EXPECT_NE(svg.find(">40</text>"), std::string::npos) << "the axis reaches the largest error of any curve";
  EXPECT_EQ(svg.find(">median 2 m</text>"), std::string::npos) << "several curves: medians carry names";
}

TEST(SvgPlot, EscapesText) {
  EXPECT_EQ(xml_escape("a<b & \"c\" 'd'>"), "a&lt;b &amp; &quot;c&quot; &apos;d&apos;&gt;");
  const CdfPanel panels[] = {panel("x <&> y", "m", {1})};
  const std::string svg = cdf_plot_svg(panels, "R&D \"lab\" <1>");
  EXPECT_EQ(xml_problem(svg), "") << svg;
  EXPECT_NE(svg.find("<title>R&amp;D &quot;lab&quot; &lt;1&gt;</title>"), std::string::npos) << svg;
  EXPECT_NE(svg.find("x &lt;&amp;&gt; y CDF"), std::string::npos) << svg;
  EXPECT_EQ(svg.find("<1>"), std::string::npos);
}

TEST(SvgPlot, NoFiniteErrorsStillAPlot) {
  const CdfPanel panels[] = {{"position error", "m", {{"", cdf_points(std::vector<double>{}), std::nan("")}}}};
  const std::string svg = cdf_plot_svg(panels, "empty");
  EXPECT_EQ(xml_problem(svg), "") << svg;
  EXPECT_EQ(polyline_point_counts(svg), (std::vector<std::size_t>{1}));
  EXPECT_EQ(svg.find("class=\"median"), std::string::npos) << "no median marker";
}

TEST(SvgPlot, AxisTicks) {
  const std::vector<double> unit = axis_ticks(1.0);
  ASSERT_EQ(unit.size(), 6u);  // a max on a tick gets no tick beyond it
  for (std::size_t i = 0; i < unit.size(); ++i) EXPECT_NEAR(unit[i], 0.2 * double(i), 1e-12);
  EXPECT_EQ(axis_ticks(7).back(), 8);
  EXPECT_EQ(axis_ticks(7)[1], 2);
  EXPECT_EQ(axis_ticks(0), (std::vector<double>{0, 0.25, 0.5, 0.75, 1}));
  EXPECT_EQ(axis_ticks(std::nan("")).back(), 1);
  for (double max : {0.013, 0.9, 3.3, 47.0, 180.0, 1234.5}) {
    const std::vector<double> t = axis_ticks(max);
    EXPECT_GE(t.back(), max) << max;
    EXPECT_LT(t[t.size() - 2], max) << max;
    EXPECT_GE(t.size(), 4u) << max;
    EXPECT_LE(t.size(), 8u) << max;
  }
}

}  // namespace
}  // namespace sppnet::apps
