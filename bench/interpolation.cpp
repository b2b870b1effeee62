// SPDX-License-Identifier: GPL-3.0-or-later
// Shape interpolation (Sec. 5.2, Figure 5, Table 2 "Interpolation / Bar / 9k / 7 s"): frames
// between two poses by angle interpolation (interpolate, flatten, reconstruct placed by simt)
// and by linear interpolation of vertex positions, side by side. Per frame and method:
// inverted tets, max and mean condition number of each tet's map from the first pose (the
// measure of Figure 5), volume, and for the angle method the time of flatten + reconstruct.
// Cases: the ~9k-tet bar twisted by 200 degrees, the bar bent by 270 degrees, and a real model
// (hammer_ipc_10k of ../shared/data) whose handle is turned by 150 degrees (skipped without
// the data).
// Flattening uses theta_b = min(0.1, half the poses' smallest angle) (--theta-b auto), so the
// bound never moves the poses' own angles.
// Usage: interpolation [--frames N] [--case twist|bend|model|all] [--chain]
//   --chain  also run each case with the previous frame's reconstruction as the flattening
//            start (vpos) instead of the nearer pose, and compare the times.
#include "test_support.hpp"

#include <dihedra/angles/summary.hpp>
#include <dihedra/apps/generate.hpp>
#include <dihedra/apps/interpolate.hpp>
#include <dihedra/flatten/flatten.hpp>
#include <dihedra/format/mesh_io.hpp>
#include <dihedra/reconstruct/reconstruct.hpp>

#include <fmt/core.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

namespace {
namespace apps = dihedra::apps;
using dihedra::Positions;
using dihedra::TetMesh;
using Clock = std::chrono::steady_clock;
double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

struct Case {
  std::string name;
  TetMesh a;
  Positions b;
};

struct AngleFrame {
  apps::FrameQuality q;
  double flatten_s = 0, reconstruct_s = 0;
  std::string solver;
  int iterations = 0;
  bool converged = false;
  Positions V;
};

// One angle-interpolated frame; `start` (if non-empty) replaces the carried vpos.
AngleFrame angle_frame(const std::vector<dihedra::format::AngleField>& poses, double t, const TetMesh& a,
                       const Positions* start) {
  AngleFrame f;
  apps::InterpolateOptions o;
  o.auto_theta_bound = true;  // theta_b below every pose angle: the hammer has 0.3-degree slivers
  dihedra::format::AngleField field = apps::interpolate(poses, apps::two_pose_weights(t), {}, o);
  if (start) field.positions = *start;
  auto t0 = Clock::now();
  const dihedra::flatten::Report fr = dihedra::flatten::flatten(field);
  f.flatten_s = since(t0);
  f.solver = fr.solver;
  f.iterations = fr.iterations;
  f.converged = fr.converged;
  t0 = Clock::now();
  const dihedra::reconstruct::Result r = dihedra::reconstruct::reconstruct(field);
  f.reconstruct_s = since(t0);
  f.q = apps::frame_quality(a.V, r.V, a.T);
  f.V = r.V;
  return f;
}

// The side-by-side table of one case; returns the number of angle frames with inverted tets.
int run(const Case& c, int n_frames, bool chain) {
  const std::vector<dihedra::format::AngleField> poses{dihedra::angles::angle_field_of(c.a),
                                                       dihedra::angles::angle_field_of(TetMesh{c.b, c.a.T, {}, {}})};
  const auto qb = dihedra::angles::tet_quality(c.b, c.a.T);
  fmt::print("\n## {}: {} tets, {} vertices; poses: 0 and {} inverted; theta_b {:.4g} rad (angles-edit interpolate --theta-b auto)\n",
             c.name, c.a.T.rows(), c.a.V.rows(), qb.n_inverted, apps::pose_angle_bound(poses));
  fmt::print("| t | angles: inv | cond max | cond mean | volume | flatten s | reconstruct s | solver (iters) | positions: inv | "
             "cond max | cond mean | volume |\n");
  fmt::print("|---:|---:|---:|---:|---:|---:|---:|---|---:|---:|---:|---:|\n");
  int bad = 0;
  double total = 0, worst = 0;
  std::vector<Positions> frames;
  for (int i = 0; i < n_frames; ++i) {
    const double t = n_frames > 1 ? double(i) / (n_frames - 1) : 0;
    const AngleFrame f = angle_frame(poses, t, c.a, nullptr);
    const Positions linear = (1 - t) * c.a.V + t * c.b;
    const apps::FrameQuality l = apps::frame_quality(c.a.V, linear, c.a.T);
    fmt::print("| {:.2f} | {} | {:.3f} | {:.3f} | {:.5g} | {:.2f} | {:.2f} | {} ({}){} | {} | {:.3g} | {:.3f} | {:.5g} |\n", t,
               f.q.n_inverted, f.q.max_condition, f.q.mean_condition, f.q.volume, f.flatten_s, f.reconstruct_s, f.solver,
               f.iterations, f.converged ? "" : " NOT CONVERGED", l.n_inverted, l.max_condition, l.mean_condition, l.volume);
    bad += f.q.n_inverted > 0 || !f.converged;
    total += f.flatten_s + f.reconstruct_s;
    worst = std::max(worst, f.flatten_s + f.reconstruct_s);
    frames.push_back(f.V);
  }
  fmt::print("time per frame (flatten + reconstruct): mean {:.2f} s, max {:.2f} s (paper, Table 2: 7 s for the 9k bar)\n",
             total / n_frames, worst);
  if (chain) {
    // The previous frame's reconstruction as the flattening start (t = 0 keeps pose 0).
    double chained = 0;
    int chain_bad = 0;
    Positions previous = c.a.V;
    for (int i = 0; i < n_frames; ++i) {
      const double t = n_frames > 1 ? double(i) / (n_frames - 1) : 0;
      const AngleFrame f = angle_frame(poses, t, c.a, &previous);
      chained += f.flatten_s + f.reconstruct_s;
      chain_bad += f.q.n_inverted > 0 || !f.converged;
      previous = f.V;
    }
    fmt::print("chained starts (previous frame as vpos): mean {:.2f} s per frame, {} frames inverted or not converged\n",
               chained / n_frames, chain_bad);
  }
  return bad;
}
} // namespace

