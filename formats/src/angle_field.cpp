// SPDX-License-Identifier: GPL-3.0-or-later
// Reader, writer and invariant check of the .daf angle field; the bytes are defined by
// formats/ANGLEFIELD.md (layout constants in daf_layout.hpp, rules in daf_rules.hpp).
#include "daf_hexdump.hpp"
#include "daf_layout.hpp"
#include "daf_rules.hpp"
#include "le_bytes.hpp"

#include <dihedra/core/errors.hpp>
#include <dihedra/core/file_io.hpp>
#include <dihedra/format/angle_field.hpp>

#include <algorithm>
#include <array>
#include <climits>
#include <istream>
#include <ostream>
#include <utility>

#include <fmt/format.h>

namespace dihedra::format {

using namespace detail;

// ---------------------------------------------------------------------------------------
// validate: the shared invariants (spec section "Invariants"), as InvalidInput.

void validate(const AngleField& f, const std::string& name) {
  const auto bad = [&](const std::string& what) { throw InvalidInput(name + ": " + what); };
  if (f.n_vertices > kImplMaxCount)
    bad(fmt::format("n_vertices {} exceeds the limit {} (int32 vertex ids)", f.n_vertices, kImplMaxCount));
  const auto n_tets = static_cast<std::uint64_t>(f.tets.rows());
  if (n_tets > kImplMaxCount) bad(fmt::format("{} tets exceed the limit {}", n_tets, kImplMaxCount));
  if (f.angles.rows() != f.tets.rows())
    bad(fmt::format("angles has {} rows but tets has {} (one row of 6 angles per tet)", f.angles.rows(), f.tets.rows()));
  if (f.positions && static_cast<std::uint64_t>(f.positions->rows()) != f.n_vertices)
    bad(fmt::format("positions has {} rows but n_vertices is {}", f.positions->rows(), f.n_vertices));

  const auto limit = [&](Kind kind, std::size_t n, const char* what) {
    const std::uint64_t max = max_records(kind, f.n_vertices, n_tets);
    if (n > max) bad(fmt::format("{} {} exceed the limit {} ({})", n, what, max, max_records_rule(kind)));
  };
  limit(Kind::ESUM, f.edge_sums.size(), "edge sums");
  limit(Kind::CANG, f.corner_angles.size(), "corner angles");
  limit(Kind::FIXV, f.fixed_vertices.size(), "fixed vertices");
  limit(Kind::PLAB, f.face_labels.size(), "face labels");
  std::uint64_t hist_bytes = 0;
  for (const auto& line : f.provenance) hist_bytes += line.size() + 1;
  if (hist_bytes > kMaxHistBytes + 1) bad(fmt::format("provenance exceeds {} bytes", kMaxHistBytes));
  for (const auto& chunk : f.unknown_chunks)
    if (auto p = unknown_chunk_problem(chunk)) bad(*p);

  const auto run = [&](const Check& c) {
    if (c) bad(c->text);
  };
  run(check_tets(f.tets, f.n_vertices));
  run(check_angles(f.angles));
  if (f.positions) run(check_positions(*f.positions));
  run(check_edge_sums(f.edge_sums, f.n_vertices));
  run(check_corner_angles(f.corner_angles, f.n_vertices));
  if (f.theta_bound) run(check_theta_bound(*f.theta_bound));
  if (f.max_angle && !f.theta_bound) bad("a max angle (amax) without theta_b (BNDS)");
  if (f.max_angle) run(check_max_angle(*f.max_angle));
  run(check_fixed_vertices(f.fixed_vertices, f.n_vertices));
  run(check_face_labels(f.face_labels, f.n_vertices));
  run(check_provenance(f.provenance));
  if (f.similarity) run(check_similarity(*f.similarity, f.n_vertices));
}

// ---------------------------------------------------------------------------------------
// Writer: field by field, little endian; every write checked.

namespace {

Bytes header_bytes(std::uint64_t n_vertices, std::uint64_t n_tets, std::uint16_t minor) {
  Bytes h(kMagic.begin(), kMagic.end());
  put_u16(h, kAngleFieldMajor);
  put_u16(h, minor);
  put_u32(h, 0);  // flags: none defined in 1.x
  put_u64(h, n_vertices);
  put_u64(h, n_tets);
  return h;
}

/// A payload that is either the caller's memory (the arrays, on little-endian hosts: their
/// bytes already are the file encoding, so 1M tets are written without a copy) or a buffer.
struct Payload {
  Bytes owned;
  const std::uint8_t* data = nullptr;
  std::size_t size = 0;
  explicit Payload(Bytes b) : owned(std::move(b)), data(owned.data()), size(owned.size()) {}
  Payload(const void* p, std::size_t n) : data(static_cast<const std::uint8_t*>(p)), size(n) {}
  Payload(Payload&&) = default;  // a moved vector keeps its buffer, so `data` stays valid
  Payload(const Payload&) = delete;
};

/// TETS: ids are validated >= 0, so an int32 holds the bits of the u32.
Payload tets_payload(const TetIndices& T) {
  const auto n = static_cast<std::size_t>(T.size());
  if constexpr (kHostIsLittleEndian && sizeof(int) == 4) return Payload(T.data(), 4 * n);
  Bytes b;
  b.reserve(4 * n);
  for (std::size_t i = 0; i < n; ++i) put_u32(b, static_cast<std::uint32_t>(T.data()[i]));
  return Payload(std::move(b));
}

/// ANGL, vpos: a row-major double matrix as f64 LE, row after row.
template <class Matrix>
Payload f64_payload(const Matrix& m) {
  const auto n = static_cast<std::size_t>(m.size());
  if constexpr (kHostIsLittleEndian) return Payload(m.data(), 8 * n);
  Bytes b;
  put_f64_array(b, m.data(), n);
  return Payload(std::move(b));
}

Bytes encode_edge_sums(const std::vector<EdgeSum>& sums) {
  Bytes b;
  for (const auto& s : sums) {
    put_u32(b, static_cast<std::uint32_t>(s.a));
    put_u32(b, static_cast<std::uint32_t>(s.b));
    put_f64(b, s.value);
  }
  return b;
}

Bytes encode_corner_angles(const std::vector<CornerAngle>& corners) {
  Bytes b;
  for (const auto& c : corners) {
    for (int id : {c.a, c.b, c.c}) put_u32(b, static_cast<std::uint32_t>(id));
    put_u32(b, 0);
    put_f64(b, c.value);
  }
  return b;
}

Bytes encode_fixed_vertices(const std::vector<FixedVertex>& fixed) {
  Bytes b;
  for (const auto& f : fixed) {
    put_u32(b, static_cast<std::uint32_t>(f.vertex));
    put_u32(b, 0);
    for (int k = 0; k < 3; ++k) put_f64(b, f.position[k]);
  }
  return b;
}

Bytes encode_face_labels(const std::vector<FaceLabel>& labels) {
  Bytes b;
  for (const auto& l : labels)
    for (int v : {l.a, l.b, l.c, l.label}) put_u32(b, static_cast<std::uint32_t>(v));
  return b;
}

/// simt: fixed part, weights, then the reference positions when present.
Bytes encode_similarity(const Similarity& s) {
  Bytes b;
  put_u32(b, static_cast<std::uint32_t>(s.weights.size()));
  put_u32(b, s.reference ? kSimilarityHasReference : 0);
  for (int k = 0; k < 3; ++k) put_f64(b, s.centroid[k]);
  put_f64(b, s.volume);
  for (const double w : s.weights) put_f64(b, w);
  if (s.reference) put_f64_array(b, s.reference->data(), static_cast<std::size_t>(s.reference->size()));
  return b;
}

Bytes encode_provenance(const std::vector<std::string>& lines) {
  Bytes b;
  for (std::size_t i = 0; i < lines.size(); ++i) {
    if (i) b.push_back('\n');
    b.insert(b.end(), lines[i].begin(), lines[i].end());
  }
  return b;
}

class StreamWriter {
public:
  StreamWriter(std::ostream& out, const std::string& name) : out_(out), name_(name) {}

