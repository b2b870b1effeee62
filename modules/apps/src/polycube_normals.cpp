// SPDX-License-Identifier: GPL-3.0-or-later
// How far the boundary normals of a polycube map are from their label's axis (Sec. 5.1).
#include <dihedra/apps/polycube.hpp>
#include <dihedra/core/errors.hpp>

#include <Eigen/Geometry>
#include <fmt/core.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <numbers>
#include <vector>

namespace dihedra::apps {

namespace {
std::array<int, 3> sorted_key(int a, int b, int c) {
  std::array<int, 3> k{a, b, c};
  std::sort(k.begin(), k.end());
  return k;
}
} // namespace

NormalDeviation normal_deviation(const Positions& V, const TetIndices& T, const std::vector<format::FaceLabel>& labels) {
  const TriIndices F = boundary_faces(T);
  std::map<std::array<int, 3>, int> index;
  for (Eigen::Index f = 0; f < F.rows(); ++f) index[sorted_key(F(f, 0), F(f, 1), F(f, 2))] = static_cast<int>(f);
  NormalDeviation d;
  double sum = 0;
  for (const auto& l : labels) {
    const auto it = index.find(sorted_key(l.a, l.b, l.c));
    if (it == index.end())
      throw InvalidInput(fmt::format("normal deviation: labelled triangle ({}, {}, {}) is not a boundary face", l.a, l.b, l.c));
    const int f = it->second;
    const Eigen::Vector3d p0 = V.row(F(f, 0)).transpose();
    const Eigen::Vector3d n = (V.row(F(f, 1)).transpose() - p0).cross(V.row(F(f, 2)).transpose() - p0);
    const Eigen::Vector3d a = format::axis_of_label(l.label);
    const double deg = std::atan2(n.cross(a).norm(), n.dot(a)) * 180 / std::numbers::pi;
    d.max_deg = std::max(d.max_deg, deg);
    sum += deg;
    ++d.n_faces;
  }
  d.mean_deg = d.n_faces ? sum / d.n_faces : 0;
  return d;
}

} // namespace dihedra::apps
