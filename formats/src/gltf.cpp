// SPDX-License-Identifier: GPL-3.0-or-later
// Binary glTF 2.0 (.glb) of a triangle surface, for viewing. Every triangle gets its own three
// vertices so that the normal (and colour) stays flat per face; no index buffer is needed.
// Positions are float with min/max (the glTF 2.0 spec requires them on POSITION, and viewers
// use them for the bounding box). This is the only translation unit with tinygltf's code.
#define TINYGLTF_IMPLEMENTATION
#define TINYGLTF_NO_STB_IMAGE
#define TINYGLTF_NO_STB_IMAGE_WRITE
#define TINYGLTF_NO_EXTERNAL_IMAGE
#include <tiny_gltf.h>

#include "mesh_formats.hpp"

#include <dihedra/core/file_io.hpp>

#include <Eigen/Geometry>

#include <sstream>

namespace dihedra::format {

namespace {

using Floats3 = std::vector<std::array<float, 3>>;

/// Append `values` to the buffer as one buffer view + accessor (VEC3 float with min/max).
int add_vec3(tinygltf::Model& model, const Floats3& values) {
  auto& bytes = model.buffers[0].data;
  const size_t offset = bytes.size();
  bytes.resize(offset + values.size() * sizeof(values[0]));
  std::memcpy(bytes.data() + offset, values.data(), values.size() * sizeof(values[0]));

  tinygltf::BufferView view;
  view.buffer = 0;
  view.byteOffset = offset;
  view.byteLength = values.size() * sizeof(values[0]);
  view.target = TINYGLTF_TARGET_ARRAY_BUFFER;
  model.bufferViews.push_back(view);

  tinygltf::Accessor accessor;
  accessor.bufferView = static_cast<int>(model.bufferViews.size()) - 1;
  accessor.componentType = TINYGLTF_COMPONENT_TYPE_FLOAT;
  accessor.type = TINYGLTF_TYPE_VEC3;
  accessor.count = values.size();
  accessor.minValues.assign(3, std::numeric_limits<double>::infinity());
  accessor.maxValues.assign(3, -std::numeric_limits<double>::infinity());
  for (const auto& v : values)
    for (size_t c = 0; c < 3; ++c) {
      accessor.minValues[c] = std::min<double>(accessor.minValues[c], v[c]);
      accessor.maxValues[c] = std::max<double>(accessor.maxValues[c], v[c]);
    }
  model.accessors.push_back(accessor);
  return static_cast<int>(model.accessors.size()) - 1;
}

} // namespace

void write_glb(const std::string& path, const TriangleMesh& surface, const FaceColors& colors) {
  const Eigen::Index nf = surface.F.rows();
  if (nf == 0) throw InvalidInput("cannot write " + path + ": the surface has no triangles");
  if (colors.rows() != 0 && colors.rows() != nf)
    throw InvalidInput(fmt::format("cannot write {}: {} colours for {} triangles", path, colors.rows(), nf));
  if (!colors.allFinite()) throw InvalidInput("cannot write " + path + ": non-finite colours");
  for (Eigen::Index f = 0; f < nf; ++f)
    for (int c = 0; c < 3; ++c)
      if (surface.F(f, c) < 0 || surface.F(f, c) >= surface.V.rows())
        throw InvalidInput(fmt::format("cannot write {}: triangle {} uses vertex {} but there are {} vertices", path, f,
                                       surface.F(f, c), surface.V.rows()));
  if (!surface.V.allFinite()) throw InvalidInput("cannot write " + path + ": non-finite vertex coordinates");

  Floats3 positions, normals, rgb;
  positions.reserve(static_cast<size_t>(3 * nf));
  normals.reserve(static_cast<size_t>(3 * nf));
  for (Eigen::Index f = 0; f < nf; ++f) {
    const Eigen::Vector3d a = surface.V.row(surface.F(f, 0)), b = surface.V.row(surface.F(f, 1)), c = surface.V.row(surface.F(f, 2));
    Eigen::Vector3d n = (b - a).cross(c - a);
    // glTF requires unit normals; a zero-area triangle gets an arbitrary unit one.
    n = n.norm() > 0 ? Eigen::Vector3d(n.normalized()) : Eigen::Vector3d::UnitZ();
    const std::array<float, 3> nn{static_cast<float>(n.x()), static_cast<float>(n.y()), static_cast<float>(n.z())};
    for (const Eigen::Vector3d* p : {&a, &b, &c}) {
      positions.push_back({static_cast<float>(p->x()), static_cast<float>(p->y()), static_cast<float>(p->z())});
      normals.push_back(nn);
    }
    if (colors.rows() > 0) {
      const std::array<float, 3> col{std::clamp(colors(f, 0), 0.f, 1.f), std::clamp(colors(f, 1), 0.f, 1.f),
                                     std::clamp(colors(f, 2), 0.f, 1.f)};
      rgb.insert(rgb.end(), {col, col, col});
    }
  }

  tinygltf::Model model;
  model.asset.version = "2.0";
  model.asset.generator = "dihedra";
  model.buffers.resize(1);
  tinygltf::Primitive primitive;
  primitive.mode = TINYGLTF_MODE_TRIANGLES;
  primitive.attributes["POSITION"] = add_vec3(model, positions);
  primitive.attributes["NORMAL"] = add_vec3(model, normals);
  if (!rgb.empty()) primitive.attributes["COLOR_0"] = add_vec3(model, rgb);
  tinygltf::Mesh mesh;
  mesh.primitives.push_back(primitive);
  model.meshes.push_back(mesh);
  tinygltf::Node node;
  node.mesh = 0;
  model.nodes.push_back(node);
  tinygltf::Scene scene;
  scene.nodes.push_back(0);
  model.scenes.push_back(scene);
  model.defaultScene = 0;

  // Serialize in memory first: the output file appears only when the whole glb exists.
  std::ostringstream glb;
  tinygltf::TinyGLTF writer;
  if (!writer.WriteGltfSceneToStream(&model, glb, false, true)) throw IoError(path + ": glTF serialization failed");
  OutputFile out(path, true);
  const std::string bytes = glb.str();
  out.stream().write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  out.commit();
}

} // namespace dihedra::format
