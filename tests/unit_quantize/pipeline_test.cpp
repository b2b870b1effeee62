// SPDX-License-Identifier: GPL-3.0-or-later
// Compression end to end (Sec. 5.5): quantize -> .dafq -> decode -> flatten -> reconstruct, in
// process and through the tools, at 4 bits ("no visible artifact", Figure 8): no inverted tet,
// bounded dihedral and vertex errors, and more bits give smaller errors.
#include "test_support.hpp"

#include <dihedra/angles/dihedral.hpp>
#include <dihedra/angles/summary.hpp>
#include <dihedra/apps/quantize.hpp>
#include <dihedra/flatten/flatten.hpp>
#include <dihedra/format/compressed_field.hpp>
#include <dihedra/format/mesh_io.hpp>
#include <dihedra/reconstruct/reconstruct.hpp>

#include <doctest/doctest.h>

#include <Eigen/Geometry>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <sstream>

using namespace dihedra;

namespace {

struct Outcome {
  double rms_deg = 0, max_deg = 0, vertex = 0;  ///< vertex: rms after the best similarity / bbox diagonal
  int inverted = 0;
  bool converged = false;
};

/// Errors of positions V with tets T (the decoded listing of mesh's tets) against the mesh.
Outcome measure(const TetMesh& mesh, const TetIndices& T, const Positions& V) {
  Outcome o;
  const DihedralAngles diff = angles::dihedral_angles(V, T) - angles::dihedral_angles(mesh.V, T);
  o.rms_deg = std::sqrt(diff.array().square().mean()) * 180 / std::numbers::pi;
  o.max_deg = diff.cwiseAbs().maxCoeff() * 180 / std::numbers::pi;
  const Eigen::MatrixX3d from = V, to = mesh.V;
  const Eigen::Matrix4d m = Eigen::umeyama(from.transpose(), to.transpose(), true);
  const Eigen::MatrixX3d fit = (from * m.topLeftCorner<3, 3>().transpose()).rowwise() + m.topRightCorner<3, 1>().transpose();
  o.vertex = std::sqrt((fit - to).squaredNorm() / double(to.rows())) / (to.colwise().maxCoeff() - to.colwise().minCoeff()).norm();
  o.inverted = angles::tet_quality(V, T).n_inverted;
  return o;
}

/// keep_bound = false: the decoded field is flattened with the default bound, as if the file had
/// no chunk bnds.
Outcome round_trip(const TetMesh& mesh, const apps::QuantizeOptions& options, bool keep_bound = true) {
  const apps::Quantized q = apps::quantize(angles::angle_field_of(mesh), options);
  std::stringstream bytes;
  format::write_compressed_field(bytes, q.file, "mem");
  format::AngleField decoded = apps::dequantize(format::read_compressed_field(bytes, "mem"), "mem");
  if (!keep_bound) decoded.theta_bound.reset();
  flatten::Options fo;  // as angles-flatten: an immersion by reconstruction once the angles allow one
  fo.immersion = reconstruct::positions_for_flattening;
  const flatten::Report fr = flatten::flatten(decoded, fo);
  Outcome o = measure(mesh, decoded.tets, reconstruct::reconstruct(decoded).V);
  o.converged = fr.converged;
  return o;
}

std::string quoted(const std::string& s) { return "'" + s + "'"; }

} // namespace

TEST_CASE("quantize pipeline: 4 bits reconstruct a small mesh without inverted tets") {
  const TetMesh mesh = test::cube_mesh(4, 0.2, 3);
  apps::QuantizeOptions o;
  o.bits = 4;
  const Outcome four = round_trip(mesh, o);
  MESSAGE("cube_mesh(4) at 4 bits: rms " << four.rms_deg << " deg, max " << four.max_deg << " deg, vertex " << four.vertex);
  CHECK(four.converged);
  CHECK(four.inverted == 0);
  CHECK(four.rms_deg < 1.5);
  CHECK(four.max_deg < 12);
  CHECK(four.vertex < 0.01);
  // The entropy-coded variants decode to the same indices, so the same mesh; 2 bits err more.
  o.entropy = true;
  const Outcome coded = round_trip(mesh, o);
  CHECK(coded.rms_deg == doctest::Approx(four.rms_deg).epsilon(1e-6));
  o.bits = 2;
  const Outcome two = round_trip(mesh, o);
  MESSAGE("cube_mesh(4) at 2 bits: rms " << two.rms_deg << " deg, vertex " << two.vertex);
  CHECK(two.inverted == 0);
  CHECK(two.rms_deg > 1.5 * four.rms_deg);
  CHECK(two.vertex > four.vertex);
}

