// SPDX-License-Identifier: GPL-3.0-or-later
// Realizability checks of a polycube labelling on its patches' boundary polygons (Sec. 5.1
// takes labels as given; a labelling that fails these has no polycube, so flattening cannot
// meet its constraints). Private to dihedra::apps; tested in tests/unit_polycube.
#pragma once
#include <dihedra/angles/topology.hpp>
#include <dihedra/core/tet_mesh.hpp>
#include <dihedra/format/angle_field.hpp>  // EdgeSum

#include <Eigen/Core>

#include <vector>

namespace dihedra::apps::detail {

/// The axis of a label (0..5: +X -X +Y -Y +Z -Z): 0, 1 or 2.
inline int axis_of(int label) { return label / 2; }

// One side of a patch's boundary loop: a run of boundary edges along one neighbour patch,
// and the direction the loop walks it (patch on the left), from the labels and the convexity
// of the two patches (polycube.cpp: chain_turns). On a polycube it is a segment of the line where the
// patch's plane meets the neighbour's.
struct Side {
  int neighbour = -1;
  Eigen::Vector3d tangent;
};
struct PatchBoundary {
  std::vector<std::vector<Side>> loops;
  bool broken = false;  ///< a loop does not close (a pinched patch)
};

/// `label`: per patch, its axis label (0..5: +X -X +Y -Y +Z -Z); `boundaries`: per patch.
/// Per patch: 1 when its boundary cannot be an axis-aligned polygon (turning number, parallel
/// consecutive sides, a loop that does not close).
std::vector<char> bad_turning(const std::vector<int>& label, const std::vector<PatchBoundary>& boundaries);

/// The patches whose plane heights no order admits (see polycube_checks.cpp).
int height_conflicts(const std::vector<int>& label, const std::vector<PatchBoundary>& boundaries);

/// The boundary edges of `sums` prescribed convex (pi/2) that the dihedral angles A turn concave
/// (angle sum above pi + 0.25), or prescribed concave (3 pi/2) that they turn convex (below
/// pi - 0.25): PolycubeReport::n_turn_conflicts. Interior edges and flat (pi) ones are not
/// counted. `topo`: the topology of A's tets.
int turn_conflicts(const DihedralAngles& A, const angles::Topology& topo, const std::vector<format::EdgeSum>& sums);

} // namespace dihedra::apps::detail
