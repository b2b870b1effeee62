// SPDX-License-Identifier: GPL-3.0-or-later
// The flatten verb: both solvers reach the tolerance, stay as close to the input, and fail
// loudly on problems that have no solution.
#include "flatten_test_util.hpp"

#include <dihedra/angles/constraints.hpp>
#include <dihedra/angles/topology.hpp>
#include <dihedra/core/errors.hpp>
#include <dihedra/flatten/flatten.hpp>
#include <test_support.hpp>

#include <Eigen/Geometry>
#include <doctest/doctest.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <limits>
#include <thread>
#include <string>

#include <numbers>
#include <optional>

using namespace dihedra;
using flatten::Solver;

namespace {

flatten::Options options_for(Solver solver) {
  flatten::Options o;
  o.solver = solver;
  return o;
}

double max_violation(const flatten::Report& r) {
  return std::max(r.violations.max_equality(), r.violations.max_inequality());
}

format::AngleField noisy_ball(int n, double degrees, bool keep_positions) {
  auto field = test::field_of(test::ball_mesh(n));
  test::add_noise(field, degrees, 1);
  if (!keep_positions) field.positions.reset();
  return field;
}

} // namespace

TEST_CASE("flatten: exact angles are a fixed point for both solvers") {
  const auto exact = test::field_of(test::cube_mesh(3, 0.2));
  for (const Solver solver : {Solver::gauss_newton, Solver::lbfgs}) {
    auto field = exact;
    const auto r = flatten::flatten(field, options_for(solver));
    CAPTURE(r.solver);
    CHECK(r.converged);
    CHECK(test::max_difference_deg(field.angles, exact.angles) < 1e-6);
  }
}

TEST_CASE("flatten: noisy ball converges with both solvers to the same distance") {
  const auto input = noisy_ball(4, 2.0, true);
  auto gn_field = input, lb_field = input;
  const auto gn = flatten::flatten(gn_field, options_for(Solver::gauss_newton));
  const auto lb = flatten::flatten(lb_field, options_for(Solver::lbfgs));
  MESSAGE("gn: " << gn.solver << " f " << gn.distance << " in " << gn.iterations << " iterations; lbfgs: f "
                 << lb.distance << " in " << lb.iterations);
  CHECK(gn.solver == "gauss-newton/positions");
  CHECK(gn.converged);
  CHECK(lb.converged);
  CHECK(max_violation(gn) < 1e-7);
  CHECK(max_violation(lb) < 1e-7);
  CHECK(gn.distance <= 1.03 * lb.distance);
  CHECK(gn.distance > 0);
  // Both moved the noisy angles: the input is far from feasible.
  CHECK(gn.max_change > 1e-3);
}

TEST_CASE("flatten: lengths space without source positions") {
  auto field = noisy_ball(3, 2.0, false);
  auto reference = field;
  const auto gn = flatten::flatten(field, options_for(Solver::gauss_newton));
  const auto lb = flatten::flatten(reference, options_for(Solver::lbfgs));
  MESSAGE("lengths: f " << gn.distance << " (" << gn.iterations << " it); lbfgs f " << lb.distance);
  CHECK(gn.solver == "gauss-newton/lengths");
  CHECK(gn.converged);
  CHECK(max_violation(gn) < 1e-7);
  CHECK(gn.distance <= 1.03 * lb.distance);
}

TEST_CASE("flatten: connectivity shape of a ball converges") {
  auto field = test::field_of(test::ball_mesh(3));
  field.positions.reset();
  field.angles.setConstant(std::acos(1.0 / 3));
  const auto r = flatten::flatten(field);
  CHECK(r.converged);
  CHECK(max_violation(r) < 1e-7);
  CHECK(field.angles.minCoeff() >= 0.1 - 1e-7);
}

