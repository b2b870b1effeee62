// SPDX-License-Identifier: GPL-3.0-or-later
// Readers on hand-written files in the shapes other programs write: Gmsh entities, sparse node
// tags, parametric nodes, skipped element types and sections; VTK 5.1 layout; Medit sections
// we skip; TetGen attributes; OBJ groups and index forms; OFF header variants; STL merging.
#include "mesh_test_util.hpp"

#include <dihedra/core/errors.hpp>
#include <dihedra/format/mesh_io.hpp>

#include <cstdint>
#include <sstream>

using namespace dihedra;
using namespace dihedra::format;

namespace {

// The mesh every tet sample below encodes: 5 vertices, 2 tets, 1 or 2 triangles.
const double kV[5][3] = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {1, 1, 1}};
TetIndices expected_tets() {
  TetIndices T(2, 4);
  T << 0, 1, 2, 4, 1, 2, 4, 3;
  return T;
}
void check_vertices(const TetMesh& m) {
  REQUIRE(m.V.rows() == 5);
  for (int v = 0; v < 5; ++v)
    for (int c = 0; c < 3; ++c) CHECK(m.V(v, c) == kV[v][c]);
}

TetMesh read_text(const std::string& name, const std::string& text) {
  const std::string path = test::temp_dir() + "/" + name;
  test::write_file(path, text);
  return read_tet_mesh(path);
}

TriangleMesh read_surface_text(const std::string& name, const std::string& text) {
  const std::string path = test::temp_dir() + "/" + name;
  test::write_file(path, text);
  return read_surface(path);
}

/// Little-endian byte string for hand-made binary files.
struct Bytes {
  std::string s;
  Bytes& text(const std::string& t) { s += t; return *this; }
  template <class T> Bytes& put(std::initializer_list<T> values) {
    for (T v : values) s.append(reinterpret_cast<const char*>(&v), sizeof v);
    return *this;
  }
};

const char* kGmsh41 = R"($MeshFormat
4.1 0 8
$EndMeshFormat
$PhysicalNames
2
2 7 "skin"
3 9 "body"
$EndPhysicalNames
$Entities
1 0 2 1
1 0 0 0 0
5 0 0 0 1 1 1 1 7 0
6 0 0 0 1 1 1 0 0
3 0 0 0 1 1 1 1 9 2 5 6
$EndEntities
$Nodes
3 5 10 50
0 1 0 1
40
0 0 0
2 5 1 2
30
10
1 0 0 0.5 0.5
0 1 0 0.25 0.75
3 3 0 2
50
20
0 0 1
1 1 1
$EndNodes
$Elements
4 5 1 5
0 1 15 1
1 40
2 5 2 1
2 40 30 10
2 6 2 1
3 40 10 20
3 3 4 2
4 40 30 10 20
5 30 10 20 50
$EndElements
$NodeData
1
"u"
$EndNodeData
)";

} // namespace

TEST_CASE("format_mesh: gmsh 4.1 ascii with entities and sparse tags") {
  const TetMesh m = read_text("g41.msh", kGmsh41);
  check_vertices(m);
  CHECK(m.T == expected_tets());
  REQUIRE(m.F.rows() == 2);
  CHECK(m.F.row(0) == Eigen::RowVector3i(0, 1, 2));
  CHECK(m.F.row(1) == Eigen::RowVector3i(0, 2, 4));
  // Surface 5 has physical tag 7; surface 6 has none, so its entity tag is the ref.
  CHECK(m.face_refs == std::vector<int>{7, 6});
}

