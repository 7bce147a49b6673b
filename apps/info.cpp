#include "apps/info.h"

#include <cstdio>
#include <filesystem>
#include <string>

#include "apps/bad_input.h"
#include "synth/core/format_error.h"
#include "synth/io/workspace.h"
#include "synth/synthesis/synthetic_store.h"

namespace sppnet::apps {

void add_info_command(CLI::App& app) {
  auto* dir = new std::string;
  CLI::App* cmd = app.add_subcommand("info", "what a workspace holds, one count per line");
  cmd->add_option("workspace", *dir, "the workspace folder")->required();
  cmd->callback(as_bad_input<synth::FormatError>([dir] {
    const synth::Workspace ws = synth::read_workspace(*dir);
    for (const std::string& line : synth::describe_workspace(ws)) std::printf("%s\n", line.c_str());
    // Counted in synth.views itself (read and checked whole), not in scene.json's record of the last synthesis,
    // which a missing, damaged or replaced store would contradict.
    const std::string store = (std::filesystem::path(*dir) / synth::kSynthViewsFile).string();
    if (!std::filesystem::exists(store)) {
      std::printf("synthetic views: 0 (no %s)\n", synth::kSynthViewsFile);
    } else {
      std::printf("synthetic views: %zu\n", synth::read_synthetic_views(store, ws.map).size());
    }
  }));
}

}  // namespace sppnet::apps
