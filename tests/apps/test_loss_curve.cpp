// The training log's loss curve: the log is read by its header's column names, a malformed line is named, and the
// SVG draws each series as one polyline of exactly the log's points, within its panel, negative totals included.
#include <gtest/gtest.h>

#include <algorithm>
#include <regex>
#include <stdexcept>
#include <string>

#include "apps/report/loss_curve.h"
#include "tests/support/temp_dir.h"

namespace sppnet::test {
namespace {

std::string points_of(const std::string& svg, const std::string& series) {
  const std::regex re("data-series=\"" + series + "\"[^>]*points=\"([^\"]*)\"");
  std::smatch m;
  return std::regex_search(svg, m, re) ? m[1].str() : "";
}

TEST(LossCurve, ReadsTheLogByItsColumnNames) {
  TempDir dir;
  const std::string csv = dir.write("a.csv",
                                    "step,epoch,loss,t_term,q_term,lr,seconds\n"
                                    "10,1,5.5,1.25,0.5,0.001,0.1\n"
                                    "20,2,-1.5,0.75,0.25,0.001,0.1\n");
  const auto pts = apps::read_loss_log(csv);
  ASSERT_EQ(pts.size(), 2u);
  EXPECT_EQ(pts[1].step, 20);
  EXPECT_EQ(pts[1].loss, -1.5);
  EXPECT_EQ(pts[1].t_term, 0.75);
  EXPECT_EQ(pts[1].q_term, 0.25);
  // Columns in another order are found by name.
  const std::string other = dir.write("b.csv", "loss,q_term,t_term,step\n2,0.5,1.5,7\n");
  const auto b = apps::read_loss_log(other);
  ASSERT_EQ(b.size(), 1u);
  EXPECT_EQ(b[0].step, 7);
  EXPECT_EQ(b[0].t_term, 1.5);
}

TEST(LossCurve, ABadLogIsNamed) {
  TempDir dir;
  const std::string missing = dir.write("m.csv", "step,loss,t_term\n1,2,3\n");
  try {
    apps::read_loss_log(missing);
    FAIL() << "a log without q_term was read";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("q_term"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(missing), std::string::npos) << e.what();
  }
  const std::string bad = dir.write("n.csv", "step,loss,t_term,q_term\n1,2,3,4\n2,x,3,4\n");
  try {
    apps::read_loss_log(bad);
    FAIL() << "a malformed number was read";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("line 3"), std::string::npos) << e.what();
  }
  EXPECT_THROW(apps::read_loss_log(dir.file("none.csv")), std::invalid_argument);
}

TEST(LossCurve, EachSeriesIsOnePolylineOfTheLogsPoints) {
  std::vector<apps::LossPoint> pts;
  for (int i = 1; i <= 5; ++i) pts.push_back({double(10 * i), 4.0 - 2.0 * i, 1.0 / i, 0.5 / i});
  const std::string svg = apps::loss_curve_svg(pts, "loss of <model>");
  EXPECT_EQ(svg.rfind("<svg", 0), 0u);
  EXPECT_NE(svg.find("<title>loss of &lt;model&gt;</title>"), std::string::npos);
  for (const char* series : {"loss", "t term", "q term"}) {
    const std::string p = points_of(svg, series);
    EXPECT_EQ(std::count(p.begin(), p.end(), ','), 5) << series << ": " << p;
  }
  // The total falls below 0 here (−6): its axis reaches there, so no point is clamped onto the frame's edge twice.
  const std::string total = points_of(svg, "loss");
  std::regex pair("([0-9.]+),([0-9.]+)");
  std::vector<double> ys;
  for (auto it = std::sregex_iterator(total.begin(), total.end(), pair); it != std::sregex_iterator(); ++it) {
    ys.push_back(std::stod((*it)[2].str()));
  }
  ASSERT_EQ(ys.size(), 5u);
  for (size_t i = 1; i < ys.size(); ++i) EXPECT_GT(ys[i], ys[i - 1]) << "a falling loss is drawn lower each time";
}

}  // namespace
}  // namespace sppnet::test