TEST_CASE("format_mesh: gmsh 4.1 binary with entities and a skipped section") {
  Bytes b;
  b.text("$MeshFormat\n4.1 1 8\n").put<int32_t>({1}).text("\n$EndMeshFormat\n");
  b.text("$Entities\n").put<uint64_t>({1, 0, 2, 1});
  b.put<int32_t>({1}).put<double>({0, 0, 0}).put<uint64_t>({0});
  b.put<int32_t>({5}).put<double>({0, 0, 0, 1, 1, 1}).put<uint64_t>({1}).put<int32_t>({7}).put<uint64_t>({0});
  b.put<int32_t>({6}).put<double>({0, 0, 0, 1, 1, 1}).put<uint64_t>({0}).put<uint64_t>({0});
  b.put<int32_t>({3}).put<double>({0, 0, 0, 1, 1, 1}).put<uint64_t>({1}).put<int32_t>({9}).put<uint64_t>({2}).put<int32_t>({5, 6});
  b.text("\n$EndEntities\n");
  b.text("$Junk\n").text(std::string("\0\n$End\n$EndJ\xff", 12)).text("\n$EndJunk\n");
  b.text("$Nodes\n").put<uint64_t>({3, 5, 10, 50});
  b.put<int32_t>({0, 1, 0}).put<uint64_t>({1, 40}).put<double>({0, 0, 0});
  b.put<int32_t>({2, 5, 1}).put<uint64_t>({2, 30, 10}).put<double>({1, 0, 0, 0.5, 0.5, 0, 1, 0, 0.25, 0.75});
  b.put<int32_t>({3, 3, 0}).put<uint64_t>({2, 50, 20}).put<double>({0, 0, 1, 1, 1, 1});
  b.text("\n$EndNodes\n");
  b.text("$Elements\n").put<uint64_t>({4, 5, 1, 5});
  b.put<int32_t>({1, 1, 1}).put<uint64_t>({1, 1, 40, 30});
  b.put<int32_t>({2, 5, 2}).put<uint64_t>({1, 2, 40, 30, 10});
  b.put<int32_t>({2, 6, 2}).put<uint64_t>({1, 3, 40, 10, 20});
  b.put<int32_t>({3, 3, 4}).put<uint64_t>({2, 4, 40, 30, 10, 20, 5, 30, 10, 20, 50});
  b.text("\n$EndElements\n");

  const TetMesh m = read_text("g41b.msh", b.s);
  check_vertices(m);
  CHECK(m.T == expected_tets());
  CHECK(m.face_refs == std::vector<int>{7, 6});

  SUBCASE("every truncation is a format error with a position") {
    const std::string dir = test::temp_dir();
    for (size_t n = 0; n + 1 < b.s.size(); ++n) {
      CAPTURE(n);
      test::write_file(dir + "/cut.msh", b.s.substr(0, n));
      try {
        (void)read_tet_mesh(dir + "/cut.msh");
        FAIL("a truncated file was accepted");
      } catch (const FormatError& e) {
        const std::string what = e.what();
        CHECK(what.find("cut.msh: ") != std::string::npos);
        CHECK((what.find("byte offset ") != std::string::npos || what.find("line ") != std::string::npos));
      }
    }
  }
  SUBCASE("big-endian marker is refused") {
    std::string swapped = b.s;
    const size_t at = swapped.find("4.1 1 8\n") + 8;
    swapped.replace(at, 4, std::string("\0\0\0\1", 4));
    CHECK_THROWS_WITH_AS((void)read_text("be.msh", swapped), doctest::Contains("big-endian"), FormatError);
  }
}

TEST_CASE("format_mesh: gmsh 2.2 ascii with tags and skipped elements") {
  const TetMesh m = read_text("g22.msh", R"($MeshFormat
2.2 0 8
$EndMeshFormat
$PhysicalNames
1
3 9 "body"
$EndPhysicalNames
$Nodes
5
40 0 0 0
30 1 0 0
10 0 1 0
50 0 0 1
20 1 1 1
$EndNodes
$Elements
6
1 15 2 0 1 40
2 1 2 0 1 40 30
3 2 2 7 5 40 30 10
4 2 0 40 10 20
5 4 2 9 3 40 30 10 20
6 4 3 9 3 0 30 10 20 50
$EndElements
)");
  check_vertices(m);
  CHECK(m.T == expected_tets());
  CHECK(m.face_refs == std::vector<int>{7, 0});
}

TEST_CASE("format_mesh: gmsh 2.2 binary with two blocks") {
  Bytes b;
  b.text("$MeshFormat\n2.2 1 8\n").put<int32_t>({1}).text("\n$EndMeshFormat\n$Nodes\n5\n");
  const int tags[5] = {40, 30, 10, 50, 20};
  for (int v = 0; v < 5; ++v) b.put<int32_t>({tags[v]}).put<double>({kV[v][0], kV[v][1], kV[v][2]});
  b.text("\n$EndNodes\n$Elements\n4\n");
  b.put<int32_t>({1, 1, 2}).put<int32_t>({1, 0, 1, 40, 30});                      // a line, skipped
  b.put<int32_t>({4, 2, 2}).put<int32_t>({5, 9, 3, 40, 30, 10, 20, 6, 9, 3, 30, 10, 20, 50});
  b.put<int32_t>({2, 1, 1}).put<int32_t>({3, 7, 40, 30, 10});
  b.text("\n$EndElements\n");
  const TetMesh m = read_text("g22b.msh", b.s);
  check_vertices(m);
  CHECK(m.T == expected_tets());
  CHECK(m.face_refs == std::vector<int>{7});
  const std::string dir = test::temp_dir();
  for (size_t n = 0; n + 1 < b.s.size(); n += 3) {
    CAPTURE(n);
    test::write_file(dir + "/cut.msh", b.s.substr(0, n));
    CHECK_THROWS_AS((void)read_tet_mesh(dir + "/cut.msh"), FormatError);
  }
}

