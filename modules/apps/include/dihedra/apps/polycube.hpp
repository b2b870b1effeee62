// SPDX-License-Identifier: GPL-3.0-or-later
// Volume parameterization onto a polycube (Sec. 5.1, Figure 3): the angle field that
// angles-flatten and angles2mesh turn into a tet mesh whose boundary is axis-aligned.
#pragma once
#include <dihedra/core/tet_mesh.hpp>       // Positions (#V x 3), TetIndices (#T x 4)
#include <dihedra/format/angle_field.hpp>  // AngleField, FaceLabel (PLAB: 0..5 = +X,-X,+Y,-Y,+Z,-Z)
#include <dihedra/format/polycube_labels.hpp>  // label side files, axis_label_name, axis_of_label

#include <string>
#include <vector>

namespace dihedra::apps {

/// Tunables; each default cites its source or the experiment that set it.
struct PolycubeOptions {
  /// theta_b written to the field (BNDS). Table 2 uses 0.1-0.3; 0.1, the low end, leaves the
  /// most room to the strongly deformed tets near polycube corners. Lowered to 90% of the
  /// smallest mean angle a prescribed edge sum needs (sum / |T_e|) when that is smaller.
  double theta_bound = 0.1;
  /// Also lower theta_b to half the smallest angle of the source (as angles-edit interpolate
  /// --theta-b auto): TetGen meshes have angles below 0.1 rad (5.07 deg for the 37k-tet
  /// sphere), and a bound above them costs flattening most of its time (62 s instead of 21 s
  /// there, the bound's violation stalling at 2e-7 for 80 iterations). angles-edit --theta-b turns it off.
  bool bound_below_source = true;
  /// Automatic labels: patches with fewer triangles than this fraction of the boundary (and
  /// at least min_patch_triangles, at most a 24th of the boundary) are merged into a neighbour.
  double min_patch_fraction = 0.002;
  int min_patch_triangles = 6;
  /// Automatic labels: weight of the boundary length against the normal fidelity when the
  /// nearest-axis labels are smoothed before the cleanup (0: no smoothing); set on the genus-0
  /// surfaces of ../shared/data (bench/polycube --edit-only: invalid patches). In each frame the
  /// unsmoothed labels are tried first, then this weight, half and twice it.
  double smoothing = 1.0;
  int max_smoothing_sweeps = 50;
  /// Automatic labels: frames (rotations of the axes) tried, each without smoothing and with the
  /// smoothing weight, half and twice it, until a labelling has no defect (invalid patch, patch with fewer than
  /// four neighbours, fewer than six patches). 1 = the given axes only.
  int max_label_frames = 20;
  /// Clean up labels that come from the field or a file too (automatic labels always are).
  bool cleanup_given_labels = false;
  int max_cleanup_rounds = 200;
  int max_split_rounds = 30;  ///< rounds of the combinatorial corrections
  /// Newton steps of the deformation towards the polycube that replaces VPOS (the start of
  /// flattening); 0 keeps the source positions. Off by default: on the organic genus-0 surfaces
  /// of ../shared/data it changed where flattening stops, not whether it converges (none did),
  /// and it costs up to 30 s on 40k tets (bench/polycube --deformation-steps 100). 100 lets its
  /// rounds settle there (they stop after 27-100 steps).
  int deformation_iterations = 0;
  /// Automatic labels: Newton steps of a deformation towards some polycube, without labels (the
  /// L1 energy of the boundary normals, Huang et al. 2014), before labelling. The labels are then
  /// the nearest axes of the deformed normals, the convexity of patch boundaries is read from the
  /// deformed surface, and VPOS starts from it; 0: labels and convexity from the source.
  int free_deformation_iterations = 0;
  /// When a deformation made VPOS: flatten towards its angles instead of the source's (DIHA =
  /// the angles of VPOS, theta_b at most half their smallest). Edge sums leave each feature free
  /// to turn about the normal of the patch it stands on; towards the source's angles flattening
  /// turns it as the source is turned, and the axis rows of reconstruction then put the
  /// difference into slivers (elephant_libigl: normals 7.3 deg off at most). Towards the
  /// deformed angles the features stay aligned as the deformation left them.
  bool deformed_angles = false;
  /// Automatic labels: where a patch-boundary edge turns against its chain's convexity (a turn
  /// conflict: no polycube has one), one of its faces joins the other's patch, labellings are
  /// scored by defects then conflicts, and when VPOS still has conflicts they are absorbed there
  /// and the set-up runs again from VPOS (at most twice). Off by default: it converges 5 of the
  /// 12 genus-0 surfaces of ../shared/data (with the deformations), at up to 3 set-up passes.
  bool absorb_turn_conflicts = false;
  /// Automatic labels: a cube's instead of the nearest axes (cube_labels in polycube.cpp): the
  /// surface mapped conformally onto the sphere, each triangle labelled by the cube face whose
  /// cone holds it there. Six patches in a cube's arrangement, all boundaries convex, for any
  /// genus-0 surface: the coarsest polycube, valid where the nearest-axis labels of an organic
  /// surface have turn conflicts that no polycube realizes. The frame is the one of the label
  /// frames whose patch boundaries cross the least concave turning of the source; the field is
  /// turned into it. Throws InvalidInput when the boundary is not one genus-0 surface.
  bool cube_labels = false;
  /// After the labelled deformation: put every patch of VPOS on its plane (its mean height), the
  /// interior moved with it (harmonic extension), the tets that inverts mended with the boundary
  /// held; kept when nothing is inverted and the edge sums come closer (polycube_snap.hpp).
  /// Not tried while the deformed start has turn conflicts (PolycubeReport::n_turn_conflicts).
  /// VPOS then meets every prescription, so flattening starts feasible. On cheburashka_libigl,
  /// maxplanck_libigl and triceratops_cgal (cube labels) flattening from the unsnapped start did
  /// not converge in 300 s (VPOS off by 0.74 rad at a corner the deformation did not form).
  bool snap_start = true;
  /// Automatic labels (none given, no cube labels, no free-axis deformation) on a boundary that
  /// is one genus-0 surface: when the nearest-axis set-up leaves what flattening cannot meet
  /// (invalid patches, height conflicts, unresolved faces) or turn conflicts in VPOS (on all 12
  /// genus-0 surfaces of ../shared/data, none of which converged so), prepare again with cube
  /// labels, at least kFallbackDeformationSteps of labelled deformation, its angles as targets
  /// and turn conflicts absorbed, with which all 12 converge (PolycubeReport::cube_fallback_reason).
  /// The nearest axes stay where they are clean (the bundled sphere, CAD blocks).
  bool cube_fallback = true;
};

/// The labelled deformation's steps when PolycubeOptions::cube_fallback applies (they settle
/// after 74-300 on the surfaces of ../shared/data).
inline constexpr int kFallbackDeformationSteps = 300;

struct PolycubeReport {
  std::string label_source;  ///< "field" (PLAB), "file", "automatic" or "cube"
  int n_boundary_faces = 0, n_patches = 0, n_relabelled = 0;
  int n_label_tries = 0;  ///< automatic labels: (frame, smoothing) pairs tried
  /// Cube labels: steps of the conformal flow onto the sphere, the spread of its radii at the
  /// end ((max - min) / mean), and the triangles its projection onto the sphere turns over.
  int sphere_iterations = 0;
  double sphere_radius_spread = 0;
  int sphere_folded = 0;
  /// Patches whose boundary cannot be an axis-aligned polygon (turning number, parallel
  /// consecutive neighbours): flattening cannot meet their constraints. 0 for a valid labelling.
  int n_invalid_patches = 0;
  /// Patches whose plane heights no order admits (a global check: walking each patch boundary,
  /// every side orders the heights of the planes at its two ends; the orders form a cycle).
  /// Flattening cannot meet their constraints either. 0 for a realizable labelling.
  int n_height_conflicts = 0;
  int n_flat_edges = 0, n_convex_edges = 0, n_concave_edges = 0;
  /// Patch-boundary edges that VPOS (the start of flattening) turns the other way: prescribed
  /// convex (pi/2) with their angle sum above pi + 0.25, or concave (3 pi/2) below pi - 0.25.
  /// Convexity is decided per chain (a connected run of a pair's boundary), so a run of a chain
  /// that turns against the rest is one (horse_libigl_quad); flattening has to fold such an
  /// edge over, and on the organic surfaces it did not converge where there were any.
  int n_turn_conflicts = 0;
  int n_absorb_passes = 0;  ///< absorb_turn_conflicts: passes that relabelled in VPOS and ran the set-up again
  /// Combinatorial corrections (Sec. 5.1): edges split because a tet had all four vertices on
  /// one patch (e.g. two boundary faces in one patch), because a triangle had its three vertices
  /// on one patch-boundary line (e.g. an interior face touching two singular edges), because an
  /// edge with both ends at the same polycube corner, or because an edge sum needed more than
  /// |T_e| (pi - 2 theta_b).
  int n_split_flat_tet = 0, n_split_line_face = 0, n_split_corner_edge = 0, n_split_edge_sum = 0;
  int n_split_patch_chord = 0;  ///< interior edges with both ends on one patch (they would lie in its plane)
  int n_unresolved = 0;       ///< degenerate configurations no split could fix (boundary faces)
  int n_vertices_added = 0, n_tets_added = 0;
  int genus = 0;              ///< of the boundary surface
  bool injectivity_guaranteed = true;  ///< false for genus > 0 (Sec. 6: reconstruction absorbs errors)
  double theta_bound = 0;
  /// The deformation: Newton steps taken (0: VPOS stays the source), its inverted tets (0 by
  /// construction), and the largest extent of a patch along its axis over the bbox diagonal
  /// (the deformation's, before the snap of PolycubeOptions::snap_start).
  int deformation_iterations = 0, deformation_inverted = 0;
  int free_deformation_iterations = 0;  ///< steps of the free-axis deformation (0: labels from the source)
  bool deformed_angles = false;  ///< DIHA are the angles of the deformed VPOS (PolycubeOptions::deformed_angles)
  double deformation_gap = 0;
  /// PolycubeOptions::snap_start: whether the snapped VPOS was kept, the largest boundary move
  /// over the diagonal, tets the snap inverted before the repair, vertices the repair moved, and
  /// the largest edge-sum violation of VPOS before and after (0 when not tried).
  /// PolycubeOptions::cube_fallback: why the nearest-axis labels were given up for a cube's
  /// (empty when they were kept, or the fallback did not apply).
  std::string cube_fallback_reason;
  bool start_snapped = false;
  double snap_move = 0;
  int snap_inverted = 0, snap_repair_moved = 0;
  double snap_violation_before = 0, snap_violation_after = 0;
};

/// Prepare `field` (which must carry source positions, VPOS) for a polycube map:
/// - with options.free_deformation_iterations > 0 and no labels given: first a deformation of the
///   source towards some polycube without labels (L1 polycube, rotated into the label frame
///   nearest the source); the automatic labels, the convexity of patch boundaries and VPOS then
///   come from that deformed shape (the angles stay the source's);
/// - labels: `labels` when not empty, else the field's PLAB, else each boundary triangle's
///   nearest axis, smoothed, followed by a cleanup (teeth of a patch boundary, patches touching
///   an opposite label, small patches, patches pinched at a vertex, triangles whose vertices all
///   lie on another patch), tried in rotated frames until no patch is invalid (n_label_tries);
/// - combinatorial corrections of Sec. 5.1: midpoint splits of the edges listed in
///   PolycubeReport, positions and angles recomputed from the split positions;
/// - geometric constraints (ESUM): every boundary edge inside a patch sums to pi, between two
///   patches to pi/2 (convex) or 3 pi/2 (concave) as the source geometry turns along that pair
///   of patches; interior edges keep the structural 2 pi. PLAB = the labels (the axis rows of
///   reconstruction), BNDS = theta_b. CANG, FIXV and simt are dropped (they would contradict);
/// - with options.deformation_iterations > 0, VPOS: a locally injective deformation of the split
///   mesh towards the polycube (its labelled boundary normals turned to their axes, its patch
///   boundaries convex or concave as prescribed), the start of flattening in positions space;
///   the angles stay the source's unless options.deformed_angles. With options.snap_start its
///   patches are then put on their planes when that inverts nothing: VPOS meets the prescriptions.
/// @throw dihedra::InvalidInput without VPOS, with a boundary that is not a closed manifold
///        surface, or with given labels that put opposite axes side by side.
PolycubeReport prepare_polycube(format::AngleField& field, const std::vector<format::FaceLabel>& labels = {},
                                const PolycubeOptions& options = {});

/// Deviation of labelled boundary triangles' outward normals (as the tets of T orient them)
/// from their axes, in degrees; mean over triangles (not area weighted).
struct NormalDeviation {
  double max_deg = 0, mean_deg = 0;
  int n_faces = 0;
};
/// @throw dihedra::InvalidInput when a labelled triangle is not a boundary face of T.
[[nodiscard]] NormalDeviation normal_deviation(const Positions& V, const TetIndices& T,
                                               const std::vector<format::FaceLabel>& labels);

} // namespace dihedra::apps
