// SPDX-License-Identifier: GPL-3.0-or-later
#include <dihedra/flatten/untangle.hpp>

#include <dihedra/angles/dihedral.hpp>


#include "lbfgs.hpp"
#include "problem.hpp"  // kParallelTets

#include <Eigen/Dense>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <optional>
#include <vector>

namespace dihedra::flatten {

using detail::kParallelTets;
using detail::LbfgsSettings;
using detail::LbfgsOutcome;
using detail::SmoothFunction;
using detail::minimize_lbfgs;

namespace {

/// chi(eps, D) = (D + sqrt(eps^2 + D^2)) / 2: a positive stand-in for det J that tends to D
/// for D > 0 as eps -> 0 (Garanzha et al., Eq. 3); written so that it does not cancel for D < 0.
double chi(double eps, double D) {
  const double root = std::sqrt(eps * eps + D * D);
  return D > 0 ? 0.5 * (D + root) : 0.5 * eps * eps / (root - D);
}
double chi_derivative(double eps, double D) { return 0.5 + 0.5 * D / std::sqrt(eps * eps + D * D); }

/// Gradients of the barycentric coordinates of the regular tet of volume `volume` (rows 0..3):
/// J = sum_i X_i N_i^T maps it onto a tet with vertices X_i.
Eigen::Matrix<double, 4, 3> reference_gradients(double volume) {
  const double a = std::cbrt(6 * std::sqrt(2.0) * volume);  // edge of a regular tet of that volume
  Eigen::Matrix3d edges;  // rows: R1 - R0, R2 - R0, R3 - R0, positively oriented
  edges << a, 0, 0, a / 2, a * std::sqrt(3.0) / 2, 0, a / 2, a * std::sqrt(3.0) / 6, a * std::sqrt(2.0 / 3);
  Eigen::Matrix<double, 4, 3> S;
  S << -1, -1, -1, 1, 0, 0, 0, 1, 0, 0, 0, 1;
  return S * edges.inverse().transpose();
}

/// The reference of a tet whose reference corners are X (rows 0..3): their barycentric
/// gradients, so that J = sum_i X'_i N_i^T maps X onto the tet X' (det J = 1 at rest), when X
/// is well shaped (normalized volume 6 sqrt 2 V / l_rms^3 at least kWellShaped); the regular tet
/// of X's volume when X is a positive sliver (a sliver reference makes the energy too stiff
/// for L-BFGS: placement's repair of screw_polyfem_6k at 4 bits untangled with regular
/// references and not with the slivers'); none when X is not positive.
constexpr double kWellShaped = 0.2;
std::optional<Eigen::Matrix<double, 4, 3>> own_gradients(const Eigen::Matrix<double, 4, 3>& X) {
  Eigen::Matrix3d edges;
  for (int i = 0; i < 3; ++i) edges.row(i) = X.row(i + 1) - X.row(0);
  const double volume = edges.determinant() / 6;
  if (!(volume > 0)) return std::nullopt;
  const std::array<Eigen::Vector3d, 4> corners{X.row(0).transpose(), X.row(1).transpose(), X.row(2).transpose(), X.row(3).transpose()};
  if (angles::tet_normalized_volume(corners) < kWellShaped) return reference_gradients(volume);
  Eigen::Matrix<double, 4, 3> S;
  S << -1, -1, -1, 1, 0, 0, 0, 1, 0, 0, 0, 1;
  return S * edges.inverse().transpose();
}

/// The energy sum_t (1 - w) |J|^2 / chi^(2/3) + w (det J^2 + 1) / chi over the free coordinates.
class FoldoverFreeEnergy final : public SmoothFunction {
public:
  FoldoverFreeEnergy(const TetIndices& T, const Positions& V, const std::vector<char>& pinned, const Positions* reference,
                     double min_det)
      : T_(T), X_(V), min_det_(min_det) {
    const Positions& R = reference ? *reference : V;
    double volume = 0;
    for (Eigen::Index t = 0; t < T.rows(); ++t) volume += signed_volume(R, T.row(t).transpose());
    const double mean = std::max(std::abs(volume), 1e-300) / static_cast<double>(std::max<Eigen::Index>(T.rows(), 1));
    N_.assign(static_cast<std::size_t>(T.rows()), reference_gradients(mean));
    if (reference)
      for (Eigen::Index t = 0; t < T.rows(); ++t) {
        Eigen::Matrix<double, 4, 3> X;
        for (int i = 0; i < 4; ++i) X.row(i) = R.row(T(t, i));
        if (const auto N = own_gradients(X)) N_[static_cast<std::size_t>(t)] = *N;
      }
    slot_.assign(static_cast<std::size_t>(V.rows()), -1);
    for (Eigen::Index v = 0; v < V.rows(); ++v)
      if (!pinned[static_cast<std::size_t>(v)]) {
        slot_[static_cast<std::size_t>(v)] = static_cast<int>(free_.size());
        free_.push_back(static_cast<int>(v));
      }
    movable_.resize(static_cast<std::size_t>(T.rows()));
    for (Eigen::Index t = 0; t < T.rows(); ++t)
      movable_[static_cast<std::size_t>(t)] = slot_[static_cast<std::size_t>(T(t, 0))] >= 0 || slot_[static_cast<std::size_t>(T(t, 1))] >= 0 ||
                                              slot_[static_cast<std::size_t>(T(t, 2))] >= 0 || slot_[static_cast<std::size_t>(T(t, 3))] >= 0;
    grad_.resize(static_cast<std::size_t>(12) * T.rows());
    det_.resize(T.rows());
  }

