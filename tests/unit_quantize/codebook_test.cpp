// SPDX-License-Identifier: GPL-3.0-or-later
// The paper's codebook (Sec. 5.5) against a direct recursive transcription, nearest-sample
// coding against a brute-force search, and what quantize() codes and decodes.
#include "test_support.hpp"

#include <dihedra/angles/dihedral.hpp>
#include <dihedra/angles/summary.hpp>
#include <dihedra/apps/quantize.hpp>
#include <dihedra/core/errors.hpp>

#include <doctest/doctest.h>

#include <algorithm>
#include <array>
#include <numeric>
#include <cmath>
#include <numbers>
#include <random>

using namespace dihedra;

namespace {

/// Sec. 5.5 as written: split a bin at its mean, recursively, `levels` times; a sample is the
/// mean of its bin (an empty bin inherits its parent's).
void split(const std::vector<double>& bin, double parent_mean, int levels, std::vector<double>& out) {
  double mean = parent_mean;
  if (!bin.empty()) {
    double sum = 0;
    for (double v : bin) sum += v;
    mean = sum / static_cast<double>(bin.size());
  }
  if (levels == 0) {
    out.push_back(mean);
    return;
  }
  std::vector<double> left, right;
  for (double v : bin) (v < mean ? left : right).push_back(v);
  split(left, mean, levels - 1, out);
  split(right, mean, levels - 1, out);
}

Eigen::VectorXd random_angles(int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::gamma_distribution<double> g(6.0, 0.2);  // skewed, like real dihedral angles
  Eigen::VectorXd a(n);
  for (int i = 0; i < n; ++i) a[i] = std::min(std::numbers::pi, g(rng));
  return a;
}

} // namespace

TEST_CASE("quantize: the codebook has 2^n nondecreasing samples that are the bin means") {
  const Eigen::VectorXd a = random_angles(5000, 3);
  for (int bits = 0; bits <= 8; ++bits) {
    const std::vector<double> cb = apps::histogram_codebook(a, bits);
    REQUIRE(cb.size() == (std::size_t{1} << bits));
    CHECK(std::is_sorted(cb.begin(), cb.end()));
    std::vector<double> reference;
    split(std::vector<double>(a.data(), a.data() + a.size()), 0, bits, reference);
    for (std::size_t i = 0; i < cb.size(); ++i) CHECK(cb[i] == doctest::Approx(reference[i]).epsilon(1e-12));
  }
  CHECK(apps::histogram_codebook(a, 0)[0] == doctest::Approx(a.mean()).epsilon(1e-14));
}

TEST_CASE("quantize: the codebook of equal or no angles repeats the value") {
  const Eigen::VectorXd same = Eigen::VectorXd::Constant(40, 1.25);
  for (double s : apps::histogram_codebook(same, 3)) CHECK(s == 1.25);
  for (double s : apps::histogram_codebook(Eigen::VectorXd(0), 2)) CHECK(s == doctest::Approx(std::numbers::pi / 2));
  CHECK_THROWS_AS((void)apps::histogram_codebook(same, 17), InvalidInput);
  CHECK_THROWS_AS((void)apps::histogram_codebook(same, -1), InvalidInput);
}

TEST_CASE("quantize: every angle gets the index of its nearest sample") {
  const Eigen::VectorXd a = random_angles(2000, 5);
  std::vector<double> cb = apps::histogram_codebook(a, 4);
  cb[3] = cb[4];  // a duplicate sample: the lower index must win
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(-0.2, std::numbers::pi + 0.2);
  for (int trial = 0; trial < 20000; ++trial) {
    const double x = trial < 16 ? cb[static_cast<std::size_t>(trial)] : u(rng);
    const std::uint32_t i = apps::nearest_sample(cb, x);
    for (std::size_t j = 0; j < cb.size(); ++j) CHECK(std::abs(x - cb[i]) <= std::abs(x - cb[j]));
    CHECK((i == 0 || cb[i - 1] != cb[i]));
  }
}

