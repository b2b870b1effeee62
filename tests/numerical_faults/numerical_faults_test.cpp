// SPDX-License-Identifier: GPL-3.0-or-later
// Numerical faults through the executables (issue 10). Every stage either refuses with one clear
// message and writes nothing, or writes files that hold no NaN or infinity: fields read back
// (the reader refuses non-finite values), meshes read back with finite coordinates, JSON
// summaries without null (the writer's spelling of a non-finite number).
#include "test_support.hpp"

#include <Eigen/Geometry>  // cross()
#include <dihedra/format/angle_field.hpp>
#include <dihedra/format/mesh_io.hpp>

#include <doctest/doctest.h>
#include <fmt/format.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <numbers>
#include <regex>
#include <string>
#include <vector>

namespace fs = std::filesystem;
using dihedra::test::slurp;
using dihedra::test::spit;
using dihedra::test::tool;

namespace {

struct Run {
  int code = 0;
  std::string out, err;
};
Run run(const std::string& command) {
  Run r;
  r.code = dihedra::test::run_command(command, r.out, r.err);
  return r;
}


int count_lines(const std::string& text) {
  int n = 0;
  for (const char c : text) n += c == '\n';
  return n;
}

/// A stage refused: exit in 1..3, no crash report, and `output` not written.
void check_refused(const Run& r, const std::string& output) {
  INFO(r.err);
  CHECK(r.code > 0);
  CHECK(r.code < 4);
  CHECK_FALSE(dihedra::test::contains(r.err, "terminate called"));
  CHECK_FALSE(dihedra::test::contains(r.err, "Sanitizer"));
  CHECK_FALSE(dihedra::test::contains(r.err, "runtime error"));
  CHECK((dihedra::test::contains(r.err, "error:") || dihedra::test::contains(r.err, "warning:")));
  CHECK_FALSE(fs::exists(output));
}

/// Every number an output holds is finite.
void check_finite_field(const std::string& path) {
  INFO(path);
  const auto field = dihedra::format::read_angle_field(path);  // refuses NaN/inf angles and positions
  CHECK(field.angles.allFinite());
  if (field.positions) CHECK(field.positions->allFinite());
  CHECK(field.angles.minCoeff() >= 0);
  CHECK(field.angles.maxCoeff() <= std::numbers::pi);
}
void check_finite_mesh(const std::string& path) {
  INFO(path);
  const auto mesh = dihedra::format::read_tet_mesh(path);
  CHECK(mesh.V.allFinite());
}
void check_finite_json(const std::string& path) {
  INFO(path);
  const std::string json = slurp(path);
  REQUIRE_FALSE(json.empty());
  CHECK_FALSE(dihedra::test::contains(json, "null"));  // cli::Stats writes a non-finite number as null
  CHECK_FALSE(std::regex_search(json, std::regex(R"([:\[,]\s*-?(nan|inf))", std::regex::icase)));
}


/// mesh -> mesh2angles -> angles-flatten -> angles2mesh, each stage's outputs checked. Returns
/// the exit code of the first stage that refused (0 when all ran).
int pipeline(const std::string& dir, const std::string& mesh, const std::string& flatten_options = "") {
  const Run a = run(tool("mesh2angles") + " -q " + mesh + " --stats " + dir + "/m2a.json -o " + dir + "/a.daf");
  if (a.code != 0) {
    check_refused(a, dir + "/a.daf");
    return a.code;
  }
  check_finite_field(dir + "/a.daf");
  check_finite_json(dir + "/m2a.json");
  const Run f = run(tool("angles-flatten") + " -q " + dir + "/a.daf " + flatten_options + " --stats " + dir + "/f.json -o " + dir + "/f.daf");
  if (f.code != 0 && !fs::exists(dir + "/f.daf")) {
    check_refused(f, dir + "/f.daf");
    return f.code;
  }
  check_finite_field(dir + "/f.daf");
  check_finite_json(dir + "/f.json");
  const Run r = run(tool("angles2mesh") + " -q " + dir + "/f.daf --stats " + dir + "/r.json -o " + dir + "/r.mesh");
  if (r.code != 0) {
    check_refused(r, dir + "/r.mesh");
    return r.code;
  }
  check_finite_mesh(dir + "/r.mesh");
  check_finite_json(dir + "/r.json");
  return f.code;
}

const std::vector<std::array<double, 3>> kRegular{{1, 1, 1}, {1, -1, -1}, {-1, -1, 1}, {-1, 1, -1}};

} // namespace

