#pragma once
// Splitting an imported map into what training may see and what it may not (paper §4: the map must hold no
// test information). Training views keep their keypoints and their observations; test views leave the map
// entirely; points seen in fewer than two training views go, since they constrain nothing.
#include <cstddef>
#include <vector>

#include "synth/core/scene.h"

namespace sppnet::synth {

struct TrainTestSplit {
  // The training views, in their original order, and the points seen in ≥ 2 of them, holding only their
  // training observations. Track view indices index train.views; keypoint indices are unchanged.
  Map train;
  std::vector<View> test;  // test views as imported (their own keypoints, no observations anywhere)
};

struct SplitCounts {
  std::size_t test_observations_dropped = 0;   // observations in test views
  std::size_t unused_observations_dropped = 0; // observations in views that are neither train nor test
  std::size_t unused_views = 0;                // views in neither list
  std::size_t points_dropped = 0;              // seen in fewer than two training views
  std::size_t points_kept = 0;
};

// A view marked both train and test is std::invalid_argument (importers refuse it earlier, naming the list).
TrainTestSplit split_train_test(const Map& map, SplitCounts* counts = nullptr);

}  // namespace sppnet::synth
