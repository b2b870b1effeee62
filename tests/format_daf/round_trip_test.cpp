// SPDX-License-Identifier: GPL-3.0-or-later
// Round trips: every chunk bit for bit, any chunk order, streams of several fields, pipes
// that cannot seek, the path overloads and a million tets.
#include "daf_test_util.hpp"

#include <dihedra/core/errors.hpp>
#include <dihedra/format/angle_field.hpp>

#include <doctest/doctest.h>
#include <test_support.hpp>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <random>
#include <sstream>

using namespace dihedra;
using namespace dihedra::test::daf;

namespace {

/// A stream buffer like a pipe: no seeking, and reads come in pieces of `piece` bytes.
class PipeBuf : public std::streambuf {
public:
  PipeBuf(const Bytes& data, std::size_t piece) : data_(data), piece_(piece) {}
protected:
  int_type underflow() override {
    if (at_ >= data_.size()) return traits_type::eof();
    const std::size_t n = std::min(piece_, data_.size() - at_);
    buf_.assign(data_.begin() + static_cast<std::ptrdiff_t>(at_), data_.begin() + static_cast<std::ptrdiff_t>(at_ + n));
    at_ += n;
    setg(buf_.data(), buf_.data(), buf_.data() + n);
    return traits_type::to_int_type(buf_[0]);
  }
  pos_type seekoff(off_type, std::ios_base::seekdir, std::ios_base::openmode) override { return pos_type(off_type(-1)); }
  pos_type seekpos(pos_type, std::ios_base::openmode) override { return pos_type(off_type(-1)); }
private:
  const Bytes& data_;
  std::size_t piece_, at_ = 0;
  std::vector<char> buf_;
};

} // namespace

TEST_CASE("format_daf: round trip keeps every chunk bit for bit") {
  const AngleField f = full_field();
  const Bytes bytes = to_bytes(f);
  const AngleField g = from_bytes(bytes);
  require_identical(f, g);
  // Unknown ancillary chunks come back, and writing again gives the same bytes.
  REQUIRE(g.unknown_chunks.size() == 2);
  CHECK(g.unknown_chunks[1].tag == "xtra");
  CHECK(to_bytes(g) == bytes);
}

TEST_CASE("format_daf: a max angle (amax) round trips as version 1.2") {
  AngleField f = full_field();
  f.similarity.reset();
  const Bytes plain = to_bytes(f);
  CHECK(plain[10] == 0);  // minor (u16 LE at offset 10): 1.0 without simt and max angle
  f.max_angle = 2.54;
  const Bytes bytes = to_bytes(f);
  CHECK(bytes[10] == 2);
  CHECK(bytes.size() == plain.size() + 16 + 8);  // chunk header and an f64
  const AngleField g = from_bytes(bytes);
  require_identical(f, g);
  CHECK(*g.max_angle == 2.54);
  CHECK(encode(stream_of(f)) == bytes);  // the spec-only encoder agrees
}

TEST_CASE("format_daf: writer emits the spec chunk order") {
  std::vector<std::string> tags;
  for (const auto& [tag, where] : chunk_map(to_bytes(full_field()))) tags.push_back(tag);
  CHECK(tags == std::vector<std::string>{"TETS", "ANGL", "vpos", "ESUM", "CANG", "BNDS", "FIXV", "PLAB", "hist", "simt",
                                         "zzzz", "xtra", "END "});
  // Bytes of the independent encoder (spec only) equal the writer's bytes.
  CHECK(encode(stream_of(full_field())) == to_bytes(full_field()));
}

TEST_CASE("format_daf: minimal fields round trip") {
  AngleField empty;  // zero tets, zero vertices: TETS and ANGL present with empty payloads
  require_identical(empty, from_bytes(to_bytes(empty)));
  CHECK(to_bytes(empty).size() == 32 + 16 + 16 + 16 + 8);

  AngleField one = one_tet_field();
  one.positions.reset();
  one.provenance = {""};  // one empty line: a hist chunk with an empty payload
  const AngleField back = from_bytes(to_bytes(one));
  require_identical(one, back);
  CHECK(back.provenance.size() == 1);
  one.provenance.clear();  // no line: no hist chunk at all
  CHECK(from_bytes(to_bytes(one)).provenance.empty());
}

TEST_CASE("format_daf: reader accepts any chunk order") {
  const AngleField f = full_field();
  Stream s = stream_of(f);
  std::mt19937 rng(7);
  for (int trial = 0; trial < 20; ++trial) {
    std::shuffle(s.chunks.begin(), s.chunks.end(), rng);
    AngleField g = from_bytes(encode(s));
    // Unknown chunks keep their relative order only.
    std::vector<std::string> order;
    for (const auto& c : s.chunks)
      if (c.tag == "zzzz" || c.tag == "xtra") order.push_back(c.tag);
    REQUIRE(g.unknown_chunks.size() == 2);
    CHECK(g.unknown_chunks[0].tag == order[0]);
    if (g.unknown_chunks[0].tag != "zzzz") std::swap(g.unknown_chunks[0], g.unknown_chunks[1]);
    require_identical(f, g);
  }
}

TEST_CASE("format_daf: a newer minor version is read") {
  Stream s = stream_of(one_tet_field());
  s.minor = 7;
  s.chunks.push_back({"newc", Bytes{9, 9}});  // the ancillary chunk that minor added
  const AngleField g = from_bytes(encode(s));
  REQUIRE(g.unknown_chunks.size() == 1);
  CHECK(g.unknown_chunks[0].payload == Bytes{9, 9});
}