TEST_CASE("numerical_faults: a 1-tet mesh goes through the whole pipeline") {
  const std::string dir = dihedra::test::temp_dir();
  const std::string mesh = dir + "/one.mesh";
  spit(mesh, dihedra::test::medit_text(kRegular, {{1, 2, 3, 4}}));
  REQUIRE(pipeline(dir, mesh) == 0);
  const auto back = dihedra::format::read_tet_mesh(dir + "/r.mesh");
  REQUIRE(back.T.rows() == 1);
  const Eigen::Vector3d a = back.V.row(back.T(0, 0)), b = back.V.row(back.T(0, 1)), c = back.V.row(back.T(0, 2)),
                        d = back.V.row(back.T(0, 3));
  CHECK((b - a).cross(c - a).dot(d - a) > 0);  // not inverted
  // Every stage on it: quantize round trip, jitter, regular, optimize, info.
  CHECK(run(tool("angles-quantize") + " -q " + dir + "/a.daf -o " + dir + "/q.dafq").code == 0);
  CHECK(run(tool("angles-quantize") + " -q --decode " + dir + "/q.dafq -o " + dir + "/q.daf").code == 0);
  check_finite_field(dir + "/q.daf");
  for (const char* edit : {"jitter --degrees 5", "regular", "optimize"}) {
    INFO(edit);
    const Run e = run(tool("angles-edit") + " -q " + edit + " " + dir + "/a.daf -o " + dir + "/e.daf");
    CHECK(e.code == 0);
    check_finite_field(dir + "/e.daf");
    fs::remove(dir + "/e.daf");
  }
  CHECK(run(tool("angles-edit") + " -q info " + dir + "/a.daf --stats " + dir + "/info.json").code == 0);
  check_finite_json(dir + "/info.json");
}

TEST_CASE("numerical_faults: degenerate and near-degenerate tets") {
  // Flat (volume 0: angles 0 and pi), a needle, and slivers of height 1e-6 and 1e-12.
  const std::vector<std::pair<std::string, std::vector<std::array<double, 3>>>> tets{
      {"flat", {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0}}},
      {"collinear", {{0, 0, 0}, {1, 0, 0}, {2, 0, 0}, {3, 0, 0}}},
      {"point", {{0, 0, 0}, {0, 0, 0}, {0, 0, 0}, {0, 0, 0}}},
      {"sliver 1e-6", {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 1e-6}}},
      {"sliver 1e-12", {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 1e-12}}},
      {"needle", {{0, 0, 0}, {1e-7, 0, 0}, {0, 1e-7, 0}, {0, 0, 1}}},
      // 1e100: the volume (1e300) still fits a double. At 1e150 angles2mesh's --stats report
      // null volume, dihedral range and angle errors (overflow), an open issue.
      {"huge", {{0, 0, 0}, {1e100, 0, 0}, {0, 1e100, 0}, {0, 0, 1e100}}},
      {"tiny", {{0, 0, 0}, {1e-150, 0, 0}, {0, 1e-150, 0}, {0, 0, 1e-150}}},
  };
  for (const auto& [name, v] : tets) {
    INFO(name);
    const std::string dir = dihedra::test::temp_dir();
    spit(dir + "/t.mesh", dihedra::test::medit_text(v, {{1, 2, 3, 4}}));
    const int code = pipeline(dir, dir + "/t.mesh");
    MESSAGE(name, ": pipeline exit ", code);
  }
  // A degenerate tet inside a valid mesh: the cube with one interior vertex moved onto another.
  const std::string dir = dihedra::test::temp_dir();
  REQUIRE(run(tool("mesh-generate") + " -q cube --cells 2 -o " + dir + "/cube.mesh").code == 0);
  auto mesh = dihedra::format::read_tet_mesh(dir + "/cube.mesh");
  int centre = -1;
  for (Eigen::Index i = 0; i < mesh.V.rows(); ++i)
    if ((mesh.V.row(i).array() - 0.5).abs().maxCoeff() < 1e-12) centre = static_cast<int>(i);
  REQUIRE(centre >= 0);
  mesh.V(centre, 0) = 1.0;  // onto the face x = 1: tets on that side flatten
  dihedra::format::write_tet_mesh(dir + "/collapsed.mesh", mesh);
  MESSAGE("collapsed cube: pipeline exit ", pipeline(dir, dir + "/collapsed.mesh"));
}

