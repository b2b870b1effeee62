// SPDX-License-Identifier: GPL-3.0-or-later
// Legacy VTK (the "simple legacy format" of the VTK file formats guide), ASCII
// UNSTRUCTURED_GRID. Cells of type 10 (VTK_TETRA) go to T, type 5 (VTK_TRIANGLE) to F; other
// cells are ignored. CELLS may use the classic "n i0 .. in-1" layout or the VTK 5.1
// OFFSETS/CONNECTIVITY layout. The format is free-form (numbers may wrap lines), so it is read
// token by token. Triangle refs travel as CELL_DATA SCALARS named "ref" (our writer puts it
// first; other point/cell attributes are not read).
#include "mesh_formats.hpp"
#include "scanner.hpp"

#include <algorithm>
#include <array>

namespace dihedra::format::detail {

namespace {

constexpr int kVtkTriangle = 5, kVtkTetra = 10;

class VtkReader {
public:
  VtkReader(std::string_view data, const std::string& name) : in_(data, name) {}

  TetMesh run() {
    header();
    std::string_view tok;
    while (in_.next_token(tok)) {
      if (iequals(tok, "POINTS")) points();
      else if (iequals(tok, "CELLS")) cells();
      else if (iequals(tok, "CELL_TYPES")) cell_types();
      else if (iequals(tok, "FIELD")) field();
      else if (iequals(tok, "METADATA")) metadata();
      else if (iequals(tok, "CELL_DATA")) { cell_data(); break; }
      else if (iequals(tok, "POINT_DATA")) break; // attributes: not part of the mesh
      else in_.fail("unexpected keyword '{}' in UNSTRUCTURED_GRID", shown(tok));
    }
    if (!have_points_) in_.fail("no POINTS section");
    if (!have_cells_) in_.fail("no CELLS section");
    if (!have_types_) in_.fail("no CELL_TYPES section");
    return assemble();
  }

private:
  Scanner in_;
  Positions V_;
  bool have_points_ = false, have_cells_ = false, have_types_ = false;
  std::vector<int64_t> offsets_;      // ncells + 1
  std::vector<int> connectivity_;
  std::vector<int> types_;
  std::vector<int> refs_;             // per cell, from CELL_DATA SCALARS ref
  size_t last_index_check_ = 0;       // cells checked against POINTS so far

  void header() {
    std::string_view line;
    if (!in_.next_line(line)) in_.fail("empty file: expected '# vtk DataFile Version x.y'");
    const std::string_view magic = "# vtk DataFile Version";
    if (line.size() < magic.size() || !iequals(line.substr(0, magic.size()), magic))
      in_.fail("not a legacy VTK file: expected '# vtk DataFile Version x.y', got '{}'", shown(line));
    const std::string_view version = trim(line.substr(magic.size()));
    double v;
    if (!parse_number(version, v) || v < 1.0 || v >= 6.0) in_.fail("unsupported VTK version '{}'", shown(version));
    if (!in_.next_line(line)) in_.fail("unexpected end of file: expected the title line");
    const std::string_view encoding = in_.expect_token("ASCII or BINARY");
    if (iequals(encoding, "BINARY")) in_.fail("binary legacy VTK is not supported (write it as ASCII)");
    if (!iequals(encoding, "ASCII")) in_.fail("expected ASCII or BINARY, got '{}'", shown(encoding));
    if (!iequals(in_.expect_token("DATASET"), "DATASET")) in_.fail("expected DATASET");
    const std::string_view dataset = in_.expect_token("a dataset type");
    if (!iequals(dataset, "UNSTRUCTURED_GRID"))
      in_.fail("unsupported dataset '{}' (only UNSTRUCTURED_GRID holds tetrahedra)", shown(dataset));
  }

  size_t count_token(size_t min_bytes, std::string_view what) { return in_.count(in_.expect_token(what), min_bytes, what); }
  long long int_token(std::string_view what) { return in_.integer(in_.expect_token(what), what); }

  void points() {
    if (have_points_) in_.fail("second POINTS section");
    const size_t n = count_token(3, "point");
    const std::string_view type = in_.expect_token("the POINTS data type");
    static constexpr std::array<std::string_view, 10> types{"float", "double", "int", "unsigned_int", "short",
                                                            "unsigned_short", "long", "unsigned_long", "char", "unsigned_char"};
    if (std::none_of(types.begin(), types.end(), [&](std::string_view t) { return iequals(t, type); }))
      in_.fail("unknown POINTS data type '{}'", shown(type));
    V_.resize(static_cast<Eigen::Index>(n), 3);
    for (size_t i = 0; i < n; ++i)
      for (int c = 0; c < 3; ++c) {
        std::string_view tok;
        if (!in_.next_token(tok)) in_.fail("unexpected end of file: got {} of {} points", i, n);
        V_(static_cast<Eigen::Index>(i), c) = in_.coordinate(tok, "point coordinate");
      }
    have_points_ = true;
    check_indices(0);
  }

