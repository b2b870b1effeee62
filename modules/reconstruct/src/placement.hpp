// SPDX-License-Identifier: GPL-3.0-or-later
// Placement by a similarity record (chunk simt, formats/ANGLEFIELD.md section 6.11; Sec. 5.2).
#pragma once
#include <dihedra/core/tet_mesh.hpp>
#include <dihedra/format/angle_field.hpp>

#include <vector>

namespace dihedra::reconstruct::detail {

/// apply_similarity on positions whose row i is vertex `reference_rows[i]` of the record's
/// reference (nullptr: row i is vertex i), as reconstruct() does in its compact numbering.
void place_by_similarity(Positions& V, const TetIndices& T, const format::Similarity& similarity, bool rotate,
                         const std::vector<int>* reference_rows);

} // namespace dihedra::reconstruct::detail
