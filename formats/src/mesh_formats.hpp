// SPDX-License-Identifier: GPL-3.0-or-later
// Private to formats/: the per-format readers and writers behind mesh_io.hpp, and the small
// output helpers they share. Readers take the whole file as a buffer plus its display name.
#pragma once
#include <dihedra/core/errors.hpp>
#include <dihedra/format/mesh_io.hpp>

#include <fmt/format.h>

#include <cmath>
#include <ostream>
#include <string>
#include <string_view>

namespace dihedra::format::detail {

TetMesh read_medit(std::string_view data, const std::string& name);
TetMesh read_gmsh(std::string_view data, const std::string& name);
TetMesh read_vtk(std::string_view data, const std::string& name);
/// The TLC benchmark text (tlc.cpp): the initial positions and the tets.
TetMesh read_tlc(std::string_view data, const std::string& name);
/// `path` names the .node or the .ele; the other (and an optional .face) sit next to it.
TetMesh read_tetgen(const std::string& path);

void write_medit(std::ostream& out, const TetMesh& mesh);
void write_gmsh(std::ostream& out, const TetMesh& mesh, const WriteOptions& options);
void write_vtk(std::ostream& out, const TetMesh& mesh);
/// Writes PATH.node, PATH.ele and (with triangles) PATH.face, each by temp file + rename.
void write_tetgen(const std::string& path, const TetMesh& mesh);

TriangleMesh read_obj(std::string_view data, const std::string& name);
TriangleMesh read_off(std::string_view data, const std::string& name);
TriangleMesh read_stl(std::string_view data, const std::string& name);

/// A writer refuses what no reader would take back: non-finite coordinates, indices out of
/// range, a face_refs size that is neither 0 nor #F. @throw InvalidInput naming `target`
void check_writable(const TetMesh& mesh, const std::string& target);

/// The reference of triangle f (0 when the mesh carries none).
inline int face_ref(const TetMesh& mesh, Eigen::Index f) {
  return mesh.face_refs.empty() ? 0 : mesh.face_refs[static_cast<size_t>(f)];
}

/// Text and binary output through one memory buffer, handed to the stream in large blocks.
class Sink {
public:
  explicit Sink(std::ostream& out) : out_(out) {}
  ~Sink() { flush(); }
  Sink(const Sink&) = delete;
  Sink& operator=(const Sink&) = delete;

  template <class... Args>
  void print(fmt::format_string<Args...> format, Args&&... args) {
    fmt::format_to(std::back_inserter(buffer_), format, std::forward<Args>(args)...);
    if (buffer_.size() > (1u << 20)) flush();
  }
  /// Raw value in host byte order (Gmsh binary is native order; its marker records it).
  template <class T>
  void binary(T value) {
    const char* p = reinterpret_cast<const char*>(&value);
    buffer_.append(p, p + sizeof(T));
    if (buffer_.size() > (1u << 20)) flush();
  }
  void flush() {
    out_.write(buffer_.data(), static_cast<std::streamsize>(buffer_.size()));
    buffer_.clear();
  }

private:
  std::ostream& out_;
  fmt::memory_buffer buffer_;
};

} // namespace dihedra::format::detail
