// SPDX-License-Identifier: GPL-3.0-or-later
#include <dihedra/angles/constraints.hpp>
#include <dihedra/angles/dihedral.hpp>
#include <dihedra/core/errors.hpp>
#include <dihedra/core/local_edges.hpp>

#include "angles_test_util.hpp"
#include "test_support.hpp"

#include <doctest/doctest.h>

#include <cmath>
#include <numbers>
#ifdef _OPENMP
#include <omp.h>
#endif

using namespace dihedra;
using namespace dihedra::angles;

namespace {


struct Fixture {
  TetMesh mesh;
  Topology topo;
  DihedralAngles theta;
  explicit Fixture(TetMesh m)
      : mesh(std::move(m)), topo(build_topology(mesh.T, static_cast<int>(mesh.V.rows()))), theta(dihedral_angles(mesh.V, mesh.T)) {}
};

/// The real corner cosine at global vertex a of triangle (a, b, c).
double real_corner_cosine(const Positions& V, int a, int b, int c) {
  const Eigen::Vector3d e1 = (V.row(b) - V.row(a)).transpose(), e2 = (V.row(c) - V.row(a)).transpose();
  return e1.dot(e2) / (e1.norm() * e2.norm());
}

} // namespace

TEST_CASE("constraints: analytic Jacobians match finite differences for every family") {
  const Fixture fx(test::ball_mesh(6));
  const DihedralAngles theta = test::perturbed(fx.theta, 0.02, 3);
  const Prescriptions p = test::sample_prescriptions(fx.topo, theta, 0.1);
  const ConstraintSet set(fx.topo, p);
  for (int f = 0; f < kFamilyCount; ++f) REQUIRE(set.rows_of(static_cast<Family>(f)).second > 0);
  const test::JacobianCheck check = test::check_jacobian(set, theta);
  for (int f = 0; f < kFamilyCount; ++f) {
    MESSAGE(std::string(family_name(static_cast<Family>(f))) << ": max relative FD error " << check.max_error[static_cast<size_t>(f)]);
    CHECK(check.max_error[static_cast<size_t>(f)] < 1e-6);
  }
  MESSAGE(check.n_colors << " colours, " << check.n_entries << " entries compared");
}

TEST_CASE("constraints: a real immersion satisfies every structural constraint") {
  for (const TetMesh& mesh : {test::cube_mesh(4, 0.3, 2), test::ball_mesh(6), test::cube_mesh(5, 0.25, 8)}) {
    const Fixture fx(mesh);
    REQUIRE(tet_quality(mesh.V, mesh.T).n_inverted == 0);
    REQUIRE(fx.topo.report.consistently_oriented);
    const ConstraintSet set(fx.topo, {});
    const Violations v = violations(set, fx.theta);
    MESSAGE(fx.topo.n_tets << " tets: " << test::violations_text(v));
    CHECK(v.max_equality() < 1e-12);
    CHECK(v.max_inequality() == 0);
    CHECK(v.count[static_cast<size_t>(Family::edge)] == fx.topo.report.n_interior_edges);
    CHECK(v.count[static_cast<size_t>(Family::facet)] == 3 * fx.topo.report.n_interior_faces);
    CHECK(v.count[static_cast<size_t>(Family::bounds)] == 0);
    CHECK(v.count[static_cast<size_t>(Family::corner)] == 0);
  }
}

TEST_CASE("constraints: a folded mesh breaks the edge constraints") {
  // Jitter 0.45 folds some tets (cube_mesh orients before jittering), so the mesh is tangled:
  // consistently oriented, some tets inverted, and wheels whose geometric angles cannot sum
  // to 2 pi.
  const TetMesh mesh = test::cube_mesh(5, 0.45, 8);
  REQUIRE(tet_quality(mesh.V, mesh.T).n_inverted > 0);
  const Fixture fx(mesh);
  CHECK(fx.topo.report.consistently_oriented);
  const Violations v = violations(ConstraintSet(fx.topo, {}), fx.theta);
  CHECK(v.max[static_cast<size_t>(Family::edge)] > 0.1);
}

TEST_CASE("constraints: perturbed angles violate every equality family") {
  const Fixture fx(test::cube_mesh(3, 0.3, 5));
  const Prescriptions p = test::sample_prescriptions(fx.topo, fx.theta, 0.2, 0.05);
  const ConstraintSet set(fx.topo, p);
  const Violations v = violations(set, test::perturbed(fx.theta, 0.05, 1));
  MESSAGE(test::violations_text(v));
  for (Family f : {Family::cell_det, Family::facet, Family::edge, Family::corner}) CHECK(v.max[static_cast<size_t>(f)] > 1e-3);
}

