// SPDX-License-Identifier: GPL-3.0-or-later
// Private to formats/: one cursor over a whole file held in memory, shared by every mesh and
// surface reader. It hands out lines, blank-separated tokens or little-endian binary items,
// and every error it raises names the file and the line (text) or byte offset (binary).
// Numbers are parsed with std::from_chars (no locale, no iostream), which keeps a 114k-tet
// Medit file well under a second.
#pragma once
#include <dihedra/core/errors.hpp>

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <climits>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <istream>
#include <string>
#include <string_view>
#include <vector>

namespace dihedra::format::detail {

/// The comment character of the Medit and TetGen text formats.
inline constexpr char kHashComment = '#';

/// Everything a stream holds (readers parse a buffer, never the stream). @throw IoError
inline std::string slurp(std::istream& in, const std::string& name) {
  std::string data;
  std::vector<char> chunk(1 << 16);
  while (in) {
    in.read(chunk.data(), static_cast<std::streamsize>(chunk.size()));
    data.append(chunk.data(), static_cast<size_t>(in.gcount()));
  }
  if (in.bad()) throw IoError(name + ": read failed");
  return data;
}

inline bool is_blank(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\f' || c == '\v'; }

/// ASCII case-insensitive equality (Medit keywords, VTK keywords, OFF/STL headers).
inline bool iequals(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;
  for (size_t i = 0; i < a.size(); ++i)
    if (std::tolower(static_cast<unsigned char>(a[i])) != std::tolower(static_cast<unsigned char>(b[i]))) return false;
  return true;
}

inline std::string_view trim(std::string_view s) {
  while (!s.empty() && is_blank(s.front())) s.remove_prefix(1);
  while (!s.empty() && is_blank(s.back())) s.remove_suffix(1);
  return s;
}

/// `line` without the comment that starts at the first `comment` character ('\0': none).
inline std::string_view strip_comment(std::string_view line, char comment) {
  if (comment == '\0') return line;
  const auto at = line.find(comment);
  return at == std::string_view::npos ? line : line.substr(0, at);
}

/// File text quoted in a message: at most 40 characters, non-printable bytes as '?'
/// (a binary file read as text must not spill garbage into a terminal).
inline std::string shown(std::string_view text) {
  std::string out(text.substr(0, 40));
  for (char& c : out)
    if (static_cast<unsigned char>(c) < 0x20 || static_cast<unsigned char>(c) >= 0x7f) c = '?';
  if (text.size() > 40) out += "...";
  return out;
}

/// Whole-token number parsing: true only if all of `tok` is the number ("1e5x" is not).
/// A leading '+' is accepted (from_chars refuses it, C and Fortran writers emit it).
template <class T>
bool parse_number(std::string_view tok, T& value) {
  if (tok.size() > 1 && tok.front() == '+' && tok[1] != '-') tok.remove_prefix(1);
  const char* end = tok.data() + tok.size();
  const auto [ptr, ec] = std::from_chars(tok.data(), end, value);
  return ec == std::errc() && ptr == end && !tok.empty();
}

/// The blank-separated fields of one line, in a vector reused from line to line.
class Fields {
public:
  size_t split(std::string_view line) {
    fields_.clear();
    size_t i = 0;
    while (i < line.size()) {
      while (i < line.size() && is_blank(line[i])) ++i;
      const size_t start = i;
      while (i < line.size() && !is_blank(line[i])) ++i;
      if (i > start) fields_.push_back(line.substr(start, i - start));
    }
    return fields_.size();
  }
  size_t size() const { return fields_.size(); }
  bool empty() const { return fields_.empty(); }
  std::string_view operator[](size_t i) const { return fields_[i]; }
private:
  std::vector<std::string_view> fields_;
};

/// A cursor over the bytes of one file. Text readers use next_line/next_token (errors then say
/// "line N"); binary readers call report_bytes(true) and read_binary (errors say "byte offset N").
class Scanner {
public:
  Scanner(std::string_view data, std::string name) : data_(data), name_(std::move(name)) {}

  const std::string& name() const { return name_; }
  std::string_view data() const { return data_; }
  size_t offset() const { return pos_; }
  size_t remaining() const { return data_.size() - pos_; }
  bool at_end() const { return pos_ >= data_.size(); }
  size_t line() const { return line_; }

  /// The next line without its end-of-line characters; false at the end of the data.
  bool next_line(std::string_view& out) {
    if (pos_ >= data_.size()) return false;
    const char* begin = data_.data() + pos_;
    const void* nl = std::memchr(begin, '\n', data_.size() - pos_);
    const size_t len = nl ? static_cast<size_t>(static_cast<const char*>(nl) - begin) : data_.size() - pos_;
    out = std::string_view(begin, len);
    if (!out.empty() && out.back() == '\r') out.remove_suffix(1);
    mark_ = pos_;
    line_ = pos_line_;
    pos_ += len + (nl ? 1 : 0);
    if (nl) ++pos_line_;
    return true;
  }

  /// The next line that is not blank once the comment (from `comment` on) is removed; the
  /// result has the comment stripped. False at the end of the data.
  bool next_content_line(std::string_view& out, char comment) {
    std::string_view raw;
    while (next_line(raw)) {
      out = trim(strip_comment(raw, comment));
      if (!out.empty()) return true;
    }
    return false;
  }

  /// Split the next content line into `fields`; false at the end of the data.
  bool next_fields(Fields& fields, char comment) {
    std::string_view text;
    if (!next_content_line(text, comment)) return false;
    fields.split(text);
    return true;
  }

  /// The next blank-separated token, crossing lines; false at the end of the data.
  bool next_token(std::string_view& out) {
    while (pos_ < data_.size() && is_blank(data_[pos_])) {
      if (data_[pos_] == '\n') ++pos_line_;
      ++pos_;
    }
    if (pos_ >= data_.size()) return false;
    const size_t start = pos_;
    while (pos_ < data_.size() && !is_blank(data_[pos_])) ++pos_;
    out = data_.substr(start, pos_ - start);
    mark_ = start;
    line_ = pos_line_;
    return true;
  }

  /// Like next_token, but running out of data is an error saying what was expected.
  std::string_view expect_token(std::string_view what) {
    std::string_view tok;
    if (!next_token(tok)) fail("unexpected end of file: expected {}", what);
    return tok;
  }

  /// Move past the next occurrence of `marker`, counting lines; false (and no move) if absent.
  bool skip_past(std::string_view marker) {
    const size_t at = data_.find(marker, pos_);
    if (at == std::string_view::npos) return false;
    const size_t end = at + marker.size();
    pos_line_ += static_cast<size_t>(std::count(data_.begin() + static_cast<std::ptrdiff_t>(pos_),
                                                data_.begin() + static_cast<std::ptrdiff_t>(end), '\n'));
    mark_ = at;
    line_ = pos_line_;
    pos_ = end;
    return true;
  }

  /// From now on errors give byte offsets (line numbers mean nothing inside binary data).
  void report_bytes(bool on) { bytes_ = on; }

  /// Copy `n` raw bytes, failing with the offset when the data ends first.
  void read_bytes(void* dst, size_t n, std::string_view what) {
    mark_ = pos_;
    if (n > remaining())
      fail("truncated: {} needs {} bytes but only {} remain", what, n, remaining());
    std::memcpy(dst, data_.data() + pos_, n);
    pos_ += n;
  }

  /// One value in host byte order (Gmsh binary is in the writer's native order and carries a
  /// marker that the reader checks; binary STL is little endian, asserted in its reader).
  template <class T>
  T read_binary(std::string_view what) {
    T value;
    read_bytes(&value, sizeof(T), what);
    return value;
  }

  void skip_bytes(uint64_t n, std::string_view what) {
    mark_ = pos_;
    if (n > remaining()) fail("truncated: {} needs {} bytes but only {} remain", what, n, remaining());
    pos_ += static_cast<size_t>(n);
  }

  /// "line 12" or "byte offset 4711": where the last item read starts.
  std::string where() const {
    return bytes_ ? fmt::format("byte offset {}", mark_) : fmt::format("line {}", line_);
  }

  /// Throw FormatError "<file>: <where>: <problem>".
  template <class... Args>
  [[noreturn]] void fail(fmt::format_string<Args...> format, Args&&... args) const {
    throw FormatError(fmt::format("{}: {}: {}", name_, where(), fmt::format(format, std::forward<Args>(args)...)));
  }

  /// A number token as a finite coordinate; `what` names it in the message.
  double coordinate(std::string_view tok, std::string_view what) const {
    std::string_view t = tok;
    if (t.size() > 1 && t.front() == '+' && t[1] != '-') t.remove_prefix(1);
    double v = 0;
    const char* end = t.data() + t.size();
    const auto [ptr, ec] = std::from_chars(t.data(), end, v);
    if (ec == std::errc::result_out_of_range && ptr == end) fail("'{}' is not a representable number ({})", shown(tok), what);
    if (ec != std::errc() || ptr != end || t.empty()) fail("expected a number for {}, got '{}'", what, shown(tok));
    if (!std::isfinite(v)) fail("non-finite coordinate '{}' ({})", shown(tok), what);
    return v;
  }

  /// An integer token (indices, tags, refs, element types).
  long long integer(std::string_view tok, std::string_view what) const {
    long long v;
    if (!parse_number(tok, v)) fail("expected an integer for {}, got '{}'", what, shown(tok));
    return v;
  }

  /// A count read from the file, checked before anything is allocated: at most INT_MAX (the
  /// index type) and no more items than the remaining bytes can hold at `min_bytes_each`.
  /// Binary readers pass the exact record size. Text readers pass the number of numbers per
  /// record: half the true minimum (a number and its separator take 2 bytes), so that a file
  /// with one short line still reaches its precise message, while 10^15 never reaches resize.
  size_t count(uint64_t n, size_t min_bytes_each, std::string_view what) const {
    if (n > static_cast<uint64_t>(INT_MAX)) fail("{} count {} is beyond the supported {}", what, n, INT_MAX);
    if (min_bytes_each > 0 && n > remaining() / min_bytes_each)
      fail("{} count {} cannot fit in the {} bytes left (truncated file or corrupt count)", what, n, remaining());
    return static_cast<size_t>(n);
  }
  size_t count(std::string_view tok, size_t min_bytes_each, std::string_view what) const {
    uint64_t n;
    if (!parse_number(tok, n)) fail("expected a non-negative {} count, got '{}'", what, shown(tok));
    return count(n, min_bytes_each, what);
  }

  /// A vertex reference `value` numbered from `base` as a 0-based index below `n`; errors
  /// name the element as "<element> <number>".
  int index(long long value, long long base, size_t n, std::string_view element, long long number) const {
    const long long i = value - base;
    if (n == 0) fail("{} {}: vertex index {} but no vertices are defined", element, number, value);
    if (i < 0 || i >= static_cast<long long>(n))
      fail("{} {}: vertex index {} out of range {}..{}", element, number, value, base, base + static_cast<long long>(n) - 1);
    return static_cast<int>(i);
  }

private:
  std::string_view data_;
  std::string name_;
  size_t pos_ = 0;
  size_t mark_ = 0;
  size_t line_ = 1;
  size_t pos_line_ = 1;
  bool bytes_ = false;
};

} // namespace dihedra::format::detail
