// SPDX-License-Identifier: GPL-3.0-or-later
// The optimization pipeline of Sec. 5.4 in process: mesh2angles | angles-edit optimize |
// angles-flatten | angles2mesh on tangled meshes of genus 0 and 1. The result must have zero
// inverted tets, the input's tets, and every boundary vertex exactly where it was.
#include "test_support.hpp"

#include <dihedra/angles/dihedral.hpp>
#include <dihedra/angles/constraints.hpp>
#include <dihedra/angles/summary.hpp>
#include <dihedra/angles/topology.hpp>
#include <dihedra/apps/generate.hpp>
#include <dihedra/apps/optimize.hpp>
#include <dihedra/core/errors.hpp>
#include <dihedra/flatten/flatten.hpp>
#include <dihedra/reconstruct/reconstruct.hpp>

#include <doctest/doctest.h>

#include <map>
#include <numbers>
#include <set>

using namespace dihedra;

namespace {

/// A square ring (genus 1): an n x n x 3 box grid without the cells of its central column.
TetMesh ring_mesh(int n) {
  const TetMesh box = apps::box_mesh(n, n, 3, Eigen::Vector3d::Zero(), Eigen::Vector3d(n, n, 3));
  std::vector<Eigen::Vector4i> kept;
  for (Eigen::Index t = 0; t < box.T.rows(); ++t) {
    Eigen::Vector3d c = Eigen::Vector3d::Zero();
    for (int k = 0; k < 4; ++k) c += box.V.row(box.T(t, k)).transpose() / 4;
    const bool hole = std::abs(c.x() - n / 2.0) < 1 && std::abs(c.y() - n / 2.0) < 1;
    if (!hole) kept.push_back(box.T.row(t).transpose());
  }
  std::map<int, int> ids;
  for (const auto& t : kept)
    for (int k = 0; k < 4; ++k) ids.emplace(t[k], 0);
  TetMesh ring;
  ring.V.resize(static_cast<Eigen::Index>(ids.size()), 3);
  int next = 0;
  for (auto& [old, id] : ids) {
    id = next;
    ring.V.row(next++) = box.V.row(old);
  }
  ring.T.resize(static_cast<Eigen::Index>(kept.size()), 4);
  for (std::size_t t = 0; t < kept.size(); ++t)
    for (int k = 0; k < 4; ++k) ring.T(static_cast<Eigen::Index>(t), k) = ids[kept[t][k]];
  return ring;
}

struct Untangled {
  int inverted_before = 0, inverted_after = 0;
  double max_boundary_move = 0, min_deg = 0, max_deg = 0;
  double free_max_deg = 0;  ///< over the tets with a vertex off the boundary (the ones that move)
  int relaxed_tets = 0;
  bool converged = false;
};

Untangled untangle(const TetMesh& tangled, double theta_bound = 0.2, bool relax_bounds = true, double max_angle = 0) {
  Untangled u;
  u.inverted_before = angles::tet_quality(tangled.V, tangled.T).n_inverted;
  auto field = angles::angle_field_of(tangled);
  apps::prepare_optimization(field, theta_bound, max_angle);
  flatten::Options o;
  o.immersion = reconstruct::positions_for_flattening;
  o.relax_bounds = relax_bounds;
  const auto r = flatten::flatten(field, o);
  u.converged = r.converged;
  u.relaxed_tets = r.relaxed_tets;
  const auto rec = reconstruct::reconstruct(field);
  CHECK(rec.report.mode == "fixed");
  u.inverted_after = angles::tet_quality(rec.V, tangled.T).n_inverted;
  const TriIndices F = boundary_faces(tangled.T);
  std::set<int> boundary(F.data(), F.data() + F.size());
  for (const int v : boundary) u.max_boundary_move = std::max(u.max_boundary_move, (rec.V.row(v) - tangled.V.row(v)).norm());
  const DihedralAngles a = angles::dihedral_angles(rec.V, tangled.T);
  u.min_deg = a.minCoeff() * 180 / std::numbers::pi;
  u.max_deg = a.maxCoeff() * 180 / std::numbers::pi;
  for (Eigen::Index t = 0; t < a.rows(); ++t)
    for (int k = 0; k < 4; ++k)
      if (!boundary.count(tangled.T(t, k))) u.free_max_deg = std::max(u.free_max_deg, a.row(t).maxCoeff() * 180 / std::numbers::pi);
  return u;
}

void check_untangled(const TetMesh& mesh, const char* name) {
  const apps::Tangled t = apps::tangled(mesh, 0.1, 7);
  TetMesh tangled = mesh;
  tangled.V = t.V;
  const Untangled u = untangle(tangled);
  MESSAGE(std::string(name) << ": " << mesh.T.rows() << " tets, inverted " << u.inverted_before << " -> " << u.inverted_after
               << ", dihedral " << u.min_deg << " .. " << u.max_deg << " deg, boundary moved " << u.max_boundary_move);
  CHECK(u.inverted_before >= mesh.T.rows() / 10);
  CHECK(u.converged);
  CHECK(u.inverted_after == 0);
  CHECK(u.max_boundary_move == 0);  // bit for bit: fixed vertices are copied, not solved for
  CHECK(u.min_deg > 0);
}

} // namespace

