// SPDX-License-Identifier: GPL-3.0-or-later
// Algorithm 1 of the paper (Sec. 4 "Spectral Solver") and RemoveAffineTransformation.
#pragma once
#include "local_construction.hpp"
#include "relations.hpp"

#include <vector>

namespace dihedra::reconstruct::detail {

/// #V x 3 positions, one column per coordinate (the layout the solver works in).
using Coordinates = Eigen::MatrixX3d;

/// RemoveAffineTransformation of Algorithm 1: centre, remove the average shear
/// S = exp(1/(2N) sum_t ln J_t^T J_t) where J_t maps tet t of the current solution onto its
/// local construction, undo a mirror, rotate (first edge of tet 0 on X, its first triangle in
/// XY), normalize to unit norm.
/// With polycube labels the solution is axis aligned and only a per-axis scale is left: S is
/// reduced to its diagonal, axis signs are chosen to keep orientation and agree with the
/// labels, and no rotation is applied.
class AffineRemoval {
public:
  AffineRemoval(const TetIndices& T, const LocalConstructions& local, const std::vector<LabelledFace>* labels);
  /// `precise`: accurate (iterative) 3x3 eigensolver instead of the closed form; used for the
  /// final step, whose shear estimate is kept in the output.
  void operator()(Coordinates& x, bool precise = false) const;
  /// The average shear S of x (already centred), exposed for tests.
  Eigen::Matrix3d average_shear(const Coordinates& x, bool precise) const;
private:
  void fix_signs(Coordinates& x) const;
  const TetIndices& T_;
  const LocalConstructions& local_;
  const std::vector<LabelledFace>* labels_;
};

struct SpectralOptions {
  double mu = 1e-8, epsilon = 1e-12;
  int max_iterations = 100;
};

struct SpectralOutcome {
  Coordinates x;
  int iterations = 0;
  bool converged = false;
  double residual = 0;
  double factor_seconds = 0, iteration_seconds = 0;
};

/// Inverse power iterations on B = normal + mu I (Algorithm 1). `normal` holds one matrix shared
/// by x, y and z (solved as one n x 3 block) or three, one per coordinate (axis rows make them
/// differ). The stopping test is the paper's |B x - (x^T B x) x|_inf <= epsilon on the
/// normalized x, in its block form B X - X (X^T X)^{-1} X^T B X (identical when the columns
/// share an eigenvalue; for three 1-column blocks it is the paper's test per coordinate).
/// Also stops, unconverged, at max_iterations or when the residual has not improved for 10
/// iterations (its floating-point floor). The last step uses the precise 3x3 eigensolver.
SpectralOutcome spectral_solve(const std::vector<SparseMatrix>& normal, Coordinates x0, const AffineRemoval& removal,
                               const SpectralOptions& options);

} // namespace dihedra::reconstruct::detail
