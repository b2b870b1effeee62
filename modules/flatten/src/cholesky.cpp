// SPDX-License-Identifier: GPL-3.0-or-later
#include "cholesky.hpp"

#include <dihedra/core/errors.hpp>

#include <Eigen/CholmodSupport>
#include <fmt/core.h>

namespace dihedra::flatten::detail {

struct Cholesky::Impl {
  // Supernodal: the factors of these 3-D systems have large dense fronts.
  Eigen::CholmodSupernodalLLT<UpperMatrix, Eigen::Upper> llt;
};

Cholesky::Cholesky() : impl_(std::make_unique<Impl>()) {
  impl_->llt.cholmod().print = 0;  // library code never prints: "not positive definite" is a result here
}
Cholesky::~Cholesky() = default;

void Cholesky::analyze(const UpperMatrix& upper) {
  // Try AMD and METIS, keep the ordering with the smaller factor (METIS wins on large 3-D
  // meshes: 1.8 against 2.7 GFlop on a 36k-tet mesh's position system).
  cholmod_common& c = impl_->llt.cholmod();
  c.nmethods = 2;
  c.method[0].ordering = CHOLMOD_AMD;
  c.method[1].ordering = CHOLMOD_METIS;
  c.postorder = 1;
  impl_->llt.analyzePattern(upper);
  if (impl_->llt.info() != Eigen::Success)
    throw SolverError(fmt::format("flatten: CHOLMOD symbolic analysis failed (status {})",
                                  impl_->llt.cholmod().status));
}

bool Cholesky::factorize(const UpperMatrix& upper) {
  impl_->llt.factorize(upper);
  return impl_->llt.info() == Eigen::Success;
}

Eigen::VectorXd Cholesky::solve(const Eigen::VectorXd& b) const {
  Eigen::VectorXd x = impl_->llt.solve(b);
  if (impl_->llt.info() != Eigen::Success || !x.allFinite())
    throw SolverError(fmt::format("flatten: CHOLMOD solve failed (status {})", impl_->llt.cholmod().status));
  return x;
}

double Cholesky::factor_nonzeros() const { return impl_->llt.cholmod().lnz; }
double Cholesky::factor_flops() const { return impl_->llt.cholmod().fl; }

} // namespace dihedra::flatten::detail