  void bytes(const std::uint8_t* p, std::size_t n) {
    out_.write(reinterpret_cast<const char*>(p), static_cast<std::streamsize>(n));
    if (!out_) throw IoError(fmt::format("{}: write failed at byte {}", name_, written_));
    written_ += n;
  }
  void bytes(const Bytes& b) { bytes(b.data(), b.size()); }

  /// Framing of the spec: tag | crc32 | payload_size | payload | zero pad to 8.
  void chunk(std::string_view tag, const Payload& payload) {
    Bytes head(tag.begin(), tag.end());
    put_u32(head, chunk_crc(tag, payload.size, payload.data));
    put_u64(head, payload.size);
    bytes(head);
    bytes(payload.data, payload.size);
    static constexpr std::uint8_t kZeros[kAlign] = {};
    bytes(kZeros, pad_of(payload.size));
    ++n_chunks_;
  }
  void chunk(std::string_view tag, Bytes payload) { chunk(tag, Payload(std::move(payload))); }
  std::uint32_t n_chunks() const { return n_chunks_; }

private:
  std::ostream& out_;
  const std::string& name_;
  std::uint64_t written_ = 0;
  std::uint32_t n_chunks_ = 0;
};

} // namespace

void write_angle_field(std::ostream& out, const AngleField& f, const std::string& name) {
  validate(f, name);
  StreamWriter w(out, name);
  // The smallest minor that defines every chunk written (spec section 9): fields without
  // simt or a max angle stay byte for byte what a 1.0 writer produced.
  const std::uint16_t minor = f.max_angle ? kMaxAngleMinor : f.similarity ? kSimilarityMinor : 0;
  const Bytes header = header_bytes(f.n_vertices, static_cast<std::uint64_t>(f.tets.rows()), minor);
  w.bytes(header);
  // Chunk order of the spec ("Stream structure"): required, then optional, then carried.
  w.chunk("TETS", tets_payload(f.tets));
  w.chunk("ANGL", f64_payload(f.angles));
  if (f.positions) w.chunk("vpos", f64_payload(*f.positions));
  if (!f.edge_sums.empty()) w.chunk("ESUM", encode_edge_sums(f.edge_sums));
  if (!f.corner_angles.empty()) w.chunk("CANG", encode_corner_angles(f.corner_angles));
  if (f.theta_bound) {
    Bytes b;
    put_f64(b, *f.theta_bound);
    w.chunk("BNDS", b);
  }
  if (!f.fixed_vertices.empty()) w.chunk("FIXV", encode_fixed_vertices(f.fixed_vertices));
  if (!f.face_labels.empty()) w.chunk("PLAB", encode_face_labels(f.face_labels));
  if (!f.provenance.empty()) w.chunk("hist", encode_provenance(f.provenance));
  if (f.similarity) w.chunk("simt", encode_similarity(*f.similarity));
  if (f.max_angle) {
    Bytes b;
    put_f64(b, *f.max_angle);
    w.chunk("amax", b);
  }
  for (const auto& c : f.unknown_chunks) w.chunk(c.tag, Payload(c.payload.data(), c.payload.size()));
  Bytes end;
  put_u32(end, crc32_of(header.data(), header.size()));
  put_u32(end, w.n_chunks());
  w.chunk("END ", end);
  out.flush();
  if (!out) throw IoError(name + ": write failed while flushing");
}

void write_angle_field(const std::string& path, const AngleField& field) {
  OutputFile file(path, /*binary=*/true);
  write_angle_field(file.stream(), field, file.display_name());
  file.commit();
}

// ---------------------------------------------------------------------------------------
// Reader: sequential (never seeks), checks before it allocates, names the byte.

namespace {

std::string hex_bytes(const std::uint8_t* p, std::size_t n) {
  std::string s;
  for (std::size_t i = 0; i < n; ++i) s += fmt::format("{}{:02x}", i ? " " : "", p[i]);
  return s;
}

/// Why the first bytes are not our magic, with a hint for the usual transfer damages
/// (the PNG signature design: high bit, CR LF, ^Z, LF each catch one kind).
std::string magic_problem(const std::uint8_t* b, std::size_t n) {
  std::string why = fmt::format("not a dihedra angle field: bad magic {} (expected 89 44 41 46 0d 0a 1a 0a)", hex_bytes(b, n));
  const auto is = [&](std::initializer_list<int> want) {
    std::size_t i = 0;
    for (int c : want) {
      if (i >= n || b[i] != c) return false;
      ++i;
    }
    return true;
  };
  if (is({0x89, 'D', 'A', 'F', 0x0A, 0x1A, 0x0A}))
    return why + " - CR LF was turned into LF: the file went through a text-mode (line-ending) conversion";
  if (is({0x89, 'D', 'A', 'F', 0x0D, 0x0D, 0x0A}))
    return why + " - LF was turned into CR LF: the file went through a text-mode (line-ending) conversion";
  if (is({0x09, 'D', 'A', 'F'})) return why + " - the high bit of byte 0 was stripped: a 7-bit (text) transfer";
  if (is({0x89, 'D', 'A', 'F'})) return why + " - the signature is damaged after byte 3: a text-mode transfer?";
  const bool text = std::all_of(b, b + n, [](std::uint8_t c) { return (c >= 0x20 && c < 0x7F) || c == '\t' || c == '\n' || c == '\r'; });
  if (text) return why + " - the input looks like text (a mesh file? give it to mesh2angles first)";
  return why;
}

class FieldReader {
public:
  FieldReader(std::istream& in, const std::string& name) : in_(in), name_(name) {
    const auto at = in.tellg();  // -1 on pipes: offsets then count from this field's start
    base_ = at >= 0 ? static_cast<std::uint64_t>(at) : 0;
  }

