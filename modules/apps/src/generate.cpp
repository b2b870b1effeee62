// SPDX-License-Identifier: GPL-3.0-or-later
#include <dihedra/apps/generate.hpp>

#include <dihedra/core/errors.hpp>

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <fmt/core.h>
#include <numbers>
#include <random>
#include <vector>

namespace dihedra::apps {

namespace {
constexpr double kDegree = std::numbers::pi / 180;

void check_finite(double value, const char* what) {
  if (!std::isfinite(value)) throw InvalidInput(fmt::format("{} must be a finite number (got {})", what, value));
}
} // namespace

TetMesh box_mesh(int nx, int ny, int nz, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
  if (nx < 1 || ny < 1 || nz < 1) throw InvalidInput(fmt::format("box: cell counts {} x {} x {} must be >= 1", nx, ny, nz));
  if (!((hi - lo).minCoeff() > 0) || !lo.allFinite() || !hi.allFinite())
    throw InvalidInput("box: the upper corner must be above the lower one in x, y and z");
  const std::array<int, 3> n{nx, ny, nz};
  const auto id = [&](int i, int j, int k) { return i + (nx + 1) * (j + (ny + 1) * k); };
  TetMesh m;
  m.V.resize(static_cast<Eigen::Index>(nx + 1) * (ny + 1) * (nz + 1), 3);
  for (int k = 0; k <= nz; ++k)
    for (int j = 0; j <= ny; ++j)
      for (int i = 0; i <= nx; ++i) {
        const Eigen::Vector3d u(double(i) / nx, double(j) / ny, double(k) / nz);
        m.V.row(id(i, j, k)) = (lo + u.cwiseProduct(hi - lo)).transpose();
      }
  // Kuhn: one tet per permutation of the axes, walking 000 -> 111 one axis at a time. Every
  // cell uses the same diagonal, so neighbouring cells cut their shared square the same way.
  static constexpr std::array<std::array<int, 3>, 6> kPermutations{
      {{0, 1, 2}, {0, 2, 1}, {1, 0, 2}, {1, 2, 0}, {2, 0, 1}, {2, 1, 0}}};
  static constexpr std::array<bool, 6> kOdd{false, true, true, false, false, true};
  m.T.resize(6 * static_cast<Eigen::Index>(nx) * ny * nz, 4);
  Eigen::Index t = 0;
  for (int k = 0; k < n[2]; ++k)
    for (int j = 0; j < n[1]; ++j)
      for (int i = 0; i < n[0]; ++i)
        for (int p = 0; p < 6; ++p) {
          std::array<int, 3> c{i, j, k};
          std::array<int, 4> tet{};
          tet[0] = id(c[0], c[1], c[2]);
          for (int s = 0; s < 3; ++s) {
            ++c[kPermutations[p][s]];
            tet[s + 1] = id(c[0], c[1], c[2]);
          }
          // The tet's edge matrix is the permutation matrix: odd permutations are negative.
          if (kOdd[p]) std::swap(tet[2], tet[3]);
          m.T.row(t++) << tet[0], tet[1], tet[2], tet[3];
        }
  return m;
}

TetMesh bar_mesh(int target_tets, double aspect) {
  check_finite(aspect, "bar: aspect");
  if (target_tets < 6) throw InvalidInput(fmt::format("bar: {} tets is below one cell (6 tets)", target_tets));
  if (!(aspect > 0)) throw InvalidInput(fmt::format("bar: aspect (length / width) must be > 0 (got {})", aspect));
  // 6 a^2 (aspect a) tets for a cells across: a = cbrt(target / (6 aspect)).
  const int across = std::max(1, static_cast<int>(std::lround(std::cbrt(target_tets / (6.0 * aspect)))));
  const int along = std::max(1, static_cast<int>(std::lround(target_tets / (6.0 * across * across))));
  const double h = 1.0 / across;
  return box_mesh(along, across, across, Eigen::Vector3d(0, -0.5, -0.5), Eigen::Vector3d(along * h, 0.5, 0.5));
}

TetMesh ball_mesh(int cells_across) {
  TetMesh m = box_mesh(cells_across, cells_across, cells_across, Eigen::Vector3d::Constant(-1), Eigen::Vector3d::Constant(1));
  for (Eigen::Index v = 0; v < m.V.rows(); ++v) {
    const Eigen::RowVector3d p = m.V.row(v);
    const double r = p.norm();
    if (r > 0) m.V.row(v) = p * (p.cwiseAbs().maxCoeff() / r);  // cube shell of half-size s -> sphere of radius s
  }
  return m;
}

Positions twisted(const Positions& V, double degrees) {
  check_finite(degrees, "twist: degrees");
  if (V.rows() == 0) return V;
  const Eigen::RowVector3d lo = V.colwise().minCoeff(), hi = V.colwise().maxCoeff();
  const double y0 = 0.5 * (lo[1] + hi[1]), z0 = 0.5 * (lo[2] + hi[2]);
  const double length = hi[0] - lo[0];
  Positions out = V;
  for (Eigen::Index v = 0; v < V.rows(); ++v) {
    const double a = length > 0 ? degrees * kDegree * (V(v, 0) - lo[0]) / length : 0;
    const double y = V(v, 1) - y0, z = V(v, 2) - z0;
    out(v, 1) = y0 + std::cos(a) * y - std::sin(a) * z;
    out(v, 2) = z0 + std::sin(a) * y + std::cos(a) * z;
  }
  return out;
}

Positions bent(const Positions& V, double degrees) {
  check_finite(degrees, "bend: degrees");
  if (V.rows() == 0 || degrees == 0) return V;
  const Eigen::RowVector3d lo = V.colwise().minCoeff(), hi = V.colwise().maxCoeff();
  const double length = hi[0] - lo[0], y0 = 0.5 * (lo[1] + hi[1]), half = 0.5 * (hi[1] - lo[1]);
  const double theta = degrees * kDegree;
  const double radius = length / theta;  // of the centre line; signed: a negative bend turns to -y
  if (!(std::abs(radius) > half))
    throw InvalidInput(fmt::format("bend: {} degrees over a length of {} gives a radius {} below the half-width {}: the "
                                   "inner side would fold",
                                   degrees, length, std::abs(radius), half));
  Positions out = V;
  for (Eigen::Index v = 0; v < V.rows(); ++v) {
    const double phi = theta * (V(v, 0) - lo[0]) / length;
    const double r = radius - (V(v, 1) - y0);  // distance to the centre of curvature (x_min, y0 + radius)
    out(v, 0) = lo[0] + r * std::sin(phi);
    out(v, 1) = y0 + radius - r * std::cos(phi);
  }
  return out;
}

Positions rotate_part(const Positions& V, const RotatePart& part) {
  check_finite(part.degrees, "rotate part: degrees");
  if (!part.axis.allFinite() || !(part.axis.norm() > 0)) throw InvalidInput("rotate part: the axis must be a nonzero vector");
  if (!part.normal.allFinite() || !(part.normal.norm() > 0)) throw InvalidInput("rotate part: the normal must be a nonzero vector");
  if (!(part.at >= 0 && part.at <= 1)) throw InvalidInput(fmt::format("rotate part: at = {} is not in [0, 1]", part.at));
  if (!(part.blend > 0) || !std::isfinite(part.blend))
    throw InvalidInput(fmt::format("rotate part: blend = {} must be > 0", part.blend));
  if (part.center && !part.center->allFinite()) throw InvalidInput("rotate part: the centre must be finite");
  if (V.rows() == 0) return V;
  const Eigen::Vector3d axis = part.axis.normalized(), n = part.normal.normalized();
  const Eigen::VectorXd d = V * n;
  const double lo = d.minCoeff(), extent = d.maxCoeff() - lo;
  const double s0 = lo + part.at * extent, width = part.blend * extent;
  Eigen::Vector3d center = Eigen::Vector3d::Zero();
  if (part.center) {
    center = *part.center;
  } else {
    // The joint: the mean of the vertices in the band (else the mean of all, moved onto s0).
    int count = 0;
    for (Eigen::Index v = 0; v < V.rows(); ++v)
      if (d[v] >= s0 && d[v] <= s0 + width) {
        center += V.row(v).transpose();
        ++count;
      }
    if (count > 0) {
      center /= count;
    } else {
      center = V.colwise().mean().transpose();
      center += (s0 - center.dot(n)) * n;
    }
  }
  Positions out = V;
  for (Eigen::Index v = 0; v < V.rows(); ++v) {
    const double u = width > 0 ? std::clamp((d[v] - s0) / width, 0.0, 1.0) : (d[v] >= s0 ? 1.0 : 0.0);
    const double s = u * u * (3 - 2 * u);  // smoothstep: C1, so the map has no crease at the band ends
    if (s == 0) continue;
    const Eigen::AngleAxisd R(s * part.degrees * kDegree, axis);
    out.row(v) = (center + R * (V.row(v).transpose() - center)).transpose();
  }
  return out;
}

namespace {

/// Fraction of tets with non-positive volume.
double inverted_fraction(const Positions& V, const TetIndices& T) {
  return static_cast<double>(count_not_positive(V, T)) / static_cast<double>(T.rows());
}

} // namespace

Tangled tangled(const TetMesh& mesh, double fraction_inverted, std::uint64_t seed) {
  if (!(fraction_inverted > 0 && fraction_inverted < 1))
    throw InvalidInput(fmt::format("tangle: the inverted fraction must be in (0, 1), got {}", fraction_inverted));
  const Eigen::Index nv = mesh.V.rows();
  std::vector<char> fixed(static_cast<std::size_t>(nv), 0);
  const TriIndices F = boundary_faces(mesh.T);
  for (Eigen::Index f = 0; f < F.rows(); ++f)
    for (int k = 0; k < 3; ++k) fixed[static_cast<std::size_t>(F(f, k))] = 1;
  // Mean incident edge length per vertex (each tet edge counted once per tet: a weighting, not a count).
  Eigen::VectorXd length = Eigen::VectorXd::Zero(nv), count = Eigen::VectorXd::Zero(nv);
  for (Eigen::Index t = 0; t < mesh.T.rows(); ++t)
    for (int a = 0; a < 4; ++a)
      for (int b = a + 1; b < 4; ++b) {
        const int i = mesh.T(t, a), j = mesh.T(t, b);
        const double l = (mesh.V.row(i) - mesh.V.row(j)).norm();
        length[i] += l, length[j] += l, count[i] += 1, count[j] += 1;
      }
  // One seeded direction field, scaled: the bisection moves along a single random draw.
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> gauss;
  Positions D = Positions::Zero(nv, 3);
  for (Eigen::Index v = 0; v < nv; ++v) {
    const Eigen::Vector3d g(gauss(rng), gauss(rng), gauss(rng));
    if (!fixed[static_cast<std::size_t>(v)] && count[v] > 0) D.row(v) = g.transpose() * (length[v] / count[v]);
  }
  if (D.isZero()) throw InvalidInput("tangle: the mesh has no interior vertex to move");
  const auto at = [&](double s) { return Positions(mesh.V + s * D); };
  double lo = 0, hi = 0.25;
  while (inverted_fraction(at(hi), mesh.T) < fraction_inverted) {
    lo = hi;
    hi *= 2;
    if (hi > 64) throw InvalidInput(fmt::format("tangle: moving the interior vertices cannot invert {:.0f}% of the tets", 100 * fraction_inverted));
  }
  for (int i = 0; i < 30; ++i) {
    const double mid = 0.5 * (lo + hi);
    (inverted_fraction(at(mid), mesh.T) >= fraction_inverted ? hi : lo) = mid;
  }
  Tangled out{at(hi), hi, 0};
  out.fraction_inverted = inverted_fraction(out.V, mesh.T);
  return out;
}

} // namespace dihedra::apps
