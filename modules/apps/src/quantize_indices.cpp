// SPDX-License-Identifier: GPL-3.0-or-later
// Index streams of formats/DAFQ.md section 7: packed fixed-width indices (the paper's code) or
// adaptive range coding with a context model.
#include "quantize_range_coder.hpp"
#include "quantize_streams.hpp"

#include <dihedra/apps/quantize.hpp>
#include <dihedra/core/errors.hpp>

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <numbers>

#include <fmt/format.h>

namespace dihedra::apps::detail {

Slots slots_of(const angles::Topology& topo) {
  Slots s;
  const std::int64_t n = 6 * static_cast<std::int64_t>(topo.n_tets);
  const auto n_edges = static_cast<std::size_t>(topo.n_edges());
  s.edge.resize(static_cast<std::size_t>(n));
  s.boundary.resize(static_cast<std::size_t>(n));
  s.closing.assign(static_cast<std::size_t>(n), 0);
  s.wheel_offsets.assign(n_edges + 1, 0);
  for (std::int64_t k = 0; k < n; ++k) {
    const int e = topo.edge_of_angle(k / 6, k % 6);
    s.edge[static_cast<std::size_t>(k)] = e;
    s.boundary[static_cast<std::size_t>(k)] = topo.edge_on_boundary[static_cast<std::size_t>(e)];
    ++s.wheel_offsets[static_cast<std::size_t>(e) + 1];
  }
  for (std::size_t e = 0; e < n_edges; ++e) s.wheel_offsets[e + 1] += s.wheel_offsets[e];
  // Counting sort by edge: scanning the slots in ascending order leaves each wheel ascending.
  s.wheel_slots.resize(static_cast<std::size_t>(n));
  std::vector<std::int64_t> fill(s.wheel_offsets.begin(), s.wheel_offsets.end() - 1);
  for (std::int64_t k = 0; k < n; ++k) s.wheel_slots[static_cast<std::size_t>(fill[static_cast<std::size_t>(s.edge[static_cast<std::size_t>(k)])]++)] = k;
  for (std::size_t e = 0; e < n_edges; ++e)
    if (!topo.edge_on_boundary[e]) s.closing[static_cast<std::size_t>(s.wheel_slots[static_cast<std::size_t>(s.wheel_offsets[e + 1] - 1)])] = 1;
  return s;
}

double closing_prediction(const Slots& slots, std::int64_t s, const std::vector<double>& values) {
  const auto e = static_cast<std::size_t>(slots.edge[static_cast<std::size_t>(s)]);
  double sum = 0;
  for (std::int64_t i = slots.wheel_offsets[e]; i < slots.wheel_offsets[e + 1]; ++i) {
    const std::int64_t other = slots.wheel_slots[static_cast<std::size_t>(i)];
    if (other != s) sum += values[static_cast<std::size_t>(other)];
  }
  return 2 * std::numbers::pi - sum;
}

namespace {

/// Contexts of the tet model: column c with the classes of the c angles before it in the tet
/// (4 classes each) is context kTetContextOffset[c] + sum_k class_k 4^k: 1365 in all.
constexpr std::array<int, 7> kTetContextOffset{0, 1, 5, 21, 85, 341, 1365};
/// Levels of a symbol's bit tree that depend on the context; deeper levels depend on the
/// column only (context 0: on nothing): they are nearly uniform, and with a model per context
/// they would learn too slowly.
constexpr int kContextLevels = 4;

/// The adaptive models of one range-coded group (DAFQ.md 7.4).
class IndexModels {
public:
  explicit IndexModels(const format::QuantizedAngles& g)
      : context_(static_cast<IndexContext>(g.context)), bits_(g.bits), top_(std::min(g.bits, std::uint8_t{kContextLevels})) {
    const int n_contexts = context_ == IndexContext::none ? 1 : tet_classes() ? kTetContextOffset[6] : 6;
    top_models_.assign(static_cast<std::size_t>(n_contexts) << top_, kHalf);
    low_models_.assign(std::size_t{6} << bits_, kHalf);
    if (predicts_closing()) residual_.emplace_back(bits_ + 1);
  }
  bool tet_classes() const { return context_ == IndexContext::tet || context_ == IndexContext::tet_closing; }
  bool predicts_closing() const { return context_ == IndexContext::closing || context_ == IndexContext::tet_closing; }
  bool predicts(const Slots& slots, std::int64_t s) const { return predicts_closing() && slots.closing[static_cast<std::size_t>(s)]; }
  BitTree& residual() { return residual_[0]; }