  Eigen::VectorXd free_coordinates() const {
    Eigen::VectorXd x(3 * static_cast<Eigen::Index>(free_.size()));
    for (std::size_t k = 0; k < free_.size(); ++k) x.segment<3>(3 * static_cast<Eigen::Index>(k)) = X_.row(free_[k]).transpose();
    return x;
  }
  void scatter(const Eigen::VectorXd& x) {
    for (std::size_t k = 0; k < free_.size(); ++k) X_.row(free_[k]) = x.segment<3>(3 * static_cast<Eigen::Index>(k)).transpose();
  }
  const Positions& positions() const { return X_; }
  void set_eps(double eps) { eps_ = eps; }
  double eps() const { return eps_; }
  /// Over the tets with a free vertex: the smallest det J above min_det.
  double min_det() const {
    double m = std::numeric_limits<double>::infinity();
    for (Eigen::Index t = 0; t < det_.size(); ++t)
      if (movable_[static_cast<std::size_t>(t)]) m = std::min(m, det_[t] - min_det_);
    return std::isfinite(m) ? m : 0.0;
  }
  /// Tets with a free vertex at most min_det, and the others inverted or flat (which no move mends).
  int inverted() const {
    int n = 0;
    for (Eigen::Index t = 0; t < det_.size(); ++t) n += !(det_[t] > (movable_[static_cast<std::size_t>(t)] ? min_det_ : 0.0));
    return n;
  }

  double value(const Eigen::VectorXd& x) override {
    scatter(x);
    const int n = static_cast<int>(T_.rows());
    double E = 0;
#pragma omp parallel for schedule(static) reduction(+ : E) if (n >= kParallelTets)
    for (int t = 0; t < n; ++t) E += tet(t);
    return E;
  }
  void gradient(Eigen::VectorXd& g) override {
    g.setZero(3 * static_cast<Eigen::Index>(free_.size()));
    for (Eigen::Index t = 0; t < T_.rows(); ++t)
      for (int i = 0; i < 4; ++i) {
        const int s = slot_[static_cast<std::size_t>(T_(t, i))];
        if (s >= 0) g.segment<3>(3 * s) += Eigen::Map<const Eigen::Vector3d>(grad_.data() + 12 * t + 3 * i);
      }
  }

