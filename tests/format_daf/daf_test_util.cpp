// SPDX-License-Identifier: GPL-3.0-or-later
#include "daf_test_util.hpp"

#include <dihedra/core/errors.hpp>

#include <doctest/doctest.h>

#include <bit>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <numbers>
#include <sstream>
#include <zlib.h>

namespace dihedra::test::daf {

AngleField one_tet_field() {
  AngleField f;
  f.n_vertices = 4;
  f.tets.resize(1, 4);
  f.tets << 0, 1, 2, 3;
  // Regular tet, positively oriented: dot(cross(b-a, c-a), d-a) = 16.
  f.positions = Positions(4, 3);
  *f.positions << 1, 1, 1, 1, -1, -1, -1, -1, 1, -1, 1, -1;
  // acos(1/3), written out so that the golden bytes do not depend on the libm.
  f.angles = DihedralAngles::Constant(1, 6, 1.2309594173407747);
  f.provenance = {"mesh2angles tests/data/one_tet.mesh -o one_tet.daf  # 2025-01-01T00:00:00Z"};
  return f;
}

AngleField full_field() {
  AngleField f;
  f.n_vertices = 6;
  f.tets.resize(3, 4);
  f.tets << 0, 1, 2, 3, 1, 2, 3, 4, 2, 3, 4, 5;
  f.angles.resize(3, 6);
  for (int t = 0; t < 3; ++t)
    for (int c = 0; c < 6; ++c) f.angles(t, c) = 0.1 + 0.17 * (6 * t + c);  // distinct, inside [0, pi]
  f.angles(0, 0) = 0.0;                                                     // closed range ends
  f.angles(0, 1) = std::numbers::pi;
  f.positions = Positions(6, 3);
  for (int v = 0; v < 6; ++v)
    for (int k = 0; k < 3; ++k) (*f.positions)(v, k) = std::ldexp(1.0 + v, -k) - 0.3 * k + 1e-300 * v;
  f.edge_sums = {{0, 1, 2 * std::numbers::pi}, {2, 3, 1.5}};
  f.corner_angles = {{0, 1, 2, 0.5}, {3, 4, 5, std::numbers::pi / 3}};
  f.theta_bound = 0.05;
  f.fixed_vertices = {{0, Eigen::Vector3d(1, 2, 3)}, {5, Eigen::Vector3d(-0.5, 0.25, 1e10)}};
  f.face_labels = {{0, 1, 2, 0}, {1, 2, 3, 5}, {3, 4, 5, 3}};
  f.provenance = {"mesh2angles in.mesh", "", "angles-edit \xc3\xa9t\xc3\xa9 --scale 2"};  // UTF-8, an empty line
  format::Similarity& sim = f.similarity.emplace();  // version 1.1's chunk, with its optional reference positions
  sim.centroid = Eigen::Vector3d(0.25, -1.5, 1e-7);
  sim.volume = 2.5;
  sim.weights = {0.25, 0.75};
  sim.reference = Positions(6, 3);
  for (int v = 0; v < 6; ++v)
    for (int k = 0; k < 3; ++k) (*sim.reference)(v, k) = 0.5 * v - k + 1e-200;
  f.unknown_chunks = {{"zzzz", {1, 2, 3}}, {"xtra", Bytes(16, 0xAB)}};
  return f;
}

Bytes to_bytes(const AngleField& field) {
  std::ostringstream out;
  format::write_angle_field(out, field, "mem.daf");
  const std::string s = out.str();
  return Bytes(s.begin(), s.end());
}

AngleField from_bytes(const Bytes& bytes, const std::string& name) {
  std::istringstream in(std::string(bytes.begin(), bytes.end()));
  return format::read_angle_field(in, name);
}

namespace {
template <class M>
void require_same_matrix(const M& a, const M& b, const char* what) {
  INFO(what);
  REQUIRE(a.rows() == b.rows());
  REQUIRE(a.cols() == b.cols());
  if (a.size() > 0) REQUIRE(std::memcmp(a.data(), b.data(), sizeof(*a.data()) * a.size()) == 0);  // empty: null data
}
bool same_bits(double a, double b) { return std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b); }
} // namespace

