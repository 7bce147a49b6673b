// Which workspace view an image path is (synth/io/view_lookup.h): the view whose name spells the path's last
// components, the longest, an exact extension first; relative paths count from the working folder.
#include <filesystem>

#include <gtest/gtest.h>

#include "synth/io/view_lookup.h"
#include "tests/support/temp_dir.h"

namespace sppnet::synth {
namespace {

namespace fs = std::filesystem;

Workspace workspace(const std::vector<std::string>& train, const std::vector<std::string>& test) {
  Workspace ws;
  for (const std::string& name : train) ws.map.views.push_back(View{.name = name});
  for (const std::string& name : test) ws.test.push_back(View{.name = name});
  return ws;
}

TEST(ViewLookup, TheViewWhoseNameEndsThePath) {
  const ViewLookup lookup(workspace({"seq-01/frame-000000.color.png", "seq-01/frame-000001.color.png"},
                                    {"seq-02/frame-000000.color.png"}));
  EXPECT_EQ(lookup.find("/data/chess/seq-01/frame-000000.color.png"), "seq-01/frame-000000.color.png");
  EXPECT_EQ(lookup.find("/data/chess/seq-02/./frame-000000.color.png"), "seq-02/frame-000000.color.png");
  EXPECT_EQ(lookup.find("/data/chess/seq-03/../seq-01/frame-000001.color.png"), "seq-01/frame-000001.color.png");
  EXPECT_EQ(lookup.find("/data/chess/seq-03/frame-000000.color.png"), std::nullopt) << "another folder";
  EXPECT_EQ(lookup.find("/frame-000000.color.png"), std::nullopt) << "too short for any name";
  EXPECT_EQ(lookup.find("/data/chess/seq-01/frame-000002.color.png"), std::nullopt);
  // Relative paths count from the working folder.
  const test::TempDir dir;
  const fs::path cwd = fs::current_path();
  fs::create_directories(dir.file("seq-02"));
  fs::current_path(dir.file("seq-02"));
  EXPECT_EQ(lookup.find("frame-000000.color.png"), "seq-02/frame-000000.color.png");
  fs::current_path(cwd);
}

TEST(ViewLookup, LongestMatchThenExactExtension) {
  const ViewLookup lookup(workspace({"b.png", "a/b.png", "seq1/frame00001.jpg", "x/y.jpg", "x/y.png"}, {}));
  EXPECT_EQ(lookup.find("/r/a/b.png"), "a/b.png");
  EXPECT_EQ(lookup.find("/r/c/b.png"), "b.png");
  EXPECT_EQ(lookup.find("/r/a/b.jpg"), "a/b.png") << "another extension, the longest match";
  EXPECT_EQ(lookup.find("/data/seq1/frame00001.png"), "seq1/frame00001.jpg") << "Cambridge: .jpg names, .png files";
  EXPECT_EQ(lookup.find("/r/x/y.png"), "x/y.png");
  EXPECT_EQ(lookup.find("/r/x/y.jpg"), "x/y.jpg");
  EXPECT_EQ(lookup.find("/r/x/y.jpeg"), "x/y.jpg") << "neither exact: the first view";
}

}  // namespace
}  // namespace sppnet::synth
