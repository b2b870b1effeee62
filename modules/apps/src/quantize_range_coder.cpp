// SPDX-License-Identifier: GPL-3.0-or-later
// LZMA's binary range coder (formats/DAFQ.md "Range coder"), with its bit-tree and integer codes.
#include "quantize_range_coder.hpp"

#include <dihedra/core/errors.hpp>

#include <bit>

#include <fmt/format.h>

namespace dihedra::apps::detail {

namespace {
constexpr std::uint32_t kTop = 1u << 24;  // renormalize when the range drops below 2^24
}

// ---- encoder --------------------------------------------------------------------------------

void RangeEncoder::bit(BitModel& p, int bit) {
  const std::uint32_t bound = (range_ >> kProbabilityBits) * p;
  if (bit == 0) {
    range_ = bound;
    p = static_cast<BitModel>(p + (((1u << kProbabilityBits) - p) >> kAdaptShift));
  } else {
    low_ += bound;
    range_ -= bound;
    p = static_cast<BitModel>(p - (p >> kAdaptShift));
  }
  while (range_ < kTop) {
    range_ <<= 8;
    shift_low();
  }
}

void RangeEncoder::direct_bits(std::uint32_t value, int n) {
  for (int i = n - 1; i >= 0; --i) {
    range_ >>= 1;
    if ((value >> i) & 1u) low_ += range_;
    while (range_ < kTop) {
      range_ <<= 8;
      shift_low();
    }
  }
}

/// Emit the top byte of `low`, holding back 0xFF bytes until a carry is settled.
void RangeEncoder::shift_low() {
  if (static_cast<std::uint32_t>(low_) < 0xFF000000u || (low_ >> 32) != 0) {
    const auto carry = static_cast<std::uint8_t>(low_ >> 32);
    std::uint8_t byte = cache_;
    do {
      out_.push_back(static_cast<std::uint8_t>(byte + carry));
      byte = 0xFF;
    } while (--cache_size_ != 0);
    cache_ = static_cast<std::uint8_t>(low_ >> 24);
  }
  ++cache_size_;
  low_ = (low_ & 0x00FFFFFFu) << 8;
}

std::vector<std::uint8_t> RangeEncoder::finish() {
  for (int i = 0; i < 5; ++i) shift_low();
  return std::move(out_);
}

// ---- decoder --------------------------------------------------------------------------------

RangeDecoder::RangeDecoder(const std::uint8_t* data, std::size_t size, std::string what)
    : data_(data), size_(size), what_(std::move(what)) {
  // The encoder's first byte is always 0 (the initial cache); the next four fill `code`.
  if (size_ < 5) throw FormatError(fmt::format("{}: range-coded stream of {} bytes is shorter than the 5-byte minimum", what_, size_));
  if (next_byte() != 0) throw FormatError(fmt::format("{}: range-coded stream does not start with a 0 byte", what_));
  for (int i = 0; i < 4; ++i) code_ = (code_ << 8) | next_byte();
}

std::uint8_t RangeDecoder::next_byte() {
  if (pos_ < size_) return data_[pos_++];
  overrun_ = true;  // reported by finish(); decoding goes on with zeros so it never crashes
  return 0;
}

int RangeDecoder::bit(BitModel& p) {
  const std::uint32_t bound = (range_ >> kProbabilityBits) * p;
  int bit;
  if (code_ < bound) {
    range_ = bound;
    p = static_cast<BitModel>(p + (((1u << kProbabilityBits) - p) >> kAdaptShift));
    bit = 0;
  } else {
    code_ -= bound;
    range_ -= bound;
    p = static_cast<BitModel>(p - (p >> kAdaptShift));
    bit = 1;
  }
  while (range_ < kTop) {
    range_ <<= 8;
    code_ = (code_ << 8) | next_byte();
  }
  return bit;
}

std::uint32_t RangeDecoder::direct_bits(int n) {
  std::uint32_t value = 0;
  for (int i = 0; i < n; ++i) {
    range_ >>= 1;
    const std::uint32_t b = code_ >= range_ ? 1u : 0u;
    if (b) code_ -= range_;
    value = (value << 1) | b;
    while (range_ < kTop) {
      range_ <<= 8;
      code_ = (code_ << 8) | next_byte();
    }
  }
  return value;
}

void RangeDecoder::finish() const {
  if (overrun_) throw FormatError(fmt::format("{}: range-coded stream ends before its last symbol (damaged)", what_));
  if (pos_ != size_)
    throw FormatError(fmt::format("{}: range-coded stream has {} bytes after its last symbol (damaged)", what_, size_ - pos_));
}

// ---- symbols --------------------------------------------------------------------------------

void BitTree::encode(RangeEncoder& e, std::uint32_t symbol) {
  std::uint32_t m = 1;
  for (int i = bits_ - 1; i >= 0; --i) {
    const int b = static_cast<int>((symbol >> i) & 1u);
    e.bit(models_[m], b);
    m = (m << 1) | static_cast<std::uint32_t>(b);
  }
}

std::uint32_t BitTree::decode(RangeDecoder& d) {
  std::uint32_t m = 1;
  for (int i = 0; i < bits_; ++i) m = (m << 1) | static_cast<std::uint32_t>(d.bit(models_[m]));
  return m - (1u << bits_);
}

void IntegerModel::encode(RangeEncoder& e, std::uint32_t value) {
  const int n = std::bit_width(value);  // 0 for value 0
  length_.encode(e, static_cast<std::uint32_t>(n));
  if (n <= 1) return;
  // The two bits after the leading one, adaptive (a tree of 3 models per length); the rest direct.
  const int adaptive = n - 1 < 2 ? n - 1 : 2;
  std::uint32_t m = 1;
  for (int k = 0; k < adaptive; ++k) {
    const int b = static_cast<int>((value >> (n - 2 - k)) & 1u);
    e.bit(low_bits_[4 * static_cast<std::size_t>(n) + m], b);
    m = (m << 1) | static_cast<std::uint32_t>(b);
  }
  const int rest = n - 1 - adaptive;
  if (rest > 0) e.direct_bits(value & ((1u << rest) - 1u), rest);
}

std::uint32_t IntegerModel::decode(RangeDecoder& d) {
  const int n = static_cast<int>(length_.decode(d));
  if (n == 0) return 0;
  if (n > 32) return 0xFFFFFFFFu;  // not produced by the encoder; the caller's range check rejects it
  std::uint32_t value = 1;
  const int adaptive = n - 1 < 2 ? n - 1 : 2;
  std::uint32_t m = 1;
  for (int k = 0; k < adaptive; ++k) {
    const int b = d.bit(low_bits_[4 * static_cast<std::size_t>(n) + m]);
    m = (m << 1) | static_cast<std::uint32_t>(b);
    value = (value << 1) | static_cast<std::uint32_t>(b);
  }
  const int rest = n - 1 - adaptive;
  if (rest > 0) value = (value << rest) | d.direct_bits(rest);
  return value;
}

} // namespace dihedra::apps::detail
