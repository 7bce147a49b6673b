#include "apps/cli_common.h"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <iostream>

#include "net/distributed/communicator.h"
#include "net/distributed/rank_agreement.h"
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

// The reason `value` is not a value of an option of CLI11 type `type` ("FLOAT", "INT", "UINT", "TEXT", …), or "".
std::string value_problem(const std::string& type, const std::string& value) {
  if (value.empty()) return "expected a value, found an empty one";
  errno = 0;
  char* end = nullptr;
  if (type == "FLOAT") {
    const double v = std::strtod(value.c_str(), &end);
    if (end == value.c_str() || *end != '\0') return "expected a number, found '" + value + "'";
    if (!std::isfinite(v) || errno == ERANGE) return "expected a finite number, found '" + value + "'";
  } else if (type == "UINT") {
    if (value.find_first_not_of("0123456789") != std::string::npos)
      return "expected a non-negative whole number, found '" + value + "'";
    std::strtoull(value.c_str(), &end, 10);
    if (errno == ERANGE) return "expected a whole number below 2^64, found '" + value + "'";
  } else if (type == "INT") {
    const std::size_t digits = value[0] == '-' ? 1 : 0;
    if (digits == value.size() || value.find_first_not_of("0123456789", digits) != std::string::npos)
      return "expected a whole number, found '" + value + "'";
    std::strtoll(value.c_str(), &end, 10);
    if (errno == ERANGE) return "expected a whole number within 64 bits, found '" + value + "'";
  }
  return "";
}

int parse_and_run(CLI::App& app, int argc, char** argv) {
  // Every refusal is one line starting "error: ", a bad command line's too (CLI11 alone would print the bare
  // message and a second line pointing to --help, which every verb has anyway).
  app.failure_message([](const CLI::App*, const CLI::Error& e) { return "error: " + std::string(e.what()) + "\n"; });
  try {
    net::distributed::world();  // under mpirun: MPI starts (and sets each rank's device slot) before any verb runs
    app.parse(argc, argv);
    return verb_status;
  } catch (const net::distributed::DisagreementReported&) {
    return 2;  // rank 0 says what differs; the other ranks end with its status in silence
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

void check_every_option_value(CLI::App& app) {
  for (CLI::Option* option : app.get_options()) {
    if (option->get_items_expected_max() == 0) continue;  // a flag
    const std::string full = option->get_type_name();
    const std::string type = full.substr(0, full.find(':'));
    // First of the option's checks (CLI11 runs a transform before them): a range check would let a nan through
    // (no comparison refuses it), and a membership check would word an empty value its own way.
    option->transform(CLI::Validator([type](std::string& value) { return value_problem(type, value); }, "", ""));
  }
  for (CLI::App* sub : app.get_subcommands([](CLI::App*) { return true; })) check_every_option_value(*sub);
}

void add_renamed_option(CLI::App& cmd, const std::string& old_name, const std::string& new_name,
                        const std::string& why) {
  cmd.add_option_function<std::string>(
         old_name,
         [old_name, new_name, why](const std::string&) {
           throw CLI::ValidationError(old_name, "renamed " + new_name + " (" + why + ")");
         },
         "")
      ->group("");
}

int run_cli(CLI::App& app, int argc, char** argv) {
  check_every_option_value(app);
  const int status = parse_and_run(app, argc, argv);
  net::distributed::end_world(status);  // one failed rank of several ends them all
  return status;
}

}  // namespace sppnet::apps
