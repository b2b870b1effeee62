// SPDX-License-Identifier: GPL-3.0-or-later
// The per-tet formulas of MATH.md (Gram cofactors, det G, solid angles, corner cosines) and
// their derivatives, on the cosines and sines of the six angles of one tet. Private to the
// angles module; tests/unit_angles checks every one against numeric evaluation.
#pragma once
#include <dihedra/core/local_edges.hpp>

#include <array>
#include <cmath>

namespace dihedra::angles::detail {

/// (i, j, k, l): the face pair of column `col` followed by the two other faces, k < l.
constexpr std::array<int, 4> faces_of_pair(int col) {
  const int i = kFacePair[static_cast<size_t>(col)][0], j = kFacePair[static_cast<size_t>(col)][1];
  std::array<int, 4> out{i, j, 0, 0};
  int n = 2;
  for (int f = 0; f < 4; ++f)
    if (f != i && f != j) out[static_cast<size_t>(n++)] = f;
  return out;
}

/// Columns used by C_ij for the pair of column `col`: ij, il, ik, jl, jk, kl.
constexpr std::array<int, 6> cofactor_columns(int col) {
  const auto f = faces_of_pair(col);
  return {col, angle_column(f[0], f[3]), angle_column(f[0], f[2]), angle_column(f[1], f[3]), angle_column(f[1], f[2]),
          angle_column(f[2], f[3])};
}
inline constexpr std::array<std::array<int, 6>, 6> kCofactorColumns{
    {cofactor_columns(0), cofactor_columns(1), cofactor_columns(2), cofactor_columns(3), cofactor_columns(4), cofactor_columns(5)}};

/// The three edges through local vertex v carry the angles between the three faces != v.
constexpr std::array<int, 3> vertex_columns(int v) {
  int f[3] = {0, 0, 0}, n = 0;
  for (int x = 0; x < 4; ++x)
    if (x != v) f[n++] = x;
  return {angle_column(f[0], f[1]), angle_column(f[0], f[2]), angle_column(f[1], f[2])};
}

/// theta_a + theta_b + theta_c - pi, accurate when the sum is close to pi (slivers): the
/// largest angle is reduced by pi first (exact when it is >= pi/2, Sterbenz), then pi's
/// rounding error is removed. Used for solid angles and the corner cosines below.
inline double angle_excess(double a, double b, double c) {
  constexpr double pi_hi = 3.141592653589793116, pi_lo = 1.2246467991473532e-16;
  if (b > a) std::swap(a, b);
  if (c > a) std::swap(a, c);
  return ((a - pi_hi) + (b + c)) - pi_lo;
}

/// Solid angle at local vertex v: omega_v = sum of the three angles at v - pi (Sec. 3).
inline double solid_angle(const double* theta, int v) {
  const auto k = vertex_columns(v);
  return angle_excess(theta[k[0]], theta[k[1]], theta[k[2]]);
}

/// cos and sin of the six angles of one tet (column order of local_edges.hpp), and sine and
/// cosine of half the solid angle at each vertex (for the corner cosines).
struct TetTrig {
  std::array<double, 6> c{}, s{};
  std::array<double, 4> hs{}, hc{};
};

inline TetTrig trig_of(const double* theta) {
  TetTrig t;
  for (int k = 0; k < 6; ++k) t.c[static_cast<size_t>(k)] = std::cos(theta[k]), t.s[static_cast<size_t>(k)] = std::sin(theta[k]);
  for (int v = 0; v < 4; ++v) {
    const double half = 0.5 * solid_angle(theta, v);
    t.hs[static_cast<size_t>(v)] = std::sin(half), t.hc[static_cast<size_t>(v)] = std::cos(half);
  }
  return t;
}

/// Off-diagonal cofactor C_ij of the Gram matrix G (G_ii = 1, G_ij = -cos theta_ij), Appendix A:
/// C_ij = c_ij s_kl^2 + c_il (c_jl + c_jk c_kl) + c_ik (c_jk + c_jl c_kl).
inline double cofactor(const TetTrig& t, int col) {
  const auto& k = kCofactorColumns[static_cast<size_t>(col)];  // ij, il, ik, jl, jk, kl
  const double cij = t.c[static_cast<size_t>(k[0])], cil = t.c[static_cast<size_t>(k[1])], cik = t.c[static_cast<size_t>(k[2])];
  const double cjl = t.c[static_cast<size_t>(k[3])], cjk = t.c[static_cast<size_t>(k[4])], ckl = t.c[static_cast<size_t>(k[5])];
  const double skl = t.s[static_cast<size_t>(k[5])];
  return cij * skl * skl + cil * (cjl + cjk * ckl) + cik * (cjk + cjl * ckl);
}

/// d C_ij / d theta for the six columns (Appendix B, completed by the i<->j, k<->l symmetry):
/// d_ij = -s_ij s_kl^2, d_il = -s_il (c_jl + c_jk c_kl), d_ik = -s_ik (c_jk + c_jl c_kl),
/// d_jl = -s_jl (c_il + c_ik c_kl), d_jk = -s_jk (c_ik + c_il c_kl),
/// d_kl = -s_kl (c_ik c_jl + c_il c_jk - 2 c_ij c_kl). Indexed by column.
inline std::array<double, 6> cofactor_gradient(const TetTrig& t, int col) {
  const auto& k = kCofactorColumns[static_cast<size_t>(col)];
  const int ij = k[0], il = k[1], ik = k[2], jl = k[3], jk = k[4], kl = k[5];
  auto C = [&t](int x) { return t.c[static_cast<size_t>(x)]; };
  auto S = [&t](int x) { return t.s[static_cast<size_t>(x)]; };
  std::array<double, 6> g{};
  g[static_cast<size_t>(ij)] = -S(ij) * S(kl) * S(kl);
  g[static_cast<size_t>(il)] = -S(il) * (C(jl) + C(jk) * C(kl));
  g[static_cast<size_t>(ik)] = -S(ik) * (C(jk) + C(jl) * C(kl));
  g[static_cast<size_t>(jl)] = -S(jl) * (C(il) + C(ik) * C(kl));
  g[static_cast<size_t>(jk)] = -S(jk) * (C(ik) + C(il) * C(kl));
  g[static_cast<size_t>(kl)] = -S(kl) * (C(ik) * C(jl) + C(il) * C(jk) - 2 * C(ij) * C(kl));
  return g;
}

/// Diagonal cofactor C_ii = det of the Gram matrix of the three faces j, k, l != i:
/// 1 - c_jk^2 - c_jl^2 - c_kl^2 - 2 c_jk c_jl c_kl.
inline double diagonal_cofactor(const TetTrig& t, int i) {
  int f[3], n = 0;
  for (int x = 0; x < 4; ++x)
    if (x != i) f[n++] = x;
  const double a = t.c[static_cast<size_t>(angle_column(f[0], f[1]))], b = t.c[static_cast<size_t>(angle_column(f[0], f[2]))],
               c = t.c[static_cast<size_t>(angle_column(f[1], f[2]))];
  return 1 - a * a - b * b - c * c - 2 * a * b * c;
}

/// det G by cofactor expansion along row 0: C_00 - sum_j cos(theta_0j) C_0j (Eq. 1).
/// `C` holds the six off-diagonal cofactors by column.
inline double gram_det(const TetTrig& t, const std::array<double, 6>& C) {
  return diagonal_cofactor(t, 0) - t.c[0] * C[0] - t.c[1] * C[1] - t.c[2] * C[2];
}

/// Columns (theta_0, theta_1, theta_2) of the corner of face f at vertex v (v != f), MATH.md
/// "Corner angles from dihedral angles": with p, q the other vertices of face f,
/// theta_1 = theta[q][f] (edge v-p), theta_2 = theta[p][f] (edge v-q), theta_0 = theta[p][q].
constexpr std::array<int, 3> corner_columns(int f, int v) {
  int pq[2], n = 0;
  for (int x = 0; x < 4; ++x)
    if (x != f && x != v) pq[n++] = x;
  return {angle_column(pq[0], pq[1]), angle_column(pq[1], f), angle_column(pq[0], f)};
}

/// cos and sin of theta_0..2 of one corner, and the sine and cosine of half the solid angle
/// at its vertex.
struct CornerInput {
  double c0, s0, c1, s1, c2, s2;
  double hs, hc;  ///< sin(omega / 2), cos(omega / 2), omega = theta_0 + theta_1 + theta_2 - pi
};

/// cos phi = (c0 + c1 c2) / (s1 s2) (Eq. 3), evaluated in the identical form
/// cos phi = 1 - 2 sin(omega/2) sin(theta_0 - omega/2) / (s1 s2)
/// (c1 c2 = cos(theta_1 + theta_2) + s1 s2, then sum-to-product). On a sliver s1 s2 ~ delta^2
/// and c0 + c1 c2 cancels to ~delta^2, so the direct form loses all digits below
/// eps / delta^2; here every factor is computed to relative precision, leaving the error
/// at the level the rounding of the angles themselves imposes (~eps / delta).
inline double corner_cosine(const CornerInput& in) {
  const double sin_rest = in.s0 * in.hc - in.c0 * in.hs;  // sin(theta_0 - omega/2)
  return 1 - 2 * in.hs * sin_rest / (in.s1 * in.s2);
}

/// d cos phi / d theta_0..2 (Appendix B): -s0 / (s1 s2), -cot theta_2 - cos phi cot theta_1,
/// -cot theta_1 - cos phi cot theta_2. `cosphi` is corner_cosine(in).
inline std::array<double, 3> corner_gradient(const CornerInput& in, double cosphi) {
  const double inv = 1 / (in.s1 * in.s2);
  return {-in.s0 * inv, -(in.c2 * in.s1 + cosphi * in.c1 * in.s2) * inv, -(in.c1 * in.s2 + cosphi * in.c2 * in.s1) * inv};
}

/// Corner of face f at vertex v from the trig of its tet.
inline CornerInput corner_input(const TetTrig& t, int f, int v) {
  const auto k = corner_columns(f, v);
  auto at = [&t](int x) { return static_cast<size_t>(x); };
  return {t.c[at(k[0])], t.s[at(k[0])], t.c[at(k[1])], t.s[at(k[1])], t.c[at(k[2])], t.s[at(k[2])], t.hs[at(v)], t.hc[at(v)]};
}

/// Corner input from the six angles of one tet (reference path).
inline CornerInput corner_input(const double* theta, int f, int v) { return corner_input(trig_of(theta), f, v); }

/// The twelve corners of a tet, numbered 3 f + (v < f ? v : v - 1).
constexpr int corner_index(int f, int v) { return 3 * f + (v < f ? v : v - 1); }
constexpr std::array<int, 2> corner_of_index(int q) { return {q / 3, q % 3 < q / 3 ? q % 3 : q % 3 + 1}; }

/// Rank of corner_columns(f, v)[i] among the three (so that a sorted sparse row of the
/// three columns holds d/d theta_i at position rank).
constexpr std::array<int, 3> corner_rank(int f, int v) {
  const auto k = corner_columns(f, v);
  std::array<int, 3> r{};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) r[static_cast<size_t>(i)] += k[static_cast<size_t>(j)] < k[static_cast<size_t>(i)];
  return r;
}

} // namespace dihedra::angles::detail
