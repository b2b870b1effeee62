// SPDX-License-Identifier: GPL-3.0-or-later
// Gmsh .msh, versions 2.2 and 4.1, ASCII and binary (Gmsh reference manual, "MSH file
// format"). Tetrahedra (element type 4) go to T, triangles (type 2) to F with a reference:
// the physical tag (2.2: first element tag; 4.1: first physical tag of the surface entity in
// $Entities, else the entity tag). Other element types and unknown sections are skipped.
// Node tags may be sparse and in any order; they are mapped to 0..n-1 in file order.
#include "mesh_formats.hpp"
#include "scanner.hpp"

#include <algorithm>
#include <array>
#include <map>
#include <unordered_map>

namespace dihedra::format::detail {

namespace {

constexpr int kTriangle = 2, kTetrahedron = 4;

/// Nodes per element for the Gmsh element types 1-31, 92 and 93 (manual, "MSH file format",
/// element types); binary files need it to step over elements we do not keep. 0: unknown.
int nodes_of_type(long long type) {
  static constexpr std::array<int, 32> table{0, 2, 3, 4, 4, 8, 6, 5, 3, 6, 9, 10, 27, 18, 14, 1,
                                             8, 20, 15, 13, 9, 10, 12, 15, 15, 21, 4, 5, 6, 20, 35, 56};
  if (type >= 1 && type <= 31) return table[static_cast<size_t>(type)];
  if (type == 92) return 64;
  if (type == 93) return 125;
  return 0;
}

/// Node tags to 0-based indices: a dense table when the tag range is compact (the usual case,
/// a lookup per element corner), else a sorted list.
class TagMap {
public:
  void reserve(size_t n) { tags_.reserve(n); }
  void add(long long tag) { tags_.push_back(tag); }
  size_t size() const { return tags_.size(); }

  void build(const Scanner& in) {
    if (tags_.empty()) return;
    const auto [lo, hi] = std::minmax_element(tags_.begin(), tags_.end());
    min_ = *lo;
    const unsigned long long range = static_cast<unsigned long long>(*hi) - static_cast<unsigned long long>(*lo);
    if (range < 4 * tags_.size() + 1024) {
      dense_.assign(static_cast<size_t>(range) + 1, -1);
      for (size_t i = 0; i < tags_.size(); ++i) {
        int& slot = dense_[static_cast<size_t>(tags_[i] - min_)];
        if (slot >= 0) in.fail("node tag {} is defined twice", tags_[i]);
        slot = static_cast<int>(i);
      }
      return;
    }
    sorted_.resize(tags_.size());
    for (size_t i = 0; i < tags_.size(); ++i) sorted_[i] = {tags_[i], static_cast<int>(i)};
    std::sort(sorted_.begin(), sorted_.end());
    for (size_t i = 1; i < sorted_.size(); ++i)
      if (sorted_[i].first == sorted_[i - 1].first) in.fail("node tag {} is defined twice", sorted_[i].first);
  }

  /// Index of `tag`, or -1 when no node has it.
  int find(long long tag) const {
    if (!dense_.empty()) {
      // Unsigned difference: no signed overflow for any tag the file may hold.
      const unsigned long long at = static_cast<unsigned long long>(tag) - static_cast<unsigned long long>(min_);
      if (tag < min_ || at >= dense_.size()) return -1;
      return dense_[static_cast<size_t>(at)];
    }
    const auto it = std::lower_bound(sorted_.begin(), sorted_.end(), std::pair<long long, int>{tag, INT_MIN});
    return it != sorted_.end() && it->first == tag ? it->second : -1;
  }

private:
  std::vector<long long> tags_;
  long long min_ = 0;
  std::vector<int> dense_;
  std::vector<std::pair<long long, int>> sorted_;
};

class GmshReader {
public:
  GmshReader(std::string_view data, const std::string& name) : in_(data, name) {}

