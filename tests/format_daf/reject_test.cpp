// SPDX-License-Identifier: GPL-3.0-or-later
// Every rejection rule of ANGLEFIELD.md "Invariants": each hand-built stream breaks exactly
// one rule (CRCs are correct unless the CRC is the point), and the FormatError names the
// file, the byte and the problem.
#include "daf_test_util.hpp"

#include <dihedra/core/errors.hpp>
#include <dihedra/format/angle_field.hpp>

#include <doctest/doctest.h>

#include <bit>
#include <cmath>
#include <limits>
#include <numbers>
#include <sstream>

using namespace dihedra;
using namespace dihedra::test::daf;

namespace {

Chunk& chunk(Stream& s, const std::string& tag) {
  for (auto& c : s.chunks)
    if (c.tag == tag) return c;
  FAIL("no chunk " << tag);
  return s.chunks.front();
}
void erase(Stream& s, const std::string& tag) {
  std::erase_if(s.chunks, [&](const Chunk& c) { return c.tag == tag; });
}
std::string err(const Stream& s) { return format_error_of(encode(s)); }
/// Offset of the payload of chunk `tag` in encode(s).
std::size_t payload_at(const Stream& s, const std::string& tag) {
  for (const auto& [t, where] : chunk_map(encode(s)))
    if (t == tag) return where.payload;
  FAIL("no chunk " << tag);
  return 0;
}
#define CHECK_HAS(message, part) CHECK_MESSAGE(test::contains(message, part), "message: " << (message))

Stream one() { return stream_of(one_tet_field()); }   // 4 vertices, 1 tet: TETS ANGL vpos hist
Stream full() { return stream_of(full_field()); }     // 6 vertices, 3 tets, every chunk

} // namespace

TEST_CASE("format_daf: empty and foreign input rejected") {
  CHECK_HAS(format_error_of({}), "mem.daf: byte 0: empty input: not a dihedra angle field");
  const std::string text = "MeshVersionFormatted 2\nDimension 3\n";
  const std::string m = format_error_of(Bytes(text.begin(), text.end()), "cube.daf");
  CHECK_HAS(m, "cube.daf: byte 0: not a dihedra angle field: bad magic 4d 65 73 68");
  CHECK_HAS(m, "looks like text");
  CHECK_HAS(format_error_of(Bytes(64, 0)), "byte 0: not a dihedra angle field");
  CHECK_HAS(format_error_of(Bytes{0x89, 'D', 'A'}), "byte 3: truncated: end of input inside the 32-byte header");
  CHECK_HAS(format_error_of(Bytes{0x89, 'D', 'A', 'F', 0x0D, 0x0A, 0x1A, 0x0A, 1, 0}), "byte 10: truncated");
}

TEST_CASE("format_daf: text-mode damage named in the magic error") {
  const Bytes good = to_bytes(one_tet_field());
  Bytes lf, crlf;  // CR LF -> LF everywhere, and LF -> CR LF everywhere
  for (std::size_t i = 0; i < good.size(); ++i) {
    if (!(good[i] == 0x0D && i + 1 < good.size() && good[i + 1] == 0x0A)) lf.push_back(good[i]);
    if (good[i] == 0x0A) crlf.push_back(0x0D);
    crlf.push_back(good[i]);
  }
  CHECK_HAS(format_error_of(lf), "CR LF was turned into LF");
  CHECK_HAS(format_error_of(crlf), "LF was turned into CR LF");
  Bytes seven = good;
  for (auto& b : seven) b &= 0x7F;
  CHECK_HAS(format_error_of(seven), "high bit of byte 0 was stripped");
}

TEST_CASE("format_daf: future major rejected with its version") {
  Stream s = one();
  s.major = 2;
  s.minor = 3;
  CHECK_HAS(err(s), "mem.daf: byte 8: format version 2.3 is newer than this reader (1.x)");
  s.major = 0;
  CHECK_HAS(err(s), "byte 8: format version 0.3 is not one this reader knows (1.x)");
}

TEST_CASE("format_daf: header flags and counts checked") {
  Stream s = one();
  s.flags = 4;
  CHECK_HAS(err(s), "byte 12: reserved flags 0x00000004 are set");
  s = one();
  s.n_vertices = std::uint64_t{1} << 32;
  CHECK_HAS(err(s), "byte 16: n_vertices 4294967296 exceeds the format limit 4294967295");
  s.n_vertices = std::uint64_t{1} << 31;
  CHECK_HAS(err(s), "byte 16: n_vertices 2147483648 exceeds this reader's limit 2147483647");
  s = one();
  s.n_tets = std::uint64_t{1} << 40;
  CHECK_HAS(err(s), "byte 24: n_tets 1099511627776 exceeds the format limit");
}

