// SPDX-License-Identifier: GPL-3.0-or-later
// TetGen .node / .ele (/ .face) files (TetGen 1.5 manual, section 5.2). Numbering starts at
// the first node's number (0 or 1) and applies to all three files; attributes, region
// attributes and boundary markers of nodes are skipped. The optional .face file supplies F,
// with its boundary markers as refs.
#include "mesh_formats.hpp"
#include "scanner.hpp"

#include <dihedra/core/file_io.hpp>

#include <filesystem>
#include <memory>

namespace dihedra::format::detail {

namespace {


/// PATH without its .node/.ele extension.
std::string base_of(const std::string& path) { return path.substr(0, path.size() - extension_of(path).size()); }

struct NodeFile {
  Positions V;
  long long first = 0;
};

NodeFile read_node(std::string_view data, const std::string& name) {
  Scanner in(data, name);
  Fields f;
  if (!in.next_fields(f, kHashComment)) in.fail("empty file: expected '<#points> <dimension> <#attributes> <#markers>'");
  if (f.size() < 1 || f.size() > 4) in.fail("expected 1 to 4 numbers in the .node header, got {}", f.size());
  const size_t n = in.count(f[0], 4, "point");
  const long long dim = f.size() > 1 ? in.integer(f[1], "dimension") : 3;
  if (dim != 3) in.fail("unsupported dimension {} (only 3-D points)", dim);
  const long long attributes = f.size() > 2 ? in.integer(f[2], "number of attributes") : 0;
  const long long markers = f.size() > 3 ? in.integer(f[3], "number of boundary markers") : 0;
  if (attributes < 0 || attributes > 1024) in.fail("bad number of attributes {}", attributes);
  if (markers != 0 && markers != 1) in.fail("number of boundary markers must be 0 or 1, got {}", markers);
  if (n == 0) in.fail("no points");
  NodeFile out;
  out.V.resize(static_cast<Eigen::Index>(n), 3);
  const size_t most = 4 + static_cast<size_t>(attributes + markers);
  for (size_t i = 0; i < n; ++i) {
    if (!in.next_fields(f, kHashComment)) in.fail("unexpected end of file: got {} of {} points", i, n);
    if (f.size() < 4 || f.size() > most) in.fail("expected {} numbers for a point, got {}", most, f.size());
    const long long number = in.integer(f[0], "point number");
    if (i == 0) {
      if (number != 0 && number != 1) in.fail("the first point number must be 0 or 1, got {}", number);
      out.first = number;
    } else if (number != out.first + static_cast<long long>(i)) {
      in.fail("expected point number {}, got {} (points must be numbered consecutively)", out.first + static_cast<long long>(i), number);
    }
    for (int c = 0; c < 3; ++c) out.V(static_cast<Eigen::Index>(i), c) = in.coordinate(f[static_cast<size_t>(c) + 1], "point coordinate");
  }
  return out;
}

TetIndices read_ele(std::string_view data, const std::string& name, const NodeFile& nodes) {
  Scanner in(data, name);
  Fields f;
  if (!in.next_fields(f, kHashComment)) in.fail("empty file: expected '<#tetrahedra> <nodes per tet> <#attributes>'");
  if (f.size() < 1 || f.size() > 3) in.fail("expected 1 to 3 numbers in the .ele header, got {}", f.size());
  const size_t n = in.count(f[0], 5, "tetrahedron");
  const long long corners = f.size() > 1 ? in.integer(f[1], "nodes per tetrahedron") : 4;
  const long long attributes = f.size() > 2 ? in.integer(f[2], "number of region attributes") : 0;
  if (corners != 4 && corners != 10) in.fail("nodes per tetrahedron must be 4 or 10, got {}", corners);
  if (attributes < 0 || attributes > 1024) in.fail("bad number of region attributes {}", attributes);
  if (n == 0) in.fail("no tetrahedra");
  TetIndices T(static_cast<Eigen::Index>(n), 4);
  const size_t expected = 1 + static_cast<size_t>(corners + attributes);
  const size_t nv = static_cast<size_t>(nodes.V.rows());
  for (size_t i = 0; i < n; ++i) {
    if (!in.next_fields(f, kHashComment)) in.fail("unexpected end of file: got {} of {} tetrahedra", i, n);
    if (f.size() != expected) in.fail("expected {} numbers for a tetrahedron, got {}", expected, f.size());
    const long long number = in.integer(f[0], "tetrahedron number");
    // Only the 4 corners of a 10-node tet matter: they come first (TetGen manual, -o2).
    for (int c = 0; c < 4; ++c)
      T(static_cast<Eigen::Index>(i), c) =
          in.index(in.integer(f[static_cast<size_t>(c) + 1], "node index"), nodes.first, nv, "tetrahedron", number);
  }
  return T;
}

void read_face(std::string_view data, const std::string& name, const NodeFile& nodes, TetMesh& mesh) {
  Scanner in(data, name);
  Fields f;
  if (!in.next_fields(f, kHashComment)) in.fail("empty file: expected '<#faces> <#markers>'");
  if (f.size() < 1 || f.size() > 2) in.fail("expected 1 or 2 numbers in the .face header, got {}", f.size());
  const size_t n = in.count(f[0], 4, "face");
  const long long markers = f.size() > 1 ? in.integer(f[1], "number of boundary markers") : 0;
  if (markers != 0 && markers != 1) in.fail("number of boundary markers must be 0 or 1, got {}", markers);
  mesh.F.resize(static_cast<Eigen::Index>(n), 3);
  mesh.face_refs.assign(n, 0);
  const size_t expected = 4 + static_cast<size_t>(markers);
  const size_t nv = static_cast<size_t>(nodes.V.rows());
  for (size_t i = 0; i < n; ++i) {
    if (!in.next_fields(f, kHashComment)) in.fail("unexpected end of file: got {} of {} faces", i, n);
    if (f.size() != expected) in.fail("expected {} numbers for a face, got {}", expected, f.size());
    const long long number = in.integer(f[0], "face number");
    for (int c = 0; c < 3; ++c)
      mesh.F(static_cast<Eigen::Index>(i), c) =
          in.index(in.integer(f[static_cast<size_t>(c) + 1], "node index"), nodes.first, nv, "face", number);
    if (markers) mesh.face_refs[i] = static_cast<int>(std::clamp<long long>(in.integer(f[4], "boundary marker"), INT_MIN, INT_MAX));
  }
}

std::string slurp_path(const std::string& path) {
  InputFile file(path);
  return slurp(file.stream(), path);
}

} // namespace

TetMesh read_tetgen(const std::string& path) {
  const std::string base = base_of(path);
  const NodeFile nodes = read_node(slurp_path(base + ".node"), base + ".node");
  TetMesh mesh;
  mesh.T = read_ele(slurp_path(base + ".ele"), base + ".ele", nodes);
  const std::string face = base + ".face";
  if (std::filesystem::is_regular_file(face)) read_face(slurp_path(face), face, nodes, mesh);
  mesh.V = nodes.V;
  return mesh;
}

void write_tetgen(const std::string& path, const TetMesh& mesh) {
  const std::string base = base_of(path);
  // All files are complete on disk before any is renamed into place.
  OutputFile node(base + ".node", false), ele(base + ".ele", false);
  std::unique_ptr<OutputFile> face;
  {
    Sink s(node.stream());
    s.print("{} 3 0 0\n", mesh.V.rows());
    for (Eigen::Index v = 0; v < mesh.V.rows(); ++v)
      s.print("{} {:.17g} {:.17g} {:.17g}\n", v, mesh.V(v, 0), mesh.V(v, 1), mesh.V(v, 2));
  }
  {
    Sink s(ele.stream());
    s.print("{} 4 0\n", mesh.T.rows());
    for (Eigen::Index t = 0; t < mesh.T.rows(); ++t)
      s.print("{} {} {} {} {}\n", t, mesh.T(t, 0), mesh.T(t, 1), mesh.T(t, 2), mesh.T(t, 3));
  }
  if (mesh.F.rows() > 0) {
    face = std::make_unique<OutputFile>(base + ".face", false);
    Sink s(face->stream());
    s.print("{} 1\n", mesh.F.rows());
    for (Eigen::Index f = 0; f < mesh.F.rows(); ++f)
      s.print("{} {} {} {} {}\n", f, mesh.F(f, 0), mesh.F(f, 1), mesh.F(f, 2), face_ref(mesh, f));
  }
  node.commit();
  ele.commit();
  if (face) {
    face->commit();
  } else {
    // A .face left from an earlier mesh of that name would be read back with this one.
    std::error_code ignored;
    std::filesystem::remove(base + ".face", ignored);
  }
}

} // namespace dihedra::format::detail
