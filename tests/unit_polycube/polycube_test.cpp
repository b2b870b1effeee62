// SPDX-License-Identifier: GPL-3.0-or-later
// The polycube pipeline of Sec. 5.1 in process: angles-edit polycube | angles-flatten |
// angles2mesh. A ball must come out a cube: zero inverted tets, every labelled boundary normal
// within 1 degree of its axis, reconstructed angles equal to the flattened ones.
#include "test_support.hpp"

#include <dihedra/angles/dihedral.hpp>
#include <dihedra/angles/summary.hpp>
#include <dihedra/angles/topology.hpp>
#include <dihedra/apps/generate.hpp>
#include <dihedra/apps/interpolate.hpp>  // prescribe
#include <dihedra/apps/polycube.hpp>
#include <dihedra/core/errors.hpp>
#include <dihedra/core/local_edges.hpp>
#include <dihedra/flatten/flatten.hpp>
#include <dihedra/format/mesh_io.hpp>
#include <dihedra/format/polycube_labels.hpp>
#include <dihedra/reconstruct/reconstruct.hpp>
#include "polycube_checks.hpp"  // modules/apps/src
#include "polycube_deformation.hpp"
#include "polycube_snap.hpp"
#include "polycube_sphere.hpp"
#ifdef DIHEDRA_WITH_TETGEN
#include <dihedra/angles/tetrahedralize.hpp>
#endif

#include <Eigen/Geometry>
#include <doctest/doctest.h>
#include <fmt/core.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <optional>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <map>
#include <numeric>
#include <numbers>
#include <set>

using namespace dihedra;

namespace {
constexpr double kPi = std::numbers::pi;

struct Outcome {
  apps::PolycubeReport prep;
  bool converged = false;
  int inverted = 0;
  apps::NormalDeviation deviation;
  double max_angle_diff_deg = 0;  ///< flattened vs reconstructed
  double rms_change = 0;          ///< flattening's rms change of the prepared angles, radians
  int n_tets = 0;
  std::vector<format::FaceLabel> labels;  ///< of the prepared (split) field
};

Outcome polycube(format::AngleField field, const std::vector<format::FaceLabel>& labels = {},
                 const apps::PolycubeOptions& options = {}) {
  Outcome o;
  o.prep = apps::prepare_polycube(field, labels, options);
  flatten::Options fo;
  fo.immersion = reconstruct::positions_for_flattening;
  const flatten::Report fr = flatten::flatten(field, fo);
  o.converged = fr.converged;
  o.rms_change = fr.rms_change;
  const auto rec = reconstruct::reconstruct(field);
  o.inverted = angles::tet_quality(rec.V, field.tets).n_inverted;
  o.deviation = apps::normal_deviation(rec.V, field.tets, field.face_labels);
  o.max_angle_diff_deg = rec.report.max_angle_error_deg;
  o.n_tets = static_cast<int>(field.tets.rows());
  o.labels = field.face_labels;
  return o;
}

void check_cube(const Outcome& o, const char* name) {
  INFO(name << ": tets " << o.n_tets << ", patches " << o.prep.n_patches << ", inverted " << o.inverted
            << ", normal deviation max " << o.deviation.max_deg << " mean " << o.deviation.mean_deg
            << " deg, flat vs reconstructed " << o.max_angle_diff_deg << " deg");
  CHECK(o.prep.n_invalid_patches == 0);
  CHECK(o.prep.n_height_conflicts == 0);
  CHECK(o.converged);
  CHECK(o.inverted == 0);
  CHECK(o.deviation.n_faces >= o.prep.n_boundary_faces);  // every boundary face (splits add some)
  CHECK(o.deviation.max_deg < 1.0);
  CHECK(o.max_angle_diff_deg < 1e-3);
}

// The path of `relative` under ../shared/data, or nullopt after saying that the test is skipped.
std::optional<std::string> shared_file(const std::string& relative) {
  const auto shared = test::shared_data();
  if (shared && std::filesystem::exists(*shared + "/" + relative)) return *shared + "/" + relative;
  MESSAGE("skipped: DIHEDRA_SHARED_DATA is unset or has no " << relative);
  return std::nullopt;
}

// The labels of the field's boundary (what --write-labels writes).
std::set<int> labels_used(const format::AngleField& f) {
  std::set<int> s;
  for (const auto& l : f.face_labels) s.insert(l.label);
  return s;
}
} // namespace

TEST_CASE("polycube: a generated ball becomes a cube (automatic labels)") {
  const TetMesh ball = apps::ball_mesh(6);
  format::AngleField field = angles::angle_field_of(ball);
  const Outcome o = polycube(field);
  CHECK(o.prep.label_source == "automatic");
  CHECK(o.prep.cube_fallback_reason.empty());  // the nearest axes are clean: no fallback
  CHECK(o.prep.n_patches == 6);
  CHECK(o.prep.n_convex_edges > 0);
  CHECK(o.prep.n_concave_edges == 0);
  CHECK(o.prep.genus == 0);
  CHECK(o.prep.injectivity_guaranteed);
  check_cube(o, "ball 6");
}

#ifdef DIHEDRA_WITH_TETGEN
TEST_CASE("polycube: the bundled icosphere, tetrahedralized by TetGen, becomes a cube") {
  const char* src = std::getenv("DIHEDRA_SOURCE");
  REQUIRE(src != nullptr);
  const TriangleMesh surface = format::read_surface(std::string(src) + "/data/sphere.off");
  const TetMesh mesh = angles::tetrahedralize(surface);
  format::AngleField field = angles::angle_field_of(mesh);
  const Outcome o = polycube(field);
  CHECK(o.prep.n_patches == 6);
  check_cube(o, "icosphere");
}
#endif

TEST_CASE("polycube: a tet with two boundary faces in one patch is split (Sec. 5.1 corrections)") {
  // A unit cube of 6 tets with a low pyramid on top: the two pyramid tets each have two
  // boundary faces that the +Z patch makes coplanar, and a flat edge (sum pi) in one tet.
  TetMesh m = apps::box_mesh(1, 1, 1, Eigen::Vector3d::Zero(), Eigen::Vector3d::Ones());
  const int apex = static_cast<int>(m.V.rows());
  m.V.conservativeResize(apex + 1, 3);
  m.V.row(apex) << 0.5, 0.5, 1.05;
  const TriIndices F = boundary_faces(m.T);
  std::vector<Eigen::Vector4i> extra;
  for (int f = 0; f < F.rows(); ++f) {
    bool top = true;
    for (int k = 0; k < 3; ++k) top = top && m.V(F(f, k), 2) == 1.0;
    if (top) extra.emplace_back(F(f, 0), F(f, 1), F(f, 2), apex);  // apex on the outward side
  }
  REQUIRE(extra.size() == 2);
  const Eigen::Index n = m.T.rows();
  m.T.conservativeResize(n + 2, 4);
  for (int k = 0; k < 2; ++k) m.T.row(n + k) = extra[k].transpose();
  REQUIRE(angles::tet_quality(m.V, m.T).n_inverted == 0);

  format::AngleField field = angles::angle_field_of(m);
  apps::PolycubeReport rep;
  {
    format::AngleField probe = field;
    rep = apps::prepare_polycube(probe);
    // Every prescribed boundary sum now fits in its tets, and no tet lies in one patch.
    const auto topo = angles::build_topology(probe.tets, static_cast<int>(probe.n_vertices));
    for (const auto& e : probe.edge_sums) {
      const int id = topo.find_edge(e.a, e.b);
      REQUIRE(id >= 0);
      const int tets = topo.wheel_offsets[id + 1] - topo.wheel_offsets[id];
      CHECK(e.value <= tets * (kPi - 2 * *probe.theta_bound));
    }
    CHECK(probe.tets.rows() > m.T.rows());
    CHECK(angles::tet_quality(*probe.positions, probe.tets).n_inverted == 0);
    CHECK(labels_used(probe) == std::set<int>{0, 1, 2, 3, 4, 5});
  }
  CHECK(rep.n_split_flat_tet + rep.n_split_edge_sum >= 1);
  CHECK(rep.n_vertices_added >= 1);
  CHECK(rep.n_unresolved == 0);
  check_cube(polycube(field), "cube with a roof");
}

TEST_CASE("polycube: opposite labels side by side are refused") {
  const TetMesh box = apps::box_mesh(1, 1, 1, Eigen::Vector3d::Zero(), Eigen::Vector3d::Ones());
  format::AngleField field = angles::angle_field_of(box);
  const TriIndices F = boundary_faces(box.T);
  std::vector<format::FaceLabel> labels;
  for (int f = 0; f < F.rows(); ++f) labels.push_back({F(f, 0), F(f, 1), F(f, 2), f == 0 ? 1 : 0});  // +X but one -X
  CHECK_THROWS_AS(apps::prepare_polycube(field, labels), InvalidInput);
  labels.pop_back();  // one boundary triangle unlabelled
  CHECK_THROWS_AS(apps::prepare_polycube(field, labels), InvalidInput);
  format::AngleField no_positions = field;
  no_positions.positions.reset();
  CHECK_THROWS_AS(apps::prepare_polycube(no_positions), InvalidInput);
}

