// SPDX-License-Identifier: AGPL-3.0-or-later
// Every constraint of the representation (Sec. 2, Appendix A/B, "Geometric Constraints" of
// Sec. 5) as a residual with its exact sparse Jacobian.
#pragma once
#include <dihedra/angles/topology.hpp>
#include <dihedra/format/angle_field.hpp>

#include <Eigen/SparseCore>
#include <array>
#include <memory>
#include <string>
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

/// Geometric constraints and bounds on top of the structural ones.
struct Prescriptions {
  std::vector<std::pair<int, double>> edge_sums;  ///< (edge id, target sum); overrides 2 pi on interior edges
  std::vector<CornerPrescription> corners;
  double theta_bound = 0;                         ///< <= 0: no bound inequalities
};

/// Convert the prescriptions a field carries (global vertex ids) to topology terms.
/// @throw dihedra::InvalidInput naming an edge or corner that is not in the mesh, or an edge
///        whose prescribed sum is not below |T_e| pi (Sec. 5.1, "Combinatorial Considerations").
[[nodiscard]] Prescriptions prescriptions_of(const format::AngleField& field, const Topology& topology);

/// Sparse matrices are over the 6 #T angles, flattened as index 6 t + column.
using SparseRowMatrix = Eigen::SparseMatrix<double, Eigen::RowMajor, int>;

/// The constraint set of one mesh: built once, evaluated many times. Jacobians keep one
/// sparsity pattern for the life of the set, so solvers can reuse symbolic factorizations.
class ConstraintSet {
public:
  ConstraintSet(const Topology& topology, const Prescriptions& prescriptions);

  int n_equalities() const;
  int n_inequalities() const;
  Family equality_family(int row) const;
  Family inequality_family(int row) const;

  /// c (#equalities) and d (#inequalities) at `theta` (#T x 6).
  void evaluate(const DihedralAngles& theta, Eigen::VectorXd& c, Eigen::VectorXd& d) const;
  /// Jacobians dc/dtheta and dd/dtheta at `theta`; the first call allocates the pattern,
  /// later calls only overwrite values.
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
