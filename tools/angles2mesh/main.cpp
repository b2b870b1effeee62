// SPDX-License-Identifier: GPL-3.0-or-later
// angles2mesh: vertex positions from an angle field (Sec. 4). See docs/tools/angles2mesh.md.
#include "common/cli.hpp"

#include <dihedra/angles/dihedral.hpp>
#include <dihedra/apps/interpolate.hpp>
#include <dihedra/apps/polycube.hpp>
#include <dihedra/core/errors.hpp>
#include <dihedra/core/file_io.hpp>
#include <dihedra/format/angle_field.hpp>
#include <dihedra/format/mesh_io.hpp>
#include <dihedra/reconstruct/reconstruct.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <sstream>
#include <utility>
#include <vector>

namespace {
namespace cli = dihedra::cli;
namespace rec = dihedra::reconstruct;

// The summary on stderr and, with --stats, as JSON.
void report(const rec::Report& r, cli::Stats& st) {
  const auto& s = r.seconds;
  cli::note("{}: {} relations, {} axis rows, {} iterations{}, residual {:.3e}", r.mode, r.n_relations, r.n_axis_rows,
            r.iterations, r.converged ? "" : " (NOT converged)", r.residual);
  cli::note("angles: max difference {:.3e} deg, rms {:.3e} deg; {} inverted, {} degenerate tets", r.max_angle_error_deg,
            r.rms_angle_error_deg, r.n_inverted, r.n_degenerate);
  if (r.placed_by_similarity) cli::note("placed by the field's similarity record (simt: centroid, volume, rotation)");
  if (r.placed_on_source) cli::note("fit to the source positions: rms {:.3e} (diagonal {:.3e})", r.source_rms, r.source_diagonal);
  cli::note("seconds: topology {:.3f} local {:.3f} relations {:.3f} factor {:.3f} iterations {:.3f} placement {:.3f} "
            "quality {:.3f} total {:.3f}", s.topology, s.local, s.relations, s.factor, s.iterations, s.placement, s.quality, s.total);
  if (r.n_clamped) cli::warn("{} tets have angles that admit no tet; their local constructions were clamped", r.n_clamped);
  if (r.n_untangle_moved || r.untangle_incomplete)
    cli::note("--untangle: {} inverted tets before, {} after; {} vertices moved{}", r.n_inverted_before_untangle, r.n_inverted,
              r.n_untangle_moved, r.untangle_incomplete ? " (the repair did not end: tangles are left)" : "");
  if (r.n_inverted_snapped >= 0)
    cli::note("--snap-patches: {} (largest move {:.2e} of the diagonal; {} inverted tets before, {} snapped)",
              r.snapped ? "every patch on its plane" : "NOT applied: it inverts more tets, the unsnapped result is written",
              r.snap_move, r.n_inverted_unsnapped, r.n_inverted_snapped);
  if (r.n_untangle_moved_snapped > 0)
    cli::note("--snap-patches --untangle: the snapped result untangled with its labelled boundary held: {} vertices moved",
              r.n_untangle_moved_snapped);
  if (r.n_inverted) cli::warn("{} reconstructed tets are inverted", r.n_inverted);
  using V = cli::Stats::Value;
  auto count = [](int v) { return V{static_cast<long long>(v)}; };
  const std::vector<std::pair<std::string, V>> entries{
      {"stage", V{std::string("angles2mesh")}}, {"mode", V{r.mode}}, {"iterations", count(r.iterations)},
      {"converged", V{r.converged}}, {"residual", V{r.residual}}, {"relations", count(r.n_relations)},
      {"axis_rows", count(r.n_axis_rows)}, {"clamped", count(r.n_clamped)},
      {"angle_layouts", count(r.n_angle_layouts)}, {"isolated_vertices", count(r.n_isolated_vertices)},
      {"tets.inverted", count(r.n_inverted)}, {"untangle.inverted_before", count(r.n_inverted_before_untangle)},
      {"untangle.moved_vertices", count(r.n_untangle_moved)}, {"untangle.incomplete", r.untangle_incomplete},
      {"snap.applied", V{r.snapped}}, {"snap.inverted_before", count(r.n_inverted_unsnapped)},
      {"snap.inverted_snapped", count(r.n_inverted_snapped)}, {"snap.max_move_relative", V{r.snap_move}},
      {"snap.untangle_moved_vertices", count(r.n_untangle_moved_snapped)}, {"tets.degenerate", count(r.n_degenerate)},
      {"angle_error_deg.max", V{r.max_angle_error_deg}}, {"angle_error_deg.rms", V{r.rms_angle_error_deg}},
      {"source.rms", V{r.source_rms}}, {"source.diagonal", V{r.source_diagonal}}, {"seconds.topology", V{s.topology}},
      {"seconds.local", V{s.local}}, {"seconds.relations", V{s.relations}}, {"seconds.factor", V{s.factor}},
      {"seconds.iterations", V{s.iterations}}, {"seconds.placement", V{s.placement}}, {"seconds.quality", V{s.quality}},
      {"seconds.total", V{s.total}}, {"placed_by_similarity", V{r.placed_by_similarity}}};
  for (const auto& [key, value] : entries) st.set(key, value);
}

// The output against a reference mesh with the same tets (--compare): aligned distance and the
// distortion of Figure 5; and the output's own dihedral range and volume. Returns a TSV row.
std::string measure(const dihedra::TetMesh& mesh, const std::string& compare, const std::string& label, double seconds,
                    cli::Stats& st) {
  using V = cli::Stats::Value;
  const double deg = 180 / std::numbers::pi;
  const auto q = dihedra::angles::tet_quality(mesh.V, mesh.T);
  dihedra::apps::FrameQuality f;
  double rel = -1;
  if (!compare.empty()) {
    const dihedra::TetMesh ref = dihedra::format::read_tet_mesh(compare);
    if (ref.T.rows() != mesh.T.rows() || ref.T != mesh.T) throw dihedra::InvalidInput(compare + ": --compare needs a mesh with the same tets as the field");
    f = dihedra::apps::frame_quality(ref.V, mesh.V, mesh.T);
    const double diagonal = (ref.V.colwise().maxCoeff() - ref.V.colwise().minCoeff()).norm();
    rel = dihedra::apps::aligned_rms(mesh.V, ref.V, mesh.T) / diagonal;
    cli::note("against {}: aligned rms distance {:.3e} of the diagonal; condition number of the maps max {:.3f} mean {:.3f}",
              compare, rel, f.max_condition, f.mean_condition);
    st.set("compare.file", compare);
    st.set("compare.aligned_rms_relative", V{rel});
    st.set("compare.condition.max", V{f.max_condition});
    st.set("compare.condition.mean", V{f.mean_condition});
  } else {
    f = dihedra::apps::frame_quality(mesh.V, mesh.V, mesh.T);  // for the volume
    f.max_condition = f.mean_condition = -1;                   // nothing to compare with
  }
  cli::note("dihedral angles {:.2f} to {:.2f} deg, volume {:.6g}", q.min_dihedral * deg, q.max_dihedral * deg, f.volume);
  st.set("tets.min_dihedral_deg", V{q.min_dihedral * deg});
  st.set("tets.max_dihedral_deg", V{q.max_dihedral * deg});
  st.set("volume", V{f.volume});
  return fmt::format("{}\t{}\t{}\t{}\t{:.4f}\t{:.4f}\t{:.9g}\t{:.6g}\t{:.6g}\t{:.3e}\t{:.3f}", label, mesh.T.rows(), q.n_inverted,
                     q.n_degenerate, q.min_dihedral * deg, q.max_dihedral * deg, f.volume, f.max_condition, f.mean_condition,
                     rel, seconds);
}

// Append a row to a TSV table (header first when new), through a temporary file: for frame
// sequences written one after the other.
void append_row(const std::string& path, const std::string& row) {
  std::string text;
  if (std::filesystem::exists(path)) {
    std::ifstream old(path, std::ios::binary);
    std::stringstream all;
    all << old.rdbuf();
    text = all.str();
  }
  if (text.empty())
    text = "frame\ttets\tinverted\tdegenerate\tmin_dihedral_deg\tmax_dihedral_deg\tvolume\tcond_max\tcond_mean\t"
           "aligned_rms_rel\tseconds\n";
  dihedra::OutputFile file(path, false);
  file.stream() << text << row << '\n';
  file.commit();
}

// --colour-by quality: one colour per tet from its smallest dihedral angle, for the .glb
// outputs. Ramp red (0 deg) -> yellow (35.26 deg) -> blue (70.53 deg, the regular tet, and
// above); inverted or flat tets magenta (sRGB stops, docs/tools/angles2mesh.md).
dihedra::format::FaceColors quality_colours(const dihedra::TetMesh& mesh) {
  const dihedra::DihedralAngles theta = dihedra::angles::dihedral_angles(mesh.V, mesh.T);
  const double regular = std::acos(1.0 / 3.0);
  dihedra::format::FaceColors rgb(mesh.T.rows(), 3);
  const Eigen::RowVector3f red(0.84f, 0.15f, 0.16f), yellow(0.99f, 0.80f, 0.20f), blue(0.17f, 0.46f, 0.80f);
  for (Eigen::Index t = 0; t < mesh.T.rows(); ++t) {
    if (dihedra::signed_volume(mesh.V, mesh.T.row(t).transpose()) <= 0) {
      rgb.row(t) << 1.0f, 0.0f, 1.0f;
      continue;
    }
    const float u = static_cast<float>(std::clamp(theta.row(t).minCoeff() / regular, 0.0, 1.0));
    rgb.row(t) = u < 0.5f ? red + (yellow - red) * (2 * u) : yellow + (blue - yellow) * (2 * u - 1);
  }
  return rgb.array().pow(2.2f).matrix();  // the stops are sRGB; glTF COLOR_0 is linear
}

// --glb-cells S: a .glb of every tet, each shrunk by S about its centroid (an exploded view, for
// looking inside with the viewer's clipping plane), coloured by --colour-by.
void write_cells_glb(const std::string& path, const dihedra::TetMesh& mesh, double shrink,
                     const dihedra::format::FaceColors& tet_colours) {
  static constexpr int faces[4][3] = {{1, 2, 3}, {0, 3, 2}, {0, 1, 3}, {0, 2, 1}};  // outward for positive volume
  const Eigen::Index nt = mesh.T.rows();
  dihedra::TriangleMesh cells;
  cells.V.resize(4 * nt, 3);
  cells.F.resize(4 * nt, 3);
  dihedra::format::FaceColors colours(tet_colours.rows() ? 4 * nt : 0, 3);
  for (Eigen::Index t = 0; t < nt; ++t) {
    Eigen::RowVector3d centre = Eigen::RowVector3d::Zero();
    for (int k = 0; k < 4; ++k) centre += mesh.V.row(mesh.T(t, k)) / 4;
    for (int k = 0; k < 4; ++k) cells.V.row(4 * t + k) = centre + shrink * (mesh.V.row(mesh.T(t, k)) - centre);
    for (int f = 0; f < 4; ++f) {
      for (int c = 0; c < 3; ++c) cells.F(4 * t + f, c) = static_cast<int>(4 * t + faces[f][c]);
      if (colours.rows()) colours.row(4 * t + f) = tet_colours.row(t);
    }
  }
  dihedra::format::write_glb(path, cells, colours);
}

} // namespace

