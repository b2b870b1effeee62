// SPDX-License-Identifier: GPL-3.0-or-later
#include <dihedra/core/local_edges.hpp>
#include <dihedra/core/tet_mesh.hpp>

#include <Eigen/Geometry>
#include <algorithm>
#include <array>

namespace dihedra {

TriIndices boundary_faces(const TetIndices& T, std::vector<std::pair<int, int>>* face_of_tet) {
  // Sort every face by its sorted vertex triple; a triple seen once is on the boundary.
  struct Key { std::array<int, 3> v; int tet, face; };
  std::vector<Key> keys;
  keys.reserve(static_cast<size_t>(T.rows()) * 4);
  for (int t = 0; t < T.rows(); ++t)
    for (int f = 0; f < 4; ++f) {
      std::array<int, 3> v{T(t, kFaceVertices[f][0]), T(t, kFaceVertices[f][1]), T(t, kFaceVertices[f][2])};
      std::sort(v.begin(), v.end());
      keys.push_back({v, t, f});
    }
  std::sort(keys.begin(), keys.end(), [](const Key& a, const Key& b) {
    return a.v != b.v ? a.v < b.v : (a.tet != b.tet ? a.tet < b.tet : a.face < b.face);
  });
  std::vector<std::pair<int, int>> found;
  for (size_t i = 0; i < keys.size();) {
    size_t j = i + 1;
    while (j < keys.size() && keys[j].v == keys[i].v) ++j;
    if (j - i == 1) found.emplace_back(keys[i].tet, keys[i].face);
    i = j;
  }
  std::sort(found.begin(), found.end());
  TriIndices F(static_cast<Eigen::Index>(found.size()), 3);
  for (size_t k = 0; k < found.size(); ++k)
    for (int c = 0; c < 3; ++c) F(static_cast<Eigen::Index>(k), c) = T(found[k].first, kFaceVertices[found[k].second][c]);
  if (face_of_tet) *face_of_tet = std::move(found);
  return F;
}

double signed_volume(const Positions& V, const Eigen::Vector4i& tet) {
  const Eigen::Vector3d a = V.row(tet[0]), b = V.row(tet[1]), c = V.row(tet[2]), d = V.row(tet[3]);
  return (b - a).cross(c - a).dot(d - a) / 6.0;
}

int count_not_positive(const Positions& V, const TetIndices& T) {
  int n = 0;
  for (Eigen::Index t = 0; t < T.rows(); ++t)
    if (!(signed_volume(V, T.row(t).transpose()) > 0)) ++n;
  return n;
}

bool orient_majority_positive(const Positions& V, TetIndices& T) {
  Eigen::Index negative = 0;
  for (Eigen::Index t = 0; t < T.rows(); ++t)
    if (signed_volume(V, T.row(t).transpose()) < 0) ++negative;
  if (2 * negative <= T.rows()) return false;
  T.col(2).swap(T.col(3));
  return true;
}

VertexTets::VertexTets(const TetIndices& T, int n_vertices) : offsets(static_cast<std::size_t>(n_vertices) + 1, 0) {
  for (Eigen::Index t = 0; t < T.rows(); ++t)
    for (int i = 0; i < 4; ++i) ++offsets[static_cast<std::size_t>(T(t, i)) + 1];
  for (std::size_t v = 0; v + 1 < offsets.size(); ++v) offsets[v + 1] += offsets[v];
  tets.resize(static_cast<std::size_t>(offsets.back()));
  std::vector<int> fill(offsets.begin(), offsets.end() - 1);
  for (Eigen::Index t = 0; t < T.rows(); ++t)
    for (int i = 0; i < 4; ++i) tets[static_cast<std::size_t>(fill[static_cast<std::size_t>(T(t, i))]++)] = static_cast<int>(t);
}

} // namespace dihedra