TEST_CASE("format_daf: two fields back to back in one stream both read") {
  AngleField a = one_tet_field(), b = full_field();
  std::stringstream pipe;
  format::write_angle_field(pipe, a, "pipe");
  format::write_angle_field(pipe, b, "pipe");
  require_identical(a, format::read_angle_field(pipe, "pipe"));
  CHECK(format::has_another_field(pipe));
  require_identical(b, format::read_angle_field(pipe, "pipe"));
  CHECK_FALSE(format::has_another_field(pipe));
}

TEST_CASE("format_daf: reader never seeks and takes short reads") {
  Bytes stream = to_bytes(one_tet_field());
  const Bytes second = to_bytes(full_field());
  stream.insert(stream.end(), second.begin(), second.end());
  for (std::size_t piece : {1, 3, 7, 4096}) {
    PipeBuf buf(stream, piece);
    std::istream in(&buf);
    require_identical(one_tet_field(), format::read_angle_field(in, "<stdin>"));
    REQUIRE(format::has_another_field(in));
    require_identical(full_field(), format::read_angle_field(in, "<stdin>"));
    CHECK_FALSE(format::has_another_field(in));
  }
  // Without tellg, offsets count from the start of the field being read.
  Bytes bad = to_bytes(one_tet_field());
  bad.insert(bad.end(), {'j', 'u', 'n', 'k', 'j', 'u', 'n', 'k'});
  PipeBuf buf(bad, 5);
  std::istream in(&buf);
  (void)format::read_angle_field(in, "<stdin>");
  try {
    (void)format::read_angle_field(in, "<stdin>");
    FAIL("junk after a field was read");
  } catch (const FormatError& e) {
    CHECK(std::string(e.what()).rfind("<stdin>: byte 0: not a dihedra angle field", 0) == 0);
  }
}

TEST_CASE("format_daf: path overloads write through a temporary and read back") {
  namespace fs = std::filesystem;
  const std::string dir = dihedra::test::temp_dir();
  const std::string path = dir + "/f.daf";
  format::write_angle_field(path, full_field());
  require_identical(full_field(), format::read_angle_field(path));
  CHECK(std::distance(fs::directory_iterator(dir), fs::directory_iterator{}) == 1);  // no temp left

  AngleField broken = full_field();
  broken.tets(0, 0) = 99;
  CHECK_THROWS_AS(format::write_angle_field(dir + "/broken.daf", broken), InvalidInput);
  CHECK_FALSE(fs::exists(dir + "/broken.daf"));
  CHECK(std::distance(fs::directory_iterator(dir), fs::directory_iterator{}) == 1);

  CHECK_THROWS_AS(format::write_angle_field(dir + "/no/such/dir/f.daf", full_field()), IoError);
  CHECK_THROWS_AS((void)format::read_angle_field(dir + "/missing.daf"), IoError);
  try {
    (void)format::read_angle_field(dir + "/missing.daf");
  } catch (const IoError& e) {
    CHECK(std::string(e.what()).find("missing.daf") != std::string::npos);
  }
}

TEST_CASE("format_daf: a failing output stream raises IoError") {
  // A buffer that accepts 100 bytes then refuses, like a full disk.
  struct FullDisk : std::streambuf {
    std::size_t room = 100;
    int_type overflow(int_type c) override {
      if (room == 0) return traits_type::eof();
      --room;
      return c;
    }
    std::streamsize xsputn(const char*, std::streamsize n) override {
      const auto k = std::min<std::streamsize>(n, static_cast<std::streamsize>(room));
      room -= static_cast<std::size_t>(k);
      return k;
    }
  } disk;
  std::ostream out(&disk);
  try {
    format::write_angle_field(out, full_field(), "full.daf");
    FAIL("write to a full disk succeeded");
  } catch (const IoError& e) {
    CHECK(std::string(e.what()).rfind("full.daf: write failed", 0) == 0);
  }
}

TEST_CASE("format_daf: one million tets read and write quickly") {
  const int n_tets = 1'000'000, n_vertices = 200'000;
  AngleField f;
  f.n_vertices = n_vertices;
  f.tets.resize(n_tets, 4);
  f.angles.resize(n_tets, 6);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> angle(0.0, 3.14159);
  for (int t = 0; t < n_tets; ++t) {
    for (int k = 0; k < 4; ++k) f.tets(t, k) = (t + k * 7) % n_vertices;
    for (int c = 0; c < 6; ++c) f.angles(t, c) = angle(rng);
  }
  f.positions = Positions::Random(n_vertices, 3);
  using clock = std::chrono::steady_clock;
  const std::string path = dihedra::test::temp_dir() + "/big.daf";
  const auto t0 = clock::now();
  format::write_angle_field(path, f);
  const auto t1 = clock::now();
  const AngleField g = format::read_angle_field(path);
  const auto t2 = clock::now();
  require_identical(f, g);
  const double write_s = std::chrono::duration<double>(t1 - t0).count();
  const double read_s = std::chrono::duration<double>(t2 - t1).count();
  MESSAGE("1M tets, " << std::filesystem::file_size(path) / 1e6 << " MB file: write " << write_s << " s, read " << read_s << " s");
  // Generous bounds (shared 2-core machine, any build type); Release is far below.
  CHECK(write_s < 5.0);
  CHECK(read_s < 5.0);
}
