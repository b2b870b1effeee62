// SPDX-License-Identifier: GPL-3.0-or-later
#include <dihedra/angles/summary.hpp>

namespace dihedra::angles {

format::AngleField angle_field_of(const TetMesh& mesh) {
  format::AngleField field;
  field.n_vertices = static_cast<std::uint64_t>(mesh.V.rows());
  field.tets = mesh.T;
  field.angles = dihedral_angles(mesh.V, mesh.T);
  field.positions = mesh.V;
  return field;
}

FieldSummary summarize(const format::AngleField& field) {
  FieldSummary s;
  const Topology topology = build_topology(field.tets, static_cast<int>(field.n_vertices));
  s.topology = topology.report;
  if (field.positions) s.source_quality = tet_quality(*field.positions, field.tets);
  if (field.angles.size() > 0) {
    s.min_angle = field.angles.minCoeff();
    s.max_angle = field.angles.maxCoeff();
  }
  const ConstraintSet constraints(topology, prescriptions_of(field, topology));
  s.violations = violations(constraints, field.angles);
  s.n_edge_sums = static_cast<int>(field.edge_sums.size());
  s.n_corner_angles = static_cast<int>(field.corner_angles.size());
  s.n_fixed_vertices = static_cast<int>(field.fixed_vertices.size());
  s.n_face_labels = static_cast<int>(field.face_labels.size());
  s.theta_bound = field.theta_bound;
  s.max_angle_bound = field.max_angle;
  return s;
}

} // namespace dihedra::angles