  /// The class of an index for the contexts of later angles of its tet: its top two bits.
  std::uint32_t class_of(std::uint32_t q) const { return bits_ >= 2 ? q >> (bits_ - 2) : q; }

  /// Context of slot s = 6 t + c given the classes of the coded angles before it in its tet.
  std::size_t context_of(std::int64_t s, const std::array<std::uint32_t, 6>& classes) const {
    const int c = static_cast<int>(s % 6);
    if (context_ == IndexContext::none) return 0;
    if (!tet_classes()) return static_cast<std::size_t>(c);
    std::size_t ctx = 0;
    for (int k = c - 1; k >= 0; --k) ctx = 4 * ctx + classes[static_cast<std::size_t>(k)];
    return static_cast<std::size_t>(kTetContextOffset[static_cast<std::size_t>(c)]) + ctx;
  }

  /// Model of tree node m (1 .. 2^bits - 1) of slot s in context ctx.
  BitModel& model(std::size_t ctx, std::int64_t s, std::uint32_t m) {
    const int depth = std::bit_width(m) - 1;
    if (depth < top_) return top_models_[(ctx << top_) + m];
    const std::size_t column = context_ == IndexContext::none ? 0 : static_cast<std::size_t>(s % 6);
    return low_models_[(column << bits_) + m];
  }

  void encode(RangeEncoder& e, std::size_t ctx, std::int64_t s, std::uint32_t q) {
    std::uint32_t m = 1;
    for (int i = bits_ - 1; i >= 0; --i) {
      const int b = static_cast<int>((q >> i) & 1u);
      e.bit(model(ctx, s, m), b);
      m = (m << 1) | static_cast<std::uint32_t>(b);
    }
  }
  /// Bits that coding q would cost now (-log2 of the path's probabilities).
  double cost(std::size_t ctx, std::int64_t s, std::uint32_t q) {
    double bits = 0;
    std::uint32_t m = 1;
    for (int i = bits_ - 1; i >= 0; --i) {
      const int b = static_cast<int>((q >> i) & 1u);
      bits += bit_cost(model(ctx, s, m), b);
      m = (m << 1) | static_cast<std::uint32_t>(b);
    }
    return bits;
  }
  double residual_cost(std::uint32_t z) {
    double bits = 0;
    std::uint32_t m = 1;
    for (int i = bits_; i >= 0; --i) {  // the residual tree has bits + 1 levels
      const int b = static_cast<int>((z >> i) & 1u);
      bits += bit_cost(residual_[0].model(m), b);
      m = (m << 1) | static_cast<std::uint32_t>(b);
    }
    return bits;
  }
  static double bit_cost(BitModel p, int bit) {
    const double p0 = static_cast<double>(p) / (1u << kProbabilityBits);
    return -std::log2(bit ? 1 - p0 : p0);
  }

