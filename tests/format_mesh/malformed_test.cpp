// SPDX-License-Identifier: GPL-3.0-or-later
// Broken files: every reader answers with a FormatError naming the file and a line or byte
// offset, and never crashes or hangs (random corruptions included).
#include "mesh_test_util.hpp"

#include <dihedra/core/errors.hpp>
#include <dihedra/format/mesh_io.hpp>

#include <random>
#include <sstream>

using namespace dihedra;
using namespace dihedra::format;

namespace {

struct Case {
  const char* what;
  std::string text;
  const char* expect; // a piece of the message
};

/// `base` with the first occurrence of `from` replaced by `to` (REQUIREd to exist).
std::string edit(const std::string& base, const std::string& from, const std::string& to) {
  const size_t at = base.find(from);
  REQUIRE_MESSAGE(at != std::string::npos, from);
  std::string out = base;
  out.replace(at, from.size(), to);
  return out;
}

/// The first half of `s`, cut after a complete line.
std::string half(const std::string& s) { return s.substr(0, s.rfind('\n', s.size() / 2) + 1); }

/// Reads `text` saved as `file` (plus `companion` files) and checks the error message.
void expect_format_error(const std::string& file, const Case& c, bool surface,
                         const std::vector<std::pair<std::string, std::string>>& companions = {}) {
  CAPTURE(file);
  const std::string what = c.what;
  CAPTURE(what);
  const std::string dir = test::temp_dir();
  for (const auto& [name, text] : companions) test::write_file(dir + "/" + name, text);
  test::write_file(dir + "/" + file, c.text);
  try {
    if (surface) (void)read_surface(dir + "/" + file);
    else (void)read_tet_mesh(dir + "/" + file);
    FAIL("no error");
  } catch (const FormatError& e) {
    const std::string msg = e.what();
    CAPTURE(msg);
    CHECK(msg.find(file + ": ") != std::string::npos);
    CHECK((msg.find(": line ") != std::string::npos || msg.find(": byte offset ") != std::string::npos));
    // `expect` may list alternatives separated by '|'.
    bool found = false;
    std::string_view alternatives = c.expect;
    for (size_t start = 0;;) {
      const size_t bar = alternatives.find('|', start);
      found = found || msg.find(alternatives.substr(start, bar - start)) != std::string::npos;
      if (bar == std::string_view::npos) break;
      start = bar + 1;
    }
    CHECK(found);
  }
}

const std::string kMedit = "MeshVersionFormatted 2\nDimension 3\nVertices\n4\n0 0 0 1\n1 0 0 1\n0 1 0 1\n0 0 1 1\n"
                           "Tetrahedra\n1\n1 2 3 4 0\nEnd\n";
const std::string kGmsh41Tet = "$MeshFormat\n4.1 0 8\n$EndMeshFormat\n$Nodes\n1 4 1 4\n3 1 0 4\n1\n2\n3\n4\n"
                            "0 0 0\n1 0 0\n0 1 0\n0 0 1\n$EndNodes\n$Elements\n1 1 1 1\n3 1 4 1\n1 1 2 3 4\n$EndElements\n";
const std::string kGmsh22Tet = "$MeshFormat\n2.2 0 8\n$EndMeshFormat\n$Nodes\n4\n1 0 0 0\n2 1 0 0\n3 0 1 0\n4 0 0 1\n"
                            "$EndNodes\n$Elements\n1\n1 4 2 1 1 1 2 3 4\n$EndElements\n";
const std::string kVtk = "# vtk DataFile Version 3.0\nt\nASCII\nDATASET UNSTRUCTURED_GRID\nPOINTS 4 double\n"
                         "0 0 0\n1 0 0\n0 1 0\n0 0 1\nCELLS 1 5\n4 0 1 2 3\nCELL_TYPES 1\n10\n";
const std::string kNode = "4 3 0 0\n0 0 0 0\n1 1 0 0\n2 0 1 0\n3 0 0 1\n";
const std::string kEle = "1 4 0\n0 0 1 2 3\n";
const std::string kObj = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n";
const std::string kOff = "OFF\n4 4 6\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n";
const std::string kStl = "solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\n"
                         "endloop\nendfacet\nendsolid t\n";

} // namespace

