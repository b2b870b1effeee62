// SPDX-License-Identifier: GPL-3.0-or-later
// Reader, writer and invariant check of the compressed angle field (.dafq), formats/DAFQ.md.
// The container (header, chunk framing, CRCs, END) is the one of the .daf format
// (ANGLEFIELD.md sections 3-5), so its constants and helpers are shared through daf_layout.hpp.
#include "daf_layout.hpp"
#include "daf_rules.hpp"
#include "le_bytes.hpp"

#include <dihedra/core/errors.hpp>
#include <dihedra/core/file_io.hpp>
#include <dihedra/format/compressed_field.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <istream>
#include <numbers>
#include <optional>
#include <ostream>
#include <utility>

#include <fmt/format.h>

namespace dihedra::format {

using namespace detail;

namespace {

// --- the numbers of DAFQ.md ---
constexpr std::array<std::uint8_t, 8> kQMagic{0x89, 'D', 'A', 'Q', 0x0D, 0x0A, 0x1A, 0x0A};
constexpr std::size_t kGroupHeader = 24;   // QANG: selection..reserved (8), n_indices, stream_size
constexpr std::size_t kConnHeader = 8;     // CONN: coding u32, reserved u32
constexpr std::size_t kMaxGroups = 2;
constexpr std::uint64_t kMaxStream = std::uint64_t{1} << 40;

/// A broken rule of a QANG payload: the byte inside the payload, and what.
struct GroupProblem {
  std::uint64_t byte = 0;
  std::string text;
};

constexpr std::size_t kBoundPayload = 8;  // bnds: theta_b f64
constexpr std::size_t kMoveRecord = 32;   // pmov: vertex u64, position f64[3]

enum class QKind { CONN, QANG, bnds, pmov, hist, END, unknown };
QKind qkind_of(std::string_view tag) {
  if (tag == "CONN") return QKind::CONN;
  if (tag == "QANG") return QKind::QANG;
  if (tag == "bnds") return QKind::bnds;
  if (tag == "pmov") return QKind::pmov;
  if (tag == "hist") return QKind::hist;
  if (tag == "END ") return QKind::END;
  return QKind::unknown;
}

bool has_coding(const CompressedField& f, IndexCoding coding) {
  return std::any_of(f.groups.begin(), f.groups.end(), [coding](const QuantizedAngles& g) { return g.coding == coding; });
}

std::uint64_t packed_size(std::uint64_t n, int bits) { return (n * static_cast<std::uint64_t>(bits) + 7) / 8; }

/// Codebook samples a group stores: placement coding implies its codebook.
std::uint64_t stored_samples(const QuantizedAngles& g) { return is_placement(g.coding) ? 0 : g.codebook.size(); }

std::optional<GroupProblem> codebook_problem(const QuantizedAngles& g) {
  if (is_placement(g.coding) && g.codebook != placement_codebook(g.bits))
    return GroupProblem{kGroupHeader, "a placement group's codebook must be the implied one (i + 1/2) pi / 2^bits"};
  if (g.codebook.size() != (std::size_t{1} << g.bits))
    return GroupProblem{kGroupHeader, fmt::format("codebook has {} samples, not 2^bits = {}", g.codebook.size(), std::size_t{1} << g.bits)};
  for (std::size_t i = 0; i < g.codebook.size(); ++i) {
    const double s = g.codebook[i];
    if (!std::isfinite(s) || s < 0 || s > std::numbers::pi)
      return GroupProblem{kGroupHeader + 8 * i, fmt::format("codebook sample {} = {} is not finite in [0, pi]", i, s)};
    if (i && s < g.codebook[i - 1])
      return GroupProblem{kGroupHeader + 8 * i, fmt::format("codebook sample {} = {} is below sample {} = {} (must be nondecreasing)", i, s, i - 1, g.codebook[i - 1])};
  }
  return std::nullopt;
}

/// The field rules of a placement group (codings 2, 3 and 4, DAFQ.md 6.2 and 7.5).
std::optional<GroupProblem> placement_problem(const QuantizedAngles& g, std::uint64_t n_tets) {
  if (g.selection != AngleSelection::all) return GroupProblem{0, "a placement group (coding 2, 3 or 4) must select every angle (selection 0)"};
  if (g.bits == 0) return GroupProblem{1, "a placement group needs bits >= 1"};
  if (g.context != 0) return GroupProblem{3, fmt::format("context {} must be 0 for placement coding", g.context)};
  if (g.omit_closing) return GroupProblem{4, "omit_closing must be 0 for placement coding"};
  if (g.n_indices > 3 * n_tets) return GroupProblem{8, fmt::format("n_indices {} exceeds 3 x n_tets = {}", g.n_indices, 3 * n_tets)};
  if (auto p = codebook_problem(g)) return p;
  if (n_tets > 0 && g.stream.size() < 5) return GroupProblem{16, fmt::format("placement stream of {} bytes (5 bytes at least)", g.stream.size())};
  return std::nullopt;
}

/// The rules of one QANG group (DAFQ.md 6.2) that need no topology, with the byte offset inside
/// the payload of the field that breaks one (for the reader's messages).
std::optional<GroupProblem> group_problem(const QuantizedAngles& g, std::uint64_t n_tets) {
  const auto sel = static_cast<unsigned>(g.selection);
  if (sel > 2) return GroupProblem{0, fmt::format("selection {} is not 0 (all), 1 (interior edges) or 2 (boundary edges)", sel)};
  if (g.bits > kMaxIndexBits) return GroupProblem{1, fmt::format("bits {} exceeds {}", g.bits, kMaxIndexBits)};
  const auto coding = static_cast<unsigned>(g.coding);
  if (coding > 4) return GroupProblem{2, fmt::format("coding {} is not 0 (packed), 1 (range), 2, 3 or 4 (placement)", coding)};
  if (is_placement(g.coding)) return placement_problem(g, n_tets);
  if (g.coding == IndexCoding::packed && g.context != 0)
    return GroupProblem{3, fmt::format("context {} must be 0 for packed indices", g.context)};
  if (g.bits == 0 && g.coding != IndexCoding::packed) return GroupProblem{2, "a 0-bit group must be packed (it has no indices to code)"};
  if (g.context > kMaxContextModel) return GroupProblem{3, fmt::format("context model {} exceeds {}", g.context, kMaxContextModel)};
  if ((g.context == 2 || g.context == 4) && g.bits > 12)
    return GroupProblem{1, fmt::format("context model {} needs bits <= 12 (got {})", g.context, g.bits)};
  if (g.omit_closing && g.selection == AngleSelection::boundary_edges)
    return GroupProblem{4, "omit_closing is set on the boundary-edge group (only interior edges have a 2 pi sum)"};
  if (g.n_indices > 6 * n_tets) return GroupProblem{8, fmt::format("n_indices {} exceeds 6 x n_tets = {}", g.n_indices, 6 * n_tets)};
  if (auto p = codebook_problem(g)) return p;
  const std::uint64_t stream_at = kGroupHeader + 8 * g.codebook.size();
  if (g.coding == IndexCoding::packed) {
    const std::uint64_t want = packed_size(g.n_indices, g.bits);
    if (g.stream.size() != want)
      return GroupProblem{16, fmt::format("packed stream of {} bytes, not ceil(n_indices x bits / 8) = {}", g.stream.size(), want)};
    const std::uint64_t used_bits = g.n_indices * g.bits;
    if (used_bits % 8 && (g.stream.back() >> (used_bits % 8)) != 0)
      return GroupProblem{stream_at + g.stream.size() - 1, "unused high bits of the last packed byte are not 0"};
  } else if (g.n_indices == 0 ? !g.stream.empty() : g.stream.size() < 5) {
    return GroupProblem{16, fmt::format("range-coded stream of {} bytes for {} indices (5 bytes at least, none for 0 indices)", g.stream.size(), g.n_indices)};
  }
  return std::nullopt;
}

/// The rules across groups (DAFQ.md 6.2): {all} or {interior edges, boundary edges}.
std::optional<std::string> groups_problem(const std::vector<QuantizedAngles>& groups) {
  if (groups.empty()) return "missing required chunk QANG";
  if (groups.size() > kMaxGroups) return fmt::format("{} QANG chunks (at most {})", groups.size(), kMaxGroups);
  const bool has_all = std::any_of(groups.begin(), groups.end(), [](auto& g) { return g.selection == AngleSelection::all; });
  if (has_all && groups.size() != 1) return "a QANG group selecting all angles must be the only one";
  if (groups.size() == 2 && groups[0].selection == groups[1].selection)
    return fmt::format("two QANG groups select the same angles ({})", static_cast<unsigned>(groups[0].selection));
  if (groups.size() == 1 && !has_all) return "a single QANG group must select all angles (selection 0)";
  return std::nullopt;
}

Bytes header_bytes(const CompressedField& f) {
  Bytes h(kQMagic.begin(), kQMagic.end());
  put_u16(h, required_major(f));
  put_u16(h, required_minor(f));
  put_u32(h, 0);
  put_u64(h, f.n_vertices);
  put_u64(h, f.n_tets);
  return h;
}

Bytes conn_payload(const CompressedField& f) {
  Bytes b;
  put_u32(b, f.connectivity_coding);
  put_u32(b, 0);
  b.insert(b.end(), f.connectivity.begin(), f.connectivity.end());
  return b;
}

Bytes group_payload(const QuantizedAngles& g) {
  Bytes b;
  for (std::uint8_t v : {static_cast<std::uint8_t>(g.selection), g.bits, static_cast<std::uint8_t>(g.coding), g.context,
                         static_cast<std::uint8_t>(g.omit_closing ? 1 : 0), std::uint8_t{0}, std::uint8_t{0}, std::uint8_t{0}})
    b.push_back(v);
  put_u64(b, g.n_indices);
  put_u64(b, g.stream.size());
  put_f64_array(b, g.codebook.data(), stored_samples(g));
  b.insert(b.end(), g.stream.begin(), g.stream.end());
  return b;
}

Bytes bound_payload(double theta_b) {
  Bytes b;
  put_f64(b, theta_b);
  return b;
}

Bytes moves_payload(const std::vector<VertexMove>& moves) {
  Bytes b;
  put_u64(b, moves.size());
  for (const VertexMove& m : moves) {
    put_u64(b, m.vertex);
    put_f64_array(b, m.position.data(), 3);
  }
  return b;
}

/// The rules of chunk pmov (DAFQ.md 6.4), with the index of the record that breaks one.
std::optional<GroupProblem> moves_problem(const std::vector<VertexMove>& moves, std::uint64_t n_vertices) {
  if (moves.empty()) return GroupProblem{0, "count is 0 (the chunk is written only with moves)"};
  for (std::size_t i = 0; i < moves.size(); ++i) {
    const std::uint64_t at = 8 + kMoveRecord * i;
    if (moves[i].vertex >= n_vertices)
      return GroupProblem{at, fmt::format("move {}: vertex {} is not below n_vertices = {}", i, moves[i].vertex, n_vertices)};
    if (i && moves[i].vertex <= moves[i - 1].vertex)
      return GroupProblem{at, fmt::format("move {}: vertex {} does not follow vertex {} (ids must ascend)", i, moves[i].vertex, moves[i - 1].vertex)};
    for (int k = 0; k < 3; ++k)
      if (!std::isfinite(moves[i].position[static_cast<std::size_t>(k)]))
        return GroupProblem{at + 8 + 8 * static_cast<std::uint64_t>(k), fmt::format("move {}: coordinate {} is not finite", i, k)};
  }
  return std::nullopt;
}

Bytes hist_payload(const std::vector<std::string>& lines) {
  Bytes b;
  for (std::size_t i = 0; i < lines.size(); ++i) {
    if (i) b.push_back('\n');
    b.insert(b.end(), lines[i].begin(), lines[i].end());
  }
  return b;
}

} // namespace

// ---------------------------------------------------------------------------------------------
// validate, sizes

void validate(const CompressedField& f, const std::string& name) {
  const auto bad = [&](const std::string& what) { throw InvalidInput(name + ": " + what); };
  if (f.n_vertices > kImplMaxCount) bad(fmt::format("n_vertices {} exceeds the limit {}", f.n_vertices, kImplMaxCount));
  if (f.n_tets > kImplMaxCount) bad(fmt::format("n_tets {} exceeds the limit {}", f.n_tets, kImplMaxCount));
  if (f.connectivity_coding != kConnectivityTetCoder1) bad(fmt::format("connectivity coding {} is not 1", f.connectivity_coding));
  if (auto p = groups_problem(f.groups)) bad(*p);
  for (std::size_t i = 0; i < f.groups.size(); ++i)
    if (auto p = group_problem(f.groups[i], f.n_tets)) bad(fmt::format("QANG group {}: {}", i, p->text));
  if (f.theta_bound)
    if (auto p = check_theta_bound(*f.theta_bound)) bad("bnds: " + p->text);
  if (!f.vertex_moves.empty()) {
    if (!has_coding(f, IndexCoding::placement))
      bad("pmov: vertex moves need a placement group with coding 2 (coding 3 codes its moves in its stream)");
    if (auto p = moves_problem(f.vertex_moves, f.n_vertices)) bad("pmov: " + p->text);
  }
  for (const auto& line : f.provenance)
    if (line.find('\n') != std::string::npos) bad("a provenance line contains a line feed");
  for (const auto& c : f.unknown_chunks)
    if (c.tag.size() != 4 || !valid_tag(c.tag) || is_critical(c.tag) || qkind_of(c.tag) != QKind::unknown)
      bad(fmt::format("carried chunk '{}' is not an unknown ancillary tag", c.tag));
}

CompressedSize compressed_size(const CompressedField& f) {
  CompressedSize s;
  const auto framed = [](std::uint64_t payload) { return kChunkHeaderSize + payload + pad_of(payload); };
  s.connectivity = kConnHeader + f.connectivity.size();
  s.total = kHeaderSize + framed(s.connectivity);
  for (const auto& g : f.groups) {
    const std::uint64_t p = kGroupHeader + 8 * stored_samples(g) + g.stream.size();
    s.geometry += p;
    s.codebooks += 8 * stored_samples(g);
    s.total += framed(p);
  }
  if (f.theta_bound) {
    s.geometry += kBoundPayload;
    s.total += framed(kBoundPayload);
  }
  if (!f.vertex_moves.empty()) {
    const std::uint64_t p = 8 + kMoveRecord * f.vertex_moves.size();
    s.geometry += p;
    s.total += framed(p);
  }
  if (!f.provenance.empty()) s.total += framed(hist_payload(f.provenance).size());
  for (const auto& c : f.unknown_chunks) s.total += framed(c.payload.size());
  s.total += framed(kEndRecord);
  s.container = s.total - s.connectivity - s.geometry;
  return s;
}

// ---------------------------------------------------------------------------------------------
// Writer

void write_compressed_field(std::ostream& out, const CompressedField& f, const std::string& name) {
  validate(f, name);
  std::uint64_t written = 0;
  const auto put = [&](const std::uint8_t* p, std::size_t n) {
    out.write(reinterpret_cast<const char*>(p), static_cast<std::streamsize>(n));
    if (!out) throw IoError(fmt::format("{}: write failed at byte {}", name, written));
    written += n;
  };
  std::uint32_t n_chunks = 0;
  const auto chunk = [&](std::string_view tag, const Bytes& payload) {
    Bytes head(tag.begin(), tag.end());
    put_u32(head, chunk_crc(tag, payload.size(), payload.data()));
    put_u64(head, payload.size());
    put(head.data(), head.size());
    put(payload.data(), payload.size());
    static constexpr std::uint8_t kZeros[kAlign] = {};
    put(kZeros, pad_of(payload.size()));
    ++n_chunks;
  };
  const Bytes header = header_bytes(f);
  put(header.data(), header.size());
  chunk("CONN", conn_payload(f));
  for (const auto& g : f.groups) chunk("QANG", group_payload(g));
  if (f.theta_bound) chunk("bnds", bound_payload(*f.theta_bound));
  if (!f.vertex_moves.empty()) chunk("pmov", moves_payload(f.vertex_moves));
  if (!f.provenance.empty()) chunk("hist", hist_payload(f.provenance));
  for (const auto& c : f.unknown_chunks) chunk(c.tag, c.payload);
  Bytes end;
  put_u32(end, crc32_of(header.data(), header.size()));
  put_u32(end, n_chunks);
  chunk("END ", end);
  out.flush();
  if (!out) throw IoError(name + ": write failed while flushing");
}

void write_compressed_field(const std::string& path, const CompressedField& field) {
  OutputFile file(path, /*binary=*/true);
  write_compressed_field(file.stream(), field, file.display_name());
  file.commit();
}

// ---------------------------------------------------------------------------------------------
// Reader: one forward pass, sizes checked before allocation, every problem names its byte.

namespace {

class CompressedReader {
public:
  CompressedReader(std::istream& in, const std::string& name) : in_(in), name_(name) {
    const auto at = in.tellg();
    base_ = at >= 0 ? static_cast<std::uint64_t>(at) : 0;
  }