  TetMesh run() {
    if (!in_.next_fields(f_, '\0')) in_.fail("empty file: expected $MeshFormat");
    if (f_[0] != "$MeshFormat") in_.fail("expected $MeshFormat, got '{}'", shown(f_[0]));
    header();
    while (in_.next_fields(f_, '\0')) {
      const std::string_view tok = f_[0];
      if (tok.size() < 2 || tok[0] != '$') in_.fail("expected a section such as $Nodes, got '{}'", shown(tok));
      const std::string section(tok.substr(1));
      if (section == "Nodes") {
        if (have_nodes_) in_.fail("second $Nodes section");
        major_ == 2 ? nodes22() : nodes41();
        tags_.build(in_);
        have_nodes_ = true;
      } else if (section == "Elements") {
        if (!have_nodes_) in_.fail("$Elements before $Nodes");
        major_ == 2 ? elements22() : elements41();
      } else if (section == "Entities" && major_ == 4) {
        entities41();
      } else if (section == "MeshFormat") {
        in_.fail("second $MeshFormat section");
      } else {
        if (!in_.skip_past("\n$End" + section)) in_.fail("section ${} has no $End{}", shown(section), shown(section));
        std::string_view rest;
        in_.next_line(rest);
        continue;
      }
      expect_end(section);
    }
    if (!have_nodes_) in_.fail("no $Nodes section");
    if (tets_.empty()) in_.fail("no tetrahedra (Gmsh element type 4)");
    return assemble();
  }

private:
  Scanner in_;
  Fields f_;
  int major_ = 0;
  bool binary_ = false;
  size_t size_bytes_ = 8; // sizeof(size_t) of the writer, 4.1 binary
  bool have_nodes_ = false;
  TagMap tags_;
  Positions V_;
  std::unordered_map<long long, int> surface_physical_;
  std::vector<std::array<int, 4>> tets_;
  std::vector<std::array<int, 3>> tris_;
  std::vector<int> refs_;

  void header() {
    if (!in_.next_fields(f_, '\0')) in_.fail("unexpected end of file in $MeshFormat");
    if (f_.size() != 3) in_.fail("expected 'version file-type data-size' in $MeshFormat, got {} fields", f_.size());
    const std::string_view version = f_[0];
    if (version == "2" || version == "2.0" || version == "2.1" || version == "2.2") major_ = 2;
    else if (version == "4.1") major_ = 4;
    else if (version == "4" || version == "4.0") in_.fail("MSH version {} is not supported (re-save as 4.1 or 2.2)", version);
    else in_.fail("unsupported MSH version '{}' (2.2 and 4.1 are read)", shown(version));
    const long long type = in_.integer(f_[1], "file-type");
    if (type != 0 && type != 1) in_.fail("file-type must be 0 (ASCII) or 1 (binary), got {}", type);
    binary_ = type == 1;
    const long long data_size = in_.integer(f_[2], "data-size");
    if (binary_) {
      if (major_ == 2 && data_size != 8) in_.fail("binary MSH 2 with data-size {} is not supported (8 is)", data_size);
      if (major_ == 4 && data_size != 8 && data_size != 4) in_.fail("binary MSH 4.1 data-size must be 4 or 8, got {}", data_size);
      size_bytes_ = static_cast<size_t>(data_size);
      in_.report_bytes(true);
      const auto one = in_.read_binary<int32_t>("endianness marker");
      if (one == 0x01000000) in_.fail("big-endian binary MSH files are not supported");
      if (one != 1) in_.fail("bad endianness marker {} (expected 1)", one);
    }
    expect_end("MeshFormat");
  }

  void expect_end(const std::string& section) {
    std::string_view line;
    if (!in_.next_content_line(line, '\0')) in_.fail("unexpected end of file: expected $End{}", section);
    if (line != "$End" + section) in_.fail("expected $End{}, got '{}'", section, shown(line));
  }

