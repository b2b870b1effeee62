// SPDX-License-Identifier: GPL-3.0-or-later
#include "test_support.hpp"

#include <dihedra/core/errors.hpp>
#include <dihedra/core/file_io.hpp>

#include <doctest/doctest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

using namespace dihedra;
namespace fs = std::filesystem;

namespace {
std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}
size_t files_in(const std::string& dir) { return static_cast<size_t>(std::distance(fs::directory_iterator(dir), fs::directory_iterator{})); }
} // namespace

TEST_CASE("file io: an output appears only on commit") {
  const std::string dir = test::temp_dir();
  const std::string path = dir + "/out.txt";
  {
    OutputFile out(path, false);
    out.stream() << "hello";
    CHECK_FALSE(fs::exists(path));
    out.commit();
  }
  CHECK(slurp(path) == "hello");
  CHECK(files_in(dir) == 1);  // no temporary left behind
}

TEST_CASE("file io: an abandoned output leaves the old file untouched and no temporary") {
  const std::string dir = test::temp_dir();
  const std::string path = dir + "/out.txt";
  { std::ofstream(path) << "old"; }
  {
    OutputFile out(path, false);
    out.stream() << "partial";
    // destroyed without commit, as when a stage fails half way
  }
  CHECK(slurp(path) == "old");
  CHECK(files_in(dir) == 1);
}

TEST_CASE("file io: a missing folder or a full disk is an IoError naming the file") {
  CHECK_THROWS_AS(OutputFile("/nonexistent-dihedra-dir/x.daf", true), IoError);
  try {
    OutputFile("/nonexistent-dihedra-dir/x.daf", true);
  } catch (const IoError& e) {
    CHECK(std::string(e.what()).find("/nonexistent-dihedra-dir/x.daf") != std::string::npos);
  }
  CHECK_THROWS_AS(InputFile("/nonexistent-dihedra-dir/in.mesh"), IoError);
}

TEST_CASE("file io: extension_of is lower case and ignores dots in folders") {
  CHECK(extension_of("a/b.c/mesh.MSH") == ".msh");
  CHECK(extension_of("a/b.c/mesh") == "");
  CHECK(extension_of("x.tar.gz") == ".gz");
  CHECK(extension_of("-") == "");
}

TEST_CASE("file io: devices are written in place and a full disk fails on commit") {
  {
    OutputFile out("/dev/null", true);
    out.stream() << "discarded";
    out.commit();
  }
  CHECK(fs::is_character_file("/dev/null"));  // not replaced by a regular file
  if (fs::exists("/dev/full")) {
    OutputFile out("/dev/full", true);
    out.stream() << std::string(1 << 16, 'x');
    CHECK_THROWS_AS(out.commit(), IoError);
    CHECK(fs::is_character_file("/dev/full"));
  }
}

TEST_CASE("file io: a batch moves its outputs into place together, or none of them") {
  const std::string dir = test::temp_dir();
  const std::string a = dir + "/a.txt", b = dir + "/b.txt";
  { std::ofstream(a) << "old a"; }
  {
    OutputBatch batch;
    OutputFile first(a, false), second(b, false);
    first.stream() << "new a";
    first.commit();
    CHECK(slurp(a) == "old a");  // held by the batch
    second.stream() << "new b";
    second.commit();
    CHECK_FALSE(fs::exists(b));
    batch.commit();
  }
  CHECK(slurp(a) == "new a");
  CHECK(slurp(b) == "new b");
  CHECK(files_in(dir) == 2);
  {
    // The second output fails (a full disk): the first, already committed, must not appear.
    OutputBatch batch;
    OutputFile first(a, false);
    first.stream() << "newer a";
    first.commit();
    if (fs::exists("/dev/full")) {
      OutputFile full("/dev/full", true);
      full.stream() << std::string(1 << 16, 'x');
      CHECK_THROWS_AS(full.commit(), IoError);
    }
    // destroyed without commit
  }
  CHECK(slurp(a) == "new a");
  CHECK(files_in(dir) == 2);  // no temporary left behind
  // The same path twice in one batch: the later content wins, nothing left over.
  {
    OutputBatch batch;
    for (const char* text : {"one", "two"}) {
      OutputFile out(b, false);
      out.stream() << text;
      out.commit();
    }
    batch.commit();
  }
  CHECK(slurp(b) == "two");
  CHECK(files_in(dir) == 2);
}
