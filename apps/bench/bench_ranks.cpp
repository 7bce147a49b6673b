#include "apps/bench/bench_ranks.h"

#include <cstdio>
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>

#include "apps/mpi_launch.h"
#include "net/distributed/communicator.h"

namespace sppnet::apps {
namespace {

// The JSON document a child `bench train --json` printed last, or {"error": …} with what it printed.
nlohmann::json run_child(const std::string& cmd) {
  FILE* pipe = popen((cmd + " 2>&1").c_str(), "r");
  if (!pipe) return {{"error", "could not start: " + cmd}};
  std::string out;
  char buf[4096];
  while (size_t n = fread(buf, 1, sizeof buf, pipe)) out.append(buf, n);
  const int status = pclose(pipe);
  const size_t brace = out.find('{');
  if (status == 0 && brace != std::string::npos) {
    try {
      return nlohmann::json::parse(out.substr(brace));
    } catch (const std::exception&) {
    }
  }
  return {{"error", "`" + cmd + "` failed: " + out.substr(0, 600)}};
}

}  // namespace

int bench_train_ranks(const BenchTrainOptions& o, int ranks) {
  if (!net::distributed::mpi_built())
    throw std::invalid_argument("bench train --ranks: this binary was built without MPI (sppnet-bench never links "
                                "it; build sppnet with libopenmpi-dev installed)");
  const std::string self = std::filesystem::read_symlink("/proc/self/exe").string();
  char args[512];
  std::snprintf(args, sizeof args, " bench train --json --no-peer --grid %d --batch %d --fill %.17g --width %.17g --steps %d",
                o.grid, o.batch, o.fill, o.width, o.steps);
  const std::string mpirun = SPPNET_MPIRUN;
  const nlohmann::json ranked =
      run_child("LP_NUM_THREADS=1 " + mpirun_command(mpirun, ranks) + " '" + self + "'" + args);
  const nlohmann::json single = run_child("LP_NUM_THREADS=" + std::to_string(ranks) + " '" + self + "'" + args);
  for (const nlohmann::json* j : {&ranked, &single})
    if (j->contains("error")) throw std::runtime_error((*j)["error"].get<std::string>());

  nlohmann::json r;
  r["ranks"] = ranks;
  r["samples_per_s"] = ranked["samples_per_s"];
  r["one_process_samples_per_s"] = single["samples_per_s"];
  r["ratio"] = ranked["samples_per_s"].get<double>() / single["samples_per_s"].get<double>();
  r["allreduce_ms"] = ranked["allreduce_ms"];
  r["gradient_allreduce_ms"] = ranked["gradient_allreduce_ms"];
  r["step_ms"] = ranked["step_ms"];
  r["one_process_step_ms"] = single["step_ms"];
  r["ranked"] = ranked;
  r["one_process"] = single;
  if (o.json) {
    std::cout << r.dump(2) << "\n";
    return 0;
  }
  std::printf("device: %s; SPP-Net grid %d, width %g, %lld parameters, global batch %d, fill %.2f\n",
              single["device"].get<std::string>().c_str(), o.grid, o.width,
              (long long)single["params"].get<int64_t>(), o.batch, o.fill);
  std::printf("mpirun -np %d, one lavapipe thread each: %.1f ms per step, %.2f samples/s (exchanges %.2f ms per step, "
              "%llu cuts)\n",
              ranks, ranked["step_ms"].get<double>(), r["samples_per_s"].get<double>(), r["allreduce_ms"].get<double>(),
              (unsigned long long)ranked["cuts"].get<uint64_t>());
  std::printf("a bare all-reduce of the %lld gradients: %.2f ms\n", (long long)single["params"].get<int64_t>(),
              r["gradient_allreduce_ms"].get<double>());
  std::printf("one process, %d lavapipe threads: %.1f ms per step, %.2f samples/s\nratio: %.2f\n", ranks,
              single["step_ms"].get<double>(), r["one_process_samples_per_s"].get<double>(), r["ratio"].get<double>());
  return 0;
}

}  // namespace sppnet::apps
