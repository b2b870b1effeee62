// SPDX-License-Identifier: GPL-3.0-or-later
// Shape interpolation (Sec. 5.2), geometric prescriptions from text files (Sec. 5 "Geometric
// Constraints"), and the per-frame measures of Figure 5.
#pragma once
#include <dihedra/core/tet_mesh.hpp>         // Positions (#V x 3), TetIndices (#T x 4)
#include <dihedra/format/angle_field.hpp>    // AngleField, Similarity, EdgeSum, CornerAngle

#include <optional>
#include <string>
#include <vector>

namespace dihedra::apps {

/// Which source positions (vpos) the interpolated field carries, as the flattening start.
enum class CarryPositions {
  nearest,  ///< the pose of largest weight (the first of equal ones): an immersion near the result,
            ///< so angles-flatten can work in positions space
  none,     ///< no vpos (angles-flatten then works on the angles)
};

struct InterpolateOptions {
  CarryPositions positions = CarryPositions::nearest;
  /// Record this angle bound theta_b (BNDS) for flattening, when set.
  std::optional<double> theta_bound;
  /// Record theta_b = pose_angle_bound(poses) instead: a bound that no pose's angle breaks, so
  /// flattening leaves the poses (t = 0, 1) as they are even on meshes with slivers.
  bool auto_theta_bound = false;
};

struct InterpolateReport {
  std::vector<double> weights;  ///< as used: checked and normalized to sum exactly 1
  int carried_pose = -1;        ///< whose vpos the result carries (-1: none)
  bool similarity = false;      ///< a simt record was written (every pose has positions)
  double rotation_degrees = 0;  ///< angle of the interpolated global rotation R* relative to pose 0
  std::optional<double> theta_bound;  ///< the BNDS value recorded, if any
};

/// min(cap, half the smallest angle of every pose): the largest bound theta_b of Eq. (5) that
/// keeps every pose's own angles feasible, capped at Table 2's 0.1 rad.
[[nodiscard]] double pose_angle_bound(const std::vector<format::AngleField>& poses, double cap = 0.1);

/// Weights w_i >= 0, one per pose, summing to 1 within 1e-6; returns them divided by their sum.
/// @throw dihedra::InvalidInput naming the offending weight (count, sign, finiteness, sum).
[[nodiscard]] std::vector<double> checked_weights(const std::vector<double>& weights, std::size_t n_poses);
/// The weights {1 - t, t} of two poses. @throw dihedra::InvalidInput unless 0 <= t <= 1.
[[nodiscard]] std::vector<double> two_pose_weights(double t);

/// Linear interpolation of corresponding dihedral angles, theta* = sum_i w_i theta^i (Sec. 5.2),
/// of poses that share connectivity. The result carries pose 0's prescriptions (which every
/// pose must share) and provenance, the positions chosen by options.positions, and, when every
/// pose has positions, the similarity record of formats/ANGLEFIELD.md section 6.11
/// (interpolated_similarity) that angles2mesh applies after reconstruction.
/// `names` (one per pose, or empty) are used in error messages.
/// @throw dihedra::InvalidInput for fewer than one pose, bad weights, poses whose connectivity
///        (vertex count, tets) or prescriptions differ (naming the pose and the first difference),
///        a bound asked for when the poses already carry one, or outside [0, pi/4)
[[nodiscard]] format::AngleField interpolate(const std::vector<format::AngleField>& poses,
                                             const std::vector<double>& weights, const std::vector<std::string>& names = {},
                                             const InterpolateOptions& options = {}, InterpolateReport* report = nullptr);

/// The similarity record of interpolated poses (one #V x 3 matrix each, same tets): the
/// weighted centre of gravity and volume, and the reference positions P_0 rotated by
/// R* = exp(sum_i w_i log R_i), R_i the Kabsch rotation from pose 0 to pose i (see the spec).
/// `rotation_degrees`, when given, receives the angle of R*.
/// @pre weights checked (checked_weights); every pose of positive volume
[[nodiscard]] format::Similarity interpolated_similarity(const std::vector<Positions>& poses, const TetIndices& T,
                                                         const std::vector<double>& weights,
                                                         double* rotation_degrees = nullptr);

/// What prescribe changed.
struct PrescribeReport {
  int edges_added = 0, edges_replaced = 0, corners_added = 0, corners_replaced = 0;
};
/// Add edge-sum and corner-angle prescriptions (read by format::read_edge_prescriptions /
/// read_corner_prescriptions) to `field`; a record for an edge or corner the field already
/// prescribes replaces the old value. Each new record is checked against the mesh first
/// (angles::prescriptions_of: the edge or triangle exists, 0 < sum < |T_e| pi, 0 < angle < pi).
/// @throw dihedra::InvalidInput "SOURCE: ..." naming the record; the field is unchanged then
PrescribeReport prescribe(format::AngleField& field, const std::vector<format::EdgeSum>& edges,
                          const std::vector<format::CornerAngle>& corners, const std::string& source);

/// Distortion of a frame relative to a reference pose with the same tets (Figure 5).
struct FrameQuality {
  int n_inverted = 0;           ///< tets of negative signed volume in the frame
  double max_condition = 0;     ///< max over tets of cond(J_t), J_t the linear map from the reference tet
  double mean_condition = 0;    ///< mean of the same (sigma_max / sigma_min of J_t, >= 1; inf if degenerate)
  double volume = 0;            ///< sum of the signed tet volumes of the frame
};
/// @throw dihedra::InvalidInput when the shapes differ or a vertex id is out of range
[[nodiscard]] FrameQuality frame_quality(const Positions& reference, const Positions& frame, const TetIndices& T);

/// rms distance between corresponding vertices after the best similarity (Umeyama) maps `a`
/// onto `b`, over the vertices used by a tet. @throw dihedra::InvalidInput when the shapes differ
[[nodiscard]] double aligned_rms(const Positions& a, const Positions& b, const TetIndices& T);

} // namespace dihedra::apps
