// SPDX-License-Identifier: GPL-3.0-or-later
// Noise shaping of the angle quantization (beyond Sec. 5.5): the encoder, which knows the
// source positions, picks for each angle one of the two samples around it so that the
// quantization errors stay invisible to flattening and reconstruction.
#pragma once
#include <dihedra/core/tet_mesh.hpp>

#include <Eigen/Core>

#include <array>
#include <cstdint>
#include <vector>

namespace dihedra::apps::detail {

/// d theta_c / d (vertex k, coordinate j) of the six dihedral angles of a tet (columns of the
/// local edge order), column 3 k + j; central differences of the robust formula
/// theta_ij = atan2(3 V l_ij, -2 N_i . N_j) (MATH.md).
[[nodiscard]] Eigen::Matrix<double, 6, 12> angle_gradients(const Positions& V, const Eigen::Vector4i& tet);

/// Flattening moves the decoded angles Theta^ to the nearest realizable field; to first order
/// the vertices then move by dx = (J^T J)^-1 J^T e, with e = Theta^ - Theta the quantization
/// errors and J = d Theta / d x. Errors with J^T e = 0 are removed completely. The shaper
/// keeps the running "force" r = J^T e on every vertex small, error diffusion style: for each
/// angle in coding order it picks, of the two samples around the angle, the one that
/// minimizes |r + e g|^2 + lambda |g|^2 e^2 over the tet's four vertices (g = d theta / dx).
class ErrorShaper {
public:
  ErrorShaper(const Positions& V, const TetIndices& T, double lambda);
  /// Prepare slot s = 6 t + c with source angle theta: the two samples around it (equal at the
  /// ends of the codebook).
  std::array<std::uint32_t, 2> candidates(std::int64_t s, double theta, const std::vector<double>& codebook);
  /// Shaping cost of sample q for the prepared slot, divided by |g|^2 (radians squared), up to
  /// a constant of the slot: |r + e g|^2 / |g|^2 + lambda e^2.
  double cost(std::uint32_t q) const;
  /// Take sample q for the prepared slot: the forces on its vertices grow by e g.
  void commit(std::uint32_t q);
  /// candidates, then the cheaper one, committed.
  std::uint32_t choose(std::int64_t s, double theta, const std::vector<double>& codebook);

private:
  const Positions* V_;
  const TetIndices* T_;
  double lambda_;
  std::vector<Eigen::Vector3d> force_;
  std::int64_t tet_ = -1, slot_ = -1;
  double theta_ = 0;
  const std::vector<double>* codebook_ = nullptr;
  Eigen::Matrix<double, 6, 12> gradients_;
};

} // namespace dihedra::apps::detail
