#include "apps/info.h"

#include <cstdio>
#include <string>

#include "apps/bad_input.h"
#include "synth/core/format_error.h"
#include "synth/io/workspace.h"

namespace sppnet::apps {

void add_info_command(CLI::App& app) {
  auto* dir = new std::string;
  CLI::App* cmd = app.add_subcommand("info", "what a workspace holds, one count per line");
  cmd->add_option("workspace", *dir, "the workspace folder")->required();
  cmd->callback(as_bad_input<synth::FormatError>([dir] {
    for (const std::string& line : synth::describe_workspace(synth::read_workspace(*dir))) {
      std::printf("%s\n", line.c_str());
    }
  }));
}

}  // namespace sppnet::apps
