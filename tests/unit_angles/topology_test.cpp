// SPDX-License-Identifier: GPL-3.0-or-later
#include <dihedra/angles/topology.hpp>
#include <dihedra/core/errors.hpp>
#include <dihedra/core/local_edges.hpp>

#include "test_support.hpp"

#include <doctest/doctest.h>

#include <algorithm>
#include <chrono>
#include <set>

using namespace dihedra;
using namespace dihedra::angles;

namespace {

/// Vertices of tet t as a sorted set.
std::set<int> vertex_set(const TetIndices& T, int t) { return {T(t, 0), T(t, 1), T(t, 2), T(t, 3)}; }

/// The triangle (sorted) of tet t that contains the edge and is not shared with tet `other`.
std::array<int, 3> other_face(const TetIndices& T, int t, int other, const std::array<int, 2>& edge) {
  const std::set<int> mine = vertex_set(T, t), theirs = vertex_set(T, other);
  for (int v : mine)
    if (v != edge[0] && v != edge[1] && !theirs.count(v)) {
      std::array<int, 3> f{edge[0], edge[1], v};
      std::sort(f.begin(), f.end());
      return f;
    }
  return {-1, -1, -1};
}

/// Checks of every wheel against the tets themselves (not against the neighbour table the
/// topology used to order them): each entry holds the edge, consecutive tets share a
/// triangle through the edge, closed wheels close, open ones end on boundary triangles
/// (as found by the independent core::boundary_faces).
void check_wheels(const Topology& topo, const TetIndices& T) {
  std::set<std::array<int, 3>> boundary;
  const TriIndices B = boundary_faces(T);
  for (int k = 0; k < B.rows(); ++k) {
    std::array<int, 3> f{B(k, 0), B(k, 1), B(k, 2)};
    std::sort(f.begin(), f.end());
    boundary.insert(f);
  }
  long total = 0;
  for (int e = 0; e < topo.n_edges(); ++e) {
    const auto edge = topo.edges[static_cast<size_t>(e)];
    const int begin = topo.wheel_offsets[static_cast<size_t>(e)], end = topo.wheel_offsets[static_cast<size_t>(e) + 1];
    REQUIRE(end > begin);
    total += end - begin;
    for (int w = begin; w < end; ++w) {
      const WheelEntry x = topo.wheel[static_cast<size_t>(w)];
      const int a = T(x.tet, kEdgeVertices[static_cast<size_t>(x.column)][0]), b = T(x.tet, kEdgeVertices[static_cast<size_t>(x.column)][1]);
      CHECK(std::min(a, b) == edge[0]);
      CHECK(std::max(a, b) == edge[1]);
      CHECK(topo.edge_of_angle(x.tet, x.column) == e);
    }
    auto share_face = [&](int w0, int w1) {
      const std::set<int> s0 = vertex_set(T, topo.wheel[static_cast<size_t>(w0)].tet), s1 = vertex_set(T, topo.wheel[static_cast<size_t>(w1)].tet);
      std::vector<int> common;
      std::set_intersection(s0.begin(), s0.end(), s1.begin(), s1.end(), std::back_inserter(common));
      return common.size() == 3;
    };
    for (int w = begin; w + 1 < end; ++w) CHECK(share_face(w, w + 1));
    const bool on_boundary = topo.edge_on_boundary[static_cast<size_t>(e)];
    if (!on_boundary) {
      CHECK(end - begin >= 3);
      CHECK(share_face(end - 1, begin));
    } else if (end - begin >= 2) {
      const int first = topo.wheel[static_cast<size_t>(begin)].tet, second = topo.wheel[static_cast<size_t>(begin) + 1].tet;
      const int last = topo.wheel[static_cast<size_t>(end) - 1].tet, before = topo.wheel[static_cast<size_t>(end) - 2].tet;
      CHECK(boundary.count(other_face(T, first, second, edge)) == 1);
      CHECK(boundary.count(other_face(T, last, before, edge)) == 1);
    }
  }
  CHECK(total == 6 * T.rows());
}

/// Opposite x faces of cube_mesh(n) glued: a solid torus (boundary genus 1). The vertices
/// of the x = 1 side become isolated.
TetIndices torus_tets(int n) {
  const TetMesh cube = test::cube_mesh(n);
  TetIndices T = cube.T;
  const int m = n + 1;
  for (int t = 0; t < T.rows(); ++t)
    for (int i = 0; i < 4; ++i)
      if (T(t, i) % m == n) T(t, i) -= n;  // id = (k m + j) m + i: i = n -> 0
  return T;
}

/// Two copies of cube_mesh(n); the second is shifted by `shift` cells along each axis and
/// vertices that land on the first copy's are merged.
TetMesh two_cubes(int n, const Eigen::Vector3i& shift) {
  const TetMesh a = test::cube_mesh(n);
  const int m = n + 1;
  TetMesh out;
  out.V.resize(2 * a.V.rows(), 3);
  out.V << a.V, a.V;
  out.T.resize(2 * a.T.rows(), 4);
  out.T << a.T, a.T;
  for (int t = static_cast<int>(a.T.rows()); t < out.T.rows(); ++t)
    for (int c = 0; c < 4; ++c) {
      const int id = out.T(t, c);
      const int i = id % m + shift[0], j = (id / m) % m + shift[1], k = id / (m * m) + shift[2];
      const bool inside_a = i >= 0 && i < m && j >= 0 && j < m && k >= 0 && k < m;
      out.T(t, c) = inside_a ? (k * m + j) * m + i : id + static_cast<int>(a.V.rows());
    }
  for (int v = static_cast<int>(a.V.rows()); v < out.V.rows(); ++v) out.V.row(v) += shift.cast<double>().transpose() / n;
  return out;
}

bool mentions(const TopologyReport& r, const std::string& what) {
  return std::any_of(r.problems.begin(), r.problems.end(), [&](const std::string& p) { return p.find(what) != std::string::npos; });
}

} // namespace

