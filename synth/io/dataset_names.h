#pragma once
// Image names in a dataset's files (NVM, COLMAP text and binary, Cambridge and image lists) are relative to its
// images folder. A name that leaves it — an absolute path, or one with a ".." component — would make an import
// open files elsewhere on the machine, so every reader refuses one at its line or record, unless the user allows
// it for a dataset that really needs it (`import … --allow-outside-names`).
#include <string>
#include <string_view>

namespace sppnet::synth::io {

// Process-wide: the import verbs set it from their flag before reading anything; off by default.
void allow_names_outside_dataset(bool allow);

// Why `name` leaves its dataset's folder ("an absolute path", "a '..' component"), or "" when it stays inside or
// names outside are allowed.
std::string outside_dataset_reason(std::string_view name);

// The `expected` text of the refusal, the same in every reader.
inline constexpr const char* kNameInsideDataset =
    "an image name inside the dataset's folder (or --allow-outside-names)";

}  // namespace sppnet::synth::io