  // --- small readers that work in both encodings ---------------------------------------
  void fields(size_t n, std::string_view what) {
    if (!in_.next_fields(f_, '\0')) in_.fail("unexpected end of file: expected {}", what);
    if (f_.size() != n) in_.fail("expected {} numbers for {}, got {}", n, what, f_.size());
  }
  uint64_t size_value(std::string_view what) {
    return size_bytes_ == 8 ? in_.read_binary<uint64_t>(what) : in_.read_binary<uint32_t>(what);
  }
  /// One count from an ASCII field or a binary size_t, checked against the bytes left.
  size_t count(size_t field, size_t min_bytes, std::string_view what) {
    return binary_ ? in_.count(size_value(what), min_bytes, what) : in_.count(f_[field], min_bytes, what);
  }
  size_t single_count(size_t min_bytes, std::string_view what) {
    fields(1, what);
    return in_.count(f_[0], min_bytes, what);
  }
  double binary_coordinate(std::string_view what) {
    const double x = in_.read_binary<double>(what);
    if (!std::isfinite(x)) in_.fail("non-finite coordinate ({})", what);
    return x;
  }
  int node(long long tag, long long element, const char* what) {
    const int index = tags_.find(tag);
    if (index < 0) in_.fail("{} {}: unknown node tag {}", what, element, tag);
    return index;
  }
  void add_element(long long type, long long tag, const long long* nodes, int ref) {
    if (type == kTetrahedron) {
      std::array<int, 4> t;
      for (int c = 0; c < 4; ++c) t[static_cast<size_t>(c)] = node(nodes[c], tag, "tetrahedron");
      tets_.push_back(t);
    } else {
      std::array<int, 3> t;
      for (int c = 0; c < 3; ++c) t[static_cast<size_t>(c)] = node(nodes[c], tag, "triangle");
      tris_.push_back(t);
      refs_.push_back(ref);
    }
  }

  // --- MSH 2.2 --------------------------------------------------------------------------
  void nodes22() {
    const size_t n = single_count(binary_ ? 28 : 4, "node");
    V_.resize(static_cast<Eigen::Index>(n), 3);
    tags_.reserve(n);
    for (size_t i = 0; i < n; ++i) {
      const auto r = static_cast<Eigen::Index>(i);
      if (binary_) {
        tags_.add(in_.read_binary<int32_t>("node tag"));
        for (int c = 0; c < 3; ++c) V_(r, c) = binary_coordinate("node coordinate");
      } else {
        if (!in_.next_fields(f_, '\0')) in_.fail("unexpected end of file: got {} of {} nodes", i, n);
        if (f_.size() != 4) in_.fail("expected 4 numbers for a node, got {}", f_.size());
        tags_.add(in_.integer(f_[0], "node tag"));
        for (int c = 0; c < 3; ++c) V_(r, c) = in_.coordinate(f_[static_cast<size_t>(c) + 1], "node coordinate");
      }
    }
  }