TEST_CASE("numerical_faults: angles exactly at the bounds") {
  const std::string dir = dihedra::test::temp_dir();
  REQUIRE(run(tool("mesh-generate") + " -q cube --cells 2 -o " + dir + "/cube.mesh").code == 0);
  REQUIRE(run(tool("mesh2angles") + " -q " + dir + "/cube.mesh -o " + dir + "/cube.daf").code == 0);
  auto field = dihedra::format::read_angle_field(dir + "/cube.daf");
  const double theta_b = 0.1;
  for (const auto& [name, value] : std::vector<std::pair<std::string, double>>{
           {"zero", 0.0}, {"pi", std::numbers::pi}, {"theta_b", theta_b}, {"pi - theta_b", std::numbers::pi - theta_b},
           {"denormal", 4.9e-324}, {"next below pi", std::nextafter(std::numbers::pi, 0.0)}}) {
    INFO(name);
    auto edited = field;
    edited.angles(0, 0) = value;
    edited.angles(edited.angles.rows() - 1, 5) = value;
    edited.theta_bound = theta_b;
    const std::string sub = dihedra::test::temp_dir();
    dihedra::format::write_angle_field(sub + "/a.daf", edited);
    const Run f = run(tool("angles-flatten") + " -q " + sub + "/a.daf --stats " + sub + "/f.json -o " + sub + "/f.daf");
    INFO(f.err);
    CHECK(f.code == 0);  // a nearly flat cube with two angles off: always feasible
    if (f.code != 0) continue;
    check_finite_field(sub + "/f.daf");
    check_finite_json(sub + "/f.json");
    const auto flat = dihedra::format::read_angle_field(sub + "/f.daf");
    CHECK(flat.angles.minCoeff() >= theta_b - 1e-6);
    CHECK(flat.angles.maxCoeff() <= std::numbers::pi - theta_b + 1e-6);
    const Run r = run(tool("angles2mesh") + " -q " + sub + "/f.daf --stats " + sub + "/r.json -o " + sub + "/r.mesh");
    CHECK(r.code == 0);
    if (r.code == 0) {
      check_finite_mesh(sub + "/r.mesh");
      check_finite_json(sub + "/r.json");
    }
  }
}