TEST_CASE("constraints: row layout and residual values") {
  const Fixture fx(test::cube_mesh(3, 0.3, 6));
  const Prescriptions p = test::sample_prescriptions(fx.topo, fx.theta, 0.15, 0.1);
  const ConstraintSet set(fx.topo, p);
  const int T = fx.topo.n_tets;
  int n_boundary_prescribed = 0;
  for (const auto& es : p.edge_sums) n_boundary_prescribed += fx.topo.edge_on_boundary[static_cast<size_t>(es.first)];
  CHECK(set.n_tets() == T);
  CHECK(set.rows_of(Family::cell_det) == std::pair<int, int>(0, T));
  CHECK(set.rows_of(Family::facet).second == 3 * fx.topo.report.n_interior_faces);
  CHECK(set.rows_of(Family::edge).second == fx.topo.report.n_interior_edges + n_boundary_prescribed);
  CHECK(set.rows_of(Family::corner).second == static_cast<int>(p.corners.size()));
  CHECK(set.n_equalities() == T + 3 * fx.topo.report.n_interior_faces + set.rows_of(Family::edge).second + set.rows_of(Family::corner).second);
  CHECK(set.rows_of(Family::cell_cofactor) == std::pair<int, int>(0, 6 * T));
  CHECK(set.rows_of(Family::cell_vertex_sum) == std::pair<int, int>(6 * T, 4 * T));
  CHECK(set.rows_of(Family::bounds) == std::pair<int, int>(10 * T, 12 * T));
  CHECK(set.n_inequalities() == 22 * T);
  CHECK(set.equality_family(0) == Family::cell_det);
  CHECK(set.equality_family(T) == Family::facet);
  CHECK(set.equality_family(set.n_equalities() - 1) == Family::corner);
  CHECK(set.inequality_family(6 * T) == Family::cell_vertex_sum);
  CHECK(set.inequality_family(22 * T - 1) == Family::bounds);
  CHECK_THROWS_AS((void)set.equality_family(set.n_equalities()), InvalidInput);

  Eigen::VectorXd c, d;
  set.evaluate(fx.theta, c, d);
  // Prescribed edges: sum - value = -0.1 (sample_prescriptions adds 0.1 to the real sum).
  const auto [edge0, n_edge_rows] = set.rows_of(Family::edge);
  int row = edge0;
  for (int e = 0; e < fx.topo.n_edges(); ++e) {
    const auto it = std::find_if(p.edge_sums.begin(), p.edge_sums.end(), [e](const auto& x) { return x.first == e; });
    if (it == p.edge_sums.end() && fx.topo.edge_on_boundary[static_cast<size_t>(e)]) continue;
    const double expected = it != p.edge_sums.end() ? -0.1 : 0.0;
    CHECK(c[row] == doctest::Approx(expected).epsilon(1e-12).scale(1));
    if (it == p.edge_sums.end()) CHECK(std::abs(wheel_angle_sum(fx.theta, fx.topo, e) - 2 * std::numbers::pi) < 1e-13);
    ++row;
  }
  CHECK(row == edge0 + n_edge_rows);
  // Corners: cos(real) - cos(real + 0.1), the real angle taken from the positions.
  const int corner0 = set.rows_of(Family::corner).first;
  for (size_t k = 0; k < p.corners.size(); ++k) {
    const CornerPrescription& cp = p.corners[k];
    std::array<int, 3> g{};
    for (int x = 0, n = 1; x < 4; ++x)
      if (x != cp.face) g[x == cp.vertex ? 0 : static_cast<size_t>(n++)] = fx.mesh.T(cp.tet, x);
    const double real = real_corner_cosine(fx.mesh.V, g[0], g[1], g[2]);
    CHECK(c[corner0 + static_cast<int>(k)] == doctest::Approx(real - std::cos(std::acos(real) + 0.1)).epsilon(1e-10));
  }
  // Bounds and vertex sums are exact linear functions.
  for (int t = 0; t < T; t += 7)
    for (int col = 0; col < 6; ++col) {
      CHECK(d[10 * T + 2 * (6 * t + col)] == fx.theta(t, col) - 0.15);
      CHECK(d[10 * T + 2 * (6 * t + col) + 1] == std::numbers::pi - 0.15 - fx.theta(t, col));
    }
  const SolidAngles omega = solid_angles(fx.theta);
  for (int t = 0; t < T; ++t)
    for (int v = 0; v < 4; ++v) CHECK(d[6 * T + 4 * t + v] == omega(t, v));
}

