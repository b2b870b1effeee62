// SPDX-License-Identifier: GPL-3.0-or-later
// Helpers shared by the angles tests: finite-difference Jacobian check, sample prescriptions.
#pragma once
#include <dihedra/angles/constraints.hpp>

#include <array>
#include <string>

namespace dihedra::test {

/// Largest |finite difference - analytic| / max(1, |analytic|) per family, over every entry
/// of both Jacobians (entries outside the pattern included: there the analytic value is 0).
struct JacobianCheck {
  std::array<double, angles::kFamilyCount> max_error{};
  long n_entries = 0;  ///< Jacobian entries compared
  int n_colors = 0;    ///< groups of angles perturbed together
};

/// Central differences of ConstraintSet::evaluate with step h. Angles are perturbed in groups
/// that share no constraint row (greedy colouring of the analytic pattern), so every row sees
/// at most one perturbed angle and a mesh of 7k tets needs ~100 evaluations, not 80k.
JacobianCheck check_jacobian(const angles::ConstraintSet& set, const DihedralAngles& theta, double h = 1e-6);

/// Prescriptions of every kind, taken from `theta` and then moved by `offset` so that the
/// geometric rows are not trivially satisfied: the edge sums of a few boundary and interior
/// edges, the corners of a few boundary faces, and `theta_bound`.
angles::Prescriptions sample_prescriptions(const angles::Topology& topology, const DihedralAngles& theta,
                                           double theta_bound, double offset = 0.01);

/// "cell_det 1.2e-15, facet ..." for MESSAGE lines.
std::string violations_text(const angles::Violations& v);

/// Angles moved by uniform noise in [-amplitude, amplitude] (seeded), so checks are not made at
/// the special point where every constraint holds.
DihedralAngles perturbed(const DihedralAngles& theta, double amplitude, unsigned seed);

} // namespace dihedra::test
