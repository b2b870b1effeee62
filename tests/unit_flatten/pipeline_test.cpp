// SPDX-License-Identifier: GPL-3.0-or-later
// Flattening followed by reconstruction: noisy angles of generated and real meshes become
// immersions (no inverted tet) whose angles are the flattened ones; the tools chain the same
// way and refuse to write unsolvable problems.
#include "flatten_test_util.hpp"

#include <dihedra/angles/dihedral.hpp>
#include <dihedra/angles/summary.hpp>
#include <dihedra/apps/edit.hpp>
#include <dihedra/flatten/flatten.hpp>
#include <dihedra/format/mesh_io.hpp>
#include <dihedra/reconstruct/reconstruct.hpp>
#include <test_support.hpp>

#include <doctest/doctest.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <numbers>

using namespace dihedra;

namespace {

struct Outcome {
  bool converged = false;
  double violation = 0, angle_error_deg = 0, seconds = 0;
  int inverted = 0;
};

/// Flatten `field` with the default solver, reconstruct, and measure.
Outcome flatten_and_reconstruct(format::AngleField field) {
  Outcome o;
  flatten::Options options;
  options.immersion = reconstruct::positions_for_flattening;  // as angles-flatten does
  const auto r = flatten::flatten(field, options);
  o.converged = r.converged;
  o.violation = std::max(r.violations.max_equality(), r.violations.max_inequality());
  o.seconds = r.seconds;
  const auto rec = reconstruct::reconstruct(field);
  o.inverted = rec.report.n_inverted;
  o.angle_error_deg = test::max_difference_deg(angles::dihedral_angles(rec.V, field.tets), field.angles);
  return o;
}

void check_pipeline(const TetMesh& mesh, const std::string& name) {
  for (const double degrees : {1.0, 5.0}) {
    auto field = angles::angle_field_of(mesh);
    apps::jitter(field, degrees, 1);
    const Outcome o = flatten_and_reconstruct(field);
    CAPTURE(name);
    CAPTURE(degrees);
    MESSAGE(name << " jitter " << degrees << " deg: " << o.seconds << " s, violation " << o.violation
                 << ", angle error " << o.angle_error_deg << " deg, inverted " << o.inverted);
    CHECK(o.converged);
    CHECK(o.violation < 1e-6);
    CHECK(o.inverted == 0);
    CHECK(o.angle_error_deg < 0.05);
  }
}

std::string quoted(const std::string& s) { return "'" + s + "'"; }

} // namespace

TEST_CASE("flatten pipeline: jittered generated meshes reconstruct without inversions") {
  check_pipeline(test::cube_mesh(4, 0.25, 3), "cube_mesh(4)");
  check_pipeline(test::ball_mesh(4), "ball_mesh(4)");  // slivers at the cube corners: bounds active
}

TEST_CASE("flatten pipeline: connectivity shape of a generated sphere has no inverted tet") {
  auto field = angles::angle_field_of(test::ball_mesh(4));
  apps::make_regular(field);
  const Outcome o = flatten_and_reconstruct(field);
  MESSAGE("connectivity shape ball_mesh(4): " << o.seconds << " s, violation " << o.violation << ", angle error "
                                              << o.angle_error_deg << " deg");
  CHECK(o.converged);
  CHECK(o.violation < 1e-6);
  CHECK(o.inverted == 0);
  CHECK(o.angle_error_deg < 0.05);
}

TEST_CASE("flatten pipeline: jittered shared meshes reconstruct without inversions") {
  if (!test::shared_data()) {
    MESSAGE("skipped: ../shared/data not found");
    return;
  }
  // The small ones here (the whole run stays short); bench/flatten_dataset runs every mesh.
  int tried = 0;
  for (const auto& path : test::shared_tet_meshes()) {
    const TetMesh mesh = format::read_tet_mesh(path);
    if (mesh.T.rows() > 2600) continue;
    check_pipeline(mesh, std::filesystem::path(path).filename().string());
    ++tried;
  }
  CHECK(tried > 0);
}

TEST_CASE("flatten pipeline: the tools chain and report") {
  const std::string dir = test::temp_dir(), bin = test::tool_dir();
  format::write_tet_mesh(dir + "/cube.mesh", test::cube_mesh(3, 0.2, 5));
  const std::string cmd = "set -o pipefail; " + quoted(bin + "/mesh2angles") + " -q " + quoted(dir + "/cube.mesh") + " | " +
                          quoted(bin + "/angles-edit") + " -q jitter --degrees 1 --seed 1 | " + quoted(bin + "/angles-flatten") +
                          " -q --log " + quoted(dir + "/log.csv") + " --stats " + quoted(dir + "/stats.json") + " | " +
                          quoted(bin + "/angles2mesh") + " -q -o " + quoted(dir + "/out.mesh");
  std::string output;
  REQUIRE(test::run_command("bash -c " + quoted(cmd), &output) == 0);
  CHECK(output.empty());  // -q everywhere: nothing on stderr
  const TetMesh out = format::read_tet_mesh(dir + "/out.mesh");
  CHECK(angles::tet_quality(out.V, out.T).n_inverted == 0);
  std::ifstream stats(dir + "/stats.json");
  const std::string json((std::istreambuf_iterator<char>(stats)), {});
  CHECK(json.find("\"converged\": true") != std::string::npos);
  std::ifstream log(dir + "/log.csv");
  std::string header, first;
  std::getline(log, header);
  std::getline(log, first);
  CHECK(header.rfind("phase,iteration,total_iterations,seconds,energy,distance,max_violation,cell_det", 0) == 0);
  CHECK(first.rfind("1,0,", 0) == 0);
}

TEST_CASE("flatten pipeline: an unsolvable field is not written unless asked") {
  const std::string dir = test::temp_dir(), bin = test::tool_dir();
  auto field = angles::angle_field_of(test::cube_mesh(1));
  const TriIndices F = boundary_faces(field.tets);
  for (int i = 0; i < 3; ++i)  // three right angles in one triangle
    field.corner_angles.push_back({F(0, i), F(0, (i + 1) % 3), F(0, (i + 2) % 3), std::numbers::pi / 2});
  format::write_angle_field(dir + "/bad.daf", field);
  const std::string flatten = quoted(bin + "/angles-flatten") + " " + quoted(dir + "/bad.daf") + " --max-phases 2 --max-iter 100";
  std::string output;
  CHECK(test::run_command(flatten + " -o " + quoted(dir + "/out.daf"), &output) == 3);
  CHECK_FALSE(std::filesystem::exists(dir + "/out.daf"));
  CHECK(output.find("still violated") != std::string::npos);
  CHECK(test::run_command(flatten + " --best-effort -o " + quoted(dir + "/best.daf"), &output) == 3);
  CHECK(std::filesystem::exists(dir + "/best.daf"));
  // An edge sum the wheel cannot reach is refused before solving.
  field.corner_angles.clear();
  field.edge_sums.push_back({F(0, 0), F(0, 1), 10 * std::numbers::pi});
  format::write_angle_field(dir + "/impossible.daf", field);
  CHECK(test::run_command(quoted(bin + "/angles-flatten") + " " + quoted(dir + "/impossible.daf") + " -o " +
                              quoted(dir + "/x.daf"), &output) == 1);
  CHECK_FALSE(std::filesystem::exists(dir + "/x.daf"));
}
