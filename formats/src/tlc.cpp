// SPDX-License-Identifier: GPL-3.0-or-later
// The text input of the "lifting simplices to find injectivity" benchmark (Du et al. 2020, TLC):
//   nv dim / nv rest positions / nv dim / nv initial positions / ntet 4 / ntet tets (0-based)
//   / nh / nh handle ids.
// Read as the mesh to repair: the INITIAL (tangled) positions with the tets; the rest positions
// and handles are checked for shape but not kept (the handles of the benchmark files are the
// boundary vertices, which `angles-edit optimize` fixes anyway).
#include "mesh_formats.hpp"
#include "scanner.hpp"

namespace dihedra::format::detail {

namespace {

size_t header(Scanner& in, Fields& f, size_t columns, const char* what) {
  if (!in.next_fields(f, '#')) in.fail("unexpected end of file: expected the {} header '<count> {}'", what, columns);
  if (f.size() != 2) in.fail("expected '<count> {}' before the {}, got {} fields", columns, what, f.size());
  if (in.integer(f[1], "column count") != static_cast<long long>(columns))
    in.fail("the {} must have {} columns, the header says {}", what, columns, shown(f[1]));
  return in.count(f[0], columns, what);
}

Positions positions(Scanner& in, Fields& f, const char* what) {
  const size_t n = header(in, f, 3, what);
  Positions V(static_cast<Eigen::Index>(n), 3);
  for (size_t i = 0; i < n; ++i) {
    if (!in.next_fields(f, '#')) in.fail("unexpected end of file: got {} of {} {}", i, n, what);
    if (f.size() != 3) in.fail("expected 3 coordinates, got {}", f.size());
    for (int c = 0; c < 3; ++c) V(static_cast<Eigen::Index>(i), c) = in.coordinate(f[c], "vertex coordinate");
  }
  return V;
}

} // namespace

TetMesh read_tlc(std::string_view data, const std::string& name) {
  Scanner in(data, name);
  Fields f;
  const Positions rest = positions(in, f, "rest positions");
  TetMesh mesh;
  mesh.V = positions(in, f, "initial positions");
  if (mesh.V.rows() != rest.rows())
    in.fail("{} initial positions for {} rest positions", mesh.V.rows(), rest.rows());
  const size_t nv = static_cast<size_t>(mesh.V.rows());
  const size_t nt = header(in, f, 4, "tets");
  if (nt == 0) in.fail("no tetrahedra");
  mesh.T.resize(static_cast<Eigen::Index>(nt), 4);
  for (size_t t = 0; t < nt; ++t) {
    if (!in.next_fields(f, '#')) in.fail("unexpected end of file: got {} of {} tets", t, nt);
    if (f.size() != 4) in.fail("tet {}: expected 4 vertex ids, got {}", t, f.size());
    for (int c = 0; c < 4; ++c)
      mesh.T(static_cast<Eigen::Index>(t), c) =
          in.index(in.integer(f[c], "tet vertex"), 0, nv, "tet", static_cast<long long>(t));
  }
  if (!in.next_fields(f, '#')) in.fail("unexpected end of file: expected the handle count");
  if (f.size() != 1) in.fail("expected '<#handles>', got {} fields", f.size());
  const size_t nh = in.count(f[0], 1, "handle");
  for (size_t h = 0; h < nh; ++h) {
    if (!in.next_fields(f, '#')) in.fail("unexpected end of file: got {} of {} handles", h, nh);
    if (f.size() != 1) in.fail("handle {}: expected one vertex id, got {} fields", h, f.size());
    in.index(in.integer(f[0], "handle"), 0, nv, "handle", static_cast<long long>(h));
  }
  if (in.next_fields(f, '#')) in.fail("unexpected content after the {} handles", nh);
  return mesh;
}

} // namespace dihedra::format::detail
