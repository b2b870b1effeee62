// SPDX-License-Identifier: GPL-3.0-or-later
#include "angles_test_util.hpp"

#include <dihedra/angles/dihedral.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

namespace dihedra::test {

using namespace dihedra::angles;

namespace {

using ColMatrix = Eigen::SparseMatrix<double, Eigen::ColMajor, int>;

/// Greedy colouring: angles sharing a row of Jc or Jd get different colours.
std::vector<int> colour_angles(const SparseRowMatrix& Jc, const SparseRowMatrix& Jd, int& n_colours) {
  const int n = static_cast<int>(Jc.cols());
  const ColMatrix Cc = Jc, Cd = Jd;
  std::vector<int> colour(static_cast<size_t>(n), -1), mark;
  n_colours = 0;
  for (int a = 0; a < n; ++a) {
    auto visit = [&](const ColMatrix& C, const SparseRowMatrix& R) {
      for (ColMatrix::InnerIterator r(C, a); r; ++r)
        for (SparseRowMatrix::InnerIterator b(R, r.row()); b; ++b) {
          const int cb = colour[static_cast<size_t>(b.col())];
          if (cb >= 0) mark[static_cast<size_t>(cb)] = a;
        }
    };
    mark.resize(static_cast<size_t>(n_colours) + 1, -1);
    visit(Cc, Jc);
    visit(Cd, Jd);
    int k = 0;
    while (mark[static_cast<size_t>(k)] == a) ++k;
    colour[static_cast<size_t>(a)] = k;
    n_colours = std::max(n_colours, k + 1);
  }
  return colour;
}

std::vector<Family> families_of_rows(const ConstraintSet& set, bool equality) {
  std::vector<Family> out(static_cast<size_t>(equality ? set.n_equalities() : set.n_inequalities()));
  for (int f = 0; f < kFamilyCount; ++f) {
    if (is_equality(static_cast<Family>(f)) != equality) continue;
    const auto [first, count] = set.rows_of(static_cast<Family>(f));
    std::fill(out.begin() + first, out.begin() + first + count, static_cast<Family>(f));
  }
  return out;
}

} // namespace

JacobianCheck check_jacobian(const ConstraintSet& set, const DihedralAngles& theta, double h) {
  SparseRowMatrix Jc, Jd;
  set.jacobian(theta, Jc, Jd);
  JacobianCheck out;
  const std::vector<int> colour = colour_angles(Jc, Jd, out.n_colors);
  const std::vector<Family> fam_c = families_of_rows(set, true), fam_d = families_of_rows(set, false);
  Eigen::VectorXd cp, dp, cm, dm;
  for (int k = 0; k < out.n_colors; ++k) {
    Eigen::VectorXd step = Eigen::VectorXd::Zero(theta.size());
    for (size_t a = 0; a < colour.size(); ++a)
      if (colour[a] == k) step[static_cast<Eigen::Index>(a)] = 1.0;
    DihedralAngles plus = theta, minus = theta;
    plus.reshaped<Eigen::RowMajor>() += h * step;
    minus.reshaped<Eigen::RowMajor>() -= h * step;
    set.evaluate(plus, cp, dp);
    set.evaluate(minus, cm, dm);
    auto compare = [&](const Eigen::VectorXd& fd, const Eigen::VectorXd& exact, const std::vector<Family>& fam) {
      for (Eigen::Index r = 0; r < fd.size(); ++r) {
        const double err = std::abs(fd[r] - exact[r]) / std::max(1.0, std::abs(exact[r]));
        double& worst = out.max_error[static_cast<size_t>(fam[static_cast<size_t>(r)])];
        worst = std::max(worst, err);
      }
      out.n_entries += fd.size();
    };
    compare((cp - cm) / (2 * h), Jc * step, fam_c);
    compare((dp - dm) / (2 * h), Jd * step, fam_d);
  }
  return out;
}

Prescriptions sample_prescriptions(const Topology& topology, const DihedralAngles& theta, double theta_bound, double offset) {
  Prescriptions p;
  p.theta_bound = theta_bound;
  int n_boundary = 0, n_interior = 0;
  for (int e = 0; e < topology.n_edges(); e += 7) {
    const bool boundary = topology.edge_on_boundary[static_cast<size_t>(e)];
    if ((boundary ? n_boundary : n_interior) >= 10) continue;
    p.edge_sums.emplace_back(e, wheel_angle_sum(theta, topology, e) + offset);
    ++(boundary ? n_boundary : n_interior);
  }
  for (size_t k = 0; k < topology.boundary_faces.size() && p.corners.size() < 30; k += 5) {
    const auto [t, f] = topology.boundary_faces[k];
    const int v = (f + 1 + static_cast<int>(k) % 3) % 4;
    p.corners.push_back({t, f, v, std::acos(corner_cosine(theta, t, f, v)) + offset});
  }
  return p;
}

std::string violations_text(const Violations& v) {
  std::string out;
  for (int f = 0; f < kFamilyCount; ++f) {
    char buf[96];
    std::snprintf(buf, sizeof buf, "%s%s %.2e (%d)", f ? ", " : "", family_name(static_cast<Family>(f)), v.max[static_cast<size_t>(f)],
                  v.count[static_cast<size_t>(f)]);
    out += buf;
  }
  return out;
}

DihedralAngles perturbed(const DihedralAngles& theta, double amplitude, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> uni(-amplitude, amplitude);
  DihedralAngles out = theta;
  for (Eigen::Index i = 0; i < out.size(); ++i) out.data()[i] += uni(rng);
  return out;
}

} // namespace dihedra::test
