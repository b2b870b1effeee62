// SPDX-License-Identifier: GPL-3.0-or-later
// Shape interpolation (Sec. 5.2): poses reproduced at t = 0 and 1, weights, connectivity,
// the similarity record, and frames of a twisted bar without inverted tets.
#include <dihedra/angles/dihedral.hpp>
#include <dihedra/angles/summary.hpp>
#include <dihedra/apps/generate.hpp>
#include <dihedra/apps/interpolate.hpp>
#include <dihedra/core/errors.hpp>
#include <dihedra/flatten/flatten.hpp>
#include <dihedra/reconstruct/reconstruct.hpp>

#include "test_support.hpp"

#include <doctest/doctest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <functional>
#include <numbers>

using namespace dihedra;

namespace {

// A small bar (12 x 3 x 3 cells, 648 tets, length 4) and its poses twisted about its axis.
const TetMesh& bar() {
  static const TetMesh m = apps::bar_mesh(648, 4);
  return m;
}
TetMesh twisted_bar(double degrees) {
  TetMesh m = bar();
  m.V = apps::twisted(m.V, degrees);
  return m;
}
double diagonal(const Positions& V) { return (V.colwise().maxCoeff() - V.colwise().minCoeff()).norm(); }
double rms(const Positions& a, const Positions& b) { return std::sqrt((a - b).squaredNorm() / a.rows()); }

// One frame as the pipeline makes it: flatten, then reconstruct (placed by simt).
reconstruct::Result frame(format::AngleField field, flatten::Report* flat = nullptr) {
  const flatten::Report r = flatten::flatten(field);
  REQUIRE_MESSAGE(r.converged, "flatten did not converge: " << r.solver);
  if (flat) *flat = r;
  return reconstruct::reconstruct(field);
}

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const InvalidInput& e) {
    return e.what();
  }
  FAIL("no InvalidInput thrown");
  return {};
}

} // namespace

TEST_CASE("interpolate: t equal 0 and 1 reproduce the poses") {
  const TetMesh a = bar(), b = twisted_bar(200);
  const std::vector<format::AngleField> poses{angles::angle_field_of(a), angles::angle_field_of(b)};
  for (double t : {0.0, 1.0}) {
    INFO("t = " << t);
    const TetMesh& pose = t == 0 ? a : b;
    const reconstruct::Result r = frame(apps::interpolate(poses, apps::two_pose_weights(t)));
    CHECK(r.report.placed_by_similarity);
    CHECK(r.report.n_inverted == 0);
    // Placed by the record alone (no fit to the answer): centroid, volume and rotation.
    CHECK(rms(r.V, pose.V) < 1e-6 * diagonal(pose.V));
    CHECK(apps::aligned_rms(r.V, pose.V, pose.T) < 1e-6 * diagonal(pose.V));
  }
}

TEST_CASE("interpolate: the automatic bound keeps poses with small angles") {
  // Flat cells (1 x 1 x 0.04): dihedral angles near 2.3 degrees, below Table 2's 0.1 rad.
  TetMesh flat = apps::box_mesh(4, 4, 2, Eigen::Vector3d::Zero(), Eigen::Vector3d(4, 4, 0.08));
  const format::AngleField pose = angles::angle_field_of(flat);
  const double smallest = pose.angles.minCoeff();
  REQUIRE(smallest < 0.05);
  CHECK(apps::pose_angle_bound({pose, pose}) == 0.5 * smallest);
  CHECK(apps::pose_angle_bound({angles::angle_field_of(bar())}) == 0.1);
  apps::InterpolateOptions o;
  o.auto_theta_bound = true;
  apps::InterpolateReport rep;
  const format::AngleField f = apps::interpolate({pose, pose}, {1.0, 0.0}, {}, o, &rep);
  REQUIRE(f.theta_bound);
  CHECK(*f.theta_bound == 0.5 * smallest);
  CHECK(rep.theta_bound == f.theta_bound);
  CHECK(rms(frame(f).V, flat.V) < 1e-6 * diagonal(flat.V));
  // With the default bound the flattener must move the small angles: the pose is not kept.
  CHECK(rms(frame(apps::interpolate({pose, pose}, {1.0, 0.0})).V, flat.V) > 1e-3 * diagonal(flat.V));
  o.auto_theta_bound = false;
  o.theta_bound = 1.0;
  CHECK(test::contains(error_of([&] { (void)apps::interpolate({pose}, {1.0}, {}, o); }), "angle bound 1 is not in [0, pi/4)"));
}

