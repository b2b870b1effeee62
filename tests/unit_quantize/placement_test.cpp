// SPDX-License-Identifier: GPL-3.0-or-later
// Placement coding (.dafq 2.0, DAFQ.md 7.5): the apex from three dihedral angles against known
// tets, round trips through the container (the decoded field is consistent, every tet positive,
// vertices within a quantization step of their source), rates below the paper's coding, and
// damaged or refused inputs.
#include "damage.hpp"
#include "quantize_placement.hpp"
#include "test_support.hpp"

#include <dihedra/angles/constraints.hpp>
#include <dihedra/angles/dihedral.hpp>
#include <dihedra/angles/summary.hpp>
#include <dihedra/apps/quantize.hpp>
#include <dihedra/core/errors.hpp>
#include <dihedra/core/local_edges.hpp>
#include <dihedra/flatten/flatten.hpp>
#include <dihedra/flatten/untangle.hpp>
#include <dihedra/format/compressed_field.hpp>

#include <doctest/doctest.h>

#include <cmath>
#include <numbers>
#include <sstream>

using namespace dihedra;

namespace {

std::vector<std::uint8_t> bytes_of(const format::CompressedField& f) {
  std::stringstream s;
  format::write_compressed_field(s, f, "mem");
  const std::string b = s.str();
  return {b.begin(), b.end()};
}

format::AngleField decoded_from_bytes(const format::CompressedField& f) {
  std::stringstream s;
  format::write_compressed_field(s, f, "mem");
  return apps::dequantize(format::read_compressed_field(s, "mem"), "mem");
}

/// rms distance of decoded positions to the source (same frame: placement keeps it), relative
/// to the bounding-box diagonal.
double vertex_error(const Positions& decoded, const Positions& source) {
  const double diagonal = (source.colwise().maxCoeff() - source.colwise().minCoeff()).norm();
  return std::sqrt((decoded - source).squaredNorm() / static_cast<double>(source.rows())) / diagonal;
}

apps::QuantizeOptions placement(int bits) {
  apps::QuantizeOptions o;
  o.bits = bits;
  o.placement = true;
  return o;
}

/// Two cube meshes side by side, the second scaled by `second_scale`: two components, each with
/// its own first tet.
TetMesh two_cubes(double second_scale = 1.0) {
  const TetMesh a = test::cube_mesh(3, 0.2, 5);
  TetMesh m;
  m.V.resize(2 * a.V.rows(), 3);
  m.V << a.V, (second_scale * a.V).rowwise() + Eigen::RowVector3d(2, 0, 0);
  m.T.resize(2 * a.T.rows(), 4);
  m.T << a.T, a.T.array() + static_cast<int>(a.V.rows());
  return m;
}

} // namespace

TEST_CASE("placement: three dihedral angles on a face place the apex of a random tet") {
  for (unsigned seed = 1; seed <= 50; ++seed) {
    const TetMesh tet = test::random_tet(seed);
    std::array<Eigen::Vector3d, 4> p;
    for (int i = 0; i < 4; ++i) p[static_cast<std::size_t>(i)] = tet.V.row(tet.T(0, i)).transpose();
    double theta[6];
    REQUIRE(angles::tet_dihedral_angles(p, theta) > 0);
    for (int j = 0; j < 4; ++j) {  // each vertex as the apex over its opposite face
      const auto& fv = kFaceVertices[static_cast<std::size_t>(j)];
      const std::array<Eigen::Vector3d, 3> face{p[static_cast<std::size_t>(fv[0])], p[static_cast<std::size_t>(fv[1])], p[static_cast<std::size_t>(fv[2])]};
      std::array<double, 3> alpha{};
      for (int k = 0; k < 3; ++k) alpha[static_cast<std::size_t>(k)] = theta[edge_column(fv[static_cast<std::size_t>(k)], fv[static_cast<std::size_t>((k + 1) % 3)])];
      const auto x = apps::detail::apex_from_angles(face, alpha);
      REQUIRE(x.has_value());
      CHECK((*x - p[static_cast<std::size_t>(j)]).norm() < 1e-9);
    }
  }
  // A flat face places nothing.
  const Eigen::Vector3d o(0, 0, 0), e(1, 0, 0);
  CHECK_FALSE(apps::detail::apex_from_angles({o, e, 2 * e}, {1.0, 1.0, 1.0}).has_value());
}

