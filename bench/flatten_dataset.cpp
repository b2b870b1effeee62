// SPDX-License-Identifier: GPL-3.0-or-later
// The figure of the flatten issue on every valid mesh of ../shared/data: mesh2angles | angles-edit
// jitter --degrees D --seed 1 | angles-flatten | angles2mesh, in process. Per mesh and noise
// level: time, phases, iterations, max constraint violation, inverted tets after
// reconstruction, and the max difference between flattened and reconstructed angles.
// Usage: flatten_dataset [--degrees D ...] [--max-tets N] [--regular] [MESH ...]
//   --regular  the connectivity shape instead (angles-edit regular): no noise levels
#include "test_support.hpp"

#include <dihedra/angles/dihedral.hpp>
#include <dihedra/angles/summary.hpp>
#include <dihedra/apps/edit.hpp>
#include <dihedra/flatten/flatten.hpp>
#include <dihedra/format/mesh_io.hpp>
#include <dihedra/reconstruct/reconstruct.hpp>

#include <fmt/core.h>

#include <cstring>
#include <filesystem>
#include <numbers>

int main(int argc, char** argv) {
  std::vector<double> levels;
  std::vector<std::string> paths;
  long max_tets = 1L << 40;
  bool regular = false;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--degrees") && i + 1 < argc) levels.push_back(dihedra::test::bench_option_value(argv, i));
    else if (!std::strcmp(argv[i], "--max-tets") && i + 1 < argc) max_tets = static_cast<long>(dihedra::test::bench_option_value(argv, i, true));
    else if (!std::strcmp(argv[i], "--regular")) regular = true;
    else {
      dihedra::test::bench_positional_or_exit(argv[i], "usage: flatten_dataset [--degrees D ...] [--max-tets N] [--regular] [MESH ...]; see bench/flatten_dataset.cpp");
      paths.push_back(argv[i]);
    }
  }
  if (levels.empty()) levels = {1, 5};
  if (regular) levels = {0};
  if (paths.empty()) paths = dihedra::test::shared_tet_meshes();
  fmt::print("{:<34} {:>7} {:>4} {:>9} {:>3} {:>5} {:>10} {:>9} {:>10} {:>9}  solver\n", "mesh", "tets",
             regular ? "" : "deg", "seconds", "ph", "iters", "violation", "inverted", "err deg", "f");
  int failures = 0;
  for (const auto& path : paths) {
    const dihedra::TetMesh mesh = dihedra::format::read_tet_mesh(path);
    if (mesh.T.rows() > max_tets) continue;
    for (const double degrees : levels) {
      dihedra::format::AngleField field = dihedra::angles::angle_field_of(mesh);
      if (regular) dihedra::apps::make_regular(field);
      else dihedra::apps::jitter(field, degrees, 1);
      dihedra::flatten::Options o;
      o.immersion = dihedra::reconstruct::positions_for_flattening;  // as angles-flatten does
      const auto r = dihedra::flatten::flatten(field, o);
      const double violation = std::max(r.violations.max_equality(), r.violations.max_inequality());
      const auto rec = dihedra::reconstruct::reconstruct(field);
      const double err = (dihedra::angles::dihedral_angles(rec.V, field.tets) - field.angles).cwiseAbs().maxCoeff() *
                         180 / std::numbers::pi;
      const bool ok = r.converged && violation < 1e-6 && rec.report.n_inverted == 0 && err < 0.05;
      failures += ok ? 0 : 1;
      fmt::print("{:<34} {:>7} {:>4} {:>9.2f} {:>3} {:>5} {:>10.2e} {:>9} {:>10.2e} {:>9.4g}  {}{}\n",
                 std::filesystem::path(path).filename().string(), mesh.T.rows(), regular ? "" : fmt::format("{:g}", degrees),
                 r.seconds, r.phases, r.iterations, violation, rec.report.n_inverted, err, r.distance, r.solver,
                 ok ? "" : "  FAIL");
      std::fflush(stdout);
    }
  }
  fmt::print("{} failing runs\n", failures);
  return failures == 0 ? 0 : 1;
}