  /// Point indices of cells [from, ncells) against the POINTS count, once both are known.
  void check_indices(size_t from) {
    if (!have_points_ || !have_cells_) return;
    const size_t ncells = offsets_.size() - 1;
    for (size_t c = std::max(from, last_index_check_); c < ncells; ++c)
      for (int64_t k = offsets_[c]; k < offsets_[c + 1]; ++k) {
        const int v = connectivity_[static_cast<size_t>(k)];
        if (v < 0 || v >= V_.rows()) in_.fail("cell {}: point index {} out of range 0..{}", c, v, V_.rows() - 1);
      }
    last_index_check_ = ncells;
  }

  int point_index(std::string_view tok, size_t cell) {
    const long long v = in_.integer(tok, "point index");
    if (v < 0 || v > INT_MAX || (have_points_ && v >= V_.rows()))
      in_.fail("cell {}: point index {} out of range 0..{}", cell, v, have_points_ ? V_.rows() - 1 : INT_MAX);
    return static_cast<int>(v);
  }

  void cells() {
    if (have_cells_) in_.fail("second CELLS section");
    const size_t a = count_token(1, "cell");
    const size_t b = count_token(1, "cell list size");
    // VTK 5.1: "CELLS <offsets> <connectivity>" then OFFSETS and CONNECTIVITY arrays.
    std::string_view tok = in_.expect_token("cell data");
    if (iequals(tok, "OFFSETS")) {
      if (a == 0) in_.fail("CELLS with OFFSETS needs at least one offset");
      in_.expect_token("the OFFSETS data type");
      offsets_.resize(a);
      for (size_t i = 0; i < a; ++i) {
        const long long o = int_token("offset");
        if (o < 0 || static_cast<size_t>(o) > b || (i > 0 && o < offsets_[i - 1]) || (i == 0 && o != 0))
          in_.fail("offset {} of cell {} is not in increasing order within 0..{}", o, i, b);
        offsets_[i] = o;
      }
      if (static_cast<size_t>(offsets_.back()) != b) in_.fail("last offset {} differs from the connectivity size {}", offsets_.back(), b);
      if (!iequals(in_.expect_token("CONNECTIVITY"), "CONNECTIVITY")) in_.fail("expected CONNECTIVITY after the offsets");
      in_.expect_token("the CONNECTIVITY data type");
      connectivity_.resize(b);
      size_t cell = 0;
      for (size_t k = 0; k < b; ++k) {
        while (static_cast<size_t>(offsets_[cell + 1]) <= k) ++cell;
        connectivity_[k] = point_index(in_.expect_token("a point index"), cell);
      }
    } else {
      // Classic layout: a cells, b integers in all (each cell: its size, then its points).
      if (a > b) in_.fail("CELLS: {} cells cannot fit in a list of {} integers", a, b);
      offsets_.assign(1, 0);
      offsets_.reserve(a + 1);
      connectivity_.reserve(b - a);
      size_t used = 0;
      for (size_t c = 0; c < a; ++c) {
        if (c > 0) tok = in_.expect_token("a cell size");
        const long long k = in_.integer(tok, "cell size");
        used += 1;
        if (k < 0 || static_cast<size_t>(k) > b - used) in_.fail("cell {} of size {} overruns the CELLS list of {} integers", c, k, b);
        used += static_cast<size_t>(k);
        for (long long j = 0; j < k; ++j) connectivity_.push_back(point_index(in_.expect_token("a point index"), c));
        offsets_.push_back(static_cast<int64_t>(connectivity_.size()));
      }
      if (used != b) in_.fail("CELLS announced {} integers but the cells hold {}", b, used);
    }
    have_cells_ = true;
    check_indices(0);
  }

  void cell_types() {
    if (have_types_) in_.fail("second CELL_TYPES section");
    const size_t n = count_token(1, "cell type");
    if (have_cells_ && n != offsets_.size() - 1) in_.fail("CELL_TYPES has {} entries for {} cells", n, offsets_.size() - 1);
    types_.resize(n);
    for (size_t i = 0; i < n; ++i) types_[i] = static_cast<int>(std::clamp<long long>(int_token("a cell type"), INT_MIN, INT_MAX));
    have_types_ = true;
  }

  /// FIELD name n, then n arrays "name components tuples type" with components*tuples values.
  void field() {
    in_.expect_token("the FIELD name");
    const size_t arrays = count_token(4, "field array");
    for (size_t a = 0; a < arrays; ++a) {
      in_.expect_token("a field array name");
      const size_t comps = count_token(0, "field component");
      const size_t tuples = count_token(0, "field tuple");
      in_.expect_token("a field array type");
      const uint64_t values = static_cast<uint64_t>(comps) * tuples;
      in_.count(values, 1, "field value");
      for (uint64_t v = 0; v < values; ++v) in_.expect_token("a field value");
      metadata_if_present();
    }
  }

  /// VTK 5 METADATA blocks end at the first blank line.
  void metadata() {
    std::string_view line;
    in_.next_line(line); // the rest of the METADATA line
    while (in_.next_line(line))
      if (trim(line).empty()) return;
  }
  void metadata_if_present() {
    const size_t at = in_.offset();
    const std::string_view rest = in_.data().substr(at);
    const std::string_view t = trim(rest.substr(0, std::min<size_t>(rest.size(), 32)));
    if (t.size() >= 8 && iequals(t.substr(0, 8), "METADATA")) {
      in_.expect_token("METADATA");
      metadata();
    }
  }

