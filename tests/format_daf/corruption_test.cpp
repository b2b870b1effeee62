// SPDX-License-Identifier: GPL-3.0-or-later
// Damage anywhere is caught: truncation at every byte, every single-byte flip, random
// mutations and random chunk soups. The reader must throw FormatError (never crash, never
// another exception), or return a field that passes validate() and round-trips.
#include "daf_test_util.hpp"

#include <dihedra/core/errors.hpp>
#include <dihedra/format/angle_field.hpp>

#include <doctest/doctest.h>

#include <cmath>
#include <numbers>
#include <random>
#include <sstream>

using namespace dihedra;
using namespace dihedra::test::daf;

namespace {

/// Read `bytes`: true if it read (and then the field obeys the invariants and round-trips),
/// false on FormatError; anything else fails the test.
bool reads_cleanly(const Bytes& bytes) {
  try {
    const AngleField f = from_bytes(bytes);
    format::validate(f, "fuzz");
    require_identical(f, from_bytes(to_bytes(f)));
    return true;
  } catch (const FormatError&) {
    return false;
  } catch (const std::exception& e) {
    FAIL("unexpected exception type: " << e.what());
  }
  return false;
}

} // namespace

TEST_CASE("format_daf: truncation at every byte is rejected") {
  const Bytes good = to_bytes(full_field());
  for (std::size_t n = 0; n < good.size(); ++n) {
    const std::string m = format_error_of(Bytes(good.begin(), good.begin() + static_cast<std::ptrdiff_t>(n)));
    CHECK_MESSAGE(m.find(n == 0 ? "empty input" : "truncated") != std::string::npos, "cut at " << n << ": " << m);
  }
  // The second field of a stream, cut: the first still reads.
  Bytes two = good;
  two.insert(two.end(), good.begin(), good.end() - 5);
  std::istringstream in(std::string(two.begin(), two.end()));
  CHECK_NOTHROW((void)format::read_angle_field(in, "two"));
  CHECK_THROWS_AS((void)format::read_angle_field(in, "two"), FormatError);
}

TEST_CASE("format_daf: every single byte flip is rejected") {
  const Bytes good = to_bytes(full_field());
  std::vector<bool> is_pad(good.size(), false);
  for (const auto& [tag, at] : chunk_map(good))
    for (std::size_t i = at.payload + at.size; i < at.payload + at.size + (8 - at.size % 8) % 8; ++i) is_pad[i] = true;
  int flips = 0, pad_flips = 0;
  for (std::size_t i = 0; i < good.size(); ++i)
    for (std::uint8_t mask : {0x01, 0x80, 0xFF}) {
      Bytes bad = good;
      bad[i] ^= mask;
      const std::string m = format_error_of(bad);
      ++flips;
      if (is_pad[i]) {
        ++pad_flips;
        CHECK_MESSAGE(m.find("pad byte") != std::string::npos, "byte " << i << ": " << m);
      }
    }
  MESSAGE(flips << " flips of " << good.size() << " bytes rejected, " << pad_flips << " of them in pads");
  CHECK(pad_flips > 0);
}

TEST_CASE("format_daf: random mutations never crash the reader") {
  const Bytes good = to_bytes(full_field());
  std::mt19937 rng(11);
  int read_ok = 0;
  for (int trial = 0; trial < 4000; ++trial) {
    Bytes bad = good;
    const int kind = trial % 3;
    const std::size_t at = rng() % bad.size();
    if (kind == 0) {
      for (int k = 1 + static_cast<int>(rng() % 8); k > 0; --k) bad[rng() % bad.size()] = static_cast<std::uint8_t>(rng());
    } else if (kind == 1) {
      bad.erase(bad.begin() + static_cast<std::ptrdiff_t>(at), bad.begin() + static_cast<std::ptrdiff_t>(std::min(bad.size(), at + 1 + rng() % 16)));
    } else {
      bad.insert(bad.begin() + static_cast<std::ptrdiff_t>(at), 1 + rng() % 16, static_cast<std::uint8_t>(rng()));
    }
    if (bad == good) continue;  // a random byte can equal the old one
    read_ok += reads_cleanly(bad);
  }
  MESSAGE(read_ok << " of 4000 mutated streams still read (CRC-covered data makes this ~0)");
  CHECK(read_ok == 0);
}

TEST_CASE("format_daf: random chunk soups are rejected or read consistently") {
  // Streams with valid framing and CRCs but random contents: the semantic checks alone decide.
  std::mt19937 rng(5);
  const std::vector<std::string> tags = {"TETS", "ANGL", "vpos", "ESUM", "CANG", "BNDS", "FIXV", "PLAB", "hist", "blob", "XTRA"};
  const std::uint64_t record[] = {16, 48, 24, 16, 24, 8, 32, 16, 1, 1, 1};
  const double values[] = {0.0, 0.5, 1.0, std::numbers::pi, 3.5, -1.0, std::nan(""), 0.7853981633974483};
  int read_ok = 0, trials = 3000;
  for (int trial = 0; trial < trials; ++trial) {
    Stream s;
    s.n_vertices = rng() % 6;
    s.n_tets = rng() % 3;
    const int n_chunks = static_cast<int>(rng() % 6);
    std::vector<std::size_t> picks = {0, 1};  // usually the required ones, sometimes not
    if (rng() % 8 == 0) picks.pop_back();
    for (int c = 0; c < n_chunks; ++c) picks.push_back(rng() % tags.size());
    for (std::size_t k : picks) {
      std::uint64_t n_records = (k == 0 || k == 1) ? s.n_tets : k == 2 ? s.n_vertices : k == 5 ? 1 : rng() % 4;
      if (rng() % 10 == 0) n_records += 1;
      Bytes p;
      while (p.size() < n_records * record[k]) {
        if (rng() % 2) {
          put_u32(p, rng() % 7);
          put_u32(p, rng() % 4 == 0 ? 0 : rng() % 7);
        } else {
          put_f64(p, values[rng() % 8]);
        }
      }
      p.resize(n_records * record[k]);
      s.chunks.push_back({tags[k], p});
    }
    s.end = rng() % 20 != 0;
    read_ok += reads_cleanly(encode(s));
  }
  MESSAGE(read_ok << " of " << trials << " random streams were valid and round-tripped");
  CHECK(read_ok > 0);
  CHECK(read_ok < trials);
}