TEST_CASE("format_daf: payload sizes must match the counts") {
  Stream s = one();
  chunk(s, "TETS").payload.resize(20);
  CHECK_HAS(err(s), "mem.daf: byte 40: chunk TETS: payload_size 20 is not 16 x n_tets = 16");
  s = one();
  chunk(s, "ANGL").payload.resize(40);
  CHECK_HAS(err(s), "chunk ANGL: payload_size 40 is not 48 x n_tets = 48");
  s = one();
  chunk(s, "vpos").payload.resize(72);
  CHECK_HAS(err(s), "chunk vpos: payload_size 72 is not 24 x n_vertices = 96");
  s = full();
  chunk(s, "ESUM").payload.resize(17);
  CHECK_HAS(err(s), "chunk ESUM: payload_size 17 is not a whole number of 16-byte records");
  s = full();
  chunk(s, "ESUM").payload.resize(19 * 16);  // 3 tets have at most 18 edges
  CHECK_HAS(err(s), "chunk ESUM: 19 records exceed the limit 18 (6 x n_tets)");
  s = full();
  chunk(s, "FIXV").payload.resize(7 * 32);
  CHECK_HAS(err(s), "chunk FIXV: 7 records exceed the limit 6 (n_vertices)");
  s = full();
  chunk(s, "BNDS").payload.resize(16);
  CHECK_HAS(err(s), "chunk BNDS: payload_size 16 is not 8");
  s = one();
  s.end = false;
  s.chunks.push_back({"END ", Bytes(9, 0)});
  CHECK_HAS(err(s), "chunk END : payload_size 9 is not 8");
}

TEST_CASE("format_daf: huge claimed sizes fail without allocating") {
  // Header and chunk header claim INT_MAX tets (32 GiB of TETS); only 64 bytes follow.
  Stream s;
  s.n_vertices = 4;
  s.n_tets = std::numeric_limits<int>::max();
  s.end = false;
  Bytes b = encode(s);
  b.insert(b.end(), {'T', 'E', 'T', 'S', 0, 0, 0, 0});
  put_u64(b, 16 * s.n_tets);
  b.resize(b.size() + 64, 0);
  CHECK_HAS(format_error_of(b), "truncated: end of input inside chunk TETS (64 of 34359738352 payload bytes)");
  // Sizes past a limit are refused before any read.
  for (const auto& [tag, size] : std::vector<std::pair<std::string, std::uint64_t>>{
           {"hist", std::uint64_t{1} << 25}, {"blob", std::uint64_t{1} << 50}}) {
    Stream base = one();
    erase(base, "hist");
    base.end = false;
    Bytes c = encode(base);
    c.insert(c.end(), tag.begin(), tag.end());
    put_u32(c, 0);
    put_u64(c, size);
    CHECK_HAS(format_error_of(c), "chunk " + tag + ": payload_size " + std::to_string(size) + " exceeds the limit");
  }
}

TEST_CASE("format_daf: CRC mismatch names the chunk") {
  Bytes b = to_bytes(one_tet_field());
  b[80 + 3] ^= 0x10;  // a byte of the ANGL payload (chunk at 64)
  CHECK_HAS(format_error_of(b), "mem.daf: byte 68: chunk ANGL: CRC mismatch (stored ");
  b = to_bytes(one_tet_field());
  b[240 + 1] ^= 0x20;  // "hist" -> "hIst": still a valid ancillary tag; the CRC covers tags
  CHECK_HAS(format_error_of(b), "chunk hIst: CRC mismatch");
}

TEST_CASE("format_daf: duplicate unknown critical and missing chunks rejected") {
  Stream s = one();
  s.chunks.push_back(chunk(s, "ANGL"));
  const std::size_t second_angl = chunk_map(encode(s)).at(4).second.start;
  CHECK_HAS(err(s), "byte " + std::to_string(second_angl) + ": duplicate chunk ANGL");
  s = one();
  s.chunks.push_back(chunk(s, "hist"));
  CHECK_HAS(err(s), "duplicate chunk hist");
  s = one();
  s.chunks.push_back({"blob", {1}});
  s.chunks.push_back({"blob", {2}});  // unknown ancillary chunks may repeat: both kept
  CHECK(from_bytes(encode(s)).unknown_chunks.size() == 2);
  s = one();
  s.chunks.insert(s.chunks.begin() + 1, {"XTRA", {}});
  CHECK_HAS(err(s), "mem.daf: byte 64: unknown critical chunk XTRA");
  s = one();
  erase(s, "TETS");
  CHECK_HAS(err(s), "missing required chunk TETS");
  s = one();
  erase(s, "ANGL");
  CHECK_HAS(err(s), "missing required chunk ANGL");
  s = one();
  s.chunks.insert(s.chunks.begin(), {std::string("T\0TS", 4), {}});
  CHECK_HAS(err(s), "byte 32: corrupt chunk tag 54 00 54 53");
  s = one();
  s.chunks.insert(s.chunks.begin(), {"1abc", {}});
  CHECK_HAS(err(s), "corrupt chunk tag 31 61 62 63");
}