  std::uint32_t decode(RangeDecoder& d, std::size_t ctx, std::int64_t s) {
    std::uint32_t m = 1;
    for (int i = 0; i < bits_; ++i) m = (m << 1) | static_cast<std::uint32_t>(d.bit(model(ctx, s, m)));
    return m - (1u << bits_);
  }

private:
  IndexContext context_;
  int bits_, top_;
  std::vector<BitModel> top_models_, low_models_;
  std::vector<BitTree> residual_;
};

/// The classes of the coded angles seen so far in the current tet (0 for angles not coded in
/// this group), reset when the tet changes.
struct TetClasses {
  std::int64_t tet = -1;
  std::array<std::uint32_t, 6> classes{};
  void move_to(std::int64_t s) {
    if (s / 6 != tet) {
      tet = s / 6;
      classes.fill(0);
    }
  }
};

void check_context(const format::QuantizedAngles& g, const std::string& what) {
  const auto c = static_cast<IndexContext>(g.context);
  if ((c == IndexContext::closing || c == IndexContext::tet_closing) && g.bits > 12)
    throw FormatError(fmt::format("{}: the closing contexts need bits <= 12 (got {})", what, g.bits));
}

} // namespace

std::vector<std::uint8_t> encode_indices(const format::QuantizedAngles& g, const std::vector<std::int64_t>& coded,
                                         std::vector<std::uint32_t>& indices, const Slots& slots, std::vector<double>& values,
                                         const IndexChooser& chooser) {
  if (g.coding == format::IndexCoding::packed) {
    // Index i occupies stream bits i*bits .. i*bits + bits - 1, least significant first.
    std::vector<std::uint8_t> out((indices.size() * g.bits + 7) / 8, 0);
    std::uint64_t at = 0;
    for (const std::uint32_t q : indices)
      for (int k = 0; k < g.bits; ++k, ++at)
        if ((q >> k) & 1u) out[at / 8] |= static_cast<std::uint8_t>(1u << (at % 8));
    return out;
  }
  if (coded.empty()) return {};
  check_context(g, "quantize");
  RangeEncoder enc;
  IndexModels m(g);
  TetClasses tc;
  for (std::size_t i = 0; i < coded.size(); ++i) {
    const std::int64_t s = coded[i];
    tc.move_to(s);
    const bool predicted = m.predicts(slots, s);
    const std::uint32_t p = predicted ? nearest_sample(g.codebook, closing_prediction(slots, s, values)) : 0;
    const std::size_t ctx = m.context_of(s, tc.classes);
    if (chooser) {
      const auto bits = [&](std::uint32_t q) { return predicted ? m.residual_cost(zigzag(std::int64_t{q} - p)) : m.cost(ctx, s, q); };
      indices[i] = chooser(i, s, bits);
      values[static_cast<std::size_t>(s)] = g.codebook[indices[i]];
    }
    if (predicted) m.residual().encode(enc, zigzag(std::int64_t{indices[i]} - p));
    else m.encode(enc, ctx, s, indices[i]);
    tc.classes[static_cast<std::size_t>(s % 6)] = m.class_of(indices[i]);
  }
  return enc.finish();
}

std::vector<std::uint32_t> decode_indices(const format::QuantizedAngles& g, const std::vector<std::int64_t>& coded,
                                          const Slots& slots, std::vector<double>& values, const std::string& what) {
  if (coded.size() != g.n_indices)
    throw FormatError(fmt::format("{}: {} indices stored but the mesh has {} angles to code in this group", what, g.n_indices, coded.size()));
  std::vector<std::uint32_t> indices(coded.size());
  if (g.coding == format::IndexCoding::packed) {
    std::uint64_t at = 0;
    for (std::size_t i = 0; i < coded.size(); ++i) {
      std::uint32_t q = 0;
      for (int k = 0; k < g.bits; ++k, ++at) q |= static_cast<std::uint32_t>((g.stream[at / 8] >> (at % 8)) & 1u) << k;
      indices[i] = q;
      values[static_cast<std::size_t>(coded[i])] = g.codebook[q];
    }
    return indices;
  }
  if (coded.empty()) return indices;
  check_context(g, what);
  RangeDecoder dec(g.stream.data(), g.stream.size(), what);
  IndexModels m(g);
  TetClasses tc;
  const std::int64_t n_samples = std::int64_t{1} << g.bits;
  for (std::size_t i = 0; i < coded.size(); ++i) {
    const std::int64_t s = coded[i];
    tc.move_to(s);
    std::int64_t q;
    if (m.predicts(slots, s)) {
      q = std::int64_t{nearest_sample(g.codebook, closing_prediction(slots, s, values))} + unzigzag(m.residual().decode(dec));
      if (q < 0 || q >= n_samples)
        throw FormatError(fmt::format("{}: decoded index {} of tet {} column {} is outside the codebook (damaged stream)", what, q, s / 6, s % 6));
    } else {
      q = m.decode(dec, m.context_of(s, tc.classes), s);
    }
    indices[i] = static_cast<std::uint32_t>(q);
    tc.classes[static_cast<std::size_t>(s % 6)] = m.class_of(indices[i]);
    values[static_cast<std::size_t>(s)] = g.codebook[static_cast<std::size_t>(q)];
  }
  dec.finish();
  return indices;
}

} // namespace dihedra::apps::detail
