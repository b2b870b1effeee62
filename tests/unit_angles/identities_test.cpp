// SPDX-License-Identifier: GPL-3.0-or-later
// Every identity of shared/design/MATH.md that the module relies on, checked numerically on
// random tetrahedra (dihedra::test::random_tet), against the module's own formulas.
#include "tet_terms.hpp"

#include <dihedra/angles/dihedral.hpp>

#include "test_support.hpp"

#include <doctest/doctest.h>

#include <Eigen/Dense>
#include <cmath>
#include <numbers>
#include <random>

using namespace dihedra;
using namespace dihedra::angles;

namespace {

constexpr int kTets = 200;

/// Geometry of one tet straight from its positions.
struct Geometry {
  std::array<Eigen::Vector3d, 4> p, n;  ///< vertices, outward unit normals of faces 0..3
  Eigen::Vector4d area;
  double volume = 0;
};

Geometry geometry_of(const TetMesh& mesh) {
  Geometry g;
  for (int i = 0; i < 4; ++i) g.p[static_cast<size_t>(i)] = mesh.V.row(mesh.T(0, i)).transpose();
  for (int f = 0; f < 4; ++f) {
    const auto& v = kFaceVertices[static_cast<size_t>(f)];
    const Eigen::Vector3d N = 0.5 * (g.p[static_cast<size_t>(v[1])] - g.p[static_cast<size_t>(v[0])]).cross(g.p[static_cast<size_t>(v[2])] - g.p[static_cast<size_t>(v[0])]);
    g.area[f] = N.norm();
    g.n[static_cast<size_t>(f)] = N / N.norm();
  }
  g.volume = (g.p[1] - g.p[0]).cross(g.p[2] - g.p[0]).dot(g.p[3] - g.p[0]) / 6;
  return g;
}

Eigen::Matrix4d gram(const double* theta) {
  Eigen::Matrix4d G = Eigen::Matrix4d::Identity();
  for (int c = 0; c < 6; ++c) {
    const auto [i, j] = kFacePair[static_cast<size_t>(c)];
    G(i, j) = G(j, i) = -std::cos(theta[c]);
  }
  return G;
}

/// Cofactor (-1)^(i+j) det(minor_ij) with Eigen.
double eigen_cofactor(const Eigen::Matrix4d& G, int i, int j) {
  Eigen::Matrix3d M;
  for (int r = 0, rr = 0; r < 4; ++r) {
    if (r == i) continue;
    for (int c = 0, cc = 0; c < 4; ++c) {
      if (c == j) continue;
      M(rr, cc++) = G(r, c);
    }
    ++rr;
  }
  return ((i + j) % 2 ? -1.0 : 1.0) * M.determinant();
}

std::array<double, 6> angles_of(const TetMesh& mesh) {
  const DihedralAngles theta = dihedral_angles(mesh.V, mesh.T);
  std::array<double, 6> out;
  for (int c = 0; c < 6; ++c) out[static_cast<size_t>(c)] = theta(0, c);
  return out;
}

double relative_error(double approx, double exact) { return std::abs(approx - exact) / std::max(1.0, std::abs(exact)); }

/// Central difference of f along column `col` of a six-angle vector.
template <class F>
double central_difference(F f, std::array<double, 6> theta, int col, double h = 1e-5) {
  theta[static_cast<size_t>(col)] += h;
  const double up = f(theta.data());
  theta[static_cast<size_t>(col)] -= 2 * h;
  return (up - f(theta.data())) / (2 * h);
}

std::array<double, 6> moved(std::array<double, 6> theta, unsigned seed, double amplitude) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> uni(-amplitude, amplitude);
  for (double& t : theta) t += uni(rng);
  return theta;
}

} // namespace

TEST_CASE("identities: atan2 dihedral formula equals acos of the normals") {
  double worst = 0;
  for (unsigned s = 1; s <= kTets; ++s) {
    const TetMesh mesh = test::random_tet(s);
    const Geometry g = geometry_of(mesh);
    const auto theta = angles_of(mesh);
    for (int c = 0; c < 6; ++c) {
      const auto [i, j] = kFacePair[static_cast<size_t>(c)];
      worst = std::max(worst, std::abs(theta[static_cast<size_t>(c)] - std::acos(-g.n[static_cast<size_t>(i)].dot(g.n[static_cast<size_t>(j)]))));
    }
  }
  MESSAGE("max |atan2 - acos| = " << worst);
  CHECK(worst < 1e-12);
}

