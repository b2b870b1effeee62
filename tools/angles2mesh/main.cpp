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
  if (r.n_inverted) cli::warn("{} reconstructed tets are inverted", r.n_inverted);
  using V = cli::Stats::Value;
  auto count = [](int v) { return V{static_cast<long long>(v)}; };
  const std::vector<std::pair<std::string, V>> entries{
      {"stage", V{std::string("angles2mesh")}}, {"mode", V{r.mode}}, {"iterations", count(r.iterations)},
      {"converged", V{r.converged}}, {"residual", V{r.residual}}, {"relations", count(r.n_relations)},
      {"axis_rows", count(r.n_axis_rows)}, {"clamped", count(r.n_clamped)},
      {"angle_layouts", count(r.n_angle_layouts)}, {"isolated_vertices", count(r.n_isolated_vertices)},
      {"tets.inverted", count(r.n_inverted)}, {"tets.degenerate", count(r.n_degenerate)},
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

} // namespace

int main(int argc, char** argv) {
  cli::set_program("angles2mesh");
  rec::Options opt;
  std::string in = "-", out = "-", stats_path, method = "spectral", compare, table, label;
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
  app.add_option("--also", also, "write the same mesh to these files too (e.g. a .glb beside a .vtk)");
  app.add_option("--compare", compare, "a mesh with the same tets: report the aligned distance and the maps' condition numbers");
  app.add_option("--table", table, "append a TSV row (quality, --compare figures, time) to this file");
  app.add_option("--label", label, "first column of the --table row [the input name]");
  app.add_option("--stats", stats_path, "write a JSON summary to this file");
  return cli::run(app, argc, argv, [&] {
    opt.method = method == "greedy" ? rec::Method::greedy : rec::Method::spectral;
    opt.use_axis_rows = !no_axis;
    opt.use_fixed_vertices = !no_fixed;
    opt.fit_source = !no_fit;
    opt.use_similarity = !no_similarity;
    const dihedra::format::AngleField field = dihedra::format::read_angle_field(in);
    const rec::Result result = rec::reconstruct(field, opt);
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
    dihedra::format::write_tet_mesh(out, mesh);
    for (const auto& path : also) dihedra::format::write_tet_mesh(path, mesh);
    if (!table.empty()) append_row(table, row);
    return result.report.converged ? cli::ok : cli::not_converged;
  });
}
