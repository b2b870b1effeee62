// SPDX-License-Identifier: GPL-3.0-or-later
#include "fixed.hpp"

#include <dihedra/core/errors.hpp>

namespace dihedra::reconstruct::detail {

void solve_with_fixed(const std::vector<SparseMatrix>& normal, const std::vector<char>& fixed, Coordinates& x) {
  const int n = static_cast<int>(fixed.size());
  std::vector<int> free_id(n, -1);
  int n_free = 0;
  for (int v = 0; v < n; ++v)
    if (!fixed[v]) free_id[v] = n_free++;
  if (n_free == 0) return;

  const bool shared = normal.size() == 1;
  for (size_t m = 0; m < normal.size(); ++m) {
    // Split N into the free block N_ff and the right-hand side -N_fk x_k in one pass.
    std::vector<Eigen::Triplet<double>> triplets;
    triplets.reserve(normal[m].nonZeros());
    Eigen::MatrixXd rhs = Eigen::MatrixXd::Zero(n_free, shared ? 3 : 1);
    for (int col = 0; col < normal[m].outerSize(); ++col) {
      for (SparseMatrix::InnerIterator it(normal[m], col); it; ++it) {
        const int row = static_cast<int>(it.row());
        if (free_id[row] < 0) continue;
        if (free_id[col] >= 0) {
          triplets.emplace_back(free_id[row], free_id[col], it.value());
        } else if (shared) {
          rhs.row(free_id[row]) -= it.value() * x.row(col);
        } else {
          rhs(free_id[row], 0) -= it.value() * x(col, static_cast<int>(m));
        }
      }
    }
    SparseMatrix nff(n_free, n_free);
    nff.setFromTriplets(triplets.begin(), triplets.end());
    const SparseCholesky llt(nff, 0.0,
                             "fixed-vertex reconstruction (the fixed vertices must pin every connected part)");
    const Eigen::MatrixXd sol = llt.solve(rhs);
    for (int v = 0; v < n; ++v) {
      if (free_id[v] < 0) continue;
      if (shared)
        x.row(v) = sol.row(free_id[v]);
      else
        x(v, static_cast<int>(m)) = sol(free_id[v], 0);
    }
  }
}

} // namespace dihedra::reconstruct::detail
