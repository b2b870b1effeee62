// SPDX-License-Identifier: GPL-3.0-or-later
// From a constraint-satisfying angle field back to vertex positions (Sec. 4 of the paper).
#pragma once
#include <dihedra/core/tet_mesh.hpp>        // Positions (#V x 3), TetIndices (#T x 4)
#include <dihedra/format/angle_field.hpp>   // AngleField: #T x 6 radians + optional chunks

#include <optional>
#include <string>

namespace dihedra::reconstruct {

enum class Method {
  spectral,  ///< Sec. 4: barycentric relations of every interior face + Algorithm 1
  greedy,    ///< one tet at a time across face adjacency (the comparison of Figure 2)
};

/// Tunables; each default cites its source.
struct Options {
  Method method = Method::spectral;
  double mu = 1e-8;            ///< shift of B = A^T A + mu I (Sec. 4 "Spectral Solver")
  double epsilon = 1e-12;      ///< stop when the residual of Algorithm 1 is <= epsilon (Sec. 4)
  int max_iterations = 100;    ///< cap of the inverse power iterations (reported, not thrown)
  double axis_weight = 1.0;    ///< weight of the boundary axis rows (v_j - v_i).n = 0 (Sec. 5.1)
  bool use_axis_rows = true;   ///< add those rows when the field carries polycube labels (PLAB)
  bool use_fixed_vertices = true;  ///< honour FIXV: least squares with hard constraints (Sec. 5.4)
  bool fit_source = true;      ///< place by the best similarity to the source positions (vpos)
  /// Place by the field's similarity record (simt, Sec. 5.2) when it has one; it takes
  /// precedence over fit_source (an interpolated field's vpos is only a flattening start).
  bool use_similarity = true;
  /// When the result has inverted or flat tets, or an edge wound twice (a field that flattening
  /// left inconsistent), mend them locally: flatten::repair_tangles with the result as its own
  /// reference (the tets around the tangles freed, the rest pinned, FIXV vertices kept).
  bool untangle = false;
  /// Polycube fields (PLAB, spectral mode): the axis rows of Sec. 5.1 as hard constraints after
  /// the solve. Each patch goes to one plane normal to its axis (its mean height), the other
  /// coordinates are solved again with those held, and the result is kept when it inverts no
  /// more tets than before (Report::snapped). The boundary normals then lie on their axes.
  /// With untangle too, the snapped result is untangled with its labelled boundary held before
  /// that comparison.
  bool snap_patches = false;
};

/// Wall-clock seconds per phase. `factor` is CHOLMOD's analysis and factorization (the whole
/// least-squares solve in fixed mode); `placement` the greedy layout (also the spectral initial
/// guess) and the final similarity; `quality` the angle differences and tet checks.
struct Timings {
  double topology = 0, local = 0, relations = 0, factor = 0, iterations = 0, placement = 0, quality = 0, total = 0;
};

/// Outcome, always returned (non-convergence is not an exception).
struct Report {
  std::string mode;             ///< "spectral", "greedy" or "fixed" (least squares with FIXV)
  int iterations = 0;           ///< linear solves of Algorithm 1 (0 for greedy / fixed)
  bool converged = true;        ///< Algorithm 1 met epsilon within max_iterations
  double residual = 0;          ///< last residual of Algorithm 1 (inf norm, normalized x)
  int n_relations = 0;          ///< barycentric rows (one per interior face)
  int n_axis_rows = 0;          ///< boundary axis rows added (3 per labelled triangle)
  int n_clamped = 0;            ///< tets whose angles admit no tet: their local construction was clamped
  int n_angle_layouts = 0;      ///< tets laid out by the sliver-safe route instead of Appendix C
  int n_isolated_vertices = 0;  ///< vertices used by no tet (placed at their source position or 0)
  int n_inverted = 0;           ///< output tets with negative signed volume
  int n_inverted_before_untangle = 0;  ///< with Options::untangle: inverted tets before the repair
  int n_untangle_moved = 0;     ///< with Options::untangle: vertices the repair moved
  bool untangle_incomplete = false;  ///< with Options::untangle: tangles were left (the repair did not end)
  bool snapped = false;         ///< with Options::snap_patches: the snapped positions were kept
  int n_inverted_unsnapped = -1;  ///< with Options::snap_patches: inverted tets before the snap (-1: not tried)
  int n_inverted_snapped = -1;  ///< with Options::snap_patches: inverted tets of the snapped positions (-1: not tried)
  double snap_move = 0;         ///< with Options::snap_patches: largest vertex move, over the bounding-box diagonal
  /// With Options::snap_patches and untangle: vertices the untangling of the snapped result
  /// moved (its labelled boundary held); n_inverted_snapped counts after it.
  int n_untangle_moved_snapped = 0;
  int n_degenerate = 0;         ///< output tets with near-zero volume (dihedral.hpp tet_quality)
  double max_angle_error_deg = 0;  ///< max |theta_field - theta_output| over all angles, degrees
  double rms_angle_error_deg = 0;  ///< rms of the same differences, degrees
  bool placed_on_source = false;   ///< the final similarity was fitted to the source positions
  bool placed_by_similarity = false;  ///< the field's simt chunk placed the result (apply_similarity)
  double source_rms = -1;       ///< rms distance to the source positions after placement (-1: none)
  double source_diagonal = 0;   ///< bounding-box diagonal of the source positions
  Timings seconds;
};

struct Result {
  Positions V;  ///< #V x 3 reconstructed positions
  Report report;
};

/// Vertex positions realizing `field`'s angles (Sec. 4). Spectral: local constructions from
/// edge lengths l_ij = b 2 sin(theta_ij) C_ij and trilateration (a sliver-safe layout from the
/// angles where that loses digits), one barycentric relation per interior face, then the
/// eigenvectors of A^T A of Algorithm 1 with the affine transformation removed at every step. With FIXV vertices, the least-squares solution of A x = 0 with those
/// vertices held instead (any genus). With PLAB labels, boundary axis rows are added. The
/// result is placed by the field's similarity record (simt, apply_similarity) when it has one,
/// else by the best similarity to the source positions when it has them, else in a canonical
/// frame (bounding box centred at 0, unit diagonal).
/// @pre  the field passes format::validate; one face-connected component (spectral, greedy)
/// @throw dihedra::InvalidInput on a broken precondition, dihedra::SolverError when CHOLMOD fails
[[nodiscard]] Result reconstruct(const format::AngleField& field, const Options& options = {});

/// Volume and centre of gravity of a tet mesh as a solid of uniform density.
struct SolidMoments {
  double volume = 0;                                   ///< sum of the signed tet volumes
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();  ///< sum_t vol_t c_t / volume (c_t: vertex mean of tet t);
                                                       ///< the mean of the used vertices when volume is 0
};
/// @throw dihedra::InvalidInput when a vertex id is out of range.
[[nodiscard]] SolidMoments solid_moments(const Positions& V, const TetIndices& T);

/// Place `V` by a similarity record (formats/ANGLEFIELD.md section 6.11, Sec. 5.2): rotate it to
/// the best fit (Kabsch, no scale) of `similarity.reference` when present and `rotate`, then
/// scale it about its centre of gravity to `similarity.volume` and move that centre to
/// `similarity.centroid`. Only vertices used by a tet move (and enter the fit).
/// @throw dihedra::InvalidInput when the reference does not have #V rows,
///        dihedra::SolverError when V's volume is not positive (nothing to scale)
void apply_similarity(Positions& V, const TetIndices& T, const format::Similarity& similarity, bool rotate = true);

/// Positions from `field`'s angles as they are (not yet flattened), for the immersion hook of
/// flatten::Options: the spectral reconstruction in its own frame, or none when it fails.
/// Even far from feasible angles the least-squares gluing is nearly an immersion, which lets
/// flattening continue in positions space (modules/flatten).
[[nodiscard]] std::optional<Positions> positions_for_flattening(const format::AngleField& field);

} // namespace dihedra::reconstruct
