// SPDX-License-Identifier: GPL-3.0-or-later
// The start of flattening made an exact polycube (PolycubeOptions::snap_start): the labelled
// deformation leaves its patches near their planes, not on them, and flattening from there can
// stall where a corner did not form (triceratops_cgal). Private to dihedra::apps; tested in
// tests/unit_polycube.
#pragma once
#include <dihedra/angles/topology.hpp>
#include <dihedra/core/tet_mesh.hpp>
#include <dihedra/format/angle_field.hpp>  // EdgeSum

#include <vector>

namespace dihedra::apps::detail {

struct SnapOutcome {
  bool kept = false;         ///< V was replaced by the snapped positions
  double move = 0;           ///< largest boundary vertex move over the bounding-box diagonal
  int n_inverted = 0;        ///< tets the snap (with its interior extension) inverted, before the repair
  int n_repair_moved = 0;    ///< interior vertices the repair moved
  double violation_before = 0, violation_after = 0;  ///< largest |edge sum - prescribed| of `sums`
};

/// Every patch onto the plane normal to its axis at its vertices' mean height (a vertex on
/// several patches takes each one's coordinate; the mean where two share an axis); the boundary
/// moves carried into the interior by the harmonic extension of the tet edge graph (CHOLMOD);
/// the tets that still invert mended with the boundary held (flatten::repair_tangles, towards
/// V's shapes; not tried when the snap inverts more than 10 + 1% of the tets). Kept when no tet
/// is inverted and the edge sums are closer to `sums` than V's:
/// then V is a polycube whose angles meet every prescription, up to rounding.
/// `patches_of_vertex`: per vertex of V, the patches of the boundary triangles around it, each
/// once (polycube.cpp: vertex_patches; empty off the boundary); `patch_label` (0..5): per patch.
SnapOutcome snap_to_patch_planes(const TetIndices& T, const angles::Topology& topo,
                                 const std::vector<std::vector<int>>& patches_of_vertex, const std::vector<int>& patch_label,
                                 const std::vector<format::EdgeSum>& sums, Positions& V);

/// Largest |sum of V's angles around the edge - prescribed| over `sums` (SnapOutcome's violations).
double largest_sum_violation(const Positions& V, const TetIndices& T, const angles::Topology& topo,
                             const std::vector<format::EdgeSum>& sums);

} // namespace dihedra::apps::detail