TEST_CASE("flatten: the immersion hook moves a field without VPOS to positions space") {
  const TetMesh mesh = test::ball_mesh(3);
  auto field = test::field_of(mesh);
  field.positions.reset();
  field.angles.setConstant(std::acos(1.0 / 3));
  const auto lengths_field = field;
  flatten::Options o;
  int calls = 0;
  // The source positions are an immersion whatever the angles: the hook's first answer is taken.
  o.immersion = [&](const format::AngleField& f) {
    ++calls;
    CHECK(f.angles.rows() == mesh.T.rows());
    return std::optional<Positions>(mesh.V);
  };
  const auto r = flatten::flatten(field, o);
  CHECK(calls == 1);
  CHECK(r.solver == "gauss-newton/positions");
  CHECK(r.converged);
  CHECK(max_violation(r) < 1e-7);
  // Same problem as the lengths space solves: the minimum found is no worse.
  auto other = lengths_field;
  flatten::Options l;
  l.space = flatten::Space::lengths;
  const auto rl = flatten::flatten(other, l);
  MESSAGE("positions via hook f " << r.distance << " (" << r.seconds << " s); lengths f " << rl.distance << " (" << rl.seconds << " s)");
  CHECK(r.distance <= rl.distance * 1.01);
}

TEST_CASE("flatten: an immersion hook that never helps falls back to the angle-space method") {
  auto field = noisy_ball(2, 2.0, false);
  flatten::Options o;
  o.immersion_attempts = 3;
  int calls = 0;
  const TetMesh mesh = test::ball_mesh(2);
  o.immersion = [&](const format::AngleField&) {
    ++calls;
    Positions mirrored = mesh.V;
    mirrored.col(0) *= -1;  // every tet negative: never an immersion
    return std::optional<Positions>(mirrored);
  };
  const auto r = flatten::flatten(field, o);
  // The warm-up's attempts, then one after every angle-space phase that ended unconverged.
  CHECK(calls == 3 + r.phases - 1);
  CHECK(r.solver == "lbfgs");
  CHECK(r.converged);
  CHECK(max_violation(r) < 1e-7);
  bool explained = false;
  for (const auto& n : r.notes) explained = explained || n.find("no immersion after") != std::string::npos;
  CHECK(explained);
  CHECK(r.history.front().phase == 0);  // the warm-up is recorded as phase 0
}

TEST_CASE("flatten: positions-space Gauss-Newton that stops short hands over to angle-space bursts, then Gauss-Newton afresh") {
  // One step of one phase cannot meet the bent edge sum, so the fallback must run: L-BFGS bursts
  // (recorded as phase 0) from where Gauss-Newton stopped, the hook asked only after a burst,
  // then a second Gauss-Newton run, then L-BFGS.
  auto field = test::field_of(test::cube_mesh(3, 0.2, 4));
  const auto topo = angles::build_topology(field.tets, static_cast<int>(field.n_vertices));
  int edge = 0;
  while (!topo.edge_on_boundary[edge] || topo.wheel_offsets[edge + 1] - topo.wheel_offsets[edge] < 2) ++edge;
  field.edge_sums.push_back({topo.edges[edge][0], topo.edges[edge][1], 0.8 * std::numbers::pi});
  const Positions source = *field.positions;
  flatten::Options o;
  o.max_phases = 1;
  o.max_iterations = 1;
  std::vector<int> asked_after;  // angle-space iterations recorded before each hook call
  int recorded = 0;
  o.on_progress = [&](const flatten::Progress&) { ++recorded; };
  o.immersion = [&](const format::AngleField&) {
    asked_after.push_back(recorded);
    return std::optional<Positions>(source);
  };
  const auto r = flatten::flatten(field, o);
  CHECK(r.solver == "gauss-newton/positions+gauss-newton/positions+lbfgs");
  bool explained = false;
  for (const auto& n : r.notes) explained = explained || n.find("angle-space bursts") != std::string::npos;
  CHECK(explained);
  // Asked first about the input (VPOS is off the bent edge sum by 0.2 pi, so the gluing might
  // start better; it returns VPOS itself, no better), then after the first burst: the source
  // positions are an immersion, so that answer is taken.
  REQUIRE(asked_after.size() == 2);
  CHECK(asked_after.front() == 0);
  // Gauss-Newton's phase (start and one step) was recorded, then a burst of 10 L-BFGS iterations.
  CHECK(asked_after.back() >= 2 + 10);
  int first_gn = -1, burst = -1;
  for (std::size_t i = 0; i < r.history.size(); ++i) {
    if (r.history[i].phase == 1 && first_gn < 0) first_gn = static_cast<int>(i);
    if (r.history[i].phase == 0 && first_gn >= 0 && burst < 0) burst = static_cast<int>(i);
  }
  CHECK(first_gn == 0);
  CHECK(burst > first_gn);
}

