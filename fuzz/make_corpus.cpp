// SPDX-License-Identifier: GPL-3.0-or-later
// Seed corpus of the fuzz targets, made from the project's own code and files (no outside data):
// generated cube meshes written by every mesh writer (Medit, Gmsh 4.1/2.2 ASCII/binary, VTK,
// TetGen), their angle fields (.daf with every chunk kind, formats/examples/one_tet.daf),
// compressed fields of every coding (.dafq), the bundled data/sphere.off and a small
// tetrahedron as OBJ/OFF/STL, prescriptions and polycube labels.
//   make_corpus OUT_DIR SOURCE_DIR     writes OUT_DIR/<target>/seed_*
#include "fuzz_readers.hpp"
#include "mesh_formats.hpp"

#include <dihedra/angles/summary.hpp>
#include <dihedra/apps/quantize.hpp>
#include <dihedra/format/angle_field.hpp>
#include <dihedra/format/compressed_field.hpp>

#include <fmt/format.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <sstream>
#include <string>

namespace fs = std::filesystem;
using namespace dihedra;

namespace {

std::string g_out;
int g_count = 0;

void seed(std::string_view target, const std::string& name, const std::string& bytes) {
  const fs::path dir = fs::path(g_out) / std::string(target);
  fs::create_directories(dir);
  std::ofstream(dir / ("seed_" + name), std::ios::binary) << bytes;
  ++g_count;
}

std::string slurp(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

/// n^3 cubes of 6 tets (Kuhn), positively oriented, with the boundary triangles (refs 1..6).
TetMesh cube(int n) {
  TetMesh m;
  const int k = n + 1;
  m.V.resize(k * k * k, 3);
  auto id = [k](int x, int y, int z) { return x + k * (y + k * z); };
  for (int z = 0; z < k; ++z)
    for (int y = 0; y < k; ++y)
      for (int x = 0; x < k; ++x) m.V.row(id(x, y, z)) << x / double(n), y / double(n), z / double(n) * 0.9;
  std::vector<std::array<int, 4>> tets;
  const int paths[6][3] = {{0, 1, 2}, {0, 2, 1}, {1, 0, 2}, {1, 2, 0}, {2, 0, 1}, {2, 1, 0}};
  for (int z = 0; z < n; ++z)
    for (int y = 0; y < n; ++y)
      for (int x = 0; x < n; ++x)
        for (const auto& p : paths) {
          int c[3] = {x, y, z};
          std::array<int, 4> t{};
          t[0] = id(c[0], c[1], c[2]);
          for (int s = 0; s < 3; ++s) {
            ++c[p[s]];
            t[s + 1] = id(c[0], c[1], c[2]);
          }
          const Eigen::Vector3d a = m.V.row(t[0]), b = m.V.row(t[1]), d = m.V.row(t[2]), e = m.V.row(t[3]);
          if ((b - a).cross(d - a).dot(e - a) < 0) std::swap(t[2], t[3]);
          tets.push_back(t);
        }
  m.T.resize(static_cast<Eigen::Index>(tets.size()), 4);
  for (size_t i = 0; i < tets.size(); ++i)
    for (int j = 0; j < 4; ++j) m.T(static_cast<Eigen::Index>(i), j) = tets[i][j];
  return m;
}

TetMesh with_boundary(TetMesh m) {
  const TriIndices F = boundary_faces(m.T);
  m.F = F;
  m.face_refs.assign(static_cast<size_t>(F.rows()), 0);
  for (Eigen::Index f = 0; f < F.rows(); ++f) m.face_refs[static_cast<size_t>(f)] = 1 + static_cast<int>(f % 6);
  return m;
}

std::string written(const TetMesh& m, format::TetFormat f, format::WriteOptions o = {}) {
  std::ostringstream out;
  format::write_tet_mesh(out, m, f, o);
  return out.str();
}

std::string surface_obj(const TriangleMesh& s) {
  std::string out = "# dihedra seed\no seed\n";
  for (Eigen::Index v = 0; v < s.V.rows(); ++v) out += fmt::format("v {} {} {}\n", s.V(v, 0), s.V(v, 1), s.V(v, 2));
  for (Eigen::Index f = 0; f < s.F.rows(); ++f) {
    if (f == s.F.rows() / 2) out += "g second\n";
    out += fmt::format("f {} {}/1 {}//1\n", s.F(f, 0) + 1, s.F(f, 1) + 1, s.F(f, 2) + 1);
  }
  return out;
}
std::string surface_off(const TriangleMesh& s) {
  std::string out = fmt::format("OFF\n{} {} 0\n", s.V.rows(), s.F.rows());
  for (Eigen::Index v = 0; v < s.V.rows(); ++v) out += fmt::format("{} {} {}\n", s.V(v, 0), s.V(v, 1), s.V(v, 2));
  for (Eigen::Index f = 0; f < s.F.rows(); ++f) out += fmt::format("3 {} {} {}\n", s.F(f, 0), s.F(f, 1), s.F(f, 2));
  return out;
}
std::string surface_stl_ascii(const TriangleMesh& s) {
  std::string out = "solid seed\n";
  for (Eigen::Index f = 0; f < s.F.rows(); ++f) {
    out += " facet normal 0 0 0\n  outer loop\n";
    for (int k = 0; k < 3; ++k) {
      const auto v = s.F(f, k);
      out += fmt::format("   vertex {} {} {}\n", s.V(v, 0), s.V(v, 1), s.V(v, 2));
    }
    out += "  endloop\n endfacet\n";
  }
  return out + "endsolid seed\n";
}
std::string surface_stl_binary(const TriangleMesh& s) {
  std::string out(80, ' ');
  out.replace(0, 11, "binary seed");
  auto put = [&out](const auto v) { out.append(reinterpret_cast<const char*>(&v), sizeof v); };
  put(static_cast<std::uint32_t>(s.F.rows()));
  for (Eigen::Index f = 0; f < s.F.rows(); ++f) {
    for (int c = 0; c < 3; ++c) put(0.0f);
    for (int k = 0; k < 3; ++k)
      for (int c = 0; c < 3; ++c) put(static_cast<float>(s.V(s.F(f, k), c)));
    put(std::uint16_t{0});
  }
  return out;
}

std::string field_bytes(const format::AngleField& f) {
  std::ostringstream out;
  format::write_angle_field(out, f, "seed.daf");
  return out.str();
}

} // namespace

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: make_corpus OUT_DIR SOURCE_DIR\n");
    return 2;
  }
  g_out = argv[1];
  const fs::path source = argv[2];
  using fuzz::kTargetNames;
  auto name_of = [](fuzz::Target t) { return kTargetNames[static_cast<size_t>(t)]; };
  try {
    // --- Tet meshes in every writer's format ---
    const TetMesh small = cube(1), mid = with_boundary(cube(2));
    for (const auto& [tag, m] : {std::pair{"1", small}, std::pair{"2", mid}}) {
      const std::string t = tag;
      seed(name_of(fuzz::Target::medit), t + ".mesh", written(m, format::TetFormat::medit));
      seed(name_of(fuzz::Target::vtk), t + ".vtk", written(m, format::TetFormat::vtk));
      for (const bool v22 : {false, true})
        for (const bool binary : {false, true})
          seed(name_of(fuzz::Target::gmsh), t + (v22 ? "_22" : "_41") + (binary ? "_bin" : "_ascii") + ".msh",
               written(m, format::TetFormat::gmsh, {v22, binary}));
      const fs::path tmp = fs::path(g_out) / "tmp_tetgen";
      format::detail::write_tetgen(tmp.string(), m);
      std::string pair = slurp(tmp.string() + ".node") + std::string(1, '\0') + slurp(tmp.string() + ".ele");
      if (fs::exists(tmp.string() + ".face")) pair += std::string(1, '\0') + slurp(tmp.string() + ".face");
      for (const char* ext : {".node", ".ele", ".face"}) fs::remove(tmp.string() + ext);
      seed(name_of(fuzz::Target::tetgen), t + ".node_ele", pair);
      // TLC: rest positions, initial positions, tets, handles.
      std::string tlc = fmt::format("{} 3\n", m.V.rows());
      for (int pass = 0; pass < 2; ++pass) {
        if (pass) tlc += fmt::format("{} 3\n", m.V.rows());
        for (Eigen::Index v = 0; v < m.V.rows(); ++v) tlc += fmt::format("{} {} {}\n", m.V(v, 0), m.V(v, 1), pass ? -m.V(v, 2) : m.V(v, 2));
      }
      tlc += fmt::format("{} 4\n", m.T.rows());
      for (Eigen::Index i = 0; i < m.T.rows(); ++i) tlc += fmt::format("{} {} {} {}\n", m.T(i, 0), m.T(i, 1), m.T(i, 2), m.T(i, 3));
      tlc += "2\n0\n1\n";
      seed(name_of(fuzz::Target::tlc), t + ".tlc", tlc);
    }

    // --- Angle fields: the golden example, a field with every chunk kind ---
    const std::string one_tet = slurp(source / "formats/examples/one_tet.daf");
    seed(name_of(fuzz::Target::angle_field), "one_tet.daf", one_tet);
    seed(name_of(fuzz::Target::daf_hexdump), "one_tet.daf", one_tet);
    format::AngleField plain = angles::angle_field_of(small);
    plain.provenance.push_back("make_corpus");
    format::AngleField full = plain;
    full.edge_sums.push_back({full.tets(0, 0), full.tets(0, 1), std::numbers::pi});
    full.corner_angles.push_back({full.tets(0, 0), full.tets(0, 1), full.tets(0, 2), 1.0});
    full.theta_bound = 0.1;
    full.fixed_vertices.push_back({0, Eigen::Vector3d(0, 0, 0)});
    full.face_labels.push_back({small.T(0, 1), small.T(0, 2), small.T(0, 3), 4});
    format::Similarity sim;
    sim.volume = 0.9;
    sim.weights = {0.5, 0.5};
    sim.reference = small.V;
    full.similarity = sim;
    full.unknown_chunks.push_back({"zzzz", {1, 2, 3}});
    const std::string full_bytes = field_bytes(full);
    for (const auto t : {fuzz::Target::angle_field, fuzz::Target::daf_hexdump}) {
      seed(name_of(t), "plain.daf", field_bytes(plain));
      seed(name_of(t), "full.daf", full_bytes);
    }
    seed(name_of(fuzz::Target::angle_field), "two_fields.daf", field_bytes(plain) + one_tet);

    // --- Compressed fields, every coding and context ---
    format::AngleField bigger = angles::angle_field_of(mid);
    int q = 0;
    for (const int bits : {0, 2, 4})
      for (const bool entropy : {false, true})
        for (const bool omit : {false, true}) {
          apps::QuantizeOptions o;
          o.bits = bits;
          o.entropy = entropy;
          o.omit_closing = omit;
          o.order = q % 2 ? apps::TetOrdering::traversal : apps::TetOrdering::keep;
          if (q % 3 == 0) o.boundary_bits = 3;
          if (entropy) o.context = static_cast<apps::IndexContext>(q % 5);
          std::ostringstream out;
          format::CompressedField file = apps::quantize(q % 2 ? bigger : plain, o).file;
          if (q % 4 == 1) file.theta_bound = 0.01;  // chunk bnds (1.1)
          format::write_compressed_field(out, file, "seed.dafq");
          seed(name_of(fuzz::Target::compressed_field), fmt::format("{}.dafq", q++), out.str());
        }

    // --- Surfaces: data/sphere.off and a tetrahedron ---
    TriangleMesh tet;
    tet.V = small.V.topRows(4);
    tet.F.resize(4, 3);
    tet.F << 0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3;
    const TriangleMesh sphere = format::read_surface((source / "data/sphere.off").string());
    seed(name_of(fuzz::Target::off), "sphere.off", slurp(source / "data/sphere.off"));
    for (const auto& [tag, s] : {std::pair{"tet", tet}, std::pair{"sphere", sphere}}) {
      const std::string t = tag;
      seed(name_of(fuzz::Target::obj), t + ".obj", surface_obj(s));
      seed(name_of(fuzz::Target::off), t + ".off", surface_off(s));
      seed(name_of(fuzz::Target::stl), t + "_ascii.stl", surface_stl_ascii(s));
      seed(name_of(fuzz::Target::stl), t + "_binary.stl", surface_stl_binary(s));
    }

    // --- Prescriptions (first byte: bit 0 corners, bit 1 degrees) and polycube labels ---
    const std::string p(name_of(fuzz::Target::prescriptions));
    seed(p, "edges_rad", std::string(1, '\0') + "# edge sums\n0 1 3.141592653589793\n1 2 4.71238898038469 # valence 3\n\n2 3 1e0\n");
    seed(p, "edges_deg", std::string(1, '\2') + "0 1 180\n5\t9\t2.7e2\n");
    seed(p, "corners_rad", std::string(1, '\1') + "0 5 9 1.0471975511965976\n5 9 0 1.0471975511965976\n");
    seed(p, "corners_deg", std::string(1, '\3') + "# corners\n0 1 2 60\n1 2 0 60 # comment\n");
    const std::string l(name_of(fuzz::Target::polycube_labels));
    seed(l, "bare", "# bare form\n+Z\n+z\n-X\n0\n5\n");
    seed(l, "explicit", "# explicit form\n0 12 7 +Z\n12 13 7 +Z\n3 4 9 -X\n1 2 3 4\n");
  } catch (const std::exception& e) {
    std::fprintf(stderr, "make_corpus: %s\n", e.what());
    return 1;
  }
  std::fprintf(stderr, "make_corpus: %d seeds in %s\n", g_count, g_out.c_str());
  return 0;
}
