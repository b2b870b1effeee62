// SPDX-License-Identifier: GPL-3.0-or-later
// The reconstruction stage (Sec. 4): orchestration of local constructions, relations, solver
// and placement, and the report.
#include <dihedra/reconstruct/reconstruct.hpp>

#include "fixed.hpp"
#include "greedy.hpp"
#include "local_construction.hpp"
#include "placement.hpp"
#include "relations.hpp"
#include "similarity.hpp"
#include "spectral.hpp"

#include <dihedra/angles/dihedral.hpp>
#include <dihedra/angles/topology.hpp>
#include <dihedra/flatten/untangle.hpp>
#include <dihedra/core/errors.hpp>
#include <dihedra/core/local_edges.hpp>

#include <Eigen/SVD>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <fmt/core.h>
#include <map>
#include <numbers>
#include <queue>

namespace dihedra::reconstruct {

using namespace detail;

namespace {
using Clock = std::chrono::steady_clock;
double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

void check_options(const Options& o) {
  if (!(o.mu > 0) || !std::isfinite(o.mu)) throw InvalidInput(fmt::format("reconstruct: mu must be > 0 (got {})", o.mu));
  if (!(o.epsilon >= 0) || !std::isfinite(o.epsilon))
    throw InvalidInput(fmt::format("reconstruct: epsilon must be >= 0 (got {})", o.epsilon));
  if (o.max_iterations < 0) throw InvalidInput("reconstruct: max_iterations must be >= 0");
  if (!(o.axis_weight >= 0) || !std::isfinite(o.axis_weight))
    throw InvalidInput(fmt::format("reconstruct: axis weight must be >= 0 (got {})", o.axis_weight));
}

// Vertices used by at least one tet, renumbered 0..n-1 in increasing original id: isolated
// vertices would be free eigenvectors of B (eigenvalue mu) and must stay out of the solve.
struct Compact {
  std::vector<int> id;        ///< original -> compact (-1 when used by no tet)
  std::vector<int> original;  ///< compact -> original
  TetIndices T;
};
Compact compact_vertices(const TetIndices& T, int n_vertices) {
  Compact c;
  c.id.assign(n_vertices, -1);
  for (int t = 0; t < T.rows(); ++t)
    for (int i = 0; i < 4; ++i) c.id[T(t, i)] = 0;
  for (int v = 0; v < n_vertices; ++v)
    if (c.id[v] == 0) {
      c.id[v] = static_cast<int>(c.original.size());
      c.original.push_back(v);
    }
  c.T.resize(T.rows(), 4);
  for (int t = 0; t < T.rows(); ++t)
    for (int i = 0; i < 4; ++i) c.T(t, i) = c.id[T(t, i)];
  return c;
}

// Face-connected component of every tet (breadth-first over the neighbour table).
std::vector<int> tet_components(const angles::Topology& topo, int& count) {
  std::vector<int> comp(topo.n_tets, -1);
  count = 0;
  for (int seed = 0; seed < topo.n_tets; ++seed) {
    if (comp[seed] >= 0) continue;
    std::queue<int> q;
    q.push(seed);
    comp[seed] = count;
    while (!q.empty()) {
      const int t = q.front();
      q.pop();
      for (int f = 0; f < 4; ++f) {
        const int u = topo.neighbor(t, f);
        if (u >= 0 && comp[u] < 0) {
          comp[u] = count;
          q.push(u);
        }
      }
    }
    ++count;
  }
  return comp;
}

// PLAB triangles in compact ids, ordered outward as their tet sees them.
std::vector<LabelledFace> labelled_faces(const format::AngleField& field, const Compact& c,
                                         const angles::Topology& topo) {
  std::map<std::array<int, 3>, std::array<int, 3>> outward;
  for (const auto& [t, f] : topo.boundary_faces) {
    std::array<int, 3> tri;
    for (int k = 0; k < 3; ++k) tri[k] = c.T(t, kFaceVertices[f][k]);
    std::array<int, 3> key = tri;
    std::sort(key.begin(), key.end());
    outward[key] = tri;
  }
  std::vector<LabelledFace> out;
  out.reserve(field.face_labels.size());
  for (const auto& l : field.face_labels) {
    std::array<int, 3> key{c.id[l.a], c.id[l.b], c.id[l.c]};
    std::sort(key.begin(), key.end());
    const auto it = outward.find(key);
    if (key[0] < 0 || it == outward.end())
      throw InvalidInput(fmt::format("reconstruct: labelled triangle ({}, {}, {}) is not a boundary face of the mesh",
                                     l.a, l.b, l.c));
    if (l.label < 0 || l.label > 5)
      throw InvalidInput(fmt::format("reconstruct: triangle ({}, {}, {}) has label {} (expected 0..5)", l.a, l.b, l.c,
                                     l.label));
    out.push_back({it->second, l.label});
  }
  return out;
}

// The fixed vertices must pin every component: at least 4 of them, not coplanar.
void check_fixed_pin(const std::vector<int>& comp, int n_comp, const Compact& c, const std::vector<char>& fixed,
                     const Coordinates& x) {
  std::vector<std::vector<int>> per(n_comp);
  std::vector<char> seen(fixed.size(), 0);
  for (int t = 0; t < c.T.rows(); ++t)
    for (int i = 0; i < 4; ++i) {
      const int v = c.T(t, i);
      if (fixed[v] && !seen[v]) {
        seen[v] = 1;
        per[comp[t]].push_back(v);
      }
    }
  for (int k = 0; k < n_comp; ++k) {
    Eigen::MatrixX3d p(per[k].size(), 3);
    for (size_t i = 0; i < per[k].size(); ++i) p.row(i) = x.row(per[k][i]);
    bool pinned = per[k].size() >= 4;
    if (pinned) {
      p.rowwise() -= p.colwise().mean();
      const Eigen::Vector3d sv = Eigen::JacobiSVD<Eigen::MatrixX3d>(p).singularValues();
      pinned = sv[2] > 1e-9 * sv[0];
    }
    if (!pinned)
      throw InvalidInput(fmt::format("reconstruct: component {} of {} has {} fixed vertices; at least 4 non-coplanar "
                                     "ones are needed to determine it",
                                     k + 1, n_comp, per[k].size()));
  }
}

// The final similarity (the field's simt record, else the fit to the source positions, else
// the canonical frame) unless `move` is off, then the positions in the original numbering:
// vertices no tet uses go to their source or fixed position (else 0).
Positions place(const format::AngleField& field, const Compact& c, const Options& options, bool move, bool rotate,
                Coordinates& x, Report& rep) {
  const int n = static_cast<int>(c.original.size());
  const bool have_source = field.positions.has_value();
  Coordinates source;
  if (have_source) {
    source.resize(n, 3);
    for (int i = 0; i < n; ++i) source.row(i) = field.positions->row(c.original[i]);
  }
  const bool by_similarity = move && options.use_similarity && field.similarity.has_value();
  if (by_similarity) {
    // Sec. 5.2: interpolated centre of gravity and volume, cancelled global rotation.
    Positions placed = x;
    place_by_similarity(placed, c.T, *field.similarity, rotate, &c.original);
    x = placed;
    rep.placed_by_similarity = true;
  } else if (move && options.fit_source && have_source) {
    apply(similarity_fit(x, source, rotate), x);
    rep.placed_on_source = true;
  } else if (move) {
    canonical_frame(x);
  }
  Positions V = Positions::Zero(static_cast<Eigen::Index>(field.n_vertices), 3);
  if (have_source)
    for (size_t v = 0; v < c.id.size(); ++v)
      if (c.id[v] < 0) V.row(v) = field.positions->row(v);
  for (const auto& f : field.fixed_vertices)
    if (c.id[f.vertex] < 0) V.row(f.vertex) = f.position.transpose();
  for (int i = 0; i < n; ++i) V.row(c.original[i]) = x.row(i);
  if (have_source) {
    rep.source_rms = rms_distance(x, source);
    rep.source_diagonal = bbox_diagonal(source);
  }
  return V;
}

void angle_errors(const format::AngleField& field, const Positions& V, Report& r) {
  const DihedralAngles out = angles::dihedral_angles(V, field.tets);
  const Eigen::ArrayXXd diff = (out - field.angles).array().abs() * (180.0 / std::numbers::pi);
  r.max_angle_error_deg = diff.size() ? diff.maxCoeff() : 0.0;
  r.rms_angle_error_deg = diff.size() ? std::sqrt(diff.square().mean()) : 0.0;
}
/// Options::untangle: repair the tangles of V in place, V its own reference, FIXV vertices kept
/// and, with `keep_labelled`, the vertices of the labelled boundary triangles (PLAB) too.
flatten::RepairOutcome untangle_positions(const format::AngleField& field, Positions& V, bool keep_labelled) {
  const angles::Topology topo = angles::build_topology(field.tets, static_cast<int>(field.n_vertices));
  std::vector<char> fixed(static_cast<std::size_t>(field.n_vertices), 0);
  for (const auto& f : field.fixed_vertices) fixed[static_cast<std::size_t>(f.vertex)] = 1;
  if (keep_labelled)
    for (const auto& l : field.face_labels) fixed[l.a] = fixed[l.b] = fixed[l.c] = 1;
  flatten::RepairSettings settings;
  settings.fixed = &fixed;
  const Positions reference = V;
  return flatten::repair_tangles(field.tets, topo, reference, V, settings);
}

void untangle_result(const format::AngleField& field, Positions& V, Report& rep) {
  const flatten::RepairOutcome r = untangle_positions(field, V, false);
  rep.n_untangle_moved = r.n_moved;
  rep.untangle_incomplete = !r.repaired;
}

// Options::snap_patches, on the placed result (the snap is invariant to translation and scale,
// and placement does not rotate a polycube): kept when it inverts no more tets. With
// Options::untangle, the snapped result is untangled with its labelled boundary held (so its
// normals stay on their axes; the untangling of Sec. 5.4 with a fixed boundary) before the
// comparison with V (untangled with its boundary free): a field that did not quite flatten
// leaves a few tets that the snap inverts, and those mostly have interior vertices to move.
void snap_result(const std::vector<SparseMatrix>& normal, const std::vector<LabelledFace>& labels, const Compact& c,
                 const format::AngleField& field, bool untangle, Positions& V, Report& rep) {
  const TetIndices& T = field.tets;
  Coordinates x(static_cast<Eigen::Index>(c.original.size()), 3);
  for (Eigen::Index i = 0; i < x.rows(); ++i) x.row(i) = V.row(c.original[static_cast<std::size_t>(i)]);
  const double diagonal = (x.colwise().maxCoeff() - x.colwise().minCoeff()).norm();
  double move = 0;
  try {
    move = snap_to_planes(normal, labels, x);
  } catch (const SolverError&) {
    return;  // the held planes do not pin the rest: keep the unsnapped result (snapped stays false)
  }
  Positions snapped = V;
  for (Eigen::Index i = 0; i < x.rows(); ++i) snapped.row(c.original[static_cast<std::size_t>(i)]) = x.row(i);
  rep.n_inverted_unsnapped = angles::tet_quality(V, T).n_inverted;
  rep.n_inverted_snapped = angles::tet_quality(snapped, T).n_inverted;
  if (untangle && snapped.allFinite() && rep.n_inverted_snapped > 0) {
    rep.n_untangle_moved_snapped = untangle_positions(field, snapped, true).n_moved;
    rep.n_inverted_snapped = angles::tet_quality(snapped, T).n_inverted;
  }
  rep.snap_move = diagonal > 0 ? move / diagonal : 0;
  rep.snapped = snapped.allFinite() && rep.n_inverted_snapped <= rep.n_inverted_unsnapped;
  if (rep.snapped) V = std::move(snapped);
}

} // namespace

Result reconstruct(const format::AngleField& field, const Options& options) {
  const auto t_start = Clock::now();
  check_options(options);
  format::validate(field, "angle field");
  Result res;
  Report& rep = res.report;
  const int nv = static_cast<int>(field.n_vertices);

  auto t = Clock::now();
  const Compact c = compact_vertices(field.tets, nv);
  const int n = static_cast<int>(c.original.size());
  rep.n_isolated_vertices = nv - n;
  const angles::Topology topo = angles::build_topology(c.T, n);
  int n_comp = 0;
  const std::vector<int> comp = tet_components(topo, n_comp);
  rep.seconds.topology = since(t);

  t = Clock::now();
  const LocalConstructions local = local_constructions(field.angles);
  rep.n_clamped = local.n_clamped;
  rep.n_angle_layouts = local.n_angle_layout;
  rep.seconds.local = since(t);

  std::vector<char> fixed(n, 0);
  Coordinates x = Coordinates::Zero(n, 3);
  if (options.use_fixed_vertices)
    for (const auto& f : field.fixed_vertices)
      if (c.id[f.vertex] >= 0) {
        fixed[c.id[f.vertex]] = 1;
        x.row(c.id[f.vertex]) = f.position.transpose();
      }
  const bool use_fixed = options.use_fixed_vertices && !field.fixed_vertices.empty();
  std::vector<LabelledFace> labels;
  const bool linear = use_fixed || options.method == Method::spectral;  // a method with a linear system
  if (options.use_axis_rows && linear) labels = labelled_faces(field, c, topo);
  const bool axis = !labels.empty();
  rep.mode = use_fixed ? "fixed" : (options.method == Method::greedy ? "greedy" : "spectral");
  if (!use_fixed && n_comp > 1)
    throw InvalidInput(fmt::format("reconstruct: the mesh has {} face-connected components; {} reconstruction needs one "
                                   "(reconstruct them separately, or fix vertices in each)",
                                   n_comp, rep.mode));

  // The normal matrices: A^T A shared by x, y, z, or one per axis with the rows of Sec. 5.1.
  std::vector<SparseMatrix> normal;
  if (linear) {
    t = Clock::now();
    Relations rel = barycentric_relations(c.T, n, topo.interior_faces, local);
    rep.n_relations = rel.n_rows;
    if (axis) {
      const auto rows = axis_rows(labels, n, options.axis_weight);
      rep.n_axis_rows = 3 * static_cast<int>(labels.size());
      for (int a = 0; a < 3; ++a) normal.push_back(rel.normal + rows[a]);
    } else {
      normal.push_back(std::move(rel.normal));
    }
    rep.seconds.relations = since(t);
  }

  if (use_fixed) {
    check_fixed_pin(comp, n_comp, c, fixed, x);
    t = Clock::now();
    solve_with_fixed(normal, fixed, x);
    rep.seconds.factor = since(t);
  } else if (n > 0) {
    t = Clock::now();
    x = greedy_layout(c.T, n, topo, local);
    rep.seconds.placement = since(t);
    if (options.method == Method::spectral) {
      const AffineRemoval removal(c.T, local, &labels);
      SpectralOutcome out =
          spectral_solve(normal, std::move(x), removal, {options.mu, options.epsilon, options.max_iterations});
      x = std::move(out.x);
      rep.iterations = out.iterations;
      rep.converged = out.converged;
      rep.residual = out.residual;
      rep.seconds.factor = out.factor_seconds;
      rep.seconds.iterations = out.iteration_seconds;
    }
  }

  // Placement, then back to the original numbering.
  t = Clock::now();
  res.V = place(field, c, options, /*move=*/!use_fixed, /*rotate=*/!axis, x, rep);
  rep.seconds.placement += since(t);

  t = Clock::now();
  if (!res.V.allFinite()) throw SolverError("reconstruct: the reconstructed positions are not finite");
  rep.n_inverted_before_untangle = angles::tet_quality(res.V, field.tets).n_inverted;
  if (options.untangle) untangle_result(field, res.V, rep);
  if (options.snap_patches && axis && !use_fixed && n > 0) snap_result(normal, labels, c, field, options.untangle, res.V, rep);
  const angles::TetQuality q = angles::tet_quality(res.V, field.tets);
  rep.n_inverted = q.n_inverted;
  rep.n_degenerate = q.n_degenerate;
  angle_errors(field, res.V, rep);
  rep.seconds.quality = since(t);
  rep.seconds.total = since(t_start);
  return res;
}

} // namespace dihedra::reconstruct

namespace dihedra::reconstruct {

std::optional<Positions> positions_for_flattening(const format::AngleField& field) {
  try {
    Options o;
    o.fit_source = false;  // flatten works up to a similarity: placement is wasted work
    return reconstruct(field, o).V;
  } catch (const Error&) {
    return std::nullopt;  // "no immersion yet", not a failure of the caller
  }
}

} // namespace dihedra::reconstruct
