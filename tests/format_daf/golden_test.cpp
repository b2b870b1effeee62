// SPDX-License-Identifier: GPL-3.0-or-later
// The spec and its example are tested, not trusted: formats/examples/one_tet.daf is what the
// writer produces byte for byte, its annotated hexdump is what hexdump_angle_field prints,
// ANGLEFIELD.md quotes that hexdump verbatim, and the spec's local edge order table is
// core/local_edges.hpp. Regenerate the examples with DIHEDRA_UPDATE_GOLDEN=1.
#include "daf_test_util.hpp"

#include <dihedra/core/local_edges.hpp>
#include <dihedra/format/angle_field.hpp>

#include <doctest/doctest.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <regex>
#include <set>
#include <sstream>

using namespace dihedra;
using namespace dihedra::test::daf;

namespace {

std::string examples() { return source_dir() + "/formats/examples/"; }

void write_file(const std::string& path, const std::string& contents) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << contents;
  REQUIRE_MESSAGE(out.good(), "cannot write " << path);
}

std::set<int> set_of(int a, int b) { return {a, b}; }

} // namespace

TEST_CASE("format_daf: golden one_tet.daf and its hexdump") {
  const Bytes bytes = to_bytes(one_tet_field());
  const std::string dump = format::hexdump_angle_field(bytes);
  if (const char* update = std::getenv("DIHEDRA_UPDATE_GOLDEN"); update && std::string(update) == "1") {
    write_file(examples() + "one_tet.daf", std::string(bytes.begin(), bytes.end()));
    write_file(examples() + "one_tet.hexdump.txt", dump);
    // And the quoted dump of the spec: the first ```text block after the example heading.
    const std::string spec_path = source_dir() + "/formats/ANGLEFIELD.md";
    std::string spec = read_text(spec_path);
    const auto open = spec.find("```text\n", spec.find("## 11. Example"));
    const auto close = spec.find("```\n", open + 8);
    REQUIRE(open != std::string::npos);
    REQUIRE(close != std::string::npos);
    write_file(spec_path, spec.replace(open + 8, close - open - 8, dump));
    MESSAGE("rewrote " << examples() << "one_tet.daf, one_tet.hexdump.txt and the dump in ANGLEFIELD.md");
  }
  const Bytes golden = read_binary(examples() + "one_tet.daf");
  CHECK(golden.size() == bytes.size());
  CHECK(golden == bytes);
  CHECK(read_text(examples() + "one_tet.hexdump.txt") == dump);
  CHECK(format::hexdump_angle_field(golden) == dump);
  require_identical(one_tet_field(), from_bytes(golden, "one_tet.daf"));
  // The literal angle of the example is acos(1/3), the regular tet's dihedral angle.
  CHECK(std::abs(one_tet_field().angles(0, 0) - std::acos(1.0 / 3.0)) <= 4.5e-16);
  // The dump verifies CRCs and the END counts.
  CHECK(dump.find("MISMATCH") == std::string::npos);
  CHECK(dump.find("!!") == std::string::npos);
}

TEST_CASE("format_daf: spec quotes the golden hexdump verbatim") {
  const std::string spec = read_text(source_dir() + "/formats/ANGLEFIELD.md");
  const std::string dump = read_text(examples() + "one_tet.hexdump.txt");
  CHECK_MESSAGE(spec.find("```text\n" + dump + "```\n") != std::string::npos,
                "ANGLEFIELD.md must contain formats/examples/one_tet.hexdump.txt in a ```text block");
}