TEST_CASE("placement: the decoded field is consistent, positive and within a step of its source") {
  const TetMesh mesh = test::cube_mesh(6, 0.2, 3);
  const format::AngleField field = angles::angle_field_of(mesh);
  double previous_error = 1;
  for (const int bits : {4, 6, 8}) {
    const apps::Quantized q = apps::quantize(field, placement(bits));
    CHECK(q.report.placement);
    const std::vector<std::uint8_t> bytes = bytes_of(q.file);
    // Major 4: coding 4, the seeds after the first as compact coordinates too.
    CHECK(bytes[8] == 4);
    format::AngleField decoded = decoded_from_bytes(q.file);
    REQUIRE(decoded.tets.rows() == mesh.T.rows());
    // The decoded angles are those of decoded positions: flattening finds nothing to correct.
    const flatten::Report fr = flatten::flatten(decoded);
    CHECK(fr.converged);
    CHECK(fr.violations.max_equality() < 1e-8);
    // The decoder's positions: the encoder aims at the source positions, so the error stays
    // within about a quantization step times the edge length (cells of 1/6, step pi / 2^bits).
    const Positions V = apps::detail::decode_placement(q.file.groups[0], decoded.tets,
                                                       angles::build_topology(decoded.tets, static_cast<int>(decoded.n_vertices)), "mem");
    CHECK(angles::tet_quality(V, decoded.tets).n_inverted == 0);
    const double error = vertex_error(V, mesh.V);
    MESSAGE(bits << " bits: " << q.report.geometry_bpv << " bits/vertex, vertex error " << error << " of the diagonal, angle rms "
                 << q.report.rms_error * 180 / std::numbers::pi << " deg");
    CHECK(error < std::numbers::pi / (1 << bits) / 6 / std::sqrt(3.0));
    CHECK(error < previous_error);
    previous_error = error;
    // Three indices per added vertex at most: far below the paper's six angles per tet.
    CHECK(q.file.groups[0].n_indices <= 3 * static_cast<std::uint64_t>(mesh.V.rows()));
    apps::QuantizeOptions paper;
    paper.bits = 2;
    CHECK(q.report.geometry_bpv < apps::quantize(field, paper).report.geometry_bpv);
  }
}

TEST_CASE("placement: each component starts from its own first tet") {
  const TetMesh mesh = two_cubes();
  const apps::Quantized q = apps::quantize(angles::angle_field_of(mesh), placement(6));
  CHECK(q.report.n_raw_vertices >= 8);  // two first tets of 4 vertices
  const format::AngleField decoded = decoded_from_bytes(q.file);
  const Positions V = apps::detail::decode_placement(q.file.groups[0], decoded.tets,
                                                     angles::build_topology(decoded.tets, static_cast<int>(decoded.n_vertices)), "mem");
  CHECK(angles::tet_quality(V, decoded.tets).n_inverted == 0);
  CHECK(vertex_error(V, mesh.V) < 0.01);
}