TEST_CASE("polycube label files: both forms parse, errors name the line") {
  const auto bare = format::parse_label_file("# comment\n+X\n-y  # lower case\n\n4\n-Z\n", "l.txt");
  CHECK(bare.labels == std::vector<int>{0, 3, 4, 5});
  const auto explicit_form = format::parse_label_file("0 1 2 +Z\n2 1 3 1\n", "l.txt");
  REQUIRE(explicit_form.triangles.size() == 2);
  CHECK(explicit_form.triangles[1].label == 1);
  CHECK(explicit_form.triangles[1].a == 2);
  const auto message = [](const std::string& text) {
    try {
      (void)format::parse_label_file(text, "l.txt");
    } catch (const FormatError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  CHECK(message("+X\n+W\n") == "l.txt: line 2: unknown label '+W' (expected +X -X +Y -Y +Z -Z or 0..5)");
  CHECK(message("+X\n0 1 2 +X\n").find("line 2: mixes") != std::string::npos);
  CHECK(message("0 1 +X\n").find("line 1: expected a label") != std::string::npos);
  CHECK(message("0 -1 2 +X\n").find("line 1: vertex id -1 is out of range") != std::string::npos);
  CHECK(message("0 x 2 +X\n").find("line 1: vertex id 'x' is not an integer") != std::string::npos);
  CHECK(message("0 2 2 +X\n").find("repeats a vertex") != std::string::npos);
  CHECK(message("6\n").find("unknown label '6'") != std::string::npos);
  CHECK(message("# only a comment\n") == "l.txt: no labels (empty file)");

  // Against a mesh: the count of a bare file, the triangles of an explicit one; round trip.
  const TetMesh box = apps::box_mesh(1, 1, 1, Eigen::Vector3d::Zero(), Eigen::Vector3d::Ones());
  CHECK_THROWS_AS(format::labels_for_boundary(bare, box.T, "l.txt"), InvalidInput);  // 4 labels, 12 faces
  const auto not_boundary = format::parse_label_file("0 7 3 +X\n", "l.txt");  // the main diagonal 0-7 is interior
  CHECK_THROWS_AS(format::labels_for_boundary(not_boundary, box.T, "l.txt"), InvalidInput);
  format::AngleField field = angles::angle_field_of(box);
  (void)apps::prepare_polycube(field);
  const std::string path = test::temp_dir() + "/labels.txt";
  format::write_label_file(path, field.face_labels);
  const auto back = format::labels_for_boundary(format::read_label_file(path), field.tets, path);
  REQUIRE(back.size() == field.face_labels.size());
  for (std::size_t i = 0; i < back.size(); ++i) CHECK(back[i].label == field.face_labels[i].label);
}

TEST_CASE("polycube: normal deviation measures the angle to the axis") {
  const TetMesh box = apps::box_mesh(2, 2, 2, Eigen::Vector3d::Zero(), Eigen::Vector3d::Ones());
  format::AngleField field = angles::angle_field_of(box);
  (void)apps::prepare_polycube(field);
  CHECK(apps::normal_deviation(box.V, box.T, field.face_labels).max_deg < 1e-9);
  // Rotating the box by 10 degrees about z tilts the side faces by 10 degrees, not the top.
  Positions R = box.V;
  const double c = std::cos(10 * kPi / 180), s = std::sin(10 * kPi / 180);
  for (Eigen::Index v = 0; v < R.rows(); ++v) R.row(v) << c * box.V(v, 0) - s * box.V(v, 1), s * box.V(v, 0) + c * box.V(v, 1), box.V(v, 2);
  const auto d = apps::normal_deviation(R, box.T, field.face_labels);
  CHECK(d.max_deg == doctest::Approx(10).epsilon(1e-9));
  CHECK(d.mean_deg == doctest::Approx(10.0 * 4 / 6).epsilon(1e-9));
}

namespace {
/// A generated ball with its automatic labels, VPOS left at the source.
format::AngleField labelled_ball(int cells_across) {
  format::AngleField field = angles::angle_field_of(apps::ball_mesh(cells_across));
  apps::PolycubeOptions o;
  o.deformation_iterations = 0;
  (void)apps::prepare_polycube(field, {}, o);
  return field;
}

/// The largest error of `gradient` against central differences of `energy` at X, over every
/// stride-th vertex, relative to max(1, |entry|).
double worst_gradient_error(const std::function<double(const Eigen::MatrixXd&)>& energy, const Eigen::MatrixXd& X,
                            const Eigen::MatrixXd& gradient, int stride) {
  const double h = 1e-6;
  double worst = 0;
  for (Eigen::Index v = 0; v < X.rows(); v += stride)
    for (int a = 0; a < 3; ++a) {
      Eigen::MatrixXd Xp = X, Xm = X;
      Xp(v, a) += h;
      Xm(v, a) -= h;
      const double fd = (energy(Xp) - energy(Xm)) / (2 * h);
      worst = std::max(worst, std::abs(fd - gradient(v, a)) / std::max(1.0, std::abs(gradient(v, a))));
    }
  return worst;
}
} // namespace

TEST_CASE("polycube deformation: the energy's gradient matches central differences") {
  const format::AngleField field = labelled_ball(3);
  const Positions& V = *field.positions;
  // A smooth displacement small enough to invert no tet, so every term is differentiable.
  Eigen::MatrixXd X = V;
  for (Eigen::Index v = 0; v < X.rows(); ++v)
    X.row(v) += 0.03 * Eigen::RowVector3d(std::sin(3 * V(v, 1)), std::cos(2 * V(v, 2)), std::sin(V(v, 0) + V(v, 1)));
  const double weight = 0.7;
  // The ball's patch-boundary edges turn convex, as prescribed: its side conditions hold. With
  // them prescribed concave instead, every side condition is violated and its term counts.
  std::vector<format::EdgeSum> concave = field.edge_sums;
  int n_concave = 0;
  for (auto& e : concave)
    if (std::abs(e.value - kPi / 2) < 1e-12) e.value = 3 * kPi / 2, ++n_concave;
  REQUIRE(n_concave > 0);
  const auto energy = [&](const std::vector<format::EdgeSum>& sums, const Eigen::MatrixXd& at, Eigen::MatrixXd* g = nullptr) {
    return apps::detail::deformation_energy(V, field.tets, field.face_labels, sums, at, weight, g);
  };
  CHECK(energy(concave, X) > energy(field.edge_sums, X));
  const std::array<const std::vector<format::EdgeSum>*, 2> cases{&field.edge_sums, &concave};
  for (const auto* sums : cases) {
    Eigen::MatrixXd g;
    const double E = energy(*sums, X, &g);
    REQUIRE(std::isfinite(E));
    CHECK(E > 0);
    CHECK(worst_gradient_error([&](const Eigen::MatrixXd& at) { return energy(*sums, at); }, X, g, 7) < 1e-5);
  }
  // At the rest shape the elastic part is 0 and the gradient of a misaligned ball is not.
  Eigen::MatrixXd g0;
  CHECK(apps::detail::deformation_energy(V, field.tets, field.face_labels, field.edge_sums, V, 0.0, &g0) ==
        doctest::Approx(0).epsilon(1e-12));
  CHECK(g0.norm() < 1e-9);
  // An inverted tet makes it infinite.
  Eigen::MatrixXd flipped = V;
  flipped.col(0) *= -1;
  CHECK(std::isinf(apps::detail::deformation_energy(V, field.tets, field.face_labels, field.edge_sums, flipped, weight)));
}

TEST_CASE("polycube deformation: a ball turns its boundary normals towards their axes, inverting no tet") {
  const format::AngleField field = labelled_ball(6);
  const Positions& V = *field.positions;
  const auto before = apps::normal_deviation(V, field.tets, field.face_labels);
  const apps::detail::Deformation d = apps::detail::polycube_deformation(V, V, field.tets, field.face_labels, field.edge_sums, 100);
  const auto after = apps::normal_deviation(d.V, field.tets, field.face_labels);
  INFO("mean normal deviation " << before.mean_deg << " -> " << after.mean_deg << " deg, max " << before.max_deg << " -> "
                                << after.max_deg << ", " << d.iterations << " steps");
  CHECK(d.iterations > 0);
  CHECK(d.n_inverted == 0);
  CHECK(angles::tet_quality(d.V, field.tets).n_inverted == 0);
  CHECK(after.mean_deg < 0.1 * before.mean_deg);
  // Asked to, prepare_polycube starts flattening from it: VPOS is the deformation, the angles the source's.
  format::AngleField prepared = angles::angle_field_of(apps::ball_mesh(6));
  apps::PolycubeOptions o;
  o.deformation_iterations = 100;
  const apps::PolycubeReport r = apps::prepare_polycube(prepared, {}, o);
  CHECK(r.deformation_iterations > 0);
  CHECK(r.deformation_inverted == 0);
  CHECK(r.deformation_gap < 0.05);  // every patch nearly in its plane
  CHECK(apps::normal_deviation(*prepared.positions, prepared.tets, prepared.face_labels).mean_deg < 0.1 * before.mean_deg);
  CHECK((angles::dihedral_angles(*prepared.positions, prepared.tets) - prepared.angles).cwiseAbs().maxCoeff() > 0.1);
}

TEST_CASE("polycube: turn conflicts count the patch-boundary edges that the start turns against their prescription") {
  format::AngleField field = angles::angle_field_of(apps::box_mesh(3, 2, 2, Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(2, 1, 1)));
  const apps::PolycubeReport r = apps::prepare_polycube(field);
  REQUIRE(r.n_convex_edges > 0);
  CHECK(r.n_concave_edges == 0);
  CHECK(r.n_turn_conflicts == 0);  // a box turns convex at every patch boundary, as prescribed
  const angles::Topology topo = angles::build_topology(field.tets, static_cast<int>(field.n_vertices));
  const DihedralAngles start = angles::dihedral_angles(*field.positions, field.tets);
  CHECK(apps::detail::turn_conflicts(start, topo, field.edge_sums) == 0);
  // Prescribed concave instead, every one of them turns the other way; flat and interior edges never count.
  std::vector<format::EdgeSum> concave = field.edge_sums;
  for (auto& e : concave)
    if (std::abs(e.value - kPi / 2) < 1e-12) e.value = 3 * kPi / 2;
  CHECK(apps::detail::turn_conflicts(start, topo, concave) == r.n_convex_edges);
}

namespace {
/// The L-shaped prism [0,2]x[0,1]x[0,1] u [0,1]x[1,2]x[0,1] (box_mesh of [0,2]^2 x [0,1] at
/// 8 x 8 x 2 cells without the quarter x > 1, y > 1). Its edge on the line x = y = 1 is concave.
TetMesh l_prism() {
  return test::tets_with_centroid(apps::box_mesh(8, 8, 2, Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(2, 2, 1)),
                                  [](const Eigen::RowVector3d& c) { return !(c.x() > 1 && c.y() > 1); });
}
} // namespace

TEST_CASE("polycube: each chain between two patches turns as its own geometry does, not as the pair does on the whole") {
  // Labels that make one +X patch of the faces x = 2 and x = 1 (joined by a strip across the
  // top) and one +Y patch of y = 1 and y = 2 (a strip across the bottom): the two patches meet
  // along three chains, convex at x = 2, y = 1 and at x = 1, y = 2, concave at x = y = 1.
  // One convexity per pair (the sum over all three) prescribed the concave chain pi/2, which
  // the L turns against.
  format::AngleField field = angles::angle_field_of(l_prism());
  const Positions& V = *field.positions;
  const TriIndices F = boundary_faces(field.tets);
  const auto in = [](double v, double lo, double hi) { return v > lo && v < hi; };
  std::vector<format::FaceLabel> labels;
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    const Eigen::Vector3d a = V.row(F(f, 0)), b = V.row(F(f, 1)), c = V.row(F(f, 2));
    const Eigen::Vector3d n = (b - a).cross(c - a), m = (a + b + c) / 3;
    int axis = 0;
    n.cwiseAbs().maxCoeff(&axis);
    int label = 2 * axis + (n[axis] < 0 ? 1 : 0);
    const double x = m.x(), y = m.y();
    if (label == 4 && ((in(y, 0.25, 0.5) && in(x, 0.5, 2)) || (in(x, 0.5, 0.75) && in(y, 0.25, 1.75)) || (in(y, 1.5, 1.75) && in(x, 0.5, 1))))
      label = 0;  // the top strip: +X
    if (label == 5 && ((in(x, 1.5, 1.75) && in(y, 0.25, 1)) || (in(y, 0.25, 0.5) && in(x, 0.25, 1.75)) || (in(x, 0.25, 0.5) && in(y, 0.25, 2))))
      label = 2;  // the bottom strip: +Y
    labels.push_back({F(f, 0), F(f, 1), F(f, 2), label});
  }
  const apps::PolycubeReport r = apps::prepare_polycube(field, labels);
  const auto on_line = [&](int a, int b, double x, double y) {
    return std::abs(V(a, 0) - x) + std::abs(V(a, 1) - y) + std::abs(V(b, 0) - x) + std::abs(V(b, 1) - y) < 1e-12;
  };
  int concave = 0, convex = 0;
  for (const auto& e : field.edge_sums) {
    if (e.a >= V.rows() || e.b >= V.rows()) continue;  // a vertex the splits added
    if (on_line(e.a, e.b, 1, 1)) {
      CHECK(e.value == doctest::Approx(3 * kPi / 2));
      ++concave;
    }
    if (on_line(e.a, e.b, 2, 1) || on_line(e.a, e.b, 1, 2)) {
      CHECK(e.value == doctest::Approx(kPi / 2));
      ++convex;
    }
  }
  CHECK(concave == 2);
  CHECK(convex == 4);
  CHECK(r.n_concave_edges >= concave);
}

TEST_CASE("free-axis deformation: the L1 energy's gradient matches central differences, and it vanishes on an axis-aligned box") {
  const TetMesh ball = apps::ball_mesh(3);
  const Positions& V = ball.V;
  Eigen::MatrixXd X = V;
  for (Eigen::Index v = 0; v < X.rows(); ++v)
    X.row(v) += 0.03 * Eigen::RowVector3d(std::sin(3 * V(v, 1)), std::cos(2 * V(v, 2)), std::sin(V(v, 0) + V(v, 1)));
  const double weight = 0.7, smoothing = 0.05;
  Eigen::MatrixXd g;
  const double E = apps::detail::free_axis_energy(V, ball.T, X, weight, smoothing, &g);
  REQUIRE(std::isfinite(E));
  const auto energy = [&](const Eigen::MatrixXd& at) { return apps::detail::free_axis_energy(V, ball.T, at, weight, smoothing); };
  CHECK(worst_gradient_error(energy, X, g, 5) < 1e-5);
  // On an axis-aligned box at rest each face's smoothed |N|_1 - |N| is exactly 2 delta, delta =
  // smoothing x its area; turned 30 degrees about z (and compared at rest) it is more.
  const TetMesh box = apps::box_mesh(3, 2, 2, Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(2, 1, 1));
  const double box_area = 2 * (2 * 1 + 2 * 1 + 1 * 1);
  CHECK(apps::detail::free_axis_energy(box.V, box.T, box.V, weight, smoothing) ==
        doctest::Approx(weight * 2 * smoothing * box_area).epsilon(1e-9));
  const Positions turned = box.V * Eigen::AngleAxisd(kPi / 6, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  CHECK(apps::detail::free_axis_energy(turned, box.T, turned, weight, smoothing) > 1.5 * weight * 2 * smoothing * box_area);
  Eigen::MatrixXd flipped = V;
  flipped.col(0) *= -1;
  CHECK(std::isinf(apps::detail::free_axis_energy(V, ball.T, flipped, weight, smoothing)));
}

TEST_CASE("free-axis deformation: a ball becomes nearly a cube without labels, and its labels are a valid cube's") {
  const TetMesh ball = apps::ball_mesh(6);
  const std::vector<Eigen::Matrix3d> identity{Eigen::Matrix3d::Identity()};
  const double before = apps::detail::free_axis_energy(ball.V, ball.T, ball.V, 1.0, 0.0);
  const apps::detail::Deformation d = apps::detail::free_axis_deformation(ball.V, ball.T, identity, 100);
  const double after = apps::detail::free_axis_energy(ball.V, ball.T, d.V, 1.0, 0.0) -
                       apps::detail::free_axis_energy(ball.V, ball.T, d.V, 0.0, 0.0);  // alignment only
  INFO("sum |N|_1 - |N|: " << before << " -> " << after << " in " << d.iterations << " steps");
  CHECK(d.iterations > 0);
  CHECK(d.n_inverted == 0);
  CHECK(angles::tet_quality(d.V, ball.T).n_inverted == 0);
  CHECK(after < 0.05 * before);
  // Through prepare_polycube: the labels are the deformed normals' nearest axes (cleaned up), a
  // cube's six patches, and VPOS is the labelled deformation from there (patches within 5% of
  // the diagonal from their planes).
  format::AngleField field = angles::angle_field_of(ball);
  apps::PolycubeOptions o;
  o.free_deformation_iterations = 100;
  o.deformation_iterations = 100;
  const apps::PolycubeReport r = apps::prepare_polycube(field, {}, o);
  INFO("labels: " << r.n_label_tries << " tries, " << r.n_relabelled << " relabelled, " << r.n_vertices_added
                  << " vertices added, plane gap " << r.deformation_gap);
  CHECK(r.free_deformation_iterations > 0);
  CHECK(r.n_patches == 6);
  CHECK(r.n_invalid_patches == 0);
  CHECK(r.n_height_conflicts == 0);
  CHECK(r.n_concave_edges == 0);
  CHECK(r.deformation_gap < 0.05);
  CHECK(angles::tet_quality(*field.positions, field.tets).n_inverted == 0);
  CHECK(apps::normal_deviation(*field.positions, field.tets, field.face_labels).mean_deg < 5);
}

namespace {
// A ball stretched along x with a waist: (x, y, z) -> (2x, w y, w z), w = 1 - 0.4 exp(-x^2):
// the profile sqrt(1 - x^2) w = 0.6 + 0.1 x^2 + O(x^4) is concave at the waist. A deeper or
// narrower waist inverts some of ball_mesh's boundary slivers.
TetMesh dumbbell(int cells_across) {
  TetMesh m = apps::ball_mesh(cells_across);
  for (Eigen::Index v = 0; v < m.V.rows(); ++v) {
    const double x = m.V(v, 0), w = 1 - 0.4 * std::exp(-x * x);
    m.V.row(v) = Eigen::RowVector3d(2 * x, w * m.V(v, 1), w * m.V(v, 2));
  }
  return m;
}
} // namespace

TEST_CASE("conformal sphere: a dumbbell's boundary flows onto the unit sphere with every triangle kept positive") {
  for (const bool coarse : {true, false}) {
    Positions V;
    TriIndices F;
    if (coarse) {  // the boundary of a tet mesh: 432 triangles
      const TetMesh m = dumbbell(6);
      V = m.V, F = boundary_faces(m.T);
    } else {  // an icosphere with the same map: 1280 triangles
      const TriangleMesh ico = test::icosphere(3);
      V = ico.V, F = ico.F;
      for (Eigen::Index v = 0; v < V.rows(); ++v) {
        const double x = V(v, 0), w = 1 - 0.4 * std::exp(-x * x);
        V.row(v) = Eigen::RowVector3d(2 * x, w * V(v, 1), w * V(v, 2));
      }
    }
    const apps::detail::SphereMap sphere = apps::detail::conformal_sphere(V, F);
    INFO((coarse ? "tet boundary" : "icosphere") << ": " << sphere.iterations << " steps, radius spread " << sphere.radius_spread);
    CHECK(sphere.iterations > 0);
    CHECK(sphere.radius_spread < 0.5);  // the source: radii 0.5 to 2 about the centre
    CHECK(sphere.n_folded == 0);        // outward triangles stay outward: an embedding of the sphere
    int negative = 0;
    for (Eigen::Index f = 0; f < F.rows(); ++f) {
      const Eigen::Vector3d a = sphere.X.row(F(f, 0)), b = sphere.X.row(F(f, 1)), c = sphere.X.row(F(f, 2));
      CHECK(std::abs(a.norm() - 1) < 1e-12);
      if (a.dot(b.cross(c)) <= 0) ++negative;
    }
    CHECK(negative == 0);
  }
}

TEST_CASE("conformal sphere on surfaces of ../shared/data: nothing folded, knight_libigl's pinching flow included") {
  for (const std::string name : {"bunny_libigl.off", "homer_cgal.off", "knight_libigl.off"}) {
    const auto path = shared_file("surface/" + name);
    if (!path) continue;
    const TriangleMesh surface = format::read_surface(*path);
    const apps::detail::SphereMap sphere = apps::detail::conformal_sphere(surface.V, surface.F);
    INFO(name << ": " << sphere.iterations << " steps, radius spread " << sphere.radius_spread << ", folded " << sphere.n_folded);
    REQUIRE(sphere.X.allFinite());
    CHECK(sphere.n_folded == 0);  // after the local untangling
    // knight_libigl: 1000 triangles with thin parts; every one was folded after 100 steps of the
    // flow before the least folded iterate was kept.
    if (name != "knight_libigl.off") CHECK(sphere.radius_spread < 0.1);
  }
}

TEST_CASE("polycube cube labels: a dumbbell (concave waist) becomes a cube, its ends the +-X faces") {
  const TetMesh m = dumbbell(6);
  REQUIRE(angles::tet_quality(m.V, m.T).n_inverted == 0);
  format::AngleField field = angles::angle_field_of(m);
  apps::PolycubeOptions o;
  o.cube_labels = true;
  o.deformation_iterations = 300;
  o.deformed_angles = true;
  const Outcome out = polycube(field, {}, o);
  INFO("sphere: " << out.prep.sphere_iterations << " steps, spread " << out.prep.sphere_radius_spread << ", folded "
                  << out.prep.sphere_folded << "; deformation " << out.prep.deformation_iterations << " steps, gap "
                  << out.prep.deformation_gap << "; convex edges " << out.prep.n_convex_edges << ", relabelled "
                  << out.prep.n_relabelled << ", vertices added " << out.prep.n_vertices_added);
  CHECK(out.prep.label_source == "cube");
  CHECK(out.prep.n_patches == 6);
  CHECK(out.prep.n_concave_edges == 0);
  CHECK(out.prep.n_turn_conflicts == 0);
  check_cube(out, "dumbbell");
  // The caps keep the labels their normals have (the frame that fits the source best).
  int caps = 0;
  for (const auto& l : out.labels) {
    if (l.a >= m.V.rows() || l.b >= m.V.rows() || l.c >= m.V.rows()) continue;  // split triangles
    const double x = (m.V(l.a, 0) + m.V(l.b, 0) + m.V(l.c, 0)) / 3;
    if (std::abs(x) < 1.8) continue;  // the tips: the sphere map shrinks the ends, the caps reach x ~ 1.6
    ++caps;
    INFO("x " << x);
    CHECK(l.label == (x > 0 ? 0 : 1));
  }
  CHECK(caps >= 8);
}

TEST_CASE("polycube cube labels: a boundary that is not a sphere is refused (a frame of genus 1, two balls)") {
  // A 3 x 3 x 1 box without its middle cell's tets: a square ring, genus 1.
  const TetMesh box = apps::box_mesh(3, 3, 1, Eigen::Vector3d::Zero(), Eigen::Vector3d(3, 3, 1));
  std::vector<Eigen::RowVector4i> kept;
  for (Eigen::Index t = 0; t < box.T.rows(); ++t) {
    Eigen::RowVector3d c = Eigen::RowVector3d::Zero();
    for (int k = 0; k < 4; ++k) c += box.V.row(box.T(t, k)) / 4;
    if (!(c[0] > 1 && c[0] < 2 && c[1] > 1 && c[1] < 2)) kept.push_back(box.T.row(t));
  }
  TetMesh ring;
  ring.V = box.V;
  ring.T.resize(static_cast<Eigen::Index>(kept.size()), 4);
  for (std::size_t t = 0; t < kept.size(); ++t) ring.T.row(static_cast<Eigen::Index>(t)) = kept[t];
  // Two balls side by side: two components.
  const TetMesh ball = apps::ball_mesh(2);
  TetMesh two;
  two.V.resize(2 * ball.V.rows(), 3);
  two.T.resize(2 * ball.T.rows(), 4);
  two.V << ball.V, ball.V.rowwise() + Eigen::RowVector3d(3, 0, 0);
  two.T << ball.T, ball.T.array() + static_cast<int>(ball.V.rows());
  apps::PolycubeOptions o;
  o.cube_labels = true;
  for (const auto& [mesh, what] : {std::pair{ring, "genus 1"}, std::pair{two, "several components"}}) {
    format::AngleField field = angles::angle_field_of(mesh);
    CHECK_THROWS_WITH_AS(apps::prepare_polycube(field, {}, o), doctest::Contains(what), InvalidInput);
  }
}

TEST_CASE("polycube deformed angles: flattening goes towards the deformed start's angles and changes them less") {
  const format::AngleField source = angles::angle_field_of(apps::ball_mesh(6));
  apps::PolycubeOptions o;
  o.free_deformation_iterations = 100;
  o.deformation_iterations = 100;
  apps::PolycubeOptions deformed = o;
  deformed.deformed_angles = true;
  // The prepared field: DIHA are the angles of VPOS, and theta_b lies below them.
  format::AngleField field = source;
  const apps::PolycubeReport r = apps::prepare_polycube(field, {}, deformed);
  CHECK(r.deformed_angles);
  CHECK((field.angles - angles::dihedral_angles(*field.positions, field.tets)).cwiseAbs().maxCoeff() == 0);
  REQUIRE(field.theta_bound.has_value());
  CHECK(*field.theta_bound <= 0.5 * field.angles.minCoeff());
  // Without a deformation there is no deformed start: the source's angles stay.
  apps::PolycubeOptions none;
  none.deformed_angles = true;
  format::AngleField plain = source;
  CHECK_FALSE(apps::prepare_polycube(plain, {}, none).deformed_angles);
  CHECK((plain.angles - angles::dihedral_angles(*plain.positions, plain.tets)).cwiseAbs().maxCoeff() == 0);  // VPOS is the source
  // Both reach a cube; towards the deformed angles flattening has far less to change.
  const Outcome from_source = polycube(source, {}, o), from_deformed = polycube(source, {}, deformed);
  check_cube(from_source, "source angles");
  check_cube(from_deformed, "deformed angles");
  MESSAGE("rms change " << from_source.rms_change << " rad (source angles), " << from_deformed.rms_change << " (deformed); normals max "
                        << from_source.deviation.max_deg << ", " << from_deformed.deviation.max_deg << " deg");
  CHECK(from_deformed.rms_change < 0.5 * from_source.rms_change);
}

namespace {
/// The box [-1,1]^2 x [0,h] (n x n x m cells, n even) cut along the half-plane y = 0, x > 0: the
/// tets below the plane get their own copies of its vertices, so the cut becomes two boundary
/// sheets that end on the chain of edges x = y = 0 (which stays one chain of edges).
struct SlitBox {
  TetMesh mesh;
  std::vector<std::pair<int, int>> chain;  ///< the edges x = y = 0, bottom to top
};
SlitBox slit_box(int n, int m, double h) {
  SlitBox s;
  s.mesh = apps::box_mesh(n, n, m, Eigen::Vector3d(-1, -1, 0), Eigen::Vector3d(1, 1, h));
  Positions& V = s.mesh.V;
  const int nv = static_cast<int>(V.rows());
  std::vector<int> copy(nv, -1);
  std::vector<Eigen::RowVector3d> extra;
  for (Eigen::Index t = 0; t < s.mesh.T.rows(); ++t) {
    double cy = 0;
    for (int k = 0; k < 4; ++k) cy += V(s.mesh.T(t, k), 1) / 4;
    if (cy > 0) continue;
    for (int k = 0; k < 4; ++k) {
      const int v = s.mesh.T(t, k);
      if (std::abs(V(v, 1)) > 1e-12 || V(v, 0) < 1e-12) continue;  // not on the cut (x > 0, y = 0)
      if (copy[v] < 0) {
        copy[v] = nv + static_cast<int>(extra.size());
        extra.push_back(V.row(v));
      }
      s.mesh.T(t, k) = copy[v];
    }
  }
  V.conservativeResize(nv + static_cast<Eigen::Index>(extra.size()), 3);
  for (std::size_t i = 0; i < extra.size(); ++i) V.row(nv + static_cast<Eigen::Index>(i)) = extra[i];
  std::vector<std::pair<double, int>> axis;
  for (int v = 0; v < nv; ++v)
    if (std::abs(V(v, 0)) < 1e-12 && std::abs(V(v, 1)) < 1e-12) axis.push_back({V(v, 2), v});
  std::sort(axis.begin(), axis.end());
  for (std::size_t i = 0; i + 1 < axis.size(); ++i) s.chain.push_back({axis[i].second, axis[i + 1].second});
  return s;
}

double edge_sum(const Positions& V, const TetIndices& T, int a, int b) {
  const DihedralAngles A = angles::dihedral_angles(V, T);
  double sum = 0;
  for (Eigen::Index t = 0; t < T.rows(); ++t)
    for (int c = 0; c < 6; ++c) {
      const int i = T(t, kEdgeVertices[c][0]), j = T(t, kEdgeVertices[c][1]);
      if ((i == a && j == b) || (i == b && j == a)) sum += A(t, c);
    }
  return sum;
}
} // namespace

TEST_CASE("singularity graph: an interior edge chain prescribed 3pi/2 or 5pi/2 reconstructs on a seam") {
  // Around an interior edge of an immersion the angles sum to 2 pi, so a chain prescribed
  // otherwise needs the tets to separate somewhere (Sec. 5.1: "each tetrahedron can be spatially
  // disconnected from its neighbors"): a seam sheet ending on the chain. The chain is then
  // prescribed through angles-edit prescribe --edges (apps::prescribe) like any edge sum.
  for (const double turns : {0.75, 1.25}) {
    const SlitBox box = slit_box(4, 3, 1.5);
    REQUIRE(box.chain.size() == 3);
    REQUIRE(angles::tet_quality(box.mesh.V, box.mesh.T).n_inverted == 0);
    format::AngleField field = angles::angle_field_of(box.mesh);
    std::vector<format::EdgeSum> chain;
    for (const auto& [a, b] : box.chain) chain.push_back({a, b, turns * 2 * kPi});
    const auto added = apps::prescribe(field, chain, {}, "chain.txt");
    CHECK(added.edges_added == 3);
    for (const auto& [a, b] : box.chain) CHECK(edge_sum(box.mesh.V, box.mesh.T, a, b) == doctest::Approx(2 * kPi));
    flatten::Options fo;
    fo.immersion = reconstruct::positions_for_flattening;
    const auto fl = flatten::flatten(field, fo);
    INFO("chain sum " << turns * 360 << " deg: " << fl.solver << ", max violation " << fl.violations.max_equality());
    CHECK(fl.converged);
    const auto rec = reconstruct::reconstruct(field);
    CHECK(angles::tet_quality(rec.V, field.tets).n_inverted == 0);
    CHECK(rec.report.max_angle_error_deg < 1e-3);
    for (const auto& [a, b] : box.chain) CHECK(edge_sum(rec.V, field.tets, a, b) == doctest::Approx(turns * 2 * kPi).epsilon(1e-6));
  }
}

TEST_CASE("polycube: genus-0 CAD blocks of ../shared/data (polycube test inputs of Protais et al.) become polycubes") {
  const auto shared = test::shared_data();
  if (!shared) {
    MESSAGE("skipped: DIHEDRA_SHARED_DATA is unset or missing");
    return;
  }
  for (const char* name : {"pente_robustpolycube_862.mesh", "b0_robustpolycube_4k.mesh"}) {
    const std::string path = *shared + "/tet/" + name;
    if (!std::filesystem::exists(path)) {
      MESSAGE("skipped: " << path << " is missing");
      continue;
    }
    const TetMesh mesh = format::read_tet_mesh(path);
    const Outcome o = polycube(angles::angle_field_of(mesh));
    CHECK(o.prep.genus == 0);
    CHECK(o.prep.n_invalid_patches == 0);
    CHECK(o.prep.n_unresolved == 0);
    check_cube(o, name);
  }
}

TEST_CASE("polycube: absorbing turn conflicts lets cowhead_ipc_5k of ../shared/data flatten, which it does not without") {
  // The sanitizer suite (size_limited_suite) runs the same code on octopus_libigl_1k instead:
  // the set-up only, whose VPOS passes there absorb 8 conflicts down to 1 (measured; cowhead's
  // whole run takes 7 s here and about 2 minutes under the sanitizers).
  const bool quick = test::size_limited_suite();
  const std::string name = quick ? "octopus_libigl_1k.mesh" : "cowhead_ipc_5k.msh";
  const auto path = shared_file("tet/" + name);
  if (!path) return;
  const format::AngleField source = angles::angle_field_of(format::read_tet_mesh(*path));
  apps::PolycubeOptions options;
  options.free_deformation_iterations = options.deformation_iterations = 50;
  options.deformed_angles = true;
  // Without the option (measured, not run here: it costs the set-up again): cowhead 3 turn
  // conflicts, and flattening stops at 0.54 rad (with 100 steps each: 2 conflicts, 0.49 rad);
  // octopus 8 conflicts.
  options.absorb_turn_conflicts = true;
  if (quick) {
    format::AngleField field = source;
    const auto prep = apps::prepare_polycube(field, {}, options);
    CHECK(prep.n_absorb_passes > 0);
    CHECK(prep.n_turn_conflicts < 8);
    CHECK_NOTHROW(format::validate(field, "octopus polycube"));
    return;
  }
  const Outcome o = polycube(source, {}, options);
  INFO("cowhead: tets " << o.n_tets << ", patches " << o.prep.n_patches << ", inverted " << o.inverted << ", normal deviation max "
                        << o.deviation.max_deg << " deg, flat vs reconstructed " << o.max_angle_diff_deg << " deg");
  CHECK(o.prep.n_turn_conflicts == 0);
  CHECK(o.prep.n_invalid_patches == 0);
  CHECK(o.converged);
  CHECK(o.inverted == 0);
  CHECK(o.deviation.max_deg < 1.0);
}

#ifdef DIHEDRA_WITH_TETGEN
TEST_CASE("polycube: the torus of ../shared/data (genus 1) is marked, reconstructed without inverted tets") {
  const auto path = shared_file("surface/torus_cinolib.obj");
  if (!path) return;
  const TetMesh mesh = angles::tetrahedralize(format::read_surface(*path));
  const Outcome o = polycube(angles::angle_field_of(mesh));
  INFO("torus: tets " << o.n_tets << ", patches " << o.prep.n_patches << ", inverted " << o.inverted << ", normal deviation max "
                      << o.deviation.max_deg << " deg, flat vs reconstructed " << o.max_angle_diff_deg << " deg");
  CHECK(o.prep.genus == 1);
  CHECK(o.prep.cube_fallback_reason.empty());  // no cube labels for a torus
  CHECK_FALSE(o.prep.injectivity_guaranteed);
  CHECK(o.converged);
  CHECK(o.inverted == 0);
  // The paper: 0.4 deg between flattened and reconstructed angles (Sec. 6 inset).
  CHECK(o.max_angle_diff_deg < 1.0);
  CHECK(o.deviation.max_deg < 1.0);
}

TEST_CASE("polycube cube labels: hand_cgal of ../shared/data (TetGen), whose nearest-axis labels never converged, becomes a cube") {
  if (test::size_limited_suite()) {  // 84 s under the sanitizers; knight_libigl's fallback tests run the same path
    MESSAGE("skipped in the size-limited suite (DIHEDRA_TEST_MAX_TETS)");
    return;
  }
  const auto path = shared_file("surface/hand_cgal.off");
  if (!path) return;
  const TetMesh mesh = angles::tetrahedralize(format::read_surface(*path));
  apps::PolycubeOptions options;
  options.cube_labels = true;
  options.deformation_iterations = 300;
  options.deformed_angles = true;
  const Outcome o = polycube(angles::angle_field_of(mesh), {}, options);
  INFO("sphere: " << o.prep.sphere_iterations << " steps, folded " << o.prep.sphere_folded << "; deformation "
                  << o.prep.deformation_iterations << " steps, plane gap " << o.prep.deformation_gap);
  CHECK(o.prep.label_source == "cube");
  CHECK(o.prep.sphere_folded == 0);  // 1 before the local untangling
  CHECK(o.prep.n_patches == 6);
  CHECK(o.prep.n_turn_conflicts == 0);
  CHECK(o.prep.deformation_gap < 1e-3);  // the labelled deformation's last rounds (w up to 1e5)
  CHECK(o.prep.start_snapped);  // and then exactly on the planes: flattening starts feasible
  CHECK(o.prep.snap_violation_after < 1e-8);
  check_cube(o, "hand_cgal");
}
#endif

TEST_CASE("polycube pipeline as a user runs it: mesh2angles --labels | angles-edit polycube | angles-flatten | angles2mesh") {
  if (!std::filesystem::exists(test::tool("angles-edit")) || !std::filesystem::exists(test::tool("mesh2angles"))) {
    MESSAGE("skipped: the tools are not built");
    return;
  }
  const std::string dir = test::temp_dir(), sphere = test::source_dir() + "/data/sphere.off";
  // Bare labels, one per surface triangle: its nearest axis.
  const TriangleMesh surface = format::read_surface(sphere);
  std::string text = "# nearest axis of each triangle of data/sphere.off\n";
  for (Eigen::Index f = 0; f < surface.F.rows(); ++f) {
    const Eigen::Vector3d c = (surface.V.row(surface.F(f, 0)) + surface.V.row(surface.F(f, 1)) + surface.V.row(surface.F(f, 2))).transpose();
    Eigen::Index axis = 0;
    c.cwiseAbs().maxCoeff(&axis);
    text += std::string(format::axis_label_name(static_cast<int>(2 * axis + (c[axis] < 0 ? 1 : 0)))) + "\n";
  }
  test::spit(dir + "/sphere.labels", text);
  const std::string cmd = test::tool("mesh2angles") + " -q " + sphere + " --labels " + dir + "/sphere.labels | " +
                          test::tool("angles-edit") + " -q polycube --write-labels " + dir + "/used.labels --stats " + dir +
                          "/edit.json | " + test::tool("angles-flatten") + " -q | " + test::tool("angles2mesh") + " -q --stats " +
                          dir + "/rec.json -o " + dir + "/cube.mesh";
  std::string log;
  REQUIRE(test::run_command("bash -o pipefail -c '" + cmd + "'", &log) == 0);
  const std::string edit = test::slurp(dir + "/edit.json"), rec = test::slurp(dir + "/rec.json");
  CHECK(edit.find("\"source\": \"field\"") != std::string::npos);
  CHECK(edit.find("guaranteed when flattening converges") != std::string::npos);
  CHECK(rec.find("\"inverted\": 0") != std::string::npos);
  const TetMesh cube = format::read_tet_mesh(dir + "/cube.mesh");
  CHECK(angles::tet_quality(cube.V, cube.T).n_inverted == 0);
  const auto used = format::labels_for_boundary(format::read_label_file(dir + "/used.labels"), cube.T, "used.labels");
  CHECK(used.size() == static_cast<std::size_t>(surface.F.rows()));
  CHECK(apps::normal_deviation(cube.V, cube.T, used).max_deg < 1.0);
  // A bad side file: one line naming the file, exit 2, nothing written.
  test::spit(dir + "/bad.labels", "+X\n+Q\n");
  REQUIRE(test::run_command(test::tool("mesh2angles") + " " + sphere + " --labels " + dir + "/bad.labels -o " + dir + "/bad.daf", &log) == 2);
  CHECK(log.find("bad.labels: line 2: unknown label '+Q'") != std::string::npos);
  CHECK_FALSE(std::filesystem::exists(dir + "/bad.daf"));
}

namespace {
// A box surface as an OBJ with one group per side, named by the side's axis (+X ... -Z) in the
// box's own frame, the box turned by `turn_deg` about z (so that, past 45 degrees, a side's
// nearest axis is not its group's: only the groups give these labels).
std::string box_obj(double turn_deg, const char* odd_group = nullptr) {
  const TetMesh box = apps::box_mesh(3, 3, 3, Eigen::Vector3d::Constant(-1), Eigen::Vector3d::Ones());
  const TriIndices F = boundary_faces(box.T);
  const Eigen::Matrix3d R = Eigen::AngleAxisd(turn_deg * kPi / 180, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  std::string text = "# box, one group per side\n";
  for (Eigen::Index v = 0; v < box.V.rows(); ++v) {
    const Eigen::Vector3d p = R * box.V.row(v).transpose();
    text += fmt::format("v {:.17g} {:.17g} {:.17g}\n", p.x(), p.y(), p.z());
  }
  std::array<std::string, 6> groups;
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    const Eigen::Vector3d a = box.V.row(F(f, 0)), b = box.V.row(F(f, 1)), c = box.V.row(F(f, 2));
    const Eigen::Vector3d n = (b - a).cross(c - a);
    Eigen::Index axis = 0;
    n.cwiseAbs().maxCoeff(&axis);
    const int label = static_cast<int>(2 * axis + (n[axis] < 0 ? 1 : 0));
    groups[label] += fmt::format("f {} {} {}\n", F(f, 0) + 1, F(f, 1) + 1, F(f, 2) + 1);
  }
  for (int l = 0; l < 6; ++l)
    text += fmt::format("g {}\n{}", odd_group && l == 2 ? odd_group : format::axis_label_name(l), groups[l]);
  return text;
}
} // namespace

namespace {
// The number after the first `"key": ` at or after `from` in a --stats summary.
double json_number(const std::string& json, std::size_t from, const std::string& key) {
  const auto k = json.find("\"" + key + "\": ", from);
  REQUIRE(k != std::string::npos);
  return std::atof(json.c_str() + k + key.size() + 4);
}
} // namespace

#ifdef DIHEDRA_WITH_TETGEN
TEST_CASE("polycube pipeline from the deformations: angles-edit polycube [--free-deformation-steps 100 [--deformed-angles]] --deformation-steps 100 | "
          "angles-flatten | angles2mesh [--snap-patches]") {
  if (!std::filesystem::exists(test::tool("angles-edit")) || !std::filesystem::exists(test::tool("mesh2angles"))) {
    MESSAGE("skipped: the tools are not built");
    return;
  }
  const std::string dir = test::temp_dir(), sphere = test::source_dir() + "/data/sphere.off";
  // The labelled deformation from the source, then the free-axis one giving the labels first.
  for (const std::string free : {"", "--free-deformation-steps 100 ", "--free-deformation-steps 100 --deformed-angles "}) {
    CAPTURE(free);
    const bool deformed_angles = free.find("--deformed-angles") != std::string::npos;
    const std::string snap = deformed_angles ? "--snap-patches " : "";  // the last variant also snaps the patches
    const std::string cmd = test::tool("mesh2angles") + " -q " + sphere + " | " + test::tool("angles-edit") + " -q polycube " +
                            free + "--deformation-steps 100 --write-labels " + dir + "/used.labels --stats " + dir +
                            "/edit.json | " + test::tool("angles-flatten") + " -q | " + test::tool("angles2mesh") + " -q " + snap +
                            "--stats " + dir + "/rec.json -o " + dir + "/cube.mesh";
    std::string log;
    const int rc = test::run_command("bash -o pipefail -c '" + cmd + "'", &log);
    INFO(log);
    REQUIRE(rc == 0);
    const std::string edit = test::slurp(dir + "/edit.json");
    const auto at = edit.find("\"deformation\"");
    REQUIRE(at != std::string::npos);
    const auto count = [&](const std::string& key) { return static_cast<int>(json_number(edit, at, key)); };
    CHECK(count("steps") > 0);
    CHECK((count("free_steps") > 0) == !free.empty());
    CHECK((edit.find("\"target_angles\": \"deformed\"") != std::string::npos) == deformed_angles);
    CHECK((edit.find("\"target_angles\": \"source\"") != std::string::npos) == !deformed_angles);
    const TetMesh cube = format::read_tet_mesh(dir + "/cube.mesh");
    CHECK(angles::tet_quality(cube.V, cube.T).n_inverted == 0);
    const auto used = format::labels_for_boundary(format::read_label_file(dir + "/used.labels"), cube.T, "used.labels");
    const double deviation = apps::normal_deviation(cube.V, cube.T, used).max_deg;
    CHECK(deviation < 1.0);
    const std::string rec = test::slurp(dir + "/rec.json");
    CHECK((rec.find("\"applied\": true") != std::string::npos) == deformed_angles);
    if (deformed_angles) CHECK(deviation < 1e-9);  // snapped: every patch's coordinate is one number
  }
}

TEST_CASE("polycube pipeline with cube labels: angles-edit polycube --cube-labels --deformation-steps 100 | angles-flatten | "
          "angles2mesh --snap-patches") {
  if (!std::filesystem::exists(test::tool("angles-edit")) || !std::filesystem::exists(test::tool("mesh2angles"))) {
    MESSAGE("skipped: the tools are not built");
    return;
  }
  const std::string dir = test::temp_dir() + "/cube_labels", sphere = test::source_dir() + "/data/sphere.off";
  std::filesystem::create_directories(dir);
  const std::string cmd = test::tool("mesh2angles") + " -q " + sphere + " | " + test::tool("angles-edit") +
                          " -q polycube --cube-labels --deformation-steps 100 --deformed-angles --write-labels " + dir +
                          "/used.labels --stats " + dir + "/edit.json | " + test::tool("angles-flatten") + " -q | " +
                          test::tool("angles2mesh") + " -q --snap-patches -o " + dir + "/cube.mesh";
  std::string log;
  const int rc = test::run_command("bash -o pipefail -c '" + cmd + "'", &log);
  INFO(log);
  REQUIRE(rc == 0);
  const std::string edit = test::slurp(dir + "/edit.json");
  INFO(edit);
  CHECK(edit.find("\"source\": \"cube\"") != std::string::npos);
  const auto sphere_at = edit.find("\"sphere\": {");
  REQUIRE(sphere_at != std::string::npos);
  const auto number = [&](const std::string& key) { return json_number(edit, sphere_at, key); };
  CHECK(number("steps") > 0);
  CHECK(number("folded") == 0);
  CHECK(number("radius_spread") < 0.5);
  const TetMesh cube = format::read_tet_mesh(dir + "/cube.mesh");
  CHECK(angles::tet_quality(cube.V, cube.T).n_inverted == 0);
  const auto used = format::labels_for_boundary(format::read_label_file(dir + "/used.labels"), cube.T, "used.labels");
  std::set<int> axes;
  for (const auto& l : used) axes.insert(l.label);
  CHECK(axes.size() == 6);
  CHECK(apps::normal_deviation(cube.V, cube.T, used).max_deg < 1e-9);  // snapped onto the patch planes
}

TEST_CASE("polycube: OBJ groups named by axis are the labels (mesh2angles | angles-edit polycube | ... | angles2mesh)") {
  if (!std::filesystem::exists(test::tool("angles-edit")) || !std::filesystem::exists(test::tool("mesh2angles"))) {
    MESSAGE("skipped: the tools are not built");
    return;
  }
  const std::string dir = test::temp_dir() + "/groups";
  std::filesystem::create_directories(dir);
  test::spit(dir + "/box.obj", box_obj(50));
  // Read back: the groups are +X ... -Z, and past 45 degrees they differ from the nearest axes.
  const TriangleMesh surface = format::read_surface(dir + "/box.obj");
  REQUIRE(surface.label_names == std::vector<std::string>{"+X", "-X", "+Y", "-Y", "+Z", "-Z"});
  int differ = 0;
  for (Eigen::Index f = 0; f < surface.F.rows(); ++f) {
    const Eigen::Vector3d a = surface.V.row(surface.F(f, 0)), b = surface.V.row(surface.F(f, 1)), c = surface.V.row(surface.F(f, 2));
    const Eigen::Vector3d n = (b - a).cross(c - a);
    Eigen::Index axis = 0;
    n.cwiseAbs().maxCoeff(&axis);
    differ += surface.labels[f] != static_cast<int>(2 * axis + (n[axis] < 0 ? 1 : 0));
  }
  CHECK(differ > surface.F.rows() / 2);  // the four sides around z
  const std::string cmd = test::tool("mesh2angles") + " " + dir + "/box.obj | " + test::tool("angles-edit") +
                          " -q polycube --write-labels " + dir + "/used.labels --stats " + dir + "/edit.json | " +
                          test::tool("angles-flatten") + " -q | " + test::tool("angles2mesh") + " -q --stats " + dir +
                          "/rec.json -o " + dir + "/cube.mesh";
  std::string log;
  REQUIRE(test::run_command("bash -o pipefail -c '" + cmd + "'", &log) == 0);
  CHECK(log.find("polycube labels from the 6 OBJ groups") != std::string::npos);
  CHECK(test::slurp(dir + "/edit.json").find("\"source\": \"field\"") != std::string::npos);
  CHECK(test::slurp(dir + "/rec.json").find("\"inverted\": 0") != std::string::npos);
  const TetMesh cube = format::read_tet_mesh(dir + "/cube.mesh");
  CHECK(angles::tet_quality(cube.V, cube.T).n_inverted == 0);
  const auto used = format::labels_for_boundary(format::read_label_file(dir + "/used.labels"), cube.T, "used.labels");
  CHECK(used.size() == static_cast<std::size_t>(surface.F.rows()));
  // Every output normal points to its group's axis (the nearest axes would be 50 degrees off).
  CHECK(apps::normal_deviation(cube.V, cube.T, used).max_deg < 1.0);

  // A group without an axis name: ignored by default (automatic labels), an error with --group-labels yes.
  test::spit(dir + "/odd.obj", box_obj(0, "top"));
  REQUIRE(test::run_command(test::tool("mesh2angles") + " " + dir + "/odd.obj -o " + dir + "/odd.daf", &log) == 0);
  CHECK(log.find("OBJ groups") == std::string::npos);
  CHECK(format::read_angle_field(dir + "/odd.daf").face_labels.empty());
  CHECK(test::run_command(test::tool("mesh2angles") + " " + dir + "/odd.obj --group-labels yes -o " + dir + "/odd2.daf", &log) != 0);
  CHECK(log.find("odd.obj: --group-labels yes: OBJ group 'top' is not an axis name") != std::string::npos);
  CHECK_FALSE(std::filesystem::exists(dir + "/odd2.daf"));
}
#endif

TEST_CASE("polycube .flags: per-tet facet flags, the sign from the outward normal, errors name the line") {
  // Two tets on the triangle 0 1 2: tet 0 = (0 1 2 3) above it, tet 1 = (0 2 1 4) below.
  Positions V(5, 3);
  V << 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1, 0.2, 0.2, -1;
  TetIndices T(2, 4);
  T << 0, 1, 2, 3, 0, 2, 1, 4;
  // Facet k of a tet: {1,2,3} {0,3,2} {0,1,3} {0,2,1}; the shared facet is tet 0's k = 3 and tet 1's k = 3.
  const std::string good = "1\n1\n3\n-1\n\n5\n1\n0\n-1\n";
  const auto flags = format::parse_facet_flags(good, V, T, "t.flags");
  REQUIRE(flags.size() == 6);
  CHECK(flags[0].label == 1);
  CHECK(flags[3].label == 5);
  // Outward: away from the fourth vertex of the tet.
  for (const auto& l : flags) {
    const Eigen::Vector3d a = V.row(l.a), n = (V.row(l.b) - V.row(l.a)).transpose().cross((V.row(l.c) - V.row(l.a)).transpose());
    const Eigen::Vector3d centre = (V.row(0) + V.row(1) + V.row(2) + V.row(3) + V.row(4)).transpose() / 5;
    CHECK(n.dot(a - centre) > 0);  // the two tets form a convex solid
  }
  // Sign from the normal, the axis kept: tet 0's {1,2,3} faces +x+y+z, flagged -X -> +X; tet 1's
  // {0,1,3} = 0 2 4 faces -x-0.2z, flagged +X -> -X; the others agree with their normals (or
  // have a zero component along the axis: kept).
  auto signed_labels = flags;
  CHECK(format::take_signs_from_normals(V, signed_labels) == 2);
  CHECK(signed_labels[0].label == 0);
  CHECK(signed_labels[5].label == 1);
  for (std::size_t i : {1, 2, 3, 4}) CHECK(signed_labels[i].label == flags[i].label);
  const auto message = [&](const std::string& text) {
    try {
      (void)format::parse_facet_flags(text, V, T, "t.flags");
    } catch (const FormatError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  CHECK(message("0\n1\n3\n-1\n5\n1\nx\n-1\n").find("t.flags: line 7: expected one integer") == 0);
  CHECK(message("0\n1\n3\n-1\n5\n1\n6\n-1\n").find("t.flags: line 7: flag 6 is outside -1..5") == 0);
  CHECK(message("0\n1\n3\n-1\n5\n1\n2\n") == "t.flags: 7 flags for 2 tets (expected 4 per tet)");
  CHECK(message(good + "0\n").find("t.flags: line 10: more than 4 flags per tet") == 0);
  CHECK(message("0\n1\n3\n2\n5\n1\n2\n-1\n").find("t.flags: line 4: facet 3 of tet 0 is flagged but is not a boundary") == 0);
  CHECK(message("0\n-1\n3\n-1\n5\n1\n2\n-1\n").find("t.flags: line 2: boundary facet") == 0);
}

TEST_CASE("polycube .flags of ../shared/data: S1 (genus 3), every boundary facet, the sign caveat of the data README") {
  const auto shared = test::shared_data();
  const std::string mesh_path = shared ? *shared + "/polycube/s1_polycube_114k.mesh" : "";
  if (!shared || !std::filesystem::exists(mesh_path)) {
    MESSAGE("skipped: DIHEDRA_SHARED_DATA is unset or has no polycube/s1_polycube_114k.mesh");
    return;
  }
  const TetMesh mesh = format::read_tet_mesh(mesh_path);
  auto labels = format::read_facet_flags(*shared + "/polycube/s1_polycube_114k.flags", mesh.V, mesh.T);
  CHECK(static_cast<Eigen::Index>(labels.size()) == boundary_faces(mesh.T).rows());
  const int changed = format::take_signs_from_normals(mesh.V, labels);
  MESSAGE("S1: " << labels.size() << " flagged facets, " << changed << " signs changed by the outward normal");
  CHECK(changed > static_cast<int>(labels.size()) * 99 / 100);  // the README: inward (20913 of 20920 on the nearest axis)
  // After the fix, nearly every facet's normal is within 45 degrees of its label's axis.
  int close = 0;
  for (const auto& l : labels) {
    const Eigen::Vector3d n = (mesh.V.row(l.b) - mesh.V.row(l.a)).transpose().cross((mesh.V.row(l.c) - mesh.V.row(l.a)).transpose());
    close += n.normalized().dot(format::axis_of_label(l.label)) > std::sqrt(0.5);
  }
  CHECK(close > static_cast<int>(labels.size()) * 99 / 100);
}

// The realizability checks on hand-made patch boundaries: a cube's six patches, each walked
// counterclockwise seen from outside (patch on the left), every edge convex.
namespace {
std::vector<apps::detail::PatchBoundary> cube_boundaries() {
  std::vector<apps::detail::PatchBoundary> out(6);
  for (int p = 0; p < 6; ++p) {
    const Eigen::Vector3d np = format::axis_of_label(p);
    // A frame (u, v) of p's plane with u x v = np: neighbours in counterclockwise order.
    const Eigen::Vector3d u = format::axis_of_label(2 * ((p / 2 + 1) % 3)), v = np.cross(u);
    std::vector<std::pair<double, int>> around;
    for (int q = 0; q < 6; ++q)
      if (q / 2 != p / 2) {
        const Eigen::Vector3d nq = format::axis_of_label(q);
        around.push_back({std::atan2(nq.dot(v), nq.dot(u)), q});
      }
    std::sort(around.begin(), around.end());
    std::vector<apps::detail::Side> loop;
    for (const auto& [angle, q] : around) loop.push_back({q, np.cross(format::axis_of_label(q))});  // convex: n_p x n_q
    out[p].loops.push_back(loop);
  }
  return out;
}
} // namespace

TEST_CASE("polycube realizability: a cube's patches pass; a face whose four edges are all concave fails globally only") {
  const std::vector<int> labels{0, 1, 2, 3, 4, 5};
  auto cube = cube_boundaries();
  for (const char bad : apps::detail::bad_turning(labels, cube)) CHECK(bad == 0);
  CHECK(apps::detail::height_conflicts(labels, cube) == 0);
  // The top (+Z) with every edge concave: the walk turns the same way, so no patch fails alone,
  // but its sides now order the X and Y planes against the other faces (h(+X) < h(-X)).
  for (auto& side : cube[4].loops[0]) side.tangent = -side.tangent;
  for (const char bad : apps::detail::bad_turning(labels, cube)) CHECK(bad == 0);
  CHECK(apps::detail::height_conflicts(labels, cube) > 0);
  // A side whose two ends lie on one plane has length 0: the top walked +X, +Y, +X, -Y.
  cube = cube_boundaries();
  auto& top = cube[4].loops[0];
  top = {top[0], top[1], top[0], top[3]};
  CHECK(apps::detail::height_conflicts(labels, cube) > 0);
}

namespace {
/// Interior edges of `f` whose two ends lie on one patch (edge-connected, equally labelled
/// boundary triangles): such an edge would lie in the patch's plane.
int patch_chords(const format::AngleField& f) {
  const int n = static_cast<int>(f.face_labels.size());
  std::vector<int> parent(static_cast<std::size_t>(n));
  std::iota(parent.begin(), parent.end(), 0);
  const std::function<int(int)> root = [&](int i) { return parent[i] == i ? i : parent[i] = root(parent[i]); };
  std::map<std::pair<int, int>, std::vector<int>> faces_of_edge;
  for (int i = 0; i < n; ++i) {
    const auto& l = f.face_labels[static_cast<std::size_t>(i)];
    for (const auto& [a, b] : {std::pair{l.a, l.b}, std::pair{l.b, l.c}, std::pair{l.c, l.a}})
      faces_of_edge[{std::min(a, b), std::max(a, b)}].push_back(i);
  }
  for (const auto& [edge, faces] : faces_of_edge)
    for (const int g : faces)
      if (f.face_labels[static_cast<std::size_t>(g)].label == f.face_labels[static_cast<std::size_t>(faces[0])].label)
        parent[root(g)] = root(faces[0]);
  std::map<int, std::set<int>> patches_at;
  for (int i = 0; i < n; ++i) {
    const auto& l = f.face_labels[static_cast<std::size_t>(i)];
    for (const int v : {l.a, l.b, l.c}) patches_at[v].insert(root(i));
  }
  std::set<std::pair<int, int>> interior;
  for (Eigen::Index t = 0; t < f.tets.rows(); ++t)
    for (const auto& e : kEdgeVertices) {
      const int a = f.tets(t, e[0]), b = f.tets(t, e[1]);
      if (!faces_of_edge.count({std::min(a, b), std::max(a, b)})) interior.insert({std::min(a, b), std::max(a, b)});
    }
  int chords = 0;
  for (const auto& [a, b] : interior) {
    const auto ia = patches_at.find(a), ib = patches_at.find(b);
    if (ia == patches_at.end() || ib == patches_at.end()) continue;
    std::vector<int> common;
    std::set_intersection(ia->second.begin(), ia->second.end(), ib->second.begin(), ib->second.end(), std::back_inserter(common));
    chords += !common.empty();
  }
  return chords;
}
} // namespace

#ifdef DIHEDRA_WITH_TETGEN
TEST_CASE("polycube set-up: no interior edge is left with both ends on one patch (knight of ../shared/data, TetGen)") {
  const auto path = shared_file("surface/knight_libigl.off");
  if (!path) return;
  format::AngleField field = angles::angle_field_of(angles::tetrahedralize(format::read_surface(*path)));
  apps::PolycubeOptions options;
  options.cube_fallback = false;  // the nearest axes' set-up (the fallback's is the next test's)
  const apps::PolycubeReport r = apps::prepare_polycube(field, {}, options);
  INFO("patch chords split: " << r.n_split_patch_chord << ", flat tets split: " << r.n_split_flat_tet);
  CHECK(r.n_split_patch_chord > 0);  // TetGen leaves such edges on this organic surface
  CHECK(patch_chords(field) == 0);
}
#endif

namespace {
// The boundary of a labelled field as snap_to_patch_planes takes it, one patch per label: per
// vertex the labels of its boundary triangles, each once (`only`: every triangle that label).
std::vector<std::vector<int>> patches_of_vertex(const format::AngleField& field, int only = -1) {
  std::vector<std::set<int>> sets(field.n_vertices);
  for (const auto& l : field.face_labels)
    for (const int v : {l.a, l.b, l.c}) sets[static_cast<std::size_t>(v)].insert(only >= 0 ? only : l.label);
  std::vector<std::vector<int>> out;
  for (const auto& set : sets) out.emplace_back(set.begin(), set.end());
  return out;
}
const std::vector<int> kPatchLabels{0, 1, 2, 3, 4, 5};

// Largest |edge sum - prescribed| of V's angles over the field's prescriptions.
double largest_sum_violation(const format::AngleField& field, const Positions& V) {
  const auto topo = angles::build_topology(field.tets, static_cast<int>(field.n_vertices));
  return apps::detail::largest_sum_violation(V, field.tets, topo, field.edge_sums);
}
} // namespace

TEST_CASE("polycube snap: a deformed ball's patches go onto their planes, every prescription met, no tet inverted") {
  const format::AngleField field = labelled_ball(6);
  const auto d = apps::detail::polycube_deformation(*field.positions, *field.positions, field.tets, field.face_labels,
                                                    field.edge_sums, 100);
  REQUIRE(d.n_inverted == 0);
  const auto topo = angles::build_topology(field.tets, static_cast<int>(field.n_vertices));
  Positions V = d.V;
  const double before = largest_sum_violation(field, V);
  const auto snap = apps::detail::snap_to_patch_planes(field.tets, topo, patches_of_vertex(field), kPatchLabels, field.edge_sums, V);
  INFO("boundary moved " << snap.move << " of the diagonal, " << snap.n_inverted << " inverted by the snap, edge sums off by "
                         << before << " -> " << snap.violation_after);
  CHECK(before > 1e-5);  // the deformation alone leaves the patches off their planes (1.2e-4 rad)
  CHECK(snap.kept);
  CHECK(snap.move > 0);
  CHECK(snap.violation_before == doctest::Approx(before));
  CHECK(snap.violation_after < 1e-9);
  CHECK(largest_sum_violation(field, V) < 1e-9);
  CHECK(angles::tet_quality(V, field.tets).n_inverted == 0);
  CHECK(apps::normal_deviation(V, field.tets, field.face_labels).max_deg < 1e-6);
  // The interior moved with the boundary (harmonic extension), not only the boundary vertices.
  int interior_moved = 0;
  for (int v = 0; v < V.rows(); ++v)
    if (!topo.vertex_on_boundary[v] && (V.row(v) - d.V.row(v)).norm() > 1e-12) ++interior_moved;
  CHECK(interior_moved > 0);
}

TEST_CASE("polycube snap: planes that would flatten the mesh are not kept, and V is left as it was") {
  const format::AngleField field = labelled_ball(4);
  const auto topo = angles::build_topology(field.tets, static_cast<int>(field.n_vertices));
  const auto one_plane = patches_of_vertex(field, 4);  // the whole boundary one +Z patch
  Positions V = *field.positions;
  const auto snap = apps::detail::snap_to_patch_planes(field.tets, topo, one_plane, kPatchLabels, field.edge_sums, V);
  CHECK_FALSE(snap.kept);
  CHECK(snap.n_inverted > 0);
  CHECK(V == *field.positions);
}

TEST_CASE("polycube: prepare_polycube snaps the deformed start, so flattening starts feasible (and --no-snap-start does not)") {
  for (const bool snap : {true, false}) {
    format::AngleField field = angles::angle_field_of(apps::ball_mesh(6));
    apps::PolycubeOptions o;
    o.deformation_iterations = 100;
    o.snap_start = snap;
    const apps::PolycubeReport r = apps::prepare_polycube(field, {}, o);
    INFO("snap_start " << snap << ": kept " << r.start_snapped << ", edge sums off by " << r.snap_violation_before << " -> "
                       << r.snap_violation_after);
    CHECK(r.start_snapped == snap);
    CHECK(r.deformation_gap > 0);  // the deformation's own gap, before the snap
    const double violation = largest_sum_violation(field, *field.positions);
    if (snap) {
      CHECK(violation < 1e-9);
      CHECK(r.snap_violation_after == doctest::Approx(violation).epsilon(1e-3).scale(1e-9));
      CHECK(angles::tet_quality(*field.positions, field.tets).n_inverted == 0);
    } else {
      CHECK(violation > 1e-5);
    }
  }
}

#ifdef DIHEDRA_WITH_TETGEN
TEST_CASE("polycube defaults on an organic surface: knight_libigl's nearest axes have turn conflicts, so the cube fallback makes it a cube") {
  const auto path = shared_file("surface/knight_libigl.off");
  if (!path) return;
  const format::AngleField source = angles::angle_field_of(angles::tetrahedralize(format::read_surface(*path)));
  {
    format::AngleField field = source;
    apps::PolycubeOptions options;
    options.cube_fallback = false;
    const apps::PolycubeReport axes = apps::prepare_polycube(field, {}, options);
    CHECK(axes.label_source == "automatic");
    CHECK(axes.n_turn_conflicts > 0);  // what the fallback reacts to (measured: 2)
  }
  const Outcome o = polycube(source);  // default options, as `angles-edit polycube` runs
  INFO("fallback: " << o.prep.cube_fallback_reason);
  CHECK(o.prep.label_source == "cube");
  CHECK(o.prep.cube_fallback_reason.find("turn conflicts") != std::string::npos);
  CHECK(o.prep.deformation_iterations > 0);
  CHECK(o.prep.deformed_angles);
  CHECK(o.prep.start_snapped);
  CHECK(o.prep.n_turn_conflicts == 0);
  check_cube(o, "knight_libigl");
}
#endif

TEST_CASE("polycube pipeline with no option on an organic surface (knight_libigl of ../shared/data): the cube fallback, "
          "and --no-cube-fallback") {
  if (!std::filesystem::exists(test::tool("angles-edit")) || !std::filesystem::exists(test::tool("mesh2angles"))) {
    MESSAGE("skipped: the tools are not built");
    return;
  }
  const auto surface = shared_file("surface/knight_libigl.off");
  if (!surface) return;
  const std::string dir = test::temp_dir() + "/fallback";
  std::filesystem::create_directories(dir);
  std::string log;
  REQUIRE(test::run_command(test::tool("mesh2angles") + " -q " + *surface + " -o " + dir + "/knight.daf", &log) == 0);
  const std::string cmd = test::tool("angles-edit") + " polycube " + dir + "/knight.daf --stats " + dir + "/edit.json | " +
                          test::tool("angles-flatten") + " -q | " + test::tool("angles2mesh") + " -q -o " + dir + "/cube.mesh";
  const int rc = test::run_command("bash -o pipefail -c '" + cmd + "'", &log);
  INFO(log);
  REQUIRE(rc == 0);
  CHECK(log.find("turn conflicts: cube labels instead") != std::string::npos);
  CHECK(log.find("VPOS snapped onto its patch planes") != std::string::npos);
  const std::string edit = test::slurp(dir + "/edit.json");
  CHECK(edit.find("\"source\": \"cube\"") != std::string::npos);
  CHECK(edit.find("\"cube_fallback\": \"the nearest-axis labels had ") != std::string::npos);
  CHECK(edit.find("\"snapped\": true") != std::string::npos);
  const TetMesh cube = format::read_tet_mesh(dir + "/cube.mesh");
  CHECK(angles::tet_quality(cube.V, cube.T).n_inverted == 0);
  // Without the fallback the nearest axes stay, with the warning about their turn conflicts.
  REQUIRE(test::run_command(test::tool("angles-edit") + " polycube " + dir + "/knight.daf --no-cube-fallback --stats " + dir +
                                "/axes.json -o " + dir + "/axes.daf", &log) == 0);
  const std::string axes = test::slurp(dir + "/axes.json");
  CHECK(axes.find("\"source\": \"automatic\"") != std::string::npos);
  CHECK(axes.find("cube_fallback") == std::string::npos);
  CHECK(log.find("turn against their prescribed convexity") != std::string::npos);
}
