#pragma once
// The progress bar of every long stage (SIFT, matching, synthesis): redrawn in place on a terminal, and on
// anything else (a log) one line once the stage is done, so logs stay readable.
#include <cstdint>
#include <cstdio>

#include "synth/core/parallel_for.h"  // ProgressFn

namespace sppnet::apps {

// "\rWHAT [#####     ] DONE/TOTAL UNITS" on `out`, flushed; a line break once done == total when `end_line`.
void draw_progress_bar(std::FILE* out, const char* what, uint64_t done, uint64_t total, const char* units,
                       bool end_line);

// A callback for a stage of `what` counting `units`, on stderr: the bar on a terminal, else one line at the end.
synth::ProgressFn progress_bar(const char* what, const char* units = "images");

}  // namespace sppnet::apps
