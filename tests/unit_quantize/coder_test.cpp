// SPDX-License-Identifier: GPL-3.0-or-later
// The coders of the .dafq streams (DAFQ.md sections 7-9): the range coder, its bit trees and
// integer model, the tet coder, and the index streams of every coding and context model.
#include "quantize_range_coder.hpp"
#include "quantize_shaping.hpp"
#include "quantize_streams.hpp"
#include "test_support.hpp"

#include <dihedra/angles/dihedral.hpp>
#include <dihedra/angles/summary.hpp>
#include <dihedra/apps/quantize.hpp>
#include <dihedra/core/errors.hpp>

#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>

using namespace dihedra;
using namespace dihedra::apps::detail;

TEST_CASE("quantize coder: random bits round trip and skewed bits cost their entropy") {
  for (const double p1 : {0.5, 0.1, 0.01}) {
    std::mt19937 rng(7);
    std::bernoulli_distribution coin(p1);
    std::vector<int> bits(100000);
    for (int& b : bits) b = coin(rng);
    RangeEncoder enc;
    BitModel m = kHalf;
    for (int b : bits) enc.bit(m, b);
    enc.direct_bits(0xABCDEu, 20);
    const std::vector<std::uint8_t> stream = enc.finish();
    RangeDecoder dec(stream.data(), stream.size(), "test");
    BitModel d = kHalf;
    for (int b : bits) REQUIRE(dec.bit(d) == b);
    CHECK(dec.direct_bits(20) == 0xABCDEu);
    CHECK_NOTHROW(dec.finish());
    const double entropy = -(p1 * std::log2(p1) + (1 - p1) * std::log2(1 - p1));
    const double rate = 8.0 * stream.size() / bits.size();
    MESSAGE("p1 " << p1 << ": " << rate << " bits per bit, entropy " << entropy);
    CHECK(rate < entropy * 1.06 + 0.002);
  }
}

TEST_CASE("quantize coder: bit trees and integers round trip") {
  std::mt19937 rng(3);
  std::vector<std::uint32_t> symbols(5000), integers(5000);
  for (auto& s : symbols) s = rng() % 32;
  for (std::size_t i = 0; i < integers.size(); ++i) integers[i] = i < 40 ? static_cast<std::uint32_t>(i) : (rng() >> (rng() % 32));
  integers.push_back(0xFFFFFFFFu);
  RangeEncoder enc;
  BitTree tree(5);
  IntegerModel ints;
  for (std::size_t i = 0; i < symbols.size(); ++i) {
    tree.encode(enc, symbols[i]);
    ints.encode(enc, integers[i]);
  }
  ints.encode(enc, integers.back());
  const auto stream = enc.finish();
  RangeDecoder dec(stream.data(), stream.size(), "test");
  BitTree tree2(5);
  IntegerModel ints2;
  for (std::size_t i = 0; i < symbols.size(); ++i) {
    REQUIRE(tree2.decode(dec) == symbols[i]);
    REQUIRE(ints2.decode(dec) == integers[i]);
  }
  CHECK(ints2.decode(dec) == 0xFFFFFFFFu);
  CHECK_NOTHROW(dec.finish());
  for (const std::int64_t v : {0, -1, 1, -2, 2, -1000000, 1000000})
    CHECK(unzigzag(zigzag(v)) == v);
}

TEST_CASE("quantize coder: a stream cut short or with bytes left over is rejected") {
  RangeEncoder enc;
  BitTree tree(8);
  for (int i = 0; i < 2000; ++i) tree.encode(enc, static_cast<std::uint32_t>(i * 37 % 256));
  const auto stream = enc.finish();
  const auto decode_all = [&](std::vector<std::uint8_t> s) {
    RangeDecoder dec(s.data(), s.size(), "test");
    BitTree t(8);
    for (int i = 0; i < 2000; ++i) (void)t.decode(dec);
    dec.finish();
  };
  CHECK_NOTHROW(decode_all(stream));
  CHECK_THROWS_WITH_AS(decode_all(std::vector<std::uint8_t>(stream.begin(), stream.end() - 1)), doctest::Contains("ends before"), FormatError);
  auto longer = stream;
  longer.push_back(0);
  CHECK_THROWS_WITH_AS(decode_all(longer), doctest::Contains("after its last symbol"), FormatError);
  CHECK_THROWS_AS(decode_all({0, 1, 2}), FormatError);
}

