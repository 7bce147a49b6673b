#include "apps/evaluation/realism_report.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <stdexcept>
#include <unordered_map>

namespace sppnet::apps {

namespace {

constexpr int kProjected = 0, kOutlier = 1;

// The keypoints of one image hashed into square buckets of the largest radius asked, for what lies within r px.
class NearIndex {
 public:
  NearIndex(const std::vector<const synth::Keypoint*>& points, double radius) : r_(radius) {
    for (const synth::Keypoint* k : points) buckets_[key(cell(k->x), cell(k->y))].push_back(k);
  }
  bool any_within(double x, double y, double r) const {
    bool any = false;
    for_each_within(x, y, r, [&](const synth::Keypoint&) { any = true; });
    return any;
  }
  // The smallest angle between `s`'s orientation and a keypoint's within r px whose scale is within `factor` of
  // `s`'s; NaN when there is none.
  double nearest_orientation(const synth::Keypoint& s, double r, double factor) const {
    double best = NAN;
    for_each_within(s.x, s.y, r, [&](const synth::Keypoint& k) {
      if (!(k.scale > 0 && s.scale > 0) || std::max(k.scale / s.scale, s.scale / k.scale) > factor) return;
      const double a = std::abs(std::remainder(k.orientation - s.orientation, 2 * M_PI));
      if (!(a >= best)) best = a;
    });
    return best;
  }

