// SPDX-License-Identifier: GPL-3.0-or-later
#include "gauss_newton.hpp"

#include <dihedra/core/errors.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

namespace dihedra::flatten::detail {

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();

/// Position of (i, j), i <= j, in the upper CSC matrix.
int slot_of(const UpperMatrix& H, int i, int j) {
  if (i > j) std::swap(i, j);
  const int* rows = H.innerIndexPtr();
  const int* begin = rows + H.outerIndexPtr()[j];
  const int* end = rows + H.outerIndexPtr()[j + 1];
  const int* it = std::lower_bound(begin, end, i);
  return static_cast<int>(it - rows);
}
} // namespace

GaussNewton::GaussNewton(const Problem& problem, const ReducedSpace& space)
    : problem_(problem), space_(space), k_(space.unknowns_per_tet()), alpha_(problem.alpha()) {
  const int n_tets = problem.n_tets();
  tet_unknowns_.resize(static_cast<std::size_t>(k_) * n_tets);
  for (int t = 0; t < n_tets; ++t) space.tet_unknowns(t, tet_unknowns_.data() + static_cast<std::size_t>(k_) * t);
  tet_rows_.assign(n_tets, {});
  const auto take = [&](const std::vector<RowInfo>& rows, bool equality) {
    for (int r = 0; r < static_cast<int>(rows.size()); ++r) {
      if (!space.keeps(rows[r])) continue;
      if (rows[r].tet >= 0 && rows[r].family != angles::Family::facet) tet_rows_[rows[r].tet].push_back({equality, r});
      else wide_rows_.push_back({equality, r});
    }
  };
  take(problem.equality_rows(), true);
  take(problem.inequality_rows(), false);
  // The Jacobian pattern is fixed: take it at the start of the space.
  space.evaluate(space.start(), theta_, nullptr);
  problem.constraints().jacobian(theta_, Jc_, Jd_);
  build_pattern();
  chol_.analyze(H_);
  direct_ = chol_.factor_flops() <= kDirectFlopLimit;
  rows_.build(H_);
}

void GaussNewton::build_pattern() {
  const int n = space_.n_unknowns();
  const int n_tets = problem_.n_tets();
  std::vector<std::vector<int>> columns(n);  // rows i <= j of column j
  const auto add_clique = [&columns](const int* u, int m) {
    for (int a = 0; a < m; ++a)
      for (int b = 0; b < m; ++b)
        if (u[a] <= u[b]) columns[u[b]].push_back(u[a]);
  };
  for (int t = 0; t < n_tets; ++t) add_clique(tet_unknowns_.data() + static_cast<std::size_t>(k_) * t, k_);
  // Wide rows: the union of the unknowns of their tets, and where each entry's k unknowns sit.
  wide_unknowns_.resize(wide_rows_.size());
  wide_entry_start_.assign(wide_rows_.size() + 1, 0);
  wide_entry_map_.clear();
  for (std::size_t w = 0; w < wide_rows_.size(); ++w) {
    const auto& J = wide_rows_[w].equality ? Jc_ : Jd_;
    std::vector<int>& U = wide_unknowns_[w];
    for (angles::SparseRowMatrix::InnerIterator it(J, wide_rows_[w].index); it; ++it) {
      const int t = static_cast<int>(it.col() / 6);
      U.insert(U.end(), tet_unknowns_.begin() + static_cast<std::ptrdiff_t>(k_) * t,
               tet_unknowns_.begin() + static_cast<std::ptrdiff_t>(k_) * (t + 1));
    }
    std::sort(U.begin(), U.end());
    U.erase(std::unique(U.begin(), U.end()), U.end());
    int entries = 0;
    for (angles::SparseRowMatrix::InnerIterator it(J, wide_rows_[w].index); it; ++it, ++entries) {
      const int t = static_cast<int>(it.col() / 6);
      for (int a = 0; a < k_; ++a) {
        const int u = tet_unknowns_[static_cast<std::size_t>(k_) * t + a];
        wide_entry_map_.push_back(static_cast<int>(std::lower_bound(U.begin(), U.end(), u) - U.begin()));
      }
    }
    wide_entry_start_[w + 1] = wide_entry_start_[w] + entries;
    add_clique(U.data(), static_cast<int>(U.size()));
  }
  // Compress.
  std::vector<int> outer(n + 1, 0), inner;
  for (int j = 0; j < n; ++j) {
    auto& col = columns[j];
    std::sort(col.begin(), col.end());
    col.erase(std::unique(col.begin(), col.end()), col.end());
    outer[j + 1] = outer[j] + static_cast<int>(col.size());
  }
  inner.reserve(outer[n]);
  for (auto& col : columns) {
    inner.insert(inner.end(), col.begin(), col.end());
    std::vector<int>().swap(col);
  }
  H_ = UpperMatrix(n, n);
  H_.resizeNonZeros(outer[n]);
  std::copy(outer.begin(), outer.end(), H_.outerIndexPtr());
  std::copy(inner.begin(), inner.end(), H_.innerIndexPtr());
  std::fill(H_.valuePtr(), H_.valuePtr() + outer[n], 0.0);
  // Slots: where each pair of a tet block / a wide row lands.
  const int pairs = k_ * (k_ + 1) / 2;
  tet_slots_.resize(static_cast<std::size_t>(pairs) * n_tets);
  for (int t = 0; t < n_tets; ++t) {
    const int* u = tet_unknowns_.data() + static_cast<std::size_t>(k_) * t;
    int p = 0;
    for (int a = 0; a < k_; ++a)
      for (int b = a; b < k_; ++b) tet_slots_[static_cast<std::size_t>(pairs) * t + p++] = slot_of(H_, u[a], u[b]);
  }
  wide_slot_start_.assign(wide_rows_.size() + 1, 0);
  wide_slots_.clear();
  for (std::size_t w = 0; w < wide_rows_.size(); ++w) {
    const auto& U = wide_unknowns_[w];
    for (std::size_t a = 0; a < U.size(); ++a)
      for (std::size_t b = a; b < U.size(); ++b) wide_slots_.push_back(slot_of(H_, U[a], U[b]));
    wide_slot_start_[w + 1] = static_cast<int>(wide_slots_.size());
  }
  diagonal_slots_.resize(n);
  for (int j = 0; j < n; ++j) diagonal_slots_[j] = slot_of(H_, j, j);
}