int main(int argc, char** argv) {
  int n_frames = 11;
  std::string which = "all";
  bool chain = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--frames" && i + 1 < argc) n_frames = std::max(1, static_cast<int>(dihedra::test::bench_option_value(argv, i, true)));
    else if (a == "--case" && i + 1 < argc) which = argv[++i];
    else if (a == "--chain") chain = true;
    else {
      fmt::print(stderr, "usage: interpolation [--frames N] [--case twist|bend|model|all] [--chain]\n");
      return 2;
    }
  }
  fmt::print("# Shape interpolation, angle interpolation (Sec. 5.2) against linear interpolation of positions\n");
  fmt::print("# cond: condition number of each tet's linear map from pose 0 (Figure 5); inv: inverted tets\n");
  std::vector<Case> cases;
  const TetMesh bar = apps::bar_mesh(9000, 7);
  if (which == "all" || which == "twist") cases.push_back({"bar twisted by 200 degrees", bar, apps::twisted(bar.V, 200)});
  if (which == "all" || which == "bend") cases.push_back({"bar bent by 270 degrees", bar, apps::bent(bar.V, 270)});
  if (which == "all" || which == "model") {
    const auto data = dihedra::test::shared_data();
    const std::string path = data ? *data + "/tet/hammer_ipc_10k.msh" : "";
    if (!path.empty() && std::filesystem::exists(path)) {
      TetMesh hammer = dihedra::format::read_tet_mesh(path);
      apps::RotatePart part;  // the handle (along +x) turned about z, blended over x in [1.7, 3.7]
      part.axis = Eigen::Vector3d::UnitZ();
      part.normal = Eigen::Vector3d::UnitX();
      part.at = 0.4;
      part.blend = 0.35;
      part.degrees = 150;
      const Positions turned = apps::rotate_part(hammer.V, part);
      cases.push_back({"hammer_ipc_10k, handle turned by 150 degrees", std::move(hammer), turned});
    } else {
      fmt::print("\n## real model: skipped (../shared/data not found)\n");
    }
  }
  int bad = 0;
  for (const Case& c : cases) bad += run(c, n_frames, chain);
  fmt::print("\nangle-interpolated frames with inverted tets or not converged: {}\n", bad);
  return bad ? 1 : 0;
}