TEST_CASE("format_daf: spec edge table matches local_edges.hpp and libigl") {
  const std::string spec = read_text(source_dir() + "/formats/ANGLEFIELD.md");
  // | c | theta_ij | (i, j) | (k, l) | libigl column |
  const std::regex ours(R"(\|\s*(\d)\s*\|\s*`?theta_(\d)(\d)`?\s*\|\s*\((\d), (\d)\)\s*\|\s*\((\d), (\d)\)\s*\|\s*(\d)\s*\|)");
  // | libigl column | faces (i, j) | edge (k, l) | dihedra column |
  const std::regex igl(R"(^\|\s*(\d)\s*\|\s*\((\d), (\d)\)\s*\|\s*\((\d), (\d)\)\s*\|\s*(\d)\s*\|\s*$)");
  std::istringstream lines(spec);
  std::string line;
  int our_rows = 0, igl_rows = 0;
  std::array<int, 6> to_igl{}, from_igl{};
  // libigl's columns, read from libigl/include/igl/dihedral_angles.cpp (cos_theta column c
  // uses face areas A(i), A(j)) and face_areas.cpp (A(i) is the face opposite vertex i).
  const int igl_faces[6][2] = {{1, 2}, {2, 0}, {0, 1}, {3, 0}, {3, 1}, {3, 2}};
  while (std::getline(lines, line)) {
    std::smatch m;
    const auto d = [&](int g) { return std::stoi(m[g].str()); };
    if (std::regex_search(line, m, ours)) {
      const int c = d(1);
      CHECK(c == our_rows);
      CHECK(d(2) == kFacePair[c][0]);
      CHECK(d(3) == kFacePair[c][1]);
      CHECK(d(4) == kFacePair[c][0]);
      CHECK(d(5) == kFacePair[c][1]);
      CHECK(d(6) == kEdgeVertices[c][0]);
      CHECK(d(7) == kEdgeVertices[c][1]);
      CHECK(angle_column(d(4), d(5)) == c);
      CHECK(edge_column(d(6), d(7)) == c);
      to_igl[c] = d(8);
      ++our_rows;
    } else if (std::regex_match(line, m, igl)) {
      const int k = d(1);
      CHECK(k == igl_rows);
      CHECK(set_of(d(2), d(3)) == set_of(igl_faces[k][0], igl_faces[k][1]));
      // The edge is the complement of the face pair.
      std::set<int> all = {0, 1, 2, 3};
      all.erase(d(2));
      all.erase(d(3));
      CHECK(set_of(d(4), d(5)) == all);
      from_igl[k] = d(6);
      ++igl_rows;
    }
  }
  REQUIRE(our_rows == 6);
  REQUIRE(igl_rows == 6);
  for (int c = 0; c < 6; ++c) {
    CHECK(from_igl[to_igl[c]] == c);  // the two tables are inverse permutations
    const int k = to_igl[c];
    CHECK(set_of(kFacePair[c][0], kFacePair[c][1]) == set_of(igl_faces[k][0], igl_faces[k][1]));
  }
}

TEST_CASE("format_daf: hexdump annotates every chunk and flags damage") {
  const Bytes bytes = to_bytes(full_field());
  const std::string dump = format::hexdump_angle_field(bytes);
  for (const char* tag : {"TETS", "ANGL", "vpos", "ESUM", "CANG", "BNDS", "FIXV", "PLAB", "hist", "simt", "zzzz", "xtra", "END "})
    CHECK_MESSAGE(dump.find(std::string("chunk \"") + tag + "\"") != std::string::npos, tag);
  CHECK(dump.find("face label 1: a b c = 1 2 3, label = 5 (-Z)") != std::string::npos);
  CHECK(dump.find("tet 0 theta_02 (edge 1-3) = 3.141592653589793") != std::string::npos);
  CHECK(dump.find("MISMATCH") == std::string::npos);
  // Every byte appears exactly once: the offsets of consecutive lines add up.
  std::istringstream lines(dump);
  std::string line;
  std::getline(lines, line);  // column titles
  std::size_t expect = 0;
  while (std::getline(lines, line)) {
    REQUIRE(line.size() > 59);
    CHECK(std::stoul(line.substr(0, 8), nullptr, 16) == expect);
    expect += (line.find_last_not_of(' ', 56) - 10 + 2) / 3;  // hex pairs in columns 10..56
  }
  CHECK(expect == bytes.size());

  Bytes damaged = bytes;
  damaged[48 + 5] ^= 1;  // inside the TETS payload
  CHECK(format::hexdump_angle_field(damaged).find("MISMATCH, computed") != std::string::npos);
  const std::string cut = format::hexdump_angle_field(Bytes(bytes.begin(), bytes.begin() + 200));
  CHECK(cut.find("!! byte ") != std::string::npos);
  CHECK(cut.find("truncated") != std::string::npos);
  const std::string few = format::hexdump_angle_field(bytes, 1);
  CHECK(few.find("... 2 more records (96 bytes)") != std::string::npos);  // TETS: 3 tets, 1 shown
  CHECK(format::hexdump_angle_field(Bytes{'h', 'i'}).find("!! byte 0: truncated") != std::string::npos);
}
