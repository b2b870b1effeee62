// SPDX-License-Identifier: GPL-3.0-or-later
#include <dihedra/apps/edit.hpp>
#include <dihedra/apps/optimize.hpp>
#include <dihedra/angles/dihedral.hpp>
#include <dihedra/angles/topology.hpp>
#include <dihedra/core/errors.hpp>

#include <Eigen/Geometry>
#include <fmt/core.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>
#include <set>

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

/// Boundary edges (a < b) with the surface's interior dihedral angle there, from the
/// outward boundary triangles alone (the interior may be tangled).
std::map<std::pair<int, int>, double> boundary_edge_angles(const Positions& V, const TriIndices& F) {
  std::map<std::pair<int, int>, std::array<int, 3>> edge_apex;  // key (min, max): {a-of-first, apex1, apex2}
  for (int f = 0; f < F.rows(); ++f)
    for (int k = 0; k < 3; ++k) {
      const int a = F(f, k), b = F(f, (k + 1) % 3), c = F(f, (k + 2) % 3);
      auto [it, fresh] = edge_apex.try_emplace({std::min(a, b), std::max(a, b)}, std::array<int, 3>{a, c, -1});
      if (fresh) continue;
      if (it->second[2] != -1 || it->second[0] == a) throw InvalidInput(fmt_edge_error(a, b));
      it->second[2] = c;
    }
  std::map<std::pair<int, int>, double> angle;
  for (const auto& [key, info] : edge_apex) {
    if (info[2] == -1) throw InvalidInput(fmt_edge_error(key.first, key.second));
    const int a = info[0], b = a == key.first ? key.second : key.first;
    angle[key] = boundary_dihedral(V, a, b, info[1], info[2]);
  }
  return angle;
}

/// Per tet: all four vertices fixed. Such a tet keeps its shape, so it must be a valid one.
std::vector<char> fully_fixed_tets(const TetIndices& T, const Positions& V, const std::vector<char>& fixed) {
  std::vector<char> out(static_cast<size_t>(T.rows()), 0);
  for (Eigen::Index t = 0; t < T.rows(); ++t) {
    bool all = true;
    for (int k = 0; k < 4; ++k) all = all && fixed[static_cast<size_t>(T(t, k))];
    if (!all) continue;
    const Eigen::Vector3d p0 = V.row(T(t, 0)), p1 = V.row(T(t, 1)), p2 = V.row(T(t, 2)), p3 = V.row(T(t, 3));
    if (!((p1 - p0).cross(p2 - p0).dot(p3 - p0) > 0))
      throw InvalidInput("optimize: tet " + std::to_string(t) +
                         " has its four vertices on the fixed boundary and is inverted or flat: no untangled mesh keeps this boundary");
    out[static_cast<size_t>(t)] = 1;
  }
  return out;
}

/// The corners of every face of a fully fixed tet that the boundary corners do not already give,
/// so flattening keeps that tet's shape too (reconstruction will not move its vertices).
int prescribe_fixed_tet_corners(format::AngleField& field, const std::vector<char>& fully_fixed) {
  std::set<std::array<int, 3>> known;
  const auto key = [](int a, int b, int c) { return std::array<int, 3>{a, std::min(b, c), std::max(b, c)}; };
  for (const auto& c : field.corner_angles) known.insert(key(c.a, c.b, c.c));
  int added = 0;
  for (Eigen::Index t = 0; t < field.tets.rows(); ++t) {
    if (!fully_fixed[static_cast<size_t>(t)]) continue;
    for (int face = 0; face < 4; ++face)
      for (int k = 1; k <= 3; ++k) {
        const int a = field.tets(t, (face + k) % 4), b = field.tets(t, (face + k % 3 + 1) % 4),
                  c = field.tets(t, (face + (k + 1) % 3 + 1) % 4);
        if (!known.insert(key(a, b, c)).second) continue;
        field.corner_angles.push_back({a, b, c, corner_angle(*field.positions, a, b, c)});
        ++added;
      }
  }
  return added;
}

/// Free angles around an edge may average at least this far from 0 and pi before a further
/// turn of the wheel is considered (below it, the best margin is taken).
constexpr double kWindingMargin = 0.1;

/// The sum to prescribe on edge (a, b): `base` (2 pi inside, the surface's dihedral angle on the
/// boundary) plus whole turns, as few as leave the `n_free` free angles room beside the `fixed`
/// sum of the fully fixed tets' angles. A fixed boundary taken from a tangled embedding can wind
/// the fixed tets around an edge more than once (the LIM benchmark's armadillo); only a wheel
/// turned as often is free of inverted tets then. Returns {sum, margin of the average free angle}.
std::pair<double, double> wound_edge_sum(int a, int b, double base, double fixed, int n_free) {
  constexpr double kTurn = 2 * std::numbers::pi;
  if (n_free == 0) return {base + kTurn * std::max(0.0, std::round((fixed - base) / kTurn)), std::numbers::pi};
  double best_sum = 0, best_margin = 0;
  for (double sum = base; sum - fixed < n_free * std::numbers::pi; sum += kTurn) {
    const double average = (sum - fixed) / n_free;
    const double margin = std::min(average, std::numbers::pi - average);
    if (margin >= kWindingMargin) return {sum, margin};
    if (margin > best_margin) best_sum = sum, best_margin = margin;
  }
  if (best_margin > 0) return {best_sum, best_margin};
  throw InvalidInput(fmt::format("optimize: around edge {}-{} the tets with fixed vertices turn {:.4f} rad, which its {} other "
                                 "tets cannot complete to a multiple of {:.4f} rad: no untangled mesh keeps this boundary",
                                 a, b, fixed, n_free, base));
}