TEST_CASE("format_mesh: the valid bases of the malformed table read") {
  const std::string dir = test::temp_dir();
  const std::pair<const char*, const std::string*> files[] = {{"m.mesh", &kMedit}, {"a.msh", &kGmsh41Tet},
                                                              {"b.msh", &kGmsh22Tet}, {"v.vtk", &kVtk}};
  for (const auto& [name, text] : files) {
    test::write_file(dir + "/" + name, *text);
    const TetMesh m = read_tet_mesh(dir + "/" + name);
    CHECK(m.V.rows() == 4);
    CHECK(m.T.rows() == 1);
  }
  test::write_file(dir + "/t.node", kNode);
  test::write_file(dir + "/t.ele", kEle);
  CHECK(read_tet_mesh(dir + "/t.ele").T.rows() == 1);
  for (const auto& [name, text] : {std::pair{"s.obj", kObj}, {"s.off", kOff}, {"s.stl", kStl}}) {
    test::write_file(dir + "/" + name, text);
    CHECK(read_surface(dir + "/" + name).F.rows() > 0);
  }
}

TEST_CASE("format_mesh: malformed medit") {
  const Case cases[] = {
      {"empty", "", "no Vertices"},
      {"truncated", half(kMedit), "unexpected end of file|cannot fit"},
      {"bad keyword", edit(kMedit, "Tetrahedra", "@etrahedra"), "expected a keyword"},
      {"unsupported dimension", edit(kMedit, "Dimension 3", "Dimension 2"), "Dimension 2"},
      {"index out of range", edit(kMedit, "1 2 3 4 0", "1 2 3 5 0"), "tetrahedron 1: vertex index 5 out of range 1..4"},
      {"index zero", edit(kMedit, "1 2 3 4 0", "0 2 3 4 0"), "out of range"},
      {"too few numbers", edit(kMedit, "1 2 3 4 0", "1 2 3"), "line 11: expected 5 numbers for a tetrahedron, got 3"},
      {"non-numeric", edit(kMedit, "1 0 0 1", "1 zero 0 1"), "line 6: expected a number"},
      {"nan", edit(kMedit, "1 0 0 1", "nan 0 0 1"), "non-finite"},
      {"inf", edit(kMedit, "1 0 0 1", "1 -inf 0 1"), "non-finite"},
      {"overflow", edit(kMedit, "1 0 0 1", "1e999 0 0 1"), "not a representable number"},
      {"absurd count", edit(kMedit, "Vertices\n4", "Vertices\n1000000000000000"), "vertex count 1000000000000000"},
      {"count beyond the file", edit(kMedit, "Vertices\n4", "Vertices\n400000"), "cannot fit"},
      {"negative count", edit(kMedit, "Vertices\n4", "Vertices\n-4"), "non-negative"},
      {"no tets", edit(kMedit, "Tetrahedra\n1\n1 2 3 4 0\n", ""), "no tetrahedra"},
  };
  for (const Case& c : cases) expect_format_error("bar.mesh", c, false);
}

