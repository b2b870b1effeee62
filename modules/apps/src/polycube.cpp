// SPDX-License-Identifier: GPL-3.0-or-later
// Polycube set-up (Sec. 5.1): labels, their cleanup, the combinatorial corrections (edge splits)
// and the geometric constraints (boundary edge sums).
#include <dihedra/apps/polycube.hpp>

#include "polycube_checks.hpp"
#include "polycube_deformation.hpp"
#include "polycube_sphere.hpp"
#include "polycube_snap.hpp"

#include <dihedra/angles/dihedral.hpp>
#include <dihedra/angles/topology.hpp>
#include <dihedra/core/errors.hpp>
#include <dihedra/core/local_edges.hpp>
#include <dihedra/core/union_find.hpp>

#include <Eigen/Geometry>
#include <fmt/core.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <map>
#include <numbers>
#include <unordered_map>

namespace dihedra::apps {

namespace {
constexpr double kPi = std::numbers::pi;
using Key3 = std::array<int, 3>;
using Key2 = std::pair<int, int>;

Key3 key3(int a, int b, int c) {
  Key3 k{a, b, c};
  std::sort(k.begin(), k.end());
  return k;
}
Key2 key2(int a, int b) { return {std::min(a, b), std::max(a, b)}; }
using detail::axis_of;
bool opposite(int a, int b) { return a != b && axis_of(a) == axis_of(b); }

// The boundary surface of T: outward triangles, their neighbours across edges, vertex fans.
struct Surface {
  TriIndices F;
  std::vector<std::array<int, 3>> adj;  ///< face across edge k = (F(f,k), F(f,k+1))
  std::vector<std::vector<int>> vfaces;  ///< faces at each vertex
};

Surface build_surface(const TetIndices& T, int n_vertices) {
  Surface s;
  s.F = boundary_faces(T);
  const int nf = static_cast<int>(s.F.rows());
  s.adj.assign(nf, {-1, -1, -1});
  s.vfaces.assign(n_vertices, {});
  std::unordered_map<long long, std::pair<int, int>> first;  // directed edge a->b -> (face, k)
  first.reserve(static_cast<std::size_t>(3 * nf));
  const auto code = [n_vertices](int a, int b) { return static_cast<long long>(a) * n_vertices + b; };
  for (int f = 0; f < nf; ++f)
    for (int k = 0; k < 3; ++k) {
      const int a = s.F(f, k), b = s.F(f, (k + 1) % 3);
      s.vfaces[a].push_back(f);
      if (!first.emplace(code(a, b), std::pair{f, k}).second)
        throw InvalidInput(fmt::format("polycube: the boundary is not a manifold surface: edge {}-{} is in more than two "
                                       "boundary triangles or they are not consistently oriented", a, b));
    }
  for (int f = 0; f < nf; ++f)
    for (int k = 0; k < 3; ++k) {
      const int a = s.F(f, k), b = s.F(f, (k + 1) % 3);
      const auto it = first.find(code(b, a));
      if (it == first.end())
        throw InvalidInput(fmt::format("polycube: the boundary is not a closed manifold surface: boundary edge {}-{} "
                                       "has one boundary triangle", a, b));
      s.adj[f][k] = it->second.first;
    }
  return s;
}

int corner_of(const TriIndices& F, int f, int v) {
  for (int k = 0; k < 3; ++k)
    if (F(f, k) == v) return k;
  return -1;
}

// Connected components of equally labelled faces (through edges).
struct Patches {
  std::vector<int> of_face, label, size;
  int count() const { return static_cast<int>(label.size()); }
};

Patches find_patches(const Surface& s, const std::vector<int>& lab) {
  Patches p;
  const int nf = static_cast<int>(lab.size());
  p.of_face.assign(nf, -1);
  std::vector<int> stack;
  for (int f0 = 0; f0 < nf; ++f0) {
    if (p.of_face[f0] >= 0) continue;
    const int id = p.count();
    p.label.push_back(lab[f0]);
    p.size.push_back(0);
    p.of_face[f0] = id;
    stack.assign(1, f0);
    while (!stack.empty()) {
      const int f = stack.back();
      stack.pop_back();
      ++p.size[id];
      for (const int g : s.adj[f])
        if (p.of_face[g] < 0 && lab[g] == lab[f0]) {
          p.of_face[g] = id;
          stack.push_back(g);
        }
    }
  }
  return p;
}

// Sorted patch ids of the faces at each vertex.
std::vector<std::vector<int>> vertex_patches(const Surface& s, const Patches& p) {
  std::vector<std::vector<int>> vp(s.vfaces.size());
  for (std::size_t v = 0; v < s.vfaces.size(); ++v) {
    for (const int f : s.vfaces[v]) vp[v].push_back(p.of_face[f]);
    std::sort(vp[v].begin(), vp[v].end());
    vp[v].erase(std::unique(vp[v].begin(), vp[v].end()), vp[v].end());
  }
  return vp;
}

std::vector<int> intersect(const std::vector<int>& a, const std::vector<int>& b) {
  std::vector<int> out;
  std::set_intersection(a.begin(), a.end(), b.begin(), b.end(), std::back_inserter(out));
  return out;
}

// Does `patches` hold two patches on different axes (its vertices lie on their common line)?
bool spans_two_axes(const std::vector<int>& patches, const Patches& p) {
  for (std::size_t i = 0; i < patches.size(); ++i)
    for (std::size_t j = i + 1; j < patches.size(); ++j)
      if (axis_of(p.label[patches[i]]) != axis_of(p.label[patches[j]])) return true;
  return false;
}
bool spans_three_axes(const std::vector<int>& patches, const Patches& p) {
  std::array<int, 3> seen{};
  for (const int q : patches) seen[axis_of(p.label[q])] = 1;
  return seen[0] + seen[1] + seen[2] == 3;
}

std::vector<Eigen::Vector3d> face_normals(const Surface& s, const Positions& V) {  // 2 x area, outward
  std::vector<Eigen::Vector3d> n(static_cast<std::size_t>(s.F.rows()));
  for (Eigen::Index f = 0; f < s.F.rows(); ++f) {
    const Eigen::Vector3d p0 = V.row(s.F(f, 0)).transpose();
    n[f] = (V.row(s.F(f, 1)).transpose() - p0).cross(V.row(s.F(f, 2)).transpose() - p0);
  }
  return n;
}

int nearest_axis(const Eigen::Vector3d& n) {
  int best = 0;
  double score = -std::numeric_limits<double>::infinity();
  for (int l = 0; l < 6; ++l)
    if (const double d = n.dot(format::axis_of_label(l)); d > score) {
      score = d;
      best = l;
    }
  return best;
}

// Among `candidates`, the label that fits the normals of `faces` best (largest sum of n . axis).
int best_label(const std::vector<int>& faces, const std::vector<int>& candidates, const std::vector<Eigen::Vector3d>& N) {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (const int f : faces) sum += N[f];
  int best = candidates.front();
  double score = -std::numeric_limits<double>::infinity();
  for (const int l : candidates)
    if (const double d = sum.dot(format::axis_of_label(l)); d > score) {
      score = d;
      best = l;
    }
  return best;
}

// The faces around v in order (next face across edge (v, next vertex)).
std::vector<int> fan(const Surface& s, int v) {
  std::vector<int> ring;
  if (s.vfaces[v].empty()) return ring;
  const int f0 = s.vfaces[v].front();
  int f = f0;
  do {
    ring.push_back(f);
    f = s.adj[f][corner_of(s.F, f, v)];
  } while (f != f0 && ring.size() <= s.vfaces[v].size());
  return ring;
}

// Convexity of every patch-boundary edge, as (face, k) -> the score of its chain: > 0 convex
// (the surface turns outward from one patch to the other), < 0 concave, 0 inside a patch. A
// chain is a connected run of the edges between one pair of patches; its score sums, over its
// edges, seen from both sides, how far the centroid of the face across lies below the axis
// plane of the face. Per chain, not per pair: two patches may meet along two separate chains
// that turn differently, and on a polycube each is a segment of its own (one score per pair
// forced one of them against its turn).
using EdgeTurns = std::vector<std::array<double, 3>>;
EdgeTurns chain_turns(const Surface& s, const Positions& V, const std::vector<int>& lab, const Patches& P) {
  const int nf = static_cast<int>(lab.size());
  std::vector<Eigen::Vector3d> c(static_cast<std::size_t>(nf));
  for (int f = 0; f < nf; ++f) c[f] = (V.row(s.F(f, 0)) + V.row(s.F(f, 1)) + V.row(s.F(f, 2))).transpose() / 3;
  // The boundary edges, each once (from its face of the smaller id), their id at both of their
  // (face, k), and per vertex its edges.
  std::vector<std::pair<int, int>> edges;
  std::vector<std::array<int, 3>> id_at(static_cast<std::size_t>(nf), {-1, -1, -1});
  std::unordered_map<int, std::vector<int>> at_vertex;
  for (int f = 0; f < nf; ++f)
    for (int k = 0; k < 3; ++k) {
      const int g = s.adj[f][k];
      if (g < f || P.of_face[g] == P.of_face[f]) continue;
      const int id = static_cast<int>(edges.size());
      const int a = s.F(f, k), b = s.F(f, (k + 1) % 3);
      edges.push_back({f, k});
      id_at[f][k] = id;
      for (int j = 0; j < 3; ++j)
        if (key2(s.F(g, j), s.F(g, (j + 1) % 3)) == key2(a, b)) id_at[g][j] = id;
      at_vertex[a].push_back(id);
      at_vertex[b].push_back(id);
    }
  const auto pair_of = [&](int id) {
    const auto [f, k] = edges[static_cast<std::size_t>(id)];
    return key2(P.of_face[f], P.of_face[s.adj[f][k]]);
  };
  UnionFind chains(static_cast<int>(edges.size()));
  for (const auto& [v, ids] : at_vertex)
    for (std::size_t i = 0; i < ids.size(); ++i)
      for (std::size_t j = i + 1; j < ids.size(); ++j)
        if (pair_of(ids[i]) == pair_of(ids[j])) chains.unite(ids[i], ids[j]);
  std::vector<double> score(edges.size(), 0.0);
  for (int id = 0; id < static_cast<int>(edges.size()); ++id) {
    const auto [f, k] = edges[static_cast<std::size_t>(id)];
    const int g = s.adj[f][k];
    score[chains.find(id)] -= (c[g] - c[f]).dot(format::axis_of_label(lab[f])) + (c[f] - c[g]).dot(format::axis_of_label(lab[g]));
  }
  EdgeTurns turn(static_cast<std::size_t>(nf), {0.0, 0.0, 0.0});
  for (int f = 0; f < nf; ++f)
    for (int k = 0; k < 3; ++k)
      if (id_at[f][k] >= 0) turn[f][k] = score[chains.find(id_at[f][k])];
  return turn;
}

// The boundary loops of every patch, as sides in walking order.
std::vector<detail::PatchBoundary> patch_boundaries(const Surface& s, const std::vector<int>& lab, const Patches& P,
                                                    const EdgeTurns& turn) {
  const int nf = static_cast<int>(lab.size());
  std::vector<detail::PatchBoundary> out(P.count());
  // Boundary half-edges of each patch: (face, k) with the face across in another patch.
  std::vector<std::vector<std::pair<int, int>>> half(P.count());
  for (int f = 0; f < nf; ++f)
    for (int k = 0; k < 3; ++k)
      if (P.of_face[s.adj[f][k]] != P.of_face[f]) half[P.of_face[f]].push_back({f, k});
  for (int p = 0; p < P.count(); ++p) {
    std::unordered_map<int, std::vector<int>> from;  // start vertex -> indices into half[p]
    for (int i = 0; i < static_cast<int>(half[p].size()); ++i) from[s.F(half[p][i].first, half[p][i].second)].push_back(i);
    std::vector<char> used(half[p].size(), 0);
    const Eigen::Vector3d np = format::axis_of_label(P.label[p]);
    const auto neighbour = [&](int i) { return P.of_face[s.adj[half[p][i].first][half[p][i].second]]; };
    for (int i0 = 0; i0 < static_cast<int>(half[p].size()); ++i0) {
      if (used[i0]) continue;
      std::vector<detail::Side> loop;
      for (int i = i0; !used[i];) {
        used[i] = 1;
        const int q = neighbour(i);
        const auto [f, k] = half[p][i];
        if (loop.empty() || loop.back().neighbour != q) {
          const Eigen::Vector3d t = np.cross(format::axis_of_label(P.label[q]));
          loop.push_back({q, turn[f][k] >= 0 ? t : Eigen::Vector3d(-t)});
        }
        int next = -1;
        for (const int j : from[s.F(f, (k + 1) % 3)])
          if (!used[j] || j == i0) { next = j; break; }
        if (next < 0) { out[p].broken = true; break; }
        i = next;
      }
      // The walk may have started inside a side: its two ends are one side.
      if (loop.size() > 1 && loop.front().neighbour == loop.back().neighbour) loop.pop_back();
      out[p].loops.push_back(std::move(loop));
    }
  }
  return out;
}

// Smoothing of the nearest-axis labels before the cleanup (automatic labels only; the paper
// takes labels as input, Sec. 5.1): iterated conditional modes on the energy
//   sum_f (1 - n_f . axis(l_f)) + weight * sum_{edges e, labels differ} |e| / mean |e|,
// with each edge between opposite labels counted 4 times over, the compactness term of
// graph-cut polycube labellings (e.g. PolyCut, Livesu et al. 2013). It removes the teeth and
// islands that the noise of an organic surface gives the nearest axis; returns the relabellings.
int smooth_labels(const Surface& s, const Positions& V, std::vector<int>& lab, double weight, int max_sweeps) {
  const int nf = static_cast<int>(lab.size());
  if (weight <= 0) return 0;
  const auto N = face_normals(s, V);
  std::vector<std::array<double, 3>> len(nf);
  double mean = 0;
  for (int f = 0; f < nf; ++f)
    for (int k = 0; k < 3; ++k) {
      len[f][k] = (V.row(s.F(f, k)) - V.row(s.F(f, (k + 1) % 3))).norm();
      mean += len[f][k] / (3.0 * nf);
    }
  int total = 0;
  for (int sweep = 0; sweep < max_sweeps; ++sweep) {
    int changed = 0;
    for (int f = 0; f < nf; ++f) {
      const Eigen::Vector3d n = N[f].normalized();
      int best = lab[f];
      double best_cost = std::numeric_limits<double>::infinity();
      for (int l = 0; l < 6; ++l) {
        double cost = 1 - n.dot(format::axis_of_label(l));
        for (int k = 0; k < 3; ++k) {
          const int g = lab[s.adj[f][k]];
          if (g != l) cost += weight * len[f][k] / mean * (opposite(g, l) ? 4 : 1);
        }
        if (cost < best_cost - 1e-12) {
          best_cost = cost;
          best = l;
        }
      }
      if (best != lab[f]) {
        lab[f] = best;
        ++changed;
      }
    }
    total += changed;
    if (!changed) break;
  }
  return total;
}

/// Label cleanup; returns the number of face relabellings.
int cleanup(const Surface& s, const Positions& V, std::vector<int>& lab, const PolycubeOptions& o) {
  const int nf = static_cast<int>(lab.size());
  const auto N = face_normals(s, V);
  // Never more than a 24th of the boundary (a cube's face split in four): tiny meshes keep their patches.
  const int min_size = std::min(std::max(o.min_patch_triangles, static_cast<int>(std::ceil(o.min_patch_fraction * nf))), nf / 24);
  int total = 0;
  std::vector<int> moves(nf, 0), merges(nf, 0);  // rule-1 and rule-2 relabellings of each face
  for (int round = 0; round < o.max_cleanup_rounds; ++round) {
    int changed = 0;
    const Patches P = find_patches(s, lab);
    const auto vp = vertex_patches(s, P);
    // 1. A face whose three vertices all lie on another patch of another axis is degenerate
    //    (teeth of a staircase boundary): it joins that patch.
    //    One face at a time (its vertex neighbourhood waits for the next round), and a face at
    //    most three times, so that two faces cannot swap labels forever.
    std::vector<char> waiting(nf, 0);
    for (int f = 0; f < nf; ++f) {
      if (waiting[f] || moves[f] >= 3) continue;
      auto common = intersect(intersect(vp[s.F(f, 0)], vp[s.F(f, 1)]), vp[s.F(f, 2)]);
      std::vector<int> cand;
      for (const int q : common)
        if (axis_of(P.label[q]) != axis_of(lab[f])) cand.push_back(P.label[q]);
      if (cand.empty()) continue;
      lab[f] = best_label({f}, cand, N);
      ++moves[f];
      ++changed;
      for (int k = 0; k < 3; ++k)
        for (const int g : s.vfaces[s.F(f, k)]) waiting[g] = 1;
    }
    if (changed) {
      total += changed;
      continue;
    }
    // 2. Patches that are too small, touch an opposite label along an edge, or have fewer than
    //    four neighbouring patches (an axis-aligned polygon has at least four sides).
    std::vector<std::vector<int>> nb(P.count());
    std::vector<char> touches_opposite(P.count(), 0);
    std::vector<std::vector<int>> faces_of(P.count());
    for (int f = 0; f < nf; ++f) {
      faces_of[P.of_face[f]].push_back(f);
      for (const int g : s.adj[f])
        if (P.of_face[g] != P.of_face[f]) {
          nb[P.of_face[f]].push_back(P.of_face[g]);
          if (opposite(lab[f], lab[g])) touches_opposite[P.of_face[f]] = 1;
        }
    }
    for (auto& n : nb) {
      std::sort(n.begin(), n.end());
      n.erase(std::unique(n.begin(), n.end()), n.end());
    }
    const auto turning = detail::bad_turning(P.label, patch_boundaries(s, lab, P, chain_turns(s, V, lab, P)));
    std::vector<int> bad;
    for (int q = 0; q < P.count(); ++q)
      if (P.size[q] < min_size || touches_opposite[q] || nb[q].size() < 4 || turning[q]) bad.push_back(q);
    std::sort(bad.begin(), bad.end(), [&](int a, int b) { return P.size[a] != P.size[b] ? P.size[a] < P.size[b] : a < b; });
    std::vector<char> locked(P.count(), 0);
    for (const int q : bad) {
      if (locked[q] || nb[q].empty()) continue;
      // A patch whose faces already moved often is left alone (merges can cycle).
      int most = 0;
      for (const int f : faces_of[q]) most = std::max(most, merges[f]);
      if (most >= 4) continue;
      // A neighbour's label that is opposite to no other neighbour, else any such label, else
      // any neighbour's label.
      std::array<int, 6> around{};
      for (const int r : nb[q]) around[P.label[r]] = 1;
      std::vector<int> cand, fallback, any;
      for (int l = 0; l < 6; ++l) {
        if (l == P.label[q]) continue;
        if (around[l]) any.push_back(l);
        if (around[l ^ 1]) continue;
        (around[l] ? cand : fallback).push_back(l);
      }
      if (cand.empty()) cand = !fallback.empty() ? fallback : any;
      if (cand.empty()) continue;
      const int l = best_label(faces_of[q], cand, N);
      for (const int f : faces_of[q]) {
        lab[f] = l;
        ++merges[f];
      }
      changed += P.size[q];
      locked[q] = 1;
      for (const int r : nb[q]) locked[r] = 1;
    }
    if (changed) {
      total += changed;
      continue;
    }
    // 3. Vertices that see one patch twice (a pinch) or two opposite labels: the smallest
    //    offending run of faces around the vertex joins a neighbouring run.
    std::vector<char> touched(nf, 0);
    for (int v = 0; v < static_cast<int>(s.vfaces.size()); ++v) {
      if (vp[v].size() < 2) continue;
      const auto ring = fan(s, v);
      const int m = static_cast<int>(ring.size());
      int start = 0;  // a run boundary, so runs do not wrap
      while (start < m && P.of_face[ring[start]] == P.of_face[ring[(start + m - 1) % m]]) ++start;
      if (start == m) continue;
      std::vector<std::vector<int>> runs;
      for (int i = 0; i < m; ++i) {
        const int f = ring[(start + i) % m];
        if (i == 0 || P.of_face[f] != P.of_face[runs.back().back()]) runs.emplace_back();
        runs.back().push_back(f);
      }
      std::map<int, int> count;
      std::array<int, 6> has{};
      for (const auto& r : runs) {
        ++count[P.of_face[r.front()]];
        has[lab[r.front()]] = 1;
      }
      int worst = -1;
      for (int r = 0; r < static_cast<int>(runs.size()); ++r) {
        const int l = lab[runs[r].front()];
        const bool offending = count[P.of_face[runs[r].front()]] > 1 || has[l ^ 1];
        if (offending && (worst < 0 || runs[r].size() < runs[worst].size())) worst = r;
      }
      if (worst < 0) continue;
      bool free = true;
      for (const int f : runs[worst]) free = free && !touched[f];
      if (!free) continue;
      const int nr = static_cast<int>(runs.size());
      const int before = lab[runs[(worst + nr - 1) % nr].front()], after = lab[runs[(worst + 1) % nr].front()];
      std::vector<int> cand;
      const int own = lab[runs[worst].front()];
      for (const int l : {before, after})
        if (l != own && !opposite(l, own)) cand.push_back(l);
      if (cand.empty()) cand = {before};
      const int l = best_label(runs[worst], cand, N);
      for (const int f : runs[worst]) {
        lab[f] = l;
        touched[f] = 1;
      }
      changed += static_cast<int>(runs[worst].size());
    }
    total += changed;
    if (!changed) break;
  }
  // Whatever the rounds left: no face next to an opposite label (the field would be refused).
  for (bool again = true; again;) {
    again = false;
    for (int f = 0; f < nf; ++f) {
      std::array<int, 6> around{};
      bool clash = false;
      for (const int g : s.adj[f]) {
        around[lab[g]] = 1;
        clash = clash || opposite(lab[f], lab[g]);
      }
      if (!clash) continue;
      std::vector<int> cand;
      for (int l = 0; l < 6; ++l)
        if (!around[l ^ 1]) cand.push_back(l);
      lab[f] = best_label({f}, cand, N);
      ++total;
      again = true;
    }
  }
  return total;
}

// The signed bending of the surface at edge k of face f, from f to the face across: > 0 where
// the solid is convex there (the sum of its tets' dihedral angles at the edge is pi minus it).
double bending(const Surface& s, const std::vector<Eigen::Vector3d>& N, const Positions& V, int f, int k) {
  const int g = s.adj[f][k];
  const Eigen::Vector3d e = (V.row(s.F(f, (k + 1) % 3)) - V.row(s.F(f, k))).transpose();
  return std::atan2(N[f].cross(N[g]).dot(e.normalized()), N[f].dot(N[g]));
}

// Patch-boundary edges that turn against their chain's convexity: a run of the common boundary
// of two patches that is concave where the chain is convex, or the reverse, by more than 0.25 rad
// (the margin of detail::turn_conflicts). No polycube switches convexity along the line of two
// patches without a third patch there, so flattening cannot meet those edge sums (horse_libigl:
// where it stopped, at 0.15 rad, were the two such edges). As (face, k), each edge once.
constexpr double kConflictMargin = 0.25;  // rad, as detail::turn_conflicts
std::vector<std::pair<int, int>> conflicting_edges(const Surface& s, const std::vector<Eigen::Vector3d>& unit_normals,
                                                   const Positions& V, const std::vector<int>& lab, const Patches& P) {
  const auto turn = chain_turns(s, V, lab, P);
  std::vector<std::pair<int, int>> out;
  for (int f = 0; f < static_cast<int>(lab.size()); ++f)
    for (int k = 0; k < 3; ++k) {
      const int g = s.adj[f][k];
      if (g < f || P.of_face[g] == P.of_face[f]) continue;
      const bool convex = turn[f][k] >= 0;
      const double b = bending(s, unit_normals, V, f, k);
      if (convex ? b < -kConflictMargin : b > kConflictMargin) out.push_back({f, k});
    }
  return out;
}

std::vector<Eigen::Vector3d> unit_face_normals(const Surface& s, const Positions& V) {
  auto N = face_normals(s, V);
  for (auto& n : N) n.normalize();
  return N;
}

// One face of each conflicting edge joins the other's patch, the one whose normal fits the other
// label better: the edge becomes a bend inside a patch, which flattening can unfold. With `fans`,
// so do the faces of its patch around its third vertex: a lone face is a tooth of its old patch
// when that vertex lies on the old patch only (the cleanup moves it back). A face next to the
// opposite of the label it would take stays. Returns the relabellings.
int absorb_turn_conflicts(const Surface& s, const Positions& V, std::vector<int>& lab, bool fans) {
  const auto N = unit_face_normals(s, V);
  std::vector<char> touched(lab.size(), 0);
  const auto may_take = [&](const std::vector<int>& faces, int l) {
    for (const int f : faces) {
      if (touched[f]) return false;
      for (const int h : s.adj[f])
        if (opposite(lab[h], l)) return false;
    }
    return true;
  };
  // The faces that move with f, which gives up its edge towards face `across`.
  const auto group = [&](int f, int across) {
    std::vector<int> faces{f};
    if (!fans) return faces;
    int k = 0;
    while (s.adj[f][k] != across) ++k;
    for (const int h : s.vfaces[s.F(f, (k + 2) % 3)])
      if (h != f && lab[h] == lab[f]) faces.push_back(h);
    return faces;
  };
  int changed = 0;
  for (const auto& [f, k] : conflicting_edges(s, N, V, lab, find_patches(s, lab))) {
    const int g = s.adj[f][k];
    const bool f_first = N[f].dot(format::axis_of_label(lab[g])) >= N[g].dot(format::axis_of_label(lab[f]));
    const int first = f_first ? f : g, second = f_first ? g : f;
    for (const auto& [moved, to] : {std::pair{first, second}, std::pair{second, first}}) {
      const auto faces = group(moved, to);
      const int l = lab[to];
      if (!may_take(faces, l)) continue;
      for (const int h : faces) {
        lab[h] = l;
        touched[h] = 1;
      }
      changed += static_cast<int>(faces.size());
      break;
    }
  }
  return changed;
}

// Largest extent of a patch along its axis over the bounding-box diagonal of V: 0 when every
// patch lies in a plane normal to its axis, as on a polycube.
double patch_plane_gap(const Surface& s, const Patches& P, const Positions& V) {
  std::vector<double> lo(P.count(), std::numeric_limits<double>::infinity()), hi(P.count(), -std::numeric_limits<double>::infinity());
  for (Eigen::Index f = 0; f < s.F.rows(); ++f) {
    const int p = P.of_face[f], axis = axis_of(P.label[p]);
    for (int k = 0; k < 3; ++k) {
      lo[p] = std::min(lo[p], V(s.F(f, k), axis));
      hi[p] = std::max(hi[p], V(s.F(f, k), axis));
    }
  }
  double gap = 0;
  for (int p = 0; p < P.count(); ++p) gap = std::max(gap, hi[p] - lo[p]);
  const double diagonal = (V.colwise().maxCoeff() - V.colwise().minCoeff()).norm();
  return diagonal > 0 ? gap / diagonal : 0;
}

// Boundary edge sums from the labels: pi inside a patch, pi/2 or 3 pi/2 between two patches,
// convex or concave as the source surface turns between them (summed over their common edges).
std::map<Key2, double> boundary_edge_sums(const Surface& s, const Positions& V, const std::vector<int>& lab,
                                          const Patches& P, PolycubeReport* report) {
  for (int f = 0; f < static_cast<int>(lab.size()); ++f)
    for (int k = 0; k < 3; ++k) {
      const int g = s.adj[f][k];
      if (opposite(lab[f], lab[g]))
        throw InvalidInput(fmt::format("polycube: boundary triangles {} {} {} ({}) and {} {} {} ({}) share an edge but have "
                                       "opposite labels: no polycube realizes them", s.F(f, 0), s.F(f, 1), s.F(f, 2),
                                       format::axis_label_name(lab[f]), s.F(g, 0), s.F(g, 1), s.F(g, 2), format::axis_label_name(lab[g])));
    }
  auto turn = chain_turns(s, V, lab, P);
  std::map<Key2, double> sums;
  for (int f = 0; f < static_cast<int>(lab.size()); ++f)
    for (int k = 0; k < 3; ++k) {
      const int a = s.F(f, k), b = s.F(f, (k + 1) % 3), g = s.adj[f][k];
      if (a > b) continue;  // each edge once
      double value = kPi;
      if (P.of_face[g] != P.of_face[f]) value = turn[f][k] >= 0 ? kPi / 2 : 3 * kPi / 2;
      sums[key2(a, b)] = value;
      if (report) {
        if (value == kPi) ++report->n_flat_edges;
        else if (value < kPi) ++report->n_convex_edges;
        else ++report->n_concave_edges;
      }
    }
  return sums;
}

// Midpoint splits of edges on a growing mesh, carrying the boundary labels and the prescribed
// sums of interior edges to the halves. `shape` is split alongside V: the geometry the labels
// and convexity are read from (V itself, or a deformation of it; a piecewise linear map takes
// midpoints to midpoints, so both stay one map).
struct Splitter {
  std::vector<Eigen::Vector3d> V, shape;
  std::vector<Eigen::Vector4i> T;
  std::vector<std::vector<int>> incident;  // vertex -> tets
  std::map<Key3, int> labels;
  std::map<Key2, double> interior_sums;
  int n_splits = 0;