  void elements22() {
    const size_t m = single_count(binary_ ? 16 : 4, "element");
    if (!binary_) {
      for (size_t i = 0; i < m; ++i) {
        if (!in_.next_fields(f_, '\0')) in_.fail("unexpected end of file: got {} of {} elements", i, m);
        if (f_.size() < 3) in_.fail("expected 'tag type ntags ...' for an element, got {} numbers", f_.size());
        const long long tag = in_.integer(f_[0], "element tag");
        const long long type = in_.integer(f_[1], "element type");
        if (type != kTetrahedron && type != kTriangle) continue;
        const long long ntags = in_.integer(f_[2], "number of tags");
        const int nn = nodes_of_type(type);
        if (ntags < 0 || ntags > 64) in_.fail("element {}: bad number of tags {}", tag, ntags);
        const size_t expected = 3 + static_cast<size_t>(ntags) + static_cast<size_t>(nn);
        if (f_.size() != expected)
          in_.fail("expected {} numbers for a {} with {} tags, got {}", expected,
                   type == kTetrahedron ? "tetrahedron" : "triangle", ntags, f_.size());
        const int ref = ntags > 0 ? static_cast<int>(in_.integer(f_[3], "physical tag")) : 0;
        std::array<long long, 4> nodes{};
        for (int c = 0; c < nn; ++c) nodes[static_cast<size_t>(c)] = in_.integer(f_[3 + static_cast<size_t>(ntags + c)], "node tag");
        add_element(type, tag, nodes.data(), ref);
      }
      return;
    }
    // Binary: blocks of elements of one type with the same number of tags.
    for (size_t done = 0; done < m;) {
      const auto type = in_.read_binary<int32_t>("element block type");
      const auto follow = in_.read_binary<int32_t>("element block size");
      const auto ntags = in_.read_binary<int32_t>("element block tag count");
      const int nn = nodes_of_type(type);
      if (nn == 0) in_.fail("unknown element type {} (cannot step over it in a binary file)", type);
      if (follow <= 0 || static_cast<size_t>(follow) > m - done)
        in_.fail("element block of {} elements does not fit the {} elements announced", follow, m);
      if (ntags < 0 || ntags > 64) in_.fail("bad number of element tags {}", ntags);
      const size_t record = 1 + static_cast<size_t>(ntags) + static_cast<size_t>(nn);
      in_.count(static_cast<uint64_t>(follow), record * 4, "element");
      std::vector<int32_t> values(record);
      for (int32_t e = 0; e < follow; ++e) {
        in_.read_bytes(values.data(), record * 4, "element");
        if (type != kTetrahedron && type != kTriangle) continue;
        std::array<long long, 4> nodes{};
        for (int c = 0; c < nn; ++c) nodes[static_cast<size_t>(c)] = values[1 + static_cast<size_t>(ntags + c)];
        add_element(type, values[0], nodes.data(), ntags > 0 ? values[1] : 0);
      }
      done += static_cast<size_t>(follow);
    }
  }

  // --- MSH 4.1 --------------------------------------------------------------------------
  /// Block header "entityDim entityTag X count" (X = parametric flag or element type).
  struct Block { long long dim, tag, kind; uint64_t count; };
  Block block_header(std::string_view what) {
    if (binary_) {
      Block b;
      b.dim = in_.read_binary<int32_t>(what);
      b.tag = in_.read_binary<int32_t>(what);
      b.kind = in_.read_binary<int32_t>(what);
      b.count = size_value(what);
      return b;
    }
    fields(4, what);
    uint64_t n;
    if (!parse_number(f_[3], n)) in_.fail("expected a count in {}, got '{}'", what, shown(f_[3]));
    return {in_.integer(f_[0], "entity dimension"), in_.integer(f_[1], "entity tag"), in_.integer(f_[2], what), n};
  }

  void entities41() {
    if (!binary_) fields(4, "entity counts");
    std::array<size_t, 4> n{};
    const size_t min_bytes = binary_ ? 4 + 24 + size_bytes_ : 4;
    for (size_t d = 0; d < 4; ++d) n[d] = count(d, min_bytes, "entity");
    for (size_t d = 0; d < 4; ++d)
      for (size_t e = 0; e < n[d]; ++e) {
        if (binary_) {
          const auto tag = in_.read_binary<int32_t>("entity tag");
          in_.skip_bytes(d == 0 ? 24 : 48, "entity coordinates");
          const size_t nphys = in_.count(size_value("physical tag count"), 4, "physical tag");
          for (size_t p = 0; p < nphys; ++p) {
            const auto phys = in_.read_binary<int32_t>("physical tag");
            if (d == 2 && p == 0) surface_physical_[tag] = phys;
          }
          if (d > 0) in_.skip_bytes(4 * static_cast<uint64_t>(in_.count(size_value("bounding entity count"), 4, "bounding entity")), "bounding entities");
          continue;
        }
        if (!in_.next_fields(f_, '\0')) in_.fail("unexpected end of file in $Entities");
        const size_t first_phys = d == 0 ? 4 : 7; // points: tag x y z; others: tag + bounding box
        if (f_.size() <= first_phys) in_.fail("expected at least {} numbers for an entity, got {}", first_phys + 1, f_.size());
        if (d != 2) continue;
        const long long nphys = in_.integer(f_[first_phys], "physical tag count");
        if (nphys < 0 || f_.size() < first_phys + 1 + static_cast<size_t>(nphys))
          in_.fail("surface entity: {} physical tags announced, {} numbers on the line", nphys, f_.size());
        if (nphys > 0)
          surface_physical_[in_.integer(f_[0], "entity tag")] = static_cast<int>(in_.integer(f_[first_phys + 1], "physical tag"));
      }
  }

