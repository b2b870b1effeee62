// SPDX-License-Identifier: GPL-3.0-or-later
// Every executable against a table of bad inputs (issue 10). Each row runs one command line (a
// tool, or a pipe ending in one) in its own folder, where the output file already exists with
// known bytes, and asserts:
//   - a non-zero exit code below 128 (no signal, no abort),
//   - exactly one line on stderr, "TOOL: error: ...", naming the file or the problem (so no
//     stack trace, "terminate called", sanitizer report or second message),
//   - nothing on stdout, the old output byte for byte, no other file in the folder (no
//     temporary left behind), and the inputs untouched.
// The table (row, exit code, message) is printed on stdout as Markdown; with
// DIHEDRA_BAD_INPUT_TABLE=FILE it is also written to FILE.
#include "daf_test_util.hpp"
#include "test_support.hpp"

#include <dihedra/format/angle_field.hpp>

#include <doctest/doctest.h>
#include <fmt/format.h>
#include <zlib.h>

#include <array>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <limits>
#include <map>
#include <set>
#include <string>
#include <vector>

namespace fs = std::filesystem;
using dihedra::test::slurp;
using dihedra::test::spit;
using Bytes = std::vector<std::uint8_t>;

namespace {

std::string bin(const std::string& name) { return dihedra::test::tool(name); }
std::string as_string(const Bytes& b) { return std::string(b.begin(), b.end()); }
Bytes as_bytes(const std::string& s) { return Bytes(s.begin(), s.end()); }

struct Row {
  std::string name;     ///< what is wrong
  std::string program;  ///< the tool whose error line is expected
  std::string command;  ///< shell command; {OUT} = the output path, {DIR} = the row's folder
  std::string expect;   ///< text the error line must contain (file name or problem)
  std::string out_name = "out";  ///< name of the pre-existing output in the row's folder ("" = none)
};

struct Result {
  int code = 0;
  std::string message;
};

// ---- The fixture: valid inputs made by the tools, then broken copies of them ----
struct Fixture {
  std::string dir;
  std::string mesh, daf, dafq, tangled, edges_ok, one_tet;
  Bytes daf_bytes, dafq_bytes;
  int edge_a = 0, edge_b = 0, face_c = 0;  // an edge (a, b) and a face (a, b, c) of the field
  std::uint64_t n_vertices = 0;

