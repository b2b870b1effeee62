// SPDX-License-Identifier: GPL-3.0-or-later
// Helpers of the .daf tests: sample fields, byte-level encoding written from the spec
// (independent of src/angle_field.cpp), equality bit for bit, error capture.
#pragma once
#include "test_support.hpp"

#include <dihedra/format/angle_field.hpp>

#include <cstdint>
#include <string>
#include <vector>

namespace dihedra::test::daf {

using format::AngleField;
using Bytes = std::vector<std::uint8_t>;

/// The field of formats/examples/one_tet.daf: one regular tet, vpos and one hist line.
AngleField one_tet_field();
/// A small field with every chunk of version 1.0 filled, and two unknown ancillary chunks.
AngleField full_field();

/// write_angle_field into memory / read_angle_field from memory.
Bytes to_bytes(const AngleField& field);
AngleField from_bytes(const Bytes& bytes, const std::string& name = "mem.daf");

/// Require a and b equal bit for bit (doubles compared as bytes), chunk by chunk.
void require_identical(const AngleField& a, const AngleField& b);

// --- Independent encoder, from ANGLEFIELD.md only ---
void put_u16(Bytes& b, std::uint16_t v);
void put_u32(Bytes& b, std::uint32_t v);
void put_u64(Bytes& b, std::uint64_t v);
void put_f64(Bytes& b, double v);
std::uint32_t get_u32(const Bytes& b, std::size_t at);
void set_u16(Bytes& b, std::size_t at, std::uint16_t v);
void set_u32(Bytes& b, std::size_t at, std::uint32_t v);
void set_u64(Bytes& b, std::size_t at, std::uint64_t v);

struct Chunk {
  std::string tag;
  Bytes payload;
};
/// Header fields and chunk list of a hand-built stream; `end` appends a correct END chunk.
struct Stream {
  std::uint16_t major = 1, minor = 0;
  std::uint32_t flags = 0;
  std::uint64_t n_vertices = 0, n_tets = 0;
  std::vector<Chunk> chunks;
  bool end = true;
};
Bytes encode(const Stream& s);
/// The chunks of `field` as the spec lays them out (for building variants of it).
Stream stream_of(const AngleField& field);

/// Where a chunk sits in a stream: offset of its tag, of its payload, payload size.
struct Located {
  std::size_t start = 0, payload = 0, size = 0;
};
/// Chunks of the first field of `bytes`, in file order (END included).
std::vector<std::pair<std::string, Located>> chunk_map(const Bytes& bytes);

/// Recompute the crc32 of the chunk whose tag starts at `chunk_start` (after a deliberate edit).
void fix_chunk_crc(Bytes& bytes, std::size_t chunk_start);

/// The FormatError message of reading `bytes`; FAILs the test if it reads or throws another type.
std::string format_error_of(const Bytes& bytes, const std::string& name = "mem.daf");

/// File contents, for the goldens and the spec.
std::string read_text(const std::string& path);
Bytes read_binary(const std::string& path);
/// $DIHEDRA_SOURCE (set by dihedra_add_test), else the source folder of this file's repo.
std::string source_dir();

} // namespace dihedra::test::daf
