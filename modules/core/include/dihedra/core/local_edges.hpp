// SPDX-License-Identifier: GPL-3.0-or-later
// The local numbering inside one tetrahedron: the single source of the convention of
// formats/ANGLEFIELD.md section "Local edge order" and of shared/design/MATH.md.
#pragma once
#include <array>

namespace dihedra {

/// Face i of a tet is the triangle opposite vertex i.
/// Column c of the angle array is theta_ij for the face pair kFacePair[c] = (i, j); that angle
/// sits on the edge joining the two other vertices kEdgeVertices[c] = (k, l).
inline constexpr std::array<std::array<int, 2>, 6> kFacePair{{{0, 1}, {0, 2}, {0, 3}, {1, 2}, {1, 3}, {2, 3}}};
inline constexpr std::array<std::array<int, 2>, 6> kEdgeVertices{{{2, 3}, {1, 3}, {1, 2}, {0, 3}, {0, 2}, {0, 1}}};

/// Column of theta_ij for faces i != j (symmetric).
constexpr int angle_column(int i, int j) {
  if (i > j) { const int t = i; i = j; j = t; }
  return i == 0 ? j - 1 : (i == 1 ? j + 1 : 5);
}

/// Column of the angle on the edge joining local vertices a != b.
constexpr int edge_column(int a, int b) { return 5 - angle_column(a, b); }

/// The column on the opposite edge (the edge sharing no vertex with edge c).
constexpr int opposite_column(int c) { return 5 - c; }

/// Local vertices of face f (opposite vertex f), ordered so that, for a positively oriented
/// tet, the triangle's normal points out of the tet.
inline constexpr std::array<std::array<int, 3>, 4> kFaceVertices{{{1, 2, 3}, {0, 3, 2}, {0, 1, 3}, {0, 2, 1}}};

} // namespace dihedra