  AngleField read() {
    AngleField f;
    const Bytes header = read_header(f);
    std::array<bool, kKnownChunks.size()> seen{};
    std::uint32_t n_chunks = 0;
    for (;;) {
      const std::uint64_t start = pos_;
      std::uint8_t head[kChunkHeaderSize];
      const std::size_t got = read_some(head, kChunkHeaderSize);
      if (got == 0) fail(start, fmt::format("truncated: the input ends after {} chunks without the END chunk", n_chunks));
      if (got < kChunkHeaderSize) fail(pos_, "truncated: end of input inside a chunk header");
      const std::string tag(reinterpret_cast<const char*>(head), 4);
      if (!valid_tag(tag)) fail(start, fmt::format("corrupt chunk tag {}: not a letter and 3 printable ASCII bytes", hex_bytes(head, 4)));
      const Kind kind = kind_of(tag);
      if (kind == Kind::unknown && is_critical(tag))
        fail(start, fmt::format("unknown critical chunk {} (upper-case first letter): written by a newer writer, so this reader must not ignore it", tag));
      const auto k = static_cast<std::size_t>(kind);
      if (kind != Kind::unknown && seen[k]) fail(start, fmt::format("duplicate chunk {}", tag));
      const std::uint64_t size = get_u64(head + kOffPayloadSize);
      if (auto p = size_problem(kind, size, f.n_vertices, n_tets_))
        fail(start + kOffPayloadSize, fmt::format("chunk {}: {}", tag, *p));
      const std::uint64_t payload_start = pos_;
      // The arrays go straight into the AngleField matrices; other payloads into a buffer.
      const bool array = kind == Kind::TETS || kind == Kind::ANGL || kind == Kind::vpos;
      Bytes payload;
      const std::uint8_t* data = array ? read_array(kind, size, tag, f) : read_buffer(payload, size, tag);
      const std::uint32_t stored = get_u32(head + kOffCrc), computed = chunk_crc(tag, size, data);
      if (stored != computed)
        fail(start + kOffCrc, fmt::format("chunk {}: CRC mismatch (stored {:08x}, computed {:08x}): the chunk is damaged", tag, stored, computed));
      read_pad(size, tag);
      if (kind == Kind::END) {
        check_end(payload, payload_start, header, n_chunks);
        check_required(seen, start);
        return f;
      }
      if (kind != Kind::unknown) seen[k] = true;
      ++n_chunks;
      if (array) decode_array(kind, tag, payload_start, f);
      else decode(kind, tag, payload, payload_start, f);
    }
  }

private:
  [[noreturn]] void fail(std::uint64_t at, const std::string& what) const {
    throw FormatError(fmt::format("{}: byte {}: {}", name_, base_ + at, what));
  }

