#pragma once
// Writes a COLMAP model in the TEXT and the BINARY layout, as COLMAP itself does, for import tests; and the
// small model those tests share.
#include <string>

#include "synth/io/colmap_model.h"

namespace sppnet::test {

// A double as text that reads back exactly (%.17g), as the test datasets write numbers.
std::string exact_text(double v);

void write_colmap_text(const synth::io::ColmapModel& m, const std::string& dir);
void write_colmap_binary(const synth::io::ColmapModel& m, const std::string& dir);

// Two cameras (PINHOLE, RADIAL), three images, four points with consistent tracks; ids deliberately not
// contiguous and not sorted. The third image has no points2D at all (an empty line in images.txt).
synth::io::ColmapModel small_colmap_model();

}  // namespace sppnet::test
