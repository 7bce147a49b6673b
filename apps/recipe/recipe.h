#pragma once
// A recipe: one JSON document of the settings of synthesis, training and evaluation, with a name and a sentence on
// when to use it, so that a result can be rerun from its files. Built in (assets/recipes/*.json, embedded): `cpu`,
// `paper`, `tiny`; any other is a file. Layout:
//
//   {"name": "cpu", "when": "…",
//    "synth":     {"per-pose": 50, "fill-uncovered": 16, …},   options of `sppnet synth`, by their long names
//    "train":     {"width": 0.0625, "steps": 2400, …},          options of `sppnet train` (the real+synthetic model)
//    "real-only": {"steps": 600},                              what the real-only model of `fit --compare` changes
//    "eval":      {"encodings": 16, "baseline": "pnp"}}         options of `sppnet eval`
//
// A section may also hold "indoor" and "outdoor": objects of its own fields that replace the section's on a
// workspace of that kind of scene (scene.json's kind), e.g. "synth": {"per-pose": 50, "indoor": {"per-pose": 25}}.
// A verb resolves the recipe for its workspace's kind before it applies anything (Recipe::for_scene); what a run
// records is that resolved recipe, so a rerun from the record on the same workspace needs no kind.
//
// A field is an option of its verb: a number, a string, or true for a flag. The verb declares its options once
// (bind_*_options), and a recipe is applied through those declarations, so a recipe's value is checked exactly as
// the same value on the command line. Options that name files or runs (the workspace, -o, --resume, --shard, …)
// are not recipe fields. A flag given on the command line overrides the recipe's field.
#include <cstdio>
#include <functional>
#include <set>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "synth/io/workspace.h"

namespace sppnet::apps {

inline constexpr const char* kRecipeSections[] = {"synth", "train", "real-only", "eval"};
inline constexpr const char* kSceneKindFields[] = {"indoor", "outdoor"};  // a section's fields by the kind of scene
// The real-only section's one field that is no training option: the real-only model's input when `fit --compare`
// evaluates it ("all" or "map-matched", as `eval --keypoints`), so that it is compared in its strongest setting.
inline constexpr const char* kRealOnlyInputField = "keypoints";

// The real-only section without kRealOnlyInputField: what `train` options it sets.
nlohmann::json real_only_training_fields(const nlohmann::json& real_only);

struct Recipe {
  std::string name, when;
  nlohmann::json synth = nlohmann::json::object(), train = nlohmann::json::object(),
                 real_only = nlohmann::json::object(), eval = nlohmann::json::object();
  std::string origin;  // "the built-in recipe cpu" or the file's path: where errors point

  nlohmann::json json() const;  // the document, as a file holds it
  // Every section with the fields of its `kind` object in place of its own, and no kind objects left.
  Recipe for_scene(synth::SceneKind kind) const;
  const nlohmann::json& section(const std::string& name) const;
  nlohmann::json& section(const std::string& name);
};

// The built-in recipes' names, in the order `recipe list` shows them.
std::vector<std::string> builtin_recipe_names();

// A built-in recipe by name, or a recipe file (any path with a '/' or ending in .json). A file that is not a
// recipe is synth::FormatError naming it and the field; an unknown name is std::invalid_argument listing the names.
// Each section's fields are checked against its verb's options here, before anything runs.
Recipe load_recipe(const std::string& name_or_file);

// The recipe of `doc` (as read from `origin`), checked.
Recipe parse_recipe(const nlohmann::json& doc, const std::string& origin);

// The recipe a run without --recipe takes on a device: `cpu` on a CPU device (lavapipe), `paper` on any other,
// and the reason in words.
struct RecipeChoice {
  std::string name, why;
};
RecipeChoice default_recipe_for_device(bool cpu_device, const std::string& device_name);

// Declares a verb's recipe-able options on `cmd`, bound to a request (bind_synth_options and its kin).
using OptionBinder = std::function<void(CLI::App& cmd)>;

// Sets every field of `section` that is not in `given` (long option names as "--lr") through the options `bind`
// declares, as if given on a command line: the same checks, the same conversions. A field that is no option, or
// a value an option refuses, is synth::FormatError naming `origin`, the section and the field.
void apply_recipe_section(const nlohmann::json& section, const std::string& origin, const std::string& section_name,
                          const OptionBinder& bind, const std::set<std::string>& given = {});

// `section` as a run used it: each recipe field of `cmd`'s options that the command line gave replaces the
// recipe's (with what it excludes, e.g. --lr-step against --lr-step-steps, left out).
nlohmann::json section_as_used(const nlohmann::json& section, const CLI::App& cmd);

// The long names ("--lr", …) of `cmd`'s options that the command line gave.
std::set<std::string> given_options(const CLI::App& cmd);

// Whether a long option name is a recipe field (not a file or run option such as --resume or -o).
bool is_recipe_field(const std::string& long_name);

// What a verb's callback does with its --recipe: resolves the recipe `name_or_file` for the kind of scene of
// `workspace` (Recipe::for_scene; a section without kind objects needs no workspace), applies it to the options
// `cmd` was not given (through `bind`), prints "recipe: NAME (ORIGIN)" to `out`, and returns the resolved recipe
// with `section` as used (section_as_used), to be recorded; null when `name_or_file` is empty.
nlohmann::json apply_verb_recipe(const std::string& name_or_file, const std::string& section,
                                 const std::string& workspace, const CLI::App& cmd, const OptionBinder& bind,
                                 std::FILE* out);

// What a verb's command line fills: its request and the --recipe it names.
template <typename Request>
struct RequestWithRecipe {
  Request request;
  std::string recipe;
};

// `--recipe NAME|FILE` on a verb, with the built-in names in its help.
CLI::Option* add_recipe_option(CLI::App& cmd, std::string& recipe);

}  // namespace sppnet::apps
