// SPDX-License-Identifier: GPL-3.0-or-later
#include "similarity.hpp"

#include <Eigen/Geometry>
#include <cmath>

namespace dihedra::reconstruct::detail {

Eigen::Matrix4d similarity_fit(const Eigen::MatrixX3d& from, const Eigen::MatrixX3d& to, bool rotate) {
  if (from.rows() == 0) return Eigen::Matrix4d::Identity();
  if (rotate) return Eigen::umeyama(from.transpose(), to.transpose(), /*with_scaling=*/true);
  const Eigen::RowVector3d cf = from.colwise().mean(), ct = to.colwise().mean();
  const double den = (from.rowwise() - cf).squaredNorm();
  const double s = den > 0 ? ((from.rowwise() - cf).cwiseProduct(to.rowwise() - ct)).sum() / den : 1.0;
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m.topLeftCorner<3, 3>() *= s;
  m.topRightCorner<3, 1>() = (ct - s * cf).transpose();
  return m;
}

void apply(const Eigen::Matrix4d& m, Eigen::MatrixX3d& x) {
  x = (x * m.topLeftCorner<3, 3>().transpose()).rowwise() + m.topRightCorner<3, 1>().transpose();
}

void canonical_frame(Eigen::MatrixX3d& x) {
  if (x.rows() == 0) return;
  const Eigen::RowVector3d lo = x.colwise().minCoeff(), hi = x.colwise().maxCoeff();
  x.rowwise() -= 0.5 * (lo + hi);
  const double d = (hi - lo).norm();
  if (d > 0 && std::isfinite(d)) x /= d;
}

double rms_distance(const Eigen::MatrixX3d& a, const Eigen::MatrixX3d& b) {
  return a.rows() ? std::sqrt((a - b).squaredNorm() / static_cast<double>(a.rows())) : 0.0;
}

double bbox_diagonal(const Eigen::MatrixX3d& x) {
  return x.rows() ? (x.colwise().maxCoeff() - x.colwise().minCoeff()).norm() : 0.0;
}

} // namespace dihedra::reconstruct::detail
