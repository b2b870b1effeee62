// SPDX-License-Identifier: GPL-3.0-or-later
// The .dafq container (formats/DAFQ.md): round trip bit for bit, the header and chunk tables
// read with an independent decoder, truncation at every byte, every single-byte flip, damaged
// streams behind a valid CRC, and the usual wrong inputs.
#include "damage.hpp"
#include "quantize_placement.hpp"
#include "test_support.hpp"

#include <dihedra/angles/summary.hpp>
#include <dihedra/angles/topology.hpp>
#include <dihedra/apps/quantize.hpp>
#include <dihedra/core/errors.hpp>
#include <dihedra/format/compressed_field.hpp>

#include <doctest/doctest.h>
#include <zlib.h>

#include <cstring>
#include <cmath>
#include <sstream>

using namespace dihedra;
using Bytes = std::vector<std::uint8_t>;

namespace {

format::CompressedField sample(bool two_groups) {
  apps::QuantizeOptions o;
  o.bits = 3;
  o.entropy = true;
  if (two_groups) o.boundary_bits = 4;
  auto q = apps::quantize(angles::angle_field_of(test::cube_mesh(2, 0.2, 1)), o);
  q.file.provenance = {"mesh2angles cube.mesh", "angles-quantize --bits 3"};
  if (two_groups) {
    q.file.unknown_chunks.push_back({"zfut", {1, 2, 3}});
    q.file.theta_bound = 0.05;  // chunk bnds, minor version 1
  }
  return q.file;
}

/// A placement-coded field (2.x) with two vertex moves (chunk pmov, minor 2).
format::CompressedField sample_placed() {
  apps::QuantizeOptions o;
  o.bits = 4;
  o.placement = true;
  o.raw_coordinates = true;
  auto q = apps::quantize(angles::angle_field_of(test::cube_mesh(2, 0.2, 1)), o);
  q.file.vertex_moves = {{1, {0.25, 0.5, 0.75}}, {4, {1.0, -0.5, 0.125}}};
  return q.file;
}

/// A field with coding 4 (4.0, the writer's default): placement at 2 bits of a strongly jittered
/// cube, whose seeds, escapes and repair moves are coded as offsets in the stream.
format::CompressedField sample_compact() {
  apps::QuantizeOptions o;
  o.bits = 2;
  o.placement = true;
  auto q = apps::quantize(angles::angle_field_of(test::cube_mesh(5, 0.35, 1)), o);
  REQUIRE(q.file.groups[0].coding == format::IndexCoding::placement_compact_seeds);
  return q.file;
}

/// The same field with coding 3 (3.0: raw seeds), which no tool writes any more but readers read.
format::CompressedField sample_coding3() {
  format::CompressedField f = sample_compact();
  const TetMesh mesh = test::cube_mesh(5, 0.35, 1);
  // The file lists the tets in the quantizer's coding order (same vertex ids): code those.
  const TetIndices T = apps::dequantize(f, "mem").tets;
  const angles::Topology topo = angles::build_topology(T, static_cast<int>(mesh.V.rows()));
  f.groups[0] = apps::detail::encode_placement(T, topo, mesh.V, 2, apps::detail::PlacementForm::compact).group;
  REQUIRE(f.groups[0].coding == format::IndexCoding::placement_compact);
  return f;
}

Bytes to_bytes(const format::CompressedField& f) {
  std::ostringstream out;
  format::write_compressed_field(out, f, "mem");
  const std::string s = out.str();
  return Bytes(s.begin(), s.end());
}

format::CompressedField from_bytes(const Bytes& b) {
  std::istringstream in(std::string(b.begin(), b.end()));
  return format::read_compressed_field(in, "mem.dafq");
}

/// The FormatError message of reading `b` AND decoding it, or "" when both succeed.
std::string error_of(const Bytes& b) {
  try {
    (void)apps::dequantize(from_bytes(b), "mem.dafq");
  } catch (const FormatError& e) {
    return e.what();
  }
  return "";
}

std::uint64_t u64_at(const Bytes& b, std::size_t at) {
  std::uint64_t v = 0;
  for (int i = 7; i >= 0; --i) v = (v << 8) | b[at + static_cast<std::size_t>(i)];
  return v;
}

void require_equal(const format::CompressedField& a, const format::CompressedField& b) {
  CHECK(a.n_vertices == b.n_vertices);
  CHECK(a.n_tets == b.n_tets);
  CHECK(a.connectivity == b.connectivity);
  REQUIRE(a.groups.size() == b.groups.size());
  for (std::size_t i = 0; i < a.groups.size(); ++i) {
    const auto &x = a.groups[i], &y = b.groups[i];
    CHECK(x.selection == y.selection);
    CHECK(x.bits == y.bits);
    CHECK(x.coding == y.coding);
    CHECK(x.context == y.context);
    CHECK(x.omit_closing == y.omit_closing);
    CHECK(x.n_indices == y.n_indices);
    CHECK(std::memcmp(x.codebook.data(), y.codebook.data(), 8 * x.codebook.size()) == 0);
    CHECK(x.stream == y.stream);
  }
  CHECK(a.theta_bound == b.theta_bound);
  CHECK(a.vertex_moves == b.vertex_moves);
  CHECK(a.provenance == b.provenance);
  REQUIRE(a.unknown_chunks.size() == b.unknown_chunks.size());
  for (std::size_t i = 0; i < a.unknown_chunks.size(); ++i) CHECK(a.unknown_chunks[i].payload == b.unknown_chunks[i].payload);
}

} // namespace

