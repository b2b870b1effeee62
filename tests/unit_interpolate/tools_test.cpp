// SPDX-License-Identifier: GPL-3.0-or-later
// The tools as a user runs them: mesh-generate, angles-edit interpolate/prescribe, and
// angles2mesh placing by simt and reporting against a reference (--compare, --table, --also).
#include "test_support.hpp"

#include <dihedra/format/angle_field.hpp>
#include <dihedra/format/mesh_io.hpp>

#include <doctest/doctest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

using namespace dihedra;
using test::run_command;

namespace {
std::string bin(const std::string& tool) { return test::tool_dir() + "/" + tool; }
std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}
void write(const std::string& path, const std::string& text) { std::ofstream(path) << text; }

// Two poses of a small bar as meshes and fields, made once by the tools themselves.
const std::string& poses() {
  static const std::string dir = [] {
    const std::string d = test::temp_dir();
    std::string log;
    REQUIRE(run_command(bin("mesh-generate") + " bar --tets 648 --aspect 4 -o " + d + "/a.mesh", &log) == 0);
    REQUIRE(run_command(bin("mesh-generate") + " bar --tets 648 --aspect 4 --twist 200 --stats " + d + "/b.json -o " + d + "/b.mesh",
                        &log) == 0);
    REQUIRE(run_command(bin("mesh2angles") + " -q " + d + "/a.mesh -o " + d + "/a.daf") == 0);
    REQUIRE(run_command(bin("mesh2angles") + " -q " + d + "/b.mesh -o " + d + "/b.daf") == 0);
    return d;
  }();
  return dir;
}
} // namespace

TEST_CASE("interpolate: a frame through the tools is placed by simt and reported") {
  for (const char* tool : {"mesh-generate", "angles-edit", "angles-flatten", "angles2mesh", "mesh2angles"})
    REQUIRE_MESSAGE(std::filesystem::exists(bin(tool)), bin(tool) << " not built");
  const std::string d = poses();
  CHECK(test::contains(slurp(d + "/b.json"), "\"inverted\": 0"));
  const std::string frame = d + "/f.vtk", table = d + "/frames.tsv";
  std::string log;
  const std::string pipe = bin("angles-edit") + " interpolate " + d + "/a.daf " + d + "/b.daf --t 0.5 | " + bin("angles-flatten") +
                           " -q | " + bin("angles2mesh") + " --compare " + d + "/a.mesh --table " + table +
                           " --label t0.5 --also " + d + "/f.glb --stats " + d + "/f.json -o " + frame;
  REQUIRE_MESSAGE(run_command("bash -o pipefail -c '" + pipe + "'", &log) == 0, log);
  CHECK(test::contains(log, "similarity recorded (global rotation 50.00 deg"));
  const std::string stats = slurp(d + "/f.json");
  CHECK(test::contains(stats, "\"placed_by_similarity\": true"));
  CHECK(test::contains(stats, "\"inverted\": 0"));
  CHECK(test::contains(stats, "\"aligned_rms_relative\": "));
  CHECK(format::read_tet_mesh(frame).T.rows() == 648);
  CHECK(std::filesystem::file_size(d + "/f.glb") > 1000);
  // Run again: the table grows by one row under one header.
  REQUIRE(run_command("bash -o pipefail -c '" + pipe + "'", &log) == 0);
  const std::string tsv = slurp(table);
  CHECK(tsv.rfind("frame\ttets\tinverted\tdegenerate\tmin_dihedral_deg", 0) == 0);
  CHECK(std::count(tsv.begin(), tsv.end(), '\n') == 3);
  CHECK(test::contains(tsv, "\nt0.5\t648\t0\t0\t"));
}

TEST_CASE("interpolate: the tools reject bad weights and mismatched poses") {
  const std::string d = poses();
  std::string log;
  CHECK(run_command(bin("angles-edit") + " interpolate " + d + "/a.daf " + d + "/b.daf -o " + d + "/x.daf", &log) == 2);
  CHECK(test::contains(log, "give --weights w0,w1,... or --t w"));
  CHECK(run_command(bin("angles-edit") + " interpolate " + d + "/a.daf " + d + "/b.daf --weights 0.5,0.6 -o " + d + "/x.daf", &log) == 1);
  CHECK(test::contains(log, "the weights sum to 1.1"));
  CHECK(run_command(bin("angles-edit") + " interpolate " + d + "/a.daf " + d + "/b.daf --t 1.5 -o " + d + "/x.daf", &log) == 2);
  REQUIRE(run_command(bin("mesh-generate") + " -q bar --tets 1000 --aspect 4 | " + bin("mesh2angles") + " -q - -o " + d + "/c.daf", &log) == 0);
  CHECK(run_command(bin("angles-edit") + " interpolate " + d + "/a.daf " + d + "/c.daf --t 0.5 -o " + d + "/x.daf", &log) == 1);
  CHECK(test::contains(log, "c.daf: connectivity differs from"));
  CHECK_FALSE(std::filesystem::exists(d + "/x.daf"));
}

TEST_CASE("prescribe: the tool reports file errors and writes the prescriptions") {
  const std::string d = poses();
  std::string log;
  write(d + "/bad.txt", "0 1\n");
  CHECK(run_command(bin("angles-edit") + " prescribe " + d + "/a.daf --edges " + d + "/bad.txt -o " + d + "/p.daf", &log) == 2);
  CHECK(test::contains(log, "bad.txt: line 1: expected 2 vertex ids and a value"));
  write(d + "/far.txt", "0 200 3.0\n");  // two far-apart vertices of the bar
  CHECK(run_command(bin("angles-edit") + " prescribe " + d + "/a.daf --edges " + d + "/far.txt -o " + d + "/p.daf", &log) == 1);
  CHECK(test::contains(log, "far.txt: prescribed edge sum on"));
  CHECK_FALSE(std::filesystem::exists(d + "/p.daf"));
  CHECK(run_command(bin("angles-edit") + " prescribe " + d + "/a.daf -o " + d + "/p.daf", &log) == 2);
  write(d + "/edges.txt", "# boundary edge along x, flat\n0 1 180\n");
  REQUIRE(run_command(bin("angles-edit") + " prescribe " + d + "/a.daf --edges " + d + "/edges.txt --unit deg -o " + d + "/p.daf", &log) == 0);
  const format::AngleField f = format::read_angle_field(d + "/p.daf");
  REQUIRE(f.edge_sums.size() == 1);
  CHECK(f.edge_sums[0].value == doctest::Approx(M_PI));
}

TEST_CASE("generate: mesh-generate refuses a pose with inverted tets") {
  const std::string d = poses();
  std::string log;
  const std::string narrow = bin("mesh-generate") + " rotate-part " + d + "/a.mesh --axis 0,0,1 --normal 1,0,0 --at 0.5 --blend 0.02 --degrees 150";
  CHECK(run_command(narrow + " -o " + d + "/r.mesh", &log) == 1);
  CHECK(test::contains(log, "inverted tets"));
  CHECK_FALSE(std::filesystem::exists(d + "/r.mesh"));
  CHECK(run_command(narrow + " --allow-inverted -o " + d + "/r.mesh", &log) == 0);
  CHECK(run_command(bin("mesh-generate") + " rotate-part " + d + "/a.mesh --degrees 90 --blend 0.4 -o " + d + "/r.msh", &log) == 0);
  CHECK(format::read_tet_mesh(d + "/r.msh").T.rows() == 648);
}
