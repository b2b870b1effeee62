// SPDX-License-Identifier: GPL-3.0-or-later
// Annotated hexdump of .daf bytes: one line per field or value (offset, up to 16 bytes,
// meaning). It produces formats/examples/one_tet.hexdump.txt and the spec's example, so
// the text a reader sees in the spec is what the code does. Diagnostic: never throws,
// stops at the first structural problem with a "!! ..." line.
#pragma once
#include "daf_layout.hpp"

#include <dihedra/core/local_edges.hpp>

#include <algorithm>
#include <string>

#include <fmt/format.h>

namespace dihedra::format::detail {

class Hexdump {
public:
  Hexdump(const std::uint8_t* bytes, std::size_t size, std::size_t max_records)
      : b_(bytes), n_(size), max_records_(max_records) {}

  std::string run() {
    out_ = fmt::format("{:<8}  {:<47}  {}\n", "offset", "bytes", "meaning");
    for (int field = 0; pos_ < n_; ++field) {
      if (field) out_ += "\n";
      if (!dump_field()) break;
    }
    return out_;
  }

private:
  // --- output primitives ---
  void line(std::size_t k, const std::string& note) {
    std::string hex;
    for (std::size_t i = 0; i < k; ++i) hex += fmt::format("{}{:02x}", i ? " " : "", b_[pos_ + i]);
    out_ += fmt::format("{:08x}  {:<47}  {}\n", pos_, hex, note);
    pos_ += k;
  }
  void problem(const std::string& what) { out_ += fmt::format("!! byte {}: {}\n", pos_, what); }
  bool have(std::uint64_t k, const std::string& what) {
    if (n_ - pos_ >= k) return true;
    problem(fmt::format("truncated: {} needs {} bytes, {} left", what, k, n_ - pos_));
    return false;
  }
  std::uint32_t u32(std::size_t at = 0) const { return get_u32(b_ + pos_ + at); }
  std::uint64_t u64() const { return get_u64(b_ + pos_); }
  double f64() const { return get_f64(b_ + pos_); }
  /// A run of raw bytes, 16 per line.
  void raw(std::uint64_t k, const std::string& note) {
    while (k > 0) {
      const std::size_t piece = k < 16 ? k : 16;
      line(piece, note);
      k -= piece;
    }
  }

  // --- structure ---
  bool dump_field() {
    if (!have(kHeaderSize, "the header")) return false;
    const bool magic_ok = std::equal(kMagic.begin(), kMagic.end(), b_ + pos_);
    line(8, magic_ok ? "magic \"\\x89DAF\\r\\n\\x1a\\n\"" : "magic: WRONG, not a dihedra angle field");
    if (!magic_ok) return false;
    header_crc_ = crc32_of(b_ + pos_ - 8, kHeaderSize);
    line(2, fmt::format("major = {}", get_u16(b_ + pos_)));
    line(2, fmt::format("minor = {}", get_u16(b_ + pos_)));
    line(4, fmt::format("flags = {:#010x}", u32()));
    line(8, fmt::format("n_vertices = {}", u64()));
    line(8, fmt::format("n_tets = {}", u64()));
    for (std::uint32_t chunks = 0;; ++chunks) {
      if (!have(kChunkHeaderSize, "a chunk header")) return false;
      const std::string tag(reinterpret_cast<const char*>(b_ + pos_), 4);
      if (!valid_tag(tag)) {
        problem("corrupt chunk tag");
        return false;
      }
      const Kind kind = kind_of(tag);
      const std::uint64_t size = get_u64(b_ + pos_ + kOffPayloadSize);
      const std::uint32_t stored = get_u32(b_ + pos_ + kOffCrc);
      const std::uint64_t left = n_ - pos_ - kChunkHeaderSize;
      if (size > left || left - size < pad_of(size)) {  // not size + pad > left: a size near 2^64 wraps
        problem(fmt::format("truncated: chunk {} claims {} payload bytes, {} left", tag, size, left));
        return false;
      }
      const std::uint32_t computed = chunk_crc(tag, size, b_ + pos_ + kChunkHeaderSize);
      line(4, fmt::format("chunk \"{}\" ({}): {}", tag, is_critical(tag) ? "critical" : "ancillary", purpose(kind)));
      line(4, stored == computed ? fmt::format("crc32 = {:08x} (of tag, size, payload)", stored)
                                 : fmt::format("crc32 = {:08x} MISMATCH, computed {:08x}", stored, computed));
      line(8, fmt::format("payload_size = {}", size));
      const std::size_t end = pos_ + size;
      payload(kind, size, chunks);
      if (pos_ < end) raw(end - pos_, "payload (not a whole record)");
      if (const auto pad = pad_of(size)) {
        const bool zero = std::all_of(b_ + pos_, b_ + pos_ + pad, [](std::uint8_t c) { return c == 0; });
        line(pad, zero ? fmt::format("pad to 8 ({} zero bytes)", pad) : "pad: NONZERO (must be 0)");
      }
      if (kind == Kind::END) return true;
    }
  }

