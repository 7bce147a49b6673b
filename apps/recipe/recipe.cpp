#include "apps/recipe/recipe.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "apps/cli_common.h"
#include "apps/eval.h"
#include "recipe/recipe_assets.h"  // generated: assets/recipes/*.json
#include "apps/synth.h"
#include "apps/train.h"
#include "synth/core/format_error.h"

namespace sppnet::apps {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

// Options that name files, runs or machines: a rerun elsewhere gives them anew, so no recipe holds them.
const std::set<std::string> kNotRecipeFields = {"--help",  "--recipe", "--output", "--resume", "--override",
                                                "--shard", "--merge",  "--json",   "--csv",    "--model",
                                                "--threads"};

[[noreturn]] void bad_field(const std::string& origin, const std::string& where, const std::string& expected,
                            const std::string& found) {
  throw synth::FormatError(origin, where, expected, found);
}

// A field's value as the command line spells it ("" for a flag that is on).
std::string option_text(const json& v, const std::string& origin, const std::string& where) {
  if (v.is_boolean()) return v.get<bool>() ? "" : "false";
  if (v.is_number_integer() || v.is_number_unsigned()) return v.dump();
  if (v.is_number_float()) {
    std::ostringstream s;
    s.precision(9);  // every float32 field round-trips
    s << v.get<double>();
    return s.str();
  }
  if (v.is_string()) return v.get<std::string>();
  bad_field(origin, where, "a number, a string or true", v.dump());
}

// A value the command line gave, as a recipe holds it: a number where the text is one, else the text.
json field_value(const CLI::Option& o) {
  if (o.get_items_expected_max() == 0) return true;  // a flag
  const std::string text = o.results().empty() ? std::string() : o.results().back();
  try {
    std::size_t used = 0;
    if (text.find_first_not_of("0123456789") == std::string::npos && !text.empty()) {
      return json(std::stoull(text, &used));
    }
    const double d = std::stod(text, &used);
    if (used == text.size() && std::isfinite(d)) return d;
  } catch (const std::exception&) {
  }
  return text;
}

bool is_kind_field(const std::string& key) {
  return std::any_of(std::begin(kSceneKindFields), std::end(kSceneKindFields), [&](const char* k) { return key == k; });
}

// A section's own fields with those of its `kind` object (if any) in their place, and no kind objects.
json resolved_section(const json& section, const std::string& kind) {
  json out = json::object();
  for (const auto& [key, value] : section.items())
    if (!is_kind_field(key)) out[key] = value;
  if (section.contains(kind))
    for (const auto& [key, value] : section[kind].items()) out[key] = value;
  return out;
}

bool has_kind_fields(const Recipe& r) {
  for (const char* name : kRecipeSections)
    for (const char* kind : kSceneKindFields)
      if (r.section(name).contains(kind)) return true;
  return false;
}

void check_resolved_sections(const Recipe& r) {
  SynthRequest s;
  apply_recipe_section(r.synth, r.origin, "synth", [&](CLI::App& c) { bind_synth_options(c, s); });
  TrainRequest t;
  apply_recipe_section(r.train, r.origin, "train", [&](CLI::App& c) { bind_train_options(c, t); });
  apply_recipe_section(real_only_training_fields(r.real_only), r.origin, "real-only",
                       [&](CLI::App& c) { bind_train_options(c, t); });
  if (r.real_only.contains(kRealOnlyInputField)) {
    const json& input = r.real_only[kRealOnlyInputField];
    if (!input.is_string() || (input != "all" && input != kKeypointsMapMatched))
      bad_field(r.origin, "\"real-only\": \"" + std::string(kRealOnlyInputField) + "\"",
                "\"all\" or \"" + std::string(kKeypointsMapMatched) + "\"", input.dump());
  }
  EvalRequest e;
  apply_recipe_section(r.eval, r.origin, "eval", [&](CLI::App& c) { bind_eval_options(c, e); });
}

// Each section as a workspace of either kind resolves it, so that a bad field in an "indoor" object is found on an
// outdoor workspace too. A kind object must be an object of the section's own fields.
void check_sections(const Recipe& r) {
  for (const char* name : kRecipeSections)
    for (const char* kind : kSceneKindFields)
      if (r.section(name).contains(kind) && !r.section(name)[kind].is_object())
        bad_field(r.origin, "\"" + std::string(name) + "\": \"" + kind + "\"",
                  "an object of the section's fields for " + std::string(kind) + " scenes",
                  r.section(name)[kind].type_name());
  check_resolved_sections(r.for_scene(synth::SceneKind::indoor));
  check_resolved_sections(r.for_scene(synth::SceneKind::outdoor));
}

}  // namespace

