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
