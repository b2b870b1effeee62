// SPDX-License-Identifier: GPL-3.0-or-later
// Reduced unknowns for Gauss-Newton (SOLVER.md, "Directions"): maps z -> Theta(z) whose image
// satisfies part of the constraints identically, so those rows drop out of the least squares.
#pragma once
#include "problem.hpp"

#include <Eigen/Core>
#include <string>
#include <vector>

namespace dihedra::flatten::detail {

/// The most unknowns a tet's angles depend on in any space (positions: 4 vertices x 3).
inline constexpr int kMaxUnknownsPerTet = 12;

class ReducedSpace {
public:
  virtual ~ReducedSpace() = default;
  virtual std::string name() const = 0;
  virtual int n_unknowns() const = 0;
  /// k <= kMaxUnknownsPerTet: every tet's angles depend on k unknowns.
  virtual int unknowns_per_tet() const = 0;
  /// The k unknowns of tet t (distinct).
  virtual void tet_unknowns(int t, int* out) const = 0;
  /// Theta(z) and, if `jacobians` is given, the #T blocks d theta_t / d z_t (6 x k, row
  /// major, block t at offset 6 k t). False when z lies outside the domain (a tet inverted
  /// or the lengths of a tet forming no tet).
  virtual bool evaluate(const Eigen::VectorXd& z, DihedralAngles& theta, std::vector<double>* jacobians) const = 0;
  /// Can this row be violated on the space? (Rows that hold identically are dropped.)
  virtual bool keeps(const RowInfo& row) const = 0;
  /// Unknowns come in consecutive groups of this size (a vertex's x, y, z: 3).
  virtual int group_size() const { return 1; }
  virtual const Eigen::VectorXd& start() const = 0;
  /// Per unknown: held at its start value (Gauss-Newton steps are zero there); empty when none.
  const std::vector<char>& pinned() const { return pinned_; }
protected:
  std::vector<char> pinned_;
};

/// Vertex positions (3 #V unknowns). For a positively oriented immersion the angles satisfy
/// every cell and facet constraint and the edge constraint of every interior edge (Sec. 2),
/// so only bounds, corners and boundary edge sums remain.
/// Pinned vertices (the field's FIXV, where the start already has them) stay where they are:
/// a corner of a face with three pinned vertices, and the sum around a boundary edge whose two
/// boundary faces are pinned, then hold identically and drop out too. With a fixed boundary
/// (Sec. 5.4) only the bounds are left: no penalty on equalities to drive down phase by phase.
class PositionSpace final : public ReducedSpace {
public:
  /// `pinned_vertices`: per vertex, or empty for none.
  PositionSpace(const Problem& problem, const Positions& start, std::vector<char> pinned_vertices = {});
  std::string name() const override { return "positions"; }
  int n_unknowns() const override { return static_cast<int>(start_.size()); }
  int unknowns_per_tet() const override { return 12; }
  int group_size() const override { return 3; }
  void tet_unknowns(int t, int* out) const override;
  bool evaluate(const Eigen::VectorXd& z, DihedralAngles& theta, std::vector<double>* jacobians) const override;
  bool keeps(const RowInfo& row) const override;
  const Eigen::VectorXd& start() const override { return start_; }
  /// Reason the positions cannot serve as an immersion, or "" when they can.
  static std::string unusable(const Problem& problem, const Positions& positions);
  /// Largest violation, at the start, of the rows this space drops (rounding level for an
  /// immersion; 2 pi or more where a wheel wraps twice).
  double start_defect() const;
private:
  const Problem& problem_;
  Eigen::VectorXd start_;
  std::vector<char> pinned_vertex_;    ///< per vertex (empty: none)
  std::vector<char> constant_corner_;  ///< per prescribed corner: its face is pinned
  std::vector<char> constant_edge_;    ///< per edge: a boundary edge whose two boundary faces are pinned
};

/// Log edge lengths (one unknown per mesh edge). Tets built from shared edge lengths satisfy
/// the cell constraints and glue along congruent faces (facet constraints), so only the edge
/// constraints, corners and bounds remain.
class LengthSpace final : public ReducedSpace {
public:
  /// Start: per-tet shapes of `theta` (lengths_from_angles) glued by least squares on the
  /// log lengths, pulled towards equal lengths until every tet is valid.
  LengthSpace(const Problem& problem, const DihedralAngles& theta);
  std::string name() const override { return "lengths"; }
  int n_unknowns() const override { return static_cast<int>(start_.size()); }
  int unknowns_per_tet() const override { return 6; }
  void tet_unknowns(int t, int* out) const override;
  bool evaluate(const Eigen::VectorXd& z, DihedralAngles& theta, std::vector<double>* jacobians) const override;
  bool keeps(const RowInfo& row) const override;
  const Eigen::VectorXd& start() const override { return start_; }
  /// How much of the fitted start was kept (1 = all, 0 = regular tets).
  double start_fraction() const { return start_fraction_; }
private:
  const Problem& problem_;
  Eigen::VectorXd start_;
  double start_fraction_ = 1;
};

} // namespace dihedra::flatten::detail
