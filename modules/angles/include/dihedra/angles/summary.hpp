// SPDX-License-Identifier: GPL-3.0-or-later
// From a mesh to its angle field, and what a field holds (for mesh2angles, angles-edit info).
#pragma once
#include <dihedra/angles/constraints.hpp>
#include <dihedra/angles/dihedral.hpp>
#include <dihedra/angles/topology.hpp>
#include <dihedra/format/angle_field.hpp>

#include <optional>

namespace dihedra::angles {

/// The angle field of an immersion: dihedral angles from positions, the positions kept as the
/// field's source positions (vpos). Inverted tets keep their geometric angles (see dihedral.hpp).
[[nodiscard]] format::AngleField angle_field_of(const TetMesh& mesh);

/// Everything a stage reports about a field.
struct FieldSummary {
  TopologyReport topology;
  std::optional<TetQuality> source_quality;  ///< of the source positions, when the field has them
  double min_angle = 0, max_angle = 0;       ///< of the field's angles, radians
  Violations violations;                     ///< of every constraint the field implies
  int n_edge_sums = 0, n_corner_angles = 0, n_fixed_vertices = 0, n_face_labels = 0;
  std::optional<double> theta_bound;
  std::optional<double> max_angle_bound;     ///< the field's upper bound (chunk amax), when it has one
};

/// Summarize a field: topology, angle range, constraint residuals (with the prescriptions it
/// carries), and the quality of its source positions.
/// @throw dihedra::InvalidInput when the connectivity is not a valid tet mesh.
[[nodiscard]] FieldSummary summarize(const format::AngleField& field);

} // namespace dihedra::angles
