#include "apps/bench/bench_synth.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <random>

#include <nlohmann/json.hpp>

#include "synth/core/clock.h"
#include "synth/core/parallel_for.h"
#include "synth/synthesis/pose_augmentation.h"
#include "synth/synthesis/synthesizer.h"

namespace sppnet::apps {

namespace {

struct BenchSynthArgs {
  uint32_t points = 200000, cameras = 1000, observations = 5, candidates = 2000;
  uint32_t threads = 0;
  bool json = false;
};

using synth::Clock;
using synth::seconds_since;

// A camera at c (z up world) looking horizontally at heading `yaw` (radians from +x), image y pointing down.
synth::Pose street_camera(const Eigen::Vector3d& c, double yaw) {
  const Eigen::Vector3d z(std::cos(yaw), std::sin(yaw), 0), y(0, 0, -1), x = y.cross(z);
  Eigen::Matrix3d Rcw;
  Rcw << x, y, z;
  synth::Pose p;
  p.c = c;
  p.q = Eigen::Quaterniond(Rcw.transpose()).normalized();
  return p;
}

// An 800 m street, façades 8 m high at y = ±10, with 2 m blocks standing in it every 25 m (they hide parts of the
// façades from some poses). Cameras walk it at 1.6 m looking at either side; every point gets the `observations`
// nearest cameras that see it (in front, in the image, within 40 m, the ray not through a block).
synth::Map street_map(const BenchSynthArgs& a) {
  synth::Map map;
  std::mt19937_64 rng(17);
  std::uniform_real_distribution<double> u(0, 1);
  const synth::Intrinsics K{.width = 640, .height = 480, .fx = 525, .fy = 525, .cx = 320, .cy = 240};
  const double length = 800;
  for (uint32_t i = 0; i < a.cameras; ++i) {
    synth::View v;
    v.name = "street/" + std::to_string(i);
    v.intrinsics = K;
    v.train = true;
    const double x = length * (i + 0.5) / a.cameras, side = (i % 2) ? 1 : -1;
    v.pose = street_camera({x, 6 * (u(rng) - 0.5), 1.6}, side * M_PI / 2 + (u(rng) - 0.5) * 1.0);
    map.views.push_back(v);
  }
  auto block_hit = [&](const Eigen::Vector3d& from, const Eigen::Vector3d& to) {
    // Blocks: [k·25 − 1, k·25 + 1] × [−1, 1] × [0, 2]; a segment meets one if it enters its box (slab test).
    for (int k = 1; k * 25 < length; ++k) {
      const Eigen::Vector3d lo(k * 25 - 1, -1, 0), hi(k * 25 + 1, 1, 2), d = to - from;
      double t0 = 0, t1 = 1;
      bool miss = false;
      for (int ax = 0; ax < 3 && !miss; ++ax) {
        if (std::abs(d[ax]) < 1e-12) {
          miss = from[ax] < lo[ax] || from[ax] > hi[ax];
          continue;
        }
        double ta = (lo[ax] - from[ax]) / d[ax], tb = (hi[ax] - from[ax]) / d[ax];
        if (ta > tb) std::swap(ta, tb);
        t0 = std::max(t0, ta);
        t1 = std::min(t1, tb);
        miss = t0 > t1;
      }
      if (!miss) return true;
    }
    return false;
  };
  // A fifth more points than asked: those seen by fewer than two cameras are dropped, the first a.points kept.
  const uint32_t generated = a.points + a.points / 5;
  map.points.resize(generated);
  const uint32_t block_points = generated / 10;  // a tenth on the blocks' faces, the rest on the façades
  for (uint32_t i = 0; i < generated; ++i) {
    Eigen::Vector3d X;
    if (i < block_points) {
      const int k = 1 + int(u(rng) * (length / 25 - 1));
      const int face = int(u(rng) * 4);
      const double s = 2 * u(rng) - 1, h = 2 * u(rng);
      const double bx = k * 25;
      X = face == 0 ? Eigen::Vector3d(bx - 1, s, h) : face == 1 ? Eigen::Vector3d(bx + 1, s, h)
          : face == 2 ? Eigen::Vector3d(bx + s, -1, h) : Eigen::Vector3d(bx + s, 1, h);
    } else {
      X = {length * u(rng), (u(rng) < 0.5 ? -10 : 10) + 0.05 * (u(rng) - 0.5), 8 * u(rng)};
    }
    map.points[i].xyz = X;
  }
  // Observations, in parallel per point (each point's own generator keeps the map independent of threads).
  std::vector<std::vector<std::pair<uint32_t, synth::Keypoint>>> obs(generated);
  synth::parallel_for(generated, a.threads, [&](std::size_t i) {
    const Eigen::Vector3d& X = map.points[i].xyz;
    std::mt19937_64 r(1000003 * i + 7);
    std::array<uint8_t, 128> base;
    for (auto& b : base) b = uint8_t(r() % 160);
    std::vector<std::pair<double, uint32_t>> seen;
    const int lo = std::max(0, int((X.x() - 40) / length * a.cameras)),
              hi = std::min(int(a.cameras), int((X.x() + 40) / length * a.cameras) + 1);
    for (int c = lo; c < hi; ++c) {
      const synth::View& v = map.views[size_t(c)];
      const double d = (v.pose.c - X).norm();
      if (d > 40) continue;
      const auto px = synth::project(v.intrinsics, v.pose, X);
      if (!px || px->x() < 0 || px->y() < 0 || px->x() >= K.width || px->y() >= K.height) continue;
      if (block_hit(v.pose.c, X + 0.02 * (v.pose.c - X).normalized())) continue;
      seen.push_back({d, uint32_t(c)});
    }
    std::sort(seen.begin(), seen.end());
    if (seen.size() > a.observations) seen.resize(a.observations);
    for (const auto& [d, c] : seen) {
      const synth::View& v = map.views[c];
      const auto px = synth::project(v.intrinsics, v.pose, X);
      synth::Keypoint k;
      k.x = px->x();
      k.y = px->y();
      k.scale = std::clamp(0.06 * K.fx / v.pose.to_camera(X).z(), 1.6, 40.0);
      k.orientation = double(r() % 628) / 100;
      for (int j = 0; j < 128; ++j) k.descriptor[j] = uint8_t(base[j] + r() % 12);
      obs[i].push_back({c, k});
    }
  });
  // Keypoints appended in point order: the same map whatever the thread count.
  synth::Map out;
  out.views = std::move(map.views);
  for (uint32_t i = 0; i < generated && out.points.size() < a.points; ++i) {
    if (obs[i].size() < 2) continue;
    synth::MapPoint p;
    p.xyz = map.points[i].xyz;
    for (const auto& [c, k] : obs[i]) {
      p.track.push_back({c, uint32_t(out.views[c].keypoints.size())});
      out.views[c].keypoints.push_back(k);
    }
    out.points.push_back(std::move(p));
  }
  return out;
}

struct Run {
  double setup_s = 0, seconds = 0;
  uint64_t kept = 0, keypoints = 0;
};

Run run_synthesis(const synth::Map& map, const std::vector<synth::Candidate>& cands, bool occlusion, unsigned threads) {
  synth::SynthesisOptions o;
  o.occlusion.enabled = occlusion;
  o.threads = threads;
  Run r;
  auto t0 = Clock::now();
  const synth::Synthesizer s(map, o);
  r.setup_s = seconds_since(t0);
  std::atomic<uint64_t> kept{0}, keypoints{0};
  t0 = Clock::now();
  synth::parallel_for(cands.size(), threads, [&](std::size_t i) {
    const synth::CandidateResult c = s.make(cands[i]);
    if (c.outcome == synth::CandidateOutcome::kept) {
      ++kept;
      keypoints += c.view.keypoints.size();
    }
  });
  r.seconds = seconds_since(t0);
  r.kept = kept;
  r.keypoints = keypoints;
  return r;
}

int bench_synth(const BenchSynthArgs& a) {
  auto t0 = Clock::now();
  const synth::Map map = street_map(a);
  const double map_s = seconds_since(t0);
  uint64_t observations = 0;
  for (const auto& p : map.points) observations += p.track.size();
  if (!a.json) {
    std::printf("map: %zu points, %zu cameras, %.2f observations per point (built in %.1f s)\n", map.points.size(),
                map.views.size(), double(observations) / double(map.points.size()), map_s);
    std::fflush(stdout);
  }
  synth::AugmentationOptions aug;
  aug.per_pose = std::max<uint32_t>(1, (a.candidates + a.cameras - 1) / a.cameras);
  std::vector<synth::Candidate> cands = synth::augment_poses(map.views, aug, 1.0, 3);
  if (cands.size() > a.candidates) cands.resize(a.candidates);
  const Run on = run_synthesis(map, cands, true, a.threads);
  const Run off = run_synthesis(map, cands, false, a.threads);
  const double paper = 61000.0 / 7200.0;
  auto per_s = [](const Run& r) { return r.seconds > 0 ? double(r.kept) / r.seconds : 0.0; };
  if (a.json) {
    nlohmann::json j = {{"points", map.points.size()},
                        {"cameras", map.views.size()},
                        {"observations_per_point", double(observations) / double(map.points.size())},
                        {"candidates", cands.size()},
                        {"views_per_s", per_s(on)},
                        {"views_per_s_no_occlusion", per_s(off)},
                        {"kept", on.kept},
                        {"kept_no_occlusion", off.kept},
                        {"keypoints_per_view", on.kept ? double(on.keypoints) / double(on.kept) : 0.0},
                        {"setup_s", on.setup_s},
                        {"setup_s_no_occlusion", off.setup_s},
                        {"paper_views_per_s", paper},
                        {"ratio_to_paper", per_s(on) / paper}};
    std::printf("%s\n", j.dump(2).c_str());
  } else {
    std::printf("occlusion on:  %llu of %zu candidates kept, %.0f keypoints per view, %.0f views/s (setup %.1f s)\n",
                (unsigned long long)on.kept, cands.size(), on.kept ? double(on.keypoints) / on.kept : 0.0, per_s(on),
                on.setup_s);
    std::printf("occlusion off: %llu of %zu candidates kept, %.0f keypoints per view, %.0f views/s (setup %.1f s)\n",
                (unsigned long long)off.kept, cands.size(), off.kept ? double(off.keypoints) / off.kept : 0.0,
                per_s(off), off.setup_s);
    std::printf("paper: ~%.1f views/s (61 000 views in ~2 h); ratio %.0fx\n", paper, per_s(on) / paper);
  }
  return 0;
}

}  // namespace

void add_bench_synth_command(CLI::App& app) {
  CLI::App* bench = app.get_subcommand("bench");
  auto* a = new BenchSynthArgs;  // lives as long as the App (the process)
  auto* cmd = bench->add_subcommand("synth", "synthetic views per second on a Cambridge-sized map, occlusion on and off");
  cmd->add_option("--points", a->points, "map points")->check(CLI::Range(100, 10000000));
  cmd->add_option("--cameras", a->cameras, "training cameras")->check(CLI::Range(4, 100000));
  cmd->add_option("--candidates", a->candidates, "candidate poses synthesised")->check(CLI::Range(1, 10000000));
  cmd->add_option("--threads", a->threads, "threads (default: every core)");
  cmd->add_flag("--json", a->json, "one JSON document");
  cmd->callback([a] { bench_synth(*a); });
}

}  // namespace sppnet::apps