TEST_CASE("quantize: decoded angles are the samples of the nearest-sample indices") {
  const format::AngleField field = angles::angle_field_of(test::cube_mesh(3, 0.2, 2));
  const Eigen::Map<const Eigen::VectorXd> all(field.angles.data(), field.angles.size());
  for (const int bits : {1, 2, 4, 8}) {
    apps::QuantizeOptions o;
    o.bits = bits;
    o.order = apps::TetOrdering::keep;
    const apps::Quantized q = apps::quantize(field, o);
    const std::vector<double> cb = apps::histogram_codebook(all, bits);
    CHECK(q.file.groups.at(0).codebook == cb);
    const format::AngleField d = apps::dequantize(q.file, "mem");
    CHECK(d.tets == field.tets);
    CHECK(!d.positions.has_value());  // only the angles carry geometry
    double worst = 0;
    for (Eigen::Index k = 0; k < all.size(); ++k) {
      CHECK(d.angles.data()[k] == cb[apps::nearest_sample(cb, all[k])]);
      worst = std::max(worst, std::abs(d.angles.data()[k] - all[k]));
    }
    CHECK(q.report.max_error == worst);
    CHECK(q.report.geometry_bits >= bits * all.size());  // packed: exactly b bits per angle, plus headers
    CHECK(q.report.geometry_bits <= bits * all.size() + 64 * (cb.size() + 4) + 8);
  }
}

TEST_CASE("quantize: omitted closing angles are recovered from the 2 pi edge sum") {
  const format::AngleField field = angles::angle_field_of(test::cube_mesh(3, 0.15, 4));
  const auto topo = angles::build_topology(field.tets, static_cast<int>(field.n_vertices));
  apps::QuantizeOptions o;
  o.bits = 6;
  o.omit_closing = true;
  o.order = apps::TetOrdering::keep;
  const apps::Quantized q = apps::quantize(field, o);
  const format::AngleField d = apps::dequantize(q.file, "mem");
  const auto& cb = q.file.groups[0].codebook;
  int omitted = 0;
  for (int e = 0; e < topo.n_edges(); ++e) {
    if (topo.edge_on_boundary[static_cast<std::size_t>(e)]) continue;
    double sum = 0;
    int last = -1;
    for (int i = topo.wheel_offsets[static_cast<std::size_t>(e)]; i < topo.wheel_offsets[static_cast<std::size_t>(e) + 1]; ++i) {
      const auto& w = topo.wheel[static_cast<std::size_t>(i)];
      last = std::max(last, 6 * w.tet + w.column);
    }
    for (int i = topo.wheel_offsets[static_cast<std::size_t>(e)]; i < topo.wheel_offsets[static_cast<std::size_t>(e) + 1]; ++i) {
      const auto& w = topo.wheel[static_cast<std::size_t>(i)];
      if (6 * w.tet + w.column != last) sum += d.angles(w.tet, w.column);
    }
    const double recovered = d.angles.data()[last];
    CHECK(recovered == doctest::Approx(std::clamp(2 * std::numbers::pi - sum, cb.front(), cb.back())).epsilon(1e-12));
    ++omitted;
  }
  CHECK(q.report.groups[0].n_coded + omitted == q.report.groups[0].n_angles);
  CHECK(q.file.groups[0].n_indices == q.report.groups[0].n_coded);
  CHECK(omitted > 0);
}

TEST_CASE("quantize: boundary and interior angles get their own codebooks") {
  const format::AngleField field = angles::angle_field_of(test::cube_mesh(3, 0.2, 6));
  apps::QuantizeOptions o;
  o.bits = 0;
  o.boundary_bits = 5;
  o.entropy = true;
  o.order = apps::TetOrdering::keep;
  const apps::Quantized q = apps::quantize(field, o);
  REQUIRE(q.file.groups.size() == 2);
  CHECK(q.file.groups[0].selection == format::AngleSelection::interior_edges);
  CHECK(q.file.groups[0].codebook.size() == 1);
  CHECK(q.file.groups[0].coding == format::IndexCoding::packed);  // 0 bits: nothing to code
  CHECK(q.file.groups[1].codebook.size() == 32);
  CHECK(q.report.groups[0].n_angles + q.report.groups[1].n_angles == 6 * static_cast<std::uint64_t>(field.tets.rows()));
  CHECK(q.report.groups[1].rms_error < q.report.groups[0].rms_error);
  const format::AngleField d = apps::dequantize(q.file, "mem");
  const auto topo = angles::build_topology(field.tets, static_cast<int>(field.n_vertices));
  for (Eigen::Index t = 0; t < field.tets.rows(); ++t)
    for (int c = 0; c < 6; ++c)
      if (!topo.edge_on_boundary[static_cast<std::size_t>(topo.edge_of_angle(t, c))]) CHECK(d.angles(t, c) == q.file.groups[0].codebook[0]);
}