  std::size_t read_some(std::uint8_t* dst, std::size_t n) {
    in_.read(reinterpret_cast<char*>(dst), static_cast<std::streamsize>(n));
    const auto got = static_cast<std::size_t>(in_.gcount());
    pos_ += got;
    return got;
  }
  void read_exact(std::uint8_t* dst, std::size_t n, const std::string& inside) {
    if (read_some(dst, n) < n) fail(pos_, "truncated: end of input inside " + inside);
  }

  Bytes read_header(AngleField& f) {
    Bytes h(kHeaderSize);
    const std::size_t got = read_some(h.data(), kMagic.size());
    if (got == 0) fail(0, "empty input: not a dihedra angle field");
    const bool magic_prefix = std::equal(h.begin(), h.begin() + static_cast<std::ptrdiff_t>(got), kMagic.begin());
    if (!magic_prefix) fail(0, magic_problem(h.data(), got));
    if (got < kMagic.size()) fail(pos_, "truncated: end of input inside the 32-byte header");
    read_exact(h.data() + kMagic.size(), kHeaderSize - kMagic.size(), "the 32-byte header");

    const std::uint16_t major = get_u16(&h[kOffMajor]), minor = get_u16(&h[kOffMinor]);
    if (major > kAngleFieldMajor)
      fail(kOffMajor, fmt::format("format version {}.{} is newer than this reader ({}.x)", major, minor, kAngleFieldMajor));
    if (major < kAngleFieldMajor)
      fail(kOffMajor, fmt::format("format version {}.{} is not one this reader knows ({}.x)", major, minor, kAngleFieldMajor));
    if (const std::uint32_t flags = get_u32(&h[kOffFlags]); flags != 0)
      fail(kOffFlags, fmt::format("reserved flags {:#010x} are set (must be 0 in version {}.x)", flags, kAngleFieldMajor));
    f.n_vertices = get_u64(&h[kOffVertices]);
    check_count(f.n_vertices, kOffVertices, "n_vertices");
    n_tets_ = get_u64(&h[kOffTets]);
    check_count(n_tets_, kOffTets, "n_tets");
    // Arrays are allocated only once their chunk's bytes have arrived (corrupt counts then
    // fail at end of input, not in the allocator).
    return h;
  }

