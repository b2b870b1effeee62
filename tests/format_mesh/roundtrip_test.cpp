// SPDX-License-Identifier: GPL-3.0-or-later
// Every writable tet format gives back what was written, bit for bit.
#include "mesh_test_util.hpp"

#include <dihedra/core/errors.hpp>
#include <dihedra/format/mesh_io.hpp>

#include <cfloat>
#include <cmath>
#include <filesystem>
#include <random>
#include <sstream>

using namespace dihedra;
using namespace dihedra::format;

namespace {

/// A jittered cube mesh whose coordinates are as awkward as doubles get: full random mantissas
/// over a wide exponent range, -0.0, 1/3, the smallest subnormal, the extremes. Tets keep their
/// (now random) orientation; triangles carry interleaved refs, negative ones included.
TetMesh awkward_mesh() {
  TetMesh m = test::cube_mesh(2, 0.3, 7);
  std::mt19937_64 rng(42);
  std::uniform_real_distribution<double> mantissa(-1.0, 1.0);
  std::uniform_int_distribution<int> exponent(-80, 80);
  for (Eigen::Index v = 0; v < m.V.rows(); ++v)
    for (int c = 0; c < 3; ++c) m.V(v, c) = std::ldexp(mantissa(rng), exponent(rng));
  const double specials[] = {1e-300, -0.0, 1.0 / 3.0, 5e-324, -DBL_MAX, DBL_MIN, 0.1, -2.0 / 3.0, 1e300};
  for (int i = 0; i < 9; ++i) m.V(i / 3, i % 3) = specials[i];
  m.F = boundary_faces(m.T);
  for (Eigen::Index f = 0; f < m.F.rows(); ++f) m.face_refs.push_back(static_cast<int>((f * 7919) % 5) - 2);
  return m;
}


void check_same(const TetMesh& back, const TetMesh& mesh) {
  CHECK(test::same_bits(back.V, mesh.V));
  CHECK(back.T == mesh.T);
  CHECK(back.F == mesh.F);
  CHECK(back.face_refs == mesh.face_refs);
}

} // namespace

TEST_CASE("format_mesh: every format round trips coordinates bit for bit") {
  const TetMesh mesh = awkward_mesh();
  REQUIRE(std::signbit(mesh.V(0, 1)));
  const std::string dir = test::temp_dir();
  for (const test::Target& target : test::kTargets) {
    CAPTURE(target.name);
    const std::string path = dir + "/awkward_" + std::to_string(&target - test::kTargets) + target.ext;
    write_tet_mesh(path, mesh, target.options);
    check_same(read_tet_mesh(path), mesh);
  }
}

TEST_CASE("format_mesh: gmsh writer honours version and encoding") {
  const TetMesh mesh = test::cube_mesh(1);
  const std::string dir = test::temp_dir();
  for (const test::Target& target : test::kTargets) {
    if (std::string(target.ext) != ".msh") continue;
    CAPTURE(target.name);
    const std::string path = dir + "/v.msh";
    write_tet_mesh(path, mesh, target.options);
    const std::string bytes = test::read_bytes(path);
    const std::string header = std::string("$MeshFormat\n") + (target.options.gmsh_v22 ? "2.2" : "4.1") + " " +
                               (target.options.gmsh_binary ? "1" : "0") + " 8\n";
    CHECK(bytes.substr(0, header.size()) == header);
  }
}

TEST_CASE("format_mesh: stream overloads round trip text and binary formats") {
  const TetMesh mesh = awkward_mesh();
  const std::pair<TetFormat, WriteOptions> cases[] = {{TetFormat::medit, {}},
                                                      {TetFormat::gmsh, {false, true}},
                                                      {TetFormat::gmsh, {true, false}},
                                                      {TetFormat::vtk, {}}};
  for (const auto& [format, options] : cases) {
    std::ostringstream out;
    write_tet_mesh(out, mesh, format, options);
    std::istringstream in(out.str());
    check_same(read_tet_mesh(in, format, "<memory>"), mesh);
  }
  std::ostringstream out;
  CHECK_THROWS_AS(write_tet_mesh(out, mesh, TetFormat::tetgen), InvalidInput);
}

