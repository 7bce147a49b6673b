#include "apps/cli_common.h"

#include <cstdio>
#include <cstdlib>
#include <string>
#include <iostream>

#include "apps/bench_gemm.h"
#include "apps/bench_ranks.h"
#include "apps/bench_train.h"
#include "net/distributed/communicator.h"
#include "runtime/context.h"
#include "runtime/error.h"

namespace sppnet::apps {

int verb_status = 0;

void add_devices_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("devices", "list the Vulkan devices found (lavapipe shows as a CPU device)");
  cmd->callback([] {
    auto devices = rt::Context::list_devices();
    if (devices.empty()) throw rt::VulkanUnavailable("no Vulkan device found: `apt-get install mesa-vulkan-drivers`");
    rt::Context chosen;  // applies --device / SPPNET_DEVICE and the default choice
    for (const rt::DeviceInfo& d : devices) {
      std::printf("%s[%u] %s — %s, Vulkan %s\n", d.index == chosen.info().index ? "*" : " ", d.index, d.name.c_str(),
                  d.type.c_str(), d.api_version.c_str());
      std::printf("      driver: %s\n", d.driver.c_str());
      std::printf("      device-local memory %.1f GiB, subgroup %u, max storage buffer %llu MiB, shared memory %u KiB,"
                  " push constants %u B, workgroup ≤ %u invocations, timestamps %s\n",
                  double(d.device_local_bytes) / (1ull << 30), d.subgroup_size,
                  (unsigned long long)(d.max_storage_buffer_range >> 20), d.max_shared_memory / 1024,
                  d.max_push_constants, d.max_workgroup_invocations, d.timestamps ? "yes" : "no");
    }
    std::printf("* = used by default (choose with --device N or SPPNET_DEVICE=N)\n");
  });
}

void add_bench_commands(CLI::App& app) {
  auto* bench = app.add_subcommand("bench", "benchmarks; each measures its reference in the same run");
  bench->require_subcommand(1);
  auto* o = new BenchGemmOptions;  // lives as long as the App (the process)
  auto* gemm = bench->add_subcommand("gemm", "every GEMM of an SPP-Net training step: Vulkan kernel vs Eigen");
  gemm->add_flag("--json", o->json, "print one JSON document");
  gemm->add_option("--grid", o->grid, "grid size (16 indoor, 32 outdoor)")->check(CLI::IsMember({16, 32}));
  gemm->add_option("--batch", o->batch, "views per batch")->check(CLI::Range(1, 4096));
  gemm->add_option("--width", o->width, "the paper's \"width\" of the network whose products are timed (0.25, 1, 4)")
      ->check(CLI::Range(0.01, 16.0));
  gemm->add_option("--reps", o->reps, "timed runs per side")->check(CLI::Range(1, 1000));
  gemm->add_option("--tile", o->tile, "register tile LXxLY/TMxTN (default: the device's)");
  gemm->add_option("--only", o->only, "only layers whose name contains this text");
  gemm->callback([o] { verb_status = bench_gemm(*o); });

  auto* t = new BenchTrainOptions;
  auto* ranks = new int(0);
  for (const char* verb : {"train", "infer"}) {
    bool train = std::string(verb) == "train";
    auto* cmd = bench->add_subcommand(verb, train ? "SPP-Net training throughput vs the PyTorch peer"
                                                  : "single-view inference latency vs the PyTorch peer");
    cmd->add_flag("--json", t->json, "print one JSON document");
    cmd->add_option("--grid", t->grid, "grid size")->check(CLI::IsMember({16, 32}));
    if (train) cmd->add_option("--batch", t->batch, "views per batch")->check(CLI::Range(1, 4096));
    cmd->add_option("--fill", t->fill, "fraction of filled grid cells")->check(CLI::Range(0.0, 1.0));
    cmd->add_option("--width", t->width, "the paper's \"width\": a multiplier of the parameter count (0.25, 1, 4)")
        ->check(CLI::Range(0.01, 16.0));
    cmd->add_option("--steps", t->steps, "timed steps")->check(CLI::Range(1, 1000));
    cmd->add_option("--peer", t->peer, "path of the PyTorch reference (default scripts/torch_reference.py)");
    cmd->add_flag("--no-peer", t->no_peer, "skip the PyTorch peer");
    if (train)
      cmd->add_option("--ranks", *ranks,
                      "N: mpirun -np N data-parallel ranks (one lavapipe thread each) against one process of N threads")
          ->check(CLI::Range(2, 64));
    cmd->callback([t, train, ranks] {
      verb_status = !train ? bench_infer(*t) : *ranks ? bench_train_ranks(*t, *ranks) : bench_train(*t);
    });
  }
}

void add_global_options(CLI::App& app) {
  // Both become environment variables so every Context made by any verb honours them.
  app.add_option_function<uint32_t>(
         "--device", [](uint32_t n) { setenv("SPPNET_DEVICE", std::to_string(n).c_str(), 1); },
         "Vulkan device index (see `sppnet devices`; default: $SPPNET_DEVICE, else the first GPU, else lavapipe)")
      ->trigger_on_parse();
  app.add_flag_callback("--profile", [] { setenv("SPPNET_PROFILE", "1", 1); }, "per-dispatch GPU timestamps")
      ->trigger_on_parse();
}

namespace {

int parse_and_run(CLI::App& app, int argc, char** argv) {
  // Every refusal starts "error: ", a bad command line's too (CLI11 alone prints the bare message).
  app.failure_message([](const CLI::App* a, const CLI::Error& e) { return "error: " + CLI::FailureMessage::simple(a, e); });
  try {
    net::distributed::world();  // under mpirun: MPI starts (and sets each rank's device slot) before any verb runs
    app.parse(argc, argv);
    return verb_status;
  } catch (const CLI::ParseError& e) {
    int code = app.exit(e);
    return code == 0 ? 0 : 2;
  } catch (const rt::VulkanUnavailable& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 2;
  } catch (const rt::DeviceMemoryExhausted& e) {  // the model or batch asked for is too big for the device: not a bug
    std::fprintf(stderr, "error: %s\n", e.what());
    return 2;
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "internal error: %s\n", e.what());
    return 1;
  }
}

}  // namespace

int run_cli(CLI::App& app, int argc, char** argv) {
  const int status = parse_and_run(app, argc, argv);
  net::distributed::end_world(status);  // one failed rank of several ends them all
  return status;
}

}  // namespace sppnet::apps
