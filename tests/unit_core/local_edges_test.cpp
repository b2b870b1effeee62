// SPDX-License-Identifier: GPL-3.0-or-later
#include <dihedra/core/local_edges.hpp>
#include <dihedra/core/tet_mesh.hpp>

#include <doctest/doctest.h>

#include <Eigen/Geometry>
#include <set>

using namespace dihedra;

TEST_CASE("local edges: face pair and edge vertices partition the four indices") {
  for (int c = 0; c < 6; ++c) {
    std::set<int> all{kFacePair[c][0], kFacePair[c][1], kEdgeVertices[c][0], kEdgeVertices[c][1]};
    CHECK(all == std::set<int>{0, 1, 2, 3});
    CHECK(angle_column(kFacePair[c][0], kFacePair[c][1]) == c);
    CHECK(angle_column(kFacePair[c][1], kFacePair[c][0]) == c);
    CHECK(edge_column(kEdgeVertices[c][0], kEdgeVertices[c][1]) == c);
    CHECK(edge_column(kEdgeVertices[c][1], kEdgeVertices[c][0]) == c);
    // The opposite column's edge shares no vertex with this one.
    const int o = opposite_column(c);
    CHECK(std::set<int>{kEdgeVertices[c][0], kEdgeVertices[c][1], kEdgeVertices[o][0], kEdgeVertices[o][1]}.size() == 4);
  }
}

TEST_CASE("local edges: face i contains the edge of every angle between face i and another face") {
  // theta_ij sits on the edge shared by faces i and j, i.e. both faces contain its vertices.
  for (int c = 0; c < 6; ++c)
    for (int side = 0; side < 2; ++side) {
      const int f = kFacePair[c][side];
      for (int v : kEdgeVertices[c]) {
        bool found = false;
        for (int w : kFaceVertices[f]) found |= w == v;
        CHECK(found);
      }
    }
}

TEST_CASE("local edges: face vertex order gives outward normals on a positive tet") {
  Positions V(4, 3);
  V << 0.1, 0.2, -0.1, 1.3, 0.1, 0.0, 0.2, 1.1, 0.3, 0.4, 0.3, 0.9;
  REQUIRE(signed_volume(V, Eigen::Vector4i(0, 1, 2, 3)) > 0);
  for (int f = 0; f < 4; ++f) {
    const Eigen::Vector3d a = V.row(kFaceVertices[f][0]), b = V.row(kFaceVertices[f][1]), c = V.row(kFaceVertices[f][2]);
    const Eigen::Vector3d n = (b - a).cross(c - a);
    const Eigen::Vector3d apex = V.row(f);
    CHECK(n.dot(apex - a) < 0);  // the opposite vertex is behind the face
    for (int v : kFaceVertices[f]) CHECK(v != f);
  }
}