  std::string path(const std::string& name) const { return dir + "/" + name; }
  std::string put(const std::string& name, const std::string& text) const {
    spit(path(name), text);
    return path(name);
  }
  std::string put(const std::string& name, const Bytes& bytes) const { return put(name, as_string(bytes)); }
};

void run_or_fail(const std::string& command) {
  std::string out, err;
  const int code = dihedra::test::run_command(command, out, err);
  INFO(command);
  INFO(err);
  REQUIRE(code == 0);
}

std::uint32_t crc_of(const Bytes& b, std::size_t from, std::size_t n) {
  return static_cast<std::uint32_t>(crc32(0, b.data() + from, static_cast<uInt>(n)));
}

/// Rewrite END's header CRC after a deliberate header edit (so the edit itself is what the
/// reader must catch).
void fix_header_crc(Bytes& bytes) {
  for (const auto& [tag, at] : dihedra::test::daf::chunk_map(bytes))
    if (tag == "END ") {
      dihedra::test::daf::set_u32(bytes, at.payload, crc_of(bytes, 0, 32));
      dihedra::test::daf::fix_chunk_crc(bytes, at.start);
    }
}

/// The byte offsets where a truncation cuts a field at a chunk boundary: inside the magic, after
/// the header, at every chunk's start and after every chunk's 16-byte header, and one byte short.
std::vector<std::size_t> chunk_cuts(const Bytes& bytes) {
  std::set<std::size_t> cuts{8, 31, 32};
  for (const auto& [tag, at] : dihedra::test::daf::chunk_map(bytes)) {
    cuts.insert(at.start);
    cuts.insert(at.payload);
  }
  cuts.insert(bytes.size() - 1);
  return {cuts.begin(), cuts.end()};
}


Fixture make_fixture() {
  Fixture f;
  f.dir = dihedra::test::temp_dir();
  f.mesh = f.path("cube.mesh");
  f.daf = f.path("cube.daf");
  f.dafq = f.path("cube.dafq");
  f.tangled = f.path("tangled.mesh");
  f.one_tet = dihedra::test::source_dir() + "/formats/examples/one_tet.daf";
  run_or_fail(bin("mesh-generate") + " -q cube --cells 2 -o " + f.mesh);
  run_or_fail(bin("mesh2angles") + " -q " + f.mesh + " -o " + f.daf);
  run_or_fail(bin("angles-quantize") + " -q " + f.daf + " -o " + f.dafq);
  run_or_fail(bin("mesh-generate") + " -q cube --cells 3 -o " + f.path("cube3.mesh"));
  run_or_fail(bin("mesh-generate") + " -q tangle " + f.path("cube3.mesh") + " --inverted 0.1 --seed 1 -o " + f.tangled);
  f.daf_bytes = as_bytes(slurp(f.daf));
  f.dafq_bytes = as_bytes(slurp(f.dafq));
  const auto field = dihedra::format::read_angle_field(f.daf);
  f.n_vertices = field.n_vertices;
  f.edge_a = field.tets(0, 0);
  f.edge_b = field.tets(0, 1);
  f.face_c = field.tets(0, 2);
  f.edges_ok = f.put("edges_ok.txt", fmt::format("{} {} 1.0\n", f.edge_a, f.edge_b));
  return f;
}

// ---- The consumers of each kind of input ----
struct Consumer {
  std::string program, command, out_ext;  // command with {IN} and {OUT}
};

std::vector<Consumer> field_consumers(const Fixture& f) {
  return {
      {"angles-edit", bin("angles-edit") + " -q jitter {IN} -o {OUT}", ".daf"},
      {"angles-edit", bin("angles-edit") + " -q regular {IN} -o {OUT}", ".daf"},
      {"angles-edit", bin("angles-edit") + " -q optimize {IN} -o {OUT}", ".daf"},
      {"angles-edit", bin("angles-edit") + " -q prescribe {IN} --edges " + f.edges_ok + " -o {OUT}", ".daf"},
      {"angles-edit", bin("angles-edit") + " -q interpolate " + f.daf + " {IN} --t 0.5 -o {OUT}", ".daf"},
      {"angles-edit", bin("angles-edit") + " -q info {IN} --stats {OUT}", ".json"},
      {"angles-flatten", bin("angles-flatten") + " -q {IN} -o {OUT}", ".daf"},
      {"angles2mesh", bin("angles2mesh") + " -q {IN} -o {OUT}", ".mesh"},
      {"angles-quantize", bin("angles-quantize") + " -q {IN} -o {OUT}", ".dafq"},
  };
}

std::vector<Consumer> mesh_consumers() {
  return {
      {"mesh2angles", bin("mesh2angles") + " -q {IN} -o {OUT}", ".daf"},
      {"mesh-generate", bin("mesh-generate") + " -q tangle {IN} --inverted 0.1 -o {OUT}", ".mesh"},
      {"mesh-generate", bin("mesh-generate") + " -q rotate-part {IN} --degrees 10 -o {OUT}", ".mesh"},
  };
}

std::string replace_all(std::string text, const std::string& key, const std::string& value) {
  for (std::size_t at = 0; (at = text.find(key, at)) != std::string::npos; at += value.size()) text.replace(at, key.size(), value);
  return text;
}

void add_for(std::vector<Row>& rows, const std::vector<Consumer>& consumers, const std::string& what,
             const std::string& input, const std::string& expect) {
  for (const auto& c : consumers)
    rows.push_back({what, c.program, replace_all(c.command, "{IN}", input), expect, "out" + c.out_ext});
}
/// One consumer per input, taking turns (every consumer reads through the same reader; the
/// turns keep the table, and the run under the sanitizers, short).
void add_rotating(std::vector<Row>& rows, const std::vector<Consumer>& consumers, std::size_t& turn,
                  const std::string& what, const std::string& input, const std::string& expect) {
  const Consumer& c = consumers[turn++ % consumers.size()];
  rows.push_back({what, c.program, replace_all(c.command, "{IN}", input), expect, "out" + c.out_ext});
}

std::vector<Row> make_table(const Fixture& f) {
  namespace daf = dihedra::test::daf;
  std::vector<Row> rows;
  const auto fields = field_consumers(f);
  const auto meshes = mesh_consumers();
  const std::string flatten = bin("angles-flatten"), edit = bin("angles-edit"), to_mesh = bin("angles2mesh"),
                    quantize = bin("angles-quantize"), m2a = bin("mesh2angles"), generate = bin("mesh-generate");

  // --- Empty inputs, files and stdin ---
  add_for(rows, fields, "empty .daf", f.put("empty.daf", std::string()), "empty.daf");
  add_for(rows, fields, "empty stdin", "- < /dev/null", "<stdin>");
  add_for(rows, meshes, "empty .mesh", f.put("empty.mesh", std::string()), "empty.mesh");
  for (const char* ext : {".msh", ".vtk", ".off", ".obj", ".stl", ".node", ".tlc"}) {
    const std::string name = std::string("empty") + ext;
    rows.push_back({std::string("empty ") + ext, "mesh2angles", m2a + " -q " + f.put(name, std::string()) + " -o {OUT}", name, "out.daf"});
  }
  rows.push_back({"empty .dafq", "angles-quantize", quantize + " -q --decode " + f.put("empty.dafq", std::string()) + " -o {OUT}", "empty.dafq", "out.daf"});

  std::size_t turn = 0;
  // --- Truncated at every chunk boundary ---
  for (const std::size_t cut : chunk_cuts(f.daf_bytes)) {
    const std::string name = fmt::format("cut{}.daf", cut);
    const std::string in = f.put(name, Bytes(f.daf_bytes.begin(), f.daf_bytes.begin() + static_cast<std::ptrdiff_t>(cut)));
    // Every consumer: the header alone, and one byte short; the other cuts by turns.
    if (cut == 32 || cut + 1 == f.daf_bytes.size()) add_for(rows, fields, fmt::format(".daf cut at byte {}", cut), in, name);
    else add_rotating(rows, fields, turn, fmt::format(".daf cut at byte {}", cut), in, name);
  }
  for (const std::size_t cut : chunk_cuts(f.dafq_bytes)) {
    const std::string name = fmt::format("cut{}.dafq", cut);
    const std::string in = f.put(name, Bytes(f.dafq_bytes.begin(), f.dafq_bytes.begin() + static_cast<std::ptrdiff_t>(cut)));
    rows.push_back({fmt::format(".dafq cut at byte {}", cut), "angles-quantize", quantize + " -q --decode " + in + " -o {OUT}", name, "out.daf"});
  }

  // --- Flipped bytes: the header, and the tag, size, first payload byte and CRC of every chunk ---
  auto flips = [&](const Bytes& bytes) {
    std::vector<std::pair<std::string, std::size_t>> at{{"magic", 1}, {"header flags", 12}, {"header vertex count", 16}};
    for (const auto& [tag, c] : daf::chunk_map(bytes)) {
      at.push_back({tag + " tag", c.start});
      at.push_back({tag + " crc", c.start + 4});
      at.push_back({tag + " size", c.start + 8});
      if (c.size) at.push_back({tag + " payload", c.payload + c.size / 2});
    }
    return at;
  };
  for (const auto& [where, offset] : flips(f.daf_bytes)) {
    Bytes b = f.daf_bytes;
    b[offset] ^= 0x10;
    const std::string name = fmt::format("flip{}.daf", offset);
    // Every consumer: the header's vertex count and a byte of the angles; the others by turns.
    if (where == "header vertex count" || where == "ANGL payload") add_for(rows, fields, ".daf flipped byte: " + where, f.put(name, b), name);
    else add_rotating(rows, fields, turn, ".daf flipped byte: " + where, f.put(name, b), name);
  }
  for (const auto& [where, offset] : flips(f.dafq_bytes)) {
    Bytes b = f.dafq_bytes;
    b[offset] ^= 0x10;
    const std::string name = fmt::format("flip{}.dafq", offset);
    rows.push_back({".dafq flipped byte: " + where, "angles-quantize", quantize + " -q --decode " + f.put(name, b) + " -o {OUT}", name, "out.daf"});
  }

  // --- Wrong version (header CRC repaired: the version itself must be refused) ---
  for (const std::uint16_t major : {0, 2}) {
    Bytes b = f.daf_bytes;
    daf::set_u16(b, 8, major);
    fix_header_crc(b);
    const std::string name = fmt::format("major{}.daf", major);
    add_for(rows, fields, fmt::format(".daf version {}.x", major), f.put(name, b), "version");
  }
  for (const std::uint16_t major : {0, 5}) {  // .dafq: 1.x to 4.x are known
    Bytes q = f.dafq_bytes;
    daf::set_u16(q, 8, major);
    fix_header_crc(q);
    const std::string qname = fmt::format("major{}.dafq", major);
    rows.push_back({fmt::format(".dafq version {}.x", major), "angles-quantize", quantize + " -q --decode " + f.put(qname, q) + " -o {OUT}", "version", "out.daf"});
  }
  // A .daf given where a .dafq is read, and the other way round.
  rows.push_back({".daf given to --decode", "angles-quantize", quantize + " -q --decode " + f.daf + " -o {OUT}", "cube.daf", "out.daf"});
  rows.push_back({".dafq given as a field", "angles-flatten", flatten + " -q " + f.dafq + " -o {OUT}", "cube.dafq", "out.daf"});

  // --- Non-finite and out-of-range values (CRC repaired) ---
  auto edited = [&](const std::string& tag, std::size_t offset_in_payload, auto value) {
    Bytes b = f.daf_bytes;
    for (const auto& [t, c] : daf::chunk_map(b))
      if (t == tag) {
        std::memcpy(b.data() + c.payload + offset_in_payload, &value, sizeof value);
        daf::fix_chunk_crc(b, c.start);
      }
    return b;
  };
  const double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();
  const std::vector<std::tuple<std::string, std::string, Bytes>> values{
      {"NaN angle", "nan_angle.daf", edited("ANGL", 8, nan)},
      {"infinite angle", "inf_angle.daf", edited("ANGL", 8, inf)},
      {"negative angle", "neg_angle.daf", edited("ANGL", 8, -0.25)},
      {"angle above pi", "big_angle.daf", edited("ANGL", 8, 3.5)},
      {"NaN position", "nan_vpos.daf", edited("vpos", 0, nan)},
      {"infinite position", "inf_vpos.daf", edited("vpos", 16, -inf)},
      {"vertex id = #V", "id_range.daf", edited("TETS", 0, static_cast<std::uint32_t>(f.n_vertices))},
      {"vertex id 2^32-1", "id_max.daf", edited("TETS", 4, std::uint32_t{0xFFFFFFFF})},
      {"repeated vertex in a tet", "id_repeat.daf", edited("TETS", 4, static_cast<std::uint32_t>(f.edge_a))},
  };
  for (const auto& [what, name, bytes] : values) add_for(rows, fields, ".daf " + what, f.put(name, bytes), name);

  // --- Meshes: truncated text, non-finite, out-of-range, non-manifold, disconnected, inverted ---
  const std::string cube_text = slurp(f.mesh);
  for (const double frac : {0.25, 0.5, 0.9}) {
    const std::string name = fmt::format("cut{:.0f}.mesh", 100 * frac);
    add_for(rows, meshes, fmt::format(".mesh cut at {:.0f}%", 100 * frac),
            f.put(name, cube_text.substr(0, static_cast<std::size_t>(frac * static_cast<double>(cube_text.size())))), name);
  }
  const std::vector<std::array<double, 3>> six{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {0, 0, -1}, {0.2, 0.2, 2}};
  const std::vector<std::pair<std::string, std::string>> bad_meshes{
      {"nan_coord.mesh", dihedra::test::medit_text({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, nan}}, {{1, 2, 3, 4}})},
      {"inf_coord.mesh", dihedra::test::medit_text({{0, 0, 0}, {1, 0, 0}, {0, inf, 0}, {0, 0, 1}}, {{1, 2, 3, 4}})},
      {"index_high.mesh", dihedra::test::medit_text({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}}, {{1, 2, 3, 5}})},
      {"index_zero.mesh", dihedra::test::medit_text({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}}, {{0, 1, 2, 3}})},
      {"index_negative.mesh", dihedra::test::medit_text({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}}, {{1, 2, 3, -4}})},
  };
  for (const auto& [name, text] : bad_meshes) add_for(rows, meshes, name, f.put(name, text), name);
  const std::string face3 = f.put("face_3_tets.mesh", dihedra::test::medit_text(six, {{1, 2, 3, 4}, {1, 3, 2, 5}, {1, 2, 3, 6}}));
  rows.push_back({"non-manifold face (3 tets)", "mesh2angles", m2a + " -q " + face3 + " -o {OUT}", "not a manifold", "out.daf"});
  // Per-tet facet flags (.flags, formats/POLYCUBE_LABELS.md): a value outside -1..5, too few.
  const std::string one_tet = f.put("one_tet.mesh", dihedra::test::medit_text({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}}, {{1, 2, 3, 4}}));
  rows.push_back({"facet flag 9", "mesh2angles", m2a + " -q " + one_tet + " --labels " + f.put("nine.flags", "0\n3\n1\n9\n") + " -o {OUT}",
                  "nine.flags: line 4: flag 9", "out.daf"});
  rows.push_back({"3 facet flags for 1 tet", "mesh2angles", m2a + " -q " + one_tet + " --labels " + f.put("three.flags", "0\n3\n1\n") + " -o {OUT}",
                  "three.flags: 3 flags for 1 tets", "out.daf"});
  // Two tets sharing only an edge, and two apart: angles exist, a reconstruction does not.
  const std::string edge_only = f.put("edge_only.mesh", dihedra::test::medit_text({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {0, -1, 0}, {0, 0, -1}}, {{1, 2, 3, 4}, {1, 2, 5, 6}}));
  const std::string apart = f.put("apart.mesh", dihedra::test::medit_text({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {5, 0, 0}, {6, 0, 0}, {5, 1, 0}, {5, 0, 1}}, {{1, 2, 3, 4}, {5, 6, 7, 8}}));
  for (const auto& [what, mesh] : std::vector<std::pair<std::string, std::string>>{{"non-manifold edge", edge_only}, {"disconnected", apart}})
    rows.push_back({what + " mesh -> angles2mesh", "angles2mesh", m2a + " -q " + mesh + " | " + to_mesh + " -q -o {OUT}", "<stdin>: reconstruct: the mesh has 2 face-connected components", "out.mesh"});
  // A module's failure names the input it was working on.
  rows.push_back({"disconnected field file -> angles2mesh", "angles2mesh",
                  "d=$(mktemp -d) && " + m2a + " -q " + apart + " -o $d/apart.daf && " + to_mesh + " -q $d/apart.daf -o {OUT}; s=$?; rm -rf $d; exit $s",
                  "apart.daf: reconstruct: the mesh has 2", "out.mesh"});
  rows.push_back({"non-manifold edge mesh -> angles-edit optimize", "angles-edit", m2a + " -q " + edge_only + " | " + edit + " -q optimize -o {OUT}", "manifold", "out.daf"});
  rows.push_back({"inverted input tets -> rotate-part", "mesh-generate", generate + " -q rotate-part " + f.tangled + " --degrees 10 -o {OUT}", "inverted", "out.mesh"});
  rows.push_back({"--compare with other tets", "angles2mesh", to_mesh + " -q " + f.daf + " --compare " + f.tangled + " -o {OUT}", "same tets", "out.mesh"});

  // --- Prescriptions: malformed, out of range, contradictory ---
  const std::string a = std::to_string(f.edge_a), b = std::to_string(f.edge_b), c = std::to_string(f.face_c);
  const std::vector<std::tuple<std::string, std::string, std::string, std::string>> prescriptions{
      {"edges", "p_nan.txt", a + " " + b + " nan\n", "p_nan.txt"},
      {"edges", "p_inf.txt", a + " " + b + " inf\n", "p_inf.txt"},
      {"edges", "p_zero.txt", a + " " + b + " 0\n", "p_zero.txt"},
      {"edges", "p_fields.txt", a + " " + b + "\n", "p_fields.txt"},
      {"edges", "p_text.txt", a + " b 1.0\n", "p_text.txt"},
      {"edges", "p_negative_id.txt", "-1 " + b + " 1.0\n", "p_negative_id.txt"},
      {"edges", "p_id_range.txt", a + " 99999999 1.0\n", "99999999"},
      {"edges", "p_huge_id.txt", a + " 99999999999999999999 1.0\n", "p_huge_id.txt"},
      {"edges", "p_loop.txt", a + " " + a + " 1.0\n", "p_loop.txt"},
      {"edges", "p_twice.txt", a + " " + b + " 1.0\n" + b + " " + a + " 2.0\n", "p_twice.txt"},
      {"edges", "p_too_big.txt", a + " " + b + " 1000\n", "p_too_big.txt"},
      {"corners", "c_nan.txt", a + " " + b + " " + c + " nan\n", "c_nan.txt"},
      {"corners", "c_pi.txt", a + " " + b + " " + c + " 3.141592653589793\n", "c_pi.txt"},
      {"corners", "c_same.txt", a + " " + a + " " + c + " 1.0\n", "c_same.txt"},
      {"corners", "c_not_face.txt", a + " " + b + " 99999999 1.0\n", "99999999"},
      {"corners", "c_twice.txt", a + " " + b + " " + c + " 1.0\n" + a + " " + c + " " + b + " 0.5\n", "c_twice.txt"},
      {"corners", "c_sum.txt", a + " " + b + " " + c + " 1.5\n" + b + " " + c + " " + a + " 1.5\n" + c + " " + a + " " + b + " 1.5\n", "c_sum.txt"},
  };
  for (const auto& [kind, name, text, expect] : prescriptions)
    rows.push_back({"prescription " + name, "angles-edit", edit + " -q prescribe " + f.daf + " --" + kind + " " + f.put(name, text) + " -o {OUT}", expect, "out.daf"});
  rows.push_back({"prescription file missing", "angles-edit", edit + " -q prescribe " + f.daf + " --edges " + f.path("no_such.txt") + " -o {OUT}", "no_such.txt", "out.daf"});
  rows.push_back({"interpolate: other connectivity", "angles-edit", edit + " -q interpolate " + f.daf + " " + f.one_tet + " --t 0.5 -o {OUT}", "one_tet.daf", "out.daf"});

  // --- Wrong option values ---
  const std::vector<std::tuple<std::string, std::string, std::string>> options{
      {"mesh2angles", m2a + " -q " + f.mesh + " --orient sideways -o {OUT}", "--orient"},
      {"mesh2angles", m2a + " -q - --input-format ply -o {OUT} < " + f.mesh, "--input-format"},
      {"mesh2angles", m2a + " -q " + f.mesh + " --no-such-option -o {OUT}", "--no-such-option"},
      {"mesh2angles", m2a + " -q " + f.path("unknown.xyz") + " -o {OUT}", "unknown.xyz"},
      {"angles-edit", edit + " -q jitter " + f.daf + " --degrees inf -o {OUT}", "--degrees"},
      {"angles-edit", edit + " -q jitter " + f.daf + " --seed -3x -o {OUT}", "--seed"},
      {"angles-edit", edit + " -q interpolate " + f.daf + " " + f.daf + " --t 1.5 -o {OUT}", "--t"},
      {"angles-edit", edit + " -q interpolate " + f.daf + " " + f.daf + " --weights 0.7,0.7 -o {OUT}", "weights"},
      {"angles-edit", edit + " -q interpolate " + f.daf + " " + f.daf + " -o {OUT}", "--weights"},
      {"angles-edit", edit + " -q prescribe " + f.daf + " --edges " + f.edges_ok + " --unit furlong -o {OUT}", "--unit"},
      {"angles-edit", edit + " -q prescribe " + f.daf + " -o {OUT}", "--edges"},
      {"angles-edit", edit + " -q frobnicate " + f.daf + " -o {OUT}", "frobnicate"},
      {"angles-edit", edit + " -q polycube " + f.daf + " --deformation-steps -5 -o {OUT}", "--deformation-steps"},
      {"angles-edit", edit + " -q polycube " + f.daf + " --free-deformation-steps x -o {OUT}", "--free-deformation-steps"},
      {"angles-edit", edit + " -q polycube " + f.daf + " --no-snap-start=x -o {OUT}", "--no-snap-start"},
      {"angles-edit", edit + " -q polycube " + f.daf + " --no-cube-fallback=maybe -o {OUT}", "--no-cube-fallback"},
      {"angles-flatten", flatten + " -q " + f.daf + " --solver newton -o {OUT}", "--solver"},
      {"angles-flatten", flatten + " -q " + f.daf + " --tol 0 -o {OUT}", "--tol"},
      {"angles-flatten", flatten + " -q " + f.daf + " --theta-b nan -o {OUT}", "--theta-b"},
      {"angles-flatten", flatten + " -q " + f.daf + " --max-iter -5 -o {OUT}", "--max-iter"},
      {"angles-flatten", flatten + " -q " + f.daf + " --max-angle 80 -o {OUT}", "--max-angle"},
      {"angles-flatten", flatten + " -q " + f.daf + " --time-limit -1 -o {OUT}", "--time-limit"},
      {"angles-flatten", flatten + " -q " + f.daf + " --no-relax=x -o {OUT}", "--no-relax"},
      {"angles-flatten", flatten + " -q " + f.daf + " --no-pin=x -o {OUT}", "--no-pin"},
      {"angles-edit", edit + " -q optimize " + f.daf + " --theta-b 0.9 -o {OUT}", "--theta-b"},
      {"angles-edit", edit + " -q optimize " + f.daf + " --max-angle 200 -o {OUT}", "--max-angle"},
      {"angles2mesh", to_mesh + " -q " + f.daf + " --method exact -o {OUT}", "--method"},
      {"angles2mesh", to_mesh + " -q " + f.daf + " --mu 0 -o {OUT}", "--mu"},
      {"angles2mesh", to_mesh + " -q " + f.daf + " --epsilon -1 -o {OUT}", "--epsilon"},
      {"angles2mesh", to_mesh + " -q " + f.daf + " -o {DIR}/out.xyz", "out.xyz"},
      {"angles2mesh", to_mesh + " -q " + f.daf + " --colour-by hue -o {OUT}", "--colour-by"},
      {"angles2mesh", to_mesh + " -q " + f.daf + " --glb-cells 1.5 -o {OUT}", "--glb-cells"},
      {"angles-quantize", quantize + " -q " + f.daf + " --bits 17 -o {OUT}", "--bits"},
      {"angles-quantize", quantize + " -q " + f.daf + " --context sideways -o {OUT}", "--context"},
      {"angles-quantize", quantize + " -q " + f.daf + " --order random -o {OUT}", "--order"},
      {"angles-quantize", quantize + " -q " + f.daf + " --placement --bits 0 -o {OUT}", "bits >= 1"},
      {"angles-quantize", quantize + " -q " + f.daf + " --placement --boundary-bits 3 -o {OUT}", "does not combine"},
      {"mesh-generate", generate + " -q cube --cells 0 -o {OUT}", "--cells"},
      {"mesh-generate", generate + " -q bar --tets 3 -o {OUT}", "--tets"},
      {"mesh-generate", generate + " -q rotate-part " + f.mesh + " --axis 1,2 -o {OUT}", "--axis"},
      {"mesh-generate", generate + " -q tangle " + f.mesh + " --inverted 1.5 -o {OUT}", "--inverted"},
      {"mesh-generate", generate + " -q sphere -o {OUT}", "sphere"},
  };
  for (const auto& [program, command, expect] : options) rows.push_back({"option: " + expect, program, command, expect});

  // --- Outputs that cannot be written: missing folder, full disk, a failing second output ---
  const std::vector<std::tuple<std::string, std::string, std::string>> writers{
      {"mesh2angles", m2a + " -q " + f.mesh, ".daf"},
      {"angles-edit", edit + " -q jitter " + f.daf, ".daf"},
      {"angles-flatten", flatten + " -q " + f.daf, ".daf"},
      {"angles2mesh", to_mesh + " -q " + f.daf, ".mesh"},
      {"angles-quantize", quantize + " -q " + f.daf, ".dafq"},
      {"angles-quantize", quantize + " -q --decode " + f.dafq, ".daf"},
      {"mesh-generate", generate + " -q cube --cells 2", ".mesh"},
  };
  for (const auto& [program, command, ext] : writers) {
    rows.push_back({"output in a missing folder", program, command + " -o {DIR}/missing/out" + ext, "missing/out" + ext, ""});
    rows.push_back({"output /dev/full", program, command + " -o /dev/full", "/dev/full", ""});
    if (command.find(" jitter ") != std::string::npos) continue;  // no --stats: see angles-edit info below
    rows.push_back({"--stats in a missing folder", program, command + " --stats {DIR}/missing/s.json -o {OUT}", "missing/s.json", "out" + ext});
    rows.push_back({"--stats /dev/full", program, command + " --stats /dev/full -o {OUT}", "/dev/full", "out" + ext});
  }
  rows.push_back({"info --stats in a missing folder", "angles-edit", edit + " -q info " + f.daf + " --stats {DIR}/missing/s.json >/dev/null", "missing/s.json", ""});
  rows.push_back({"info --stats /dev/full", "angles-edit", edit + " -q info " + f.daf + " --stats /dev/full >/dev/null", "/dev/full", ""});  // its report goes to stdout
  rows.push_back({"--tet-mesh in a missing folder", "mesh2angles", m2a + " -q " + dihedra::test::source_dir() + "/data/sphere.off --tet-mesh {DIR}/missing/t.mesh -o {OUT}", "missing/t.mesh", "out.daf"});
  rows.push_back({"--also in a missing folder", "angles2mesh", to_mesh + " -q " + f.daf + " --also {DIR}/missing/a.glb -o {OUT}", "missing/a.glb", "out.mesh"});
  rows.push_back({"--log in a missing folder", "angles-flatten", flatten + " -q " + f.daf + " --log {DIR}/missing/l.csv -o {OUT}", "missing/l.csv", "out.daf"});
  rows.push_back({"--table in a missing folder", "angles2mesh", to_mesh + " -q " + f.daf + " --table {DIR}/missing/t.tsv -o {OUT}", "missing/t.tsv", "out.mesh"});

  // --- A killed upstream stage in a pipe ---
  rows.push_back({"head -c 100 x.daf | angles-flatten", "angles-flatten", "head -c 100 " + f.daf + " | " + flatten + " -q -o {OUT}", "<stdin>", "out.daf"});
  rows.push_back({"head -c 2000 x.daf | angles2mesh", "angles2mesh", "head -c 2000 " + f.daf + " | " + to_mesh + " -q -o {OUT}", "<stdin>", "out.mesh"});
  rows.push_back({"head -c 3000 x.daf | angles-edit info", "angles-edit", "head -c 3000 " + f.daf + " | " + edit + " -q info - --stats {OUT}", "<stdin>", "out.json"});
  rows.push_back({"head -c 300 x.dafq | angles-quantize -d", "angles-quantize", "head -c 300 " + f.dafq + " | " + quantize + " -q --decode -o {OUT}", "<stdin>", "out.daf"});
  rows.push_back({"head -c 400 x.mesh | mesh2angles -", "mesh2angles", "head -c 400 " + f.mesh + " | " + m2a + " -q - -o {OUT}", "<stdin>", "out.daf"});
  // The upstream shell kills itself; its parent's "Killed" report goes to /dev/null, so stderr
  // holds what the tool said and nothing else.
  const auto killed = [](const std::string& before) { return "sh -c \"sh -c '" + before + "kill -KILL \\$\\$'\" 2>/dev/null | "; };
  rows.push_back({"killed stage (SIGKILL) | angles-flatten", "angles-flatten", killed("") + flatten + " -q -o {OUT}", "<stdin>", "out.daf"});
  rows.push_back({"killed mid-stream | angles2mesh", "angles2mesh",
                  killed(fmt::format("head -c {} {}; ", f.daf_bytes.size() / 2, f.daf)) + to_mesh + " -q -o {OUT}", "<stdin>", "out.mesh"});
  rows.push_back({"killed mid-stream | angles-quantize -d", "angles-quantize",
                  killed(fmt::format("head -c {} {}; ", f.dafq_bytes.size() / 2, f.dafq)) + quantize + " -q -d -o {OUT}", "<stdin>", "out.daf"});
  return rows;
}

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> out;
  std::size_t start = 0;
  while (start < text.size()) {
    const auto end = text.find('\n', start);
    const std::string line = text.substr(start, end == std::string::npos ? std::string::npos : end - start);
    if (!line.empty()) out.push_back(line);
    if (end == std::string::npos) break;
    start = end + 1;
  }
  return out;
}

