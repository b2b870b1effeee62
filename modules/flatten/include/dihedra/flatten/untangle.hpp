// SPDX-License-Identifier: GPL-3.0-or-later
// A start for positions space when the immersion hook's positions still have inverted tets and
// the field fixes the boundary (untangling, Sec. 5.4): the foldover-free map energy of Garanzha
// et al., "Foldover-free maps in 50 lines of code" (SIGGRAPH 2021), over the free vertices, with
// their shrinking regularization of det J. Every tet maps from one regular reference tet, the
// shape flattening's untangling target aims at, or from each tet's own reference shape.
// Public: placement coding (apps, quantize) and reconstruction repair meshes with it
// (repair_tangles: free the vertices around the tangles, untangle them among the pinned rest).
#pragma once
#include <dihedra/angles/topology.hpp>
#include <dihedra/core/tet_mesh.hpp>

#include <vector>

namespace dihedra::flatten {

struct UntangleSettings {
  int max_rounds = 300;  ///< regularization updates at most
  /// L-BFGS iterations per round at most. Short rounds update eps more often: on the hook's
  /// positions of tangled bunny_libigl_34k (937 tets inverted), 300 left 62 inverted after
  /// 6000 iterations, 50 untangled in 4450 (16.6 s), 15 in 1455 (7.3 s); turbine_tetgen_60k
  /// (221 inverted): 26.7 s at 300, 4.8 s at 15, 36 rounds either way.
  int iterations_per_round = 20;
  int max_iterations = 6000;  ///< over all rounds
  /// Per-tet reference shapes: each tet of T maps from its own tet in these positions when that
  /// one is well shaped, from the regular tet of its volume when it is a sliver, and from the
  /// regular tet of their mean volume when it is not positive; so untangled tets keep their
  /// reference's shape and size. Null: every tet from the regular tet of the mean volume of V.
  const Positions* reference = nullptr;
  /// The untangler goes on until every tet with a free vertex has det J > min_det (with
  /// `reference`: its volume over its reference's), and every other tet is positive.
  double min_det = 0;
  /// Write V back also when the untangler ends without untangling but with fewer tets below
  /// the floor than it started with (else V changes only when untangled).
  bool keep_partial = false;
};

struct UntangleOutcome {
  bool untangled = false;  ///< every tet positive, those with a free vertex above min_det, at the end
  int inverted_before = 0, inverted_after = 0;
  int rounds = 0, iterations = 0;
};

/// Move the vertices that are not `pinned` (per vertex) until every tet of `T` has positive
/// volume (those with a free vertex det J above settings.min_det), or the settings' limits are reached. `V` is updated in place (pinned rows untouched,
/// bit for bit). Deterministic.
UntangleOutcome untangle_positions(const TetIndices& T, Positions& V, const std::vector<char>& pinned,
                                   const UntangleSettings& settings = {});

/// Tunables of repair_tangles.
struct RepairSettings {
  int rounds = 6;              ///< rounds at most; each frees one more ring of vertices
  double volume_ratio = 1e-3;  ///< a tet is clear with more than this of its reference's volume
  double min_det = 2e-3;       ///< the untangler's floor (UntangleSettings::min_det)
  const std::vector<char>* fixed = nullptr;  ///< per vertex: never freed (null: none)
};

struct RepairOutcome {
  bool repaired = false;              ///< nothing left to repair at the end
  int bad_before = 0, bad_after = 0;  ///< tets to repair
  int rounds = 0;
  int n_moved = 0;                    ///< vertices whose position changed
};

/// Mend a mesh locally: the tets to repair are those of P that are flat or inverted against
/// `reference` (at most volume_ratio of the reference tet's volume; not positive where the
/// reference tet is not), and every tet around an edge that P winds twice (an interior wheel's
/// angles off 2 pi by more than pi, a boundary wheel's above 2 pi: positive tets alone do not
/// make an immersion, and flattening cannot unwind such a wheel). Their vertices and the ring
/// around them are freed, start at their reference positions moved by P's drift from the
/// reference (interpolated from the pinned vertices; the freed region's own positions keep
/// their tangle), and are untangled among the pinned rest (untangle_positions, towards each
/// tet's reference shape, else towards regular tets). While tets remain, one more ring is
/// freed. Last, each moved vertex that can go back to its old position with everything around
/// it clear does. P changes only where that helps; deterministic.
/// @pre reference and P have the rows of `topology`'s vertices; topology is T's
RepairOutcome repair_tangles(const TetIndices& T, const angles::Topology& topology, const Positions& reference, Positions& P,
                             const RepairSettings& settings = {});

} // namespace dihedra::flatten
