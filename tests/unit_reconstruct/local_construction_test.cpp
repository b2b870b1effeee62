// SPDX-License-Identifier: GPL-3.0-or-later
// Local constructions (Sec. 4, Appendix C, MATH.md "Trilateration" and "Gluing").
#include "local_construction.hpp"
#include "similarity.hpp"
#include "test_support.hpp"

#include <dihedra/angles/dihedral.hpp>
#include <dihedra/core/local_edges.hpp>

#include <doctest/doctest.h>

#include <Eigen/Geometry>
#include <random>

using namespace dihedra;
using namespace dihedra::reconstruct::detail;

namespace {
EdgeLengths true_lengths(const TetMesh& m) {
  EdgeLengths l;
  for (int c = 0; c < 6; ++c) {
    const auto [a, b] = kEdgeVertices[c];
    l[c] = (m.V.row(a) - m.V.row(b)).norm();
  }
  return l;
}
// Distance of a layout to the true tet after the best similarity, relative to the longest edge.
double shape_error(const TetLayout& layout, const TetMesh& m) {
  Eigen::MatrixX3d a = layout, b(4, 3);
  for (int i = 0; i < 4; ++i) b.row(i) = m.V.row(m.T(0, i));  // layout row i is local vertex i
  apply(similarity_fit(a, b), a);
  double longest = 0;
  for (const auto& e : kEdgeVertices) longest = std::max(longest, (b.row(e[0]) - b.row(e[1])).norm());
  return (a - b).norm() / longest;
}

// Four points of a unit square lifted by +-h on the diagonals (a sliver of thickness h), one
// vertex moved by `shift` in the plane, in either orientation.
TetMesh sliver(double h, double shift, bool flip) {
  TetMesh m;
  m.V.resize(4, 3);
  m.V << 0, 0, h, 1 + shift, 0, -h, 1, 1, h, 0, 1, -h;
  m.T.resize(1, 4);
  m.T << 0, 1, 2, 3;
  if (signed_volume(m.V, m.T.row(0).transpose()) < 0) m.T << 0, 2, 1, 3;
  const Eigen::RowVector4i t = m.T.row(0);
  if (flip) m.T << t[1], t[0], t[3], t[2];  // an even relabelling
  return m;
}

double volume6(const TetLayout& p) {
  Eigen::Matrix3d d;
  for (int i = 0; i < 3; ++i) d.col(i) = (p.row(i + 1) - p.row(0)).transpose();
  return d.determinant();
}
} // namespace

TEST_CASE("reconstruct: edge lengths from angles match the tet up to one scale") {
  for (unsigned seed = 1; seed <= 50; ++seed) {
    const TetMesh m = test::random_tet(seed);
    const DihedralAngles theta = angles::dihedral_angles(m.V, m.T);
    bool clamped = true;
    const EdgeLengths l = edge_lengths(theta.row(0), clamped);
    CHECK_FALSE(clamped);
    const EdgeLengths truth = true_lengths(m);
    CHECK(l.maxCoeff() == doctest::Approx(1.0));
    const EdgeLengths ratio = truth.cwiseQuotient(l);
    CHECK((ratio.array() / ratio[0] - 1.0).abs().maxCoeff() < 1e-12);
  }
}

TEST_CASE("reconstruct: trilateration reproduces the edge lengths with positive orientation") {
  for (unsigned seed = 1; seed <= 50; ++seed) {
    const TetMesh m = test::random_tet(seed);
    const EdgeLengths truth = true_lengths(m);
    bool clamped = true;
    const TetLayout p = trilaterate(truth, clamped);
    CHECK_FALSE(clamped);
    for (int c = 0; c < 6; ++c) {
      const auto [a, b] = kEdgeVertices[c];
      CHECK((p.row(a) - p.row(b)).norm() == doctest::Approx(truth[c]).epsilon(1e-12));
    }
    // Same signed volume as the (positively oriented) source tet.
    CHECK(volume6(p) == doctest::Approx(6 * signed_volume(m.V, m.T.row(0).transpose())).epsilon(1e-10));
    CHECK(p.row(0).norm() == 0.0);
    CHECK(p(1, 1) == 0.0);
    CHECK(p(1, 2) == 0.0);
    CHECK(p(2, 2) == 0.0);
  }
}

TEST_CASE("reconstruct: degenerate angles give a finite clamped construction") {
  // Extreme angle sets and random ones (most admit no tet): never NaN, never inverted.
  std::vector<Eigen::Matrix<double, 1, 6>> cases = {
      Eigen::Matrix<double, 1, 6>::Zero(),
      Eigen::Matrix<double, 1, 6>::Constant(M_PI),
      (Eigen::Matrix<double, 1, 6>() << 0.1, 0.1, 0.1, 3.0, 3.0, 3.0).finished(),
  };
  std::mt19937 rng(17);
  std::uniform_real_distribution<double> angle(0.0, M_PI);
  for (int i = 0; i < 2000; ++i) {
    Eigen::Matrix<double, 1, 6> theta;
    for (int c = 0; c < 6; ++c) theta[c] = angle(rng);
    cases.push_back(theta);
  }
  int n_clamped = 0;
  for (const auto& theta : cases) {
    bool c1 = false, c2 = false;
    const EdgeLengths l = edge_lengths(theta, c1);
    const TetLayout p = trilaterate(l, c2);
    n_clamped += c1 || c2;
    CHECK(l.allFinite());
    CHECK(p.allFinite());
    CHECK(volume6(p) > 0);
  }
  CHECK(n_clamped >= 3 + 1000);  // the three extreme sets and most random ones
  // local_constructions counts them per tet.
  DihedralAngles field(2, 6);
  field.row(0) = cases[0];
  field.row(1).setConstant(std::acos(1.0 / 3.0));  // the regular tet
  const LocalConstructions lc = local_constructions(field);
  CHECK(lc.n_clamped == 1);
  CHECK(lc.clamped[0] == 1);
  CHECK(lc.clamped[1] == 0);
  CHECK(lc.shape[1] == doctest::Approx(1.0 / std::sqrt(2.0)));
}