  Splitter(const Positions& P, const Positions& geometry, const TetIndices& tets) : V(rows(P)), shape(rows(geometry)) {
    T.resize(static_cast<std::size_t>(tets.rows()));
    incident.assign(V.size(), {});
    for (Eigen::Index t = 0; t < tets.rows(); ++t) {
      T[t] = tets.row(t).transpose();
      for (int k = 0; k < 4; ++k) incident[T[t][k]].push_back(static_cast<int>(t));
    }
  }
  TetIndices tets() const {
    TetIndices out(static_cast<Eigen::Index>(T.size()), 4);
    for (std::size_t t = 0; t < T.size(); ++t) out.row(static_cast<Eigen::Index>(t)) = T[t].transpose();
    return out;
  }
  Positions positions() const { return matrix(V); }
  Positions shape_positions() const { return matrix(shape); }
  static std::vector<Eigen::Vector3d> rows(const Positions& P) {
    std::vector<Eigen::Vector3d> out(static_cast<std::size_t>(P.rows()));
    for (Eigen::Index v = 0; v < P.rows(); ++v) out[v] = P.row(v).transpose();
    return out;
  }
  static Positions matrix(const std::vector<Eigen::Vector3d>& rows) {
    Positions out(static_cast<Eigen::Index>(rows.size()), 3);
    for (std::size_t v = 0; v < rows.size(); ++v) out.row(static_cast<Eigen::Index>(v)) = rows[v].transpose();
    return out;
  }
  static bool has(const Eigen::Vector4i& t, int v) { return t[0] == v || t[1] == v || t[2] == v || t[3] == v; }
  static void replace(Eigen::Vector4i& t, int from, int to) {
    for (int k = 0; k < 4; ++k)
      if (t[k] == from) t[k] = to;
  }