 private:
  // Calls f(k) for every keypoint k within r px of (x, y), r at most the index's radius.
  template <typename F>
  void for_each_within(double x, double y, double r, F&& f) const {
    const int64_t cx = cell(x), cy = cell(y);
    for (int64_t dx = -1; dx <= 1; ++dx) {
      for (int64_t dy = -1; dy <= 1; ++dy) {
        const auto it = buckets_.find(key(cx + dx, cy + dy));
        if (it == buckets_.end()) continue;
        for (const synth::Keypoint* k : it->second)
          if ((k->x - x) * (k->x - x) + (k->y - y) * (k->y - y) <= r * r) f(*k);
      }
    }
  }
  int64_t cell(double v) const { return int64_t(std::floor(v / r_)); }
  static uint64_t key(int64_t x, int64_t y) { return (uint64_t(x) << 32) ^ uint64_t(uint32_t(y)); }
  double r_;
  std::unordered_map<uint64_t, std::vector<const synth::Keypoint*>> buckets_;
};

double share(std::size_t part, std::size_t whole) { return whole ? double(part) / double(whole) : 0.0; }

double median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

std::vector<double> quantiles(std::vector<double> v) {
  std::vector<double> q;
  if (v.empty()) return q;
  std::sort(v.begin(), v.end());
  for (const double p : kScaleQuantiles) q.push_back(v[std::min(v.size() - 1, std::size_t(p * double(v.size())))]);
  return q;
}

// The cells of a `grid`×`grid` encoder grid over the image that hold at least one of `points`.
std::vector<bool> filled_cells(const std::vector<const synth::Keypoint*>& points, const synth::Intrinsics& k,
                               uint32_t grid) {
  std::vector<bool> filled(std::size_t(grid) * grid, false);
  for (const synth::Keypoint* p : points) {
    if (!(p->x >= 0 && p->x <= k.width && p->y >= 0 && p->y <= k.height)) continue;
    const auto axis = [&](double v, int size) {
      return uint32_t(std::min(std::floor(v * grid / size), double(grid - 1)));
    };
    filled[std::size_t(axis(p->y, k.height)) * grid + axis(p->x, k.width)] = true;
  }
  return filled;
}

ViewRealism measure_view(const synth::View& real, const synth::View& synthetic, const std::array<uint32_t, 4>& kinds,
                         uint32_t grid, std::vector<double>& real_scales, std::vector<double>& synthetic_scales) {
  std::size_t labelled = 0;
  for (const uint32_t n : kinds) labelled += n;
  if (labelled != synthetic.keypoints.size()) {
    throw std::logic_error("realism: the kinds of " + synthetic.name + "'s keypoints do not add up to its keypoints");
  }
  ViewRealism v;
  v.name = real.name;
  v.real = real.keypoints.size();
  v.synthetic = synthetic.keypoints.size();
  std::vector<const synth::Keypoint*> reals, synthetics;  // synthetics: every kind but the random outliers
  for (const synth::Keypoint& k : real.keypoints) {
    reals.push_back(&k);
    real_scales.push_back(k.scale);
  }
  const NearIndex near_real(reals, 4.0);
  std::size_t i = 0, near_all = 0;
  std::array<std::size_t, 4> near{};
  std::size_t projected_2px = 0;
  std::vector<double> turns;  // projected points' angles to a like real keypoint's orientation, degrees
  for (int kind = 0; kind < 4; ++kind) {
    v.kind_count[kind] = kinds[kind];
    for (uint32_t n = 0; n < kinds[kind]; ++n, ++i) {
      const synth::Keypoint& k = synthetic.keypoints[i];
      const bool within4 = near_real.any_within(k.x, k.y, 4.0);
      near[kind] += within4;
      if (kind == kProjected) {
        projected_2px += near_real.any_within(k.x, k.y, 2.0);
        const double a = near_real.nearest_orientation(k, 2.0, 1.5);
        if (std::isfinite(a)) turns.push_back(a * 180 / M_PI);
      }
      if (kind == kOutlier) continue;
      near_all += within4;
      synthetics.push_back(&k);
      synthetic_scales.push_back(k.scale);
    }
  }
  for (int kind = 0; kind < 4; ++kind) v.kind_near_4px[kind] = share(near[kind], kinds[kind]);
  v.projected_near_2px = share(projected_2px, kinds[kProjected]);
  v.orientation_pairs = turns.size();
  v.orientation_deg = median(turns);
  v.projected_near_4px = v.kind_near_4px[kProjected];
  v.synthetic_near_4px = share(near_all, synthetics.size());
  const NearIndex near_synthetic(synthetics, 4.0);
  std::size_t covered = 0;
  for (const synth::Keypoint* k : reals) covered += near_synthetic.any_within(k->x, k->y, 4.0);
  v.real_near_4px = share(covered, reals.size());
  const std::vector<bool> a = filled_cells(reals, real.intrinsics, grid);
  const std::vector<bool> b = filled_cells(synthetics, real.intrinsics, grid);
  std::size_t both = 0, either = 0;
  for (std::size_t c = 0; c < a.size(); ++c) both += a[c] && b[c], either += a[c] || b[c];
  v.cell_jaccard = share(both, either);
  return v;
}

}  // namespace

RealismReport measure_realism(const std::vector<synth::View>& real, const synth::ViewsAtPoses& synthetic,
                              uint32_t grid) {
  RealismReport r;
  r.grid = grid;
  r.rejected = synthetic.rejected.size();
  std::map<std::string, const synth::View*> by_name;
  for (const synth::View& v : real) by_name[v.name] = &v;
  std::vector<double> real_scales, synthetic_scales;
  for (std::size_t i = 0; i < synthetic.views.size(); ++i) {
    const auto it = by_name.find(synthetic.views[i].name);
    if (it == by_name.end() || it->second->keypoints.empty()) continue;  // a test view without its image's keypoints
    r.views.push_back(measure_view(*it->second, synthetic.views[i], synthetic.kind_counts[i], grid, real_scales,
                                   synthetic_scales));
  }
  r.real_scales = quantiles(real_scales);
  r.synthetic_scales = quantiles(synthetic_scales);
  return r;
}

nlohmann::json RealismReport::json() const {
  const auto median_of = [&](auto field) {
    std::vector<double> v;
    for (const ViewRealism& x : views) v.push_back(field(x));
    return median(v);
  };
  nlohmann::json kinds = nlohmann::json::object();
  for (int k = 0; k < 4; ++k) {
    kinds[kRealismKindNames[k]] = {{"per_view", median_of([&](const ViewRealism& x) { return double(x.kind_count[k]); })},
                                   {"near_4px", median_of([&](const ViewRealism& x) { return x.kind_near_4px[k]; })}};
  }
  nlohmann::json per_view = nlohmann::json::array();
  for (const ViewRealism& x : views) {
    per_view.push_back({{"name", x.name},
                        {"real", x.real},
                        {"synthetic", x.synthetic},
                        {"projected_near_2px", x.projected_near_2px},
                        {"projected_near_4px", x.projected_near_4px},
                        {"synthetic_near_4px", x.synthetic_near_4px},
                        {"real_near_4px", x.real_near_4px},
                        {"cell_jaccard", x.cell_jaccard},
                        {"orientation_pairs", x.orientation_pairs},
                        {"orientation_deg", x.orientation_deg}});
  }
  return {{"grid", grid},
          {"views", views.size()},
          {"rejected", rejected},
          {"options", options},
          {"median",
           {{"real_keypoints", median_of([](const ViewRealism& x) { return double(x.real); })},
            {"synthetic_keypoints", median_of([](const ViewRealism& x) { return double(x.synthetic); })},
            // The count a real image is compared with: the paper's random outliers are noise by design.
            {"synthetic_keypoints_without_outliers",
             median_of([](const ViewRealism& x) { return double(x.synthetic - x.kind_count[1]); })},
            {"projected_near_2px", median_of([](const ViewRealism& x) { return x.projected_near_2px; })},
            {"projected_near_4px", median_of([](const ViewRealism& x) { return x.projected_near_4px; })},
            {"synthetic_near_4px", median_of([](const ViewRealism& x) { return x.synthetic_near_4px; })},
            {"real_near_4px", median_of([](const ViewRealism& x) { return x.real_near_4px; })},
            {"cell_jaccard", median_of([](const ViewRealism& x) { return x.cell_jaccard; })},
            {"orientation_deg", median_of([](const ViewRealism& x) { return x.orientation_deg; })},
            {"kinds", kinds}}},
          {"scale_quantiles", {{"at", kScaleQuantiles}, {"real", real_scales}, {"synthetic", synthetic_scales}}},
          {"per_view", per_view}};
}

std::string RealismReport::csv() const {
  std::string out = "view,real,synthetic,projected,outliers,homography,fill,projected_near_2px,projected_near_4px,"
                    "outliers_near_4px,homography_near_4px,fill_near_4px,synthetic_near_4px,real_near_4px,cell_jaccard,"
                    "orientation_pairs,orientation_deg\n";
  char b[512];
  for (const ViewRealism& x : views) {
    std::snprintf(b, sizeof b, ",%zu,%zu,%zu,%zu,%zu,%zu,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%zu,%.3f\n", x.real,
                  x.synthetic, x.kind_count[0], x.kind_count[1], x.kind_count[2], x.kind_count[3],
                  x.projected_near_2px, x.projected_near_4px, x.kind_near_4px[1], x.kind_near_4px[2],
                  x.kind_near_4px[3], x.synthetic_near_4px, x.real_near_4px, x.cell_jaccard, x.orientation_pairs,
                  x.orientation_deg);
    out += x.name + b;
  }
  return out;
}

std::vector<std::string> realism_summary_lines(const nlohmann::json& j) {
  const nlohmann::json& m = j["median"];
  const auto pct = [](double x) { return std::lround(100 * x); };
  const uint32_t grid = j["grid"];
  const std::vector<double> real_scales = j["scale_quantiles"]["real"], synthetic_scales = j["scale_quantiles"]["synthetic"];
  char b[512];
  std::vector<std::string> lines;
  std::snprintf(b, sizeof b, "realism of the synthetic views at the %zu test poses (medians; %s):",
                j["views"].get<std::size_t>(), j["options"].get<std::string>().c_str());
  lines.push_back(b);
  std::snprintf(b, sizeof b,
                "  keypoints per view: %.0f real, %.0f synthetic (%.0f without the random outliers); non-empty cells "
                "of the %ux%u grid: Jaccard %.2f",
                m["real_keypoints"].get<double>(), m["synthetic_keypoints"].get<double>(),
                m.value("synthetic_keypoints_without_outliers", m["synthetic_keypoints"].get<double>()), grid, grid,
                m["cell_jaccard"].get<double>());
  lines.push_back(b);
  std::snprintf(b, sizeof b,
                "  projected map points within 2 px of a real keypoint: %ld %%, within 4 px: %ld %%; their "
                "orientation %.1f deg from a like real keypoint's",
                pct(m["projected_near_2px"]), pct(m["projected_near_4px"]), m.value("orientation_deg", 0.0));
  lines.push_back(b);
  std::snprintf(b, sizeof b,
                "  within 4 px, random outliers left out: %ld %% of the synthetic keypoints near a real one, %ld %% of "
                "the real ones near a synthetic one",
                pct(m["synthetic_near_4px"]), pct(m["real_near_4px"]));
  lines.push_back(b);
  std::string kinds = "  by kind (per view, share within 4 px of a real keypoint):";
  for (const char* k : kRealismKindNames) {
    std::snprintf(b, sizeof b, " %s %.0f, %ld %%;", k, m["kinds"][k]["per_view"].get<double>(),
                  pct(m["kinds"][k]["near_4px"]));
    kinds += b;
  }
  kinds.pop_back();
  lines.push_back(kinds);
  std::string scales = "  scale (px) at quantiles";
  for (std::size_t i = 0; i < std::size(kScaleQuantiles); ++i) {
    std::snprintf(b, sizeof b, " %g: %.2f real, %.2f synthetic%s", kScaleQuantiles[i],
                  i < real_scales.size() ? real_scales[i] : 0.0,
                  i < synthetic_scales.size() ? synthetic_scales[i] : 0.0, i + 1 < std::size(kScaleQuantiles) ? ";" : "");
    scales += b;
  }
  lines.push_back(scales);
  return lines;
}

}  // namespace sppnet::apps
