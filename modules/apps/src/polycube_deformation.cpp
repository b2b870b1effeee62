// SPDX-License-Identifier: GPL-3.0-or-later
#include "polycube_deformation.hpp"

#include <dihedra/format/polycube_labels.hpp>  // axis_of_label

#include <Eigen/CholmodSupport>
#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <Eigen/LU>
#include <Eigen/Sparse>

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <limits>
#include <utility>

namespace dihedra::apps::detail {

namespace {

using SparseMatrix = Eigen::SparseMatrix<double>;
using Triplets = std::vector<Eigen::Triplet<double>>;
constexpr double kInfinity = std::numeric_limits<double>::infinity();

/// Per tet: the map from its four vertex values to their gradient (B = E D0^-1, 4 x 3, with
/// E the edge differences from vertex 0) and its rest volume.
struct RestTets {
  std::vector<Eigen::Matrix<double, 4, 3>> B;
  std::vector<double> volume;
};

RestTets rest_tets(const Positions& V, const TetIndices& T) {
  Eigen::Matrix<double, 4, 3> E;
  E << -1, -1, -1, 1, 0, 0, 0, 1, 0, 0, 0, 1;
  RestTets rest;
  rest.B.resize(T.rows());
  rest.volume.resize(T.rows());
  for (Eigen::Index t = 0; t < T.rows(); ++t) {
    Eigen::Matrix3d D;
    for (int k = 0; k < 3; ++k) D.col(k) = (V.row(T(t, k + 1)) - V.row(T(t, 0))).transpose();
    rest.volume[t] = std::abs(D.determinant()) / 6;
    rest.B[t] = E * D.inverse();
  }
  return rest;
}

/// The labelled boundary triangles (oriented outward, as boundary_faces orients them), with the
/// axis direction of their label.
struct LabelledFaces {
  std::vector<Eigen::Vector3i> F;
  std::vector<Eigen::Vector3d> axis;  ///< empty: the axes are free (free_axis_deformation)
  std::vector<double> smoothing;      ///< free axes: per face, the delta of the smoothed |.| (an area)
};

LabelledFaces labelled_faces(const std::vector<format::FaceLabel>& labels) {
  LabelledFaces faces;
  for (const auto& l : labels) {
    faces.F.emplace_back(l.a, l.b, l.c);
    faces.axis.push_back(format::axis_of_label(l.label));
  }
  return faces;
}

/// Where a patch-boundary edge (a, b) of the labels turns as its prescribed sum says: for a
/// convex edge (pi/2) the solid is the intersection of the half-spaces behind the two faces'
/// planes, so the far vertex of each face lies behind the other face's plane; for a concave
/// one (3 pi/2) in front of it. Alignment alone does not tell them apart (both have the faces'
/// normals on their axes), and the source often turns the other way near patch corners.
struct SideCondition {
  int vertex = 0, on_plane = 0;  ///< x_vertex - x_on_plane, along `normal`, has the sign of -side
  Eigen::Vector3d normal;
  double side = 1;  ///< 1: behind the plane (convex), -1: in front (concave)
};

std::vector<SideCondition> side_conditions(const LabelledFaces& faces, const std::vector<format::EdgeSum>& sums) {
  constexpr double kPi = 3.14159265358979323846;
  std::map<std::pair<int, int>, std::vector<int>> faces_at;
  for (std::size_t f = 0; f < faces.F.size(); ++f)
    for (int k = 0; k < 3; ++k) faces_at[std::minmax(faces.F[f][k], faces.F[f][(k + 1) % 3])].push_back(static_cast<int>(f));
  const auto far_vertex = [&](int f, int a, int b) {
    for (int k = 0; k < 3; ++k)
      if (faces.F[f][k] != a && faces.F[f][k] != b) return faces.F[f][k];
    return a;
  };
  std::vector<SideCondition> out;
  for (const auto& e : sums) {
    const auto it = faces_at.find(std::minmax(e.a, e.b));
    if (it == faces_at.end() || it->second.size() != 2 || std::abs(e.value - kPi) < 1e-9 || e.value > 1.75 * kPi) continue;
    const double side = e.value < kPi ? 1 : -1;
    const int f = it->second[0], g = it->second[1];
    out.push_back({far_vertex(g, e.a, e.b), e.a, faces.axis[f], side});
    out.push_back({far_vertex(f, e.a, e.b), e.a, faces.axis[g], side});
  }
  return out;
}

/// d(J^-T J^-1 J^-T)/dJ applied to dJ, times -2: the change of the gradient of |J^-1|^2.
Eigen::Matrix3d inverse_term_change(const Eigen::Matrix3d& M, const Eigen::Matrix3d& dJ) {
  const Eigen::Matrix3d dM = -M * dJ * M;
  return -2 * (dM.transpose() * M * M.transpose() + M.transpose() * dM * M.transpose() + M.transpose() * M * dM.transpose());
}

/// The symmetric positive semidefinite part of a symmetric matrix (negative eigenvalues dropped):
/// projected Newton (Teran et al. 2005) needs a convex model of every term.
template <int N>
Eigen::Matrix<double, N, N> positive_part(const Eigen::Matrix<double, N, N>& H) {
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, N, N>> eig(H);
  return eig.eigenvectors() * eig.eigenvalues().cwiseMax(0).asDiagonal() * eig.eigenvectors().transpose();
}

Eigen::Matrix3d cross_matrix(const Eigen::Vector3d& v) {
  Eigen::Matrix3d m;
  m << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return m;
}

/// A labelled face's misalignment |N| - N . axis (N its area vector); with its gradient in N and
/// the Hessian of |N|, (I - n n^T) / |N| (positive semidefinite: the term is convex in N), when asked.
double misalignment(const Eigen::Vector3d& N, const Eigen::Vector3d& axis, Eigen::Vector3d* gradient, Eigen::Matrix3d* H) {
  const double area = N.norm();
  if (gradient) gradient->setZero(), H->setZero();
  if (!(area > 0)) return 0;
  const Eigen::Vector3d n = N / area;
  if (gradient) *gradient = n - axis, *H = (Eigen::Matrix3d::Identity() - n * n.transpose()) / area;
  return area - N.dot(axis);
}

/// A face's distance from every axis, |N|_1 - |N|_2 (L1 polycube energy, Huang et al. 2014,
/// less the area so that shrinking does not pay): 0 exactly when N lies on an axis. Both norms
/// are smoothed by delta (|x| ~ sqrt(x^2 + delta^2)); with its gradient in N and the positive
/// part of its Hessian in N, when asked.
double free_misalignment(const Eigen::Vector3d& N, double delta, Eigen::Vector3d* gradient, Eigen::Matrix3d* H) {
  const double d2 = delta * delta, r = std::sqrt(N.squaredNorm() + d2);
  double E = -r;
  for (int i = 0; i < 3; ++i) E += std::sqrt(N[i] * N[i] + d2);
  if (!gradient || !(r > 0)) {
    if (gradient) gradient->setZero(), H->setZero();
    return E;
  }
  *gradient = -N / r;
  *H = -(Eigen::Matrix3d::Identity() * r * r - N * N.transpose()) / (r * r * r);
  for (int i = 0; i < 3; ++i) {
    const double a = std::sqrt(N[i] * N[i] + d2);
    if (!(a > 0)) continue;  // delta = 0 and N on a plane: a kink, no curvature to model
    (*gradient)[i] += N[i] / a;
    (*H)(i, i) += d2 / (a * a * a);
  }
  *H = positive_part<3>(*H);
  return E;
}

/// The energy of a deformation: symmetric Dirichlet of every tet against its rest shape
/// (infinite for an inverted or flat tet, so a descent that lowers it keeps an immersion) and
/// the misalignment of every labelled boundary triangle, area minus the area it projects onto
/// the plane normal to its axis (0 when its outward normal is its axis, twice its area when
/// folded back), or, with free axes, every boundary triangle's free_misalignment; and the same
/// weight times the squared distance of every vertex on the wrong side of a SideCondition's
/// plane; its gradient and a convex model of its Hessian when asked (unknown 3 v + axis).
struct DeformationEnergy {
  const TetIndices& T;
  const RestTets& rest;
  const LabelledFaces& faces;
  const std::vector<SideCondition>& sides;
  double alignment = 0;  ///< weight of the misalignment and the side conditions

