// SPDX-License-Identifier: GPL-3.0-or-later
// The foldover-free untangler that gives positions space its start on tangled fixed-boundary
// problems: every tet positive afterwards, pinned vertices untouched.
#include "untangle.hpp"

#include <dihedra/angles/dihedral.hpp>
#include <test_support.hpp>

#include <doctest/doctest.h>

using namespace dihedra;
using namespace dihedra::flatten::detail;

namespace {

std::vector<char> boundary_of(const TetMesh& mesh) {
  std::vector<char> pinned(static_cast<std::size_t>(mesh.V.rows()), 0);
  const TriIndices F = boundary_faces(mesh.T);
  for (Eigen::Index i = 0; i < F.size(); ++i) pinned[static_cast<std::size_t>(F.data()[i])] = 1;
  return pinned;
}

} // namespace

TEST_CASE("untangle: a cube whose interior is jittered until tets invert comes back with every tet positive") {
  const TetMesh mesh = test::cube_mesh(5, 0.7, 3);
  const std::vector<char> pinned = boundary_of(mesh);
  Positions V = mesh.V;
  const UntangleOutcome u = untangle_positions(mesh.T, V, pinned);
  MESSAGE("inverted " << u.inverted_before << " -> " << u.inverted_after << " in " << u.rounds << " rounds, " << u.iterations << " iterations");
  CHECK(u.inverted_before > 10);
  CHECK(u.untangled);
  CHECK(u.inverted_after == 0);
  CHECK(angles::tet_quality(V, mesh.T).n_inverted == 0);
  for (Eigen::Index v = 0; v < V.rows(); ++v)
    if (pinned[static_cast<std::size_t>(v)]) CHECK(V.row(v) == mesh.V.row(v));  // bit for bit
  Positions again = mesh.V;
  (void)untangle_positions(mesh.T, again, pinned);
  CHECK(again == V);  // deterministic
}

TEST_CASE("untangle: with every vertex pinned nothing can move, and the outcome says so") {
  TetMesh mesh = test::cube_mesh(2, 0.0);
  mesh.V.row(13) = Eigen::RowVector3d(0.5, 0.5, 2.0);  // the centre vertex pulled out: its tets invert
  Positions V = mesh.V;
  const UntangleOutcome u = untangle_positions(mesh.T, V, std::vector<char>(static_cast<std::size_t>(V.rows()), 1));
  CHECK(u.inverted_before > 0);
  CHECK_FALSE(u.untangled);
  CHECK(V == mesh.V);
}
