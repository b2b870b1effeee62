// SPDX-License-Identifier: GPL-3.0-or-later
// Polycube maps (Sec. 5.1, Figure 3, Table 2): every closed surface of ../shared/data/surface
// (genus 0 first, then the others, the torus among them: the Section 6 inset) and a TetGen
// sphere at several sizes, through mesh2angles (TetGen) | angles-edit polycube | angles-flatten |
// angles2mesh in process. One table row per surface: tets (after the splits), patches, seconds
// per stage, inverted tets, max / mean deviation of the boundary normals from their axes,
// max |flattened - reconstructed| angle, and what the speed costs (rms change of the angles by
// flattening, smallest and largest dihedral angle of the result). Each run is a child process
// stopped after --timeout seconds. The sphere rows end with the log-log slope of total time
// against tets.
// --match S (repeatable) keeps the surfaces whose name contains S; --edit-only stops after
// angles-edit polycube (labels and splits: patches, invalid patches, unresolved faces);
// --deformation-steps 0 starts flattening from the source instead of the deformation;
// --free-deformation-steps N labels a label-free deformation of the source instead (PolycubeOptions).
// --deformed-angles flattens towards the deformed start's angles (PolycubeOptions::deformed_angles).
// --cube-labels labels a cube's six patches on a conformal sphere (PolycubeOptions::cube_labels).
// --absorb-turn-conflicts relabels where a patch boundary turns against its pair (PolycubeOptions::absorb_turn_conflicts).
// --snap-patches holds every patch on its plane after reconstruction (reconstruct::Options::snap_patches).
// --no-cube-fallback keeps the nearest-axis labels where they have defects (PolycubeOptions::cube_fallback off).
// --no-snap-start keeps VPOS as the deformation left it (PolycubeOptions::snap_start off).
// --untangle mends the tets a field that did not flatten leaves inverted (reconstruct::Options::untangle;
// with --snap-patches the snapped result is untangled with its boundary held); the row's note says
// how many were inverted before and how many vertices moved.
// Flattening stops when TetGen, the set-up and flattening have taken the budget (--timeout less
// 15 s); the iterate reached is reconstructed, as `angles-flatten --time-limit --best-effort` does.
// Usage: polycube [--timeout S] [--no-relax] [--verbose] [--smoothing W] [--deformation-steps N] [--free-deformation-steps N]
//                 [--deformed-angles] [--absorb-turn-conflicts] [--cube-labels] [--no-cube-fallback] [--no-snap-start] [--snap-patches] [--untangle]
//                 [--no-dataset] [--no-spheres]
//                 [--match S ...] [--edit-only] [--sphere TETS ...]
#include "child_process.hpp"
#include "test_support.hpp"

#include <dihedra/angles/dihedral.hpp>
#include <dihedra/angles/summary.hpp>
#include <dihedra/angles/tetrahedralize.hpp>
#include <dihedra/apps/polycube.hpp>
#include <dihedra/flatten/flatten.hpp>
#include <dihedra/format/mesh_io.hpp>
#include <dihedra/reconstruct/reconstruct.hpp>

#include <fmt/core.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <map>
#include <numbers>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>
#include <vector>