TEST_CASE("topology: cube mesh counts match Euler for a ball") {
  for (int n : {1, 2, 4}) {
    const TetMesh mesh = test::cube_mesh(n, 0.2);
    const Topology topo = build_topology(mesh.T, static_cast<int>(mesh.V.rows()));
    const TopologyReport& r = topo.report;
    const int V = (n + 1) * (n + 1) * (n + 1), T = 6 * n * n * n;
    CHECK(r.n_vertices == V);
    CHECK(r.n_tets == T);
    CHECK(r.n_boundary_faces == 12 * n * n);
    CHECK(r.n_faces == (4 * T + r.n_boundary_faces) / 2);
    CHECK(r.n_interior_faces == static_cast<int>(topo.interior_faces.size()));
    CHECK(V - r.n_edges + r.n_faces - T == 1);
    CHECK(r.n_boundary_vertices == 6 * n * n + 2);
    CHECK(r.n_boundary_vertices - r.n_boundary_edges + r.n_boundary_faces == 2);
    CHECK(r.boundary_euler == 2);
    CHECK(r.genus == 0);
    CHECK(r.n_components == 1);
    CHECK(r.n_boundary_components == 1);
    CHECK(r.manifold);
    CHECK(r.consistently_oriented);
    CHECK(r.ball);
    CHECK(r.problems.empty());
    CHECK(r.n_isolated_vertices == 0);
    CHECK(r.n_interior_edges == r.n_edges - r.n_boundary_edges);
    CHECK(std::is_sorted(topo.edges.begin(), topo.edges.end()));
    check_wheels(topo, mesh.T);
  }
}