TEST_CASE("identities: det G is zero and G a is zero with the real areas") {
  double worst_det = 0, worst_closed = 0, worst_ga = 0;
  for (unsigned s = 1; s <= kTets; ++s) {
    const TetMesh mesh = test::random_tet(s);
    const Geometry g = geometry_of(mesh);
    const auto theta = angles_of(mesh);
    const Eigen::Matrix4d G = gram(theta.data());
    worst_det = std::max(worst_det, std::abs(G.determinant()));
    const detail::TetTrig trig = detail::trig_of(theta.data());
    std::array<double, 6> C;
    for (int c = 0; c < 6; ++c) C[static_cast<size_t>(c)] = detail::cofactor(trig, c);
    worst_closed = std::max(worst_closed, std::abs(detail::gram_det(trig, C)));
    worst_ga = std::max(worst_ga, (G * g.area).norm() / g.area.norm());
  }
  MESSAGE("max |det G| Eigen " << worst_det << ", closed form " << worst_closed << ", max |G a| / |a| " << worst_ga);
  CHECK(worst_det < 1e-13);
  CHECK(worst_closed < 1e-13);
  CHECK(worst_ga < 1e-13);
}

TEST_CASE("identities: closed-form cofactors equal Eigen minors at any angles") {
  // An algebraic identity: checked at realizable angles and at random ones.
  double worst = 0;
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> uni(0.05, std::numbers::pi - 0.05);
  for (unsigned s = 1; s <= kTets; ++s) {
    std::array<double, 6> theta = angles_of(test::random_tet(s));
    if (s % 2 == 0)
      for (double& t : theta) t = uni(rng);
    const Eigen::Matrix4d G = gram(theta.data());
    const detail::TetTrig trig = detail::trig_of(theta.data());
    for (int c = 0; c < 6; ++c) {
      const auto [i, j] = kFacePair[static_cast<size_t>(c)];
      worst = std::max(worst, std::abs(detail::cofactor(trig, c) - eigen_cofactor(G, i, j)));
    }
    for (int i = 0; i < 4; ++i) worst = std::max(worst, std::abs(detail::diagonal_cofactor(trig, i) - eigen_cofactor(G, i, i)));
    std::array<double, 6> C;
    for (int c = 0; c < 6; ++c) C[static_cast<size_t>(c)] = detail::cofactor(trig, c);
    worst = std::max(worst, std::abs(detail::gram_det(trig, C) - G.determinant()));
  }
  MESSAGE("max |closed form - Eigen cofactor| = " << worst);
  CHECK(worst < 1e-14);
}

TEST_CASE("identities: cofactors are proportional to area products and give edge lengths") {
  double worst_area = 0, worst_length = 0, min_cofactor = 1;
  for (unsigned s = 1; s <= kTets; ++s) {
    const TetMesh mesh = test::random_tet(s);
    const Geometry g = geometry_of(mesh);
    const auto theta = angles_of(mesh);
    const detail::TetTrig trig = detail::trig_of(theta.data());
    // One factor per tet: C_ij / (a_i a_j), and one scale b: l_ij / (2 s_ij C_ij).
    std::array<double, 6> ratio_area, ratio_length;
    for (int c = 0; c < 6; ++c) {
      const auto [i, j] = kFacePair[static_cast<size_t>(c)];
      const auto [k, l] = kEdgeVertices[static_cast<size_t>(c)];
      const double C = detail::cofactor(trig, c);
      min_cofactor = std::min(min_cofactor, C);
      ratio_area[static_cast<size_t>(c)] = C / (g.area[i] * g.area[j]);
      ratio_length[static_cast<size_t>(c)] = (g.p[static_cast<size_t>(k)] - g.p[static_cast<size_t>(l)]).norm() / (2 * trig.s[static_cast<size_t>(c)] * C);
    }
    for (int c = 1; c < 6; ++c) {
      worst_area = std::max(worst_area, std::abs(ratio_area[static_cast<size_t>(c)] / ratio_area[0] - 1));
      worst_length = std::max(worst_length, std::abs(ratio_length[static_cast<size_t>(c)] / ratio_length[0] - 1));
    }
  }
  MESSAGE("C_ij ~ a_i a_j: " << worst_area << ", l = b 2 s C: " << worst_length << ", min C_ij " << min_cofactor);
  CHECK(worst_area < 1e-11);
  CHECK(worst_length < 1e-11);
  CHECK(min_cofactor > 0);
}

TEST_CASE("identities: solid angles equal Van Oosterom-Strackee") {
  double worst = 0;
  for (unsigned s = 1; s <= kTets; ++s) {
    const TetMesh mesh = test::random_tet(s);
    const Geometry g = geometry_of(mesh);
    const SolidAngles omega = solid_angles(dihedral_angles(mesh.V, mesh.T));
    for (int v = 0; v < 4; ++v) {
      std::array<Eigen::Vector3d, 3> r;
      for (int k = 0, n = 0; k < 4; ++k)
        if (k != v) r[static_cast<size_t>(n++)] = g.p[static_cast<size_t>(k)] - g.p[static_cast<size_t>(v)];
      const double a = r[0].norm(), b = r[1].norm(), c = r[2].norm();
      const double num = std::abs(r[0].dot(r[1].cross(r[2])));
      const double den = a * b * c + r[0].dot(r[1]) * c + r[0].dot(r[2]) * b + r[1].dot(r[2]) * a;
      const double expected = 2 * std::atan2(num, den);
      worst = std::max(worst, std::abs(omega(0, v) - expected));
    }
  }
  MESSAGE("max |omega - Van Oosterom-Strackee| = " << worst);
  CHECK(worst < 1e-12);
}

