// SPDX-License-Identifier: GPL-3.0-or-later
// Tetrahedral meshes and triangle surfaces in the formats people open in ParaView, Gmsh,
// MeshLab, Blender and glTF viewers. The format is chosen by the file extension.
#pragma once
#include <dihedra/core/tet_mesh.hpp>

#include <iosfwd>
#include <string>
#include <vector>

namespace dihedra::format {

/// Tet-mesh formats: Medit .mesh (ASCII), Gmsh .msh (2.2 and 4.1, ASCII and binary),
/// legacy VTK .vtk (ASCII UNSTRUCTURED_GRID, cell type 10), TetGen .node/.ele
/// (either name of the pair may be given).
enum class TetFormat { medit, gmsh, vtk, tetgen, tlc /* read only: .tlc/.txt of the TLC untangling benchmark */ };
/// Which format a path's extension names. @throw InvalidInput for an unknown extension.
TetFormat tet_format_of(const std::string& path);
/// True when the extension names a surface format read by read_surface (.obj .off .stl).
bool is_surface_path(const std::string& path);

/// Read a tet mesh. Errors name the file, the line (text) or byte offset (binary), and the
/// problem. Indices are checked against the vertex count. @throw FormatError, IoError
[[nodiscard]] TetMesh read_tet_mesh(const std::string& path);
/// Read a tet mesh in a given format from a stream (`name` for messages).
[[nodiscard]] TetMesh read_tet_mesh(std::istream& in, TetFormat format, const std::string& name);

struct WriteOptions {
  /// Gmsh: write version 4.1 (default) or 2.2.
  bool gmsh_v22 = false;
  /// Gmsh: binary instead of ASCII.
  bool gmsh_binary = false;
};
/// Write a tet mesh; coordinates printed with 17 significant digits so that a round trip is
/// bit for bit. A .glb path writes the boundary surface (write_glb). Temp file + rename;
/// "-" writes Medit to stdout.
void write_tet_mesh(const std::string& path, const TetMesh& mesh, const WriteOptions& options = {});
/// Write to a stream in a text or binary tet format (stdout use).
void write_tet_mesh(std::ostream& out, const TetMesh& mesh, TetFormat format, const WriteOptions& options = {});

/// Read a closed triangle surface: .obj (groups become labels, their names label_names), .off,
/// .stl (ASCII/binary).
/// Polygons are fan-split into triangles. @throw FormatError, IoError
[[nodiscard]] TriangleMesh read_surface(const std::string& path);

/// Per-face colours for viewing, RGB in [0,1], one row per triangle (may be empty).
using FaceColors = Eigen::Matrix<float, Eigen::Dynamic, 3, Eigen::RowMajor>;
/// Write a binary glTF 2.0 (.glb) of a triangle surface with flat per-face normals and,
/// when given, per-face colours (vertices are split per face so colours stay flat).
void write_glb(const std::string& path, const TriangleMesh& surface, const FaceColors& colors = {});
/// Write the boundary of a tet mesh as .glb (what write_tet_mesh does for a .glb path), each
/// boundary triangle in the colour of its tet: `tet_colors` has one RGB row in [0,1] per tet
/// (e.g. a per-tet quality, angles2mesh --colour-by), or none. @throw InvalidInput on a count mismatch
void write_boundary_glb(const std::string& path, const TetMesh& mesh, const FaceColors& tet_colors = {});

} // namespace dihedra::format
