// SPDX-License-Identifier: GPL-3.0-or-later
#include "field_report.hpp"

#include <numbers>

namespace dihedra::cli {

namespace {
double degrees(double radians) { return radians * 180.0 / std::numbers::pi; }
std::string key(const std::string& prefix, const std::string& name) { return prefix.empty() ? name : prefix + "." + name; }
} // namespace

std::vector<std::string> summary_lines(const angles::FieldSummary& s) {
  std::vector<std::string> lines;
  const auto& t = s.topology;
  lines.push_back(fmt::format("{} vertices, {} tets, {} faces ({} boundary), {} edges ({} boundary)", t.n_vertices, t.n_tets,
                              t.n_faces, t.n_boundary_faces, t.n_edges, t.n_boundary_edges));
  std::string shape = t.ball ? "topological ball" : (t.manifold ? "manifold" : "NOT manifold");
  if (!t.ball && t.manifold && t.n_boundary_components == 1) shape += fmt::format(", boundary genus {}", t.genus);
  lines.push_back(fmt::format("topology: {}; {} component(s), {} boundary component(s), boundary Euler characteristic {}{}",
                              shape, t.n_components, t.n_boundary_components, t.boundary_euler,
                              t.consistently_oriented ? "" : ", INCONSISTENT orientation"));
  for (const auto& problem : t.problems) lines.push_back("topology: " + problem);
  lines.push_back(fmt::format("dihedral angles: min {:.4f} deg, max {:.4f} deg", degrees(s.min_angle), degrees(s.max_angle)));
  if (s.source_quality) {
    const auto& q = *s.source_quality;
    lines.push_back(fmt::format("source positions: {} inverted, {} degenerate tets; dihedral angles in [{:.4f}, {:.4f}] deg; volume in [{:.3e}, {:.3e}]",
                                q.n_inverted, q.n_degenerate, degrees(q.min_dihedral), degrees(q.max_dihedral), q.min_volume, q.max_volume));
  }
  if (s.n_edge_sums + s.n_corner_angles + s.n_fixed_vertices + s.n_face_labels > 0 || s.theta_bound)
    lines.push_back(fmt::format("prescriptions: {} edge sums, {} corner angles, {} fixed vertices, {} face labels{}{}", s.n_edge_sums,
                                s.n_corner_angles, s.n_fixed_vertices, s.n_face_labels,
                                s.theta_bound ? fmt::format(", theta_b {:.4g} rad", *s.theta_bound) : std::string(),
                                s.max_angle_bound ? fmt::format(", max angle {:.4g} rad", *s.max_angle_bound) : std::string()));
  std::string residuals;
  for (int f = 0; f < angles::kFamilyCount; ++f) {
    if (s.violations.count[f] == 0) continue;
    residuals += fmt::format("{}{} {:.3e}", residuals.empty() ? "" : ", ", angles::family_name(static_cast<angles::Family>(f)),
                             s.violations.max[f]);
  }
  lines.push_back("max constraint violation: " + (residuals.empty() ? std::string("no constraints") : residuals));
  return lines;
}

std::vector<std::string> section_lines(const format::AngleField& f) {
  std::vector<std::string> lines;
  lines.push_back(fmt::format("TETS  {} tets over {} vertices", f.tets.rows(), f.n_vertices));
  lines.push_back(fmt::format("ANGL  {} dihedral angles", f.angles.size()));
  if (f.positions) lines.push_back(fmt::format("vpos  {} source positions", f.positions->rows()));
  if (!f.edge_sums.empty()) lines.push_back(fmt::format("ESUM  {} prescribed edge sums", f.edge_sums.size()));
  if (!f.corner_angles.empty()) lines.push_back(fmt::format("CANG  {} prescribed corner angles", f.corner_angles.size()));
  if (f.theta_bound)
    lines.push_back(fmt::format("BNDS  theta_b = {} rad{}", *f.theta_bound,
                                f.max_angle ? fmt::format(", max angle = {} rad", *f.max_angle) : std::string()));
  if (!f.fixed_vertices.empty()) lines.push_back(fmt::format("FIXV  {} fixed vertices", f.fixed_vertices.size()));
  if (!f.face_labels.empty()) lines.push_back(fmt::format("PLAB  {} labelled boundary faces", f.face_labels.size()));
  if (f.similarity)
    lines.push_back(fmt::format("simt  placement: centroid ({:.6g}, {:.6g}, {:.6g}), volume {:.6g}, {} weights{}", f.similarity->centroid.x(),
                                f.similarity->centroid.y(), f.similarity->centroid.z(), f.similarity->volume,
                                f.similarity->weights.size(), f.similarity->reference ? ", reference positions" : ""));
  for (const auto& chunk : f.unknown_chunks) lines.push_back(fmt::format("{}  {} bytes (not interpreted, carried through)", chunk.tag, chunk.payload.size()));
  for (const auto& line : f.provenance) lines.push_back("hist  " + line);
  return lines;
}

void print_summary(const angles::FieldSummary& s) {
  for (const auto& line : summary_lines(s)) note("{}", line);
}

void add_summary(Stats& stats, const angles::FieldSummary& s, const std::string& prefix) {
  const auto& t = s.topology;
  stats.set(key(prefix, "vertices"), t.n_vertices);
  stats.set(key(prefix, "tets"), t.n_tets);
  stats.set(key(prefix, "topology.faces"), t.n_faces);
  stats.set(key(prefix, "topology.boundary_faces"), t.n_boundary_faces);
  stats.set(key(prefix, "topology.edges"), t.n_edges);
  stats.set(key(prefix, "topology.boundary_edges"), t.n_boundary_edges);
  stats.set(key(prefix, "topology.boundary_vertices"), t.n_boundary_vertices);
  stats.set(key(prefix, "topology.components"), t.n_components);
  stats.set(key(prefix, "topology.boundary_components"), t.n_boundary_components);
  stats.set(key(prefix, "topology.boundary_euler"), t.boundary_euler);
  stats.set(key(prefix, "topology.genus"), t.genus);
  stats.set(key(prefix, "topology.manifold"), Stats::Value{t.manifold});
  stats.set(key(prefix, "topology.ball"), Stats::Value{t.ball});
  stats.set(key(prefix, "topology.consistently_oriented"), Stats::Value{t.consistently_oriented});
  stats.set(key(prefix, "angles.min_deg"), degrees(s.min_angle));
  stats.set(key(prefix, "angles.max_deg"), degrees(s.max_angle));
  if (s.source_quality) {
    const auto& q = *s.source_quality;
    stats.set(key(prefix, "source.inverted_tets"), q.n_inverted);
    stats.set(key(prefix, "source.degenerate_tets"), q.n_degenerate);
    stats.set(key(prefix, "source.min_dihedral_deg"), degrees(q.min_dihedral));
    stats.set(key(prefix, "source.max_dihedral_deg"), degrees(q.max_dihedral));
    stats.set(key(prefix, "source.min_volume"), q.min_volume);
    stats.set(key(prefix, "source.max_volume"), q.max_volume);
  }
  stats.set(key(prefix, "prescriptions.edge_sums"), s.n_edge_sums);
  stats.set(key(prefix, "prescriptions.corner_angles"), s.n_corner_angles);
  stats.set(key(prefix, "prescriptions.fixed_vertices"), s.n_fixed_vertices);
  stats.set(key(prefix, "prescriptions.face_labels"), s.n_face_labels);
  if (s.theta_bound) stats.set(key(prefix, "prescriptions.theta_bound"), *s.theta_bound);
  if (s.max_angle_bound) stats.set(key(prefix, "prescriptions.max_angle"), *s.max_angle_bound);
  for (int f = 0; f < angles::kFamilyCount; ++f) {
    const std::string name = angles::family_name(static_cast<angles::Family>(f));
    stats.set(key(prefix, "constraints." + name + ".count"), s.violations.count[f]);
    stats.set(key(prefix, "constraints." + name + ".max_violation"), s.violations.max[f]);
  }
}

} // namespace dihedra::cli
