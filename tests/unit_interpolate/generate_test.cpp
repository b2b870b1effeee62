// SPDX-License-Identifier: GPL-3.0-or-later
// Generated meshes and poses: counts, orientation, and the geometric promise of each deformation.
#include <dihedra/angles/dihedral.hpp>
#include <dihedra/angles/topology.hpp>
#include <dihedra/apps/generate.hpp>
#include <dihedra/core/errors.hpp>
#include <dihedra/reconstruct/reconstruct.hpp>

#include <doctest/doctest.h>

#include <cmath>
#include <numbers>

using namespace dihedra;

namespace {
double pair_distance(const Positions& V, int a, int b) { return (V.row(a) - V.row(b)).norm(); }
} // namespace

TEST_CASE("generate: the bar has about the requested tets and is a positive ball") {
  const TetMesh m = apps::bar_mesh(9000, 7);
  CHECK(m.T.rows() == 9072);  // 6 x 6 x 42 cells of 6 tets
  CHECK(m.V.rows() == 7 * 7 * 43);
  const angles::TetQuality q = angles::tet_quality(m.V, m.T);
  CHECK(q.n_inverted == 0);
  CHECK(q.n_degenerate == 0);
  const angles::Topology topo = angles::build_topology(m.T, static_cast<int>(m.V.rows()));
  CHECK(topo.report.ball);
  CHECK(topo.report.consistently_oriented);
  CHECK(reconstruct::solid_moments(m.V, m.T).volume == doctest::Approx(7.0).epsilon(1e-12));
  CHECK(m.V.col(1).minCoeff() == -0.5);
  CHECK(m.V.col(0).maxCoeff() == doctest::Approx(7.0));
  CHECK_THROWS_AS((void)apps::bar_mesh(5), InvalidInput);
  CHECK_THROWS_AS((void)apps::bar_mesh(100, 0), InvalidInput);
  CHECK_THROWS_AS((void)apps::box_mesh(0, 1, 1, Eigen::Vector3d::Zero(), Eigen::Vector3d::Ones()), InvalidInput);
}

TEST_CASE("generate: the ball and the cube are positive balls") {
  for (const TetMesh& m : {apps::ball_mesh(6), apps::box_mesh(3, 4, 5, Eigen::Vector3d(-1, 0, 2), Eigen::Vector3d(1, 1, 3))}) {
    CHECK(angles::tet_quality(m.V, m.T).n_inverted == 0);
    CHECK(angles::build_topology(m.T, static_cast<int>(m.V.rows())).report.ball);
  }
  const TetMesh ball = apps::ball_mesh(6);
  CHECK(ball.V.rowwise().norm().maxCoeff() == doctest::Approx(1.0));
}

TEST_CASE("generate: twist and bend keep every tet positive and do what they say") {
  const TetMesh bar = apps::bar_mesh(2000, 8);
  const int end = static_cast<int>(bar.V.rows()) - 1;  // vertex (nx, ny, nz): corner at x = length, y = z = 0.5
  for (double degrees : {200.0, -200.0, 360.0}) {
    INFO("twist " << degrees);
    const Positions V = apps::twisted(bar.V, degrees);
    CHECK(angles::tet_quality(V, bar.T).n_inverted == 0);
    // The far corner turned by `degrees` about the x axis; x never changes.
    const double a = std::atan2(V(end, 2), V(end, 1)) - std::atan2(0.5, 0.5);
    CHECK(std::remainder(a - degrees * std::numbers::pi / 180, 2 * std::numbers::pi) == doctest::Approx(0).scale(1));
    CHECK((V.col(0) - bar.V.col(0)).cwiseAbs().maxCoeff() == 0);
  }
  CHECK(apps::twisted(bar.V, 0) == bar.V);
  for (double degrees : {90.0, 180.0, 300.0}) {
    INFO("bend " << degrees);
    const Positions V = apps::bent(bar.V, degrees);
    CHECK(angles::tet_quality(V, bar.T).n_inverted == 0);
    // The centre line (y = 0) keeps its length; a vertex at y = 0.5 ends on the inner radius.
    const double length = bar.V.col(0).maxCoeff(), radius = length / (degrees * std::numbers::pi / 180);
    const Eigen::RowVector3d centre(0, radius, 0);
    for (Eigen::Index v = 0; v < V.rows(); ++v) CHECK((V.row(v) - centre).head<2>().norm() == doctest::Approx(radius - bar.V(v, 1)));
  }
  CHECK_THROWS_AS((void)apps::bent(bar.V, 2000), InvalidInput);  // radius below the half-width
}

TEST_CASE("generate: rotate_part moves the part rigidly and leaves the rest") {
  const TetMesh m = apps::bar_mesh(3000, 6);
  apps::RotatePart part;
  part.axis = Eigen::Vector3d::UnitZ();
  part.normal = Eigen::Vector3d::UnitX();
  part.at = 0.5;
  part.blend = 0.4;  // the band must be wide: the map's Jacobian is 1 - y dphi/dx, y up to 1/2
  part.degrees = 120;
  const Positions V = apps::rotate_part(m.V, part);
  CHECK(angles::tet_quality(V, m.T).n_inverted == 0);
  const double length = m.V.col(0).maxCoeff();
  std::vector<int> fixed, rigid;
  for (int v = 0; v < m.V.rows(); ++v) {
    if (m.V(v, 0) <= 0.5 * length) fixed.push_back(v);
    if (m.V(v, 0) >= 0.9 * length) rigid.push_back(v);
  }
  for (int v : fixed) CHECK(V.row(v) == m.V.row(v));
  REQUIRE(rigid.size() > 10);
  for (size_t i = 1; i < rigid.size(); i += 7)  // distances inside the part are kept
    CHECK(pair_distance(V, rigid[0], rigid[i]) == doctest::Approx(pair_distance(m.V, rigid[0], rigid[i])).epsilon(1e-12));
  // The far end turned by 120 degrees about z: its direction from the joint changed by that.
  const Eigen::RowVector3d before = m.V.row(rigid.back()) - m.V.row(rigid[0]), after = V.row(rigid.back()) - V.row(rigid[0]);
  CHECK(std::acos(before.head<2>().normalized().dot(after.head<2>().normalized())) * 180 / std::numbers::pi ==
        doctest::Approx(120).epsilon(1e-9));
  part.blend = 0;
  CHECK_THROWS_AS((void)apps::rotate_part(m.V, part), InvalidInput);
  part.blend = 0.4;
  part.axis = Eigen::Vector3d::Zero();
  CHECK_THROWS_AS((void)apps::rotate_part(m.V, part), InvalidInput);
}
