// SPDX-License-Identifier: GPL-3.0-or-later
#include "flatten_test_util.hpp"

#include <dihedra/angles/summary.hpp>

#include <algorithm>
#include <numbers>
#include <random>

namespace dihedra::test {

format::AngleField field_of(const TetMesh& mesh) { return angles::angle_field_of(mesh); }

void add_noise(format::AngleField& field, double degrees, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> noise(0.0, degrees * std::numbers::pi / 180);
  for (Eigen::Index i = 0; i < field.angles.size(); ++i) {
    double& a = field.angles.data()[i];
    a = std::clamp(a + noise(rng), 0.01, std::numbers::pi - 0.01);
  }
}

double max_difference_deg(const DihedralAngles& a, const DihedralAngles& b) {
  return (a - b).cwiseAbs().maxCoeff() * 180 / std::numbers::pi;
}

} // namespace dihedra::test
