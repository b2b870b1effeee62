// SPDX-License-Identifier: GPL-3.0-or-later
// Per-tet layouts from dihedral angles and the gluing of two of them (Sec. 4 "Local
// Constructions", "Linear Relations"; Appendix C; MATH.md "Trilateration", "Gluing").
#pragma once
#include <dihedra/core/tet_mesh.hpp>

#include <Eigen/Core>
#include <vector>

namespace dihedra::reconstruct::detail {

/// Six edge lengths in the column order of the angle array: entry c is the length of the edge
/// kEdgeVertices[c] that carries theta_c.
using EdgeLengths = Eigen::Matrix<double, 6, 1>;
/// Local vertex positions v0..v3 of one tet, one row each.
using TetLayout = Eigen::Matrix<double, 4, 3>;

/// l_ij = b * 2 sin(theta_ij) C_ij (MATH.md "Edge lengths"), b chosen so that the longest edge
/// has unit length. Non-positive or non-finite lengths (angles that break the cell
/// inequalities) are clamped to a tiny positive length; `clamped` is then set.
EdgeLengths edge_lengths(const Eigen::Matrix<double, 1, 6>& theta, bool& clamped);

/// Trilateration of Appendix C (as completed in MATH.md): v0 at the origin, v1 on +X, v2 in the
/// XY half-plane y > 0 and v3 above it (z > 0), so the layout is positively oriented. Negative
/// squared heights (lengths that violate a triangle or tetrahedron inequality) are clamped to
/// a tiny positive height; `clamped` is then set. The result is always finite.
TetLayout trilaterate(const EdgeLengths& lengths, bool& clamped);

/// Layout of one tet from its angles alone, accurate on slivers where the two steps above lose
/// precision (both cancel to ~eps / delta^2 for a tet of relative thickness delta) and valid
/// for any angles. Corner angles come from the vertex links by the spherical half-angle
/// formula tan^2(phi/2) = sin(w/2) sin(t0 - w/2) / (sin(t1 - w/2) sin(t2 - w/2)) (w the solid
/// angle; MATH.md "Corner angles", rewritten without cancellation); the best-shaped face is
/// laid out by the law of sines, and the fourth vertex is hinged onto its best edge by the
/// dihedral angle there. Exact for the angles of a tet; for angles that admit no tet it uses
/// only a subset of them and clamps what is out of range (`clamped` is then set). Positively
/// oriented, longest edge 1.
TetLayout angle_layout(const Eigen::Matrix<double, 1, 6>& theta, bool& clamped);

/// One local construction without the consistency check of local_constructions: Appendix C,
/// or angle_layout when Appendix C needs a clamp. `infeasible` is set when angle_layout clamps.
TetLayout local_construction(const Eigen::Matrix<double, 1, 6>& theta, bool& infeasible);

/// Local constructions of every tet of an angle field: Appendix C (edge lengths
/// l_ij = b 2 sin(theta_ij) C_ij, then trilateration) and, for the tets where it clamps, is a
/// sliver, or does not reproduce the field's angles to 1e-9, also angle_layout; the one whose
/// angles are closer to the field's is kept (Appendix C's always loses when it had to clamp).
struct LocalConstructions {
  std::vector<TetLayout> layout;   ///< #T layouts, longest edge of each = 1
  std::vector<double> shape;       ///< #T normalized volume 6 V / l_max^3 (1/sqrt(2) for regular)
  std::vector<char> clamped;       ///< #T: the kept layout needed a clamp (angles that admit no tet)
  std::vector<char> angle_layout;  ///< #T: the kept layout is angle_layout's
  int n_clamped = 0, n_angle_layout = 0;
};
LocalConstructions local_constructions(const DihedralAngles& theta);

/// Glue: the similarity that maps triangle `from` (rows p1, p2, p3) onto triangle `to`
/// (rows q1, q2, q3), applied to `apex`. Built from the frame (edge, edge, scaled normal) of
/// each triangle, so it is exact when the triangles are similar and degrades gracefully
/// (an affine fit in the plane) when they are not (Sec. 4 "Linear Relations").
Eigen::Vector3d glue_apex(const Eigen::Matrix3d& from, const Eigen::Vector3d& apex, const Eigen::Matrix3d& to);

/// Barycentric coordinates a of `point` with respect to the tet `layout`:
/// [v0 v1 v2 v3; 1 1 1 1] a = [point; 1] (MATH.md "Gluing").
Eigen::Vector4d barycentric(const TetLayout& layout, const Eigen::Vector3d& point);

} // namespace dihedra::reconstruct::detail
