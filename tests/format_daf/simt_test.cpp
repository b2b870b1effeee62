// SPDX-License-Identifier: GPL-3.0-or-later
// The simt chunk of version 1.1 (ANGLEFIELD.md section 6.11): layout from the spec, the minor
// version the writer picks, every rule of the chunk, its hexdump.
#include "daf_test_util.hpp"

#include <dihedra/core/errors.hpp>
#include <dihedra/format/angle_field.hpp>

#include <doctest/doctest.h>

#include <cmath>
#include <limits>
#include <sstream>

using namespace dihedra;
using namespace dihedra::test::daf;

namespace {

#define CHECK_HAS(message, part) CHECK_MESSAGE(test::contains(message, part), "message: " << (message))

/// one_tet with a simt chunk of three weights (no reference unless asked).
AngleField with_similarity(bool reference) {
  AngleField f = one_tet_field();
  format::Similarity& s = f.similarity.emplace();
  s.centroid = Eigen::Vector3d(1, 2, 3);
  s.volume = 8.0 / 3.0;
  s.weights = {0.5, 0.25, 0.25};
  if (reference) s.reference = *f.positions * 2.0;
  return f;
}

/// The simt payload of `s` (as the spec lays it out) with one u32 or f64 replaced.
Bytes& simt_payload(Stream& s) {
  for (auto& c : s.chunks)
    if (c.tag == "simt") return c.payload;
  FAIL("no simt chunk");
  return s.chunks.front().payload;
}
void set_f64(Bytes& b, std::size_t at, double v) {
  Bytes x;
  put_f64(x, v);
  std::copy(x.begin(), x.end(), b.begin() + static_cast<std::ptrdiff_t>(at));
}

} // namespace

TEST_CASE("format_daf: simt round trips and sets minor version 1") {
  for (bool reference : {false, true}) {
    INFO("reference " << reference);
    const AngleField f = with_similarity(reference);
    const Bytes bytes = to_bytes(f);
    require_identical(f, from_bytes(bytes));
    CHECK(bytes[10] == 1);  // minor (u16 LE at offset 10)
    CHECK(bytes[11] == 0);
    CHECK(encode(stream_of(f)) == bytes);  // the independent encoder of the spec agrees
    const std::size_t payload = 40 + 8 * 3 + (reference ? 24 * 4 : 0);
    bool found = false;
    for (const auto& [tag, at] : chunk_map(bytes))
      if (tag == "simt") {
        found = true;
        CHECK(at.size == payload);
      }
    CHECK(found);
  }
  // Without simt the writer stays at 1.0, so 1.0 fields keep their bytes (the golden example).
  const Bytes plain = to_bytes(one_tet_field());
  CHECK(plain[10] == 0);
  AngleField dropped = with_similarity(true);
  dropped.similarity.reset();
  CHECK(to_bytes(dropped) == plain);
}

