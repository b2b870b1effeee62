// SPDX-License-Identifier: GPL-3.0-or-later
// Flattening (Sec. 3): the nearest angle field that satisfies every constraint of Sec. 2.
#pragma once
#include <dihedra/angles/constraints.hpp>  // Family, Violations
#include <dihedra/format/angle_field.hpp>  // AngleField: #T x 6 radians + prescriptions

#include <array>
#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace dihedra::flatten {

/// Which minimizer of energy (6). Both minimize the same energy with the same phases and stop
/// on the same threshold; they differ only in the unknowns and the steps.
enum class Solver {
  /// Levenberg-Marquardt on reduced unknowns (see Space): sparse Cholesky (CHOLMOD, symbolic
  /// analysis once, the last factor preconditioning CG on the next system) or, for systems
  /// too large to factor, CG preconditioned by each vertex's 3x3 block (positions) or the
  /// diagonal (lengths). Continues with lbfgs when no reduced
  /// space applies or it does not reach the tolerance.
  gauss_newton,
  /// The paper's method, kept as the reference: L-BFGS (memory 8) on the angles, diagonal
  /// preconditioner, strong Wolfe line search (Sec. 3 "Optimization").
  lbfgs,
};

/// Unknowns of the Gauss-Newton solver (ignored by lbfgs).
enum class Space {
  automatic,  ///< positions if usable, else lengths when its factorization is affordable, else lbfgs
  positions,  ///< #V x 3 positions starting at VPOS; needs VPOS to be an immersion (InvalidInput otherwise)
  lengths,    ///< log of one length per mesh edge (cell + facet constraints hold by construction)
};

/// One line of the convergence history (the data of Figure 1).
struct Progress {
  int phase = 0;         ///< 1-based; 0 = angle-space warm-up before an immersion was found (part of phase 1)
  int iteration = 0;     ///< within the phase, 0 = start of the phase
  int total_iterations = 0;
  double seconds = 0;    ///< since flatten() started
  double energy = 0;     ///< E of Eq. (6) with this phase's Theta*
  double distance = 0;   ///< f of Eq. (5) against the INPUT angles (not this phase's Theta*)
  double max_violation = 0;
  std::array<double, angles::kFamilyCount> family_violation{};  ///< indexed by Family
};

/// Tunables; each default cites its source.
/// The bound theta_b of every angle when neither Options nor the field's BNDS give one
/// (Table 2 uses 0.1-0.3 rad).
inline constexpr double kDefaultThetaBound = 0.1;

struct Options {
  Solver solver = Solver::gauss_newton;
  Space space = Space::automatic;
  double alpha = 1e-6;          ///< regularization factor of Eq. (6) (Sec. 3: "1e-6 for all our examples")
  /// Angle bound theta_b of Eq. (5). < 0: the field's BNDS value, else 0.1 rad (Table 2);
  /// 0 disables the bound inequalities.
  double theta_bound = -1;
  /// Largest angle allowed (radians). < 0: the field's amax chunk, else pi - theta_b;
  /// 0: pi - theta_b. Mesh optimization meets Table 1 with theta_b 0.3 and 2.54 (145.6 deg).
  double max_angle = -1;
  /// Stop when every constraint holds to this (|c| for equalities, max(0, -d) for inequalities);
  /// a tenth of the 1e-6 the reconstruction figures ask for.
  double tolerance = 1e-7;
  /// When a phase after the first fails to halve the largest violation and bound rows are still
  /// violated, halve theta_b for the tets of those rows (down to theta_b / 64, then 0) and go on.
  /// A fixed boundary can leave a tet no shape within theta_b (untangling TetGen and IPC meshes:
  /// knight_tetgen_1.6k stalled at 0.056 rad for 11 phases); without this the run ends unconverged.
  /// The Report counts the relaxed tets; their bound rows hold with the lowered value.
  bool relax_bounds = true;
  /// In positions space, keep the field's fixed vertices (FIXV) where the start immersion has
  /// them: the angles stay those of a mesh with exactly that boundary, and the corners and
  /// boundary edge sums it determines hold identically (untangling, Sec. 5.4: cup_30k went from
  /// a crawl of 12 penalty phases on those rows to bounds only). Off: they move like the others,
  /// and only the reconstruction puts them back.
  bool pin_fixed_vertices = true;
  int max_phases = 12;          ///< the paper needed 2-3 ("A solution is usually attained after two or three phases")
  /// Iteration cap per phase; 0 = solver default (lbfgs 2000 as Table 2's "2 x 2k"; gauss_newton 100 in phase 1, up to 1000 while a step still lowers f by 0.01%, 10 in later phases).
  int max_iterations = 0;
  int lbfgs_memory = 8;         ///< Sec. 3: "a memory of eight iterations"
  /// Positions whose dihedral angles approximate those of the given field (same mesh), or none.
  /// In practice the spectral reconstruction of Sec. 4, wired in by the caller (flatten does
  /// not depend on the reconstruct module; angles-flatten passes reconstruct::reconstruct).
  /// Used by gauss_newton when the field carries no usable immersion (connectivity shapes,
  /// tangled or compressed inputs): the angle-space method runs in short bursts until the
  /// hook's positions are an immersion, then Gauss-Newton continues in positions space.
  std::function<std::optional<Positions>(const format::AngleField&)> immersion;
  int immersion_attempts = 10;  ///< hook calls at most: after 0, 10, 30, 70, ... L-BFGS iterations (5110 in all)
  /// Wall-clock budget in seconds (0: none). The first iteration that ends past it stops the run
  /// where it stands: the angles of that iterate are returned, unconverged, with
  /// Report::time_limit_reached (batch jobs over many meshes, where one must not hold up the rest).
  double max_seconds = 0;
  /// Called after every iteration (also recorded in Report::history).
  std::function<void(const Progress&)> on_progress;
};

