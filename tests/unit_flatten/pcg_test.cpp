// SPDX-License-Identifier: GPL-3.0-or-later
// The linear algebra of the Gauss-Newton steps: symmetric products, PCG and the Cholesky wrapper.
#include "cholesky.hpp"
#include "pcg.hpp"

#include <doctest/doctest.h>

#include <random>

using namespace dihedra::flatten::detail;

namespace {
/// Upper triangle of a random sparse SPD matrix (a 1-D Laplacian-like band plus random couplings).
UpperMatrix random_spd(int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> pick(0, n - 1);
  std::vector<Eigen::Triplet<double>> t;
  Eigen::VectorXd diag = Eigen::VectorXd::Constant(n, 1e-3);
  const auto couple = [&](int i, int j, double w) {
    if (i == j) return;
    t.emplace_back(std::min(i, j), std::max(i, j), -w);
    diag[i] += w;
    diag[j] += w;
  };
  for (int i = 0; i + 1 < n; ++i) couple(i, i + 1, 1.0);
  for (int k = 0; k < 3 * n; ++k) couple(pick(rng), pick(rng), 0.1);
  for (int i = 0; i < n; ++i) t.emplace_back(i, i, diag[i]);
  UpperMatrix U(n, n);
  U.setFromTriplets(t.begin(), t.end());
  return U;
}
} // namespace

TEST_CASE("flatten linear algebra: symmetric rows multiply like the full matrix") {
  const UpperMatrix U = random_spd(200, 1);
  SymmetricRows rows;
  rows.build(U);
  rows.update(U);
  const Eigen::VectorXd x = Eigen::VectorXd::LinSpaced(200, -1, 1);
  const Eigen::VectorXd shift = Eigen::VectorXd::Constant(200, 0.5);
  Eigen::VectorXd y;
  rows.multiply(x, shift, y);
  const Eigen::VectorXd expected = U.selfadjointView<Eigen::Upper>() * x + shift.cwiseProduct(x);
  CHECK((y - expected).lpNorm<Eigen::Infinity>() < 1e-12);
  CHECK((rows.diagonal() - U.diagonal()).lpNorm<Eigen::Infinity>() == 0);
}

TEST_CASE("flatten linear algebra: PCG and Cholesky agree") {
  const int n = 300;
  const UpperMatrix U = random_spd(n, 2);
  const Eigen::VectorXd b = Eigen::VectorXd::LinSpaced(n, 1, 2);
  const Eigen::VectorXd shift = Eigen::VectorXd::Zero(n);
  Cholesky chol;
  chol.analyze(U);
  REQUIRE(chol.factorize(U));
  CHECK(chol.factor_nonzeros() >= U.nonZeros());
  const Eigen::VectorXd direct = chol.solve(b);
  SymmetricRows rows;
  rows.build(U);
  rows.update(U);
  Eigen::VectorXd x;
  const PcgResult jacobi = pcg(rows, shift, b, x, 1e-10, 5000);
  CHECK(jacobi.relative_residual <= 1e-10);
  CHECK((x - direct).norm() <= 1e-6 * direct.norm());
  // Preconditioned by the exact factor, CG converges in one step.
  const PcgResult exact = pcg(rows, shift, b, x, 1e-10, 10, [&](const Eigen::VectorXd& r, Eigen::VectorXd& z) { z = chol.solve(r); });
  CHECK(exact.iterations == 1);
  // A matrix that is not positive definite is reported, not factored.
  UpperMatrix bad = U;
  bad.coeffRef(0, 0) = -1;
  CHECK_FALSE(chol.factorize(bad));
}

TEST_CASE("flatten linear algebra: block Jacobi inverts the 3x3 diagonal blocks") {
  const int n = 90;
  const UpperMatrix U = random_spd(n, 3);
  SymmetricRows rows;
  rows.build(U);
  rows.update(U);
  const Eigen::VectorXd shift = Eigen::VectorXd::LinSpaced(n, 0.1, 1);
  const UpperMatrix full = U.selfadjointView<Eigen::Upper>();
  const Eigen::MatrixXd A = Eigen::MatrixXd(full) + Eigen::MatrixXd(shift.asDiagonal());
  const std::vector<Eigen::Matrix3d> inverse = rows.inverse_diagonal_blocks(shift);
  REQUIRE(inverse.size() == static_cast<std::size_t>(n / 3));
  for (int b = 0; b < n / 3; ++b) {
    const Eigen::Matrix3d block = A.block<3, 3>(3 * b, 3 * b);
    CHECK((inverse[static_cast<std::size_t>(b)] * block - Eigen::Matrix3d::Identity()).norm() < 1e-12);
  }
  // On a block-diagonal matrix the preconditioner is the exact inverse: one CG step.
  std::vector<Eigen::Triplet<double>> t;
  for (int b = 0; b < n / 3; ++b)
    for (int i = 0; i < 3; ++i)
      for (int j = i; j < 3; ++j) t.emplace_back(3 * b + i, 3 * b + j, i == j ? 2.0 + b : 0.5);
  UpperMatrix D(n, n);
  D.setFromTriplets(t.begin(), t.end());
  SymmetricRows blocks;
  blocks.build(D);
  blocks.update(D);
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(n), b = Eigen::VectorXd::LinSpaced(n, 1, 2);
  Eigen::VectorXd x;
  CHECK(pcg(blocks, zero, b, x, 1e-12, 10, block_jacobi3(blocks, zero)).iterations == 1);
  CHECK(pcg(blocks, zero, b, x, 1e-12, 10).iterations > 1);  // plain Jacobi does not invert it
}
