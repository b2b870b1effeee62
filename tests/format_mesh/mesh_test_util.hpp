// SPDX-License-Identifier: GPL-3.0-or-later
// Helpers shared by the format_mesh tests.
#pragma once
#include "test_support.hpp"

#include <dihedra/core/tet_mesh.hpp>
#include <dihedra/format/mesh_io.hpp>
#include <doctest/doctest.h>

#include <cstring>
#include <fstream>
#include <map>
#include <string>

namespace dihedra::test {

inline void write_file(const std::string& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  REQUIRE(out.good());
}

inline std::string read_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

/// Positions equal bit for bit (so -0.0 differs from +0.0 and NaN patterns are compared).
inline bool same_bits(const Positions& a, const Positions& b) {
  return a.rows() == b.rows() && std::memcmp(a.data(), b.data(), sizeof(double) * static_cast<size_t>(a.size())) == 0;
}

/// Every undirected edge of the surface is used by exactly two triangles.
inline bool is_closed(const TriIndices& F) {
  std::map<std::pair<int, int>, int> uses;
  for (Eigen::Index f = 0; f < F.rows(); ++f)
    for (int c = 0; c < 3; ++c) {
      const int a = F(f, c), b = F(f, (c + 1) % 3);
      ++uses[{std::min(a, b), std::max(a, b)}];
    }
  for (const auto& [edge, n] : uses)
    if (n != 2) return false;
  return !uses.empty();
}

template <class Indices>
bool indices_in_range(const Indices& X, Eigen::Index n) {
  return X.size() == 0 || (X.minCoeff() >= 0 && X.maxCoeff() < n);
}

/// Every tet format and variant the writers produce.
struct Target {
  const char* name;
  const char* ext;
  format::WriteOptions options;
};
inline const Target kTargets[] = {
    {"medit", ".mesh", {}},
    {"gmsh 4.1 ascii", ".msh", {false, false}},
    {"gmsh 4.1 binary", ".msh", {false, true}},
    {"gmsh 2.2 ascii", ".msh", {true, false}},
    {"gmsh 2.2 binary", ".msh", {true, true}},
    {"vtk", ".vtk", {}},
    {"tetgen", ".node", {}},
};

} // namespace dihedra::test
