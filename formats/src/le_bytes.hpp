// SPDX-License-Identifier: GPL-3.0-or-later
// Explicit little-endian encoding of the .daf field types (u16/u32/u64/f64) and the zlib
// crc32 of the chunk framing. Shifts define the byte order on any host; bulk f64 arrays are
// copied in one call only where the host order already is the file order.
#pragma once
#include <bit>
#include <cstdint>
#include <cstring>
#include <vector>
#include <zlib.h>

namespace dihedra::format::detail {

using Bytes = std::vector<std::uint8_t>;

inline constexpr bool kHostIsLittleEndian = std::endian::native == std::endian::little;

inline void put_uint(Bytes& out, std::uint64_t value, int n_bytes) {
  for (int i = 0; i < n_bytes; ++i) out.push_back(static_cast<std::uint8_t>(value >> (8 * i)));
}
inline void put_u16(Bytes& out, std::uint16_t v) { put_uint(out, v, 2); }
inline void put_u32(Bytes& out, std::uint32_t v) { put_uint(out, v, 4); }
inline void put_u64(Bytes& out, std::uint64_t v) { put_uint(out, v, 8); }
inline void put_f64(Bytes& out, double v) { put_u64(out, std::bit_cast<std::uint64_t>(v)); }

inline std::uint64_t get_uint(const std::uint8_t* p, int n_bytes) {
  std::uint64_t value = 0;
  for (int i = 0; i < n_bytes; ++i) value |= std::uint64_t{p[i]} << (8 * i);
  return value;
}
inline std::uint16_t get_u16(const std::uint8_t* p) { return static_cast<std::uint16_t>(get_uint(p, 2)); }
inline std::uint32_t get_u32(const std::uint8_t* p) { return static_cast<std::uint32_t>(get_uint(p, 4)); }
inline std::uint64_t get_u64(const std::uint8_t* p) { return get_uint(p, 8); }
inline double get_f64(const std::uint8_t* p) { return std::bit_cast<double>(get_u64(p)); }

/// Append n doubles as f64 LE (one memcpy on little-endian hosts: 1M tets stay fast).
inline void put_f64_array(Bytes& out, const double* values, std::size_t n) {
  if constexpr (kHostIsLittleEndian) {
    const std::size_t start = out.size();
    out.resize(start + 8 * n);
    if (n) std::memcpy(out.data() + start, values, 8 * n);
  } else {
    for (std::size_t i = 0; i < n; ++i) put_f64(out, values[i]);
  }
}

/// Decode n f64 LE values starting at p.
inline void get_f64_array(const std::uint8_t* p, std::size_t n, double* values) {
  if constexpr (kHostIsLittleEndian) {
    if (n) std::memcpy(values, p, 8 * n);
  } else {
    for (std::size_t i = 0; i < n; ++i) values[i] = get_f64(p + 8 * i);
  }
}

/// zlib crc32 continued over n bytes (zlib takes 32-bit lengths, so feed 1 GiB pieces).
inline std::uint32_t crc32_update(std::uint32_t crc, const std::uint8_t* p, std::uint64_t n) {
  constexpr std::uint64_t kPiece = std::uint64_t{1} << 30;
  uLong c = crc;
  while (n > 0) {
    const std::uint64_t piece = n < kPiece ? n : kPiece;
    c = ::crc32(c, p, static_cast<uInt>(piece));
    p += piece;
    n -= piece;
  }
  return static_cast<std::uint32_t>(c);
}
inline std::uint32_t crc32_of(const std::uint8_t* p, std::uint64_t n) { return crc32_update(0, p, n); }

} // namespace dihedra::format::detail
