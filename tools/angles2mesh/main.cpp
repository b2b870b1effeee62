// SPDX-License-Identifier: GPL-3.0-or-later
// angles2mesh: vertex positions from an angle field (Sec. 4). See docs/tools/angles2mesh.md.
#include "common/cli.hpp"

#include <dihedra/core/file_io.hpp>
#include <dihedra/format/angle_field.hpp>
#include <dihedra/format/mesh_io.hpp>
#include <dihedra/reconstruct/reconstruct.hpp>

#include <utility>
#include <vector>

namespace {
namespace cli = dihedra::cli;
namespace rec = dihedra::reconstruct;

// The summary on stderr and, with --stats, as JSON.
void report(const rec::Report& r, const std::string& stats_path) {
  const auto& s = r.seconds;
  cli::note("{}: {} relations, {} axis rows, {} iterations{}, residual {:.3e}", r.mode, r.n_relations, r.n_axis_rows,
            r.iterations, r.converged ? "" : " (NOT converged)", r.residual);
  cli::note("angles: max difference {:.3e} deg, rms {:.3e} deg; {} inverted, {} degenerate tets", r.max_angle_error_deg,
            r.rms_angle_error_deg, r.n_inverted, r.n_degenerate);
  if (r.placed_on_source) cli::note("fit to the source positions: rms {:.3e} (diagonal {:.3e})", r.source_rms, r.source_diagonal);
  cli::note("seconds: topology {:.3f} local {:.3f} relations {:.3f} factor {:.3f} iterations {:.3f} placement {:.3f} "
            "quality {:.3f} total {:.3f}", s.topology, s.local, s.relations, s.factor, s.iterations, s.placement, s.quality, s.total);
  if (r.n_clamped) cli::warn("{} tets have angles that admit no tet; their local constructions were clamped", r.n_clamped);
  if (r.n_inverted) cli::warn("{} reconstructed tets are inverted", r.n_inverted);
  cli::Stats st;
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
      {"seconds.total", V{s.total}}};
  for (const auto& [key, value] : entries) st.set(key, value);
  st.write(stats_path);
}
} // namespace

int main(int argc, char** argv) {
  cli::set_program("angles2mesh");
  rec::Options opt;
  std::string in = "-", out = "-", stats_path, method = "spectral";
  bool no_axis = false, no_fixed = false, no_fit = false;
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
  app.add_option("--stats", stats_path, "write a JSON summary to this file");
  return cli::run(app, argc, argv, [&] {
    opt.method = method == "greedy" ? rec::Method::greedy : rec::Method::spectral;
    opt.use_axis_rows = !no_axis;
    opt.use_fixed_vertices = !no_fixed;
    opt.fit_source = !no_fit;
    const dihedra::format::AngleField field = dihedra::format::read_angle_field(in);
    const rec::Result result = rec::reconstruct(field, opt);
    report(result.report, stats_path);
    const dihedra::TetMesh mesh{result.V, field.tets, {}, {}};
    if (out == "-" || out.empty()) {
      dihedra::OutputFile file("-", false);
      dihedra::format::write_tet_mesh(file.stream(), mesh, dihedra::format::TetFormat::medit);
      file.commit();
    } else {
      dihedra::format::write_tet_mesh(out, mesh);
    }
    return result.report.converged ? cli::ok : cli::not_converged;
  });
}
