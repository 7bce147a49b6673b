#pragma once
// The workspace folder an import writes (-o WS), checked before any SIFT runs or any source is read in full, so a
// bad target costs nothing: a name that is a folder (not `.`, `..` or one holding the current folder), a parent
// this user may write in, and no work a replacement would silently delete — an existing workspace with trained
// models, reports or synthetic views is replaced only with --force. Leftovers of killed imports beside it
// (WS.tmp-PID, WS.old-PID whose process is gone) are removed first; an old workspace that a killed import had
// moved aside (WS.old-PID while WS is missing) is moved back.
#include <cstdio>
#include <string>
#include <vector>

namespace sppnet::apps {

// What a re-import would delete in the workspace at `dir`: "models/", "reports/", "synth.views" as present.
std::vector<std::string> workspace_work_products(const std::string& dir);

// Throws std::invalid_argument or synth::FormatError (naming the folder and what is wrong) when `output` cannot
// be written as a workspace; cleans up stale leftovers and says what it did on `notes`.
void prepare_import_target(const std::string& output, bool force, FILE* notes = stderr);

}  // namespace sppnet::apps
