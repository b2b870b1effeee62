// SPDX-License-Identifier: GPL-3.0-or-later
// RAII front of CHOLMOD (through Eigen's CholmodSupport): factor once, solve many times.
// cholmod.h stays inside sparse_cholesky.cpp.
#pragma once
#include <Eigen/Core>
#include <Eigen/SparseCore>
#include <memory>
#include <string>

namespace dihedra::reconstruct::detail {

using SparseMatrix = Eigen::SparseMatrix<double, Eigen::ColMajor, int>;

/// Cholesky factor of M + shift I for a symmetric positive definite sparse M (both triangles
/// stored or only the lower one).
class SparseCholesky {
public:
  /// @throw dihedra::SolverError naming `what` and CHOLMOD's status when M + shift I is not
  /// positive definite or CHOLMOD fails.
  SparseCholesky(const SparseMatrix& m, double shift, const std::string& what);
  ~SparseCholesky();
  SparseCholesky(const SparseCholesky&) = delete;
  SparseCholesky& operator=(const SparseCholesky&) = delete;
  /// Solve (M + shift I) X = B for every column of B. @throw dihedra::SolverError
  Eigen::MatrixXd solve(const Eigen::MatrixXd& b) const;
  Eigen::Index size() const;
private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::string what_;
};

} // namespace dihedra::reconstruct::detail
