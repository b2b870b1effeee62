// SPDX-License-Identifier: GPL-3.0-or-later
#include "fixed.hpp"

#include <dihedra/core/errors.hpp>
#include <dihedra/core/union_find.hpp>

#include <algorithm>
#include <map>

namespace dihedra::reconstruct::detail {

void solve_columns_with_fixed(const SparseMatrix& normal, const std::vector<char>& fixed, const std::vector<int>& columns,
                              Coordinates& x) {
  const int n = static_cast<int>(fixed.size());
  std::vector<int> free_id(n, -1);
  int n_free = 0;
  for (int v = 0; v < n; ++v)
    if (!fixed[v]) free_id[v] = n_free++;
  if (n_free == 0) return;
  const int nc = static_cast<int>(columns.size());
  // Split N into the free block N_ff and the right-hand side -N_fk x_k in one pass.
  std::vector<Eigen::Triplet<double>> triplets;
  triplets.reserve(normal.nonZeros());
  Eigen::MatrixXd rhs = Eigen::MatrixXd::Zero(n_free, nc);
  for (int col = 0; col < normal.outerSize(); ++col) {
    for (SparseMatrix::InnerIterator it(normal, col); it; ++it) {
      const int row = static_cast<int>(it.row());
      if (free_id[row] < 0) continue;
      if (free_id[col] >= 0) {
        triplets.emplace_back(free_id[row], free_id[col], it.value());
      } else {
        for (int k = 0; k < nc; ++k) rhs(free_id[row], k) -= it.value() * x(col, columns[k]);
      }
    }
  }
  SparseMatrix nff(n_free, n_free);
  nff.setFromTriplets(triplets.begin(), triplets.end());
  const SparseCholesky llt(nff, 0.0, "fixed-vertex reconstruction (the fixed vertices must pin every connected part)");
  const Eigen::MatrixXd sol = llt.solve(rhs);
  for (int v = 0; v < n; ++v)
    if (free_id[v] >= 0)
      for (int k = 0; k < nc; ++k) x(v, columns[k]) = sol(free_id[v], k);
}

void solve_with_fixed(const std::vector<SparseMatrix>& normal, const std::vector<char>& fixed, Coordinates& x) {
  if (normal.size() == 1) {
    solve_columns_with_fixed(normal[0], fixed, {0, 1, 2}, x);
    return;
  }
  for (int m = 0; m < static_cast<int>(normal.size()); ++m) solve_columns_with_fixed(normal[m], fixed, {m}, x);
}

double snap_to_planes(const std::vector<SparseMatrix>& normal, const std::vector<LabelledFace>& faces, Coordinates& x) {
  const int n = static_cast<int>(x.rows());
  const Coordinates before = x;
  for (int a = 0; a < 3; ++a) {
    UnionFind groups(n);
    std::vector<char> on_axis(n, 0);
    for (const LabelledFace& f : faces) {
      if (f.label / 2 != a) continue;
      for (int k = 0; k < 3; ++k) {
        on_axis[f.v[k]] = 1;
        groups.unite(f.v[k], f.v[(k + 1) % 3]);
      }
    }
    if (std::find(on_axis.begin(), on_axis.end(), 1) == on_axis.end()) continue;  // no plane pins this coordinate
    std::map<int, std::pair<double, int>> height;  // group root -> (sum, count)
    for (int v = 0; v < n; ++v)
      if (on_axis[v]) {
        auto& h = height[groups.find(v)];
        h.first += x(v, a);
        ++h.second;
      }
    for (int v = 0; v < n; ++v)
      if (on_axis[v]) {
        const auto& h = height.at(groups.find(v));
        x(v, a) = h.first / h.second;
      }
    solve_columns_with_fixed(normal[static_cast<std::size_t>(a)], on_axis, {a}, x);
  }
  return (x - before).rowwise().norm().maxCoeff();
}

} // namespace dihedra::reconstruct::detail
