// SPDX-License-Identifier: GPL-3.0-or-later
// Mesh compression by quantized dihedral angles (Sec. 5.5 of the paper), and what goes beyond
// it: entropy coding of the indices, predicted closing angles, separate boundary codebooks.
// The compressed file is format::CompressedField (.dafq, formats/DAFQ.md).
#pragma once
#include <dihedra/format/angle_field.hpp>        // AngleField: #T x 6 radians
#include <dihedra/format/compressed_field.hpp>   // CompressedField: the .dafq content

#include <Eigen/Core>

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace dihedra::apps {

/// The paper's histogram-guided sampling (Sec. 5.5): one bin holding every angle, split
/// recursively at its mean (values < mean left, >= mean right) until there are 2^bits bins;
/// each sample is the mean of its bin. An empty bin (all values of its parent equal) takes its
/// parent's mean; an empty input gives pi/2 everywhere. Samples come out nondecreasing.
/// @pre 0 <= bits <= 16 (InvalidInput otherwise)
[[nodiscard]] std::vector<double> histogram_codebook(const Eigen::Ref<const Eigen::VectorXd>& angles, int bits);

/// Index of the sample nearest to `angle` (ties and duplicates to the lower index).
/// @pre codebook nonempty and nondecreasing
[[nodiscard]] std::uint32_t nearest_sample(const std::vector<double>& codebook, double angle);

/// How range-coded indices are modelled (field `context` of chunk QANG, DAFQ.md 7.4).
enum class IndexContext {
  none = 0,     ///< one adaptive model for the whole group
  column = 1,   ///< one model per column of the local edge order (the 6 angles of a tet differ)
  closing = 2,  ///< column, and the last angle of each interior edge coded as the difference
                ///< to its prediction 2 pi - (the other decoded angles of the edge)
  tet = 3,      ///< column and the classes (top 2 index bits) of the angles before it in its tet:
                ///< the six angles of a tet are far from independent (det G = 0, shape)
  tet_closing = 4,  ///< tet, and closing angles coded as in `closing`
  automatic = 255,  ///< not a file value: per group, whichever of tet and tet_closing codes
                    ///< smaller (tet at 1-2 bits, where predictions are too coarse to help)
};

/// The order in which the tets are coded (and listed by the decoder).
enum class TetOrdering {
  automatic,  ///< whichever of keep and traversal gives the smaller file
  keep,       ///< file order, local numbering unchanged
  traversal,  ///< depth first over face adjacency, each tet renumbered by an even permutation
              ///< (same mesh, same vertex ids and orientation): cheap connectivity for meshes
              ///< whose tets are not listed neighbour after neighbour
};

/// Tunables; the defaults are the paper's method at 4 bits ("no visible artifact", Figure 8).
struct QuantizeOptions {
  int bits = 4;               ///< bits per angle, 0..16 (the interior angles when boundary_bits >= 0)
  int boundary_bits = -1;     ///< >= 0: angles on boundary edges get their own codebook and this many
                              ///< bits ("keep more geometric information on the boundary", Sec. 5.5)
  bool entropy = false;       ///< range-code the indices (adaptive) instead of packing `bits` bits each
  IndexContext context = IndexContext::automatic;  ///< model of the range coder (with entropy)
  bool omit_closing = false;  ///< do not code the last angle of each interior edge: the decoder
                              ///< recovers it from the edge constraint (sum 2 pi, Sec. 2)
  TetOrdering order = TetOrdering::automatic;
  /// With source positions (vpos): choose for each angle, of the two samples around it, the
  /// one that keeps the errors invisible to flattening (error diffusion of the vertex forces
  /// J^T e, see quantize_shaping.hpp) instead of the nearest. The decoder is unchanged.
  bool noise_shaping = false;
  /// Weight of the plain squared error against the forces: 0 lets the forces alone choose and
  /// is worse than no shaping; of 1, 4, 10, 20, 30, 60 tried on sphere_ipc_7k at 2 bits, 10 gave
  /// the smallest reconstruction error (bench/quantize_rd, SHAPING_LAMBDA).
  double shaping_lambda = 10.0;
  /// With entropy coding: rate-distortion optimized quantization. Each angle takes, of the two
  /// samples around it, the one with the smallest D + rate_weight x (its cost in bits under
  /// the coder's current models), D the squared error (or the shaping cost) relative to the
  /// squared distance of the two samples. 0 = off (nearest or shaped only).
  double rate_weight = 0.0;
  /// Placement coding (.dafq 2.0, DAFQ.md 7.5; needs source positions, VPOS): tets in traversal
  /// order, and for each tet that adds a vertex only the three angles on the edges of the face
  /// it is glued by, range coded against what the edge sums leave; every other angle is the one
  /// the constraints determine (the decoded field is consistent). `bits` sets the codebook
  /// (2^bits samples evenly over (0, pi)); the encoder picks, of the indices around the source
  /// angles, those that keep every tet positive and put the vertex nearest to its source.
  bool placement = false;
  /// Placement only: send the seed tets, escaped vertices and the repair's moves as raw f64
  /// coordinates (coding 2 with chunk pmov, .dafq 2.2) instead of quantized offsets from
  /// predicted positions (coding 4, .dafq 4.0, the default): for readers of 2.2, and to measure
  /// what the offsets save.
  bool raw_coordinates = false;
};

/// Rate and quantization error of one group of angles.
struct GroupReport {
  std::string name;             ///< "all", "interior", "boundary"
  int bits = 0;
  int context = -1;             ///< range coding: the context model used (IndexContext); -1: packed
  std::uint64_t n_angles = 0;   ///< angles in the group
  std::uint64_t n_coded = 0;    ///< of them coded (the rest recovered from edge sums)
  std::uint64_t bytes = 0;      ///< QANG payload: group header, codebook, indices
  double rms_error = 0, max_error = 0;  ///< |decoded - input| over the group, radians
};

/// What a compressed field costs and how far its decoded angles are from the input.
struct QuantizeReport {
  std::uint64_t n_vertices = 0, n_tets = 0;
  double connectivity_bits = 0;  ///< chunk CONN (lossless tets)
  double geometry_bits = 0;      ///< every chunk QANG (codebooks + indices)
  double codebook_bits = 0;      ///< of which codebooks
  double total_bits = 0;         ///< the whole file (with header, chunk framing, provenance)
  double connectivity_bpv = 0, geometry_bpv = 0, total_bpv = 0;  ///< per vertex (n_vertices)
  double rms_error = 0, max_error = 0;  ///< decoded vs input angles, radians
  std::vector<GroupReport> groups;
  bool reordered = false;        ///< the tets are coded (and decode) in traversal order
  bool shaped = false;           ///< indices chosen by noise shaping (else the nearest samples)
  bool placement = false;        ///< placement coding (the decoded angles are those of decoded positions)
  std::uint64_t n_raw_vertices = 0;  ///< placement: vertices sent as coordinates (components' first tets,
                                     ///< raw; vertices no candidate could place with every tet positive, raw
                                     ///< or compact)
  std::uint64_t n_moved_vertices = 0;  ///< placement: vertices the repair moves after decoding (in the stream, or chunk pmov)
  bool repair_fell_back = false;       ///< placement: the repair sent every vertex at its source position
  std::uint64_t n_inverted_decoded = 0;  ///< placement: decoded tets that are inverted (0 unless the
                                         ///< source itself has inverted tets: the repair removes them)
  std::optional<double> theta_bound;  ///< the flattening bound stored for the decoder (chunk bnds), if any
  double encode_seconds = 0;
};

struct Quantized {
  format::CompressedField file;
  QuantizeReport report;
};

/// Compress `field`: its tets losslessly (CONN, listed in the order `options.order` picks), its
/// angles by the histogram codebook and the nearest-sample index of each (QANG; Sec. 5.5), with
/// the options above. Source positions (vpos) are not stored: only the angles carry the
/// geometry. The report gives the rates and the errors of the decoded angles. Deterministic.
/// @throw dihedra::InvalidInput for bits outside 0..16 (closing context: 0..12; placement: 1..16),
///        placement without source positions or combined with options it does not use, a field with
///        prescriptions (ESUM, CANG, FIXV, PLAB: not carried by .dafq), or a mesh that
///        is not a valid tet mesh (angles::build_topology)
[[nodiscard]] Quantized quantize(const format::AngleField& field, const QuantizeOptions& options = {});

/// Decode a compressed field into an angle field: the same tets (in the coded order), each angle the sample of its
/// index (or, for omitted closing angles, 2 pi minus the others of its edge, clamped to the
/// codebook's range), the provenance lines. Placement coding also gives the decoded positions
/// (VPOS, an immersion of the decoded angles). Otherwise no positions: flatten with the lengths
/// space or L-BFGS, then reconstruct (Sec. 5.5: "We flatten theta*, and then we recover vertex
/// positions using spectral reconstruction").
/// @throw dihedra::FormatError "NAME: ..." when the coded streams are damaged or do not match
///        the counts (a wrong number of indices, an id out of range, bytes left over)
[[nodiscard]] format::AngleField dequantize(const format::CompressedField& file, const std::string& name);

} // namespace dihedra::apps
