// `sppnet fit` as a user runs it on their own place: a COLMAP model of a scene's training images (with its map
// points) and the scene's test poses imported, then `fit --recipe cpu --minutes 2 --compare`. It writes
// reports/fit.json with both models, the baseline and the recipe as used; a rerun from that file on a fresh copy
// of the workspace gives the same models (every array of the checkpoints bit for bit), and a rerun on the same workspace keeps the views and
// finds the models done. Also `recipe` and `--recipe` on the verbs.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include <nlohmann/json.hpp>

#include "known_pose_scene.h"
#include "net/checkpoint.h"
#include "run_sppnet.h"
#include "synth/io/workspace.h"
#include "tests/support/temp_dir.h"

namespace sppnet::test {
namespace {

namespace fs = std::filesystem;

std::string bytes_of(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

nlohmann::json read_json(const std::string& path) {
  std::ifstream in(path);
  return nlohmann::json::parse(in);
}

class CliFit : public ::testing::Test {
 protected:
  TempDir dir;
  std::string q(const std::string& name) const { return "'" + dir.file(name) + "'"; }

  // The user's place: a COLMAP model of the training images with points, and the test poses as a list.
  void import_place(const std::string& ws) {
    const KnownPoseScene scene(dir.file("scene"), 12, 4);
    const RunResult m = sppnet("map " + q("scene") + " -o " + q("mapped") + " --max-features 800");
    ASSERT_EQ(m.status, 0) << m.output;
    const synth::Workspace mapped = synth::read_workspace(dir.file("mapped"));
    write_colmap_model(scene, mapped, dir.file("model"), mapped.map.views, true);
    const RunResult r = sppnet("import colmap " + q("model") + " --images " + q("scene/images") + " --test-poses " +
                               q("scene/dataset_test.txt") + " -o " + q(ws) + " --threads 2");
    ASSERT_EQ(r.status, 0) << r.output;
  }
};

TEST_F(CliFit, FitsTheMinutesComparesAndRerunsFromItsRecipe) {
  ASSERT_NO_FATAL_FAILURE(import_place("ws"));
  fs::copy(dir.file("ws"), dir.file("ws2"), fs::copy_options::recursive);

  const RunResult r = sppnet("fit " + q("ws") + " --recipe cpu --minutes 2 --compare");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("recipe: cpu (asked for)"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("budget: 2 minutes; a step takes"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("real-only model: the recipe's training settings with "), std::string::npos) << r.output;
  for (const char* stage : {"[1/4]", "[2/4]", "[3/4]", "[4/4]"})
    EXPECT_NE(r.output.find(stage), std::string::npos) << stage << "\n" << r.output;
  const nlohmann::json doc = read_json(dir.file("ws/reports/fit.json"));
  EXPECT_EQ(doc["recipe"]["name"], "cpu");
  // The recipe's train fields resolved for an outdoor workspace (mean bins, the finest level 3), recorded as used;
  // the real-only section's own fields (the maximum, the paper's level) replace them for the real-only model.
  EXPECT_EQ(doc["recipe"]["train"]["bin-pooling"], "mean") << doc["recipe"].dump();
  EXPECT_FALSE(doc["recipe"]["train"].contains("outdoor")) << doc["recipe"].dump();
  EXPECT_EQ(doc["recipe"]["train"]["finest-level"], 3) << doc["recipe"].dump();
  const net::ModelConfig synthetic = net::read_checkpoint(dir.file("ws/models/real+synthetic.sppc")).config;
  const net::ModelConfig real_only = net::read_checkpoint(dir.file("ws/models/real-only.sppc")).config;
  EXPECT_EQ(synthetic.bin_pooling, net::BinPooling::Mean);
  EXPECT_EQ(synthetic.finest_level, 3);
  EXPECT_EQ(real_only.bin_pooling, net::BinPooling::Max);
  EXPECT_EQ(real_only.finest_level, net::kPaperFinestLevel);
  // The budget fitted to the minutes is the recipe's now, with the schedule scaled alike (drop at two thirds).
  const uint64_t steps = doc["recipe"]["train"]["steps"];
  EXPECT_GE(steps, 10u);
  EXPECT_NEAR(double(doc["recipe"]["train"]["lr-step-steps"].get<uint64_t>()), 2.0 * double(steps) / 3, 1.0);
  EXPECT_EQ(doc["models"]["real+synthetic"]["steps"], steps);
  EXPECT_EQ(doc["models"]["real-only"]["steps"], doc["recipe"]["real-only"]["steps"]);
  // Each model's schedule runs whole in its own budget: its drop at two thirds of its steps, its warm-up a tenth.
  for (const char* m : {"real-only", "real+synthetic"}) {
    const double model_steps = doc["models"][m]["steps"];
    EXPECT_NEAR(doc["models"][m]["lr_step_steps"].get<double>(), 2 * model_steps / 3, 1.0) << m;
    EXPECT_NEAR(doc["models"][m]["warmup_steps"].get<double>(), model_steps / 10, 1.0) << m;
  }
  EXPECT_GT(doc["counts"]["synthetic_views"].get<int>(), 0);
  EXPECT_EQ(doc["counts"]["test_views"], 4);
  const nlohmann::json& e = doc["evaluation"];
  ASSERT_EQ(e["models"].size(), 2u) << e.dump();
  EXPECT_EQ(e["models"][0]["name"], "real-only");
  EXPECT_EQ(e["models"][1]["name"], "real+synthetic");
  EXPECT_EQ(e["models"][1]["encodings"], 16);
  EXPECT_EQ(e["baseline"]["name"], "pnp");
  // Outdoors the recipe's real-only model is compared in its strongest setting: the map-matched keypoints only.
  EXPECT_EQ(doc["recipe"]["real-only"]["keypoints"], "map-matched") << doc["recipe"].dump();
  EXPECT_EQ(e["models"][0]["keypoints"], "map-matched");
  EXPECT_EQ(e["models"][1]["keypoints"], "all");
  EXPECT_TRUE(doc["diagnosis"]["train"]["real"]["median_m"].is_number()) << doc["diagnosis"].dump();
  for (const char* f : {"eval_real-only.csv", "eval_real+synthetic.csv", "eval_pnp.csv", "eval_cdf.svg", "table.md",
                        "eval_synthetic-test_realism.json"})
    EXPECT_TRUE(fs::exists(dir.file("ws/reports/") + f)) << f;
  // scene.json records the synthesis's settings and recipe.
  const synth::Workspace ws = synth::read_workspace(dir.file("ws"));
  const nlohmann::json synthesis = nlohmann::json::parse(ws.scene.synthesis);
  EXPECT_EQ(synthesis["recipe"]["name"], "cpu");
  EXPECT_FALSE(synthesis["settings"].get<std::string>().empty());

  // The recipe as used is written before training, for a killed run to resume from: the one fit.json holds.
  std::ifstream early(dir.file("ws/reports/fit-recipe.json"));
  EXPECT_EQ(nlohmann::json::parse(early), doc["recipe"]);

  // The same recipe on a fresh copy of the workspace: the same models, bit for bit (every parameter, moment and
  // statistic, the step, the settings and the recipe record; a checkpoint's partial log row holds wall-clock
  // seconds, which no rerun repeats).
  const RunResult again = sppnet("fit " + q("ws2") + " --recipe " + q("ws/reports/fit.json") + " --compare");
  ASSERT_EQ(again.status, 0) << again.output;
  for (const char* m : {"real-only.sppc", "real+synthetic.sppc"}) {
    const net::Checkpoint a = net::read_checkpoint(dir.file("ws/models/") + m);
    const net::Checkpoint b = net::read_checkpoint(dir.file("ws2/models/") + m);
    EXPECT_GT(a.step, 0u) << m;
    EXPECT_EQ(a.step, b.step) << m;
    EXPECT_EQ(a.training, b.training) << m;
    EXPECT_EQ(a.recipe, b.recipe) << m;
    EXPECT_TRUE(a.state.params == b.state.params && a.state.adam_m == b.state.adam_m &&
                a.state.adam_v == b.state.adam_v && a.state.running_mean == b.state.running_mean &&
                a.state.running_var == b.state.running_var)
        << m << " differs between the run and its rerun from the recorded recipe";
    EXPECT_EQ(a.partial_log.steps, b.partial_log.steps) << m;
  }
  // The comparison is against the strongest real-only setting found (the recipe's real-only section: standardised
  // descriptors), while the real+synthetic model keeps the train section's encoding.
  EXPECT_EQ(doc["recipe"]["real-only"]["standardise-descriptors"], true);
  EXPECT_TRUE(net::read_checkpoint(dir.file("ws/models/real-only.sppc")).descriptors.enabled());
  EXPECT_EQ(net::read_checkpoint(dir.file("ws/models/real+synthetic.sppc")).descriptors.enabled(),
            doc["recipe"]["train"].value("standardise-descriptors", false));

  // On the same workspace: the views are kept, and each model resumes and finds its budget done.
  const std::string before = bytes_of(dir.file("ws/models/real+synthetic.sppc"));
  const RunResult resumed = sppnet("fit " + q("ws") + " --recipe " + q("ws/reports/fit.json") + " --compare");
  ASSERT_EQ(resumed.status, 0) << resumed.output;
  EXPECT_NE(resumed.output.find("scene.json records it was made with these settings"), std::string::npos)
      << resumed.output;
  EXPECT_NE(resumed.output.find("resuming " + dir.file("ws/models/real+synthetic.sppc") + " (it was trained"), std::string::npos)
      << resumed.output;
  EXPECT_NE(resumed.output.find("nothing to do"), std::string::npos) << resumed.output;
  EXPECT_TRUE(before == bytes_of(dir.file("ws/models/real+synthetic.sppc")));

  // A recipe that changes only the real-only model's budget: that model is trained anew, the other one is kept.
  nlohmann::json changed = doc["recipe"];
  changed["real-only"]["steps"] = 20;
  changed["real-only"].erase("lr-step-steps");
  changed["real-only"].erase("warmup-steps");
  std::ofstream(dir.file("changed.json")) << changed.dump(2);
  const RunResult one = sppnet("fit " + q("ws") + " --recipe " + q("changed.json") + " --compare");
  ASSERT_EQ(one.status, 0) << one.output;
  EXPECT_NE(one.output.find("trained 20 steps (20 in all"), std::string::npos) << one.output;
  EXPECT_EQ(one.output.find("resuming " + dir.file("ws/models/real-only.sppc")), std::string::npos) << one.output;
  EXPECT_NE(one.output.find("resuming " + dir.file("ws/models/real+synthetic.sppc")), std::string::npos) << one.output;
  EXPECT_TRUE(before == bytes_of(dir.file("ws/models/real+synthetic.sppc")));
}

TEST(CliRecipe, ListsShowsAndRefusesBadRecipes) {
  TempDir dir;
  const RunResult list = sppnet("recipe list");
  ASSERT_EQ(list.status, 0) << list.output;
  for (const char* name : {"cpu ", "paper ", "tiny "}) EXPECT_NE(list.output.find(name), std::string::npos) << name;
  const RunResult show = sppnet("recipe show paper");
  ASSERT_EQ(show.status, 0) << show.output;
  const nlohmann::json paper = nlohmann::json::parse(show.output);
  EXPECT_EQ(paper["train"]["batch"], 300);
  EXPECT_EQ(paper["train"]["epochs"], 400);
  EXPECT_EQ(paper["train"]["dropout"], 0.5);
  // What `show` prints is a recipe file.
  dir.write("paper.json", show.output);
  EXPECT_EQ(sppnet("recipe show " + dir.file("paper.json")).status, 0);

  const auto refused = [&](const std::string& text, const std::string& message) {
    dir.write("bad.json", text);
    const RunResult r = sppnet("recipe show " + dir.file("bad.json"));
    EXPECT_EQ(r.status, 2) << r.output;
    EXPECT_NE(r.output.find("error: " + dir.file("bad.json") + ": " + message), std::string::npos) << r.output;
  };
  refused(R"({"name": "x", "train": {"lr": "fast"}})", "\"train\": expected values its options take, found --lr:");
  refused(R"({"name": "x", "train": {"speed": 1}})", "\"train\": \"speed\": expected an option of `sppnet train`");
  refused(R"({"name": "x", "train": {"output": "m.sppc"}})", "\"train\": \"output\": expected an option");
  refused(R"({"name": "x", "synth": {"per-pose": 0}})", "\"synth\": expected values its options take");
  refused(R"({"name": "x", "steps": 5})", "\"steps\": expected one of name, when, synth");
  // Fields by the kind of scene are checked on every workspace, whichever kind it is.
  refused(R"({"name": "x", "synth": {"indoor": 3}})", "\"synth\": \"indoor\": expected an object of the section's");
  refused(R"({"name": "x", "train": {"outdoor": {"speed": 1}}})", "\"train\": \"speed\": expected an option of");
  refused(R"({"train": {}})", "\"name\": expected the recipe's name");
  refused("{", "byte 2: expected a JSON recipe");
  const RunResult unknown = sppnet("recipe show fast");
  EXPECT_EQ(unknown.status, 2) << unknown.output;
  EXPECT_NE(unknown.output.find("expected a built-in recipe (cpu, paper, tiny) or a recipe file"), std::string::npos)
      << unknown.output;
}

TEST(CliRecipe, AFlagOverridesTheRecipeAndTheCheckpointRecordsIt) {
  TempDir dir;
  const KnownPoseScene scene(dir.file("scene"), 6, 2);
  ASSERT_EQ(sppnet("map '" + dir.file("scene") + "' -o '" + dir.file("ws") + "' --max-features 600").status, 0);
  const RunResult r = sppnet("train '" + dir.file("ws") + "' --recipe tiny --steps 3 --batch 4");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("recipe: tiny (the built-in recipe tiny)"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("parameters: 217,737 (grid 16, width 0.0625"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("batch 4"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("trained 3 steps"), std::string::npos) << r.output;
  // The model file records the recipe as used: the flags given replace its fields.
  const std::string model = bytes_of(dir.file("ws/models/model.sppc"));
  const std::size_t at = model.find("{\"eval\"");
  ASSERT_NE(at, std::string::npos);
  ASSERT_GE(at, 4u);
  uint32_t length = 0;  // the record's size precedes it (net/checkpoint.h)
  for (int i = 0; i < 4; ++i) length |= uint32_t(uint8_t(model[at - 4 + i])) << (8 * i);
  const nlohmann::json record = nlohmann::json::parse(model.substr(at, length), nullptr, false);
  ASSERT_FALSE(record.is_discarded());
  EXPECT_EQ(record["train"]["steps"], 3);
  EXPECT_EQ(record["train"]["batch"], 4);
  EXPECT_EQ(record["train"]["lr"], 0.003);
}

}  // namespace
}  // namespace sppnet::test
