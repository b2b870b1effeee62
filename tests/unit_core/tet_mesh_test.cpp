// SPDX-License-Identifier: GPL-3.0-or-later
#include "test_support.hpp"

#include <dihedra/core/tet_mesh.hpp>

#include <doctest/doctest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <map>

using namespace dihedra;

TEST_CASE("tet mesh: generated cube meshes are positively oriented with the right counts") {
  for (int n : {1, 2, 4}) {
    const TetMesh m = test::cube_mesh(n, 0.3, 7);
    CHECK(m.V.rows() == (n + 1) * (n + 1) * (n + 1));
    CHECK(m.T.rows() == 6 * n * n * n);
    double volume = 0;
    for (int t = 0; t < m.T.rows(); ++t) {
      const double v = signed_volume(m.V, m.T.row(t).transpose());
      CHECK(v > 0);
      volume += v;
    }
    CHECK(volume == doctest::Approx(1.0).epsilon(1e-12));  // jitter moves interior vertices only
  }
}

TEST_CASE("tet mesh: boundary faces of a cube mesh are outward and cover the surface") {
  const int n = 3;
  const TetMesh m = test::cube_mesh(n);
  std::vector<std::pair<int, int>> owner;
  const TriIndices F = boundary_faces(m.T, &owner);
  CHECK(F.rows() == 6 * 2 * n * n);
  REQUIRE(owner.size() == static_cast<size_t>(F.rows()));
  double area = 0;
  Eigen::Vector3d flux = Eigen::Vector3d::Zero();
  const Eigen::Vector3d centre(0.5, 0.5, 0.5);
  for (int f = 0; f < F.rows(); ++f) {
    const Eigen::Vector3d a = m.V.row(F(f, 0)), b = m.V.row(F(f, 1)), c = m.V.row(F(f, 2));
    const Eigen::Vector3d n2 = (b - a).cross(c - a);
    area += 0.5 * n2.norm();
    flux += n2;
    CHECK(n2.dot((a + b + c) / 3 - centre) > 0);  // outward on a convex shape
    CHECK(m.T(owner[f].first, owner[f].second) != F(f, 0));  // the owner's local face excludes the apex
  }
  CHECK(area == doctest::Approx(6.0));
  CHECK(flux.norm() < 1e-12);  // a closed surface
  // Each boundary edge is used by exactly two boundary triangles.
  std::map<std::pair<int, int>, int> uses;
  for (int f = 0; f < F.rows(); ++f)
    for (int e = 0; e < 3; ++e) {
      int a = F(f, e), b = F(f, (e + 1) % 3);
      uses[{std::min(a, b), std::max(a, b)}]++;
    }
  for (const auto& [edge, count] : uses) CHECK(count == 2);
}

TEST_CASE("tet mesh: ball mesh is positively oriented and inside the unit ball") {
  const TetMesh m = test::ball_mesh(4);
  for (int t = 0; t < m.T.rows(); ++t) CHECK(signed_volume(m.V, m.T.row(t).transpose()) > 0);
  CHECK(m.V.rowwise().norm().maxCoeff() == doctest::Approx(1.0));
}
