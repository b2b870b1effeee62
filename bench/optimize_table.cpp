// SPDX-License-Identifier: GPL-3.0-or-later
// Table 1 of the paper, on this project's inputs: mesh optimization with a fixed boundary
// (Sec. 5.4) of tangled meshes, and TetGen's own optimizer side by side on the same inputs.
// Inputs: every valid mesh of ../shared/data/tet with its interior vertices moved at random
// (apps::tangled, seed 1) until >= 10% of the tets are inverted, plus ../shared/data/tangled.
// Per input: inverted tets before / after, min / max dihedral angle before / after (and after,
// over the tets with a vertex off the boundary: the ones optimization moves, and over the inner
// tets, with no boundary vertex), the tets whose bounds flattening relaxed (the boundary left them
// no room), the largest boundary displacement, the time. TetGen: `tetgen -rYO9/3` (reconstruct the given
// mesh, keep the boundary, flips + smoothing, no vertex insertion); its output is checked
// against the input's orientation (TetGen reorders the vertices of a tet it finds inverted,
// which leaves the tangle in place with an inconsistent orientation).
// Usage: optimize_table [--max-tets N] [--cube N] [--no-tetgen] [--theta-b RAD (0.2)] [--max-angle DEG (0: 180 - theta_b)] [--verbose] [--no-relax] [MESH ...]
// (--verbose: flatten's notes and worst rows, and each inverted output tet)
#include "test_support.hpp"

#include <dihedra/angles/dihedral.hpp>
#include <dihedra/angles/summary.hpp>
#include <dihedra/apps/generate.hpp>
#include <dihedra/apps/optimize.hpp>
#include <dihedra/core/errors.hpp>
#include <dihedra/flatten/flatten.hpp>
#include <dihedra/format/mesh_io.hpp>
#include <dihedra/reconstruct/reconstruct.hpp>

#include <Eigen/Geometry>
#include <fmt/core.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <map>
#include <numbers>
#include <set>

using namespace dihedra;