json real_only_training_fields(const json& real_only) {
  json t = real_only;
  t.erase(kRealOnlyInputField);
  return t;
}

json Recipe::json() const {
  return {{"name", name}, {"when", when}, {"synth", synth}, {"train", train}, {"real-only", real_only}, {"eval", eval}};
}

Recipe Recipe::for_scene(synth::SceneKind kind) const {
  Recipe r = *this;
  for (const char* name : kRecipeSections) r.section(name) = resolved_section(section(name), synth::scene_kind_name(kind));
  return r;
}

const json& Recipe::section(const std::string& s) const {
  return s == "synth" ? synth : s == "train" ? train : s == "real-only" ? real_only : eval;
}
json& Recipe::section(const std::string& s) {
  return s == "synth" ? synth : s == "train" ? train : s == "real-only" ? real_only : eval;
}

std::vector<std::string> builtin_recipe_names() {
  std::vector<std::string> names;
  for (const auto& [name, text] : kRecipes) names.push_back(name);
  return names;
}

Recipe parse_recipe(const json& doc, const std::string& origin) {
  if (!doc.is_object()) bad_field(origin, "the document", "a JSON object (a recipe)", doc.type_name());
  Recipe r;
  r.origin = origin;
  for (const auto& [key, value] : doc.items()) {
    const bool section = std::find(std::begin(kRecipeSections), std::end(kRecipeSections), key) != std::end(kRecipeSections);
    if (key == "name" || key == "when") {
      if (!value.is_string() || value.get<std::string>().empty())
        bad_field(origin, "\"" + key + "\"", "a non-empty string", value.dump());
      (key == "name" ? r.name : r.when) = value.get<std::string>();
    } else if (section) {
      if (!value.is_object()) bad_field(origin, "\"" + key + "\"", "an object of option values", value.type_name());
      r.section(key) = value;
    } else {
      bad_field(origin, "\"" + key + "\"", "one of name, when, synth, train, real-only, eval", "an unknown field");
    }
  }
  if (r.name.empty()) bad_field(origin, "\"name\"", "the recipe's name", "none");
  check_sections(r);
  return r;
}

Recipe load_recipe(const std::string& name_or_file) {
  for (const auto& [name, text] : kRecipes) {
    if (name_or_file == name) return parse_recipe(json::parse(text), std::string("the built-in recipe ") + name);
  }
  const bool file = name_or_file.find('/') != std::string::npos || name_or_file.ends_with(".json") ||
                    fs::exists(name_or_file);
  if (!file) {
    std::string names;
    for (const std::string& n : builtin_recipe_names()) names += (names.empty() ? "" : ", ") + n;
    throw std::invalid_argument("--recipe: expected a built-in recipe (" + names + ") or a recipe file, found '" +
                                name_or_file + "'");
  }
  std::error_code ec;
  if (!fs::is_regular_file(name_or_file, ec))
    throw std::invalid_argument(name_or_file + ": expected a recipe file, found " +
                                (fs::exists(name_or_file, ec) ? "no regular file" : "no file"));
  std::ifstream in(name_or_file, std::ios::binary);
  std::stringstream text;
  text << in.rdbuf();
  json doc;
  try {
    doc = json::parse(text.str());
  } catch (const json::parse_error& e) {
    throw synth::FormatError(name_or_file, "byte " + std::to_string(e.byte), "a JSON recipe", e.what());
  }
  // A fit report (reports/fit.json) holds its recipe: rerunning from it takes that one.
  if (doc.is_object() && doc.contains("recipe") && doc["recipe"].is_object()) doc = doc["recipe"];
  return parse_recipe(doc, name_or_file);
}

