// SPDX-License-Identifier: GPL-3.0-or-later
// Problem (5) of Sec. 3 for one field: topology, constraint set, objective, and what each
// constraint row is about (so solvers can pick rows and reports can name them).
#pragma once
#include <dihedra/angles/constraints.hpp>
#include <dihedra/flatten/flatten.hpp>

#include <Eigen/Core>
#include <array>
#include <map>
#include <memory>
#include <string>
#include <vector>

namespace dihedra::flatten::detail {

/// Loops over fewer tets than this run serially: OpenMP's fork/join costs more than they do
/// (and much more on a loaded machine).
inline constexpr int kParallelTets = 2048;

/// Problem::relax_bounds halves a tet's bound at most this often before dropping it.
inline constexpr int kMaxBoundHalvings = 6;
/// ... and relaxes the first time only when the bound rows' largest violation is at least this
/// share of the stalled violation. Measured: a thin tet whose prescribed corners leave no room for theta_b stalls
/// with its bound rows at 0.21 of the largest violation (relaxing fixes it); the polycube of a
/// 5k-tet TetGen icosphere stalls on edge sums with the bound rows at 0.075 (relaxing there
/// left L-BFGS at 0.05 instead of converging).
inline constexpr double kBoundShareOfStall = 0.15;

/// W = I + S^T S (6 x 6): f_t = (theta - theta*)^T W (theta - theta*) sums the squared
/// change of the 6 dihedral angles and of the 4 solid angles omega_i = theta_jk + theta_kl +
/// theta_lj - pi (Sec. 3 "Objective Function"). Entries: 3 on the diagonal, 1 for two edges
/// sharing a vertex, 0 for opposite edges.
const Eigen::Matrix<double, 6, 6>& objective_weight();

/// f(theta) = |theta - target|^2 + |Omega(theta) - Omega(target)|^2 of Eq. (5).
double objective(const DihedralAngles& theta, const DihedralAngles& target);

/// What one constraint row is attached to, read from its Jacobian pattern.
struct RowInfo {
  angles::Family family = angles::Family::cell_det;
  int tet = -1;    ///< the only tet of the row's pattern, -1 if it spans several
  int other = -1;  ///< facet rows: the second tet; edge rows: the edge id; corner rows: the index in
                   ///< Prescriptions::corners; bound rows: the column
};

class Problem {
public:
  /// @throw InvalidInput as build_topology / prescriptions_of.
  /// theta_bound, max_angle < 0: the field's BNDS values (max angle: pi - theta_b without one).
  Problem(const format::AngleField& field, double theta_bound, double max_angle, double alpha);

  const format::AngleField& field() const { return field_; }
  const angles::Topology& topology() const { return topology_; }
  const angles::Prescriptions& prescriptions() const { return prescriptions_; }
  const angles::ConstraintSet& constraints() const { return *set_; }
  const std::vector<RowInfo>& equality_rows() const { return eq_rows_; }
  const std::vector<RowInfo>& inequality_rows() const { return ineq_rows_; }
  double alpha() const { return alpha_; }
  double theta_bound() const { return theta_bound_; }
  int n_tets() const { return topology_.n_tets; }
  /// Does the edge carry a prescription (ESUM) that differs from 2 pi on an interior edge?
  bool has_singular_interior_edge() const { return singular_interior_edge_; }

  /// Halve the lower (upper) bound of every tet with a lower (upper) bound row violated by more
  /// than `threshold` at `theta` (a margin never goes below its start / 2^kMaxBoundHalvings; then
  /// it is 0); the first time only if the bound rows carry kBoundShareOfStall of `stalled_violation`.
  /// Rows and their Jacobian pattern stay the same. Returns how many tets were relaxed.
  int relax_bounds(const DihedralAngles& theta, double threshold, double stalled_violation);
  /// Tets whose bounds were lowered, and the smallest margin of any tet's bounds (from 0 or from pi).
  int n_relaxed_tets() const { return static_cast<int>(relaxed_.size()); }
  double min_tet_bound() const;

  /// Human-readable place of a row, for error messages.
  std::string describe(const RowInfo& row) const;
  /// Up to `count` most violated rows at `theta` (violation > threshold), worst first.
  std::vector<Offender> worst(const DihedralAngles& theta, double threshold, int count) const;

private:
  const format::AngleField& field_;
  angles::Topology topology_;
  angles::Prescriptions prescriptions_;
  std::unique_ptr<angles::ConstraintSet> set_;
  std::vector<RowInfo> eq_rows_, ineq_rows_;
  std::map<int, std::array<double, 2>> relaxed_;  // tet -> its {low, high} bounds
  double alpha_ = 0, theta_bound_ = 0;
  bool singular_interior_edge_ = false;
};

/// Max violation of `v` over every family.
inline double max_violation(const angles::Violations& v) {
  return std::max(v.max_equality(), v.max_inequality());
}

} // namespace dihedra::flatten::detail
