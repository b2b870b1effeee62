// SPDX-License-Identifier: GPL-3.0-or-later
// Final placement of a reconstruction (Sec. 4: "We choose the final rigid transformation to
// fulfill individual application needs").
#pragma once
#include <Eigen/Core>

namespace dihedra::reconstruct::detail {

/// The similarity (rotation, uniform scale, translation; Umeyama 1991) that best maps the rows
/// of `from` onto the rows of `to` in the least-squares sense, as a 4x4 homogeneous matrix.
/// Without `rotate`, only scale and translation (for axis-aligned polycube results).
Eigen::Matrix4d similarity_fit(const Eigen::MatrixX3d& from, const Eigen::MatrixX3d& to, bool rotate = true);
/// Apply a 4x4 homogeneous transform to every row.
void apply(const Eigen::Matrix4d& transform, Eigen::MatrixX3d& x);
/// Canonical frame: bounding box centred at the origin, unit bounding-box diagonal.
void canonical_frame(Eigen::MatrixX3d& x);
/// rms distance between corresponding rows.
double rms_distance(const Eigen::MatrixX3d& a, const Eigen::MatrixX3d& b);
/// Bounding-box diagonal of the rows.
double bbox_diagonal(const Eigen::MatrixX3d& x);

} // namespace dihedra::reconstruct::detail
