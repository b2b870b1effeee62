// SPDX-License-Identifier: GPL-3.0-or-later
// Levenberg-Marquardt on energy (6) restricted to a reduced space z -> Theta(z): the rows that
// hold identically on the space drop out, the rest are least-squares residuals
//   sqrt(alpha) (theta - theta*), sqrt(alpha) (Omega - Omega*), c_r, min(d_r, 0).
// The normal matrix J^T J has a pattern fixed by the mesh (per-tet blocks plus the rows that
// span several tets), so CHOLMOD's symbolic analysis is done once.
#pragma once
#include "cholesky.hpp"
#include "energy.hpp"
#include "pcg.hpp"
#include "spaces.hpp"

#include <functional>

namespace dihedra::flatten::detail {

/// Above this many flops per factorization (CHOLMOD's estimate after the analysis) the steps
/// are solved by conjugate gradients instead: 3-D fill grows faster than the mesh (SOLVER.md),
/// and a phase refactors at nearly every step. With OpenBLAS (scripts/setup.sh installs it) a
/// factorization runs at about 21 GFlop/s, yet the polycube of a 37k-tet TetGen sphere (15 GFlop,
/// 0.7 s each) took 73 s with 103 factorizations against 50 s by Jacobi-CG, so the limit stays.
inline constexpr double kDirectFlopLimit = 3e9;

struct GaussNewtonSettings {
  int max_iterations = 100;
  /// Past max_iterations a phase goes on, up to extended_iterations, while each step still
  /// lowers f (the distance to Theta*) by this fraction of f. A fit that is still converging is
  /// not frozen by the cap (alien_ipc_49k decoded from 2 bits per angle: at step 100 f still
  /// fell 1% a step; the phase ended by itself at step 122, vertex error 9.7e-3 instead of
  /// 9.6e-2), while a phase stalled on bounds that only a relaxation can free stops at the cap
  /// as before (untangling hammer_ipc_10k: E fell 0.05% a step, f grew).
  double extend_decrease = 1e-4;
  int extended_iterations = 1000;
  /// A phase ends after two accepted steps that each lower E by less than this fraction of E
  /// (past it, f changes in its sixth digit: on a 44k-tet ball, 1e-6 took 6 steps instead of 4
  /// for a change of f by 2e-6 of itself).
  double relative_decrease = 1e-5;
};

struct PhaseOutcome {
  int iterations = 0;
  bool stalled = false;  ///< no acceptable step (line search failed at the largest damping)
};

class GaussNewton {
public:
  GaussNewton(const Problem& problem, const ReducedSpace& space);

  /// E at z for `target` (+inf outside the space's domain); keeps theta, c, d and f (the
  /// distance to `target`) of that point (and d theta / dz with `with_jacobians`).
  double energy(const Eigen::VectorXd& z, const DihedralAngles& target, bool with_jacobians = true);
  /// One phase: LM steps from z (updated). monitor(iteration, E) after every accepted step
  /// (the state of this object is then at the new z); true stops the phase.
  PhaseOutcome run_phase(Eigen::VectorXd& z, const DihedralAngles& target, const GaussNewtonSettings& settings,
                         const std::function<bool(int, double)>& monitor);

  /// The weight of the objective in E (Eq. 6); the problem's alpha unless set.
  void set_alpha(double alpha) { alpha_ = alpha; }
  const DihedralAngles& theta() const { return theta_; }
  /// Every family (dropped rows included) at the last energy() point.
  angles::Violations violations() const { return violations_of(problem_, c_, d_); }
  double factor_nonzeros() const { return chol_.factor_nonzeros(); }
  bool direct() const { return direct_; }
  double factor_flops() const { return chol_.factor_flops(); }
  int last_cg_iterations() const { return last_cg_iterations_; }
  long cg_iterations() const { return cg_iterations_; }  ///< over all steps so far
  int factorizations() const { return factorizations_; }

  /// J^T J (upper triangle) and J^T r at the last energy() point (computed with Jacobians).
  void assemble(const DihedralAngles& target);
  const UpperMatrix& normal_matrix() const { return H_; }
  const Eigen::VectorXd& half_gradient() const { return g_; }
  /// Diagonal of the objective part alpha G^T W G alone (the damping metric).
  const Eigen::VectorXd& objective_diagonal() const { return fdiag_; }

private:
  struct Row { bool equality; int index; };
  void build_pattern();
  /// Solve (H + lambda D) step = -g; false when the damped matrix is not positive definite.
  bool solve_step(double lambda, Eigen::VectorXd& step);
  double residual(const Row& r) const { return r.equality ? c_[r.index] : std::min(d_[r.index], 0.0); }
  /// Weight of a row's curvature in the Gauss-Newton model: 1 for equalities and violated
  /// inequalities; kGuardWeight for inequalities within kGuard of their bound (zero residual,
  /// so only curvature: it keeps a step from pushing them over and the next one from pulling
  /// them back, the active-set chattering of min(d, 0)^2, while staying cheap to move);
  /// 0 for the others.
  double model_weight(const Row& r) const {
    if (r.equality || d_[r.index] < 0) return 1;
    return d_[r.index] < kGuard ? kGuardWeight : 0;
  }
  static constexpr double kGuard = 1e-3, kGuardWeight = 1e-2;

  const Problem& problem_;
  const ReducedSpace& space_;
  int k_ = 0;                                    // unknowns per tet
  std::vector<int> tet_unknowns_;                // #T x k
  std::vector<std::vector<Row>> tet_rows_;       // rows confined to one tet, by tet
  std::vector<Row> wide_rows_;                   // rows spanning several tets
  std::vector<std::vector<int>> wide_unknowns_;  // per wide row, its unknowns (sorted)
  std::vector<int> wide_entry_map_;              // per wide-row Jacobian entry: k slots into wide_unknowns_
  std::vector<int> wide_entry_start_;            // per wide row: first entry in wide_entry_map_ / k
  std::vector<int> tet_slots_;                   // #T x k(k+1)/2 positions in H_ values
  std::vector<int> wide_slots_;                  // per wide row, its pairs' positions
  std::vector<int> wide_slot_start_;
  std::vector<int> diagonal_slots_;
  UpperMatrix H_;
  Eigen::VectorXd g_, fdiag_, shift_;
  // Per-tet results of assemble(), kept between calls: at 44k tets they are 30 MB, and
  // allocating them anew each time cost a page fault per 4 KiB (17% of the run time).
  std::vector<double> tet_blocks_, tet_grads_, tet_fdiag_;
  Cholesky chol_;
  bool direct_ = true, have_factor_ = false;
  int factorizations_ = 0, skip_reuse_ = 0;
  SymmetricRows rows_;
  int last_cg_iterations_ = 0;
  long cg_iterations_ = 0;

  DihedralAngles theta_;
  double objective_ = 0;  ///< f at the last energy() point
  double alpha_ = 0;
  std::vector<double> jac_;
  Eigen::VectorXd c_, d_;
  angles::SparseRowMatrix Jc_, Jd_;
};

} // namespace dihedra::flatten::detail
