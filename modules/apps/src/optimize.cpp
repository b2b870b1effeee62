// SPDX-License-Identifier: GPL-3.0-or-later
#include <dihedra/apps/edit.hpp>
#include <dihedra/apps/optimize.hpp>
#include <dihedra/angles/dihedral.hpp>
#include <dihedra/angles/topology.hpp>
#include <dihedra/core/errors.hpp>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>

namespace dihedra::apps {

namespace {

// Interior dihedral angle of the boundary at edge (a, b) between outward triangles (a, b, c)
// and (b, a, d), from the surface alone: the angle between the two half-planes, measured
// through the inside (above pi on a concave crease).
double boundary_dihedral(const Positions& V, int a, int b, int c, int d) {
  const Eigen::Vector3d pa = V.row(a), pb = V.row(b), pc = V.row(c), pd = V.row(d);
  const Eigen::Vector3d e = (pb - pa).normalized();
  Eigen::Vector3d u1 = pc - pa, u2 = pd - pa;
  u1 -= u1.dot(e) * e;
  u2 -= u2.dot(e) * e;
  const double opening = std::atan2(u1.cross(u2).norm(), u1.dot(u2));
  const Eigen::Vector3d outward1 = (pb - pa).cross(pc - pa);
  const bool convex = (pd - pa).dot(outward1) <= 0;
  return convex ? opening : 2 * std::numbers::pi - opening;
}

std::string fmt_edge_error(int a, int b) {
  return "optimize: the boundary is not a manifold surface: boundary edge " + std::to_string(a) + "-" + std::to_string(b) +
         " is not shared by exactly two consistently oriented boundary triangles";
}

double corner_angle(const Positions& V, int a, int b, int c) {
  const Eigen::Vector3d u = V.row(b) - V.row(a), w = V.row(c) - V.row(a);
  return std::atan2(u.cross(w).norm(), u.dot(w));
}

/// theta_b of Table 2 for optimization (0.2 rad, the Sphere row) unless the fixed boundary
/// forbids it: a tet with four boundary vertices keeps its shape (its vertices are fixed), and
/// the prescribed sum of a boundary edge must leave each of its |T_e| angles in
/// [theta_b, pi - theta_b]. 90% of the largest bound these allow.
double feasible_bound(const format::AngleField& field, const std::vector<char>& on_boundary) {
  double bound = 0.2;
  const DihedralAngles a = angles::dihedral_angles(*field.positions, field.tets);
  for (Eigen::Index t = 0; t < field.tets.rows(); ++t) {
    bool fixed = true;
    for (int k = 0; k < 4; ++k) fixed = fixed && on_boundary[static_cast<std::size_t>(field.tets(t, k))];
    if (fixed) bound = std::min(bound, 0.9 * std::min(a.row(t).minCoeff(), std::numbers::pi - a.row(t).maxCoeff()));
  }
  const auto topo = angles::build_topology(field.tets, static_cast<int>(field.n_vertices));
  for (const auto& e : field.edge_sums) {
    const int edge = topo.find_edge(e.a, e.b);
    const double n = topo.wheel_offsets[edge + 1] - topo.wheel_offsets[edge];
    bound = std::min(bound, 0.9 * std::min(e.value / n, std::numbers::pi - e.value / n));
  }
  return std::max(bound, 0.0);
}

} // namespace

OptimizeReport prepare_optimization(format::AngleField& field) {
  if (!field.positions) throw InvalidInput("optimize: the field has no source positions (run mesh2angles on the mesh to optimize)");
  const Positions& V = *field.positions;
  const TriIndices F = boundary_faces(field.tets);
  // Each boundary edge, directed as its first triangle lists it, with the two apexes.
  std::map<std::pair<int, int>, std::array<int, 3>> edge_apex;  // key (min, max): {a-of-first, apex1, apex2}
  for (int f = 0; f < F.rows(); ++f)
    for (int k = 0; k < 3; ++k) {
      const int a = F(f, k), b = F(f, (k + 1) % 3), c = F(f, (k + 2) % 3);
      auto [it, fresh] = edge_apex.try_emplace({std::min(a, b), std::max(a, b)}, std::array<int, 3>{a, c, -1});
      if (fresh) continue;
      if (it->second[2] != -1 || it->second[0] == a)
        throw InvalidInput(fmt_edge_error(a, b));
      it->second[2] = c;
    }
  OptimizeReport report;
  field.edge_sums.clear();
  field.corner_angles.clear();
  field.fixed_vertices.clear();
  for (const auto& [key, info] : edge_apex) {
    if (info[2] == -1) throw InvalidInput(fmt_edge_error(key.first, key.second));
    const int a = info[0], b = a == key.first ? key.second : key.first;
    field.edge_sums.push_back({key.first, key.second, boundary_dihedral(V, a, b, info[1], info[2])});
  }
  std::vector<char> on_boundary(static_cast<size_t>(field.n_vertices), 0);
  for (int f = 0; f < F.rows(); ++f)
    for (int k = 0; k < 3; ++k) {
      const int a = F(f, k), b = F(f, (k + 1) % 3), c = F(f, (k + 2) % 3);
      field.corner_angles.push_back({a, b, c, corner_angle(V, a, b, c)});
      on_boundary[static_cast<size_t>(a)] = 1;
    }
  for (int v = 0; v < static_cast<int>(on_boundary.size()); ++v)
    if (on_boundary[v]) field.fixed_vertices.push_back({v, V.row(v).transpose()});
  field.angles.setConstant(regular_angle());
  field.theta_bound = feasible_bound(field, on_boundary);
  report.theta_bound = *field.theta_bound;
  report.n_boundary_edges = static_cast<int>(field.edge_sums.size());
  report.n_boundary_corners = static_cast<int>(field.corner_angles.size());
  report.n_fixed_vertices = static_cast<int>(field.fixed_vertices.size());
  return report;
}

} // namespace dihedra::apps