  void check_count(std::uint64_t n, std::uint64_t at, const char* what) const {
    if (n > kFormatMaxCount) fail(at, fmt::format("{} {} exceeds the format limit {}", what, n, kFormatMaxCount));
    if (n > kImplMaxCount) fail(at, fmt::format("{} {} exceeds this reader's limit {} (int32 ids)", what, n, kImplMaxCount));
  }

  /// Read `size` bytes into storage that grows as they arrive: grow(n) makes room for n bytes
  /// (a multiple of `unit`) and returns the storage. The first piece is `first_piece` bytes,
  /// then the storage doubles, so a corrupt size fails at end of input having allocated at
  /// most max(first piece, twice the bytes really present), not what the size claims.
  template <class Grow>
  const std::uint8_t* read_growing(std::uint64_t size, std::uint64_t unit, std::uint64_t first_piece,
                                   const std::string& tag, Grow grow) {
    const std::uint64_t first = std::max(unit, first_piece / unit * unit);
    std::uint8_t* base = grow(0);
    for (std::uint64_t have = 0; have < size;) {
      const std::uint64_t next = std::min(size, std::max(first, 2 * have));
      base = grow(next);
      const std::size_t got = read_some(base + have, next - have);
      if (got < next - have)
        fail(pos_, fmt::format("truncated: end of input inside chunk {} ({} of {} payload bytes)", tag, have + got, size));
      have = next;
    }
    return base;
  }