namespace {

struct Quality {
  long inverted = 0;
  double min_deg = 0, max_deg = 0;
};

Quality quality_of(const Positions& V, const TetIndices& T) {
  Quality q;
  q.inverted = angles::tet_quality(V, T).n_inverted;
  const DihedralAngles a = angles::dihedral_angles(V, T);
  q.min_deg = a.minCoeff() * 180 / std::numbers::pi;
  q.max_deg = a.maxCoeff() * 180 / std::numbers::pi;
  return q;
}

std::string cell(const Quality& q) { return fmt::format("{:6d} {:6.2f} {:6.1f}", q.inverted, q.min_deg, q.max_deg); }

/// Dihedral range (deg) over the tets with at most `max_on_boundary` boundary vertices: 3 gives
/// the tets optimization moves (a tet with four boundary vertices keeps its shape, however
/// thin), 0 the inner tets, which no boundary face or edge constrains.
std::pair<double, double> range_near_boundary(const Positions& V, const TetIndices& T, int max_on_boundary) {
  const TriIndices F = boundary_faces(T);
  std::set<int> boundary(F.data(), F.data() + F.size());
  const DihedralAngles a = angles::dihedral_angles(V, T);
  double lo = 180, hi = 0;
  for (Eigen::Index t = 0; t < T.rows(); ++t) {
    int on_boundary = 0;
    for (int k = 0; k < 4; ++k) on_boundary += boundary.count(T(t, k)) ? 1 : 0;
    if (on_boundary > max_on_boundary) continue;
    lo = std::min(lo, a.row(t).minCoeff() * 180 / std::numbers::pi);
    hi = std::max(hi, a.row(t).maxCoeff() * 180 / std::numbers::pi);
  }
  return {lo, hi};
}

/// --verbose: flatten's notes and offenders, and every inverted output tet with what flattening
/// left there.
bool verbose = false;
/// --no-relax: flatten::Options::relax_bounds off (the behaviour before it existed).
bool relax_bounds = true;
/// The input before apps::tangled moved its interior (for --verbose), or none.
const Positions* untangled_source = nullptr;

void explain(const format::AngleField& field, const flatten::Report& r, const reconstruct::Result& rec, const TetMesh& mesh) {
  fmt::print("  flatten: {} converged={} phases={} iterations={} {:.2f} s, max violation {:.3g}, theta_b {}, {} tets relaxed (lowest {:.4g})\n", r.solver,
             r.converged, r.phases, r.iterations, r.seconds, std::max(r.violations.max_equality(), r.violations.max_inequality()),
             r.theta_bound, r.relaxed_tets, r.min_tet_bound);
  for (const auto& n : r.notes) fmt::print("    {}\n", n);
  for (const auto& w : r.worst) fmt::print("    worst: {} {} {:.3g}\n", angles::family_name(w.family), w.where, w.violation);
  std::set<int> fixed;
  for (const auto& f : field.fixed_vertices) fixed.insert(f.vertex);
  const DihedralAngles out = angles::dihedral_angles(rec.V, mesh.T);
  for (Eigen::Index t = 0; t < mesh.T.rows(); ++t) {
    const Eigen::Vector3d p0 = rec.V.row(mesh.T(t, 0)), p1 = rec.V.row(mesh.T(t, 1)), p2 = rec.V.row(mesh.T(t, 2)),
                          p3 = rec.V.row(mesh.T(t, 3));
    const double vol = (p1 - p0).cross(p2 - p0).dot(p3 - p0) / 6;
    if (vol > 0) continue;
    fmt::print("  inverted tet {} (volume {:.3g}): vertices", t, vol);
    for (int k = 0; k < 4; ++k) fmt::print(" {}{}", mesh.T(t, k), fixed.count(mesh.T(t, k)) ? "(fixed)" : "");
    fmt::print("\n    flattened deg:");
    for (int c = 0; c < 6; ++c) fmt::print(" {:.3f}", field.angles(t, c) * 180 / std::numbers::pi);
    fmt::print("\n    output deg:   ");
    for (int c = 0; c < 6; ++c) fmt::print(" {:.3f}", out(t, c) * 180 / std::numbers::pi);
    fmt::print("\n");
    // The stars of its free vertices: how many tets, free neighbours, and the source's angles there.
    for (int k = 0; k < 4; ++k) {
      const int v = mesh.T(t, k);
      if (fixed.count(v)) continue;
      std::set<int> free_neighbours;
      int star = 0;
      double lo = 180, hi = 0, flat_lo = 180, flat_hi = 0;
      for (Eigen::Index s = 0; s < mesh.T.rows(); ++s) {
        bool in = false;
        for (int j = 0; j < 4; ++j) in = in || mesh.T(s, j) == v;
        if (!in) continue;
        ++star;
        for (int j = 0; j < 4; ++j)
          if (mesh.T(s, j) != v && !fixed.count(mesh.T(s, j))) free_neighbours.insert(mesh.T(s, j));
        flat_lo = std::min(flat_lo, field.angles.row(s).minCoeff() * 180 / std::numbers::pi);
        flat_hi = std::max(flat_hi, field.angles.row(s).maxCoeff() * 180 / std::numbers::pi);
        if (untangled_source) {
          const DihedralAngles a = angles::dihedral_angles(*untangled_source, mesh.T.row(s));
          lo = std::min(lo, a.minCoeff() * 180 / std::numbers::pi);
          hi = std::max(hi, a.maxCoeff() * 180 / std::numbers::pi);
        }
      }
      fmt::print("    free vertex {}: {} tets, {} free neighbours; flattened {:.2f}/{:.2f} deg, untangled source {:.2f}/{:.2f} deg\n", v,
                 star, free_neighbours.size(), flat_lo, flat_hi, lo, hi);
    }
  }
}

struct Ours {
  Quality after;
  std::pair<double, double> free_after, inner_after;
  int relaxed_tets = 0;
  double boundary_move = 0, seconds = 0;
  bool converged = false;
  std::string solver;
};

Ours optimize(const TetMesh& mesh, double theta_bound, double max_angle) {
  const auto start = std::chrono::steady_clock::now();
  auto field = angles::angle_field_of(mesh);
  apps::prepare_optimization(field, theta_bound, max_angle);
  flatten::Options o;
  o.immersion = reconstruct::positions_for_flattening;  // as angles-flatten does
  o.relax_bounds = relax_bounds;
  if (verbose)
    o.on_progress = [](const flatten::Progress& p) {
      if (p.phase < 1 || p.total_iterations > 400) return;
      fmt::print("    progress: phase {} iteration {} E {:.6g} f {:.6g} max {:.3g} (", p.phase, p.iteration, p.energy, p.distance,
                 p.max_violation);
      for (int f = 0; f < angles::kFamilyCount; ++f)
        if (p.family_violation[f] > 0)
          fmt::print(" {} {:.2g}", angles::family_name(static_cast<angles::Family>(f)), p.family_violation[f]);
      fmt::print(" )\n");
    };
  const auto r = flatten::flatten(field, o);
  const auto rec = reconstruct::reconstruct(field);
  if (verbose) explain(field, r, rec, mesh);
  Ours out;
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  out.converged = r.converged;
  out.solver = r.solver;
  out.after = quality_of(rec.V, mesh.T);
  out.free_after = range_near_boundary(rec.V, mesh.T, 3);
  out.inner_after = range_near_boundary(rec.V, mesh.T, 0);
  out.relaxed_tets = r.relaxed_tets;
  const TriIndices F = boundary_faces(mesh.T);
  for (Eigen::Index i = 0; i < F.size(); ++i)
    out.boundary_move = std::max(out.boundary_move, (rec.V.row(F.data()[i]) - mesh.V.row(F.data()[i])).norm());
  return out;
}

/// TetGen's optimizer on `mesh`; the output's tets are re-oriented as the input tet with the same
/// vertices (when there is one) before counting inversions. Empty when TetGen fails.
std::string tetgen_row(const TetMesh& mesh, const std::string& dir) {
  const std::string base = dir + "/in";
  format::write_tet_mesh(base + ".node", mesh);
  const auto start = std::chrono::steady_clock::now();
  const std::string cmd = "timeout 300 tetgen -rYO9/3Q '" + base + "' > '" + dir + "/tetgen.log' 2>&1";
  if (std::system(cmd.c_str()) != 0) return "tetgen failed (see its log)";
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  TetMesh out = format::read_tet_mesh(base + ".1.node");
  std::map<std::array<int, 4>, int> input;
  for (Eigen::Index t = 0; t < mesh.T.rows(); ++t) {
    std::array<int, 4> key{mesh.T(t, 0), mesh.T(t, 1), mesh.T(t, 2), mesh.T(t, 3)};
    std::sort(key.begin(), key.end());
    input[key] = static_cast<int>(t);
  }
  long unmatched = 0;
  for (Eigen::Index t = 0; t < out.T.rows(); ++t) {
    std::array<int, 4> key{out.T(t, 0), out.T(t, 1), out.T(t, 2), out.T(t, 3)};
    std::sort(key.begin(), key.end());
    const auto it = input.find(key);
    if (it == input.end()) { ++unmatched; continue; }
    out.T.row(t) = mesh.T.row(it->second);
  }
  const Quality q = quality_of(out.V, out.T);
  double move = 0;
  const TriIndices F = boundary_faces(mesh.T);
  for (Eigen::Index i = 0; i < F.size(); ++i)
    if (F.data()[i] < out.V.rows()) move = std::max(move, (out.V.row(F.data()[i]) - mesh.V.row(F.data()[i])).norm());
  return fmt::format("{} {:9.2e} {:7.2f}  ({} tets, {} not in the input)", cell(q), move, seconds, out.T.rows(), unmatched);
}

} // namespace

