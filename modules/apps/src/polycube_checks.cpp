// SPDX-License-Identifier: GPL-3.0-or-later
#include "polycube_checks.hpp"

#include <dihedra/format/polycube_labels.hpp>

#include <Eigen/Geometry>

#include <numbers>
#include <utility>

namespace dihedra::apps::detail {

// Patches whose boundary loops cannot be axis-aligned polygons: each change of side is a
// corner turning left or right by 90 degrees; a loop must turn by +-360 degrees in all
// (Sigma over the loops of (left - right) = 4 (2 - loops) for a planar patch), and two
// consecutive sides must not be parallel. Returns a flag per patch.
std::vector<char> bad_turning(const std::vector<int>& label, const std::vector<PatchBoundary>& boundaries) {
  const int n = static_cast<int>(label.size());
  std::vector<char> bad(n, 0);
  for (int p = 0; p < n; ++p) {
    const PatchBoundary& b = boundaries[p];
    if (b.loops.empty()) continue;
    bad[p] = b.broken;
    int sum = 0;
    const Eigen::Vector3d np = format::axis_of_label(label[p]);
    for (const auto& loop : b.loops)
      for (std::size_t j = 0; j < loop.size() && loop.size() > 1; ++j) {
        const Side& a = loop[j];
        const Side& c = loop[(j + 1) % loop.size()];
        if (axis_of(label[a.neighbour]) == axis_of(label[c.neighbour])) bad[p] = 1;
        else sum += a.tangent.cross(c.tangent).dot(np) > 0 ? 1 : -1;
      }
    if (sum != 4 * (2 - static_cast<int>(b.loops.size()))) bad[p] = 1;
  }
  return bad;
}

// A global condition no patch can check alone: on a polycube every patch is the plane
// x_axis = h (its height), and a side along axis a runs from the corner on its previous
// neighbour's plane to the one on its next neighbour's, both a-planes: walked in +a, the next
// neighbour's height exceeds the previous one's. Per axis these orders must admit heights,
// i.e. form no cycle (a side whose two ends lie on one plane, of length 0, is a cycle of
// one). Returns the patches on a cycle or ordered above one (0: heights exist; the polygons
// may still overlap, so this is necessary, not sufficient).
int height_conflicts(const std::vector<int>& label, const std::vector<PatchBoundary>& boundaries) {
  const int n = static_cast<int>(label.size());
  std::vector<std::vector<int>> below(n);  // q in below[p]: h(p) < h(q), same axis
  std::vector<int> indegree(n, 0);
  std::vector<char> self(n, 0);
  for (const PatchBoundary& b : boundaries)
    for (const auto& loop : b.loops) {
      const std::size_t m = loop.size();
      if (m < 3) continue;  // flagged by bad_turning
      for (std::size_t j = 0; j < m; ++j) {
        const int prev = loop[(j + m - 1) % m].neighbour, next = loop[(j + 1) % m].neighbour;
        const Eigen::Vector3d& t = loop[j].tangent;
        int a = 0;
        t.cwiseAbs().maxCoeff(&a);
        if (axis_of(label[prev]) != a || axis_of(label[next]) != a) continue;  // parallel sides: bad_turning
        if (prev == next) { self[prev] = 1; continue; }
        const auto [lo, hi] = t[a] > 0 ? std::pair{prev, next} : std::pair{next, prev};
        below[lo].push_back(hi);
        ++indegree[hi];
      }
    }
  // Kahn's algorithm: what is never freed lies on (or after) a cycle.
  std::vector<int> ready;
  for (int p = 0; p < n; ++p)
    if (indegree[p] == 0) ready.push_back(p);
  std::vector<char> freed(n, 0);
  while (!ready.empty()) {
    const int p = ready.back();
    ready.pop_back();
    freed[p] = 1;
    for (const int q : below[p])
      if (--indegree[q] == 0) ready.push_back(q);
  }
  int conflicts = 0;
  for (int p = 0; p < n; ++p) conflicts += !freed[p] || self[p];
  return conflicts;
}

int turn_conflicts(const DihedralAngles& A, const angles::Topology& topo, const std::vector<format::EdgeSum>& sums) {
  constexpr double kPi = std::numbers::pi, kMargin = 0.25;
  int conflicts = 0;
  for (const auto& e : sums) {
    const int id = topo.find_edge(e.a, e.b);
    if (id < 0 || !topo.edge_on_boundary[id] || std::abs(e.value - kPi) < 1e-9) continue;
    const double sum = angles::wheel_angle_sum(A, topo, id);
    conflicts += e.value < kPi ? sum > kPi + kMargin : sum < kPi - kMargin;
  }
  return conflicts;
}

} // namespace dihedra::apps::detail
