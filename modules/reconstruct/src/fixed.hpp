// SPDX-License-Identifier: GPL-3.0-or-later
// Reconstruction with hard-constrained vertices (Sec. 5.4 "We fix boundary vertices to their
// original positions during reconstruction").
#pragma once
#include "spectral.hpp"

#include <vector>

namespace dihedra::reconstruct::detail {

/// min |A x|^2 (+ axis rows) over the free vertices with the fixed ones substituted:
/// N_ff x_f = -N_fk x_k, a sparse SPD system factored by CHOLMOD, one matrix shared by the three
/// coordinates or one per coordinate. `fixed` is a per-vertex flag, `x` holds the fixed
/// positions on entry and every position on return. Works for any genus: no eigenproblem.
/// @throw dihedra::SolverError when the free part is not determined (N_ff singular)
void solve_with_fixed(const std::vector<SparseMatrix>& normal, const std::vector<char>& fixed, Coordinates& x);

} // namespace dihedra::reconstruct::detail
