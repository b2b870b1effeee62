// SPDX-License-Identifier: GPL-3.0-or-later
// Test meshes and deformations made by the project itself: the bar of Figure 5 (Sec. 5.2) and
// its bent and twisted poses, a part of a real model rotated, a cube and a ball.
#pragma once
#include <dihedra/core/tet_mesh.hpp>  // TetMesh, Positions (#V x 3)

#include <cstdint>
#include <optional>

namespace dihedra::apps {

/// Box [lo, hi] split into nx x ny x nz cells of 6 tets each (Kuhn/Freudenthal: every cell cut
/// along the same main diagonal, so faces match), positively oriented, vertex (i, j, k) at id
/// i + (nx + 1) (j + (ny + 1) k). @throw dihedra::InvalidInput for a count < 1 or an empty box.
[[nodiscard]] TetMesh box_mesh(int nx, int ny, int nz, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi);

/// The straight bar of Figure 5: a box along +x with a square unit cross-section centred on the
/// x axis, x in [0, length]; cells are cubes, chosen so that the tet count is near `target_tets`
/// for the length/width ratio `aspect` (9000 tets, aspect 7: 6 x 6 x 42 cells, 9072 tets).
/// @throw dihedra::InvalidInput for target_tets < 6 or aspect <= 0.
[[nodiscard]] TetMesh bar_mesh(int target_tets = 9000, double aspect = 7);

/// The unit ball: box_mesh(n, n, n) of [-1, 1]^3 mapped radially (each cube shell onto a
/// sphere), positively oriented.
[[nodiscard]] TetMesh ball_mesh(int cells_across);

/// Twist about the line through the centre of the y-z extent, parallel to x: the cross-section
/// at x turns by `degrees` (x - x_min) / (x_max - x_min) (right-handed about +x). Volume-preserving.
[[nodiscard]] Positions twisted(const Positions& V, double degrees);

/// Bend in the x-y plane: the x extent is laid along a circular arc of total angle `degrees`
/// (towards +y), lengths along the centre line kept. @throw dihedra::InvalidInput when the arc's
/// radius would be below the half-width in y (the inner side would fold).
[[nodiscard]] Positions bent(const Positions& V, double degrees);

/// A rigid rotation of one part of a model, blended smoothly into the rest: with d = p . n
/// (n = `normal`, normalized) and the band [s0, s1] (s0 at fraction `at` of the extent of d,
/// s1 = s0 + `blend` x extent), a vertex turns about the axis through `center` by
/// degrees x smoothstep((d - s0) / (s1 - s0)): not at all below s0, rigidly beyond s1.
struct RotatePart {
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();
  Eigen::Vector3d normal = Eigen::Vector3d::UnitX();
  double at = 0.5;      ///< where the blend band starts, fraction of the extent along normal
  double blend = 0.25;  ///< band width, fraction of the extent (wider bands distort less)
  double degrees = 90;
  /// Point on the rotation axis; default: the mean of the vertices inside the band (the "joint").
  std::optional<Eigen::Vector3d> center;
};
/// @throw dihedra::InvalidInput for a zero axis or normal, at outside [0, 1], blend <= 0
[[nodiscard]] Positions rotate_part(const Positions& V, const RotatePart& part);

/// A tangled copy of a positively oriented mesh for untangling tests (Sec. 5.4, Table 1): every
/// interior vertex (not on a boundary face) moved by a seeded Gaussian displacement of standard
/// deviation s x the mean length of its edges, with the smallest s (bisection) that inverts at
/// least `fraction_inverted` of the tets. Boundary vertices do not move. Deterministic for a seed.
/// @throw dihedra::InvalidInput when fraction_inverted is not in (0, 1) or no interior vertex
///        can reach it (e.g. a mesh without interior vertices)
struct Tangled {
  Positions V;
  double scale = 0;         ///< s
  double fraction_inverted = 0;
};
[[nodiscard]] Tangled tangled(const TetMesh& mesh, double fraction_inverted, std::uint64_t seed);

} // namespace dihedra::apps