TEST_CASE("format_mesh: malformed gmsh ascii") {
  const Case cases41[] = {
      {"empty", "", "line 1: empty file"},
      {"truncated", half(kGmsh41Tet), "unexpected end of file|cannot fit"},
      {"bad header", edit(kGmsh41Tet, "$MeshFormat", "$MeshFormal"), "expected $MeshFormat"},
      {"unknown version", edit(kGmsh41Tet, "4.1 0 8", "5.0 0 8"), "unsupported MSH version '5.0'"},
      {"version 4.0", edit(kGmsh41Tet, "4.1 0 8", "4 0 8"), "MSH version 4 is not supported"},
      {"index out of range", edit(kGmsh41Tet, "1 1 2 3 4", "1 1 2 3 9"), "tetrahedron 1: unknown node tag 9"},
      {"too few numbers", edit(kGmsh41Tet, "1 1 2 3 4", "1 1 2 3"), "expected 5 numbers for a tetrahedron, got 4"},
      {"non-numeric", edit(kGmsh41Tet, "1 0 0\n", "1 O 0\n"), "expected a number"},
      {"nan", edit(kGmsh41Tet, "1 0 0\n", "NaN 0 0\n"), "non-finite"},
      {"absurd count", edit(kGmsh41Tet, "1 4 1 4", "1 1000000000000000 1 4"), "node count 1000000000000000"},
      {"block beyond header", edit(kGmsh41Tet, "3 1 0 4", "3 1 0 5"), "beyond the 4 announced"},
      {"duplicate node tag", edit(kGmsh41Tet, "1\n2\n3\n4\n", "1\n2\n3\n3\n"), "node tag 3 is defined twice"},
      {"missing end", edit(kGmsh41Tet, "$EndNodes", "$EndNode"), "expected $EndNodes"},
      {"unterminated section", kGmsh41Tet + "$Comments\nabc\n", "has no $EndComments"},
  };
  for (const Case& c : cases41) expect_format_error("bar.msh", c, false);
  const Case cases22[] = {
      {"truncated", half(kGmsh22Tet), "unexpected end of file|cannot fit"},
      {"index out of range", edit(kGmsh22Tet, "1 2 3 4\n$End", "1 2 3 7\n$End"), "unknown node tag 7"},
      {"too few numbers", edit(kGmsh22Tet, "1 2 3 4\n$End", "1 2 3\n$End"), "expected 9 numbers for a tetrahedron with 2 tags, got 8"},
      {"non-numeric", edit(kGmsh22Tet, "2 1 0 0", "2 1 0 x"), "expected a number"},
      {"inf", edit(kGmsh22Tet, "2 1 0 0", "2 inf 0 0"), "non-finite"},
      {"absurd count", edit(kGmsh22Tet, "$Nodes\n4", "$Nodes\n1000000000000000"), "node count"},
      {"elements before nodes", "$MeshFormat\n2.2 0 8\n$EndMeshFormat\n$Elements\n0\n$EndElements\n", "$Elements before $Nodes"},
  };
  for (const Case& c : cases22) expect_format_error("bar.msh", c, false);
}

TEST_CASE("format_mesh: malformed gmsh binary") {
  const TetMesh mesh = test::cube_mesh(1);
  for (const bool v22 : {false, true}) {
    CAPTURE(v22);
    std::ostringstream out;
    write_tet_mesh(out, mesh, TetFormat::gmsh, {v22, true});
    const std::string good = out.str();
    const size_t data = good.find("$Nodes\n") + 7;
    const Case cases[] = {
        {"truncated in the nodes", good.substr(0, data + 40), "truncated"},
        {"truncated in the elements", good.substr(0, good.find("$Elements\n") + 30), "truncated"},
        {"bad marker", edit(good, std::string("\1\0\0\0", 4), std::string("\7\0\0\0", 4)), "bad endianness marker 7"},
        {"bad data size", edit(good, v22 ? "2.2 1 8" : "4.1 1 8", v22 ? "2.2 1 4" : "4.1 1 2"), "data-size"},
    };
    for (const Case& c : cases) expect_format_error("bar.msh", c, false);
    // Several cut points: each one is an error with a position (the helper checks that).
    for (const size_t cut : {size_t{0}, size_t{25}, data, data + 3, good.size() / 2, good.size() - 20, good.size() - 2})
      expect_format_error("cut.msh", {"cut", good.substr(0, cut), ""}, false);
    // A node tag past the node count in the element data.
    std::string bad = good;
    const size_t elements = bad.find("$Elements\n") + 10;
    const size_t node_field = v22 ? elements + bad.substr(elements).find('\n') + 1 + 12 + 4 * 3 + 4
                                  : elements + 32 + 20 + 8 + 8 * 2;
    const int64_t huge = 999;
    bad.replace(node_field, v22 ? 4 : 8, std::string(reinterpret_cast<const char*>(&huge), v22 ? 4 : 8));
    expect_format_error("bar.msh", {"index out of range", bad, "unknown node tag 999"}, false);
  }
}