double GaussNewton::energy(const Eigen::VectorXd& z, const DihedralAngles& target, bool with_jacobians) {
  if (!space_.evaluate(z, theta_, with_jacobians ? &jac_ : nullptr)) return kInf;
  if (!(theta_.minCoeff() > 0 && theta_.maxCoeff() < std::numbers::pi)) return kInf;
  problem_.constraints().evaluate(theta_, c_, d_);
  objective_ = objective(theta_, target);
  double E = alpha_ * objective_;
  for (const auto& rows : tet_rows_)
    for (const Row& r : rows) E += residual(r) * residual(r);
  for (const Row& r : wide_rows_) E += residual(r) * residual(r);
  return std::isfinite(E) ? E : kInf;
}

void GaussNewton::assemble(const DihedralAngles& target) {
  problem_.constraints().jacobian(theta_, Jc_, Jd_);
  const int n_tets = problem_.n_tets();
  const int pairs = k_ * (k_ + 1) / 2;
  const auto& W = objective_weight();
  const double alpha = alpha_;
  // Per-tet blocks in parallel into buffers, then a serial scatter (tets share unknowns).
  tet_blocks_.resize(static_cast<std::size_t>(pairs) * n_tets);
  tet_grads_.resize(static_cast<std::size_t>(k_) * n_tets);
  tet_fdiag_.resize(static_cast<std::size_t>(k_) * n_tets);
  double* const blocks = tet_blocks_.data();
  double* const grads = tet_grads_.data();
  double* const fblocks = tet_fdiag_.data();
#pragma omp parallel for schedule(static) if (n_tets >= kParallelTets)
  for (int t = 0; t < n_tets; ++t) {
    Eigen::Matrix<double, 6, 6> M = alpha * W;
    Eigen::Matrix<double, 6, 1> gamma = alpha * (W * (theta_.row(t) - target.row(t)).transpose());
    for (const Row& r : tet_rows_[t]) {
      const double rho = residual(r), weight = model_weight(r);
      if (weight == 0) continue;  // inactive inequality
      const auto& J = r.equality ? Jc_ : Jd_;
      Eigen::Matrix<double, 6, 1> j = Eigen::Matrix<double, 6, 1>::Zero();
      for (angles::SparseRowMatrix::InnerIterator it(J, r.index); it; ++it) j[it.col() - 6 * t] = it.value();
      M += weight * j * j.transpose();
      gamma += rho * j;
    }
    const Eigen::Map<const Eigen::Matrix<double, 6, Eigen::Dynamic, Eigen::RowMajor>> G(
        jac_.data() + static_cast<std::size_t>(6 * k_) * t, 6, k_);
    // At most 12 unknowns per tet (positions): fixed-capacity matrices stay on the stack.
    using Block = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxUnknownsPerTet, kMaxUnknownsPerTet>;
    using Panel = Eigen::Matrix<double, 6, Eigen::Dynamic, 0, 6, kMaxUnknownsPerTet>;
    const Block B = G.transpose() * M * G;
    const Panel WG = alpha * W * G;
    for (int a = 0; a < k_; ++a) fblocks[static_cast<std::size_t>(k_) * t + a] = G.col(a).dot(WG.col(a));
    double* out = blocks + static_cast<std::size_t>(pairs) * t;
    for (int a = 0, p = 0; a < k_; ++a)
      for (int c = a; c < k_; ++c) out[p++] = B(a, c);
    Eigen::Map<Eigen::VectorXd>(grads + static_cast<std::size_t>(k_) * t, k_).noalias() = G.transpose() * gamma;
  }
  double* H = H_.valuePtr();
  std::fill(H, H + H_.nonZeros(), 0.0);
  g_.setZero(space_.n_unknowns());
  fdiag_.setZero(space_.n_unknowns());
  for (int t = 0; t < n_tets; ++t) {
    for (int a = 0; a < k_; ++a)
      fdiag_[tet_unknowns_[static_cast<std::size_t>(k_) * t + a]] += fblocks[static_cast<std::size_t>(k_) * t + a];
    const int* slots = tet_slots_.data() + static_cast<std::size_t>(pairs) * t;
    const double* vals = blocks + static_cast<std::size_t>(pairs) * t;
    for (int p = 0; p < pairs; ++p) H[slots[p]] += vals[p];
    for (int a = 0; a < k_; ++a)
      g_[tet_unknowns_[static_cast<std::size_t>(k_) * t + a]] += grads[static_cast<std::size_t>(k_) * t + a];
  }
  // Rows spanning several tets: K = j_r G over the row's unknowns, H += K K^T, g += rho K.
  Eigen::VectorXd K;
  for (std::size_t w = 0; w < wide_rows_.size(); ++w) {
    const Row& r = wide_rows_[w];
    const double rho = residual(r), weight = model_weight(r);
    if (weight == 0) continue;
    const auto& J = r.equality ? Jc_ : Jd_;
    const auto& U = wide_unknowns_[w];
    K.setZero(static_cast<Eigen::Index>(U.size()));
    const int* map = wide_entry_map_.data() + static_cast<std::size_t>(k_) * wide_entry_start_[w];
    for (angles::SparseRowMatrix::InnerIterator it(J, r.index); it; ++it, map += k_) {
      const int t = static_cast<int>(it.col() / 6), col = static_cast<int>(it.col() % 6);
      const double* Grow = jac_.data() + static_cast<std::size_t>(6 * k_) * t + static_cast<std::size_t>(k_) * col;
      for (int a = 0; a < k_; ++a) K[map[a]] += it.value() * Grow[a];
    }
    const int* slots = wide_slots_.data() + wide_slot_start_[w];
    for (Eigen::Index a = 0, p = 0; a < K.size(); ++a) {
      g_[U[a]] += rho * K[a];
      for (Eigen::Index b = a; b < K.size(); ++b) H[slots[p++]] += weight * K[a] * K[b];
    }
  }
}