  static const char* purpose(Kind kind) {
    switch (kind) {
      case Kind::TETS: return "tet vertex ids";
      case Kind::ANGL: return "dihedral angles";
      case Kind::vpos: return "source positions";
      case Kind::ESUM: return "prescribed edge angle sums";
      case Kind::CANG: return "prescribed corner angles";
      case Kind::BNDS: return "angle lower bound";
      case Kind::FIXV: return "fixed vertices";
      case Kind::PLAB: return "polycube face labels";
      case Kind::hist: return "provenance";
      case Kind::simt: return "similarity after reconstruction";
      case Kind::amax: return "angle upper bound";
      case Kind::END: return "end of field";
      case Kind::unknown: return "unknown, carried through";
    }
    return "";
  }

  /// Records of a list chunk, stopping after max_records_ with a summary line.
  template <class Dump>
  void records(std::uint64_t size, std::uint64_t rec, Dump dump) {
    const std::uint64_t n = size / rec;
    for (std::uint64_t r = 0; r < n; ++r) {
      if (r == max_records_) {
        out_ += fmt::format("{:08x}  {:<47}  ... {} more records ({} bytes)\n", pos_, "", n - r, (n - r) * rec);
        pos_ += (n - r) * rec;
        return;
      }
      dump(r);
    }
  }