TEST_CASE("flatten: positions space starts from the hook's gluing when it meets the prescriptions better than VPOS") {
  // Boundary edge sums of a bent cube prescribed on the straight one: VPOS (the straight cube)
  // is off them by more than 0.1 rad, and the hook answers with the bent cube, which meets them.
  const TetMesh straight = test::cube_mesh(3, 0.1, 2);
  TetMesh bent = straight;
  for (Eigen::Index v = 0; v < bent.V.rows(); ++v) bent.V(v, 1) += 0.6 * bent.V(v, 0) * bent.V(v, 0);
  auto field = test::field_of(straight);
  const DihedralAngles bent_angles = test::field_of(bent).angles;
  const auto topo = angles::build_topology(field.tets, static_cast<int>(field.n_vertices));
  const auto wheel_sum = [&topo](const DihedralAngles& theta, std::size_t e) {
    return angles::wheel_angle_sum(theta, topo, static_cast<int>(e));
  };
  double vpos_penalty = 0;  // E at VPOS: the squared edge-sum residuals (f is 0 there)
  for (std::size_t e = 0; e < topo.edges.size(); ++e) {
    if (!topo.edge_on_boundary[e]) continue;
    field.edge_sums.push_back({topo.edges[e][0], topo.edges[e][1], wheel_sum(bent_angles, e)});
    vpos_penalty += std::pow(wheel_sum(field.angles, e) - wheel_sum(bent_angles, e), 2);
  }
  int asked = 0;
  flatten::Options o;
  // At the default alpha the gluing's distance term (1e-3 f, f = 111) would outweigh VPOS's
  // penalty (0.05) and VPOS would be kept; alpha 1e-8 makes the gluing the better start.
  o.alpha = 1e-8;
  o.immersion = [&](const format::AngleField&) {
    ++asked;
    return std::optional<Positions>(bent.V);
  };
  std::vector<flatten::Progress> rows;
  o.on_progress = [&](const flatten::Progress& p) { rows.push_back(p); };
  const auto r = flatten::flatten(field, o);
  CHECK(asked == 1);
  CHECK(r.converged);
  CHECK(r.solver == "gauss-newton/positions");
  bool chose = false;
  for (const auto& n : r.notes) chose = chose || n.find("starting from the gluing") != std::string::npos;
  CHECK(chose);
  // The first row is the gluing's: no penalty left, E is the distance term alone, at phase 1's
  // alpha of the continuation (1e3 x 1e-8), far below VPOS's squared violations.
  REQUIRE_FALSE(rows.empty());
  CHECK(rows.front().phase == 1);
  CHECK(rows.front().distance > 0);
  CHECK(rows.front().energy == doctest::Approx(1e-5 * rows.front().distance).epsilon(1e-6));
  CHECK(rows.front().energy < 0.01 * vpos_penalty);
}

TEST_CASE("flatten: every accepted iteration is recorded") {
  auto field = noisy_ball(2, 3.0, true);
  int calls = 0;
  flatten::Options o;
  o.on_progress = [&calls](const flatten::Progress& p) {
    ++calls;
    CHECK(p.phase >= 1);
    CHECK(std::isfinite(p.energy));
  };
  const auto r = flatten::flatten(field, o);
  CHECK(calls == static_cast<int>(r.history.size()));
  REQUIRE_FALSE(r.history.empty());
  CHECK(r.history.back().max_violation < 1e-7);
  CHECK(r.history.front().phase == 1);
  CHECK(r.history.front().iteration == 0);
}