int main(int argc, char** argv) {
  long max_tets = 1L << 40;
  int cube_cells = 0;  // --cube N: also a generated N^3 x 6-tet cube (40: 384k tets, the paper's 364k-tet row)
  bool with_tetgen = true;
  double theta_bound = 0.2;  // angles-edit optimize's default
  double max_angle = 0;      // radians; 0: pi - theta_b, as angles-edit optimize
  std::vector<std::string> paths;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--max-tets") && i + 1 < argc) max_tets = static_cast<long>(dihedra::test::bench_option_value(argv, i, true));
    else if (!std::strcmp(argv[i], "--cube") && i + 1 < argc) cube_cells = static_cast<int>(dihedra::test::bench_option_value(argv, i, true));
    else if (!std::strcmp(argv[i], "--no-tetgen")) with_tetgen = false;
    else if (!std::strcmp(argv[i], "--verbose")) verbose = true;
    else if (!std::strcmp(argv[i], "--no-relax")) relax_bounds = false;
    else if (!std::strcmp(argv[i], "--theta-b") && i + 1 < argc) theta_bound = dihedra::test::bench_option_value(argv, i);
    else if (!std::strcmp(argv[i], "--max-angle") && i + 1 < argc) max_angle = dihedra::test::bench_option_value(argv, i) * std::numbers::pi / 180;
    else {
      test::bench_positional_or_exit(argv[i], "usage: optimize_table [--max-tets N] [--cube N] [--no-tetgen] [--theta-b RAD (0.2)] [--max-angle DEG (0: 180 - theta_b)] [--verbose] [--no-relax] [MESH ...]\n"
                                              "Table 1 of the paper (untangling with a fixed boundary); see bench/optimize_table.cpp");
      paths.push_back(argv[i]);
    }
  }
  if (paths.empty() && cube_cells == 0) {
    paths = test::shared_tet_meshes();
    if (const auto data = test::shared_data()) {
      paths.push_back(*data + "/tangled/armadillo598_lim_24k_init.vtk");
      paths.push_back(*data + "/tangled/cube_tlc_162_input.txt");
    }
  }
  const std::string dir = test::temp_dir();
  fmt::print("{:<32} {:>7} | {:^20} | {:^20} {:^13} {:^13} {:>7} {:>9} {:>7} {:>4} | tetgen -rYO9/3: {:^20} {:>9} {:>7}\n", "input",
             "tets", "before: inv min max", "ours: inv min max", "free: min max", "inner: min max", "relaxed", "bnd move", "seconds",
             "conv", "inv min max", "bnd move", "seconds");
  int failures = 0;
  if (cube_cells > 0) paths.insert(paths.begin(), fmt::format("cube_mesh({})", cube_cells));
  for (const auto& path : paths) {
    TetMesh mesh;
    try {
      mesh = path.starts_with("cube_mesh(") ? test::cube_mesh(cube_cells) : format::read_tet_mesh(path);
    } catch (const Error& e) {
      fmt::print("{:<32} error: {}\n", path, e.what());
      ++failures;
      continue;
    }
    if (mesh.T.rows() > max_tets) continue;
    const bool given = path.find("/tangled/") != std::string::npos;
    if (given) {
      orient_majority_positive(mesh.V, mesh.T);  // the benchmarks orient tets the other way (data README)
    } else {
      try {
        static Positions source;
        source = mesh.V;
        untangled_source = &source;
        mesh.V = apps::tangled(mesh, 0.1, 1).V;
        if (verbose) {
          const auto [lo, hi] = range_near_boundary(source, mesh.T, 3);
          fmt::print("  untangled source: free tets {:.2f}/{:.2f} deg\n", lo, hi);
        }
      } catch (const Error& e) {
        fmt::print("{:<32} {:>7} | skipped: {}\n", std::filesystem::path(path).filename().string(), mesh.T.rows(), e.what());
        continue;
      }
    }
    const Quality before = quality_of(mesh.V, mesh.T);
    std::string ours;
    try {
      const Ours o = optimize(mesh, theta_bound, max_angle);
      ours = fmt::format("{} {:6.2f} {:6.1f} {:6.2f} {:6.1f} {:7d} {:9.2e} {:7.2f} {:>4}", cell(o.after), o.free_after.first,
                         o.free_after.second, o.inner_after.first, o.inner_after.second, o.relaxed_tets, o.boundary_move,
                         o.seconds, o.converged ? "yes" : "NO");
      failures += (o.after.inverted == 0 && o.boundary_move == 0) ? 0 : 1;
    } catch (const Error& e) {
      ours = fmt::format("error: {}", e.what());
      ++failures;
    }
    fmt::print("{:<32} {:>7} | {} | {} | {}\n", std::filesystem::path(path).filename().string(), mesh.T.rows(), cell(before),
               ours, with_tetgen ? tetgen_row(mesh, dir) : "-");
    std::fflush(stdout);
  }
  fmt::print("{} inputs not untangled with a fixed boundary\n", failures);
  return failures == 0 ? 0 : 1;
}
