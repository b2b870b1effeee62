// SPDX-License-Identifier: GPL-3.0-or-later
// The invariants of an angle field (formats/ANGLEFIELD.md, section "Invariants"), one function
// per chunk. validate() turns a Problem into InvalidInput; the reader turns it into a
// FormatError at byte (payload start + Problem::byte). One rule, two callers.
#pragma once
#include "daf_layout.hpp"

#include <dihedra/core/local_edges.hpp>
#include <dihedra/format/angle_field.hpp>

#include <cmath>
#include <numbers>
#include <optional>
#include <string>

#include <fmt/format.h>

namespace dihedra::format::detail {

/// A broken invariant: where inside the chunk payload, and what (naming the record).
struct Problem {
  std::uint64_t byte = 0;
  std::string text;
};
using Check = std::optional<Problem>;

/// A record's name ("tet 12"), formatted only when a message needs it (1M tets stay fast).
struct Name {
  const char* label;
  std::uint64_t index;
  std::string str() const { return fmt::format("{} {}", label, index); }
};

/// The vertex-id rule for every id field (u32 in the file, int in memory).
inline std::optional<std::string> id_problem(std::int64_t id, std::uint64_t n_vertices) {
  if (id < 0) return fmt::format("vertex id {} is negative", id);
  if (static_cast<std::uint64_t>(id) >= n_vertices) return fmt::format("vertex id {} >= n_vertices {}", id, n_vertices);
  return std::nullopt;
}

/// The PLAB label rule (u32 in the file, int in memory).
inline std::optional<std::string> label_problem(std::int64_t label) {
  if (label >= 0 && label <= 5) return std::nullopt;
  return fmt::format("label {} is not 0..5 (+X,-X,+Y,-Y,+Z,-Z)", label);
}

/// Check ids[0..n) (fields at byte `field_offset + 4 i` of the record) are in range and distinct.
inline Check check_id_list(const int* ids, int n, std::uint64_t n_vertices, std::uint64_t record_byte, Name what) {
  for (int i = 0; i < n; ++i) {
    if (auto p = id_problem(ids[i], n_vertices)) return Problem{record_byte + 4u * i, what.str() + ": " + *p};
    for (int j = 0; j < i; ++j)
      if (ids[j] == ids[i])
        return Problem{record_byte + 4u * i, fmt::format("{}: vertex id {} appears twice", what.str(), ids[i])};
  }
  return std::nullopt;
}

inline std::string angle_name(int c) {
  return fmt::format("column {} (theta_{}{} on edge {}-{})", c, kFacePair[c][0], kFacePair[c][1], kEdgeVertices[c][0],
                     kEdgeVertices[c][1]);
}

inline Check check_tets(const TetIndices& T, std::uint64_t n_vertices) {
  for (Eigen::Index t = 0; t < T.rows(); ++t) {
    const int ids[4] = {T(t, 0), T(t, 1), T(t, 2), T(t, 3)};
    if (auto p = check_id_list(ids, 4, n_vertices, kTetRecord * t, {"tet", static_cast<std::uint64_t>(t)})) return p;
  }
  return std::nullopt;
}

/// Every angle finite and in [0, pi] (closed: a degenerate tet has 0 and pi).
inline Check check_angles(const DihedralAngles& A) {
  for (Eigen::Index t = 0; t < A.rows(); ++t)
    for (int c = 0; c < 6; ++c) {
      const double a = A(t, c);
      if (std::isfinite(a) && a >= 0 && a <= std::numbers::pi) continue;
      return Problem{kAngleRecord * t + 8u * c, fmt::format("tet {} {}: angle {} is {}", t, angle_name(c), a,
                                                             std::isfinite(a) ? "outside [0, pi]" : "not finite")};
    }
  return std::nullopt;
}

inline Check check_positions(const Positions& V) {
  for (Eigen::Index v = 0; v < V.rows(); ++v)
    for (int k = 0; k < 3; ++k)
      if (!std::isfinite(V(v, k)))
        return Problem{kPositionRecord * v + 8u * k, fmt::format("vertex {}: coordinate {} is not finite", v, "xyz"[k])};
  return std::nullopt;
}

inline Check check_edge_sums(const std::vector<EdgeSum>& sums, std::uint64_t n_vertices) {
  for (std::size_t r = 0; r < sums.size(); ++r) {
    const auto& s = sums[r];
    const int ids[2] = {s.a, s.b};
    const Name what{"edge sum", r};
    if (auto p = check_id_list(ids, 2, n_vertices, kEdgeSumRecord * r, what)) return p;
    if (!std::isfinite(s.value) || s.value < 0)
      return Problem{kEdgeSumRecord * r + 8, fmt::format("{}: value {} is not a finite angle sum >= 0", what.str(), s.value)};
  }
  return std::nullopt;
}

inline Check check_corner_angles(const std::vector<CornerAngle>& corners, std::uint64_t n_vertices) {
  for (std::size_t r = 0; r < corners.size(); ++r) {
    const auto& c = corners[r];
    const int ids[3] = {c.a, c.b, c.c};
    const Name what{"corner angle", r};
    if (auto p = check_id_list(ids, 3, n_vertices, kCornerAngleRecord * r, what)) return p;
    if (!std::isfinite(c.value) || c.value < 0 || c.value > std::numbers::pi)
      return Problem{kCornerAngleRecord * r + 16, fmt::format("{}: value {} is not an angle in [0, pi]", what.str(), c.value)};
  }
  return std::nullopt;
}

inline Check check_theta_bound(double theta_b) {
  if (std::isfinite(theta_b) && theta_b >= 0 && theta_b < std::numbers::pi / 4) return std::nullopt;
  return Problem{0, fmt::format("theta_b {} is outside [0, pi/4)", theta_b)};
}

/// amax (1.2): a range that holds a right angle (a mesh needs them).
inline Check check_max_angle(double max_angle) {
  if (std::isfinite(max_angle) && max_angle > std::numbers::pi / 2 && max_angle <= std::numbers::pi) return std::nullopt;
  return Problem{0, fmt::format("max angle {} is outside (pi/2, pi]", max_angle)};
}

inline Check check_fixed_vertices(const std::vector<FixedVertex>& fixed, std::uint64_t n_vertices) {
  for (std::size_t r = 0; r < fixed.size(); ++r) {
    const auto& f = fixed[r];
    const Name what{"fixed vertex", r};
    if (auto p = id_problem(f.vertex, n_vertices)) return Problem{kFixedVertexRecord * r, what.str() + ": " + *p};
    for (int k = 0; k < 3; ++k)
      if (!std::isfinite(f.position[k]))
        return Problem{kFixedVertexRecord * r + 8 + 8u * k,
                       fmt::format("{}: coordinate {} is not finite", what.str(), "xyz"[k])};
  }
  return std::nullopt;
}

inline Check check_face_labels(const std::vector<FaceLabel>& labels, std::uint64_t n_vertices) {
  for (std::size_t r = 0; r < labels.size(); ++r) {
    const auto& l = labels[r];
    const int ids[3] = {l.a, l.b, l.c};
    const Name what{"face label", r};
    if (auto p = check_id_list(ids, 3, n_vertices, kFaceLabelRecord * r, what)) return p;
    if (auto p = label_problem(l.label)) return Problem{kFaceLabelRecord * r + 12, what.str() + ": " + *p};
  }
  return std::nullopt;
}

/// simt (section 6.11): counts, a positive finite volume, weights that are >= 0 and sum to 1,
/// finite coordinates. Bytes are those of the payload layout (daf_layout.hpp).
inline Check check_similarity(const Similarity& s, std::uint64_t n_vertices) {
  const std::size_t n = s.weights.size();
  if (n == 0 || n > kMaxSimilarityWeights)
    return Problem{0, fmt::format("n_weights {} is not in 1..{}", n, kMaxSimilarityWeights)};
  for (int k = 0; k < 3; ++k)
    if (!std::isfinite(s.centroid[k]))
      return Problem{kOffSimilarityCentroid + 8u * k, fmt::format("centroid {} is not finite", "xyz"[k])};
  if (!std::isfinite(s.volume) || !(s.volume > 0))
    return Problem{kOffSimilarityVolume, fmt::format("volume {} is not finite and > 0", s.volume)};
  double sum = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const double w = s.weights[i];
    if (!std::isfinite(w) || w < 0)
      return Problem{kSimilarityFixed + 8u * i, fmt::format("weight {} is {} (weights are finite and >= 0)", i, w)};
    sum += w;
  }
  if (std::abs(sum - 1) > kWeightSumTolerance)
    return Problem{kSimilarityFixed, fmt::format("the {} weights sum to {:.17g}, not 1", n, sum)};
  if (s.reference) {
    const std::uint64_t at = kSimilarityFixed + 8u * n;
    if (static_cast<std::uint64_t>(s.reference->rows()) != n_vertices)
      return Problem{at, fmt::format("reference has {} rows but n_vertices is {}", s.reference->rows(), n_vertices)};
    if (auto p = check_positions(*s.reference)) return Problem{at + p->byte, "reference " + p->text};
  }
  return std::nullopt;
}

