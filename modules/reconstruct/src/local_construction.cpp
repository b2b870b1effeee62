// SPDX-License-Identifier: GPL-3.0-or-later
#include "local_construction.hpp"

#include <dihedra/angles/dihedral.hpp>
#include <dihedra/core/local_edges.hpp>

#include <Eigen/Geometry>
#include <Eigen/LU>
#include <algorithm>
#include <array>
#include <cmath>

namespace dihedra::reconstruct::detail {

namespace {
// Smallest relative length or height a local construction keeps (longest edge = 1). Real meshes
// have slivers with heights around 1e-6 of their edges; below 1e-8 the tet is degenerate and a
// clamp keeps barycentric coordinates bounded (about 1e8) instead of infinite.
constexpr double kTiny = 1e-8;

double volume6(const TetLayout& p) {
  Eigen::Matrix3d d;
  for (int i = 0; i < 3; ++i) d.col(i) = (p.row(i + 1) - p.row(0)).transpose();
  return d.determinant();
}
} // namespace

EdgeLengths edge_lengths(const Eigen::Matrix<double, 1, 6>& theta, bool& clamped) {
  // c[i][j] = cos theta_ij, s[i][j] = sin theta_ij for face pairs i != j.
  double c[4][4] = {}, s[4][4] = {};
  for (int col = 0; col < 6; ++col) {
    const auto [i, j] = kFacePair[col];
    c[i][j] = c[j][i] = std::cos(theta[col]);
    s[i][j] = s[j][i] = std::sin(theta[col]);
  }
  EdgeLengths l;
  double longest = 0;
  for (int col = 0; col < 6; ++col) {
    const auto [i, j] = kFacePair[col];
    const auto [k, m] = kEdgeVertices[col];  // the two other faces (same ids as the edge's vertices)
    // Cofactor C_ij of the Gram matrix (MATH.md "Cell inequalities"), then l_ij = 2 s_ij C_ij.
    const double cof = c[i][j] * s[k][m] * s[k][m] + c[i][m] * (c[j][m] + c[j][k] * c[k][m]) +
                       c[i][k] * (c[j][k] + c[j][m] * c[k][m]);
    l[col] = 2.0 * s[i][j] * cof;
    if (std::isfinite(l[col]) && l[col] > longest) longest = l[col];
  }
  clamped = false;
  if (!(longest > 0) || !std::isfinite(longest)) {
    // No usable length at all: fall back to the regular tet so the layout stays finite.
    clamped = true;
    return EdgeLengths::Ones();
  }
  for (int col = 0; col < 6; ++col) {
    l[col] /= longest;
    if (!(l[col] >= kTiny)) {  // also catches NaN
      l[col] = kTiny;
      clamped = true;
    }
  }
  return l;
}

TetLayout trilaterate(const EdgeLengths& l, bool& clamped) {
  // d_ab = |v_a - v_b| is the length in the column of edge (a, b) (MATH.md "Trilateration").
  auto d2 = [&](int a, int b) { const double d = l[edge_column(a, b)]; return d * d; };
  const double d01 = l[edge_column(0, 1)];
  clamped = false;
  auto height = [&](double squared) {
    if (squared >= kTiny * kTiny) return std::sqrt(squared);
    clamped = true;  // a triangle or tetrahedron inequality fails (or nearly): keep a sliver
    return kTiny;
  };
  const double x2 = (d01 * d01 + d2(0, 2) - d2(1, 2)) / (2 * d01);
  const double y2 = height(d2(0, 2) - x2 * x2);
  const double x3 = (d01 * d01 + d2(0, 3) - d2(1, 3)) / (2 * d01);
  const double y3 = (d2(0, 3) - d2(2, 3) + x2 * x2 + y2 * y2 - 2 * x2 * x3) / (2 * y2);
  const double z3 = height(d2(0, 3) - x3 * x3 - y3 * y3);  // z3 > 0: positive orientation
  TetLayout p;
  p << 0, 0, 0,  //
      d01, 0, 0,  //
      x2, y2, 0,  //
      x3, y3, z3;
  return p;
}
namespace {
// Below this normalized volume 6 V / l_max^3 (regular tet: 0.707) the Appendix C route loses
// digits (about eps / 6V^2), so angle_layout is tried as well.
constexpr double kSliverShape = 1e-2;
// A construction whose angles differ from the field's by more than this (relative to the
// distance of each angle from 0 or pi) is not trusted, and angle_layout is tried as well.
// Both routes reproduce the angles of a well-shaped tet to ~1e-14.
constexpr double kTrustDeviation = 1e-9;
// Corner angles of a vertex link that is no spherical triangle (angles that admit no tet) are
// clamped this far from 0 and pi, so the substitute tet keeps moderate barycentric
// coordinates (~1e3) in the linear relations.
constexpr double kInvalidCorner = 1e-3;

// theta_a + theta_b + theta_c - pi without cancellation when the sum is close to pi (slivers):
// the largest angle is reduced by pi first (exact once it is >= pi/2, Sterbenz), then the
// rounding error of pi is removed.
double angle_excess(double a, double b, double c) {
  constexpr double pi_hi = 3.141592653589793116, pi_lo = 1.2246467991473532e-16;
  if (b > a) std::swap(a, b);
  if (c > a) std::swap(a, c);
  return ((a - pi_hi) + (b + c)) - pi_lo;
}

double clamp_angle(double a, double margin, bool& clamped) {
  if (a >= margin && a <= M_PI - margin) return a;
  clamped = true;
  return std::isnan(a) ? M_PI / 3 : std::clamp(a, margin, M_PI - margin);
}

// Corner angle of face f at vertex v != f: the side, opposite theta_0, of the spherical
// triangle that the three dihedral angles at v form (MATH.md "Corner angles"), by the
// half-angle formula, in which every factor keeps its relative precision. `valid` is cleared
// when the vertex link is no spherical triangle.
double corner_angle(const Eigen::Matrix<double, 1, 6>& th, int f, int v, bool& valid) {
  int pq[2], n = 0;
  for (int x = 0; x < 4; ++x)
    if (x != f && x != v) pq[n++] = x;
  const double t0 = th[angle_column(pq[0], pq[1])], t1 = th[angle_column(pq[1], f)], t2 = th[angle_column(pq[0], f)];
  const double half = 0.5 * angle_excess(t0, t1, t2);
  const double num = std::sin(half) * std::sin(t0 - half), den = std::sin(t1 - half) * std::sin(t2 - half);
  valid = num > 0 && den > 0;
  if (!(num > 0) && !(den > 0)) return M_PI / 3;
  return 2 * std::atan2(std::sqrt(std::max(num, 0.0)), std::sqrt(std::max(den, 0.0)));
}

// Distance from the first base vertex to the apex of a triangle with unit base and base
// corner angles pa, pb (law of sines); a pair that admits no triangle is scaled down.
double side_from_corners(double& pa, double& pb, bool& clamped) {
  if (pa + pb > M_PI - kTiny) {
    const double s = (M_PI - kTiny) / (pa + pb);
    pa *= s;
    pb *= s;
    clamped = true;
  }
  return std::sin(pb) / std::sin(pa + pb);
}

int parity(const std::array<int, 4>& p) {
  int inv = 0;
  for (int i = 0; i < 4; ++i)
    for (int j = i + 1; j < 4; ++j) inv += p[i] > p[j];
  return inv % 2;
}

// Largest difference between the field's angles and those of the layouts, relative to the
// distance of each field angle from 0 or pi (so that a sliver's tiny angles count fully).
std::vector<double> deviation(const DihedralAngles& theta, const std::vector<int>& tets,
                              const std::vector<TetLayout>& layouts) {
  const int n = static_cast<int>(tets.size());
  Positions soup(4 * n, 3);
  TetIndices ids(n, 4);
#pragma omp parallel for schedule(static)
  for (int k = 0; k < n; ++k) {
    soup.middleRows(4 * k, 4) = layouts[k];
    ids.row(k) << 4 * k, 4 * k + 1, 4 * k + 2, 4 * k + 3;
  }
  const DihedralAngles got = angles::dihedral_angles(soup, ids);
  std::vector<double> dev(n, 0.0);
#pragma omp parallel for schedule(static)
  for (int k = 0; k < n; ++k)
    for (int c = 0; c < 6; ++c) {
      const double want = theta(tets[k], c);
      const double scale = std::max(std::min({1.0, want, M_PI - want}), 1e-300);
      dev[k] = std::max(dev[k], std::abs(got(k, c) - want) / scale);
    }
  return dev;
}
} // namespace

TetLayout angle_layout(const Eigen::Matrix<double, 1, 6>& theta, bool& clamped) {
  clamped = false;
  // Corner angles of every face; the base is the face whose smallest corner is largest, the
  // hinge face the best of the three others (so a needle face is never used).
  double corner[4][4] = {};
  bool valid[4][4] = {};
  double quality[4];
  for (int f = 0; f < 4; ++f) {
    quality[f] = M_PI;
    for (int v = 0; v < 4; ++v)
      if (v != f) {
        corner[f][v] = corner_angle(theta, f, v, valid[f][v]);
        quality[f] = std::min(quality[f], valid[f][v] ? corner[f][v] : 0.0);
      }
  }
  const int d = static_cast<int>(std::max_element(quality, quality + 4) - quality);
  int c = -1;
  for (int x = 0; x < 4; ++x)
    if (x != d && (c < 0 || quality[x] > quality[c])) c = x;
  int ab[2], n = 0;
  for (int x = 0; x < 4; ++x)
    if (x != c && x != d) ab[n++] = x;
  const int a = ab[0], b = ab[1];
  auto used = [&](int f, int v) {
    if (!valid[f][v]) clamped = true;
    return clamp_angle(corner[f][v], valid[f][v] ? kTiny : kInvalidCorner, clamped);
  };
  // Base face d = (a, b, c) in the XY plane, c at y > 0.
  double pa = used(d, a), pb = used(d, b);
  const double ac = side_from_corners(pa, pb, clamped);
  // Hinge face c = (a, b, d), turned about edge ab by the dihedral angle there (faces c, d).
  double qa = used(c, a), qb = used(c, b);
  const double ad = side_from_corners(qa, qb, clamped);
  const double hinge = clamp_angle(theta[angle_column(c, d)], kTiny, clamped);
  TetLayout p;
  p.row(a) << 0, 0, 0;
  p.row(b) << 1, 0, 0;
  p.row(c) << ac * std::cos(pa), ac * std::sin(pa), 0;
  p.row(d) << ad * std::cos(qa), ad * std::sin(qa) * std::cos(hinge), ad * std::sin(qa) * std::sin(hinge);
  // (a, b, c, d) is positively oriented; an odd relabelling to (0, 1, 2, 3) needs the mirror,
  // which has the same angles.
  if (parity({a, b, c, d})) p.col(2) *= -1;
  double longest = 0;
  for (int e = 0; e < 6; ++e) longest = std::max(longest, (p.row(kEdgeVertices[e][0]) - p.row(kEdgeVertices[e][1])).norm());
  if (!(longest > 0) || !p.allFinite()) {
    clamped = true;
    bool unused = false;
    return trilaterate(EdgeLengths::Ones(), unused);
  }
  return p / longest;
}

TetLayout local_construction(const Eigen::Matrix<double, 1, 6>& theta, bool& infeasible) {
  bool bad_length = false, bad_height = false;
  infeasible = false;
  const TetLayout p = trilaterate(edge_lengths(theta, bad_length), bad_height);
  if (!bad_length && !bad_height) return p;
  return angle_layout(theta, infeasible);
}

LocalConstructions local_constructions(const DihedralAngles& theta) {
  const int n = static_cast<int>(theta.rows());
  LocalConstructions out;
  out.layout.resize(n);
  out.shape.assign(n, 0.0);
  out.clamped.assign(n, 0);
  out.angle_layout.assign(n, 0);
  // Appendix C first (the paper's route); the layouts it may get wrong are those it had to
  // clamp, slivers, and those whose angles do not come back.
  std::vector<char> failed(n, 0);
#pragma omp parallel for schedule(static)
  for (int t = 0; t < n; ++t) {
    bool bad_length = false, bad_height = false;
    out.layout[t] = trilaterate(edge_lengths(theta.row(t), bad_length), bad_height);
    failed[t] = bad_length || bad_height;
  }
  std::vector<int> all(n);
  for (int t = 0; t < n; ++t) all[t] = t;
  const std::vector<double> dev = deviation(theta, all, out.layout);

  std::vector<int> doubtful;
  for (int t = 0; t < n; ++t)
    if (failed[t] || volume6(out.layout[t]) < kSliverShape || !(dev[t] <= kTrustDeviation)) doubtful.push_back(t);
  // The sliver-safe route for those; keep whichever reproduces the angles better.
  const int m = static_cast<int>(doubtful.size());
  std::vector<TetLayout> alt(m);
  std::vector<char> alt_clamped(m, 0);
#pragma omp parallel for schedule(static)
  for (int k = 0; k < m; ++k) {
    bool clamped = false;
    alt[k] = angle_layout(theta.row(doubtful[k]), clamped);
    alt_clamped[k] = clamped;
  }
  const std::vector<double> alt_dev = deviation(theta, doubtful, alt);
  for (int k = 0; k < m; ++k) {
    const int t = doubtful[k];
    if (failed[t] || alt_dev[k] < dev[t]) {
      out.layout[t] = alt[k];
      out.clamped[t] = alt_clamped[k];
      out.angle_layout[t] = 1;
    }
  }
  for (int t = 0; t < n; ++t) {
    out.shape[t] = volume6(out.layout[t]);  // 6 V with the longest edge = 1
    out.n_clamped += out.clamped[t];
    out.n_angle_layout += out.angle_layout[t];
  }
  return out;
}

namespace {
// Frame of a triangle: two edges from its first vertex and the normal scaled to a length, so
// that a similarity of ratio s scales every column by s.
Eigen::Matrix3d triangle_frame(const Eigen::Matrix3d& tri) {
  Eigen::Matrix3d f;
  f.col(0) = (tri.row(1) - tri.row(0)).transpose();
  f.col(1) = (tri.row(2) - tri.row(0)).transpose();
  const Eigen::Vector3d n = f.col(0).cross(f.col(1));
  f.col(2) = n / std::sqrt(n.norm());
  return f;
}
} // namespace

Eigen::Vector3d glue_apex(const Eigen::Matrix3d& from, const Eigen::Vector3d& apex, const Eigen::Matrix3d& to) {
  const Eigen::Vector3d local = triangle_frame(from).inverse() * (apex - from.row(0).transpose());
  const Eigen::Vector3d glued = to.row(0).transpose() + triangle_frame(to) * local;
  if (glued.allFinite()) return glued;
  // A flat triangle on either side (a field far from flat has local constructions with angles at
  // 0 or pi, and the layout can then place a face's corners on a line): the apex keeps its offset
  // from the first corner, so the layout stays finite (dino_cgal's best-effort polycube field
  // gave NaN positions here).
  const Eigen::Vector3d shifted = to.row(0).transpose() + (apex - from.row(0).transpose());
  return shifted.allFinite() ? shifted : Eigen::Vector3d(to.row(0).transpose());
}

Eigen::Vector4d barycentric(const TetLayout& p, const Eigen::Vector3d& point) {
  Eigen::Matrix3d d;
  for (int i = 0; i < 3; ++i) d.col(i) = (p.row(i + 1) - p.row(0)).transpose();
  const Eigen::Vector3d a = d.inverse() * (point - p.row(0).transpose());
  return Eigen::Vector4d(1.0 - a.sum(), a[0], a[1], a[2]);
}

} // namespace dihedra::reconstruct::detail
