// SPDX-License-Identifier: GPL-3.0-or-later
// The compressed angle field (.dafq), normative spec in formats/DAFQ.md. This header and
// src/compressed_field.cpp are the only code that knows its container bytes; the coded streams
// inside (connectivity, quantization indices) are produced and read by dihedra::apps (quantize).
#pragma once
#include <dihedra/format/angle_field.hpp>  // RawChunk

#include <array>
#include <cstdint>
#include <iosfwd>
#include <optional>
#include <string>
#include <vector>

namespace dihedra::format {

/// The newest version this code reads and writes. A field written with 1.0 features only
/// (codings 0 and 1) is written as 1.x, so that 1.x readers still read it (DAFQ.md 11); minor 1
/// adds the ancillary chunk bnds, minor 2 (placement only) the ancillary chunk pmov. Major 3 adds
/// coding 3 (placement with compact coordinates), major 4 coding 4 (compact seeds too); a field
/// is written with the oldest major its codings need.
inline constexpr std::uint16_t kCompressedFieldMajor = 4;
inline constexpr std::uint16_t kCompressedFieldMinor = 0;

/// Which angles a quantized group codes (field `selection` of chunk QANG).
enum class AngleSelection : std::uint8_t {
  all = 0,             ///< every angle
  interior_edges = 1,  ///< the angles on interior edges
  boundary_edges = 2,  ///< the angles on boundary edges
};

/// How a group's indices are stored (field `coding` of chunk QANG).
enum class IndexCoding : std::uint8_t {
  packed = 0,  ///< `bits` bits per index, LSB first (the paper's fixed-rate code)
  range = 1,   ///< adaptive binary range coding with the context model `context`
  placement = 2,  ///< (2.0) three angles per added vertex, the others from the constraints (DAFQ.md 7.5)
  /// (3.0) placement whose escaped vertices and repair moves are coded as quantized offsets from
  /// positions the decoder predicts, the moves at the end of the stream (DAFQ.md 7.5, 7.6)
  placement_compact = 3,
  /// (4.0) coding 3 whose seed vertices (the first tet of each component) after the first are
  /// compact coordinates around it too, instead of 192 raw bits each (DAFQ.md 7.5.2)
  placement_compact_seeds = 4,
};

/// Whether `coding` is one of the placement codings (2, 3 or 4): the same traversal and angles.
inline bool is_placement(IndexCoding coding) {
  return coding == IndexCoding::placement || coding == IndexCoding::placement_compact ||
         coding == IndexCoding::placement_compact_seeds;
}

/// Whether a placement `coding` codes escapes and moves as compact coordinates (3 and 4).
inline bool has_compact_coordinates(IndexCoding coding) {
  return coding == IndexCoding::placement_compact || coding == IndexCoding::placement_compact_seeds;
}

/// One QANG chunk: a codebook and the indices of the angles it codes.
struct QuantizedAngles {
  AngleSelection selection = AngleSelection::all;
  std::uint8_t bits = 0;        ///< 0..16 bits per index (placement: 1..16); the codebook has 2^bits samples
  IndexCoding coding = IndexCoding::packed;
  std::uint8_t context = 0;     ///< range coding: context model 0..kMaxContextModel; packed: 0
  bool omit_closing = false;    ///< the last angle of each interior edge is not coded (2 pi rule)
  std::uint64_t n_indices = 0;  ///< coded indices, at most 6 n_tets (placement: at most 3 n_tets)
  std::vector<double> codebook; ///< 2^bits samples, nondecreasing, finite, in [0, pi] (placement:
                                ///< placement_codebook(bits), implied, not stored)
  std::vector<std::uint8_t> stream;  ///< the coded indices
};

/// The codebook of placement coding at `bits` (not stored in the file, DAFQ.md 6.2): 2^bits
/// samples spread evenly over (0, pi), sample i = (i + 1/2) pi / 2^bits, so that residuals
/// against a prediction are differences of indices.
[[nodiscard]] std::vector<double> placement_codebook(int bits);

/// Largest context model number of range coding (DAFQ.md section "Index streams").
inline constexpr std::uint8_t kMaxContextModel = 4;
/// Largest bits per index.
inline constexpr std::uint8_t kMaxIndexBits = 16;
/// Connectivity coding 1: the tet coder of DAFQ.md section "Connectivity stream".
inline constexpr std::uint32_t kConnectivityTetCoder1 = 1;

/// (2.2) A vertex that the decoder moves once placement decoding is done (chunk pmov, DAFQ.md
/// 6.4): the encoder's repair of the tets that placement left inverted.
struct VertexMove {
  std::uint64_t vertex = 0;
  std::array<double, 3> position{};
  bool operator==(const VertexMove&) const = default;
};

/// Everything one .dafq field holds.
struct CompressedField {
  std::uint64_t n_vertices = 0;
  std::uint64_t n_tets = 0;
  std::uint32_t connectivity_coding = kConnectivityTetCoder1;  ///< chunk CONN
  std::vector<std::uint8_t> connectivity;                      ///< the coded tets (chunk CONN)
  std::vector<QuantizedAngles> groups;  ///< chunk QANG, once per group: {all} or {interior, boundary}
  /// Chunk bnds (1.1, 2.1): the bound theta_b for flattening the decoded field, set by the
  /// encoder below the default 0.1 rad when the source has sharper angles (DAFQ.md 6.3).
  std::optional<double> theta_bound;
  /// Chunk pmov (2.2, with a placement group only): vertices moved after placement decoding,
  /// ascending ids.
  std::vector<VertexMove> vertex_moves;
  std::vector<std::string> provenance;  ///< chunk hist, as in .daf
  std::vector<RawChunk> unknown_chunks; ///< ancillary chunks of later minor versions
};

/// Read one field (up to and including its END chunk; never seeks, never reads past END).
/// Checks what DAFQ.md "Invariants" says readers MUST: magic, version, flags, CRCs, pads, sizes
/// against counts before allocating, required/duplicate/unknown critical chunks, QANG fields.
/// @throw dihedra::FormatError "NAME: byte OFFSET: problem".
[[nodiscard]] CompressedField read_compressed_field(std::istream& in, const std::string& name);
/// Read the first field of a path ("-" = stdin). @throw dihedra::IoError if it cannot be opened.
[[nodiscard]] CompressedField read_compressed_field(const std::string& path);

/// The major version `field` needs: 3 when a group uses coding 3, 2 when one uses coding 2, else 1.
[[nodiscard]] std::uint16_t required_major(const CompressedField& field);

/// The minor version `field` needs: 0 for major 3; else 2 when it carries vertex moves (chunk
/// pmov), 1 when it carries theta_bound (chunk bnds), else 0.
[[nodiscard]] std::uint16_t required_minor(const CompressedField& field);

/// Write `field` as version required_major(field).required_minor(field); deterministic.
/// @throw dihedra::InvalidInput when it breaks an invariant, dihedra::IoError when a write fails.
void write_compressed_field(std::ostream& out, const CompressedField& field, const std::string& name);
/// Write to a path ("-" = stdout) through a temporary file renamed when complete.
void write_compressed_field(const std::string& path, const CompressedField& field);

/// The invariants of the reader, applied to memory. @throw dihedra::InvalidInput "NAME: problem".
void validate(const CompressedField& field, const std::string& name);

/// Bytes of the chunk payloads, for rate accounting: connectivity (CONN), geometry (every QANG:
/// codebooks, indices and their 24-byte group headers; the 8 bytes of bnds; pmov), and everything else
/// (file header, chunk headers, pads, hist, END).
struct CompressedSize {
  std::uint64_t connectivity = 0, geometry = 0, codebooks = 0, container = 0, total = 0;
};
[[nodiscard]] CompressedSize compressed_size(const CompressedField& field);

} // namespace dihedra::format