TEST_CASE("dafq: write then read gives the same field and the same bytes") {
  for (const int kind : {0, 1, 2, 3, 4}) {
    const format::CompressedField f = kind == 4 ? sample_coding3() : kind == 3 ? sample_compact() : kind == 2 ? sample_placed() : sample(kind == 1);
    const Bytes bytes = to_bytes(f);
    const format::CompressedField back = from_bytes(bytes);
    require_equal(f, back);
    CHECK(to_bytes(back) == bytes);
    CHECK(format::compressed_size(f).total == bytes.size());
  }
}

TEST_CASE("dafq: header and chunks follow the byte tables of the spec") {
  const format::CompressedField f = sample(true);
  const Bytes b = to_bytes(f);
  const Bytes magic{0x89, 'D', 'A', 'Q', 0x0D, 0x0A, 0x1A, 0x0A};
  CHECK(Bytes(b.begin(), b.begin() + 8) == magic);
  CHECK(b[8] == 1);
  CHECK(b[10] == 1);  // the chunk bnds
  CHECK(to_bytes(sample(false))[10] == 0);
  CHECK(u64_at(b, 16) == f.n_vertices);
  CHECK(u64_at(b, 24) == f.n_tets);
  // Walk the chunks: tag, crc of tag + size + payload, size, payload, zero pad to 8.
  std::size_t at = 32;
  std::vector<std::string> tags;
  while (at < b.size()) {
    const std::string tag(b.begin() + static_cast<std::ptrdiff_t>(at), b.begin() + static_cast<std::ptrdiff_t>(at + 4));
    const std::uint64_t size = u64_at(b, at + 8);
    uLong crc = crc32(0, b.data() + at, 4);
    crc = crc32(crc, b.data() + at + 8, 8);
    crc = crc32(crc, b.data() + at + 16, static_cast<uInt>(size));
    CHECK(static_cast<std::uint32_t>(b[at + 4] | b[at + 5] << 8 | b[at + 6] << 16 | static_cast<std::uint32_t>(b[at + 7]) << 24) == crc);
    if (tag == "QANG") {
      const std::size_t p = at + 16;
      const int bits = b[p + 1];
      CHECK(size == 24 + 8 * (std::uint64_t{1} << bits) + u64_at(b, p + 16));
      CHECK(b[p + 5] == 0);
    }
    tags.push_back(tag);
    at += 16 + size + (8 - size % 8) % 8;
  }
  CHECK(tags == std::vector<std::string>{"CONN", "QANG", "QANG", "bnds", "hist", "zfut", "END "});
}

TEST_CASE("dafq: truncation at every byte is rejected") {
  for (const Bytes& good : {to_bytes(sample(true)), to_bytes(sample_placed()), to_bytes(sample_compact()), to_bytes(sample_coding3())})
    for (std::size_t n = 0; n < good.size(); ++n) {
      const std::string m = error_of(Bytes(good.begin(), good.begin() + static_cast<std::ptrdiff_t>(n)));
      CHECK_MESSAGE(m.find(n == 0 ? "empty input" : "truncated") != std::string::npos, "cut at " << n << ": " << m);
    }
}

TEST_CASE("dafq: every single byte flip is rejected") {
  int flips = 0;
  for (const Bytes& good : {to_bytes(sample(true)), to_bytes(sample_placed()), to_bytes(sample_compact()), to_bytes(sample_coding3())})
  for (std::size_t i = 0; i < good.size(); ++i)
    for (const std::uint8_t mask : {0x01, 0x80, 0xFF}) {
      Bytes bad = good;
      bad[i] ^= mask;
      CHECK_MESSAGE(!error_of(bad).empty(), "flip of byte " << i << " mask " << int(mask) << " was accepted");
      ++flips;
    }
  MESSAGE(flips << " flips rejected");
}

