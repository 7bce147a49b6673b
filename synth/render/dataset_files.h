#pragma once
// The pose files of a rendered place, which the importers read back (synth/io/colmap_model.h, cambridge.h):
// a COLMAP text model (one PINHOLE camera, every image with its exact world→camera q and t, no points2D, an empty
// points3D.txt) and Cambridge-style pose lists (camera centre and world→camera quaternion per image).
// Numbers are written as the shortest text that reads back as the same double.
#include <string>
#include <vector>

#include "synth/core/scene.h"

namespace sppnet::synth::render {

struct NamedPose {
  std::string name;  // as the file names the image
  Pose pose;
};

// cameras.txt, images.txt and points3D.txt in `dir` (which must exist). Image ids run from 1 in list order.
void write_colmap_text_model(const std::string& dir, const Intrinsics& camera, const std::vector<NamedPose>& images);

// dataset_train.txt / dataset_test.txt: three header lines, then "NAME X Y Z W P Q R" per image.
void write_cambridge_list(const std::string& path, const std::vector<NamedPose>& images);

// The shortest decimal text that reads back as exactly `v`.
std::string exact_number(double v);

}  // namespace sppnet::synth::render
