// SPDX-License-Identifier: GPL-3.0-or-later
// CHOLMOD wrapper, similarity fit, RemoveAffineTransformation and Algorithm 1 (Sec. 4).
#include "relations.hpp"
#include "similarity.hpp"
#include "sparse_cholesky.hpp"
#include "spectral.hpp"
#include "test_support.hpp"

#include <dihedra/angles/dihedral.hpp>
#include <dihedra/angles/topology.hpp>
#include <dihedra/core/errors.hpp>
#include <dihedra/core/local_edges.hpp>

#include <doctest/doctest.h>

#include <Eigen/Geometry>
#include <random>

using namespace dihedra;
using namespace dihedra::reconstruct::detail;

namespace {
// 1-D Laplacian of a path plus a diagonal: SPD, tridiagonal.
SparseMatrix path_matrix(int n, double diag) {
  std::vector<Eigen::Triplet<double>> t;
  for (int i = 0; i < n; ++i) {
    t.emplace_back(i, i, 2.0 + diag);
    if (i + 1 < n) {
      t.emplace_back(i, i + 1, -1.0);
      t.emplace_back(i + 1, i, -1.0);
    }
  }
  SparseMatrix m(n, n);
  m.setFromTriplets(t.begin(), t.end());
  return m;
}

double fitted_error(const Coordinates& x, const Coordinates& truth, bool rotate = true) {
  Coordinates y = x;
  apply(similarity_fit(y, truth, rotate), y);
  return rms_distance(y, truth) / bbox_diagonal(truth);
}

int negative_tets(const Coordinates& x, const TetIndices& T) {
  int n = 0;
  for (int t = 0; t < T.rows(); ++t) {
    Eigen::Matrix3d d;
    for (int i = 0; i < 3; ++i) d.col(i) = (x.row(T(t, i + 1)) - x.row(T(t, 0))).transpose();
    n += d.determinant() < 0;
  }
  return n;
}

std::vector<LabelledFace> cube_labels(const TetMesh& m) {
  std::vector<std::pair<int, int>> owner;
  const TriIndices F = boundary_faces(m.T, &owner);
  std::vector<LabelledFace> labels;
  for (int f = 0; f < F.rows(); ++f) {
    const Eigen::Vector3d a = m.V.row(F(f, 0)), b = m.V.row(F(f, 1)), c = m.V.row(F(f, 2));
    const Eigen::Vector3d n = (b - a).cross(c - a);
    int axis;
    n.cwiseAbs().maxCoeff(&axis);
    labels.push_back({{F(f, 0), F(f, 1), F(f, 2)}, 2 * axis + (n[axis] < 0 ? 1 : 0)});
  }
  return labels;
}
} // namespace

TEST_CASE("reconstruct: CHOLMOD wrapper solves a shifted SPD system with several right-hand sides") {
  const int n = 200;
  const SparseMatrix m = path_matrix(n, 0.0);
  const double shift = 0.25;
  const SparseCholesky llt(m, shift, "test");
  CHECK(llt.size() == n);
  Eigen::MatrixXd b = Eigen::MatrixXd::Random(n, 3);
  const Eigen::MatrixXd x = llt.solve(b);
  const Eigen::MatrixXd r = m * x + shift * x - b;
  CHECK(r.lpNorm<Eigen::Infinity>() < 1e-12);
}

TEST_CASE("reconstruct: CHOLMOD wrapper rejects an indefinite matrix with a SolverError") {
  const SparseMatrix m = path_matrix(50, -3.0);  // eigenvalues in (-3, 1): indefinite
  CHECK_THROWS_AS(SparseCholesky(m, 0.0, "test"), SolverError);
}

TEST_CASE("reconstruct: similarity fit recovers a known similarity") {
  const TetMesh mesh = test::cube_mesh(2, 0.3, 5);
  const Coordinates p = mesh.V;
  const Eigen::Matrix3d r = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  const Coordinates q = ((2.5 * p * r.transpose()).rowwise() + Eigen::RowVector3d(1, -2, 3));
  const Eigen::Matrix4d m = similarity_fit(p, q);
  CHECK((m.topLeftCorner<3, 3>() - 2.5 * r).norm() < 1e-12);
  Coordinates moved = p;
  apply(m, moved);
  CHECK(rms_distance(moved, q) < 1e-12);
  // Without rotation: scale and translation only.
  const Coordinates q2 = (3.0 * p).rowwise() + Eigen::RowVector3d(0.5, 0, -1);
  const Eigen::Matrix4d m2 = similarity_fit(p, q2, false);
  CHECK(m2(0, 0) == doctest::Approx(3.0));
  CHECK(std::abs(m2(0, 1)) == 0.0);
  Coordinates c = q2;
  canonical_frame(c);
  CHECK(bbox_diagonal(c) == doctest::Approx(1.0));
  CHECK((c.colwise().maxCoeff() + c.colwise().minCoeff()).norm() < 1e-14);
}

