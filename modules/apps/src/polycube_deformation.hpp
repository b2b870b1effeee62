// SPDX-License-Identifier: GPL-3.0-or-later
// A polycube-shaped deformation of the source mesh, the start of flattening in positions space
// (Sec. 3 starts from the input; an immersion near the polycube lets Gauss-Newton meet the
// boundary prescriptions of Sec. 5.1 in a few steps instead of walking there from the source
// along the domain's wall). Private to dihedra::apps; tested in tests/unit_polycube.
#pragma once
#include <dihedra/core/tet_mesh.hpp>
#include <dihedra/format/angle_field.hpp>

#include <vector>

namespace dihedra::apps::detail {

struct Deformation {
  Positions V;
  int n_inverted = 0;    ///< tets of V that are inverted or flat
  int iterations = 0;
};

/// A locally injective deformation of (V, T) whose labelled boundary triangles turn their
/// outward normals to their axes, as the deformation-based polycube methods do (Gregson et al.
/// 2011, Fu et al. 2016), and whose patch-boundary edges turn convex or concave as `sums`
/// prescribe (pi/2, 3 pi/2): projected Newton steps on deformation_energy from V, with the
/// weight growing over rounds. Every iterate is an immersion (the energy is infinite for an
/// inverted tet and the line search only accepts decreases); at most `iterations` steps.
/// `labels`: boundary triangles oriented outward, as prepare_polycube writes them (in the
/// orientation of boundary_faces).
/// `start`: the first iterate (V itself, or free_axis_deformation's result); it must be an
/// immersion, else it is returned unchanged.
[[nodiscard]] Deformation polycube_deformation(const Positions& V, const Positions& start, const TetIndices& T,
                                               const std::vector<format::FaceLabel>& labels,
                                               const std::vector<format::EdgeSum>& sums, int iterations);

/// A locally injective deformation of (V, T) towards some polycube, without labels: the L1
/// polycube energy of the boundary (Huang et al. 2014), sum_f |N_f|_1 - |N_f| over its area
/// vectors, 0 when every boundary triangle faces an axis, against the symmetric Dirichlet
/// energy, by the same projected Newton steps as polycube_deformation. It starts from V turned
/// into the frame of `frames` whose axes the boundary faces most nearly (V R, R^T applied to
/// every vertex): the result lies in that frame. The nearest axes of its boundary normals are a
/// labelling whose convexity the deformed surface shows (Sec. 5.1 takes labels as given).
[[nodiscard]] Deformation free_axis_deformation(const Positions& V, const TetIndices& T,
                                                const std::vector<Eigen::Matrix3d>& frames, int iterations);

/// The energy polycube_deformation lowers, at X: symmetric Dirichlet of every tet of X against
/// its shape in V, sum vol (|J|^2 + |J^-1|^2 - 6), infinite for an inverted or flat tet, plus
/// `weight` times the misalignment of every labelled boundary triangle (its area minus the area
/// it projects onto the plane normal to its axis: 0 when its outward normal is its axis), plus
/// `weight` times the squared distance by which the far vertex of each face at a convex
/// (concave) patch-boundary edge of `sums` lies in front of (behind) the other face's axis plane.
/// With its gradient (#V x 3) when asked. Exposed for the finite-difference test.
[[nodiscard]] double deformation_energy(const Positions& V, const TetIndices& T, const std::vector<format::FaceLabel>& labels,
                                        const std::vector<format::EdgeSum>& sums, const Eigen::MatrixXd& X, double weight,
                                        Eigen::MatrixXd* gradient = nullptr);

/// The energy free_axis_deformation lowers, at X: symmetric Dirichlet against V plus `weight`
/// times sum_f |N_f|_1 - |N_f| over the boundary's area vectors, each |.| smoothed by
/// `smoothing_fraction` times the face's area in V. With its gradient when asked (the
/// finite-difference test).
[[nodiscard]] double free_axis_energy(const Positions& V, const TetIndices& T, const Eigen::MatrixXd& X, double weight,
                                      double smoothing_fraction, Eigen::MatrixXd* gradient = nullptr);

} // namespace dihedra::apps::detail
