// SPDX-License-Identifier: GPL-3.0-or-later
// The executables as a user runs them: pipes, exit codes, messages, and no partial outputs.
#include "test_support.hpp"

#include <dihedra/format/angle_field.hpp>

#include <doctest/doctest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

namespace fs = std::filesystem;
using dihedra::test::run_command;
using dihedra::test::slurp;
using dihedra::test::spit;
using dihedra::test::tool;

namespace {
std::string sphere() { return dihedra::test::source_dir() + "/data/sphere.off"; }

// A valid field of the bundled sphere, made once.
const std::string& sphere_field() {
  static const std::string path = [] {
    const std::string p = dihedra::test::temp_dir() + "/sphere.daf";
    std::string log;
    REQUIRE(run_command(tool("mesh2angles") + " -q " + sphere() + " -o " + p, &log) == 0);
    return p;
  }();
  return path;
}
} // namespace

TEST_CASE("tools: mesh2angles writes a field and a JSON summary of a surface") {
  const std::string dir = dihedra::test::temp_dir();
  std::string log;
  REQUIRE(run_command(tool("mesh2angles") + " " + sphere() + " -o " + dir + "/s.daf --stats " + dir + "/s.json --tet-mesh " + dir + "/s.mesh", &log) == 0);
  CHECK(dihedra::test::contains(log, "topological ball"));
  CHECK(dihedra::test::contains(log, "0 inverted"));
  const auto field = dihedra::format::read_angle_field(dir + "/s.daf");
  CHECK(field.tets.rows() > 100);
  CHECK(field.positions.has_value());
  CHECK(field.provenance.size() == 1);
  const std::string json = slurp(dir + "/s.json");
  CHECK(dihedra::test::contains(json, "\"ball\": true"));
  CHECK(dihedra::test::contains(json, "\"cell_det\""));
  CHECK(fs::exists(dir + "/s.mesh"));
  // The written tet mesh is valid input too, and gives the same angles.
  REQUIRE(run_command(tool("mesh2angles") + " -q " + dir + "/s.mesh -o " + dir + "/t.daf") == 0);
  CHECK((dihedra::format::read_angle_field(dir + "/t.daf").angles - field.angles).cwiseAbs().maxCoeff() < 1e-12);
}

TEST_CASE("tools: stages compose through pipes") {
  std::string out;
  const std::string cmd = "set -o pipefail; " + tool("mesh2angles") + " -q " + sphere() + " | " + tool("angles-edit") +
                          " jitter --degrees 1 --seed 3 | " + tool("angles-edit") + " info";
  REQUIRE(run_command("bash -c '" + cmd + "'", &out) == 0);
  CHECK(dihedra::test::contains(out, "TETS"));
  CHECK(dihedra::test::contains(out, "vpos"));
  CHECK(dihedra::test::contains(out, "hist  mesh2angles"));
  CHECK(dihedra::test::contains(out, "hist  angles-edit jitter"));
  CHECK(dihedra::test::contains(out, "max constraint violation"));
}

TEST_CASE("tools: angles-flatten --time-limit stops a run: exit 3, nothing written, or the iterate with --best-effort") {
  const std::string dir = dihedra::test::temp_dir();
  const std::string jittered = dir + "/j.daf";
  REQUIRE(run_command(tool("angles-edit") + " -q jitter --degrees 3 --seed 2 " + sphere_field() + " -o " + jittered) == 0);
  std::string log;
  // A budget that the set-up alone exceeds: the first iterate is where it stops (L-BFGS: in angle
  // space the jittered angles are that iterate; in positions space it would be feasible already).
  CHECK(run_command(tool("angles-flatten") + " --solver lbfgs " + jittered + " --time-limit 1e-9 -o " + dir + "/none.daf", &log) == 3);
  CHECK(dihedra::test::contains(log, "stopped by --time-limit 1e-09 s"));
  CHECK(dihedra::test::contains(log, "nothing written"));
  CHECK_FALSE(fs::exists(dir + "/none.daf"));
  CHECK(run_command(tool("angles-flatten") + " -q --solver lbfgs " + jittered + " --time-limit 1e-9 --best-effort --stats " + dir +
                        "/s.json -o " + dir + "/best.daf", &log) == 3);
  CHECK(dihedra::format::read_angle_field(dir + "/best.daf").angles.allFinite());
  CHECK(dihedra::test::contains(slurp(dir + "/s.json"), "\"time_limit_reached\": true"));
  // A budget it does not need changes nothing.
  CHECK(run_command(tool("angles-flatten") + " -q " + jittered + " --time-limit 600 -o " + dir + "/full.daf", &log) == 0);
}