TEST_CASE("identities: corner cosines from dihedral angles equal the face angles") {
  double worst = 0, worst_forms = 0;
  for (unsigned s = 1; s <= kTets; ++s) {
    const TetMesh mesh = test::random_tet(s);
    const Geometry g = geometry_of(mesh);
    const DihedralAngles theta = dihedral_angles(mesh.V, mesh.T);
    for (int f = 0; f < 4; ++f)
      for (int v = 0; v < 4; ++v) {
        if (v == f) continue;
        std::array<int, 2> pq;
        for (int x = 0, n = 0; x < 4; ++x)
          if (x != f && x != v) pq[static_cast<size_t>(n++)] = x;
        const Eigen::Vector3d e1 = g.p[static_cast<size_t>(pq[0])] - g.p[static_cast<size_t>(v)], e2 = g.p[static_cast<size_t>(pq[1])] - g.p[static_cast<size_t>(v)];
        const double real = e1.dot(e2) / (e1.norm() * e2.norm());
        worst = std::max(worst, std::abs(corner_cosine(theta, 0, f, v) - real));
        // The direct form of MATH.md, from the same columns.
        const auto k = detail::corner_columns(f, v);
        const double t0 = theta(0, k[0]), t1 = theta(0, k[1]), t2 = theta(0, k[2]);
        const double direct = (std::cos(t0) + std::cos(t1) * std::cos(t2)) / (std::sin(t1) * std::sin(t2));
        worst_forms = std::max(worst_forms, std::abs(direct - real));
      }
  }
  MESSAGE("max |cos phi - real| = " << worst << " (direct form " << worst_forms << ")");
  CHECK(worst < 1e-12);
  CHECK(worst_forms < 1e-12);
}

TEST_CASE("identities: sliver-safe corner cosine equals the direct form at any angles") {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> uni(0.2, std::numbers::pi - 0.2);
  double worst = 0;
  for (int n = 0; n < 2000; ++n) {
    const double t0 = uni(rng), t1 = uni(rng), t2 = uni(rng);
    const double direct = (std::cos(t0) + std::cos(t1) * std::cos(t2)) / (std::sin(t1) * std::sin(t2));
    const double theta[6] = {t0, t1, t2, 0, 0, 0};
    // corner_columns(3, 0) = (theta[1][2], theta[2][3], theta[1][3]) = columns (3, 5, 4).
    double six[6];
    const auto k = detail::corner_columns(3, 0);
    six[k[0]] = theta[0], six[k[1]] = theta[1], six[k[2]] = theta[2];
    for (int c = 0; c < 6; ++c)
      if (c != k[0] && c != k[1] && c != k[2]) six[c] = 1.0;
    worst = std::max(worst, std::abs(detail::corner_cosine(detail::corner_input(six, 3, 0)) - direct) / std::max(1.0, std::abs(direct)));
  }
  MESSAGE("max relative |sliver-safe - direct| = " << worst);
  CHECK(worst < 1e-13);
}

TEST_CASE("identities: corner cosine stays accurate on slivers") {
  // A unit square with its diagonals raised and lowered by +-h/2: four dihedral angles ~h,
  // two ~pi - h. The direct formula divides an O(h^2) difference computed to ~1e-16 by
  // sin theta_1 sin theta_2 ~ h^2; the sliver-safe form keeps the error near eps / h.
  for (double h : {1e-3, 1e-5, 1e-7}) {
    TetMesh mesh;
    mesh.V.resize(4, 3);
    mesh.V << 0, 0, h / 2, 1, 0, -h / 2, 1, 1, h / 2, 0, 1, -h / 2;
    mesh.T.resize(1, 4);
    mesh.T << 0, 1, 2, 3;
    if (signed_volume(mesh.V, mesh.T.row(0).transpose()) < 0) std::swap(mesh.T(0, 2), mesh.T(0, 3));
    const Geometry g = geometry_of(mesh);
    const DihedralAngles theta = dihedral_angles(mesh.V, mesh.T);
    double worst = 0, worst_direct = 0;
    for (int f = 0; f < 4; ++f)
      for (int v = 0; v < 4; ++v) {
        if (v == f) continue;
        std::array<int, 2> pq;
        for (int x = 0, n = 0; x < 4; ++x)
          if (x != f && x != v) pq[static_cast<size_t>(n++)] = x;
        const Eigen::Vector3d e1 = g.p[static_cast<size_t>(pq[0])] - g.p[static_cast<size_t>(v)], e2 = g.p[static_cast<size_t>(pq[1])] - g.p[static_cast<size_t>(v)];
        const double real = e1.dot(e2) / (e1.norm() * e2.norm());
        worst = std::max(worst, std::abs(corner_cosine(theta, 0, f, v) - real));
        const auto k = detail::corner_columns(f, v);
        const double t0 = theta(0, k[0]), t1 = theta(0, k[1]), t2 = theta(0, k[2]);
        worst_direct = std::max(worst_direct, std::abs((std::cos(t0) + std::cos(t1) * std::cos(t2)) / (std::sin(t1) * std::sin(t2)) - real));
      }
    MESSAGE("sliver h = " << h << ": min angle " << theta.minCoeff() << ", corner cosine error " << worst
                          << " (direct form: " << worst_direct << ")");
    CHECK(worst < 1e-15 / h);
  }
}

