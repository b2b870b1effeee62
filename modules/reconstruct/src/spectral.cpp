// SPDX-License-Identifier: GPL-3.0-or-later
#include "spectral.hpp"

#include <dihedra/core/errors.hpp>

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <memory>

namespace dihedra::reconstruct::detail {

namespace {
using Clock = std::chrono::steady_clock;
double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

Eigen::Matrix3d edge_matrix(const Coordinates& x, const TetIndices& T, int t) {
  Eigen::Matrix3d d;
  for (int i = 0; i < 3; ++i) d.col(i) = (x.row(T(t, i + 1)) - x.row(T(t, 0))).transpose();
  return d;
}

// f(M) = Q f(D) Q^T for a symmetric M (Sec. 4: logarithm through the diagonalization).
template <typename F>
Eigen::Matrix3d symmetric_function(const Eigen::Matrix3d& m, bool precise, F f) {
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig;
  if (precise)
    eig.compute(m);
  else
    eig.computeDirect(m);
  const Eigen::Vector3d d = eig.eigenvalues().unaryExpr(f);
  return eig.eigenvectors() * d.asDiagonal() * eig.eigenvectors().transpose();
}

// Blocks of a fixed size summed in a fixed order: the same result for any thread count.
constexpr int kBlock = 4096;
} // namespace

AffineRemoval::AffineRemoval(const TetIndices& T, const LocalConstructions& local,
                             const std::vector<LabelledFace>* labels)
    : T_(T), local_(local), labels_(labels && !labels->empty() ? labels : nullptr) {}

Eigen::Matrix3d AffineRemoval::average_shear(const Coordinates& x, bool precise) const {
  const int n = static_cast<int>(T_.rows());
  const int blocks = (n + kBlock - 1) / kBlock;
  std::vector<Eigen::Matrix3d> partial(blocks, Eigen::Matrix3d::Zero());
  std::vector<int> counted(blocks, 0);
#pragma omp parallel for schedule(dynamic)
  for (int b = 0; b < blocks; ++b) {
    for (int t = b * kBlock; t < std::min(n, (b + 1) * kBlock); ++t) {
      // J_t maps the current tet onto its local construction: D_L = J_t D_X.
      const Eigen::Matrix3d dx = edge_matrix(x, T_, t);
      Eigen::Matrix3d dl;
      for (int i = 0; i < 3; ++i) dl.col(i) = (local_.layout[t].row(i + 1) - local_.layout[t].row(0)).transpose();
      const double det = dx.determinant();
      if (!(std::abs(det) > 0) || !std::isfinite(det)) continue;  // a flat iterate carries no shear
      const Eigen::Matrix3d j = dl * dx.inverse();
      const Eigen::Matrix3d log_jtj = symmetric_function(j.transpose() * j, precise, [](double v) {
        return std::log(std::max(v, std::numeric_limits<double>::min()));
      });
      if (!log_jtj.allFinite()) continue;
      partial[b] += log_jtj;
      ++counted[b];
    }
  }
  Eigen::Matrix3d sum = Eigen::Matrix3d::Zero();
  int count = 0;
  for (int b = 0; b < blocks; ++b) {
    sum += partial[b];
    count += counted[b];
  }
  if (count == 0) return Eigen::Matrix3d::Identity();
  // S = exp(1/(2N) sum ln J^T J) [Arsigny et al. 2006 log-Euclidean mean].
  return symmetric_function(sum / (2.0 * count), precise, [](double v) { return std::exp(v); });
}

void AffineRemoval::fix_signs(Coordinates& x) const {
  const int n = static_cast<int>(T_.rows());
  int negative = 0;
#pragma omp parallel for reduction(+ : negative)
  for (int t = 0; t < n; ++t) negative += edge_matrix(x, T_, t).determinant() < 0;
  const int orientation = 2 * negative > n ? -1 : 1;
  if (!labels_) {
    // The local constructions are positively oriented: a mostly negative result is a mirror.
    if (orientation < 0) x.col(0) *= -1;
    return;
  }
  // Axis signs: keep the orientation, and among the four sign choices that do, take the one
  // whose labelled faces' outward normals agree best with their labels.
  Eigen::Vector3d agree = Eigen::Vector3d::Zero();
  for (const LabelledFace& f : *labels_) {
    const Eigen::Vector3d p0 = x.row(f.v[0]).transpose();
    const Eigen::Vector3d normal = (x.row(f.v[1]).transpose() - p0).cross(x.row(f.v[2]).transpose() - p0);
    const int axis = f.label / 2;
    agree[axis] += (f.label % 2 == 0 ? 1.0 : -1.0) * normal[axis];
  }
  double best = -std::numeric_limits<double>::infinity();
  Eigen::Vector3d best_sign = Eigen::Vector3d::Ones();
  for (int mask = 0; mask < 8; ++mask) {
    const Eigen::Vector3d s((mask & 1) ? -1 : 1, (mask & 2) ? -1 : 1, (mask & 4) ? -1 : 1);
    if (s.prod() != orientation) continue;
    const double score = s.dot(agree);
    if (score > best) {
      best = score;
      best_sign = s;
    }
  }
  x = x * best_sign.asDiagonal();
}

void AffineRemoval::operator()(Coordinates& x, bool precise) const {
  x.rowwise() -= x.colwise().mean();
  const Eigen::Matrix3d s = average_shear(x, precise);
  // Positions p = M q of the true q give S = s P^{-1} (M = P U polar), so S p is similar to q.
  if (labels_)
    x = x * s.diagonal().asDiagonal();
  else
    x = x * s;  // rows are points: (S p)^T = p^T S, S symmetric
  fix_signs(x);
  if (!labels_) {
    const Eigen::Vector3d p0 = x.row(T_(0, 0)).transpose();
    const Eigen::Vector3d e1 = (x.row(T_(0, 1)).transpose() - p0).normalized();
    const Eigen::Vector3d e3 = e1.cross(x.row(T_(0, 2)).transpose() - p0).normalized();
    Eigen::Matrix3d r;
    r.row(0) = e1.transpose();
    r.row(1) = e3.cross(e1).transpose();
    r.row(2) = e3.transpose();
    if (r.allFinite()) x = x * r.transpose();
  }
  const double norm = x.norm();
  if (norm > 0 && std::isfinite(norm)) x /= norm;
}

namespace {
// Block residual B X - X (X^T X)^{-1} X^T B X, inf norm (see spectral.hpp).
double block_residual(const SparseMatrix& normal, double mu, const Eigen::MatrixXd& x) {
  const Eigen::MatrixXd bx = normal * x + mu * x;
  const Eigen::MatrixXd gram = x.transpose() * x;
  const Eigen::MatrixXd ritz = gram.ldlt().solve(x.transpose() * bx);
  return (bx - x * ritz).lpNorm<Eigen::Infinity>();
}
} // namespace

SpectralOutcome spectral_solve(const std::vector<SparseMatrix>& normal, Coordinates x0, const AffineRemoval& removal,
                               const SpectralOptions& options) {
  SpectralOutcome out;
  const auto t_factor = Clock::now();
  // B = A^T A + mu I, factored once (the shift is applied inside CHOLMOD).
  std::vector<std::unique_ptr<SparseCholesky>> factor;
  for (const SparseMatrix& m : normal) factor.push_back(std::make_unique<SparseCholesky>(m, options.mu, "spectral solver"));
  out.factor_seconds = since(t_factor);

  const auto t_iter = Clock::now();
  const bool shared = normal.size() == 1;
  auto residual = [&](const Coordinates& x) {
    if (shared) return block_residual(normal[0], options.mu, x);
    double r = 0;
    for (int a = 0; a < 3; ++a) r = std::max(r, block_residual(normal[a], options.mu, x.col(a)));
    return r;
  };
  out.x = std::move(x0);
  removal(out.x);
  double best = std::numeric_limits<double>::infinity();
  int since_best = 0;
  for (;;) {
    out.residual = residual(out.x);
    if (!std::isfinite(out.residual)) throw SolverError("spectral solver: the iterate is not finite");
    if (out.residual <= options.epsilon) {
      out.converged = true;
      break;
    }
    // Stop early when the residual has stalled at its floating-point floor.
    if (out.residual < best) {
      best = out.residual;
      since_best = 0;
    } else if (++since_best >= 10) {
      break;
    }
    if (out.iterations >= options.max_iterations) break;
    Coordinates y(out.x.rows(), 3);
    if (shared) {
      y = factor[0]->solve(out.x);
    } else {
      for (int a = 0; a < 3; ++a) y.col(a) = factor[a]->solve(out.x.col(a));
    }
    removal(y);
    out.x = std::move(y);
    ++out.iterations;
  }
  removal(out.x, /*precise=*/true);
  out.iteration_seconds = since(t_iter);
  return out;
}

} // namespace dihedra::reconstruct::detail