TEST_CASE("topology: faces and neighbours agree with the tets") {
  const TetMesh mesh = test::ball_mesh(4);
  const Topology topo = build_topology(mesh.T, static_cast<int>(mesh.V.rows()));
  std::vector<std::pair<int, int>> expected;
  (void)boundary_faces(mesh.T, &expected);
  CHECK(topo.boundary_faces == expected);
  for (const auto& [t, f] : topo.boundary_faces) CHECK(topo.neighbor(t, f) == -1);
  for (const InteriorFace& f : topo.interior_faces) {
    CHECK(f.tet[0] < f.tet[1]);
    CHECK(topo.neighbor(f.tet[0], f.local_face[0]) == f.tet[1]);
    CHECK(topo.neighbor(f.tet[1], f.local_face[1]) == f.tet[0]);
    for (int s = 0; s < 2; ++s) {
      // The apex is the one vertex of the tet not on the shared triangle.
      const int apex = mesh.T(f.tet[static_cast<size_t>(s)], f.local_face[static_cast<size_t>(s)]);
      CHECK(std::find(f.vertices.begin(), f.vertices.end(), apex) == f.vertices.end());
      for (int v : f.vertices) CHECK(topo.local_vertex(f.tet[static_cast<size_t>(s)], v) >= 0);
    }
    for (int k = 0; k < 3; ++k) CHECK(f.vertices[static_cast<size_t>(k)] == mesh.T(f.tet[0], kFaceVertices[static_cast<size_t>(f.local_face[0])][static_cast<size_t>(k)]));
  }
  int n_neighbours = 0;
  for (int t = 0; t < topo.n_tets; ++t)
    for (int f = 0; f < 4; ++f) n_neighbours += topo.neighbor(t, f) >= 0;
  CHECK(n_neighbours == 2 * static_cast<int>(topo.interior_faces.size()));
  for (int e = 0; e < topo.n_edges(); ++e) {
    CHECK(topo.find_edge(topo.edges[static_cast<size_t>(e)][0], topo.edges[static_cast<size_t>(e)][1]) == e);
    CHECK(topo.find_edge(topo.edges[static_cast<size_t>(e)][1], topo.edges[static_cast<size_t>(e)][0]) == e);
  }
  CHECK(topo.find_edge(0, static_cast<int>(mesh.V.rows()) - 1) == -1);
  for (int v = 0; v < topo.n_vertices; ++v) {
    // Independent boundary test: the ball's boundary vertices are those on the unit sphere.
    const bool on_sphere = std::abs(mesh.V.row(v).norm() - 1.0) < 1e-12;
    CHECK(static_cast<bool>(topo.vertex_on_boundary[static_cast<size_t>(v)]) == on_sphere);
  }
}

TEST_CASE("topology: wheels are ordered on jittered and ball meshes") {
  const TetMesh cube = test::cube_mesh(3, 0.3, 7);
  check_wheels(build_topology(cube.T, static_cast<int>(cube.V.rows())), cube.T);
  const TetMesh ball = test::ball_mesh(5);
  check_wheels(build_topology(ball.T, static_cast<int>(ball.V.rows())), ball.T);
}

TEST_CASE("topology: glued cube is a solid torus of genus 1") {
  const int n = 3;
  const TetIndices T = torus_tets(n);
  const Topology topo = build_topology(T, (n + 1) * (n + 1) * (n + 1));
  const TopologyReport& r = topo.report;
  CHECK(r.manifold);
  CHECK(r.consistently_oriented);
  CHECK(r.n_components == 1);
  CHECK(r.n_boundary_components == 1);
  CHECK(r.boundary_euler == 0);
  CHECK(r.genus == 1);
  CHECK_FALSE(r.ball);
  CHECK(mentions(r, "genus 1"));
  CHECK(r.n_isolated_vertices == (n + 1) * (n + 1));
  // Euler characteristic of a solid torus is 0.
  CHECK((r.n_vertices - r.n_isolated_vertices) - r.n_edges + r.n_faces - r.n_tets == 0);
  check_wheels(topo, T);
}

TEST_CASE("topology: two disjoint cubes are two components") {
  const TetMesh mesh = two_cubes(2, Eigen::Vector3i(5, 0, 0));
  const TopologyReport r = build_topology(mesh.T, static_cast<int>(mesh.V.rows())).report;
  CHECK(r.n_components == 2);
  CHECK(r.n_boundary_components == 2);
  CHECK(r.boundary_euler == 4);
  CHECK(r.genus == 0);
  CHECK(r.manifold);
  CHECK_FALSE(r.ball);
  CHECK(mentions(r, "2 connected components"));
}

TEST_CASE("topology: cubes touching at one vertex are reported non-manifold") {
  const TetMesh mesh = two_cubes(1, Eigen::Vector3i(1, 1, 1));
  // Vertex (1,1,1) of the first cube, id 7, is the only one shared.
  const Topology topo = build_topology(mesh.T, static_cast<int>(mesh.V.rows()));
  const TopologyReport& r = topo.report;
  CHECK_FALSE(r.manifold);
  CHECK_FALSE(r.ball);
  CHECK(r.n_components == 2);
  CHECK(mentions(r, "boundary vertex 7: link is not a single disk"));
  check_wheels(topo, mesh.T);
}