  CompressedField read() {
    CompressedField f;
    const Bytes header = read_header(f);
    bool seen_conn = false, seen_hist = false, seen_bnds = false, seen_pmov = false;
    std::uint32_t n_chunks = 0;
    for (;;) {
      const std::uint64_t start = pos_;
      std::uint8_t head[kChunkHeaderSize];
      const std::size_t got = read_some(head, kChunkHeaderSize);
      if (got == 0) fail(start, fmt::format("truncated: the input ends after {} chunks without the END chunk", n_chunks));
      if (got < kChunkHeaderSize) fail(pos_, "truncated: end of input inside a chunk header");
      const std::string tag(reinterpret_cast<const char*>(head), 4);
      if (!valid_tag(tag)) fail(start, "corrupt chunk tag: not a letter and 3 printable ASCII bytes");
      const QKind kind = qkind_of(tag);
      if (kind == QKind::unknown && is_critical(tag))
        fail(start, fmt::format("unknown critical chunk {} (upper-case first letter): written by a newer writer", tag));
      if ((kind == QKind::CONN && seen_conn) || (kind == QKind::hist && seen_hist) || (kind == QKind::bnds && seen_bnds) ||
          (kind == QKind::pmov && seen_pmov))
        fail(start, fmt::format("duplicate chunk {}", tag));
      if (kind == QKind::QANG && f.groups.size() == kMaxGroups) fail(start, fmt::format("more than {} QANG chunks", kMaxGroups));
      const std::uint64_t size = get_u64(head + kOffPayloadSize);
      if (auto p = size_problem(kind, size)) fail(start + kOffPayloadSize, fmt::format("chunk {}: {}", tag, *p));
      const std::uint64_t payload_start = pos_;
      Bytes payload;
      read_payload(payload, size, tag);
      const std::uint32_t stored = get_u32(head + kOffCrc), computed = chunk_crc(tag, size, payload.data());
      if (stored != computed)
        fail(start + kOffCrc, fmt::format("chunk {}: CRC mismatch (stored {:08x}, computed {:08x}): the chunk is damaged", tag, stored, computed));
      read_pad(size, tag);
      switch (kind) {
        case QKind::CONN: decode_conn(payload, payload_start, f); seen_conn = true; break;
        case QKind::QANG: f.groups.push_back(decode_group(payload, payload_start, f.n_tets, tag)); break;
        case QKind::hist: decode_hist(payload, f); seen_hist = true; break;
        case QKind::bnds:
          f.theta_bound = get_f64(payload.data());
          if (auto p = check_theta_bound(*f.theta_bound)) fail(payload_start, "chunk bnds: " + p->text);
          seen_bnds = true;
          break;
        case QKind::pmov: decode_moves(payload, payload_start, f); seen_pmov = true; break;
        case QKind::unknown: f.unknown_chunks.push_back({tag, std::move(payload)}); break;
        case QKind::END:
          check_end(payload, payload_start, header, n_chunks);
          if (!seen_conn) fail(start, "missing required chunk CONN");
          if (auto p = groups_problem(f.groups)) fail(start, *p);
          if (!f.vertex_moves.empty() && major_ < 2) fail(start, "chunk pmov: vertex moves need format version 2.x (placement coding); this file says 1.x");
          if (!f.vertex_moves.empty() && !has_coding(f, IndexCoding::placement))
            fail(start, "chunk pmov: vertex moves need a group with coding 2 (coding 3 codes its moves in its stream)");
          return f;
      }
      ++n_chunks;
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

  Bytes read_header(CompressedField& f) {
    Bytes h(kHeaderSize);
    const std::size_t got = read_some(h.data(), kQMagic.size());
    if (got == 0) fail(0, "empty input: not a dihedra compressed angle field");
    if (!std::equal(h.begin(), h.begin() + static_cast<std::ptrdiff_t>(got), kQMagic.begin())) {
      std::string why = "not a dihedra compressed angle field: bad magic (expected 89 44 41 51 0d 0a 1a 0a)";
      if (got >= 4 && h[0] == 0x89 && h[1] == 'D' && h[2] == 'A' && h[3] == 'F') why += " - this is an uncompressed angle field (.daf): use angles-quantize --bits N to compress it";
      else if (got >= 4 && h[0] == 0x89 && h[1] == 'D' && h[2] == 'A' && h[3] == 'Q') why += " - the signature is damaged after byte 3: a text-mode (line-ending) conversion?";
      fail(0, why);
    }
    if (got < kQMagic.size() || read_some(h.data() + got, kHeaderSize - got) < kHeaderSize - got)
      fail(pos_, "truncated: end of input inside the 32-byte header");
    const std::uint16_t major = get_u16(&h[kOffMajor]), minor = get_u16(&h[kOffMinor]);
    if (major < 1 || major > kCompressedFieldMajor)
      fail(kOffMajor, fmt::format("format version {}.{} is {} this reader (1.x and {}.x)", major, minor,
                                  major > kCompressedFieldMajor ? "newer than" : "not one known to", kCompressedFieldMajor));
    major_ = major;
    if (const std::uint32_t flags = get_u32(&h[kOffFlags]); flags != 0)
      fail(kOffFlags, fmt::format("reserved flags {:#010x} are set (must be 0)", flags));
    f.n_vertices = get_u64(&h[kOffVertices]);
    f.n_tets = get_u64(&h[kOffTets]);
    if (f.n_vertices > kImplMaxCount) fail(kOffVertices, fmt::format("n_vertices {} exceeds this reader's limit {}", f.n_vertices, kImplMaxCount));
    if (f.n_tets > kImplMaxCount) fail(kOffTets, fmt::format("n_tets {} exceeds this reader's limit {}", f.n_tets, kImplMaxCount));
    return h;
  }

  static std::optional<std::string> size_problem(QKind kind, std::uint64_t size) {
    switch (kind) {
      case QKind::CONN:
        if (size < kConnHeader || size > kConnHeader + kMaxStream) return fmt::format("payload_size {} is not in [8, 8 + 2^40]", size);
        return std::nullopt;
      case QKind::QANG: {
        // Header, codebook (at most 2^16 samples), stream (the growing read bounds what a corrupt
        // size can allocate; the exact size is checked against the group's fields once read).
        const std::uint64_t most = kGroupHeader + 8 * (std::uint64_t{1} << kMaxIndexBits) + kMaxStream;
        if (size < kGroupHeader + 8 || size > most) return fmt::format("payload_size {} is not in [{}, {}]", size, kGroupHeader + 8, most);
        return std::nullopt;
      }
      case QKind::bnds:
        if (size != kBoundPayload) return fmt::format("payload_size {} is not {}", size, kBoundPayload);
        return std::nullopt;
      case QKind::pmov:
        // A count (u64) and 32-byte records; the count is checked against the size once read.
        if (size < 8 + kMoveRecord || (size - 8) % kMoveRecord != 0 || size > 8 + kMoveRecord * kImplMaxCount)
          return fmt::format("payload_size {} is not 8 + 32 x count with count in [1, {}]", size, kImplMaxCount);
        return std::nullopt;
      case QKind::hist:
        if (size > kMaxHistBytes) return fmt::format("payload_size {} exceeds the limit {} bytes", size, kMaxHistBytes);
        return std::nullopt;
      case QKind::END:
        if (size != kEndRecord) return fmt::format("payload_size {} is not {}", size, kEndRecord);
        return std::nullopt;
      case QKind::unknown:
        if (size > kMaxAncillaryBytes) return fmt::format("payload_size {} exceeds the limit {} bytes", size, kMaxAncillaryBytes);
        return std::nullopt;
    }
    return std::nullopt;
  }

  /// Grow the buffer as bytes arrive (from 1 MiB, doubling): a corrupt size fails with
  /// "truncated" at the end of the input instead of allocating what it claims.
  void read_payload(Bytes& buf, std::uint64_t size, const std::string& tag) {
    const std::uint64_t first = std::uint64_t{1} << 20;
    for (std::uint64_t have = 0; have < size;) {
      const std::uint64_t next = std::min(size, std::max(first, 2 * have));
      buf.resize(next);
      const std::size_t got = read_some(buf.data() + have, next - have);
      if (got < next - have)
        fail(pos_, fmt::format("truncated: end of input inside chunk {} ({} of {} payload bytes)", tag, have + got, size));
      have = next;
    }
  }

  void read_pad(std::uint64_t size, const std::string& tag) {
    std::uint8_t pad[kAlign];
    const std::size_t n = pad_of(size);
    const std::uint64_t start = pos_;
    if (read_some(pad, n) < n) fail(pos_, fmt::format("truncated: end of input inside the pad of chunk {}", tag));
    for (std::size_t i = 0; i < n; ++i)
      if (pad[i] != 0) fail(start + i, fmt::format("chunk {}: pad byte is {:#04x} (must be 0)", tag, pad[i]));
  }

  void check_end(const Bytes& p, std::uint64_t at, const Bytes& header, std::uint32_t n_chunks) const {
    if (get_u32(p.data()) != crc32_of(header.data(), header.size())) fail(at, "END: header CRC mismatch: the 32-byte header is damaged");
    if (const std::uint32_t said = get_u32(p.data() + 4); said != n_chunks)
      fail(at + 4, fmt::format("END: the field holds {} chunks but END counts {}: a chunk was lost or added", n_chunks, said));
  }

  void decode_conn(const Bytes& b, std::uint64_t at, CompressedField& f) const {
    f.connectivity_coding = get_u32(b.data());
    if (f.connectivity_coding != kConnectivityTetCoder1)
      fail(at, fmt::format("chunk CONN: connectivity coding {} is not one this reader knows (1)", f.connectivity_coding));
    if (const std::uint32_t r = get_u32(b.data() + 4); r != 0) fail(at + 4, fmt::format("chunk CONN: reserved field is {} (must be 0)", r));
    f.connectivity.assign(b.begin() + kConnHeader, b.end());
  }

  QuantizedAngles decode_group(const Bytes& b, std::uint64_t at, std::uint64_t n_tets, const std::string& tag) const {
    QuantizedAngles g;
    g.selection = static_cast<AngleSelection>(b[0]);
    g.bits = b[1];
    g.coding = static_cast<IndexCoding>(b[2]);
    g.context = b[3];
    if (b[4] > 1) fail(at + 4, fmt::format("chunk {}: omit_closing {} is not 0 or 1", tag, b[4]));
    g.omit_closing = b[4] == 1;
    for (int i = 5; i < 8; ++i)
      if (b[i] != 0) fail(at + i, fmt::format("chunk {}: reserved byte is {:#04x} (must be 0)", tag, b[i]));
    if (g.bits > kMaxIndexBits) fail(at + 1, fmt::format("chunk {}: bits {} exceeds {}", tag, g.bits, kMaxIndexBits));
    g.n_indices = get_u64(b.data() + 8);
    const std::uint64_t stream_size = get_u64(b.data() + 16);
    const std::uint64_t n_samples = is_placement(g.coding) ? 0 : std::uint64_t{1} << g.bits;
    const std::uint64_t want = kGroupHeader + 8 * n_samples + stream_size;
    if (stream_size > kMaxStream || want != b.size())
      fail(at + 16, fmt::format("chunk {}: payload_size {} is not 24 + 8 x 2^bits ({}) + stream_size ({}) = {}", tag, b.size(),
                                n_samples, stream_size, want));
    g.codebook.resize(n_samples);
    get_f64_array(b.data() + kGroupHeader, n_samples, g.codebook.data());
    if (is_placement(g.coding)) g.codebook = placement_codebook(g.bits);
    g.stream.assign(b.begin() + static_cast<std::ptrdiff_t>(kGroupHeader + 8 * n_samples), b.end());
    if (auto p = group_problem(g, n_tets)) fail(at + p->byte, fmt::format("chunk {}: {}", tag, p->text));
    if (is_placement(g.coding) && major_ < 2)
      fail(at + 2, fmt::format("chunk {}: coding {} (placement) needs format version 2.x; this file says 1.x", tag, b[2]));
    if (g.coding == IndexCoding::placement_compact && major_ < 3)
      fail(at + 2, fmt::format("chunk {}: coding 3 (compact placement) needs format version 3.x or later; this file says {}.x", tag, major_));
    if (g.coding == IndexCoding::placement_compact_seeds && major_ < 4)
      fail(at + 2, fmt::format("chunk {}: coding 4 (compact placement and seeds) needs format version 4.x; this file says {}.x", tag, major_));
    return g;
  }

  void decode_moves(const Bytes& b, std::uint64_t at, CompressedField& f) const {
    const std::uint64_t count = get_u64(b.data());
    if (count != (b.size() - 8) / kMoveRecord)
      fail(at, fmt::format("chunk pmov: count {} does not match payload_size {} (8 + 32 x count)", count, b.size()));
    f.vertex_moves.resize(count);
    for (std::uint64_t i = 0; i < count; ++i) {
      const std::uint8_t* r = b.data() + 8 + kMoveRecord * i;
      f.vertex_moves[i].vertex = get_u64(r);
      get_f64_array(r + 8, 3, f.vertex_moves[i].position.data());
    }
    if (auto p = moves_problem(f.vertex_moves, f.n_vertices)) fail(at + p->byte, "chunk pmov: " + p->text);
  }

  static void decode_hist(const Bytes& b, CompressedField& f) {
    std::string line;
    for (std::uint8_t c : b) {
      if (c == '\n') f.provenance.push_back(std::exchange(line, {}));
      else line.push_back(static_cast<char>(c));
    }
    f.provenance.push_back(std::move(line));
  }

  std::istream& in_;
  const std::string& name_;
  std::uint64_t base_ = 0, pos_ = 0;
  std::uint16_t major_ = 1;
};

} // namespace

std::vector<double> placement_codebook(int bits) {
  const std::size_t n = std::size_t{1} << bits;
  std::vector<double> samples(n);
  for (std::size_t i = 0; i < n; ++i) samples[i] = (static_cast<double>(i) + 0.5) * std::numbers::pi / static_cast<double>(n);
  return samples;
}

std::uint16_t required_major(const CompressedField& f) {
  if (has_coding(f, IndexCoding::placement_compact_seeds)) return 4;
  return has_coding(f, IndexCoding::placement_compact) ? 3 : has_coding(f, IndexCoding::placement) ? 2 : 1;
}

std::uint16_t required_minor(const CompressedField& f) {
  if (required_major(f) >= 3) return 0;  // bnds and pmov predate 3.0
  return !f.vertex_moves.empty() ? 2 : f.theta_bound ? 1 : 0;
}

CompressedField read_compressed_field(std::istream& in, const std::string& name) { return CompressedReader(in, name).read(); }

CompressedField read_compressed_field(const std::string& path) {
  InputFile file(path);
  return read_compressed_field(file.stream(), file.display_name());
}

} // namespace dihedra::format
