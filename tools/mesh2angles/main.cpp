// SPDX-License-Identifier: GPL-3.0-or-later
// mesh2angles: a tet mesh (or a closed surface, tetrahedralized) to its angle field.
// See docs/tools/mesh2angles.md.
#include "common/field_report.hpp"

#include <dihedra/angles/tetrahedralize.hpp>  // options only; the code is linked when DIHEDRA_WITH_TETGEN
#include <dihedra/format/polycube_labels.hpp>  // polycube label side files (--labels)
#include <dihedra/core/errors.hpp>
#include <dihedra/core/file_io.hpp>
#include <dihedra/format/mesh_io.hpp>

namespace {
struct Input {
  std::string path = "-", format = "mesh", tet_mesh_out, labels;
  std::string group_labels = "auto";  ///< OBJ groups named +X ... as labels: auto, yes, no
  std::string flags_sign = "normal";  ///< .flags: sign from the outward normal, or as in the file
};
using Labels = std::vector<dihedra::format::FaceLabel>;

// Labels of the input triangles carried to the boundary faces of the tet mesh: TetGen -Y keeps
// every input triangle whole (face_refs maps each boundary face to its input triangle).
Labels follow_surface(const std::vector<int>& per_triangle, const dihedra::TetMesh& mesh, const std::string& what) {
  Labels out;
  for (Eigen::Index f = 0; f < mesh.F.rows(); ++f) {
    const int ref = mesh.face_refs.at(static_cast<std::size_t>(f));
    if (ref < 0)
      throw dihedra::InvalidInput(what + ": TetGen split an input triangle, so labels cannot follow (drop --no-preserve-surface)");
    out.push_back({mesh.F(f, 0), mesh.F(f, 1), mesh.F(f, 2), per_triangle[static_cast<std::size_t>(ref)]});
  }
  return out;
}

// OBJ groups whose names are axis names (+X ..., formats/POLYCUBE_LABELS.md spellings) as one
// label per input triangle; empty when they are not to be used. With "yes" a surface without
// groups, or a group (or faces before any group) without an axis name, is an error.
std::vector<int> group_labels(const Input& in, const dihedra::TriangleMesh& surface) {
  const bool asked = in.group_labels == "yes";
  if (in.group_labels == "no" || (!in.labels.empty() && !asked)) return {};
  if (!in.labels.empty()) throw dihedra::InvalidInput("give --labels or --group-labels yes, not both");
  if (surface.labels.empty()) {
    if (asked) throw dihedra::InvalidInput(in.path + ": --group-labels yes: the surface has no OBJ groups (g/o)");
    return {};
  }
  std::vector<int> axis_of_group;
  for (const auto& name : surface.label_names) {
    const int l = dihedra::format::parse_axis_label(name);
    if (l < 0 && !asked) return {};  // automatic: only when every group is an axis
    if (l < 0 && name.empty())
      throw dihedra::InvalidInput(in.path + ": --group-labels yes: faces before the first g/o group have no axis name");
    if (l < 0)
      throw dihedra::InvalidInput(fmt::format("{}: --group-labels yes: OBJ group '{}' is not an axis name (expected +X -X +Y "
                                              "-Y +Z -Z or 0..5)", in.path, name));
    axis_of_group.push_back(l);
  }
  std::vector<int> out;
  for (const int g : surface.labels) out.push_back(axis_of_group.at(static_cast<std::size_t>(g)));
  return out;
}

bool is_flags_path(const std::string& path) { return path.size() > 6 && path.compare(path.size() - 6, 6, ".flags") == 0; }

// Per-tet facet flags (.flags) of a tet mesh; the sign from the outward normal unless --flags-sign file.
Labels facet_flags(const Input& in, const dihedra::TetMesh& mesh) {
  Labels out = dihedra::format::read_facet_flags(in.labels, mesh.V, mesh.T);
  if (in.flags_sign == "normal") {
    const int changed = dihedra::format::take_signs_from_normals(mesh.V, out);
    dihedra::cli::note("{}: {} flagged facets; axis from the file, sign from the outward normal: {} signs changed "
                       "(--flags-sign file keeps them)", in.labels, out.size(), changed);
  }
  return out;
}

// Polycube labels (--labels) as PLAB. For a surface, bare lines label its triangles in order and
// explicit lines name them by vertex id; TetGen -Y keeps both (the input vertices come first).
// For a tet mesh, the boundary faces, or per-tet facet flags (.flags).
Labels polycube_labels(const Input& in, const dihedra::TetMesh& mesh, const dihedra::TriangleMesh* surface) {
  namespace format = dihedra::format;
  if (is_flags_path(in.labels)) {
    if (surface) throw dihedra::InvalidInput(in.labels + ": .flags label the facets of a tet mesh, not a surface");
    return facet_flags(in, mesh);
  }
  const format::LabelFile file = format::read_label_file(in.labels);
  if (!surface || !file.triangles.empty()) return format::labels_for_boundary(file, mesh.T, in.labels);
  if (static_cast<Eigen::Index>(file.labels.size()) != surface->F.rows())
    throw dihedra::InvalidInput(fmt::format("{}: {} labels for the {} triangles of {}", in.labels, file.labels.size(),
                                            surface->F.rows(), in.path));
  return follow_surface(file.labels, mesh, in.labels);
}

dihedra::TetMesh load(const Input& in, [[maybe_unused]] const dihedra::angles::TetrahedralizeOptions& tetgen,
                      std::vector<dihedra::format::FaceLabel>& labels) {
  namespace fmt_ = dihedra::format;
  if (fmt_::is_surface_path(in.path)) {
#ifdef DIHEDRA_WITH_TETGEN
    const dihedra::TriangleMesh surface = fmt_::read_surface(in.path);
    const std::vector<int> groups = group_labels(in, surface);
    dihedra::TetMesh mesh = dihedra::cli::on_input(in.path, [&] { return dihedra::angles::tetrahedralize(surface, tetgen); });
    if (!in.labels.empty()) labels = polycube_labels(in, mesh, &surface);
    if (!groups.empty()) {
      labels = follow_surface(groups, mesh, in.path);
      dihedra::cli::note("polycube labels from the {} OBJ groups of {} (--group-labels no ignores them)",
                         surface.label_names.size(), in.path);
    }
    dihedra::cli::note("tetrahedralized {} with TetGen -{}: {} tets", in.path, dihedra::angles::tetgen_switches(tetgen), mesh.T.rows());
    if (!in.tet_mesh_out.empty()) fmt_::write_tet_mesh(in.tet_mesh_out, mesh);
    return mesh;
#else
    throw dihedra::InvalidInput(in.path + ": surface input needs TetGen; this build has DIHEDRA_WITH_TETGEN=OFF");
#endif
  }
  if (in.group_labels == "yes") throw dihedra::InvalidInput(in.path + ": --group-labels yes needs an .obj surface");
  if (in.path != "-") {
    dihedra::TetMesh mesh = fmt_::read_tet_mesh(in.path);
    if (!in.labels.empty()) labels = polycube_labels(in, mesh, nullptr);
    return mesh;
  }
  if (!in.labels.empty()) throw dihedra::InvalidInput("--labels needs a mesh or surface file, not stdin");
  dihedra::InputFile file(in.path);
  return fmt_::read_tet_mesh(file.stream(), fmt_::tet_format_of("stdin." + in.format), file.display_name());
}
} // namespace