  /// Hessian blocks: 144 values per tet (its 12 unknowns, column-major), 81 per face, 36 per side condition.
  std::size_t n_block_values() const {
    return 144 * static_cast<std::size_t>(T.rows()) + 81 * faces.F.size() + 36 * sides.size();
  }
  int side_unknown(std::size_t c, int i) const { return 3 * (i < 3 ? sides[c].vertex : sides[c].on_plane) + i % 3; }
  /// The unknown of entry i of tet t's block (i < 12), or of face f's block (i < 9).
  int tet_unknown(Eigen::Index t, int i) const { return 3 * T(t, i / 3) + i % 3; }
  int face_unknown(std::size_t f, int i) const { return 3 * faces.F[f][i / 3] + i % 3; }

  double value(const Eigen::MatrixXd& X, Eigen::MatrixXd* gradient = nullptr, std::vector<double>* hessian = nullptr) const {
    if (gradient) gradient->setZero(X.rows(), 3);
    if (hessian) hessian->assign(n_block_values(), 0.0);
    double E = 0;
    for (Eigen::Index t = 0; t < T.rows(); ++t) {
      Eigen::Matrix<double, 3, 4> P;
      for (int k = 0; k < 4; ++k) P.col(k) = X.row(T(t, k)).transpose();
      const Eigen::Matrix3d J = P * rest.B[t];
      if (!(J.determinant() > 0)) return kInfinity;
      const Eigen::Matrix3d M = J.inverse();
      const double vol = rest.volume[t];
      E += vol * (J.squaredNorm() + M.squaredNorm() - 6);
      if (!gradient) continue;
      const Eigen::Matrix<double, 3, 4> g = vol * (2 * J - 2 * M.transpose() * M * M.transpose()) * rest.B[t].transpose();
      for (int k = 0; k < 4; ++k) gradient->row(T(t, k)) += g.col(k).transpose();
      if (!hessian) continue;
      // d2E/dJ2 column by column (vec is column-major), then through J = P B.
      Eigen::Matrix<double, 9, 9> HJ;
      for (int c = 0; c < 9; ++c) {
        Eigen::Matrix3d dJ = Eigen::Matrix3d::Zero();
        dJ(c % 3, c / 3) = 1;
        const Eigen::Matrix3d dG = vol * (2 * dJ + inverse_term_change(M, dJ));
        HJ.col(c) = Eigen::Map<const Eigen::Matrix<double, 9, 1>>(dG.data());
      }
      HJ = positive_part<9>(0.5 * (HJ + HJ.transpose()));
      // vec(J) = (B^T kron I3) vec(P): entry (3 j + a) of vec(J) takes B(k, j) x (3 k + a).
      Eigen::Matrix<double, 9, 12> D = Eigen::Matrix<double, 9, 12>::Zero();
      for (int j = 0; j < 3; ++j)
        for (int k = 0; k < 4; ++k)
          for (int a = 0; a < 3; ++a) D(3 * j + a, 3 * k + a) = rest.B[t](k, j);
      const Eigen::Matrix<double, 12, 12> H = D.transpose() * HJ * D;
      std::copy(H.data(), H.data() + 144, hessian->begin() + 144 * t);
    }
    for (std::size_t f = 0; f < faces.F.size(); ++f) {
      const Eigen::Vector3d x0 = X.row(faces.F[f][0]), e1 = X.row(faces.F[f][1]).transpose() - x0,
                            e2 = X.row(faces.F[f][2]).transpose() - x0;
      const Eigen::Vector3d N = 0.5 * e1.cross(e2);
      Eigen::Vector3d dE_dN;
      Eigen::Matrix3d H_N;
      Eigen::Vector3d* want_g = gradient ? &dE_dN : nullptr;
      Eigen::Matrix3d* want_H = gradient ? &H_N : nullptr;
      E += alignment * (faces.axis.empty() ? free_misalignment(N, faces.smoothing[f], want_g, want_H)
                                           : misalignment(N, faces.axis[f], want_g, want_H));
      if (!gradient) continue;
      // dN/dx for the face's vertices 0, 1, 2 (Gauss-Newton: N's own second derivative dropped).
      Eigen::Matrix<double, 3, 9> dN;
      dN.block<3, 3>(0, 3) = -0.5 * cross_matrix(e2);
      dN.block<3, 3>(0, 6) = 0.5 * cross_matrix(e1);
      dN.block<3, 3>(0, 0) = -dN.block<3, 3>(0, 3) - dN.block<3, 3>(0, 6);
      const Eigen::Matrix<double, 9, 1> g = dN.transpose() * (alignment * dE_dN);
      for (int k = 0; k < 3; ++k) gradient->row(faces.F[f][k]) += g.segment<3>(3 * k).transpose();
      if (!hessian) continue;
      const Eigen::Matrix<double, 9, 9> H = dN.transpose() * (alignment * H_N) * dN;
      std::copy(H.data(), H.data() + 81, hessian->begin() + 144 * T.rows() + 81 * f);
    }
    for (std::size_t c = 0; c < sides.size(); ++c) {
      const SideCondition& q = sides[c];
      const double h = q.side * (X.row(q.vertex) - X.row(q.on_plane)).dot(q.normal.transpose());
      if (!(h > 0)) continue;
      E += alignment * h * h;
      if (!gradient) continue;
      const Eigen::RowVector3d g = 2 * alignment * h * q.side * q.normal.transpose();
      gradient->row(q.vertex) += g;
      gradient->row(q.on_plane) -= g;
      if (!hessian) continue;
      const Eigen::Matrix3d nn = 2 * alignment * q.normal * q.normal.transpose();
      Eigen::Matrix<double, 6, 6> H;
      H << nn, -nn, -nn, nn;
      std::copy(H.data(), H.data() + 36, hessian->begin() + 144 * T.rows() + 81 * faces.F.size() + 36 * c);
    }
    return E;
  }
};

/// The lower triangle of the Hessian's pattern (with its diagonal), and where every block
/// value goes in it: assembling is then a scatter-add, without triplets to sort each step.
struct HessianAssembly {
  SparseMatrix A;
  std::vector<int> slot;  ///< per block value: index into A's values, -1 above the diagonal
  std::vector<int> diagonal;

