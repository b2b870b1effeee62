// SPDX-License-Identifier: GPL-3.0-or-later
#include <dihedra/angles/dihedral.hpp>
#include <dihedra/core/errors.hpp>

#include "test_support.hpp"

#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#ifdef _OPENMP
#include <omp.h>
#endif

using namespace dihedra;
using namespace dihedra::angles;

namespace {
}

TEST_CASE("dihedral: Kuhn cube tets have angles of 45 60 and 90 degrees") {
  const TetMesh mesh = test::cube_mesh(2);
  const DihedralAngles theta = dihedral_angles(mesh.V, mesh.T);
  for (Eigen::Index i = 0; i < theta.size(); ++i) {
    const double deg = theta.data()[i] * 180 / std::numbers::pi;
    const bool known = std::abs(deg - 45) < 1e-12 || std::abs(deg - 60) < 1e-12 || std::abs(deg - 90) < 1e-12;
    CHECK(known);
  }
  const TetQuality q = tet_quality(mesh.V, mesh.T);
  CHECK(q.n_inverted == 0);
  CHECK(q.n_degenerate == 0);
  CHECK(q.min_dihedral == doctest::Approx(std::numbers::pi / 4).epsilon(1e-14));
  CHECK(q.max_dihedral == doctest::Approx(std::numbers::pi / 2).epsilon(1e-14));
  CHECK(q.min_volume == doctest::Approx(1.0 / (6 * 8)).epsilon(1e-12));
  CHECK(q.max_volume == doctest::Approx(1.0 / (6 * 8)).epsilon(1e-12));
}

TEST_CASE("dihedral: an inverted tet keeps its geometric angles and is reported") {
  TetMesh mesh = test::cube_mesh(2, 0.3, 4);
  const DihedralAngles before = dihedral_angles(mesh.V, mesh.T);
  // Mirror every vertex: all tets inverted, same geometric angles.
  TetMesh mirrored = mesh;
  mirrored.V.col(0) *= -1;
  const DihedralAngles after = dihedral_angles(mirrored.V, mirrored.T);
  CHECK((before - after).cwiseAbs().maxCoeff() < 1e-14);
  CHECK(tet_quality(mirrored.V, mirrored.T).n_inverted == mirrored.T.rows());
  CHECK(tet_quality(mirrored.V, mirrored.T).max_volume < 0);
  // One tet flipped by a vertex swap: same angles up to the column permutation, one inversion.
  std::swap(mesh.T(3, 0), mesh.T(3, 1));
  const TetQuality q = tet_quality(mesh.V, mesh.T);
  CHECK(q.n_inverted == 1);
  CHECK(q.min_volume < 0);
  const DihedralAngles swapped = dihedral_angles(mesh.V, mesh.T);
  CHECK(swapped.row(3).minCoeff() > 0);
  Eigen::Matrix<double, 1, 6> a = before.row(3), b = swapped.row(3);
  std::sort(a.data(), a.data() + 6);
  std::sort(b.data(), b.data() + 6);
  CHECK((a - b).cwiseAbs().maxCoeff() < 1e-14);
}

TEST_CASE("dihedral: degenerate tets are counted with a scale-relative threshold") {
  for (double scale : {1e-6, 1.0, 1e6}) {
    TetMesh mesh;
    mesh.V.resize(8, 3);
    mesh.V << 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1,   // a good tet
        0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 1e-14;     // nearly flat: volume ~1e-15
    mesh.V *= scale;
    mesh.T.resize(2, 4);
    mesh.T << 0, 1, 2, 3, 4, 5, 6, 7;
    const TetQuality q = tet_quality(mesh.V, mesh.T);
    CHECK(q.n_degenerate == 1);
    CHECK(q.n_inverted == 0);
    const DihedralAngles theta = dihedral_angles(mesh.V, mesh.T);
    CHECK(theta.allFinite());
    CHECK(theta.minCoeff() >= 0);
    CHECK(theta.maxCoeff() <= std::numbers::pi);
  }
  // Exactly flat: degenerate, angles still finite and in [0, pi].
  TetMesh flat;
  flat.V.resize(4, 3);
  flat.V << 0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0;
  flat.T.resize(1, 4);
  flat.T << 0, 1, 2, 3;
  CHECK(tet_quality(flat.V, flat.T).n_degenerate == 1);
  const DihedralAngles theta = dihedral_angles(flat.V, flat.T);
  CHECK(theta.allFinite());
  CHECK(theta.minCoeff() >= 0);
  CHECK(theta.maxCoeff() <= std::numbers::pi);
}

TEST_CASE("dihedral: out of range ids throw") {
  const TetMesh mesh = test::random_tet(1);
  TetIndices T = mesh.T;
  T(0, 2) = 4;
  CHECK_THROWS_AS((void)dihedral_angles(mesh.V, T), InvalidInput);
  CHECK_THROWS_AS((void)tet_quality(mesh.V, T), InvalidInput);
  CHECK_THROWS_AS((void)corner_cosine(dihedral_angles(mesh.V, mesh.T), 0, 2, 2), InvalidInput);
}

TEST_CASE("dihedral: results do not depend on the thread count") {
  const TetMesh mesh = test::cube_mesh(8, 0.35, 9);
#ifdef _OPENMP
  const int threads = omp_get_max_threads();
  omp_set_num_threads(1);
  const DihedralAngles one = dihedral_angles(mesh.V, mesh.T);
  const SolidAngles omega_one = solid_angles(one);
  const TetQuality q_one = tet_quality(mesh.V, mesh.T);
  omp_set_num_threads(std::max(2, threads));
  const DihedralAngles many = dihedral_angles(mesh.V, mesh.T);
  const SolidAngles omega_many = solid_angles(many);
  const TetQuality q_many = tet_quality(mesh.V, mesh.T);
  omp_set_num_threads(threads);
  CHECK(one == many);
  CHECK(omega_one == omega_many);
  CHECK(q_one.min_dihedral == q_many.min_dihedral);
  CHECK(q_one.max_volume == q_many.max_volume);
  CHECK(q_one.n_degenerate == q_many.n_degenerate);
#else
  MESSAGE("built without OpenMP: single-threaded");
  CHECK(dihedral_angles(mesh.V, mesh.T) == dihedral_angles(mesh.V, mesh.T));
#endif
}

TEST_CASE("dihedral: solid angles of the four vertices of a tet sum below 2 pi") {
  // The four solid angles of a tet sum to 2 (sum of angles) - 4 pi, which lies in (0, 2 pi).
  for (unsigned s = 1; s <= 50; ++s) {
    const TetMesh mesh = test::random_tet(s);
    const DihedralAngles theta = dihedral_angles(mesh.V, mesh.T);
    const SolidAngles omega = solid_angles(theta);
    CHECK(omega.sum() == doctest::Approx(2 * theta.sum() - 4 * std::numbers::pi).epsilon(1e-13));
    CHECK(omega.minCoeff() > 0);
    CHECK(omega.sum() < 2 * std::numbers::pi);
  }
}
