#pragma once
// Cambridge Landmarks pose lists (dataset_train.txt, dataset_test.txt):
//
//   Visual Landmark Dataset V1
//   ImageFile, Camera Position [X Y Z W P Q R]
//   <blank>
//   seq1/frame00001.png X Y Z W P Q R        (X Y Z camera centre, W P Q R world→camera quaternion)
//
// The lists name .png frames while reconstruction.nvm names .jpg, so lists and maps match ignoring extensions.
#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

#include "synth/core/scene.h"

namespace sppnet::synth::io {

struct PoseEntry {
  std::string name;
  Pose pose;
  std::size_t line = 0;  // where it came from, for messages
};

std::vector<PoseEntry> read_cambridge_list(const std::string& path);

// "seq1/frame00001.jpg" → "seq1/frame00001": the key that list entries and map views are matched on.
std::string name_without_extension(std::string_view name);

struct SplitReport {
  std::size_t train = 0, test = 0;                       // views marked
  std::vector<std::string> missing_train, missing_test;  // list entries with no view in the map
  // Largest disagreement between a list pose and the map's pose of the same view: a convention check.
  double max_position_gap = 0, max_rotation_gap_deg = 0;
};

// Mark the map's views train/test by the lists; poses stay those of the map. A view named in both lists is
// a FormatError naming the test list.
SplitReport apply_cambridge_split(Map& map, const std::vector<PoseEntry>& train, const std::vector<PoseEntry>& test,
                                  const std::string& test_list_path = "dataset_test.txt");

}  // namespace sppnet::synth::io
