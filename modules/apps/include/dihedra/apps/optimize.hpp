// SPDX-License-Identifier: GPL-3.0-or-later
// Mesh optimization with a fixed boundary (Sec. 5.4): the angle field that angles-flatten and
// angles2mesh turn into an untangled mesh with the same connectivity and boundary.
#pragma once
#include <dihedra/format/angle_field.hpp>

namespace dihedra::apps {

struct OptimizeReport {
  int n_boundary_edges = 0, n_boundary_corners = 0, n_fixed_vertices = 0;
  int n_fixed_tets = 0;         ///< tets with four fixed vertices: they keep their shape
  int n_fixed_tet_corners = 0;  ///< corners of their faces prescribed beside the boundary corners
  int n_wound_edges = 0;        ///< edges whose prescribed sum adds whole turns (see below)
  double theta_bound = 0;  ///< the theta_b written to the field (BNDS)
  double max_angle = 0;    ///< the largest angle the field allows (chunk amax, else pi - theta_b)
};

/// Prepare `field` (which must carry source positions) for optimization:
/// - every angle of a tet with a free vertex to the regular acos(1/3), so the result is as close to regular tets as the
///   constraints allow (nothing depends on the interior geometry, which may be tangled);
/// - every boundary edge's angle sum prescribed to the boundary surface's interior dihedral
///   angle there, and every boundary triangle corner to its angle (geometric constraints),
///   both computed from the boundary triangles alone;
/// - every boundary vertex fixed at its position for reconstruction; a tet with four boundary
///   vertices keeps its shape, so the corners of its faces are prescribed too, and theta_b does
///   not apply to it (angles::Prescriptions::unbounded_tets);
/// - around an edge where those fixed tets already turn further than the edge sum allows (a
///   boundary taken from a tangled embedding may wind them around an edge twice), the sum gets
///   as many whole turns of 2 pi as leave room for the free tets: the result then has no
///   inverted tet, though it covers space twice around that edge;
/// - theta_b (BNDS) `theta_bound` (0.2 rad as in Table 2's optimization row), lowered to what
///   the edge sums leave the free tets, and, when `max_angle` > 0, the upper bound `max_angle`
///   (else pi - theta_b) as given: flattening relaxes it for the tets a sharp boundary edge
///   leaves no room. The paper's Table 1 extremes (17 / 146 deg) need theta_b 0.3 and max
///   angle pi - 0.6 (145.6 deg).
/// @throw dihedra::InvalidInput without positions, when the boundary is not a manifold
///        surface (a boundary edge not in exactly two boundary triangles), when a tet with four
///        boundary vertices is inverted or flat, when no winding of an edge leaves room, or
///        when theta_bound is not in (0, pi/4), or max_angle (when not 0) not in (pi/2, pi].
OptimizeReport prepare_optimization(format::AngleField& field, double theta_bound = 0.2, double max_angle = 0);

} // namespace dihedra::apps
