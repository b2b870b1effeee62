// SPDX-License-Identifier: GPL-3.0-or-later
// Placement coding (formats/DAFQ.md 7.5): three dihedral angles per added vertex, the rest
// determined by the constraints. Sec. 5.5 of the paper names "dropping angles that the
// constraints determine" as future work: a tet glued to decoded tets by a face has 3 degrees
// of freedom left out of its 5 (shape), and a tet whose four vertices are decoded has none.
#include "quantize_placement.hpp"
#include "quantize_range_coder.hpp"
#include "quantize_streams.hpp"

#include <dihedra/angles/dihedral.hpp>
#include <dihedra/flatten/flatten.hpp>
#include <dihedra/flatten/untangle.hpp>
#include <dihedra/apps/quantize.hpp>
#include <dihedra/core/errors.hpp>
#include <dihedra/core/local_edges.hpp>
#include <dihedra/core/tet_mesh.hpp>

#include <Eigen/Geometry>
#include <Eigen/LU>

#include <algorithm>
#include <bit>
#include <cmath>
#include <limits>
#include <numbers>
#include <utility>

#include <fmt/format.h>

namespace dihedra::apps::detail {

namespace {

using Vec = Eigen::Vector3d;

/// The frame of face edge k (from face[k] to face[k+1]): unit direction u, the unit direction w
/// in the face, normal to u, towards the third vertex, and the unit normal n towards the apex.
struct EdgeFrame {
  Vec origin, u, w, n;
};

std::optional<EdgeFrame> edge_frame(const std::array<Vec, 3>& face, int k) {
  const Vec& a = face[static_cast<std::size_t>(k)];
  const Vec& b = face[static_cast<std::size_t>((k + 1) % 3)];
  const Vec& c = face[static_cast<std::size_t>((k + 2) % 3)];
  const Vec normal = -(face[1] - face[0]).cross(face[2] - face[0]);
  const Vec edge = b - a;
  if (!(normal.norm() > 0) || !(edge.norm() > 0)) return std::nullopt;
  EdgeFrame f{a, edge.normalized(), Vec::Zero(), normal.normalized()};
  f.w = f.n.cross(f.u);  // in the face, normal to the edge; towards c for the face's orientation
  if (f.w.dot(c - a) < 0) f.w = -f.w;
  return f;
}

/// The dihedral angle on face edge k of the tet (face, x): the angle, about the edge, from the
/// face's half-plane to the half-plane of x, in (-pi, pi] (negative: x below the face).
double angle_at_edge(const EdgeFrame& f, const Vec& x) {
  const Vec r = x - f.origin;
  return std::atan2(r.dot(f.n), r.dot(f.w));
}

/// A placed tet must be at least this positive (normalized volume): a flat tet has no angles
/// that flattening could keep.
constexpr double kMinNormalizedVolume = 1e-6;

/// The share of its source's volume below which the repair mends a tet (repair_placement).
const double kRepairVolumeRatio = flatten::RepairSettings{}.volume_ratio;

/// Residual contexts: interior edges by how many tets of the wheel are still open (2, 3, 4+),
/// boundary edges by 1 or more.
constexpr int kContexts = 5;

/// The half-space g . x + c >= margin of the positions x of local vertex `at` of a tet whose
/// other corners are q: the tet's volume is linear in x. The margin, 1e-3 |g|^1.5 (|g| is a
/// third of the opposite face's area), keeps the tet clear of flat at its own scale.
struct HalfSpace {
  Vec g;
  double c = 0, margin = 0;
};
std::optional<HalfSpace> positive_half_space(std::array<Vec, 4> q, int at) {
  const auto volume = [&](const Vec& x) {
    q[static_cast<std::size_t>(at)] = x;
    return (q[1] - q[0]).cross(q[2] - q[0]).dot(q[3] - q[0]) / 6;
  };
  const double c = volume(Vec::Zero());
  const Vec g(volume(Vec::UnitX()) - c, volume(Vec::UnitY()) - c, volume(Vec::UnitZ()) - c);
  if (!(g.norm() > 0)) return std::nullopt;
  return HalfSpace{g, c, 1e-3 * std::pow(g.norm(), 1.5)};
}

/// Cyclic projection of x onto the half-spaces (at most `sweeps` sweeps); whether it ended
/// inside every one.
bool project_into(const std::vector<HalfSpace>& spaces, Vec& x, int sweeps) {
  for (int sweep = 0; sweep < sweeps; ++sweep) {
    bool moved = false;
    for (const HalfSpace& h : spaces)
      if (const double gap = h.g.dot(x) + h.c - h.margin; gap < 0) {
        x -= 1.01 * gap / h.g.squaredNorm() * h.g;
        moved = true;
      }
    if (!moved) return true;
  }
  return false;
}

/// The state that encoder and decoder share: decoded positions, which vertices are known, and
/// per edge the sum of the angles of its completed tets (tets whose four vertices are known).
class Placer {
public:
  Placer(const TetIndices& T, const angles::Topology& topo, const std::vector<double>& codebook)
      : T_(T), topo_(topo), codebook_(codebook), P_(Positions::Zero(topo.n_vertices, 3)),
        known_(static_cast<std::size_t>(topo.n_vertices), 0), complete_(static_cast<std::size_t>(T.rows()), 0),
        edge_sum_(static_cast<std::size_t>(topo.n_edges()), 0.0), edge_done_(static_cast<std::size_t>(topo.n_edges()), 0),
        vertex_tets_(T, topo.n_vertices) {}

