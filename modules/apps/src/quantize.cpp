// SPDX-License-Identifier: GPL-3.0-or-later
// Mesh compression by quantized dihedral angles (Sec. 5.5): the histogram-guided codebook,
// nearest-sample coding, and the split of the angles into coded groups.
#include "quantize_placement.hpp"
#include "quantize_shaping.hpp"
#include "quantize_streams.hpp"

#include <dihedra/angles/dihedral.hpp>
#include <dihedra/apps/quantize.hpp>
#include <dihedra/core/errors.hpp>
#include <dihedra/core/local_edges.hpp>
#include <dihedra/flatten/flatten.hpp>

#include <algorithm>
#include <array>
#include <functional>
#include <chrono>
#include <cmath>
#include <numbers>
#include <numeric>
#include <optional>

#include <fmt/format.h>

namespace dihedra::apps {

std::vector<double> histogram_codebook(const Eigen::Ref<const Eigen::VectorXd>& angles, int bits) {
  if (bits < 0 || bits > format::kMaxIndexBits) throw InvalidInput(fmt::format("quantize: bits {} is not in 0..16", bits));
  std::vector<double> sorted(angles.data(), angles.data() + angles.size());
  std::sort(sorted.begin(), sorted.end());
  // Prefix sums in long double: bin means of a million angles keep every digit of a double.
  std::vector<long double> prefix(sorted.size() + 1, 0.0L);
  for (std::size_t i = 0; i < sorted.size(); ++i) prefix[i + 1] = prefix[i] + sorted[i];
  struct Bin { std::size_t lo, hi; double mean; };
  const auto mean_of = [&](std::size_t lo, std::size_t hi, double fallback) {
    return hi > lo ? static_cast<double>((prefix[hi] - prefix[lo]) / static_cast<long double>(hi - lo)) : fallback;
  };
  // Bins are ranges of the sorted angles, so a split at the mean is a binary search.
  std::vector<Bin> bins{{0, sorted.size(), mean_of(0, sorted.size(), std::numbers::pi / 2)}};
  for (int level = 0; level < bits; ++level) {
    std::vector<Bin> next;
    next.reserve(2 * bins.size());
    for (const Bin& b : bins) {
      const auto first = sorted.begin() + static_cast<std::ptrdiff_t>(b.lo), last = sorted.begin() + static_cast<std::ptrdiff_t>(b.hi);
      const auto mid = static_cast<std::size_t>(std::lower_bound(first, last, b.mean) - sorted.begin());
      next.push_back({b.lo, mid, mean_of(b.lo, mid, b.mean)});
      next.push_back({mid, b.hi, mean_of(mid, b.hi, b.mean)});
    }
    bins = std::move(next);
  }
  std::vector<double> samples(bins.size());
  for (std::size_t i = 0; i < bins.size(); ++i) samples[i] = bins[i].mean;
  // Bin means are ordered, but rounding of equal neighbours could differ in the last bit.
  for (std::size_t i = 1; i < samples.size(); ++i) samples[i] = std::max(samples[i], samples[i - 1]);
  return samples;
}

std::uint32_t nearest_sample(const std::vector<double>& codebook, double angle) {
  const auto it = std::lower_bound(codebook.begin(), codebook.end(), angle);
  if (it == codebook.begin()) return 0;
  if (it == codebook.end()) return static_cast<std::uint32_t>(codebook.size() - 1);
  const auto above = static_cast<std::uint32_t>(it - codebook.begin());
  std::uint32_t below = above - 1;
  while (below > 0 && codebook[below - 1] == codebook[below]) --below;  // duplicates: the lowest index
  return angle - codebook[below] <= *it - angle ? below : above;
}

namespace {

using detail::Slots;

/// The slots of one group in coding order (ascending 6 t + c), split into coded and omitted.
struct GroupSlots {
  std::vector<std::int64_t> members, coded, omitted;
};

GroupSlots group_slots(const Slots& slots, format::AngleSelection selection, bool omit_closing) {
  GroupSlots g;
  for (std::int64_t s = 0; s < slots.size(); ++s) {
    const bool boundary = slots.boundary[static_cast<std::size_t>(s)];
    if ((selection == format::AngleSelection::interior_edges && boundary) ||
        (selection == format::AngleSelection::boundary_edges && !boundary))
      continue;
    g.members.push_back(s);
    (omit_closing && slots.closing[static_cast<std::size_t>(s)] ? g.omitted : g.coded).push_back(s);
  }
  return g;
}

const char* selection_name(format::AngleSelection s) {
  switch (s) {
    case format::AngleSelection::all: return "all";
    case format::AngleSelection::interior_edges: return "interior";
    case format::AngleSelection::boundary_edges: return "boundary";
  }
  return "?";
}

/// Omitted closing angles: 2 pi minus the decoded others of the edge (Sec. 2, edge constraint),
/// clamped to the codebook's range (a sum of quantized angles can overshoot (0, pi)).
void recover_omitted(const GroupSlots& g, const std::vector<double>& codebook, const Slots& slots, std::vector<double>& values) {
  for (const std::int64_t s : g.omitted)
    values[static_cast<std::size_t>(s)] = std::clamp(detail::closing_prediction(slots, s, values), codebook.front(), codebook.back());
}

void check_options(const format::AngleField& field, const QuantizeOptions& o) {
  const auto bits_ok = [](int b) { return b >= 0 && b <= format::kMaxIndexBits; };
  if (!bits_ok(o.bits)) throw InvalidInput(fmt::format("quantize: bits {} is not in 0..16", o.bits));
  if (o.boundary_bits >= 0 && !bits_ok(o.boundary_bits))
    throw InvalidInput(fmt::format("quantize: boundary bits {} is not in 0..16", o.boundary_bits));
  const bool closing = o.context == IndexContext::closing || o.context == IndexContext::tet_closing;  // automatic skips them above 12 bits
  if (o.entropy && closing && std::max(o.bits, o.boundary_bits) > 12)
    throw InvalidInput("quantize: the closing contexts take at most 12 bits per angle (use --context tet)");
  if (o.raw_coordinates && !o.placement) throw InvalidInput("quantize: raw coordinates are an option of placement coding");
  if (o.placement) {
    if (!field.positions) throw InvalidInput("quantize: placement coding needs the source positions (VPOS; mesh2angles writes them)");
    if (o.bits < 1) throw InvalidInput("quantize: placement coding needs bits >= 1");
    if (o.boundary_bits >= 0 || o.omit_closing || o.noise_shaping || o.rate_weight > 0)
      throw InvalidInput("quantize: placement coding does not combine with boundary bits, omitted closing angles, noise shaping "
                         "or a rate weight");
  }
  const bool prescribed = !field.edge_sums.empty() || !field.corner_angles.empty() || !field.fixed_vertices.empty() ||
                          !field.face_labels.empty();
  if (prescribed)
    throw InvalidInput("quantize: the field carries prescriptions (ESUM, CANG, FIXV or PLAB), which .dafq does not store; "
                       "compress the plain field of a mesh (mesh2angles output)");
}

double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

/// Decoded vs input angles of the slots `members`: rms and max.
std::pair<double, double> errors(const std::vector<std::int64_t>& members, const std::vector<double>& decoded, const double* input) {
  double sum = 0, worst = 0;
  for (const std::int64_t s : members) {
    const double d = std::abs(decoded[static_cast<std::size_t>(s)] - input[s]);
    sum += d * d;
    worst = std::max(worst, d);
  }
  return {members.empty() ? 0.0 : std::sqrt(sum / static_cast<double>(members.size())), worst};
}

/// The field listed in the tet coder's order (coding_order): tets and their angles permuted.
format::AngleField in_coding_order(const format::AngleField& field) {
  const detail::TetOrder order = detail::coding_order(field.tets, angles::build_topology(field.tets, static_cast<int>(field.n_vertices)));
  format::AngleField out;
  out.n_vertices = field.n_vertices;
  out.tets = order.tets;
  out.angles.resize(field.angles.rows(), 6);
  for (Eigen::Index i = 0; i < out.tets.rows(); ++i) {
    const auto& sigma = order.local[static_cast<std::size_t>(i)];
    for (int c = 0; c < 6; ++c) {
      // New column c sits on new edge (a, b), which is old edge (sigma a, sigma b).
      const int a = sigma[static_cast<std::size_t>(kEdgeVertices[static_cast<std::size_t>(c)][0])];
      const int b = sigma[static_cast<std::size_t>(kEdgeVertices[static_cast<std::size_t>(c)][1])];
      out.angles(i, c) = field.angles(order.source[static_cast<std::size_t>(i)], edge_column(a, b));
    }
  }
  out.positions = field.positions;  // vertex ids are kept: the noise shaper still needs them
  out.theta_bound = field.theta_bound;
  out.provenance = field.provenance;
  return out;
}

/// Choice of the index of each angle: the nearest sample (the paper), or one of the two samples
/// around the angle by noise shaping (`shaper`) and / or by rate (`rate_weight` > 0, range
/// coding only): the smallest D + rate_weight x bits, with D the squared error (or the shaping
/// cost) in units of the squared distance between the two samples.
class IndexPicker {
public:
  IndexPicker(const std::vector<double>& codebook, const double* theta, detail::ErrorShaper* shaper, double rate_weight)
      : codebook_(codebook), theta_(theta), shaper_(shaper), rate_weight_(rate_weight) {}
  /// Without rate: the choice does not depend on the coder, so it can be made before coding.
  bool needs_coder() const { return rate_weight_ > 0; }
  std::uint32_t pick(std::int64_t s, const std::function<double(std::uint32_t)>& bits = {}) {
    const double theta = theta_[s];
    if (!shaper_ && !needs_coder()) return nearest_sample(codebook_, theta);
    if (!needs_coder()) return shaper_->choose(s, theta, codebook_);
    const std::array<std::uint32_t, 2> c = shaper_ ? shaper_->candidates(s, theta, codebook_) : around(theta);
    const double spacing = std::max(codebook_[c[1]] - codebook_[c[0]], 1e-12);
    const auto total = [&](std::uint32_t q) {
      const double e = codebook_[q] - theta;
      const double d = shaper_ ? shaper_->cost(q) : e * e;
      return d / (spacing * spacing) + rate_weight_ * bits(q);
    };
    const std::uint32_t q = c[0] == c[1] || total(c[0]) <= total(c[1]) ? c[0] : c[1];
    if (shaper_) shaper_->commit(q);
    return q;
  }

private:
  std::array<std::uint32_t, 2> around(double theta) const {
    const auto it = std::lower_bound(codebook_.begin(), codebook_.end(), theta);
    const auto above = static_cast<std::uint32_t>(std::min<std::ptrdiff_t>(it - codebook_.begin(), static_cast<std::ptrdiff_t>(codebook_.size()) - 1));
    return {above > 0 ? above - 1 : 0, above};
  }
  const std::vector<double>& codebook_;
  const double* theta_;
  detail::ErrorShaper* shaper_;
  double rate_weight_;
};

/// Code the angles of one group: the paper's codebook of all its members (omitted ones too),
/// an index per coded angle (IndexPicker), the range coder's context model (for `automatic`,
/// the smaller stream of tet and tet_closing). Leaves the decoded angles in `decoded` and the
/// noise shaper's state as the kept coding left it.
format::QuantizedAngles encode_group(format::AngleSelection selection, int bits, const GroupSlots& g, const Slots& slots,
                                     const double* theta, const QuantizeOptions& o, std::optional<detail::ErrorShaper>& shaper,
                                     std::vector<double>& decoded) {
  format::QuantizedAngles q;
  q.selection = selection;
  q.bits = static_cast<std::uint8_t>(bits);
  q.coding = o.entropy && bits > 0 ? format::IndexCoding::range : format::IndexCoding::packed;
  q.omit_closing = !g.omitted.empty();
  q.n_indices = g.coded.size();
  Eigen::VectorXd values(static_cast<Eigen::Index>(g.members.size()));
  for (std::size_t i = 0; i < g.members.size(); ++i) values[static_cast<Eigen::Index>(i)] = theta[g.members[i]];
  q.codebook = histogram_codebook(values, bits);
  std::vector<IndexContext> contexts{o.context};
  if (o.context == IndexContext::automatic)
    contexts = bits <= 12 ? std::vector{IndexContext::tet, IndexContext::tet_closing} : std::vector{IndexContext::tet};
  if (q.coding == format::IndexCoding::packed) contexts = {IndexContext::none};  // context 0: what packed streams record
  const double rate_weight = q.coding == format::IndexCoding::range ? o.rate_weight : 0.0;
  const std::optional<detail::ErrorShaper> shaper_before = shaper;
  std::optional<detail::ErrorShaper> kept_shaper;
  std::vector<double> kept_decoded;
  for (const IndexContext c : contexts) {
    format::QuantizedAngles trial = q;
    trial.context = q.coding == format::IndexCoding::range ? static_cast<std::uint8_t>(c) : 0;
    std::optional<detail::ErrorShaper> trial_shaper = shaper_before;
    std::vector<double> trial_decoded = decoded;
    IndexPicker picker(q.codebook, theta, trial_shaper ? &*trial_shaper : nullptr, rate_weight);
    std::vector<std::uint32_t> indices(g.coded.size());
    detail::IndexChooser chooser;
    if (picker.needs_coder()) {
      chooser = [&](std::size_t, std::int64_t s, const std::function<double(std::uint32_t)>& cost) { return picker.pick(s, cost); };
    } else {
      for (std::size_t i = 0; i < g.coded.size(); ++i) {
        indices[i] = picker.pick(g.coded[i]);
        trial_decoded[static_cast<std::size_t>(g.coded[i])] = q.codebook[indices[i]];
      }
    }
    trial.stream = detail::encode_indices(trial, g.coded, indices, slots, trial_decoded, chooser);
    if (c == contexts.front() || trial.stream.size() < q.stream.size()) {
      q = std::move(trial);
      kept_shaper = std::move(trial_shaper);
      kept_decoded = std::move(trial_decoded);
    }
  }
  shaper = std::move(kept_shaper);
  decoded = std::move(kept_decoded);
  recover_omitted(g, q.codebook, slots, decoded);
  return q;
}

/// Rates (from the chunk sizes) and errors (decoded against input) of a compressed field.
QuantizeReport report_of(const format::CompressedField& f, const std::vector<GroupSlots>& layouts,
                         const std::vector<double>& decoded, const double* theta) {
  QuantizeReport r;
  const format::CompressedSize size = format::compressed_size(f);
  r.theta_bound = f.theta_bound;
  r.n_vertices = f.n_vertices;
  r.n_tets = f.n_tets;
  r.connectivity_bits = 8.0 * static_cast<double>(size.connectivity);
  r.geometry_bits = 8.0 * static_cast<double>(size.geometry);
  r.codebook_bits = 8.0 * static_cast<double>(size.codebooks);
  r.total_bits = 8.0 * static_cast<double>(size.total);
  const double nv = std::max<double>(1.0, static_cast<double>(f.n_vertices));
  r.connectivity_bpv = r.connectivity_bits / nv;
  r.geometry_bpv = r.geometry_bits / nv;
  r.total_bpv = r.total_bits / nv;
  std::vector<std::int64_t> all(decoded.size());
  std::iota(all.begin(), all.end(), std::int64_t{0});
  std::tie(r.rms_error, r.max_error) = errors(all, decoded, theta);
  for (std::size_t i = 0; i < f.groups.size(); ++i) {
    GroupReport gr;
    gr.name = selection_name(f.groups[i].selection);
    gr.bits = f.groups[i].bits;
    gr.context = f.groups[i].coding == format::IndexCoding::range ? f.groups[i].context : -1;
    gr.n_angles = layouts[i].members.size();
    gr.n_coded = layouts[i].coded.size();
    gr.bytes = 24 + 8 * f.groups[i].codebook.size() + f.groups[i].stream.size();
    std::tie(gr.rms_error, gr.max_error) = errors(layouts[i].members, decoded, theta);
    r.groups.push_back(gr);
  }
  return r;
}

/// The bound theta_b to flatten the decoded field with (chunk bnds, DAFQ.md 6.3): the field's
/// BNDS, else flattening's default, lowered to 90% of the source's sharpest angle (the smallest
/// of theta and pi - theta) so that the source stays inside it. Otherwise flattening must push
/// every sharper angle out to the bound, far from the source: anchor_tetgen_1.7k (angles down
/// to 0.0055 deg) decoded from 8 bits did not flatten at all (822 tets inverted), and
/// hand_tetgen_7k (0.16 deg) kept an error of 1.05 deg rms whatever the bits; with the lowered
/// bound they flatten to 0.086 and 0.077 deg rms, 0 inverted. None when it is the default.
/// Placement coding passes the decoded angles, which are an immersion's: inside the bound,
/// flattening has nothing to do (its repaired or coarsely placed tets may be sharper than any
/// source tet; with the source's bound, flattening pushed them out and lost the immersion:
/// screw_polyfem_6k at 6 bits, 278 tets inverted).
std::optional<double> flattening_bound(const DihedralAngles& angles, std::optional<double> given) {
  const double base = given.value_or(flatten::kDefaultThetaBound);
  if (angles.size() == 0) return given;
  const double sharpest = std::min(angles.minCoeff(), std::numbers::pi - angles.maxCoeff());
  const double bound = detail::bound_inside(sharpest, base);
  if (!given && bound >= base) return std::nullopt;
  return bound;
}

/// The container of a compressed `field` without its angle groups: counts, the tets (CONN), the
/// flattening bound and the provenance; the .daf's other ancillary chunks (vpos, ...) describe
/// the source: not kept.
format::CompressedField container_of(const format::AngleField& field) {
  format::CompressedField f;
  f.theta_bound = flattening_bound(field.angles, field.theta_bound);
  f.n_vertices = field.n_vertices;
  f.n_tets = static_cast<std::uint64_t>(field.tets.rows());
  f.connectivity = detail::encode_tets(field.tets);
  f.provenance = field.provenance;
  return f;
}

/// The compressed field of `field` in its own tet order.
Quantized encode(const format::AngleField& field, const QuantizeOptions& o) {
  const angles::Topology topo = angles::build_topology(field.tets, static_cast<int>(field.n_vertices));
  const Slots slots = detail::slots_of(topo);
  const double* theta = field.angles.data();  // row major: slot 6 t + c
  Quantized out;
  format::CompressedField& f = out.file;
  f = container_of(field);
  using Sel = format::AngleSelection;
  std::vector<std::pair<Sel, int>> plan{{Sel::all, o.bits}};
  if (o.boundary_bits >= 0) plan = {{Sel::interior_edges, o.bits}, {Sel::boundary_edges, o.boundary_bits}};
  std::vector<double> decoded(static_cast<std::size_t>(slots.size()), 0.0);
  std::vector<GroupSlots> layouts;
  std::optional<detail::ErrorShaper> shaper;
  if (o.noise_shaping && field.positions) shaper.emplace(*field.positions, field.tets, o.shaping_lambda);
  for (const auto& [selection, bits] : plan) {
    layouts.push_back(group_slots(slots, selection, o.omit_closing && selection != Sel::boundary_edges));
    f.groups.push_back(encode_group(selection, bits, layouts.back(), slots, theta, o, shaper, decoded));
  }

  const bool shaped = shaper.has_value();
  out.report = report_of(f, layouts, decoded, theta);
  out.report.shaped = shaped;
  return out;
}

/// Placement coding (DAFQ.md 7.5) of `field` in its own tet order. The report's errors are
/// those of the decoded field, which the decoder is run here to produce.
Quantized encode_placed(const format::AngleField& field, const QuantizeOptions& o) {
  const angles::Topology topo = angles::build_topology(field.tets, static_cast<int>(field.n_vertices));
  Quantized out;
  format::CompressedField& f = out.file;
  f = container_of(field);
  detail::PlacementStats stats;
  detail::PlacementCode code = detail::encode_placement(field.tets, topo, *field.positions, o.bits,
                                                          o.raw_coordinates ? detail::PlacementForm::raw : detail::PlacementForm::compact_seeds, &stats);
  f.groups.push_back(std::move(code.group));
  f.vertex_moves = std::move(code.moves);
  const Positions& decoded_positions = stats.decoded;  // the encoder ran the decoder's arithmetic
  const DihedralAngles decoded_angles = angles::dihedral_angles(decoded_positions, field.tets);
  f.theta_bound = flattening_bound(decoded_angles, f.theta_bound);
  const std::vector<double> decoded(decoded_angles.data(), decoded_angles.data() + decoded_angles.size());
  GroupSlots all;
  all.members.resize(decoded.size());
  std::iota(all.members.begin(), all.members.end(), std::int64_t{0});
  out.report = report_of(f, {all}, decoded, field.angles.data());
  out.report.groups[0].n_coded = f.groups[0].n_indices;
  out.report.placement = true;
  out.report.n_raw_vertices = stats.n_escaped + stats.n_seed_vertices;
  out.report.n_moved_vertices = stats.n_moved;
  out.report.repair_fell_back = stats.repair_fell_back;
  out.report.n_inverted_decoded = static_cast<std::uint64_t>(angles::tet_quality(decoded_positions, field.tets).n_inverted);
  return out;
}

} // namespace

Quantized quantize(const format::AngleField& input, const QuantizeOptions& o) {
  const auto start = std::chrono::steady_clock::now();
  format::validate(input, "quantize");
  check_options(input, o);
  const auto encode_with = [&o](const format::AngleField& f) { return o.placement ? encode_placed(f, o) : encode(f, o); };
  Quantized best;
  if (o.order != TetOrdering::traversal) best = encode_with(input);
  if (o.order != TetOrdering::keep) {
    Quantized other = encode_with(in_coding_order(input));
    other.report.reordered = true;
    if (o.order == TetOrdering::traversal || other.report.total_bits < best.report.total_bits) best = std::move(other);
  }
  best.report.encode_seconds = seconds_since(start);
  return best;
}

format::AngleField dequantize(const format::CompressedField& file, const std::string& name) {
  format::AngleField field;
  field.n_vertices = file.n_vertices;
  field.tets = detail::decode_tets(file.connectivity, file.n_tets, file.n_vertices, name + ": chunk CONN");
  angles::Topology topo;
  try {
    topo = angles::build_topology(field.tets, static_cast<int>(field.n_vertices));
  } catch (const InvalidInput& e) {
    throw FormatError(fmt::format("{}: the decoded tets are not a valid mesh: {}", name, e.what()));
  }
  field.provenance = file.provenance;
  field.theta_bound = file.theta_bound;
  if (file.groups.size() == 1 && format::is_placement(file.groups[0].coding)) {
    Positions decoded = detail::decode_placement(file.groups[0], field.tets, topo, name + ": chunk QANG (placement)");
    detail::apply_moves(file.vertex_moves, decoded, name + ": chunk pmov");
    field.angles = angles::dihedral_angles(decoded, field.tets);
    field.positions = decoded;  // an immersion of the decoded angles: flattening starts (and, consistent, ends) there
    return field;
  }
  const Slots slots = detail::slots_of(topo);
  std::vector<double> values(static_cast<std::size_t>(slots.size()), 0.0);
  for (std::size_t i = 0; i < file.groups.size(); ++i) {
    const format::QuantizedAngles& q = file.groups[i];
    const GroupSlots g = group_slots(slots, q.selection, q.omit_closing);
    const std::string what = fmt::format("{}: chunk QANG ({} angles)", name, selection_name(q.selection));
    (void)detail::decode_indices(q, g.coded, slots, values, what);
    recover_omitted(g, q.codebook, slots, values);
  }
  field.angles.resize(field.tets.rows(), 6);
  std::copy(values.begin(), values.end(), field.angles.data());
  return field;
}

} // namespace dihedra::apps