TEST_CASE("placement: refused options and damaged streams") {
  const TetMesh mesh = test::cube_mesh(3, 0.2, 7);
  format::AngleField field = angles::angle_field_of(mesh);
  apps::QuantizeOptions o = placement(5);
  o.boundary_bits = 6;
  CHECK_THROWS_WITH_AS((void)apps::quantize(field, o), doctest::Contains("does not combine"), InvalidInput);
  o = placement(0);
  CHECK_THROWS_WITH_AS((void)apps::quantize(field, o), doctest::Contains("bits >= 1"), InvalidInput);
  format::AngleField no_positions = field;
  no_positions.positions.reset();
  CHECK_THROWS_WITH_AS((void)apps::quantize(no_positions, placement(5)), doctest::Contains("source positions"), InvalidInput);
  apps::QuantizeOptions raw_alone;
  raw_alone.raw_coordinates = true;
  CHECK_THROWS_WITH_AS((void)apps::quantize(field, raw_alone), doctest::Contains("option of placement"), InvalidInput);

  const format::CompressedField good = apps::quantize(field, placement(5)).file;
  // A placement group in a file that says 1.0 is refused by the reader.
  std::vector<std::uint8_t> old = bytes_of(good);
  old[8] = 1;
  std::stringstream s(std::string(old.begin(), old.end()));
  CHECK_THROWS_AS((void)format::read_compressed_field(s, "mem"), FormatError);
  // Every damaged byte of the stream: FormatError or a decode, never a crash or another error;
  // also of a coding 4 stream (seeds, escapes and moves as offsets) of a strongly jittered cube.
  const auto [rejected, trials] = test::damaged_decodes(good, [](format::CompressedField& f) -> auto& { return f.groups[0].stream; }, {0x01, 0x80});
  MESSAGE(rejected << " of " << trials << " damaged placement streams rejected");
  CHECK(rejected > trials / 2);
  const format::CompressedField compact = apps::quantize(angles::angle_field_of(test::cube_mesh(4, 0.35, 1)), placement(2)).file;
  REQUIRE(compact.groups[0].coding == format::IndexCoding::placement_compact_seeds);
  const auto [rejected3, trials3] = test::damaged_decodes(compact, [](format::CompressedField& f) -> auto& { return f.groups[0].stream; }, {0x01, 0x80});
  MESSAGE(rejected3 << " of " << trials3 << " damaged coding 4 streams rejected");
  CHECK(rejected3 > trials3 / 2);
  format::CompressedField bad = good;
  bad.groups[0].n_indices += 3;
  CHECK_THROWS_WITH_AS((void)apps::dequantize(bad, "mem"), doctest::Contains("indices"), FormatError);
}

namespace {

/// Whether every interior edge of P's wheels sums to 2 pi (each wheel wound once): the edge
/// constraints (Eq. 4) within 1e-6.
bool wound_once(const TetIndices& T, const Positions& P) {
  const angles::ConstraintSet set(angles::build_topology(T, static_cast<int>(P.rows())), angles::Prescriptions{});
  return angles::violations(set, angles::dihedral_angles(P, T)).max[static_cast<std::size_t>(angles::Family::edge)] < 1e-6;
}

} // namespace

TEST_CASE("placement repair: inverted tets are mended by moving few vertices, every wheel wound once") {
  const TetMesh mesh = test::cube_mesh(6, 0.2, 11);
  const angles::Topology topo = angles::build_topology(mesh.T, static_cast<int>(mesh.V.rows()));
  // A decoded mesh: the source, drifted by a smooth shift (the repair starts freed vertices
  // from their source positions plus that drift), with two interior vertices thrown through
  // their neighbours, inverting their tets.
  Positions P = mesh.V;
  for (Eigen::Index v = 0; v < P.rows(); ++v) P.row(v) += 0.01 * Eigen::RowVector3d(std::sin(3 * P(v, 1)), P(v, 2), 0);
  std::vector<int> interior;
  for (int v = 0; v < P.rows(); ++v)
    if (!topo.vertex_on_boundary[static_cast<std::size_t>(v)]) interior.push_back(v);
  REQUIRE(interior.size() > 20);
  P.row(interior[3]) += Eigen::RowVector3d(0.4, 0.3, -0.2);
  P.row(interior[17]) -= Eigen::RowVector3d(0.3, 0.3, 0.3);
  const int n_inverted = angles::tet_quality(P, mesh.T).n_inverted;
  REQUIRE(n_inverted > 0);
  const Positions tangled = P;
  bool fell_back = true;
  const std::vector<format::VertexMove> moves = apps::detail::repair_placement(mesh.T, topo, mesh.V, P, &fell_back);
  MESSAGE(n_inverted << " tets inverted: " << moves.size() << " of " << P.rows() << " vertices moved");
  CHECK_FALSE(fell_back);
  CHECK(angles::tet_quality(P, mesh.T).n_inverted == 0);
  CHECK(wound_once(mesh.T, P));
  CHECK(!moves.empty());
  CHECK(moves.size() < static_cast<std::size_t>(P.rows()) / 4);
  for (std::size_t i = 1; i < moves.size(); ++i) CHECK(moves[i].vertex > moves[i - 1].vertex);
  // The moves are what the decoder applies: the tangled positions plus the moves give P.
  Positions applied = tangled;
  apps::detail::apply_moves(moves, applied, "mem");
  CHECK(applied == P);
  CHECK_THROWS_WITH_AS(apps::detail::apply_moves({{static_cast<std::uint64_t>(P.rows()), {0, 0, 0}}}, applied, "mem"),
                       doctest::Contains("vertex"), FormatError);
}

