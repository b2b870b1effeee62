// SPDX-License-Identifier: GPL-3.0-or-later
// Local repair of tangles (untangle.hpp, repair_tangles): placement coding's decoded meshes
// (apps, quantize) and reconstructions of fields that flattening did not make consistent.
#include <dihedra/angles/dihedral.hpp>
#include <dihedra/flatten/untangle.hpp>

#include <Eigen/Geometry>

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <utility>
#include <vector>

namespace dihedra::flatten {

namespace {

using Vec = Eigen::Vector3d;

/// An edge wound once: its wheel's angles sum to about 2 pi inside, to below 2 pi on the boundary.
bool wound_once(double sum, bool interior) {
  return interior ? std::abs(sum - 2 * std::numbers::pi) < std::numbers::pi : sum < 2 * std::numbers::pi;
}

/// What the repair asks of positions P: every tet clear of flat against its reference, and
/// every edge wound once (repair_tangles).
class RepairCheck {
public:
  RepairCheck(const TetIndices& T, const angles::Topology& topo, const Positions& reference, double volume_ratio)
      : T_(T), topo_(topo), reference_(reference), volume_ratio_(volume_ratio), vertex_tets_(T, static_cast<int>(reference.rows())) {}
  const VertexTets& vertex_tets() const { return vertex_tets_; }