  void payload(Kind kind, std::uint64_t size, std::uint32_t chunks) {
    static constexpr const char* kLabels[6] = {"+X", "-X", "+Y", "-Y", "+Z", "-Z"};
    switch (kind) {
      case Kind::TETS:
        records(size, kTetRecord, [&](std::uint64_t t) {
          line(16, fmt::format("tet {}: vertices {} {} {} {}", t, u32(0), u32(4), u32(8), u32(12)));
        });
        break;
      case Kind::ANGL:
        records(size, kAngleRecord, [&](std::uint64_t t) {
          for (int c = 0; c < 6; ++c)
            line(8, fmt::format("tet {} theta_{}{} (edge {}-{}) = {}", t, kFacePair[c][0], kFacePair[c][1],
                                kEdgeVertices[c][0], kEdgeVertices[c][1], f64()));
        });
        break;
      case Kind::vpos:
        records(size, kPositionRecord, [&](std::uint64_t v) {
          for (int k = 0; k < 3; ++k) line(8, fmt::format("vertex {} {} = {}", v, "xyz"[k], f64()));
        });
        break;
      case Kind::ESUM:
        records(size, kEdgeSumRecord, [&](std::uint64_t r) {
          line(8, fmt::format("edge sum {}: a = {}, b = {}", r, u32(0), u32(4)));
          line(8, fmt::format("edge sum {}: value = {}", r, f64()));
        });
        break;
      case Kind::CANG:
        records(size, kCornerAngleRecord, [&](std::uint64_t r) {
          line(16, fmt::format("corner angle {}: a b c = {} {} {}, zero = {}", r, u32(0), u32(4), u32(8), u32(12)));
          line(8, fmt::format("corner angle {}: value = {}", r, f64()));
        });
        break;
      case Kind::BNDS:
        records(size, kBoundRecord, [&](std::uint64_t) { line(8, fmt::format("theta_b = {}", f64())); });
        break;
      case Kind::FIXV:
        records(size, kFixedVertexRecord, [&](std::uint64_t r) {
          line(8, fmt::format("fixed vertex {}: vertex = {}, zero = {}", r, u32(0), u32(4)));
          for (int k = 0; k < 3; ++k) line(8, fmt::format("fixed vertex {}: {} = {}", r, "xyz"[k], f64()));
        });
        break;
      case Kind::PLAB:
        records(size, kFaceLabelRecord, [&](std::uint64_t r) {
          const std::uint32_t l = u32(12);
          line(16, fmt::format("face label {}: a b c = {} {} {}, label = {} ({})", r, u32(0), u32(4), u32(8), l,
                               l < 6 ? kLabels[l] : "INVALID"));
        });
        break;
      case Kind::hist:
        while (size > 0) {
          const std::size_t piece = size < 16 ? size : 16;
          line(piece, "text \"" + escaped(piece) + "\"");
          size -= piece;
        }
        break;
      case Kind::simt: similarity(size); break;
      case Kind::amax:
        records(size, kMaxAngleRecord, [&](std::uint64_t) { line(8, fmt::format("max angle = {}", f64())); });
        break;
      case Kind::END:
        if (size != kEndRecord) return;
        line(4, fmt::format("header crc32 = {:08x} ({})", u32(), u32() == header_crc_ ? "ok" : "MISMATCH"));
        line(4, fmt::format("chunks before END = {} ({})", u32(), u32() == chunks ? "ok" : "MISMATCH"));
        break;
      case Kind::unknown: raw(size, "payload"); break;
    }
  }

  /// simt: the fixed part, the weights, the reference positions (as records); a payload whose
  /// size disagrees with its counts is left to the caller's raw dump.
  void similarity(std::uint64_t size) {
    if (size < kSimilarityFixed) return;
    const std::uint32_t n = u32(0), flags = u32(kOffSimilarityFlags);
    line(4, fmt::format("n_weights = {}", n));
    line(4, fmt::format("flags = {:#010x}{}", flags, flags & kSimilarityHasReference ? " (reference positions)" : ""));
    for (int k = 0; k < 3; ++k) line(8, fmt::format("centroid {} = {}", "xyz"[k], f64()));
    line(8, fmt::format("volume = {}", f64()));
    const std::uint64_t rest = size - kSimilarityFixed;
    if (8u * std::uint64_t{n} > rest) return;
    for (std::uint32_t i = 0; i < n; ++i) line(8, fmt::format("weight {} = {}", i, f64()));
    const std::uint64_t positions = rest - 8u * n;
    if (!(flags & kSimilarityHasReference) || positions % kPositionRecord != 0) return;
    records(positions, kPositionRecord, [&](std::uint64_t v) {
      for (int k = 0; k < 3; ++k) line(8, fmt::format("reference {} {} = {}", v, "xyz"[k], f64()));
    });
  }

  std::string escaped(std::size_t k) const {
    std::string s;
    for (std::size_t i = 0; i < k; ++i) {
      const std::uint8_t c = b_[pos_ + i];
      if (c == '\n') s += "\\n";
      else if (c == '"' || c == '\\') s += std::string("\\") + static_cast<char>(c);
      else if (c < 0x20 || c >= 0x7F) s += fmt::format("\\x{:02x}", c);
      else s += static_cast<char>(c);
    }
    return s;
  }

  const std::uint8_t* b_;
  std::size_t n_, pos_ = 0, max_records_;
  std::uint32_t header_crc_ = 0;
  std::string out_;
};

} // namespace dihedra::format::detail