TEST_CASE("format_daf: simt payload rules rejected with their byte") {
  const Stream good = stream_of(with_similarity(true));
  const auto payload_start = [&](const Stream& s) {
    for (const auto& [tag, at] : chunk_map(encode(s)))
      if (tag == "simt") return at.payload;
    FAIL("no simt");
    return std::size_t{0};
  };
  const std::size_t p0 = payload_start(good);
  struct Case {
    const char* what;
    void (*edit)(Bytes&);
    std::size_t byte;  // offset in the payload of the reported byte
    const char* message;
  };
  const Case cases[] = {
      {"no weight", [](Bytes& b) { set_u32(b, 0, 0); }, 0, "chunk simt: n_weights 0 is not in 1..65535"},
      {"flags", [](Bytes& b) { set_u32(b, 4, 3); }, 4, "chunk simt: reserved flag bits 0x00000003 are set"},
      {"centroid", [](Bytes& b) { set_f64(b, 16, std::nan("")); }, 16, "chunk simt: centroid y is not finite"},
      {"volume", [](Bytes& b) { set_f64(b, 32, 0.0); }, 32, "chunk simt: volume 0 is not finite and > 0"},
      {"negative weight", [](Bytes& b) { set_f64(b, 48, -0.25); }, 48, "chunk simt: weight 1 is -0.25"},
      {"sum", [](Bytes& b) { set_f64(b, 48, 0.3); }, 40, "chunk simt: the 3 weights sum to 1.05"},
      {"reference", [](Bytes& b) { set_f64(b, 64 + 24 * 2 + 8, std::numeric_limits<double>::infinity()); }, 64 + 24 * 2 + 8,
       "chunk simt: reference vertex 2: coordinate y is not finite"},
  };
  for (const auto& c : cases) {
    INFO(c.what);
    Stream s = good;
    c.edit(simt_payload(s));
    const std::string m = format_error_of(encode(s));
    CHECK_HAS(m, c.message);
    CHECK_HAS(m, "mem.daf: byte " + std::to_string(p0 + c.byte) + ":");
  }
  // Sizes: the exact rule after the counts are read, the bounds before.
  Stream s = good;
  set_u32(simt_payload(s), 4, 0);  // says: no reference, but 96 bytes of it follow
  CHECK_HAS(format_error_of(encode(s)), "chunk simt: payload_size 160 is not 40 + 8 x 3 weights = 64");
  s = good;
  simt_payload(s).resize(40);
  CHECK_HAS(format_error_of(encode(s)), "chunk simt: payload_size 40 is below 48 (one weight)");
  s = good;
  simt_payload(s).resize(161);
  CHECK_HAS(format_error_of(encode(s)), "chunk simt: payload_size 161 is not a multiple of 8");
  s = good;
  s.chunks.push_back(s.chunks.back());  // simt twice
  CHECK_HAS(format_error_of(encode(s)), "duplicate chunk simt");
}

TEST_CASE("format_daf: writer rejects a broken similarity") {
  const auto message = [](void (*edit)(format::Similarity&)) {
    AngleField f = with_similarity(true);
    edit(*f.similarity);
    std::ostringstream out;
    try {
      format::write_angle_field(out, f, "out.daf");
    } catch (const InvalidInput& e) {
      CHECK(out.str().empty());
      return std::string(e.what());
    }
    FAIL("written");
    return std::string();
  };
  CHECK_HAS(message([](format::Similarity& s) { s.weights.clear(); }), "out.daf: n_weights 0 is not in 1..65535");
  CHECK_HAS(message([](format::Similarity& s) { s.volume = -1; }), "volume -1 is not finite and > 0");
  CHECK_HAS(message([](format::Similarity& s) { s.weights = {0.5, 0.4}; }), "the 2 weights sum to 0.9");
  CHECK_HAS(message([](format::Similarity& s) { s.reference->conservativeResize(3, 3); }), "reference has 3 rows but n_vertices is 4");
  // Within the tolerance of 1e-9, a sum is 1.
  AngleField f = with_similarity(false);
  f.similarity->weights = {0.5, 0.5 + 5e-10};
  CHECK_NOTHROW(format::validate(f, "f"));
}

TEST_CASE("format_daf: hexdump annotates simt") {
  const std::string dump = format::hexdump_angle_field(to_bytes(with_similarity(true)));
  CHECK(dump.find("chunk \"simt\" (ancillary): similarity after reconstruction") != std::string::npos);
  CHECK(dump.find("minor = 1") != std::string::npos);
  CHECK(dump.find("n_weights = 3") != std::string::npos);
  CHECK(dump.find("flags = 0x00000001 (reference positions)") != std::string::npos);
  CHECK(dump.find("centroid z = 3") != std::string::npos);
  CHECK(dump.find("weight 2 = 0.25") != std::string::npos);
  CHECK(dump.find("reference 3 z = -2") != std::string::npos);
  CHECK(dump.find("MISMATCH") == std::string::npos);
  CHECK(dump.find("!!") == std::string::npos);
}
