// SPDX-License-Identifier: GPL-3.0-or-later
// The rate-distortion table of mesh compression (Sec. 5.5, Figures 8-9): for a generated cube
// (cube_mesh(20, 0.2): 48,000 tets, like Figure 8's 47k) and every valid mesh of
// ../shared/data (tet/, the TetGen meshes of surface/, polycube/), at 2, 3, 4, 6 and 8 bits per angle, each coding of apps::quantize, then
// decode -> flatten -> reconstruct, in process (the pipeline of Makefile.pipeline's
// compression section). Per row: geometry bits per vertex (every QANG chunk: codebooks and
// indices; connectivity is reported apart), rms / max dihedral-angle error of the
// reconstructed mesh against the input mesh (degrees), rms vertex error after the best
// similarity fit relative to the bounding-box diagonal, inverted tets, flatten time.
// Baseline in the same run: uniform quantization of the positions on the bounding box at the
// same geometry bits per vertex (floor of the angle row's rate, split over x, y, z).
// Usage: quantize_rd [--bits B ...] [--coding NAME ...] [--min-tets N] [--max-tets N] [--only-tet]
//                    [--no-cube] [--no-data] [--cube N] [--target] [--timing N] [MESH ...]
//   --min-tets / --max-tets: the shared meshes with that many tets only; --only-tet: tet/ only
//   codings: paper (packed, the paper); lossless variants of it (the same indices): range-none
//   (range coded, one model), range-col, range-closing, range-tet, range (the default context,
//   tet-closing); lossy variants: bnd (interior bits - 1, boundary bits, range), bnd+ (interior
//   bits - 1, boundary bits + 1), bK (boundary K bits), intK (interior K bits, boundary bits),
//   omit / omit-range (closing angles left out); X-shape: coding X with noise shaping (lambda
//   from $SHAPING_LAMBDA, default 10); X-rdo: coding X range coded with rate-distortion
//   optimized indices (rate weight from $RATE_WEIGHT, default 0.3); place: placement coding
//   (.dafq 2.0/3.0, three angles per added vertex, the others from the constraints; escapes and
//   repair moves as compact offsets); place-raw: the same with raw coordinates (.dafq 2.2).
//   Default: paper range-none range range-shape range-rdo bnd bnd-rdo bnd+ place.
//   --write-cube N FILE: write cube_mesh(N, 0.2) to FILE (any mesh format) and stop
//   --rates-only: print the geometry bits per vertex of each coding, without flattening (placement:
//               also the decoded positions' inverted tets and rms error over the diagonal, no fit)
//   --flatten-phases N: cap of the flattening phases per decode (default 3; the tool's is 12)
//   --untangle: reconstruct with reconstruct::Options::untangle (angles2mesh --untangle): the
//               tets a field that did not flatten leaves inverted are untangled locally; the
//               notes say how many were inverted before and how many vertices moved
//   --target: per mesh, the cheapest of the codings (default: place) at the bits (default 2 3 4 6 8)
//             whose fitted vertex error (and, second, also rms angle error) is no larger than the
//             paper's 2 bits' and that inverts no tet; the last line counts the meshes where that
//             takes at most 24 bits per vertex (issue 8), in all and where the paper's 2 bits are a
//             valid reference (no inverted tet, not exact: see reference_kind)
//   --max-iter N: iterations per flattening phase (default: the solver's, Gauss-Newton 100)
//   --timing N: only time encode + decode + flatten + reconstruct of cube_mesh(N, 0.2) at 4 bits
#include "test_support.hpp"

#include <dihedra/angles/dihedral.hpp>
#include <dihedra/angles/summary.hpp>
#include <dihedra/angles/topology.hpp>
#include <dihedra/apps/quantize.hpp>
#include <dihedra/flatten/flatten.hpp>
#include <dihedra/format/compressed_field.hpp>
#include <dihedra/format/mesh_io.hpp>
#include <dihedra/reconstruct/reconstruct.hpp>

#include <Eigen/Geometry>
#include <fmt/core.h>

