// SPDX-License-Identifier: GPL-3.0-or-later
// Energy (6) over the angles: E = alpha f + |c|^2 + |min(d, 0)|^2, its gradient and the
// diagonal of its Gauss-Newton Hessian (the L-BFGS preconditioner).
#pragma once
#include "problem.hpp"

namespace dihedra::flatten::detail {

/// Column access to a row-major matrix with a fixed pattern: for column j the positions of
/// its entries in the value array and their rows. Built once; lets J^T v run in parallel
/// with a fixed summation order (deterministic).
struct ColumnIndex {
  std::vector<int> start, value, row;
  void build(const angles::SparseRowMatrix& J);
  /// out = J^T v.
  void transpose_times(const angles::SparseRowMatrix& J, const Eigen::VectorXd& v, Eigen::VectorXd& out) const;
};

/// Violations per family from already evaluated residuals (same rules as angles::violations).
angles::Violations violations_of(const Problem& problem, const Eigen::VectorXd& c, const Eigen::VectorXd& d);

class AngleEnergy {
public:
  explicit AngleEnergy(const Problem& problem);
  /// Theta* of the current phase.
  void set_target(const DihedralAngles& target) { target_ = target; }
  const DihedralAngles& target() const { return target_; }

  /// E at `theta` (#T x 6); keeps the residuals for gradient() and violations().
  double value(const DihedralAngles& theta);
  /// Gradient of E (6 #T, flattened row by row) at the last value() point.
  void gradient(Eigen::VectorXd& g);
  /// Diagonal of alpha W + Jc^T Jc + Jd_active^T Jd_active at the last gradient() point.
  void gauss_newton_diagonal(Eigen::VectorXd& D) const;
  /// Violations at the last value() point.
  angles::Violations violations() const { return violations_of(problem_, c_, d_); }

private:
  const Problem& problem_;
  DihedralAngles target_, theta_;
  Eigen::VectorXd c_, d_, dneg_;
  angles::SparseRowMatrix Jc_, Jd_;
  ColumnIndex cols_c_, cols_d_;
};

/// Angles as one vector (6 #T) and back: DihedralAngles is row major, so this is a view.
inline Eigen::Map<Eigen::VectorXd> as_vector(DihedralAngles& a) { return {a.data(), a.size()}; }
inline Eigen::Map<const Eigen::VectorXd> as_vector(const DihedralAngles& a) { return {a.data(), a.size()}; }

} // namespace dihedra::flatten::detail
