// SPDX-License-Identifier: GPL-3.0-or-later
// Medit .mesh (ASCII, INRIA libMeshb keywords): Vertices, Triangles and Tetrahedra are read,
// every other counted section (Edges, Corners, Ridges, Normals, ...) is skipped. Indices in the
// file are 1-based. One record per line, as every Medit writer emits.
#include "mesh_formats.hpp"
#include "scanner.hpp"

namespace dihedra::format::detail {

namespace {


struct MeditReader {
  Scanner in;
  Fields f;
  TetMesh mesh;
  bool have_vertices = false;
  // Elements read before the Vertices section are checked at the end (rare but legal).
  std::vector<size_t> late_tet_lines, late_tri_lines;

  MeditReader(std::string_view data, const std::string& name) : in(data, name) {}

  /// The number that follows a keyword, on the keyword's line or on the next content line.
  std::string_view value_after(std::string_view keyword) {
    if (f.size() > 2) in.fail("unexpected text after {}", keyword);
    if (f.size() == 2) return f[1];
    if (!in.next_fields(f, kHashComment)) in.fail("unexpected end of file after {}", keyword);
    if (f.size() != 1) in.fail("expected a single number after {}, got {} fields", keyword, f.size());
    return f[0];
  }

  /// Read the record line of item `i` of a section with `numbers` numbers per record.
  void record(size_t numbers, const char* what, size_t i, size_t n) {
    if (!in.next_fields(f, kHashComment))
      in.fail("unexpected end of file: got {} of {} {} records", i, n, what);
    if (f.size() != numbers) in.fail("expected {} numbers for a {}, got {}", numbers, what, f.size());
  }

  int vertex_ref(std::string_view tok, const char* what, size_t i) {
    const long long v = in.integer(tok, what);
    if (!have_vertices) return static_cast<int>(std::clamp<long long>(v - 1, INT_MIN, INT_MAX));
    return in.index(v, 1, static_cast<size_t>(mesh.V.rows()), what, static_cast<long long>(i) + 1);
  }

  void vertices(size_t n) {
    mesh.V.resize(static_cast<Eigen::Index>(n), 3);
    for (size_t i = 0; i < n; ++i) {
      record(4, "vertex", i, n);
      for (int c = 0; c < 3; ++c) mesh.V(static_cast<Eigen::Index>(i), c) = in.coordinate(f[static_cast<size_t>(c)], "vertex coordinate");
      in.integer(f[3], "vertex reference");
    }
    have_vertices = true;
  }

  template <class Indices>
  void elements(Indices& X, size_t n, const char* what, std::vector<int>* refs, std::vector<size_t>& late_lines) {
    constexpr int k = Indices::ColsAtCompileTime;
    X.resize(static_cast<Eigen::Index>(n), k);
    if (refs) refs->resize(n);
    if (!have_vertices) late_lines.resize(n);
    for (size_t i = 0; i < n; ++i) {
      record(k + 1, what, i, n);
      for (int c = 0; c < k; ++c) X(static_cast<Eigen::Index>(i), c) = vertex_ref(f[static_cast<size_t>(c)], what, i);
      const long long ref = in.integer(f[k], "reference");
      if (refs) (*refs)[i] = static_cast<int>(std::clamp<long long>(ref, INT_MIN, INT_MAX));
      if (!have_vertices) late_lines[i] = in.line();
    }
  }

  template <class Indices>
  void check_late(const Indices& X, const std::vector<size_t>& lines, const char* what) {
    for (size_t i = 0; i < lines.size(); ++i)
      for (Eigen::Index c = 0; c < X.cols(); ++c) {
        const int v = X(static_cast<Eigen::Index>(i), c);
        if (v < 0 || v >= mesh.V.rows())
          throw FormatError(fmt::format("{}: line {}: {} {}: vertex index {} out of range 1..{}", in.name(), lines[i],
                                        what, i + 1, static_cast<long long>(v) + 1, mesh.V.rows()));
      }
  }

  void skip_records(size_t n, std::string_view keyword) {
    for (size_t i = 0; i < n; ++i)
      if (!in.next_fields(f, kHashComment)) in.fail("unexpected end of file in {}: got {} of {} records", keyword, i, n);
  }

  TetMesh run() {
    bool have_tets = false;
    while (in.next_fields(f, kHashComment)) {
      const std::string_view keyword = f[0];
      if (!std::isalpha(static_cast<unsigned char>(keyword[0]))) in.fail("expected a keyword, got '{}'", shown(keyword));
      if (iequals(keyword, "End")) break;
      if (iequals(keyword, "MeshVersionFormatted")) {
        const long long version = in.integer(value_after(keyword), "MeshVersionFormatted");
        if (version < 1 || version > 4) in.fail("unsupported MeshVersionFormatted {}", version);
      } else if (iequals(keyword, "Dimension")) {
        const long long dim = in.integer(value_after(keyword), "Dimension");
        if (dim != 3) in.fail("unsupported Dimension {} (only 3-D meshes)", dim);
      } else if (iequals(keyword, "Vertices")) {
        if (have_vertices) in.fail("second Vertices section");
        vertices(in.count(value_after(keyword), 4, "vertex"));
      } else if (iequals(keyword, "Triangles")) {
        elements(mesh.F, in.count(value_after(keyword), 4, "triangle"), "triangle", &mesh.face_refs, late_tri_lines);
      } else if (iequals(keyword, "Tetrahedra")) {
        elements(mesh.T, in.count(value_after(keyword), 5, "tetrahedron"), "tetrahedron", nullptr, late_tet_lines);
        have_tets = true;
      } else {
        // Any other section of libMeshb: a count, then one record per line.
        const std::string_view count = value_after(keyword);
        uint64_t n;
        if (!parse_number(count, n)) in.fail("unknown keyword '{}'", shown(keyword));
        skip_records(in.count(n, 1, keyword), keyword);
      }
    }
    if (!have_vertices) in.fail("no Vertices section");
    if (!have_tets || mesh.T.rows() == 0) in.fail("no tetrahedra (Tetrahedra section missing or empty)");
    check_late(mesh.T, late_tet_lines, "tetrahedron");
    check_late(mesh.F, late_tri_lines, "triangle");
    return std::move(mesh);
  }
};

} // namespace

TetMesh read_medit(std::string_view data, const std::string& name) { return MeditReader(data, name).run(); }

void write_medit(std::ostream& out, const TetMesh& mesh) {
  Sink s(out);
  s.print("MeshVersionFormatted 2\nDimension 3\n\nVertices\n{}\n", mesh.V.rows());
  for (Eigen::Index v = 0; v < mesh.V.rows(); ++v)
    s.print("{:.17g} {:.17g} {:.17g} 0\n", mesh.V(v, 0), mesh.V(v, 1), mesh.V(v, 2));
  if (mesh.F.rows() > 0) {
    s.print("\nTriangles\n{}\n", mesh.F.rows());
    for (Eigen::Index f = 0; f < mesh.F.rows(); ++f)
      s.print("{} {} {} {}\n", mesh.F(f, 0) + 1, mesh.F(f, 1) + 1, mesh.F(f, 2) + 1, face_ref(mesh, f));
  }
  s.print("\nTetrahedra\n{}\n", mesh.T.rows());
  for (Eigen::Index t = 0; t < mesh.T.rows(); ++t)
    s.print("{} {} {} {} 0\n", mesh.T(t, 0) + 1, mesh.T(t, 1) + 1, mesh.T(t, 2) + 1, mesh.T(t, 3) + 1);
  s.print("\nEnd\n");
}

} // namespace dihedra::format::detail
