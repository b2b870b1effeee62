// SPDX-License-Identifier: GPL-3.0-or-later
// Helpers shared by the tests: generated meshes and the location of the real data.
#pragma once
#include <dihedra/core/tet_mesh.hpp>

#include <functional>
#include <optional>
#include <array>
#include <string>
#include <vector>

namespace dihedra::test {

/// `text` contains `part` (checks of error messages and tool output).
inline bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

/// ../shared/data when it exists (DIHEDRA_SHARED_DATA), else nullopt. Tests that need it
/// call this and, when absent, MESSAGE that they are skipped.
std::optional<std::string> shared_data();
/// Folder of the built tools (DIHEDRA_BIN).
std::string tool_dir();
/// A fresh empty temporary folder, removed at exit.
std::string temp_dir();

/// Every valid tet mesh of ../shared/data (tet/, surface/, polycube/ and the tangled rest
/// meshes are excluded: those are not positively oriented), as paths.
std::vector<std::string> shared_tet_meshes();

/// Loops over the shared meshes skip the ones with more tets than $DIHEDRA_TEST_MAX_TETS (unset:
/// none skipped). The sanitizer suite sets it (Makefile.pipeline, test-sanitize): the memory
/// checks run the same code on the smaller meshes, the release suite runs them all.
bool over_test_size(long n_tets);
/// Whether DIHEDRA_TEST_MAX_TETS is set (the sanitizer suite): tests whose cost is a long solver
/// run on one mesh then run the same code on a smaller case.
bool size_limited_suite();

/// n x n x n grid of cubes, each split into 6 tets (Kuhn/Freudenthal), positively oriented,
/// in [0,1]^3; `jitter` then moves interior vertices by up to jitter * cell size (seeded).
/// Orientation is fixed before jittering: jitter below ~0.2 keeps every tet positive, larger
/// jitter inverts some (a tangled mesh with a consistent orientation).
TetMesh cube_mesh(int n, double jitter = 0.0, unsigned seed = 1);
/// The cube mesh mapped onto a ball (radius 1) by a radial map; positively oriented.
TetMesh ball_mesh(int n);
/// One thin positive tet: the unit right triangle in z = 0 and the apex (0.3, 0.3, height).
TetMesh thin_tet(double height);
/// A random positively oriented tet with vertices in [-1,1]^3 and volume bounded away from 0.
TetMesh random_tet(unsigned seed);
/// The tets of `m` whose centroid `keep` accepts, with only the vertices they use (numbered in
/// the order the kept tets first use them): a generated mesh with a part cut away.
TetMesh tets_with_centroid(const TetMesh& m, const std::function<bool(const Eigen::RowVector3d&)>& keep);

/// For a benchmark's argument loop, an argument none of its options took: "--help" or "-h"
/// prints `usage` and exits 0, another one starting with "-" names itself and exits 2; a
/// positional argument returns.
void bench_positional_or_exit(const std::string& argument, const std::string& usage);
/// Benchmarks' numeric arguments: `text` as a finite number (an integer when `integer`), or
/// "NAME: not a number: 'TEXT'" on stderr and exit code 2 (std::stod would abort instead).
double bench_number_or_exit(const std::string& name, const std::string& text, bool integer = false);
/// The value of option argv[i] (argv[i + 1], i advanced past it) by bench_number_or_exit.
inline double bench_option_value(char** argv, int& i, bool integer = false) {
  const std::string name = argv[i];
  return bench_number_or_exit(name, argv[++i], integer);
}

/// Run a shell command, return its exit code; stdout/stderr captured to `output` if given.
int run_command(const std::string& command, std::string* output = nullptr);
/// Run a shell command with stdout and stderr captured apart. Returns the exit code, or
/// 128 + N when the command (the shell) was killed by signal N.
int run_command(const std::string& command, std::string& out, std::string& err);

/// Path of a built executable: tool_dir() / name.
std::string tool(const std::string& name);
/// $DIHEDRA_SOURCE (set by dihedra_add_test): the source tree.
std::string source_dir();
/// Whole file contents ("" when it cannot be read), and a file written with `text`.
std::string slurp(const std::string& path);
void spit(const std::string& path, const std::string& text);

/// Medit .mesh text of vertices v and 1-based tets t (references 0; coordinates to 17 digits,
/// non-finite ones as nan / inf, for bad-input files).
std::string medit_text(const std::vector<std::array<double, 3>>& v, const std::vector<std::array<int, 4>>& t);

/// Unit icosphere with `levels` subdivisions (20 * 4^levels triangles, outward).
TriangleMesh icosphere(int levels);

} // namespace dihedra::test