namespace {
using Clock = std::chrono::steady_clock;
double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

struct Row {
  char name[64] = {};
  int genus = 0, tets = 0, patches = 0, invalid_patches = 0, converged = 0, inverted = 0, iterations = 0;
  double cpu = 0;  ///< user + system CPU seconds of the whole run (less sensitive to the machine's load)
  double t_tetgen = 0, t_edit = 0, t_flatten = 0, t_reconstruct = 0, t_total = 0;
  double dev_max = 0, dev_mean = 0, flat_vs_recon = 0, violation = 0;
  /// What the speed costs: rms change of the angles by flattening (the distance to the input,
  /// SOLVER.md), smallest and largest dihedral angle of the result.
  double rms_change_deg = 0, min_deg = 0, max_deg = 0;
  bool time_limit_reached = false;
  int inverted_before_untangle = -1, untangle_moved = 0;  ///< --untangle
  char error[160] = {};
};

bool g_edit_only = false;  ///< --edit-only
bool g_relax = true;       ///< --no-relax: flatten keeps theta_b for every tet (Options::relax_bounds)
bool g_verbose = false;    ///< --verbose: flatten's progress on stderr, every 10th iteration
double g_smoothing = -1;   ///< --smoothing W: weight of the automatic labels' smoothing (default: PolycubeOptions')
int g_deformation_steps = -1;  ///< --deformation-steps N: the start deformation's Newton steps (0: from the source)
bool g_deformed_angles = false;  ///< --deformed-angles: flatten towards the deformed start's angles
bool g_absorb = false;  ///< --absorb-turn-conflicts: PolycubeOptions::absorb_turn_conflicts
bool g_cube = false;  ///< --cube-labels: PolycubeOptions::cube_labels
bool g_snap = false;  ///< --snap-patches: reconstruct::Options::snap_patches
bool g_untangle = false;  ///< --untangle: reconstruct::Options::untangle
bool g_snap_start = true;  ///< --no-snap-start: PolycubeOptions::snap_start off
bool g_cube_fallback = true;  ///< --no-cube-fallback: PolycubeOptions::cube_fallback off
int g_free_steps = -1;         ///< --free-deformation-steps N: the label-free deformation's steps (0: labels from the source)

/// target_tets > 0: a sphere of about that many tets; else the surface at `path`. Flattening
/// stops (OutOfTime, reported in the row) when TetGen, the set-up and flattening have taken
/// `budget` seconds; the iterate reached is reconstructed.
Row run(const std::string& path, long target_tets, double budget) {
  Row r;
  const auto t0 = Clock::now();
  dihedra::TetMesh mesh;
  if (target_tets > 0) {
    dihedra::angles::TetrahedralizeOptions o;
    o.max_volume = 4.18879 / target_tets * 2.0;  // ball volume / count; quality refinement adds about as many
    const int levels = std::clamp(static_cast<int>(std::lround(std::log(std::pow(target_tets, 2.0 / 3) / 8) / std::log(4.0))), 1, 6);
    mesh = dihedra::angles::tetrahedralize(dihedra::test::icosphere(levels), o);
  } else {
    mesh = dihedra::angles::tetrahedralize(dihedra::format::read_surface(path));
  }
  dihedra::format::AngleField field = dihedra::angles::angle_field_of(mesh);
  r.t_tetgen = since(t0);
  auto t = Clock::now();
  dihedra::apps::PolycubeOptions po;
  if (g_smoothing >= 0) po.smoothing = g_smoothing;
  if (g_deformation_steps >= 0) po.deformation_iterations = g_deformation_steps;
  if (g_free_steps >= 0) po.free_deformation_iterations = g_free_steps;
  po.deformed_angles = g_deformed_angles;
  po.absorb_turn_conflicts = g_absorb;
  po.cube_labels = g_cube;
  po.snap_start = g_snap_start;
  po.cube_fallback = g_cube_fallback;
  const auto prep = dihedra::apps::prepare_polycube(field, {}, po);
  r.t_edit = since(t);
  r.genus = prep.genus;
  r.patches = prep.n_patches;
  r.invalid_patches = prep.n_invalid_patches + prep.n_height_conflicts;  // "(bad)": turning number or heights
  r.tets = static_cast<int>(field.tets.rows());
  if (g_verbose)
    fmt::print(stderr, "  labels: {} tries, {} relabelled, {} edges turning against their convexity; deformation: {} free-axis and {} labelled Newton steps, {} inverted, plane gap {:.2e} of the diagonal\n",
               prep.n_label_tries, prep.n_relabelled, prep.n_turn_conflicts, prep.free_deformation_iterations, prep.deformation_iterations, prep.deformation_inverted, prep.deformation_gap);
  if (g_verbose && !prep.cube_fallback_reason.empty()) fmt::print(stderr, "  cube fallback: {}\n", prep.cube_fallback_reason);
  if (g_verbose && prep.deformation_iterations > 0)
    fmt::print(stderr, "  snap of VPOS onto the patch planes: {}, boundary moved {:.2e} of the diagonal, {} inverted by it, {} vertices mended, edge sums off by {:.2e} -> {:.2e} rad\n",
               prep.start_snapped ? "kept" : "not kept", prep.snap_move, prep.snap_inverted, prep.snap_repair_moved, prep.snap_violation_before, prep.snap_violation_after);
  if (g_edit_only) {
    std::snprintf(r.error, sizeof r.error, "edit only: %d unresolved, %d relabelled, %d vertices added", prep.n_unresolved,
                  prep.n_relabelled, prep.n_vertices_added);
    return r;
  }
  t = Clock::now();
  dihedra::flatten::Options fo;
  fo.immersion = dihedra::reconstruct::positions_for_flattening;
  fo.relax_bounds = g_relax;
  fo.max_seconds = std::max(1.0, budget - r.t_tetgen - r.t_edit);
  fo.on_progress = [](const dihedra::flatten::Progress& p) {
    if (g_verbose && p.iteration % 10 == 0)
      fmt::print(stderr, "  phase {} it {:4} {:7.2f} s E {:.4e} max violation {:.2e}\n", p.phase, p.iteration, p.seconds, p.energy,
                 p.max_violation);
  };
  const dihedra::flatten::Report fl = dihedra::flatten::flatten(field, fo);
  if (g_verbose)
    for (const auto& n : fl.notes) std::fprintf(stderr, "  note: %s\n", n.c_str());
  r.t_flatten = since(t);
  r.time_limit_reached = fl.time_limit_reached;
  r.converged = fl.converged;
  r.iterations = fl.iterations;
  r.violation = std::max(fl.violations.max_equality(), fl.violations.max_inequality());
  t = Clock::now();
  dihedra::reconstruct::Options ro;
  ro.snap_patches = g_snap;
  ro.untangle = g_untangle;
  const auto rec = dihedra::reconstruct::reconstruct(field, ro);
  if (g_untangle) {
    r.inverted_before_untangle = rec.report.n_inverted_before_untangle;
    r.untangle_moved = rec.report.n_untangle_moved + (rec.report.snapped ? rec.report.n_untangle_moved_snapped : 0);
  }
  r.t_reconstruct = since(t);
  if (g_snap && g_verbose)
    fmt::print(stderr, "  snap: {}, largest move {:.2e} of the diagonal, {} inverted before, {} snapped\n",
               rec.report.snapped ? "applied" : "not applied", rec.report.snap_move, rec.report.n_inverted_unsnapped,
               rec.report.n_inverted_snapped);
  r.t_total = since(t0);
  const auto quality = dihedra::angles::tet_quality(rec.V, field.tets);
  r.inverted = quality.n_inverted;
  r.min_deg = quality.min_dihedral * 180 / std::numbers::pi;
  r.max_deg = quality.max_dihedral * 180 / std::numbers::pi;
  r.rms_change_deg = fl.rms_change * 180 / std::numbers::pi;
  const auto d = dihedra::apps::normal_deviation(rec.V, field.tets, field.face_labels);
  r.dev_max = d.max_deg;
  r.dev_mean = d.mean_deg;
  r.flat_vs_recon = rec.report.max_angle_error_deg;
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  r.cpu = usage.ru_utime.tv_sec + usage.ru_stime.tv_sec + 1e-6 * (usage.ru_utime.tv_usec + usage.ru_stime.tv_usec);
  return r;
}

/// One surface (or a sphere of `target` tets) in a child process, stopped after `timeout` s.
bool run_isolated(const std::string& path, long target, int timeout, Row& row) {
  bool timed_out = false;
  const bool ok = dihedra::test::run_in_child(
      [&] {
        Row r;
        try {
          r = run(path, target, timeout - 15.0 - (g_untangle ? 0.1 * timeout : 0.0));  // room for reconstruction (and untangling)
        } catch (const std::exception& e) {
          std::snprintf(r.error, sizeof r.error, "%s", e.what());
        }
        return r;
      },
      row, static_cast<unsigned>(timeout), &timed_out);
  if (timed_out) std::snprintf(row.error, sizeof row.error, "timeout after %d s", timeout);
  return ok;
}

void header() {
  fmt::print("{:<28} {:>5} {:>7} {:>7} {:>7} {:>7} {:>8} {:>7} {:>7} {:>7} {:>5} {:>5} {:>8} {:>10} {:>10} {:>10} {:>9} {:>7} {:>6} {:>6}\n",
             "surface", "genus", "tets", "patches", "tetgen", "edit", "flatten", "recon", "total", "cpu", "iters", "conv",
             "inverted", "dev max", "dev mean", "flat-rec", "violation", "rms chg", "min", "max");
  fmt::print("{:<28} {:>5} {:>7} {:>7} {:>7} {:>7} {:>8} {:>7} {:>7} {:>7} {:>5} {:>5} {:>8} {:>10} {:>10} {:>10} {:>9} {:>7} {:>6} {:>6}\n", "",
             "", "", "(bad)", "s", "s", "s", "s", "s", "s", "", "", "", "deg", "deg", "deg", "", "deg", "deg", "deg");
}

void print(const std::string& name, const Row& r) {
  if (r.error[0]) {
    if (r.tets > 0)  // set up, then stopped
      fmt::print("{:<28} {:>5} {:>7} {:>3}({:>2}) {:>7.2f} {:>7.2f}  {}\n", name, r.genus, r.tets, r.patches, r.invalid_patches,
                 r.t_tetgen, r.t_edit, r.error);
    else
      fmt::print("{:<28} {}\n", name, r.error);
    return;
  }
  fmt::print("{:<28} {:>5} {:>7} {:>3}({:>2}) {:>7.2f} {:>7.2f} {:>8.2f} {:>7.2f} {:>7.2f} {:>7.2f} {:>5} {:>5} {:>8} {:>10.2e} {:>10.2e} {:>10.2e} {:>9.1e} {:>7.3f} {:>6.2f} {:>6.2f}{}{}{}\n",
             name, r.genus, r.tets, r.patches, r.invalid_patches, r.t_tetgen, r.t_edit, r.t_flatten, r.t_reconstruct,
             r.t_total, r.cpu, r.iterations, r.converged ? "yes" : "no", r.inverted, r.dev_max, r.dev_mean, r.flat_vs_recon, r.violation,
             r.rms_change_deg, r.min_deg, r.max_deg, r.genus > 0 ? "  local injectivity not guaranteed" : "",
             r.time_limit_reached ? "  flatten: time limit" : "",
             (r.inverted_before_untangle > 0 || r.untangle_moved > 0) ? fmt::format("  untangled: {} inverted before, {} vertices moved", r.inverted_before_untangle, r.untangle_moved) : "");
  std::fflush(stdout);
}
} // namespace