TEST_CASE("topology: cubes sharing one edge are reported non-manifold") {
  const TetMesh mesh = two_cubes(1, Eigen::Vector3i(1, 1, 0));
  const Topology topo = build_topology(mesh.T, static_cast<int>(mesh.V.rows()));
  // The shared edge joins (1,1,0) and (1,1,1) of the first cube: ids 3 and 7.
  CHECK_FALSE(topo.report.manifold);
  CHECK(mentions(topo.report, "(3, 7) has 2 separate fans"));
  const int e = topo.find_edge(3, 7);
  REQUIRE(e >= 0);
  CHECK(topo.edge_on_boundary[static_cast<size_t>(e)]);
}

TEST_CASE("topology: a face in three tets throws naming the face") {
  TetIndices T(3, 4);
  T << 0, 1, 2, 3, 4, 1, 3, 2, 5, 1, 3, 2;
  try {
    (void)build_topology(T, 6);
    FAIL("no exception");
  } catch (const InvalidInput& e) {
    CHECK(std::string(e.what()).find("face (1, 2, 3) is shared by 3 tets") != std::string::npos);
  }
}

TEST_CASE("topology: bad tets throw") {
  TetIndices T(2, 4);
  T << 0, 1, 2, 3, 1, 2, 2, 4;
  CHECK_THROWS_WITH_AS((void)build_topology(T, 5), doctest::Contains("tet 1 repeats vertex 2"), InvalidInput);
  T << 0, 1, 2, 3, 1, 2, 3, 9;
  CHECK_THROWS_WITH_AS((void)build_topology(T, 5), doctest::Contains("tet 1: vertex id 9 out of range"), InvalidInput);
  T << 0, 1, 2, -1, 1, 2, 3, 4;
  CHECK_THROWS_AS((void)build_topology(T, 5), InvalidInput);
}

TEST_CASE("topology: a flipped tet breaks consistent orientation") {
  TetMesh mesh = test::cube_mesh(2);
  std::swap(mesh.T(5, 2), mesh.T(5, 3));
  const TopologyReport r = build_topology(mesh.T, static_cast<int>(mesh.V.rows())).report;
  CHECK_FALSE(r.consistently_oriented);
  CHECK(r.ball);  // topology is unchanged
  CHECK(mentions(r, "same orientation"));
}

TEST_CASE("topology: one tet and an empty mesh") {
  const TetMesh one = test::random_tet(3);
  const Topology topo = build_topology(one.T, 4);
  CHECK(topo.report.ball);
  CHECK(topo.n_edges() == 6);
  CHECK(topo.report.n_boundary_edges == 6);
  for (int e = 0; e < 6; ++e) CHECK(topo.wheel_offsets[static_cast<size_t>(e) + 1] - topo.wheel_offsets[static_cast<size_t>(e)] == 1);
  const Topology empty = build_topology(TetIndices(0, 4), 0);
  CHECK(empty.n_edges() == 0);
  CHECK_FALSE(empty.report.ball);
  CHECK(empty.wheel_offsets.size() == 1);
}

TEST_CASE("topology: deterministic and fast on a large cube mesh") {
  const int n = 30;  // 162k tets; 1M tets (n = 55) takes about 1 s in Release, see the report
  const TetMesh mesh = test::cube_mesh(n);
  const auto start = std::chrono::steady_clock::now();
  const Topology a = build_topology(mesh.T, static_cast<int>(mesh.V.rows()));
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  MESSAGE("build_topology on " << mesh.T.rows() << " tets: " << seconds << " s");
  CHECK(a.report.ball);
  CHECK(a.report.n_vertices - a.report.n_edges + a.report.n_faces - a.report.n_tets == 1);
  const Topology b = build_topology(mesh.T, static_cast<int>(mesh.V.rows()));
  CHECK(a.edges == b.edges);
  CHECK(a.wheel_offsets == b.wheel_offsets);
  bool same_wheels = a.wheel.size() == b.wheel.size();
  for (size_t k = 0; same_wheels && k < a.wheel.size(); ++k)
    same_wheels = a.wheel[k].tet == b.wheel[k].tet && a.wheel[k].column == b.wheel[k].column;
  CHECK(same_wheels);
}
