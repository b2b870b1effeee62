// SPDX-License-Identifier: GPL-3.0-or-later
// Greedy layout (Sec. 4, first paragraph; Figure 2): one tet at a time across face adjacency.
#pragma once
#include "local_construction.hpp"
#include "spectral.hpp"

#include <dihedra/angles/topology.hpp>

namespace dihedra::reconstruct::detail {

/// Breadth-first from tet 0 in local-face order: tet 0 is placed as its local construction;
/// each newly reached tet glues its local construction onto the already placed shared
/// triangle, which fixes its apex if no earlier tet placed it. Errors accumulate along the
/// traversal, which is what Figure 2 shows. Vertices of unreached tets stay at 0.
Coordinates greedy_layout(const TetIndices& T, int n_vertices, const angles::Topology& topology,
                          const LocalConstructions& local);

} // namespace dihedra::reconstruct::detail
