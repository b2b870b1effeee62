// SPDX-License-Identifier: GPL-3.0-or-later
// The angle-field file (.daf), normative spec in formats/ANGLEFIELD.md. This header and
// src/angle_field.cpp are the only code that knows its bytes.
#pragma once
#include <dihedra/core/tet_mesh.hpp>

#include <cstddef>
#include <cstdint>
#include <iosfwd>
#include <limits>
#include <optional>
#include <string>
#include <vector>

namespace dihedra::format {

inline constexpr std::uint16_t kAngleFieldMajor = 1;
/// The newest minor version this code knows (1.1 added `simt`). The writer writes the smallest
/// minor that defines every chunk it emits (ANGLEFIELD.md section 9).
inline constexpr std::uint16_t kAngleFieldMinor = 2;

/// Prescribed sum of the dihedral angles around the edge (a, b) (chunk ESUM).
struct EdgeSum { int a = 0, b = 0; double value = 0; };
/// Prescribed corner angle at vertex a of triangle (a, b, c) (chunk CANG).
struct CornerAngle { int a = 0, b = 0, c = 0; double value = 0; };
/// A vertex whose position reconstruction must keep (chunk FIXV).
struct FixedVertex { int vertex = 0; Eigen::Vector3d position = Eigen::Vector3d::Zero(); };
/// Polycube axis label of boundary triangle (a, b, c): 0..5 = +X,-X,+Y,-Y,+Z,-Z (chunk PLAB).
struct FaceLabel { int a = 0, b = 0, c = 0; int label = 0; };
/// Where a reconstruction is placed (chunk simt, version 1.1; paper Sec. 5.2: "we fix the
/// global similarity transformation by interpolating the center of gravity, cancelling global
/// rotation, and preserving shape volume"). Reconstruction rotates its result to the best fit
/// of `reference` (when present), then scales and moves it so that its solid volume and centre
/// of gravity are `volume` and `centroid` (formats/ANGLEFIELD.md section 6.11).
struct Similarity {
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();  ///< centre of gravity of the solid (uniform density)
  double volume = 1;                                   ///< total signed volume of the tets, > 0
  std::vector<double> weights;                         ///< interpolation weights that made the field (>= 1, sum 1)
  std::optional<Positions> reference;                  ///< #V x 3 positions whose orientation the result takes
};
/// A chunk this version does not interpret, carried through unchanged.
struct RawChunk { std::string tag; std::vector<std::uint8_t> payload; };

/// Everything one .daf field holds. Required: n_vertices, tets, angles. A std::optional or an
/// empty list means the chunk is absent (the writer omits it).
struct AngleField {
  std::uint64_t n_vertices = 0;
  TetIndices tets;                      ///< #T x 4 (chunk TETS)
  DihedralAngles angles;                ///< #T x 6 radians, local edge order (chunk ANGL)
  std::optional<Positions> positions;   ///< #V x 3 source positions (chunk vpos)
  std::vector<EdgeSum> edge_sums;       ///< chunk ESUM
  std::vector<CornerAngle> corner_angles; ///< chunk CANG
  std::optional<double> theta_bound;    ///< lower bound theta_b of every angle (chunk BNDS)
  /// Upper bound of every angle (chunk amax, 1.2); none: pi - theta_b. Needs theta_bound.
  std::optional<double> max_angle;
  std::vector<FixedVertex> fixed_vertices; ///< chunk FIXV
  std::vector<FaceLabel> face_labels;   ///< chunk PLAB
  std::vector<std::string> provenance;  ///< one line per stage, no '\n' inside (chunk hist)
  std::optional<Similarity> similarity; ///< placement after reconstruction (chunk simt, 1.1)
  std::vector<RawChunk> unknown_chunks; ///< ancillary chunks of later minor versions
};

/// Read one field from `in`, up to and including its END chunk (never seeks, never reads
/// past END, so fields can follow each other in one pipe). `name` is used in error messages
/// (file name or "<stdin>"). Checks everything ANGLEFIELD.md "Invariants" says readers MUST:
/// magic, major version, flags, chunk CRCs and pads, sizes against counts (before allocating),
/// duplicate/unknown critical/missing chunks, ids < n_vertices, finite angles in [0, pi], ...
/// Unknown ancillary chunks land in `unknown_chunks`.
/// @throw dihedra::FormatError "NAME: byte OFFSET: problem"; OFFSET is the stream position
///        (tellg) when the stream can tell it, else counted from the start of this field.
[[nodiscard]] AngleField read_angle_field(std::istream& in, const std::string& name);
/// Read the first field of a path ("-" = stdin). @throw dihedra::IoError if it cannot be opened.
[[nodiscard]] AngleField read_angle_field(const std::string& path);

/// True when `in` holds at least one more byte (after a field: another field follows).
[[nodiscard]] bool has_another_field(std::istream& in);

/// Write `field` to `out` as version kAngleFieldMajor.m, m the smallest minor that defines every
/// chunk written (1.0 without simt, 1.1 with it): chunks TETS, ANGL, then the present optional
/// ones (empty lists are not written), then unknown_chunks unchanged, then END.
/// Deterministic: equal fields give equal bytes.
/// @throw dihedra::IoError when a write fails,
/// dihedra::InvalidInput when the field breaks an invariant (shapes, ids, non-finite values).
void write_angle_field(std::ostream& out, const AngleField& field, const std::string& name);
/// Write to a path ("-" = stdout) through a temporary file renamed when complete.
void write_angle_field(const std::string& path, const AngleField& field);

/// Check the invariants of `field` without writing (the rules the reader applies to a file,
/// applied to memory). @throw dihedra::InvalidInput "NAME: problem" naming the record.
void validate(const AngleField& field, const std::string& name);

/// Annotated hexdump of the field(s) in `bytes`: one line per value (offset, bytes, meaning),
/// the text of formats/examples/one_tet.hexdump.txt. A diagnostic (angles-info): it does not
/// throw, verifies CRCs in its annotations and stops at the first structural problem with a
/// "!! ..." line. `max_records` limits the records shown per chunk.
[[nodiscard]] std::string hexdump_angle_field(const std::vector<std::uint8_t>& bytes,
                                              std::size_t max_records = std::numeric_limits<std::size_t>::max());

} // namespace dihedra::format
