#include "apps/recipe_verb.h"

#include <cstdio>
#include <string>

#include <nlohmann/json.hpp>

#include "apps/bad_input.h"
#include "apps/recipe/recipe.h"
#include "synth/core/format_error.h"

namespace sppnet::apps {

void add_recipe_command(CLI::App& app) {
  CLI::App* cmd = app.add_subcommand("recipe", "the built-in recipes of settings, and what one holds");
  cmd->require_subcommand(1);
  CLI::App* list = cmd->add_subcommand("list", "the built-in recipes, each with when to use it");
  list->callback([] {
    for (const std::string& name : builtin_recipe_names()) {
      const Recipe r = load_recipe(name);
      std::printf("%-6s %s\n", r.name.c_str(), r.when.c_str());
    }
  });
  auto* name = new std::string;  // lives as long as the App (the process)
  CLI::App* show = cmd->add_subcommand("show", "one recipe as JSON (a file that --recipe FILE takes)");
  show->add_option("recipe", *name, "a built-in recipe's name or a recipe file")->required();
  show->callback(as_bad_input<synth::FormatError>([name] {
    // In the order a reader wants: what it is, when to use it, then the verbs' sections in the order they run.
    const Recipe r = load_recipe(*name);
    nlohmann::ordered_json doc;
    doc["name"] = r.name;
    doc["when"] = r.when;
    for (const char* section : kRecipeSections) doc[section] = nlohmann::ordered_json::parse(r.section(section).dump());
    std::printf("%s\n", doc.dump(2).c_str());
  }));
}

}  // namespace sppnet::apps
