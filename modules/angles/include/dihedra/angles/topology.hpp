// SPDX-License-Identifier: GPL-3.0-or-later
// Combinatorics of a tetrahedral mesh: faces, edges, edge wheels, boundary, and checks.
#pragma once
#include <dihedra/core/tet_mesh.hpp>

#include <array>
#include <span>
#include <string>
#include <vector>

namespace dihedra::angles {

/// A face shared by two tets: tet[s] sees it as its local face local_face[s] (the face
/// opposite local vertex local_face[s]); apex[s] = T(tet[s], local_face[s]).
struct InteriorFace {
  std::array<int, 2> tet{};
  std::array<int, 2> local_face{};
  std::array<int, 3> vertices{};  ///< the shared global vertex ids, as tet[0] lists them (outward from tet[0])
};

/// One angle of the wheel around an edge: tet and column of the angle array.
struct WheelEntry { int tet = 0; int column = 0; };

/// Topological summary, as reported by mesh2angles and angles-edit info.
struct TopologyReport {
  int n_vertices = 0, n_tets = 0, n_faces = 0, n_edges = 0;
  int n_interior_faces = 0, n_boundary_faces = 0;
  int n_interior_edges = 0, n_boundary_edges = 0;
  int n_boundary_vertices = 0, n_isolated_vertices = 0;
  int n_components = 0;            ///< connected components of tets (through faces)
  int n_boundary_components = 0;   ///< connected components of the boundary surface
  int boundary_euler = 0;          ///< V - E + F of the boundary surface
  int genus = 0;                   ///< boundary genus when the boundary is one closed surface:
                                   ///< sum over boundary components of (2 - chi_c) / 2; 0 when !manifold
  bool manifold = true;            ///< every edge one fan of tets (a boundary edge in exactly 2 boundary
                                   ///< faces), every vertex link a sphere (interior) or a disk (boundary)
  bool consistently_oriented = true;
  bool ball = false;               ///< manifold, connected, one boundary component, euler 2
  std::vector<std::string> problems; ///< human-readable reasons when !manifold or !ball
};

struct Topology {
  int n_vertices = 0;
  int n_tets = 0;
  TetIndices tets;  ///< #T x 4, the input, kept for local lookups (vertex -> local index)
  /// Sorted by (tet[0], local_face[0]); tet[0] < tet[1].
  std::vector<InteriorFace> interior_faces;
  std::vector<std::pair<int, int>> boundary_faces;  ///< (tet, local face), outward, sorted (as core boundary_faces())
  std::vector<std::array<int, 2>> edges;            ///< (a, b), a < b, sorted
  /// Edge id of the angle in (tet, column): #T x 6.
  Eigen::Matrix<int, Eigen::Dynamic, 6, Eigen::RowMajor> edge_of_angle;
  /// Wheel of edge e: wheel[wheel_offsets[e] .. wheel_offsets[e+1]), ordered so consecutive
  /// tets share a face; for a boundary edge the wheel starts and ends at boundary faces
  /// (it starts at its entry of smallest 6 t + column that has one), a closed wheel starts at
  /// its entry of smallest 6 t + column. The wheel of a non-manifold edge is several such
  /// walks one after the other.
  std::vector<int> wheel_offsets;
  std::vector<WheelEntry> wheel;
  std::vector<char> edge_on_boundary;    ///< per edge
  std::vector<char> vertex_on_boundary;  ///< per vertex
  /// Neighbour across local face f of tet t (-1 on the boundary): #T x 4.
  Eigen::Matrix<int, Eigen::Dynamic, 4, Eigen::RowMajor> neighbor;
  TopologyReport report;

  int n_edges() const { return static_cast<int>(edges.size()); }
  /// The wheel of edge e (see wheel_offsets).
  std::span<const WheelEntry> wheel_of(int e) const {
    const auto begin = wheel.begin() + wheel_offsets[static_cast<std::size_t>(e)];
    return {begin, wheel.begin() + wheel_offsets[static_cast<std::size_t>(e) + 1]};
  }
  /// Edge id of (a, b) in either order, or -1 (binary search).
  int find_edge(int a, int b) const;
  /// Local index (0..3) of global vertex v in tet t, or -1.
  int local_vertex(int t, int v) const;
};

/// Sum of the angles theta (#T x 6) around edge e: the edge constraint's left-hand side (2 pi
/// on an interior edge of an immersion, the prescribed sum of a boundary edge).
inline double wheel_angle_sum(const DihedralAngles& theta, const Topology& topo, int e) {
  double sum = 0;
  for (const WheelEntry& w : topo.wheel_of(e)) sum += theta(w.tet, w.column);
  return sum;
}

/// Build the topology. @throw dihedra::InvalidInput when a tet repeats a vertex, an id is out
/// of range, or a face is shared by more than two tets (named in the message). Other defects
/// (non-manifold boundary, several components, genus) are reported, not thrown.
[[nodiscard]] Topology build_topology(const TetIndices& T, int n_vertices);

} // namespace dihedra::angles
