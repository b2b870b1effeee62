// SPDX-License-Identifier: GPL-3.0-or-later
#include "polycube_sphere.hpp"

#include <Eigen/CholmodSupport>
#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <Eigen/Sparse>

#include <vector>

namespace dihedra::apps::detail {

namespace {
using SparseMatrix = Eigen::SparseMatrix<double>;

// Cotangent stiffness of the surface (the P1 Laplacian, positive semi-definite): edge weight
// (cot alpha + cot beta) / 2 of the angles opposite the edge.
SparseMatrix cotangent_stiffness(const Eigen::MatrixXd& X, const Eigen::MatrixXi& F) {
  std::vector<Eigen::Triplet<double>> entries;
  entries.reserve(static_cast<std::size_t>(12 * F.rows()));
  for (Eigen::Index f = 0; f < F.rows(); ++f)
    for (int k = 0; k < 3; ++k) {
      const int o = F(f, k), a = F(f, (k + 1) % 3), b = F(f, (k + 2) % 3);
      const Eigen::Vector3d u = X.row(a) - X.row(o), v = X.row(b) - X.row(o);
      const double cross = u.cross(v).norm();
      const double w = 0.5 * u.dot(v) / std::max(cross, 1e-300);
      entries.emplace_back(a, b, -w);
      entries.emplace_back(b, a, -w);
      entries.emplace_back(a, a, w);
      entries.emplace_back(b, b, w);
    }
  SparseMatrix L(X.rows(), X.rows());
  L.setFromTriplets(entries.begin(), entries.end());
  return L;
}

// Lumped mass: a third of the area of the triangles at each vertex.
Eigen::VectorXd lumped_mass(const Eigen::MatrixXd& X, const Eigen::MatrixXi& F) {
  Eigen::VectorXd m = Eigen::VectorXd::Zero(X.rows());
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    const Eigen::Vector3d p = X.row(F(f, 0));
    const double area = 0.5 * (Eigen::Vector3d(X.row(F(f, 1))) - p).cross(Eigen::Vector3d(X.row(F(f, 2))) - p).norm();
    for (int k = 0; k < 3; ++k) m[F(f, k)] += area / 3;
  }
  return m;
}

// Centre at the area centroid and scale to unit area.
void normalize(Eigen::MatrixXd& X, const Eigen::VectorXd& m) {
  const double area = m.sum();
  const Eigen::RowVector3d centre = (m.asDiagonal() * X).colwise().sum() / area;
  X = (X.rowwise() - centre) / std::sqrt(area);
}

// Triangles that the central projection onto the sphere turns over (or flattens): those that do
// not see the centre on their inner side. A linear map of positive determinant (the whitening)
// keeps the count.
bool turned_over(const Eigen::MatrixXd& X, const Eigen::MatrixXi& F, Eigen::Index f) {
  const Eigen::Vector3d a = X.row(F(f, 0)), b = X.row(F(f, 1)), c = X.row(F(f, 2));
  return !(a.dot(b.cross(c)) > 0);
}

int folded(const Eigen::MatrixXd& X, const Eigen::MatrixXi& F) {
  int n = 0;
  for (Eigen::Index f = 0; f < F.rows(); ++f) n += turned_over(X, F, f);
  return n;
}

// Local untangling on the sphere: the vertices of folded triangles (and, when that does not do,
// their rings, growing each time) move to the normalized mean of their neighbours, a few sweeps
// at a time, until nothing is folded or 20 widenings. The flow itself flips small triangles
// even where it ends round (cheburashka_libigl: 35 of 13334 at a radius spread of 0.02; a tiny
// triangle's cotangent weights are negative and the fixed L_0 does not see that it turned).
// X: unit rows. Returns the triangles still folded.
int unfold(Eigen::MatrixXd& X, const Eigen::MatrixXi& F) {
  std::vector<std::vector<int>> ring(static_cast<std::size_t>(X.rows()));
  for (Eigen::Index f = 0; f < F.rows(); ++f)
    for (int k = 0; k < 3; ++k) ring[F(f, k)].push_back(F(f, (k + 1) % 3));  // each neighbour once: closed surface
  int n = folded(X, F);
  for (int widen = 0; widen < 20 && n > 0; ++widen) {
    std::vector<char> moving(ring.size(), 0);
    for (Eigen::Index f = 0; f < F.rows(); ++f)
      if (turned_over(X, F, f))
        for (int k = 0; k < 3; ++k) moving[F(f, k)] = 1;
    for (int w = 0; w < widen; ++w) {  // grow the region by one ring per widening
      std::vector<char> grown = moving;
      for (std::size_t v = 0; v < ring.size(); ++v)
        if (moving[v])
          for (const int u : ring[v]) grown[u] = 1;
      moving = std::move(grown);
    }
    for (int sweep = 0; sweep < 10; ++sweep)
      for (std::size_t v = 0; v < ring.size(); ++v) {
        if (!moving[v]) continue;
        Eigen::RowVector3d mean = Eigen::RowVector3d::Zero();
        for (const int u : ring[v]) mean += X.row(u);
        if (mean.norm() > 0) X.row(static_cast<Eigen::Index>(v)) = mean.normalized();
      }
    n = folded(X, F);
  }
  return n;
}

double radius_spread(const Eigen::MatrixXd& X) {
  const Eigen::VectorXd r = X.rowwise().norm();
  return (r.maxCoeff() - r.minCoeff()) / r.mean();
}

// The linear map that makes the area-weighted second moments of the (centred) surface isotropic:
// a long shape flows to a long limit on a coarse mesh (a dumbbell of 432 triangles: radii
// 0.12-0.83 at unit area), and the cube's cones would give its ends no triangles. Symmetric
// positive definite, so rays stay rays (star-shape about the centre is kept) and orientation too.
Eigen::Matrix3d whitening(const Eigen::MatrixXd& X, const Eigen::VectorXd& m) {
  const Eigen::Matrix3d C = X.transpose() * m.asDiagonal() * X / m.sum();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(C);
  return eig.operatorInverseSqrt();
}
} // namespace

