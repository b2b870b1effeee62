// SPDX-License-Identifier: GPL-3.0-or-later
// The TLC untangling-benchmark text (read only): the initial positions and the tets are read,
// the rest positions and handles checked for shape; every truncation is an error that names
// the file and the line.
#include "mesh_test_util.hpp"

#include <dihedra/core/errors.hpp>
#include <dihedra/format/mesh_io.hpp>

#include <doctest/doctest.h>

#include <sstream>

using namespace dihedra;
using namespace dihedra::format;

namespace {
const char* kTlc =
    "4 3\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n"      // rest
    "4 3\n0 0 0\n2 0 0\n0 2 0\n0 0 -2\n"     // initial: inverted
    "1 4\n0 1 2 3\n"
    "3\n0\n1\n2\n";
}

TEST_CASE("format_mesh: the TLC benchmark text reads its initial positions") {
  std::istringstream in(kTlc);
  const TetMesh m = read_tet_mesh(in, TetFormat::tlc, "cube.txt");
  REQUIRE(m.V.rows() == 4);
  REQUIRE(m.T.rows() == 1);
  CHECK(m.V(1, 0) == 2);
  CHECK(m.V(3, 2) == -2);
  CHECK(m.T(0, 3) == 3);
  CHECK(tet_format_of("x.txt") == TetFormat::tlc);
  CHECK(tet_format_of("x.tlc") == TetFormat::tlc);
}

TEST_CASE("format_mesh: malformed TLC text is rejected with the line") {
  const std::string text = kTlc;
  // Every proper prefix that ends at a line break is truncated somewhere.
  for (std::size_t at = 0; at + 1 < text.size(); ++at) {
    if (text[at] != '\n') continue;
    std::istringstream in(text.substr(0, at + 1));
    CHECK_THROWS_AS((void)read_tet_mesh(in, TetFormat::tlc, "cut.txt"), FormatError);
  }
  const auto fails_with = [](const std::string& body, const std::string& what) {
    std::istringstream in(body);
    try {
      (void)read_tet_mesh(in, TetFormat::tlc, "bad.txt");
      FAIL("accepted: " << body);
    } catch (const FormatError& e) {
      CHECK(std::string(e.what()).find("bad.txt") != std::string::npos);
      CHECK(std::string(e.what()).find(what) != std::string::npos);
    }
  };
  fails_with("4 3\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 3\n0 0 0\n1 0 0\n0 1 0\n", "initial positions for 4 rest");
  fails_with("4 3\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n4 3\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n1 4\n0 1 2 9\n0\n", "out of range");
  fails_with("4 3\n0 0 0\n1 0 0\n0 1 0\n0 0 nan\n", "coordinate");
  fails_with(std::string(kTlc) + "7\n", "unexpected content");
}

TEST_CASE("format_mesh: TLC is read only") {
  TetMesh m;
  m.V = Positions::Identity(4, 3);
  m.T = TetIndices(1, 4);
  m.T << 0, 1, 2, 3;
  CHECK_THROWS_AS(write_tet_mesh(test::temp_dir() + "/x.txt", m), InvalidInput);
}