int main(int argc, char** argv) {
  int timeout = 120;
  bool dataset = true, spheres = true;
  std::vector<long> sizes;
  std::vector<std::string> match;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--timeout") && i + 1 < argc) timeout = static_cast<int>(dihedra::test::bench_option_value(argv, i, true));
    else if (!std::strcmp(argv[i], "--match") && i + 1 < argc) match.emplace_back(argv[++i]);
    else if (!std::strcmp(argv[i], "--edit-only")) g_edit_only = true;
    else if (!std::strcmp(argv[i], "--no-relax")) g_relax = false;
    else if (!std::strcmp(argv[i], "--verbose")) g_verbose = true;
    else if (!std::strcmp(argv[i], "--smoothing") && i + 1 < argc) g_smoothing = dihedra::test::bench_option_value(argv, i);
    else if (!std::strcmp(argv[i], "--deformation-steps") && i + 1 < argc)
      g_deformation_steps = static_cast<int>(dihedra::test::bench_option_value(argv, i, true));
    else if (!std::strcmp(argv[i], "--free-deformation-steps") && i + 1 < argc)
      g_free_steps = static_cast<int>(dihedra::test::bench_option_value(argv, i, true));
    else if (!std::strcmp(argv[i], "--deformed-angles")) g_deformed_angles = true;
    else if (!std::strcmp(argv[i], "--snap-patches")) g_snap = true;
    else if (!std::strcmp(argv[i], "--untangle")) g_untangle = true;
    else if (!std::strcmp(argv[i], "--no-snap-start")) g_snap_start = false;
    else if (!std::strcmp(argv[i], "--no-cube-fallback")) g_cube_fallback = false;
    else if (!std::strcmp(argv[i], "--absorb-turn-conflicts")) g_absorb = true;
    else if (!std::strcmp(argv[i], "--cube-labels")) g_cube = true;
    else if (!std::strcmp(argv[i], "--no-dataset")) dataset = false;
    else if (!std::strcmp(argv[i], "--no-spheres")) spheres = false;
    else if (!std::strcmp(argv[i], "--sphere")) dataset = false;
    else {
      dihedra::test::bench_positional_or_exit(argv[i], "usage: polycube [--timeout S] [--no-relax] [--verbose] [--smoothing W] [--no-dataset] [--no-spheres]\n"
                                                       "                [--match S ...] [--edit-only] [--sphere TETS ...]; see bench/polycube.cpp");
      sizes.push_back(static_cast<long>(dihedra::test::bench_number_or_exit("size", argv[i], true)));
    }
  }
  if (sizes.empty()) sizes = {2500, 5000, 10000, 20000, 37000, 80000};
  header();
  if (dataset) {
    const auto shared = dihedra::test::shared_data();
    if (!shared) {
      fmt::print("(../shared/data not found: DIHEDRA_SHARED_DATA unset; dataset rows skipped)\n");
    } else {
      std::vector<std::string> surfaces;
      for (const auto& e : std::filesystem::directory_iterator(*shared + "/surface")) {
        const auto ext = e.path().extension().string();
        const std::string stem = e.path().stem().string();
        const bool wanted = match.empty() || std::any_of(match.begin(), match.end(), [&](const std::string& m) {
          return stem.find(m) != std::string::npos;
        });
        if (wanted && (ext == ".off" || ext == ".obj" || ext == ".stl")) surfaces.push_back(e.path().string());
      }
      std::sort(surfaces.begin(), surfaces.end());
      for (const auto& s : surfaces) {
        Row r;
        if (!run_isolated(s, 0, timeout, r) && !r.error[0]) std::snprintf(r.error, sizeof r.error, "failed");
        print(std::filesystem::path(s).stem().string(), r);
      }
    }
  }
  if (spheres) {
    std::vector<double> lx, ly, lc;
    for (const long n : sizes) {
      Row r;
      if (!run_isolated("", n, timeout, r) && !r.error[0]) std::snprintf(r.error, sizeof r.error, "failed");
      print(fmt::format("sphere ~{}", n), r);
      if (!r.error[0]) {
        lx.push_back(std::log(static_cast<double>(r.tets)));
        ly.push_back(std::log(r.t_total));
        lc.push_back(std::log(r.cpu));
      }
    }
    const auto slope = [&lx](const std::vector<double>& ly) {
      double mx = 0, my = 0;
      for (std::size_t i = 0; i < lx.size(); ++i) { mx += lx[i] / lx.size(); my += ly[i] / ly.size(); }
      double sxy = 0, sxx = 0;
      for (std::size_t i = 0; i < lx.size(); ++i) { sxy += (lx[i] - mx) * (ly[i] - my); sxx += (lx[i] - mx) * (lx[i] - mx); }
      return sxy / sxx;
    };
    if (lx.size() >= 2)
      fmt::print("sphere: log-log slope against tets: wall-clock total {:.2f}, CPU {:.2f} ({} sizes)\n", slope(ly), slope(lc), lx.size());
  }
  return 0;
}
