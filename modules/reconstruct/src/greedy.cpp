// SPDX-License-Identifier: GPL-3.0-or-later
#include "greedy.hpp"

#include <dihedra/core/local_edges.hpp>

#include <queue>
#include <vector>

namespace dihedra::reconstruct::detail {

Coordinates greedy_layout(const TetIndices& T, int n_vertices, const angles::Topology& topology,
                          const LocalConstructions& local) {
  Coordinates x = Coordinates::Zero(n_vertices, 3);
  const int n = static_cast<int>(T.rows());
  if (n == 0) return x;
  std::vector<char> placed(n_vertices, 0), reached(n, 0);
  for (int i = 0; i < 4; ++i) {
    x.row(T(0, i)) = local.layout[0].row(i);
    placed[T(0, i)] = 1;
  }
  std::queue<int> queue;
  queue.push(0);
  reached[0] = 1;
  while (!queue.empty()) {
    const int t = queue.front();
    queue.pop();
    for (int f = 0; f < 4; ++f) {
      const int u = topology.neighbor(t, f);
      if (u < 0 || reached[u]) continue;
      reached[u] = 1;
      queue.push(u);
      // The shared triangle: vertices of face f of t, all placed since t is.
      Eigen::Matrix3d from, to;
      int apex = -1;
      for (int i = 0; i < 4; ++i) {
        const int v = T(u, i);
        bool shared = false;
        for (int k = 0; k < 3; ++k) {
          if (T(t, kFaceVertices[f][k]) != v) continue;
          from.row(k) = local.layout[u].row(i);
          to.row(k) = x.row(v);
          shared = true;
        }
        if (!shared) apex = i;
      }
      const int va = T(u, apex);
      if (placed[va]) continue;  // first placement wins: the greedy layout never revises
      x.row(va) = glue_apex(from, local.layout[u].row(apex).transpose(), to).transpose();
      placed[va] = 1;
    }
  }
  return x;
}

} // namespace dihedra::reconstruct::detail
