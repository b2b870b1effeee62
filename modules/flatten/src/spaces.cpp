// SPDX-License-Identifier: GPL-3.0-or-later
#include "spaces.hpp"

#include "cholesky.hpp"
#include "tet_geometry.hpp"

#include <dihedra/core/errors.hpp>
#include <dihedra/core/local_edges.hpp>

#include <fmt/core.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace dihedra::flatten::detail {

// ---- positions -------------------------------------------------------------------------

namespace {

/// Per prescribed corner: are the three vertices of its face pinned?
std::vector<char> pinned_corners(const Problem& problem, const std::vector<char>& pinned) {
  const auto& T = problem.field().tets;
  const auto& corners = problem.prescriptions().corners;
  std::vector<char> out(corners.size(), 0);
  for (std::size_t k = 0; k < corners.size(); ++k) {
    bool all = true;
    for (const int local : kFaceVertices[static_cast<std::size_t>(corners[k].face)])
      all = all && pinned[static_cast<std::size_t>(T(corners[k].tet, local))];
    out[k] = all;
  }
  return out;
}

/// Per edge: a boundary edge whose two boundary faces have pinned vertices only. The sum of its
/// wheel is the angle between those faces (plus the whole turns the wheel makes, which cannot
/// change while every tet stays positive), so it depends on them alone.
std::vector<char> pinned_boundary_edges(const Problem& problem, const std::vector<char>& pinned) {
  const auto& topo = problem.topology();
  const auto& T = problem.field().tets;
  std::vector<char> out(static_cast<std::size_t>(topo.n_edges()), 0);
  std::vector<int> apexes;
  for (int e = 0; e < topo.n_edges(); ++e) {
    if (!topo.edge_on_boundary[static_cast<std::size_t>(e)]) continue;
    const auto [a, b] = topo.edges[static_cast<std::size_t>(e)];
    if (!pinned[static_cast<std::size_t>(a)] || !pinned[static_cast<std::size_t>(b)]) continue;
    // The faces of the wheel through the edge: an apex met once closes a boundary face.
    apexes.clear();
    for (int w = topo.wheel_offsets[static_cast<std::size_t>(e)]; w < topo.wheel_offsets[static_cast<std::size_t>(e) + 1]; ++w) {
      const angles::WheelEntry& entry = topo.wheel[static_cast<std::size_t>(w)];
      for (const int local : kFacePair[static_cast<std::size_t>(entry.column)]) apexes.push_back(T(entry.tet, local));
    }
    std::sort(apexes.begin(), apexes.end());
    bool all = true;
    for (std::size_t i = 0; i < apexes.size(); ++i) {
      const bool once = (i == 0 || apexes[i - 1] != apexes[i]) && (i + 1 == apexes.size() || apexes[i + 1] != apexes[i]);
      if (once) all = all && pinned[static_cast<std::size_t>(apexes[i])];
    }
    out[static_cast<std::size_t>(e)] = all;
  }
  return out;
}

} // namespace

PositionSpace::PositionSpace(const Problem& problem, const Positions& start, std::vector<char> pinned_vertices)
    : problem_(problem), pinned_vertex_(std::move(pinned_vertices)) {
  start_ = Eigen::Map<const Eigen::VectorXd>(start.data(), start.size());
  if (std::find(pinned_vertex_.begin(), pinned_vertex_.end(), 1) == pinned_vertex_.end()) {
    pinned_vertex_.clear();
    return;
  }
  pinned_.assign(static_cast<std::size_t>(start_.size()), 0);
  for (std::size_t v = 0; v < pinned_vertex_.size(); ++v)
    for (std::size_t d = 0; d < 3; ++d) pinned_[3 * v + d] = pinned_vertex_[v];
  constant_corner_ = pinned_corners(problem, pinned_vertex_);
  constant_edge_ = pinned_boundary_edges(problem, pinned_vertex_);
}

