// SPDX-License-Identifier: AGPL-3.0-or-later
// The angle-field file (.daf), normative spec in formats/ANGLEFIELD.md. This header and
// src/angle_field.cpp are the only code that knows its bytes.
#pragma once
#include <dihedra/core/tet_mesh.hpp>

#include <cstdint>
#include <iosfwd>
#include <optional>
#include <string>
#include <vector>

namespace dihedra::format {

inline constexpr std::uint16_t kAngleFieldMajor = 1;
inline constexpr std::uint16_t kAngleFieldMinor = 0;

/// Prescribed sum of the dihedral angles around the edge (a, b) (chunk ESUM).
struct EdgeSum { int a = 0, b = 0; double value = 0; };
/// Prescribed corner angle at vertex a of triangle (a, b, c) (chunk CANG).
struct CornerAngle { int a = 0, b = 0, c = 0; double value = 0; };
/// A vertex whose position reconstruction must keep (chunk FIXV).
struct FixedVertex { int vertex = 0; Eigen::Vector3d position = Eigen::Vector3d::Zero(); };
/// Polycube axis label of boundary triangle (a, b, c): 0..5 = +X,-X,+Y,-Y,+Z,-Z (chunk PLAB).
struct FaceLabel { int a = 0, b = 0, c = 0; int label = 0; };
/// A chunk this version does not interpret, carried through unchanged.
struct RawChunk { std::string tag; std::vector<std::uint8_t> payload; };

/// Everything one .daf field holds. Required: n_vertices, tets, angles.
struct AngleField {
  std::uint64_t n_vertices = 0;
  TetIndices tets;                      ///< #T x 4 (chunk TETS)
  DihedralAngles angles;                ///< #T x 6 radians, local edge order (chunk ANGL)
  std::optional<Positions> positions;   ///< #V x 3 source positions (chunk vpos)
  std::vector<EdgeSum> edge_sums;       ///< chunk ESUM
  std::vector<CornerAngle> corner_angles; ///< chunk CANG
  std::optional<double> theta_bound;    ///< lower bound theta_b of every angle (chunk BNDS)
  std::vector<FixedVertex> fixed_vertices; ///< chunk FIXV
  std::vector<FaceLabel> face_labels;   ///< chunk PLAB
  std::vector<std::string> provenance;  ///< one line per stage (chunk hist)
  std::vector<RawChunk> unknown_chunks; ///< ancillary chunks of later minor versions
};

/// Read one field from `in`. `name` is used in error messages (file name or "<stdin>").
/// Checks magic, major version, chunk checksums, sizes against counts, ids < n_vertices and
/// finite angles in [0, pi]. @throw dihedra::FormatError with name, byte offset and problem.
[[nodiscard]] AngleField read_angle_field(std::istream& in, const std::string& name);
/// Read one field from a path ("-" = stdin).
[[nodiscard]] AngleField read_angle_field(const std::string& path);

/// Write `field` to `out`. @throw dihedra::IoError when a write fails,
/// dihedra::InvalidInput when the field breaks an invariant (shapes, ids, non-finite values).
void write_angle_field(std::ostream& out, const AngleField& field, const std::string& name);
/// Write to a path ("-" = stdout) through a temporary file renamed when complete.
void write_angle_field(const std::string& path, const AngleField& field);

/// Check the invariants of `field` without writing (used by both reader and writer).
void validate(const AngleField& field, const std::string& name);

} // namespace dihedra::format