TEST_CASE("dafq: vertex moves (chunk pmov) follow their rules and reach the decoded positions") {
  const format::CompressedField f = sample_placed();
  const Bytes b = to_bytes(f);
  CHECK(b[8] == 2);
  CHECK(b[10] == 2);  // minor 2: pmov
  // The decoder applies the moves after placement decoding.
  const format::AngleField decoded = apps::dequantize(from_bytes(b), "mem");
  REQUIRE(decoded.positions.has_value());
  CHECK(decoded.positions->row(1) == Eigen::RowVector3d(0.25, 0.5, 0.75));
  CHECK(decoded.positions->row(4) == Eigen::RowVector3d(1.0, -0.5, 0.125));
  // validate() names each broken rule.
  const auto refused = [&](auto&& change, const char* what) {
    format::CompressedField g = f;
    change(g);
    CHECK_THROWS_WITH_AS(format::validate(g, "mem"), doctest::Contains(what), InvalidInput);
  };
  refused([](auto& g) { g.vertex_moves[1].vertex = 1; }, "ids must ascend");
  refused([](auto& g) { g.vertex_moves[1].vertex = g.n_vertices; }, "is not below n_vertices");
  refused([](auto& g) { g.vertex_moves[0].position[2] = std::nan(""); }, "not finite");
  refused([](auto& g) {
    apps::QuantizeOptions o;
    o.bits = 4;
    g.groups = apps::quantize(angles::angle_field_of(test::cube_mesh(2, 0.2, 1)), o).file.groups;
  }, "need a placement group");
  // The reader: a count that does not match the payload, behind a valid CRC.
  format::CompressedField g = f;
  g.unknown_chunks.clear();
  Bytes bad = to_bytes(g);
  const std::size_t at = [&] {
    for (std::size_t p = 32;; p += 16 + u64_at(bad, p + 8) + (8 - u64_at(bad, p + 8) % 8) % 8)
      if (std::string(bad.begin() + static_cast<std::ptrdiff_t>(p), bad.begin() + static_cast<std::ptrdiff_t>(p + 4)) == "pmov") return p;
  }();
  bad[at + 16] = 3;  // count 3 in a payload of 2 records
  uLong crc = crc32(0, bad.data() + at, 4);
  crc = crc32(crc, bad.data() + at + 8, 8);
  crc = crc32(crc, bad.data() + at + 16, static_cast<uInt>(u64_at(bad, at + 8)));
  for (int i = 0; i < 4; ++i) bad[at + 4 + static_cast<std::size_t>(i)] = static_cast<std::uint8_t>(crc >> (8 * i));
  CHECK(error_of(bad).find("chunk pmov: count 3 does not match") != std::string::npos);
}

namespace {
/// b saying version major.minor, with the header CRC in END mended (so only the version is wrong).
Bytes with_version(Bytes b, std::uint8_t major, std::uint8_t minor) {
  b[8] = major;
  b[10] = minor;
  std::size_t at = 32;
  while (std::string(b.begin() + static_cast<std::ptrdiff_t>(at), b.begin() + static_cast<std::ptrdiff_t>(at + 4)) != "END ")
    at += 16 + u64_at(b, at + 8) + (8 - u64_at(b, at + 8) % 8) % 8;
  const auto put_u32 = [&b](std::size_t p, uLong v) {
    for (int i = 0; i < 4; ++i) b[p + static_cast<std::size_t>(i)] = static_cast<std::uint8_t>(v >> (8 * i));
  };
  put_u32(at + 16, crc32(0, b.data(), 32));
  put_u32(at + 4, crc32(crc32(crc32(0, b.data() + at, 4), b.data() + at + 8, 8), b.data() + at + 16, 8));
  return b;
}
} // namespace

