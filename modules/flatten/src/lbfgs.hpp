// SPDX-License-Identifier: GPL-3.0-or-later
// Limited-memory BFGS (Nocedal & Wright, Alg. 7.4/7.5) with a diagonal initial matrix, as the
// paper uses (Sec. 3: L-BFGS of Liu et al. with an M1QN3 preconditioner, memory 8), and a
// strong Wolfe line search (Nocedal & Wright, Alg. 3.5/3.6). Independent of flattening, so
// it can be tested on textbook functions.
#pragma once
#include <Eigen/Core>
#include <functional>

namespace dihedra::flatten::detail {

/// A smooth function to minimize.
class SmoothFunction {
public:
  virtual ~SmoothFunction() = default;
  /// f(x); +inf when x is outside the domain (the line search then backs off).
  virtual double value(const Eigen::VectorXd& x) = 0;
  /// Gradient at the point of the last value() call.
  virtual void gradient(Eigen::VectorXd& g) = 0;
  /// Optional positive diagonal approximating the Hessian at the last gradient() point;
  /// the initial inverse Hessian of each two-loop recursion is then gamma D^-1 (diagonal
  /// scaling in the M1QN3 spirit). Return false for plain Oren-Spedicato scaling gamma I.
  virtual bool hessian_diagonal(Eigen::VectorXd& /*D*/) { return false; }
};

struct LbfgsSettings {
  int memory = 8;
  int max_iterations = 2000;
  double c1 = 1e-4, c2 = 0.9;  ///< Wolfe constants, the usual quasi-Newton choice
  int max_evaluations_per_search = 25;
  /// Stop when the relative decrease stays below this for `stall_iterations` iterations.
  double stall_tolerance = 1e-13;
  int stall_iterations = 5;
  double gradient_tolerance = 0;  ///< stop when |g|_inf <= this
};

struct LbfgsOutcome {
  int iterations = 0;
  int evaluations = 0;
  double value = 0;
  bool stopped = false;   ///< the monitor asked to stop
  bool stalled = false;   ///< no more progress (line search failed twice, or stall test)
};

/// Minimize `f` from `x` (updated in place). `monitor(iteration, x, value)` is called after
/// every accepted step; returning true stops the run.
LbfgsOutcome minimize_lbfgs(SmoothFunction& f, Eigen::VectorXd& x, const LbfgsSettings& settings,
                            const std::function<bool(int, const Eigen::VectorXd&, double)>& monitor);

} // namespace dihedra::flatten::detail
