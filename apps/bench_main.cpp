// sppnet-bench: the lean engine alone (Vulkan loader + libstdc++/libgomp), for machines that have a GPU driver but
// no packages (scripts/device-bench.sh). Same verbs and output as `sppnet devices|selfcheck|bench`.
#include <CLI/CLI.hpp>

#include "apps/bench.h"
#include "apps/cli_common.h"
#include "apps/devices.h"
#include "apps/selfcheck.h"

int main(int argc, char** argv) {
  CLI::App app{"sppnet-bench — sppnet's benchmarks without OpenCV or Embree"};
  app.require_subcommand(1);
  sppnet::apps::add_global_options(app);
  sppnet::apps::add_devices_command(app);
  sppnet::apps::add_selfcheck_command(app);
  sppnet::apps::add_bench_commands(app);
  return sppnet::apps::run_cli(app, argc, argv);
}