namespace {
/// A tet as (sorted ids, orientation parity of the file order against the sorted order).
std::vector<std::pair<std::array<int, 4>, int>> oriented_set(const TetIndices& T) {
  std::vector<std::pair<std::array<int, 4>, int>> out;
  for (Eigen::Index t = 0; t < T.rows(); ++t) {
    std::array<int, 4> ids{T(t, 0), T(t, 1), T(t, 2), T(t, 3)};
    int parity = 0;
    for (int i = 0; i < 4; ++i)
      for (int j = i + 1; j < 4; ++j) parity ^= ids[static_cast<std::size_t>(i)] > ids[static_cast<std::size_t>(j)];
    std::sort(ids.begin(), ids.end());
    out.emplace_back(ids, parity);
  }
  std::sort(out.begin(), out.end());
  return out;
}
} // namespace

TEST_CASE("quantize: the traversal order codes the same mesh with the same angles") {
  // A mesh listed in random order: the traversal order codes it much more cheaply, and the
  // decoded field is the same oriented tets, each with the samples of its own angles.
  const TetMesh cube = test::cube_mesh(4, 0.2, 7);
  format::AngleField field = angles::angle_field_of(cube);
  std::vector<Eigen::Index> order(static_cast<std::size_t>(field.tets.rows()));
  std::iota(order.begin(), order.end(), 0);
  std::shuffle(order.begin(), order.end(), std::mt19937(2));
  format::AngleField shuffled = field;
  for (std::size_t i = 0; i < order.size(); ++i) {
    shuffled.tets.row(static_cast<Eigen::Index>(i)) = field.tets.row(order[i]);
    shuffled.angles.row(static_cast<Eigen::Index>(i)) = field.angles.row(order[i]);
  }
  apps::QuantizeOptions keep, traversal;
  keep.order = apps::TetOrdering::keep;
  traversal.order = apps::TetOrdering::traversal;
  const apps::Quantized a = apps::quantize(shuffled, keep), b = apps::quantize(shuffled, traversal);
  MESSAGE("connectivity of a shuffled cube: " << a.report.connectivity_bpv << " bits per vertex in file order, "
                                              << b.report.connectivity_bpv << " in traversal order");
  CHECK(b.report.reordered);
  CHECK(b.report.connectivity_bits < 0.7 * a.report.connectivity_bits);
  CHECK(apps::quantize(shuffled, apps::QuantizeOptions{}).report.total_bits == std::min(a.report.total_bits, b.report.total_bits));
  const format::AngleField d = apps::dequantize(b.file, "mem");
  CHECK(oriented_set(d.tets) == oriented_set(field.tets));
  // Each decoded tet's angles are the samples of the source angles on the same vertex edges.
  const DihedralAngles source = angles::dihedral_angles(cube.V, d.tets);
  const auto& cb = b.file.groups[0].codebook;
  for (Eigen::Index k = 0; k < source.size(); ++k) CHECK(d.angles.data()[k] == cb[apps::nearest_sample(cb, source.data()[k])]);
}

TEST_CASE("quantize: bad options and prescriptions are refused") {
  format::AngleField field = angles::angle_field_of(test::cube_mesh(2));
  apps::QuantizeOptions o;
  o.bits = 17;
  CHECK_THROWS_AS((void)apps::quantize(field, o), InvalidInput);
  o.bits = 13;
  o.entropy = true;
  o.context = apps::IndexContext::tet_closing;  // the closing contexts stop at 12 bits
  CHECK_THROWS_AS((void)apps::quantize(field, o), InvalidInput);
  o.context = apps::IndexContext::automatic;  // which then picks tet alone
  CHECK(apps::quantize(field, o).file.groups[0].context == static_cast<std::uint8_t>(apps::IndexContext::tet));
  o = {};
  field.edge_sums.push_back({0, 1, std::numbers::pi});
  CHECK_THROWS_WITH_AS((void)apps::quantize(field, o), doctest::Contains("prescriptions"), InvalidInput);
  // A bound (BNDS) is kept, lowered to 90% of the sharpest angle (Kuhn tets: 45 deg).
  field.edge_sums.clear();
  field.theta_bound = 0.3;
  CHECK(apps::quantize(field, o).file.theta_bound == 0.3);
  field.theta_bound = 0.75;
  CHECK(*apps::quantize(field, o).file.theta_bound == doctest::Approx(0.9 * std::numbers::pi / 4));
}
