// SPDX-License-Identifier: GPL-3.0-or-later
#include "pcg.hpp"

#include <Eigen/Cholesky>

#include <cmath>

namespace dihedra::flatten::detail {

void SymmetricRows::build(const UpperMatrix& U) {
  const int n = static_cast<int>(U.cols());
  const int* up = U.outerIndexPtr();
  const int* ui = U.innerIndexPtr();
  std::vector<int> count(n, 0);
  for (int j = 0; j < n; ++j)
    for (int k = up[j]; k < up[j + 1]; ++k) {
      ++count[ui[k]];             // (i, j) in row i
      if (ui[k] != j) ++count[j];  // (j, i) in row j
    }
  outer_.assign(n + 1, 0);
  for (int i = 0; i < n; ++i) outer_[i + 1] = outer_[i] + count[i];
  inner_.resize(outer_[n]);
  from_upper_.resize(outer_[n]);
  std::vector<int> fill(outer_.begin(), outer_.end() - 1);
  // Column by column, so every row receives its entries in increasing column order.
  for (int j = 0; j < n; ++j)
    for (int k = up[j]; k < up[j + 1]; ++k) {
      const int i = ui[k];
      const int slot = fill[i]++;
      inner_[slot] = j;
      from_upper_[slot] = k;
    }
  for (int j = 0; j < n; ++j)
    for (int k = up[j]; k < up[j + 1]; ++k) {
      const int i = ui[k];
      if (i == j) continue;
      const int slot = fill[j]++;
      inner_[slot] = i;
      from_upper_[slot] = k;
    }
  values_.assign(outer_[n], 0.0);
}

void SymmetricRows::update(const UpperMatrix& U) {
  const double* v = U.valuePtr();
  for (std::size_t k = 0; k < values_.size(); ++k) values_[k] = v[from_upper_[k]];
}

void SymmetricRows::multiply(const Eigen::VectorXd& x, const Eigen::VectorXd& shift, Eigen::VectorXd& y) const {
  const int n = size();
  y.resize(n);
#pragma omp parallel for schedule(static) if (n >= 20000)
  for (int i = 0; i < n; ++i) {
    double s = shift[i] * x[i];
    for (int k = outer_[i]; k < outer_[i + 1]; ++k) s += values_[k] * x[inner_[k]];
    y[i] = s;
  }
}

Eigen::VectorXd SymmetricRows::diagonal() const {
  const int n = size();
  Eigen::VectorXd d = Eigen::VectorXd::Zero(n);
  for (int i = 0; i < n; ++i)
    for (int k = outer_[i]; k < outer_[i + 1]; ++k)
      if (inner_[k] == i) d[i] = values_[k];
  return d;
}

std::vector<Eigen::Matrix3d> SymmetricRows::inverse_diagonal_blocks(const Eigen::VectorXd& shift) const {
  const int n_blocks = size() / 3;
  std::vector<Eigen::Matrix3d> inverse(static_cast<std::size_t>(n_blocks));
  for (int b = 0; b < n_blocks; ++b) {
    Eigen::Matrix3d B = shift.segment<3>(3 * b).asDiagonal();
    for (int r = 0; r < 3; ++r)
      for (int k = outer_[3 * b + r]; k < outer_[3 * b + r + 1]; ++k)
        if (inner_[k] >= 3 * b && inner_[k] < 3 * b + 3) B(r, inner_[k] - 3 * b) += values_[k];
    const Eigen::LLT<Eigen::Matrix3d> llt(B);
    // Not positive definite (numerically): its diagonal alone, as Jacobi would.
    inverse[static_cast<std::size_t>(b)] = llt.info() == Eigen::Success ? Eigen::Matrix3d(llt.solve(Eigen::Matrix3d::Identity()))
                                                                        : Eigen::Matrix3d(B.diagonal().cwiseInverse().asDiagonal());
  }
  return inverse;
}

Preconditioner block_jacobi3(const SymmetricRows& M, const Eigen::VectorXd& shift) {
  return [inverse = M.inverse_diagonal_blocks(shift)](const Eigen::VectorXd& r, Eigen::VectorXd& z) {
    z.resize(r.size());
    for (std::size_t b = 0; b < inverse.size(); ++b) {
      const auto i = 3 * static_cast<Eigen::Index>(b);
      z.segment<3>(i) = inverse[b] * r.segment<3>(i);
    }
  };
}

PcgResult pcg(const SymmetricRows& M, const Eigen::VectorXd& shift, const Eigen::VectorXd& b, Eigen::VectorXd& x,
              double tolerance, int max_iterations, const Preconditioner& precondition) {
  PcgResult out;
  Eigen::VectorXd inv_diag;
  if (!precondition) inv_diag = (M.diagonal() + shift).cwiseInverse();
  const auto apply = [&](const Eigen::VectorXd& r, Eigen::VectorXd& z) {
    if (precondition) precondition(r, z);
    else z = inv_diag.cwiseProduct(r);
  };
  x.setZero(b.size());
  Eigen::VectorXd r = b, z, p, q;
  apply(r, z);
  p = z;
  const double b_norm = b.norm();
  if (!(b_norm > 0)) return out;
  double rz = r.dot(z);
  while (out.iterations < max_iterations) {
    M.multiply(p, shift, q);
    const double pq = p.dot(q);
    if (!(pq > 0)) break;  // not positive definite along p (numerically): stop with what we have
    const double a = rz / pq;
    x += a * p;
    r -= a * q;
    ++out.iterations;
    out.relative_residual = r.norm() / b_norm;
    if (out.relative_residual <= tolerance) break;
    apply(r, z);
    const double rz_new = r.dot(z);
    p = z + (rz_new / rz) * p;
    rz = rz_new;
  }
  return out;
}

} // namespace dihedra::flatten::detail
