#pragma once
// `sppnet recipe list` and `sppnet recipe show NAME|FILE`: the built-in recipes and what one holds, as a file
// that `--recipe FILE` takes (apps/recipe/recipe.h).
#include <CLI/CLI.hpp>

namespace sppnet::apps {

void add_recipe_command(CLI::App& app);

}  // namespace sppnet::apps
