// SPDX-License-Identifier: GPL-3.0-or-later
// Reconstruction with hard-constrained coordinates: fixed vertices (Sec. 5.4 "We fix boundary
// vertices to their original positions during reconstruction") and polycube patches held on
// their planes (the axis rows of Sec. 5.1 as hard constraints).
#pragma once
#include "relations.hpp"
#include "spectral.hpp"

#include <vector>

namespace dihedra::reconstruct::detail {

/// min |A x|^2 (+ axis rows) over the free vertices with the fixed ones substituted:
/// N_ff x_f = -N_fk x_k, a sparse SPD system factored by CHOLMOD, for the given columns of `x`
/// (one matrix shared by them). `fixed` is a per-vertex flag; `x` holds the fixed values on entry
/// and every value of those columns on return. Works for any genus: no eigenproblem.
/// @throw dihedra::SolverError when the free part is not determined (N_ff singular)
void solve_columns_with_fixed(const SparseMatrix& normal, const std::vector<char>& fixed, const std::vector<int>& columns,
                              Coordinates& x);

/// The same for all three coordinates: one matrix shared by them, or one per coordinate.
void solve_with_fixed(const std::vector<SparseMatrix>& normal, const std::vector<char>& fixed, Coordinates& x);

/// The axis rows of Sec. 5.1 with infinite weight. Per axis a: the vertices of the triangles
/// labelled with that axis, grouped through those triangles (a group is a patch, or patches that
/// touch and so share their height), go to their group's mean coordinate a; then coordinate a of
/// every other vertex is solved with those held (min x_a^T normal[a] x_a). The other coordinates
/// of a patch's vertices stay free, so corners and patch borders move along their lines.
/// Returns the largest displacement of a vertex.
/// @pre normal holds one matrix per coordinate (the axis-row form)
double snap_to_planes(const std::vector<SparseMatrix>& normal, const std::vector<LabelledFace>& faces, Coordinates& x);

} // namespace dihedra::reconstruct::detail