TEST_CASE("interpolate: weights are validated and normalized") {
  CHECK(test::contains(error_of([] { (void)apps::checked_weights({0.5, 0.5}, 3); }), "2 weights for 3 poses"));
  CHECK(test::contains(error_of([] { (void)apps::checked_weights({1.5, -0.5}, 2); }), "weight 1 is -0.5"));
  CHECK(test::contains(error_of([] { (void)apps::checked_weights({std::nan(""), 1}, 2); }), "weight 0 is nan"));
  CHECK(test::contains(error_of([] { (void)apps::checked_weights({0.5, 0.6}, 2); }), "the weights sum to 1.1"));
  CHECK(test::contains(error_of([] { (void)apps::two_pose_weights(1.25); }), "t = 1.25 is not in [0, 1]"));
  CHECK(test::contains(error_of([] { (void)apps::two_pose_weights(-0.1); }), "t = -0.1"));
  // Typed weights that sum to 1 within 1e-6 are accepted and scaled to sum exactly to 1.
  const std::vector<double> w = apps::checked_weights({0.333, 0.333, 0.3340001}, 3);
  CHECK(std::abs(w[0] + w[1] + w[2] - 1) < 1e-15);
  CHECK(w[2] > w[0]);
  const std::vector<double> two = apps::two_pose_weights(0.25);
  CHECK(two == std::vector<double>{0.75, 0.25});
  const auto field = angles::angle_field_of(bar());
  CHECK(test::contains(error_of([&] { (void)apps::interpolate({field, field}, {1.0}); }), "1 weights for 2 poses"));
  CHECK(test::contains(error_of([] { (void)apps::interpolate({}, {}); }), "no pose given"));
}

TEST_CASE("interpolate: mismatched connectivity is rejected") {
  const format::AngleField a = angles::angle_field_of(bar());
  format::AngleField b = a;
  std::swap(b.tets(7, 2), b.tets(7, 3));  // same vertices, another local order: another field
  const std::string m = error_of([&] { (void)apps::interpolate({a, b}, {0.5, 0.5}, {"A.daf", "B.daf"}); });
  CHECK(test::contains(m, "B.daf: connectivity differs from A.daf: tet 7 is"));
  const format::AngleField other = angles::angle_field_of(apps::bar_mesh(1000, 4));
  CHECK(test::contains(error_of([&] { (void)apps::interpolate({a, other}, {0.5, 0.5}); }), "pose 1: connectivity differs from pose 0"));
  format::AngleField c = a;
  c.theta_bound = 0.2;
  CHECK(test::contains(error_of([&] { (void)apps::interpolate({a, c}, {0.5, 0.5}); }), "its angle bound (BNDS) differ"));
}

TEST_CASE("interpolate: angles and record are the weighted poses") {
  const TetMesh p0 = bar(), p1 = twisted_bar(90), p2 = twisted_bar(-60);
  std::vector<format::AngleField> poses{angles::angle_field_of(p0), angles::angle_field_of(p1), angles::angle_field_of(p2)};
  const std::vector<double> w{0.2, 0.3, 0.5};
  apps::InterpolateReport rep;
  const format::AngleField f = apps::interpolate(poses, w, {}, {}, &rep);
  CHECK((f.angles - (0.2 * poses[0].angles + 0.3 * poses[1].angles + 0.5 * poses[2].angles)).cwiseAbs().maxCoeff() < 1e-15);
  REQUIRE(f.positions);
  CHECK(*f.positions == p2.V);  // the pose of largest weight
  CHECK(rep.carried_pose == 2);
  REQUIRE(f.similarity);
  const auto m0 = reconstruct::solid_moments(p0.V, p0.T), m1 = reconstruct::solid_moments(p1.V, p1.T),
             m2 = reconstruct::solid_moments(p2.V, p2.T);
  CHECK(f.similarity->volume == doctest::Approx(0.2 * m0.volume + 0.3 * m1.volume + 0.5 * m2.volume).epsilon(1e-14));
  CHECK((f.similarity->centroid - (0.2 * m0.centroid + 0.3 * m1.centroid + 0.5 * m2.centroid)).norm() < 1e-14);
  CHECK(f.similarity->weights == w);
  CHECK(f.provenance.back().rfind("interpolate: weights", 0) == 0);

  apps::InterpolateOptions none;
  none.positions = apps::CarryPositions::none;
  CHECK_FALSE(apps::interpolate(poses, w, {}, none).positions);
  poses[1].positions.reset();  // a pose without positions: no record can be made
  const format::AngleField g = apps::interpolate(poses, w, {}, {}, &rep);
  CHECK_FALSE(g.similarity);
  CHECK_FALSE(rep.similarity);
}