TEST_CASE("format_mesh: vtk 5.1 offsets layout with mixed cells") {
  const TetMesh m = read_text("v51.vtk", R"(# vtk DataFile Version 5.1
vtk output
ASCII
DATASET UNSTRUCTURED_GRID
FIELD FieldData 1
TIME 1 1 double
0.5
POINTS 5 float
0 0 0 1 0 0 0 1 0
0 0 1 1 1 1
METADATA
INFORMATION 0

CELLS 6 14
OFFSETS vtktypeint64
0 1 3 6 10 14
CONNECTIVITY vtktypeint64
0 0 1 0 1 2 0 1 2 4
1 2 4 3
CELL_TYPES 5
1
3
5
10
10

POINT_DATA 5
SCALARS s float 1
LOOKUP_TABLE default
1 2 3 4 5
)");
  check_vertices(m);
  CHECK(m.T == expected_tets());
  REQUIRE(m.F.rows() == 1);
  CHECK(m.F.row(0) == Eigen::RowVector3i(0, 1, 2));
}

TEST_CASE("format_mesh: vtk classic layout keeps triangle refs") {
  const TetMesh m = read_text("vc.vtk", R"(# vtk DataFile Version 2.0
t
ASCII
DATASET UNSTRUCTURED_GRID
POINTS 5 double
0 0 0
1 0 0
0 1 0
0 0 1
1 1 1
CELLS 4 17
4 0 1 2 4
2 0 1
4 1 2 4 3
3 0 1 2
CELL_TYPES 4
10 3 10 5
CELL_DATA 4
SCALARS ref int 1
LOOKUP_TABLE default
0 0 0 12
)");
  check_vertices(m);
  CHECK(m.T == expected_tets());
  CHECK(m.face_refs == std::vector<int>{12});
}

TEST_CASE("format_mesh: medit skips unknown sections and accepts variants") {
  std::string text = R"(# written by hand
meshversionformatted 1
dimension
3
VERTICES 5
0 0 0 1
1 0 0 1
0 1 0 1

0 0 1 2   # trailing comment
1 1 1 2
Edges
2
1 2 0
2 3 0
Corners 1
1
Triangles
1
1 2 3 7
Tetrahedra
2
1 2 3 5 1
2 3 5 4 1
RequiredVertices
1
2
)";
  // CRLF line endings, as Windows tools leave them; no End keyword.
  std::string crlf;
  for (char c : text) crlf += c == '\n' ? std::string("\r\n") : std::string(1, c);
  const TetMesh m = read_text("v.mesh", crlf);
  check_vertices(m);
  CHECK(m.T == expected_tets());
  CHECK(m.face_refs == std::vector<int>{7});
}

TEST_CASE("format_mesh: medit elements before vertices are checked at the end") {
  const std::string ok = "MeshVersionFormatted 2\nDimension 3\nTetrahedra\n1\n1 2 3 4 0\nVertices\n4\n"
                         "0 0 0 0\n1 0 0 0\n0 1 0 0\n0 0 1 0\nEnd\n";
  CHECK(read_text("late.mesh", ok).T.row(0) == Eigen::RowVector4i(0, 1, 2, 3));
  std::string bad = ok;
  bad.replace(bad.find("1 2 3 4 0"), 9, "1 2 3 5 0");
  CHECK_THROWS_WITH_AS((void)read_text("late_bad.mesh", bad),
                       doctest::Contains("late_bad.mesh: line 5: tetrahedron 1: vertex index 5 out of range"), FormatError);
}

TEST_CASE("format_mesh: tetgen 1-based with attributes and markers") {
  const std::string dir = test::temp_dir();
  test::write_file(dir + "/k.node", "# nodes\n5 3 1 1\n1 0 0 0 0.5 1\n2 1 0 0 0.5 1\n3 0 1 0 0.5 0\n"
                                    "4 0 0 1 0.5 0\n5 1 1 1 0.5 1\n");
  test::write_file(dir + "/k.ele", "2 4 1\n1 1 2 3 5 1\n2 2 3 5 4 1\n# Generated by hand\n");
  for (const char* path : {"/k.node", "/k.ele"}) {
    const TetMesh m = read_tet_mesh(dir + path);
    check_vertices(m);
    CHECK(m.T == expected_tets());
    CHECK(m.F.rows() == 0);
  }
  CHECK_THROWS_AS((void)read_tet_mesh(dir + "/missing.node"), IoError);
}