TEST_CASE("placement repair: coarse placement of a jittered cube decodes without inverted tets, in both forms") {
  // At 2 and 3 bits some vertices of a strongly jittered cube have no position that keeps their
  // tets positive; the repair mends them. Raw coordinates carry the moves in chunk pmov (2.2);
  // compact coordinates (the default, coding 4, 4.0) as offsets at the end of the stream, which
  // costs fewer bits and decodes as positive.
  int repaired = 0;
  for (const unsigned seed : {1u, 2u, 3u})
    for (const int bits : {2, 3}) {
      const format::AngleField field = angles::angle_field_of(test::cube_mesh(5, 0.35, seed));
      apps::QuantizeOptions raw = placement(bits);
      raw.raw_coordinates = true;
      const apps::Quantized qr = apps::quantize(field, raw);
      const apps::Quantized qc = apps::quantize(field, placement(bits));
      for (const apps::Quantized* q : {&qr, &qc}) {
        CHECK(q->report.n_inverted_decoded == 0);
        CHECK_FALSE(q->report.repair_fell_back);
        const format::AngleField decoded = decoded_from_bytes(q->file);
        REQUIRE(decoded.positions.has_value());
        CHECK(angles::tet_quality(*decoded.positions, decoded.tets).n_inverted == 0);
        CHECK(wound_once(decoded.tets, *decoded.positions));
      }
      CHECK(qc.file.vertex_moves.empty());
      CHECK(bytes_of(qc.file)[8] == 4);
      CHECK(qc.report.geometry_bpv < qr.report.geometry_bpv);
      MESSAGE("seed " << seed << ", " << bits << " bits: " << qr.report.n_raw_vertices << " raw, " << qr.report.n_moved_vertices
                      << " moved; geometry " << qr.report.geometry_bpv << " bits/vertex raw, " << qc.report.geometry_bpv << " compact");
      if (qr.report.n_moved_vertices == 0) continue;
      ++repaired;
      CHECK(qr.file.vertex_moves.size() == qr.report.n_moved_vertices);
      CHECK(bytes_of(qr.file)[10] == 2);  // minor 2: the chunk pmov
    }
  MESSAGE(repaired << " of 6 encodings needed the repair");
  CHECK(repaired > 0);
}

TEST_CASE("placement compact coordinates: the decoder gets the encoder's positions bit for bit") {
  // The encoder runs the decoder's arithmetic, escapes, moves and (coding 4) seeds included: what
  // it reports as decoded is what decode_placement computes from the stream alone. Coding 3 is
  // written by no tool any more but still read (3.0 files).
  using apps::detail::PlacementForm;
  int compact = 0;
  for (const PlacementForm form : {PlacementForm::compact, PlacementForm::compact_seeds})
    for (const unsigned seed : {1u, 2u, 3u})
      for (const int bits : {2, 3, 5}) {
        const TetMesh mesh = test::cube_mesh(5, 0.35, seed);
        const angles::Topology topo = angles::build_topology(mesh.T, static_cast<int>(mesh.V.rows()));
        apps::detail::PlacementStats stats;
        const apps::detail::PlacementCode code = apps::detail::encode_placement(mesh.T, topo, mesh.V, bits, form, &stats);
        CHECK(code.moves.empty());
        const Positions P = apps::detail::decode_placement(code.group, mesh.T, topo, "mem");
        CHECK(P == stats.decoded);
        CHECK(angles::tet_quality(P, mesh.T).n_inverted == 0);
        if (form == PlacementForm::compact_seeds) CHECK(code.group.coding == format::IndexCoding::placement_compact_seeds);
        if (!format::has_compact_coordinates(code.group.coding)) continue;
        ++compact;
        // Each coordinate is within its level's step of what the raw form sends: the vertex error
        // stays within a quantization step of the source, as with raw coordinates.
        CHECK(vertex_error(P, mesh.V) < std::numbers::pi / (1 << bits) / 5);
      }
  CHECK(compact > 9);
}