  /// Payloads whose size the header does not pin down (lists, hist, unknown): from 1 MiB.
  const std::uint8_t* read_buffer(Bytes& buf, std::uint64_t size, const std::string& tag) {
    return read_growing(size, 1, std::uint64_t{1} << 20, tag, [&](std::uint64_t n) {
      buf.resize(n);
      return buf.data();
    });
  }

  /// TETS, ANGL, vpos into their matrix (row-major: the file's row order). Their size equals
  /// what the header counts say, so the first piece is 64 MiB (1M tets in one allocation:
  /// fresh memory is the main cost); beyond, Eigen grows a row-major matrix by realloc.
  const std::uint8_t* read_array(Kind kind, std::uint64_t size, const std::string& tag, AngleField& f) {
    const auto into = [&](auto& m) {
      const std::uint64_t row = sizeof(*m.data()) * m.cols();
      return read_growing(size, row, std::uint64_t{1} << 26, tag, [&](std::uint64_t n) {
        m.conservativeResize(static_cast<Eigen::Index>(n / row), Eigen::NoChange);
        return reinterpret_cast<std::uint8_t*>(m.data());
      });
    };
    if (kind == Kind::TETS) return into(f.tets);
    if (kind == Kind::ANGL) return into(f.angles);
    f.positions.emplace(0, 3);
    return into(*f.positions);
  }

  void read_pad(std::uint64_t size, const std::string& tag) {
    std::uint8_t pad[kAlign];
    const std::size_t n = pad_of(size);
    const std::uint64_t start = pos_;
    read_exact(pad, n, fmt::format("the pad of chunk {}", tag));
    for (std::size_t i = 0; i < n; ++i)
      if (pad[i] != 0) fail(start + i, fmt::format("chunk {}: pad byte is {:#04x} (must be 0)", tag, pad[i]));
  }

  void check_end(const Bytes& p, std::uint64_t at, const Bytes& header, std::uint32_t n_chunks) const {
    if (get_u32(p.data()) != crc32_of(header.data(), header.size()))
      fail(at, "END: header CRC mismatch: the 32-byte header is damaged");
    if (const std::uint32_t said = get_u32(p.data() + 4); said != n_chunks)
      fail(at + 4, fmt::format("END: the field holds {} chunks but END counts {}: a chunk was lost or added", n_chunks, said));
  }

  void check_required(const std::array<bool, kKnownChunks.size()>& seen, std::uint64_t at) const {
    for (const auto& k : kKnownChunks)
      if (k.required && k.kind != Kind::END && !seen[static_cast<std::size_t>(k.kind)])
        fail(at, fmt::format("missing required chunk {}", k.tag));
    if (seen[static_cast<std::size_t>(Kind::amax)] && !seen[static_cast<std::size_t>(Kind::BNDS)])
      fail(at, "chunk amax without BNDS: a max angle needs theta_b");
  }

  void raise(const Check& c, std::uint64_t payload_start, const std::string& tag) const {
    if (c) fail(payload_start + c->byte, fmt::format("chunk {}: {}", tag, c->text));
  }

  /// u32 id -> int: anything above INT_MAX is out of range since n_vertices <= INT_MAX.
  int id_at(const std::uint8_t* p, std::uint64_t at, Name what, const std::uint64_t n_vertices,
            const std::string& tag) const {
    const std::uint32_t v = get_u32(p);
    if (v > INT_MAX) fail(at, fmt::format("chunk {}: {}: {}", tag, what.str(), *id_problem(v, n_vertices)));
    return static_cast<int>(v);
  }
  /// A reserved u32 inside a record.
  void zero_at(const std::uint8_t* p, std::uint64_t at, Name what, const std::string& tag) const {
    if (const std::uint32_t v = get_u32(p); v != 0)
      fail(at, fmt::format("chunk {}: {}: reserved field is {} (must be 0)", tag, what.str(), v));
  }