SphereMap conformal_sphere(const Positions& V, const TriIndices& F, int max_iterations, double tolerance) {
  // The surface's own vertices, in order of first use.
  std::vector<int> local(static_cast<std::size_t>(V.rows()), -1), global;
  Eigen::MatrixXi G(F.rows(), 3);
  for (Eigen::Index f = 0; f < F.rows(); ++f)
    for (int k = 0; k < 3; ++k) {
      int& l = local[F(f, k)];
      if (l < 0) {
        l = static_cast<int>(global.size());
        global.push_back(F(f, k));
      }
      G(f, k) = l;
    }
  Eigen::MatrixXd X(static_cast<Eigen::Index>(global.size()), 3);
  for (std::size_t i = 0; i < global.size(); ++i) X.row(static_cast<Eigen::Index>(i)) = V.row(global[i]);
  normalize(X, lumped_mass(X, G));
  const SparseMatrix L = cotangent_stiffness(X, G);  // L_0, fixed: the flow stays conformal
  // Time step in units of the unit-area surface, whose sphere has its first nontrivial
  // eigenvalue 8 pi: dt = 0.05 is a strong implicit step (an ellipsoid 2:1:1 of 1280
  // triangles is round to 1.4% in 10 steps).
  const double dt = 0.05;
  SphereMap out;
  Eigen::CholmodSupernodalLLT<SparseMatrix, Eigen::Lower> solver;
  solver.cholmod().print = 0;
  // The flow can pinch a thin part and then degenerate (knight_libigl's 1000 triangles: every
  // one folded after 100 steps, not finite after 400), so the iterate that the projection folds
  // least is kept, the later one of equals.
  Eigen::MatrixXd best = X;
  int best_folded = folded(X, G);
  for (int step = 1; step <= max_iterations; ++step) {
    const Eigen::VectorXd m = lumped_mass(X, G);
    SparseMatrix A = dt * L;
    A.diagonal() += m;
    if (step == 1) solver.analyzePattern(A);
    solver.factorize(A);
    if (solver.info() != Eigen::Success) break;
    Eigen::MatrixXd next = solver.solve(m.asDiagonal() * X);
    if (!next.allFinite()) break;
    normalize(next, lumped_mass(next, G));
    if (!next.allFinite()) break;
    const double moved = (next - X).rowwise().norm().maxCoeff();
    X = std::move(next);
    out.iterations = step;
    if (const int n = folded(X, G); n <= best_folded) best_folded = n, best = X;
    if (moved < tolerance) break;
  }
  X = std::move(best);
  const Eigen::VectorXd m = lumped_mass(X, G);
  X = (X * whitening(X, m)).eval();
  out.radius_spread = radius_spread(X);
  X.rowwise().normalize();
  out.n_folded = unfold(X, G);
  out.X = Positions::Zero(V.rows(), 3);
  for (std::size_t i = 0; i < global.size(); ++i) out.X.row(global[i]) = X.row(static_cast<Eigen::Index>(i));
  return out;
}

} // namespace dihedra::apps::detail
