// SPDX-License-Identifier: GPL-3.0-or-later
// Every constraint of the representation (Sec. 2, Appendix A/B, "Geometric Constraints" of
// Sec. 5) as a residual with its exact sparse Jacobian.
#pragma once
#include <dihedra/angles/topology.hpp>
#include <dihedra/format/angle_field.hpp>

#include <Eigen/SparseCore>
#include <array>
#include <memory>
#include <string>
#include <numbers>
#include <vector>

namespace dihedra::angles {

/// Constraint families. Equalities want c = 0, inequalities want d > 0.
enum class Family : int {
  cell_det,         ///< det G_t = 0, one per tet (Eq. 1)
  cell_cofactor,    ///< C_ij > 0, i != j, six per tet (Eq. 2, Appendix A)
  cell_vertex_sum,  ///< theta_jk + theta_kl + theta_lj - pi > 0, four per tet (Appendix A)
  facet,            ///< cos phi^0 - cos phi^1 = 0, three per interior face (Eq. 3)
  edge,             ///< sum of the wheel - target = 0 per interior edge (2 pi) or prescribed edge (Eq. 4)
  corner,           ///< cos phi_c - cos phi~_c = 0 per prescribed corner
  bounds,           ///< theta - theta_b > 0 and pi - theta_b - theta > 0 per angle
};
inline constexpr int kFamilyCount = 7;
/// "cell_det", "cell_cofactor", ... (used in reports and JSON keys).
const char* family_name(Family family);
inline bool is_equality(Family f) { return f == Family::cell_det || f == Family::facet || f == Family::edge || f == Family::corner; }

/// A prescribed corner, in topology terms: the corner at local vertex `vertex` of local face
/// `face` of tet `tet` (vertex != face).
struct CornerPrescription { int tet = 0, face = 0, vertex = 0; double value = 0; };

/// Lowered bounds of one tet (Prescriptions::tet_bounds).
struct TetBound { int tet = 0; double low = 0, high = 0; };

/// Geometric constraints and bounds on top of the structural ones.
struct Prescriptions {
  std::vector<std::pair<int, double>> edge_sums;  ///< (edge id, target sum); overrides 2 pi on interior edges
  std::vector<CornerPrescription> corners;
  double theta_bound = 0;                         ///< <= 0: no bound inequalities
  /// Largest angle allowed, when theta_bound > 0; <= 0: pi - theta_bound (Eq. 5's symmetric
  /// bound). Mesh optimization asks for less than that (Table 1: 146 deg beside 17 deg).
  double max_angle = 0;
  /// Tets the bound does not hold for (sorted ids): their rows stay, with theta_b 0. A tet whose
  /// four vertices are fixed (FIXV) keeps the shape they give it, however thin (Sec. 5.4 with a
  /// given boundary), so theta_b only governs the tets that can still move.
  std::vector<int> unbounded_tets;
  /// pi - the largest angle allowed: the margin of the upper bound rows.
  [[nodiscard]] double upper_margin() const { return max_angle > 0 ? std::numbers::pi - max_angle : theta_bound; }
  /// Tets whose bounds are lowered: theta >= low and theta <= pi - high, with low in
  /// [0, theta_bound] and high in [0, upper_margin()]. Flattening lowers them where the fixed
  /// geometry leaves the tet no room for its bounds (flatten::Options::relax_bounds); the rows stay the same.
  std::vector<TetBound> tet_bounds;
};

/// Convert the prescriptions a field carries (global vertex ids) to topology terms.
/// @throw dihedra::InvalidInput naming an edge or corner that is not in the mesh, or an edge
///        whose prescribed sum is not below |T_e| pi (Sec. 5.1, "Combinatorial Considerations").
[[nodiscard]] Prescriptions prescriptions_of(const format::AngleField& field, const Topology& topology);

/// Sparse matrices are over the 6 #T angles, flattened as index 6 t + column.
using SparseRowMatrix = Eigen::SparseMatrix<double, Eigen::RowMajor, int>;

/// The constraint set of one mesh: built once, evaluated many times. Jacobians keep one
/// sparsity pattern for the life of the set, so solvers can reuse symbolic factorizations.
///
/// Row layout (each family is one contiguous block, see rows_of):
/// - c: cell_det (row t), facet (3 rows per interior face in Topology::interior_faces order,
///   one per shared vertex InteriorFace::vertices[k]: cos phi in tet[0] - cos phi in tet[1]),
///   edge (by edge id: every interior edge, and the boundary edges with a prescribed sum),
///   corner (in Prescriptions::corners order: cos phi_c - cos(value)).
/// - d: cell_cofactor (row 6 t + column, C_ij for kFacePair[column]), cell_vertex_sum
///   (row 4 t + v, the solid angle at local vertex v), bounds (when theta_bound > 0: rows
///   2 a and 2 a + 1 for angle a = 6 t + column: theta - theta_b and pi - upper_margin() - theta,
///   with theta_b 0 for the unbounded tets and the lowered value for Prescriptions::tet_bounds).
/// Within a Jacobian row, column indices are sorted. evaluate and jacobian are OpenMP
/// parallel, allocation-free after the first call, and give bitwise the same result for any
/// thread count. evaluate uses a per-set scratch buffer (the corner cosines), so concurrent
/// evaluate calls on one set (or on copies of it) are serialized by a mutex.
/// @pre every angle in (0, pi): the corner cosines divide by sines (facet, corner families).
class ConstraintSet {
public:
  /// @throw dihedra::InvalidInput when a prescription names no edge or corner of the mesh,
  ///        an edge twice, a non-finite value, or theta_bound >= pi / 2.
  ConstraintSet(const Topology& topology, const Prescriptions& prescriptions);

  int n_tets() const;
  /// Rows [first, first + count) of `family` in c (equality families) or d (the others).
  std::pair<int, int> rows_of(Family family) const;

  int n_equalities() const;
  int n_inequalities() const;
  Family equality_family(int row) const;
  Family inequality_family(int row) const;

  /// c (#equalities) and d (#inequalities) at `theta` (#T x 6).
  void evaluate(const DihedralAngles& theta, Eigen::VectorXd& c, Eigen::VectorXd& d) const;
  /// Jacobians dc/dtheta and dd/dtheta at `theta`; the first call allocates the pattern,
  /// later calls only overwrite values. Pass back the matrices of an earlier call (or fresh
  /// ones): a matrix with this set's shape and nonzero count is taken to hold its pattern
  /// (checked on sampled rows only, so do not swap in another set's matrices of equal size).
  void jacobian(const DihedralAngles& theta, SparseRowMatrix& Jc, SparseRowMatrix& Jd) const;

  struct Impl;
private:
  std::shared_ptr<const Impl> impl_;
};

/// Largest violation per family: |c| for equalities, max(0, -d) for inequalities.
/// Families with no constraint report 0.
struct Violations {
  std::array<double, kFamilyCount> max{};
  std::array<int, kFamilyCount> count{};  ///< number of constraints of each family
  double max_equality() const;
  double max_inequality() const;
};
[[nodiscard]] Violations violations(const ConstraintSet& set, const DihedralAngles& theta);

} // namespace dihedra::angles
