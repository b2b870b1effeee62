// SPDX-License-Identifier: GPL-3.0-or-later
#include "test_support.hpp"

#include <dihedra/angles/dihedral.hpp>
#include <dihedra/angles/tetrahedralize.hpp>
#include <dihedra/angles/topology.hpp>
#include <dihedra/core/errors.hpp>
#include <dihedra/format/mesh_io.hpp>

#include <doctest/doctest.h>

#include <algorithm>
#include <array>
#include <set>

using namespace dihedra;

namespace {
TriangleMesh bundled_sphere() { return format::read_surface(std::string(std::getenv("DIHEDRA_SOURCE")) + "/data/sphere.off"); }

std::set<std::array<int, 3>> sorted_triangles(const TriIndices& F) {
  std::set<std::array<int, 3>> s;
  for (int f = 0; f < F.rows(); ++f) {
    std::array<int, 3> t{F(f, 0), F(f, 1), F(f, 2)};
    std::sort(t.begin(), t.end());
    s.insert(t);
  }
  return s;
}
} // namespace

TEST_CASE("tetrahedralize: the bundled sphere becomes a positive topological ball keeping its surface") {
  const TriangleMesh surface = bundled_sphere();
  const TetMesh mesh = angles::tetrahedralize(surface);
  REQUIRE(mesh.T.rows() > 100);
  const auto quality = angles::tet_quality(mesh.V, mesh.T);
  CHECK(quality.n_inverted == 0);
  CHECK(quality.n_degenerate == 0);
  const auto topology = angles::build_topology(mesh.T, static_cast<int>(mesh.V.rows()));
  CHECK(topology.report.ball);
  // -Y: the boundary is exactly the input surface, and the first vertices are the input's.
  CHECK(sorted_triangles(boundary_faces(mesh.T)) == sorted_triangles(surface.F));
  CHECK(mesh.V.topRows(surface.V.rows()) == surface.V);
  // Every boundary triangle knows which input triangle it is (labels reach the boundary).
  REQUIRE(mesh.face_refs.size() == static_cast<size_t>(mesh.F.rows()));
  for (int f = 0; f < mesh.F.rows(); ++f) {
    const int ref = mesh.face_refs[f];
    REQUIRE(ref >= 0);
    REQUIRE(ref < surface.F.rows());
    std::array<int, 3> a{mesh.F(f, 0), mesh.F(f, 1), mesh.F(f, 2)}, b{surface.F(ref, 0), surface.F(ref, 1), surface.F(ref, 2)};
    std::sort(a.begin(), a.end());
    std::sort(b.begin(), b.end());
    CHECK(a == b);
  }
}

TEST_CASE("tetrahedralize: a volume bound refines the mesh") {
  const TriangleMesh surface = bundled_sphere();
  angles::TetrahedralizeOptions fine;
  fine.max_volume = 0.002;
  CHECK(angles::tetrahedralize(surface, fine).T.rows() > angles::tetrahedralize(surface).T.rows());
}

TEST_CASE("tetrahedralize: an open or self-intersecting surface is refused with a message") {
  TriangleMesh open = bundled_sphere();
  open.F.conservativeResize(open.F.rows() - 1, 3);  // a hole
  CHECK_THROWS_AS((void)angles::tetrahedralize(open), InvalidInput);
  TriangleMesh crossing = bundled_sphere();
  crossing.V.row(0) = -1.5 * crossing.V.row(0);  // push a vertex out through the opposite side
  CHECK_THROWS_AS((void)angles::tetrahedralize(crossing), InvalidInput);
  angles::TetrahedralizeOptions bad;
  bad.radius_edge_ratio = 0.5;
  CHECK_THROWS_AS((void)angles::tetrahedralize(bundled_sphere(), bad), InvalidInput);
}

TEST_CASE("tetrahedralize: a run over the time limit is stopped with an error") {
  angles::TetrahedralizeOptions slow;
  slow.max_volume = 1e-7;  // millions of tets: far more than a millisecond of work
  slow.time_limit_seconds = 0.05;
  try {
    (void)angles::tetrahedralize(bundled_sphere(), slow);
    FAIL("expected a time-out");
  } catch (const InvalidInput& e) {
    CHECK(std::string(e.what()).find("did not finish") != std::string::npos);
  }
}