void require_identical(const AngleField& a, const AngleField& b) {
  REQUIRE(a.n_vertices == b.n_vertices);
  require_same_matrix(a.tets, b.tets, "tets");
  require_same_matrix(a.angles, b.angles, "angles");
  REQUIRE(a.positions.has_value() == b.positions.has_value());
  if (a.positions) require_same_matrix(*a.positions, *b.positions, "positions");
  REQUIRE(a.edge_sums.size() == b.edge_sums.size());
  for (std::size_t i = 0; i < a.edge_sums.size(); ++i) {
    CHECK(a.edge_sums[i].a == b.edge_sums[i].a);
    CHECK(a.edge_sums[i].b == b.edge_sums[i].b);
    CHECK(same_bits(a.edge_sums[i].value, b.edge_sums[i].value));
  }
  REQUIRE(a.corner_angles.size() == b.corner_angles.size());
  for (std::size_t i = 0; i < a.corner_angles.size(); ++i) {
    const auto &x = a.corner_angles[i], &y = b.corner_angles[i];
    CHECK((x.a == y.a && x.b == y.b && x.c == y.c && same_bits(x.value, y.value)));
  }
  REQUIRE(a.theta_bound.has_value() == b.theta_bound.has_value());
  if (a.theta_bound) CHECK(same_bits(*a.theta_bound, *b.theta_bound));
  REQUIRE(a.max_angle.has_value() == b.max_angle.has_value());
  if (a.max_angle) CHECK(same_bits(*a.max_angle, *b.max_angle));
  REQUIRE(a.fixed_vertices.size() == b.fixed_vertices.size());
  for (std::size_t i = 0; i < a.fixed_vertices.size(); ++i) {
    CHECK(a.fixed_vertices[i].vertex == b.fixed_vertices[i].vertex);
    for (int k = 0; k < 3; ++k) CHECK(same_bits(a.fixed_vertices[i].position[k], b.fixed_vertices[i].position[k]));
  }
  REQUIRE(a.face_labels.size() == b.face_labels.size());
  for (std::size_t i = 0; i < a.face_labels.size(); ++i) {
    const auto &x = a.face_labels[i], &y = b.face_labels[i];
    CHECK((x.a == y.a && x.b == y.b && x.c == y.c && x.label == y.label));
  }
  CHECK(a.provenance == b.provenance);
  REQUIRE(a.similarity.has_value() == b.similarity.has_value());
  if (a.similarity) {
    const auto &x = *a.similarity, &y = *b.similarity;
    for (int k = 0; k < 3; ++k) CHECK(same_bits(x.centroid[k], y.centroid[k]));
    CHECK(same_bits(x.volume, y.volume));
    REQUIRE(x.weights.size() == y.weights.size());
    for (std::size_t i = 0; i < x.weights.size(); ++i) CHECK(same_bits(x.weights[i], y.weights[i]));
    REQUIRE(x.reference.has_value() == y.reference.has_value());
    if (x.reference) require_same_matrix(*x.reference, *y.reference, "similarity reference");
  }
  REQUIRE(a.unknown_chunks.size() == b.unknown_chunks.size());
  for (std::size_t i = 0; i < a.unknown_chunks.size(); ++i) {
    CHECK(a.unknown_chunks[i].tag == b.unknown_chunks[i].tag);
    CHECK(a.unknown_chunks[i].payload == b.unknown_chunks[i].payload);
  }
}

void put_u16(Bytes& b, std::uint16_t v) { for (int i = 0; i < 2; ++i) b.push_back(static_cast<std::uint8_t>(v >> (8 * i))); }
void put_u32(Bytes& b, std::uint32_t v) { for (int i = 0; i < 4; ++i) b.push_back(static_cast<std::uint8_t>(v >> (8 * i))); }
void put_u64(Bytes& b, std::uint64_t v) { for (int i = 0; i < 8; ++i) b.push_back(static_cast<std::uint8_t>(v >> (8 * i))); }
void put_f64(Bytes& b, double v) { put_u64(b, std::bit_cast<std::uint64_t>(v)); }
std::uint32_t get_u32(const Bytes& b, std::size_t at) {
  std::uint32_t v = 0;
  for (int i = 0; i < 4; ++i) v |= std::uint32_t{b.at(at + i)} << (8 * i);
  return v;
}
void set_u16(Bytes& b, std::size_t at, std::uint16_t v) { for (int i = 0; i < 2; ++i) b.at(at + i) = static_cast<std::uint8_t>(v >> (8 * i)); }
void set_u32(Bytes& b, std::size_t at, std::uint32_t v) { for (int i = 0; i < 4; ++i) b.at(at + i) = static_cast<std::uint8_t>(v >> (8 * i)); }
void set_u64(Bytes& b, std::size_t at, std::uint64_t v) { for (int i = 0; i < 8; ++i) b.at(at + i) = static_cast<std::uint8_t>(v >> (8 * i)); }

