// SPDX-License-Identifier: GPL-3.0-or-later
// Every input in inputs/<target>/ goes through the fuzz target of that reader (fuzz/fuzz_readers.cpp):
// each once crashed, hung, allocated without bound or broke a reader's promise. Now the reader
// must take it or refuse it with a dihedra::Error, and keep the promises checked there.
#include "fuzz_readers.hpp"
#include "test_support.hpp"

#include <doctest/doctest.h>

#include <algorithm>
#include <filesystem>
#include <string>
#include <vector>

namespace fs = std::filesystem;

TEST_CASE("format_regressions: inputs found by fuzzing are refused cleanly or read") {
  const fs::path root = fs::path(dihedra::test::source_dir()) / "tests/format_regressions/inputs";
  REQUIRE(fs::is_directory(root));
  int replayed = 0;
  for (const auto& dir : fs::directory_iterator(root)) {
    if (!dir.is_directory()) continue;
    const std::string name = dir.path().filename().string();
    const auto* it = std::find(dihedra::fuzz::kTargetNames.begin(), dihedra::fuzz::kTargetNames.end(), name);
    INFO("folder ", name);
    REQUIRE_MESSAGE(it != dihedra::fuzz::kTargetNames.end(), "inputs/ holds a folder that names no fuzz target");
    const auto target = static_cast<dihedra::fuzz::Target>(it - dihedra::fuzz::kTargetNames.begin());
    std::vector<fs::path> files;
    for (const auto& f : fs::directory_iterator(dir.path()))
      if (f.is_regular_file()) files.push_back(f.path());
    std::sort(files.begin(), files.end());
    for (const auto& file : files) {
      INFO("input ", file.string());
      const std::string bytes = dihedra::test::slurp(file.string());
      CHECK_NOTHROW((void)dihedra::fuzz::run_one(target, bytes));
      ++replayed;
    }
  }
  MESSAGE(replayed, " regression inputs replayed");
}
