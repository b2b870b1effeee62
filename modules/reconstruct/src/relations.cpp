// SPDX-License-Identifier: GPL-3.0-or-later
#include "relations.hpp"

#include <Eigen/SparseCore>
#include <algorithm>
#include <cmath>

namespace dihedra::reconstruct::detail {

namespace {
int local_index(const TetIndices& T, int t, int v) {
  for (int i = 0; i < 4; ++i)
    if (T(t, i) == v) return i;
  return -1;
}

struct Row {
  std::array<int, 5> vertex{};
  std::array<double, 5> coef{};
  bool ok = false;
};

// One relation (MATH.md "Gluing"): the apex of one tet expressed in barycentric coordinates of
// the other, after mapping the first local construction onto the second by the similarity of
// their shared triangle. The better-shaped tet is the basis: its barycentric coordinates stay
// moderate, which keeps A well scaled (the paper leaves the choice open).
Row relation(const TetIndices& T, const angles::InteriorFace& f, const LocalConstructions& local) {
  const int s = local.shape[f.tet[1]] > local.shape[f.tet[0]] ? 1 : 0;  // basis side
  const int basis = f.tet[s], other = f.tet[1 - s];
  Eigen::Matrix3d from, to;
  for (int k = 0; k < 3; ++k) {
    from.row(k) = local.layout[other].row(local_index(T, other, f.vertices[k]));
    to.row(k) = local.layout[basis].row(local_index(T, basis, f.vertices[k]));
  }
  const Eigen::Vector3d apex = local.layout[other].row(f.local_face[1 - s]).transpose();
  const Eigen::Vector4d a = barycentric(local.layout[basis], glue_apex(from, apex, to));
  Row row;
  row.vertex[0] = T(other, f.local_face[1 - s]);
  row.coef[0] = 1.0;
  for (int i = 0; i < 4; ++i) {
    row.vertex[i + 1] = T(basis, i);
    row.coef[i + 1] = -a[i];
  }
  // Unit rows: the same solution for consistent relations, and a relation whose basis is thin
  // (large coordinates) cannot swamp the others or the shift mu of Algorithm 1.
  double norm2 = 0;
  for (double c : row.coef) norm2 += c * c;
  const double inv = 1.0 / std::sqrt(norm2);
  for (double& c : row.coef) c *= inv;
  row.ok = a.allFinite() && std::isfinite(inv);
  return row;
}

// A^T A of rows with five entries each, column by column (Gustavson): column j sums
// c_rj * row_r over the rows r that hold j. Each column is computed on its own, in a fixed
// order, so the result does not depend on the thread count; it replaces a triplet assembly
// and a general sparse product that cost several times more on large meshes.
SparseMatrix normal_matrix(const std::vector<Row>& rows, int n_vertices) {
  // Rows holding each vertex (the column structure of A).
  std::vector<int> start(n_vertices + 1, 0);
  for (const Row& r : rows)
    for (int v : r.vertex) ++start[v + 1];
  for (int v = 0; v < n_vertices; ++v) start[v + 1] += start[v];
  std::vector<int> holder(start.back()), fill(start.begin(), start.end() - 1);
  for (int r = 0; r < static_cast<int>(rows.size()); ++r)
    for (int v : rows[r].vertex) holder[fill[v]++] = r;

  // Column j of A^T A through a dense accumulator; `mark` records which column last touched
  // an entry, so nothing needs resetting between columns.
  struct Scratch {
    std::vector<double> acc;
    std::vector<int> mark, touched;
  };
  auto column = [&](int j, Scratch& s) {
    s.touched.clear();
    for (int k = start[j]; k < start[j + 1]; ++k) {
      const Row& r = rows[holder[k]];
      double cj = 0;
      for (int q = 0; q < 5; ++q)
        if (r.vertex[q] == j) cj = r.coef[q];
      for (int q = 0; q < 5; ++q) {
        const int i = r.vertex[q];
        if (s.mark[i] != j) {
          s.mark[i] = j;
          s.acc[i] = 0;
          s.touched.push_back(i);
        }
        s.acc[i] += cj * r.coef[q];
      }
    }
    std::sort(s.touched.begin(), s.touched.end());
  };
  auto scratch = [n_vertices] { return Scratch{std::vector<double>(n_vertices), std::vector<int>(n_vertices, -1), {}}; };
  std::vector<int> outer(n_vertices + 1, 0);
#pragma omp parallel
  {
    Scratch s = scratch();
#pragma omp for schedule(dynamic, 256)
    for (int j = 0; j < n_vertices; ++j) {
      column(j, s);
      outer[j + 1] = static_cast<int>(s.touched.size());
    }
  }
  for (int j = 0; j < n_vertices; ++j) outer[j + 1] += outer[j];
  SparseMatrix m(n_vertices, n_vertices);
  m.resizeNonZeros(outer.back());
  std::copy(outer.begin(), outer.end(), m.outerIndexPtr());
#pragma omp parallel
  {
    Scratch s = scratch();
#pragma omp for schedule(dynamic, 256)
    for (int j = 0; j < n_vertices; ++j) {
      column(j, s);
      for (size_t k = 0; k < s.touched.size(); ++k) {
        m.innerIndexPtr()[outer[j] + k] = s.touched[k];
        m.valuePtr()[outer[j] + k] = s.acc[s.touched[k]];
      }
    }
  }
  return m;
}
} // namespace

Relations barycentric_relations(const TetIndices& T, int n_vertices, const std::vector<angles::InteriorFace>& faces,
                                const LocalConstructions& local) {
  const int nf = static_cast<int>(faces.size());
  std::vector<Row> rows(nf);
#pragma omp parallel for schedule(static)
  for (int i = 0; i < nf; ++i) rows[i] = relation(T, faces[i], local);
  Relations out;
  std::vector<Row> kept;
  kept.reserve(nf);
  for (const Row& r : rows) {
    if (r.ok)
      kept.push_back(r);
    else
      ++out.n_skipped;
  }
  rows = {};
  out.n_rows = static_cast<int>(kept.size());
  out.normal = normal_matrix(kept, n_vertices);
  return out;
}

std::array<SparseMatrix, 3> axis_rows(const std::vector<LabelledFace>& faces, int n_vertices, double weight) {
  std::array<std::vector<Eigen::Triplet<double>>, 3> triplets;
  const double w2 = weight * weight;
  for (const LabelledFace& f : faces) {
    auto& t = triplets[f.label / 2];
    for (int k = 0; k < 3; ++k) {
      // w^2 (e_j - e_i)(e_j - e_i)^T for the row w (v_j - v_i) . n = 0.
      const int i = f.v[k], j = f.v[(k + 1) % 3];
      t.emplace_back(i, i, w2);
      t.emplace_back(j, j, w2);
      t.emplace_back(i, j, -w2);
      t.emplace_back(j, i, -w2);
    }
  }
  std::array<SparseMatrix, 3> out;
  for (int a = 0; a < 3; ++a) {
    out[a].resize(n_vertices, n_vertices);
    out[a].setFromTriplets(triplets[a].begin(), triplets[a].end());
  }
  return out;
}

} // namespace dihedra::reconstruct::detail
