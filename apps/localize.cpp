#include "apps/localize.h"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "apps/bad_input.h"
#include "apps/evaluation/model_file.h"
#include "apps/evaluation/query_images.h"
#include "apps/sift_options.h"
#include "apps/report/text_report.h"
#include "net/checkpoint.h"
#include "net/predictor.h"
#include "runtime/context.h"
#include "synth/core/clock.h"
#include "synth/core/format_error.h"
#include "synth/io/workspace.h"

namespace sppnet::apps {

namespace fs = std::filesystem;

namespace {

struct LocalizeArgs : QueryVerbArgs {
  std::string csv;
  std::vector<std::string> images;
  uint32_t batch = 16;
  uint32_t encodings = 1;
};

struct Timing {
  double sift_s = 0, predict_s = 0;
  double total() const { return std::max(sift_s + predict_s, 1e-9); }
};

// One line per image: its path as given, c, then q (w x y z).
std::string poses_csv(const std::vector<std::string>& images, const std::vector<net::Prediction>& predictions) {
  std::string s = "image,cx,cy,cz,qw,qx,qy,qz\n";
  for (std::size_t i = 0; i < images.size(); ++i) {
    const synth::Pose& p = predictions[i].pose;
    s += csv_field(images[i]);
    for (double v : {p.c.x(), p.c.y(), p.c.z(), p.q.w(), p.q.x(), p.q.y(), p.q.z()}) s += "," + exact(v);
    s += "\n";
  }
  return s;
}

nlohmann::json image_json(const std::string& image, const Query& query, const net::Prediction& p) {
  const Eigen::Matrix3d R = p.pose.rotation();
  const Eigen::Vector3d t = p.pose.translation();
  nlohmann::json rows = nlohmann::json::array();
  for (int r = 0; r < 3; ++r) rows.push_back({R(r, 0), R(r, 1), R(r, 2)});
  return {{"image", image},
          {"name", query.view.name},
          {"workspace_view", query.workspace_view},
          {"c", {p.pose.c.x(), p.pose.c.y(), p.pose.c.z()}},
          {"q", {p.pose.q.w(), p.pose.q.x(), p.pose.q.y(), p.pose.q.z()}},
          {"R", rows},
          {"t", {t.x(), t.y(), t.z()}},
          {"keypoints", query.view.keypoints.size()},
          {"filled_cells", p.filled_cells}};
}

void print_table(const LocalizeArgs& a, const std::vector<Query>& queries,
                 const std::vector<net::Prediction>& predictions) {
  std::printf("%11s %11s %11s %9s %9s %9s %9s %9s %6s  %s\n", "cx", "cy", "cz", "qw", "qx", "qy", "qz", "keypoints",
              "cells", "image");
  for (std::size_t i = 0; i < queries.size(); ++i) {
    const synth::Pose& p = predictions[i].pose;
    std::printf("%11.4f %11.4f %11.4f %9.6f %9.6f %9.6f %9.6f %9zu %6u  %s\n", p.c.x(), p.c.y(), p.c.z(), p.q.w(),
                p.q.x(), p.q.y(), p.q.z(), queries[i].view.keypoints.size(), predictions[i].filled_cells,
                a.images[i].c_str());
  }
}

void localize(LocalizeArgs& a) {
  if (a.images.empty()) throw std::invalid_argument("no images given: sppnet localize " + a.workspace + " IMAGE…");
  if (!a.csv.empty()) check_output_file(a.csv);  // before SIFT and prediction, not after
  const auto [ws, model, notes] = open_query_verb(a);

  Timing time;
  synth::Clock::time_point start = synth::Clock::now();
  auto lap = [&start] {
    const double s = synth::seconds_since(start);
    start = synth::Clock::now();
    return s;
  };
  const std::vector<Query> queries = read_queries(ws, a.images, a.sift);
  time.sift_s = lap();
  for (std::size_t i = 0; i < queries.size(); ++i) {
    if (queries[i].view.keypoints.empty()) {
      std::fprintf(notes, "note: %s has no SIFT keypoints; its pose says nothing about the image\n",
                   a.images[i].c_str());
    }
  }

  const uint32_t batch = uint32_t(std::min<std::size_t>(a.batch, queries.size()));
  rt::Context ctx;
  net::Predictor predictor(ctx, model, {batch, a.seed, /*contributions=*/false, a.encodings});
  std::vector<const synth::View*> inputs;
  for (const Query& q : queries) inputs.push_back(&q.view);
  lap();  // device set-up is not the images' time
  const std::vector<net::Prediction> predictions = predictor.predict(inputs);
  time.predict_s = lap();

  if (!a.csv.empty()) write_text_atomically(a.csv, poses_csv(a.images, predictions));
  const double images_per_s = double(queries.size()) / time.total();
  if (a.json) {
    nlohmann::json images = nlohmann::json::array();
    for (std::size_t i = 0; i < queries.size(); ++i) {
      images.push_back(image_json(a.images[i], queries[i], predictions[i]));
    }
    nlohmann::json j = {{"model", a.model},
                        {"config", config_json(model.config)},
                        {"epoch", model.epoch},
                        {"seed", a.seed},
                        {"encodings", a.encodings},
                        {"batch", batch},
                        {"device", ctx.info().name},
                        {"images", images},
                        {"seconds", {{"sift", time.sift_s}, {"predict", time.predict_s}}},
                        {"images_per_s", images_per_s}};
    if (!a.csv.empty()) j["csv"] = a.csv;
    std::printf("%s\n", j.dump(2).c_str());
  } else {
    print_table(a, queries, predictions);
    std::printf("%zu image%s in %.3f s: %.1f images/s (SIFT %.3f s, prediction %.3f s, batch %u on %s)\n",
                queries.size(), queries.size() == 1 ? "" : "s", time.total(), images_per_s, time.sift_s,
                time.predict_s, batch, ctx.info().name.c_str());
    if (!a.csv.empty()) std::printf("poses: %s\n", a.csv.c_str());
  }
}

}  // namespace

void add_localize_command(CLI::App& app) {
  auto* a = new LocalizeArgs;  // lives as long as the App (the process)
  CLI::App* cmd = app.add_subcommand("localize", "camera pose of each image by a trained model");
  add_query_verb_options(cmd, *a, "the images' size",
                         "SIFT features kept per image (0: all; default: what the workspace's import kept)",
                         [a] { localize(*a); });
  cmd->add_option("images", a->images, "query images, taken with the workspace's camera");
  cmd->add_option("--batch", a->batch, "images per prediction batch (lowered to the number of images)")
      ->check(CLI::Range(1, 4096));
  cmd->add_option("--encodings", a->encodings, kEncodingsHelp)->check(CLI::Range(1, 1024));
  cmd->add_option("--csv", a->csv, "also write the poses to this CSV file (image, c, q)");
}

}  // namespace sppnet::apps