bool GaussNewton::solve_step(double lambda, Eigen::VectorXd& step) {
  // Levenberg-Marquardt damping in the metric of the objective alone: lambda diag(alpha G^T W G).
  // The penalty rows weigh 1e6 more than the objective rows (alpha = 1e-6), so Marquardt's
  // diag(J^T J) would hardly damp the directions only the objective sees, and undamped steps
  // there run far away (SOLVER.md "drift").
  const int n = space_.n_unknowns();
  shift_.resize(n);
  const double floor = 1e-12 * std::max(fdiag_.mean(), 1e-300);
  for (int j = 0; j < n; ++j) shift_[j] = lambda * (fdiag_[j] + floor);
  // A pinned unknown has an empty row and column in H (its Jacobian columns are zero): a unit
  // shift keeps the system definite, and its step is zero.
  const std::vector<char>& pinned = space_.pinned();
  for (std::size_t j = 0; j < pinned.size(); ++j)
    if (pinned[j]) shift_[static_cast<Eigen::Index>(j)] = 1;
  const auto hold_pinned = [&pinned, &step] {
    for (std::size_t j = 0; j < pinned.size(); ++j)
      if (pinned[j]) step[static_cast<Eigen::Index>(j)] = 0;
  };
  if (direct_) {
    // The last factorization preconditions CG on the new matrix: the matrix changes little
    // from one step to the next (mostly bound rows switching on and off), so a handful of CG
    // steps replace a factorization that costs hundreds of them.
    if (have_factor_ && skip_reuse_ == 0) {
      const PcgResult r = pcg(rows_, shift_, -g_, step, 1e-6, 8,
                              [this](const Eigen::VectorXd& v, Eigen::VectorXd& w) { w = chol_.solve(v); });
      last_cg_iterations_ = r.iterations;
      cg_iterations_ += r.iterations;
      if (r.relative_residual <= 1e-6 && step.allFinite()) {
        hold_pinned();
        return true;
      }
      skip_reuse_ = 3;  // the matrix is moving: do not pay for failed attempts for a while
    } else if (skip_reuse_ > 0) {
      --skip_reuse_;
    }
    UpperMatrix A = H_;
    for (int j = 0; j < n; ++j) A.valuePtr()[diagonal_slots_[j]] += shift_[j];
    have_factor_ = chol_.factorize(A);
    ++factorizations_;
    if (!have_factor_) return false;
    step = -chol_.solve(g_);
    hold_pinned();
    return true;
  }
  // Inexact Gauss-Newton (truncated CG): a relative residual of 1e-2 keeps ~90% of the model
  // decrease at a small fraction of the cost of an exact solve.
  // A vertex's x, y and z are coupled in every row of its tets: the inverse 3x3 blocks
  // precondition far better than the diagonal (polycube of a 37k-tet TetGen sphere: 30k CG
  // iterations in phase 1 against 57k by Jacobi: 30.6 s against 44.1 s, run one after the other).
  const Preconditioner precondition = space_.group_size() == 3 ? block_jacobi3(rows_, shift_) : Preconditioner{};
  const PcgResult r = pcg(rows_, shift_, -g_, step, 1e-2, 2000, precondition);
  last_cg_iterations_ = r.iterations;
  cg_iterations_ += r.iterations;
  hold_pinned();
  return step.allFinite() && r.iterations > 0;
}