TEST_CASE("quantize coder: tets round trip losslessly in any order and numbering") {
  TetMesh cube = test::cube_mesh(6, 0.1, 1);
  // Shuffle tets, the vertex numbering and the local order (an even permutation keeps orientation).
  std::mt19937 rng(9);
  std::vector<int> perm(static_cast<std::size_t>(cube.V.rows()));
  std::iota(perm.begin(), perm.end(), 0);
  std::shuffle(perm.begin(), perm.end(), rng);
  TetIndices shuffled = cube.T;
  std::vector<Eigen::Index> order(static_cast<std::size_t>(cube.T.rows()));
  std::iota(order.begin(), order.end(), 0);
  std::shuffle(order.begin(), order.end(), rng);
  for (Eigen::Index t = 0; t < cube.T.rows(); ++t) {
    for (int k = 0; k < 4; ++k) shuffled(t, k) = perm[static_cast<std::size_t>(cube.T(order[static_cast<std::size_t>(t)], k))];
    if (t % 3 == 0) {  // rotate three ids: an even permutation
      const int a = shuffled(t, 0);
      shuffled(t, 0) = shuffled(t, 1);
      shuffled(t, 1) = shuffled(t, 2);
      shuffled(t, 2) = a;
    }
  }
  for (const TetIndices* T : {&cube.T, &shuffled}) {
    const auto stream = encode_tets(*T);
    const TetIndices back = decode_tets(stream, static_cast<std::uint64_t>(T->rows()), static_cast<std::uint64_t>(cube.V.rows()), "test");
    CHECK(back == *T);
    MESSAGE(std::string(T == &cube.T ? "file order: " : "shuffled: ") << 8.0 * stream.size() / T->rows() << " bits per tet");
  }
  // Isolated vertices are allowed (n_vertices above the largest id); a count below it is not.
  const auto stream = encode_tets(cube.T);
  CHECK(decode_tets(stream, static_cast<std::uint64_t>(cube.T.rows()), static_cast<std::uint64_t>(cube.V.rows()) + 5, "t") == cube.T);
  CHECK_THROWS_AS((void)decode_tets(stream, static_cast<std::uint64_t>(cube.T.rows()), 10, "t"), FormatError);
  CHECK_THROWS_AS((void)decode_tets(stream, static_cast<std::uint64_t>(cube.T.rows()) + 1, static_cast<std::uint64_t>(cube.V.rows()), "t"), FormatError);
}

TEST_CASE("quantize coder: every coding and context round trips the indices exactly") {
  const format::AngleField field = angles::angle_field_of(test::cube_mesh(4, 0.2, 8));
  struct Case { int bits, boundary_bits; bool entropy; apps::IndexContext context; bool omit; };
  const std::vector<Case> cases{{4, -1, false, apps::IndexContext::none, false}, {3, -1, true, apps::IndexContext::none, false},
                                {5, -1, true, apps::IndexContext::column, false}, {6, -1, true, apps::IndexContext::closing, false},
                                {12, -1, true, apps::IndexContext::closing, false}, {16, -1, true, apps::IndexContext::column, false},
                                {3, 6, true, apps::IndexContext::closing, true}, {2, 3, false, apps::IndexContext::none, true},
                                {1, 0, true, apps::IndexContext::column, false},
                                {2, -1, true, apps::IndexContext::tet, false}, {8, -1, true, apps::IndexContext::tet_closing, false},
                                {5, 2, true, apps::IndexContext::tet_closing, true}, {16, -1, true, apps::IndexContext::tet, false}};
  for (const Case& c : cases) {
    apps::QuantizeOptions o;
    o.bits = c.bits;
    o.boundary_bits = c.boundary_bits;
    o.entropy = c.entropy;
    o.context = c.context;
    o.omit_closing = c.omit;
    o.order = apps::TetOrdering::keep;  // the slots below are those of the field's own order
    CAPTURE(c.bits);
    CAPTURE(c.boundary_bits);
    CAPTURE(static_cast<int>(c.context));
    const apps::Quantized q = apps::quantize(field, o);
    const auto topo = angles::build_topology(field.tets, static_cast<int>(field.n_vertices));
    const Slots slots = slots_of(topo);
    for (const auto& g : q.file.groups) {
      // The coded slots of the group, as DAFQ.md 7.2 defines them.
      std::vector<std::int64_t> coded;
      for (std::int64_t s = 0; s < slots.size(); ++s) {
        const bool b = slots.boundary[static_cast<std::size_t>(s)];
        if ((g.selection == format::AngleSelection::interior_edges && b) || (g.selection == format::AngleSelection::boundary_edges && !b)) continue;
        if (g.omit_closing && slots.closing[static_cast<std::size_t>(s)]) continue;
        coded.push_back(s);
      }
      REQUIRE(coded.size() == g.n_indices);
      std::vector<std::uint32_t> expected(coded.size());
      std::vector<double> values(static_cast<std::size_t>(slots.size()), 0.0);
      for (std::size_t i = 0; i < coded.size(); ++i) {
        expected[i] = apps::nearest_sample(g.codebook, field.angles.data()[coded[i]]);
        values[static_cast<std::size_t>(coded[i])] = g.codebook[expected[i]];
      }
      CHECK(encode_indices(g, coded, expected, slots, values) == g.stream);
      std::vector<double> decoded(static_cast<std::size_t>(slots.size()), 0.0);
      CHECK(decode_indices(g, coded, slots, decoded, "test") == expected);
    }
  }
}

