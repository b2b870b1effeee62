// SPDX-License-Identifier: GPL-3.0-or-later
// Fields for the flatten tests: exact angles of generated meshes, with seeded Gaussian noise.
#pragma once
#include <dihedra/format/angle_field.hpp>

#include <cstdint>

namespace dihedra::test {

/// The field of `mesh`: exact angles (dihedral_angles) and the positions as VPOS.
format::AngleField field_of(const TetMesh& mesh);
/// Gaussian noise of `degrees` standard deviation on every angle, clamped into [0.01, pi - 0.01].
void add_noise(format::AngleField& field, double degrees, std::uint64_t seed);
/// Max |a - b| over all angles, in degrees.
double max_difference_deg(const DihedralAngles& a, const DihedralAngles& b);

} // namespace dihedra::test