  /// The arrays hold file bytes; turn them into values in place (u32 LE -> int, f64 LE ->
  /// double: a no-op for doubles on little-endian hosts), then apply the rules.
  void decode_array(Kind kind, const std::string& tag, std::uint64_t at, AngleField& f) const {
    const std::uint64_t nv = f.n_vertices;
    if (kind == Kind::TETS) {
      int* ids = f.tets.data();
      const auto* bytes = reinterpret_cast<const std::uint8_t*>(ids);
      for (Eigen::Index i = 0; i < f.tets.size(); ++i)
        ids[i] = id_at(bytes + 4 * i, at + 4 * i, {"tet", static_cast<std::uint64_t>(i / 4)}, nv, tag);
      raise(check_tets(f.tets, nv), at, tag);
      return;
    }
    if (kind == Kind::ANGL) {
      in_place_f64(f.angles.data(), static_cast<std::size_t>(f.angles.size()));
      raise(check_angles(f.angles), at, tag);
    } else {
      in_place_f64(f.positions->data(), static_cast<std::size_t>(f.positions->size()));
      raise(check_positions(*f.positions), at, tag);
    }
  }

  static void in_place_f64(double* values, std::size_t n) {
    if constexpr (!kHostIsLittleEndian) {
      auto* bytes = reinterpret_cast<const std::uint8_t*>(values);
      for (std::size_t i = 0; i < n; ++i) values[i] = get_f64(bytes + 8 * i);
    }
  }

  void decode(Kind kind, const std::string& tag, const Bytes& b, std::uint64_t at, AngleField& f) const {
    const std::uint8_t* p = b.data();
    const std::uint64_t nv = f.n_vertices;
    switch (kind) {
      case Kind::ESUM:
        for (std::uint64_t r = 0, off = 0; off < b.size(); ++r, off += kEdgeSumRecord) {
          const Name what{"edge sum", r};
          f.edge_sums.push_back({id_at(p + off, at + off, what, nv, tag), id_at(p + off + 4, at + off + 4, what, nv, tag),
                                 get_f64(p + off + 8)});
        }
        raise(check_edge_sums(f.edge_sums, nv), at, tag);
        break;
      case Kind::CANG:
        for (std::uint64_t r = 0, off = 0; off < b.size(); ++r, off += kCornerAngleRecord) {
          const Name what{"corner angle", r};
          CornerAngle c;
          c.a = id_at(p + off, at + off, what, nv, tag);
          c.b = id_at(p + off + 4, at + off + 4, what, nv, tag);
          c.c = id_at(p + off + 8, at + off + 8, what, nv, tag);
          zero_at(p + off + 12, at + off + 12, what, tag);
          c.value = get_f64(p + off + 16);
          f.corner_angles.push_back(c);
        }
        raise(check_corner_angles(f.corner_angles, nv), at, tag);
        break;
      case Kind::BNDS:
        f.theta_bound = get_f64(p);
        raise(check_theta_bound(*f.theta_bound), at, tag);
        break;
      case Kind::FIXV:
        for (std::uint64_t r = 0, off = 0; off < b.size(); ++r, off += kFixedVertexRecord) {
          const Name what{"fixed vertex", r};
          FixedVertex v;
          v.vertex = id_at(p + off, at + off, what, nv, tag);
          zero_at(p + off + 4, at + off + 4, what, tag);
          for (int k = 0; k < 3; ++k) v.position[k] = get_f64(p + off + 8 + 8u * k);
          f.fixed_vertices.push_back(v);
        }
        raise(check_fixed_vertices(f.fixed_vertices, nv), at, tag);
        break;
      case Kind::PLAB:
        for (std::uint64_t r = 0, off = 0; off < b.size(); ++r, off += kFaceLabelRecord) {
          const Name what{"face label", r};
          FaceLabel l;
          l.a = id_at(p + off, at + off, what, nv, tag);
          l.b = id_at(p + off + 4, at + off + 4, what, nv, tag);
          l.c = id_at(p + off + 8, at + off + 8, what, nv, tag);
          const std::uint32_t label = get_u32(p + off + 12);
          if (auto bad = label_problem(label)) fail(at + off + 12, fmt::format("chunk {}: {}: {}", tag, what.str(), *bad));
          l.label = static_cast<int>(label);
          f.face_labels.push_back(l);
        }
        raise(check_face_labels(f.face_labels, nv), at, tag);
        break;
      case Kind::hist: {
        // n lines joined by '\n' (n >= 1): a present chunk holds at least one (maybe empty) line.
        std::string line;
        for (std::uint8_t c : b) {
          if (c == '\n') f.provenance.push_back(std::exchange(line, {}));
          else line.push_back(static_cast<char>(c));
        }
        f.provenance.push_back(std::move(line));
        break;
      }
      case Kind::simt: decode_similarity(tag, b, at, f); break;
      case Kind::amax:
        f.max_angle = get_f64(p);
        raise(check_max_angle(*f.max_angle), at, tag);
        break;
      case Kind::TETS:
      case Kind::ANGL:
      case Kind::vpos:
      case Kind::END: break;  // decode_array / the caller
      case Kind::unknown: f.unknown_chunks.push_back({tag, b}); break;
    }
  }

