#include "synth/render/render_scene.h"

#include <chrono>
#include <ctime>
#include <future>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "synth/core/atomic_write.h"
#include "synth/core/clock.h"
#include "synth/core/format_error.h"
#include "synth/render/dataset_files.h"
#include "synth/render/image_renderer.h"
#include "synth/render/trajectory.h"

namespace sppnet::synth::render {

namespace fs = std::filesystem;

namespace {

// A previous render: a folder with a render.json that says so.
bool is_previous_render(const fs::path& dir) {
  std::ifstream in(dir / kRenderFile);
  if (!in) return false;
  try {
    const nlohmann::json j = nlohmann::json::parse(in);
    return j.is_object() && j.value("format", "") == "sppnet-scene-render";
  } catch (const nlohmann::json::exception&) {
    return false;
  }
}

void check_output(const fs::path& out) {
  if (out.empty()) throw std::invalid_argument("no output folder given (-o DIR)");
  std::error_code ec;
  const fs::file_status st = fs::status(out, ec);
  if (!fs::exists(st)) return;
  if (!fs::is_directory(st)) throw FormatError::whole_file(out.string(), "a folder for the render (or nothing)", "a file");
  if (!fs::is_empty(out, ec) && !is_previous_render(out)) {
    throw FormatError::whole_file(out.string(), "an empty folder or a previous render (with render.json)",
                                  "a folder holding other files; refusing to replace it");
  }
}

nlohmann::json render_json(const SceneDescription& scene, const RenderSettings& s, const Intrinsics& K, int train,
                           int test) {
  return {{"format", "sppnet-scene-render"},
          {"version", 1},
          {"preset", s.preset.empty() ? scene.name : s.preset},
          {"scene", scene.name},
          {"seed", s.seed},
          {"kind", scene.outdoor ? "outdoor" : "indoor"},
          {"metres_per_unit", 1},
          {"up", "z"},
          {"intrinsics",
           {{"model", "PINHOLE"}, {"width", K.width}, {"height", K.height}, {"fx", K.fx}, {"fy", K.fy}, {"cx", K.cx},
            {"cy", K.cy}}},
          {"train", train},
          {"test", test},
          {"images", "images"},
          {"colmap_model", "sparse"},
          {"lists", {{"train", "dataset_train.txt"}, {"test", "dataset_test.txt"}}},
          {"train_path",
           {{"center", {scene.train_path.center.x(), scene.train_path.center.y()}},
            {"radii", {scene.train_path.radii.x(), scene.train_path.radii.y()}},
            {"height", scene.train_path.height},
            {"jitter", scene.train_path.jitter}}},
          {"test_path", {{"offset", scene.test_path.offset}, {"turn_deg", scene.test_path.turn_deg}}}};
}

}  // namespace

std::string frame_name(const std::string& split, int index) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "frame-%05d.png", index);
  return split + "/" + buf;
}

RenderReport render_dataset(const SceneDescription& scene, const RenderSettings& s, const std::string& output,
                            const FrameProgress& progress) {
  const Clock::time_point start = Clock::now();
  if (output.empty()) throw std::invalid_argument("no output folder given (-o DIR)");
  // Absolute, so "." and "dir/" name a folder that can be renamed.
  const fs::path out = fs::absolute(fs::path(output)).lexically_normal();
  const fs::path target = out.filename().empty() ? out.parent_path() : out;
  check_output(target);
  if (s.train_frames < 0 || s.test_frames < 0) throw std::invalid_argument("frame counts must be positive");
  const Intrinsics K = demo_intrinsics(s.width, s.height);
  const int n_train = s.train_frames > 0 ? s.train_frames : scene.train_path.frames;
  const int n_test = s.test_frames > 0 ? s.test_frames : scene.test_path.frames;
  const std::vector<Pose> train = train_poses(scene, n_train, s.seed);
  const std::vector<Pose> test = test_poses(scene, n_test, s.seed);
  check_clearance(scene, train, "train_path");
  check_clearance(scene, test, "test_path");

  std::error_code ec;
  if (target.has_parent_path()) {
    fs::create_directories(target.parent_path(), ec);
    if (ec) throw FormatError::whole_file(target.string(), "a folder whose parent can be created", ec.message());
  }
  const fs::path tmp = temporary_sibling(target);
  fs::remove_all(tmp, ec);
  try {
    for (const char* d : {"images/train", "images/test", "sparse"}) {
      fs::create_directories(tmp / d, ec);
      if (ec) throw FormatError::whole_file((tmp / d).string(), "a folder that can be created", ec.message());
    }
    RenderReport report;
    report.camera = K;
    const ImageRenderer renderer(scene, s.seed, s.threads);
    report.texture_seconds = seconds_since(start);

    std::vector<NamedPose> all, train_list, test_list;
    const std::vector<int> png = {cv::IMWRITE_PNG_COMPRESSION, 1};
    // Each frame's PNG is encoded while the next one is ray cast.
    std::future<void> writing;
    const std::clock_t cpu0 = std::clock();
    for (const auto& [split, poses] : {std::pair<std::string, const std::vector<Pose>*>{"train", &train},
                                       std::pair<std::string, const std::vector<Pose>*>{"test", &test}}) {
      for (std::size_t i = 0; i < poses->size(); ++i) {
        const Clock::time_point t0 = Clock::now();
        RenderedImage im = renderer.render(K, (*poses)[i]);
        report.render_seconds += seconds_since(t0);
        report.max_sky_fraction = std::max(report.max_sky_fraction, im.sky_fraction);
        const std::string name = frame_name(split, int(i));
        if (writing.valid()) writing.get();
        writing = std::async(std::launch::async, [file = (tmp / "images" / name).string(), bgr = std::move(im.bgr), &png] {
          if (!cv::imwrite(file, bgr, png)) {
            throw FormatError::whole_file(file, "an image file that can be written", "a write error");
          }
        });
        all.push_back({name, (*poses)[i]});
        (split == "train" ? train_list : test_list).push_back({"images/" + name, (*poses)[i]});
        if (progress) progress(split, int(i + 1), int(poses->size()));
      }
    }
    if (writing.valid()) writing.get();
    report.cpu_seconds = double(std::clock() - cpu0) / CLOCKS_PER_SEC;
    write_colmap_text_model((tmp / "sparse").string(), K, all);
    write_cambridge_list((tmp / "dataset_train.txt").string(), train_list);
    write_cambridge_list((tmp / "dataset_test.txt").string(), test_list);
    {
      const std::string text = render_json(scene, s, K, n_train, n_test).dump(2) + "\n";
      std::ofstream f(tmp / kRenderFile, std::ios::binary);
      f << text;
      f.close();
      if (!f) throw FormatError::whole_file((tmp / kRenderFile).string(), "a file that can be written", "a write error");
    }
    check_output(target);  // again: something may have moved in while we rendered
    try {
      replace_folder(tmp, target);  // a previous render is replaced only once the new one is whole
    } catch (const fs::filesystem_error& e) {
      throw FormatError::whole_file(target.string(), "a folder the render can be moved into", e.code().message());
    }
    report.output = target.string();
    report.train = n_train;
    report.test = n_test;
    report.total_seconds = seconds_since(start);
    return report;
  } catch (...) {
    fs::remove_all(tmp, ec);
    throw;
  }
}

}  // namespace sppnet::synth::render
