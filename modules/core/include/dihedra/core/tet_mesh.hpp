// SPDX-License-Identifier: GPL-3.0-or-later
// Shared vocabulary: the Eigen shapes used at every module boundary.
#pragma once
#include <Eigen/Core>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace dihedra {

/// #V x 3 vertex positions (row major: the layout of every file format).
using Positions = Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>;
/// #T x 4 vertex ids per tetrahedron, 0-based.
using TetIndices = Eigen::Matrix<int, Eigen::Dynamic, 4, Eigen::RowMajor>;
/// #F x 3 vertex ids per triangle, 0-based.
using TriIndices = Eigen::Matrix<int, Eigen::Dynamic, 3, Eigen::RowMajor>;
/// #T x 6 dihedral angles in radians, columns in the local edge order of local_edges.hpp.
using DihedralAngles = Eigen::Matrix<double, Eigen::Dynamic, 6, Eigen::RowMajor>;

/// A tetrahedral mesh. Positive orientation: dot(cross(b-a, c-a), d-a) > 0 for tet (a,b,c,d).
struct TetMesh {
  Positions V;
  TetIndices T;
  /// Optional triangles stored with the mesh (Medit "Triangles", Gmsh 2-D elements), with
  /// one integer reference each (surface id / label); empty when the file has none.
  TriIndices F;
  std::vector<int> face_refs;
};

/// A triangle surface (input to tetrahedralization, output for viewing).
struct TriangleMesh {
  Positions V;
  TriIndices F;
  /// Optional per-triangle integer label (OBJ group index, polycube axis, ...); empty if none.
  std::vector<int> labels;
  /// Optional name of each label value (OBJ: the g/o name; "" for faces before any group).
  std::vector<std::string> label_names;
};

/// Triangles used by exactly one tetrahedron, oriented outward (for a positively oriented
/// mesh), in a deterministic order (by tet, then by local face 0..3).
/// `face_of_tet`, when given, receives for each boundary triangle (tet, local face).
TriIndices boundary_faces(const TetIndices& T,
                          std::vector<std::pair<int, int>>* face_of_tet = nullptr);

/// Signed volume of tet (a,b,c,d): dot(cross(b-a, c-a), d-a) / 6.
double signed_volume(const Positions& V, const Eigen::Vector4i& tet);

/// The tets whose signed volume is not positive: inverted, flat, or not finite.
int count_not_positive(const Positions& V, const TetIndices& T);

/// The tets of each vertex, ascending (compressed rows: tets[offsets[v] .. offsets[v + 1])).
struct VertexTets {
  std::vector<int> offsets, tets;
  /// @pre every id of T is in [0, n_vertices)
  VertexTets(const TetIndices& T, int n_vertices);
  std::span<const int> of(int v) const {
    return {tets.data() + offsets[static_cast<std::size_t>(v)], tets.data() + offsets[static_cast<std::size_t>(v) + 1]};
  }
};

/// Some sources orient every tet the other way (the untangling benchmarks of shared/data:
/// det < 0 at rest). When more than half of the tets have negative volume, swap the last two
/// vertices of every tet so that the majority is positive; a tangled mesh keeps its minority of
/// inverted tets. @return true when the tets were flipped
bool orient_majority_positive(const Positions& V, TetIndices& T);

} // namespace dihedra
