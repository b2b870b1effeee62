// SPDX-License-Identifier: GPL-3.0-or-later
// Placement coding (.dafq 2.0, DAFQ.md 7.5): the apex from three dihedral angles against known
// tets, round trips through the container (the decoded field is consistent, every tet positive,
// vertices within a quantization step of their source), rates below the paper's coding, and
// damaged or refused inputs.
#include "damage.hpp"
#include "quantize_placement.hpp"
#include "test_support.hpp"

#include <dihedra/angles/dihedral.hpp>
#include <dihedra/angles/summary.hpp>
#include <dihedra/apps/quantize.hpp>
#include <dihedra/core/errors.hpp>
#include <dihedra/core/local_edges.hpp>
#include <dihedra/flatten/flatten.hpp>
#include <dihedra/format/compressed_field.hpp>

#include <doctest/doctest.h>

#include <cmath>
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

/// Two cube meshes side by side: two components, each with its own first tet.
TetMesh two_cubes() {
  const TetMesh a = test::cube_mesh(3, 0.2, 5);
  TetMesh m;
  m.V.resize(2 * a.V.rows(), 3);
  m.V << a.V, a.V.rowwise() + Eigen::RowVector3d(2, 0, 0);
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
    CHECK(bytes[8] == 2);  // major 2: placement is a 2.0 feature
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

  const format::CompressedField good = apps::quantize(field, placement(5)).file;
  // A placement group in a file that says 1.0 is refused by the reader.
  std::vector<std::uint8_t> old = bytes_of(good);
  old[8] = 1;
  std::stringstream s(std::string(old.begin(), old.end()));
  CHECK_THROWS_AS((void)format::read_compressed_field(s, "mem"), FormatError);
  // Every damaged byte of the stream: FormatError or a decode, never a crash or another error.
  const auto [rejected, trials] = test::damaged_decodes(good, [](format::CompressedField& f) -> auto& { return f.groups[0].stream; }, {0x01, 0x80});
  MESSAGE(rejected << " of " << trials << " damaged placement streams rejected");
  CHECK(rejected > trials / 2);
  format::CompressedField bad = good;
  bad.groups[0].n_indices += 3;
  CHECK_THROWS_WITH_AS((void)apps::dequantize(bad, "mem"), doctest::Contains("indices"), FormatError);
}