TEST_CASE("format_mesh: malformed vtk") {
  const Case cases[] = {
      {"empty", "", "empty file"},
      {"truncated", kVtk.substr(0, kVtk.find("0 1 0\n")), "unexpected end of file: got 2 of 4 points"},
      {"bad header", edit(kVtk, "# vtk DataFile", "# vtk DataFyle"), "not a legacy VTK file"},
      {"bad version", edit(kVtk, "Version 3.0", "Version x"), "unsupported VTK version"},
      {"binary", edit(kVtk, "ASCII", "BINARY"), "binary legacy VTK is not supported"},
      {"polydata", edit(kVtk, "UNSTRUCTURED_GRID", "POLYDATA"), "unsupported dataset 'POLYDATA'"},
      {"bad keyword", edit(kVtk, "CELL_TYPES", "CELL_TYPOS"), "unexpected keyword 'CELL_TYPOS'"},
      {"index out of range", edit(kVtk, "4 0 1 2 3", "4 0 1 2 4"), "cell 0: point index 4 out of range 0..3"},
      {"too few numbers", edit(kVtk, "4 0 1 2 3", "4 0 1 2"), "expected an integer for point index, got 'CELL_TYPES'"},
      {"non-numeric", edit(kVtk, "1 0 0\n", "1 a 0\n"), "expected a number"},
      {"nan", edit(kVtk, "1 0 0\n", "1 0 nan\n"), "non-finite"},
      {"absurd count", edit(kVtk, "POINTS 4", "POINTS 1000000000000000"), "point count 1000000000000000"},
      {"cell list mismatch", edit(kVtk, "CELLS 1 5", "CELLS 1 6"), "CELLS announced 6 integers"},
      {"types mismatch", edit(kVtk, "CELL_TYPES 1\n10", "CELL_TYPES 2\n10 10"), "CELL_TYPES has 2 entries for 1 cells"},
      {"tet with 3 points", edit(edit(kVtk, "4 0 1 2 3", "3 0 1 2"), "CELLS 1 5", "CELLS 1 4"), "has 3 points"},
  };
  for (const Case& c : cases) expect_format_error("bar.vtk", c, false);
}

TEST_CASE("format_mesh: malformed tetgen") {
  const Case node_cases[] = {
      {"empty", "", "empty file"},
      {"truncated", half(kNode), "unexpected end of file|cannot fit"},
      {"bad header", edit(kNode, "4 3 0 0", "4 2 0 0"), "unsupported dimension 2"},
      {"bad numbering", edit(kNode, "\n2 0 1 0", "\n7 0 1 0"), "expected point number 2, got 7"},
      {"first number", edit(kNode, "\n0 0 0 0", "\n5 0 0 0"), "first point number must be 0 or 1"},
      {"too few numbers", edit(kNode, "1 1 0 0", "1 1 0"), "expected 4 numbers for a point, got 3"},
      {"non-numeric", edit(kNode, "1 1 0 0", "1 1 y 0"), "expected a number"},
      {"nan", edit(kNode, "1 1 0 0", "1 1 0 nan"), "non-finite"},
      {"absurd count", edit(kNode, "4 3 0 0", "1000000000000000 3 0 0"), "point count"},
  };
  for (const Case& c : node_cases) expect_format_error("bar.node", c, false, {{"bar.ele", kEle}});
  const Case ele_cases[] = {
      {"empty", "", "empty file"},
      {"truncated", "2 4 0\n0 0 1 2 3\n# a comment that pads the file\n", "unexpected end of file: got 1 of 2"},
      {"bad header", "1 6 0\n0 0 1 2 3\n", "nodes per tetrahedron must be 4 or 10"},
      {"index out of range", "1 4 0\n0 0 1 2 4\n", "tetrahedron 0: vertex index 4 out of range 0..3"},
      {"too few numbers", "1 4 0\n0 0 1 2\n", "expected 5 numbers for a tetrahedron, got 4"},
      {"non-numeric", "1 4 0\n0 0 1 2 three\n", "expected an integer"},
      {"absurd count", "1000000000000000 4 0\n0 0 1 2 3\n", "tetrahedron count"},
  };
  for (const Case& c : ele_cases) expect_format_error("bar.ele", c, false, {{"bar.node", kNode}});
}

