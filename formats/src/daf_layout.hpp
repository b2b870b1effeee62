// SPDX-License-Identifier: GPL-3.0-or-later
// The byte layout of a .daf field (formats/ANGLEFIELD.md): magic, header, chunk framing,
// record sizes and limits. Every number of the spec's tables lives here once.
#pragma once
#include "le_bytes.hpp"

#include <array>
#include <climits>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include <fmt/format.h>

namespace dihedra::format::detail {

// --- Header (spec section "Header") ---
inline constexpr std::array<std::uint8_t, 8> kMagic{0x89, 'D', 'A', 'F', 0x0D, 0x0A, 0x1A, 0x0A};
inline constexpr std::size_t kHeaderSize = 32;
inline constexpr std::size_t kOffMajor = 8, kOffMinor = 10, kOffFlags = 12, kOffVertices = 16, kOffTets = 24;

// --- Chunk framing (spec section "Chunk framing") ---
inline constexpr std::size_t kChunkHeaderSize = 16;  // tag char[4] | crc32 u32 | payload_size u64
inline constexpr std::size_t kOffCrc = 4, kOffPayloadSize = 8;
inline constexpr std::uint64_t kAlign = 8;
inline constexpr std::uint64_t pad_of(std::uint64_t payload_size) { return (kAlign - payload_size % kAlign) % kAlign; }

// --- Limits (spec section "Limits") ---
/// Format limit of n_vertices and n_tets: ids are u32.
inline constexpr std::uint64_t kFormatMaxCount = 0xFFFFFFFFu;
/// This implementation stores ids and tet indices as int32 (TetIndices), so it stops lower.
inline constexpr std::uint64_t kImplMaxCount = INT_MAX;
inline constexpr std::uint64_t kMaxHistBytes = std::uint64_t{1} << 24;      // 16 MiB of provenance
inline constexpr std::uint64_t kMaxAncillaryBytes = std::uint64_t{1} << 40; // any unknown chunk

// --- Chunk catalogue (spec section "Chunk catalogue"), in the order our writer emits ---
enum class Kind { TETS, ANGL, vpos, ESUM, CANG, BNDS, FIXV, PLAB, hist, simt, amax, END, unknown };

/// Record sizes in bytes (0 = free-form payload).
inline constexpr std::uint64_t kTetRecord = 16, kAngleRecord = 48, kPositionRecord = 24,
                               kEdgeSumRecord = 16, kCornerAngleRecord = 24, kBoundRecord = 8, kMaxAngleRecord = 8,
                               kFixedVertexRecord = 32, kFaceLabelRecord = 16, kEndRecord = 8;

/// simt (version 1.1): a fixed part (n_weights u32, flags u32, centroid 3 f64, volume f64),
/// then n_weights f64, then #V x 3 f64 reference positions when flag bit 0 is set.
inline constexpr std::uint64_t kSimilarityFixed = 40, kOffSimilarityFlags = 4, kOffSimilarityCentroid = 8,
                               kOffSimilarityVolume = 32;
inline constexpr std::uint32_t kMaxSimilarityWeights = 65535;
inline constexpr std::uint32_t kSimilarityHasReference = 1;  ///< flag bit 0; the other bits are reserved
/// Minor version that introduced simt (the writer writes 1.0 when a field has none).
inline constexpr std::uint16_t kSimilarityMinor = 1;
/// Minor version that introduced amax, the upper angle bound beside BNDS.
inline constexpr std::uint16_t kMaxAngleMinor = 2;
/// Tolerance of the weights' sum (they sum to 1).
inline constexpr double kWeightSumTolerance = 1e-9;

struct KnownChunk {
  Kind kind;
  std::string_view tag;
  bool required;
};
inline constexpr std::array<KnownChunk, 12> kKnownChunks{{
    {Kind::TETS, "TETS", true}, {Kind::ANGL, "ANGL", true}, {Kind::vpos, "vpos", false},
    {Kind::ESUM, "ESUM", false}, {Kind::CANG, "CANG", false}, {Kind::BNDS, "BNDS", false},
    {Kind::FIXV, "FIXV", false}, {Kind::PLAB, "PLAB", false}, {Kind::hist, "hist", false},
    {Kind::simt, "simt", false}, {Kind::amax, "amax", false}, {Kind::END, "END ", true}}};

inline Kind kind_of(std::string_view tag) {
  for (const auto& k : kKnownChunks)
    if (k.tag == tag) return k.kind;
  return Kind::unknown;
}
inline std::string_view tag_of(Kind kind) { return kKnownChunks[static_cast<std::size_t>(kind)].tag; }

/// Tag rule: a letter, then three printable ASCII bytes (space allowed, as in "END ").
inline bool valid_tag(std::string_view tag) {
  if (tag.size() != 4) return false;
  const auto c0 = static_cast<unsigned char>(tag[0]);
  if (!((c0 >= 'A' && c0 <= 'Z') || (c0 >= 'a' && c0 <= 'z'))) return false;
  for (std::size_t i = 1; i < 4; ++i) {
    const auto c = static_cast<unsigned char>(tag[i]);
    if (c < 0x20 || c > 0x7E) return false;
  }
  return true;
}
/// An upper-case first letter marks a critical chunk (PNG's rule).
inline bool is_critical(std::string_view tag) { return tag[0] >= 'A' && tag[0] <= 'Z'; }

/// Largest record count of a list chunk given the counts: the number of such objects a
/// mesh of n_tets tets can have (edges <= 6 #T, triangle corners <= 12 #T, faces <= 4 #T).
inline std::uint64_t max_records(Kind kind, std::uint64_t n_vertices, std::uint64_t n_tets) {
  switch (kind) {
    case Kind::ESUM: return 6 * n_tets;
    case Kind::CANG: return 12 * n_tets;
    case Kind::FIXV: return n_vertices;
    case Kind::PLAB: return 4 * n_tets;
    default: return 0;
  }
}
inline const char* max_records_rule(Kind kind) {
  switch (kind) {
    case Kind::ESUM: return "6 x n_tets";
    case Kind::CANG: return "12 x n_tets";
    case Kind::FIXV: return "n_vertices";
    case Kind::PLAB: return "4 x n_tets";
    default: return "";
  }
}
inline std::uint64_t record_size(Kind kind) {
  switch (kind) {
    case Kind::TETS: return kTetRecord;
    case Kind::ANGL: return kAngleRecord;
    case Kind::vpos: return kPositionRecord;
    case Kind::ESUM: return kEdgeSumRecord;
    case Kind::CANG: return kCornerAngleRecord;
    case Kind::BNDS: return kBoundRecord;
    case Kind::amax: return kMaxAngleRecord;
    case Kind::FIXV: return kFixedVertexRecord;
    case Kind::PLAB: return kFaceLabelRecord;
    case Kind::END: return kEndRecord;
    default: return 0;
  }
}

/// The payload_size rule of each chunk, checked before a byte of the payload is read (so a
/// corrupt size never triggers a huge allocation). Returns the problem, or nullopt.
inline std::optional<std::string> size_problem(Kind kind, std::uint64_t size, std::uint64_t n_vertices,
                                               std::uint64_t n_tets) {
  const std::uint64_t rec = record_size(kind);
  switch (kind) {
    case Kind::TETS:
    case Kind::ANGL:
    case Kind::vpos: {
      const bool per_vertex = kind == Kind::vpos;
      const std::uint64_t want = rec * (per_vertex ? n_vertices : n_tets);
      if (size == want) return std::nullopt;
      return fmt::format("payload_size {} is not {} x {} = {}", size, rec, per_vertex ? "n_vertices" : "n_tets", want);
    }
    case Kind::BNDS:
    case Kind::amax:
    case Kind::END:
      if (size == rec) return std::nullopt;
      return fmt::format("payload_size {} is not {}", size, rec);
    case Kind::ESUM:
    case Kind::CANG:
    case Kind::FIXV:
    case Kind::PLAB: {
      if (size % rec != 0) return fmt::format("payload_size {} is not a whole number of {}-byte records", size, rec);
      const std::uint64_t limit = max_records(kind, n_vertices, n_tets);
      if (size / rec > limit)
        return fmt::format("{} records exceed the limit {} ({})", size / rec, limit, max_records_rule(kind));
      return std::nullopt;
    }
    case Kind::hist:
      if (size <= kMaxHistBytes) return std::nullopt;
      return fmt::format("payload_size {} exceeds the limit {} bytes", size, kMaxHistBytes);
    case Kind::simt: {
      // The exact size depends on n_weights and the flags inside the payload (checked once
      // read); here only the bounds, so a corrupt size never allocates much.
      const std::uint64_t max = kSimilarityFixed + 8 * std::uint64_t{kMaxSimilarityWeights} + kPositionRecord * n_vertices;
      if (size < kSimilarityFixed + 8) return fmt::format("payload_size {} is below {} (one weight)", size, kSimilarityFixed + 8);
      if (size % 8 != 0) return fmt::format("payload_size {} is not a multiple of 8", size);
      if (size > max) return fmt::format("payload_size {} exceeds the limit {} (65535 weights and n_vertices positions)", size, max);
      return std::nullopt;
    }
    case Kind::unknown:
      if (size <= kMaxAncillaryBytes) return std::nullopt;
      return fmt::format("payload_size {} exceeds the limit {} bytes", size, kMaxAncillaryBytes);
  }
  return std::nullopt;
}

/// crc32 of a chunk: tag, payload_size (u64 LE) and payload, i.e. every byte of the chunk but
/// the crc field and the pad (as PNG covers the chunk type: a flipped tag or size is caught).
inline std::uint32_t chunk_crc(std::string_view tag, std::uint64_t size, const std::uint8_t* payload) {
  Bytes frame(tag.begin(), tag.end());
  put_u64(frame, size);
  return crc32_update(crc32_of(frame.data(), frame.size()), payload, size);
}

} // namespace dihedra::format::detail