TEST_CASE("quantize shaping: angle gradients match the angles and their finite differences") {
  const TetMesh tet = test::random_tet(4);
  const Eigen::Vector4i ids(0, 1, 2, 3);
  const auto g = angle_gradients(tet.V, ids);
  // Central differences of angles::dihedral_angles with another step.
  const double h = 1e-5;
  for (int k = 0; k < 4; ++k)
    for (int j = 0; j < 3; ++j) {
      Positions plus = tet.V, minus = tet.V;
      plus(k, j) += h;
      minus(k, j) -= h;
      const Eigen::Matrix<double, 1, 6> d = (angles::dihedral_angles(plus, tet.T) - angles::dihedral_angles(minus, tet.T)) / (2 * h);
      for (int c = 0; c < 6; ++c) CHECK(g(c, 3 * k + j) == doctest::Approx(d[c]).epsilon(1e-6).scale(1));
    }
  // A translation does not change an angle, a scaling neither: the gradients see neither.
  for (int c = 0; c < 6; ++c) {
    double tx = 0, radial = 0;
    for (int k = 0; k < 4; ++k) {
      tx += g(c, 3 * k);
      radial += g.row(c).segment<3>(3 * k).dot(tet.V.row(k));
    }
    CHECK(std::abs(tx) < 1e-6);
    CHECK(std::abs(radial) < 1e-6);
  }
}

TEST_CASE("quantize shaping: each angle gets one of its two neighbouring samples") {
  const TetMesh mesh = test::cube_mesh(4, 0.2, 3);
  const format::AngleField field = angles::angle_field_of(mesh);
  apps::QuantizeOptions o;
  o.bits = 3;
  o.noise_shaping = true;
  o.order = apps::TetOrdering::keep;
  const apps::Quantized q = apps::quantize(field, o);
  CHECK(q.report.shaped);
  const format::AngleField d = apps::dequantize(q.file, "mem");
  const auto& cb = q.file.groups[0].codebook;
  int not_nearest = 0;
  for (Eigen::Index k = 0; k < d.angles.size(); ++k) {
    const double theta = field.angles.data()[k], got = d.angles.data()[k];
    const auto it = std::lower_bound(cb.begin(), cb.end(), theta);
    const double above = it == cb.end() ? cb.back() : *it, below = it == cb.begin() ? cb.front() : *(it - 1);
    CHECK((got == above || got == below || got == cb[cb.size() - 2]));
    not_nearest += got != cb[apps::nearest_sample(cb, theta)];
  }
  MESSAGE(not_nearest << " of " << d.angles.size() << " angles shaped away from the nearest sample");
  CHECK(not_nearest > 0);
  // Without source positions there is nothing to shape with: the nearest samples.
  format::AngleField bare = field;
  bare.positions.reset();
  CHECK_FALSE(apps::quantize(bare, o).report.shaped);
}

TEST_CASE("quantize coder: rate-distortion optimized indices cost fewer bits and still decode exactly") {
  const format::AngleField field = angles::angle_field_of(test::cube_mesh(5, 0.2, 9));
  apps::QuantizeOptions o;
  o.bits = 3;
  o.entropy = true;
  o.order = apps::TetOrdering::keep;
  const apps::Quantized plain = apps::quantize(field, o);
  o.rate_weight = 0.5;
  const apps::Quantized rdo = apps::quantize(field, o);
  MESSAGE("3 bits: " << plain.report.geometry_bpv << " bits per vertex, with rate weight 0.5: " << rdo.report.geometry_bpv);
  CHECK(rdo.report.geometry_bits < 0.95 * plain.report.geometry_bits);
  CHECK(rdo.report.rms_error > plain.report.rms_error);
  // Every decoded angle is one of the two samples around its source angle; the report's
  // errors are those of the decoded field.
  const format::AngleField d = apps::dequantize(rdo.file, "mem");
  const auto& cb = rdo.file.groups[0].codebook;
  double worst = 0;
  for (Eigen::Index k = 0; k < d.angles.size(); ++k) {
    const double theta = field.angles.data()[k], got = d.angles.data()[k];
    const auto it = std::lower_bound(cb.begin(), cb.end(), theta);
    const double above = it == cb.end() ? cb.back() : *it, below = it == cb.begin() ? cb.front() : *(it - 1);
    CHECK((got == above || got == below || got == cb[cb.size() - 2]));
    worst = std::max(worst, std::abs(got - theta));
  }
  CHECK(rdo.report.max_error == worst);
}