int main(int argc, char** argv) {
  cli::set_program("angles2mesh");
  rec::Options opt;
  std::string in = "-", out = "-", stats_path, method = "spectral", compare, table, label, colour_by = "none";
  double glb_cells = 0;
  std::vector<std::string> also;
  bool no_axis = false, no_fixed = false, no_fit = false, no_similarity = false;
  CLI::App app{"angles2mesh: reconstruct vertex positions from a dihedral-angle field (.daf) and write the tet mesh"};
  app.add_option("input", in, "angle field (.daf); '-' reads stdin")->capture_default_str();
  app.add_option("-o,--output", out, "mesh to write, format by extension (.mesh .msh .vtk .node .glb); '-' writes Medit .mesh to stdout")->capture_default_str();
  app.add_option("--method", method, "spectral (Sec. 4) or greedy (Figure 2)")->check(CLI::IsMember({"spectral", "greedy"}))->capture_default_str();
  app.add_option("--mu", opt.mu, "shift mu of B = A^T A + mu I")->check(cli::Finite & CLI::PositiveNumber)->capture_default_str();
  app.add_option("--epsilon", opt.epsilon, "stopping tolerance of Algorithm 1")->check(cli::Finite & CLI::NonNegativeNumber)->capture_default_str();
  app.add_option("--max-iter", opt.max_iterations, "cap of the inverse power iterations")->check(CLI::NonNegativeNumber)->capture_default_str();
  app.add_option("--axis-weight", opt.axis_weight, "weight of the polycube axis rows (Sec. 5.1)")->check(cli::Finite & CLI::NonNegativeNumber)->capture_default_str();
  app.add_flag("--no-axis-rows", no_axis, "ignore polycube labels (PLAB)");
  app.add_flag("--no-fixed", no_fixed, "ignore fixed vertices (FIXV): solve the eigenproblem instead");
  app.add_flag("--canonical", no_fit, "canonical frame even when the field has source positions");
  app.add_flag("--no-similarity", no_similarity, "ignore the field's similarity record (simt): place by the source positions");
  app.add_flag("--untangle", opt.untangle, "when tets come out inverted (a field that did not flatten), untangle them locally: "
               "the vertices around them move, the rest (and FIXV) stay");
  app.add_flag("--snap-patches", opt.snap_patches, "polycube fields: hold every patch on one plane normal to its axis "
               "(the axis rows as hard constraints) and solve the rest again; kept when it inverts no more tets "
               "(with --untangle: after untangling it with the labelled boundary held)");
  app.add_option("--also", also, "write the same mesh to these files too (e.g. a .glb beside a .vtk)");
  app.add_option("--compare", compare, "a mesh with the same tets: report the aligned distance and the maps' condition numbers");
  app.add_option("--table", table, "append a TSV row (quality, --compare figures, time) to this file");
  app.add_option("--label", label, "first column of the --table row [the input name]");
  app.add_option("--stats", stats_path, "write a JSON summary to this file");
  app.add_option("--colour-by", colour_by, "colour the boundary of .glb outputs: none, or quality (each tet's smallest dihedral angle)")
      ->check(CLI::IsMember({"none", "quality"}))->capture_default_str();
  app.add_option("--glb-cells", glb_cells, ".glb outputs hold every tet, shrunk by this factor about its centroid (0: the boundary only)")
      ->check(cli::Finite & CLI::Range(0.0, 1.0))->capture_default_str();
  return cli::run(app, argc, argv, [&] {
    opt.method = method == "greedy" ? rec::Method::greedy : rec::Method::spectral;
    opt.use_axis_rows = !no_axis;
    opt.use_fixed_vertices = !no_fixed;
    opt.fit_source = !no_fit;
    opt.use_similarity = !no_similarity;
    const dihedra::format::AngleField field = dihedra::format::read_angle_field(in);
    const rec::Result result = cli::on_input(in, [&] { return rec::reconstruct(field, opt); });
    if (opt.snap_patches && result.report.n_inverted_snapped < 0)
      cli::warn("--snap-patches: nothing snapped ({})", no_axis ? "--no-axis-rows ignores the polycube labels"
                : field.face_labels.empty() ? "the field has no polycube labels (PLAB)"
                : !field.fixed_vertices.empty() && opt.use_fixed_vertices ? "fixed vertices (FIXV) hold the boundary"
                : opt.method == rec::Method::greedy ? "greedy reconstruction has no linear system" : "the planes do not pin the mesh");
    cli::Stats st;
    report(result.report, st);
    const dihedra::TetMesh mesh{result.V, field.tets, {}, {}};
    if (!field.face_labels.empty()) {  // a polycube (Sec. 5.1): how axis-aligned the boundary came out
      const auto d = dihedra::apps::normal_deviation(result.V, field.tets, field.face_labels);
      cli::note("polycube: boundary normals deviate from their axes by {:.3e} deg at most, {:.3e} deg on average ({} triangles)",
                d.max_deg, d.mean_deg, d.n_faces);
      st.set("polycube.normal_deviation_deg.max", cli::Stats::Value{d.max_deg});
      st.set("polycube.normal_deviation_deg.mean", cli::Stats::Value{d.mean_deg});
      st.set("polycube.labelled_faces", d.n_faces);
    }
    const std::string row = measure(mesh, compare, label.empty() ? in : label, result.report.seconds.total, st);
    st.write(stats_path);
    const dihedra::format::FaceColors colours = colour_by == "quality" ? quality_colours(mesh) : dihedra::format::FaceColors{};
    auto write_one = [&](const std::string& path) {
      const bool glb = path.size() > 4 && path.substr(path.size() - 4) == ".glb";
      if (glb && glb_cells > 0) write_cells_glb(path, mesh, glb_cells, colours);
      else if (glb) dihedra::format::write_boundary_glb(path, mesh, colours);
      else dihedra::format::write_tet_mesh(path, mesh);
    };
    write_one(out);
    for (const auto& path : also) write_one(path);
    if (!table.empty()) append_row(table, row);
    return result.report.converged ? cli::ok : cli::not_converged;
  });
}
