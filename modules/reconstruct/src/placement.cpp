// SPDX-License-Identifier: GPL-3.0-or-later
#include "placement.hpp"

#include <dihedra/core/errors.hpp>
#include <dihedra/reconstruct/reconstruct.hpp>

#include <Eigen/Geometry>
#include <cmath>
#include <fmt/core.h>

namespace dihedra::reconstruct {

namespace {
std::vector<int> used_vertices(const TetIndices& T, Eigen::Index n_vertices) {
  std::vector<char> used(static_cast<size_t>(n_vertices), 0);
  for (Eigen::Index t = 0; t < T.rows(); ++t)
    for (int i = 0; i < 4; ++i) {
      const int v = T(t, i);
      if (v < 0 || v >= n_vertices)
        throw InvalidInput(fmt::format("tet {} uses vertex {} but there are {} vertices", t, v, n_vertices));
      used[static_cast<size_t>(v)] = 1;
    }
  std::vector<int> ids;
  for (int v = 0; v < n_vertices; ++v)
    if (used[static_cast<size_t>(v)]) ids.push_back(v);
  return ids;
}
} // namespace

SolidMoments solid_moments(const Positions& V, const TetIndices& T) {
  const std::vector<int> used = used_vertices(T, V.rows());
  SolidMoments m;
  Eigen::Vector3d weighted = Eigen::Vector3d::Zero();
  for (Eigen::Index t = 0; t < T.rows(); ++t) {
    const double vol = signed_volume(V, T.row(t).transpose());
    Eigen::Vector3d c = Eigen::Vector3d::Zero();
    for (int i = 0; i < 4; ++i) c += V.row(T(t, i)).transpose() / 4.0;
    m.volume += vol;
    weighted += vol * c;
  }
  if (m.volume != 0) {
    m.centroid = weighted / m.volume;
  } else if (!used.empty()) {
    for (const int v : used) m.centroid += V.row(v).transpose();
    m.centroid /= static_cast<double>(used.size());
  }
  return m;
}

void apply_similarity(Positions& V, const TetIndices& T, const format::Similarity& similarity, bool rotate) {
  detail::place_by_similarity(V, T, similarity, rotate, nullptr);
}

namespace detail {

void place_by_similarity(Positions& V, const TetIndices& T, const format::Similarity& s, bool rotate,
                         const std::vector<int>* reference_rows) {
  const std::vector<int> used = used_vertices(T, V.rows());
  const Eigen::Index n = static_cast<Eigen::Index>(used.size());
  if (rotate && s.reference) {
    const auto ref_row = [&](int v) { return reference_rows ? (*reference_rows)[static_cast<size_t>(v)] : v; };
    if (!reference_rows && s.reference->rows() != V.rows())
      throw InvalidInput(fmt::format("similarity: the reference has {} rows, the mesh {} vertices", s.reference->rows(), V.rows()));
    Eigen::Matrix3Xd from(3, n), to(3, n);
    for (Eigen::Index i = 0; i < n; ++i) {
      const int v = used[static_cast<size_t>(i)], r = ref_row(v);
      if (r < 0 || r >= s.reference->rows())
        throw InvalidInput(fmt::format("similarity: the reference has {} rows, vertex {} is missing", s.reference->rows(), r));
      from.col(i) = V.row(v).transpose();
      to.col(i) = s.reference->row(r).transpose();
    }
    // Kabsch (Umeyama without scale): the proper rotation that best maps the centred
    // reconstruction onto the centred reference; only the rotation is kept.
    const Eigen::Matrix3d R = Eigen::umeyama(from, to, /*with_scaling=*/false).topLeftCorner<3, 3>();
    const Eigen::Vector3d mean = from.rowwise().mean();
    for (const int v : used) V.row(v) = (R * (V.row(v).transpose() - mean) + mean).transpose();
  }
  const SolidMoments m = solid_moments(V, T);
  if (!(m.volume > 0) || !std::isfinite(m.volume))
    throw SolverError(fmt::format("similarity: the reconstructed mesh has volume {} (not > 0), so it cannot be scaled to "
                                  "the recorded volume {}",
                                  m.volume, s.volume));
  // Scale about the centre of gravity (which it keeps), then move that centre to the target.
  const double k = std::cbrt(s.volume / m.volume);
  for (const int v : used) V.row(v) = (k * (V.row(v).transpose() - m.centroid) + s.centroid).transpose();
}

} // namespace detail
} // namespace dihedra::reconstruct
