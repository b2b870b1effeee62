// SPDX-License-Identifier: GPL-3.0-or-later
#include "sparse_cholesky.hpp"

#include <dihedra/core/errors.hpp>

#include <Eigen/CholmodSupport>
#include <fmt/core.h>
#include <vector>

namespace dihedra::reconstruct::detail {

namespace {
const char* status_name(int status) {
  switch (status) {
    case CHOLMOD_OK: return "ok";
    case CHOLMOD_NOT_INSTALLED: return "method not installed";
    case CHOLMOD_OUT_OF_MEMORY: return "out of memory";
    case CHOLMOD_TOO_LARGE: return "integer overflow";
    case CHOLMOD_INVALID: return "invalid input";
    case CHOLMOD_GPU_PROBLEM: return "GPU problem";
    case CHOLMOD_NOT_POSDEF: return "matrix not positive definite";
    case CHOLMOD_DSMALL: return "diagonal entry tiny";
    default: return "unknown status";
  }
}
} // namespace

// Supernodal LL^T: the normal matrices of Sec. 4 come from 3-D meshes, the case CHOLMOD's
// supernodal method is made for.
struct SparseCholesky::Impl {
  Eigen::CholmodSupernodalLLT<SparseMatrix, Eigen::Lower> llt;
};

SparseCholesky::SparseCholesky(const SparseMatrix& m, double shift, const std::string& what)
    : impl_(std::make_unique<Impl>()), what_(what) {
  auto fail = [&](const char* step) {
    const int status = impl_->llt.cholmod().status;
    return SolverError(fmt::format("{}: CHOLMOD {} of the {}x{} matrix failed: {} (status {})", what_, step, m.rows(),
                                   m.cols(), status_name(status), status));
  };
  // CHOLMOD refuses a matrix without stored values: give it an explicit zero diagonal.
  SparseMatrix diagonal;
  if (m.nonZeros() == 0) {
    diagonal.resize(m.rows(), m.cols());
    std::vector<Eigen::Triplet<double>> zeros;
    for (Eigen::Index i = 0; i < m.rows(); ++i) zeros.emplace_back(static_cast<int>(i), static_cast<int>(i), 0.0);
    diagonal.setFromTriplets(zeros.begin(), zeros.end());
  }
  const SparseMatrix& a = m.nonZeros() == 0 ? diagonal : m;
  impl_->llt.cholmod().print = 0;  // library code never prints: failures become SolverError
  impl_->llt.setShift(shift);
  impl_->llt.analyzePattern(a);
  if (impl_->llt.cholmod().status < CHOLMOD_OK) throw fail("analysis");
  impl_->llt.factorize(a);
  if (impl_->llt.info() != Eigen::Success || impl_->llt.cholmod().status < CHOLMOD_OK) throw fail("factorization");
}

SparseCholesky::~SparseCholesky() = default;

Eigen::MatrixXd SparseCholesky::solve(const Eigen::MatrixXd& b) const {
  Eigen::MatrixXd x = impl_->llt.solve(b);
  if (impl_->llt.info() != Eigen::Success || !x.allFinite())
    throw SolverError(fmt::format("{}: CHOLMOD solve failed (status {})", what_,
                                  status_name(impl_->llt.cholmod().status)));
  return x;
}

Eigen::Index SparseCholesky::size() const { return impl_->llt.rows(); }

} // namespace dihedra::reconstruct::detail