TEST_CASE("quantize pipeline: a source sharper than theta_b is flattened with a bound it respects") {
  // cube_mesh(3) with an interior vertex pulled towards the bottom face: flat tets whose
  // sharpest angles lie far below flattening's default 0.1 rad.
  TetMesh mesh = test::cube_mesh(3);
  mesh.V(21, 2) = 0.01;  // vertex (1, 1, 1) of the 4 x 4 x 4 grid, from z = 1/3
  const format::AngleField field = angles::angle_field_of(mesh);
  REQUIRE(angles::tet_quality(mesh.V, mesh.T).n_inverted == 0);
  const double sharpest = std::min(field.angles.minCoeff(), std::numbers::pi - field.angles.maxCoeff());
  REQUIRE(sharpest < 0.05);
  apps::QuantizeOptions o;
  o.bits = 8;
  const apps::Quantized q = apps::quantize(field, o);
  REQUIRE(q.file.theta_bound);
  CHECK(*q.file.theta_bound == doctest::Approx(0.9 * sharpest));
  std::stringstream bytes;
  format::write_compressed_field(bytes, q.file, "mem");
  CHECK(bytes.str()[10] == 1);  // minor version 1: the chunk bnds
  CHECK(apps::dequantize(format::read_compressed_field(bytes, "mem"), "mem").theta_bound == q.file.theta_bound);
  // With the stored bound the sharp tets come back; with the default one they are pushed out to
  // 0.1 rad and the error stays above the quantization's.
  const Outcome bounded = round_trip(mesh, o), pushed = round_trip(mesh, o, false);
  MESSAGE("8 bits, bound " << *q.file.theta_bound << ": rms " << bounded.rms_deg << " deg, vertex " << bounded.vertex
                           << "; default bound: rms " << pushed.rms_deg << " deg, vertex " << pushed.vertex);
  CHECK(bounded.converged);
  CHECK(bounded.inverted == 0);
  CHECK(bounded.rms_deg < 0.5);
  CHECK(bounded.rms_deg < 0.5 * pushed.rms_deg);
  // A plain mesh needs no chunk: the file stays version 1.0.
  const apps::Quantized plain = apps::quantize(angles::angle_field_of(test::cube_mesh(3)), o);
  CHECK_FALSE(plain.file.theta_bound);
}

TEST_CASE("quantize pipeline: the tools chain through a .dafq") {
  const std::string dir = test::temp_dir(), bin = test::tool_dir();
  const TetMesh mesh = test::cube_mesh(3, 0.2, 5);
  format::write_tet_mesh(dir + "/cube.mesh", mesh);
  const std::string q = quoted(bin + "/angles-quantize");
  const std::string cmd = "set -o pipefail; " + quoted(bin + "/mesh2angles") + " -q " + quoted(dir + "/cube.mesh") + " | " + q +
                          " -q --bits 4 --entropy --stats " + quoted(dir + "/q.json") + " -o " + quoted(dir + "/cube.dafq") + " && " + q +
                          " -q --decode " + quoted(dir + "/cube.dafq") + " | " + quoted(bin + "/angles-flatten") + " -q | " +
                          quoted(bin + "/angles2mesh") + " -q -o " + quoted(dir + "/out.mesh");
  std::string output;
  REQUIRE(test::run_command("bash -c " + quoted(cmd), &output) == 0);
  CHECK(output.empty());
  const TetMesh out = format::read_tet_mesh(dir + "/out.mesh");
  CHECK(out.T.rows() == mesh.T.rows());
  const Outcome o = measure(mesh, out.T, out.V);
  CHECK(o.inverted == 0);
  CHECK(o.rms_deg < 1.5);
  std::ifstream stats(dir + "/q.json");
  const std::string json((std::istreambuf_iterator<char>(stats)), {});
  for (const char* key : {"\"geometry\"", "\"connectivity\"", "\"bits_per_vertex\"", "\"angle_error_deg\""})
    CHECK(json.find(key) != std::string::npos);
  // A .daf given to --decode, and a .dafq given to angles-flatten, are malformed input (exit 2).
  CHECK(test::run_command(q + " --decode " + quoted(dir + "/cube.mesh") + " -o " + quoted(dir + "/x.daf"), &output) == 2);
  CHECK(test::run_command(quoted(bin + "/angles-flatten") + " " + quoted(dir + "/cube.dafq") + " -o " + quoted(dir + "/x.daf"), &output) == 2);
  CHECK(test::run_command(q + " --bits 17 " + quoted(dir + "/cube.mesh"), &output) == 2);
  CHECK_FALSE(std::filesystem::exists(dir + "/x.daf"));
}

TEST_CASE("quantize pipeline: a small shared mesh at 4 bits has no inverted tet") {
  if (!test::shared_data()) {
    MESSAGE("skipped: ../shared/data not found");
    return;
  }
  const std::string path = *test::shared_data() + "/tet/pente_robustpolycube_862.mesh";
  if (!std::filesystem::exists(path)) {
    MESSAGE("skipped: " << path << " not found");
    return;
  }
  const TetMesh mesh = format::read_tet_mesh(path);
  apps::QuantizeOptions o;
  o.bits = 4;
  o.entropy = true;
  const Outcome r = round_trip(mesh, o);
  MESSAGE("pente 862 tets at 4 bits: rms " << r.rms_deg << " deg, max " << r.max_deg << " deg, vertex " << r.vertex);
  CHECK(r.inverted == 0);
  CHECK(r.rms_deg < 2);
  CHECK(r.vertex < 0.02);
}
