// SPDX-License-Identifier: GPL-3.0-or-later
// Format dispatch by extension, and the checks every writer shares.
#include "mesh_formats.hpp"
#include "scanner.hpp"

#include <dihedra/core/file_io.hpp>

#include <istream>
#include <utility>
#include <vector>

namespace dihedra::format {

TetFormat tet_format_of(const std::string& path) {
  const std::string ext = extension_of(path);
  if (ext == ".mesh") return TetFormat::medit;
  if (ext == ".msh") return TetFormat::gmsh;
  if (ext == ".vtk") return TetFormat::vtk;
  if (ext == ".node" || ext == ".ele") return TetFormat::tetgen;
  if (ext == ".tlc" || ext == ".txt") return TetFormat::tlc;
  throw InvalidInput(path + ": unknown tet mesh extension '" + ext +
                     "' (expected .mesh, .msh, .vtk, .node, .ele, or .tlc/.txt to read)");
}

bool is_surface_path(const std::string& path) {
  const std::string ext = extension_of(path);
  return ext == ".obj" || ext == ".off" || ext == ".stl";
}

TetMesh read_tet_mesh(const std::string& path) {
  const TetFormat format = tet_format_of(path);
  if (format == TetFormat::tetgen) return detail::read_tetgen(path);
  InputFile file(path);
  return read_tet_mesh(file.stream(), format, file.display_name());
}

TetMesh read_tet_mesh(std::istream& in, TetFormat format, const std::string& name) {
  const std::string data = detail::slurp(in, name);
  switch (format) {
    case TetFormat::medit: return detail::read_medit(data, name);
    case TetFormat::gmsh: return detail::read_gmsh(data, name);
    case TetFormat::vtk: return detail::read_vtk(data, name);
    case TetFormat::tlc: return detail::read_tlc(data, name);
    case TetFormat::tetgen: break;
  }
  throw InvalidInput(name + ": TetGen meshes are two files (.node and .ele); read them by path");
}

void write_tet_mesh(const std::string& path, const TetMesh& mesh, const WriteOptions& options) {
  if (path == "-" || path.empty()) {  // a pipe stage: Medit, the text format every reader here takes
    OutputFile out("-", false);
    write_tet_mesh(out.stream(), mesh, TetFormat::medit, options);
    out.commit();
    return;
  }
  if (extension_of(path) == ".glb") return write_boundary_glb(path, mesh);
  const TetFormat format = tet_format_of(path);
  if (format == TetFormat::tlc) throw InvalidInput(path + ": the TLC benchmark format is read only: write .mesh, .msh, .vtk or .node");
  detail::check_writable(mesh, path);
  if (format == TetFormat::tetgen) return detail::write_tetgen(path, mesh);
  OutputFile out(path, format == TetFormat::gmsh && options.gmsh_binary);
  write_tet_mesh(out.stream(), mesh, format, options);
  out.commit();
}

void write_boundary_glb(const std::string& path, const TetMesh& mesh, const FaceColors& tet_colors) {
  detail::check_writable(mesh, path);
  if (tet_colors.rows() != 0 && tet_colors.rows() != mesh.T.rows())
    throw InvalidInput(fmt::format("cannot write {}: {} tet colours for {} tets", path, tet_colors.rows(), mesh.T.rows()));
  TriangleMesh surface;
  surface.V = mesh.V;
  std::vector<std::pair<int, int>> face_of_tet;
  surface.F = boundary_faces(mesh.T, &face_of_tet);
  FaceColors colors;
  if (tet_colors.rows() != 0) {
    colors.resize(surface.F.rows(), 3);
    for (Eigen::Index f = 0; f < surface.F.rows(); ++f) colors.row(f) = tet_colors.row(face_of_tet[static_cast<size_t>(f)].first);
  }
  write_glb(path, surface, colors);
}

void write_tet_mesh(std::ostream& out, const TetMesh& mesh, TetFormat format, const WriteOptions& options) {
  detail::check_writable(mesh, "output");
  switch (format) {
    case TetFormat::medit: return detail::write_medit(out, mesh);
    case TetFormat::gmsh: return detail::write_gmsh(out, mesh, options);
    case TetFormat::vtk: return detail::write_vtk(out, mesh);
    case TetFormat::tlc: throw InvalidInput("the TLC benchmark format is read only: write .mesh, .msh, .vtk or .node");
    case TetFormat::tetgen: break;
  }
  throw InvalidInput("TetGen meshes are two files (.node and .ele); write them by path");
}

namespace detail {

namespace {
template <class Indices>
void check_indices(const Indices& X, Eigen::Index n, const char* what, const std::string& target) {
  for (Eigen::Index r = 0; r < X.rows(); ++r)
    for (Eigen::Index c = 0; c < X.cols(); ++c)
      if (X(r, c) < 0 || X(r, c) >= n)
        throw InvalidInput(fmt::format("cannot write {}: {} {} uses vertex {} but there are {} vertices", target,
                                       what, r, X(r, c), n));
}
} // namespace

void check_writable(const TetMesh& mesh, const std::string& target) {
  if (!mesh.V.allFinite()) throw InvalidInput("cannot write " + target + ": non-finite vertex coordinates");
  check_indices(mesh.T, mesh.V.rows(), "tetrahedron", target);
  check_indices(mesh.F, mesh.V.rows(), "triangle", target);
  if (!mesh.face_refs.empty() && mesh.face_refs.size() != static_cast<size_t>(mesh.F.rows()))
    throw InvalidInput(fmt::format("cannot write {}: {} face refs for {} triangles", target, mesh.face_refs.size(),
                                   mesh.F.rows()));
}

} // namespace detail
} // namespace dihedra::format