TEST_CASE("optimize: the tangle generator inverts the asked fraction and keeps the boundary") {
  const TetMesh ball = apps::ball_mesh(6);
  const apps::Tangled t = apps::tangled(ball, 0.1, 3);
  CHECK(t.fraction_inverted >= 0.1);
  CHECK(t.fraction_inverted < 0.2);
  const TriIndices F = boundary_faces(ball.T);
  for (Eigen::Index i = 0; i < F.size(); ++i) CHECK(t.V.row(F.data()[i]) == ball.V.row(F.data()[i]));
  CHECK(apps::tangled(ball, 0.1, 3).V == t.V);  // seeded
  CHECK_THROWS_AS((void)apps::tangled(ball, 1.5, 3), InvalidInput);
}

TEST_CASE("optimize: a tangled ball comes back untangled with its boundary") {
  check_untangled(apps::ball_mesh(6), "ball_mesh(6)");
}

TEST_CASE("optimize: a tangled ring of genus 1 comes back untangled with its boundary") {
  const TetMesh ring = ring_mesh(6);
  CHECK(angles::tet_quality(ring.V, ring.T).n_inverted == 0);
  check_untangled(ring, "ring_mesh(6)");
}

TEST_CASE("optimize: a max angle below pi - theta_b bounds the largest angle of the tets that move (Table 1)") {
  // The paper's Table 1 reaches 17 / 146 deg; theta_b 0.3 rad with max angle pi - 0.6 (145.6
  // deg) asks for that on the real meshes (bench/optimize_table). This ball's boundary is kind:
  // theta_b alone leaves its free tets at about 130 deg, so the test asks for 120.
  const TetMesh ball = apps::ball_mesh(6);
  TetMesh tangled = ball;
  tangled.V = apps::tangled(ball, 0.1, 7).V;
  const double max_angle = 2 * std::numbers::pi / 3, max_deg = 120;
  const Untangled plain = untangle(tangled, 0.3);
  const Untangled bounded = untangle(tangled, 0.3, true, max_angle);
  MESSAGE("free tets' largest angle: " << plain.free_max_deg << " deg with theta_b only, " << bounded.free_max_deg << " deg with max angle "
                                       << max_deg << " (" << bounded.relaxed_tets << " tets relaxed)");
  CHECK(plain.free_max_deg > max_deg + 1);  // the bound has work to do here
  CHECK(bounded.converged);
  CHECK(bounded.inverted_after == 0);
  CHECK(bounded.max_boundary_move == 0);
  CHECK(bounded.relaxed_tets == 0);
  CHECK(bounded.free_max_deg <= max_deg + 1e-4);
  CHECK(bounded.min_deg > 0);
}

TEST_CASE("optimize: where the fixed boundary leaves no room for theta_b, the bound is relaxed there and no tet inverts") {
  // theta_b = 0.7 rad (40 deg) is more than the tets along the boundary of the ball can have
  // with that boundary kept: flattening stalls on their bound rows (as on TetGen and IPC meshes
  // at 0.2, where a fixed sliver face forces its tet) unless it lowers their bound.
  const TetMesh ball = apps::ball_mesh(4);
  TetMesh tangled = ball;
  tangled.V = apps::tangled(ball, 0.1, 7).V;
  const Untangled strict = untangle(tangled, 0.7, false);
  CHECK_FALSE(strict.converged);
  const Untangled u = untangle(tangled, 0.7, true);
  MESSAGE("ball_mesh(4), theta_b 0.7: inverted " << u.inverted_before << " -> " << u.inverted_after << " (without relaxing: "
          << strict.inverted_after << "), dihedral " << u.min_deg << " .. " << u.max_deg << " deg");
  CHECK(u.converged);
  CHECK(u.inverted_after == 0);
  CHECK(u.max_boundary_move == 0);
}