TEST_CASE("format_mesh: obj groups index forms and polygons") {
  const TriangleMesh s = read_surface_text("g.obj", R"(# header
mtllib x.mtl
v 0 0 0
v 1 0 0
v 0 1 0
v 1 1 0 1.0
vt 0 0
vn 0 0 1
f 1 2 3
g top
usemtl red
f 2/1 4/1 3/1
o other
f -4//1 -3//1 -1//1
g top
s off
f 1/1/1 2/1/1 4/1/1 3/1/1
)");
  REQUIRE(s.V.rows() == 4);
  TriIndices F(5, 3);
  F << 0, 1, 2, 1, 3, 2, 0, 1, 3, 0, 1, 3, 0, 3, 2;
  CHECK(s.F == F);
  // Faces before any group form the first label; "top" reappears with its first label.
  CHECK(s.labels == std::vector<int>{0, 1, 2, 1, 1});
  CHECK(s.label_names == std::vector<std::string>{"", "top", "other"});  // by label; "" = before any group
  CHECK(read_surface_text("nogroup.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n").labels.empty());
}

TEST_CASE("format_mesh: off header variants and polygons") {
  const char* tetra = "0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n";
  const TriangleMesh a = read_surface_text("a.off", std::string("OFF 4 4 6\n# comment\n") + tetra);
  CHECK(a.F.rows() == 4);
  CHECK(test::is_closed(a.F));
  const TriangleMesh b = read_surface_text("b.off", std::string("OFF\n\n# c\n4 4 0\n") + tetra);
  CHECK(b.F == a.F);
  const TriangleMesh c = read_surface_text("c.off", std::string("4 4 6\n") + tetra);
  CHECK(c.F == a.F);
  const TriangleMesh d = read_surface_text("d.off", "COFF\n5 1 0\n0 0 0 255 0 0 255\n1 0 0 1 1 1 1\n1 1 0 0 0 0 0\n"
                                                    "0.5 2 0 0 0 0 0\n0 1 0 0 0 0 0\n5 0 1 2 3 4 200 10 10\n");
  TriIndices F(3, 3);
  F << 0, 1, 2, 0, 2, 3, 0, 3, 4;
  CHECK(d.F == F);
  CHECK(d.V(3, 0) == 0.5);
}

TEST_CASE("format_mesh: stl ascii and binary merge vertices exactly") {
  const std::string ascii = R"(solid tetra
facet normal 0 0 -1
 outer loop
  vertex 0 0 0
  vertex 0 1 0
  vertex 1 0 0
 endloop
endfacet
facet normal 0 -1 0
 outer loop
  vertex -0 0 0
  vertex 1 0 0
  vertex 0 0 1
 endloop
endfacet
facet normal -1 0 0
 outer loop
  vertex 0 0 0
  vertex 0 0 1
  vertex 0 1 0
 endloop
endfacet
facet normal 1 1 1
 outer loop
  vertex 1 0 0
  vertex 0 1 0
  vertex 0 0 1
 endloop
endfacet
endsolid tetra
)";
  const TriangleMesh a = read_surface_text("a.stl", ascii);
  CHECK(a.V.rows() == 4);
  CHECK(a.F.rows() == 4);
  CHECK(test::is_closed(a.F));
  CHECK_FALSE(std::signbit(a.V(0, 0)));

  // The same facets in binary, behind a header that starts with "solid" (many exporters do).
  Bytes b;
  b.text("solid but binary").text(std::string(64, ' ')).put<uint32_t>({4});
  for (Eigen::Index f = 0; f < 4; ++f) {
    b.put<float>({0, 0, 0});
    for (int c = 0; c < 3; ++c) {
      const auto p = a.V.row(a.F(f, c));
      b.put<float>({static_cast<float>(p[0]), static_cast<float>(p[1]), static_cast<float>(p[2])});
    }
    b.put<uint16_t>({0});
  }
  const TriangleMesh s = read_surface_text("b.stl", b.s);
  CHECK(s.V == a.V);
  CHECK(s.F == a.F);
}
