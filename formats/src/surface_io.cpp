// SPDX-License-Identifier: GPL-3.0-or-later
// Triangle surfaces: Wavefront .obj, Geomview .off, .stl (ASCII and binary). Polygons are
// fan-split (v0, vi, vi+1). OBJ groups (g/o) become per-triangle labels, numbered in the order
// in which their first face appears; label_names keeps each label's group name. STL repeats
// vertices per facet; identical positions are merged exactly (bit for bit, with -0 = +0).
#include "mesh_formats.hpp"
#include "scanner.hpp"

#include <dihedra/core/file_io.hpp>

#include <array>
#include <bit>
#include <unordered_map>

namespace dihedra::format {

namespace detail {

namespace {

/// Vertices and triangles as they are read, turned into a TriangleMesh at the end.
struct SurfaceBuilder {
  std::vector<double> xyz;
  std::vector<std::array<int, 3>> tris;
  std::vector<int> labels;

  int vertex_count() const { return static_cast<int>(xyz.size() / 3); }
  /// Fan-split polygon `poly` (v0, vi, vi+1), every triangle labelled `label`.
  void polygon(const std::vector<int>& poly, int label, bool labelled) {
    for (size_t i = 1; i + 1 < poly.size(); ++i) {
      tris.push_back({poly[0], poly[i], poly[i + 1]});
      if (labelled) labels.push_back(label);
    }
  }
  TriangleMesh finish(const Scanner& in) {
    if (tris.empty()) in.fail("no faces");
    TriangleMesh mesh;
    mesh.V = Eigen::Map<const Positions>(xyz.data(), vertex_count(), 3);
    mesh.F.resize(static_cast<Eigen::Index>(tris.size()), 3);
    for (size_t t = 0; t < tris.size(); ++t)
      for (int c = 0; c < 3; ++c) mesh.F(static_cast<Eigen::Index>(t), c) = tris[t][static_cast<size_t>(c)];
    mesh.labels = std::move(labels);
    return mesh;
  }
};

} // namespace

TriangleMesh read_obj(std::string_view data, const std::string& name) {
  Scanner in(data, name);
  Fields f;
  SurfaceBuilder out;
  std::unordered_map<std::string, int> group_of_name; // g/o statement name -> group id
  std::vector<std::string> group_names;                // group id -> name
  std::vector<int> label_of_group;                     // group id -> label, -1 until its first face
  int group = -1;                                      // -1: faces before any g/o
  int default_label = -1;
  bool any_group = false;
  std::vector<int> face_group;                         // per triangle, resolved at the end
  std::vector<int> poly;
  while (in.next_fields(f, '#')) {
    const std::string_view kw = f[0];
    if (kw == "v") {
      if (f.size() < 4 || f.size() > 7) in.fail("expected 3 coordinates for a vertex, got {} numbers", f.size() - 1);
      for (size_t c = 1; c <= 3; ++c) out.xyz.push_back(in.coordinate(f[c], "vertex coordinate"));
    } else if (kw == "f") {
      if (f.size() < 4) in.fail("a face needs at least 3 vertices, got {}", f.size() - 1);
      poly.clear();
      const int nv = out.vertex_count();
      for (size_t k = 1; k < f.size(); ++k) {
        const std::string_view ref = f[k].substr(0, f[k].find('/')); // v, v/t, v//n, v/t/n
        const long long v = in.integer(ref, "face vertex");
        const long long i = v > 0 ? v - 1 : nv + v; // negative: relative to the vertices so far
        if (v == 0 || i < 0 || i >= nv)
          in.fail("face vertex {} out of range ({} vertices defined so far)", v, nv);
        poly.push_back(static_cast<int>(i));
      }
      out.polygon(poly, 0, false);
      face_group.resize(out.tris.size(), group);
    } else if (kw == "g" || kw == "o") {
      std::string key; // the rest of the line: names may hold blanks
      if (f.size() > 1) key.assign(f[1].data(), f[f.size() - 1].data() + f[f.size() - 1].size());
      const auto [it, added] = group_of_name.emplace(key, static_cast<int>(label_of_group.size()));
      if (added) {
        label_of_group.push_back(-1);
        group_names.push_back(std::move(key));
      }
      group = it->second;
      any_group = true;
    }
    // vt, vn, vp, usemtl, mtllib, s, l, p and the rest do not shape the surface.
  }
  std::vector<std::string> names;  // label -> its group's name
  if (any_group) {
    // Labels in order of first appearance of a group's faces (unnamed leading faces included).
    int next = 0;
    out.labels.resize(face_group.size());
    for (size_t t = 0; t < face_group.size(); ++t) {
      int& label = face_group[t] < 0 ? default_label : label_of_group[static_cast<size_t>(face_group[t])];
      if (label < 0) {
        label = next++;
        names.push_back(face_group[t] < 0 ? std::string() : group_names[static_cast<size_t>(face_group[t])]);
      }
      out.labels[t] = label;
    }
  }
  TriangleMesh mesh = out.finish(in);
  mesh.label_names = std::move(names);
  return mesh;
}

TriangleMesh read_off(std::string_view data, const std::string& name) {
  Scanner in(data, name);
  Fields f;
  SurfaceBuilder out;
  if (!in.next_fields(f, '#')) in.fail("empty file: expected OFF");
  size_t at = 0; // field of the first count
  const std::string_view head = f[0];
  if (head.size() >= 3 && head.substr(head.size() - 3) == "OFF") {
    // Geomview prefixes: [ST][C][N][4][n]OFF. 4 and n change the dimension: not a 3-D surface.
    if (head.substr(0, head.size() - 3).find_first_not_of("STCN") != std::string_view::npos)
      in.fail("unsupported OFF variant '{}' (only 3-D [ST][C][N]OFF)", shown(head));
    if (f.size() > 1 && iequals(f[1], "BINARY")) in.fail("binary OFF is not supported");
    if (f.size() > 1) at = 1; // "OFF nv nf ne" on one line
    else if (!in.next_fields(f, '#')) in.fail("unexpected end of file: expected the vertex and face counts");
  } else if (!std::isdigit(static_cast<unsigned char>(head[0]))) {
    in.fail("not an OFF file: expected OFF, got '{}'", shown(head));
  }
  if (f.size() - at < 2 || f.size() - at > 3)
    in.fail("expected '<#vertices> <#faces> [<#edges>]', got {} numbers", f.size() - at);
  const size_t nv = in.count(f[at], 3, "vertex");
  const size_t nf = in.count(f[at + 1], 4, "face");
  out.xyz.reserve(3 * nv);
  for (size_t i = 0; i < nv; ++i) {
    if (!in.next_fields(f, '#')) in.fail("unexpected end of file: got {} of {} vertices", i, nv);
    if (f.size() < 3) in.fail("expected 3 coordinates for a vertex, got {}", f.size());
    for (size_t c = 0; c < 3; ++c) out.xyz.push_back(in.coordinate(f[c], "vertex coordinate"));
  }
  std::vector<int> poly;
  for (size_t i = 0; i < nf; ++i) {
    if (!in.next_fields(f, '#')) in.fail("unexpected end of file: got {} of {} faces", i, nf);
    const long long k = in.integer(f[0], "face size");
    if (k < 3) in.fail("face {} has {} vertices (at least 3 needed)", i, k);
    if (static_cast<size_t>(k) + 1 > f.size()) in.fail("face {} announces {} vertices but the line has {}", i, k, f.size() - 1);
    poly.clear();
    for (long long j = 0; j < k; ++j)
      poly.push_back(in.index(in.integer(f[static_cast<size_t>(j) + 1], "face vertex"), 0, nv, "face", static_cast<long long>(i)));
    out.polygon(poly, 0, false);
  }
  return out.finish(in);
}

namespace {

/// Exact vertex merging for STL: bit patterns of the coordinates, -0 folded onto +0.
class VertexMerger {
public:
  explicit VertexMerger(SurfaceBuilder& out) : out_(out) {}
  int add(double x, double y, double z) {
    Key key{bits(x), bits(y), bits(z)};
    const auto [it, added] = index_.emplace(key, out_.vertex_count());
    if (added) out_.xyz.insert(out_.xyz.end(), {x + 0.0, y + 0.0, z + 0.0});
    return it->second;
  }
private:
  using Key = std::array<uint64_t, 3>;
  struct Hash {
    size_t operator()(const Key& k) const {
      uint64_t h = 0x9e3779b97f4a7c15ull;
      for (uint64_t v : k) h = (h ^ v) * 0x100000001b3ull + (h >> 29);
      return static_cast<size_t>(h);
    }
  };
  static uint64_t bits(double v) {
    v += 0.0; // -0 -> +0
    uint64_t b;
    std::memcpy(&b, &v, sizeof b);
    return b;
  }
  SurfaceBuilder& out_;
  std::unordered_map<Key, int, Hash> index_;
};

// Binary STL is little endian by definition; the facets are copied as host floats.
static_assert(std::endian::native == std::endian::little, "the binary STL reader assumes a little-endian host");

TriangleMesh read_stl_binary(std::string_view data, const std::string& name, size_t n) {
  Scanner in(data, name);
  in.report_bytes(true);
  in.skip_bytes(84, "header");
  SurfaceBuilder out;
  VertexMerger merge(out);
  out.tris.reserve(n);
  for (size_t t = 0; t < n; ++t) {
    std::array<float, 12> v; // normal, then 3 corners
    in.read_bytes(v.data(), sizeof v, "facet");
    std::array<int, 3> tri;
    for (int c = 0; c < 3; ++c) {
      const float* p = &v[3 + 3 * static_cast<size_t>(c)];
      if (!std::isfinite(p[0]) || !std::isfinite(p[1]) || !std::isfinite(p[2])) in.fail("facet {}: non-finite vertex coordinate", t);
      tri[static_cast<size_t>(c)] = merge.add(p[0], p[1], p[2]);
    }
    out.tris.push_back(tri);
    in.skip_bytes(2, "attribute byte count");
  }
  return out.finish(in);
}

TriangleMesh read_stl_ascii(std::string_view data, const std::string& name) {
  Scanner in(data, name);
  SurfaceBuilder out;
  VertexMerger merge(out);
  std::string_view tok, line;
  auto expect = [&](std::string_view word) {
    const std::string_view got = in.expect_token(word);
    if (!iequals(got, word)) in.fail("expected '{}', got '{}'", word, shown(got));
  };
  expect("solid");
  in.next_line(line); // the solid's name
  while (in.next_token(tok)) {
    if (iequals(tok, "endsolid") || iequals(tok, "solid")) {
      in.next_line(line);
      continue;
    }
    if (!iequals(tok, "facet")) in.fail("expected 'facet' or 'endsolid', got '{}'", shown(tok));
    expect("normal");
    for (int c = 0; c < 3; ++c) in.expect_token("a normal component"); // unused, may even be nan
    expect("outer");
    expect("loop");
    std::array<int, 3> tri;
    for (int k = 0; k < 3; ++k) {
      expect("vertex");
      std::array<double, 3> p;
      for (size_t c = 0; c < 3; ++c) p[c] = in.coordinate(in.expect_token("a vertex coordinate"), "vertex coordinate");
      tri[static_cast<size_t>(k)] = merge.add(p[0], p[1], p[2]);
    }
    const std::string_view end = in.expect_token("endloop");
    if (iequals(end, "vertex")) in.fail("facet with more than 3 vertices (STL holds triangles)");
    if (!iequals(end, "endloop")) in.fail("expected 'endloop', got '{}'", shown(end));
    expect("endfacet");
    out.tris.push_back(tri);
  }
  return out.finish(in);
}

} // namespace

TriangleMesh read_stl(std::string_view data, const std::string& name) {
  // Binary STL: 80-byte header, u32 count, 50 bytes per facet. Many binary files start with
  // "solid" too, so the size decides (ASCII files never match 84 + 50 n by accident).
  if (data.size() >= 84) {
    uint32_t n;
    std::memcpy(&n, data.data() + 80, 4);
    if (data.size() == 84 + 50 * static_cast<uint64_t>(n)) return read_stl_binary(data, name, n);
  }
  const std::string_view start = trim(data.substr(0, std::min<size_t>(data.size(), 64)));
  if (start.size() >= 5 && iequals(start.substr(0, 5), "solid")) return read_stl_ascii(data, name);
  if (trim(data).empty()) throw FormatError(name + ": byte offset 0: empty file");
  if (data.size() < 84)
    throw FormatError(fmt::format("{}: byte offset 0: not an STL file: no 'solid' keyword and only {} bytes (a binary "
                                  "STL has at least 84)", name, data.size()));
  uint32_t n;
  std::memcpy(&n, data.data() + 80, 4);
  throw FormatError(fmt::format("{}: byte offset 80: not ASCII STL (no 'solid') and the size {} does not match a binary STL "
                                "of {} facets (84 + 50 * {} = {} bytes)",
                                name, data.size(), n, n, 84 + 50 * static_cast<uint64_t>(n)));
}

} // namespace detail

TriangleMesh read_surface(const std::string& path) {
  const std::string ext = extension_of(path);
  if (!is_surface_path(path))
    throw InvalidInput(path + ": unknown surface extension '" + ext + "' (expected .obj, .off or .stl)");
  InputFile file(path);
  const std::string data = detail::slurp(file.stream(), file.display_name());
  if (ext == ".obj") return detail::read_obj(data, file.display_name());
  if (ext == ".off") return detail::read_off(data, file.display_name());
  return detail::read_stl(data, file.display_name());
}

} // namespace dihedra::format
