// SPDX-License-Identifier: GPL-3.0-or-later
// Mesh optimization with a fixed boundary (Sec. 5.4): the angle field that angles-flatten and
// angles2mesh turn into an untangled mesh with the same connectivity and boundary.
#pragma once
#include <dihedra/format/angle_field.hpp>

namespace dihedra::apps {

struct OptimizeReport {
  int n_boundary_edges = 0, n_boundary_corners = 0, n_fixed_vertices = 0;
  double theta_bound = 0;  ///< the theta_b written to the field (BNDS)
};

/// Prepare `field` (which must carry source positions) for optimization:
/// - every angle to the regular acos(1/3), so the result is as close to regular tets as the
///   constraints allow (nothing depends on the interior geometry, which may be tangled);
/// - every boundary edge's angle sum prescribed to the boundary surface's interior dihedral
///   angle there, and every boundary triangle corner to its angle (geometric constraints),
///   both computed from the boundary triangles alone;
/// - every boundary vertex fixed at its position for reconstruction;
/// - theta_b (BNDS) 0.2 rad as in Table 2, lowered to what the fixed boundary allows (tets
///   with four boundary vertices keep their angles; boundary edge sums spread over their tets).
/// @throw dihedra::InvalidInput without positions, or when the boundary is not a manifold
///        surface (a boundary edge not in exactly two boundary triangles).
OptimizeReport prepare_optimization(format::AngleField& field);

} // namespace dihedra::apps