TEST_CASE("format_mesh: medit output is the documented layout") {
  TetMesh mesh = test::random_tet(3);
  mesh.V(0, 0) = 0.1;
  std::ostringstream out;
  write_tet_mesh(out, mesh, TetFormat::medit);
  const std::string text = out.str();
  CHECK(text.rfind("MeshVersionFormatted 2\nDimension 3\n\nVertices\n4\n0.10000000000000001 ", 0) == 0);
  CHECK(text.find("\nTetrahedra\n1\n1 2 3 4 0\n\nEnd\n") != std::string::npos);
}

TEST_CASE("format_mesh: extensions pick the format") {
  CHECK(tet_format_of("a/b.MESH") == TetFormat::medit);
  CHECK(tet_format_of("x.msh") == TetFormat::gmsh);
  CHECK(tet_format_of("x.vtk") == TetFormat::vtk);
  CHECK(tet_format_of("x.1.ele") == TetFormat::tetgen);
  CHECK(tet_format_of("x.node") == TetFormat::tetgen);
  CHECK_THROWS_AS((void)tet_format_of("x.ply"), InvalidInput);
  CHECK_THROWS_AS((void)tet_format_of("dir.d/noext"), InvalidInput);
  CHECK(is_surface_path("s.OBJ"));
  CHECK(is_surface_path("s.stl"));
  CHECK_FALSE(is_surface_path("s.mesh"));
}

TEST_CASE("format_mesh: writers refuse broken meshes and leave no file") {
  const std::string dir = test::temp_dir();
  TetMesh bad = test::random_tet(1);
  bad.T(0, 2) = 4;
  CHECK_THROWS_AS(write_tet_mesh(dir + "/bad.mesh", bad), InvalidInput);
  TetMesh nan = test::random_tet(1);
  nan.V(1, 1) = std::nan("");
  CHECK_THROWS_AS(write_tet_mesh(dir + "/nan.msh", nan), InvalidInput);
  TetMesh refs = test::cube_mesh(1);
  refs.F = boundary_faces(refs.T);
  refs.face_refs = {1, 2};
  CHECK_THROWS_AS(write_tet_mesh(dir + "/refs.vtk", refs), InvalidInput);
  CHECK(std::filesystem::is_empty(dir));
}

TEST_CASE("format_mesh: missing files are io errors") {
  const std::string dir = test::temp_dir();
  CHECK_THROWS_AS((void)read_tet_mesh(dir + "/absent.mesh"), IoError);
  CHECK_THROWS_AS((void)read_tet_mesh(dir + "/absent.ele"), IoError);
  CHECK_THROWS_AS((void)read_surface(dir + "/absent.off"), IoError);
  CHECK_THROWS_AS(write_tet_mesh(dir + "/no/such/dir/x.mesh", test::cube_mesh(1)), IoError);
}

TEST_CASE("format_mesh: tetgen writes a face file only with triangles") {
  const std::string dir = test::temp_dir();
  TetMesh mesh = test::cube_mesh(1);
  mesh.F = boundary_faces(mesh.T);
  mesh.face_refs.assign(static_cast<size_t>(mesh.F.rows()), 3);
  write_tet_mesh(dir + "/m.ele", mesh);
  CHECK(std::filesystem::exists(dir + "/m.face"));
  CHECK(read_tet_mesh(dir + "/m.node").face_refs == mesh.face_refs);
  mesh.F.resize(0, 3);
  mesh.face_refs.clear();
  write_tet_mesh(dir + "/m.node", mesh);
  CHECK_FALSE(std::filesystem::exists(dir + "/m.face"));
  CHECK(read_tet_mesh(dir + "/m.ele").F.rows() == 0);
}