  void nodes41() {
    if (!binary_) fields(4, "the $Nodes header");
    const size_t blocks = count(0, binary_ ? 12 + size_bytes_ : 4, "node entity block");
    const size_t n = count(1, binary_ ? size_bytes_ + 24 : 4, "node");
    if (binary_) { size_value("minimum node tag"); size_value("maximum node tag"); }
    V_.resize(static_cast<Eigen::Index>(n), 3);
    tags_.reserve(n);
    size_t done = 0;
    for (size_t b = 0; b < blocks; ++b) {
      const Block block = block_header("node block header");
      if (block.dim < 0 || block.dim > 3) in_.fail("node block {}: bad entity dimension {}", b + 1, block.dim);
      if (block.kind != 0 && block.kind != 1) in_.fail("node block {}: parametric flag must be 0 or 1, got {}", b + 1, block.kind);
      if (block.count > n - done) in_.fail("node block {} holds {} nodes, beyond the {} announced", b + 1, block.count, n);
      const size_t k = static_cast<size_t>(block.count);
      const size_t per_node = 3 + (block.kind ? static_cast<size_t>(block.dim) : 0);
      for (size_t i = 0; i < k; ++i) {
        if (binary_) {
          const uint64_t tag = size_value("node tag");
          if (tag > static_cast<uint64_t>(LLONG_MAX)) in_.fail("node tag {} too large", tag);
          tags_.add(static_cast<long long>(tag));
        } else {
          fields(1, "a node tag");
          tags_.add(in_.integer(f_[0], "node tag"));
        }
      }
      for (size_t i = 0; i < k; ++i) {
        const auto r = static_cast<Eigen::Index>(done + i);
        if (binary_) {
          for (int c = 0; c < 3; ++c) V_(r, c) = binary_coordinate("node coordinate");
          in_.skip_bytes(8 * (per_node - 3), "parametric coordinates");
        } else {
          fields(per_node, "a node");
          for (int c = 0; c < 3; ++c) V_(r, c) = in_.coordinate(f_[static_cast<size_t>(c)], "node coordinate");
        }
      }
      done += k;
    }
    if (done != n) in_.fail("the node blocks hold {} nodes but the header announced {}", done, n);
  }