std::string PositionSpace::unusable(const Problem& problem, const Positions& V) {
  const auto& topo = problem.topology();
  if (V.rows() != topo.n_vertices) return "VPOS does not have one row per vertex";
  if (!topo.report.manifold) return "the mesh is not manifold";
  if (topo.report.n_components != 1) return "the mesh has several components";
  if (problem.has_singular_interior_edge())
    return "an interior edge is prescribed a sum other than 2 pi (no immersion has it)";
  const auto& T = problem.field().tets;
  const int inverted = count_not_positive(V, T);
  if (inverted > 0) return fmt::format("VPOS has {} inverted or flat tets", inverted);
  return "";
}

double PositionSpace::start_defect() const {
  DihedralAngles theta;
  if (!evaluate(start_, theta, nullptr)) return std::numeric_limits<double>::infinity();
  Eigen::VectorXd c, d;
  problem_.constraints().evaluate(theta, c, d);
  double defect = 0;
  for (Eigen::Index r = 0; r < c.size(); ++r)
    if (!keeps(problem_.equality_rows()[r])) defect = std::max(defect, std::abs(c[r]));
  for (Eigen::Index r = 0; r < d.size(); ++r)
    if (!keeps(problem_.inequality_rows()[r])) defect = std::max(defect, -d[r]);
  return defect;
}

void PositionSpace::tet_unknowns(int t, int* out) const {
  const auto& T = problem_.field().tets;
  for (int v = 0; v < 4; ++v)
    for (int d = 0; d < 3; ++d) out[3 * v + d] = 3 * T(t, v) + d;
}

bool PositionSpace::evaluate(const Eigen::VectorXd& z, DihedralAngles& theta, std::vector<double>* jac) const {
  const auto& T = problem_.field().tets;
  const int n = static_cast<int>(T.rows());
  theta.resize(n, 6);
  if (jac) jac->resize(static_cast<std::size_t>(72) * n);
  bool ok = true;
#pragma omp parallel for schedule(static) reduction(&& : ok) if (n >= kParallelTets)
  for (int t = 0; t < n; ++t) {
    Corners P;
    for (int v = 0; v < 4; ++v) P.row(v) = z.segment<3>(3 * T(t, v)).transpose();
    Angles6 a;
    double volume;
    if (jac) {
      Eigen::Map<PositionJacobian> J(jac->data() + 72 * static_cast<std::size_t>(t));
      PositionJacobian local;
      volume = dihedral_jacobian(P, a, &local);
      if (!pinned_vertex_.empty())
        for (int v = 0; v < 4; ++v)
          if (pinned_vertex_[static_cast<std::size_t>(T(t, v))]) local.middleCols<3>(3 * v).setZero();
      J = local;
    } else {
      volume = dihedral_jacobian(P, a, nullptr);
    }
    theta.row(t) = a.transpose();
    ok = ok && volume > 0;
  }
  return ok;
}

bool PositionSpace::keeps(const RowInfo& row) const {
  switch (row.family) {
    case angles::Family::bounds: return true;
    case angles::Family::corner: return constant_corner_.empty() || !constant_corner_[static_cast<std::size_t>(row.other)];
    // Interior wheels of an immersion close (sum 2 pi); boundary edge sums are free.
    case angles::Family::edge:
      return row.other >= 0 && problem_.topology().edge_on_boundary[row.other] &&
             (constant_edge_.empty() || !constant_edge_[static_cast<std::size_t>(row.other)]);
    default: return false;
  }
}

// ---- lengths ---------------------------------------------------------------------------

