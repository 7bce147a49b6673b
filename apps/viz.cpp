#include "apps/viz.h"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <numeric>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "apps/bad_input.h"
#include "apps/evaluation/realism_report.h"
#include "apps/report/contribution_plot.h"
#include "apps/report/realism_overlay.h"
#include "apps/synth.h"
#include "apps/evaluation/model_file.h"
#include "apps/evaluation/query_images.h"
#include "apps/sift_options.h"
#include "apps/report/text_report.h"
#include "net/checkpoint.h"
#include "net/grid_encoder.h"
#include "net/predictor.h"
#include "synth/sfm/image_file.h"
#include "runtime/context.h"
#include "synth/core/format_error.h"
#include "synth/io/view_lookup.h"
#include "synth/io/workspace.h"
#include "synth/synthesis/views_at_poses.h"

namespace sppnet::apps {

namespace fs = std::filesystem;

namespace {

constexpr std::size_t kTop = 10;

struct VizArgs : QueryVerbArgs {
  std::string image, out;
  bool grid_lines = false;
  bool synthetic = false;
};

// -o is checked before any work: given, with an extension OpenCV has an encoder for, and a file that can be written.
void check_output(const std::string& out) {
  if (out.empty()) throw std::invalid_argument("no output image given: sppnet viz WS IMAGE -o OUT.png");
  const std::string ext = fs::path(out).extension().string();
  if (ext.empty() || !cv::haveImageWriter(out))
    throw synth::FormatError::whole_file(out, "an image name whose extension OpenCV can write (.png, .jpg, …)",
                                         ext.empty() ? "no extension" : "'" + ext + "'");
  check_output_file(out);
}

// The image as drawn: colour when it has colour, else grey (the plot converts it).
cv::Mat read_for_drawing(const std::string& path) {
  cv::Mat m = synth::read_image(path, cv::IMREAD_ANYCOLOR);
  if (m.channels() == 4) cv::cvtColor(m, m, cv::COLOR_BGRA2BGR);
  return m;
}

struct Contributions {
  std::vector<uint8_t> kept;       // per keypoint: its cell's choice
  std::vector<std::size_t> order;  // kept keypoints, most units first (ties: list order)
  int64_t kept_units = 0;
};

Contributions contributions(const synth::View& view, const net::Prediction& p, uint32_t grid, uint64_t seed) {
  // The predictor's own choice per cell: the same encoder, the same seed.
  const net::GridEncoding enc = net::encode_grid(view.keypoints, view.intrinsics.width, view.intrinsics.height, grid,
                                                 net::prediction_seed(seed, view.name));
  Contributions c;
  c.kept.assign(view.keypoints.size(), 0);
  for (int32_t k : enc.keypoint) {
    if (k >= 0) c.kept[std::size_t(k)] = 1;
  }
  for (std::size_t k = 0; k < c.kept.size(); ++k) {
    if (c.kept[k]) c.order.push_back(k), c.kept_units += p.keypoint_units[k];
  }
  std::stable_sort(c.order.begin(), c.order.end(),
                   [&](std::size_t a, std::size_t b) { return p.keypoint_units[a] > p.keypoint_units[b]; });
  return c;
}

// Most telling first: a narrow image clips the line at its right end.
std::string title_of(const synth::View& view, const net::Prediction& p, double empty_share) {
  char buf[256];
  std::snprintf(buf, sizeof buf, "empty cells %.1f%% of units  c = (%.2f, %.2f, %.2f)  %s", 100 * empty_share,
                p.pose.c.x(), p.pose.c.y(), p.pose.c.z(), view.name.c_str());
  return buf;
}

nlohmann::json keypoint_json(const synth::Keypoint& k, std::size_t index, int32_t units) {
  return {{"index", index}, {"x", k.x}, {"y", k.y}, {"scale", k.scale}, {"units", units}};
}

// --synthetic: the synthetic view at the pose of the workspace view IMAGE is, made as the workspace's synthetic
// views were (scene.json), drawn over the image with the view's own keypoints; no model is read.
void viz_synthetic(const VizArgs& a) {
  check_output(a.out);
  const synth::Workspace ws = synth::read_workspace(a.workspace);
  const std::optional<std::string> name = synth::ViewLookup(ws).find(a.image);
  const synth::View* real = nullptr;
  for (const std::vector<synth::View>* set : {&ws.test, &ws.map.views})
    for (const synth::View& v : *set)
      if (name && v.name == *name && !real) real = &v;
  if (!real) {
    throw synth::FormatError::whole_file(a.image, "one of " + a.workspace + "'s views (--synthetic draws the synthetic "
                                         "view at a view's pose)", "none of them");
  }
  std::string made_with;
  synth::SynthesisOptions o = recorded_synthesis_options(ws, &made_with);
  o.seed = a.seed;
  const synth::ViewsAtPoses at = synth::synthesize_at_poses(ws.map, {*real}, o);
  if (at.views.empty()) {
    throw std::invalid_argument(a.image + ": its pose gives no synthetic view (pruned: inside or near the map's "
                                "points, or too few projected points)");
  }
  RealismReport report = measure_realism({*real}, at, uint32_t(ws.scene.grid));
  report.options = made_with;
  const ViewRealism& r = report.views.at(0);
  char title[256];
  std::snprintf(title, sizeof title, "%s: %zu real, %zu synthetic keypoints; projected within 4 px: %.0f%%",
                real->name.c_str(), r.real, r.synthetic, 100 * r.projected_near_4px);
  const cv::Mat image = read_for_drawing(a.image);
  const cv::Mat plot = plot_realism_overlay({&image, &real->keypoints, &at.views[0], at.kind_counts[0], title});
  std::vector<unsigned char> bytes;
  if (!cv::imencode(fs::path(a.out).extension().string(), plot, bytes))
    throw synth::FormatError::whole_file(a.out, "an image OpenCV can encode", "its encoder failing");
  write_bytes_atomically(a.out, bytes);
  nlohmann::json j = report.json();
  j["image"] = a.image;
  j["output"] = a.out;
  if (a.json) {
    std::printf("%s\n", j.dump(2).c_str());
    return;
  }
  std::printf("image: %s (%s)\nsynthetic view made with %s\n", a.image.c_str(), real->name.c_str(), made_with.c_str());
  for (const std::string& line : realism_summary_lines(j)) std::printf("%s\n", line.c_str());
  std::printf("overlay: %s (%dx%d)\n", a.out.c_str(), plot.cols, plot.rows);
}

void viz(VizArgs& a) {
  if (a.synthetic) return viz_synthetic(a);
  check_output(a.out);
  const auto [ws, model, notes] = open_query_verb(a);

  const Query query = std::move(read_queries(ws, {a.image}, a.sift)[0]);
  const cv::Mat image = read_for_drawing(a.image);
  const synth::View& view = query.view;
  rt::Context ctx;
  net::Predictor predictor(ctx, model, {1, a.seed, /*contributions=*/true});
  const net::Prediction p = predictor.predict(view);
  const int64_t total = predictor.units_per_view();
  const uint32_t grid = uint32_t(model.config.grid);
  const Contributions c = contributions(view, p, grid, a.seed);
  const double empty_share = total > 0 ? double(p.empty_cell_units) / double(total) : 0.0;

  const cv::Mat plot = plot_contributions({&image, view.keypoints, p.keypoint_units, c.kept, grid, a.grid_lines,
                                           title_of(view, p, empty_share)});
  std::vector<unsigned char> bytes;
  if (!cv::imencode(fs::path(a.out).extension().string(), plot, bytes))
    throw synth::FormatError::whole_file(a.out, "an image OpenCV can encode", "its encoder failing");
  write_bytes_atomically(a.out, bytes);

  const std::size_t top = std::min(kTop, c.order.size());
  if (a.json) {
    nlohmann::json kept = nlohmann::json::array(), best = nlohmann::json::array();
    for (std::size_t k = 0; k < view.keypoints.size(); ++k) {
      if (c.kept[k]) kept.push_back(keypoint_json(view.keypoints[k], k, p.keypoint_units[k]));
    }
    for (std::size_t i = 0; i < top; ++i) {
      const std::size_t k = c.order[i];
      best.push_back(keypoint_json(view.keypoints[k], k, p.keypoint_units[k]));
    }
    const nlohmann::json j = {{"image", a.image},
                              {"name", view.name},
                              {"workspace_view", query.workspace_view},
                              {"model", a.model},
                              {"config", config_json(model.config)},
                              {"seed", a.seed},
                              {"output", a.out},
                              {"width", plot.cols},
                              {"height", plot.rows},
                              {"c", {p.pose.c.x(), p.pose.c.y(), p.pose.c.z()}},
                              {"q", {p.pose.q.w(), p.pose.q.x(), p.pose.q.y(), p.pose.q.z()}},
                              {"keypoint_count", view.keypoints.size()},
                              {"kept_count", c.order.size()},
                              {"filled_cells", p.filled_cells},
                              {"units_per_view", total},
                              {"kept_units", c.kept_units},
                              {"empty_cell_units", p.empty_cell_units},
                              {"empty_cell_share", empty_share},
                              {"keypoints", kept},
                              {"top", best}};
    std::printf("%s\n", j.dump(2).c_str());
    return;
  }
  std::printf("image: %s (%s)\n", a.image.c_str(), view.name.c_str());
  std::printf("c: %.4f %.4f %.4f  q: %.6f %.6f %.6f %.6f\n", p.pose.c.x(), p.pose.c.y(), p.pose.c.z(), p.pose.q.w(),
              p.pose.q.x(), p.pose.q.y(), p.pose.q.z());
  std::printf("keypoints: %zu, kept: %zu, filled cells: %u of %u\n", view.keypoints.size(), c.order.size(),
              p.filled_cells, grid * grid);
  std::printf("units: %lld in all = %lld by kept keypoints + %d by empty cells (%.1f%%)\n", (long long)total,
              (long long)c.kept_units, p.empty_cell_units, 100 * empty_share);
  std::printf("top %zu keypoints by units:\n%10s %10s %7s\n", top, "x", "y", "units");
  for (std::size_t i = 0; i < top; ++i) {
    const synth::Keypoint& k = view.keypoints[c.order[i]];
    std::printf("%10.2f %10.2f %7d\n", k.x, k.y, p.keypoint_units[c.order[i]]);
  }
  std::printf("map: %s (%dx%d)\n", a.out.c_str(), plot.cols, plot.rows);
}

}  // namespace

void add_viz_command(CLI::App& app) {
  auto* a = new VizArgs;  // lives as long as the App (the process)
  CLI::App* cmd = app.add_subcommand("viz", "feature contributions of an image: the max-pool units each keypoint wins");
  add_query_verb_options(cmd, *a, "the image's size",
                         "SIFT features kept (0: all; default: what the workspace's import kept)", [a] { viz(*a); });
  cmd->add_option("image", a->image, "the query image, taken with the workspace's camera")->required();
  cmd->add_option("-o,--output", a->out, "the map to write (.png, .jpg, … as OpenCV writes them)");
  cmd->add_flag("--grid-lines", a->grid_lines, "draw the model's grid faintly");
  cmd->add_flag("--synthetic", a->synthetic,
                "instead: the synthetic view at the pose of the workspace view IMAGE is, over the image (real "
                "keypoints, synthetic ones by kind) and its realism; no model is read");
}

}  // namespace sppnet::apps