  void elements41() {
    if (!binary_) fields(4, "the $Elements header");
    const size_t blocks = count(0, binary_ ? 12 + size_bytes_ : 4, "element entity block");
    const size_t m = count(1, binary_ ? 2 * size_bytes_ : 2, "element");
    if (binary_) { size_value("minimum element tag"); size_value("maximum element tag"); }
    std::vector<uint64_t> values;
    size_t done = 0;
    for (size_t b = 0; b < blocks; ++b) {
      const Block block = block_header("element block header");
      const long long type = block.kind;
      if (block.count > m - done) in_.fail("element block {} holds {} elements, beyond the {} announced", b + 1, block.count, m);
      const size_t k = static_cast<size_t>(block.count);
      const int nn = nodes_of_type(type);
      const bool keep = type == kTetrahedron || type == kTriangle;
      int ref = 0;
      if (type == kTriangle) {
        const auto it = surface_physical_.find(block.tag);
        ref = it != surface_physical_.end() ? it->second : static_cast<int>(block.tag);
      }
      if (binary_) {
        if (nn == 0) in_.fail("unknown element type {} (cannot step over it in a binary file)", type);
        const size_t record = (1 + static_cast<size_t>(nn)) * size_bytes_;
        in_.count(block.count, record, "element");
        if (!keep) {
          in_.skip_bytes(static_cast<uint64_t>(k) * record, "elements");
        } else {
          values.resize(1 + static_cast<size_t>(nn));
          std::array<long long, 4> nodes{};
          for (size_t e = 0; e < k; ++e) {
            for (auto& v : values) v = size_value("element");
            for (int c = 0; c < nn; ++c) nodes[static_cast<size_t>(c)] = static_cast<long long>(std::min<uint64_t>(values[1 + static_cast<size_t>(c)], LLONG_MAX));
            add_element(type, static_cast<long long>(values[0]), nodes.data(), ref);
          }
        }
      } else {
        for (size_t e = 0; e < k; ++e) {
          if (!in_.next_fields(f_, '\0')) in_.fail("unexpected end of file: element block {} ends after {} of {} elements", b + 1, e, k);
          if (!keep) continue;
          if (f_.size() != 1 + static_cast<size_t>(nn))
            in_.fail("expected {} numbers for a {}, got {}", 1 + nn, type == kTetrahedron ? "tetrahedron" : "triangle", f_.size());
          std::array<long long, 4> nodes{};
          for (int c = 0; c < nn; ++c) nodes[static_cast<size_t>(c)] = in_.integer(f_[1 + static_cast<size_t>(c)], "node tag");
          add_element(type, in_.integer(f_[0], "element tag"), nodes.data(), ref);
        }
      }
      done += k;
    }
    if (done != m) in_.fail("the element blocks hold {} elements but the header announced {}", done, m);
  }

  TetMesh assemble() {
    TetMesh mesh;
    mesh.V = std::move(V_);
    mesh.T.resize(static_cast<Eigen::Index>(tets_.size()), 4);
    for (size_t t = 0; t < tets_.size(); ++t)
      for (int c = 0; c < 4; ++c) mesh.T(static_cast<Eigen::Index>(t), c) = tets_[t][static_cast<size_t>(c)];
    mesh.F.resize(static_cast<Eigen::Index>(tris_.size()), 3);
    for (size_t t = 0; t < tris_.size(); ++t)
      for (int c = 0; c < 3; ++c) mesh.F(static_cast<Eigen::Index>(t), c) = tris_[t][static_cast<size_t>(c)];
    mesh.face_refs = std::move(refs_);
    return mesh;
  }
};

// --- writer ------------------------------------------------------------------------------

/// Triangles grouped for Gmsh: one surface entity per distinct ref (tags 1.. in ascending ref
/// order) and, for 4.1 element blocks, runs of consecutive triangles with the same ref so that
/// the file keeps the triangle order.
struct SurfaceGroups {
  std::map<int, int> entity_of_ref;
  std::vector<std::pair<Eigen::Index, Eigen::Index>> runs; // [begin, end)

  explicit SurfaceGroups(const TetMesh& mesh) {
    for (Eigen::Index f = 0; f < mesh.F.rows(); ++f) entity_of_ref.emplace(face_ref(mesh, f), 0);
    int tag = 0;
    for (auto& [ref, entity] : entity_of_ref) entity = ++tag;
    for (Eigen::Index f = 0; f < mesh.F.rows();) {
      Eigen::Index g = f + 1;
      while (g < mesh.F.rows() && face_ref(mesh, g) == face_ref(mesh, f)) ++g;
      runs.emplace_back(f, g);
      f = g;
    }
  }
};

class GmshWriter {
public:
  GmshWriter(std::ostream& out, const TetMesh& mesh, const WriteOptions& o)
      : s_(out), mesh_(mesh), groups_(mesh), binary_(o.gmsh_binary), v22_(o.gmsh_v22) {
    if (mesh.V.rows() > 0) {
      lo_ = mesh.V.colwise().minCoeff();
      hi_ = mesh.V.colwise().maxCoeff();
    }
  }

