// SPDX-License-Identifier: GPL-3.0-or-later
#include "tet_geometry.hpp"

#include <dihedra/core/local_edges.hpp>

#include <Eigen/Dense>
#include <cmath>

namespace dihedra::flatten::detail {

double dihedral_jacobian(const Corners& P, Angles6& theta, PositionJacobian* J) {
  using V3 = Eigen::Vector3d;
  const auto p = [&P](int i) -> V3 { return P.row(i).transpose(); };
  // Area-weighted outward normals N_f = (b - a) x (c - a) / 2 of face f, |N_f| = A_f.
  std::array<V3, 4> N;
  for (int f = 0; f < 4; ++f) {
    const auto& fv = kFaceVertices[f];
    N[f] = 0.5 * (p(fv[1]) - p(fv[0])).cross(p(fv[2]) - p(fv[0]));
  }
  const double volume = (p(1) - p(0)).cross(p(2) - p(0)).dot(p(3) - p(0)) / 6.0;
  for (int c = 0; c < 6; ++c) {
    const auto [i, j] = kFacePair[c];
    const auto [k, l] = kEdgeVertices[c];
    const V3 e = p(l) - p(k);
    const double len = e.norm();
    theta[c] = std::atan2(3.0 * volume * len, -2.0 * N[i].dot(N[j]));
    if (!J) continue;
    const double Ai2 = N[i].squaredNorm(), Aj2 = N[j].squaredNorm();
    const V3 gi = (len / (2.0 * Aj2)) * N[j];  // vertex i lies in face j
    const V3 gj = (len / (2.0 * Ai2)) * N[i];
    const double ti = (p(i) - p(k)).dot(e) / (len * len);
    const double tj = (p(j) - p(k)).dot(e) / (len * len);
    auto row = J->row(c);
    row.segment<3>(3 * i) = gi.transpose();
    row.segment<3>(3 * j) = gj.transpose();
    row.segment<3>(3 * k) = ((ti - 1) * gi + (tj - 1) * gj).transpose();
    row.segment<3>(3 * l) = (-ti * gi - tj * gj).transpose();
  }
  return volume;
}

bool trilaterate(const Angles6& l, Corners& P, double margin) {
  const auto d = [&l](int a, int b) { return l[edge_column(a, b)]; };
  const double d01 = d(0, 1), d02 = d(0, 2), d03 = d(0, 3), d12 = d(1, 2), d13 = d(1, 3), d23 = d(2, 3);
  if (!(l.minCoeff() > 0)) return false;
  const double scale2 = l.maxCoeff() * l.maxCoeff();
  const double x2 = (d01 * d01 + d02 * d02 - d12 * d12) / (2 * d01);
  const double y2s = d02 * d02 - x2 * x2;
  if (!(y2s > margin * scale2)) return false;
  const double y2 = std::sqrt(y2s);
  const double x3 = (d01 * d01 + d03 * d03 - d13 * d13) / (2 * d01);
  const double y3 = (d03 * d03 - d23 * d23 + x2 * x2 + y2 * y2 - 2 * x2 * x3) / (2 * y2);
  const double z3s = d03 * d03 - x3 * x3 - y3 * y3;
  if (!(z3s > margin * scale2)) return false;
  P << 0, 0, 0, d01, 0, 0, x2, y2, 0, x3, y3, std::sqrt(z3s);  // z3 > 0: positive orientation
  return true;
}

bool length_jacobian(const Angles6& l, Angles6& theta, LengthJacobian* J) {
  Corners P;
  if (!trilaterate(l, P)) return false;
  PositionJacobian dP;
  if (!(dihedral_jacobian(P, theta, J ? &dP : nullptr) > 0)) return false;
  if (!J) return true;
  Eigen::Matrix<double, 6, 12, Eigen::RowMajor> B = Eigen::Matrix<double, 6, 12, Eigen::RowMajor>::Zero();
  for (int c = 0; c < 6; ++c) {
    const auto [k, m] = kEdgeVertices[c];
    const Eigen::RowVector3d u = (P.row(m) - P.row(k)) / l[c];
    B.block<1, 3>(c, 3 * m) = u;
    B.block<1, 3>(c, 3 * k) = -u;
  }
  const Eigen::Matrix<double, 6, 6> BBt = B * B.transpose();
  // J = dP R = dP B^T (B B^T)^-1, i.e. J^T = (B B^T)^-1 B dP^T (B B^T symmetric).
  *J = BBt.ldlt().solve(B * dP.transpose()).transpose();
  return true;
}

Angles6 lengths_from_angles(const Angles6& theta, double floor) {
  const auto cs = [&theta](int a, int b) { return std::cos(theta[angle_column(a, b)]); };
  Angles6 l;
  for (int col = 0; col < 6; ++col) {
    const auto [i, j] = kFacePair[col];
    const auto [k, m] = kEdgeVertices[col];  // the two other faces
    const double skm = std::sin(theta[angle_column(k, m)]);
    const double C = cs(i, j) * skm * skm + cs(i, m) * (cs(j, m) + cs(j, k) * cs(k, m)) +
                     cs(i, k) * (cs(j, k) + cs(j, m) * cs(k, m));
    l[col] = 2 * std::sin(theta[col]) * C;
  }
  const double top = l.maxCoeff();
  if (!(top > 0)) return Angles6::Ones();
  for (int c = 0; c < 6; ++c) l[c] = std::max(l[c], floor * top);
  return l / top;
}

} // namespace dihedra::flatten::detail
