#include "apps/workspace/synthetic_views.h"

#include <filesystem>

#include "synth/core/format_error.h"
#include "synth/synthesis/synthetic_store.h"
#include "synth/synthesis/synthetic_view_builder.h"

namespace sppnet::apps {

namespace {

class StoredSyntheticViews final : public net::ViewSource {
 public:
  StoredSyntheticViews(std::vector<synth::SyntheticView> views, const synth::Map& map)
      : views_(std::move(views)), builder_(map) {}
  std::size_t size() const override { return views_.size(); }
  synth::Pose pose(std::size_t i) const override { return views_[i].pose; }
  const synth::View& view(std::size_t i, synth::View& scratch) const override {
    builder_.build(views_[i], scratch);
    return scratch;
  }
  const synth::View& view_geometry(std::size_t i, synth::View& scratch) const override {
    builder_.build_geometry(views_[i], scratch);
    return scratch;
  }
  void complete_descriptors(std::size_t i, synth::View& scratch, std::span<const int32_t> keypoints) const override {
    builder_.build_descriptors(views_[i], scratch, keypoints);
  }

 private:
  std::vector<synth::SyntheticView> views_;
  synth::SyntheticViewBuilder builder_;
};

}  // namespace

std::unique_ptr<net::ViewSource> open_synthetic_views(const std::string& workspace_dir, const synth::Workspace& ws) {
  const std::string path = (std::filesystem::path(workspace_dir) / synth::kSynthViewsFile).string();
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) {
    throw synth::FormatError::whole_file(path, "synthetic views (run `sppnet synth WS` first)", "no file");
  }
  std::vector<synth::SyntheticView> views = synth::read_synthetic_views(path, ws.map);
  // Training "real+synthetic" on no synthetic view would quietly be a real-only model under another name.
  if (views.empty()) {
    throw synth::FormatError::whole_file(path, "at least one synthetic view (run `sppnet synth WS` again)",
                                         "none");
  }
  return std::make_unique<StoredSyntheticViews>(std::move(views), ws.map);
}

}  // namespace sppnet::apps
