// SPDX-License-Identifier: GPL-3.0-or-later
// Derivatives of one tet's angles with respect to positions and lengths, by central differences.
#include "tet_geometry.hpp"

#include <dihedra/angles/dihedral.hpp>
#include <dihedra/core/local_edges.hpp>
#include <test_support.hpp>

#include <doctest/doctest.h>

using namespace dihedra::flatten::detail;

namespace {
Corners corners_of(const dihedra::TetMesh& m) {
  Corners P;
  for (int v = 0; v < 4; ++v) P.row(v) = m.V.row(m.T(0, v));
  return P;
}
Angles6 lengths_of(const Corners& P) {
  Angles6 l;
  for (int c = 0; c < 6; ++c) l[c] = (P.row(dihedra::kEdgeVertices[c][0]) - P.row(dihedra::kEdgeVertices[c][1])).norm();
  return l;
}
} // namespace

TEST_CASE("flatten geometry: position Jacobian matches central differences") {
  for (unsigned seed = 1; seed <= 20; ++seed) {
    const auto mesh = dihedra::test::random_tet(seed);
    Corners P = corners_of(mesh);
    Angles6 theta;
    PositionJacobian J;
    REQUIRE(dihedral_jacobian(P, theta, &J) > 0);
    const auto reference = dihedra::angles::dihedral_angles(mesh.V, mesh.T);
    CHECK((theta.transpose() - reference.row(0)).cwiseAbs().maxCoeff() < 1e-12);
    const double h = 1e-6;
    double err = 0;
    for (int x = 0; x < 12; ++x) {
      Corners Pp = P, Pm = P;
      Pp(x / 3, x % 3) += h;
      Pm(x / 3, x % 3) -= h;
      Angles6 tp, tm;
      dihedral_jacobian(Pp, tp, nullptr);
      dihedral_jacobian(Pm, tm, nullptr);
      err = std::max(err, ((tp - tm) / (2 * h) - J.col(x)).cwiseAbs().maxCoeff());
    }
    CHECK(err < 1e-6);
  }
}

TEST_CASE("flatten geometry: trilateration reproduces the lengths with positive orientation") {
  for (unsigned seed = 1; seed <= 20; ++seed) {
    const Angles6 l = lengths_of(corners_of(dihedra::test::random_tet(seed)));
    Corners P;
    REQUIRE(trilaterate(l, P));
    CHECK((lengths_of(P) - l).cwiseAbs().maxCoeff() < 1e-12);
    Angles6 theta;
    CHECK(dihedral_jacobian(P, theta, nullptr) > 0);
  }
  Angles6 flat;
  flat << 1, 1, 1, 1, 1, 2.5;  // one edge longer than two others together: no tet
  Corners P;
  CHECK_FALSE(trilaterate(flat, P));
}

TEST_CASE("flatten geometry: length Jacobian matches central differences") {
  for (unsigned seed = 1; seed <= 20; ++seed) {
    const Angles6 l = lengths_of(corners_of(dihedra::test::random_tet(seed)));
    Angles6 theta;
    LengthJacobian J;
    REQUIRE(length_jacobian(l, theta, &J));
    const double h = 1e-6;
    double err = 0;
    for (int c = 0; c < 6; ++c) {
      Angles6 lp = l, lm = l, tp, tm;
      lp[c] += h;
      lm[c] -= h;
      REQUIRE(length_jacobian(lp, tp, nullptr));
      REQUIRE(length_jacobian(lm, tm, nullptr));
      err = std::max(err, ((tp - tm) / (2 * h) - J.col(c)).cwiseAbs().maxCoeff());
    }
    CHECK(err < 1e-6);
    // Angles do not change with scale (Schlaefli-type identity: J l = 0).
    CHECK((J * l).cwiseAbs().maxCoeff() < 1e-9);
  }
}

TEST_CASE("flatten geometry: lengths from angles are the real lengths up to scale") {
  for (unsigned seed = 1; seed <= 20; ++seed) {
    const auto mesh = dihedra::test::random_tet(seed);
    const Angles6 l = lengths_of(corners_of(mesh));
    const Angles6 theta = dihedra::angles::dihedral_angles(mesh.V, mesh.T).row(0).transpose();
    const Angles6 ratio = lengths_from_angles(theta).cwiseQuotient(l);
    CHECK(ratio.maxCoeff() / ratio.minCoeff() - 1 < 1e-10);
  }
}