/// Every edge sum the fixed boundary implies (ESUM), and theta_b (BNDS): `bound`, lowered to 90%
/// of what the tightest edge leaves its free angles.
double prescribe_edge_sums(format::AngleField& field, const std::map<std::pair<int, int>, double>& boundary_angle,
                           const std::vector<char>& fully_fixed, const DihedralAngles& source, double bound,
                           OptimizeReport& report) {
  const auto topo = angles::build_topology(field.tets, static_cast<int>(field.n_vertices));
  field.edge_sums.clear();
  for (int e = 0; e < topo.n_edges(); ++e) {
    const auto [a, b] = topo.edges[static_cast<size_t>(e)];
    const bool on_boundary = topo.edge_on_boundary[static_cast<size_t>(e)];
    double fixed = 0;
    int n_free = 0;
    for (int w = topo.wheel_offsets[static_cast<size_t>(e)]; w < topo.wheel_offsets[static_cast<size_t>(e) + 1]; ++w) {
      const auto& entry = topo.wheel[static_cast<size_t>(w)];
      if (fully_fixed[static_cast<size_t>(entry.tet)]) fixed += source(entry.tet, entry.column);
      else ++n_free;
    }
    const double base = on_boundary ? boundary_angle.at({a, b}) : 2 * std::numbers::pi;
    const auto [sum, margin] = wound_edge_sum(a, b, base, fixed, n_free);
    if (n_free > 0) bound = std::min(bound, 0.9 * margin);
    const bool wound = sum > base + std::numbers::pi;
    report.n_wound_edges += wound ? 1 : 0;
    if (on_boundary || wound) field.edge_sums.push_back({a, b, sum});
  }
  return bound;
}

} // namespace

OptimizeReport prepare_optimization(format::AngleField& field, double theta_bound, double max_angle) {
  if (!(theta_bound > 0 && theta_bound < std::numbers::pi / 4))
    throw InvalidInput(fmt::format("optimize: theta_b must be in (0, pi/4) (got {})", theta_bound));
  if (max_angle != 0 && !(max_angle > std::numbers::pi / 2 && max_angle <= std::numbers::pi))
    throw InvalidInput(fmt::format("optimize: the max angle must be in (pi/2, pi] (got {})", max_angle));
  if (!field.positions) throw InvalidInput("optimize: the field has no source positions (run mesh2angles on the mesh to optimize)");
  const Positions& V = *field.positions;
  const TriIndices F = boundary_faces(field.tets);
  const auto boundary_angle = boundary_edge_angles(V, F);
  OptimizeReport report;
  field.corner_angles.clear();
  field.fixed_vertices.clear();
  std::vector<char> on_boundary(static_cast<size_t>(field.n_vertices), 0);
  for (int f = 0; f < F.rows(); ++f)
    for (int k = 0; k < 3; ++k) {
      const int a = F(f, k), b = F(f, (k + 1) % 3), c = F(f, (k + 2) % 3);
      field.corner_angles.push_back({a, b, c, corner_angle(V, a, b, c)});
      on_boundary[static_cast<size_t>(a)] = 1;
    }
  report.n_boundary_corners = static_cast<int>(field.corner_angles.size());
  for (int v = 0; v < static_cast<int>(on_boundary.size()); ++v)
    if (on_boundary[static_cast<size_t>(v)]) field.fixed_vertices.push_back({v, V.row(v).transpose()});
  const std::vector<char> fully_fixed = fully_fixed_tets(field.tets, V, on_boundary);
  report.n_fixed_tets = static_cast<int>(std::count(fully_fixed.begin(), fully_fixed.end(), 1));
  report.n_fixed_tet_corners = prescribe_fixed_tet_corners(field, fully_fixed);
  const DihedralAngles source = angles::dihedral_angles(V, field.tets);
  field.theta_bound = prescribe_edge_sums(field, boundary_angle, fully_fixed, source, theta_bound, report);
  // The max angle as asked, not narrowed like theta_b: where a sharp boundary edge leaves its
  // one free tet more, flattening raises that tet's bound alone (flatten::Options::relax_bounds);
  // lowering it for every tet would cost the whole mesh (sphere_cinolib_24k: 150.5 deg, 145.6 asked).
  field.max_angle.reset();
  if (max_angle > 0) field.max_angle = max_angle;
  // Regular targets for the tets that can move; the fixed ones aim at the shape they keep.
  field.angles.setConstant(regular_angle());
  for (Eigen::Index t = 0; t < field.tets.rows(); ++t)
    if (fully_fixed[static_cast<size_t>(t)]) field.angles.row(t) = source.row(t);
  report.theta_bound = *field.theta_bound;
  report.max_angle = field.max_angle.value_or(std::numbers::pi - *field.theta_bound);
  report.n_boundary_edges = static_cast<int>(boundary_angle.size());
  report.n_fixed_vertices = static_cast<int>(field.fixed_vertices.size());
  return report;
}

} // namespace dihedra::apps