  /// Local indices of the vertices of tet t not known yet.
  std::vector<int> unknown(int t) const {
    std::vector<int> out;
    for (int i = 0; i < 4; ++i)
      if (!known_[static_cast<std::size_t>(T_(t, i))]) out.push_back(i);
    return out;
  }
  /// The decoded corners of the face of tet t opposite local vertex j.
  std::array<Vec, 3> face(int t, int j) const {
    const auto& fv = kFaceVertices[static_cast<std::size_t>(j)];
    return {P_.row(T_(t, fv[0])).transpose(), P_.row(T_(t, fv[1])).transpose(), P_.row(T_(t, fv[2])).transpose()};
  }
  /// Column of face edge k of the face opposite local vertex j.
  static int face_column(int j, int k) {
    const auto& fv = kFaceVertices[static_cast<std::size_t>(j)];
    return edge_column(fv[static_cast<std::size_t>(k)], fv[static_cast<std::size_t>((k + 1) % 3)]);
  }
  /// Prediction of the angle in (t, column): what the edge's sum (2 pi inside, about pi on a
  /// smooth boundary, Sec. 2) leaves to each of its tets not yet completed.
  std::uint32_t predicted_index(int t, int column, int* context) const {
    const auto e = static_cast<std::size_t>(topo_.edge_of_angle(t, column));
    const int open = topo_.wheel_offsets[e + 1] - topo_.wheel_offsets[e] - edge_done_[e];
    const bool boundary = topo_.edge_on_boundary[e];
    *context = boundary ? (open <= 1 ? 3 : 4) : (open <= 2 ? 0 : open == 3 ? 1 : 2);
    const double total = boundary ? std::numbers::pi : 2 * std::numbers::pi;
    const double share = (total - edge_sum_[e]) / std::max(open, 1);
    return nearest_sample(codebook_, std::clamp(share, codebook_.front(), codebook_.back()));
  }
  /// Encoder only: per tet, the smallest dihedral angle (and pi minus the largest) that a placed
  /// tet may have, so that decoded tets stay as well shaped as their sources allow.
  void set_angle_floors(std::vector<double> floors) { angle_floor_ = std::move(floors); }

  /// With x at vertex v, how many tets of v whose other vertices are known are inverted or flat
  /// (`inverted`; for the encoder also those the repair would mend: below its share of the
  /// source tet's volume, and each edge they wind twice), and how many positive ones break their
  /// angle floors (`outside_floor`). Before the repair's criteria counted here, the encoder kept
  /// candidates the repair then moved: on anchor_tetgen_1.7k at 2 bits 434 of 561 vertices.
  struct Violations {
    int inverted = 0, outside_floor = 0;
    auto operator<=>(const Violations&) const = default;
  };
  Violations violations(int v, const Vec& x) const {
    Violations out;
    added_.clear();
    for (const int t : vertex_tets_.of(v)) {
      std::array<Vec, 4> p;
      bool others_known = true;
      for (int i = 0; i < 4; ++i) {
        const int u = T_(t, i);
        if (u == v) { p[static_cast<std::size_t>(i)] = x; continue; }
        others_known = others_known && known_[static_cast<std::size_t>(u)];
        p[static_cast<std::size_t>(i)] = P_.row(u).transpose();
      }
      if (!others_known) continue;
      if (!(angles::tet_normalized_volume(p) > kMinNormalizedVolume) || !clear_of_source(t, p)) {
        ++out.inverted;
        continue;
      }
      double theta[6];
      (void)angles::tet_dihedral_angles(p, theta);
      for (int c = 0; c < 6; ++c) added_.push_back({topo_.edge_of_angle(t, c), theta[c]});
      if (!angle_floor_.empty() && !within_floor(theta, angle_floor_[static_cast<std::size_t>(t)])) ++out.outside_floor;
    }
    out.inverted += wound_edges();
    return out;
  }
  /// Encoder only: where the vertices not decoded yet will roughly land (their source
  /// positions), for the look-ahead of lookahead_inverted.
  /// Also the volume each completed tet must keep (clear_of_source), from its source once.
  void set_preview(const Positions* preview) {
    preview_ = preview;
    min_volume_.clear();
    if (!preview) return;
    min_volume_.resize(static_cast<std::size_t>(T_.rows()));
    for (Eigen::Index t = 0; t < T_.rows(); ++t)
      min_volume_[static_cast<std::size_t>(t)] = kRepairVolumeRatio * std::max(signed_volume(*preview, T_.row(t).transpose()), 0.0);
  }

