#pragma once
// `sppnet bench synth [--json]`: synthetic-view throughput on a map the size of a Cambridge scene (a street of
// façades with free-standing blocks for the occlusion test: 200 000 points, 1 000 training cameras, ~5
// observations per point), with and without occlusion, in one run. The paper's pipeline took about two hours for
// ~61 000 views (≈ 8.5 views/s); the JSON reports that reference too.
#include <CLI/CLI.hpp>

namespace sppnet::apps {

// Adds `synth` under the existing `bench` verb (only the `sppnet` binary: it needs Embree and OpenCV).
void add_bench_synth_command(CLI::App& app);

}  // namespace sppnet::apps
