// SPDX-License-Identifier: GPL-3.0-or-later
// A conformal map of a genus-0 boundary surface onto the unit sphere, for the cube labelling
// (PolycubeOptions::cube_labels): the six regions that a cube's face cones cut from a sphere
// are six disks in a cube's arrangement, whatever the shape. Private to dihedra::apps; tested
// in tests/unit_polycube.
#pragma once
#include <dihedra/core/tet_mesh.hpp>

namespace dihedra::apps::detail {

struct SphereMap {
  Positions X;  ///< #V x 3: the surface's vertices on the unit sphere (rows of other vertices 0)
  int iterations = 0;
  double radius_spread = 0;  ///< (max - min) distance from the centre over the mean, at the end
  int n_folded = 0;  ///< triangles turned over on the sphere after the local untangling (0: an embedding)
};

/// Conformalized mean curvature flow (Kazhdan, Solomon and Ben-Chen 2012): implicit steps
/// (M_t + dt L_0) X_{t+1} = M_t X_t with the cotangent stiffness L_0 of the input and the lumped
/// mass M_t of the current surface, each step re-centred and scaled to unit area, until no
/// vertex moves by `tolerance` in a step (or `max_iterations`, or the step fails); of the
/// iterates, the one whose projection folds fewest triangles (a thin part can pinch and the flow
/// degenerate) is made isotropic (its area-weighted second moments) and projected from its centre
/// onto the sphere; the vertices of triangles still turned over there move to the normalized
/// mean of their neighbours (over growing regions) until none is. A genus-0 surface flows
/// towards a round, star-shaped one; protrusions shrink, so their regions are small.
/// `F`: closed manifold triangles over the rows of V.
[[nodiscard]] SphereMap conformal_sphere(const Positions& V, const TriIndices& F, int max_iterations = 100,
                                         double tolerance = 1e-3);

} // namespace dihedra::apps::detail