TEST_CASE("flatten: a time limit stops the run at the iterate it has reached") {
  for (const Solver solver : {Solver::gauss_newton, Solver::lbfgs}) {
    CAPTURE(solver_name(solver));
    const auto input = noisy_ball(3, 3.0, true);
    auto full = input;
    const auto unlimited = flatten::flatten(full, options_for(solver));
    REQUIRE(unlimited.converged);
    REQUIRE(unlimited.iterations > 3);
    REQUIRE(unlimited.history.size() >= 4);
    CHECK_FALSE(unlimited.time_limit_reached);
    // Each recorded iterate made slow (a 100 ms pause after it) and a budget of 150 ms: record k
    // is taken at least k pauses in, so record 2 at the latest is past the budget and the run
    // stops there, whatever the computing takes (a budget from the unlimited run's own timings
    // failed under the sanitizers, where the two runs' speeds differ: the limited one finished).
    auto field = input;
    flatten::Options o = options_for(solver);
    o.on_progress = [](const flatten::Progress&) { std::this_thread::sleep_for(std::chrono::milliseconds(100)); };
    o.max_seconds = 0.15;
    const auto r = flatten::flatten(field, o);
    CHECK(r.history.size() <= 3);
    CHECK(r.time_limit_reached);
    CHECK(r.converged == (max_violation(r) < o.tolerance));  // feasible already, or not: as the iterate is
    CHECK(r.history.size() < unlimited.history.size());
    CHECK(r.seconds < o.max_seconds + 1.0);
    CHECK(std::any_of(r.notes.begin(), r.notes.end(), [](const std::string& n) { return n.find("time limit") != std::string::npos; }));
    // The angles returned are the last recorded iterate's (not a phase's stale copy).
    REQUIRE_FALSE(r.history.empty());
    CHECK(max_violation(r) == doctest::Approx(r.history.back().max_violation).epsilon(1e-9));
    CHECK(field.angles.allFinite());
    CHECK(field.angles != full.angles);
  }
}

TEST_CASE("flatten: runs are deterministic") {
  for (const Solver solver : {Solver::gauss_newton, Solver::lbfgs}) {
    auto a = noisy_ball(2, 2.0, true), b = a;
    (void)flatten::flatten(a, options_for(solver));
    (void)flatten::flatten(b, options_for(solver));
    CHECK(a.angles == b.angles);
  }
}

TEST_CASE("flatten: the field's bound is used unless the option overrides it") {
  auto field = noisy_ball(2, 1.0, true);
  field.theta_bound = 0.25;
  auto copy = field;
  CHECK(flatten::flatten(field).theta_bound == 0.25);
  flatten::Options o;
  o.theta_bound = 0.05;
  CHECK(flatten::flatten(copy, o).theta_bound == 0.05);
  CHECK(field.angles.minCoeff() >= 0.25 - 1e-7);
}

TEST_CASE("flatten: a bound that the prescriptions leave no room for is relaxed for that tet only") {
  // One thin tet whose twelve corners are prescribed: its shape is fixed, with dihedral angles
  // near 0.08 rad on its base edges, below theta_b = 0.2 (as a fixed boundary can force on a tet).
  const TetMesh mesh = test::thin_tet(0.024);
  auto field = test::field_of(mesh);
  const DihedralAngles shape = field.angles;
  REQUIRE(shape.minCoeff() < 0.1);
  REQUIRE(shape.minCoeff() > 0.05);
  const auto corner = [&](int a, int b, int c) {
    const Eigen::Vector3d u = mesh.V.row(b) - mesh.V.row(a), w = mesh.V.row(c) - mesh.V.row(a);
    return std::atan2(u.cross(w).norm(), u.dot(w));
  };
  for (int face = 0; face < 4; ++face) {
    std::array<int, 3> f{};
    for (int k = 0, n = 0; k < 4; ++k)
      if (k != face) f[n++] = k;
    for (int i = 0; i < 3; ++i) {
      const int a = f[i], b = f[(i + 1) % 3], c = f[(i + 2) % 3];
      field.corner_angles.push_back({a, b, c, corner(a, b, c)});
    }
  }
  field.angles.setConstant(std::acos(1.0 / 3));  // start from the regular tet, as optimization does
  field.theta_bound = 0.2;
  auto strict = field;
  flatten::Options o;
  o.relax_bounds = false;
  const auto stuck = flatten::flatten(strict, o);
  CHECK_FALSE(stuck.converged);
  CHECK(stuck.relaxed_tets == 0);
  const auto r = flatten::flatten(field);
  CHECK(r.converged);
  CHECK(r.relaxed_tets == 1);
  CHECK(r.min_tet_bound <= shape.minCoeff());
  CHECK(r.theta_bound == 0.2);
  CHECK((field.angles - shape).cwiseAbs().maxCoeff() < 1e-5);
  // A field that can meet the bound keeps it everywhere.
  auto ball = noisy_ball(2, 1.0, true);
  ball.theta_bound = 0.2;
  const auto kept = flatten::flatten(ball);
  CHECK(kept.converged);
  CHECK(kept.relaxed_tets == 0);
  CHECK(ball.angles.minCoeff() >= 0.2 - 1e-7);
}

