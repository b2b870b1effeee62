// SPDX-License-Identifier: GPL-3.0-or-later
// Polycube label side files (spec: formats/POLYCUBE_LABELS.md): one axis label per boundary
// triangle, read by mesh2angles --labels and written by angles-edit polycube --write-labels.
#pragma once
#include <dihedra/core/tet_mesh.hpp>       // TetIndices (#T x 4)
#include <dihedra/format/angle_field.hpp>  // FaceLabel (PLAB: 0..5 = +X,-X,+Y,-Y,+Z,-Z)

#include <string>
#include <vector>

namespace dihedra::format {

/// "+X" "-X" "+Y" "-Y" "+Z" "-Z" for labels 0..5.
[[nodiscard]] const char* axis_label_name(int label);
/// Unit vector of label 0..5.
[[nodiscard]] Eigen::Vector3d axis_of_label(int label);
/// The label a word names: +X -X +Y -Y +Z -Z (case-insensitive) or a digit 0..5 (the PLAB
/// codes), the spellings of a label side file; -1 for anything else. Also used for OBJ group names.
[[nodiscard]] int parse_axis_label(const std::string& word);

/// A polycube label side file (formats/POLYCUBE_LABELS.md). Either every line is a bare label
/// (line i labels triangle i) or every line is "a b c LABEL" (the triangle by its vertex ids).
struct LabelFile {
  std::vector<int> labels;                   ///< bare form, in triangle order
  std::vector<FaceLabel> triangles;  ///< explicit form
};
/// @throw dihedra::FormatError "NAME: line N: problem" (unknown label, wrong field count,
///        negative id, repeated vertex, mixed forms, empty file).
[[nodiscard]] LabelFile parse_label_file(const std::string& text, const std::string& name);
/// Read a path ("-" = stdin). @throw dihedra::IoError when it cannot be opened.
[[nodiscard]] LabelFile read_label_file(const std::string& path);
/// Write the explicit form "a b c LABEL" (+X ...), one line per entry, through a temporary file.
void write_label_file(const std::string& path, const std::vector<FaceLabel>& labels);

/// The labels of a file as PLAB entries of the boundary faces of `T` (outward). Bare form: line i
/// labels the i-th boundary face in the order of core boundary_faces(T) (the order
/// --write-labels uses). Explicit form: matched by vertex ids (any order within a triangle).
/// @throw dihedra::InvalidInput when the count differs from the boundary faces, a triangle is
///        not a boundary face, or a face is labelled twice; `name` starts the message.
[[nodiscard]] std::vector<FaceLabel> labels_for_boundary(const LabelFile& file, const TetIndices& T,
                                                                const std::string& name);

/// Per-tet facet flags (.flags, formats/POLYCUBE_LABELS.md): one integer per line, 4 per tet in
/// the order of `T`, facet k of a tet being its local face kFaceVertices[k] = {1,2,3}, {0,3,2},
/// {0,1,3}, {0,2,1}; 0..5 = +X -X +Y -Y +Z -Z, -1 = unflagged. Returns one entry per flagged facet,
/// the triangle oriented away from its tet's fourth vertex (outward), the label as in the file.
/// @throw dihedra::FormatError "NAME: line N: problem" (not one integer, a value outside -1..5,
///        fewer or more than 4 per tet, a flagged interior facet) or "NAME: ..." for an
///        unflagged boundary facet.
[[nodiscard]] std::vector<FaceLabel> parse_facet_flags(const std::string& text, const Positions& V, const TetIndices& T,
                                                       const std::string& name);
/// Read a path ("-" = stdin). @throw dihedra::IoError when it cannot be opened.
[[nodiscard]] std::vector<FaceLabel> read_facet_flags(const std::string& path, const Positions& V, const TetIndices& T);
/// Keep each label's axis and take its sign from the normal of its (outward) triangle in V:
/// +X when the normal's x component is positive, and so on (a zero component keeps the sign).
/// @return the number of labels whose sign changed
int take_signs_from_normals(const Positions& V, std::vector<FaceLabel>& labels);

} // namespace dihedra::format