namespace {
/// Six tets around the edge (0, 1) from (0,0,0) to (0,0,1), each turning 120 degrees: a ball
/// whose boundary winds twice around that interior edge (ring vertices k and k + 3 coincide).
/// Every vertex is on the boundary, so every tet is fixed.
TetMesh double_wound_fan() {
  TetMesh m;
  m.V.resize(8, 3);
  m.V.row(0) << 0, 0, 0;
  m.V.row(1) << 0, 0, 1;
  for (int k = 0; k < 6; ++k) {
    const double phi = 2 * std::numbers::pi / 3 * k;
    m.V.row(2 + k) << std::cos(phi), std::sin(phi), 0.5;
  }
  m.T.resize(6, 4);
  for (int k = 0; k < 6; ++k) m.T.row(k) << 0, 1, 2 + k, 2 + (k + 1) % 6;
  orient_majority_positive(m.V, m.T);
  return m;
}
} // namespace

TEST_CASE("optimize: a fixed boundary that winds twice around an edge gets a sum of 4 pi, and no tet inverts") {
  const TetMesh fan = double_wound_fan();
  REQUIRE(angles::tet_quality(fan.V, fan.T).n_inverted == 0);
  auto field = angles::angle_field_of(fan);
  const auto report = apps::prepare_optimization(field);
  CHECK(report.n_fixed_tets == 6);
  CHECK(report.n_wound_edges == 1);
  bool found = false;
  for (const auto& e : field.edge_sums)
    if (e.a == 0 && e.b == 1) {
      found = true;
      CHECK(e.value == doctest::Approx(4 * std::numbers::pi).epsilon(1e-12));
    }
  CHECK(found);
  // The fixed tets aim at their own shape, and flattening keeps it.
  const DihedralAngles source = angles::dihedral_angles(fan.V, fan.T);
  CHECK((field.angles - source).cwiseAbs().maxCoeff() < 1e-12);
  flatten::Options o;
  o.immersion = reconstruct::positions_for_flattening;
  const auto r = flatten::flatten(field, o);
  CHECK(r.converged);
  CHECK((field.angles - source).cwiseAbs().maxCoeff() < 1e-6);
  const auto rec = reconstruct::reconstruct(field);
  CHECK(angles::tet_quality(rec.V, fan.T).n_inverted == 0);
  CHECK(rec.V == fan.V);
}

TEST_CASE("optimize: a tet with four boundary vertices keeps its shape and is exempt from theta_b") {
  // One thin tet (a 3 degree dihedral angle) whose four vertices are all on the boundary: with
  // its angles under the bound, the field is still feasible, and theta_b stays at 0.2 rad.
  TetMesh sliver = test::thin_tet(0.02);
  auto field = angles::angle_field_of(sliver);
  const auto report = apps::prepare_optimization(field);
  CHECK(report.n_fixed_tets == 1);
  CHECK(report.theta_bound == doctest::Approx(0.2));
  const auto topo = angles::build_topology(field.tets, static_cast<int>(field.n_vertices));
  const auto p = angles::prescriptions_of(field, topo);
  REQUIRE(p.unbounded_tets == std::vector<int>{0});
  const angles::ConstraintSet set(topo, p);
  Eigen::VectorXd c, d;
  set.evaluate(field.angles, c, d);
  const auto [first, count] = set.rows_of(angles::Family::bounds);
  REQUIRE(count == 12);
  for (int k = 0; k < 6; ++k) {
    CHECK(d[first + 2 * k] == doctest::Approx(field.angles(0, k)));
    CHECK(d[first + 2 * k + 1] == doctest::Approx(std::numbers::pi - field.angles(0, k)));
  }
  CHECK(angles::tet_quality(reconstruct::reconstruct(field).V, sliver.T).n_inverted == 0);
}

TEST_CASE("optimize: an inverted tet with four boundary vertices cannot be untangled and is refused") {
  TetMesh tet;
  tet.V.resize(4, 3);
  tet.V << 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1;
  tet.T.resize(1, 4);
  tet.T << 0, 2, 1, 3;  // negative volume
  auto field = angles::angle_field_of(tet);
  CHECK_THROWS_WITH_AS((void)apps::prepare_optimization(field), doctest::Contains("inverted or flat"), InvalidInput);
}