RecipeChoice default_recipe_for_device(bool cpu_device, const std::string& device_name) {
  if (cpu_device) return {"cpu", device_name + " is a CPU device: the paper's settings would take hours there"};
  return {"paper", device_name + " is a GPU: the paper's settings fit it"};
}

bool is_recipe_field(const std::string& long_name) { return !kNotRecipeFields.count(long_name); }

void apply_recipe_section(const json& section, const std::string& origin, const std::string& section_name,
                          const OptionBinder& bind, const std::set<std::string>& given) {
  CLI::App app{"recipe"};
  bind(app);
  check_every_option_value(app);
  std::vector<std::string> args;
  for (const auto& [key, value] : section.items()) {
    const std::string where = "\"" + section_name + "\": \"" + key + "\"";
    const std::string name = "--" + key;
    CLI::Option* o = app.get_option_no_throw(name);
    const std::string verb = section_name == "real-only" ? "train" : section_name;
    if (!o || !is_recipe_field(name))
      bad_field(origin, where, "an option of `sppnet " + verb + "` that a recipe may hold", "none of that name");
    if (given.count(name)) continue;
    bool excluded = false;  // a given option that excludes this one wins (--lr-step over --lr-step-steps)
    for (const CLI::Option* x : o->get_excludes()) excluded = excluded || given.count(x->get_name());
    if (excluded) continue;
    const std::string text = option_text(value, origin, where);
    if (o->get_items_expected_max() == 0) {
      if (text == "false") continue;  // a flag left off
      if (!text.empty()) bad_field(origin, where, "true (a flag)", value.dump());
      args.push_back(name);
    } else {
      args.push_back(name + "=" + text);
    }
  }
  std::reverse(args.begin(), args.end());  // CLI11 parses a vector from its back
  try {
    app.parse(args);
  } catch (const CLI::ParseError& e) {
    bad_field(origin, "\"" + section_name + "\"", "values its options take", e.what());
  }
}

std::set<std::string> given_options(const CLI::App& cmd) {
  std::set<std::string> given;
  for (const CLI::Option* o : cmd.get_options())
    if (o->count() > 0) given.insert(o->get_name());
  return given;
}

json section_as_used(const json& section, const CLI::App& cmd) {
  json used = section;
  for (const CLI::Option* o : cmd.get_options()) {
    const std::string name = o->get_name();
    if (o->count() == 0 || !name.starts_with("--") || !is_recipe_field(name)) continue;
    used[name.substr(2)] = field_value(*o);
    for (const CLI::Option* x : o->get_excludes()) used.erase(x->get_name().substr(2));
  }
  return used;
}

nlohmann::json apply_verb_recipe(const std::string& name_or_file, const std::string& section,
                                 const std::string& workspace, const CLI::App& cmd, const OptionBinder& bind,
                                 std::FILE* out) {
  if (name_or_file.empty()) return nullptr;
  Recipe recipe = load_recipe(name_or_file);
  if (has_kind_fields(recipe)) recipe = recipe.for_scene(synth::read_scene_info(workspace).kind);
  apply_recipe_section(recipe.section(section), recipe.origin, section, bind, given_options(cmd));
  recipe.section(section) = section_as_used(recipe.section(section), cmd);
  if (out) std::fprintf(out, "recipe: %s (%s)\n", recipe.name.c_str(), recipe.origin.c_str());
  return recipe.json();
}

CLI::Option* add_recipe_option(CLI::App& cmd, std::string& recipe) {
  std::string names;
  for (const std::string& n : builtin_recipe_names()) names += (names.empty() ? "" : ", ") + n;
  return cmd.add_option("--recipe", recipe,
                        "settings from a recipe: a built-in one (" + names + "; `sppnet recipe show NAME`) or a "
                        "recipe file; options given here override its fields");
}

}  // namespace sppnet::apps
