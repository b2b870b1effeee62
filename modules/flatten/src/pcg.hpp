// SPDX-License-Identifier: GPL-3.0-or-later
// Preconditioned conjugate gradients for the damped Gauss-Newton systems (H + lambda D) x = b
// when a sparse factorization would cost too much (3-D fill grows faster than the mesh).
#pragma once
#include "cholesky.hpp"

#include <Eigen/Core>
#include <functional>
#include <vector>

namespace dihedra::flatten::detail {

/// Both triangles of a symmetric matrix whose upper triangle is `upper`, compressed by rows,
/// refreshed from the upper values without reallocating; row-parallel, deterministic products.
class SymmetricRows {
public:
  /// Build the pattern (and the map from upper entries to full entries).
  void build(const UpperMatrix& upper);
  /// Copy the values of `upper` (same pattern as build()).
  void update(const UpperMatrix& upper);
  /// y = (M + diag(shift)) x.
  void multiply(const Eigen::VectorXd& x, const Eigen::VectorXd& shift, Eigen::VectorXd& y) const;
  int size() const { return static_cast<int>(outer_.size()) - 1; }
  Eigen::VectorXd diagonal() const;
  /// The inverses of the 3x3 diagonal blocks of M + diag(shift), block b on unknowns 3b..3b+2
  /// (size() a multiple of 3).
  std::vector<Eigen::Matrix3d> inverse_diagonal_blocks(const Eigen::VectorXd& shift) const;
private:
  std::vector<int> outer_, inner_, from_upper_;  // from_upper_[k]: upper entry of full entry k
  std::vector<double> values_;
};

struct PcgResult {
  int iterations = 0;
  double relative_residual = 0;
};

/// z = P^-1 r for a symmetric positive definite P approximating the matrix.
using Preconditioner = std::function<void(const Eigen::VectorXd& r, Eigen::VectorXd& z)>;

/// Block Jacobi on groups of 3 unknowns (a vertex's x, y, z): z_b = B_b^-1 r_b with B_b the
/// 3x3 diagonal blocks of M + diag(shift).
Preconditioner block_jacobi3(const SymmetricRows& M, const Eigen::VectorXd& shift);

/// Solve (M + diag(shift)) x = b from x = 0 by preconditioned conjugate gradients until
/// |r| <= tolerance |b| or max_iterations; `precondition` empty = Jacobi.
PcgResult pcg(const SymmetricRows& M, const Eigen::VectorXd& shift, const Eigen::VectorXd& b, Eigen::VectorXd& x,
              double tolerance, int max_iterations, const Preconditioner& precondition = {});

} // namespace dihedra::flatten::detail