  explicit HessianAssembly(const DeformationEnergy& energy, int n) {
    std::vector<std::pair<int, int>> entries;
    entries.reserve(energy.n_block_values() + n);
    for (Eigen::Index t = 0; t < energy.T.rows(); ++t)
      for (int j = 0; j < 12; ++j)
        for (int i = 0; i < 12; ++i) entries.emplace_back(energy.tet_unknown(t, i), energy.tet_unknown(t, j));
    for (std::size_t f = 0; f < energy.faces.F.size(); ++f)
      for (int j = 0; j < 9; ++j)
        for (int i = 0; i < 9; ++i) entries.emplace_back(energy.face_unknown(f, i), energy.face_unknown(f, j));
    for (std::size_t c = 0; c < energy.sides.size(); ++c)
      for (int j = 0; j < 6; ++j)
        for (int i = 0; i < 6; ++i) entries.emplace_back(energy.side_unknown(c, i), energy.side_unknown(c, j));
    Triplets pattern;
    for (const auto& [r, c] : entries)
      if (r >= c) pattern.emplace_back(r, c, 0.0);
    for (int i = 0; i < n; ++i) pattern.emplace_back(i, i, 0.0);
    A.resize(n, n);
    A.setFromTriplets(pattern.begin(), pattern.end());
    A.makeCompressed();
    const auto find = [&](int r, int c) {
      const int* begin = A.innerIndexPtr() + A.outerIndexPtr()[c];
      const int* end = A.innerIndexPtr() + A.outerIndexPtr()[c + 1];
      return static_cast<int>(std::lower_bound(begin, end, r) - A.innerIndexPtr());
    };
    slot.reserve(entries.size());
    for (const auto& [r, c] : entries) slot.push_back(r >= c ? find(r, c) : -1);
    for (int i = 0; i < n; ++i) diagonal.push_back(find(i, i));
  }