TEST_CASE("constraints: violations report max and count per family") {
  const Fixture fx(test::cube_mesh(2));
  const ConstraintSet set(fx.topo, {{}, {}, 0.3});
  // All angles 1 rad: the wheel of an interior edge sums to |T_e|, the bound pi - 0.3 - 1 holds,
  // theta - 0.3 holds; Kuhn angles of 45 degrees violate nothing in bounds either.
  const DihedralAngles ones = DihedralAngles::Constant(fx.topo.n_tets, 6, 1.0);
  const Violations v = violations(set, ones);
  double worst_edge = 0;
  for (int e = 0; e < fx.topo.n_edges(); ++e)
    if (!fx.topo.edge_on_boundary[static_cast<size_t>(e)])
      worst_edge = std::max(worst_edge, std::abs(wheel_angle_sum(ones, fx.topo, e) - 2 * std::numbers::pi));
  CHECK(v.max[static_cast<size_t>(Family::edge)] == doctest::Approx(worst_edge).epsilon(1e-14));
  CHECK(v.max[static_cast<size_t>(Family::bounds)] == 0);
  CHECK(v.max[static_cast<size_t>(Family::facet)] == doctest::Approx(0).scale(1e-14));  // all tets alike
  CHECK(v.count[static_cast<size_t>(Family::bounds)] == 12 * fx.topo.n_tets);
  CHECK(v.count[static_cast<size_t>(Family::cell_det)] == fx.topo.n_tets);
  // Regular-tet angles acos(1/3) satisfy det G = 0: the cell family vanishes, edges do not.
  const DihedralAngles regular = DihedralAngles::Constant(fx.topo.n_tets, 6, std::acos(1.0 / 3));
  const Violations r = violations(set, regular);
  CHECK(r.max[static_cast<size_t>(Family::cell_det)] < 1e-15);
  CHECK(r.max[static_cast<size_t>(Family::edge)] > 0.1);
  // A tiny angle breaks the lower bound by theta_b - theta.
  DihedralAngles low = fx.theta;
  low(0, 0) = 0.1;
  CHECK(violations(set, low).max[static_cast<size_t>(Family::bounds)] == doctest::Approx(0.2).epsilon(1e-14));
  CHECK(v.max_equality() >= v.max[static_cast<size_t>(Family::edge)]);
}

TEST_CASE("constraints: evaluate and jacobian reuse the pattern and ignore the thread count") {
  const Fixture fx(test::ball_mesh(5));
  const DihedralAngles theta = test::perturbed(fx.theta, 0.03, 4);
  const ConstraintSet set(fx.topo, test::sample_prescriptions(fx.topo, theta, 0.1));
  SparseRowMatrix Jc, Jd;
  Eigen::VectorXd c, d;
  set.jacobian(theta, Jc, Jd);
  set.evaluate(theta, c, d);
  const double* values = Jc.valuePtr();
  const int* inner = Jc.innerIndexPtr();
  const double* cdata = c.data();
  const SparseRowMatrix Jc_first = Jc, Jd_first = Jd;
  const Eigen::VectorXd c_first = c, d_first = d;
  // Inner indices are sorted within each row (Eigen's invariant).
  bool sorted = true;
  for (int r = 0; r < Jc.rows(); ++r)
    for (int k = Jc.outerIndexPtr()[r] + 1; k < Jc.outerIndexPtr()[r + 1]; ++k) sorted = sorted && inner[k - 1] < inner[k];
  CHECK(sorted);
#ifdef _OPENMP
  const int threads = omp_get_max_threads();
  omp_set_num_threads(1);
#endif
  set.jacobian(theta, Jc, Jd);
  set.evaluate(theta, c, d);
#ifdef _OPENMP
  omp_set_num_threads(threads);
#endif
  CHECK(Jc.valuePtr() == values);  // values overwritten in place, no reallocation
  CHECK(Jc.innerIndexPtr() == inner);
  CHECK(c.data() == cdata);
  const bool same_c = std::equal(Jc.valuePtr(), Jc.valuePtr() + Jc.nonZeros(), Jc_first.valuePtr());
  const bool same_d = std::equal(Jd.valuePtr(), Jd.valuePtr() + Jd.nonZeros(), Jd_first.valuePtr());
  CHECK(same_c);
  CHECK(same_d);
  CHECK(c == c_first);
  CHECK(d == d_first);
  // A matrix with another shape gets the pattern installed.
  SparseRowMatrix other(3, 3), other_d;
  set.jacobian(theta, other, other_d);
  CHECK(other.rows() == set.n_equalities());
  CHECK(other.nonZeros() == Jc.nonZeros());
  CHECK_THROWS_AS(set.evaluate(DihedralAngles(3, 6), c, d), InvalidInput);
}