/// Lines are joined by '\n', so a line cannot hold one.
inline Check check_provenance(const std::vector<std::string>& lines) {
  std::uint64_t at = 0;
  for (std::size_t i = 0; i < lines.size(); ++i) {
    const auto nl = lines[i].find('\n');
    if (nl != std::string::npos) return Problem{at + nl, fmt::format("provenance line {} contains a newline", i)};
    at += lines[i].size() + 1;
  }
  return std::nullopt;
}

/// Chunks carried through must be ancillary, well named and not one this version knows.
inline std::optional<std::string> unknown_chunk_problem(const RawChunk& chunk) {
  if (!valid_tag(chunk.tag)) return fmt::format("chunk tag \"{}\" is not a letter and 3 printable ASCII bytes", chunk.tag);
  if (is_critical(chunk.tag)) return fmt::format("unknown chunk {} is critical (upper-case first letter); only ancillary chunks can be carried", chunk.tag);
  if (kind_of(chunk.tag) != Kind::unknown) return fmt::format("chunk {} is known; set the AngleField member instead", chunk.tag);
  if (chunk.payload.size() > kMaxAncillaryBytes) return fmt::format("chunk {} is larger than {} bytes", chunk.tag, kMaxAncillaryBytes);
  return std::nullopt;
}

} // namespace dihedra::format::detail
