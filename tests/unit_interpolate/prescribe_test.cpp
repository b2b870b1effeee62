// SPDX-License-Identifier: GPL-3.0-or-later
// angles-edit prescribe: text prescriptions (formats/PRESCRIPTIONS.md) applied to a field and
// checked against its mesh, errors naming the file.
#include <dihedra/angles/summary.hpp>
#include <dihedra/angles/topology.hpp>
#include <dihedra/apps/generate.hpp>
#include <dihedra/apps/interpolate.hpp>
#include <dihedra/core/errors.hpp>
#include <dihedra/core/local_edges.hpp>
#include <dihedra/format/prescription_text.hpp>

#include "test_support.hpp"

#include <doctest/doctest.h>

#include <fmt/core.h>
#include <functional>
#include <numbers>
#include <sstream>

using namespace dihedra;
using format::AngleUnit;

namespace {
format::AngleField cube_field() {
  return angles::angle_field_of(apps::box_mesh(2, 2, 2, Eigen::Vector3d::Zero(), Eigen::Vector3d::Ones()));
}
std::vector<format::EdgeSum> edges(const std::string& text, AngleUnit unit = AngleUnit::radians) {
  std::istringstream in(text);
  return format::read_edge_prescriptions(in, "edges.txt", unit);
}
std::vector<format::CornerAngle> corners(const std::string& text, AngleUnit unit = AngleUnit::radians) {
  std::istringstream in(text);
  return format::read_corner_prescriptions(in, "corners.txt", unit);
}
// The InvalidInput message of prescribing, after checking the field did not change.
std::string rejected(const std::vector<format::EdgeSum>& e, const std::vector<format::CornerAngle>& c) {
  format::AngleField f = cube_field();
  f.edge_sums = {{0, 1, 1.0}};
  try {
    (void)apps::prescribe(f, e, c, e.empty() ? "corners.txt" : "edges.txt");
  } catch (const InvalidInput& err) {
    CHECK(f.edge_sums.size() == 1);
    CHECK(f.corner_angles.empty());
    return err.what();
  }
  FAIL("accepted");
  return {};
}
} // namespace

TEST_CASE("prescribe: records are added or replace the same edge or corner") {
  format::AngleField f = cube_field();
  const angles::Topology topo = angles::build_topology(f.tets, static_cast<int>(f.n_vertices));
  const auto [a, b] = topo.edges[0];
  const int v0 = f.tets(0, 0), v1 = f.tets(0, 1), v2 = f.tets(0, 2);  // a face of tet 0 (opposite vertex 3)
  auto r = apps::prescribe(f, edges(fmt::format("{} {} 90\n", a, b), AngleUnit::degrees),
                           corners(fmt::format("# a corner\n{} {} {} 0.5\n", v0, v1, v2)), "p.txt");
  CHECK(r.edges_added == 1);
  CHECK(r.corners_added == 1);
  REQUIRE(f.edge_sums.size() == 1);
  CHECK(f.edge_sums[0].value == doctest::Approx(std::numbers::pi / 2));
  // The same edge in the other order and the same corner with b, c swapped replace the values.
  r = apps::prescribe(f, edges(fmt::format("{} {} 2.5\n", b, a)), corners(fmt::format("{} {} {} 0.75\n", v0, v2, v1)), "q.txt");
  CHECK(r.edges_replaced == 1);
  CHECK(r.corners_replaced == 1);
  CHECK(r.edges_added + r.corners_added == 0);
  REQUIRE(f.edge_sums.size() == 1);
  CHECK(f.edge_sums[0].value == 2.5);
  REQUIRE(f.corner_angles.size() == 1);
  CHECK(f.corner_angles[0].value == 0.75);
  // The prescriptions are live constraints: the summary now evaluates them.
  const angles::FieldSummary s = angles::summarize(f);
  CHECK(s.n_edge_sums == 1);
  CHECK(s.n_corner_angles == 1);
}

TEST_CASE("prescribe: unknown edges and corners and impossible sums are errors naming the file") {
  const format::AngleField f = cube_field();
  const angles::Topology topo = angles::build_topology(f.tets, static_cast<int>(f.n_vertices));
  const int last = static_cast<int>(f.n_vertices) - 1;  // (0,0,0) and (1,1,1): no edge joins them
  std::string m = rejected(edges(fmt::format("0 {} 3\n", last)), {});
  CHECK(test::contains(m, "edges.txt: "));
  CHECK(test::contains(m, "not an edge of the mesh"));
  CHECK(test::contains(rejected(edges("0 999 3\n"), {}), "not an edge of the mesh"));
  // An edge with k tets around it cannot hold a sum of k pi or more (Sec. 5.1).
  const int e = 0;
  const int k = topo.wheel_offsets[e + 1] - topo.wheel_offsets[e];
  m = rejected(edges(fmt::format("{} {} {}\n", topo.edges[e][0], topo.edges[e][1], k * std::numbers::pi + 0.01)), {});
  CHECK(test::contains(m, "edges.txt: prescribed edge sum"));
  CHECK(test::contains(m, fmt::format("the edge has {} tets", k)));
  // A corner of a triangle that is no face of the mesh.
  m = rejected({}, corners(fmt::format("0 {} 1 1.0\n", last)));
  CHECK(test::contains(m, "corners.txt: prescribed corner at vertex 0"));
  CHECK(test::contains(m, "the triangle is not a face of the mesh"));
}

TEST_CASE("prescribe: malformed prescription files are format errors with the line") {
  const auto format_error = [](const std::function<void()>& read) {
    try {
      read();
    } catch (const FormatError& e) {
      return std::string(e.what());
    }
    FAIL("read");
    return std::string();
  };
  CHECK(test::contains(format_error([] { (void)edges("0 1 2\n0 1\n"); }), "edges.txt: line 2: expected 2 vertex ids and a value"));
  CHECK(test::contains(format_error([] { (void)edges("1 0 2\n0 1 3\n"); }), "edges.txt: line 2: edge 0 1 is prescribed twice"));
  CHECK(test::contains(format_error([] { (void)edges("0 x 2\n"); }), "'x' is not a vertex id"));
  CHECK(test::contains(format_error([] { (void)corners("0 1 2 200\n", AngleUnit::degrees); }), "corners.txt: line 1: a corner angle must be below pi"));
}