#include <chrono>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <limits>
#include <map>
#include <tuple>
#include <numbers>
#include <sstream>

namespace {

using namespace dihedra;

double now() { return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count(); }

/// The error measures of one decoded mesh against the input.
struct Distortion {
  double rms_deg = 0, max_deg = 0, vertex = 0;  ///< vertex: rms after similarity / bbox diagonal
  int inverted = 0;
};

/// Positions V of the tets T (the mesh's tets, maybe listed in another order) against the mesh.
Distortion distortion(const TetMesh& mesh, const TetIndices& T, const Positions& V) {
  Distortion d;
  const auto diff = (angles::dihedral_angles(V, T) - angles::dihedral_angles(mesh.V, T)).array();
  d.rms_deg = std::sqrt(diff.square().mean()) * 180 / std::numbers::pi;
  d.max_deg = diff.abs().maxCoeff() * 180 / std::numbers::pi;
  // Best similarity (Umeyama) of the decoded positions onto the input, rms relative to the diagonal.
  const Eigen::MatrixX3d from = V, to = mesh.V;
  const Eigen::Matrix4d m = Eigen::umeyama(from.transpose(), to.transpose(), true);
  const Eigen::MatrixX3d fitted = (from * m.topLeftCorner<3, 3>().transpose()).rowwise() + m.topRightCorner<3, 1>().transpose();
  const double diagonal = (to.colwise().maxCoeff() - to.colwise().minCoeff()).norm();
  d.vertex = std::sqrt((fitted - to).squaredNorm() / static_cast<double>(to.rows())) / diagonal;
  d.inverted = angles::tet_quality(V, T).n_inverted;
  return d;
}

/// Uniform quantization of the positions on the bounding box, `bits` bits in all per vertex.
Positions quantize_positions(const Positions& V, int bits) {
  const Eigen::RowVector3d lo = V.colwise().minCoeff(), hi = V.colwise().maxCoeff();
  Eigen::Vector3i per_axis = Eigen::Vector3i::Constant(bits / 3);
  std::array<int, 3> order{0, 1, 2};  // the remainder to the longest axes
  std::sort(order.begin(), order.end(), [&](int a, int b) { return hi[a] - lo[a] > hi[b] - lo[b]; });
  for (int r = 0; r < bits % 3; ++r) ++per_axis[order[static_cast<std::size_t>(r)]];
  Positions Q = V;
  for (int k = 0; k < 3; ++k) {
    const double levels = std::ldexp(1.0, per_axis[k]) - 1, extent = hi[k] - lo[k];
    if (levels <= 0 || extent <= 0) {
      Q.col(k).setConstant(0.5 * (lo[k] + hi[k]));
      continue;
    }
    for (Eigen::Index v = 0; v < V.rows(); ++v) Q(v, k) = lo[k] + std::round((V(v, k) - lo[k]) / extent * levels) / levels * extent;
  }
  return Q;
}

/// The options angles-flatten uses by default: without VPOS, an immersion found by
/// reconstruction lets Gauss-Newton continue in positions space.
/// Phases are capped (--flatten-phases, default 3) so that a decode on which flattening
/// stalls cannot hold the table up for an hour; such rows say NOT-CONVERGED.
int g_flatten_phases = 3, g_max_iterations = 0;
bool g_untangle = false;
flatten::Options flatten_options() {
  flatten::Options o;
  o.max_iterations = g_max_iterations;
  o.immersion = reconstruct::positions_for_flattening;
  o.max_phases = g_flatten_phases;
  return o;
}

struct Coding {
  std::string name;
  apps::QuantizeOptions options;
};

Coding coding_of(const std::string& name, int bits) {
  Coding c{name, {}};
  c.options.bits = bits;
  if (name == "paper") return c;
  if (name == "place" || name == "place-raw") {  // placement coding: 3 angles per added vertex
    c.options.placement = true;
    c.options.raw_coordinates = name == "place-raw";  // escapes and moves as raw f64 (2.2), not offsets (3.0)
    return c;
  }
  if (name == "range" || name == "omit-range") c.options.entropy = true;
  if (name == "range-col") {
    c.options.entropy = true;
    c.options.context = apps::IndexContext::column;
  }
  if (name == "range-tet") {
    c.options.entropy = true;
    c.options.context = apps::IndexContext::tet;
  }
  if (name == "range-closing") {
    c.options.entropy = true;
    c.options.context = apps::IndexContext::closing;
  }
  if (name == "range-none") {
    c.options.entropy = true;
    c.options.context = apps::IndexContext::none;
  }
  if (name == "omit" || name == "omit-range") c.options.omit_closing = true;
  if (name == "bnd" || name == "bnd+") {  // coarser interior, boundary as many bits (bnd) or one more (bnd+)
    c.options.entropy = true;
    c.options.bits = std::max(0, bits - 1);
    c.options.boundary_bits = name == "bnd" ? bits : bits + 1;
  }
  if (name.size() == 2 && name[0] == 'b' && std::isdigit(static_cast<unsigned char>(name[1]))) {  // bK: boundary K bits, interior `bits`
    c.options.entropy = true;
    c.options.boundary_bits = name[1] - '0';
  }
  if (name.size() > 4 && name.substr(name.size() - 4) == "-rdo") {  // X-rdo: coding X (range coded) with rate_weight $RATE_WEIGHT (0.3)
    c = coding_of(name.substr(0, name.size() - 4), bits);
    c.name = name;
    c.options.entropy = true;
    const char* w = std::getenv("RATE_WEIGHT");
    c.options.rate_weight = w ? std::atof(w) : 0.3;
    return c;
  }
  if (name.size() > 6 && name.substr(name.size() - 6) == "-shape") {  // X-shape: coding X with noise shaping
    c = coding_of(name.substr(0, name.size() - 6), bits);
    c.name = name;
    c.options.noise_shaping = true;
    if (const char* l = std::getenv("SHAPING_LAMBDA")) c.options.shaping_lambda = std::atof(l);
    return c;
  }
  if (name.rfind("int", 0) == 0) {  // intK: interior bits K, boundary `bits`, range coded
    c.options.entropy = true;
    c.options.bits = std::stoi(name.substr(3));
    c.options.boundary_bits = bits;
  }
  return c;
}

struct Row {
  double geometry_bpv = 0, connectivity_bpv = 0, angle_rms_deg = 0, seconds_flatten = 0, seconds_codec = 0;
  bool converged = false;
  std::string solver;
  Distortion d;
  std::string untangle_note;  ///< with --untangle, when the reconstruction had inverted tets
};

/// quantize -> .dafq bytes -> read -> dequantize -> flatten -> reconstruct.
Row run(const TetMesh& mesh, const format::AngleField& field, const apps::QuantizeOptions& o) {
  Row row;
  const double t0 = now();
  const apps::Quantized q = apps::quantize(field, o);
  std::stringstream bytes;
  format::write_compressed_field(bytes, q.file, "bench");
  format::AngleField decoded = apps::dequantize(format::read_compressed_field(bytes, "bench"), "bench");
  row.seconds_codec = now() - t0;
  row.geometry_bpv = q.report.geometry_bpv;
  row.connectivity_bpv = q.report.connectivity_bpv;
  row.angle_rms_deg = q.report.rms_error * 180 / std::numbers::pi;
  const flatten::Report fr = flatten::flatten(decoded, flatten_options());
  row.seconds_flatten = fr.seconds;
  row.converged = fr.converged;
  row.solver = fr.solver;
  reconstruct::Options ro;
  ro.untangle = g_untangle;
  const reconstruct::Result rec = reconstruct::reconstruct(decoded, ro);
  row.d = distortion(mesh, decoded.tets, rec.V);
  if (rec.report.n_inverted_before_untangle > 0 && g_untangle)
    row.untangle_note = fmt::format(" untangle: {} inv before, {} vertices moved{}", rec.report.n_inverted_before_untangle,
                                    rec.report.n_untangle_moved, rec.report.untangle_incomplete ? ", incomplete" : "");
  return row;
}

void print_header() {
  fmt::print("{:<26} {:>7} {:>6} {:>4} {:<11} {:>8} {:>8} {:>8} {:>8} {:>10} {:>5} {:>8} {:>7}  {}\n", "mesh", "tets", "verts",
             "bits", "coding", "geom_bpv", "q_rms", "rms_deg", "max_deg", "vert/diag", "inv", "flat_s", "conn", "notes");
}

void print_row(const std::string& mesh, const TetMesh& m, int bits, const std::string& coding, const Row& r) {
  const std::string seconds = r.seconds_flatten < 0 ? "same" : fmt::format("{:.1f}", r.seconds_flatten);
  fmt::print("{:<26} {:>7} {:>6} {:>4} {:<11} {:>8.2f} {:>8.3f} {:>8.3f} {:>8.2f} {:>10.3e} {:>5} {:>8} {:>7.1f}  {}{}{}\n", mesh,
             m.T.rows(), m.V.rows(), bits, coding, r.geometry_bpv, r.angle_rms_deg, r.d.rms_deg, r.d.max_deg, r.d.vertex, r.d.inverted,
             seconds, r.connectivity_bpv, r.solver, r.converged ? "" : " NOT-CONVERGED", r.untangle_note);
  std::fflush(stdout);
}

void print_baseline(const std::string& mesh, const TetMesh& m, int bits_per_vertex) {
  const Distortion d = distortion(m, m.T, quantize_positions(m.V, bits_per_vertex));
  fmt::print("{:<26} {:>7} {:>6} {:>4} {:<11} {:>8.2f} {:>8} {:>8.3f} {:>8.2f} {:>10.3e} {:>5} {:>8} {:>7}  {}\n", mesh, m.T.rows(),
             m.V.rows(), "-", "positions", double(bits_per_vertex), "-", d.rms_deg, d.max_deg, d.vertex, d.inverted, "-", "-",
             fmt::format("{} bits per vertex", bits_per_vertex));
  std::fflush(stdout);
}

void run_mesh(const std::string& name, const TetMesh& mesh, const std::vector<int>& bit_list, const std::vector<std::string>& codings) {
  const format::AngleField field = angles::angle_field_of(mesh);
  const auto topo = angles::build_topology(mesh.T, static_cast<int>(mesh.V.rows()));
  const std::string label = name + (topo.report.ball ? "" : fmt::format(" g{}", topo.report.genus));
  std::map<int, bool> baselines_done;
  // Codings that differ only in how the same indices are stored (packed or range coded, any
  // context, any tet order) decode to the same angles: decode and flatten once per key.
  std::map<std::tuple<int, int, bool, bool, double, bool, bool>, Row> decoded;
  for (const int bits : bit_list)
    for (const std::string& c : codings) {
      const Coding coding = coding_of(c, bits);
      const auto& o = coding.options;
      const auto key = std::make_tuple(o.bits, o.boundary_bits, o.omit_closing, o.noise_shaping, o.rate_weight, o.placement, o.raw_coordinates);
      try {
        Row r;
        if (const auto it = decoded.find(key); it != decoded.end()) {
          const apps::Quantized q = apps::quantize(field, o);
          r = it->second;
          r.geometry_bpv = q.report.geometry_bpv;
          r.connectivity_bpv = q.report.connectivity_bpv;
          r.seconds_flatten = -1;  // not decoded again: the same indices as the row above
        } else {
          r = run(mesh, field, o);
          decoded[key] = r;
        }
        print_row(label, mesh, bits, coding.name, r);
        const int bpv = static_cast<int>(std::floor(r.geometry_bpv));
        if (!baselines_done[bpv]) {
          print_baseline(label, mesh, bpv);
          baselines_done[bpv] = true;
        }
      } catch (const std::exception& e) {
        fmt::print("{:<26} {:>7} {:>6} {:>4} {:<11} failed: {}\n", label, mesh.T.rows(), mesh.V.rows(), bits, coding.name, e.what());
      }
    }
}

/// Rates only (no decoding): geometry bits per vertex of each coding at each bit count.
void rates(const std::string& name, const TetMesh& mesh, const std::vector<int>& bit_list, const std::vector<std::string>& codings) {
  const format::AngleField field = angles::angle_field_of(mesh);
  for (const int bits : bit_list) {
    std::string line = fmt::format("{:<28} {:>7} {:>3}", name, mesh.T.rows(), bits);
    for (const std::string& c : codings) {
      const apps::Quantized q = apps::quantize(field, coding_of(c, bits).options);
      line += fmt::format("  {} {:.2f}", c, q.report.geometry_bpv);
      if (q.report.placement) {  // the decoded positions, in the source's frame: their error bounds the fitted one
        const format::AngleField decoded = apps::dequantize(q.file, name);
        const double diagonal = (mesh.V.colwise().maxCoeff() - mesh.V.colwise().minCoeff()).norm();
        const double error = std::sqrt((*decoded.positions - mesh.V).squaredNorm() / static_cast<double>(mesh.V.rows())) / diagonal;
        line += fmt::format(" (raw {}, moved {}, inverted {}, vert/diag {:.1e})", q.report.n_raw_vertices, q.report.n_moved_vertices,
                            angles::tet_quality(*decoded.positions, decoded.tets).n_inverted, error);
      }
    }
    fmt::print("{}  (connectivity {:.2f})\n", line, apps::quantize(field, coding_of("paper", bits).options).report.connectivity_bpv);
    std::fflush(stdout);
  }
}

/// The target, per mesh: the paper's plain coding (packed) at 2 bits, decoded in full,
/// sets the error; each coding of `codings` at each bit count, decoded in full, is a candidate.
/// Printed: the cheapest candidate with no larger fitted vertex error, and the cheapest with no
/// larger rms dihedral-angle error either, both inverting no tet. The summary counts the meshes
/// where each takes at most 24 geometry bits per vertex.
constexpr double kTargetBitsPerVertex = 24;  ///< issue 8: "at most 24 geometry bits per vertex"

struct TargetCount {
  int meshes = 0, met_vertex = 0, met_both = 0;
  void add(bool vertex, bool both) {
    ++meshes;
    met_vertex += vertex;
    met_both += both;
  }
};
struct TargetTally {
  TargetCount all, valid;  ///< valid: the meshes where the paper's 2 bits give a valid, lossy mesh
};

/// Below this fitted vertex error (of the bounding-box diagonal) a decode is exact to rounding.
constexpr double kExactVertexError = 1e-12;

/// What the paper's 2-bit decode is as a reference: "valid" (no inverted tet, a nonzero error),
/// "exact" (the 2-bit codebook holds every angle: the paper's coding is lossless there and sets
/// an error of rounding), or "broken" (inverted tets: the error of a mesh that is not one).
std::string reference_kind(const Row& paper) {
  if (paper.d.inverted > 0) return "broken";
  return paper.d.vertex < kExactVertexError ? "exact" : "valid";
}

struct Cheapest {
  double bpv = std::numeric_limits<double>::infinity();
  std::string what = "none";
  void offer(const std::string& coding, int bits, const Row& r) {
    if (r.geometry_bpv >= bpv) return;
    bpv = r.geometry_bpv;
    what = fmt::format("{} {} bits, {:.2f} bpv, vertex {:.2e}, rms {:.2f} deg", coding, bits, r.geometry_bpv, r.d.vertex, r.d.rms_deg);
  }
};

void target(const std::string& name, const TetMesh& mesh, const std::vector<int>& bit_list, const std::vector<std::string>& codings,
            TargetTally& tally) {
  const format::AngleField field = angles::angle_field_of(mesh);
  const Row paper = run(mesh, field, coding_of("paper", 2).options);
  Cheapest vertex, both;
  for (const std::string& c : codings)
    for (const int bits : bit_list) {
      try {
        const Row r = run(mesh, field, coding_of(c, bits).options);
        if (r.d.inverted > 0 || r.d.vertex > paper.d.vertex) continue;
        vertex.offer(c, bits, r);
        if (r.d.rms_deg <= paper.d.rms_deg) both.offer(c, bits, r);
      } catch (const std::exception& e) {
        fmt::print("# {} {} {} bits failed: {}\n", name, c, bits, e.what());
      }
    }
  const std::string kind = reference_kind(paper);
  const bool met_vertex = vertex.bpv <= kTargetBitsPerVertex, met_both = both.bpv <= kTargetBitsPerVertex;
  tally.all.add(met_vertex, met_both);
  if (kind == "valid") tally.valid.add(met_vertex, met_both);
  fmt::print("target {:<26} {:>7} tets | paper 2 bits ({} reference): {:.2f} bpv, vertex {:.2e}, rms {:.2f} deg, inverted {}{} | at that vertex "
             "error: {} ({}) | and rms: {} ({})\n",
             name, mesh.T.rows(), kind, paper.geometry_bpv, paper.d.vertex, paper.d.rms_deg, paper.d.inverted, paper.converged ? "" : " (not converged)",
             vertex.what, met_vertex ? "met" : "NOT met", both.what, met_both ? "met" : "NOT met");
  std::fflush(stdout);
}

void timing(int n) {
  const TetMesh mesh = test::cube_mesh(n, 0.2, 1);
  const format::AngleField field = angles::angle_field_of(mesh);
  for (const std::string c : {"paper", "range", "place"}) {
    apps::QuantizeOptions o = coding_of(c, 4).options;
    double t = now();
    const apps::Quantized q = apps::quantize(field, o);
    std::stringstream bytes;
    format::write_compressed_field(bytes, q.file, "bench");
    const double encode = now() - t;
    t = now();
    format::AngleField decoded = apps::dequantize(format::read_compressed_field(bytes, "bench"), "bench");
    const double decode = now() - t;
    t = now();
    const flatten::Report fr = flatten::flatten(decoded, flatten_options());
    const double flat = now() - t;
    t = now();
    const reconstruct::Result rec = reconstruct::reconstruct(decoded);
    const double recon = now() - t;
    const Distortion d = distortion(mesh, decoded.tets, rec.V);
    fmt::print("timing cube_mesh({}) {} tets {} vertices, 4 bits {}: encode {:.2f} s, decode {:.2f} s, flatten {:.1f} s ({}{}), "
               "reconstruct {:.1f} s, total {:.1f} s; geometry {:.2f} bpv, rms {:.3f} deg, vertex {:.3e}, inverted {}\n",
               n, mesh.T.rows(), mesh.V.rows(), c, encode, decode, flat, fr.solver, fr.converged ? "" : ", NOT converged", recon,
               encode + decode + flat + recon, q.report.geometry_bpv, d.rms_deg, d.vertex, d.inverted);
    std::fflush(stdout);
  }
}

} // namespace