TEST_CASE("tools: malformed input exits 2 naming the file and leaves no output") {
  const std::string dir = dihedra::test::temp_dir();
  spit(dir + "/bad.mesh", "MeshVersionFormatted 1\nDimension 3\nVertices\n2\n0 0 zero 0\n");
  spit(dir + "/old.daf", "old");
  std::string log;
  CHECK(run_command(tool("mesh2angles") + " " + dir + "/bad.mesh -o " + dir + "/old.daf", &log) == 2);
  CHECK(dihedra::test::contains(log, "bad.mesh"));
  CHECK(dihedra::test::contains(log, "mesh2angles: error:"));
  CHECK(slurp(dir + "/old.daf") == "old");  // the old output is untouched
  CHECK(run_command(tool("mesh2angles") + " " + dir + "/bad.mesh -o " + dir + "/new.daf") == 2);
  CHECK_FALSE(fs::exists(dir + "/new.daf"));
  for (const auto& entry : fs::directory_iterator(dir)) CHECK_FALSE(dihedra::test::contains(entry.path().string(), ".tmp."));
}

TEST_CASE("tools: a truncated field from a killed upstream stage is refused") {
  const std::string dir = dihedra::test::temp_dir();
  std::string log;
  const std::string cmd = "head -c 200 " + sphere_field() + " | " + tool("angles-edit") + " jitter -o " + dir + "/j.daf";
  CHECK(run_command(cmd, &log) == 2);
  CHECK(dihedra::test::contains(log, "<stdin>"));
  CHECK_FALSE(fs::exists(dir + "/j.daf"));
}

TEST_CASE("tools: missing files, unwritable outputs and a full disk exit 1") {
  std::string log;
  CHECK(run_command(tool("mesh2angles") + " /nonexistent/in.mesh -o /tmp/never.daf", &log) == 1);
  CHECK(dihedra::test::contains(log, "/nonexistent/in.mesh"));
  CHECK(run_command(tool("mesh2angles") + " -q " + sphere() + " -o /nonexistent-dir/out.daf", &log) == 1);
  CHECK(dihedra::test::contains(log, "/nonexistent-dir/out.daf"));
  if (fs::exists("/dev/full")) CHECK(run_command(tool("angles-edit") + " jitter " + sphere_field() + " -o /dev/full", &log) == 1);
}

TEST_CASE("tools: wrong option values exit 2 with a usage hint") {
  std::string log;
  CHECK(run_command(tool("angles-edit") + " jitter --degrees -1 " + sphere_field() + " -o /dev/null", &log) == 2);
  CHECK(dihedra::test::contains(log, "--degrees"));
  CHECK(run_command(tool("angles-edit") + " jitter --degrees nan " + sphere_field() + " -o /dev/null", &log) == 2);
  CHECK(run_command(tool("angles-edit") + " jitter --no-such-option", &log) == 2);
  CHECK(run_command(tool("angles-edit"), &log) == 2);  // a subcommand is required
  CHECK(run_command(tool("mesh2angles") + " --quality 0.5 " + sphere() + " -o /dev/null", &log) == 1);
  CHECK(dihedra::test::contains(log, "radius-edge"));
}

TEST_CASE("tools: every executable explains itself with --help") {
  for (const char* name : {"mesh2angles", "angles-edit"}) {
    std::string out;
    CHECK(run_command(tool(name) + " --help", &out) == 0);
    CHECK(dihedra::test::contains(out, "Usage"));
  }
}
