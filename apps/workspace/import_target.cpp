#include "apps/workspace/import_target.h"

#include <filesystem>
#include <optional>
#include <stdexcept>

#include <unistd.h>

#include "apps/workspace/run_lock.h"
#include "apps/workspace/stale_files.h"
#include "synth/core/format_error.h"
#include "synth/io/workspace.h"

namespace sppnet::apps {

namespace fs = std::filesystem;

namespace {

bool is_workspace_folder(const fs::path& dir) {
  std::error_code ec;
  return fs::is_regular_file(dir / synth::kSceneFile, ec);
}

// `inner` is `outer` or inside it (both made absolute without requiring them to exist).
bool contains(const fs::path& outer, const fs::path& inner) {
  std::error_code ec;
  const fs::path o = fs::weakly_canonical(outer, ec), i = fs::weakly_canonical(inner, ec);
  auto a = o.begin(), b = i.begin();
  for (; a != o.end() && !a->empty(); ++a, ++b)
    if (b == i.end() || *a != *b) return false;
  return true;
}

// A stale WS.old-PID is the previous workspace when WS itself is missing: a killed import had moved it aside and
// not yet put the new one in place. Moving it back keeps the user's work, models included.
void restore_moved_aside(const fs::path& name, const fs::path& parent, FILE* notes) {
  std::error_code ec;
  if (fs::exists(name, ec)) return;
  for (const fs::directory_entry& e : fs::directory_iterator(parent, ec)) {
    const std::string file = e.path().filename().string();
    const long pid = leftover_pid(file, name.filename().string());
    if (pid < 0 || file.find(".old-") == std::string::npos || process_exists(pid)) continue;
    if (!is_workspace_folder(e.path())) continue;
    std::error_code mv;
    fs::rename(e.path(), name, mv);
    if (!mv) {
      std::fprintf(notes, "note: moved %s back to %s (a killed import had moved it aside)\n", e.path().c_str(),
                   name.c_str());
      return;
    }
  }
}

// The nearest folder that exists at or above `dir`: where creating `dir` needs write permission.
fs::path existing_ancestor(fs::path dir) {
  std::error_code ec;
  while (!dir.empty() && !fs::exists(dir, ec)) dir = dir.parent_path();
  return dir.empty() ? fs::path(".") : dir;
}

}  // namespace

std::vector<std::string> workspace_work_products(const std::string& dir) {
  std::vector<std::string> found;
  std::error_code ec;
  const fs::path d(dir);
  if (fs::exists(d / "models", ec)) found.push_back("models/");
  if (fs::exists(d / "reports", ec)) found.push_back("reports/");
  if (fs::exists(d / synth::kSynthViewsFile, ec)) found.push_back(synth::kSynthViewsFile);
  return found;
}

void prepare_import_target(const std::string& output, bool force, FILE* notes) {
  if (output.empty()) throw std::invalid_argument("no workspace given: -o WS");
  fs::path name = fs::path(output).lexically_normal();
  if (!name.has_filename()) name = name.parent_path();  // "WS/" names WS
  const std::string last = name.filename().string();
  if (last.empty() || last == "." || last == ".." || name == name.root_path()) {
    throw std::invalid_argument("-o " + output +
                                ": name the workspace folder itself (e.g. -o WS); an import replaces that folder "
                                "whole, so it cannot be '.', '..' or the root");
  }
  if (contains(name, fs::current_path())) {
    throw std::invalid_argument("-o " + output + ": holds the current folder, which an import would replace; "
                                "name another folder");
  }
  const fs::path parent = name.has_parent_path() ? name.parent_path() : fs::path(".");

  std::error_code ec;
  if (fs::is_directory(parent, ec)) {
    restore_moved_aside(name, parent, notes);
    for (const std::string& gone : remove_stale_leftovers(parent.string(), last))
      std::fprintf(notes, "note: removed %s, left by a killed import\n", gone.c_str());
  }

  if (fs::exists(name, ec)) {
    if (!fs::is_directory(name, ec)) {
      throw synth::FormatError::whole_file(name.string(), "a new folder, an empty one or a workspace to replace",
                                           "a file");
    }
    if (!is_workspace_folder(name) && !fs::is_empty(name, ec)) {
      throw synth::FormatError::whole_file(name.string(), "a new folder, an empty one or a workspace to replace",
                                           "a folder that is not a workspace");
    }
    // Not even --force replaces a workspace while a run uses it (a model's training, a synthesis): the run would
    // lose its progress.
    for (const fs::directory_entry& e : fs::recursive_directory_iterator(name, ec)) {
      if (e.path().extension() != ".lock") continue;
      if (const std::optional<std::string> pid = RunLock::holder(e.path().string())) {
        throw std::invalid_argument(name.string() + ": a run is using it (PID " + *pid + ", holding " +
                                    e.path().string() + "), which a re-import would delete; wait for that run to "
                                    "end or stop it, then import again");
      }
    }
    const std::vector<std::string> work = workspace_work_products(name.string());
    if (!work.empty() && !force) {
      std::string list;
      for (const std::string& w : work) list += (list.empty() ? "" : ", ") + w;
      throw std::invalid_argument(name.string() + ": the workspace holds " + list +
                                  ", which a re-import would delete; give --force to replace it, or import into "
                                  "another folder");
    }
  }
  // The workspace is written into a sibling folder and renamed: the parent (or what will hold it) must be writable.
  const fs::path where = existing_ancestor(parent);
  if (!fs::is_directory(where, ec)) {
    throw synth::FormatError::whole_file(where.string(), "a folder to create " + name.string() + " in", "a file");
  }
  if (::access(where.c_str(), W_OK | X_OK) != 0) {
    throw synth::FormatError::whole_file(where.string(), "a folder this user may write in (to create " +
                                                             name.string() + ")",
                                         "no write permission");
  }
}

}  // namespace sppnet::apps
