// SPDX-License-Identifier: GPL-3.0-or-later
// Placement by a similarity record (simt, Sec. 5.2): solid moments, apply_similarity, and
// reconstruct() choosing simt over the fit to the source positions.
#include "test_support.hpp"

#include <dihedra/angles/dihedral.hpp>
#include <dihedra/core/errors.hpp>
#include <dihedra/reconstruct/reconstruct.hpp>

#include <doctest/doctest.h>

#include <Eigen/Geometry>

using namespace dihedra;
namespace rec = dihedra::reconstruct;

namespace {
// x -> s Q x + t for a fixed rotation Q.
Positions moved(const Positions& V, double scale, const Eigen::Vector3d& t, double degrees = 70) {
  const Eigen::Matrix3d Q = Eigen::AngleAxisd(degrees * M_PI / 180, Eigen::Vector3d(1, 2, -0.5).normalized()).toRotationMatrix();
  Positions out = V;
  for (Eigen::Index v = 0; v < V.rows(); ++v) out.row(v) = (scale * Q * V.row(v).transpose() + t).transpose();
  return out;
}

format::Similarity record_of(const TetMesh& m, bool reference) {
  const rec::SolidMoments mo = rec::solid_moments(m.V, m.T);
  format::Similarity s;
  s.centroid = mo.centroid;
  s.volume = mo.volume;
  s.weights = {1.0};
  if (reference) s.reference = m.V;
  return s;
}
double max_distance(const Positions& a, const Positions& b) { return (a - b).rowwise().norm().maxCoeff(); }
} // namespace

TEST_CASE("reconstruct: solid moments of a jittered cube are those of the cube") {
  // Interior jitter leaves the solid (the unit cube) unchanged: volume 1, centre (1/2, 1/2, 1/2).
  const TetMesh m = test::cube_mesh(5, 0.15, 4);
  const rec::SolidMoments mo = rec::solid_moments(m.V, m.T);
  CHECK(mo.volume == doctest::Approx(1.0).epsilon(1e-12));
  CHECK((mo.centroid - Eigen::Vector3d::Constant(0.5)).norm() < 1e-12);
  // The moments follow a similarity: the volume scales by s^3, the centre moves with the map.
  const Positions shifted = moved(m.V, 2.0, Eigen::Vector3d(1, -2, 3));
  const rec::SolidMoments ms = rec::solid_moments(shifted, m.T);
  CHECK(ms.volume == doctest::Approx(8.0).epsilon(1e-12));
  CHECK((ms.centroid - moved(Positions(mo.centroid.transpose()), 2.0, Eigen::Vector3d(1, -2, 3)).row(0).transpose()).norm() < 1e-12);
}

TEST_CASE("reconstruct: apply_similarity undoes any similarity") {
  const TetMesh m = test::ball_mesh(4);
  for (bool reference : {true, false}) {
    INFO("reference " << reference);
    const format::Similarity s = record_of(m, reference);
    Positions V = moved(m.V, 0.37, Eigen::Vector3d(5, 6, -7));
    rec::apply_similarity(V, m.T, s);
    const rec::SolidMoments after = rec::solid_moments(V, m.T);
    CHECK(after.volume == doctest::Approx(s.volume).epsilon(1e-12));
    CHECK((after.centroid - s.centroid).norm() < 1e-12);
    if (reference) {
      CHECK(max_distance(V, m.V) < 1e-12);
    } else {
      // No reference: the rotation stays, so the result is the rotated ball, scaled and moved.
      const Positions want = moved(m.V, 1.0, Eigen::Vector3d::Zero());
      const rec::SolidMoments w = rec::solid_moments(want, m.T);
      Positions expect = want;
      for (Eigen::Index v = 0; v < want.rows(); ++v) expect.row(v) = want.row(v) - w.centroid.transpose() + s.centroid.transpose();
      CHECK(max_distance(V, expect) < 1e-12);
    }
  }
}

TEST_CASE("reconstruct: apply_similarity leaves unused vertices and rejects bad input") {
  TetMesh m = test::cube_mesh(2);
  m.V.conservativeResize(m.V.rows() + 1, 3);
  m.V.row(m.V.rows() - 1) << 9, 9, 9;  // a vertex no tet uses
  format::Similarity s = record_of(m, true);
  Positions V = moved(m.V, 3.0, Eigen::Vector3d(1, 1, 1));
  V.row(V.rows() - 1) << -4, -4, -4;
  rec::apply_similarity(V, m.T, s);
  CHECK(V.row(V.rows() - 1) == Eigen::RowVector3d(-4, -4, -4));
  CHECK(max_distance(V.topRows(V.rows() - 1), m.V.topRows(m.V.rows() - 1)) < 1e-12);

  s.reference->conservativeResize(4, 3);
  CHECK_THROWS_AS(rec::apply_similarity(V, m.T, s), InvalidInput);
  // A mesh turned inside out has negative volume: it cannot take a positive one by scaling.
  Positions mirrored = m.V;
  mirrored.col(0) *= -1;
  s = record_of(m, false);
  CHECK_THROWS_AS(rec::apply_similarity(mirrored, m.T, s), SolverError);
}

TEST_CASE("reconstruct: the similarity record places the result instead of the source positions") {
  const TetMesh m = test::cube_mesh(4, 0.2, 9);
  TetMesh target = m;
  target.V = moved(m.V, 1.7, Eigen::Vector3d(-3, 0.5, 2), 140);
  format::AngleField f;
  f.n_vertices = m.V.rows();
  f.tets = m.T;
  f.angles = angles::dihedral_angles(m.V, m.T);
  f.positions = m.V;  // a flattening start, as an interpolated field carries
  f.similarity = record_of(target, true);
  const rec::Result r = rec::reconstruct(f);
  CHECK(r.report.placed_by_similarity);
  CHECK_FALSE(r.report.placed_on_source);
  CHECK(max_distance(r.V, target.V) < 1e-8 * 1.7);
  CHECK(r.report.n_inverted == 0);

  rec::Options no;
  no.use_similarity = false;
  const rec::Result s = rec::reconstruct(f, no);
  CHECK_FALSE(s.report.placed_by_similarity);
  CHECK(s.report.placed_on_source);
  CHECK(max_distance(s.V, m.V) < 1e-8);
}
