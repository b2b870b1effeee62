// SPDX-License-Identifier: GPL-3.0-or-later
// The angles2mesh tool, run as a user would: formats by extension, stdout, stats, exit codes.
#include "test_support.hpp"

#include <dihedra/angles/dihedral.hpp>
#include <dihedra/format/angle_field.hpp>
#include <dihedra/format/mesh_io.hpp>

#include <doctest/doctest.h>

#include <Eigen/Geometry>
#include <filesystem>
#include <fstream>
#include <sstream>

using namespace dihedra;
using test::run_command;

namespace {
std::string tool() { return test::tool_dir() + "/angles2mesh"; }
std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// A field of a jittered cube with its source positions, written once.
const TetMesh& source() {
  static const TetMesh m = test::cube_mesh(4, 0.3, 12);
  return m;
}
std::string field_path(bool noisy = false) {
  const std::string path = test::temp_dir() + (noisy ? "/noisy.daf" : "/cube.daf");
  format::AngleField f;
  f.n_vertices = source().V.rows();
  f.tets = source().T;
  f.angles = angles::dihedral_angles(source().V, source().T);
  f.positions = source().V;
  if (noisy) f.angles.array() += 0.02 * Eigen::ArrayXXd::Random(f.angles.rows(), 6);  // about 1 degree
  format::write_angle_field(path, f);
  return path;
}
double rms_error(const Positions& a, const Positions& b) { return std::sqrt((a - b).squaredNorm() / a.rows()); }
} // namespace

TEST_CASE("reconstruct: angles2mesh writes every mesh format by extension") {
  REQUIRE_MESSAGE(std::filesystem::exists(tool()), tool() << " not built");
  const std::string in = field_path(), dir = test::temp_dir();
  for (const char* ext : {".mesh", ".msh", ".vtk", ".node"}) {
    const std::string out = dir + "/out" + ext;
    std::string log;
    REQUIRE(run_command(tool() + " " + in + " -o " + out, &log) == 0);
    INFO(ext << ": " << log);
    const TetMesh m = format::read_tet_mesh(out);
    CHECK(m.T == source().T);
    CHECK(rms_error(m.V, source().V) < 1e-10);  // placed on the source positions
  }
  REQUIRE(run_command(tool() + " -q " + in + " -o " + dir + "/out.glb") == 0);
  CHECK(std::filesystem::file_size(dir + "/out.glb") > 100);
}

TEST_CASE("reconstruct: angles2mesh reads stdin and writes Medit on stdout with a summary") {
  const std::string in = field_path(), dir = test::temp_dir();
  std::string log;
  // Parenthesized: run_command appends its own 2>&1.
  REQUIRE(run_command("(" + tool() + " --stats " + dir + "/s.json < " + in + " > " + dir + "/o.mesh 2> " + dir + "/log.txt)") == 0);
  const TetMesh m = format::read_tet_mesh(dir + "/o.mesh");
  CHECK(rms_error(m.V, source().V) < 1e-10);
  const std::string text = slurp(dir + "/log.txt"), json = slurp(dir + "/s.json");
  CHECK(test::contains(text, "0 inverted"));
  CHECK(test::contains(text, "seconds:"));
  for (const char* key : {"\"iterations\"", "\"converged\"", "\"max\"", "\"rms\"", "\"inverted\"", "\"factor\""})
    CHECK_MESSAGE(test::contains(json, key), key);
  // --canonical ignores the source positions: unit bounding-box diagonal.
  REQUIRE(run_command(tool() + " -q --canonical " + in + " -o " + dir + "/c.vtk") == 0);
  const TetMesh c = format::read_tet_mesh(dir + "/c.vtk");
  CHECK((c.V.colwise().maxCoeff() - c.V.colwise().minCoeff()).norm() == doctest::Approx(1.0));
}

TEST_CASE("reconstruct: angles2mesh exit codes") {
  const std::string dir = test::temp_dir();
  std::string log;
  CHECK(run_command(tool() + " " + field_path() + " --method nonsense", &log) == 2);
  CHECK(run_command(tool() + " " + field_path() + " --mu 0", &log) == 2);
  CHECK(run_command(tool() + " " + dir + "/missing.daf -o " + dir + "/x.mesh", &log) == 1);
  CHECK_FALSE(std::filesystem::exists(dir + "/x.mesh"));
  CHECK(test::contains(log, "missing.daf"));
  // Noisy angles and no iteration allowed: written, but reported as not converged (3).
  const std::string noisy = field_path(true);
  CHECK(run_command(tool() + " " + noisy + " --max-iter 0 -o " + dir + "/n.mesh", &log) == 3);
  CHECK(test::contains(log, "NOT converged"));
  CHECK(std::filesystem::exists(dir + "/n.mesh"));
  CHECK(run_command(tool() + " -q " + noisy + " -o " + dir + "/n.mesh") == 0);
  CHECK(run_command(tool() + " -q --method greedy " + noisy + " -o " + dir + "/g.mesh") == 0);
}

TEST_CASE("reconstruct: angles2mesh --untangle mends a folded field's tets and says so") {
  // The angles of a cube with one interior vertex pushed through its neighbours (the field
  // is no longer consistent): without --untangle the output keeps inverted tets and warns;
  // with it, none is left and the summary counts the vertices moved.
  TetMesh folded = test::cube_mesh(6, 0.2, 5);
  folded.V.row(171) += Eigen::RowVector3d(0.22, 0.2, 0.18);
  format::AngleField f;
  f.n_vertices = folded.V.rows();
  f.tets = folded.T;
  f.angles = angles::dihedral_angles(folded.V, folded.T);
  const std::string dir = test::temp_dir(), in = dir + "/folded.daf";
  format::write_angle_field(in, f);
  std::string log;
  REQUIRE(run_command(tool() + " " + in + " -o " + dir + "/plain.mesh", &log) == 0);
  CHECK(test::contains(log, "reconstructed tets are inverted"));
  REQUIRE(run_command(tool() + " " + in + " --untangle --stats " + dir + "/u.json -o " + dir + "/u.mesh", &log) == 0);
  CHECK(test::contains(log, "--untangle:"));
  const TetMesh m = format::read_tet_mesh(dir + "/u.mesh");
  CHECK(angles::tet_quality(m.V, m.T).n_inverted == 0);
  const std::string json = slurp(dir + "/u.json");
  for (const char* key : {"\"inverted_before\"", "\"moved_vertices\"", "\"incomplete\": false"}) CHECK_MESSAGE(test::contains(json, key), key);
}
