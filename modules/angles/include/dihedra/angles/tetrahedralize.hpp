// SPDX-License-Identifier: GPL-3.0-or-later
// Surface to tet mesh with TetGen (target dihedra::tetrahedralize, AGPL-3.0: only tools that
// must tetrahedralize link it; see README "Licence").
#pragma once
#include <dihedra/core/tet_mesh.hpp>

#include <string>

namespace dihedra::angles {

/// TetGen quality settings (its switches -p -Y -q<ratio>/<angle> -a<volume>).
struct TetrahedralizeOptions {
  double radius_edge_ratio = 1.4;  ///< -q bound; the value used for the meshes of ../shared/data
  double min_dihedral_deg = 0;     ///< -q second bound in degrees (0 = TetGen's default)
  double max_volume = 0;           ///< -a bound on tet volume (0 = none)
  bool preserve_surface = true;    ///< -Y: boundary triangles are exactly the input's
  std::string extra_switches;      ///< appended verbatim (expert use)
  double time_limit_seconds = 0;   ///< stop TetGen after this long (0 = no limit)
};

/// Tetrahedralize a closed triangle surface. The result's F holds the boundary triangles and
/// face_refs the index of the input triangle each came from (or -1 when TetGen split it, only
/// possible without preserve_surface), so per-triangle labels reach the boundary faces.
/// TetGen runs in a child process: its library crashes on some invalid surfaces (a double free
/// on its error path in 1.5), and a crash or an overrun of the time limit must become an error
/// of this stage, not the end of it.
/// @throw dihedra::InvalidInput when TetGen rejects the surface (self-intersections, holes),
///        crashes on it, or runs over the time limit.
[[nodiscard]] TetMesh tetrahedralize(const TriangleMesh& surface, const TetrahedralizeOptions& options = {});

/// The TetGen switch string these options give (for provenance and --verbose).
std::string tetgen_switches(const TetrahedralizeOptions& options);

} // namespace dihedra::angles
