// SPDX-License-Identifier: GPL-3.0-or-later
// The small text formats of `angles-edit prescribe` (spec: formats/PRESCRIPTIONS.md).
#pragma once
#include <dihedra/format/angle_field.hpp>

#include <iosfwd>
#include <string>
#include <vector>

namespace dihedra::format {

enum class AngleUnit { radians, degrees };

/// Edge sums: one "i j value" line per edge (vertex ids as in the mesh, 0-based), '#' starts a
/// comment, blank lines are skipped. Values converted to radians.
/// @throw FormatError "FILE: line N: problem" (too few/many fields, non-numeric, negative id,
///        non-finite or non-positive value, the same edge twice).
[[nodiscard]] std::vector<EdgeSum> read_edge_prescriptions(std::istream& in, const std::string& name, AngleUnit unit);
/// Corner angles: one "a b c value" line per corner (the corner at a of triangle a b c).
[[nodiscard]] std::vector<CornerAngle> read_corner_prescriptions(std::istream& in, const std::string& name, AngleUnit unit);
/// Path versions ("-" = stdin).
[[nodiscard]] std::vector<EdgeSum> read_edge_prescriptions(const std::string& path, AngleUnit unit);
[[nodiscard]] std::vector<CornerAngle> read_corner_prescriptions(const std::string& path, AngleUnit unit);

} // namespace dihedra::format
