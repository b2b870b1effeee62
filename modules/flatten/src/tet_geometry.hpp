// SPDX-License-Identifier: GPL-3.0-or-later
// One tetrahedron: dihedral angles and their exact derivatives with respect to the vertex
// positions and to the edge lengths (what the reduced Gauss-Newton spaces need).
#pragma once
#include <Eigen/Core>

namespace dihedra::flatten::detail {

using Angles6 = Eigen::Matrix<double, 6, 1>;
using Corners = Eigen::Matrix<double, 4, 3, Eigen::RowMajor>;            ///< rows = v0..v3
using PositionJacobian = Eigen::Matrix<double, 6, 12, Eigen::RowMajor>;  ///< d theta_c / d (v0x v0y v0z v1x ...)
using LengthJacobian = Eigen::Matrix<double, 6, 6, Eigen::RowMajor>;     ///< d theta_c / d l_c'

/// Angles (column order of local_edges.hpp) of the tet P, theta = atan2(3 V l, -2 N_i . N_j)
/// (MATH.md), and d theta / d P when J != nullptr: for the angle on edge (k, l) between faces
/// i and j, d/dv_i = |e| N_j / (2 A_j^2), d/dv_j = |e| N_i / (2 A_i^2), and for the edge ends
/// d/dv_k = (t_i - 1) d/dv_i + (t_j - 1) d/dv_j, d/dv_l = -t_i d/dv_i - t_j d/dv_j with
/// t_x = (v_x - v_k).e / |e|^2 (the derivative of the bending angle, Bridson et al. 2003).
/// @return signed volume (the derivatives are meaningless unless it is > 0)
double dihedral_jacobian(const Corners& P, Angles6& theta, PositionJacobian* J);

/// A tet with edge lengths `l` (l[c] on the edge of column c) laid out by trilateration
/// (MATH.md, Appendix C), positively oriented. @return false if the lengths form no tet
/// (or a degenerate one: squared height below `margin` times the squared longest edge).
bool trilaterate(const Angles6& l, Corners& P, double margin = 1e-14);

/// Angles of the tet with edge lengths `l` and d theta / d l. Since theta(P) = theta(l(P)),
/// d theta/dP = d theta/dl B with B = dl/dP (6 x 12, rank 6), so d theta/dl = d theta/dP R
/// for any right inverse R of B; R = B^T (B B^T)^-1. @return false as trilaterate().
bool length_jacobian(const Angles6& l, Angles6& theta, LengthJacobian* J);

/// Edge lengths up to a common scale of the tet whose angles are `theta`: l_ij proportional
/// to s_ij C_ij (MATH.md "Edge lengths"), C the cofactors of the Gram matrix. For angles
/// that form no tet, non-positive values are clamped to `floor` times the largest.
Angles6 lengths_from_angles(const Angles6& theta, double floor = 1e-3);

} // namespace dihedra::flatten::detail