TEST_CASE("reconstruct: gluing is invariant to a similarity of the source construction") {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> uni(-1, 1);
  for (int trial = 0; trial < 20; ++trial) {
    Eigen::Matrix3d tri;
    for (int k = 0; k < 3; ++k) tri.row(k) = Eigen::RowVector3d(uni(rng), uni(rng), uni(rng));
    const Eigen::Vector3d apex(uni(rng), uni(rng), uni(rng));
    // A random similarity (rotation, scale 0.3..3, translation) applied to triangle and apex.
    const Eigen::Matrix3d r = Eigen::Quaterniond::UnitRandom().toRotationMatrix();
    const double s = 0.3 + 1.35 * (uni(rng) + 1);
    const Eigen::Vector3d t(uni(rng), uni(rng), uni(rng));
    const Eigen::Matrix3d moved = ((s * tri * r.transpose()).rowwise() + t.transpose());
    const Eigen::Vector3d glued = glue_apex(moved, s * r * apex + t, tri);
    CHECK((glued - apex).norm() < 1e-12);
  }
}

TEST_CASE("reconstruct: gluing onto or from a flat triangle stays finite") {
  // Far from flat fields (a best-effort polycube of dino_cgal) give the greedy layout faces whose
  // corners coincide; the glued apex then keeps its offset instead of becoming NaN.
  Eigen::Matrix3d tri;
  tri << 0, 0, 0, 1, 0, 0, 0, 1, 0;
  Eigen::Matrix3d line;
  line << 0, 0, 0, 1, 0, 0, 2, 0, 0;
  const Eigen::Matrix3d point = Eigen::Matrix3d::Zero();
  const Eigen::Vector3d apex(0.2, 0.3, 0.8);
  for (const auto& [from, to] : {std::pair{tri, line}, std::pair{line, tri}, std::pair{point, tri}, std::pair{tri, point}}) {
    const Eigen::Vector3d glued = glue_apex(from, apex, to);
    CHECK(glued.allFinite());
    CHECK((glued - (to.row(0).transpose() + apex - from.row(0).transpose())).norm() < 1e-12);
  }
  CHECK((glue_apex(tri, apex, tri) - apex).norm() < 1e-12);  // a proper triangle glues as before
}

TEST_CASE("reconstruct: barycentric coordinates reproduce the point and sum to one") {
  const TetMesh m = test::random_tet(9);
  const TetLayout p = m.V;
  const Eigen::Vector3d q(0.3, -0.2, 0.7);
  const Eigen::Vector4d a = barycentric(p, q);
  CHECK(a.sum() == doctest::Approx(1.0));
  CHECK((p.transpose() * a - q).norm() < 1e-13);
}

TEST_CASE("reconstruct: angle layout reproduces random tets and thin slivers") {
  for (unsigned seed = 1; seed <= 50; ++seed) {
    const TetMesh m = test::random_tet(seed);
    bool clamped = true;
    const TetLayout p = angle_layout(angles::dihedral_angles(m.V, m.T).row(0), clamped);
    CHECK_FALSE(clamped);
    CHECK(volume6(p) > 0);
    CHECK(shape_error(p, m) < 1e-12);
  }
  for (const double h : {1e-2, 1e-4, 1e-6})
    for (const bool flip : {false, true}) {
      const TetMesh m = sliver(h, 0.1, flip);
      const DihedralAngles theta = angles::dihedral_angles(m.V, m.T);
      bool clamped = true;
      const TetLayout p = angle_layout(theta.row(0), clamped);
      CHECK_FALSE(clamped);
      CHECK(volume6(p) > 0);
      INFO("h " << h);
      CHECK(shape_error(p, m) < 1e-10);
      // local_constructions keeps a layout at least as good (Appendix C loses digits here).
      const LocalConstructions lc = local_constructions(theta);
      CHECK(shape_error(lc.layout[0], m) < 1e-10);
      bool unused = false;
      MESSAGE("sliver h " << h << ": Appendix C error " << shape_error(trilaterate(edge_lengths(theta.row(0), unused), unused), m)
                          << ", angle layout error " << shape_error(p, m));
    }
}

TEST_CASE("reconstruct: a tet with a needle face is rebuilt from its other faces") {
  // Vertices 1, 2, 3 nearly collinear (face 0 of area ~1e-7 of the others), as in TetGen
  // meshes that keep their input surface: the cofactors of face 0 cancel in Appendix C.
  TetMesh m;
  m.V.resize(4, 3);
  m.V << 0.3, 0.9, 0.2, 0, 0, 0, 2, 0, 0, 1, 2e-7, 1e-7;
  m.T.resize(1, 4);
  m.T << 0, 1, 2, 3;
  if (signed_volume(m.V, m.T.row(0).transpose()) < 0) m.T << 0, 2, 1, 3;
  const LocalConstructions lc = local_constructions(angles::dihedral_angles(m.V, m.T));
  CHECK(lc.n_clamped == 0);
  CHECK(shape_error(lc.layout[0], m) < 1e-6);
}