TEST_CASE("dafq: codings 3 and 4 (compact placement) are versions 3.0 and 4.0 and carry their moves in their stream") {
  const format::CompressedField f4 = sample_compact(), f3 = sample_coding3();
  CHECK(f4.vertex_moves.empty());
  CHECK(f3.vertex_moves.empty());
  const Bytes b4 = to_bytes(f4), b3 = to_bytes(f3);
  CHECK(b4[8] == 4);
  CHECK(b3[8] == 3);
  CHECK(b4[10] == 0);
  CHECK(b3[10] == 0);
  // Compact seeds: the same mesh at the same bits in fewer bytes.
  CHECK(b4.size() < b3.size());
  // The same bytes saying an older version: the coding is refused, naming the version.
  CHECK(error_of(with_version(b3, 2, 2)).find("coding 3 (compact placement) needs format version 3.x or later; this file says 2.x") != std::string::npos);
  CHECK(error_of(with_version(b4, 3, 0)).find("coding 4 (compact placement and seeds) needs format version 4.x; this file says 3.x") != std::string::npos);
  CHECK(error_of(with_version(b3, 4, 0)).empty());  // a 4.x reader reads coding 3 in a 4.0 file too
  format::CompressedField back = from_bytes(b4);
  // validate(): moves in chunk pmov belong to coding 2 only.
  back.vertex_moves = {{1, {0.25, 0.5, 0.75}}};
  CHECK_THROWS_WITH_AS(format::validate(back, "mem"), doctest::Contains("coding 2"), InvalidInput);
  // The writer keeps the oldest major a field's codings need.
  CHECK(format::required_major(sample_placed()) == 2);
  CHECK(format::required_major(f3) == 3);
  CHECK(format::required_major(f4) == 4);
}

TEST_CASE("dafq: damaged streams behind valid CRCs are rejected") {
  const format::CompressedField good = sample(false);
  // A byte of each stream changed, the file rewritten (so every CRC is right again): the
  // decoder must throw FormatError or decode something, never crash or throw another type.
  const auto [conn_rejected, conn_trials] = test::damaged_decodes(good, [](format::CompressedField& f) -> auto& { return f.connectivity; }, {0x01, 0x10, 0xFF});
  const auto [angle_rejected, angle_trials] = test::damaged_decodes(good, [](format::CompressedField& f) -> auto& { return f.groups[0].stream; }, {0x01, 0x10, 0xFF});
  const int rejected = conn_rejected + angle_rejected, trials = conn_trials + angle_trials;
  MESSAGE(rejected << " of " << trials << " damaged streams rejected (the rest decode to other values)");
  CHECK(rejected > trials / 2);
  // Counts that do not match the mesh.
  format::CompressedField bad = good;
  bad.groups[0].n_indices -= 1;
  CHECK_THROWS_WITH_AS((void)apps::dequantize(bad, "mem"), doctest::Contains("indices"), FormatError);
  bad = good;
  bad.n_tets += 1;
  CHECK_THROWS_AS((void)apps::dequantize(bad, "mem"), FormatError);
}

TEST_CASE("dafq: wrong inputs are named") {
  const Bytes good = to_bytes(sample(false));
  CHECK(error_of({}).find("empty input") != std::string::npos);
  Bytes daf = good;
  daf[3] = 'F';
  CHECK(error_of(daf).find("uncompressed angle field (.daf)") != std::string::npos);
  Bytes lf = good;
  lf.erase(lf.begin() + 4);  // CR LF -> LF
  CHECK(error_of(lf).find("bad magic") != std::string::npos);
  Bytes future = good;
  future[8] = 5;
  CHECK(error_of(future).find("format version 5.0 is newer") != std::string::npos);
  Bytes flags = good;
  flags[12] = 1;
  CHECK(error_of(flags).find("reserved flags") != std::string::npos);
  // validate() refuses what the reader would refuse.
  format::CompressedField f = sample(false);
  f.groups[0].codebook[1] = -1;
  CHECK_THROWS_AS(format::validate(f, "mem"), InvalidInput);
  f = sample(false);
  f.groups.push_back(f.groups[0]);
  CHECK_THROWS_WITH_AS(format::validate(f, "mem"), doctest::Contains("only one"), InvalidInput);
  for (const double bad : {std::nan(""), -0.1, 1.0}) {
    f = sample(false);
    f.theta_bound = bad;
    CHECK_THROWS_WITH_AS(format::validate(f, "mem"), doctest::Contains("bnds: theta_b"), InvalidInput);
  }
  // A bnds chunk of the wrong size, or twice: rebuilt with valid CRCs by moving a good one.
  f = sample(true);
  f.unknown_chunks.clear();
  const Bytes one = to_bytes(f);
  const std::size_t bnds_at = [&] {
    for (std::size_t at = 32;; at += 16 + u64_at(one, at + 8) + (8 - u64_at(one, at + 8) % 8) % 8)
      if (std::string(one.begin() + static_cast<std::ptrdiff_t>(at), one.begin() + static_cast<std::ptrdiff_t>(at + 4)) == "bnds") return at;
  }();
  Bytes twice = one;
  twice.insert(twice.begin() + static_cast<std::ptrdiff_t>(bnds_at), one.begin() + static_cast<std::ptrdiff_t>(bnds_at),
               one.begin() + static_cast<std::ptrdiff_t>(bnds_at + 24));
  CHECK(error_of(twice).find("duplicate chunk bnds") != std::string::npos);
}