TEST_CASE("interpolate: the recorded rotation is the slerp of the pose rotations") {
  // Pose 1 is pose 0 turned rigidly by 120 degrees: the angles agree, and the frame at t must
  // be pose 0 turned by 120 t degrees about its centre of gravity (rotation interpolated,
  // centre and volume kept), whatever frame the reconstruction starts in.
  const TetMesh p0 = twisted_bar(40);
  const Eigen::Vector3d axis = Eigen::Vector3d(0.3, -1, 0.5).normalized();
  const auto m0 = reconstruct::solid_moments(p0.V, p0.T);
  const auto turned = [&](double degrees) {
    Positions V = p0.V;
    const Eigen::Matrix3d R = Eigen::AngleAxisd(degrees * std::numbers::pi / 180, axis).toRotationMatrix();
    for (Eigen::Index v = 0; v < V.rows(); ++v) V.row(v) = (R * (p0.V.row(v).transpose() - m0.centroid) + m0.centroid).transpose();
    return V;
  };
  TetMesh p1 = p0;
  p1.V = turned(120);
  const std::vector<format::AngleField> poses{angles::angle_field_of(p0), angles::angle_field_of(p1)};
  apps::InterpolateReport rep;
  const format::AngleField f = apps::interpolate(poses, apps::two_pose_weights(0.25), {}, {}, &rep);
  CHECK(rep.rotation_degrees == doctest::Approx(30).epsilon(1e-9));
  const reconstruct::Result r = frame(f);
  CHECK(rms(r.V, turned(30)) < 1e-6 * diagonal(p0.V));
}

TEST_CASE("interpolate: twisted bar frames have no inverted tets") {
  // Position interpolation of a 200 degree twist collapses the cross-sections near the far
  // end (where the twist passes 180 degrees); angle interpolation keeps every tet sound.
  const TetMesh a = bar(), b = twisted_bar(200);
  const std::vector<format::AngleField> poses{angles::angle_field_of(a), angles::angle_field_of(b)};
  for (double t : {0.25, 0.5, 0.75}) {
    INFO("t = " << t);
    flatten::Report flat;
    const reconstruct::Result r = frame(apps::interpolate(poses, apps::two_pose_weights(t)), &flat);
    const apps::FrameQuality q = apps::frame_quality(a.V, r.V, a.T);
    CHECK(q.n_inverted == 0);
    CHECK(q.max_condition < 3);
    CHECK(flat.solver == "gauss-newton/positions");  // the carried pose is an immersion
    const Positions linear = (1 - t) * a.V + t * b.V;
    const apps::FrameQuality lq = apps::frame_quality(a.V, linear, a.T);
    if (t == 0.5) CHECK(lq.max_condition > 10 * q.max_condition);
    // Volume: the record interpolates the poses' volumes; position interpolation loses some.
    const double va = reconstruct::solid_moments(a.V, a.T).volume, vb = reconstruct::solid_moments(b.V, b.T).volume;
    CHECK(q.volume == doctest::Approx((1 - t) * va + t * vb).epsilon(1e-9));
    CHECK(lq.volume < q.volume);
  }
}
