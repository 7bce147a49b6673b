#include "apps/cli_common.h"

#include <cstdio>
#include <cstdlib>
#include <string>
#include <iostream>

#include "net/distributed/communicator.h"
#include "runtime/context.h"
#include "runtime/error.h"

namespace sppnet::apps {

int verb_status = 0;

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