TEST_CASE("format_daf: tet ids checked and named") {
  Stream s = one();
  set_u32(chunk(s, "TETS").payload, 8, 4);  // tet 0, vertex 2 = 4 with n_vertices 4
  CHECK_HAS(err(s), "mem.daf: byte 56: chunk TETS: tet 0: vertex id 4 >= n_vertices 4");
  set_u32(chunk(s, "TETS").payload, 8, 0xFFFFFFFF);
  CHECK_HAS(err(s), "byte 56: chunk TETS: tet 0: vertex id 4294967295 >= n_vertices 4");
  set_u32(chunk(s, "TETS").payload, 8, 1);
  CHECK_HAS(err(s), "byte 56: chunk TETS: tet 0: vertex id 1 appears twice");
  s = full();
  set_u32(chunk(s, "TETS").payload, 2 * 16 + 12, 6);
  CHECK_HAS(err(s), "chunk TETS: tet 2: vertex id 6 >= n_vertices 6");
}

TEST_CASE("format_daf: angles must be finite and in the closed range 0 to pi") {
  const struct { double value; const char* why; } cases[] = {
      {std::nan(""), "angle nan is not finite"},
      {std::numeric_limits<double>::infinity(), "angle inf is not finite"},
      {3.2, "angle 3.2 is outside [0, pi]"},
      {-1e-300, "is outside [0, pi]"},
      {std::nextafter(std::numbers::pi, 4.0), "is outside [0, pi]"}};
  for (const auto& c : cases) {
    Stream s = full();
    Bytes& angl = chunk(s, "ANGL").payload;
    angl.resize(48 + 24);  // tet 1, column 3
    put_f64(angl, c.value);
    const Bytes rest = stream_of(full_field()).chunks[1].payload;
    angl.insert(angl.end(), rest.begin() + 48 + 32, rest.end());
    const std::size_t at = payload_at(s, "ANGL") + 48 + 24;
    const std::string m = err(s);
    CHECK_HAS(m, "byte " + std::to_string(at) + ": chunk ANGL: tet 1 column 3 (theta_12 on edge 0-3): ");
    CHECK_HAS(m, c.why);
  }
  Stream s = one();
  Bytes& angl = chunk(s, "ANGL").payload;
  angl.resize(40);
  put_f64(angl, -0.0);  // -0 is 0: accepted
  CHECK(std::signbit(from_bytes(encode(s)).angles(0, 5)));
}

TEST_CASE("format_daf: positions and record values must be finite") {
  Stream s = one();
  Bytes& v = chunk(s, "vpos").payload;
  const Bytes before = v;
  v.resize(2 * 24 + 8);
  put_f64(v, std::nan(""));
  v.insert(v.end(), before.begin() + 2 * 24 + 16, before.end());
  CHECK_HAS(err(s), "chunk vpos: vertex 2: coordinate y is not finite");

  s = full();
  set_u64(chunk(s, "ESUM").payload, 16 + 8, std::bit_cast<std::uint64_t>(std::nan("")));
  CHECK_HAS(err(s), "chunk ESUM: edge sum 1: value nan is not a finite angle sum >= 0");
  s = full();
  set_u64(chunk(s, "ESUM").payload, 8, std::bit_cast<std::uint64_t>(-1.0));
  CHECK_HAS(err(s), "edge sum 0: value -1 is not a finite angle sum >= 0");
  s = full();
  set_u64(chunk(s, "CANG").payload, 24 + 16, std::bit_cast<std::uint64_t>(4.0));
  CHECK_HAS(err(s), "chunk CANG: corner angle 1: value 4 is not an angle in [0, pi]");
  s = full();
  set_u64(chunk(s, "FIXV").payload, 32 + 16, std::bit_cast<std::uint64_t>(-std::numeric_limits<double>::infinity()));
  CHECK_HAS(err(s), "chunk FIXV: fixed vertex 1: coordinate y is not finite");
}