  /// Encoder only: how many tets of v that are not complete yet would be inverted or flat with
  /// x at v and their unknown vertices at their preview positions. A candidate that keeps these
  /// positive leaves the later vertices room to be placed (without the look-ahead, an early
  /// choice can leave a later vertex no position that keeps its tets positive).
  int lookahead_inverted(int v, const Vec& x) const {
    if (!preview_) return 0;
    int count = 0;
    for (const int t : vertex_tets_.of(v)) {
      std::array<Vec, 4> p;
      bool others_known = true;
      for (int i = 0; i < 4; ++i) {
        const int u = T_(t, i);
        const bool known = u != v && known_[static_cast<std::size_t>(u)];
        if (u != v) others_known = others_known && known;
        p[static_cast<std::size_t>(i)] = u == v ? x : known ? Vec(P_.row(u).transpose()) : Vec(preview_->row(u).transpose());
      }
      if (!others_known && !(angles::tet_normalized_volume(p) > kMinNormalizedVolume)) ++count;
    }
    return count;
  }
  static bool within_floor(const double (&theta)[6], double floor) {
    return std::all_of(theta, theta + 6, [floor](double a) { return a >= floor && a <= std::numbers::pi - floor; });
  }
  /// A position near p that keeps every tet of v whose other vertices are known positive, by
  /// cyclic projection onto the half-spaces volume(x) >= margin (the volume is linear in x), or
  /// p itself, whichever leaves fewer of those tets inverted (then fewer outside their floors).
  Vec positive_position(int v, const Vec& p) const {
    std::vector<HalfSpace> spaces;
    for (const int t : vertex_tets_.of(v)) {
      std::array<Vec, 4> q;
      int at = -1;
      bool others_known = true;
      for (int i = 0; i < 4; ++i) {
        const int u = T_(t, i);
        if (u == v) at = i;
        else others_known = others_known && known_[static_cast<std::size_t>(u)];
        q[static_cast<std::size_t>(i)] = u == v ? Vec::Zero() : Vec(P_.row(u).transpose());
      }
      if (!others_known) continue;
      if (const auto h = positive_half_space(q, at)) spaces.push_back(*h);
    }
    Vec x = p;
    (void)project_into(spaces, x, 100);
    return violations(v, x) < violations(v, p) ? x : p;
  }
  /// Decode vertex v at x; every tet this completes adds its angles to its edges' sums and is
  /// marked in `completed` when given.
  void place(int v, const Vec& x, std::vector<char>* completed = nullptr) {
    P_.row(v) = x.transpose();
    known_[static_cast<std::size_t>(v)] = 1;
    for (const int t : vertex_tets_.of(v)) {
      if (complete_[static_cast<std::size_t>(t)] || !unknown(t).empty()) continue;
      complete_[static_cast<std::size_t>(t)] = 1;
      if (completed) (*completed)[static_cast<std::size_t>(t)] = 1;
      std::array<Vec, 4> p;
      for (int i = 0; i < 4; ++i) p[static_cast<std::size_t>(i)] = P_.row(T_(t, i)).transpose();
      double theta[6];
      (void)angles::tet_dihedral_angles(p, theta);
      for (int c = 0; c < 6; ++c) {
        const auto e = static_cast<std::size_t>(topo_.edge_of_angle(t, c));
        edge_sum_[e] += theta[c];
        ++edge_done_[e];
      }
    }
  }
  const Positions& positions() const { return P_; }
  const std::vector<double>& codebook() const { return codebook_; }

private:
  /// Encoder only: whether the completed tet t at positions p keeps more of its source's volume
  /// than the repair asks (RepairSettings::volume_ratio, the repair's tet_clear): a tet the
  /// repair would move is a candidate's defect, not a later move's cost.
  bool clear_of_source(int t, const std::array<Vec, 4>& p) const {
    if (min_volume_.empty()) return true;
    return (p[1] - p[0]).cross(p[2] - p[0]).dot(p[3] - p[0]) / 6 > min_volume_[static_cast<std::size_t>(t)];
  }
  /// Encoder only: the edges that the angles in added_ (the tets a candidate completes) wind more
  /// than once: an interior wheel past 3 pi, a boundary one past 2 pi (the repair's test; positive
  /// tets can still wrap an edge twice).
  int wound_edges() const {
    if (!preview_) return 0;
    std::sort(added_.begin(), added_.end());
    int wound = 0;
    for (std::size_t i = 0; i < added_.size();) {
      const int e = added_[i].first;
      double sum = edge_sum_[static_cast<std::size_t>(e)];
      for (; i < added_.size() && added_[i].first == e; ++i) sum += added_[i].second;
      wound += sum >= (topo_.edge_on_boundary[static_cast<std::size_t>(e)] ? 2 : 3) * std::numbers::pi;
    }
    return wound;
  }

