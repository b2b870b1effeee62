// SPDX-License-Identifier: GPL-3.0-or-later
// Energy (6), its gradient and the reduced Gauss-Newton spaces, by central differences.
#include "energy.hpp"
#include "flatten_test_util.hpp"
#include "gauss_newton.hpp"
#include "spaces.hpp"

#include <dihedra/angles/dihedral.hpp>
#include <test_support.hpp>

#include <doctest/doctest.h>

#include <random>

using namespace dihedra;
using namespace dihedra::flatten::detail;

namespace {
format::AngleField noisy_cube(double degrees) {
  auto field = test::field_of(test::cube_mesh(2, 0.2));
  test::add_noise(field, degrees, 7);
  return field;
}
} // namespace

TEST_CASE("flatten energy: objective weight sums dihedral and solid angle changes") {
  const auto mesh = test::random_tet(3);
  const DihedralAngles a = angles::dihedral_angles(mesh.V, mesh.T);
  DihedralAngles b = a;
  b(0, 2) += 0.01;
  b(0, 4) -= 0.02;
  const auto sa = angles::solid_angles(a), sb = angles::solid_angles(b);
  const double expected = (a - b).squaredNorm() + (sa - sb).squaredNorm();
  CHECK(objective(b, a) == doctest::Approx(expected).epsilon(1e-12));
}

TEST_CASE("flatten energy: gradient matches central differences") {
  const auto field = noisy_cube(4);
  const Problem problem(field, 0.3, -1, 1e-3);  // bounds active on some angles
  AngleEnergy energy(problem);
  DihedralAngles theta = field.angles;
  std::mt19937 rng(5);
  std::normal_distribution<double> n01;
  for (Eigen::Index i = 0; i < theta.size(); ++i) theta.data()[i] += 0.01 * n01(rng);
  energy.value(theta);
  Eigen::VectorXd g;
  energy.gradient(g);
  for (int trial = 0; trial < 5; ++trial) {
    DihedralAngles dir(theta.rows(), 6);
    for (Eigen::Index i = 0; i < dir.size(); ++i) dir.data()[i] = n01(rng);
    const double h = 1e-6;
    const double fd = (energy.value(theta + h * dir) - energy.value(theta - h * dir)) / (2 * h);
    CHECK(fd == doctest::Approx(g.dot(as_vector(dir))).epsilon(1e-5));
  }
}

TEST_CASE("flatten energy: violations per family match the angles module") {
  const auto field = noisy_cube(3);
  const Problem problem(field, 0.2, -1, 1e-6);
  AngleEnergy energy(problem);
  energy.value(field.angles);
  const auto mine = energy.violations();
  const auto theirs = angles::violations(problem.constraints(), field.angles);
  for (int f = 0; f < angles::kFamilyCount; ++f) {
    CHECK(mine.count[f] == theirs.count[f]);
    CHECK(mine.max[f] == doctest::Approx(theirs.max[f]).epsilon(1e-12));
  }
}

TEST_CASE("flatten energy: rows are attached to their tets and edges") {
  const auto field = noisy_cube(1);
  const Problem problem(field, 0.1, -1, 1e-6);
  const auto& topo = problem.topology();
  int edges = 0;
  for (const auto& row : problem.equality_rows()) {
    if (row.family == angles::Family::cell_det) CHECK(row.tet >= 0);
    if (row.family == angles::Family::facet) CHECK(row.other >= 0);
    if (row.family == angles::Family::edge) {
      REQUIRE(row.other >= 0);
      CHECK_FALSE(topo.edge_on_boundary[row.other]);  // no prescription: interior edges only
      ++edges;
    }
  }
  CHECK(edges == topo.report.n_interior_edges);
}

TEST_CASE("flatten energy: reduced spaces satisfy the rows they drop") {
  const auto field = noisy_cube(2);
  const Problem problem(field, 0.1, -1, 1e-6);
  const PositionSpace positions(problem, *field.positions);
  const LengthSpace lengths(problem, field.angles);
  for (const ReducedSpace* space : {static_cast<const ReducedSpace*>(&positions), static_cast<const ReducedSpace*>(&lengths)}) {
    DihedralAngles theta;
    REQUIRE(space->evaluate(space->start(), theta, nullptr));
    Eigen::VectorXd c, d;
    problem.constraints().evaluate(theta, c, d);
    double dropped = 0;
    for (Eigen::Index r = 0; r < c.size(); ++r)
      if (!space->keeps(problem.equality_rows()[r])) dropped = std::max(dropped, std::abs(c[r]));
    for (Eigen::Index r = 0; r < d.size(); ++r)
      if (!space->keeps(problem.inequality_rows()[r])) dropped = std::max(dropped, -d[r]);
    CAPTURE(space->name());
    CHECK(dropped < 1e-12);
  }
}

TEST_CASE("flatten energy: reduced space Jacobians match central differences") {
  const auto field = noisy_cube(2);
  const Problem problem(field, 0.1, -1, 1e-6);
  const PositionSpace positions(problem, *field.positions);
  const LengthSpace lengths(problem, field.angles);
  std::mt19937 rng(9);
  std::normal_distribution<double> n01;
  for (const ReducedSpace* space : {static_cast<const ReducedSpace*>(&positions), static_cast<const ReducedSpace*>(&lengths)}) {
    const int k = space->unknowns_per_tet();
    DihedralAngles theta, tp, tm;
    std::vector<double> jac;
    const Eigen::VectorXd& z = space->start();
    REQUIRE(space->evaluate(z, theta, &jac));
    Eigen::VectorXd dir(z.size());
    for (Eigen::Index i = 0; i < dir.size(); ++i) dir[i] = n01(rng);
    const double h = 1e-6;
    REQUIRE(space->evaluate(z + h * dir, tp, nullptr));
    REQUIRE(space->evaluate(z - h * dir, tm, nullptr));
    double err = 0;
    std::vector<int> u(k);
    for (int t = 0; t < problem.n_tets(); ++t) {
      space->tet_unknowns(t, u.data());
      for (int c = 0; c < 6; ++c) {
        double lin = 0;
        for (int a = 0; a < k; ++a) lin += jac[6 * k * t + k * c + a] * dir[u[a]];
        err = std::max(err, std::abs((tp(t, c) - tm(t, c)) / (2 * h) - lin));
      }
    }
    CAPTURE(space->name());
    CHECK(err < 1e-6);
  }
}
