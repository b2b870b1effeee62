// SPDX-License-Identifier: GPL-3.0-or-later
// Positions to dihedral angles ("From Positions to Dihedral Angles", Sec. 5), solid angles
// (Sec. 3) and per-mesh quality figures.
#include "tet_terms.hpp"

#include <dihedra/angles/dihedral.hpp>
#include <dihedra/core/errors.hpp>

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <string>
#include <vector>

namespace dihedra::angles {

namespace {

using Index = Eigen::Index;

void check_ids(const Positions& V, const TetIndices& T) {
  for (Index t = 0; t < T.rows(); ++t)
    for (int i = 0; i < 4; ++i)
      if (T(t, i) < 0 || T(t, i) >= V.rows())
        throw InvalidInput("tet " + std::to_string(t) + ": vertex id " + std::to_string(T(t, i)) + " out of range [0, " +
                           std::to_string(V.rows()) + ")");
}

/// Signed volume and the six angles of tet t of the mesh (tet_dihedral_angles).
double tet_angles(const Positions& V, const TetIndices& T, Index t, double* theta) {
  std::array<Eigen::Vector3d, 4> p;
  for (int i = 0; i < 4; ++i) p[static_cast<size_t>(i)] = V.row(T(t, i)).transpose();
  return tet_dihedral_angles(p, theta);
}

double tet_edge_length_sum(const Positions& V, const TetIndices& T, Index t) {
  double sum = 0;
  for (const auto& e : kEdgeVertices) sum += (V.row(T(t, e[0])) - V.row(T(t, e[1]))).norm();
  return sum;
}

} // namespace

// theta_ij = atan2(3 |V| l_ij, -2 N_i . N_j) with area-weighted outward normals N_i (MATH.md;
// sin theta_ij = 3 V l_ij / (2 a_i a_j)). An inverted tet flips all four normals, which leaves
// N_i . N_j unchanged.
double tet_normalized_volume(const std::array<Eigen::Vector3d, 4>& p) {
  double squares = 0;
  for (const auto& e : kEdgeVertices) squares += (p[static_cast<std::size_t>(e[0])] - p[static_cast<std::size_t>(e[1])]).squaredNorm();
  const double l_rms = std::sqrt(squares / 6);
  const double volume = (p[1] - p[0]).cross(p[2] - p[0]).dot(p[3] - p[0]) / 6;
  return l_rms > 0 ? 6 * std::numbers::sqrt2 * volume / (l_rms * l_rms * l_rms) : 0.0;
}

double tet_dihedral_angles(const std::array<Eigen::Vector3d, 4>& p, double* theta) {
  std::array<Eigen::Vector3d, 4> N;
  for (int f = 0; f < 4; ++f) {
    const auto& fv = kFaceVertices[static_cast<size_t>(f)];
    const Eigen::Vector3d& a = p[static_cast<size_t>(fv[0])];
    N[static_cast<size_t>(f)] = 0.5 * (p[static_cast<size_t>(fv[1])] - a).cross(p[static_cast<size_t>(fv[2])] - a);
  }
  const double volume = (p[1] - p[0]).cross(p[2] - p[0]).dot(p[3] - p[0]) / 6.0;
  for (int c = 0; c < 6; ++c) {
    const auto [i, j] = kFacePair[static_cast<size_t>(c)];
    const auto [k, l] = kEdgeVertices[static_cast<size_t>(c)];
    const double length = (p[static_cast<size_t>(k)] - p[static_cast<size_t>(l)]).norm();
    theta[c] = std::atan2(3 * std::abs(volume) * length, -2 * N[static_cast<size_t>(i)].dot(N[static_cast<size_t>(j)]));
  }
  return volume;
}

DihedralAngles dihedral_angles(const Positions& V, const TetIndices& T) {
  check_ids(V, T);
  DihedralAngles theta(T.rows(), 6);
#pragma omp parallel for schedule(static)
  for (Index t = 0; t < T.rows(); ++t) tet_angles(V, T, t, theta.row(t).data());
  return theta;
}

SolidAngles solid_angles(const DihedralAngles& theta) {
  SolidAngles omega(theta.rows(), 4);
#pragma omp parallel for schedule(static)
  for (Index t = 0; t < theta.rows(); ++t)
    for (int v = 0; v < 4; ++v) omega(t, v) = detail::solid_angle(theta.row(t).data(), v);
  return omega;
}

double corner_cosine(const DihedralAngles& theta, int tet, int face, int vertex) {
  if (tet < 0 || tet >= theta.rows() || face < 0 || face > 3 || vertex < 0 || vertex > 3 || face == vertex)
    throw InvalidInput("corner_cosine: no corner at vertex " + std::to_string(vertex) + " of face " + std::to_string(face) +
                       " of tet " + std::to_string(tet) + " (" + std::to_string(theta.rows()) + " tets)");
  return detail::corner_cosine(detail::corner_input(theta.row(tet).data(), face, vertex));
}

TetQuality tet_quality(const Positions& V, const TetIndices& T) {
  check_ids(V, T);
  TetQuality q;
  const Index n = T.rows();
  if (n == 0) return q;
  std::vector<double> volume(static_cast<size_t>(n)), lengths(static_cast<size_t>(n));
  double min_angle = std::numeric_limits<double>::infinity(), max_angle = -min_angle;
#pragma omp parallel for schedule(static) reduction(min : min_angle) reduction(max : max_angle)
  for (Index t = 0; t < n; ++t) {
    double theta[6];
    volume[static_cast<size_t>(t)] = tet_angles(V, T, t, theta);
    lengths[static_cast<size_t>(t)] = tet_edge_length_sum(V, T, t);
    min_angle = std::min(min_angle, *std::min_element(theta, theta + 6));
    max_angle = std::max(max_angle, *std::max_element(theta, theta + 6));
  }
  // Serial sum: the threshold must not depend on the thread count.
  double length_sum = 0;
  for (double l : lengths) length_sum += l;
  const double mean_edge = length_sum / (6.0 * static_cast<double>(n));
  const double tiny = 1e-12 * mean_edge * mean_edge * mean_edge;
  q.min_dihedral = min_angle;
  q.max_dihedral = max_angle;
  q.min_volume = *std::min_element(volume.begin(), volume.end());
  q.max_volume = *std::max_element(volume.begin(), volume.end());
  for (double v : volume) {
    q.n_inverted += v < 0;
    q.n_degenerate += std::abs(v) <= tiny;
  }
  return q;
}

} // namespace dihedra::angles
