// SPDX-License-Identifier: GPL-3.0-or-later
// angles-edit: edits of an angle field, one subcommand each. See docs/tools/angles-edit.md.
#include "common/field_report.hpp"

#include <dihedra/apps/edit.hpp>
#include <dihedra/apps/interpolate.hpp>
#include <dihedra/apps/optimize.hpp>
#include <dihedra/apps/polycube.hpp>
#include <dihedra/format/angle_field.hpp>
#include <dihedra/format/prescription_text.hpp>

#include <numbers>

namespace {
namespace cli = dihedra::cli;
namespace format = dihedra::format;

// Options every field-to-field subcommand has: input, output.
struct Io { std::string in = "-", out = "-"; };
void add_io(CLI::App* sub, Io& io) {
  sub->add_option("input", io.in, "angle field (.daf); '-' reads stdin")->capture_default_str();
  sub->add_option("-o,--output", io.out, "angle field to write; '-' writes stdout")->capture_default_str();
}
int edit(const Io& io, int argc, char** argv, const std::function<void(format::AngleField&)>& change) {
  format::AngleField field = format::read_angle_field(io.in);
  change(field);
  field.provenance.push_back(cli::invocation(argc, argv));
  format::write_angle_field(io.out, field);
  return cli::ok;
}

// interpolate: poses -> one field (Sec. 5.2).
struct Interpolation {
  std::vector<std::string> poses;
  std::vector<double> weights;
  double t = -1;
  std::string positions = "nearest";
  std::string theta_b;
};
int interpolate(const Interpolation& in, const std::string& out, int argc, char** argv) {
  namespace apps = dihedra::apps;
  std::vector<format::AngleField> fields;
  for (const auto& path : in.poses) fields.push_back(format::read_angle_field(path));
  const std::vector<double> w = in.t >= 0 ? apps::two_pose_weights(in.t) : in.weights;
  apps::InterpolateOptions opt;
  opt.positions = in.positions == "none" ? apps::CarryPositions::none : apps::CarryPositions::nearest;
  opt.auto_theta_bound = in.theta_b == "auto";
  if (!in.theta_b.empty() && !opt.auto_theta_bound) opt.theta_bound = std::stod(in.theta_b);
  apps::InterpolateReport rep;
  format::AngleField field = apps::interpolate(fields, w, in.poses, opt, &rep);
  if (rep.similarity)
    cli::note("interpolate: similarity recorded (global rotation {:.2f} deg from {})", rep.rotation_degrees, in.poses[0]);
  else
    cli::warn("not every pose has source positions: no similarity recorded, angles2mesh will use a canonical frame");
  if (rep.theta_bound) cli::note("interpolate: angle bound theta_b {:.6g} recorded (BNDS)", *rep.theta_bound);
  if (rep.carried_pose >= 0) cli::note("interpolate: carries the positions of {} for flattening", in.poses[rep.carried_pose]);
  field.provenance.push_back(cli::invocation(argc, argv));
  format::write_angle_field(out, field);
  return cli::ok;
}
// polycube: labels -> splits and boundary prescriptions (Sec. 5.1).
int polycube(const Io& io, const std::string& labels_path, const std::string& write_labels, const std::string& stats_path,
             const dihedra::apps::PolycubeOptions& opt, int argc, char** argv) {
  namespace apps = dihedra::apps;
  const cli::Stopwatch clock;
  format::AngleField field = format::read_angle_field(io.in);
  std::vector<format::FaceLabel> labels;
  if (!labels_path.empty()) labels = format::labels_for_boundary(format::read_label_file(labels_path), field.tets, labels_path);
  const apps::PolycubeReport r = cli::on_input(io.in, [&] { return apps::prepare_polycube(field, labels, opt); });
  cli::note("polycube: labels {} ({} boundary triangles, {} relabelled by the cleanup{}), {} patches", r.label_source,
            r.n_boundary_faces, r.n_relabelled,
            r.n_label_tries > 1 ? fmt::format("; {} frames and smoothing weights tried", r.n_label_tries) : "", r.n_patches);
  cli::note("polycube: splits {} flat tet, {} face on a line, {} corner edge, {} patch chord, {} edge sum: {} vertices, {} tets added",
            r.n_split_flat_tet, r.n_split_line_face, r.n_split_corner_edge, r.n_split_patch_chord, r.n_split_edge_sum,
            r.n_vertices_added, r.n_tets_added);
  cli::note("polycube: boundary edges {} flat (pi), {} convex (pi/2), {} concave (3pi/2); theta_b {:.4f} rad", r.n_flat_edges,
            r.n_convex_edges, r.n_concave_edges, r.theta_bound);
  if (!r.cube_fallback_reason.empty())
    cli::note("polycube: {}: cube labels instead, with a {}-step labelled deformation, its angles as targets and turn "
              "conflicts absorbed (--no-cube-fallback keeps them)", r.cube_fallback_reason, apps::kFallbackDeformationSteps);
  const bool cube = r.label_source == "cube";
  if (cube)
    cli::note("polycube: cube labels on a conformal sphere ({} flow steps, radius spread {:.3g}, {} triangles folded); "
              "the field turned into the labels' frame", r.sphere_iterations, r.sphere_radius_spread, r.sphere_folded);
  if (r.sphere_folded)
    cli::warn("polycube: the sphere map still folds {} boundary triangles after untangling them: the cube labels "
              "are cleaned up there and may not be a cube's", r.sphere_folded);
  if (opt.free_deformation_iterations > 0 && !opt.cube_labels)
    cli::note("polycube: labels and convexity {}", r.free_deformation_iterations > 0
        ? fmt::format("from a locally injective deformation towards some polycube ({} Newton steps, no labels)", r.free_deformation_iterations)
        : std::string("from the source (the free-axis deformation made no step)"));
  if (opt.deformation_iterations > 0 || cube || r.free_deformation_iterations > 0)
    cli::note("polycube: start of flattening (VPOS): {}", (r.deformation_iterations > 0 && r.deformation_inverted == 0) || r.free_deformation_iterations > 0
        ? fmt::format("a locally injective deformation towards the polycube ({} + {} Newton steps, patches within {:.2g} of the "
                      "diagonal from a plane)", r.free_deformation_iterations, r.deformation_iterations, r.deformation_gap)
        : std::string("the source (the deformation made no step)"));
  if (r.start_snapped)
    cli::note("polycube: VPOS snapped onto its patch planes (boundary moved by {:.2g} of the diagonal, {} tets inverted by the "
              "snap, {} vertices moved to mend them; largest edge-sum violation {:.2g} -> {:.2g} rad)", r.snap_move,
              r.snap_inverted, r.snap_repair_moved, r.snap_violation_before, r.snap_violation_after);
  else if (opt.snap_start && r.deformation_iterations > 0 && r.deformation_inverted == 0)
    cli::note("polycube: VPOS left off its patch planes ({})", r.n_turn_conflicts ? "it has turn conflicts"
                                                                              : "the snap would invert tets or miss the prescriptions");
  if (opt.deformed_angles || cube)
    cli::note("polycube: target angles (DIHA): {}", r.deformed_angles ? "those of the deformed start (VPOS)"
                                                                      : "the source's (no deformation made VPOS)");
  if (r.n_absorb_passes)
    cli::note("polycube: {} more set-up pass{} after absorbing the turn conflicts of VPOS", r.n_absorb_passes,
              r.n_absorb_passes > 1 ? "es" : "");
  if (r.n_invalid_patches) cli::warn("polycube: {} patches cannot be axis-aligned polygons (turning number): flattening will not meet every constraint", r.n_invalid_patches);
  if (r.n_height_conflicts)
    cli::warn("polycube: {} patches have plane heights that no polycube orders (their sides order the heights in a cycle): flattening will not meet every constraint",
              r.n_height_conflicts);
  if (r.n_turn_conflicts)
    cli::warn("polycube: {} patch-boundary edges turn against their prescribed convexity in VPOS, the start of flattening: "
              "flattening has to fold them over and may not converge (edit the labels near them)", r.n_turn_conflicts);
  if (r.n_unresolved) cli::warn("polycube: {} tets or faces are forced to degenerate and no split fixes them (edit the labels)", r.n_unresolved);
  const std::string injectivity = r.injectivity_guaranteed ? "guaranteed when flattening converges"
      : fmt::format("not guaranteed (genus {} boundary: reconstruction absorbs the errors, Sec. 6)", r.genus);
  if (!r.injectivity_guaranteed) cli::warn("polycube: local injectivity {}", injectivity);
  field.provenance.push_back(cli::invocation(argc, argv));
  field.provenance.push_back(fmt::format("polycube: genus {}, local injectivity {}", r.genus, injectivity));
  if (!write_labels.empty()) format::write_label_file(write_labels, field.face_labels);
  format::write_angle_field(io.out, field);
  cli::Stats st;
  using V = cli::Stats::Value;
  st.set("stage", "angles-edit polycube");
  st.set("labels.source", r.label_source);
  st.set("labels.boundary_faces", r.n_boundary_faces);
  st.set("labels.relabelled", r.n_relabelled);
  st.set("labels.tries", r.n_label_tries);
  if (!r.cube_fallback_reason.empty()) st.set("labels.cube_fallback", r.cube_fallback_reason);
  if (cube) {
    st.set("labels.sphere.steps", r.sphere_iterations);
    st.set("labels.sphere.radius_spread", V{r.sphere_radius_spread});
    st.set("labels.sphere.folded", r.sphere_folded);
  }
  st.set("labels.patches", r.n_patches);
  st.set("labels.invalid_patches", r.n_invalid_patches);
  st.set("labels.height_conflicts", r.n_height_conflicts);
  st.set("splits.flat_tet", r.n_split_flat_tet);
  st.set("splits.line_face", r.n_split_line_face);
  st.set("splits.corner_edge", r.n_split_corner_edge);
  st.set("splits.patch_chord", r.n_split_patch_chord);
  st.set("splits.edge_sum", r.n_split_edge_sum);
  st.set("splits.unresolved", r.n_unresolved);
  st.set("vertices_added", r.n_vertices_added);
  st.set("tets_added", r.n_tets_added);
  st.set("tets", V{static_cast<long long>(field.tets.rows())});
  st.set("edges.flat", r.n_flat_edges);
  st.set("edges.convex", r.n_convex_edges);
  st.set("edges.concave", r.n_concave_edges);
  st.set("edges.turn_conflicts", r.n_turn_conflicts);
  st.set("labels.absorb_passes", r.n_absorb_passes);
  st.set("theta_b", V{r.theta_bound});
  st.set("deformation.free_steps", r.free_deformation_iterations);
  st.set("deformation.steps", r.deformation_iterations);
  st.set("deformation.plane_gap", V{r.deformation_gap});
  st.set("deformation.target_angles", r.deformed_angles ? "deformed" : "source");
  st.set("deformation.snapped", V{r.start_snapped});
  st.set("deformation.snap_move", V{r.snap_move});
  st.set("deformation.snap_inverted", r.snap_inverted);
  st.set("deformation.snap_repair_moved", r.snap_repair_moved);
  st.set("deformation.violation_before_snap", V{r.snap_violation_before});
  st.set("deformation.violation_after_snap", V{r.snap_violation_after});
  st.set("genus", r.genus);
  st.set("local_injectivity", injectivity);
  st.set("seconds", V{clock.seconds()});
  st.write(stats_path);
  return cli::ok;
}
} // namespace

