// SPDX-License-Identifier: GPL-3.0-or-later
// The coded streams of a .dafq field (formats/DAFQ.md sections 7 and 8): the connectivity
// (tets, lossless) and the quantization indices of a group of angles.
#pragma once
#include <dihedra/angles/topology.hpp>
#include <dihedra/core/tet_mesh.hpp>
#include <dihedra/format/compressed_field.hpp>

#include <array>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace dihedra::apps::detail {

/// Connectivity coding 1 (DAFQ.md 8): every tet id in file order against a move-to-front cache
/// of recent vertices, range coded. Lossless for any tet list (order and local numbering kept).
[[nodiscard]] std::vector<std::uint8_t> encode_tets(const TetIndices& T);
/// @throw dihedra::FormatError "WHAT: ..." when the stream is damaged (an id out of range, a
///        vertex repeated in a tet, a "new" vertex seen before, bytes missing or left over)
[[nodiscard]] TetIndices decode_tets(const std::vector<std::uint8_t>& stream, std::uint64_t n_tets,
                                     std::uint64_t n_vertices, const std::string& what);

/// A tet order and local numbering that the tet coder codes cheaply (the writer's freedom of
/// DAFQ.md 8): depth first over face adjacency from tet 0 (each further component from its
/// first tet), every tet but a component's first renumbered by an even permutation (so its
/// orientation is kept) that puts the vertex it adds to its parent's face last and the face
/// vertex most recently used first. New tet i is old tet source[i]; its local vertex k is old
/// local vertex local[i][k].
struct TetOrder {
  TetIndices tets;
  std::vector<int> source;
  std::vector<std::array<int, 4>> local;
};
[[nodiscard]] TetOrder coding_order(const TetIndices& T, const angles::Topology& topology);

/// Per angle slot s = 6 t + c of a mesh: its edge, whether the edge is on the boundary, and
/// whether s is the closing slot of an interior edge (the largest slot of the edge's wheel);
/// per edge, the slots of its wheel in ascending order (DAFQ.md 7.1).
struct Slots {
  std::vector<int> edge;
  std::vector<char> boundary;
  std::vector<char> closing;
  std::vector<std::int64_t> wheel_offsets;  ///< #E + 1
  std::vector<std::int64_t> wheel_slots;    ///< ascending within each edge
  std::int64_t size() const { return static_cast<std::int64_t>(edge.size()); }
};
[[nodiscard]] Slots slots_of(const angles::Topology& topology);

/// 2 pi minus the values of the other angles of slot s's (interior) edge, summed in ascending
/// slot order (a fixed order, so that encoder and decoder round alike).
[[nodiscard]] double closing_prediction(const Slots& slots, std::int64_t s, const std::vector<double>& values);

/// Chooses the index of the i-th coded slot (slot s) while the range coder codes, given the
/// cost in bits of any index under the coder's current models (rate-distortion optimized
/// quantization).
using IndexChooser = std::function<std::uint32_t(std::size_t i, std::int64_t s, const std::function<double(std::uint32_t)>& bits)>;

/// Index stream of one group (DAFQ.md 7): `indices[i]` is the index of slot `coded[i]`.
/// `values[s]` must hold the decoded value of every coded slot (the closing context reads them).
/// With a `chooser` (range coding only), the indices are chosen while coding instead: it
/// writes them into `indices` and their samples into `values`.
[[nodiscard]] std::vector<std::uint8_t> encode_indices(const format::QuantizedAngles& group,
                                                       const std::vector<std::int64_t>& coded,
                                                       std::vector<std::uint32_t>& indices, const Slots& slots,
                                                       std::vector<double>& values, const IndexChooser& chooser = {});
/// Decode the indices of `group` for the slots `coded` (in this order), writing the decoded
/// value of each into `values[slot]` as it goes.
/// @throw dihedra::FormatError "WHAT: ..." on a damaged stream
[[nodiscard]] std::vector<std::uint32_t> decode_indices(const format::QuantizedAngles& group,
                                                        const std::vector<std::int64_t>& coded, const Slots& slots,
                                                        std::vector<double>& values, const std::string& what);

} // namespace dihedra::apps::detail