namespace {
std::uint32_t crc(const std::uint8_t* p, std::size_t n, std::uint32_t start = 0) {
  return static_cast<std::uint32_t>(::crc32(start, p, static_cast<uInt>(n)));
}
void put_chunk(Bytes& out, const std::string& tag, const Bytes& payload) {
  Bytes covered(tag.begin(), tag.end());  // spec: crc32 over tag, payload_size, payload
  put_u64(covered, payload.size());
  covered.insert(covered.end(), payload.begin(), payload.end());
  out.insert(out.end(), tag.begin(), tag.end());
  put_u32(out, crc(covered.data(), covered.size()));
  put_u64(out, payload.size());
  out.insert(out.end(), payload.begin(), payload.end());
  out.resize(out.size() + (8 - payload.size() % 8) % 8, 0);
}
} // namespace

Bytes encode(const Stream& s) {
  Bytes out = {0x89, 'D', 'A', 'F', 0x0D, 0x0A, 0x1A, 0x0A};
  put_u16(out, s.major);
  put_u16(out, s.minor);
  put_u32(out, s.flags);
  put_u64(out, s.n_vertices);
  put_u64(out, s.n_tets);
  const std::uint32_t header_crc = crc(out.data(), 32);
  for (const auto& c : s.chunks) put_chunk(out, c.tag, c.payload);
  if (s.end) {
    Bytes end;
    put_u32(end, header_crc);
    put_u32(end, static_cast<std::uint32_t>(s.chunks.size()));
    put_chunk(out, "END ", end);
  }
  return out;
}

Stream stream_of(const AngleField& f) {
  Stream s;
  s.n_vertices = f.n_vertices;
  s.n_tets = static_cast<std::uint64_t>(f.tets.rows());
  Bytes tets, angles;
  for (Eigen::Index t = 0; t < f.tets.rows(); ++t)
    for (int k = 0; k < 4; ++k) put_u32(tets, static_cast<std::uint32_t>(f.tets(t, k)));
  for (Eigen::Index t = 0; t < f.angles.rows(); ++t)
    for (int c = 0; c < 6; ++c) put_f64(angles, f.angles(t, c));
  s.chunks.push_back({"TETS", tets});
  s.chunks.push_back({"ANGL", angles});
  if (f.positions) {
    Bytes v;
    for (Eigen::Index i = 0; i < f.positions->rows(); ++i)
      for (int k = 0; k < 3; ++k) put_f64(v, (*f.positions)(i, k));
    s.chunks.push_back({"vpos", v});
  }
  if (!f.edge_sums.empty()) {
    Bytes b;
    for (const auto& e : f.edge_sums) { put_u32(b, e.a); put_u32(b, e.b); put_f64(b, e.value); }
    s.chunks.push_back({"ESUM", b});
  }
  if (!f.corner_angles.empty()) {
    Bytes b;
    for (const auto& c : f.corner_angles) { put_u32(b, c.a); put_u32(b, c.b); put_u32(b, c.c); put_u32(b, 0); put_f64(b, c.value); }
    s.chunks.push_back({"CANG", b});
  }
  if (f.theta_bound) {
    Bytes b;
    put_f64(b, *f.theta_bound);
    s.chunks.push_back({"BNDS", b});
  }
  if (!f.fixed_vertices.empty()) {
    Bytes b;
    for (const auto& v : f.fixed_vertices) {
      put_u32(b, v.vertex);
      put_u32(b, 0);
      for (int k = 0; k < 3; ++k) put_f64(b, v.position[k]);
    }
    s.chunks.push_back({"FIXV", b});
  }
  if (!f.face_labels.empty()) {
    Bytes b;
    for (const auto& l : f.face_labels) { put_u32(b, l.a); put_u32(b, l.b); put_u32(b, l.c); put_u32(b, l.label); }
    s.chunks.push_back({"PLAB", b});
  }
  if (!f.provenance.empty()) {
    std::string text;
    for (std::size_t i = 0; i < f.provenance.size(); ++i) text += (i ? "\n" : "") + f.provenance[i];
    s.chunks.push_back({"hist", Bytes(text.begin(), text.end())});
  }
  if (f.similarity) {
    // Section 6.11: n_weights u32, flags u32 (bit 0: reference), centroid, volume, weights, reference.
    const auto& m = *f.similarity;
    Bytes b;
    put_u32(b, static_cast<std::uint32_t>(m.weights.size()));
    put_u32(b, m.reference ? 1 : 0);
    for (int k = 0; k < 3; ++k) put_f64(b, m.centroid[k]);
    put_f64(b, m.volume);
    for (double w : m.weights) put_f64(b, w);
    if (m.reference)
      for (Eigen::Index i = 0; i < m.reference->rows(); ++i)
        for (int k = 0; k < 3; ++k) put_f64(b, (*m.reference)(i, k));
    s.chunks.push_back({"simt", b});
    s.minor = 1;  // section 9: the writer writes 1.1 exactly when simt is present
  }
  if (f.max_angle) {
    Bytes b;
    put_f64(b, *f.max_angle);
    s.chunks.push_back({"amax", b});
    s.minor = 2;  // ... and 1.2 when amax is present
  }
  for (const auto& c : f.unknown_chunks) s.chunks.push_back({c.tag, c.payload});
  return s;
}

