// SPDX-License-Identifier: GPL-3.0-or-later
// The adaptive binary range coder of the .dafq streams (formats/DAFQ.md section "Range coder"):
// LZMA's coder (11-bit probabilities, adaptation shift 5, carry through a cached byte), with
// bit trees for symbols of a few bits and an Elias-gamma style code for unbounded integers.
// Every operation is integer arithmetic, so encoder and decoder agree on every platform.
#pragma once
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace dihedra::apps::detail {

/// Probability (of a 0 bit) in units of 2^-11, adapted after every coded bit.
using BitModel = std::uint16_t;
inline constexpr int kProbabilityBits = 11;
inline constexpr BitModel kHalf = 1u << (kProbabilityBits - 1);
inline constexpr int kAdaptShift = 5;

class RangeEncoder {
public:
  void bit(BitModel& p, int bit);
  /// `n` equiprobable bits of `value`, most significant first (no model).
  void direct_bits(std::uint32_t value, int n);
  /// The coded bytes; call once, after the last symbol.
  std::vector<std::uint8_t> finish();

private:
  void shift_low();
  std::uint64_t low_ = 0;
  std::uint32_t range_ = 0xFFFFFFFFu;
  std::uint8_t cache_ = 0;
  std::uint64_t cache_size_ = 1;
  std::vector<std::uint8_t> out_;
};

class RangeDecoder {
public:
  /// `what` names the stream in error messages ("<file>: chunk QANG group 0").
  RangeDecoder(const std::uint8_t* data, std::size_t size, std::string what);
  int bit(BitModel& p);
  std::uint32_t direct_bits(int n);
  /// Throws FormatError unless the stream was consumed exactly (every byte, no more): a stream
  /// that decodes to the expected count but has bytes left, or needed bytes past its end, is damaged.
  void finish() const;

private:
  std::uint8_t next_byte();
  const std::uint8_t* data_;
  std::size_t size_, pos_ = 0;
  std::uint32_t range_ = 0xFFFFFFFFu, code_ = 0;
  bool overrun_ = false;
  std::string what_;
};

/// A symbol of `bits` bits coded as a path down a binary tree of adaptive models
/// (node 1 is the root; node m has children 2m and 2m + 1), most significant bit first.
class BitTree {
public:
  explicit BitTree(int bits) : bits_(bits), models_(std::size_t{1} << bits, kHalf) {}
  void encode(RangeEncoder& e, std::uint32_t symbol);
  std::uint32_t decode(RangeDecoder& d);
  /// The model of node m (for cost estimates).
  BitModel model(std::uint32_t m) const { return models_[m]; }
private:
  int bits_;
  std::vector<BitModel> models_;
};

/// Unsigned integers of any size up to 2^32 - 1: the bit length n = bit_width(v) (0..32) with a
/// bit tree, then the n - 1 bits below the leading one, the first two adaptive, the rest direct.
class IntegerModel {
public:
  IntegerModel() : length_(6), low_bits_(4 * 33, kHalf) {}
  void encode(RangeEncoder& e, std::uint32_t value);
  std::uint32_t decode(RangeDecoder& d);
private:
  BitTree length_;
  std::vector<BitModel> low_bits_;
};

/// Zigzag map of a signed difference to an unsigned code (0, -1, 1, -2, ... -> 0, 1, 2, 3, ...).
inline std::uint32_t zigzag(std::int64_t v) {
  return static_cast<std::uint32_t>(v >= 0 ? 2 * v : -2 * v - 1);
}
inline std::int64_t unzigzag(std::uint32_t u) {
  return (u & 1u) ? -static_cast<std::int64_t>(u >> 1) - 1 : static_cast<std::int64_t>(u >> 1);
}

} // namespace dihedra::apps::detail