TEST_CASE("format_daf: record ids labels and reserved fields checked") {
  Stream s = full();
  set_u32(chunk(s, "ESUM").payload, 16 + 4, 6);
  CHECK_HAS(err(s), "byte " + std::to_string(payload_at(s, "ESUM") + 20) + ": chunk ESUM: edge sum 1: vertex id 6 >= n_vertices 6");
  s = full();
  set_u32(chunk(s, "ESUM").payload, 4, 0);
  CHECK_HAS(err(s), "edge sum 0: vertex id 0 appears twice");
  s = full();
  set_u32(chunk(s, "CANG").payload, 8, 9);
  CHECK_HAS(err(s), "chunk CANG: corner angle 0: vertex id 9 >= n_vertices 6");
  s = full();
  set_u32(chunk(s, "CANG").payload, 24 + 12, 1);
  CHECK_HAS(err(s), "byte " + std::to_string(payload_at(s, "CANG") + 36) + ": chunk CANG: corner angle 1: reserved field is 1 (must be 0)");
  s = full();
  set_u32(chunk(s, "FIXV").payload, 32, 6);
  CHECK_HAS(err(s), "chunk FIXV: fixed vertex 1: vertex id 6 >= n_vertices 6");
  s = full();
  set_u32(chunk(s, "FIXV").payload, 4, 7);
  CHECK_HAS(err(s), "chunk FIXV: fixed vertex 0: reserved field is 7 (must be 0)");
  s = full();
  set_u32(chunk(s, "PLAB").payload, 16 + 12, 6);
  CHECK_HAS(err(s), "chunk PLAB: face label 1: label 6 is not 0..5");
  set_u32(chunk(s, "PLAB").payload, 16 + 12, 0xFFFFFFFF);
  CHECK_HAS(err(s), "chunk PLAB: face label 1: label 4294967295 is not 0..5");
  s = full();
  set_u32(chunk(s, "PLAB").payload, 32 + 8, 3);
  CHECK_HAS(err(s), "chunk PLAB: face label 2: vertex id 3 appears twice");
  s = full();
  set_u32(chunk(s, "PLAB").payload, 0, 6);
  CHECK_HAS(err(s), "chunk PLAB: face label 0: vertex id 6 >= n_vertices 6");
}

TEST_CASE("format_daf: theta_b must lie in the half-open range 0 to pi over 4") {
  for (double bad : {std::numbers::pi / 4, -0.01, std::nan("")}) {
    Stream s = full();
    set_u64(chunk(s, "BNDS").payload, 0, std::bit_cast<std::uint64_t>(bad));
    CHECK_HAS(err(s), "chunk BNDS: theta_b ");
    CHECK_HAS(err(s), "is outside [0, pi/4)");
  }
  Stream s = full();
  set_u64(chunk(s, "BNDS").payload, 0, std::bit_cast<std::uint64_t>(0.0));
  CHECK(*from_bytes(encode(s)).theta_bound == 0.0);
}

TEST_CASE("format_daf: a max angle (amax) must lie in (pi/2, pi], hold 8 bytes and come with BNDS") {
  AngleField f = full_field();
  f.max_angle = 2.5;
  const Stream with = stream_of(f);
  for (double bad : {std::numbers::pi / 2, 3.2, std::nan("")}) {
    Stream s = with;
    set_u64(chunk(s, "amax").payload, 0, std::bit_cast<std::uint64_t>(bad));
    CHECK_HAS(err(s), "chunk amax: max angle ");
    CHECK_HAS(err(s), "is outside (pi/2, pi]");
  }
  Stream s = with;
  chunk(s, "amax").payload.resize(16);
  CHECK_HAS(err(s), "chunk amax: payload_size 16 is not 8");
  s = with;
  std::erase_if(s.chunks, [](const auto& c) { return c.tag == "BNDS"; });
  CHECK_HAS(err(s), "chunk amax without BNDS: a max angle needs theta_b");
}

TEST_CASE("format_daf: non-zero pad and END mismatches rejected") {
  Bytes b = to_bytes(one_tet_field());
  const auto map = chunk_map(b);
  const Located hist = map.at(3).second;
  REQUIRE(map.at(3).first == "hist");
  REQUIRE(hist.size % 8 != 0);
  const std::size_t pad = hist.payload + hist.size + (8 - hist.size % 8) % 8 - 1;  // the last pad byte
  b[pad] = 0x01;
  CHECK_HAS(format_error_of(b), "mem.daf: byte " + std::to_string(pad) + ": chunk hist: pad byte is 0x01 (must be 0)");

  b = to_bytes(one_tet_field());
  b[10] = 1;  // minor 0 -> 1: only the header CRC in END notices
  CHECK_HAS(format_error_of(b), "END: header CRC mismatch: the 32-byte header is damaged");

  b = to_bytes(one_tet_field());
  const Located end = chunk_map(b).back().second;
  set_u32(b, end.payload + 4, 5);
  fix_chunk_crc(b, end.start);
  CHECK_HAS(format_error_of(b), "byte " + std::to_string(end.payload + 4) + ": END: the field holds 4 chunks but END counts 5");

  Stream s = one();
  s.end = false;
  CHECK_HAS(err(s), "truncated: the input ends after 4 chunks without the END chunk");
}

