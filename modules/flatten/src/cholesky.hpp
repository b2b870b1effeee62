// SPDX-License-Identifier: GPL-3.0-or-later
// Sparse Cholesky for the Gauss-Newton systems: one symbolic analysis (CHOLMOD, fill-reducing
// ordering) for a fixed pattern, then one numeric factorization per iteration. cholmod.h
// stays inside cholesky.cpp.
#pragma once
#include <Eigen/Core>
#include <Eigen/SparseCore>
#include <memory>

namespace dihedra::flatten::detail {

/// Upper triangle of a symmetric matrix, compressed by columns.
using UpperMatrix = Eigen::SparseMatrix<double, Eigen::ColMajor, int>;

class Cholesky {
public:
  Cholesky();
  ~Cholesky();
  Cholesky(const Cholesky&) = delete;
  Cholesky& operator=(const Cholesky&) = delete;
  /// Symbolic analysis of the pattern of `upper` (values ignored). @throw SolverError
  void analyze(const UpperMatrix& upper);
  /// Numeric factorization; false when the matrix is not positive definite.
  [[nodiscard]] bool factorize(const UpperMatrix& upper);
  /// Solve with the last successful factorization. @throw SolverError
  Eigen::VectorXd solve(const Eigen::VectorXd& b) const;
  /// nnz of the factor and flops of one factorization, from the analysis (for reports and
  /// for choosing between this and an iterative solver).
  double factor_nonzeros() const;
  double factor_flops() const;
private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

} // namespace dihedra::flatten::detail
