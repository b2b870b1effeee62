// SPDX-License-Identifier: GPL-3.0-or-later
// Connectivity coding 1 of formats/DAFQ.md section 8: the tets as they are (file order, local
// numbering), each id coded against a move-to-front cache of the 64 most recently used
// vertices. Meshes list neighbouring tets close together, so most ids are cache hits a few
// places from the front; a vertex used for the first time is coded as its difference to the
// id expected next (1 + the last first-time id), which is 0 for meshes numbered in order of use.
#include "quantize_range_coder.hpp"
#include "quantize_streams.hpp"

#include <dihedra/core/errors.hpp>

#include <algorithm>
#include <array>

#include <fmt/format.h>

namespace dihedra::apps::detail {

namespace {

constexpr int kCacheBits = 6;
constexpr std::size_t kCacheSize = std::size_t{1} << kCacheBits;

/// The adaptive models of the tet coder: one set per slot 0..3 of the tet (the slots differ:
/// slot 0 is often the vertex shared with the previous tet, slot 3 often a new one).
struct TetModels {
  std::array<BitModel, 4> in_cache{kHalf, kHalf, kHalf, kHalf};
  std::array<BitModel, 4> first_use{kHalf, kHalf, kHalf, kHalf};
  std::array<BitTree, 4> position{BitTree(kCacheBits), BitTree(kCacheBits), BitTree(kCacheBits), BitTree(kCacheBits)};
  IntegerModel new_delta, old_delta;
};

/// The move-to-front list of recently used vertices (most recent first).
class VertexCache {
public:
  /// Position of v, or -1.
  int find(int v) const {
    for (std::size_t i = 0; i < size_; ++i)
      if (ids_[i] == v) return static_cast<int>(i);
    return -1;
  }
  int at(int position) const { return ids_[static_cast<std::size_t>(position)]; }
  std::size_t size() const { return size_; }
  /// Move entry `position` (or a new v when position < 0) to the front.
  void touch(int v, int position) {
    std::size_t from = position >= 0 ? static_cast<std::size_t>(position) : std::min(size_, kCacheSize - 1);
    if (position < 0 && size_ < kCacheSize) ++size_;
    for (; from > 0; --from) ids_[from] = ids_[from - 1];
    ids_[0] = v;
  }
private:
  std::array<int, kCacheSize> ids_{};
  std::size_t size_ = 0;
};

} // namespace

TetOrder coding_order(const TetIndices& T, const angles::Topology& topo) {
  const auto n = static_cast<int>(T.rows());
  TetOrder o;
  o.tets.resize(n, 4);
  o.source.reserve(static_cast<std::size_t>(n));
  o.local.reserve(static_cast<std::size_t>(n));
  std::vector<int> parent(static_cast<std::size_t>(n), -1);
  std::vector<char> queued(static_cast<std::size_t>(n), 0);
  VertexCache cache;
  std::vector<int> queue;
  queue.reserve(static_cast<std::size_t>(n));
  const std::size_t head = 0;
  for (int root = 0; root < n; ++root) {
    if (queued[static_cast<std::size_t>(root)]) continue;
    queued[static_cast<std::size_t>(root)] = 1;
    queue.push_back(root);
    while (head < queue.size()) {
      // Depth first: the next tet is the last one found, a neighbour of a recent tet.
      const int t = queue.back();
      queue.pop_back();
      std::array<int, 4> sigma{0, 1, 2, 3};
      if (const int p = parent[static_cast<std::size_t>(t)]; p >= 0) {
        // The apex: the local vertex of t not in the face shared with p.
        int apex = 0;
        for (int f = 0; f < 4; ++f)
          if (topo.neighbor(t, f) == p) apex = f;
        std::array<int, 3> face{};
        for (int k = 0, m = 0; k < 4; ++k)
          if (k != apex) face[static_cast<std::size_t>(m++)] = k;
        // (face, apex) as a permutation of (0 1 2 3): odd when the apex moves past an odd
        // number of slots, i.e. when 3 - apex is odd; swapping two face vertices fixes it.
        if ((3 - apex) % 2 == 1) std::swap(face[0], face[1]);
        const auto position = [&](int local) {
          const int p_ = cache.find(T(t, local));
          return p_ < 0 ? 1 << 20 : p_;
        };
        int first = 0;
        for (int r = 1; r < 3; ++r)
          if (position(face[static_cast<std::size_t>(r)]) < position(face[static_cast<std::size_t>(first)])) first = r;
        for (int k = 0; k < 3; ++k) sigma[static_cast<std::size_t>(k)] = face[static_cast<std::size_t>((first + k) % 3)];
        sigma[3] = apex;
      }
      const auto i = static_cast<Eigen::Index>(o.source.size());
      for (int k = 0; k < 4; ++k) {
        const int v = T(t, sigma[static_cast<std::size_t>(k)]);
        o.tets(i, k) = v;
        cache.touch(v, cache.find(v));
      }
      o.source.push_back(t);
      o.local.push_back(sigma);
      for (int f = 0; f < 4; ++f) {
        const int nb = topo.neighbor(t, f);
        if (nb < 0 || queued[static_cast<std::size_t>(nb)]) continue;
        queued[static_cast<std::size_t>(nb)] = 1;
        parent[static_cast<std::size_t>(nb)] = t;
        queue.push_back(nb);
      }
    }
  }
  return o;
}

std::vector<std::uint8_t> encode_tets(const TetIndices& T) {
  RangeEncoder enc;
  TetModels m;
  VertexCache cache;
  std::vector<char> seen;
  std::int64_t expected_new = 0, last = 0;
  for (Eigen::Index t = 0; t < T.rows(); ++t)
    for (int slot = 0; slot < 4; ++slot) {
      const int v = T(t, slot);
      const int position = cache.find(v);
      enc.bit(m.in_cache[slot], position >= 0);
      if (position >= 0) {
        m.position[slot].encode(enc, static_cast<std::uint32_t>(position));
      } else {
        if (static_cast<std::size_t>(v) >= seen.size()) seen.resize(static_cast<std::size_t>(v) + 1, 0);
        const bool first = !seen[static_cast<std::size_t>(v)];
        enc.bit(m.first_use[slot], first);
        if (first) {
          m.new_delta.encode(enc, zigzag(v - expected_new));
          expected_new = v + 1;
          seen[static_cast<std::size_t>(v)] = 1;
        } else {
          m.old_delta.encode(enc, zigzag(v - last));
        }
      }
      cache.touch(v, position);
      last = v;
    }
  return enc.finish();
}

TetIndices decode_tets(const std::vector<std::uint8_t>& stream, std::uint64_t n_tets, std::uint64_t n_vertices,
                       const std::string& what) {
  const auto damaged = [&](std::uint64_t t, const std::string& why) {
    throw FormatError(fmt::format("{}: tet {}: {} (the connectivity stream is damaged)", what, t, why));
  };
  if (n_tets > 0 && n_vertices < 4) throw FormatError(fmt::format("{}: {} tets need at least 4 vertices, the header says {}", what, n_tets, n_vertices));
  TetIndices T(static_cast<Eigen::Index>(n_tets), 4);
  if (n_tets == 0 && stream.empty()) return T;
  RangeDecoder dec(stream.data(), stream.size(), what);
  TetModels m;
  VertexCache cache;
  std::vector<char> seen(static_cast<std::size_t>(n_vertices), 0);
  std::int64_t expected_new = 0, last = 0;
  for (std::uint64_t t = 0; t < n_tets; ++t) {
    for (int slot = 0; slot < 4; ++slot) {
      std::int64_t v;
      int position = -1;
      if (dec.bit(m.in_cache[slot])) {
        position = static_cast<int>(m.position[slot].decode(dec));
        if (static_cast<std::size_t>(position) >= cache.size()) damaged(t, fmt::format("cache position {} is empty", position));
        v = cache.at(position);
      } else if (dec.bit(m.first_use[slot])) {
        v = expected_new + unzigzag(m.new_delta.decode(dec));
        if (v < 0 || static_cast<std::uint64_t>(v) >= n_vertices) damaged(t, fmt::format("vertex id {} is out of range", v));
        if (seen[static_cast<std::size_t>(v)]) damaged(t, fmt::format("vertex {} is marked first-used twice", v));
        seen[static_cast<std::size_t>(v)] = 1;
        expected_new = v + 1;
      } else {
        v = last + unzigzag(m.old_delta.decode(dec));
        if (v < 0 || static_cast<std::uint64_t>(v) >= n_vertices) damaged(t, fmt::format("vertex id {} is out of range", v));
        if (!seen[static_cast<std::size_t>(v)]) damaged(t, fmt::format("vertex {} is reused before its first use", v));
        if (cache.find(static_cast<int>(v)) >= 0) damaged(t, fmt::format("vertex {} is coded outside the cache that holds it", v));
      }
      for (int k = 0; k < slot; ++k)
        if (T(static_cast<Eigen::Index>(t), k) == v) damaged(t, fmt::format("vertex {} appears twice", v));
      T(static_cast<Eigen::Index>(t), slot) = static_cast<int>(v);
      cache.touch(static_cast<int>(v), position);
      last = v;
    }
  }
  dec.finish();
  return T;
}

} // namespace dihedra::apps::detail