TEST_CASE("flatten: an edge sum beyond its tets is rejected") {
  auto field = test::field_of(test::cube_mesh(1));
  const auto topo = angles::build_topology(field.tets, static_cast<int>(field.n_vertices));
  const auto e = topo.edges.front();
  field.edge_sums.push_back({e[0], e[1], 10 * std::numbers::pi});
  CHECK_THROWS_AS((void)flatten::flatten(field), InvalidInput);
}

TEST_CASE("flatten: contradictory corner prescriptions end unconverged with the culprits named") {
  auto field = test::field_of(test::cube_mesh(1));
  const auto& F = boundary_faces(field.tets);
  // Three right angles in one triangle: their sum cannot be pi.
  const Eigen::Vector3i tri = F.row(0).transpose();
  for (int i = 0; i < 3; ++i)
    field.corner_angles.push_back({tri[i], tri[(i + 1) % 3], tri[(i + 2) % 3], std::numbers::pi / 2});
  flatten::Options o;
  o.max_phases = 3;
  o.max_iterations = 200;
  const auto r = flatten::flatten(field, o);
  CHECK_FALSE(r.converged);
  REQUIRE_FALSE(r.worst.empty());
  CHECK(r.worst.front().violation > 1e-3);
  CHECK(r.violations.count[static_cast<int>(angles::Family::corner)] == 3);
  for (std::size_t i = 1; i < r.worst.size(); ++i) CHECK(r.worst[i].violation <= r.worst[i - 1].violation);
  for (const auto& w : r.worst) CHECK_FALSE(w.where.empty());
}

TEST_CASE("flatten: every section but the angles is carried through") {
  auto field = noisy_ball(2, 2.0, true);
  const auto topo = angles::build_topology(field.tets, static_cast<int>(field.n_vertices));
  const auto e = topo.edges.front();
  field.fixed_vertices.push_back({3, Eigen::Vector3d(1, 2, 3)});
  field.face_labels.push_back({0, 1, 2, 4});
  field.provenance = {"mesh2angles ball", "angles-edit jitter"};
  field.unknown_chunks.push_back({"zzzz", {1, 2, 3, 4, 5, 6, 7, 8}});
  field.theta_bound = 0.05;
  (void)e;
  const auto before = field;
  const auto r = flatten::flatten(field);
  CHECK(r.converged);
  CHECK(field.angles != before.angles);
  CHECK(field.tets == before.tets);
  CHECK(*field.positions == *before.positions);
  CHECK(field.fixed_vertices.size() == 1);
  CHECK(field.fixed_vertices[0].position == before.fixed_vertices[0].position);
  CHECK(field.face_labels.size() == 1);
  CHECK(field.provenance == before.provenance);  // the tool appends its own line
  REQUIRE(field.unknown_chunks.size() == 1);
  CHECK(field.unknown_chunks[0].payload == before.unknown_chunks[0].payload);
  CHECK(field.theta_bound == before.theta_bound);
}

TEST_CASE("flatten: a prescribed boundary edge sum is met in positions space") {
  auto field = test::field_of(test::cube_mesh(3, 0.2, 4));
  const auto topo = angles::build_topology(field.tets, static_cast<int>(field.n_vertices));
  // Bend one boundary edge a little: its wheel must sum to 0.95 pi instead of pi.
  int edge = 0;
  while (!topo.edge_on_boundary[edge] || topo.wheel_offsets[edge + 1] - topo.wheel_offsets[edge] < 2) ++edge;
  const double sum = angles::wheel_angle_sum(field.angles, topo, edge);
  field.edge_sums.push_back({topo.edges[edge][0], topo.edges[edge][1], sum - 0.05});
  const auto r = flatten::flatten(field);
  CHECK(r.solver == "gauss-newton/positions");
  CHECK(r.converged);
  const double out = angles::wheel_angle_sum(field.angles, topo, edge);
  CHECK(out == doctest::Approx(sum - 0.05).epsilon(1e-6));
}

