// SPDX-License-Identifier: GPL-3.0-or-later
// The .glb writer, checked by parsing its output with tinygltf (whose implementation lives in
// formats/src/gltf.cpp; the same configuration macros keep the declarations identical).
#include "mesh_test_util.hpp"

#include <dihedra/core/errors.hpp>
#include <dihedra/format/mesh_io.hpp>

#define TINYGLTF_NO_STB_IMAGE
#define TINYGLTF_NO_STB_IMAGE_WRITE
#define TINYGLTF_NO_EXTERNAL_IMAGE
#include <tiny_gltf.h>

#include <filesystem>

using namespace dihedra;
using namespace dihedra::format;

namespace {

tinygltf::Model load(const std::string& path) {
  tinygltf::Model model;
  tinygltf::TinyGLTF loader;
  std::string err, warn;
  const bool ok = loader.LoadBinaryFromFile(&model, &err, &warn, path);
  INFO(err);
  REQUIRE(ok);
  return model;
}

std::vector<float> floats(const tinygltf::Model& model, int accessor_index) {
  const tinygltf::Accessor& a = model.accessors[static_cast<size_t>(accessor_index)];
  const tinygltf::BufferView& view = model.bufferViews[static_cast<size_t>(a.bufferView)];
  const auto* p = reinterpret_cast<const float*>(model.buffers[0].data.data() + view.byteOffset + a.byteOffset);
  return std::vector<float>(p, p + 3 * a.count);
}

} // namespace

TEST_CASE("format_mesh: glb of a tet mesh boundary parses back") {
  const TetMesh mesh = test::ball_mesh(3);
  const std::string path = test::temp_dir() + "/ball.glb";
  write_tet_mesh(path, mesh);
  const tinygltf::Model model = load(path);
  REQUIRE(model.meshes.size() == 1);
  REQUIRE(model.meshes[0].primitives.size() == 1);
  const tinygltf::Primitive& prim = model.meshes[0].primitives[0];
  CHECK(prim.mode == TINYGLTF_MODE_TRIANGLES);
  const Eigen::Index boundary = boundary_faces(mesh.T).rows();
  REQUIRE(prim.attributes.count("POSITION") == 1);
  REQUIRE(prim.attributes.count("NORMAL") == 1);
  CHECK(prim.attributes.count("COLOR_0") == 0);
  const tinygltf::Accessor& pos = model.accessors[static_cast<size_t>(prim.attributes.at("POSITION"))];
  CHECK(pos.count == static_cast<size_t>(3 * boundary));
  CHECK(pos.componentType == TINYGLTF_COMPONENT_TYPE_FLOAT);
  for (const tinygltf::Accessor& a : model.accessors) {
    CHECK(a.minValues.size() == 3);
    CHECK(a.maxValues.size() == 3);
  }
  // Flat normals: unit length, pointing away from the centre (outward boundary of a ball).
  const std::vector<float> p = floats(model, prim.attributes.at("POSITION"));
  const std::vector<float> n = floats(model, prim.attributes.at("NORMAL"));
  // min/max are exactly the float extremes of the data (viewers check this).
  for (size_t c = 0; c < 3; ++c) {
    float lo = p[c], hi = p[c];
    for (size_t v = 0; v < p.size() / 3; ++v) lo = std::min(lo, p[3 * v + c]), hi = std::max(hi, p[3 * v + c]);
    CHECK(pos.minValues[c] == static_cast<double>(lo));
    CHECK(pos.maxValues[c] == static_cast<double>(hi));
    CHECK(hi > 0.5f);
    CHECK(lo < -0.5f);
  }
  for (size_t v = 0; v < n.size() / 3; ++v) {
    const Eigen::Vector3f nv(n[3 * v], n[3 * v + 1], n[3 * v + 2]), pv(p[3 * v], p[3 * v + 1], p[3 * v + 2]);
    CHECK(nv.norm() == doctest::Approx(1.0f));
    CHECK(nv.dot(pv) > 0);
  }
}

TEST_CASE("format_mesh: glb carries flat per-face colours") {
  TriangleMesh s;
  s.V.resize(4, 3);
  s.V << 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1;
  s.F.resize(4, 3);
  s.F << 0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3;
  FaceColors colors(4, 3);
  colors << 1, 0, 0, 0, 1, 0, 0, 0, 1, 0.5f, 0.5f, 2.0f; // 2.0 is clamped to 1
  const std::string path = test::temp_dir() + "/tet.glb";
  write_glb(path, s, colors);
  const tinygltf::Model model = load(path);
  const tinygltf::Primitive& prim = model.meshes[0].primitives[0];
  REQUIRE(prim.attributes.count("COLOR_0") == 1);
  const std::vector<float> c = floats(model, prim.attributes.at("COLOR_0"));
  REQUIRE(c.size() == 4 * 3 * 3);
  for (int f = 0; f < 4; ++f)
    for (int k = 0; k < 3; ++k)
      for (int ch = 0; ch < 3; ++ch) CHECK(c[static_cast<size_t>(9 * f + 3 * k + ch)] == std::min(colors(f, ch), 1.0f));
  CHECK_THROWS_AS(write_glb(path, s, FaceColors(3, 3)), InvalidInput);
  CHECK_THROWS_AS(write_glb(path, TriangleMesh{}), InvalidInput);
}

TEST_CASE("format_mesh: glb of a tet mesh boundary coloured per tet (write_boundary_glb)") {
  const TetMesh mesh = test::ball_mesh(3);
  const Eigen::Index nt = mesh.T.rows();
  FaceColors tet_colors(nt, 3);
  for (Eigen::Index t = 0; t < nt; ++t)  // a colour that names its tet
    tet_colors.row(t) << static_cast<float>(t) / static_cast<float>(nt), 0.25f, static_cast<float>(t % 7) / 7.0f;
  const std::string path = test::temp_dir() + "/ball_coloured.glb";
  write_boundary_glb(path, mesh, tet_colors);
  const tinygltf::Model model = load(path);
  const tinygltf::Primitive& prim = model.meshes[0].primitives[0];
  REQUIRE(prim.attributes.count("COLOR_0") == 1);
  const std::vector<float> c = floats(model, prim.attributes.at("COLOR_0"));
  std::vector<std::pair<int, int>> face_of_tet;
  const TriIndices F = boundary_faces(mesh.T, &face_of_tet);
  REQUIRE(c.size() == static_cast<size_t>(9 * F.rows()));
  for (Eigen::Index f = 0; f < F.rows(); ++f)
    for (int k = 0; k < 3; ++k)
      for (int ch = 0; ch < 3; ++ch)
        CHECK(c[static_cast<size_t>(9 * f + 3 * k + ch)] == tet_colors(face_of_tet[static_cast<size_t>(f)].first, ch));
  const std::string bad = test::temp_dir() + "/ball_wrong.glb";
  CHECK_THROWS_AS(write_boundary_glb(bad, mesh, FaceColors::Zero(nt - 1, 3)), InvalidInput);
  CHECK_FALSE(std::filesystem::exists(bad));
}
