// SPDX-License-Identifier: GPL-3.0-or-later
// Edits of an angle field (the angles-edit stage).
#pragma once
#include <dihedra/format/angle_field.hpp>

#include <cstdint>

namespace dihedra::apps {

/// Add seeded Gaussian noise of standard deviation `degrees` to every angle (Figures 1-2 of
/// the paper). Angles are kept inside [1e-6, pi - 1e-6] by reflection at the ends, so the field
/// stays valid. The same seed gives the same field on every platform (own Box-Muller on
/// std::mt19937_64, whose sequence the standard fixes).
/// @throw dihedra::InvalidInput when degrees is negative or not finite.
void jitter(format::AngleField& field, double degrees, std::uint64_t seed);

/// Every angle to the regular tetrahedron's acos(1/3); source positions are dropped, so only
/// the connectivity remains (connectivity shapes, Sec. 5.3).
void make_regular(format::AngleField& field);

/// The dihedral angle of the regular tetrahedron, acos(1/3).
double regular_angle();

} // namespace dihedra::apps