int main(int argc, char** argv) {
  cli::set_program("angles-edit");
  CLI::App app{"angles-edit: edit a dihedral-angle field (.daf); every subcommand reads stdin and writes stdout by default"};
  app.require_subcommand(1);
  Io io;
  double degrees = 1.0;
  std::uint64_t seed = 1;
  std::string stats_path;
  auto* jitter = app.add_subcommand("jitter", "add seeded Gaussian noise to every angle (Figures 1-2)");
  add_io(jitter, io);
  jitter->add_option("--degrees", degrees, "standard deviation of the noise, degrees")->check(cli::Finite & CLI::NonNegativeNumber)->capture_default_str();
  jitter->add_option("--seed", seed, "random seed; the same seed gives the same field")->capture_default_str();
  auto* regular = app.add_subcommand("regular", "every angle to acos(1/3), source positions dropped (connectivity shapes, Sec. 5.3)");
  add_io(regular, io);
  auto* optimize = app.add_subcommand("optimize", "mesh optimization set-up (Sec. 5.4): regular angles, boundary kept by edge-sum and corner prescriptions, boundary vertices fixed");
  add_io(optimize, io);
  double optimize_theta_b = 0.2;
  optimize->add_option("--theta-b", optimize_theta_b, "angle bound theta_b (radians) of the tets that can move, lowered where the boundary needs it "
                       "(Table 2: 0.15-0.2; Table 1's worst results, 14-16 deg, need about 0.25-0.3)")
      ->check(CLI::Range(1e-6, 0.785))->capture_default_str();
  double optimize_max_angle = 0;
  optimize->add_option("--max-angle", optimize_max_angle, "largest dihedral angle (degrees) of the tets that can move, raised where the "
                       "boundary needs it; 0: 180 - theta_b. Table 1's extremes (17 / 146 deg): --theta-b 0.3 --max-angle 145.6")
      ->check(cli::MaxAngleDegrees)->capture_default_str();
  Interpolation interp;
  auto* interpolate = app.add_subcommand("interpolate", "linear interpolation of the angles of poses sharing connectivity (Sec. 5.2)");
  interpolate->add_option("poses", interp.poses, "angle fields of the poses (.daf), at least one")->required();
  interpolate->add_option("-o,--output", io.out, "angle field to write; '-' writes stdout")->capture_default_str();
  auto* weights = interpolate->add_option("--weights", interp.weights, "one weight per pose, >= 0, summing to 1 (w0,w1,...)")->delimiter(',');
  interpolate->add_option("--t", interp.t, "two poses: weights 1-t, t")->check(cli::Finite & CLI::Range(0.0, 1.0))->excludes(weights);
  interpolate->add_option("--positions", interp.positions, "source positions to carry: nearest (pose of largest weight) or none")
      ->check(CLI::IsMember({"nearest", "none"}))->capture_default_str();
  interpolate->add_option("--theta-b", interp.theta_b, "record the flattening bound theta_b (radians), or 'auto': min(0.1, half the poses' smallest angle)")
      ->check(CLI::IsMember({"auto"}) | (cli::Finite & CLI::Range(0.0, 0.785)));
  std::string edges_path, corners_path, unit = "rad";
  auto* prescribe = app.add_subcommand("prescribe", "add edge-sum and corner-angle prescriptions from text files (formats/PRESCRIPTIONS.md)");
  add_io(prescribe, io);
  prescribe->add_option("--edges", edges_path, "edge sums: one 'i j value' line per edge");
  prescribe->add_option("--corners", corners_path, "corner angles: one 'a b c value' line per corner (at a of triangle a b c)");
  prescribe->add_option("--unit", unit, "unit of the values: rad or deg")->check(CLI::IsMember({"rad", "deg"}))->capture_default_str();
  // Checked during parsing, so a missing choice is a usage error (exit 2) like any other.
  interpolate->callback([&] {
    if (interp.t < 0 && interp.weights.empty()) throw CLI::ValidationError("interpolate: give --weights w0,w1,... or --t w");
  });
  prescribe->callback([&] {
    if (edges_path.empty() && corners_path.empty()) throw CLI::ValidationError("prescribe: give --edges FILE and/or --corners FILE");
  });
  std::string labels_path, write_labels_path;
  dihedra::apps::PolycubeOptions pc;
  bool no_cube_fallback = false, no_snap_start = false;  // a bool target: CLI11 refuses --flag=x cleanly
  auto* polycube = app.add_subcommand("polycube", "polycube map set-up (Sec. 5.1): axis labels, edge splits, flat/convex/concave boundary edge sums, theta_b");
  add_io(polycube, io);
  polycube->add_option("--labels", labels_path, "label side file (formats/POLYCUBE_LABELS.md) [the field's PLAB, else automatic]");
  polycube->add_option("--write-labels", write_labels_path, "write the labels used (after cleanup and splits) to this file");
  polycube->add_option("--theta-b", pc.theta_bound, "angle bound theta_b (radians), lowered when an edge sum needs it [0.1, "
                                                    "and at most half the smallest source angle]")
      ->check(cli::Finite & CLI::Range(0.0, 0.785))
      ->each([&](const std::string&) { pc.bound_below_source = false; });
  polycube->add_option("--min-patch", pc.min_patch_fraction, "automatic labels: merge patches below this fraction of the boundary")
      ->check(cli::Finite & CLI::Range(0.0, 0.5))->capture_default_str();
  polycube->add_option("--deformation-steps", pc.deformation_iterations,
                       "Newton steps of the locally injective deformation towards the polycube that becomes VPOS, the start "
                       "of angles-flatten; 0 keeps the source positions")
      ->check(CLI::Range(0, 100000))
      ->capture_default_str();
  polycube->add_option("--free-deformation-steps", pc.free_deformation_iterations,
                       "automatic labels: Newton steps of a locally injective deformation towards some polycube, without labels "
                       "(L1 energy of the boundary normals), before labelling; the labels are its nearest axes, the convexity "
                       "of patch boundaries is read from it, and it starts angles-flatten; 0 labels the source")
      ->check(CLI::Range(0, 100000))
      ->capture_default_str();
  polycube->add_flag("--deformed-angles", pc.deformed_angles,
                     "with a deformation: flatten towards the angles of the deformed start (VPOS) instead of the source's, "
                     "so that features stay aligned as the deformation left them");
  polycube->add_flag("--absorb-turn-conflicts", pc.absorb_turn_conflicts,
                     "automatic labels: where a patch-boundary edge turns against its chain's convexity, one of its faces joins "
                     "the other's patch (no polycube switches convexity between two patches without a third)");
  polycube->add_flag("--cube-labels", pc.cube_labels,
                     "automatic labels: a cube's six patches instead of the nearest axes (the surface mapped conformally onto "
                     "the sphere, each triangle labelled by the cube face in whose cone it lies there): the coarsest polycube, "
                     "valid for any genus-0 surface, where the nearest-axis labels have turn conflicts");
  polycube->add_flag("--no-cube-fallback", no_cube_fallback,
                     "automatic labels on a genus-0 boundary: keep the nearest axes even when they leave invalid patches, "
                     "height conflicts or turn conflicts (by default the set-up is then made again with --cube-labels "
                     "--deformation-steps 300 --deformed-angles --absorb-turn-conflicts)");
  polycube->add_flag("--no-snap-start", no_snap_start,
                     "with a deformation: keep VPOS as the deformation left it instead of putting its patches on their "
                     "planes (the interior moved along, inverted tets mended; kept only when nothing inverts and the "
                     "prescriptions come closer)");
  polycube->add_flag("--cleanup", pc.cleanup_given_labels, "clean up given labels too (automatic labels always are)");
  polycube->add_option("--stats", stats_path, "write a JSON summary (labels, splits, genus, seconds)");
  auto* info = app.add_subcommand("info", "print the sections, counts, topology and constraint residuals of a field");
  info->add_option("input", io.in, "angle field (.daf); '-' reads stdin")->capture_default_str();
  info->add_option("--stats", stats_path, "also write the summary as JSON to this file");
  return cli::run(app, argc, argv, [&] {
    if (*jitter) return edit(io, argc, argv, [&](format::AngleField& f) { dihedra::apps::jitter(f, degrees, seed); });
    if (*regular) return edit(io, argc, argv, [](format::AngleField& f) { dihedra::apps::make_regular(f); });
    if (*optimize)
      return edit(io, argc, argv, [&](format::AngleField& f) {
        const auto r = dihedra::apps::prepare_optimization(f, optimize_theta_b, optimize_max_angle * std::numbers::pi / 180);
        cli::note("optimize: {} boundary edge sums, {} boundary corners prescribed, {} boundary vertices fixed, theta_b {:.4f} rad, "
                  "max angle {:.2f} deg", r.n_boundary_edges, r.n_boundary_corners, r.n_fixed_vertices, r.theta_bound,
                  r.max_angle * 180 / std::numbers::pi);
        if (r.n_fixed_tets > 0)
          cli::note("optimize: {} tets have four fixed vertices: their shape is kept ({} more corners prescribed, no theta_b)",
                    r.n_fixed_tets, r.n_fixed_tet_corners);
        if (r.n_wound_edges > 0)
          cli::warn("optimize: around {} edges the fixed tets turn more than once: the result winds twice there "
                    "(no inverted tet, but not injective)", r.n_wound_edges);
      });
    if (*interpolate) return ::interpolate(interp, io.out, argc, argv);
    pc.cube_fallback = !no_cube_fallback;
    pc.snap_start = !no_snap_start;
    if (*polycube) return ::polycube(io, labels_path, write_labels_path, stats_path, pc, argc, argv);
    if (*prescribe) {
      const auto u = unit == "deg" ? format::AngleUnit::degrees : format::AngleUnit::radians;
      const auto edges = edges_path.empty() ? std::vector<format::EdgeSum>{} : format::read_edge_prescriptions(edges_path, u);
      const auto corners = corners_path.empty() ? std::vector<format::CornerAngle>{} : format::read_corner_prescriptions(corners_path, u);
      return edit(io, argc, argv, [&](format::AngleField& f) {
        const auto e = dihedra::apps::prescribe(f, edges, {}, edges_path);
        const auto c = dihedra::apps::prescribe(f, {}, corners, corners_path);
        cli::note("prescribe: {} edge sums added, {} replaced; {} corners added, {} replaced", e.edges_added, e.edges_replaced,
                  c.corners_added, c.corners_replaced);
      });
    }
    const format::AngleField field = format::read_angle_field(io.in);
    const auto summary = dihedra::angles::summarize(field);
    for (const auto& line : cli::section_lines(field)) fmt::print("{}\n", line);
    for (const auto& line : cli::summary_lines(summary)) fmt::print("{}\n", line);
    cli::Stats stats;
    stats.set("stage", "angles-edit info");
    stats.set("input", io.in);
    cli::add_summary(stats, summary);
    stats.write(stats_path);
    return cli::ok;
  });
}
