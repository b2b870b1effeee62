// SPDX-License-Identifier: GPL-3.0-or-later
// The foldover-free untangler that gives positions space its start on tangled fixed-boundary
// problems: every tet positive afterwards, pinned vertices untouched.
#include <dihedra/flatten/untangle.hpp>

#include <dihedra/angles/dihedral.hpp>
#include <test_support.hpp>

#include <doctest/doctest.h>

using namespace dihedra;
using namespace dihedra::flatten;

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

TEST_CASE("untangle: with reference shapes the tets come back near them, above min_det") {
  // The reference: a cube mesh; the tangled input: the same with its interior jittered until
  // tets invert. Untangled towards the reference, every tet with a free vertex keeps at least
  // min_det of its reference volume, and the interior lands nearer the reference than with the
  // regular tet as every tet's reference.
  const TetMesh reference = test::cube_mesh(5, 0.2, 4);
  const TetMesh tangled = test::cube_mesh(5, 0.7, 3);
  REQUIRE(reference.T == tangled.T);
  const std::vector<char> pinned = boundary_of(reference);
  Positions start = tangled.V;
  for (Eigen::Index v = 0; v < start.rows(); ++v)
    if (pinned[static_cast<std::size_t>(v)]) start.row(v) = reference.V.row(v);
  REQUIRE(angles::tet_quality(start, tangled.T).n_inverted > 0);
  UntangleSettings with_reference;
  with_reference.reference = &reference.V;
  with_reference.min_det = 0.05;
  Positions A = start, B = start;
  const UntangleOutcome a = untangle_positions(tangled.T, A, pinned, with_reference);
  const UntangleOutcome b = untangle_positions(tangled.T, B, pinned);
  REQUIRE(a.untangled);
  REQUIRE(b.untangled);
  for (Eigen::Index t = 0; t < tangled.T.rows(); ++t)
    CHECK(signed_volume(A, tangled.T.row(t).transpose()) > 0.05 * signed_volume(reference.V, tangled.T.row(t).transpose()));
  const double to_reference_a = (A - reference.V).norm(), to_reference_b = (B - reference.V).norm();
  MESSAGE("distance to the reference: " << to_reference_a << " with it, " << to_reference_b << " with regular tets");
  CHECK(to_reference_a < to_reference_b);
}
