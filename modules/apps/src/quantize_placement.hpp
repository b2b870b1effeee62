// SPDX-License-Identifier: GPL-3.0-or-later
// Placement coding of a .dafq group (formats/DAFQ.md section 7.5, coding 2): the angles that
// the constraints determine are not coded. Tets are visited depth first; a tet glued by a
// face to the decoded ones adds one vertex, and three dihedral angles (those on the edges of
// that face) place it; every other angle follows from the positions so built, so the decoded
// field is consistent (it meets every constraint of Sec. 2 up to rounding).
#pragma once
#include <dihedra/angles/topology.hpp>
#include <dihedra/core/tet_mesh.hpp>
#include <dihedra/format/compressed_field.hpp>

#include <Eigen/Core>

#include <algorithm>
#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace dihedra::apps::detail {

/// The bound that keeps a source whose sharpest angle (the smallest of theta and pi - theta) is
/// `sharpest` inside it: `base`, lowered to 90% of `sharpest`. Placement's per-tet angle floors
/// and the flattening bound of chunk bnds (DAFQ.md 6.3) follow this one rule.
inline double bound_inside(double sharpest, double base) { return std::min(base, 0.9 * std::max(sharpest, 0.0)); }


/// The apex x of a tet over the face (a, b, c) (ordered as kFaceVertices orders the face
/// opposite the apex, so the apex is on the side of -(b - a) x (c - a)) whose dihedral angles
/// on the edges (a, b), (b, c), (c, a) are `alpha`: the point on the three half-planes that
/// leave those edges at those angles to the face. None when the half-planes do not meet in one
/// point on their proper sides.
[[nodiscard]] std::optional<Eigen::Vector3d> apex_from_angles(const std::array<Eigen::Vector3d, 3>& face,
                                                              const std::array<double, 3>& alpha);

/// What the encoder did, for the report.
struct PlacementStats {
  std::uint64_t n_placed = 0;     ///< tets that added a vertex from three coded angles
  std::uint64_t n_escaped = 0;    ///< of them, vertices sent as coordinates because no candidate kept every tet positive
  std::uint64_t n_seed_vertices = 0;  ///< raw vertices of the first tet of each component
  std::uint64_t n_moved = 0;      ///< vertices the repair moved (coding 3: in the stream; coding 2: chunk pmov)
  bool repair_fell_back = false;  ///< the repair gave up and moved every vertex to its source position
  double rms_vertex_error = 0;    ///< decoded against source positions, over the placed vertices
  Positions decoded;              ///< what the decoder gives: decode_placement, then the moves
  Positions before_repair;        ///< the decoded positions before the moves
  std::vector<char> completed_by_indices;  ///< per tet: its last vertex was placed by three coded angles
};

/// A placement group and the vertex moves (chunk pmov, DAFQ.md 6.4) that follow its decoding.
struct PlacementCode {
  format::QuantizedAngles group;
  std::vector<format::VertexMove> moves;
};

/// Placement group (selection all, coding 2) of the tets T (any order: they are visited depth
/// first over face adjacency, coding_order's source order, so each is glued to an earlier one), whose
/// source positions are V. Chooses, for each placed vertex, of the codebook indices around
/// its source angles the ones that keep every completed tet positive and land nearest to the
/// source position (closed loop: the encoder runs the decoder, so errors do not accumulate).
/// Where a vertex had no candidate and its raw position still leaves tets inverted, the repair
/// moves vertices around them until no decoded tet is inverted (see repair_placement).
/// `form` compact (coding 3, .dafq 3.0): escaped vertices and moves are coded as quantized
/// offsets from positions the decoder predicts, the moves at the end of the stream
/// (PlacementCode::moves stays empty); when there are neither, the group is coding 2, the same
/// stream. compact_seeds (coding 4, .dafq 4.0): so are the seed vertices after the first of each
/// component's first tet (192 raw bits each otherwise: most of a small mesh's file). raw
/// (coding 2): raw f64 coordinates, the moves in chunk pmov.
enum class PlacementForm { raw, compact, compact_seeds };
[[nodiscard]] PlacementCode encode_placement(const TetIndices& T, const angles::Topology& topology,
                                                       const Positions& V, int bits, PlacementForm form,
                                                       PlacementStats* stats = nullptr);

/// The repair after placement (DAFQ.md 6.4, informative): flatten::repair_tangles of the
/// decoded positions P of the tets T against the source positions V; when it does not end,
/// every vertex moves to its source position (a valid source is clear everywhere). Moves P;
/// returns the moves, ascending ids. `fell_back`: whether every vertex went to its source.
[[nodiscard]] std::vector<format::VertexMove> repair_placement(const TetIndices& T, const angles::Topology& topology,
                                                              const Positions& V, Positions& P, bool* fell_back = nullptr);

/// Apply the moves of chunk pmov to decoded positions. @throw dihedra::FormatError "WHAT: ..."
/// when a move names a vertex outside P.
void apply_moves(const std::vector<format::VertexMove>& moves, Positions& P, const std::string& what);

/// The positions that a placement group decodes to (vertices in no tet stay at the origin); for
/// coding 3 after the moves its stream ends with (coding 2's moves are chunk pmov: apply_moves).
/// @throw dihedra::FormatError "WHAT: ..." on a damaged stream
[[nodiscard]] Positions decode_placement(const format::QuantizedAngles& group, const TetIndices& T,
                                         const angles::Topology& topology, const std::string& what);

} // namespace dihedra::apps::detail