int main(int argc, char** argv) {
  std::vector<int> bit_list;
  std::vector<std::string> codings, paths;
  long min_tets = 0, max_tets = 1L << 40;
  bool cube = true, data = true, rates_only = false, only_tet = false, target_mode = false;
  int cube_n = 20;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--bits" && i + 1 < argc) bit_list.push_back(static_cast<int>(dihedra::test::bench_option_value(argv, i, true)));
    else if (a == "--coding" && i + 1 < argc) codings.push_back(argv[++i]);
    else if (a == "--max-tets" && i + 1 < argc) max_tets = static_cast<long>(dihedra::test::bench_option_value(argv, i, true));
    else if (a == "--min-tets" && i + 1 < argc) min_tets = static_cast<long>(dihedra::test::bench_option_value(argv, i, true));
    else if (a == "--only-tet") only_tet = true;
    else if (a == "--cube" && i + 1 < argc) cube_n = static_cast<int>(dihedra::test::bench_option_value(argv, i, true));
    else if (a == "--no-cube") cube = false;
    else if (a == "--rates-only") rates_only = true;
    else if (a == "--target") target_mode = true;
    else if (a == "--untangle") g_untangle = true;
    else if (a == "--flatten-phases" && i + 1 < argc) g_flatten_phases = static_cast<int>(dihedra::test::bench_option_value(argv, i, true));
    else if (a == "--max-iter" && i + 1 < argc) g_max_iterations = static_cast<int>(dihedra::test::bench_option_value(argv, i, true));
    else if (a == "--write-cube" && i + 2 < argc) {  // the generated cube as a mesh file, for the tools
      const int n = static_cast<int>(dihedra::test::bench_option_value(argv, i, true));
      format::write_tet_mesh(argv[++i], test::cube_mesh(n, 0.2, 1));
      return 0;
    }
    else if (a == "--no-data") data = false;
    else if (a == "--timing" && i + 1 < argc) {
      timing(static_cast<int>(dihedra::test::bench_option_value(argv, i, true)));
      return 0;
    } else {
      test::bench_positional_or_exit(
          a, "usage: quantize_rd [--bits B ...] [--coding NAME ...] [--min-tets N] [--max-tets N] [--only-tet] [--no-cube]\n"
             "                   [--no-data] [--cube N] [--flatten-phases N] [--untangle] [--max-iter N] [--rates-only] [--target] [--timing N] [MESH ...]\n"
             "the rate-distortion table of angles-quantize; see the comment at the top of bench/quantize_rd.cpp");
      paths.push_back(a);
    }
  }
  if (bit_list.empty()) bit_list = {2, 3, 4, 6, 8};
  if (codings.empty() && target_mode) codings = {"place"};
  if (codings.empty()) codings = {"paper", "range-none", "range", "range-shape", "range-rdo", "bnd", "bnd-rdo", "bnd+", "place"};
  if (!rates_only && !target_mode) print_header();
  TargetTally tally;
  const auto run_one = [&](const std::string& name, const TetMesh& mesh) {
    if (target_mode) target(name, mesh, bit_list, codings, tally);
    else if (rates_only) rates(name, mesh, bit_list, codings);
    else run_mesh(name, mesh, bit_list, codings);
  };
  if (cube) run_one(fmt::format("cube_mesh({},0.2)", cube_n), test::cube_mesh(cube_n, 0.2, 1));
  if (paths.empty() && data) {
    // ../shared/data/tet: from $DIHEDRA_SHARED_DATA, else next to the repository (run from its root).
    if (!test::shared_data() && std::filesystem::is_directory("../shared/data")) setenv("DIHEDRA_SHARED_DATA", "../shared/data", 0);
    for (const auto& p : test::shared_tet_meshes())
      if (!only_tet || p.find("/tet/") != std::string::npos) paths.push_back(p);
    if (paths.empty()) fmt::print("# no ../shared/data meshes found (set DIHEDRA_SHARED_DATA)\n");
  }
  // Smallest first, so that a run stopped early has the most rows.
  std::vector<std::pair<std::string, TetMesh>> meshes;
  for (const auto& p : paths) {
    try {
      TetMesh mesh = format::read_tet_mesh(p);
      if (mesh.T.rows() <= max_tets && mesh.T.rows() >= min_tets) meshes.emplace_back(p, std::move(mesh));
    } catch (const std::exception& e) {
      fmt::print("# skipped {}: {}\n", p, e.what());
    }
  }
  std::stable_sort(meshes.begin(), meshes.end(), [](const auto& a, const auto& b) { return a.second.T.rows() < b.second.T.rows(); });
  for (const auto& [p, mesh] : meshes) run_one(std::filesystem::path(p).filename().string(), mesh);
  if (target_mode)
    fmt::print("target: {} of {} meshes take at most 24 geometry bits per vertex at the vertex error of the paper's 2 bits, "
               "{} at its vertex error and its rms dihedral-angle error; of the {} where it gives a valid, lossy mesh: {} and {}\n",
               tally.all.met_vertex, tally.all.meshes, tally.all.met_both, tally.valid.meshes, tally.valid.met_vertex,
               tally.valid.met_both);
  return 0;
}
