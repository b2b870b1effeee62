// SPDX-License-Identifier: GPL-3.0-or-later
// Damaged streams behind valid CRCs: each byte of one coded stream flipped in turn.
#pragma once
#include <dihedra/apps/quantize.hpp>
#include <dihedra/core/errors.hpp>

#include <cstdint>
#include <initializer_list>
#include <utility>
#include <vector>

namespace dihedra::test {

/// Flips each mask into each byte of the stream that `stream_of` picks from a copy of `good`,
/// decodes, and counts {FormatError, trials}. Any other exception escapes (and fails the test):
/// the decoder must reject or decode, never crash or throw another type.
template <class Pick>
std::pair<int, int> damaged_decodes(const format::CompressedField& good, Pick stream_of, std::initializer_list<std::uint8_t> masks) {
  int rejected = 0, trials = 0;
  format::CompressedField copy = good;
  const std::size_t n = stream_of(copy).size();
  for (std::size_t i = 0; i < n; ++i)
    for (const std::uint8_t mask : masks) {
      format::CompressedField bad = good;
      stream_of(bad)[i] ^= mask;
      ++trials;
      try {
        (void)apps::dequantize(bad, "mem");
      } catch (const FormatError&) {
        ++rejected;
      }
    }
  return {rejected, trials};
}

} // namespace dihedra::test