  const TetIndices& T_;
  const angles::Topology& topo_;
  const std::vector<double>& codebook_;
  Positions P_;
  std::vector<char> known_, complete_;
  std::vector<double> edge_sum_;
  std::vector<int> edge_done_;
  VertexTets vertex_tets_;
  std::vector<double> angle_floor_;
  const Positions* preview_ = nullptr;
  std::vector<double> min_volume_;  ///< per tet: the volume clear_of_source asks (encoder only)
  mutable std::vector<std::pair<int, double>> added_;  ///< violations' scratch: (edge, angle)
};

/// Flattening's default bound theta_b (0.1 rad, Table 2): decoded angles inside it need no
/// correction. A tet whose source is already sharper keeps 90% of its own extremes as its floor.
constexpr double kAngleFloor = flatten::kDefaultThetaBound;

std::vector<double> angle_floors(const TetIndices& T, const Positions& V) {
  std::vector<double> floors(static_cast<std::size_t>(T.rows()));
  for (Eigen::Index t = 0; t < T.rows(); ++t) {
    std::array<Vec, 4> p;
    for (int i = 0; i < 4; ++i) p[static_cast<std::size_t>(i)] = V.row(T(t, i)).transpose();
    double theta[6];
    (void)angles::tet_dihedral_angles(p, theta);
    const double extreme = std::min(*std::min_element(theta, theta + 6), std::numbers::pi - *std::max_element(theta, theta + 6));
    floors[static_cast<std::size_t>(t)] = bound_inside(extreme, kAngleFloor);
  }
  return floors;
}

/// The adaptive models of a placement stream (DAFQ.md 7.5).
struct PlacementModels {
  explicit PlacementModels(int bits) : residual(static_cast<std::size_t>(kContexts), BitTree(bits + 1)) {}
  BitModel escape = kHalf;
  std::vector<BitTree> residual;
};

void encode_raw(RangeEncoder& e, const Vec& x) {
  for (int i = 0; i < 3; ++i) {
    const auto u = std::bit_cast<std::uint64_t>(x[i]);
    e.direct_bits(static_cast<std::uint32_t>(u >> 32), 32);
    e.direct_bits(static_cast<std::uint32_t>(u), 32);
  }
}

Vec decode_raw(RangeDecoder& d, const std::string& what) {
  Vec x;
  for (int i = 0; i < 3; ++i) {
    const std::uint64_t hi = d.direct_bits(32), lo = d.direct_bits(32);
    x[i] = std::bit_cast<double>(hi << 32 | lo);
    if (!std::isfinite(x[i])) throw FormatError(fmt::format("{}: a raw vertex coordinate is not finite", what));
  }
  return x;
}

// Compact coordinates (coding 3, DAFQ.md 7.5.1): a position as its offset from a prediction that
// both sides know, in steps of `scale` 2^-level; level 31 sends the raw f64 bits instead. Raw
// coordinates cost 192 bits a vertex; on sliver meshes at few bits escapes and repair moves are
// most of the file, and a dozen bits per coordinate place them as well.
constexpr std::uint32_t kLevelBits = 5;
constexpr std::uint32_t kRawLevel = 31;

struct CoordinateModels {
  BitTree level{kLevelBits};
  IntegerModel offset;
};

bool usable_scale(double scale) { return std::isfinite(scale) && scale > 0; }

double grid_step(double scale, std::uint32_t level) { return std::ldexp(scale, -static_cast<int>(level)); }

Vec offset_position(const Vec& predicted, double scale, std::uint32_t level, const std::array<std::int64_t, 3>& o) {
  const double step = grid_step(scale, level);
  return Vec(predicted[0] + step * static_cast<double>(o[0]), predicted[1] + step * static_cast<double>(o[1]),
             predicted[2] + step * static_cast<double>(o[2]));
}

/// The offsets of x at `level`, or none when one does not fit the integer code (|o| < 2^31).
std::optional<std::array<std::int64_t, 3>> offsets_at(const Vec& x, const Vec& predicted, double scale, std::uint32_t level) {
  const double step = grid_step(scale, level);
  std::array<std::int64_t, 3> o{};
  for (int i = 0; i < 3; ++i) {
    const double steps = std::round((x[i] - predicted[i]) / step);
    if (!(std::abs(steps) < 2147483648.0)) return std::nullopt;
    o[static_cast<std::size_t>(i)] = static_cast<std::int64_t>(steps);
  }
  return o;
}

/// Code x around `predicted` at the first level from `first` up whose position `accept`s (the
/// coarsest that does the job), else raw; returns the position the decoder will have.
template <class Accept>
Vec encode_coordinates(RangeEncoder& e, CoordinateModels& m, const Vec& x, const Vec& predicted, double scale,
                       std::uint32_t first, Accept&& accept) {
  if (usable_scale(scale))
    for (std::uint32_t level = first; level < kRawLevel; ++level) {
      const auto o = offsets_at(x, predicted, scale, level);
      if (!o) break;  // finer levels only need larger offsets
      const Vec q = offset_position(predicted, scale, level, *o);
      if (!accept(q)) continue;
      m.level.encode(e, level);
      for (const std::int64_t oi : *o) m.offset.encode(e, zigzag(oi));
      return q;
    }
  m.level.encode(e, kRawLevel);
  encode_raw(e, x);
  return x;
}

Vec decode_coordinates(RangeDecoder& d, CoordinateModels& m, const Vec& predicted, double scale, const std::string& what) {
  const std::uint32_t level = m.level.decode(d);
  if (level == kRawLevel) return decode_raw(d, what);
  if (!usable_scale(scale)) throw FormatError(fmt::format("{}: an offset around a degenerate prediction (damaged stream)", what));
  std::array<std::int64_t, 3> o{};
  for (std::int64_t& oi : o) oi = unzigzag(m.offset.decode(d));
  return offset_position(predicted, scale, level, o);
}

/// Coding 3's prediction of an escaped vertex over `face`: the apex of the regular tet on the
/// face (on the side the face's orientation gives the apex), with the mean edge length as scale.
std::pair<Vec, double> escape_prediction(const std::array<Vec, 3>& face) {
  const double scale = ((face[1] - face[0]).norm() + (face[2] - face[1]).norm() + (face[0] - face[2]).norm()) / 3;
  const Vec centroid = (face[0] + face[1] + face[2]) / 3;
  const Vec normal = -(face[1] - face[0]).cross(face[2] - face[0]);
  if (!(normal.norm() > 0)) return {centroid, scale};
  return {centroid + std::sqrt(2.0 / 3.0) * scale * normal.normalized(), scale};
}

/// Coding 3's scale for a move of v: the mean length of the edges of v's tets at v, in the
/// decoded positions P (before any move).
double move_scale(const TetIndices& T, const VertexTets& vertex_tets, const Positions& P, int v) {
  double sum = 0;
  int n = 0;
  for (const int t : vertex_tets.of(v))
    for (int i = 0; i < 4; ++i)
      if (const int u = T(t, i); u != v) sum += (P.row(u) - P.row(v)).norm(), ++n;
  return n ? sum / n : 0.0;
}

/// The first level the encoder tries: a step of scale / 2^(bits + 2), a quarter of the offset
/// that one codebook step of the angles moves a vertex by, so the coordinates add little error.
std::uint32_t first_level(int bits) { return static_cast<std::uint32_t>(std::min(bits + 2, 30)); }

/// Coding 4's seeds (DAFQ.md 7.5.2): the first new vertex of a component's first tet raw, the
/// others compact around it, on a grid whose scale 2^e (e coded once per seed tet) is the power
/// of two nearest the mean distance of the others from the first. A seed tet costs about 260
/// bits instead of 768: on bar_ipc_186 (86 vertices) 4.5 of its 24 bits per vertex.
struct SeedModels {
  IntegerModel exponent;
  CoordinateModels coordinates;
};
constexpr int kMinSeedExponent = -1022, kMaxSeedExponent = 1023;  // 2^e a normal binary64

int seed_exponent(const Positions& V, const TetIndices& T, int t, const std::vector<int>& open) {
  const Vec first = V.row(T(t, open[0])).transpose();
  double sum = 0;
  for (std::size_t i = 1; i < open.size(); ++i) sum += (V.row(T(t, open[i])).transpose() - first).norm();
  const double mean = sum / static_cast<double>(open.size() - 1);
  if (!(mean > 0) || !std::isfinite(mean)) return 0;
  return std::clamp(static_cast<int>(std::lround(std::log2(mean))), kMinSeedExponent, kMaxSeedExponent);
}

int decode_seed_exponent(RangeDecoder& d, SeedModels& m, const std::string& what) {
  const std::int64_t e = unzigzag(m.exponent.decode(d));
  if (e < kMinSeedExponent || e > kMaxSeedExponent)
    throw FormatError(fmt::format("{}: seed scale exponent {} is outside {}..{} (damaged stream)", what, e, kMinSeedExponent, kMaxSeedExponent));
  return static_cast<int>(e);
}

/// Coding 3's tail: the repair's `moves` (ascending ids) of `decoded` to `repaired`, each vertex as
/// the gap to the previous id and its offset from its decoded position, at the coarsest level
/// that keeps every tet of the vertex at least half as positive as the repair left it (or at
/// kMinNormalizedVolume). A tet is checked when each of its moved vertices is coded, with the
/// others where they are then, so the last check of each tet sees its final positions.
/// Returns the positions the decoder gets.
Positions encode_moves(RangeEncoder& e, const TetIndices& T, const Positions& decoded, const Positions& repaired,
                       const std::vector<format::VertexMove>& moves, int bits) {
  const VertexTets vertex_tets(T, static_cast<int>(decoded.rows()));
  IntegerModel count, gap;
  CoordinateModels models;
  count.encode(e, static_cast<std::uint32_t>(moves.size()));
  Positions current = repaired;
  const auto tet_volume = [&T](const Positions& P, int t) {
    std::array<Vec, 4> p;
    for (int i = 0; i < 4; ++i) p[static_cast<std::size_t>(i)] = P.row(T(t, i)).transpose();
    return angles::tet_normalized_volume(p);
  };
  int previous = -1;
  // Per tet of v, once per move: the normalized volume a rounded position must keep (none for a
  // tet the repair left non-positive: only a source with inverted tets has one).
  std::vector<std::optional<double>> min_volume;
  for (const format::VertexMove& m : moves) {
    const int v = static_cast<int>(m.vertex);
    gap.encode(e, static_cast<std::uint32_t>(v - previous - 1));
    previous = v;
    const auto tets = vertex_tets.of(v);
    min_volume.clear();
    for (const int t : tets)
      if (const double target = tet_volume(repaired, t); target > 0) min_volume.emplace_back(std::min(kMinNormalizedVolume, 0.5 * target));
      else min_volume.emplace_back();
    const auto accept = [&](const Vec& x) {
      current.row(v) = x.transpose();
      for (std::size_t k = 0; k < tets.size(); ++k)
        if (min_volume[k] && !(tet_volume(current, tets[k]) >= *min_volume[k])) return false;
      return true;
    };
    const Vec x = encode_coordinates(e, models, repaired.row(v).transpose(), decoded.row(v).transpose(),
                                     move_scale(T, vertex_tets, decoded, v), first_level(bits), accept);
    current.row(v) = x.transpose();
  }
  return current;
}

void decode_moves(RangeDecoder& d, const TetIndices& T, Positions& P, const std::string& what) {
  const VertexTets vertex_tets(T, static_cast<int>(P.rows()));
  const Positions decoded = P;
  IntegerModel count, gap;
  CoordinateModels models;
  const std::uint64_t n = count.decode(d);
  if (n > static_cast<std::uint64_t>(P.rows()))
    throw FormatError(fmt::format("{}: {} moves for {} vertices (damaged stream)", what, n, P.rows()));
  std::int64_t previous = -1;
  for (std::uint64_t i = 0; i < n; ++i) {
    const std::int64_t v = previous + 1 + gap.decode(d);
    if (v >= P.rows()) throw FormatError(fmt::format("{}: a move names vertex {}, but the mesh has {} vertices", what, v, P.rows()));
    previous = v;
    const int vi = static_cast<int>(v);
    P.row(vi) = decode_coordinates(d, models, decoded.row(vi).transpose(), move_scale(T, vertex_tets, decoded, vi), what).transpose();
  }
}

/// The apex that the indices q place over `face`.
std::optional<Vec> apex_of(const Placer& placer, const std::array<Vec, 3>& face, const std::array<std::uint32_t, 3>& q) {
  const auto& cb = placer.codebook();
  return apex_from_angles(face, {cb[q[0]], cb[q[1]], cb[q[2]]});
}

/// Encoder's choice for the apex of tet t (local j) with source position p: the indices around
/// the source angles that keep every completed tet positive and land nearest to p.
std::optional<std::array<std::uint32_t, 3>> choose_indices(const Placer& placer, int v, const std::array<Vec, 3>& face,
                                                           const Vec& p) {
  const auto& cb = placer.codebook();
  std::array<std::uint32_t, 3> q0{};
  for (int k = 0; k < 3; ++k) {
    const auto frame = edge_frame(face, k);
    if (!frame) return std::nullopt;
    q0[static_cast<std::size_t>(k)] = nearest_sample(cb, std::clamp(angle_at_edge(*frame, p), cb.front(), cb.back()));
  }
  const auto n = static_cast<std::int64_t>(cb.size());
  std::optional<std::array<std::uint32_t, 3>> best;
  // Candidates that keep every completed tet positive and within its floors, ranked by the
  // tets the look-ahead sees inverted, then by the distance to the source position. Without
  // the look-ahead, nearest choices early in the traversal leave later vertices no position that
  // keeps their tets positive: they escape raw and need the repair, which costs many more bits.
  using Rank = std::pair<int, double>;
  Rank best_rank{std::numeric_limits<int>::max(), 0.0};
  for (int radius = 1; radius <= 2 && !best; ++radius)
    for (int d0 = -radius; d0 <= radius; ++d0)
      for (int d1 = -radius; d1 <= radius; ++d1)
        for (int d2 = -radius; d2 <= radius; ++d2) {
          if (radius == 2 && std::max({std::abs(d0), std::abs(d1), std::abs(d2)}) < 2) continue;  // tried at radius 1
          const std::array<std::int64_t, 3> q{q0[0] + d0, q0[1] + d1, q0[2] + d2};
          if (std::any_of(q.begin(), q.end(), [n](std::int64_t i) { return i < 0 || i >= n; })) continue;
          const std::array<std::uint32_t, 3> qu{static_cast<std::uint32_t>(q[0]), static_cast<std::uint32_t>(q[1]), static_cast<std::uint32_t>(q[2])};
          const auto x = apex_of(placer, face, qu);
          if (!x) continue;
          const auto violations = placer.violations(v, *x);
          if (violations.inverted > 0 || violations.outside_floor > 0) continue;
          const Rank rank{placer.lookahead_inverted(v, *x), (*x - p).squaredNorm()};
          if (rank < best_rank) best_rank = rank, best = qu;
        }
  return best;
}

} // namespace

std::optional<Eigen::Vector3d> apex_from_angles(const std::array<Eigen::Vector3d, 3>& face, const std::array<double, 3>& alpha) {
  // The apex lies on the plane through edge k that makes the angle alpha_k with the face: that
  // plane contains the edge direction u and d = cos(alpha) w + sin(alpha) n, so its normal is u x d.
  Eigen::Matrix3d M;
  Vec r;
  std::array<EdgeFrame, 3> frames;
  std::array<Vec, 3> d;
  for (int k = 0; k < 3; ++k) {
    const auto f = edge_frame(face, k);
    if (!f) return std::nullopt;
    frames[static_cast<std::size_t>(k)] = *f;
    const double a = alpha[static_cast<std::size_t>(k)];
    d[static_cast<std::size_t>(k)] = std::cos(a) * f->w + std::sin(a) * f->n;
    const Vec m = f->u.cross(d[static_cast<std::size_t>(k)]);
    M.row(k) = m.transpose();
    r[k] = m.dot(f->origin);
  }
  const Eigen::PartialPivLU<Eigen::Matrix3d> lu(M);
  if (!(std::abs(lu.determinant()) > 1e-12)) return std::nullopt;
  const Vec x = lu.solve(r);
  if (!x.allFinite()) return std::nullopt;
  // On the proper half of each plane: the side of d from the edge, not its continuation.
  for (int k = 0; k < 3; ++k)
    if (!((x - frames[static_cast<std::size_t>(k)].origin).dot(d[static_cast<std::size_t>(k)]) > 0)) return std::nullopt;
  return x;
}

/// The acceptance of a rounded position y of v (escapes, seeds): no worse than the unrounded x,
/// for v's tets and for the room left to later vertices (the look-ahead).
auto no_worse_than(const Placer& placer, int v, const Vec& x) {
  return [&placer, v, violations = placer.violations(v, x), lookahead = placer.lookahead_inverted(v, x)](const Vec& y) {
    return placer.violations(v, y) <= violations && placer.lookahead_inverted(v, y) <= lookahead;
  };
}

/// The new vertices `open` of seed tet t: raw, or (coding 4, `compact`) the first raw and the
/// others compact around it (DAFQ.md 7.5.2), each at the coarsest level that leaves no more of
/// its tets inverted, now or with the vertices still unknown at their source positions, than
/// the unrounded position.
void encode_seeds(RangeEncoder& e, SeedModels& m, Placer& placer, const TetIndices& T, const Positions& V, int t,
                  const std::vector<int>& open, int bits, bool compact) {
  const Vec first = V.row(T(t, open[0])).transpose();
  encode_raw(e, first);
  placer.place(T(t, open[0]), first);
  const int exponent = compact ? seed_exponent(V, T, t, open) : 0;
  if (compact) m.exponent.encode(e, zigzag(exponent));
  for (std::size_t i = 1; i < open.size(); ++i) {
    const int v = T(t, open[i]);
    Vec x = V.row(v).transpose();
    if (compact) {
      x = encode_coordinates(e, m.coordinates, x, first, std::ldexp(1.0, exponent), first_level(bits), no_worse_than(placer, v, x));
    } else {
      encode_raw(e, x);
    }
    placer.place(v, x);
  }
}

void decode_seeds(RangeDecoder& d, SeedModels& m, Placer& placer, const TetIndices& T, int t, const std::vector<int>& open,
                  bool compact, const std::string& what) {
  const Vec first = decode_raw(d, what);
  placer.place(T(t, open[0]), first);
  const double scale = compact ? std::ldexp(1.0, decode_seed_exponent(d, m, what)) : 0.0;
  for (std::size_t i = 1; i < open.size(); ++i)
    placer.place(T(t, open[i]), compact ? decode_coordinates(d, m.coordinates, first, scale, what) : decode_raw(d, what));
}

PlacementCode encode_placement(const TetIndices& T, const angles::Topology& topo, const Positions& V, int bits, PlacementForm form,
                               PlacementStats* stats) {
  const bool compact = form != PlacementForm::raw, compact_seeds = form == PlacementForm::compact_seeds;
  if (bits < 1 || bits > format::kMaxIndexBits) throw InvalidInput(fmt::format("quantize: placement needs bits in 1..16 (got {})", bits));
  format::QuantizedAngles g;
  g.selection = format::AngleSelection::all;
  g.bits = static_cast<std::uint8_t>(bits);
  g.coding = compact_seeds ? format::IndexCoding::placement_compact_seeds
              : compact    ? format::IndexCoding::placement_compact
                           : format::IndexCoding::placement;
  g.codebook = format::placement_codebook(bits);
  Placer placer(T, topo, g.codebook);
  placer.set_angle_floors(angle_floors(T, V));
  placer.set_preview(&V);
  PlacementModels models(bits);
  CoordinateModels escapes;
  SeedModels seeds;
  RangeEncoder enc;
  PlacementStats s;
  s.completed_by_indices.assign(static_cast<std::size_t>(T.rows()), 0);
  double squared_error = 0;
  for (const int t : coding_order(T, topo).source) {
    const std::vector<int> open = placer.unknown(t);
    if (open.empty()) continue;
    if (open.size() > 1) {  // the first tet of a component: its new vertices raw (coding 4: the first)
      encode_seeds(enc, seeds, placer, T, V, t, open, bits, compact_seeds);
      s.n_seed_vertices += open.size();
      continue;
    }
    const int j = open[0], v = T(t, j);
    const Vec p = V.row(v).transpose();
    const std::array<Vec, 3> face = placer.face(t, j);
    const auto q = choose_indices(placer, v, face, p);
    ++s.n_placed;
    enc.bit(models.escape, q ? 0 : 1);
    if (!q) {  // the source position, or the nearest one found that keeps every tet positive
      Vec x = placer.positive_position(v, p);
      if (compact) {
        const auto [predicted, scale] = escape_prediction(face);
        x = encode_coordinates(enc, escapes, x, predicted, scale, first_level(bits), no_worse_than(placer, v, x));
      } else {
        encode_raw(enc, x);
      }
      placer.place(v, x);
      squared_error += (x - p).squaredNorm();
      ++s.n_escaped;
      continue;
    }
    for (int k = 0; k < 3; ++k) {
      int context = 0;
      const std::uint32_t predicted = placer.predicted_index(t, Placer::face_column(j, k), &context);
      models.residual[static_cast<std::size_t>(context)].encode(enc, zigzag(static_cast<std::int64_t>((*q)[static_cast<std::size_t>(k)]) - predicted));
    }
    g.n_indices += 3;
    const Vec x = *apex_of(placer, face, *q);
    squared_error += (x - p).squaredNorm();
    placer.place(v, x, &s.completed_by_indices);
  }
  s.rms_vertex_error = s.n_placed ? std::sqrt(squared_error / static_cast<double>(s.n_placed)) : 0.0;
  s.decoded = placer.positions();
  s.before_repair = s.decoded;
  PlacementCode code;
  Positions repaired = s.decoded;
  code.moves = repair_placement(T, topo, V, repaired, &s.repair_fell_back);
  s.n_moved = code.moves.size();
  if (compact_seeds || (compact && (s.n_escaped > 0 || s.n_moved > 0))) {  // the moves go at the end of the stream
    s.decoded = encode_moves(enc, T, s.decoded, repaired, code.moves, bits);
    code.moves.clear();
  } else {  // coding 3 without escapes and moves: coding 2's stream is the same, and 2.x readers read it
    g.coding = format::IndexCoding::placement;
    s.decoded = std::move(repaired);
  }
  g.stream = enc.finish();
  code.group = std::move(g);
  if (stats) *stats = std::move(s);
  return code;
}

std::vector<format::VertexMove> repair_placement(const TetIndices& T, const angles::Topology& topo, const Positions& V, Positions& P,
                                                 bool* fell_back) {
  const Positions decoded = P;
  const flatten::RepairOutcome r = flatten::repair_tangles(T, topo, V, P);
  if (fell_back) *fell_back = !r.repaired;
  if (!r.repaired) P = V;  // a valid source is clear everywhere
  std::vector<format::VertexMove> moves;
  for (int v = 0; v < P.rows(); ++v)
    if (P.row(v) != decoded.row(v)) moves.push_back({static_cast<std::uint64_t>(v), {P(v, 0), P(v, 1), P(v, 2)}});
  return moves;
}

void apply_moves(const std::vector<format::VertexMove>& moves, Positions& P, const std::string& what) {
  for (const format::VertexMove& m : moves) {
    if (m.vertex >= static_cast<std::uint64_t>(P.rows()))
      throw FormatError(fmt::format("{}: a move names vertex {}, but the mesh has {} vertices", what, m.vertex, P.rows()));
    P.row(static_cast<Eigen::Index>(m.vertex)) << m.position[0], m.position[1], m.position[2];
  }
}

Positions decode_placement(const format::QuantizedAngles& g, const TetIndices& T, const angles::Topology& topo,
                           const std::string& what) {
  const std::vector<double>& codebook = g.codebook;
  Placer placer(T, topo, codebook);
  const bool compact = format::has_compact_coordinates(g.coding);
  const bool compact_seeds = g.coding == format::IndexCoding::placement_compact_seeds;
  PlacementModels models(g.bits);
  CoordinateModels escapes;
  SeedModels seeds;
  RangeDecoder dec(g.stream.data(), g.stream.size(), what);
  std::uint64_t n_indices = 0;
  for (const int t : coding_order(T, topo).source) {
    const std::vector<int> open = placer.unknown(t);
    if (open.empty()) continue;
    if (open.size() > 1) {
      decode_seeds(dec, seeds, placer, T, t, open, compact_seeds, what);
      continue;
    }
    const int j = open[0], v = T(t, j);
    if (dec.bit(models.escape)) {
      if (!compact) {
        placer.place(v, decode_raw(dec, what));
        continue;
      }
      const std::array<Vec, 3> face = placer.face(t, j);
      const auto [predicted, scale] = escape_prediction(face);
      placer.place(v, decode_coordinates(dec, escapes, predicted, scale, what));
      continue;
    }
    std::array<std::uint32_t, 3> q{};
    for (int k = 0; k < 3; ++k) {
      int context = 0;
      const std::uint32_t predicted = placer.predicted_index(t, Placer::face_column(j, k), &context);
      const std::int64_t index = predicted + unzigzag(models.residual[static_cast<std::size_t>(context)].decode(dec));
      if (index < 0 || index >= static_cast<std::int64_t>(codebook.size()))
        throw FormatError(fmt::format("{}: tet {}: index {} is outside the codebook (0..{})", what, t, index, codebook.size() - 1));
      q[static_cast<std::size_t>(k)] = static_cast<std::uint32_t>(index);
    }
    n_indices += 3;
    if (n_indices > g.n_indices) throw FormatError(fmt::format("{}: more than n_indices = {} indices", what, g.n_indices));
    const auto x = apex_of(placer, placer.face(t, j), q);
    if (!x) throw FormatError(fmt::format("{}: tet {}: the decoded angles place no vertex (damaged stream)", what, t));
    placer.place(v, *x);
  }
  if (n_indices != g.n_indices) throw FormatError(fmt::format("{}: {} indices decoded, n_indices says {}", what, n_indices, g.n_indices));
  Positions P = placer.positions();
  if (compact) decode_moves(dec, T, P, what);
  dec.finish();
  return P;
}

} // namespace dihedra::apps::detail
