// SPDX-License-Identifier: GPL-3.0-or-later
// Noise shaping of the angle quantization: error diffusion of the vertex forces J^T e.
#include "quantize_shaping.hpp"

#include <dihedra/core/local_edges.hpp>

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>

namespace dihedra::apps::detail {

namespace {

using Tet = Eigen::Matrix<double, 4, 3>;

/// The six angles of one tet, robust formula of MATH.md: theta_ij = atan2(3 |V| l_ij, -2 N_i.N_j)
/// with N_i the area-weighted outward normal of face i (the same as angles::dihedral_angles).
Eigen::Matrix<double, 6, 1> tet_angles(const Tet& p) {
  std::array<Eigen::Vector3d, 4> N;
  for (int f = 0; f < 4; ++f) {
    const auto& fv = kFaceVertices[static_cast<std::size_t>(f)];
    const Eigen::Vector3d a = p.row(fv[0]), b = p.row(fv[1]), c = p.row(fv[2]);
    N[static_cast<std::size_t>(f)] = 0.5 * (b - a).cross(c - a);
  }
  const Eigen::Vector3d e1 = p.row(1) - p.row(0), e2 = p.row(2) - p.row(0), e3 = p.row(3) - p.row(0);
  const double volume = std::abs(e1.dot(e2.cross(e3))) / 6;
  Eigen::Matrix<double, 6, 1> theta;
  for (int c = 0; c < 6; ++c) {
    const auto& [i, j] = kFacePair[static_cast<std::size_t>(c)];
    const auto& [k, l] = kEdgeVertices[static_cast<std::size_t>(c)];
    const double length = (p.row(k) - p.row(l)).norm();
    theta[c] = std::atan2(3 * volume * length, -2 * N[static_cast<std::size_t>(i)].dot(N[static_cast<std::size_t>(j)]));
  }
  return theta;
}

} // namespace

Eigen::Matrix<double, 6, 12> angle_gradients(const Positions& V, const Eigen::Vector4i& tet) {
  Tet p;
  for (int k = 0; k < 4; ++k) p.row(k) = V.row(tet[k]);
  double scale = 0;
  for (int c = 0; c < 6; ++c) scale = std::max(scale, (p.row(kEdgeVertices[c][0]) - p.row(kEdgeVertices[c][1])).norm());
  const double h = 1e-6 * (scale > 0 ? scale : 1.0);
  Eigen::Matrix<double, 6, 12> g;
  for (int k = 0; k < 4; ++k)
    for (int j = 0; j < 3; ++j) {
      Tet plus = p, minus = p;
      plus(k, j) += h;
      minus(k, j) -= h;
      g.col(3 * k + j) = (tet_angles(plus) - tet_angles(minus)) / (2 * h);
    }
  return g;
}

ErrorShaper::ErrorShaper(const Positions& V, const TetIndices& T, double lambda)
    : V_(&V), T_(&T), lambda_(lambda), force_(static_cast<std::size_t>(V.rows()), Eigen::Vector3d::Zero()) {}

std::array<std::uint32_t, 2> ErrorShaper::candidates(std::int64_t s, double theta, const std::vector<double>& codebook) {
  if (s / 6 != tet_) {
    tet_ = s / 6;
    gradients_ = angle_gradients(*V_, T_->row(static_cast<Eigen::Index>(tet_)).transpose());
  }
  slot_ = s;
  theta_ = theta;
  codebook_ = &codebook;
  const auto it = std::lower_bound(codebook.begin(), codebook.end(), theta);
  const auto last = static_cast<std::ptrdiff_t>(codebook.size()) - 1;
  const auto above = static_cast<std::uint32_t>(std::min<std::ptrdiff_t>(it - codebook.begin(), last));
  return {above > 0 ? above - 1 : 0, above};
}

double ErrorShaper::cost(std::uint32_t q) const {
  const auto g = gradients_.row(static_cast<Eigen::Index>(slot_ % 6));
  const double g2 = g.squaredNorm(), e = (*codebook_)[q] - theta_;
  if (!(g2 > 0)) return e * e;
  double sum = lambda_ * g2 * e * e;
  for (int k = 0; k < 4; ++k) sum += (force_[static_cast<std::size_t>((*T_)(tet_, k))] + e * g.segment<3>(3 * k).transpose()).squaredNorm();
  return sum / g2;
}

void ErrorShaper::commit(std::uint32_t q) {
  const auto g = gradients_.row(static_cast<Eigen::Index>(slot_ % 6));
  const double e = (*codebook_)[q] - theta_;
  for (int k = 0; k < 4; ++k) force_[static_cast<std::size_t>((*T_)(tet_, k))] += e * g.segment<3>(3 * k).transpose();
}

std::uint32_t ErrorShaper::choose(std::int64_t s, double theta, const std::vector<double>& codebook) {
  const auto [below, above] = candidates(s, theta, codebook);
  const std::uint32_t q = cost(below) <= cost(above) ? below : above;
  commit(q);
  return q;
}

} // namespace dihedra::apps::detail