TEST_CASE("placement coding 4: each component's seed is one raw vertex and three compact ones") {
  // Two jittered cubes of sizes 1 and 0.01: two seed tets, each on a grid of its own scale.
  const TetMesh m = two_cubes(0.01);
  const angles::Topology topo = angles::build_topology(m.T, static_cast<int>(m.V.rows()));
  using apps::detail::PlacementForm;
  apps::detail::PlacementStats seeds, raw;
  const auto compact = apps::detail::encode_placement(m.T, topo, m.V, 6, PlacementForm::compact_seeds, &seeds);
  const auto plain = apps::detail::encode_placement(m.T, topo, m.V, 6, PlacementForm::compact, &raw);
  CHECK(seeds.n_seed_vertices == 8);
  CHECK(apps::detail::decode_placement(compact.group, m.T, topo, "mem") == seeds.decoded);
  CHECK(angles::tet_quality(seeds.decoded, m.T).n_inverted == 0);
  // Six vertices of 192 raw bits became offsets: the stream is shorter by most of that.
  MESSAGE("stream " << compact.group.stream.size() << " bytes with compact seeds, " << plain.group.stream.size() << " raw");
  CHECK(compact.group.stream.size() + 100 < plain.group.stream.size());
  // Each cube within a fifth of a quantization step of its own size (the grid follows the seed).
  const Eigen::Index n = m.V.rows() / 2;
  for (const Eigen::Index first : {Eigen::Index{0}, n})
    CHECK(vertex_error(seeds.decoded.middleRows(first, n), m.V.middleRows(first, n)) < std::numbers::pi / 64 / 5);
}

TEST_CASE("placement: what three coded angles complete is what the repair leaves alone") {
  // The encoder takes a candidate only when the tets it completes are clear of the repair's share
  // of their source's volume and wind no edge twice (the repair's criteria, repair_tangles): so
  // the repair only mends the tets of escaped and seed vertices and their neighbourhoods.
  const double ratio = flatten::RepairSettings{}.volume_ratio;
  int checked = 0;
  for (const unsigned seed : {1u, 2u, 3u})
    for (const int bits : {2, 3}) {
      const TetMesh mesh = test::cube_mesh(5, 0.35, seed);
      const angles::Topology topo = angles::build_topology(mesh.T, static_cast<int>(mesh.V.rows()));
      apps::detail::PlacementStats stats;
      (void)apps::detail::encode_placement(mesh.T, topo, mesh.V, bits, apps::detail::PlacementForm::compact_seeds, &stats);
      const Positions& P = stats.before_repair;
      REQUIRE(stats.completed_by_indices.size() == static_cast<std::size_t>(mesh.T.rows()));
      for (Eigen::Index t = 0; t < mesh.T.rows(); ++t) {
        if (!stats.completed_by_indices[static_cast<std::size_t>(t)]) continue;
        ++checked;
        CHECK(signed_volume(P, mesh.T.row(t).transpose()) > ratio * std::max(signed_volume(mesh.V, mesh.T.row(t).transpose()), 0.0));
      }
      // Every edge whose wheel was completed by coded angles alone is wound once.
      const DihedralAngles theta = angles::dihedral_angles(P, mesh.T);
      for (int e = 0; e < topo.n_edges(); ++e) {
        bool by_indices = true;
        double sum = 0;
        for (const angles::WheelEntry& w : topo.wheel_of(e)) {
          by_indices = by_indices && stats.completed_by_indices[static_cast<std::size_t>(w.tet)];
          sum += theta(w.tet, w.column);
        }
        if (!by_indices) continue;
        if (topo.edge_on_boundary[static_cast<std::size_t>(e)]) CHECK(sum < 2 * std::numbers::pi);
        else CHECK(std::abs(sum - 2 * std::numbers::pi) < std::numbers::pi);
      }
    }
  MESSAGE(checked << " tets completed by coded angles checked");
  CHECK(checked > 1000);
}