/// A constraint that is still violated at the end, for error messages.
struct Offender {
  angles::Family family = angles::Family::cell_det;
  std::string where;   ///< "tet 12", "edge 3-17", "face 4-9-12", "tet 5 column 2"
  double violation = 0;
};

/// Outcome, always returned (non-convergence is not an exception).
struct Report {
  bool converged = false;
  bool time_limit_reached = false;  ///< Options::max_seconds stopped the run
  std::string solver;            ///< "lbfgs", "gauss-newton/positions", "gauss-newton/lengths"
  int phases = 0;
  int iterations = 0;            ///< over all phases
  double seconds = 0;
  double theta_bound = 0;        ///< the bound actually used
  double max_angle = 0;          ///< the upper bound actually used (pi - theta_bound unless lowered)
  int relaxed_tets = 0;          ///< tets whose bound was lowered (Options::relax_bounds)
  double min_tet_bound = 0;      ///< the smallest margin of any tet's bounds, from 0 or from pi (min(theta_b, pi - max angle) when none was lowered)
  double distance = 0;           ///< f against the input angles
  double rms_change = 0;         ///< sqrt(mean (theta - theta_input)^2), radians
  double max_change = 0;         ///< max |theta - theta_input|, radians
  angles::Violations violations; ///< at the output
  std::vector<Offender> worst;   ///< up to 10 most violated constraints when !converged
  std::vector<std::string> notes;  ///< why a space was chosen or abandoned
  std::vector<Progress> history;
};

/// Flatten the angles of `field` in place: solve problem (5) by the multi-phase penalty method
/// of Sec. 3 (energy (6), Theta* reset after each phase) until every constraint holds to
/// options.tolerance. Structural constraints (cell, facet, edge = 2 pi on interior edges) plus
/// the field's prescriptions (ESUM, CANG) and theta_b <= theta <= max angle (pi - theta_b unless
/// the field or the options say less). Deterministic
/// for a given input and options.
/// @param[in,out] field  angles replaced by the result; every other section is untouched
/// @throw dihedra::InvalidInput when the mesh is not valid (build_topology) or a prescription
///        cannot be met (prescriptions_of: unknown edge/corner, sum not below |T_e| pi)
/// @throw dihedra::SolverError when a factorization or an evaluation fails (non-finite values)
[[nodiscard]] Report flatten(format::AngleField& field, const Options& options = {});

/// "lbfgs" / "gn", for the command line and logs.
const char* solver_name(Solver solver);

/// The convergence history as CSV (header line, then one line per Progress): phase,
/// iteration, total_iterations, seconds, energy, distance, max_violation, then the max
/// violation of every family (columns named by angles::family_name).
[[nodiscard]] std::string history_csv(const std::vector<Progress>& history);

} // namespace dihedra::flatten
