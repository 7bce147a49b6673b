#pragma once
// The built-in demo places: assets/<name>.json, embedded into the binary at build time, so an installed `sppnet`
// needs no source tree.
#include <string>
#include <string_view>
#include <vector>

#include "synth/render/scene_description.h"

namespace sppnet::synth::render {

std::vector<std::string> preset_names();  // "courtyard", "room"

// The preset's JSON text; std::invalid_argument naming the known presets for any other name.
std::string_view preset_text(const std::string& name);

// The preset's description, parsed (its messages name "assets/<name>.json").
SceneDescription load_preset(const std::string& name);

}  // namespace sppnet::synth::render
