// SPDX-License-Identifier: GPL-3.0-or-later
// The constraints of problem (5): cell (Eq. 1, 2 and Appendix A), facet (Eq. 3), edge (Eq. 4)
// and the geometric prescriptions and bounds of Sec. 5, with their exact Jacobians
// (Appendix B). Construction fixes the rows and the CSR patterns; evaluate and jacobian
// are the solver's hot path and only compute values.
#include "tet_terms.hpp"
#include "text.hpp"

#include <dihedra/angles/constraints.hpp>
#include <dihedra/core/errors.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <mutex>
#include <numeric>

namespace dihedra::angles {

namespace {

constexpr double kPi = 3.14159265358979323846;
/// Where corner q (detail::corner_index) of a tet enters a facet row: the value position of
/// its first derivative in Jc, times 2, plus 1 when the tet is the row's tet[1] (the row
/// subtracts its cosine). -1 when the corner is in no facet row.
constexpr int facet_code_of(int slot, bool minus) { return 2 * slot + (minus ? 1 : 0); }

/// A CSR pattern under construction: rows are appended with their (unsorted) columns, and
/// slots[k] tells where the k-th given column landed once sorted.
struct Pattern {
  std::vector<int> outer{0}, inner;
  void reserve(size_t rows, size_t nonzeros) { outer.reserve(rows + 1), inner.reserve(nonzeros); }
  int rows() const { return static_cast<int>(outer.size()) - 1; }
  template <size_t N>
  std::array<int, N> add_row(std::array<int, N> cols) {
    std::array<int, N> order;
    std::iota(order.begin(), order.end(), 0);
    std::sort(order.begin(), order.end(), [&cols](int a, int b) { return cols[static_cast<size_t>(a)] < cols[static_cast<size_t>(b)]; });
    std::array<int, N> slots;
    for (size_t r = 0; r < N; ++r) {
      slots[static_cast<size_t>(order[r])] = static_cast<int>(inner.size());
      inner.push_back(cols[static_cast<size_t>(order[r])]);
    }
    outer.push_back(static_cast<int>(inner.size()));
    return slots;
  }
  void add_row_sorted(std::vector<int>& cols) {
    std::sort(cols.begin(), cols.end());
    inner.insert(inner.end(), cols.begin(), cols.end());
    outer.push_back(static_cast<int>(inner.size()));
  }
  /// Whether J looks like it holds this pattern: shape, nonzero count, and the row starts and
  /// first columns of 64 sampled rows (a full comparison would cost as much as the values).
  bool installed_in(const SparseRowMatrix& J, int n_cols) const {
    if (J.rows() != rows() || J.cols() != n_cols || !J.isCompressed() || J.nonZeros() != static_cast<Eigen::Index>(inner.size()))
      return false;
    const int n = rows();
    for (int k = 0; k <= 64 && n > 0; ++k) {
      const int r = static_cast<int>(static_cast<long>(n - 1) * k / 64);
      const int start = outer[static_cast<size_t>(r)];
      if (J.outerIndexPtr()[r] != start) return false;
      if (start < outer[static_cast<size_t>(r) + 1] && J.innerIndexPtr()[start] != inner[static_cast<size_t>(start)]) return false;
    }
    return true;
  }
  /// Give `J` this pattern unless it has it already (then only its values get overwritten).
  void install(SparseRowMatrix& J, int n_cols) const {
    if (installed_in(J, n_cols)) return;
    J.resize(rows(), n_cols);
    J.resizeNonZeros(static_cast<Eigen::Index>(inner.size()));
    std::copy(outer.begin(), outer.end(), J.outerIndexPtr());
    std::copy(inner.begin(), inner.end(), J.innerIndexPtr());
  }
};

std::string edge_text(const Topology& topo, int e) {
  return detail::tuple_text({topo.edges[static_cast<size_t>(e)][0], topo.edges[static_cast<size_t>(e)][1]});
}

void check_prescriptions(const Topology& topo, const Prescriptions& p) {
  std::vector<int> ids;
  for (const auto& [e, value] : p.edge_sums) {
    if (e < 0 || e >= topo.n_edges())
      throw InvalidInput("prescribed edge sum: edge id " + std::to_string(e) + " out of range [0, " + std::to_string(topo.n_edges()) + ")");
    if (!std::isfinite(value)) throw InvalidInput("prescribed edge sum on edge " + edge_text(topo, e) + " is not finite");
    ids.push_back(e);
  }
  std::sort(ids.begin(), ids.end());
  const auto dup = std::adjacent_find(ids.begin(), ids.end());
  if (dup != ids.end()) throw InvalidInput("edge " + edge_text(topo, *dup) + " has two prescribed sums");
  for (const CornerPrescription& c : p.corners) {
    if (c.tet < 0 || c.tet >= topo.n_tets || c.face < 0 || c.face > 3 || c.vertex < 0 || c.vertex > 3 || c.face == c.vertex)
      throw InvalidInput("prescribed corner (tet " + std::to_string(c.tet) + ", face " + std::to_string(c.face) + ", vertex " +
                         std::to_string(c.vertex) + ") is not a corner of the mesh");
    if (!std::isfinite(c.value)) throw InvalidInput("prescribed corner angle of tet " + std::to_string(c.tet) + " is not finite");
  }
  if (!(p.theta_bound < kPi / 2))
    throw InvalidInput("angle bound theta_b = " + std::to_string(p.theta_bound) + " leaves no room: it must be below pi / 2");
  if (p.max_angle > 0 && !(p.max_angle > kPi / 2 && p.max_angle <= kPi))
    throw InvalidInput("max angle " + std::to_string(p.max_angle) + " leaves no room: it must be in (pi / 2, pi]");
  for (const int t : p.unbounded_tets)
    if (t < 0 || t >= topo.n_tets) throw InvalidInput("unbounded tet " + std::to_string(t) + " is not a tet of the mesh");
  for (const TetBound& b : p.tet_bounds) {
    if (b.tet < 0 || b.tet >= topo.n_tets) throw InvalidInput("bounded tet " + std::to_string(b.tet) + " is not a tet of the mesh");
    const double top = std::max(p.theta_bound, 0.0), top_high = std::max(p.upper_margin(), 0.0);
    if (!(b.low >= 0 && b.low <= top && b.high >= 0 && b.high <= top_high))
      throw InvalidInput("a bound of tet " + std::to_string(b.tet) + " is not in [0, theta_b] x [0, pi - max angle]: " +
                         std::to_string(b.low) + ", " + std::to_string(b.high));
  }
}

/// The corner at global vertex a of triangle (a, b, c) as (tet, local face, local vertex): the
/// tets holding the triangle are in the wheel of its edge (a, b); the boundary one is preferred
/// (the only one for a boundary face), else the smaller tet id. tet = -1 when not a face.
CornerPrescription find_corner(const Topology& topo, int a, int b, int c) {
  CornerPrescription best{-1, -1, -1, 0};
  const int e = topo.find_edge(a, b);
  if (e < 0 || c == a || c == b) return best;
  bool best_on_boundary = false;
  for (int w = topo.wheel_offsets[static_cast<size_t>(e)]; w < topo.wheel_offsets[static_cast<size_t>(e) + 1]; ++w) {
    const int t = topo.wheel[static_cast<size_t>(w)].tet;
    const int lc = topo.local_vertex(t, c);
    if (lc < 0) continue;
    const int la = topo.local_vertex(t, a);
    const int face = 6 - la - topo.local_vertex(t, b) - lc;  // the local vertex not in (a, b, c)
    const bool on_boundary = topo.neighbor(t, face) < 0;
    if (best.tet < 0 || (on_boundary && !best_on_boundary) || (on_boundary == best_on_boundary && t < best.tet)) {
      best = {t, face, la, 0};
      best_on_boundary = on_boundary;
    }
  }
  return best;
}

} // namespace

const char* family_name(Family family) {
  switch (family) {
    case Family::cell_det: return "cell_det";
    case Family::cell_cofactor: return "cell_cofactor";
    case Family::cell_vertex_sum: return "cell_vertex_sum";
    case Family::facet: return "facet";
    case Family::edge: return "edge";
    case Family::corner: return "corner";
    case Family::bounds: return "bounds";
  }
  return "unknown";
}

double Violations::max_equality() const {
  double m = 0;
  for (int f = 0; f < kFamilyCount; ++f)
    if (is_equality(static_cast<Family>(f))) m = std::max(m, max[static_cast<size_t>(f)]);
  return m;
}

double Violations::max_inequality() const {
  double m = 0;
  for (int f = 0; f < kFamilyCount; ++f)
    if (!is_equality(static_cast<Family>(f))) m = std::max(m, max[static_cast<size_t>(f)]);
  return m;
}

struct ConstraintSet::Impl {
  int n_tets = 0;
  std::array<int, kFamilyCount> first{}, count{};
  int n_eq = 0, n_ineq = 0;
  double theta_b = 0;
  std::vector<std::array<double, 2>> tet_bound;  ///< per tet {low, high}: theta_b, 0 for unbounded_tets, else tet_bounds
  std::vector<std::array<int, 2>> facet_corners;  ///< per facet row: 12 t + corner index, for tet[0] and tet[1]
  std::vector<int> facet_code;                    ///< per 12 t + corner index, see facet_code_of()
  std::vector<CornerPrescription> corners;
  std::vector<double> corner_target;              ///< cos(prescribed angle)
  std::vector<std::array<int, 3>> corner_slots;   ///< value positions of d/d theta_0..2
  std::vector<double> edge_target;                ///< per edge row; its angles are the row's pattern
  Pattern jc, jd;
  mutable std::mutex mutex;                       ///< guards `cosines`
  mutable std::vector<double> cosines;            ///< evaluate's scratch: the 12 corner cosines per tet