  /// A = the blocks summed, plus `relative_shift` times its largest diagonal entry on the diagonal.
  void assemble(const std::vector<double>& blocks, double relative_shift) {
    double* values = A.valuePtr();
    std::fill(values, values + A.nonZeros(), 0.0);
    for (std::size_t k = 0; k < blocks.size(); ++k)
      if (slot[k] >= 0) values[slot[k]] += blocks[k];
    double largest = 0;
    for (const int d : diagonal) largest = std::max(largest, values[d]);
    for (const int d : diagonal) values[d] += relative_shift * largest;
  }
};

/// Backtracking from the full Newton step d until E decreases enough (Armijo); X moves there and
/// the new E is returned, or X stays and E is returned. An inverted tet makes the energy
/// infinite, so no accepted step inverts one.
double backtrack(const DeformationEnergy& energy, Eigen::MatrixXd& X, const Eigen::MatrixXd& d, double E, double slope) {
  constexpr double kArmijo = 1e-4;
  double t = 1;
  for (int tries = 0; tries < 40; ++tries, t *= 0.5) {
    Eigen::MatrixXd trial = X + t * d;
    const double E_trial = energy.value(trial);
    if (E_trial <= E + kArmijo * t * slope) {
      X = std::move(trial);
      return E_trial;
    }
  }
  return E;
}

} // namespace

namespace {

/// How the weight of the alignment terms, relative to volume / boundary area (at 1, the whole
/// boundary folded back costs twice the volume, about what stretching every tet to twice its
/// length along one axis costs), grows geometrically from `first` to `last` over `rounds`.
struct WeightSchedule {
  double first, last;
  int rounds;
};
/// The labelled deformation's: up to 1e5, where the alignment dominates and the patches come
/// within 4e-4 of the diagonal of their planes (dino_cgal with cube labels; 3.4e-2 when it
/// stopped at 1e3 after 5 rounds, and flattening from there did not converge in 230 s, from
/// here in 3.5 s). The free-axis deformation's ends at 1e3: its labels are read, not imposed.
constexpr WeightSchedule kLabelledSchedule{0.1, 1e5, 7}, kFreeAxisSchedule{0.1, 1e3, 5};

/// Projected Newton steps on `energy` from X, at most `iterations` split over the schedule's
/// rounds. `per_round(r, rounds)` is called before round r (the free axes' smoothing). Every
/// accepted step lowers the energy, so every iterate is an immersion. Returns the steps taken.
template <class PerRound>
int descend(DeformationEnergy& energy, Eigen::MatrixXd& X, double volume_over_area, int iterations,
            const WeightSchedule& schedule, PerRound per_round) {
  constexpr double kRegularization = 1e-8;
  constexpr double kSettled = 1e-4;  // a round ends after a step that lowers E by less than this fraction
  const int n = static_cast<int>(3 * X.rows());
  Eigen::CholmodSupernodalLLT<SparseMatrix, Eigen::Lower> solver;
  solver.cholmod().print = 0;
  HessianAssembly assembly(energy, n);
  solver.analyzePattern(assembly.A);
  const int rounds = schedule.rounds;
  const int steps_per_round = std::max(1, iterations / rounds);
  std::vector<double> H;
  int taken = 0;
  for (int round = 0; round < rounds; ++round) {
    per_round(round, rounds);
    energy.alignment = schedule.first * std::pow(schedule.last / schedule.first, double(round) / (rounds - 1)) * volume_over_area;
    for (int it = 0; it < steps_per_round; ++it) {
      Eigen::MatrixXd g;
      const double E = energy.value(X, &g, &H);
      assembly.assemble(H, kRegularization);
      solver.factorize(assembly.A);
      if (solver.info() != Eigen::Success) break;
      const Eigen::MatrixXd gt = g.transpose();
      const Eigen::VectorXd step = -solver.solve(Eigen::Map<const Eigen::VectorXd>(gt.data(), n));
      const Eigen::MatrixXd d = Eigen::Map<const Eigen::MatrixXd>(step.data(), 3, X.rows()).transpose();
      const double slope = (d.array() * g.array()).sum();
      if (!(slope < 0) || -slope < 1e-12 * std::abs(E)) break;
      const double E_new = backtrack(energy, X, d, E, slope);
      if (!(E_new < E)) break;
      ++taken;
      if (E - E_new < kSettled * E) break;
    }
  }
  return taken;
}

double total_volume(const RestTets& rest) {
  double volume = 0;
  for (double v : rest.volume) volume += v;
  return volume;
}

double face_area(const Positions& V, const Eigen::Vector3i& f) {
  return 0.5 * (V.row(f[1]) - V.row(f[0])).cross(V.row(f[2]) - V.row(f[0])).norm();
}

/// Of label_frames' rotations, the one whose axes the boundary's area vectors lie nearest
/// (smallest sum of |R^T N|_1): the free axes' deformation starts there.
Eigen::Matrix3d nearest_frame(const Positions& V, const std::vector<Eigen::Vector3i>& F, const std::vector<Eigen::Matrix3d>& frames) {
  Eigen::Matrix3d best = Eigen::Matrix3d::Identity();
  double best_sum = kInfinity;
  for (const auto& R : frames) {
    double sum = 0;
    for (const auto& f : F) sum += (R.transpose() * (V.row(f[1]) - V.row(f[0])).cross(V.row(f[2]) - V.row(f[0])).transpose()).lpNorm<1>();
    if (sum < best_sum - 1e-12 * std::abs(sum)) best_sum = sum, best = R;
  }
  return best;
}

} // namespace

Deformation polycube_deformation(const Positions& V0, const Positions& start, const TetIndices& T,
                                 const std::vector<format::FaceLabel>& labels, const std::vector<format::EdgeSum>& sums,
                                 int iterations) {
  const RestTets rest = rest_tets(V0, T);
  const LabelledFaces faces = labelled_faces(labels);
  const std::vector<SideCondition> sides = side_conditions(faces, sums);
  double area = 0;
  for (const auto& f : faces.F) area += face_area(V0, f);
  Deformation result{start, count_not_positive(start, T), 0};
  if (!(area > 0) || result.n_inverted > 0) return result;
  Eigen::MatrixXd X = start;
  DeformationEnergy energy{T, rest, faces, sides};
  result.iterations = descend(energy, X, total_volume(rest) / area, iterations, kLabelledSchedule, [](int, int) {});
  result.V = X;
  result.n_inverted = count_not_positive(result.V, T);
  return result;
}

namespace {
/// The boundary triangles of T without labels (free axes), with their areas in V.
LabelledFaces free_faces(const Positions& V, const TetIndices& T, std::vector<double>& area) {
  const TriIndices B = boundary_faces(T);
  LabelledFaces faces;
  for (Eigen::Index f = 0; f < B.rows(); ++f) {
    faces.F.emplace_back(B(f, 0), B(f, 1), B(f, 2));
    area.push_back(face_area(V, faces.F.back()));
  }
  faces.smoothing.assign(faces.F.size(), 0.0);
  return faces;
}

void set_smoothing(LabelledFaces& faces, const std::vector<double>& area, double fraction) {
  for (std::size_t f = 0; f < faces.F.size(); ++f) faces.smoothing[f] = fraction * area[f];
}
} // namespace

Deformation free_axis_deformation(const Positions& V0, const TetIndices& T, const std::vector<Eigen::Matrix3d>& frames,
                                  int iterations) {
  std::vector<double> rest_area;  // the same in V0 and in V: the frame is a rotation
  LabelledFaces faces = free_faces(V0, T, rest_area);
  const Positions V = V0 * nearest_frame(V0, faces.F, frames);  // rows: R^T x
  double area = 0;
  for (const double a : rest_area) area += a;
  Deformation result{V, count_not_positive(V, T), 0};
  if (!(area > 0) || result.n_inverted > 0) return result;
  const RestTets rest = rest_tets(V, T);
  const std::vector<SideCondition> no_sides;
  DeformationEnergy energy{T, rest, faces, no_sides};
  Eigen::MatrixXd X = V;
  // The smoothing shrinks from a third of each face's area to a hundredth over the rounds: wide
  // at first, so that faces far from every axis feel a pull, then sharp enough to flatten patches.
  const auto per_round = [&](int round, int rounds) {
    set_smoothing(faces, rest_area, 0.3 * std::pow(0.01 / 0.3, double(round) / (rounds - 1)));
  };
  result.iterations = descend(energy, X, total_volume(rest) / area, iterations, kFreeAxisSchedule, per_round);
  result.V = X;
  result.n_inverted = count_not_positive(result.V, T);
  return result;
}

double deformation_energy(const Positions& V, const TetIndices& T, const std::vector<format::FaceLabel>& labels,
                          const std::vector<format::EdgeSum>& sums, const Eigen::MatrixXd& X, double weight,
                          Eigen::MatrixXd* gradient) {
  const RestTets rest = rest_tets(V, T);
  const LabelledFaces faces = labelled_faces(labels);
  const std::vector<SideCondition> sides = side_conditions(faces, sums);
  return DeformationEnergy{T, rest, faces, sides, weight}.value(X, gradient);
}

double free_axis_energy(const Positions& V, const TetIndices& T, const Eigen::MatrixXd& X, double weight,
                        double smoothing_fraction, Eigen::MatrixXd* gradient) {
  std::vector<double> area;
  LabelledFaces faces = free_faces(V, T, area);
  set_smoothing(faces, area, smoothing_fraction);
  const RestTets rest = rest_tets(V, T);
  const std::vector<SideCondition> no_sides;
  return DeformationEnergy{T, rest, faces, no_sides, weight}.value(X, gradient);
}

} // namespace dihedra::apps::detail
