// SPDX-License-Identifier: GPL-3.0-or-later
#include "energy.hpp"

#include <dihedra/core/errors.hpp>

#include <cmath>
#include <limits>
#include <numbers>

namespace dihedra::flatten::detail {

void ColumnIndex::build(const angles::SparseRowMatrix& J) {
  const int n = static_cast<int>(J.cols());
  start.assign(n + 1, 0);
  const int* outer = J.outerIndexPtr();
  const int* inner = J.innerIndexPtr();
  for (int k = 0; k < J.nonZeros(); ++k) ++start[inner[k] + 1];
  for (int j = 0; j < n; ++j) start[j + 1] += start[j];
  value.assign(J.nonZeros(), 0);
  row.assign(J.nonZeros(), 0);
  std::vector<int> fill(start.begin(), start.end() - 1);
  for (int r = 0; r < J.rows(); ++r)
    for (int k = outer[r]; k < outer[r + 1]; ++k) {
      const int slot = fill[inner[k]]++;
      value[slot] = k;
      row[slot] = r;
    }
}

void ColumnIndex::transpose_times(const angles::SparseRowMatrix& J, const Eigen::VectorXd& v,
                                  Eigen::VectorXd& out) const {
  const int n = static_cast<int>(start.size()) - 1;
  out.resize(n);
  const double* val = J.valuePtr();
#pragma omp parallel for schedule(static) if (n >= 6 * kParallelTets)
  for (int j = 0; j < n; ++j) {
    double s = 0;
    for (int k = start[j]; k < start[j + 1]; ++k) s += val[value[k]] * v[row[k]];
    out[j] = s;
  }
}

angles::Violations violations_of(const Problem& problem, const Eigen::VectorXd& c, const Eigen::VectorXd& d) {
  angles::Violations v;
  const auto& eq = problem.equality_rows();
  const auto& in = problem.inequality_rows();
  for (Eigen::Index r = 0; r < c.size(); ++r) {
    const int f = static_cast<int>(eq[r].family);
    ++v.count[f];
    v.max[f] = std::max(v.max[f], std::abs(c[r]));
  }
  for (Eigen::Index r = 0; r < d.size(); ++r) {
    const int f = static_cast<int>(in[r].family);
    ++v.count[f];
    v.max[f] = std::max(v.max[f], std::max(0.0, -d[r]));
  }
  return v;
}

AngleEnergy::AngleEnergy(const Problem& problem) : problem_(problem) {
  target_ = problem.field().angles;
}

double AngleEnergy::value(const DihedralAngles& theta) {
  theta_ = theta;
  // The corner cosines divide by sines: outside (0, pi) the point is outside the domain.
  if (!(theta.minCoeff() > 0 && theta.maxCoeff() < std::numbers::pi)) return std::numeric_limits<double>::infinity();
  problem_.constraints().evaluate(theta, c_, d_);
  dneg_ = d_.cwiseMin(0.0);
  const double E = problem_.alpha() * objective(theta, target_) + c_.squaredNorm() + dneg_.squaredNorm();
  // A trial point outside the domain (an angle at 0 or pi) is simply "too high" for a line search.
  return std::isfinite(E) ? E : std::numeric_limits<double>::infinity();
}

void AngleEnergy::gradient(Eigen::VectorXd& g) {
  // value() leaves the residuals unset outside the domain; a gradient there has no meaning.
  if (!(theta_.minCoeff() > 0 && theta_.maxCoeff() < std::numbers::pi))
    throw SolverError("flatten: gradient asked at angles outside (0, pi)");
  problem_.constraints().jacobian(theta_, Jc_, Jd_);
  if (cols_c_.start.empty()) {
    cols_c_.build(Jc_);
    cols_d_.build(Jd_);
  }
  Eigen::VectorXd gc, gd;
  cols_c_.transpose_times(Jc_, c_, gc);
  cols_d_.transpose_times(Jd_, dneg_, gd);
  const auto& W = objective_weight();
  const int n_tets = static_cast<int>(theta_.rows());
  g.resize(6 * n_tets);
  const double a2 = 2 * problem_.alpha();
#pragma omp parallel for schedule(static) if (n_tets >= kParallelTets)
  for (int t = 0; t < n_tets; ++t) {
    const Eigen::Matrix<double, 6, 1> e = (theta_.row(t) - target_.row(t)).transpose();
    g.segment<6>(6 * t) = a2 * (W * e) + 2 * (gc.segment<6>(6 * t) + gd.segment<6>(6 * t));
  }
}

void AngleEnergy::gauss_newton_diagonal(Eigen::VectorXd& D) const {
  const int n = static_cast<int>(cols_c_.start.size()) - 1;
  D.resize(n);
  const double diag_f = problem_.alpha() * objective_weight()(0, 0);
  const double* vc = Jc_.valuePtr();
  const double* vd = Jd_.valuePtr();
#pragma omp parallel for schedule(static) if (n >= 6 * kParallelTets)
  for (int j = 0; j < n; ++j) {
    double s = diag_f;
    for (int k = cols_c_.start[j]; k < cols_c_.start[j + 1]; ++k) s += vc[cols_c_.value[k]] * vc[cols_c_.value[k]];
    for (int k = cols_d_.start[j]; k < cols_d_.start[j + 1]; ++k)
      if (dneg_[cols_d_.row[k]] < 0) s += vd[cols_d_.value[k]] * vd[cols_d_.value[k]];
    D[j] = s;
  }
}

} // namespace dihedra::flatten::detail