int main(int argc, char** argv) {
  namespace cli = dihedra::cli;
  cli::set_program("mesh2angles");
  Input in;
  std::string out = "-", stats_path, orient = "auto";
  dihedra::angles::TetrahedralizeOptions tetgen;
  CLI::App app{"mesh2angles: turn a tetrahedral mesh (.mesh .msh .vtk .node/.ele) or a closed triangle surface\n"
               "(.obj .off .stl, tetrahedralized with TetGen) into a dihedral-angle field (.daf), keeping the\n"
               "source positions. Prints counts, topology, angle range, inverted tets and the residual of\n"
               "every constraint family on stderr."};
  app.add_option("input", in.path, "mesh or surface; '-' reads a tet mesh from stdin (see --input-format)");
  app.add_option("-o,--output", out, "angle field to write (.daf); '-' writes stdout")->capture_default_str();
  app.add_option("--orient", orient, "auto: when most tets have negative volume (the other orientation convention), swap two vertices of every tet; keep: as read")
      ->check(CLI::IsMember({"auto", "keep"}))->capture_default_str();
  app.add_option("--stats", stats_path, "write a JSON summary of the mesh and field to this file");
  app.add_option("--input-format", in.format, "format of a mesh read from stdin")->check(CLI::IsMember({"mesh", "msh", "vtk"}))->capture_default_str();
  app.add_option("--quality", tetgen.radius_edge_ratio, "TetGen radius-edge ratio bound (-q); 0 turns it off")->capture_default_str();
  app.add_option("--min-dihedral", tetgen.min_dihedral_deg, "TetGen minimum dihedral angle in degrees (-q.../DEG)");
  app.add_option("--max-volume", tetgen.max_volume, "TetGen maximum tet volume (-a)");
  app.add_flag("!--no-preserve-surface", tetgen.preserve_surface, "let TetGen split surface triangles (no -Y)");
  app.add_option("--tetgen-switches", tetgen.extra_switches, "extra TetGen switches, appended verbatim (expert)");
  tetgen.time_limit_seconds = 600;
  app.add_option("--tetgen-time-limit", tetgen.time_limit_seconds, "stop TetGen after this many seconds (0 = no limit)")->capture_default_str();
  app.add_option("--labels", in.labels, "polycube axis labels, one per input triangle, or per-tet facet flags of a tet mesh "
                                        "(FILE.flags) (formats/POLYCUBE_LABELS.md), stored as PLAB");
  app.add_option("--group-labels", in.group_labels, "OBJ groups named +X -X +Y -Y +Z -Z (or 0..5) as polycube labels: auto "
                                                    "(when every group has an axis name and --labels is not given), yes "
                                                    "(every group must), no")
      ->check(CLI::IsMember({"auto", "yes", "no"}))->capture_default_str();
  app.add_option("--flags-sign", in.flags_sign, "sign of .flags labels: normal (the axis from the file, the sign from the "
                                                "facet's outward normal), file (as written)")
      ->check(CLI::IsMember({"normal", "file"}))->capture_default_str();
  app.add_option("--tet-mesh", in.tet_mesh_out, "also write the tetrahedralized mesh to this file (any mesh format)");
  return cli::run(app, argc, argv, [&] {
    const cli::Stopwatch clock;
    std::vector<dihedra::format::FaceLabel> labels;
    dihedra::TetMesh mesh = load(in, tetgen, labels);
    if (orient == "auto" && dihedra::orient_majority_positive(mesh.V, mesh.T))
      cli::note("most tets of {} have negative volume: every tet reoriented (last two vertices swapped; --orient keep to not)", in.path);
    dihedra::format::AngleField field = dihedra::angles::angle_field_of(mesh);
    field.face_labels = std::move(labels);  // polycube labels (--labels, OBJ groups): PLAB
    const auto summary = dihedra::angles::summarize(field);
    cli::print_summary(summary);
    field.provenance.push_back(cli::invocation(argc, argv));
    dihedra::format::write_angle_field(out, field);
    cli::Stats stats;
    stats.set("stage", "mesh2angles");
    stats.set("input", in.path);
    stats.set("polycube_labels", static_cast<int>(field.face_labels.size()));
    cli::add_summary(stats, summary);
    stats.set("seconds", clock.seconds());
    stats.write(stats_path);
    cli::note("wrote {} angles in {:.2f} s", 6 * field.tets.rows(), clock.seconds());
    return cli::ok;
  });
}
