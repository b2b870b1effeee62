// SPDX-License-Identifier: GPL-3.0-or-later
#include "polycube_snap.hpp"

#include "polycube_checks.hpp"  // axis_of

#include <dihedra/angles/dihedral.hpp>
#include <dihedra/flatten/untangle.hpp>

#include <Eigen/CholmodSupport>
#include <Eigen/Sparse>

#include <algorithm>
#include <cmath>

namespace dihedra::apps::detail {

namespace {
using SparseMatrix = Eigen::SparseMatrix<double>;

// The boundary vertices' moves onto their patches' planes (rows of other vertices 0), and which
// vertices are held (on the boundary, or on no edge: the extension has nothing to say there).
Eigen::MatrixXd plane_moves(const Positions& V, const std::vector<std::vector<int>>& patches_of,
                            const std::vector<int>& patch_label, const angles::Topology& topo, std::vector<char>& held) {
  const std::size_t n_patches = patch_label.size();
  const Eigen::Index nv = V.rows();
  // Each patch's height: the mean of its vertices' coordinate along its axis (a vertex once).
  std::vector<double> height(n_patches, 0.0), count(n_patches, 0.0);
  for (Eigen::Index v = 0; v < nv; ++v)
    for (const int p : patches_of[v]) {
      height[p] += V(v, axis_of(patch_label[p]));
      count[p] += 1;
    }
  for (std::size_t p = 0; p < n_patches; ++p) height[p] /= std::max(count[p], 1.0);
  Eigen::MatrixXd D = Eigen::MatrixXd::Zero(nv, 3);
  held.assign(static_cast<std::size_t>(nv), 1);
  for (const auto& [a, b] : topo.edges) held[a] = held[b] = 0;
  for (Eigen::Index v = 0; v < nv; ++v) {
    if (patches_of[v].empty()) continue;
    held[v] = 1;
    Eigen::Vector3d target = Eigen::Vector3d::Zero(), n = Eigen::Vector3d::Zero();
    for (const int p : patches_of[v]) {
      target[axis_of(patch_label[p])] += height[p];
      n[axis_of(patch_label[p])] += 1;
    }
    for (int axis = 0; axis < 3; ++axis)
      if (n[axis] > 0) D(v, axis) = target[axis] / n[axis] - V(v, axis);
  }
  return D;
}

// The held rows of D carried into the others: the harmonic extension of the tet edge graph
// (uniform weights: the moves are small and smooth, and the extension has to be positive definite
// whatever the tets' shapes, which the cotangent weights of slivers are not).
bool extend_harmonically(const angles::Topology& topo, const std::vector<char>& held, Eigen::MatrixXd& D) {
  const Eigen::Index nv = D.rows();
  std::vector<int> index(static_cast<std::size_t>(nv), -1);
  int n_free = 0;
  for (Eigen::Index v = 0; v < nv; ++v)
    if (!held[v]) index[v] = n_free++;
  if (n_free == 0) return true;
  std::vector<Eigen::Triplet<double>> entries;
  Eigen::MatrixXd rhs = Eigen::MatrixXd::Zero(n_free, 3);
  for (const auto& [a, b] : topo.edges)
    for (const auto& [p, q] : {std::pair{a, b}, std::pair{b, a}}) {
      if (index[p] < 0) continue;
      entries.emplace_back(index[p], index[p], 1.0);
      if (index[q] >= 0) entries.emplace_back(index[p], index[q], -1.0);
      else rhs.row(index[p]) += D.row(q);
    }
  SparseMatrix L(n_free, n_free);
  L.setFromTriplets(entries.begin(), entries.end());
  Eigen::CholmodSupernodalLLT<SparseMatrix, Eigen::Lower> solver;
  solver.cholmod().print = 0;
  solver.compute(L);
  if (solver.info() != Eigen::Success) return false;
  const Eigen::MatrixXd x = solver.solve(rhs);
  if (solver.info() != Eigen::Success || !x.allFinite()) return false;
  for (Eigen::Index v = 0; v < nv; ++v)
    if (index[v] >= 0) D.row(v) = x.row(index[v]);
  return true;
}

} // namespace

double largest_sum_violation(const Positions& V, const TetIndices& T, const angles::Topology& topo,
                             const std::vector<format::EdgeSum>& sums) {
  const DihedralAngles A = angles::dihedral_angles(V, T);
  double worst = 0;
  for (const auto& e : sums) {
    const int id = topo.find_edge(e.a, e.b);
    if (id >= 0) worst = std::max(worst, std::abs(angles::wheel_angle_sum(A, topo, id) - e.value));
  }
  return worst;
}

SnapOutcome snap_to_patch_planes(const TetIndices& T, const angles::Topology& topo,
                                 const std::vector<std::vector<int>>& patches_of_vertex, const std::vector<int>& patch_label,
                                 const std::vector<format::EdgeSum>& sums, Positions& V) {
  SnapOutcome out;
  std::vector<char> held;
  Eigen::MatrixXd D = plane_moves(V, patches_of_vertex, patch_label, topo, held);
  const double diagonal = (V.colwise().maxCoeff() - V.colwise().minCoeff()).norm();
  out.move = diagonal > 0 ? D.rowwise().norm().maxCoeff() / diagonal : 0;
  if (!extend_harmonically(topo, held, D)) return out;
  Positions snapped = V + D;
  out.n_inverted = angles::tet_quality(snapped, T).n_inverted;
  // The repair is local: a snap that inverts more than a few tets in a hundred is not a small
  // correction of a near-polycube (measured on the surfaces of ../shared/data: 0 to 5 of up to
  // 43k), and mending it with the boundary held would be long and fail.
  if (out.n_inverted > 10 + T.rows() / 100) return out;
  flatten::RepairSettings settings;
  settings.fixed = &held;  // the boundary stays on its planes
  const auto repair = flatten::repair_tangles(T, topo, V, snapped, settings);
  out.n_repair_moved = repair.n_moved;
  if (!repair.repaired || !snapped.allFinite() || angles::tet_quality(snapped, T).n_inverted > 0) return out;
  out.violation_before = largest_sum_violation(V, T, topo, sums);
  out.violation_after = largest_sum_violation(snapped, T, topo, sums);
  if (out.violation_after >= out.violation_before) return out;
  V = std::move(snapped);
  out.kept = true;
  return out;
}

} // namespace dihedra::apps::detail