std::map<std::string, std::string> listing(const std::string& dir) {
  std::map<std::string, std::string> files;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    files[fs::relative(e.path(), dir).string()] = e.is_regular_file() ? slurp(e.path().string()) : std::string("<dir>");
  return files;
}

std::string markdown_cell(std::string s) {
  s = replace_all(std::move(s), "|", "\\|");
  return s;
}

} // namespace

TEST_CASE("tools_bad_input: every executable refuses bad input with one message and no output") {
  const Fixture f = make_fixture();
  const auto rows = make_table(f);
  const auto inputs_before = listing(f.dir);
  const std::string root = dihedra::test::temp_dir();
  std::string table = "| # | command (shortened) | bad input | exit | message |\n|---|---|---|---|---|\n";
  int failures = 0;
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const Row& row = rows[i];
    const std::string dir = root + "/" + std::to_string(i);
    fs::create_directories(dir);
    const std::string out = dir + "/" + (row.out_name.empty() ? "unused" : row.out_name);
    const std::string old = "old output of row " + std::to_string(i) + "\n";
    if (!row.out_name.empty()) spit(out, old);
    const std::string command = replace_all(replace_all(row.command, "{OUT}", out), "{DIR}", dir);
    std::string stdout_text, stderr_text;
    const int code = dihedra::test::run_command(command, stdout_text, stderr_text);
    const auto lines = lines_of(stderr_text);
    const std::string message = lines.empty() ? std::string("(no message)") : lines.front();

    INFO("row ", i, ": ", row.name);
    INFO("command: ", command);
    INFO("stderr: ", stderr_text);
    bool ok = true;
    auto check = [&](bool condition, const char* what) {
      if (!condition) {
        ok = false;
        FAIL_CHECK(what);
      }
    };
    check(code > 0 && code < 128, "exit code is non-zero and not a signal");
    check(lines.size() == 1, "exactly one line on stderr");
    check(message.rfind(row.program + ": error: ", 0) == 0, "the line is 'PROGRAM: error: ...'");
    check(row.expect.empty() || message.find(row.expect) != std::string::npos, "the message names the file or the problem");
    check(stdout_text.empty(), "nothing on stdout");
    std::map<std::string, std::string> expected;
    if (!row.out_name.empty()) expected[row.out_name] = old;
    check(listing(dir) == expected, "the old output untouched and no other file");
    if (!ok) ++failures;

    std::string shown = replace_all(replace_all(replace_all(command, dihedra::test::tool_dir() + "/", ""), f.dir + "/", ""), root + "/", "");
    if (shown.size() > 90) shown = shown.substr(0, 87) + "...";
    table += fmt::format("| {} | `{}` | {} | {} | {} |\n", i, markdown_cell(shown), markdown_cell(row.name), code,
                         markdown_cell(message) + (ok ? "" : " **FAILED**"));
  }
  CHECK(listing(f.dir) == inputs_before);  // no tool wrote next to its input or changed it
  fmt::print("{}\n{} rows, {} failed\n", table, rows.size(), failures);
  if (const char* path = std::getenv("DIHEDRA_BAD_INPUT_TABLE"); path && *path) spit(path, table);
}