  /// simt: the size must be what n_weights and the flags say, then the rules of the chunk.
  void decode_similarity(const std::string& tag, const Bytes& b, std::uint64_t at, AngleField& f) const {
    const std::uint8_t* p = b.data();
    const std::uint32_t n = get_u32(p), flags = get_u32(p + kOffSimilarityFlags);
    if (n == 0 || n > kMaxSimilarityWeights)
      fail(at, fmt::format("chunk {}: n_weights {} is not in 1..{}", tag, n, kMaxSimilarityWeights));
    if (flags & ~kSimilarityHasReference)
      fail(at + kOffSimilarityFlags, fmt::format("chunk {}: reserved flag bits {:#010x} are set (only bit 0 is defined)", tag, flags));
    const bool has_reference = flags & kSimilarityHasReference;
    const std::uint64_t want = kSimilarityFixed + 8u * n + (has_reference ? kPositionRecord * f.n_vertices : 0);
    if (b.size() != want)
      fail(at - kChunkHeaderSize + kOffPayloadSize,
           fmt::format("chunk {}: payload_size {} is not 40 + 8 x {} weights{} = {}", tag, b.size(), n,
                       has_reference ? " + 24 x n_vertices" : "", want));
    Similarity& s = f.similarity.emplace();  // built in place (a thrown error discards the field)
    for (int k = 0; k < 3; ++k) s.centroid[k] = get_f64(p + kOffSimilarityCentroid + 8u * k);
    s.volume = get_f64(p + kOffSimilarityVolume);
    s.weights.resize(n);
    get_f64_array(p + kSimilarityFixed, n, s.weights.data());
    if (has_reference) {
      s.reference.emplace(static_cast<Eigen::Index>(f.n_vertices), 3);
      get_f64_array(p + kSimilarityFixed + 8u * n, static_cast<std::size_t>(s.reference->size()), s.reference->data());
    }
    raise(check_similarity(s, f.n_vertices), at, tag);
  }

  std::istream& in_;
  const std::string& name_;
  std::uint64_t base_ = 0, pos_ = 0;
  std::uint64_t n_tets_ = 0;
};

} // namespace

AngleField read_angle_field(std::istream& in, const std::string& name) { return FieldReader(in, name).read(); }

AngleField read_angle_field(const std::string& path) {
  InputFile file(path);
  return read_angle_field(file.stream(), file.display_name());
}

bool has_another_field(std::istream& in) {
  return in.good() && in.peek() != std::istream::traits_type::eof();
}

std::string hexdump_angle_field(const std::vector<std::uint8_t>& bytes, std::size_t max_records) {
  return Hexdump(bytes.data(), bytes.size(), max_records).run();
}

} // namespace dihedra::format
