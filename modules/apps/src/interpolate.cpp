// SPDX-License-Identifier: GPL-3.0-or-later
#include <dihedra/apps/interpolate.hpp>

#include <dihedra/angles/constraints.hpp>
#include <dihedra/angles/topology.hpp>
#include <dihedra/core/errors.hpp>
#include <dihedra/reconstruct/reconstruct.hpp>

#include <Eigen/Geometry>
#include <Eigen/SVD>
#include <algorithm>
#include <array>
#include <cmath>
#include <fmt/core.h>
#include <limits>
#include <map>
#include <numbers>

namespace dihedra::apps {

namespace {

constexpr double kSumTolerance = 1e-6;  // typed weights ("0.333,0.333,0.334") need some slack

std::string name_of(const std::vector<std::string>& names, std::size_t i) {
  return i < names.size() && !names[i].empty() ? names[i] : fmt::format("pose {}", i);
}

// The first way pose `b` differs from pose `a` in connectivity, or "".
std::string connectivity_difference(const format::AngleField& a, const format::AngleField& b) {
  if (a.n_vertices != b.n_vertices) return fmt::format("{} vertices instead of {}", b.n_vertices, a.n_vertices);
  if (a.tets.rows() != b.tets.rows()) return fmt::format("{} tets instead of {}", b.tets.rows(), a.tets.rows());
  for (Eigen::Index t = 0; t < a.tets.rows(); ++t)
    if (a.tets.row(t) != b.tets.row(t))
      return fmt::format("tet {} is ({} {} {} {}) instead of ({} {} {} {})", t, b.tets(t, 0), b.tets(t, 1), b.tets(t, 2),
                         b.tets(t, 3), a.tets(t, 0), a.tets(t, 1), a.tets(t, 2), a.tets(t, 3));
  return {};
}

// The first prescription chunk in which `b` differs from `a`, or "".
std::string prescription_difference(const format::AngleField& a, const format::AngleField& b) {
  const auto same_sums = std::equal(a.edge_sums.begin(), a.edge_sums.end(), b.edge_sums.begin(), b.edge_sums.end(),
                                    [](const auto& x, const auto& y) { return x.a == y.a && x.b == y.b && x.value == y.value; });
  if (!same_sums) return "its edge sums (ESUM)";
  const auto same_corners =
      std::equal(a.corner_angles.begin(), a.corner_angles.end(), b.corner_angles.begin(), b.corner_angles.end(),
                 [](const auto& x, const auto& y) { return x.a == y.a && x.b == y.b && x.c == y.c && x.value == y.value; });
  if (!same_corners) return "its corner angles (CANG)";
  if (a.theta_bound != b.theta_bound) return "its angle bound (BNDS)";
  const auto same_fixed =
      std::equal(a.fixed_vertices.begin(), a.fixed_vertices.end(), b.fixed_vertices.begin(), b.fixed_vertices.end(),
                 [](const auto& x, const auto& y) { return x.vertex == y.vertex && x.position == y.position; });
  if (!same_fixed) return "its fixed vertices (FIXV)";
  const auto same_labels =
      std::equal(a.face_labels.begin(), a.face_labels.end(), b.face_labels.begin(), b.face_labels.end(),
                 [](const auto& x, const auto& y) { return x.a == y.a && x.b == y.b && x.c == y.c && x.label == y.label; });
  if (!same_labels) return "its polycube labels (PLAB)";
  return {};
}

std::vector<int> used_vertices(const TetIndices& T, Eigen::Index n_vertices) {
  std::vector<char> used(static_cast<size_t>(n_vertices), 0);
  for (Eigen::Index t = 0; t < T.rows(); ++t)
    for (int i = 0; i < 4; ++i) {
      const int v = T(t, i);
      if (v < 0 || v >= n_vertices) throw InvalidInput(fmt::format("tet {} uses vertex {} of {}", t, v, n_vertices));
      used[static_cast<size_t>(v)] = 1;
    }
  std::vector<int> ids;
  for (int v = 0; v < n_vertices; ++v)
    if (used[static_cast<size_t>(v)]) ids.push_back(v);
  return ids;
}

Eigen::Matrix3Xd columns_of(const Positions& V, const std::vector<int>& ids) {
  Eigen::Matrix3Xd m(3, static_cast<Eigen::Index>(ids.size()));
  for (size_t i = 0; i < ids.size(); ++i) m.col(static_cast<Eigen::Index>(i)) = V.row(ids[i]).transpose();
  return m;
}

// Edge matrix [v1 - v0, v2 - v0, v3 - v0] of tet t.
Eigen::Matrix3d edge_matrix(const Positions& V, const TetIndices& T, Eigen::Index t) {
  Eigen::Matrix3d D;
  for (int k = 0; k < 3; ++k) D.col(k) = (V.row(T(t, k + 1)) - V.row(T(t, 0))).transpose();
  return D;
}

} // namespace

std::vector<double> checked_weights(const std::vector<double>& weights, std::size_t n_poses) {
  if (weights.size() != n_poses)
    throw InvalidInput(fmt::format("interpolate: {} weights for {} poses (one weight per pose)", weights.size(), n_poses));
  double sum = 0;
  for (size_t i = 0; i < weights.size(); ++i) {
    if (!std::isfinite(weights[i]) || weights[i] < 0)
      throw InvalidInput(fmt::format("interpolate: weight {} is {}; weights must be finite and >= 0", i, weights[i]));
    sum += weights[i];
  }
  if (!(std::abs(sum - 1) <= kSumTolerance))
    throw InvalidInput(fmt::format("interpolate: the weights sum to {:.10g}; they must sum to 1", sum));
  std::vector<double> out = weights;
  for (double& w : out) w /= sum;
  return out;
}

double pose_angle_bound(const std::vector<format::AngleField>& poses, double cap) {
  double smallest = std::numbers::pi;
  for (const auto& p : poses)
    if (p.angles.size()) smallest = std::min(smallest, p.angles.minCoeff());
  return std::min(cap, 0.5 * smallest);
}

std::vector<double> two_pose_weights(double t) {
  if (!(t >= 0 && t <= 1)) throw InvalidInput(fmt::format("interpolate: t = {} is not in [0, 1]", t));
  return {1 - t, t};
}

format::Similarity interpolated_similarity(const std::vector<Positions>& poses, const TetIndices& T,
                                           const std::vector<double>& w, double* rotation_degrees) {
  if (poses.empty() || poses.size() != w.size())
    throw InvalidInput(fmt::format("interpolate: {} poses and {} weights", poses.size(), w.size()));
  const std::vector<int> ids = used_vertices(T, poses[0].rows());
  const Eigen::Matrix3Xd p0 = columns_of(poses[0], ids);
  format::Similarity s;
  s.weights = w;
  s.volume = 0;
  Eigen::Vector3d log_sum = Eigen::Vector3d::Zero();  // sum_i w_i log R_i as a rotation vector
  for (size_t i = 0; i < poses.size(); ++i) {
    if (poses[i].rows() != poses[0].rows())
      throw InvalidInput(fmt::format("interpolate: pose {} has {} positions, pose 0 {}", i, poses[i].rows(), poses[0].rows()));
    const reconstruct::SolidMoments m = reconstruct::solid_moments(poses[i], T);
    if (!(m.volume > 0)) throw InvalidInput(fmt::format("interpolate: pose {} has volume {} (not > 0)", i, m.volume));
    s.centroid += w[i] * m.centroid;
    s.volume += w[i] * m.volume;
    if (i == 0) continue;
    // R_i: Kabsch rotation from pose 0 to pose i; its principal logarithm (angle in [0, pi]).
    const Eigen::Matrix3d R = Eigen::umeyama(p0, columns_of(poses[i], ids), false).topLeftCorner<3, 3>();
    const Eigen::AngleAxisd aa(R);
    log_sum += w[i] * aa.angle() * aa.axis();
  }
  const double angle = log_sum.norm();
  const Eigen::Matrix3d R = angle > 0 ? Eigen::AngleAxisd(angle, log_sum / angle).toRotationMatrix() : Eigen::Matrix3d::Identity();
  if (rotation_degrees) *rotation_degrees = angle * 180 / std::numbers::pi;
  // Reference: pose 0 turned by R* about its vertex mean and put at the target centre; only its
  // orientation matters to the placement (ANGLEFIELD.md section 6.11).
  const Eigen::Vector3d mean = p0.rowwise().mean();
  Positions ref = poses[0];
  for (const int v : ids) ref.row(v) = (R * (poses[0].row(v).transpose() - mean) + s.centroid).transpose();
  s.reference = std::move(ref);
  return s;
}

format::AngleField interpolate(const std::vector<format::AngleField>& poses, const std::vector<double>& weights,
                               const std::vector<std::string>& names, const InterpolateOptions& options,
                               InterpolateReport* report) {
  if (poses.empty()) throw InvalidInput("interpolate: no pose given");
  const std::vector<double> w = checked_weights(weights, poses.size());
  const format::AngleField& first = poses[0];
  for (size_t i = 1; i < poses.size(); ++i) {
    if (const std::string d = connectivity_difference(first, poses[i]); !d.empty())
      throw InvalidInput(fmt::format("{}: connectivity differs from {}: {}; interpolated poses must share their tets",
                                     name_of(names, i), name_of(names, 0), d));
    if (const std::string d = prescription_difference(first, poses[i]); !d.empty())
      throw InvalidInput(fmt::format("{}: {} differ from those of {}", name_of(names, i), d, name_of(names, 0)));
  }
  format::AngleField out = first;
  out.angles = DihedralAngles::Zero(first.angles.rows(), 6);
  for (size_t i = 0; i < poses.size(); ++i) out.angles += w[i] * poses[i].angles;  // Sec. 5.2
  // Convex combinations stay in [0, pi]; clamp the last-bit rounding that could leave it.
  out.angles = out.angles.cwiseMax(0.0).cwiseMin(std::numbers::pi);
  out.unknown_chunks.clear();  // ancillary data of one pose does not describe the mix
  out.similarity.reset();
  out.positions.reset();

  InterpolateReport rep;
  rep.weights = w;
  if (options.theta_bound || options.auto_theta_bound) {
    if (first.theta_bound)
      throw InvalidInput(fmt::format("interpolate: the poses already carry the angle bound {} (BNDS)", *first.theta_bound));
    const double b = options.auto_theta_bound ? pose_angle_bound(poses) : *options.theta_bound;
    if (!(b >= 0 && b < std::numbers::pi / 4))
      throw InvalidInput(fmt::format("interpolate: angle bound {} is not in [0, pi/4)", b));
    out.theta_bound = b;
    rep.theta_bound = b;
  }
  const bool all_positions = std::all_of(poses.begin(), poses.end(), [](const auto& p) { return p.positions.has_value(); });
  if (options.positions == CarryPositions::nearest) {
    const auto nearest = static_cast<size_t>(std::max_element(w.begin(), w.end()) - w.begin());
    if (poses[nearest].positions) {
      out.positions = poses[nearest].positions;
      rep.carried_pose = static_cast<int>(nearest);
    }
  }
  if (all_positions) {
    std::vector<Positions> P;
    for (const auto& p : poses) P.push_back(*p.positions);
    out.similarity = interpolated_similarity(P, first.tets, w, &rep.rotation_degrees);
    rep.similarity = true;
  }
  std::string list;
  for (size_t i = 0; i < w.size(); ++i) list += fmt::format("{}{} {:.6g}", i ? ", " : "", name_of(names, i), w[i]);
  out.provenance.push_back(fmt::format("interpolate: weights {}", list));
  if (report) *report = std::move(rep);
  return out;
}

PrescribeReport prescribe(format::AngleField& field, const std::vector<format::EdgeSum>& edges,
                          const std::vector<format::CornerAngle>& corners, const std::string& source) {
  // Check the new records alone first, so an error names them (and the file they came from).
  format::AngleField probe;
  probe.n_vertices = field.n_vertices;
  probe.tets = field.tets;
  probe.edge_sums = edges;
  probe.corner_angles = corners;
  try {
    const angles::Topology topo = angles::build_topology(field.tets, static_cast<int>(field.n_vertices));
    (void)angles::prescriptions_of(probe, topo);
  } catch (const InvalidInput& e) {
    throw InvalidInput(fmt::format("{}: {}", source, e.what()));
  }
  PrescribeReport rep;
  std::map<std::pair<int, int>, size_t> edge_at;
  for (size_t i = 0; i < field.edge_sums.size(); ++i)
    edge_at[std::minmax(field.edge_sums[i].a, field.edge_sums[i].b)] = i;
  for (const auto& e : edges) {
    const auto it = edge_at.find(std::minmax(e.a, e.b));
    if (it != edge_at.end()) {
      field.edge_sums[it->second].value = e.value;
      ++rep.edges_replaced;
    } else {
      edge_at[std::minmax(e.a, e.b)] = field.edge_sums.size();
      field.edge_sums.push_back(e);
      ++rep.edges_added;
    }
  }
  // A corner is (a, {b, c}): the order of b and c does not matter.
  const auto corner_key = [](const format::CornerAngle& c) {
    return std::array<int, 3>{c.a, std::min(c.b, c.c), std::max(c.b, c.c)};
  };
  std::map<std::array<int, 3>, size_t> corner_at;
  for (size_t i = 0; i < field.corner_angles.size(); ++i) corner_at[corner_key(field.corner_angles[i])] = i;
  for (const auto& c : corners) {
    const auto it = corner_at.find(corner_key(c));
    if (it != corner_at.end()) {
      field.corner_angles[it->second].value = c.value;
      ++rep.corners_replaced;
    } else {
      corner_at[corner_key(c)] = field.corner_angles.size();
      field.corner_angles.push_back(c);
      ++rep.corners_added;
    }
  }
  // The corners of one triangle sum to pi: three prescribed corners must, two must stay below.
  std::map<std::array<int, 3>, std::pair<int, double>> per_triangle;
  for (const auto& c : field.corner_angles) {
    std::array<int, 3> tri{c.a, c.b, c.c};
    std::sort(tri.begin(), tri.end());
    auto& [count, sum] = per_triangle[tri];
    ++count;
    sum += c.value;
  }
  for (const auto& [tri, entry] : per_triangle) {
    const auto [count, sum] = entry;
    if ((count >= 3 && std::abs(sum - std::numbers::pi) > 1e-9 * std::numbers::pi) || (count == 2 && sum >= std::numbers::pi))
      throw InvalidInput(fmt::format("{}: the {} corner angles prescribed in triangle ({}, {}, {}) sum to {:.9g}, but a "
                                     "triangle's corners sum to pi: contradictory prescriptions",
                                     source, count, tri[0], tri[1], tri[2], sum));
  }
  return rep;
}

FrameQuality frame_quality(const Positions& reference, const Positions& frame, const TetIndices& T) {
  if (reference.rows() != frame.rows())
    throw InvalidInput(fmt::format("frame quality: {} reference positions but {} frame positions", reference.rows(), frame.rows()));
  (void)used_vertices(T, frame.rows());  // checks the ids
  FrameQuality q;
  double sum = 0;
  for (Eigen::Index t = 0; t < T.rows(); ++t) {
    const Eigen::Matrix3d D = edge_matrix(frame, T, t);
    const double det = D.determinant();
    q.volume += det / 6;
    if (det < 0) ++q.n_inverted;
    // J maps the reference tet onto the frame's: J = D_frame D_reference^-1 (Figure 5's map).
    const Eigen::Matrix3d J = D * edge_matrix(reference, T, t).inverse();
    const Eigen::Vector3d sv = Eigen::JacobiSVD<Eigen::Matrix3d>(J).singularValues();
    const double cond = sv[2] > 0 && std::isfinite(sv[0]) ? sv[0] / sv[2] : std::numeric_limits<double>::infinity();
    q.max_condition = std::max(q.max_condition, cond);
    sum += cond;
  }
  q.mean_condition = T.rows() ? sum / static_cast<double>(T.rows()) : 0;
  return q;
}

double aligned_rms(const Positions& a, const Positions& b, const TetIndices& T) {
  if (a.rows() != b.rows()) throw InvalidInput(fmt::format("aligned distance: {} positions against {}", a.rows(), b.rows()));
  const std::vector<int> ids = used_vertices(T, a.rows());
  if (ids.empty()) return 0;
  const Eigen::Matrix3Xd from = columns_of(a, ids), to = columns_of(b, ids);
  const Eigen::Matrix4d m = Eigen::umeyama(from, to, true);
  const Eigen::Matrix3Xd moved = (m.topLeftCorner<3, 3>() * from).colwise() + m.topRightCorner<3, 1>();
  return std::sqrt((moved - to).squaredNorm() / static_cast<double>(ids.size()));
}

} // namespace dihedra::apps
