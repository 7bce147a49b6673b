// sppnet: camera localization by absolute pose regression from sparse features (SPP-Net), trained on Vulkan.
#include <CLI/CLI.hpp>

#include "apps/bench.h"
#include "apps/bench/bench_synth.h"
#include "apps/bench_train_workspace.h"
#include "apps/cli_common.h"
#include "apps/demo.h"
#include "apps/devices.h"
#include "apps/eval.h"
#include "apps/fit.h"
#include "apps/import.h"
#include "apps/info.h"
#include "apps/localize.h"
#include "apps/map_build.h"
#include "apps/recipe_verb.h"
#include "apps/scene_render.h"
#include "apps/selfcheck.h"
#include "apps/synth.h"
#include "apps/train.h"
#include "apps/viz.h"

int main(int argc, char** argv) {
  CLI::App app{"sppnet — SPP-Net pose regression on Vulkan (see README.md)"};
  app.require_subcommand(1);
  sppnet::apps::add_global_options(app);
  sppnet::apps::add_devices_command(app);
  sppnet::apps::add_selfcheck_command(app);
  sppnet::apps::add_bench_commands(app, sppnet::apps::bench_train_workspace);
  sppnet::apps::add_bench_synth_command(app);
  sppnet::apps::add_import_commands(app);
  sppnet::apps::add_info_command(app);
  sppnet::apps::add_scene_command(app);
  sppnet::apps::add_map_command(app);
  sppnet::apps::add_synth_command(app);
  sppnet::apps::add_train_command(app);
  sppnet::apps::add_eval_command(app);
  sppnet::apps::add_localize_command(app);
  sppnet::apps::add_viz_command(app);
  sppnet::apps::add_recipe_command(app);
  sppnet::apps::add_fit_command(app);
  sppnet::apps::add_demo_command(app);
  return sppnet::apps::run_cli(app, argc, argv);
}
