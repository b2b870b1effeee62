// SPDX-License-Identifier: GPL-3.0-or-later
// Figure 2 of the paper: angles of a real sphere mesh with seeded Gaussian noise, reconstructed
// spectrally and greedily. Prints the rms vertex error (after the best similarity to the
// source, relative to the bounding-box diagonal) and the angle differences of both.
// Usage: reconstruct_noise [MESH] [degrees ...]   (default: 0.5 2 degrees on
// $DIHEDRA_SHARED_DATA/tet/sphere_ipc_7k.msh, or on a generated jittered cube without it)
#include "test_support.hpp"

#include <dihedra/angles/summary.hpp>
#include <dihedra/apps/edit.hpp>
#include <dihedra/format/mesh_io.hpp>
#include <dihedra/reconstruct/reconstruct.hpp>

#include <fmt/core.h>

#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

int main(int argc, char** argv) {
  namespace rec = dihedra::reconstruct;
  std::string path;
  std::vector<double> noise;
  for (int i = 1; i < argc; ++i) {
    if (std::filesystem::exists(argv[i])) path = argv[i];
    else noise.push_back(dihedra::test::bench_number_or_exit("noise", argv[i]));
  }
  if (noise.empty()) noise = {0.5, 2.0};
  if (path.empty() && dihedra::test::shared_data()) path = *dihedra::test::shared_data() + "/tet/sphere_ipc_7k.msh";
  const bool real = !path.empty() && std::filesystem::exists(path);
  const dihedra::TetMesh mesh = real ? dihedra::format::read_tet_mesh(path) : dihedra::test::cube_mesh(12, 0.3, 1);
  fmt::print("# Figure 2: {} ({} tets), seeded Gaussian noise on every angle (apps::jitter, seed 1)\n",
             real ? path : "generated jittered cube 12", mesh.T.rows());
  fmt::print("{:>9} {:>9} {:>12} {:>12} {:>10} {:>10} {:>8} {:>5}\n", "noise_deg", "method", "rms/diag", "max_dev_deg",
             "rms_dev_deg", "seconds", "inverted", "iter");
  int status = 0;
  for (const double deg : noise) {
    dihedra::format::AngleField field = dihedra::angles::angle_field_of(mesh);
    dihedra::apps::jitter(field, deg, 1);
    double err[2] = {0, 0};
    for (const auto method : {rec::Method::spectral, rec::Method::greedy}) {
      rec::Options o;
      o.method = method;
      const rec::Report r = rec::reconstruct(field, o).report;
      const int m = method == rec::Method::greedy;
      err[m] = r.source_rms / r.source_diagonal;
      fmt::print("{:>9.2f} {:>9} {:>12.4e} {:>12.4f} {:>10.4f} {:>10.3f} {:>8} {:>5}\n", deg, r.mode, err[m],
                 r.max_angle_error_deg, r.rms_angle_error_deg, r.seconds.total, r.n_inverted, r.iterations);
    }
    const bool ok = err[0] < err[1];
    fmt::print("  spectral/greedy error ratio {:.3f}: {}\n", err[0] / err[1], ok ? "spectral smaller" : "SPECTRAL NOT SMALLER");
    if (!ok) status = 1;
  }
  return status;
}
