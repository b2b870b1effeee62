// SPDX-License-Identifier: GPL-3.0-or-later
// From positions to angles ("From Positions to Dihedral Angles", Sec. 5 of the paper).
#pragma once
#include <dihedra/core/tet_mesh.hpp>

#include <Eigen/Core>

#include <array>

namespace dihedra::angles {

/// #T x 4 solid angles, omega_i = theta_jk + theta_kl + theta_lj - pi (faces j,k,l != i).
using SolidAngles = Eigen::Matrix<double, Eigen::Dynamic, 4, Eigen::RowMajor>;

/// Interior dihedral angles of every tet, robust formula theta_ij = atan2(3 |V| l_ij, -2 N_i.N_j)
/// with area-weighted normals N_i (MATH.md). Angles are the geometric ones, in [0, pi], for
/// inverted tets too (|V|); inversion is reported by tet_quality, not hidden in the angles.
/// OpenMP-parallel over tets; the result does not depend on the thread count.
/// @throw dihedra::InvalidInput when a vertex id is out of range.
[[nodiscard]] DihedralAngles dihedral_angles(const Positions& V, const TetIndices& T);

/// The six angles of one tet with corners p (columns as dihedral_angles), computed as
/// dihedral_angles does; returns its signed volume.
double tet_dihedral_angles(const std::array<Eigen::Vector3d, 4>& p, double* theta);

/// 6 sqrt 2 V / l_rms^3 of the tet with corners p (l_rms the rms of its six edge lengths): 1 for
/// the regular tet, 0 for a flat one, negative for an inverted one; 0 when every edge is 0.
double tet_normalized_volume(const std::array<Eigen::Vector3d, 4>& p);

/// Solid angles from dihedral angles (linear, Sec. 3 "Objective Function").
[[nodiscard]] SolidAngles solid_angles(const DihedralAngles& theta);

/// Cosine of the corner angle at local vertex `vertex` of local face `face` of tet `tet`
/// (vertex != face), from the dihedral angles alone (MATH.md "Corner angles from dihedral
/// angles", evaluated in the sliver-safe form the facet and corner constraints use).
/// @pre angles in (0, pi)
[[nodiscard]] double corner_cosine(const DihedralAngles& theta, int tet, int face, int vertex);

/// Per-mesh quality figures of an immersion.
struct TetQuality {
  int n_inverted = 0;       ///< signed volume < 0
  int n_degenerate = 0;     ///< |volume| <= 1e-12 * (mean edge length over all tets)^3 (includes exact zero)
  double min_dihedral = 0;  ///< radians
  double max_dihedral = 0;
  double min_volume = 0, max_volume = 0;
};
/// @throw dihedra::InvalidInput when a vertex id is out of range (as dihedral_angles).
[[nodiscard]] TetQuality tet_quality(const Positions& V, const TetIndices& T);

} // namespace dihedra::angles
