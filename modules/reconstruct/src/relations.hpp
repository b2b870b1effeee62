// SPDX-License-Identifier: GPL-3.0-or-later
// The linear system of Sec. 4 "Linear Relations" and the boundary axis rows of Sec. 5.1.
#pragma once
#include "local_construction.hpp"
#include "sparse_cholesky.hpp"

#include <dihedra/angles/topology.hpp>

#include <array>
#include <vector>

namespace dihedra::reconstruct::detail {

/// A^T A of the barycentric relations v4 - sum_i a_i v_i = 0 (each row scaled to unit norm),
/// one per interior face: the same coefficients hold for x, y and z, so this is the scalar
/// #V x #V matrix (both triangles).
struct Relations {
  SparseMatrix normal;  ///< A^T A
  int n_rows = 0;       ///< relations kept
  int n_skipped = 0;    ///< relations dropped because their coefficients were not finite
};
Relations barycentric_relations(const TetIndices& T, int n_vertices, const std::vector<angles::InteriorFace>& faces,
                                const LocalConstructions& local);

/// A boundary triangle with a polycube label: vertices outward (as the tet sees it), label
/// 0..5 = +X, -X, +Y, -Y, +Z, -Z.
struct LabelledFace {
  std::array<int, 3> v{};
  int label = 0;
};

/// Per axis a, the normal matrix w^2 P_a^T P_a of the rows (v_j - v_i) . e_a = 0 for every edge
/// of every triangle labelled with axis a (Sec. 5.1).
std::array<SparseMatrix, 3> axis_rows(const std::vector<LabelledFace>& faces, int n_vertices, double weight);

} // namespace dihedra::reconstruct::detail
