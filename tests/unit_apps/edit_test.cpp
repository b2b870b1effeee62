// SPDX-License-Identifier: GPL-3.0-or-later
#include "test_support.hpp"

#include <dihedra/angles/summary.hpp>
#include <dihedra/apps/edit.hpp>
#include <dihedra/core/errors.hpp>

#include <doctest/doctest.h>

#include <Eigen/LU>
#include <cmath>
#include <numbers>

using namespace dihedra;

namespace {
format::AngleField field_of_cube(int n) { return angles::angle_field_of(test::cube_mesh(n, 0.2, 3)); }
}

TEST_CASE("edit: jitter adds zero-mean noise of the requested deviation") {
  const format::AngleField original = field_of_cube(8);  // 3072 tets, 18432 angles
  format::AngleField noisy = original;
  apps::jitter(noisy, 2.0, 42);
  const DihedralAngles diff = noisy.angles - original.angles;
  const Eigen::ArrayXd d = Eigen::Map<const Eigen::ArrayXd>(diff.data(), diff.size());
  const double mean = d.mean();
  const double sd = std::sqrt((d - mean).square().mean());
  const double sigma = 2.0 * std::numbers::pi / 180;
  CHECK(std::abs(mean) < 4 * sigma / std::sqrt(double(d.size())));
  CHECK(sd == doctest::Approx(sigma).epsilon(0.03));
  CHECK(noisy.angles.minCoeff() > 0);
  CHECK(noisy.angles.maxCoeff() < std::numbers::pi);
  CHECK(noisy.positions.has_value());  // other sections carried through
}

TEST_CASE("edit: jitter is reproducible by seed and differs across seeds") {
  format::AngleField a = field_of_cube(3), b = a, c = a;
  apps::jitter(a, 1.0, 7);
  apps::jitter(b, 1.0, 7);
  apps::jitter(c, 1.0, 8);
  CHECK(a.angles == b.angles);
  CHECK(a.angles != c.angles);
}

TEST_CASE("edit: large jitter stays inside the open interval by reflection") {
  format::AngleField f = field_of_cube(3);
  apps::jitter(f, 200.0, 1);
  CHECK(f.angles.minCoeff() >= 1e-6);
  CHECK(f.angles.maxCoeff() <= std::numbers::pi - 1e-6);
}

TEST_CASE("edit: jitter rejects negative or non-finite deviations") {
  format::AngleField f = field_of_cube(1);
  CHECK_THROWS_AS(apps::jitter(f, -1.0, 1), InvalidInput);
  CHECK_THROWS_AS(apps::jitter(f, std::nan(""), 1), InvalidInput);
}

TEST_CASE("edit: regular sets every angle to acos(1/3) and drops positions") {
  format::AngleField f = field_of_cube(2);
  apps::make_regular(f);
  CHECK_FALSE(f.positions.has_value());
  CHECK((f.angles.array() - std::acos(1.0 / 3.0)).abs().maxCoeff() == 0.0);
  // A regular tet satisfies its own cell constraints: det G = 0 with all cos = 1/3.
  Eigen::Matrix4d G = Eigen::Matrix4d::Constant(-1.0 / 3.0);
  G.diagonal().setOnes();
  CHECK(std::abs(G.determinant()) < 1e-15);
}