TEST_CASE("constraints: prescriptions of a field map to topology terms") {
  const Fixture fx(test::cube_mesh(2, 0.2, 3));
  format::AngleField field;
  field.n_vertices = static_cast<std::uint64_t>(fx.mesh.V.rows());
  field.tets = fx.mesh.T;
  field.angles = fx.theta;
  const auto [t, f] = fx.topo.boundary_faces[4];
  const int a = fx.mesh.T(t, kFaceVertices[static_cast<size_t>(f)][0]), b = fx.mesh.T(t, kFaceVertices[static_cast<size_t>(f)][1]),
            c = fx.mesh.T(t, kFaceVertices[static_cast<size_t>(f)][2]);
  const int interior = [&] {
    for (int e = 0; e < fx.topo.n_edges(); ++e)
      if (!fx.topo.edge_on_boundary[static_cast<size_t>(e)]) return e;
    return -1;
  }();
  REQUIRE(interior >= 0);
  const auto ie = fx.topo.edges[static_cast<size_t>(interior)];
  field.edge_sums = {{b, a, 0.9 * std::numbers::pi}, {ie[1], ie[0], 1.5 * std::numbers::pi}};
  field.corner_angles = {{c, a, b, 1.0}};
  field.theta_bound = 0.05;
  const Prescriptions p = prescriptions_of(field, fx.topo);
  REQUIRE(p.edge_sums.size() == 2);
  CHECK(p.edge_sums[0] == std::pair<int, double>(fx.topo.find_edge(a, b), 0.9 * std::numbers::pi));
  CHECK(p.edge_sums[1] == std::pair<int, double>(interior, 1.5 * std::numbers::pi));
  REQUIRE(p.corners.size() == 1);
  CHECK(p.corners[0].tet == t);
  CHECK(p.corners[0].face == f);
  CHECK(fx.mesh.T(p.corners[0].tet, p.corners[0].vertex) == c);
  CHECK(p.corners[0].value == 1.0);
  CHECK(p.theta_bound == 0.05);
  // An interior triangle: either tet holds it; the corner must sit at the right vertex.
  const InteriorFace& inner = fx.topo.interior_faces[3];
  field.corner_angles = {{inner.vertices[1], inner.vertices[2], inner.vertices[0], 0.7}};
  const Prescriptions q = prescriptions_of(field, fx.topo);
  CHECK(q.corners[0].tet == inner.tet[0]);
  CHECK(q.corners[0].face == inner.local_face[0]);
  CHECK(fx.mesh.T(q.corners[0].tet, q.corners[0].vertex) == inner.vertices[1]);

  auto throws_with = [&](const format::AngleField& bad, const std::string& what) {
    CHECK_THROWS_WITH_AS((void)prescriptions_of(bad, fx.topo), doctest::Contains(what.c_str()), InvalidInput);
  };
  format::AngleField bad = field;
  bad.corner_angles.clear();
  bad.edge_sums = {{0, 26, 1.0}};  // opposite corners of the cube: no edge
  throws_with(bad, "(0, 26): not an edge of the mesh");
  const int n_tets_on_edge = fx.topo.wheel_offsets[static_cast<size_t>(interior) + 1] - fx.topo.wheel_offsets[static_cast<size_t>(interior)];
  bad.edge_sums = {{ie[0], ie[1], n_tets_on_edge * std::numbers::pi}};
  throws_with(bad, "is not in (0, " + std::to_string(n_tets_on_edge) + " pi)");
  bad.edge_sums = {{ie[0], ie[1], 2 * std::numbers::pi}, {ie[1], ie[0], 2 * std::numbers::pi}};
  throws_with(bad, "has two prescribed sums");
  bad.edge_sums.clear();
  bad.corner_angles = {{0, 1, 26, 1.0}};
  throws_with(bad, "corner at vertex 0 of triangle (0, 1, 26): the triangle is not a face");
  bad.corner_angles = {{a, b, c, 1.0}, {a, c, b, 1.1}};
  throws_with(bad, "is given twice");
  bad.corner_angles = {{a, b, c, 4.0}};
  throws_with(bad, "not in (0, pi)");
  bad.corner_angles.clear();
  bad.tets(0, 0) = bad.tets(0, 1);
  throws_with(bad, "different tets");
}

TEST_CASE("constraints: invalid prescriptions are rejected by the set") {
  const Fixture fx(test::cube_mesh(2));
  CHECK_THROWS_AS(ConstraintSet(fx.topo, {{{fx.topo.n_edges(), 1.0}}, {}, 0}), InvalidInput);
  CHECK_THROWS_AS(ConstraintSet(fx.topo, {{{0, 1.0}, {0, 1.0}}, {}, 0}), InvalidInput);
  CHECK_THROWS_AS(ConstraintSet(fx.topo, {{}, {{0, 2, 2, 1.0}}, 0}), InvalidInput);
  CHECK_THROWS_AS(ConstraintSet(fx.topo, {{}, {{fx.topo.n_tets, 0, 1, 1.0}}, 0}), InvalidInput);
  CHECK_THROWS_AS(ConstraintSet(fx.topo, {{}, {}, std::numbers::pi / 2}), InvalidInput);
  CHECK_NOTHROW(ConstraintSet(fx.topo, {{}, {{0, 0, 1, 1.0}}, 0.4}));
}
