#pragma once
// VisualSFM NVM_V3 reconstructions (e.g. Cambridge Landmarks' reconstruction.nvm).
//
//   NVM_V3 [FixedK fx cx fy cy r]
//   <cameras>            then per camera: name focal qw qx qy qz cx cy cz r 0   (q world→camera, c centre)
//   <points>             then per point:  x y z r g b n (image feature mx my)×n  (m relative to the centre)
//   … more models …, a camera count of 0 ends the list (anything after it, e.g. PLY notes, is ignored).
//
// NVM stores no image sizes, so the caller supplies them. Measurements become keypoints (one per distinct
// feature index of a view, descriptor zero until SIFT runs) at pixel = measurement + principal point.
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "synth/scene.h"

namespace sppnet::synth::io {

// (width, height) of the image named as in the NVM file, or nothing when unknown (a FormatError follows).
using ImageSizeFn = std::function<std::optional<std::pair<int, int>>(const std::string& name)>;

ImageSizeFn same_size_for_all(int width, int height);
ImageSizeFn sizes_by_name(std::map<std::string, std::pair<int, int>> sizes);

// Every model in the file, in file order.
std::vector<Map> read_nvm_models(const std::string& path, const ImageSizeFn& image_size);
// The first model (VisualSFM writes the largest first); FormatError if the file holds none.
Map read_nvm(const std::string& path, const ImageSizeFn& image_size);

}  // namespace sppnet::synth::io