TEST_CASE("identities: derivative formulas match central differences") {
  double worst_cof = 0, worst_det = 0, worst_corner = 0;
  for (unsigned s = 1; s <= kTets; ++s) {
    // Off the constraint set too: the formulas are identities in the six angles.
    const auto theta = s % 2 ? angles_of(test::random_tet(s)) : moved(angles_of(test::random_tet(s)), s, 0.1);
    const detail::TetTrig trig = detail::trig_of(theta.data());
    for (int pair = 0; pair < 6; ++pair) {
      const auto g = detail::cofactor_gradient(trig, pair);
      for (int col = 0; col < 6; ++col) {
        const double fd = central_difference([pair](const double* t) { return detail::cofactor(detail::trig_of(t), pair); }, theta, col);
        worst_cof = std::max(worst_cof, relative_error(g[static_cast<size_t>(col)], fd));
      }
    }
    auto det = [](const double* t) {
      const detail::TetTrig tr = detail::trig_of(t);
      std::array<double, 6> C;
      for (int c = 0; c < 6; ++c) C[static_cast<size_t>(c)] = detail::cofactor(tr, c);
      return detail::gram_det(tr, C);
    };
    for (int col = 0; col < 6; ++col) {
      const double analytic = 2 * trig.s[static_cast<size_t>(col)] * detail::cofactor(trig, col);
      worst_det = std::max(worst_det, relative_error(analytic, central_difference(det, theta, col)));
    }
    for (int f = 0; f < 4; ++f)
      for (int v = 0; v < 4; ++v) {
        if (v == f) continue;
        const detail::CornerInput in = detail::corner_input(theta.data(), f, v);
        const auto g = detail::corner_gradient(in, detail::corner_cosine(in));
        const auto k = detail::corner_columns(f, v);
        auto cosphi = [f, v](const double* t) { return detail::corner_cosine(detail::corner_input(t, f, v)); };
        for (int i = 0; i < 3; ++i)
          worst_corner = std::max(worst_corner, relative_error(g[static_cast<size_t>(i)], central_difference(cosphi, theta, k[static_cast<size_t>(i)])));
        // The other three columns do not enter the corner.
        for (int col = 0; col < 6; ++col)
          if (col != k[0] && col != k[1] && col != k[2]) worst_corner = std::max(worst_corner, std::abs(central_difference(cosphi, theta, col)));
      }
  }
  MESSAGE("max relative derivative error: dC " << worst_cof << ", d det G " << worst_det << ", d cos phi " << worst_corner);
  CHECK(worst_cof < 1e-7);
  CHECK(worst_det < 1e-7);
  CHECK(worst_corner < 1e-7);
}

TEST_CASE("identities: angle excess is exact near pi") {
  // theta_a + theta_b + theta_c - pi for a sliver vertex: pi - 1e-9 + 3e-10 + 7e-10 = 0 in
  // exact arithmetic, plus the representation error of the three doubles.
  // Reference in long double, with pi split as double(pi) + (pi - double(pi)).
  const double a = std::numbers::pi - 1e-9, b = 3e-10, c = 7e-10;
  const long double pi_lo = 1.2246467991473531772260659322750011792e-16L;
  const long double exact = (static_cast<long double>(a) - static_cast<long double>(std::numbers::pi)) + b + c - pi_lo;
  const double naive = a + b + c - std::numbers::pi;
  MESSAGE("excess " << detail::angle_excess(a, b, c) << ", naive sum " << naive);
  CHECK(std::abs(static_cast<long double>(naive) - exact) > 1e-17L);  // the naive sum is off
  CHECK(std::abs(static_cast<long double>(detail::angle_excess(a, b, c)) - exact) < 1e-24L);
  CHECK(std::abs(static_cast<long double>(detail::angle_excess(c, a, b)) - exact) < 1e-24L);
}