  /// Split edge (u, v) at its midpoint; false when the edge no longer exists.
  bool split(int u, int v) {
    std::vector<int> around;
    for (const int t : incident[u])
      if (has(T[t], v)) around.push_back(t);
    if (around.empty()) return false;
    const int w = static_cast<int>(V.size());
    V.push_back((V[u] + V[v]) / 2);
    shape.push_back((shape[u] + shape[v]) / 2);
    incident.emplace_back();
    for (const int t : around) {
      // Labelled boundary faces of t on the edge: (u, v, c) -> (u, w, c), (w, v, c).
      for (int k = 0; k < 4; ++k) {
        const int c = T[t][k];
        if (c == u || c == v) continue;
        const auto it = labels.find(key3(u, v, c));
        if (it == labels.end()) continue;
        const int l = it->second;
        labels.erase(it);
        labels[key3(u, w, c)] = l;
        labels[key3(w, v, c)] = l;
      }
      Eigen::Vector4i second = T[t];
      replace(T[t], v, w);  // keeps u: the half at u (orientation kept, w is on the segment)
      replace(second, u, w);
      auto& iv = incident[v];
      iv.erase(std::find(iv.begin(), iv.end(), t));
      incident[w].push_back(t);
      const int t2 = static_cast<int>(T.size());
      T.push_back(second);
      for (int k = 0; k < 4; ++k) incident[second[k]].push_back(t2);
    }
    if (const auto it = interior_sums.find(key2(u, v)); it != interior_sums.end()) {
      const double value = it->second;
      interior_sums.erase(it);
      interior_sums[key2(u, w)] = value;
      interior_sums[key2(w, v)] = value;
    }
    ++n_splits;
    return true;
  }
};

int longest_free_edge(const Splitter& sp, const std::vector<int>& verts, const std::vector<char>& edge_on_boundary,
                      const angles::Topology& topo, std::pair<int, int>& out) {
  double best = -1;
  for (std::size_t i = 0; i < verts.size(); ++i)
    for (std::size_t j = i + 1; j < verts.size(); ++j) {
      const int e = topo.find_edge(verts[i], verts[j]);
      if (e < 0 || edge_on_boundary[e]) continue;
      const double len = (sp.V[verts[i]] - sp.V[verts[j]]).squaredNorm();
      if (len > best) {
        best = len;
        out = {verts[i], verts[j]};
      }
    }
  return best >= 0;
}

// Defects of a labelling that no polycube realizes: patches whose boundary cannot be an
// axis-aligned polygon (turning number, parallel consecutive sides), patches whose heights no
// order admits (height_conflicts), patches with fewer than four neighbours, and fewer than six
// patches in all (a genus-0 polycube has at least a cube's).
int labelling_defects(const Surface& s, const Positions& V, const std::vector<int>& lab) {
  const Patches P = find_patches(s, lab);
  const auto boundaries = patch_boundaries(s, lab, P, chain_turns(s, V, lab, P));
  const auto turning = detail::bad_turning(P.label, boundaries);
  int defects = static_cast<int>(std::count(turning.begin(), turning.end(), 1)) + detail::height_conflicts(P.label, boundaries);
  std::vector<std::vector<int>> nb(P.count());
  for (int f = 0; f < static_cast<int>(lab.size()); ++f)
    for (const int g : s.adj[f])
      if (P.of_face[g] != P.of_face[f]) nb[P.of_face[f]].push_back(P.of_face[g]);
  for (auto& n : nb) {
    std::sort(n.begin(), n.end());
    n.erase(std::unique(n.begin(), n.end()), n.end());
    defects += n.size() < 4;
  }
  return defects + (P.count() < 6 ? 100 : 0);
}

// The frames tried for automatic labels: the polycube's axes are free (a rotated polycube is
// one too), and the nearest-axis labels of an organic surface, cleaned up, are valid in some
// frames and not in others. The identity first, then turns about one axis, then about several.
std::vector<Eigen::Matrix3d> label_frames(int count) {
  std::vector<Eigen::Matrix3d> out{Eigen::Matrix3d::Identity()};
  const auto turn = [](double x, double y, double z) {
    return (Eigen::AngleAxisd(z * kPi / 180, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(y * kPi / 180, Eigen::Vector3d::UnitY()) *
            Eigen::AngleAxisd(x * kPi / 180, Eigen::Vector3d::UnitX())).toRotationMatrix();
  };
  for (const double a : {30.0, 45.0, 15.0, 60.0})
    for (int axis = 0; axis < 3; ++axis) out.push_back(turn(axis == 0 ? a : 0, axis == 1 ? a : 0, axis == 2 ? a : 0));
  for (const double a : {20.0, 35.0, 10.0})
    out.push_back(turn(a, a, a)), out.push_back(turn(a, -a, 2 * a)), out.push_back(turn(-2 * a, a, a));
  out.resize(std::min<std::size_t>(out.size(), static_cast<std::size_t>(std::max(count, 1))));
  return out;
}

// Automatic labels: in each frame (label_frames) and for each smoothing weight (none first), the
// nearest axis of every triangle, smoothed (smooth_labels) and cleaned up (cleanup); the first
// labelling without defects (labelling_defects) is kept, else the one with the fewest.
// How far a labelling is from one that flattening can finish: its defects (labelling_defects)
// first, then (PolycubeOptions::absorb_turn_conflicts) its turn conflicts.
struct LabellingScore {
  int defects = std::numeric_limits<int>::max(), conflicts = 0;
  bool operator<(const LabellingScore& o) const { return defects != o.defects ? defects < o.defects : conflicts < o.conflicts; }
  bool perfect() const { return defects == 0 && conflicts == 0; }
};

LabellingScore score(const Surface& s, const Positions& V, const std::vector<int>& lab, bool count_conflicts) {
  LabellingScore sc{labelling_defects(s, V, lab), 0};
  if (count_conflicts) sc.conflicts = static_cast<int>(conflicting_edges(s, unit_face_normals(s, V), V, lab, find_patches(s, lab)).size());
  return sc;
}

// absorb_turn_conflicts, in rounds with the cleanup after each (a moved face can be a tooth of
// its old patch, which the cleanup moves back, and may put a conflict back). Kept when it scores
// better (no more defects, fewer conflicts); returns the relabellings kept. Keeping the teeth
// instead (the splits cut them) was tried: on bunny_libigl and cowhead_ipc_5k the labelled
// deformation then turned 8-11 patch-boundary edges against their prescription.
int absorb_in_rounds(const Surface& s, const Positions& V, std::vector<int>& lab, LabellingScore& sc, const PolycubeOptions& o,
                     bool allow_fans) {
  const int patches = find_patches(s, lab).count();
  for (const bool fans : {false, true}) {  // single faces first (horse_libigl: 2 conflicts to 0)
    if (fans && !allow_fans) break;
    std::vector<int> trial = lab;
    int relabelled = 0;
    for (int round = 0; round < 10; ++round) {
      const int moved = absorb_turn_conflicts(s, V, trial, fans);
      if (moved == 0) break;
      relabelled += moved + cleanup(s, V, trial, o);
    }
    const LabellingScore after = score(s, V, trial, true);
    // A cascade of merges that leaves few patches is no fix (cowhead_ipc_5k with fans: 30 -> 6).
    if (relabelled == 0 || !(after < sc) || 5 * find_patches(s, trial).count() < 4 * patches) continue;
    lab = std::move(trial);
    sc = after;
    return relabelled;
  }
  return 0;
}

// Automatic labels: in each frame (label_frames) and for each smoothing weight (none first), the
// nearest axis of every triangle, smoothed (smooth_labels) and cleaned up (cleanup), then turn
// conflicts absorbed when asked; the first labelling without defects (labelling_defects) and
// conflicts is kept, else the best (fewest defects, then fewest conflicts).
std::vector<int> automatic_labels(const Surface& s, const Positions& V, const PolycubeOptions& o, PolycubeReport& report) {
  const auto N = face_normals(s, V);
  const int nf = static_cast<int>(s.F.rows());
  std::vector<int> best;
  LabellingScore best_score;
  // Unsmoothed first: where the nearest axes are already defect-free (a sphere), smoothing only
  // moves the patch borders off the surface's own turns, and flattening pays for it (a 37k-tet
  // TetGen icosphere: 59 s unsmoothed, not converged after 185 s smoothed at weight 1).
  std::vector<double> weights{0};
  for (const double w : {o.smoothing, 0.5 * o.smoothing, 2 * o.smoothing})
    if (o.smoothing > 0) weights.push_back(w);
  for (const auto& R : label_frames(o.max_label_frames)) {
    for (const double w : weights) {
      ++report.n_label_tries;
      std::vector<int> lab(nf);
      for (int f = 0; f < nf; ++f) lab[f] = nearest_axis(R.transpose() * N[f]);
      int relabelled = smooth_labels(s, V, lab, w, o.max_smoothing_sweeps);
      relabelled += cleanup(s, V, lab, o);
      LabellingScore sc = score(s, V, lab, o.absorb_turn_conflicts);
      if (sc.conflicts > 0) relabelled += absorb_in_rounds(s, V, lab, sc, o, false);
      if (sc < best_score) {
        best_score = sc;
        best = std::move(lab);
        report.n_relabelled = relabelled;
      }
      if (best_score.perfect()) return best;
    }
  }
  return best;
}

// How much of the labelling's patch boundaries is concave in V: the sum of length x bending over
// the patch-boundary edges where the surface bends inwards. Every edge between two of a cube's
// patches is convex, so the deformation and flattening must turn these over; where they do not,
// the start of flattening keeps turn conflicts (homer_cgal: 4 after the labelled deformation).
double concave_turning(const Surface& s, const std::vector<Eigen::Vector3d>& unit_normals, const Positions& V,
                       const std::vector<int>& lab) {
  double total = 0;
  for (int f = 0; f < static_cast<int>(lab.size()); ++f)
    for (int k = 0; k < 3; ++k) {
      const int g = s.adj[f][k];
      if (g < f || lab[g] == lab[f]) continue;
      const double length = (V.row(s.F(f, (k + 1) % 3)) - V.row(s.F(f, k))).norm();
      total += length * std::max(0.0, -bending(s, unit_normals, V, f, k));
    }
  return total;
}

// One closed boundary surface of genus 0, the sphere's topology (as build_topology counts it:
// one boundary component, boundary Euler characteristic 2): what cube labels need.
bool sphere_boundary(const angles::TopologyReport& topology) {
  return topology.n_boundary_components == 1 && topology.boundary_euler == 2;
}

void require_sphere_topology(const angles::TopologyReport& topology) {
  if (sphere_boundary(topology)) return;
  if (topology.n_boundary_components > 1)
    throw InvalidInput("polycube: cube labels need a connected boundary (this one has several components)");
  if (topology.boundary_euler != 2)
    throw InvalidInput(fmt::format("polycube: cube labels need a genus-0 boundary (this one has genus {}); use the "
                                   "automatic or given labels", topology.genus));
}

// Cube labels (PolycubeOptions::cube_labels): the surface mapped conformally onto the sphere
// (conformal_sphere), each triangle labelled by the cube face whose cone holds its centroid
// there. The six cones cut six disks in a cube's arrangement from the sphere, so the labelling
// is a cube's, all of its patch boundaries convex, for any genus-0 surface; of the frames of
// label_frames, the one whose patch boundaries run least through concave regions of the source
// (concave_turning), then whose labels fit the source normals best (largest sum of n . axis over
// the area vectors). Returns that frame R: the labels are axes of V R (R^T applied to every
// vertex), and `sphere` the sphere positions in it (rows of the surface's vertices; the others
// are 0), the geometry the convexity is read from.
Eigen::Matrix3d cube_labels(const Surface& s, const Positions& V, const PolycubeOptions& o, std::vector<int>& lab,
                            Positions& sphere, PolycubeReport& report) {
  const auto map = detail::conformal_sphere(V, s.F);
  report.sphere_iterations = map.iterations;
  report.sphere_radius_spread = map.radius_spread;
  report.sphere_folded = map.n_folded;
  const auto N = face_normals(s, V);
  const auto unit_normals = unit_face_normals(s, V);
  const int nf = static_cast<int>(s.F.rows());
  std::pair<double, double> best{std::numeric_limits<double>::infinity(), 0};  // (concave turning, -fit)
  Eigen::Matrix3d frame = Eigen::Matrix3d::Identity();
  for (const auto& R : label_frames(o.max_label_frames)) {
    ++report.n_label_tries;
    std::vector<int> trial(nf);
    double fit = 0;
    for (int f = 0; f < nf; ++f) {
      const Eigen::Vector3d centroid = (map.X.row(s.F(f, 0)) + map.X.row(s.F(f, 1)) + map.X.row(s.F(f, 2))).transpose();
      trial[f] = nearest_axis(R.transpose() * centroid);
      fit += (R.transpose() * N[f]).dot(format::axis_of_label(trial[f]));
    }
    const std::pair<double, double> key{concave_turning(s, unit_normals, V, trial), -fit};
    if (key < best) {
      best = key;
      lab = std::move(trial);
      frame = R;
    }
  }
  sphere = map.X * frame;
  report.n_relabelled = cleanup(s, sphere, lab, o);
  return frame;
}

// The state of the split mesh after the combinatorial corrections.
struct SplitMesh {
  angles::Topology topo;
  Surface s;
  std::vector<int> lab;  ///< per face of s
  Patches P;
  std::map<Key2, double> sums;  ///< boundary edge sums
};

// Combinatorial corrections (Sec. 5.1): split until no tet, face or edge is forced to degenerate.
SplitMesh split_until_clean(Splitter& sp, double tb, const PolycubeOptions& options, PolycubeReport& report) {
  SplitMesh m;
  auto& [topo, s, lab, P, sums] = m;
  for (int round = 0;; ++round) {
    const TetIndices T = sp.tets();
    const int nv = static_cast<int>(sp.V.size());
    const Positions V = sp.positions(), shape = sp.shape_positions();
    topo = angles::build_topology(T, nv);
    s = build_surface(T, nv);
    lab.assign(static_cast<std::size_t>(s.F.rows()), 0);
    for (Eigen::Index f = 0; f < s.F.rows(); ++f) lab[f] = sp.labels.at(key3(s.F(f, 0), s.F(f, 1), s.F(f, 2)));
    P = find_patches(s, lab);
    report.n_flat_edges = report.n_convex_edges = report.n_concave_edges = 0;
    sums = boundary_edge_sums(s, shape, lab, P, &report);
    if (round == options.max_split_rounds) break;
    const auto vp = vertex_patches(s, P);
    std::vector<std::pair<int, int>> todo;
    int unresolved = 0;
    std::pair<int, int> e;
    // (a) all four vertices of a tet on one patch (two boundary faces in a patch, ...).
    for (Eigen::Index t = 0; t < T.rows(); ++t) {
      const auto common = intersect(intersect(vp[T(t, 0)], vp[T(t, 1)]), intersect(vp[T(t, 2)], vp[T(t, 3)]));
      if (common.empty()) continue;
      if (longest_free_edge(sp, {T(t, 0), T(t, 1), T(t, 2), T(t, 3)}, topo.edge_on_boundary, topo, e)) {
        todo.push_back(e);
        ++report.n_split_flat_tet;
      } else {
        ++unresolved;
      }
    }
    // (b) an interior face with its three vertices on one line (two patches of two axes), or
    //     touching two singular edges (Sec. 5.1: split the third edge).
    const auto singular = [&](int a, int b) {
      const int id = topo.find_edge(a, b);
      if (topo.edge_on_boundary[id]) return sums.at(key2(a, b)) != kPi;
      const auto it = sp.interior_sums.find(key2(a, b));
      return it != sp.interior_sums.end() && std::abs(it->second - 2 * kPi) > 1e-12;
    };
    for (const auto& face : topo.interior_faces) {
      const auto& f = face.vertices;
      const auto common = intersect(intersect(vp[f[0]], vp[f[1]]), vp[f[2]]);
      const bool on_line = spans_two_axes(common, P);
      int n_singular = 0, free_edge = -1;
      for (int k = 0; k < 3; ++k) {
        if (singular(f[k], f[(k + 1) % 3])) ++n_singular;
        else free_edge = k;
      }
      const bool interior_singular = !sp.interior_sums.empty() && n_singular == 2;
      if (!on_line && !interior_singular) continue;
      if (interior_singular && !on_line) {
        const int a = f[free_edge], b = f[(free_edge + 1) % 3];
        if (!topo.edge_on_boundary[topo.find_edge(a, b)]) {
          todo.push_back({a, b});
          ++report.n_split_line_face;
          continue;
        }
      }
      if (longest_free_edge(sp, {f[0], f[1], f[2]}, topo.edge_on_boundary, topo, e)) {
        todo.push_back(e);
        ++report.n_split_line_face;
      } else {
        ++unresolved;
      }
    }
    // (c) an edge with both ends at one polycube corner (on patches of all three axes).
    for (int id = 0; id < topo.n_edges(); ++id) {
      const auto [a, b] = topo.edges[id];
      if (spans_three_axes(intersect(vp[a], vp[b]), P)) {
        todo.push_back({a, b});
        ++report.n_split_corner_edge;
      }
    }
    // (d) a boundary edge sum above |T_e| (pi - 2 theta_b): split the edge opposite to it in
    //     its tet of largest angle there.
    const DihedralAngles A = angles::dihedral_angles(V, T);
    for (const auto& [k, value] : sums) {
      const int id = topo.find_edge(k.first, k.second);
      const int begin = topo.wheel_offsets[id], end = topo.wheel_offsets[id + 1];
      if (value <= (end - begin) * (kPi - 2 * tb)) continue;
      int best = begin;
      for (int w = begin; w < end; ++w)
        if (A(topo.wheel[w].tet, topo.wheel[w].column) > A(topo.wheel[best].tet, topo.wheel[best].column)) best = w;
      const int t = topo.wheel[best].tet, c = opposite_column(topo.wheel[best].column);
      todo.push_back({T(t, kEdgeVertices[c][0]), T(t, kEdgeVertices[c][1])});
      ++report.n_split_edge_sum;
    }
    // (e) a boundary face with its three vertices on one line (a tooth of a patch boundary that
    //     given labels keep): split its longest edge inside its patch (the new vertex lies on
    //     that patch only); a face without such an edge needs other labels.
    for (Eigen::Index f = 0; f < s.F.rows(); ++f) {
      if (!spans_two_axes(intersect(intersect(vp[s.F(f, 0)], vp[s.F(f, 1)]), vp[s.F(f, 2)]), P)) continue;
      double best = -1;
      for (int k = 0; k < 3; ++k) {
        const int a = s.F(f, k), b = s.F(f, (k + 1) % 3);
        if (P.of_face[s.adj[f][k]] != P.of_face[f]) continue;
        const double len = (sp.V[a] - sp.V[b]).squaredNorm();
        if (len > best) {
          best = len;
          e = {a, b};
        }
      }
      if (best < 0) {
        ++unresolved;
        continue;
      }
      todo.push_back(e);
      ++report.n_split_line_face;
    }
    // (f) an interior edge with both ends on one patch: it would lie in that patch's plane,
    //     with the solid on one side only, so its wheel cannot close to 2 pi unless its tets
    //     flatten (the positions-space steps stall against the domain). Its midpoint is interior.
    for (int id = 0; id < topo.n_edges(); ++id) {
      if (topo.edge_on_boundary[id]) continue;
      const auto [a, b] = topo.edges[id];
      if (intersect(vp[a], vp[b]).empty()) continue;
      todo.push_back({a, b});
      ++report.n_split_patch_chord;
    }
    report.n_unresolved = unresolved;
    if (todo.empty()) break;
    std::sort(todo.begin(), todo.end(), [](auto x, auto y) { return key2(x.first, x.second) < key2(y.first, y.second); });
    for (const auto& [a, b] : todo) sp.split(a, b);
  }
  return m;
}

// The field of the split mesh: tets, source positions, source angles, labels, edge sums and
// theta_b; then VPOS, the start of flattening (the split shape, then the labelled deformation
// from there), its turn conflicts, and with options.deformed_angles its angles as DIHA. VPOS is
// field.positions.
void finish_field(format::AngleField& field, const Splitter& sp, const SplitMesh& m, double tb,
                       const PolycubeOptions& options, PolycubeReport& report) {
  const auto& [topo, s, lab, P, sums] = m;
  report.n_patches = P.count();
  {
    const auto boundaries = patch_boundaries(s, lab, P, chain_turns(s, sp.shape_positions(), lab, P));
    const auto turning = detail::bad_turning(P.label, boundaries);
    report.n_invalid_patches = static_cast<int>(std::count(turning.begin(), turning.end(), 1));
    report.n_height_conflicts = detail::height_conflicts(P.label, boundaries);
  }
  report.genus = topo.report.genus;
  report.injectivity_guaranteed = report.genus == 0;

  // The field: split mesh, angles from the (split) source positions, the constraints.
  field.tets = sp.tets();
  field.positions = sp.positions();
  field.n_vertices = sp.V.size();
  field.angles = angles::dihedral_angles(*field.positions, field.tets);
  field.face_labels.clear();
  for (Eigen::Index f = 0; f < s.F.rows(); ++f) field.face_labels.push_back({s.F(f, 0), s.F(f, 1), s.F(f, 2), lab[f]});
  field.edge_sums.clear();
  double bound = tb;
  if (options.bound_below_source) bound = std::min(bound, 0.5 * field.angles.minCoeff());
  for (const auto& [k, value] : sums) {
    field.edge_sums.push_back({k.first, k.second, value});
    const int id = topo.find_edge(k.first, k.second);
    const double n = topo.wheel_offsets[id + 1] - topo.wheel_offsets[id];
    bound = std::min(bound, 0.9 * value / n);
  }
  for (const auto& [k, value] : sp.interior_sums) field.edge_sums.push_back({k.first, k.second, value});
  field.corner_angles.clear();
  field.fixed_vertices.clear();
  field.similarity.reset();
  field.theta_bound = bound;
  report.theta_bound = bound;
  // VPOS, the start of flattening: the free-axis deformation when it gave the labels, then the
  // labelled deformation from there; the angles stay the source's unless options.deformed_angles.
  // The shape is not an immersion when only its boundary was moved (cube labels: the sphere);
  // the deformation then starts from the source.
  Positions start = sp.shape_positions();
  if (count_not_positive(start, field.tets) > 0) start = *field.positions;
  report.deformation_gap = patch_plane_gap(s, P, start);
  report.start_snapped = false;  // this pass's (an earlier one may have snapped)
  report.snap_move = report.snap_violation_before = report.snap_violation_after = 0;
  report.snap_inverted = report.snap_repair_moved = 0;
  if (options.deformation_iterations > 0) {
    auto d = detail::polycube_deformation(*field.positions, start, field.tets, field.face_labels, field.edge_sums,
                                          options.deformation_iterations);
    report.deformation_iterations = d.iterations;
    report.deformation_inverted = d.n_inverted;
    if (d.iterations > 0 && d.n_inverted == 0) {
      start = std::move(d.V);
      report.deformation_gap = patch_plane_gap(s, P, start);  // the deformation's own, before the snap
    }
  }
  const bool labelled = report.deformation_iterations > 0 && report.deformation_inverted == 0;
  const bool deformed = report.free_deformation_iterations > 0 || labelled;
  field.positions = std::move(start);
  DihedralAngles start_angles = angles::dihedral_angles(*field.positions, field.tets);
  report.n_turn_conflicts = detail::turn_conflicts(start_angles, topo, field.edge_sums);
  // A turn conflict would stay one on the planes (its faces folded onto each other), and the
  // repair cannot mend that with the boundary held: no snap then (absorb_turn_conflicts goes on
  // from the unsnapped start).
  if (options.snap_start && labelled && report.n_turn_conflicts == 0) {
    const auto snap = detail::snap_to_patch_planes(field.tets, topo, vertex_patches(s, P), P.label, field.edge_sums,
                                                   *field.positions);
    report.start_snapped = snap.kept;
    report.snap_move = snap.move;
    report.snap_inverted = snap.n_inverted;
    report.snap_repair_moved = snap.n_repair_moved;
    report.snap_violation_before = snap.violation_before;
    report.snap_violation_after = snap.violation_after;
    if (snap.kept) {
      start_angles = angles::dihedral_angles(*field.positions, field.tets);
      report.n_turn_conflicts = detail::turn_conflicts(start_angles, topo, field.edge_sums);
    }
  }
  if (options.deformed_angles && deformed) {
    field.angles = std::move(start_angles);
    if (options.bound_below_source) field.theta_bound = report.theta_bound = std::min(bound, 0.5 * field.angles.minCoeff());
    report.deformed_angles = true;
  }
}

// One set-up with these options (prepare_polycube without the cube fallback); source_topology
// is that of field.tets.
PolycubeReport prepare_once(format::AngleField& field, const std::vector<format::FaceLabel>& given,
                            const PolycubeOptions& options, const angles::Topology& source_topology) {
  PolycubeReport report;
  const int n_vertices = static_cast<int>(field.n_vertices);
  Surface s = build_surface(field.tets, n_vertices);
  const int nf = static_cast<int>(s.F.rows());
  report.n_boundary_faces = nf;
  std::vector<int> lab(nf, -1);
  const auto& source = !given.empty() ? given : field.face_labels;
  report.label_source = !given.empty() ? "file" : (!field.face_labels.empty() ? "field" : "automatic");
  Positions geometry = *field.positions;  // where the labels and the convexity are read
  if (!source.empty()) {
    std::map<Key3, int> index;
    for (int f = 0; f < nf; ++f) index[key3(s.F(f, 0), s.F(f, 1), s.F(f, 2))] = f;
    for (const auto& l : source) {
      const auto it = index.find(key3(l.a, l.b, l.c));
      if (it == index.end())
        throw InvalidInput(fmt::format("polycube: labelled triangle {} {} {} is not a boundary face", l.a, l.b, l.c));
      if (l.label < 0 || l.label > 5)
        throw InvalidInput(fmt::format("polycube: triangle {} {} {} has label {} (expected 0..5)", l.a, l.b, l.c, l.label));
      lab[it->second] = l.label;
    }
    for (int f = 0; f < nf; ++f)
      if (lab[f] < 0)
        throw InvalidInput(fmt::format("polycube: boundary triangle {} {} {} has no label ({} of {} labelled)", s.F(f, 0),
                                       s.F(f, 1), s.F(f, 2), source.size(), nf));
    if (options.cleanup_given_labels) report.n_relabelled = cleanup(s, geometry, lab, options);
  } else {
    if (options.free_deformation_iterations > 0 && !options.cube_labels) {
      const auto d = detail::free_axis_deformation(*field.positions, field.tets, label_frames(options.max_label_frames),
                                                   options.free_deformation_iterations);
      report.free_deformation_iterations = d.iterations;
      if (d.iterations > 0 && d.n_inverted == 0) geometry = d.V;
    }
    if (options.cube_labels) {
      // The whole field turns into the labels' frame (angles do not change): the source is then
      // the start of the deformation, already in the polycube's frame.
      require_sphere_topology(source_topology.report);
      Positions sphere;
      const Eigen::Matrix3d R = cube_labels(s, geometry, options, lab, sphere, report);
      field.positions = Positions(*field.positions * R);
      geometry = *field.positions;
      for (Eigen::Index f = 0; f < s.F.rows(); ++f)
        for (int k = 0; k < 3; ++k) geometry.row(s.F(f, k)) = sphere.row(s.F(f, k));
      report.label_source = "cube";
    } else {
      lab = automatic_labels(s, geometry, options, report);
    }
  }

  // Combinatorial corrections: split until no tet, face or edge is forced to degenerate.
  Splitter sp(*field.positions, geometry, field.tets);
  for (int f = 0; f < nf; ++f) sp.labels[key3(s.F(f, 0), s.F(f, 1), s.F(f, 2))] = lab[f];
  for (const auto& e : field.edge_sums) {
    const int id = source_topology.find_edge(e.a, e.b);
    if (id >= 0 && !source_topology.edge_on_boundary[id]) sp.interior_sums[key2(e.a, e.b)] = e.value;
  }
  const double tb = options.theta_bound;
  const int n_source_tets = static_cast<int>(field.tets.rows());
  // With absorb_turn_conflicts, up to two more passes: where VPOS still turns patch-boundary
  // edges against their prescription, those are absorbed in VPOS, and the splits, the sums and
  // the labelled deformation run again from there (the convexity then read from VPOS).
  for (int pass = 0;; ++pass) {
    const SplitMesh m = split_until_clean(sp, tb, options, report);
    finish_field(field, sp, m, tb, options, report);
    const Positions& start = *field.positions;
    if (!options.absorb_turn_conflicts || report.n_turn_conflicts == 0 || pass == 2) break;
    std::vector<int> lab2 = m.lab;
    LabellingScore sc = score(m.s, start, lab2, true);
    if (absorb_in_rounds(m.s, start, lab2, sc, options, true) == 0) break;
    ++report.n_absorb_passes;
    for (Eigen::Index f = 0; f < m.s.F.rows(); ++f) sp.labels[key3(m.s.F(f, 0), m.s.F(f, 1), m.s.F(f, 2))] = lab2[f];
    sp.shape = Splitter::rows(start);
  }
  report.n_vertices_added = static_cast<int>(sp.V.size()) - n_vertices;
  report.n_tets_added = static_cast<int>(sp.T.size()) - n_source_tets;
  return report;
}

// What in a set-up's report flattening cannot meet, or (turn conflicts) did not on the organic
// surfaces of ../shared/data; empty when nothing.
std::string polycube_defects(const PolycubeReport& r) {
  std::vector<std::string> parts;
  if (r.n_invalid_patches) parts.push_back(fmt::format("{} invalid patches", r.n_invalid_patches));
  if (r.n_height_conflicts) parts.push_back(fmt::format("{} height conflicts", r.n_height_conflicts));
  if (r.n_turn_conflicts) parts.push_back(fmt::format("{} turn conflicts", r.n_turn_conflicts));
  if (r.n_unresolved) parts.push_back(fmt::format("{} unresolved faces", r.n_unresolved));
  return fmt::format("{}", fmt::join(parts, ", "));
}

} // namespace

PolycubeReport prepare_polycube(format::AngleField& field, const std::vector<format::FaceLabel>& given,
                                const PolycubeOptions& options) {
  if (!field.positions) throw InvalidInput("polycube: the field has no source positions (run mesh2angles on the surface or mesh)");
  const bool automatic = given.empty() && field.face_labels.empty() && !options.cube_labels &&
                         options.free_deformation_iterations == 0;
  const angles::Topology topology = angles::build_topology(field.tets, static_cast<int>(field.n_vertices));
  if (!options.cube_fallback || !automatic) return prepare_once(field, given, options, topology);
  const bool sphere = sphere_boundary(topology.report);
  const format::AngleField source = sphere ? field : format::AngleField{};
  PolycubeReport first = prepare_once(field, given, options, topology);
  const std::string defects = polycube_defects(first);
  if (!sphere || defects.empty()) return first;
  // The nearest axes of an organic surface rarely make a polycube (turn conflicts on all 12
  // genus-0 surfaces of ../shared/data); a cube's labels with the deformation, its angles and
  // its snap converge all 12 (docs/tools/angles-edit.md, polycube steps 9-11).
  field = source;
  PolycubeOptions cube = options;
  cube.cube_labels = true;
  cube.deformation_iterations = std::max(options.deformation_iterations, kFallbackDeformationSteps);
  cube.deformed_angles = true;
  cube.absorb_turn_conflicts = true;
  PolycubeReport report = prepare_once(field, given, cube, topology);  // the same tets
  report.cube_fallback_reason = "the nearest-axis labels had " + defects;
  return report;
}

} // namespace dihedra::apps