std::vector<std::pair<std::string, Located>> chunk_map(const Bytes& bytes) {
  std::vector<std::pair<std::string, Located>> out;
  std::size_t at = 32;
  while (at + 16 <= bytes.size()) {
    const std::string tag(bytes.begin() + static_cast<std::ptrdiff_t>(at), bytes.begin() + static_cast<std::ptrdiff_t>(at + 4));
    std::uint64_t size = 0;
    for (int i = 0; i < 8; ++i) size |= std::uint64_t{bytes[at + 8 + i]} << (8 * i);
    out.push_back({tag, {at, at + 16, static_cast<std::size_t>(size)}});
    at += 16 + size + (8 - size % 8) % 8;
    if (tag == "END ") break;
  }
  return out;
}

void fix_chunk_crc(Bytes& bytes, std::size_t chunk_start) {
  std::uint64_t size = 0;
  for (int i = 0; i < 8; ++i) size |= std::uint64_t{bytes.at(chunk_start + 8 + i)} << (8 * i);
  Bytes covered(bytes.begin() + static_cast<std::ptrdiff_t>(chunk_start), bytes.begin() + static_cast<std::ptrdiff_t>(chunk_start + 4));
  covered.insert(covered.end(), bytes.begin() + static_cast<std::ptrdiff_t>(chunk_start + 8),
                 bytes.begin() + static_cast<std::ptrdiff_t>(chunk_start + 16 + size));
  set_u32(bytes, chunk_start + 4, crc(covered.data(), covered.size()));
}

std::string format_error_of(const Bytes& bytes, const std::string& name) {
  try {
    (void)from_bytes(bytes, name);
  } catch (const FormatError& e) {
    return e.what();
  } catch (const std::exception& e) {
    FAIL("expected a FormatError, got another exception: " << e.what());
  }
  FAIL("expected a FormatError, but the stream was read");
  return {};
}

std::string read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  REQUIRE_MESSAGE(in.good(), "cannot open " << path);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

Bytes read_binary(const std::string& path) {
  const std::string s = read_text(path);
  return Bytes(s.begin(), s.end());
}

std::string source_dir() {
  const char* env = std::getenv("DIHEDRA_SOURCE");
  return env && *env ? env : DIHEDRA_TEST_SOURCE_DIR;
}

} // namespace dihedra::test::daf
