// SPDX-License-Identifier: GPL-3.0-or-later
// mesh2angles throughput (tets/s), phase by phase, on the largest mesh of ../shared/data
// (polycube/s1_polycube_114k.mesh) and on a generated 384k-tet cube.
// Usage: mesh2angles_throughput [MESH ...]   (default: the shared mesh when present + cube)
#include "test_support.hpp"

#include <dihedra/angles/summary.hpp>
#include <dihedra/format/angle_field.hpp>
#include <dihedra/format/mesh_io.hpp>

#include <fmt/core.h>

#include <chrono>
#include <functional>
#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

namespace {
using Clock = std::chrono::steady_clock;
double since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

void measure(const std::string& label, const std::function<dihedra::TetMesh()>& load) {
  auto t0 = Clock::now();
  const dihedra::TetMesh mesh = load();
  const double t_read = since(t0);
  t0 = Clock::now();
  dihedra::format::AngleField field = dihedra::angles::angle_field_of(mesh);
  const double t_angles = since(t0);
  t0 = Clock::now();
  const auto summary = dihedra::angles::summarize(field);
  const double t_summary = since(t0);
  t0 = Clock::now();
  std::ostringstream out;
  dihedra::format::write_angle_field(out, field, "<memory>");
  const double t_write = since(t0);
  const double n = static_cast<double>(mesh.T.rows());
  const double total = t_read + t_angles + t_summary + t_write;
  fmt::print("{:<40} {:>8} tets | read {:6.3f} s | angles {:6.3f} s | topology+constraints {:6.3f} s | write {:6.3f} s "
             "| total {:6.3f} s = {:>10.0f} tets/s (without read {:>10.0f} tets/s) | max facet residual {:.2e}\n",
             label, mesh.T.rows(), t_read, t_angles, t_summary, t_write, total, n / total,
             n / (total - t_read), summary.violations.max[static_cast<int>(dihedra::angles::Family::facet)]);
}
} // namespace

int main(int argc, char** argv) {
  std::vector<std::string> paths(argv + 1, argv + argc);
  if (paths.empty()) {
    if (auto root = dihedra::test::shared_data()) paths.push_back(*root + "/polycube/s1_polycube_114k.mesh");
    else if (std::filesystem::exists("../shared/data")) paths.push_back("../shared/data/polycube/s1_polycube_114k.mesh");
  }
  for (const auto& path : paths) measure(path, [&] { return dihedra::format::read_tet_mesh(path); });
  measure("generated cube_mesh(40)", [] { return dihedra::test::cube_mesh(40, 0.2); });
  return 0;
}
