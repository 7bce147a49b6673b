#pragma once
// VisualSFM NVM_V3 reconstructions (e.g. Cambridge Landmarks' reconstruction.nvm).
//
//   NVM_V3 [FixedK fx cx fy cy r]
//   <cameras>            then per camera: name focal qw qx qy qz cx cy cz r 0   (q world→camera, c centre)
//   <points>             then per point:  x y z r g b n (image feature mx my)×n  (m relative to the centre)
//   … more models …, a camera count of 0 ends the list (anything after it, e.g. PLY notes, is ignored).
//
// NVM stores no image sizes, so the caller supplies them. Measurements become keypoints (one per distinct
// feature index of a view, descriptor zero until SIFT runs). Two conventions, and nothing in the file says which:
// VisualSFM writes measurements relative to the principal point (the image centre, or FixedK's), COLMAP's NVM
// export absolute pixels from the top-left corner. `NvmOrigin::detect` decides: centred when any measurement is
// negative, else the reading under which the cameras' own points reproject better (NvmReading says which and why).
// The radial value r is dimensionless, on normalised coordinates: k1 = −r, k2 = 3r² (synth/core/conventions.h).
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "synth/core/scene.h"

namespace sppnet::synth::io {

// (width, height) of the image named as in the NVM file, or nothing when unknown (a FormatError follows).
using ImageSizeFn = std::function<std::optional<std::pair<int, int>>(const std::string& name)>;

ImageSizeFn same_size_for_all(int width, int height);
ImageSizeFn sizes_by_name(std::map<std::string, std::pair<int, int>> sizes);

enum class NvmOrigin { detect, centre, corner };
// "detect", "centre" (also "center") or "corner"; std::invalid_argument otherwise.
NvmOrigin parse_nvm_origin(const std::string& name);
const char* nvm_origin_name(NvmOrigin origin);

// How a file's measurements were read: the origin chosen, why, and the median distance in pixels between each
// measurement and its point projected by its camera under that reading (lens distortion included).
struct NvmReading {
  NvmOrigin origin = NvmOrigin::centre;
  std::string reason;                  // e.g. "negative measurements", "given", "reprojection: 0.3 px vs 212 px"
  double median_reprojection_px = 0;   // NaN when no point lies in front of a camera that sees it
  std::size_t measurements = 0;
};

// Every model in the file, in file order, read with one origin for the whole file.
std::vector<Map> read_nvm_models(const std::string& path, const ImageSizeFn& image_size,
                                 NvmOrigin origin = NvmOrigin::detect, NvmReading* reading = nullptr);
// The first model (VisualSFM writes the largest first); FormatError if the file holds none.
Map read_nvm(const std::string& path, const ImageSizeFn& image_size, NvmOrigin origin = NvmOrigin::detect,
             NvmReading* reading = nullptr);

}  // namespace sppnet::synth::io