  void write() {
    s_.print("$MeshFormat\n{} {} 8\n", v22_ ? "2.2" : "4.1", binary_ ? 1 : 0);
    if (binary_) {
      s_.binary<int32_t>(1);
      s_.print("\n");
    }
    s_.print("$EndMeshFormat\n");
    if (v22_) {
      nodes22();
      elements22();
    } else {
      entities41();
      nodes41();
      elements41();
    }
  }

private:
  Sink s_;
  const TetMesh& mesh_;
  SurfaceGroups groups_;
  bool binary_, v22_;
  Eigen::RowVector3d lo_ = Eigen::RowVector3d::Zero(), hi_ = Eigen::RowVector3d::Zero();

  int entity(Eigen::Index f) const { return groups_.entity_of_ref.at(face_ref(mesh_, f)); }
  void coordinates(Eigen::Index v) {
    if (binary_) {
      for (int c = 0; c < 3; ++c) s_.binary<double>(mesh_.V(v, c));
    } else {
      s_.print("{:.17g} {:.17g} {:.17g}\n", mesh_.V(v, 0), mesh_.V(v, 1), mesh_.V(v, 2));
    }
  }
  void size_values(std::initializer_list<uint64_t> values) {
    for (uint64_t v : values) binary_ ? s_.binary<uint64_t>(v) : s_.print("{} ", v);
    if (!binary_) s_.print("\n");
  }

  void nodes22() {
    const auto n = mesh_.V.rows();
    s_.print("$Nodes\n{}\n", n);
    for (Eigen::Index v = 0; v < n; ++v) {
      if (binary_) s_.binary<int32_t>(static_cast<int32_t>(v + 1));
      else s_.print("{} ", v + 1);
      coordinates(v);
    }
    s_.print("{}$EndNodes\n", binary_ ? "\n" : "");
  }

  void elements22() {
    // Tags: physical = ref (triangles) or 1 (tets); elementary = surface entity + 1, volume 1.
    const auto nf = mesh_.F.rows(), nt = mesh_.T.rows();
    s_.print("$Elements\n{}\n", nf + nt);
    auto header = [&](int type, Eigen::Index count) {
      if (binary_ && count > 0) for (int v : {type, static_cast<int>(count), 2}) s_.binary<int32_t>(v);
    };
    auto element = [&](Eigen::Index id, int type, int physical, int elementary, const int* nodes, int nn) {
      if (binary_) {
        for (int v : {static_cast<int>(id), physical, elementary}) s_.binary<int32_t>(v);
        for (int c = 0; c < nn; ++c) s_.binary<int32_t>(nodes[c] + 1);
        return;
      }
      s_.print("{} {} 2 {} {}", id, type, physical, elementary);
      for (int c = 0; c < nn; ++c) s_.print(" {}", nodes[c] + 1);
      s_.print("\n");
    };
    header(kTriangle, nf);
    for (Eigen::Index f = 0; f < nf; ++f) {
      const std::array<int, 3> tri{mesh_.F(f, 0), mesh_.F(f, 1), mesh_.F(f, 2)};
      element(f + 1, kTriangle, face_ref(mesh_, f), entity(f) + 1, tri.data(), 3);
    }
    header(kTetrahedron, nt);
    for (Eigen::Index t = 0; t < nt; ++t) {
      const std::array<int, 4> tet{mesh_.T(t, 0), mesh_.T(t, 1), mesh_.T(t, 2), mesh_.T(t, 3)};
      element(nf + t + 1, kTetrahedron, 1, 1, tet.data(), 4);
    }
    s_.print("{}$EndElements\n", binary_ ? "\n" : "");
  }