  bool tet_clear(const Positions& P, Eigen::Index t) const {
    const Eigen::Vector4i tet = T_.row(t).transpose();
    return signed_volume(P, tet) > volume_ratio_ * std::max(signed_volume(reference_, tet), 0.0);
  }
  /// Whether edge e is wound once, its wheel's angles given by angle(tet, column).
  template <class Angle>
  bool edge_clear(int e, const Angle& angle) const {
    double sum = 0;
    for (const angles::WheelEntry& w : topo_.wheel_of(e)) sum += angle(w.tet, w.column);
    return wound_once(sum, !topo_.edge_on_boundary[static_cast<std::size_t>(e)]);
  }
  /// The tets to repair: those not clear, and every tet around an edge not wound once (the
  /// angles of every tet computed once).
  std::vector<int> bad_tets(const Positions& P) const {
    std::vector<char> bad(static_cast<std::size_t>(T_.rows()), 0);
    for (Eigen::Index t = 0; t < T_.rows(); ++t) bad[static_cast<std::size_t>(t)] = !tet_clear(P, t);
    const DihedralAngles theta = angles::dihedral_angles(P, T_);
    const auto angle = [&theta](int t, int column) { return theta(t, column); };
    for (int e = 0; e < topo_.n_edges(); ++e)
      if (!edge_clear(e, angle))
        for (int k = topo_.wheel_offsets[static_cast<std::size_t>(e)]; k < topo_.wheel_offsets[static_cast<std::size_t>(e) + 1]; ++k)
          bad[static_cast<std::size_t>(topo_.wheel[static_cast<std::size_t>(k)].tet)] = 1;
    std::vector<int> out;
    for (int t = 0; t < T_.rows(); ++t)
      if (bad[static_cast<std::size_t>(t)]) out.push_back(t);
    return out;
  }
  /// Whether every tet of v and every edge of those tets is clear (the angles of the tets
  /// around those edges only: one vertex moved).
  bool vertex_clear(const Positions& P, int v) const {
    const auto angle = [&](int t, int column) {
      std::array<Vec, 4> p;
      for (int i = 0; i < 4; ++i) p[static_cast<std::size_t>(i)] = P.row(T_(t, i)).transpose();
      double theta[6];
      (void)angles::tet_dihedral_angles(p, theta);
      return theta[column];
    };
    for (const int t : vertex_tets_.of(v)) {
      if (!tet_clear(P, t)) return false;
      for (int c = 0; c < 6; ++c)
        if (!edge_clear(topo_.edge_of_angle(t, c), angle)) return false;
    }
    return true;
  }

private:
  const TetIndices& T_;
  const angles::Topology& topo_;
  const Positions& reference_;
  double volume_ratio_;
  VertexTets vertex_tets_;
};

/// The start of the free vertices: their reference positions moved by P's drift from the
/// reference, interpolated from the pinned vertices (Gauss-Seidel averages over the tets'
/// vertices). A tangled region's own positions keep its tangle (a wheel wound twice stays
/// wound); the reference's do not, and the drift makes them fit among the pinned ones.
void start_from_reference(const TetIndices& T, const Positions& R, const VertexTets& vertex_tets, const std::vector<char>& free,
                          Positions& P) {
  Positions drift = P - R;
  std::vector<int> order;
  for (int v = 0; v < P.rows(); ++v)
    if (free[static_cast<std::size_t>(v)]) order.push_back(v), drift.row(v).setZero();
  for (int sweep = 0; sweep < 50; ++sweep)
    for (const int u : order) {
      Eigen::RowVector3d sum = Eigen::RowVector3d::Zero();
      int n = 0;
      for (const int t : vertex_tets.of(u))
        for (int i = 0; i < 4; ++i)
          if (T(t, i) != u) sum += drift.row(T(t, i)), ++n;
      if (n) drift.row(u) = sum / n;
    }
  for (const int u : order) P.row(u) = R.row(u) + drift.row(u);
}

/// Untangle the free vertices of P among the tets that have one (the others cannot change):
/// each tet towards its reference shape and size; when that does not untangle, towards the
/// regular tet of the mean volume, which L-BFGS handles better on tangled slivers.
void untangle_free(const TetIndices& T, const Positions& R, const std::vector<char>& free, double min_det, Positions& P) {
  std::vector<int> tets, local(static_cast<std::size_t>(P.rows()), -1), global;
  for (Eigen::Index t = 0; t < T.rows(); ++t)
    if (free[static_cast<std::size_t>(T(t, 0))] || free[static_cast<std::size_t>(T(t, 1))] || free[static_cast<std::size_t>(T(t, 2))] ||
        free[static_cast<std::size_t>(T(t, 3))])
      tets.push_back(static_cast<int>(t));
  TetIndices sub(static_cast<Eigen::Index>(tets.size()), 4);
  for (std::size_t k = 0; k < tets.size(); ++k)
    for (int i = 0; i < 4; ++i) {
      int& id = local[static_cast<std::size_t>(T(tets[k], i))];
      if (id < 0) id = static_cast<int>(global.size()), global.push_back(T(tets[k], i));
      sub(static_cast<Eigen::Index>(k), i) = id;
    }
  Positions X(static_cast<Eigen::Index>(global.size()), 3), Rs(static_cast<Eigen::Index>(global.size()), 3);
  std::vector<char> pinned(global.size());
  for (std::size_t k = 0; k < global.size(); ++k) {
    X.row(static_cast<Eigen::Index>(k)) = P.row(global[k]);
    Rs.row(static_cast<Eigen::Index>(k)) = R.row(global[k]);
    pinned[k] = !free[static_cast<std::size_t>(global[k])];
  }
  // Partial progress is kept: the caller takes the result only when fewer tets are left to
  // repair, and the next round starts from it.
  UntangleSettings settings;
  settings.reference = &Rs;
  settings.min_det = min_det;
  settings.keep_partial = true;
  if (!untangle_positions(sub, X, pinned, settings).untangled) {
    settings.reference = nullptr;
    settings.min_det = 0;
    (void)untangle_positions(sub, X, pinned, settings);
  }
  for (std::size_t k = 0; k < global.size(); ++k) P.row(global[k]) = X.row(static_cast<Eigen::Index>(k));
}

/// Each moved vertex, nearest first, goes back to its old position when everything around it
/// stays clear there (the untangler moves every free vertex; callers may pay for each move).
void revert_unneeded_moves(const RepairCheck& check, const Positions& old, Positions& P) {
  std::vector<std::pair<double, int>> moved;
  for (int v = 0; v < P.rows(); ++v)
    if (P.row(v) != old.row(v)) moved.emplace_back((P.row(v) - old.row(v)).squaredNorm(), v);
  std::sort(moved.begin(), moved.end());
  for (const auto& [distance, v] : moved) {
    const Eigen::RowVector3d kept = P.row(v);
    P.row(v) = old.row(v);
    if (!check.vertex_clear(P, v)) P.row(v) = kept;
  }
}

} // namespace

RepairOutcome repair_tangles(const TetIndices& T, const angles::Topology& topology, const Positions& reference, Positions& P,
                             const RepairSettings& settings) {
  const RepairCheck check(T, topology, reference, settings.volume_ratio);
  const VertexTets& vertex_tets = check.vertex_tets();
  const Positions old = P;
  std::vector<char> free(static_cast<std::size_t>(P.rows()), 0);
  std::vector<int> bad = check.bad_tets(P);
  RepairOutcome out;
  out.bad_before = static_cast<int>(bad.size());
  for (; out.rounds < settings.rounds && !bad.empty(); ++out.rounds) {
    // Free the vertices of the tets to repair and the ring around them, then one more ring
    // around everything free at each later round.
    std::vector<int> seeds;
    for (int v = 0; v < P.rows(); ++v)
      if (free[static_cast<std::size_t>(v)]) seeds.push_back(v);
    const auto release = [&](int v) { free[static_cast<std::size_t>(v)] = !settings.fixed || !(*settings.fixed)[static_cast<std::size_t>(v)]; };
    for (const int t : bad)
      for (int i = 0; i < 4; ++i) release(T(t, i));
    for (const int u : seeds)
      for (const int s : vertex_tets.of(u))
        for (int j = 0; j < 4; ++j) release(T(s, j));
    Positions Q = P;
    start_from_reference(T, reference, vertex_tets, free, Q);
    untangle_free(T, reference, free, settings.min_det, Q);
    if (std::vector<int> left = check.bad_tets(Q); left.size() < bad.size()) P = std::move(Q), bad = std::move(left);
  }
  out.bad_after = static_cast<int>(bad.size());
  out.repaired = bad.empty();
  if (out.repaired) revert_unneeded_moves(check, old, P);
  for (int v = 0; v < P.rows(); ++v) out.n_moved += P.row(v) != old.row(v);
  return out;
}

} // namespace dihedra::flatten
