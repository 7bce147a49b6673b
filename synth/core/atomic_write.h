#pragma once
// The one way sppnet replaces a file or a folder: write everything under a temporary name beside the target
// (`NAME.tmp-PID`: the same folder, so the rename never crosses file systems, and the pid keeps writers apart),
// then rename it over the target. A kill leaves either the old target or the whole new one, never a part, plus
// a leftover that `apps/workspace/stale_files.h` recognises by these names and removes.
#include <cstddef>
#include <filesystem>
#include <span>
#include <string>
#include <string_view>

namespace sppnet::synth {

// The file a write of `path` replaces: `path` itself, or where its chain of symbolic links ends (a link is
// written through, never replaced by a file).
std::filesystem::path write_target(const std::filesystem::path& path);

// "a folder", "a FIFO", "a character device", … when `path` exists (links followed) and is not a regular file;
// "" for a regular file or nothing at all. Readers refuse such a path too: a FIFO would block them for ever.
std::string non_regular_kind(const std::filesystem::path& path);

// FormatError naming `path` when it exists and is not a regular file (a folder, a FIFO, a device, a socket): such
// a path is never replaced by a file. Verbs call it on every output before any work.
void require_regular_or_new(const std::string& path);

// `target.tmp-PID` and `target.old-PID` for this process.
std::filesystem::path temporary_sibling(const std::filesystem::path& target);
std::filesystem::path aside_sibling(const std::filesystem::path& target);

// Writes `data` to `path` atomically (flushed to disk before the rename), through symbolic links. FormatError naming
// `path` when it is not a regular file (require_regular_or_new), the folder is not writable, the disk is full or
// the target cannot be replaced.
void write_file_atomically(const std::string& path, std::span<const unsigned char> data);
void write_file_atomically(const std::string& path, std::string_view text);

// Moves the finished folder `temp` to `target`; an existing `target` is moved aside (`target.old-PID`) first and
// removed only once the new one is in place. std::filesystem::filesystem_error when a rename fails.
void replace_folder(const std::filesystem::path& temp, const std::filesystem::path& target);

}  // namespace sppnet::synth