PhaseOutcome GaussNewton::run_phase(Eigen::VectorXd& z, const DihedralAngles& target,
                                    const GaussNewtonSettings& s, const std::function<bool(int, double)>& monitor) {
  PhaseOutcome out;
  double E = energy(z, target, true);
  if (!std::isfinite(E)) throw SolverError("flatten: the start of the Gauss-Newton phase is outside the domain");
  double lambda = 1e-3, nu = 2;  // Nielsen's update of the LM parameter
  const double lambda_max = 1e12;
  Eigen::VectorXd step;
  int small_decreases = 0;
  // Already at the target to rounding (rms 1e-10 rad per angle; e.g. the consistent field of a
  // placement-coded .dafq): relative decreases of a zero energy would run every iteration.
  const double negligible = 1e-20 * static_cast<double>(target.size());
  // The extension past max_iterations watches f, the distance to Theta*, not E: a phase stalled
  // on bounds still lowers E a little while f grows.
  double f = objective_, f_decrease = 0;
  const auto go_on = [&] {
    if (out.iterations < s.max_iterations) return true;
    return out.iterations < s.extended_iterations && f_decrease > s.extend_decrease * f;
  };
  while (go_on() && E > negligible) {
    assemble(target);
    rows_.update(H_);
    bool accepted = false;
    double E_new = E;
    while (!accepted && lambda <= lambda_max) {
      if (!solve_step(lambda, step)) { lambda *= 10; continue; }
      const double slope = 2 * g_.dot(step);  // dE along the step
      if (!(slope < 0)) { lambda *= 10; continue; }
      const double curvature = step.dot(H_.selfadjointView<Eigen::Upper>() * step);
      // Full step first, then a short backtracking; every trial must stay in the domain
      // (positions: every tet positive, so the map stays locally injective, Sec. 2).
      double a = 1;
      bool only_domain = true;  // every shorter trial was forced by leaving the domain
      for (int tries = 0; tries < 4; ++tries, a *= 0.5) {
        E_new = energy(z + a * step, target, false);
        if (E_new <= E + 1e-4 * a * slope) { accepted = true; break; }
        only_domain = only_domain && std::isinf(E_new);
      }
      if (!accepted) { lambda *= nu; nu *= 2; continue; }
      const double predicted = -(a * slope + a * a * curvature);
      const double rho = predicted > 0 ? (E - E_new) / predicted : 0;
      if (a == 1) {
        lambda *= std::max(1.0 / 3, 1 - std::pow(2 * rho - 1, 3));
        nu = 2;
      } else if (!only_domain) {
        lambda *= 2;  // the model was too optimistic
      }
      // A step shortened only because a tet would have inverted says nothing against the
      // model, so lambda stays: the domain acts as the trust region. Doubling it there (as
      // for a poor model) kept lambda 100x too high through phase 1 of the polycube of a
      // 37k-tet TetGen sphere, every other step cut to 1/2 by an inverting tet while the model
      // predicted E to 1% (80 steps to E 3.8e-3 instead of 50).
      lambda = std::max(lambda, 1e-12);
      z += a * step;
    }
    energy(z, target, true);  // state (and Jacobians) at z, moved or not
    if (!accepted) {
      out.stalled = true;
      break;
    }
    ++out.iterations;
    const double decrease = E - E_new;
    f_decrease = f - objective_;
    f = objective_;
    E = E_new;
    if (monitor && monitor(out.iterations, E)) break;
    small_decreases = decrease <= s.relative_decrease * E ? small_decreases + 1 : 0;
    if (small_decreases >= 2) break;
  }
  return out;
}

} // namespace dihedra::flatten::detail