TEST_CASE("format_mesh: malformed surfaces") {
  const Case obj[] = {
      {"empty", "", "line 1: no faces"},
      {"truncated", kObj.substr(0, 28), "line 4: expected 3 coordinates for a vertex"},
      {"index out of range", edit(kObj, "f 2 3 4", "f 2 3 5"), "line 8: face vertex 5 out of range"},
      {"index zero", edit(kObj, "f 2 3 4", "f 2 3 0"), "face vertex 0 out of range"},
      {"negative out of range", edit(kObj, "f 2 3 4", "f 2 3 -5"), "face vertex -5 out of range"},
      {"too few numbers", edit(kObj, "v 1 0 0", "v 1 0"), "line 2: expected 3 coordinates for a vertex, got 2"},
      {"too few vertices", edit(kObj, "f 2 3 4", "f 2 3"), "a face needs at least 3 vertices"},
      {"non-numeric", edit(kObj, "f 2 3 4", "f 2 x 4"), "expected an integer"},
      {"nan", edit(kObj, "v 1 0 0", "v 1 nan 0"), "non-finite"},
  };
  for (const Case& c : obj) expect_format_error("bar.obj", c, true);
  const Case off[] = {
      {"empty", "", "empty file"},
      {"truncated", half(kOff), "unexpected end of file|cannot fit"},
      {"bad header", edit(kOff, "OFF", "OFX"), "not an OFF file"},
      {"4-d", edit(kOff, "OFF", "4OFF"), "unsupported OFF variant"},
      {"index out of range", edit(kOff, "3 1 2 3", "3 1 2 4"), "face 3: vertex index 4 out of range 0..3"},
      {"too few numbers", edit(kOff, "3 1 2 3", "3 1 2"), "face 3 announces 3 vertices but the line has 2"},
      {"too few coordinates", edit(kOff, "1 0 0", "1 0"), "expected 3 coordinates"},
      {"non-numeric", edit(kOff, "1 0 0", "1 0 z"), "expected a number"},
      {"inf", edit(kOff, "1 0 0", "1 0 inf"), "non-finite"},
      {"absurd count", edit(kOff, "4 4 6", "1000000000000000 4 6"), "vertex count"},
      {"bad counts", edit(kOff, "4 4 6", "4"), "expected '<#vertices> <#faces> [<#edges>]'"},
      {"truncated faces", kOff.substr(0, kOff.size() - 8) + "# padding so that the counts fit\n", "unexpected end of file: got 3 of 4 faces"},
  };
  for (const Case& c : off) expect_format_error("bar.off", c, true);
  const Case stl[] = {
      {"empty", "", "empty file"},
      {"truncated", kStl.substr(0, kStl.find("vertex 0 1 0")), "unexpected end of file: expected vertex"},
      {"bad keyword", edit(kStl, "outer loop", "outer lop"), "expected 'loop', got 'lop'"},
      {"four vertices", edit(kStl, "endloop", "vertex 1 1 1\nendloop"), "more than 3 vertices"},
      {"non-numeric", edit(kStl, "vertex 1 0 0", "vertex 1 O 0"), "expected a number"},
      {"nan", edit(kStl, "vertex 1 0 0", "vertex 1 nan 0"), "non-finite"},
      {"no solid", "garbage that is not an STL at all", "no 'solid'"},
  };
  for (const Case& c : stl) expect_format_error("bar.stl", c, true);

  // Binary STL: the size must be 84 + 50 n; a corrupt count is a size mismatch, not a resize.
  std::string binary(84, '\0');
  const uint32_t one = 1;
  std::memcpy(binary.data() + 80, &one, 4);
  binary += std::string(50, '\0');
  float bad = std::numeric_limits<float>::quiet_NaN();
  std::string nan = binary;
  std::memcpy(nan.data() + 84 + 12, &bad, 4);
  expect_format_error("bar.stl", {"binary nan", nan, "byte offset 84: facet 0: non-finite"}, true);
  std::string absurd = binary;
  const uint32_t many = 1000000000;
  std::memcpy(absurd.data() + 80, &many, 4);
  expect_format_error("bar.stl", {"binary absurd count", absurd, "does not match a binary STL of 1000000000 facets"}, true);
  expect_format_error("bar.stl", {"binary truncated", binary.substr(0, 100), "does not match"}, true);
  expect_format_error("bar.stl", {"binary short", binary.substr(0, 60), "a binary STL has at least 84"}, true);
}

