// SPDX-License-Identifier: GPL-3.0-or-later
// mesh-generate: test meshes and poses made by the project (bar, cube, ball, a part of a real
// model rotated), checked for inverted tets. See docs/tools/mesh-generate.md.
#include "common/cli.hpp"

#include <dihedra/angles/dihedral.hpp>
#include <dihedra/apps/generate.hpp>
#include <dihedra/core/errors.hpp>
#include <dihedra/core/file_io.hpp>
#include <dihedra/format/mesh_io.hpp>

#include <numbers>

namespace {
namespace cli = dihedra::cli;
namespace apps = dihedra::apps;

Eigen::Vector3d vec(const std::vector<double>& v) { return Eigen::Vector3d(v[0], v[1], v[2]); }

// Write the mesh (Medit on stdout for "-"), report its quality; inverted tets are an error.
int finish(const dihedra::TetMesh& mesh, const std::string& out, const std::string& stats_path, bool allow_inverted) {
  const auto q = dihedra::angles::tet_quality(mesh.V, mesh.T);
  const double deg = 180 / std::numbers::pi;
  cli::note("{} vertices, {} tets; {} inverted, {} degenerate; dihedral angles {:.2f} to {:.2f} deg", mesh.V.rows(),
            mesh.T.rows(), q.n_inverted, q.n_degenerate, q.min_dihedral * deg, q.max_dihedral * deg);
  cli::Stats st;
  st.set("stage", "mesh-generate");
  st.set("vertices", static_cast<int>(mesh.V.rows()));
  st.set("tets", static_cast<int>(mesh.T.rows()));
  st.set("inverted", q.n_inverted);
  st.set("degenerate", q.n_degenerate);
  st.set("dihedral_deg.min", cli::Stats::Value{q.min_dihedral * deg});
  st.set("dihedral_deg.max", cli::Stats::Value{q.max_dihedral * deg});
  st.write(stats_path);
  if (q.n_inverted > 0 && !allow_inverted)
    throw dihedra::InvalidInput(fmt::format("the pose has {} inverted tets (a wider --blend or a smaller angle avoids them; "
                                            "--allow-inverted writes it anyway)", q.n_inverted));
  dihedra::format::write_tet_mesh(out, mesh);  // "-": Medit on stdout
  return cli::ok;
}
} // namespace

int main(int argc, char** argv) {
  cli::set_program("mesh-generate");
  CLI::App app{"mesh-generate: generated test meshes and deformed poses (bar, cube, ball, rotate-part)"};
  app.require_subcommand(1);
  std::string out = "-", stats_path, in;
  bool allow_inverted = false;
  int tets = 9000, cells = 8;
  double aspect = 7, twist = 0, bend = 0;
  apps::RotatePart part;
  std::vector<double> axis{0, 0, 1}, normal{1, 0, 0}, center;
  const auto common = [&](CLI::App* sub) {
    sub->add_option("-o,--output", out, "mesh to write, format by extension (.mesh .msh .vtk .node .glb); '-' writes Medit to stdout")
        ->capture_default_str();
    sub->add_option("--stats", stats_path, "write a JSON summary (counts, inverted tets, dihedral range)");
    sub->add_flag("--allow-inverted", allow_inverted, "write the mesh even if some tets are inverted");
  };
  auto* bar = app.add_subcommand("bar", "the straight bar of Figure 5 along +x, optionally twisted about its axis and bent");
  bar->add_option("--tets", tets, "about this many tets")->check(CLI::Range(6, 100'000'000))->capture_default_str();
  bar->add_option("--aspect", aspect, "length / width")->check(cli::Finite & CLI::PositiveNumber)->capture_default_str();
  bar->add_option("--twist", twist, "twist, degrees from one end to the other (applied first)")->check(cli::Finite)->capture_default_str();
  bar->add_option("--bend", bend, "bend into an arc of this many degrees in the x-y plane")->check(cli::Finite)->capture_default_str();
  common(bar);
  auto* cube = app.add_subcommand("cube", "the unit cube [0,1]^3, cells^3 cubes of 6 tets");
  cube->add_option("--cells", cells, "cells along each side")->check(CLI::Range(1, 1000))->capture_default_str();
  common(cube);
  auto* ball = app.add_subcommand("ball", "the unit ball, a cube grid mapped radially");
  ball->add_option("--cells", cells, "cells across")->check(CLI::Range(1, 1000))->capture_default_str();
  common(ball);
  auto* rotate = app.add_subcommand("rotate-part", "rotate the part of a mesh beyond a plane, blended smoothly into the rest");
  rotate->add_option("input", in, "tet mesh (any reader format)")->required();
  rotate->add_option("--axis", axis, "rotation axis x,y,z")->delimiter(',')->expected(3)->capture_default_str();
  rotate->add_option("--normal", normal, "direction along which the part is selected x,y,z")->delimiter(',')->expected(3)->capture_default_str();
  rotate->add_option("--at", part.at, "start of the blend band, fraction of the extent along the normal")->check(CLI::Range(0.0, 1.0))->capture_default_str();
  rotate->add_option("--blend", part.blend, "width of the blend band, fraction of the extent")->check(cli::Finite & CLI::PositiveNumber)->capture_default_str();
  rotate->add_option("--degrees", part.degrees, "rotation of the part")->check(cli::Finite)->capture_default_str();
  rotate->add_option("--center", center, "a point of the axis x,y,z [mean of the band's vertices]")->delimiter(',')->expected(3);
  common(rotate);
  double fraction = 0.1;
  std::uint64_t seed = 1;
  auto* tangle = app.add_subcommand("tangle", "move the interior vertices of a mesh at random until a fraction of its tets is inverted (untangling inputs, Sec. 5.4)");
  tangle->add_option("input", in, "tet mesh (any reader format)")->required();
  tangle->add_option("--inverted", fraction, "fraction of tets to invert at least")->check(CLI::Range(1e-6, 0.999))->capture_default_str();
  tangle->add_option("--seed", seed, "random seed")->capture_default_str();
  common(tangle);
  return cli::run(app, argc, argv, [&] {
    dihedra::TetMesh mesh;
    if (*bar) {
      mesh = apps::bar_mesh(tets, aspect);
      if (twist != 0) mesh.V = apps::twisted(mesh.V, twist);
      if (bend != 0) mesh.V = apps::bent(mesh.V, bend);
    } else if (*cube) {
      mesh = apps::box_mesh(cells, cells, cells, Eigen::Vector3d::Zero(), Eigen::Vector3d::Ones());
    } else if (*ball) {
      mesh = apps::ball_mesh(cells);
    } else if (*tangle) {
      mesh = dihedra::format::read_tet_mesh(in);
      const apps::Tangled t = apps::tangled(mesh, fraction, seed);
      mesh.V = t.V;
      cli::note("interior vertices moved by {:.3f} x their mean edge length: {:.1f}% of the tets inverted", t.scale, 100 * t.fraction_inverted);
      allow_inverted = true;
    } else {
      mesh = dihedra::format::read_tet_mesh(in);
      part.axis = vec(axis);
      part.normal = vec(normal);
      if (!center.empty()) part.center = vec(center);
      mesh.V = apps::rotate_part(mesh.V, part);
    }
    return finish(mesh, out, stats_path, allow_inverted);
  });
}