TEST_CASE("format_daf: writer rejects fields that break invariants") {
  struct Case {
    const char* what;
    void (*mutate)(format::AngleField&);
    const char* message;
  };
  const Case cases[] = {
      {"rows", [](format::AngleField& f) { f.angles.conservativeResize(2, 6); }, "angles has 2 rows but tets has 3"},
      {"id", [](format::AngleField& f) { f.tets(1, 2) = 6; }, "tet 1: vertex id 6 >= n_vertices 6"},
      {"negative", [](format::AngleField& f) { f.tets(1, 2) = -1; }, "tet 1: vertex id -1 is negative"},
      {"repeat", [](format::AngleField& f) { f.tets(0, 3) = 0; }, "tet 0: vertex id 0 appears twice"},
      {"angle", [](format::AngleField& f) { f.angles(2, 5) = 4; }, "tet 2 column 5 (theta_23 on edge 0-1): angle 4 is outside [0, pi]"},
      {"nan", [](format::AngleField& f) { f.angles(0, 0) = std::nan(""); }, "angle nan is not finite"},
      {"vpos rows", [](format::AngleField& f) { f.positions->conservativeResize(5, 3); }, "positions has 5 rows but n_vertices is 6"},
      {"vpos nan", [](format::AngleField& f) { (*f.positions)(1, 2) = std::nan(""); }, "vertex 1: coordinate z is not finite"},
      {"esum", [](format::AngleField& f) { f.edge_sums[0].b = 0; }, "edge sum 0: vertex id 0 appears twice"},
      {"cang", [](format::AngleField& f) { f.corner_angles[1].value = -0.5; }, "corner angle 1: value -0.5 is not an angle"},
      {"bnds", [](format::AngleField& f) { f.theta_bound = 1.0; }, "theta_b 1 is outside [0, pi/4)"},
      {"max angle", [](format::AngleField& f) { f.max_angle = 1.0; }, "max angle 1 is outside (pi/2, pi]"},
      {"max angle alone", [](format::AngleField& f) { f.theta_bound.reset(); f.max_angle = 2.5; }, "a max angle (amax) without theta_b"},
      {"fixv", [](format::AngleField& f) { f.fixed_vertices[0].vertex = 8; }, "fixed vertex 0: vertex id 8 >= n_vertices 6"},
      {"plab", [](format::AngleField& f) { f.face_labels[2].label = -1; }, "face label 2: label -1 is not 0..5"},
      {"hist", [](format::AngleField& f) { f.provenance[1] = "two\nlines"; }, "provenance line 1 contains a newline"},
      {"critical", [](format::AngleField& f) { f.unknown_chunks[0].tag = "ZZZZ"; }, "unknown chunk ZZZZ is critical"},
      {"known", [](format::AngleField& f) { f.unknown_chunks[0].tag = "vpos"; }, "chunk vpos is known"},
      {"bad tag", [](format::AngleField& f) { f.unknown_chunks[0].tag = "ab"; }, "chunk tag \"ab\" is not a letter"},
      {"too many", [](format::AngleField& f) { f.face_labels.resize(13, {0, 1, 2, 0}); }, "13 face labels exceed the limit 12 (4 x n_tets)"},
      {"n_vertices", [](format::AngleField& f) { f.n_vertices = std::uint64_t{1} << 31; }, "n_vertices 2147483648 exceeds the limit"},
  };
  for (const auto& c : cases) {
    INFO(c.what);
    format::AngleField f = full_field();
    c.mutate(f);
    std::ostringstream out;
    try {
      format::write_angle_field(out, f, "out.daf");
      FAIL("written");
    } catch (const InvalidInput& e) {
      const std::string m = e.what();
      CHECK_MESSAGE(m.rfind("out.daf: ", 0) == 0, m);
      CHECK_HAS(m, c.message);
    }
    CHECK(out.str().empty());  // nothing written before the check
    CHECK_THROWS_AS(format::validate(f, "f"), InvalidInput);
  }
  CHECK_NOTHROW(format::validate(full_field(), "f"));
}
