#include "apps/bench/bench_train_shared.h"

#include "apps/bench/bench_gemm.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include <sys/resource.h>

namespace sppnet::apps {
namespace {

// The project's PyTorch reference: --peer PATH, else $SPPNET_TORCH_REFERENCE, else scripts/torch_reference.py of
// the source tree this binary was built from, else of the working directory (a copied repository on a bare GPU
// machine). Empty when none exists.
std::string find_peer(const std::string& given) {
  if (!given.empty()) return given;
  if (const char* env = std::getenv("SPPNET_TORCH_REFERENCE"); env && *env) return env;
  for (const std::string& p : {std::string(SPPNET_SCRIPTS_DIR) + "/torch_reference.py",
                               std::string("scripts/torch_reference.py")})
    if (std::filesystem::exists(p)) return p;
  return {};
}

}  // namespace

nlohmann::json run_peer(BenchTrainOptions o, bool infer_only) {
  if (infer_only) o.batch = 2, o.steps = 1;
  std::string script = find_peer(o.peer);
  if (script.empty())
    return {{"error", "PyTorch reference scripts/torch_reference.py not found (give --peer PATH or set "
                      "SPPNET_TORCH_REFERENCE)"}};
  unsigned threads = std::max(1u, std::thread::hardware_concurrency());
  // Debian's PyTorch sits under the system interpreter; elsewhere (a GPU machine's own PyTorch) name another.
  const char* env_python = std::getenv("SPPNET_PEER_PYTHON");
  const std::string python = env_python && *env_python ? env_python : "/usr/bin/python3";
  std::string cmd = "'" + python + "' '" + script + "' --grid " + std::to_string(o.grid) + " --batch " +
                    std::to_string(o.batch) + " --threads " + std::to_string(threads) + " --steps " +
                    std::to_string(o.steps) + " --scale " + std::to_string(std::sqrt(o.width)) + " --device " +
                    o.peer_device + " 2>&1";
  FILE* pipe = popen(cmd.c_str(), "r");
  if (!pipe) return {{"error", "could not start " + python}};
  std::string out;
  char buf[4096];
  while (size_t n = fread(buf, 1, sizeof buf, pipe)) out.append(buf, n);
  int status = pclose(pipe);
  auto brace = out.rfind('{');
  // The end of what it printed: argparse's and Python's reasons come last.
  const std::string said = out.size() > 300 ? "…" + out.substr(out.size() - 300) : out;
  if (status != 0 || brace == std::string::npos)
    return {{"error", "peer failed (is python3-torch installed? `apt-get install python3-torch`; another "
                      "interpreter: SPPNET_PEER_PYTHON): " + said}};
  try {
    return nlohmann::json::parse(out.substr(brace));
  } catch (const std::exception&) {
    return {{"error", "peer printed no JSON: " + out.substr(0, 300)}};
  }
}

void add_eigen_reference(nlohmann::json& r, const BenchTrainOptions& o, double step_seconds) {
  const StepGemmReference e = eigen_step_gemms(o.grid, o.batch, o.width, std::max(1, std::min(o.steps, 3)));
  r["gemm_flops_per_step"] = e.flops;
  r["gflops"] = e.flops / step_seconds * 1e-9;
  r["eigen_gflops"] = e.flops / e.eigen_seconds * 1e-9;
  r["eigen_floor_ms"] = e.eigen_seconds * 1e3;
  r["step_over_eigen_floor"] = step_seconds / e.eigen_seconds;
}

void print_eigen_reference(const nlohmann::json& r) {
  std::printf("GEMMs of a dense step: %.3g GFLOP; %.2f GFLOP/s here against Eigen's %.2f on this CPU (same run): the "
              "step takes %.2f× its floor at Eigen's rate (%.1f ms)\n",
              r["gemm_flops_per_step"].get<double>() * 1e-9, r["gflops"].get<double>(), r["eigen_gflops"].get<double>(),
              r["step_over_eigen_floor"].get<double>(), r["eigen_floor_ms"].get<double>());
}

void add_training_peer(nlohmann::json& r, const BenchTrainOptions& o, double samples_per_s) {
  nlohmann::json peer = run_peer(o, false);
  r["peer"] = peer;
  if (peer.contains("samples_per_s")) {
    r["peer_samples_per_s"] = peer["samples_per_s"];
    r["ratio"] = samples_per_s / peer["samples_per_s"].get<double>();
  }
}

void print_training_peer(const nlohmann::json& r, const char* what) {
  if (r["peer"].contains("error")) {
    std::printf("peer: %s\n", r["peer"]["error"].get<std::string>().c_str());
    return;
  }
  std::printf("peer (%s%s): %.1f ms per step, %.2f samples/s  →  ratio %.2f\n", peer_label(r["peer"]).c_str(),
              what, r["peer"]["step_ms"].get<double>(), r["peer"]["samples_per_s"].get<double>(),
              r["ratio"].get<double>());
}

std::string peer_label(const nlohmann::json& peer) {
  if (peer.value("peer", std::string()) == "pytorch-cuda")
    return "PyTorch CUDA, " + peer.value("device", std::string("?"));
  return "PyTorch CPU, " + std::to_string(peer.value("threads", 0)) + " threads";
}

nlohmann::json layer_times(const rt::RecordingChain& rec) {
  std::map<std::string, double> ms;
  for (const rt::Timing& t : rec.timings()) ms[t.label.substr(0, t.label.find(' '))] += t.ms;
  nlohmann::json j = nlohmann::json::object();
  for (auto& [k, v] : ms) j[k] = v;
  return j;
}

void add_layer_times(nlohmann::json& a, const nlohmann::json& b) {
  if (!a.is_object()) a = nlohmann::json::object();
  for (auto& [k, v] : b.items()) a[k] = a.value(k, 0.0) + v.get<double>();
}

void print_layer_times(const nlohmann::json& j, const char* what) {
  std::vector<std::pair<double, std::string>> rows;
  double total = 0;
  for (auto& [k, v] : j.items()) rows.push_back({v.get<double>(), k}), total += v.get<double>();
  std::sort(rows.rbegin(), rows.rend());
  std::printf("\nGPU time per layer/kernel (timestamps, %s): total %.1f ms\n", what, total);
  for (auto& [ms, name] : rows) std::printf("  %-20s %9.2f ms  %5.1f %%\n", name.c_str(), ms, 100 * ms / total);
}

double process_cpu_seconds() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return double(u.ru_utime.tv_sec + u.ru_stime.tv_sec) + 1e-6 * double(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

}  // namespace sppnet::apps
