#pragma once
// Leftovers of killed runs. Every atomic write here goes through a sibling named after its target and the writer's
// process id — `NAME.tmp-PID` (a file or a whole workspace being written), `NAME.old-PID` (a workspace being
// replaced) — which a `kill -9` leaves behind for ever. A leftover whose process is gone is stale: nobody will
// finish or remove it.
#include <cstddef>
#include <string>
#include <vector>

namespace sppnet::apps {

// Whether a process with this id exists (it may belong to another user; that still counts as alive).
bool process_exists(long pid);

// The process id in `file_name` when it is TARGET.tmp-PID or TARGET.old-PID with TARGET = `target` (empty: any
// non-empty name); −1 otherwise.
long leftover_pid(const std::string& file_name, const std::string& target = {});

// Removes the stale leftovers of `target` (empty: of any name) in `dir`, files or folders, and returns their
// paths. Leftovers of live processes (this one included) are kept. A missing `dir` is no error.
std::vector<std::string> remove_stale_leftovers(const std::string& dir, const std::string& target = {});

}  // namespace sppnet::apps
