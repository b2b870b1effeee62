// SPDX-License-Identifier: GPL-3.0-or-later
// The bodies of the libFuzzer targets, one per reader (issue 10): fuzz_main.cpp makes one
// libFuzzer binary per target (fuzz/CMakeLists.txt), tests/format_regressions replays the
// inputs that once failed through the same code. A reader may refuse any input by throwing
// dihedra::Error (FormatError, InvalidInput, IoError); anything else is a bug the fuzzer reports:
// a crash, a sanitizer finding, another exception type (std::out_of_range from a parse, a
// std::bad_alloc / malloc limit from a size taken on trust), or a broken promise checked below
// (a mesh read with an index out of range or a non-finite coordinate, a field the reader takes
// that validate() or a write/read round trip refuses).
#include <dihedra/core/errors.hpp>
#include <dihedra/format/angle_field.hpp>
#include <dihedra/format/compressed_field.hpp>
#include <dihedra/format/prescription_text.hpp>

#include <dihedra/format/polycube_labels.hpp>
#include <dihedra/apps/quantize.hpp>

#include "fuzz_readers.hpp"
#include "mesh_formats.hpp"  // formats/src: the per-format readers on a buffer

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <string_view>
#include <unistd.h>

namespace {

using namespace dihedra;
using fuzz::Target;

[[noreturn]] void broken(const char* what) {
  std::fprintf(stderr, "fuzz: broken promise: %s\n", what);
  std::abort();
}

void check_mesh(const TetMesh& m) {
  if (m.T.rows() == 0) broken("a tet mesh without tets was accepted");
  if (!m.V.allFinite()) broken("a non-finite coordinate was accepted");
  for (Eigen::Index t = 0; t < m.T.rows(); ++t)
    for (int k = 0; k < 4; ++k)
      if (m.T(t, k) < 0 || m.T(t, k) >= m.V.rows()) broken("a tet index out of range was accepted");
  for (Eigen::Index f = 0; f < m.F.rows(); ++f)
    for (int k = 0; k < 3; ++k)
      if (m.F(f, k) < 0 || m.F(f, k) >= m.V.rows()) broken("a triangle index out of range was accepted");
  // What a reader takes, the Medit writer writes and reader reads back.
  std::ostringstream out;
  format::write_tet_mesh(out, m, format::TetFormat::medit);
  const TetMesh back = format::detail::read_medit(out.str(), "round-trip.mesh");
  if (back.T != m.T || back.V != m.V) broken("the Medit round trip changed the mesh");
}

void check_surface(const TriangleMesh& s) {
  if (!s.V.allFinite()) broken("a non-finite surface coordinate was accepted");
  for (Eigen::Index f = 0; f < s.F.rows(); ++f)
    for (int k = 0; k < 3; ++k)
      if (s.F(f, k) < 0 || s.F(f, k) >= s.V.rows()) broken("a surface index out of range was accepted");
  if (!s.labels.empty() && static_cast<Eigen::Index>(s.labels.size()) != s.F.rows()) broken("labels are not one per triangle");
}

void check_field(const format::AngleField& field) {
  format::validate(field, "fuzz.daf");  // the reader's rules applied to memory: must agree
  std::ostringstream out;
  format::write_angle_field(out, field, "fuzz.daf");
  std::istringstream in(out.str());
  const format::AngleField back = format::read_angle_field(in, "round-trip.daf");
  if (back.tets != field.tets || back.n_vertices != field.n_vertices) broken("the .daf round trip changed the tets");
  for (Eigen::Index i = 0; i < field.angles.size(); ++i)
    if (std::memcmp(&back.angles.data()[i], &field.angles.data()[i], sizeof(double)) != 0)
      broken("the .daf round trip changed an angle");
}

/// Inputs of the file-based readers (TetGen pairs, path-only readers) go through a private
/// folder of this process.
std::string scratch(const std::string& name) {
  static const std::string dir = [] {
    const auto d = std::filesystem::temp_directory_path() / ("dihedra-fuzz-" + std::to_string(getpid()));
    std::filesystem::create_directories(d);
    return d.string();
  }();
  return dir + "/" + name;
}
void write_file(const std::string& path, std::string_view bytes) {
  std::ofstream(path, std::ios::binary).write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

void one_input(Target target, std::string_view data) {
  const std::string name = "fuzz";
  switch (target) {
  case Target::angle_field: {  // .daf
  std::istringstream in{std::string(data)};
  const format::AngleField field = format::read_angle_field(in, name);
  check_field(field);
  break;
  }
  case Target::daf_hexdump:  // the diagnostic dump never throws
  (void)format::hexdump_angle_field(std::vector<std::uint8_t>(data.begin(), data.end()), 8);
    break;
  case Target::medit:
    check_mesh(format::detail::read_medit(data, name));
    break;
  case Target::gmsh:
    check_mesh(format::detail::read_gmsh(data, name));
    break;
  case Target::vtk:
    check_mesh(format::detail::read_vtk(data, name));
    break;
  case Target::tlc:
    check_mesh(format::detail::read_tlc(data, name));
    break;
  case Target::tetgen: {  // .node, then a 0 byte, then .ele (and a 0 byte and .face)
  const auto first = data.find('\0');
  const std::string_view node = data.substr(0, first);
  std::string_view ele = first == std::string_view::npos ? std::string_view{} : data.substr(first + 1);
  std::string_view face;
  bool has_face = false;
  if (const auto second = ele.find('\0'); second != std::string_view::npos) {
    face = ele.substr(second + 1);
    ele = ele.substr(0, second);
    has_face = true;
  }
  const std::string base = scratch("m");
  write_file(base + ".node", node);
  write_file(base + ".ele", ele);
  if (has_face) write_file(base + ".face", face);
  else std::filesystem::remove(base + ".face");
  check_mesh(format::detail::read_tetgen(base + ".ele"));
  break;
  }
  case Target::obj:
    check_surface(format::detail::read_obj(data, name));
    break;
  case Target::off:
    check_surface(format::detail::read_off(data, name));
    break;
  case Target::stl:
    check_surface(format::detail::read_stl(data, name));
    break;
  case Target::compressed_field: {  // .dafq, then decoded as angles-quantize --decode does
  std::istringstream in{std::string(data)};
  const format::CompressedField file = format::read_compressed_field(in, name);
  format::validate(file, name);
  const format::AngleField field = apps::dequantize(file, name);
  format::validate(field, name);
  break;
  }
  case Target::prescriptions: {  // the first byte picks edges or corners, and the unit
  if (data.empty()) return;
  const auto unit = (data[0] & 2) ? format::AngleUnit::degrees : format::AngleUnit::radians;
  std::istringstream in{std::string(data.substr(1))};
  if (data[0] & 1) {
    for (const auto& c : format::read_corner_prescriptions(in, name, unit))
      if (!(std::isfinite(c.value) && c.value > 0) || c.a < 0 || c.b < 0 || c.c < 0) broken("a bad corner was accepted");
  } else {
    for (const auto& e : format::read_edge_prescriptions(in, name, unit))
      if (!(std::isfinite(e.value) && e.value > 0) || e.a < 0 || e.b < 0 || e.a == e.b) broken("a bad edge sum was accepted");
  }
  break;
  }
  case Target::polycube_labels: {  // formats/POLYCUBE_LABELS.md
  const format::LabelFile file = format::parse_label_file(std::string(data), name);
  for (const int l : file.labels)
    if (l < 0 || l > 5) broken("a label out of 0..5 was accepted");
  for (const auto& t : file.triangles)
    if (t.label < 0 || t.label > 5 || t.a < 0 || t.b < 0 || t.c < 0) broken("a bad explicit label was accepted");
  break;
  }
  }
}

} // namespace

namespace dihedra::fuzz {

bool run_one(Target target, std::string_view data) {
  try {
    one_input(target, data);
    return true;
  } catch (const dihedra::Error&) {
    return false;  // a refusal: what every bad input must get
  }
}

} // namespace dihedra::fuzz
