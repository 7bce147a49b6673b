#pragma once
// Which view of a workspace an image file is, from its path alone: a query image (`sppnet localize`) that is one
// of the workspace's own images takes that view's name, so that it is predicted with the same grid-encoder seed
// (net::prediction_seed derives it from the name) and gives the pose `sppnet eval` gives for that view.
//
// A view matches when its name — a path relative to the dataset root — spells the last components of the image's
// absolute path (lexically normalised, symlinks kept as written), its last component exactly or with another
// extension (import finds an image under another extension too: Cambridge lists .png frames as .jpg). The longest
// match wins, an exact extension before another; among equals the first view, training views before test views.
#include <optional>
#include <string>
#include <unordered_map>
#include <vector>

#include "synth/io/workspace.h"

namespace sppnet::synth {

class ViewLookup {
 public:
  explicit ViewLookup(const Workspace& ws);

  // The name of the view `image_path` is, or nothing when it is none of them.
  std::optional<std::string> find(const std::string& image_path) const;

 private:
  struct Entry {
    std::vector<std::string> folders;  // the name's components before its file name
    std::string file;                  // its file name
    std::string name;
  };
  std::unordered_map<std::string, std::vector<Entry>> by_stem_;  // file name without extension → views, in order
};

}  // namespace sppnet::synth