TEST_CASE("reconstruct: affine removal turns a sheared exact solution back into a similar copy") {
  const TetMesh mesh = test::cube_mesh(3, 0.3, 2);
  const LocalConstructions local = local_constructions(angles::dihedral_angles(mesh.V, mesh.T));
  const Coordinates truth = mesh.V;
  const AffineRemoval removal(mesh.T, local, nullptr);
  Eigen::Matrix3d shear;
  shear << 1.0, 0.8, -0.3,  //
      0.1, 0.5, 0.4,        //
      -0.2, 0.3, 2.0;
  for (const double mirror : {1.0, -1.0}) {
    Coordinates x = (truth * shear * Eigen::Vector3d(mirror, 1, 1).asDiagonal()).rowwise() + Eigen::RowVector3d(4, 5, 6);
    CHECK(fitted_error(x, truth) > 1e-2);  // really sheared
    removal(x, true);
    CHECK(fitted_error(x, truth) < 1e-12);
    CHECK(negative_tets(x, mesh.T) == 0);  // the mirror is undone too
    CHECK(x.norm() == doctest::Approx(1.0));
    CHECK(x.colwise().sum().norm() < 1e-12);
    // Canonical rotation: first edge of tet 0 on +X, its first triangle in the XY plane.
    const Eigen::RowVector3d e = x.row(mesh.T(0, 1)) - x.row(mesh.T(0, 0));
    const Eigen::RowVector3d f = x.row(mesh.T(0, 2)) - x.row(mesh.T(0, 0));
    CHECK(std::abs(e[1]) + std::abs(e[2]) < 1e-14);
    CHECK(e[0] > 0);
    CHECK(std::abs(f[2]) < 1e-14);
  }
  // The closed-form eigensolver used inside the iterations is nearly as good.
  Coordinates x = truth * shear;
  removal(x, false);
  CHECK(fitted_error(x, truth) < 1e-9);
}

TEST_CASE("reconstruct: axis-aligned affine removal keeps the axes and fixes per-axis signs") {
  const TetMesh mesh = test::cube_mesh(3, 0.3, 4);
  const LocalConstructions local = local_constructions(angles::dihedral_angles(mesh.V, mesh.T));
  const std::vector<LabelledFace> labels = cube_labels(mesh);
  const AffineRemoval removal(mesh.T, local, &labels);
  const Coordinates truth = mesh.V;
  Coordinates x = (truth * Eigen::Vector3d(-2.0, 0.5, -3.0).asDiagonal()).rowwise() + Eigen::RowVector3d(1, 1, 1);
  removal(x, true);
  CHECK(negative_tets(x, mesh.T) == 0);
  CHECK(fitted_error(x, truth, /*rotate=*/false) < 1e-12);  // same axes, same signs as the labels
}

TEST_CASE("reconstruct: Algorithm 1 converges from a random start on exact relations") {
  const TetMesh mesh = test::cube_mesh(4, 0.3, 8);
  const LocalConstructions local = local_constructions(angles::dihedral_angles(mesh.V, mesh.T));
  const angles::Topology topo = angles::build_topology(mesh.T, static_cast<int>(mesh.V.rows()));
  Relations rel = barycentric_relations(mesh.T, static_cast<int>(mesh.V.rows()), topo.interior_faces, local);
  CHECK(rel.n_rows == static_cast<int>(topo.interior_faces.size()));
  CHECK(rel.n_skipped == 0);
  // The exact positions and the constant vector are in the kernel of A^T A.
  const Coordinates truth = mesh.V;
  CHECK((rel.normal * truth).lpNorm<Eigen::Infinity>() < 1e-12);
  CHECK((rel.normal * Eigen::VectorXd::Ones(truth.rows())).lpNorm<Eigen::Infinity>() < 1e-12);

  const AffineRemoval removal(mesh.T, local, nullptr);
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> uni(-1, 1);
  Coordinates x0(truth.rows(), 3);
  for (int i = 0; i < x0.size(); ++i) x0.data()[i] = uni(rng);
  const std::vector<SparseMatrix> normal{rel.normal};
  const SpectralOutcome out = spectral_solve(normal, x0, removal, {1e-8, 1e-12, 100});
  CHECK(out.converged);
  CHECK(out.residual <= 1e-12);
  CHECK(out.iterations >= 1);
  CHECK(out.iterations < 20);
  CHECK(fitted_error(out.x, truth) < 1e-10);
  CHECK(negative_tets(out.x, mesh.T) == 0);
  // With a cap of one iteration it stops and says so.
  const SpectralOutcome capped = spectral_solve(normal, x0, removal, {1e-8, 0.0, 1});
  CHECK_FALSE(capped.converged);
  CHECK(capped.iterations == 1);
}
