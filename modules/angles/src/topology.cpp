// SPDX-License-Identifier: GPL-3.0-or-later
// Faces, edges and edge wheels by bucket sorting (no map per face: 1M tets in about a second),
// then the manifold, component, orientation and genus checks of TopologyReport.
#include "text.hpp"

#include <dihedra/angles/topology.hpp>
#include <dihedra/core/errors.hpp>
#include <dihedra/core/local_edges.hpp>
#include <dihedra/core/union_find.hpp>

#include <algorithm>
#include <numeric>
#include <string>

namespace dihedra::angles {

namespace {

using Index = std::ptrdiff_t;

std::string triple(int a, int b, int c) { return detail::tuple_text({a, b, c}); }
std::string pair_text(int a, int b) { return detail::tuple_text({a, b}); }

/// Counting sort by a first key in [0, n_buckets), then a comparison sort inside each bucket.
/// Buckets are small (the faces or edges whose smallest vertex is the same), so this is linear
/// in practice. `key_of(i, item)` returns the bucket of item i and fills its payload.
template <class Item, class KeyOf, class Less>
void bucket_sort(int n_buckets, Index n_items, KeyOf key_of, Less less, std::vector<Index>& offsets,
                 std::vector<Item>& items) {
  offsets.assign(static_cast<size_t>(n_buckets) + 1, 0);
  Item item{};
  for (Index i = 0; i < n_items; ++i) ++offsets[static_cast<size_t>(key_of(i, item)) + 1];
  std::partial_sum(offsets.begin(), offsets.end(), offsets.begin());
  std::vector<Index> fill(offsets.begin(), offsets.end() - 1);
  items.resize(static_cast<size_t>(n_items));
  for (Index i = 0; i < n_items; ++i) {
    const int bucket = key_of(i, item);
    items[static_cast<size_t>(fill[static_cast<size_t>(bucket)]++)] = item;
  }
#pragma omp parallel for schedule(dynamic, 1024)
  for (int b = 0; b < n_buckets; ++b)
    std::sort(items.begin() + offsets[static_cast<size_t>(b)], items.begin() + offsets[static_cast<size_t>(b) + 1], less);
}

/// Problems of one kind: the first few examples are spelled out, the rest counted.
class ProblemList {
public:
  explicit ProblemList(std::string what) : what_(std::move(what)) {}
  void add(const std::string& example) {
    if (count_++ < kExamples) examples_.push_back(example);
  }
  int count() const { return count_; }
  void emit(std::vector<std::string>& out) const {
    if (count_ == 0) return;
    std::string line = std::to_string(count_) + " " + what_ + ": ";
    for (size_t i = 0; i < examples_.size(); ++i) line += (i ? "; " : "") + examples_[i];
    if (count_ > kExamples) line += "; ...";
    out.push_back(line);
  }
private:
  static constexpr int kExamples = 5;
  std::string what_;
  std::vector<std::string> examples_;
  int count_ = 0;
};

void check_tets(const TetIndices& T, int n_vertices) {
  for (Index t = 0; t < T.rows(); ++t)
    for (int i = 0; i < 4; ++i) {
      const int v = T(t, i);
      if (v < 0 || v >= n_vertices)
        throw InvalidInput("tet " + std::to_string(t) + ": vertex id " + std::to_string(v) + " out of range [0, " +
                           std::to_string(n_vertices) + ")");
      for (int j = 0; j < i; ++j)
        if (T(t, j) == v) throw InvalidInput("tet " + std::to_string(t) + " repeats vertex " + std::to_string(v));
    }
}

/// Faces: neighbours, interior faces (sorted by vertex triple), boundary faces (by tet, face).
/// `across(t, f)` receives the local face of the neighbour that is face f of t.
void build_faces(Topology& topo, Eigen::Matrix<int, Eigen::Dynamic, 4, Eigen::RowMajor>& across) {
  const TetIndices& T = topo.tets;
  struct Item { int b, c, tf; };
  std::vector<Index> offsets;
  std::vector<Item> items;
  auto key_of = [&T](Index tf, Item& item) {
    const Index t = tf / 4;
    const int f = static_cast<int>(tf % 4);
    std::array<int, 3> v{T(t, kFaceVertices[f][0]), T(t, kFaceVertices[f][1]), T(t, kFaceVertices[f][2])};
    std::sort(v.begin(), v.end());
    item = {v[1], v[2], static_cast<int>(tf)};
    return v[0];
  };
  auto less = [](const Item& x, const Item& y) {
    return x.b != y.b ? x.b < y.b : (x.c != y.c ? x.c < y.c : x.tf < y.tf);
  };
  bucket_sort(topo.n_vertices, 4 * T.rows(), key_of, less, offsets, items);

  topo.neighbor.setConstant(T.rows(), 4, -1);
  across.setConstant(T.rows(), 4, -1);
  for (int a = 0; a < topo.n_vertices; ++a)
    for (Index i = offsets[static_cast<size_t>(a)], end = offsets[static_cast<size_t>(a) + 1]; i < end;) {
      Index j = i + 1;
      while (j < end && items[static_cast<size_t>(j)].b == items[static_cast<size_t>(i)].b &&
             items[static_cast<size_t>(j)].c == items[static_cast<size_t>(i)].c)
        ++j;
      const Item& x = items[static_cast<size_t>(i)];
      if (j - i > 2) {
        std::string tets;
        for (Index k = i; k < j; ++k) tets += (k > i ? ", " : "") + std::to_string(items[static_cast<size_t>(k)].tf / 4);
        throw InvalidInput("face " + triple(a, x.b, x.c) + " is shared by " + std::to_string(j - i) +
                           " tets (" + tets + "): the mesh is not a manifold");
      }
      if (j - i == 1) {
        topo.boundary_faces.emplace_back(x.tf / 4, x.tf % 4);
      } else {
        const Item& y = items[static_cast<size_t>(i) + 1];
        InteriorFace face;
        face.tet = {x.tf / 4, y.tf / 4};
        face.local_face = {x.tf % 4, y.tf % 4};
        for (int k = 0; k < 3; ++k) face.vertices[static_cast<size_t>(k)] = T(face.tet[0], kFaceVertices[face.local_face[0]][k]);
        topo.neighbor(face.tet[0], face.local_face[0]) = face.tet[1];
        topo.neighbor(face.tet[1], face.local_face[1]) = face.tet[0];
        across(face.tet[0], face.local_face[0]) = face.local_face[1];
        across(face.tet[1], face.local_face[1]) = face.local_face[0];
        topo.interior_faces.push_back(face);
      }
      i = j;
    }
  std::sort(topo.boundary_faces.begin(), topo.boundary_faces.end());
  // Interior faces by (tet[0], local face), as the boundary ones: consumers that loop over
  // tets and touch their faces' rows (the facet constraints) then walk memory in order.
  std::vector<int> at(static_cast<size_t>(4 * T.rows()), -1);
  for (size_t k = 0; k < topo.interior_faces.size(); ++k)
    at[static_cast<size_t>(4 * topo.interior_faces[k].tet[0] + topo.interior_faces[k].local_face[0])] = static_cast<int>(k);
  std::vector<InteriorFace> ordered;
  ordered.reserve(topo.interior_faces.size());
  for (int k : at)
    if (k >= 0) ordered.push_back(topo.interior_faces[static_cast<size_t>(k)]);
  topo.interior_faces = std::move(ordered);
}

/// Edges sorted by (a, b), edge_of_angle, and the unordered wheels (entries by 6 t + c).
void build_edges(Topology& topo) {
  const TetIndices& T = topo.tets;
  struct Item { int b, tc; };
  std::vector<Index> offsets;
  std::vector<Item> items;
  auto key_of = [&T](Index tc, Item& item) {
    const Index t = tc / 6;
    const int c = static_cast<int>(tc % 6);
    const int u = T(t, kEdgeVertices[c][0]), w = T(t, kEdgeVertices[c][1]);
    item = {std::max(u, w), static_cast<int>(tc)};
    return std::min(u, w);
  };
  auto less = [](const Item& x, const Item& y) { return x.b != y.b ? x.b < y.b : x.tc < y.tc; };
  bucket_sort(topo.n_vertices, 6 * T.rows(), key_of, less, offsets, items);

  topo.edge_of_angle.resize(T.rows(), 6);
  topo.wheel.resize(items.size());
  topo.wheel_offsets.assign(1, 0);
  for (int a = 0; a < topo.n_vertices; ++a)
    for (Index i = offsets[static_cast<size_t>(a)], end = offsets[static_cast<size_t>(a) + 1]; i < end; ++i) {
      const Item& x = items[static_cast<size_t>(i)];
      if (i == offsets[static_cast<size_t>(a)] || items[static_cast<size_t>(i) - 1].b != x.b) {
        if (!topo.edges.empty()) topo.wheel_offsets.push_back(static_cast<int>(i));
        topo.edges.push_back({a, x.b});
      }
      topo.edge_of_angle(x.tc / 6, x.tc % 6) = static_cast<int>(topo.edges.size()) - 1;
      topo.wheel[static_cast<size_t>(i)] = {x.tc / 6, x.tc % 6};
    }
  if (!topo.edges.empty()) topo.wheel_offsets.push_back(static_cast<int>(items.size()));
}

/// Column of edge (u, w) (global ids) in tet t.
int column_in(const Topology& topo, int t, int u, int w) {
  return edge_column(topo.local_vertex(t, u), topo.local_vertex(t, w));
}

/// Reorder every wheel by walking from tet to tet through the faces around the edge: a
/// boundary wheel starts at its first entry (by 6 t + c) with a boundary face and ends at the
/// other boundary face; a closed wheel starts at its first entry. `fans` receives, per edge,
/// the number of walks needed to cover the wheel (1 for a manifold edge).
void order_wheels(Topology& topo, const Eigen::Matrix<int, Eigen::Dynamic, 4, Eigen::RowMajor>& across,
                  std::vector<int>& fans) {
  const int n_edges = topo.n_edges();
  const std::vector<WheelEntry> raw = topo.wheel;
  std::vector<char> visited(raw.size(), 0);
  // Index of the wheel entry (t, c) in raw, to mark it visited: position of 6 t + c.
  std::vector<int> slot(static_cast<size_t>(6 * topo.n_tets));
  for (size_t k = 0; k < raw.size(); ++k) slot[static_cast<size_t>(6 * raw[k].tet + raw[k].column)] = static_cast<int>(k);
  fans.assign(static_cast<size_t>(n_edges), 0);
  topo.edge_on_boundary.assign(static_cast<size_t>(n_edges), 0);
  auto on_boundary = [&topo](const WheelEntry& w, int face) { return topo.neighbor(w.tet, kFacePair[w.column][face]) < 0; };

#pragma omp parallel for schedule(dynamic, 256)
  for (int e = 0; e < n_edges; ++e) {
    const int begin = topo.wheel_offsets[static_cast<size_t>(e)], end = topo.wheel_offsets[static_cast<size_t>(e) + 1];
    const int u = topo.edges[static_cast<size_t>(e)][0], w = topo.edges[static_cast<size_t>(e)][1];
    int out = begin;
    while (out < end) {
      // Start: the first unvisited entry with a boundary face, else the first unvisited one.
      int start = -1;
      for (int k = begin; k < end && start < 0; ++k)
        if (!visited[static_cast<size_t>(k)] && (on_boundary(raw[static_cast<size_t>(k)], 0) || on_boundary(raw[static_cast<size_t>(k)], 1))) start = k;
      for (int k = begin; k < end && start < 0; ++k)
        if (!visited[static_cast<size_t>(k)]) start = k;
      WheelEntry cur = raw[static_cast<size_t>(start)];
      // Leave through the face that is not on the boundary (face 1 when both or neither are).
      int exit_face = kFacePair[cur.column][on_boundary(cur, 1) && !on_boundary(cur, 0) ? 0 : 1];
      if (on_boundary(cur, 0) || on_boundary(cur, 1)) topo.edge_on_boundary[static_cast<size_t>(e)] = 1;
      for (;;) {
        visited[static_cast<size_t>(slot[static_cast<size_t>(6 * cur.tet + cur.column)])] = 1;
        topo.wheel[static_cast<size_t>(out++)] = cur;
        const int next = topo.neighbor(cur.tet, exit_face);
        if (next < 0) break;
        const int entry_face = across(cur.tet, exit_face);
        const WheelEntry step{next, column_in(topo, next, u, w)};
        if (visited[static_cast<size_t>(slot[static_cast<size_t>(6 * step.tet + step.column)])]) break;
        exit_face = kFacePair[step.column][0] == entry_face ? kFacePair[step.column][1] : kFacePair[step.column][0];
        cur = step;
      }
      ++fans[static_cast<size_t>(e)];
    }
  }
}

/// Boundary vertices, non-manifold edges and vertices, boundary components, Euler and genus.
void check_boundary(Topology& topo, const std::vector<int>& fans) {
  TopologyReport& rep = topo.report;
  const TetIndices& T = topo.tets;
  const int n_bf = static_cast<int>(topo.boundary_faces.size());
  std::vector<int> faces_on_edge(static_cast<size_t>(topo.n_edges()), 0);
  std::vector<int> first_face(static_cast<size_t>(topo.n_edges()), -1);
  topo.vertex_on_boundary.assign(static_cast<size_t>(topo.n_vertices), 0);
  UnionFind surface(n_bf);
  for (int k = 0; k < n_bf; ++k) {
    const auto [t, f] = topo.boundary_faces[static_cast<size_t>(k)];
    for (int i = 0; i < 3; ++i) topo.vertex_on_boundary[static_cast<size_t>(T(t, kFaceVertices[f][i]))] = 1;
    for (int c = 0; c < 6; ++c) {
      if (kFacePair[c][0] != f && kFacePair[c][1] != f) continue;  // edge c is not in face f
      const int e = topo.edge_of_angle(t, c);
      ++faces_on_edge[static_cast<size_t>(e)];
      if (first_face[static_cast<size_t>(e)] < 0) first_face[static_cast<size_t>(e)] = k;
      else surface.unite(first_face[static_cast<size_t>(e)], k);
    }
  }
  ProblemList bad_edges("non-manifold edges");
  for (int e = 0; e < topo.n_edges(); ++e) {
    const auto [a, b] = topo.edges[static_cast<size_t>(e)];
    const int nf = faces_on_edge[static_cast<size_t>(e)];
    rep.n_boundary_edges += nf > 0;
    if (fans[static_cast<size_t>(e)] > 1)
      bad_edges.add(pair_text(a, b) + " has " + std::to_string(fans[static_cast<size_t>(e)]) + " separate fans of tets");
    else if (nf > 0 && nf != 2)
      bad_edges.add(pair_text(a, b) + " is in " + std::to_string(nf) + " boundary faces");
  }
  rep.n_interior_edges = topo.n_edges() - rep.n_boundary_edges;
  rep.n_boundary_vertices = static_cast<int>(std::count(topo.vertex_on_boundary.begin(), topo.vertex_on_boundary.end(), 1));

  // Link of each vertex: its Euler characteristic E_v - F_v + T_v is 2 for a sphere (interior
  // vertex) and 1 for a disk (boundary vertex); two cubes touching at a vertex give 2 disks.
  std::vector<int> link(static_cast<size_t>(topo.n_vertices), 0), tets_at(static_cast<size_t>(topo.n_vertices), 0);
  for (Index t = 0; t < T.rows(); ++t)
    for (int i = 0; i < 4; ++i) ++link[static_cast<size_t>(T(t, i))], ++tets_at[static_cast<size_t>(T(t, i))];
  for (const auto& e : topo.edges) ++link[static_cast<size_t>(e[0])], ++link[static_cast<size_t>(e[1])];
  for (const auto& f : topo.interior_faces)
    for (int v : f.vertices) --link[static_cast<size_t>(v)];
  for (const auto& [t, f] : topo.boundary_faces)
    for (int i = 0; i < 3; ++i) --link[static_cast<size_t>(T(t, kFaceVertices[f][i]))];
  ProblemList bad_vertices("non-manifold vertices");
  for (int v = 0; v < topo.n_vertices; ++v) {
    if (tets_at[static_cast<size_t>(v)] == 0) { ++rep.n_isolated_vertices; continue; }
    const bool boundary = topo.vertex_on_boundary[static_cast<size_t>(v)];
    if (link[static_cast<size_t>(v)] != (boundary ? 1 : 2))
      bad_vertices.add((boundary ? "boundary vertex " : "interior vertex ") + std::to_string(v) + ": link is not a single " +
                       (boundary ? "disk" : "sphere") + " (Euler characteristic " + std::to_string(link[static_cast<size_t>(v)]) + ")");
  }

  // Boundary components and the Euler characteristic of each (vertices counted per component,
  // so a vertex shared by two components counts in both).
  rep.n_boundary_components = surface.count_roots();
  rep.boundary_euler = rep.n_boundary_vertices - rep.n_boundary_edges + n_bf;
  std::vector<int> chi(static_cast<size_t>(n_bf), 0);
  for (int k = 0; k < n_bf; ++k) ++chi[static_cast<size_t>(surface.find(k))];
  for (int e = 0; e < topo.n_edges(); ++e)
    if (first_face[static_cast<size_t>(e)] >= 0) --chi[static_cast<size_t>(surface.find(first_face[static_cast<size_t>(e)]))];
  std::vector<std::pair<int, int>> comp_vertex;
  comp_vertex.reserve(static_cast<size_t>(3 * n_bf));
  for (int k = 0; k < n_bf; ++k) {
    const auto [t, f] = topo.boundary_faces[static_cast<size_t>(k)];
    for (int i = 0; i < 3; ++i) comp_vertex.emplace_back(surface.find(k), T(t, kFaceVertices[f][i]));
  }
  std::sort(comp_vertex.begin(), comp_vertex.end());
  comp_vertex.erase(std::unique(comp_vertex.begin(), comp_vertex.end()), comp_vertex.end());
  for (const auto& cv : comp_vertex) ++chi[static_cast<size_t>(cv.first)];

  rep.manifold = bad_edges.count() == 0 && bad_vertices.count() == 0;
  bad_edges.emit(rep.problems);
  bad_vertices.emit(rep.problems);
  if (rep.manifold)
    for (int k = 0; k < n_bf; ++k)
      if (surface.find(k) == k) rep.genus += (2 - chi[static_cast<size_t>(k)]) / 2;
}

void check_orientation_and_components(Topology& topo) {
  TopologyReport& rep = topo.report;
  ProblemList flipped("interior faces seen with the same orientation by both tets");
  UnionFind cells(topo.n_tets);
  for (const InteriorFace& f : topo.interior_faces) {
    cells.unite(f.tet[0], f.tet[1]);
    // Opposite orientation: tet 1 lists the triple as a rotation of (v0, v2, v1).
    std::array<int, 3> w;
    for (int k = 0; k < 3; ++k) w[static_cast<size_t>(k)] = topo.tets(f.tet[1], kFaceVertices[f.local_face[1]][k]);
    const int at = static_cast<int>(std::find(w.begin(), w.end(), f.vertices[0]) - w.begin());
    if (w[static_cast<size_t>((at + 1) % 3)] != f.vertices[2])
      flipped.add("face " + triple(f.vertices[0], f.vertices[1], f.vertices[2]) + " in tets " + std::to_string(f.tet[0]) +
                  " and " + std::to_string(f.tet[1]));
  }
  rep.consistently_oriented = flipped.count() == 0;
  flipped.emit(rep.problems);
  rep.n_components = cells.count_roots();
}

void summarize(Topology& topo) {
  TopologyReport& rep = topo.report;
  rep.n_vertices = topo.n_vertices;
  rep.n_tets = topo.n_tets;
  rep.n_interior_faces = static_cast<int>(topo.interior_faces.size());
  rep.n_boundary_faces = static_cast<int>(topo.boundary_faces.size());
  rep.n_faces = rep.n_interior_faces + rep.n_boundary_faces;
  rep.n_edges = topo.n_edges();
  rep.ball = rep.manifold && rep.n_components == 1 && rep.n_boundary_components == 1 && rep.boundary_euler == 2;
  if (rep.n_tets == 0) rep.problems.push_back("no tets");
  if (rep.n_components > 1) rep.problems.push_back(std::to_string(rep.n_components) + " connected components of tets");
  if (rep.n_boundary_components > 1)
    rep.problems.push_back("boundary has " + std::to_string(rep.n_boundary_components) + " components");
  if (rep.n_boundary_components == 1 && rep.boundary_euler != 2)
    rep.problems.push_back("boundary Euler characteristic " + std::to_string(rep.boundary_euler) + " (genus " +
                           std::to_string(rep.genus) + "), not a sphere");
}

} // namespace

int Topology::find_edge(int a, int b) const {
  const std::array<int, 2> key{std::min(a, b), std::max(a, b)};
  const auto it = std::lower_bound(edges.begin(), edges.end(), key);
  return it != edges.end() && *it == key ? static_cast<int>(it - edges.begin()) : -1;
}

int Topology::local_vertex(int t, int v) const {
  for (int i = 0; i < 4; ++i)
    if (tets(t, i) == v) return i;
  return -1;
}

Topology build_topology(const TetIndices& T, int n_vertices) {
  if (n_vertices < 0) throw InvalidInput("negative vertex count " + std::to_string(n_vertices));
  check_tets(T, n_vertices);
  Topology topo;
  topo.n_vertices = n_vertices;
  topo.n_tets = static_cast<int>(T.rows());
  topo.tets = T;
  Eigen::Matrix<int, Eigen::Dynamic, 4, Eigen::RowMajor> across;
  build_faces(topo, across);
  build_edges(topo);
  std::vector<int> fans;
  order_wheels(topo, across, fans);
  check_boundary(topo, fans);
  check_orientation_and_components(topo);
  summarize(topo);
  return topo;
}

} // namespace dihedra::angles