TEST_CASE("format_mesh: random corruption never crashes") {
  // Byte flips, insertions and deletions on valid files of every format: each read either
  // succeeds with indices in range or throws FormatError.
  TetMesh mesh = test::cube_mesh(1);
  mesh.F = boundary_faces(mesh.T);
  std::vector<std::pair<TetFormat, std::string>> bases;
  for (const auto& [format, options] : {std::pair{TetFormat::medit, WriteOptions{}}, {TetFormat::gmsh, WriteOptions{false, false}},
                                        {TetFormat::gmsh, WriteOptions{false, true}}, {TetFormat::gmsh, WriteOptions{true, false}},
                                        {TetFormat::gmsh, WriteOptions{true, true}}, {TetFormat::vtk, WriteOptions{}}}) {
    std::ostringstream out;
    write_tet_mesh(out, mesh, format, options);
    bases.emplace_back(format, out.str());
  }
  std::mt19937 rng(2024);
  const char alphabet[] = "0123456789 \n-.e$";
  int accepted = 0, rejected = 0;
  for (const auto& [format, base] : bases)
    for (int trial = 0; trial < 400; ++trial) {
      std::string text = base;
      const int edits = 1 + static_cast<int>(rng() % 3);
      for (int e = 0; e < edits; ++e) {
        const size_t at = rng() % text.size();
        switch (rng() % 3) {
          case 0: text[at] = static_cast<char>(rng() % 2 ? alphabet[rng() % 16] : static_cast<char>(rng())); break;
          case 1: text.insert(at, 1, alphabet[rng() % 16]); break;
          default: text.erase(at, 1 + rng() % 8); break;
        }
      }
      std::istringstream in(text);
      try {
        const TetMesh m = read_tet_mesh(in, format, "fuzz");
        CHECK(test::indices_in_range(m.T, m.V.rows()));
        CHECK(test::indices_in_range(m.F, m.V.rows()));
        CHECK(m.face_refs.size() == static_cast<size_t>(m.F.rows()));
        CHECK(m.V.allFinite());
        ++accepted;
      } catch (const FormatError& e) {
        CHECK(std::string(e.what()).rfind("fuzz: ", 0) == 0);
        ++rejected;
      }
    }
  CHECK(rejected > 0);
  MESSAGE("corrupted files: " << accepted << " accepted, " << rejected << " rejected");
}

namespace {
/// One random edit (overwrite, insert or erase) of `text`.
void corrupt(std::string& text, std::mt19937& rng) {
  const char alphabet[] = "0123456789 \n-.e/#";
  const size_t at = rng() % std::max<size_t>(text.size(), 1);
  switch (rng() % 3) {
    case 0: if (!text.empty()) text[at] = rng() % 2 ? alphabet[rng() % 18] : static_cast<char>(rng()); break;
    case 1: text.insert(std::min(at, text.size()), 1, alphabet[rng() % 18]); break;
    default: if (!text.empty()) text.erase(at, 1 + rng() % 8); break;
  }
}
} // namespace

TEST_CASE("format_mesh: random corruption of surfaces and tetgen files never crashes") {
  std::string binary_stl(84, '\0');
  const uint32_t n = 2;
  std::memcpy(binary_stl.data() + 80, &n, 4);
  for (int f = 0; f < 2; ++f) {
    const float facet[12] = {0, 0, 1, 0, 0, 0, 1, 0, 0, 0, static_cast<float>(f), 1};
    binary_stl.append(reinterpret_cast<const char*>(facet), sizeof facet);
    binary_stl.append(2, '\0');
  }
  const std::pair<const char*, std::string> surfaces[] = {{"f.obj", kObj}, {"f.off", kOff}, {"f.stl", kStl}, {"f.stl", binary_stl}};
  const std::string dir = test::temp_dir();
  std::mt19937 rng(7);
  for (const auto& [name, base] : surfaces)
    for (int trial = 0; trial < 300; ++trial) {
      std::string text = base;
      for (int e = 0; e < 1 + static_cast<int>(rng() % 3); ++e) corrupt(text, rng);
      test::write_file(dir + "/" + name, text);
      try {
        const TriangleMesh s = read_surface(dir + "/" + name);
        CHECK(test::indices_in_range(s.F, s.V.rows()));
        CHECK(s.V.allFinite());
      } catch (const FormatError&) {
      }
    }
  for (int trial = 0; trial < 300; ++trial) {
    std::string node = kNode, ele = kEle;
    corrupt(trial % 2 ? node : ele, rng);
    test::write_file(dir + "/t.node", node);
    test::write_file(dir + "/t.ele", ele);
    try {
      const TetMesh m = read_tet_mesh(dir + "/t.node");
      CHECK(test::indices_in_range(m.T, m.V.rows()));
    } catch (const FormatError&) {
    }
  }
}
