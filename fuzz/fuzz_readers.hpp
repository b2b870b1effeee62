// SPDX-License-Identifier: GPL-3.0-or-later
// The fuzzed readers, by name (fuzz/fuzz_readers.cpp; issue 10).
#pragma once
#include <array>
#include <string_view>

namespace dihedra::fuzz {

enum class Target {
  angle_field, daf_hexdump, medit, gmsh, vtk, tlc, tetgen, obj, off, stl, compressed_field, prescriptions, polycube_labels
};
/// Target names: the fuzz binaries are fuzz_<name>, their corpora fuzz/corpus/<name>, the
/// regression inputs tests/format_regressions/<name>/.
inline constexpr std::array<std::string_view, 13> kTargetNames{
    "angle_field", "daf_hexdump", "medit", "gmsh", "vtk", "tlc", "tetgen", "obj", "off", "stl",
    "compressed_field", "prescriptions", "polycube_labels"};

/// Feed one input to a reader and check what it promises. Returns true when the reader took
/// the input, false when it refused it with a dihedra::Error; a broken promise aborts, any other
/// exception propagates (both are findings).
bool run_one(Target target, std::string_view data);

} // namespace dihedra::fuzz