  /// CELL_DATA n: read "SCALARS ref <type> [1]" + "LOOKUP_TABLE <name>" if it comes first.
  void cell_data() {
    const size_t n = count_token(0, "cell data");
    std::string_view tok;
    if (!in_.next_token(tok) || !iequals(tok, "SCALARS")) return;
    if (in_.expect_token("a scalar name") != "ref") return;
    in_.expect_token("the scalar type");
    tok = in_.expect_token("LOOKUP_TABLE");
    if (!iequals(tok, "LOOKUP_TABLE")) {
      if (in_.integer(tok, "number of components") != 1) in_.fail("ref scalars must have 1 component");
      tok = in_.expect_token("LOOKUP_TABLE");
    }
    if (!iequals(tok, "LOOKUP_TABLE")) in_.fail("expected LOOKUP_TABLE, got '{}'", shown(tok));
    in_.expect_token("the lookup table name");
    if (have_cells_ && n != offsets_.size() - 1) in_.fail("CELL_DATA has {} values for {} cells", n, offsets_.size() - 1);
    in_.count(n, 1, "cell data");
    refs_.resize(n);
    for (size_t i = 0; i < n; ++i) refs_[i] = static_cast<int>(std::clamp<long long>(int_token("a ref"), INT_MIN, INT_MAX));
  }

  TetMesh assemble() {
    const size_t ncells = offsets_.size() - 1;
    if (types_.size() != ncells) in_.fail("CELL_TYPES has {} entries for {} cells", types_.size(), ncells);
    check_indices(0);
    TetMesh mesh;
    mesh.V = std::move(V_);
    size_t nt = 0, nf = 0;
    for (size_t c = 0; c < ncells; ++c) {
      const int64_t k = offsets_[c + 1] - offsets_[c];
      if (types_[c] == kVtkTetra || types_[c] == kVtkTriangle) {
        const int64_t want = types_[c] == kVtkTetra ? 4 : 3;
        if (k != want) in_.fail("cell {} of type {} has {} points (expected {})", c, types_[c], k, want);
        ++(types_[c] == kVtkTetra ? nt : nf);
      }
    }
    if (nt == 0) in_.fail("no tetrahedra (VTK cell type 10)");
    mesh.T.resize(static_cast<Eigen::Index>(nt), 4);
    mesh.F.resize(static_cast<Eigen::Index>(nf), 3);
    mesh.face_refs.reserve(nf);
    Eigen::Index t = 0, f = 0;
    for (size_t c = 0; c < ncells; ++c) {
      const int* p = connectivity_.data() + offsets_[c];
      if (types_[c] == kVtkTetra) {
        mesh.T.row(t++) << p[0], p[1], p[2], p[3];
      } else if (types_[c] == kVtkTriangle) {
        mesh.F.row(f++) << p[0], p[1], p[2];
        mesh.face_refs.push_back(refs_.empty() ? 0 : refs_[c]);
      }
    }
    return mesh;
  }
};

} // namespace

TetMesh read_vtk(std::string_view data, const std::string& name) { return VtkReader(data, name).run(); }

void write_vtk(std::ostream& out, const TetMesh& mesh) {
  Sink s(out);
  const auto nv = mesh.V.rows(), nt = mesh.T.rows(), nf = mesh.F.rows();
  s.print("# vtk DataFile Version 3.0\ndihedra tet mesh\nASCII\nDATASET UNSTRUCTURED_GRID\nPOINTS {} double\n", nv);
  for (Eigen::Index v = 0; v < nv; ++v) s.print("{:.17g} {:.17g} {:.17g}\n", mesh.V(v, 0), mesh.V(v, 1), mesh.V(v, 2));
  s.print("CELLS {} {}\n", nt + nf, 5 * nt + 4 * nf);
  for (Eigen::Index t = 0; t < nt; ++t) s.print("4 {} {} {} {}\n", mesh.T(t, 0), mesh.T(t, 1), mesh.T(t, 2), mesh.T(t, 3));
  for (Eigen::Index f = 0; f < nf; ++f) s.print("3 {} {} {}\n", mesh.F(f, 0), mesh.F(f, 1), mesh.F(f, 2));
  s.print("CELL_TYPES {}\n", nt + nf);
  for (Eigen::Index t = 0; t < nt; ++t) s.print("{}\n", kVtkTetra);
  for (Eigen::Index f = 0; f < nf; ++f) s.print("{}\n", kVtkTriangle);
  if (nf > 0) {
    s.print("CELL_DATA {}\nSCALARS ref int 1\nLOOKUP_TABLE default\n", nt + nf);
    for (Eigen::Index t = 0; t < nt; ++t) s.print("0\n");
    for (Eigen::Index f = 0; f < nf; ++f) s.print("{}\n", face_ref(mesh, f));
  }
}

} // namespace dihedra::format::detail