  /// Updates eps from the round's result (Garanzha et al., Sec. 4): towards 0 as the
  /// energy settles and the smallest det J turns positive.
  void update_eps(double E_before, double E_after) {
    const double sigma = std::max(1 - E_after / E_before, 0.1);
    const double dmin = min_det();
    const double mu = (1 - sigma) * chi(eps_, dmin);
    eps_ = dmin < mu ? 2 * std::sqrt(mu * (mu - dmin)) : 1e-10;
  }

private:
  /// Energy of tet t; its gradient per vertex into grad_, det J into det_.
  double tet(int t) {
    Eigen::Matrix3d J = Eigen::Matrix3d::Zero();
    const auto& N = N_[static_cast<std::size_t>(t)];
    for (int i = 0; i < 4; ++i) J += X_.row(T_(t, i)).transpose() * N.row(i);
    const double D = J.determinant();
    det_[t] = D;
    Eigen::Matrix3d K;  // d det / d J: the cofactor matrix
    K.row(0) = J.row(1).cross(J.row(2));
    K.row(1) = J.row(2).cross(J.row(0));
    K.row(2) = J.row(0).cross(J.row(1));
    const double c1 = chi(eps_, D), c2 = std::pow(c1, 2.0 / 3), c3 = chi_derivative(eps_, D);
    const double f = J.squaredNorm() / c2, g = (D * D + 1) / c1;
    const Eigen::Matrix3d dE = (1 - kVolumeWeight) * (J * (2 / c2) - K * (2 * f * c3 / (3 * c1))) +
                               kVolumeWeight * (K * ((2 * D - g * c3) / c1));
    for (int i = 0; i < 4; ++i) Eigen::Map<Eigen::Vector3d>(grad_.data() + 12 * static_cast<std::size_t>(t) + 3 * i) = dE * N.row(i).transpose();
    return (1 - kVolumeWeight) * f + kVolumeWeight * g;
  }

  static constexpr double kVolumeWeight = 0.5;  ///< their theta: shape and volume terms weigh the same in 3-D
  const TetIndices& T_;
  Positions X_;
  std::vector<Eigen::Matrix<double, 4, 3>> N_;  ///< per tet: its reference's barycentric gradients
  std::vector<int> slot_, free_;
  std::vector<char> movable_;  ///< per tet: has a free vertex
  double min_det_ = 0;
  std::vector<double> grad_;
  Eigen::VectorXd det_;
  double eps_ = 1;
};

} // namespace

UntangleOutcome untangle_positions(const TetIndices& T, Positions& V, const std::vector<char>& pinned,
                                   const UntangleSettings& s) {
  UntangleOutcome out;
  FoldoverFreeEnergy energy(T, V, pinned, s.reference, s.min_det);
  Eigen::VectorXd x = energy.free_coordinates();
  double E = energy.value(x);
  out.inverted_before = out.inverted_after = energy.inverted();
  if (out.inverted_before == 0 || x.size() == 0) {
    out.untangled = out.inverted_before == 0;
    return out;
  }
  LbfgsSettings ls;
  ls.max_iterations = s.iterations_per_round;
  ls.gradient_tolerance = 1e-6;
  while (out.rounds < s.max_rounds && out.iterations < s.max_iterations) {
    ++out.rounds;
    const LbfgsOutcome r = minimize_lbfgs(energy, x, ls, {});
    out.iterations += r.iterations;
    const double E_after = energy.value(x);
    out.inverted_after = energy.inverted();
    // Stop at the first positive map: Gauss-Newton takes over from there.
    if (out.inverted_after == 0) break;
    energy.update_eps(E, E_after);
    E = energy.value(x);  // the next round starts with the new eps
  }
  out.untangled = out.inverted_after == 0;
  if (out.untangled || (s.keep_partial && out.inverted_after < out.inverted_before)) V = energy.positions();
  return out;
}

} // namespace dihedra::flatten