  int row_count(Family f) const { return count[static_cast<size_t>(f)]; }
  int row0(Family f) const { return first[static_cast<size_t>(f)]; }
  void check_theta(const DihedralAngles& theta) const {
    if (theta.rows() != n_tets)
      throw InvalidInput("constraints: " + std::to_string(theta.rows()) + " rows of angles for a mesh of " +
                         std::to_string(n_tets) + " tets");
  }
  void build_equalities(const Topology& topology, const Prescriptions& prescriptions);
  void build_inequalities();
};

void ConstraintSet::Impl::build_equalities(const Topology& topology, const Prescriptions& prescriptions) {
  const int T = n_tets;
  const int n_facet_rows = 3 * static_cast<int>(topology.interior_faces.size());
  jc.reserve(static_cast<size_t>(T + n_facet_rows + topology.n_edges()) + prescriptions.corners.size(),
             static_cast<size_t>(6 * T + 6 * n_facet_rows) + topology.wheel.size() + 3 * prescriptions.corners.size());
  // cell_det: det G_t depends on all six angles of t.
  first[static_cast<size_t>(Family::cell_det)] = jc.rows();
  for (int t = 0; t < T; ++t) jc.add_row(std::array<int, 6>{6 * t, 6 * t + 1, 6 * t + 2, 6 * t + 3, 6 * t + 4, 6 * t + 5});

  // facet: cos phi in tet[0] - cos phi in tet[1] at each shared vertex. The six sorted columns
  // of a row are the lower tet's three, then the upper tet's three.
  first[static_cast<size_t>(Family::facet)] = jc.rows();
  facet_code.assign(static_cast<size_t>(12) * static_cast<size_t>(T), -1);
  facet_corners.reserve(static_cast<size_t>(n_facet_rows));
  for (const InteriorFace& f : topology.interior_faces)
    for (int k = 0; k < 3; ++k) {
      std::array<int, 2> q;
      std::array<int, 6> cols;
      for (int s = 0; s < 2; ++s) {
        const int tet = f.tet[static_cast<size_t>(s)], face = f.local_face[static_cast<size_t>(s)];
        const int v = topology.local_vertex(tet, f.vertices[static_cast<size_t>(k)]);
        q[static_cast<size_t>(s)] = 12 * tet + detail::corner_index(face, v);
        const bool upper = tet > f.tet[static_cast<size_t>(1 - s)];
        const long slot = static_cast<long>(jc.inner.size()) + (upper ? 3 : 0);
        if (slot >= std::numeric_limits<int>::max() / 2) throw InvalidInput("constraints: mesh too large for 32-bit sparse indices");
        facet_code[static_cast<size_t>(q[static_cast<size_t>(s)])] = facet_code_of(static_cast<int>(slot), s == 1);
        const auto c = detail::corner_columns(face, v);
        for (int i = 0; i < 3; ++i) cols[static_cast<size_t>(3 * s + i)] = 6 * tet + c[static_cast<size_t>(i)];
      }
      facet_corners.push_back(q);
      jc.add_row(cols);
    }

  // edge: 2 pi around interior edges unless prescribed; boundary edges only when prescribed.
  std::vector<double> target(static_cast<size_t>(topology.n_edges()), std::nan(""));
  for (int e = 0; e < topology.n_edges(); ++e)
    if (!topology.edge_on_boundary[static_cast<size_t>(e)]) target[static_cast<size_t>(e)] = 2 * kPi;
  for (const auto& [e, value] : prescriptions.edge_sums) target[static_cast<size_t>(e)] = value;
  first[static_cast<size_t>(Family::edge)] = jc.rows();
  std::vector<int> cols;
  for (int e = 0; e < topology.n_edges(); ++e) {
    if (std::isnan(target[static_cast<size_t>(e)])) continue;
    cols.clear();
    for (int w = topology.wheel_offsets[static_cast<size_t>(e)]; w < topology.wheel_offsets[static_cast<size_t>(e) + 1]; ++w)
      cols.push_back(6 * topology.wheel[static_cast<size_t>(w)].tet + topology.wheel[static_cast<size_t>(w)].column);
    jc.add_row_sorted(cols);
    edge_target.push_back(target[static_cast<size_t>(e)]);
  }

  first[static_cast<size_t>(Family::corner)] = jc.rows();
  for (const CornerPrescription& c : prescriptions.corners) {
    const auto k = detail::corner_columns(c.face, c.vertex);
    corners.push_back(c);
    corner_target.push_back(std::cos(c.value));
    corner_slots.push_back(jc.add_row(std::array<int, 3>{6 * c.tet + k[0], 6 * c.tet + k[1], 6 * c.tet + k[2]}));
  }
  n_eq = jc.rows();
  auto at = [](Family f) { return static_cast<size_t>(f); };
  count[at(Family::cell_det)] = first[at(Family::facet)] - first[at(Family::cell_det)];
  count[at(Family::facet)] = first[at(Family::edge)] - first[at(Family::facet)];
  count[at(Family::edge)] = first[at(Family::corner)] - first[at(Family::edge)];
  count[at(Family::corner)] = n_eq - first[at(Family::corner)];
}

void ConstraintSet::Impl::build_inequalities() {
  const int T = n_tets;
  const bool bounds = theta_b > 0;
  jd.reserve(static_cast<size_t>(T) * (bounds ? 22 : 10), static_cast<size_t>(T) * (bounds ? 60 : 48));
  // cell_cofactor: each C_ij involves all six angles.
  first[static_cast<size_t>(Family::cell_cofactor)] = jd.rows();
  for (int t = 0; t < T; ++t)
    for (int k = 0; k < 6; ++k) jd.add_row(std::array<int, 6>{6 * t, 6 * t + 1, 6 * t + 2, 6 * t + 3, 6 * t + 4, 6 * t + 5});
  first[static_cast<size_t>(Family::cell_vertex_sum)] = jd.rows();
  for (int t = 0; t < T; ++t)
    for (int v = 0; v < 4; ++v) {
      const auto k = detail::vertex_columns(v);
      jd.add_row(std::array<int, 3>{6 * t + k[0], 6 * t + k[1], 6 * t + k[2]});
    }
  first[static_cast<size_t>(Family::bounds)] = jd.rows();
  if (bounds)
    for (int a = 0; a < 6 * T; ++a) jd.add_row(std::array<int, 1>{a}), jd.add_row(std::array<int, 1>{a});
  n_ineq = jd.rows();
  count[static_cast<size_t>(Family::cell_cofactor)] = 6 * T;
  count[static_cast<size_t>(Family::cell_vertex_sum)] = 4 * T;
  count[static_cast<size_t>(Family::bounds)] = n_ineq - first[static_cast<size_t>(Family::bounds)];
}

ConstraintSet::ConstraintSet(const Topology& topology, const Prescriptions& prescriptions) {
  check_prescriptions(topology, prescriptions);
  auto impl = std::make_shared<Impl>();
  impl->n_tets = topology.n_tets;
  impl->theta_b = prescriptions.theta_bound;
  impl->tet_bound.assign(static_cast<size_t>(topology.n_tets), {prescriptions.theta_bound, prescriptions.upper_margin()});
  for (const TetBound& b : prescriptions.tet_bounds) {
    auto& bound = impl->tet_bound[static_cast<size_t>(b.tet)];
    bound = {std::min(bound[0], b.low), std::min(bound[1], b.high)};
  }
  for (const int t : prescriptions.unbounded_tets) impl->tet_bound[static_cast<size_t>(t)] = {0, 0};
  impl->build_equalities(topology, prescriptions);
  impl->build_inequalities();
  impl->cosines.resize(static_cast<size_t>(12) * static_cast<size_t>(topology.n_tets));
  impl_ = std::move(impl);
}

int ConstraintSet::n_tets() const { return impl_->n_tets; }
int ConstraintSet::n_equalities() const { return impl_->n_eq; }
int ConstraintSet::n_inequalities() const { return impl_->n_ineq; }

std::pair<int, int> ConstraintSet::rows_of(Family family) const {
  return {impl_->row0(family), impl_->row_count(family)};
}

namespace {
Family family_of_row(const ConstraintSet& set, int row, bool equality) {
  for (int f = 0; f < kFamilyCount; ++f) {
    const Family fam = static_cast<Family>(f);
    if (is_equality(fam) != equality) continue;
    const auto [first, count] = set.rows_of(fam);
    if (row >= first && row < first + count) return fam;
  }
  throw InvalidInput("constraint row " + std::to_string(row) + " out of range");
}
} // namespace

Family ConstraintSet::equality_family(int row) const { return family_of_row(*this, row, true); }
Family ConstraintSet::inequality_family(int row) const { return family_of_row(*this, row, false); }

void ConstraintSet::evaluate(const DihedralAngles& theta, Eigen::VectorXd& c, Eigen::VectorXd& d) const {
  const Impl& m = *impl_;
  m.check_theta(theta);
  std::lock_guard<std::mutex> lock(m.mutex);
  c.resize(m.n_eq);
  d.resize(m.n_ineq);
  const int det0 = m.row0(Family::cell_det), cof0 = m.row0(Family::cell_cofactor), vs0 = m.row0(Family::cell_vertex_sum);
  const int facet0 = m.row0(Family::facet), edge0 = m.row0(Family::edge), corner0 = m.row0(Family::corner);
  const int bound0 = m.row0(Family::bounds);
  const bool bounds = m.row_count(Family::bounds) > 0;
  const double* x = theta.data();
  double* cosines = m.cosines.data();
#pragma omp parallel
  {
    // Cell pass: everything that belongs to one tet, and its twelve corner cosines.
#pragma omp for schedule(static)
    for (int t = 0; t < m.n_tets; ++t) {
      const double* th = x + 6 * static_cast<std::ptrdiff_t>(t);
      const detail::TetTrig trig = detail::trig_of(th);
      std::array<double, 6> C;
      for (int k = 0; k < 6; ++k) C[static_cast<size_t>(k)] = detail::cofactor(trig, k);
      c[det0 + t] = detail::gram_det(trig, C);
      for (int k = 0; k < 6; ++k) d[cof0 + 6 * t + k] = C[static_cast<size_t>(k)];
      for (int v = 0; v < 4; ++v) d[vs0 + 4 * t + v] = detail::solid_angle(th, v);
      if (bounds) {
        const auto& theta_b = m.tet_bound[static_cast<size_t>(t)];
        for (int k = 0; k < 6; ++k) {
          d[bound0 + 2 * (6 * t + k)] = th[k] - theta_b[0];
          d[bound0 + 2 * (6 * t + k) + 1] = kPi - theta_b[1] - th[k];
        }
      }
      for (int q = 0; q < 12; ++q) {
        const auto fv = detail::corner_of_index(q);
        cosines[12 * static_cast<std::ptrdiff_t>(t) + q] = detail::corner_cosine(detail::corner_input(trig, fv[0], fv[1]));
      }
    }
#pragma omp for schedule(static) nowait
    for (int r = 0; r < m.row_count(Family::facet); ++r) {
      const auto& q = m.facet_corners[static_cast<size_t>(r)];
      c[facet0 + r] = cosines[q[0]] - cosines[q[1]];
    }
#pragma omp for schedule(static) nowait
    for (int r = 0; r < m.row_count(Family::edge); ++r) {
      double sum = 0;
      for (int k = m.jc.outer[static_cast<size_t>(edge0 + r)]; k < m.jc.outer[static_cast<size_t>(edge0 + r) + 1]; ++k)
        sum += x[m.jc.inner[static_cast<size_t>(k)]];
      c[edge0 + r] = sum - m.edge_target[static_cast<size_t>(r)];
    }
#pragma omp for schedule(static)
    for (int r = 0; r < m.row_count(Family::corner); ++r) {
      const CornerPrescription& p = m.corners[static_cast<size_t>(r)];
      c[corner0 + r] = cosines[12 * p.tet + detail::corner_index(p.face, p.vertex)] - m.corner_target[static_cast<size_t>(r)];
    }
  }
}

void ConstraintSet::jacobian(const DihedralAngles& theta, SparseRowMatrix& Jc, SparseRowMatrix& Jd) const {
  const Impl& m = *impl_;
  m.check_theta(theta);
  m.jc.install(Jc, 6 * m.n_tets);
  m.jd.install(Jd, 6 * m.n_tets);
  double* jc = Jc.valuePtr();
  double* jd = Jd.valuePtr();
  const int* outer_c = m.jc.outer.data();
  const int* outer_d = m.jd.outer.data();
  const int det0 = m.row0(Family::cell_det), cof0 = m.row0(Family::cell_cofactor), vs0 = m.row0(Family::cell_vertex_sum);
  const int edge0 = m.row0(Family::edge), bound0 = m.row0(Family::bounds);
  const bool bounds = m.row_count(Family::bounds) > 0;
  const double* x = theta.data();
#pragma omp parallel
  {
    // Cell pass. Every value slot belongs to one tet, facet rows included (each tet writes
    // its own three of the six), so no slot is written twice and no scratch is needed.
#pragma omp for schedule(static) nowait
    for (int t = 0; t < m.n_tets; ++t) {
      const double* th = x + 6 * static_cast<std::ptrdiff_t>(t);
      const detail::TetTrig trig = detail::trig_of(th);
      // d det G / d theta_ij = 2 s_ij C_ij (Appendix B); the row's columns are 6t..6t+5.
      double* det_row = jc + outer_c[det0 + t];
      for (int k = 0; k < 6; ++k) det_row[k] = 2 * trig.s[static_cast<size_t>(k)] * detail::cofactor(trig, k);
      for (int k = 0; k < 6; ++k) {
        const auto g = detail::cofactor_gradient(trig, k);
        double* row = jd + outer_d[cof0 + 6 * t + k];
        for (int i = 0; i < 6; ++i) row[i] = g[static_cast<size_t>(i)];
      }
      std::fill(jd + outer_d[vs0 + 4 * t], jd + outer_d[vs0 + 4 * t + 4], 1.0);
      if (bounds)
        for (int k = 0; k < 6; ++k) {
          jd[outer_d[bound0 + 2 * (6 * t + k)]] = 1.0;
          jd[outer_d[bound0 + 2 * (6 * t + k) + 1]] = -1.0;
        }
      for (int q = 0; q < 12; ++q) {
        const int code = m.facet_code[static_cast<size_t>(12 * t + q)];
        if (code < 0) continue;
        const auto fv = detail::corner_of_index(q);
        const detail::CornerInput in = detail::corner_input(trig, fv[0], fv[1]);
        const auto g = detail::corner_gradient(in, detail::corner_cosine(in));
        const auto rank = detail::corner_rank(fv[0], fv[1]);
        const double sign = code & 1 ? -1.0 : 1.0;
        double* row = jc + (code >> 1);
        for (int i = 0; i < 3; ++i) row[rank[static_cast<size_t>(i)]] = sign * g[static_cast<size_t>(i)];
      }
    }
#pragma omp for schedule(static) nowait
    for (int r = 0; r < m.row_count(Family::edge); ++r)
      std::fill(jc + outer_c[edge0 + r], jc + outer_c[edge0 + r + 1], 1.0);
#pragma omp for schedule(static)
    for (int r = 0; r < m.row_count(Family::corner); ++r) {
      const CornerPrescription& p = m.corners[static_cast<size_t>(r)];
      const detail::CornerInput in = detail::corner_input(x + 6 * static_cast<std::ptrdiff_t>(p.tet), p.face, p.vertex);
      const auto g = detail::corner_gradient(in, detail::corner_cosine(in));
      const auto& slot = m.corner_slots[static_cast<size_t>(r)];
      for (int i = 0; i < 3; ++i) jc[slot[static_cast<size_t>(i)]] = g[static_cast<size_t>(i)];
    }
  }
}

Violations violations(const ConstraintSet& set, const DihedralAngles& theta) {
  Eigen::VectorXd c, d;
  set.evaluate(theta, c, d);
  Violations v;
  for (int f = 0; f < kFamilyCount; ++f) {
    const Family fam = static_cast<Family>(f);
    const auto [first, count] = set.rows_of(fam);
    v.count[static_cast<size_t>(f)] = count;
    double worst = 0;
    for (int r = first; r < first + count; ++r)
      worst = std::max(worst, is_equality(fam) ? std::abs(c[r]) : std::max(0.0, -d[r]));
    v.max[static_cast<size_t>(f)] = worst;
  }
  return v;
}

namespace {
/// Tets whose four vertices are all FIXV vertices, in id order.
std::vector<int> fully_fixed_tets(const format::AngleField& field) {
  std::vector<char> fixed(static_cast<size_t>(field.n_vertices), 0);
  for (const format::FixedVertex& f : field.fixed_vertices)
    if (f.vertex >= 0 && static_cast<std::uint64_t>(f.vertex) < field.n_vertices) fixed[static_cast<size_t>(f.vertex)] = 1;
  std::vector<int> tets;
  for (Eigen::Index t = 0; t < field.tets.rows(); ++t) {
    bool all = true;
    for (int k = 0; k < 4; ++k) all = all && fixed[static_cast<size_t>(field.tets(t, k))];
    if (all) tets.push_back(static_cast<int>(t));
  }
  return tets;
}
} // namespace

Prescriptions prescriptions_of(const format::AngleField& field, const Topology& topology) {
  if (field.tets.rows() != topology.n_tets || field.tets != topology.tets)
    throw InvalidInput("angle field and topology describe different tets (" + std::to_string(field.tets.rows()) + " vs " +
                       std::to_string(topology.n_tets) + ")");
  Prescriptions p;
  p.theta_bound = field.theta_bound.value_or(0.0);
  p.max_angle = field.max_angle.value_or(0.0);
  p.unbounded_tets = fully_fixed_tets(field);
  for (const format::EdgeSum& s : field.edge_sums) {
    const int e = topology.find_edge(s.a, s.b);
    const std::string name = detail::tuple_text({s.a, s.b});
    if (e < 0) throw InvalidInput("prescribed edge sum on " + name + ": not an edge of the mesh");
    const int n_tets = topology.wheel_offsets[static_cast<size_t>(e) + 1] - topology.wheel_offsets[static_cast<size_t>(e)];
    // Sec. 5.1 "Combinatorial Considerations": one tet supports a dihedral angle below pi.
    if (!(s.value > 0) || !(s.value < n_tets * kPi))
      throw InvalidInput("prescribed edge sum " + std::to_string(s.value) + " on " + name + " is not in (0, " +
                         std::to_string(n_tets) + " pi): the edge has " + std::to_string(n_tets) + " tets");
    p.edge_sums.emplace_back(e, s.value);
  }
  std::vector<std::pair<std::array<int, 3>, size_t>> keys;  // to reject a corner given twice
  for (const format::CornerAngle& a : field.corner_angles) {
    const std::string name = "corner at vertex " + std::to_string(a.a) + " of triangle " + detail::tuple_text({a.a, a.b, a.c});
    if (!(a.value > 0 && a.value < kPi)) throw InvalidInput("prescribed " + name + ": angle " + std::to_string(a.value) + " not in (0, pi)");
    const CornerPrescription c = find_corner(topology, a.a, a.b, a.c);
    if (c.tet < 0) throw InvalidInput("prescribed " + name + ": the triangle is not a face of the mesh");
    keys.push_back({{a.a, std::min(a.b, a.c), std::max(a.b, a.c)}, p.corners.size()});
    p.corners.push_back({c.tet, c.face, c.vertex, a.value});
  }
  std::sort(keys.begin(), keys.end());
  for (size_t k = 1; k < keys.size(); ++k)
    if (keys[k].first == keys[k - 1].first)
      throw InvalidInput("prescribed corner at vertex " + std::to_string(keys[k].first[0]) + " of triangle " +
                         detail::tuple_text({keys[k].first[0], keys[k].first[1], keys[k].first[2]}) + " is given twice");
  std::vector<int> ids;
  for (const auto& es : p.edge_sums) ids.push_back(es.first);
  std::sort(ids.begin(), ids.end());
  const auto dup = std::adjacent_find(ids.begin(), ids.end());
  if (dup != ids.end())
    throw InvalidInput("edge " + edge_text(topology, *dup) + " has two prescribed sums");
  return p;
}

} // namespace dihedra::angles
