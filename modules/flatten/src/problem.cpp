// SPDX-License-Identifier: GPL-3.0-or-later
#include "problem.hpp"

#include <dihedra/core/errors.hpp>
#include <dihedra/core/local_edges.hpp>

#include <fmt/core.h>

#include <algorithm>
#include <cmath>
#include <numbers>

namespace dihedra::flatten::detail {

const Eigen::Matrix<double, 6, 6>& objective_weight() {
  static const Eigen::Matrix<double, 6, 6> W = [] {
    // S (4 x 6): omega_i sums the angles on the three edges through vertex i.
    Eigen::Matrix<double, 4, 6> S = Eigen::Matrix<double, 4, 6>::Zero();
    for (int c = 0; c < 6; ++c)
      for (const int v : kEdgeVertices[c]) S(v, c) = 1;
    return Eigen::Matrix<double, 6, 6>(Eigen::Matrix<double, 6, 6>::Identity() + S.transpose() * S);
  }();
  return W;
}

double objective(const DihedralAngles& theta, const DihedralAngles& target) {
  const auto& W = objective_weight();
  double f = 0;
  for (Eigen::Index t = 0; t < theta.rows(); ++t) {
    const Eigen::Matrix<double, 6, 1> e = (theta.row(t) - target.row(t)).transpose();
    f += e.dot(W * e);
  }
  return f;
}

namespace {

// Rows of one Jacobian, classified by the tets of their pattern.
std::vector<RowInfo> classify(const angles::SparseRowMatrix& J, const angles::Topology& topo,
                              const std::function<angles::Family(int)>& family_of) {
  std::vector<RowInfo> rows(J.rows());
  for (int r = 0; r < J.rows(); ++r) {
    RowInfo& info = rows[r];
    info.family = family_of(r);
    int first_tet = -1, second_tet = -1, column = -1;
    bool single = true;
    for (angles::SparseRowMatrix::InnerIterator it(J, r); it; ++it) {
      const int t = static_cast<int>(it.col() / 6);
      if (first_tet < 0) { first_tet = t; column = static_cast<int>(it.col() % 6); }
      else if (t != first_tet) { single = false; if (second_tet < 0) second_tet = t; }
    }
    info.tet = single ? first_tet : -1;
    switch (info.family) {
      case angles::Family::facet: info.other = second_tet; info.tet = first_tet; break;
      case angles::Family::edge:
        info.other = first_tet >= 0 ? topo.edge_of_angle(first_tet, column) : -1;
        break;
      case angles::Family::bounds: info.other = column; break;
      default: break;
    }
  }
  return rows;
}

} // namespace

Problem::Problem(const format::AngleField& field, double theta_bound, double max_angle, double alpha)
    : field_(field), alpha_(alpha) {
  if (!(alpha > 0) || !std::isfinite(alpha))
    throw InvalidInput(fmt::format("flatten: alpha must be a positive number (got {})", alpha));
  topology_ = angles::build_topology(field.tets, static_cast<int>(field.n_vertices));
  prescriptions_ = angles::prescriptions_of(field, topology_);
  // Table 2 uses theta_b = 0.1 for most examples; the field's BNDS chunk overrides it, the
  // option overrides both.
  theta_bound_ = theta_bound >= 0 ? theta_bound : field.theta_bound.value_or(kDefaultThetaBound);
  if (!(theta_bound_ < std::numbers::pi / 2))
    throw InvalidInput(fmt::format("flatten: theta_b must be in [0, pi/2) (got {})", theta_bound_));
  prescriptions_.theta_bound = theta_bound_;
  // The upper bound likewise: pi - theta_b unless the field or the option lowers it (the
  // ConstraintSet below checks its range).
  prescriptions_.max_angle = max_angle >= 0 ? max_angle : field.max_angle.value_or(0.0);
  for (const auto& [edge, value] : prescriptions_.edge_sums)
    if (!topology_.edge_on_boundary[edge] && std::abs(value - 2 * std::numbers::pi) > 1e-12)
      singular_interior_edge_ = true;
  set_ = std::make_unique<angles::ConstraintSet>(topology_, prescriptions_);

  angles::SparseRowMatrix Jc, Jd;
  set_->jacobian(field.angles, Jc, Jd);
  eq_rows_ = classify(Jc, topology_, [this](int r) { return set_->equality_family(r); });
  ineq_rows_ = classify(Jd, topology_, [this](int r) { return set_->inequality_family(r); });
  const auto [first_corner, n_corners] = set_->rows_of(angles::Family::corner);
  for (int k = 0; k < n_corners; ++k) eq_rows_[static_cast<std::size_t>(first_corner + k)].other = k;
}

int Problem::relax_bounds(const DihedralAngles& theta, double threshold, double stalled_violation) {
  if (!(theta_bound_ > 0)) return 0;
  Eigen::VectorXd c, d;
  set_->evaluate(theta, c, d);
  const auto [first, count] = set_->rows_of(angles::Family::bounds);
  // The first relaxation only where the bounds share in the stall: when the bound rows are far
  // below the largest violation, lowering them only lets the angles wander further.
  double worst_bound = 0;
  for (int r = first; r < first + count; ++r) worst_bound = std::max(worst_bound, -d[r]);
  if (relaxed_.empty() && worst_bound < kBoundShareOfStall * stalled_violation) return 0;
  std::vector<std::array<char, 2>> hit(static_cast<std::size_t>(n_tets()), {0, 0});
  for (int r = first; r < first + count; ++r)
    if (-d[r] > threshold && ineq_rows_[r].tet >= 0) hit[static_cast<std::size_t>(ineq_rows_[r].tet)][(r - first) % 2] = 1;
  int relaxed = 0;
  const std::array<double, 2> start{theta_bound_, prescriptions_.upper_margin()};
  const std::array<double, 2> floor{start[0] / (1 << kMaxBoundHalvings), start[1] / (1 << kMaxBoundHalvings)};
  for (int t = 0; t < n_tets(); ++t) {
    const auto& h = hit[static_cast<std::size_t>(t)];
    if (!h[0] && !h[1]) continue;
    const auto it = relaxed_.find(t);
    std::array<double, 2> bound = it == relaxed_.end() ? start : it->second;
    bool changed = false;
    for (int side = 0; side < 2; ++side) {
      if (!h[side] || bound[side] == 0) continue;
      bound[side] = bound[side] / 2 < floor[side] ? 0.0 : bound[side] / 2;
      changed = true;
    }
    if (!changed) continue;
    relaxed_[t] = bound;
    ++relaxed;
  }
  if (relaxed == 0) return 0;
  prescriptions_.tet_bounds.clear();
  for (const auto& [t, bound] : relaxed_) prescriptions_.tet_bounds.push_back({t, bound[0], bound[1]});
  set_ = std::make_unique<angles::ConstraintSet>(topology_, prescriptions_);
  return relaxed;
}

double Problem::min_tet_bound() const {
  double m = std::min(theta_bound_, prescriptions_.upper_margin());
  for (const auto& [t, bound] : relaxed_) m = std::min({m, bound[0], bound[1]});
  return m;
}

std::string Problem::describe(const RowInfo& row) const {
  const auto edge_name = [this](int e) {
    return e < 0 ? std::string("?") : fmt::format("{}-{}", topology_.edges[e][0], topology_.edges[e][1]);
  };
  switch (row.family) {
    case angles::Family::facet: return fmt::format("face between tets {} and {}", row.tet, row.other);
    case angles::Family::edge: return fmt::format("edge {}", edge_name(row.other));
    case angles::Family::corner: return fmt::format("corner in tet {}", row.tet);
    case angles::Family::bounds:
      return fmt::format("tet {} angle on edge {}", row.tet,
                         edge_name(topology_.edge_of_angle(row.tet, row.other)));
    default: return fmt::format("tet {}", row.tet);
  }
}

std::vector<Offender> Problem::worst(const DihedralAngles& theta, double threshold, int count) const {
  Eigen::VectorXd c, d;
  set_->evaluate(theta, c, d);
  std::vector<std::pair<double, const RowInfo*>> bad;
  for (Eigen::Index r = 0; r < c.size(); ++r)
    if (std::abs(c[r]) > threshold) bad.emplace_back(std::abs(c[r]), &eq_rows_[r]);
  for (Eigen::Index r = 0; r < d.size(); ++r)
    if (-d[r] > threshold) bad.emplace_back(-d[r], &ineq_rows_[r]);
  const auto n = std::min<std::size_t>(bad.size(), static_cast<std::size_t>(count));
  std::partial_sort(bad.begin(), bad.begin() + n, bad.end(),
                    [](const auto& a, const auto& b) { return a.first > b.first; });
  std::vector<Offender> out;
  for (std::size_t i = 0; i < n; ++i)
    out.push_back({bad[i].second->family, describe(*bad[i].second), bad[i].first});
  return out;
}

} // namespace dihedra::flatten::detail