  void entity_box() {
    for (int c = 0; c < 3; ++c) binary_ ? s_.binary<double>(lo_[c]) : s_.print("{:.17g} ", lo_[c]);
    for (int c = 0; c < 3; ++c) binary_ ? s_.binary<double>(hi_[c]) : s_.print("{:.17g} ", hi_[c]);
  }
  void entity_ints(std::initializer_list<int> values) {
    for (int v : values) binary_ ? s_.binary<int32_t>(v) : s_.print("{} ", v);
  }
  void entity_size(uint64_t v) { binary_ ? s_.binary<uint64_t>(v) : s_.print("{} ", v); }

  void entities41() {
    // Every surface entity carries its ref as physical tag; the volume has physical tag 1, so
    // that Gmsh (which saves only physical groups once any exist) keeps the tets.
    const size_t ns = groups_.entity_of_ref.size();
    s_.print("$Entities\n");
    size_values({0, 0, ns, 1});
    for (const auto& [ref, tag] : groups_.entity_of_ref) {
      entity_ints({tag});
      entity_box();
      entity_size(1);
      entity_ints({ref});
      entity_size(0);
      if (!binary_) s_.print("\n");
    }
    entity_ints({1});
    entity_box();
    entity_size(1);
    entity_ints({1});
    entity_size(ns);
    for (const auto& [ref, tag] : groups_.entity_of_ref) entity_ints({tag});
    s_.print("\n$EndEntities\n");
  }

  void nodes41() {
    const auto n = static_cast<uint64_t>(mesh_.V.rows());
    s_.print("$Nodes\n");
    size_values({1, n, n > 0 ? 1u : 0u, n});
    if (binary_) {
      for (int v : {3, 1, 0}) s_.binary<int32_t>(v);
      s_.binary<uint64_t>(n);
      for (uint64_t v = 1; v <= n; ++v) s_.binary<uint64_t>(v);
    } else {
      s_.print("3 1 0 {}\n", n);
      for (uint64_t v = 1; v <= n; ++v) s_.print("{}\n", v);
    }
    for (Eigen::Index v = 0; v < mesh_.V.rows(); ++v) coordinates(v);
    s_.print("{}$EndNodes\n", binary_ ? "\n" : "");
  }

  void element_block(int dim, int tag, int type, Eigen::Index count) {
    if (binary_) {
      for (int v : {dim, tag, type}) s_.binary<int32_t>(v);
      s_.binary<uint64_t>(static_cast<uint64_t>(count));
    } else {
      s_.print("{} {} {} {}\n", dim, tag, type, count);
    }
  }
  template <class Row>
  void element41(uint64_t id, const Row& nodes) {
    if (binary_) {
      s_.binary<uint64_t>(id);
      for (Eigen::Index c = 0; c < nodes.size(); ++c) s_.binary<uint64_t>(static_cast<uint64_t>(nodes[c]) + 1);
      return;
    }
    s_.print("{}", id);
    for (Eigen::Index c = 0; c < nodes.size(); ++c) s_.print(" {}", nodes[c] + 1);
    s_.print("\n");
  }

  void elements41() {
    const auto nf = mesh_.F.rows(), nt = mesh_.T.rows();
    const uint64_t m = static_cast<uint64_t>(nf + nt);
    s_.print("$Elements\n");
    size_values({groups_.runs.size() + 1, m, m > 0 ? 1u : 0u, m});
    for (const auto& [begin, end] : groups_.runs) {
      element_block(2, entity(begin), kTriangle, end - begin);
      for (Eigen::Index f = begin; f < end; ++f) element41(static_cast<uint64_t>(f) + 1, mesh_.F.row(f));
    }
    element_block(3, 1, kTetrahedron, nt);
    for (Eigen::Index t = 0; t < nt; ++t) element41(static_cast<uint64_t>(nf + t) + 1, mesh_.T.row(t));
    s_.print("{}$EndElements\n", binary_ ? "\n" : "");
  }
};

} // namespace

TetMesh read_gmsh(std::string_view data, const std::string& name) { return GmshReader(data, name).run(); }

void write_gmsh(std::ostream& out, const TetMesh& mesh, const WriteOptions& options) {
  GmshWriter(out, mesh, options).write();
}

} // namespace dihedra::format::detail