TEST_CASE("numerical_faults: a flattening that cannot converge") {
  // Interior edge sums of 0.3 rad where every angle is >= theta_b = 0.1 and each interior edge
  // of the cube has at least 4 tets: no field satisfies both.
  const std::string dir = dihedra::test::temp_dir();
  REQUIRE(run(tool("mesh-generate") + " -q cube --cells 2 -o " + dir + "/cube.mesh").code == 0);
  REQUIRE(run(tool("mesh2angles") + " -q " + dir + "/cube.mesh -o " + dir + "/cube.daf").code == 0);
  const auto mesh = dihedra::format::read_tet_mesh(dir + "/cube.mesh");
  int centre = -1;
  for (Eigen::Index i = 0; i < mesh.V.rows(); ++i)
    if ((mesh.V.row(i).array() - 0.5).abs().maxCoeff() < 1e-12) centre = static_cast<int>(i);
  REQUIRE(centre >= 0);
  std::string edges;
  std::vector<int> seen;
  for (Eigen::Index t = 0; t < mesh.T.rows(); ++t)
    for (int k = 0; k < 4; ++k)
      if (mesh.T(t, k) == centre)
        for (int j = 0; j < 4; ++j) {
          const int other = mesh.T(t, j);
          if (other == centre || std::find(seen.begin(), seen.end(), other) != seen.end()) continue;
          seen.push_back(other);
          edges += fmt::format("{} {} 0.3\n", centre, other);
        }
  spit(dir + "/impossible.txt", edges);
  REQUIRE(run(tool("angles-edit") + " -q prescribe " + dir + "/cube.daf --edges " + dir + "/impossible.txt -o " + dir + "/p.daf").code == 0);
  const std::string quick = " --max-phases 3 --max-iter 30";
  const Run strict = run(tool("angles-flatten") + " -q " + dir + "/p.daf" + quick + " -o " + dir + "/strict.daf");
  INFO(strict.err);
  CHECK(strict.code == 3);  // cli::not_converged
  CHECK(dihedra::test::contains(strict.err, "nothing written"));
  CHECK(dihedra::test::contains(strict.err, "--best-effort"));
  CHECK_FALSE(dihedra::test::contains(strict.err, "error: "));
  CHECK(count_lines(strict.err) <= 12);
  CHECK_FALSE(fs::exists(dir + "/strict.daf"));
  const Run best = run(tool("angles-flatten") + " -q " + dir + "/p.daf" + quick + " --best-effort --stats " + dir + "/b.json -o " + dir + "/best.daf");
  INFO(best.err);
  CHECK(best.code == 3);  // still not converged, but written
  CHECK(dihedra::test::contains(best.err, "warning:"));
  REQUIRE(fs::exists(dir + "/best.daf"));
  check_finite_field(dir + "/best.daf");
  check_finite_json(dir + "/b.json");
  const auto flat = dihedra::format::read_angle_field(dir + "/best.daf");
  CHECK(flat.angles.minCoeff() >= 0);
  // Reconstruction of a field that is not flat: a mesh with finite coordinates, or a clear refusal.
  const Run r = run(tool("angles2mesh") + " -q " + dir + "/best.daf --stats " + dir + "/r.json -o " + dir + "/r.mesh");
  if (r.code == 0) {
    check_finite_mesh(dir + "/r.mesh");
    check_finite_json(dir + "/r.json");
  } else {
    check_refused(r, dir + "/r.mesh");
  }
}

TEST_CASE("numerical_faults: 1M-tet cube, mesh2angles | angles2mesh round trip" * doctest::skip()) {
  // Label "large": configure with -DDIHEDRA_LARGE_TESTS=ON, run `ctest -L large`
  // (or test_numerical_faults --no-skip -tc='*1M*').
  const std::string dir = dihedra::test::temp_dir();
  const auto start = std::chrono::steady_clock::now();
  auto seconds = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(); };
  REQUIRE(run(tool("mesh-generate") + " -q cube --cells 56 -o " + dir + "/big.mesh").code == 0);
  MESSAGE("mesh-generate cube --cells 56: ", seconds(), " s");
  const Run r = run("set -e; " + tool("mesh2angles") + " -q " + dir + "/big.mesh --stats " + dir + "/m2a.json | " + tool("angles2mesh") +
                    " -q --compare " + dir + "/big.mesh --stats " + dir + "/r.json -o " + dir + "/back.mesh");
  INFO(r.err);
  REQUIRE(r.code == 0);
  MESSAGE("mesh2angles | angles2mesh: ", seconds(), " s in all");
  check_finite_json(dir + "/m2a.json");
  check_finite_json(dir + "/r.json");
  const auto back = dihedra::format::read_tet_mesh(dir + "/back.mesh");
  CHECK(back.T.rows() == 6 * 56 * 56 * 56);
  CHECK(back.V.allFinite());
  const std::string stats = slurp(dir + "/r.json");
  CHECK(dihedra::test::contains(stats, "\"inverted\": 0"));
  MESSAGE(stats);
}