namespace {

/// Least-squares log lengths u (one per edge) with u_e - sigma_t = log lambda_{t,c} for every
/// angle (tet t, column c on edge e), sigma_t a free log scale per tet, eliminated: each tet
/// contributes |P (u_t - b_t)|^2 with P = I - 11^T / 6.
Eigen::VectorXd fit_log_lengths(const Problem& problem, const DihedralAngles& theta) {
  const auto& topo = problem.topology();
  const int n_edges = topo.n_edges();
  std::vector<Eigen::Triplet<double>> trips;
  Eigen::VectorXd rhs = Eigen::VectorXd::Zero(n_edges);
  const Eigen::Matrix<double, 6, 6> P =
      Eigen::Matrix<double, 6, 6>::Identity() - Eigen::Matrix<double, 6, 6>::Constant(1.0 / 6);
  for (int t = 0; t < topo.n_tets; ++t) {
    const Angles6 b = lengths_from_angles(theta.row(t).transpose()).array().log();
    const Angles6 Pb = P * b;
    for (int a = 0; a < 6; ++a) {
      const int ea = topo.edge_of_angle(t, a);
      rhs[ea] += Pb[a];
      for (int c = 0; c < 6; ++c) {
        const int ec = topo.edge_of_angle(t, c);
        if (ea <= ec) trips.emplace_back(ea, ec, P(a, c));
      }
    }
  }
  // The constant vector is the null space (global scale): a tiny ridge fixes it.
  for (int e = 0; e < n_edges; ++e) trips.emplace_back(e, e, 1e-9);
  UpperMatrix H(n_edges, n_edges);
  H.setFromTriplets(trips.begin(), trips.end());
  Cholesky chol;
  chol.analyze(H);
  if (!chol.factorize(H)) throw SolverError("flatten: the log-length fit is not positive definite");
  Eigen::VectorXd u = chol.solve(rhs);
  u.array() -= u.mean();
  return u;
}

} // namespace

LengthSpace::LengthSpace(const Problem& problem, const DihedralAngles& theta) : problem_(problem) {
  const Eigen::VectorXd fit = fit_log_lengths(problem, theta);
  DihedralAngles scratch;
  // u = 0 gives regular tets, always valid; keep as much of the fit as stays valid.
  if (evaluate(fit, scratch, nullptr)) {
    start_ = fit;
    return;
  }
  double lo = 0, hi = 1;
  for (int i = 0; i < 30; ++i) {
    const double mid = 0.5 * (lo + hi);
    (evaluate(mid * fit, scratch, nullptr) ? lo : hi) = mid;
  }
  start_fraction_ = 0.9 * lo;
  start_ = start_fraction_ * fit;
}

void LengthSpace::tet_unknowns(int t, int* out) const {
  for (int c = 0; c < 6; ++c) out[c] = problem_.topology().edge_of_angle(t, c);
}

bool LengthSpace::evaluate(const Eigen::VectorXd& z, DihedralAngles& theta, std::vector<double>* jac) const {
  const auto& topo = problem_.topology();
  const int n = topo.n_tets;
  theta.resize(n, 6);
  if (jac) jac->resize(static_cast<std::size_t>(36) * n);
  bool ok = true;
#pragma omp parallel for schedule(static) reduction(&& : ok) if (n >= kParallelTets)
  for (int t = 0; t < n; ++t) {
    Angles6 l, a = Angles6::Constant(std::acos(1.0 / 3));
    for (int c = 0; c < 6; ++c) l[c] = std::exp(z[topo.edge_of_angle(t, c)]);
    bool valid;
    if (jac) {
      LengthJacobian J;
      valid = length_jacobian(l, a, &J);
      // u = log l: d theta / du = d theta / dl diag(l).
      Eigen::Map<LengthJacobian>(jac->data() + 36 * static_cast<std::size_t>(t)) =
          valid ? LengthJacobian(J * l.asDiagonal()) : LengthJacobian::Zero();
    } else {
      valid = length_jacobian(l, a, nullptr);
    }
    theta.row(t) = a.transpose();
    ok = ok && valid;
  }
  return ok;
}

bool LengthSpace::keeps(const RowInfo& row) const {
  return row.family == angles::Family::bounds || row.family == angles::Family::corner ||
         row.family == angles::Family::edge;
}

} // namespace dihedra::flatten::detail