namespace {

/// A ball whose boundary is fixed (FIXV) and whose boundary corners are prescribed from it, with
/// regular target angles: the untangling problem of Sec. 5.4 on an untangled start.
/// `stretch` scales x of the shape the corners are taken from (1: the fixed boundary's own).
format::AngleField fixed_boundary_ball(double stretch = 1) {
  const TetMesh mesh = test::ball_mesh(4);
  Positions corners_from = mesh.V;
  corners_from.col(0) *= stretch;
  auto field = test::field_of(mesh);
  const TriIndices F = boundary_faces(mesh.T);
  std::vector<char> seen(static_cast<std::size_t>(mesh.V.rows()), 0);
  for (Eigen::Index f = 0; f < F.rows(); ++f)
    for (int k = 0; k < 3; ++k) {
      const int a = F(f, k), b = F(f, (k + 1) % 3), c = F(f, (k + 2) % 3);
      const Eigen::Vector3d u = corners_from.row(b) - corners_from.row(a), w = corners_from.row(c) - corners_from.row(a);
      field.corner_angles.push_back({a, b, c, std::atan2(u.cross(w).norm(), u.dot(w))});
      if (!seen[static_cast<std::size_t>(a)]) field.fixed_vertices.push_back({a, mesh.V.row(a).transpose()});
      seen[static_cast<std::size_t>(a)] = 1;
    }
  field.angles.setConstant(std::acos(1.0 / 3));
  return field;
}

double worst_corner_in_history(const flatten::Report& r) {
  double worst = 0;
  for (const auto& p : r.history) worst = std::max(worst, p.family_violation[static_cast<int>(angles::Family::corner)]);
  return worst;
}

} // namespace

TEST_CASE("flatten: fixed vertices are pinned in positions space, so the corners they fix hold at every step") {
  auto pinned = fixed_boundary_ball();
  auto free = pinned;
  const auto r = flatten::flatten(pinned);
  REQUIRE(r.converged);
  CHECK(r.solver == "gauss-newton/positions");
  CHECK(std::any_of(r.notes.begin(), r.notes.end(), [](const std::string& n) { return n.find("pinned") != std::string::npos && n.find("(0 pinned") == std::string::npos; }));
  // Pinned: the boundary corners never move off their values (rounding only).
  CHECK(worst_corner_in_history(r) < 1e-12);
  flatten::Options o;
  o.pin_fixed_vertices = false;
  const auto rf = flatten::flatten(free, o);
  REQUIRE(rf.converged);
  MESSAGE("pinned: " << r.iterations << " iterations, worst corner " << worst_corner_in_history(r) << "; free: " << rf.iterations
                     << " iterations, worst corner " << worst_corner_in_history(rf));
  CHECK(worst_corner_in_history(rf) > 1e-6);  // without pins the penalty lets them drift
  // Both are the angles of a mesh with that boundary; pinning keeps it exactly, so its field is
  // no farther from the regular target than one that only meets the corners to the tolerance.
  CHECK(r.distance <= rf.distance * 1.05);
}

TEST_CASE("flatten: fixed vertices that disagree with the prescribed corners are not pinned") {
  auto field = fixed_boundary_ball(1.1);  // corners of a stretched ball: no mesh with the fixed boundary has them
  const auto r = flatten::flatten(field);
  CHECK(r.converged);
  CHECK(std::any_of(r.notes.begin(), r.notes.end(), [](const std::string& n) { return n.find("(0 pinned") != std::string::npos; }));
}

TEST_CASE("flatten: options are checked") {
  auto field = noisy_ball(2, 1.0, true);
  flatten::Options o;
  o.tolerance = 0;
  CHECK_THROWS_AS((void)flatten::flatten(field, o), InvalidInput);
  o = {};
  o.alpha = -1;
  CHECK_THROWS_AS((void)flatten::flatten(field, o), InvalidInput);
  for (const double bad : {-1.0, std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity()}) {
    o = {};
    o.max_seconds = bad;
    CHECK_THROWS_AS((void)flatten::flatten(field, o), InvalidInput);
  }
  o = {};
  o.space = flatten::Space::positions;
  field.positions.reset();
  CHECK_THROWS_AS((void)flatten::flatten(field, o), InvalidInput);
}
