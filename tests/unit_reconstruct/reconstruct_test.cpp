// SPDX-License-Identifier: GPL-3.0-or-later
// reconstruct(): round trips, noise (Figure 2), fixed vertices, axis rows, degenerate input.
#include "test_support.hpp"

#include <dihedra/angles/constraints.hpp>
#include <dihedra/angles/dihedral.hpp>
#include <dihedra/angles/topology.hpp>
#include <dihedra/core/errors.hpp>
#include <dihedra/format/mesh_io.hpp>
#include <dihedra/reconstruct/reconstruct.hpp>

#include <doctest/doctest.h>

#include <Eigen/Geometry>
#include <random>

using namespace dihedra;
namespace rec = dihedra::reconstruct;

namespace {
format::AngleField field_of(const TetMesh& m, bool with_positions = true) {
  format::AngleField f;
  f.n_vertices = m.V.rows();
  f.tets = m.T;
  f.angles = angles::dihedral_angles(m.V, m.T);
  if (with_positions) f.positions = m.V;
  return f;
}

double diagonal(const Positions& v) { return (v.colwise().maxCoeff() - v.colwise().minCoeff()).norm(); }

// rms vertex distance after the best similarity, relative to the bounding-box diagonal.
double similarity_error(const Positions& a, const Positions& b) {
  const Eigen::Matrix3Xd from = a.transpose(), to = b.transpose();
  const Eigen::Matrix4d m = Eigen::umeyama(from, to, true);
  const Eigen::Matrix3Xd moved = (m.topLeftCorner<3, 3>() * from).colwise() + m.topRightCorner<3, 1>();
  return std::sqrt((moved - to).squaredNorm() / a.rows()) / diagonal(b);
}

void add_noise(format::AngleField& f, double degrees, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> gauss(0.0, degrees * M_PI / 180.0);
  for (int i = 0; i < f.angles.size(); ++i)
    f.angles.data()[i] = std::clamp(f.angles.data()[i] + gauss(rng), 1e-3, M_PI - 1e-3);
}

// The cube grid without its central column of cells: a genus-1 mesh.
TetMesh torus_mesh(int cells) {
  return test::tets_with_centroid(test::cube_mesh(cells, 0.2, 3), [](const Eigen::RowVector3d& c) {
    return std::abs(c[0] - 0.5) > 0.2 || std::abs(c[1] - 0.5) > 0.2;
  });
}

void check_round_trip(const TetMesh& m, const std::string& name) {
  const rec::Result r = rec::reconstruct(field_of(m));
  INFO(name);
  CHECK(r.report.converged);
  CHECK(r.report.n_inverted == 0);
  CHECK(r.report.n_clamped == 0);
  CHECK(r.report.placed_on_source);
  CHECK(r.report.source_rms / r.report.source_diagonal < 1e-8);
  CHECK(similarity_error(r.V, m.V) < 1e-8);
  CHECK(r.report.max_angle_error_deg < 1e-6);
}
} // namespace

TEST_CASE("reconstruct: round trip on generated meshes is exact up to a similarity") {
  check_round_trip(test::cube_mesh(1), "cube 1");
  check_round_trip(test::cube_mesh(6, 0.35, 1), "jittered cube 6");
  check_round_trip(test::ball_mesh(6), "ball 6");
  check_round_trip(torus_mesh(6), "torus 6");
  check_round_trip(test::random_tet(4), "single tet");
}

TEST_CASE("reconstruct: round trip on the shared meshes is exact up to a similarity") {
  if (!test::shared_data()) {
    MESSAGE("skipped: ../shared/data not found");
    return;
  }
  int skipped = 0;
  for (const std::string& path : test::shared_tet_meshes()) {
    const TetMesh m = format::read_tet_mesh(path);
    if (m.T.rows() > 60000) continue;  // kept for the bench; keeps this test under a minute
    if (test::over_test_size(m.T.rows())) {
      ++skipped;
      continue;
    }
    const rec::Result r = rec::reconstruct(field_of(m));
    INFO(path);
    CHECK(r.report.n_inverted == 0);
    CHECK(r.report.source_rms / r.report.source_diagonal < 1e-8);
    MESSAGE(path << ": rms/diag " << r.report.source_rms / r.report.source_diagonal << " iterations "
                 << r.report.iterations << " clamped " << r.report.n_clamped << " residual " << r.report.residual);
  }
  if (skipped > 0) MESSAGE(skipped << " meshes over DIHEDRA_TEST_MAX_TETS skipped");
}

TEST_CASE("reconstruct: without source positions the result is in the canonical frame") {
  const TetMesh m = test::ball_mesh(4);
  const rec::Result r = rec::reconstruct(field_of(m, false));
  CHECK_FALSE(r.report.placed_on_source);
  CHECK(r.report.source_rms == -1);
  CHECK(diagonal(r.V) == doctest::Approx(1.0));
  CHECK((r.V.colwise().maxCoeff() + r.V.colwise().minCoeff()).norm() < 1e-12);
  CHECK(similarity_error(r.V, m.V) < 1e-10);
  CHECK(r.report.n_inverted == 0);
}

TEST_CASE("reconstruct: greedy layout is exact on exact angles") {
  const TetMesh m = test::cube_mesh(4, 0.3, 6);
  rec::Options o;
  o.method = rec::Method::greedy;
  const rec::Result r = rec::reconstruct(field_of(m), o);
  CHECK(r.report.mode == "greedy");
  CHECK(r.report.iterations == 0);
  CHECK(similarity_error(r.V, m.V) < 1e-10);
}

TEST_CASE("reconstruct: spectral beats greedy on noisy angles as in Figure 2") {
  std::vector<std::pair<std::string, TetMesh>> meshes{{"jittered cube 8", test::cube_mesh(8, 0.3, 1)}};
  if (const auto root = test::shared_data())
    meshes.emplace_back("sphere_ipc_7k", format::read_tet_mesh(*root + "/tet/sphere_ipc_7k.msh"));
  for (const auto& [name, m] : meshes)
    for (const double deg : {0.5, 2.0}) {
      format::AngleField f = field_of(m);
      add_noise(f, deg, 42);
      rec::Options greedy;
      greedy.method = rec::Method::greedy;
      const rec::Result s = rec::reconstruct(f), g = rec::reconstruct(f, greedy);
      INFO(name << " noise " << deg << " deg: spectral " << s.report.source_rms << " greedy " << g.report.source_rms);
      CHECK(s.report.converged);
      CHECK(s.report.source_rms < 0.5 * g.report.source_rms);
      CHECK(s.report.source_rms < 0.06 * s.report.source_diagonal);
      CHECK(s.report.n_inverted <= f.tets.rows() / 1000);  // noisy input comes with no guarantee
      CHECK(s.report.n_inverted < g.report.n_inverted);
      CHECK(s.report.rms_angle_error_deg < g.report.rms_angle_error_deg);
    }
}

TEST_CASE("reconstruct: fixed vertices are kept and recover the interior on any genus") {
  for (const TetMesh& m : {test::ball_mesh(5), torus_mesh(6)}) {
    format::AngleField f = field_of(m, false);
    const TriIndices F = boundary_faces(m.T);
    std::vector<char> on_boundary(m.V.rows(), 0);
    for (int i = 0; i < F.size(); ++i) on_boundary[F.data()[i]] = 1;
    for (int v = 0; v < m.V.rows(); ++v)
      if (on_boundary[v]) f.fixed_vertices.push_back({v, m.V.row(v).transpose()});
    const rec::Result r = rec::reconstruct(f);
    CHECK(r.report.mode == "fixed");
    CHECK((r.V - m.V).lpNorm<Eigen::Infinity>() < 1e-10 * diagonal(m.V));
    for (const auto& fv : f.fixed_vertices) CHECK(r.V.row(fv.vertex) == fv.position.transpose());
  }
}

TEST_CASE("reconstruct: too few fixed vertices is an input error") {
  const TetMesh m = test::cube_mesh(2);
  format::AngleField f = field_of(m, false);
  for (int v = 0; v < 3; ++v) f.fixed_vertices.push_back({v, m.V.row(v).transpose()});
  CHECK_THROWS_AS((void)rec::reconstruct(f), InvalidInput);
}

// Each boundary face of m labelled by the nearest axis of its normal in m.
void label_by_nearest_axis(format::AngleField& f, const TetMesh& m) {
  const TriIndices F = boundary_faces(m.T, nullptr);
  for (int i = 0; i < F.rows(); ++i) {
    const Eigen::Vector3d a = m.V.row(F(i, 0)), b = m.V.row(F(i, 1)), c = m.V.row(F(i, 2));
    const Eigen::Vector3d n = (b - a).cross(c - a);
    int axis;
    n.cwiseAbs().maxCoeff(&axis);
    f.face_labels.push_back({F(i, 0), F(i, 2), F(i, 1), 2 * axis + (n[axis] < 0 ? 1 : 0)});  // any vertex order
  }
}

// A jittered box's field with 1 deg of angle noise and each boundary face labelled by the
// nearest axis of its normal.
format::AngleField labelled_noisy_box(const TetMesh& m) {
  format::AngleField f = field_of(m);
  add_noise(f, 1.0, 5);
  label_by_nearest_axis(f, m);
  return f;
}

// Spread of the labelled coordinate over each labelled face, relative to the diagonal.
double flatness(const format::AngleField& f, const Positions& v) {
  double worst = 0;
  for (const auto& l : f.face_labels) {
    const int a = l.label / 2;
    const double lo = std::min({v(l.a, a), v(l.b, a), v(l.c, a)}), hi = std::max({v(l.a, a), v(l.b, a), v(l.c, a)});
    worst = std::max(worst, (hi - lo) / diagonal(v));
  }
  return worst;
}

TEST_CASE("reconstruct: boundary axis rows flatten the labelled faces of a noisy box") {
  const TetMesh m = test::cube_mesh(5, 0.3, 9);
  const format::AngleField f = labelled_noisy_box(m);
  const auto flatness = [&](const Positions& v) { return ::flatness(f, v); };
  rec::Options off;
  off.use_axis_rows = false;
  const rec::Result plain = rec::reconstruct(f, off);
  rec::Options strong;
  strong.axis_weight = 100.0;
  const rec::Result aligned = rec::reconstruct(f, strong);
  CHECK(aligned.report.n_axis_rows == 3 * static_cast<int>(f.face_labels.size()));
  CHECK(plain.report.n_axis_rows == 0);
  CHECK(flatness(plain.V) > 1e-3);
  CHECK(flatness(aligned.V) < 1e-2 * flatness(plain.V));
  CHECK(aligned.report.n_inverted == 0);
  // Closer to the box than without the rows (placed by scale and translation only).
  CHECK(aligned.report.source_rms < plain.report.source_rms);
}

TEST_CASE("reconstruct: snap_patches puts every labelled face on its plane, and is not kept where it inverts") {
  const TetMesh m = test::cube_mesh(5, 0.3, 9);
  format::AngleField f = labelled_noisy_box(m);
  const rec::Result plain = rec::reconstruct(f);
  rec::Options snap;
  snap.snap_patches = true;
  const rec::Result snapped = rec::reconstruct(f, snap);
  CHECK(plain.report.n_inverted_snapped == -1);  // not asked: not tried
  CHECK(flatness(f, plain.V) > 1e-4);
  REQUIRE(snapped.report.snapped);
  CHECK(flatness(f, snapped.V) == 0.0);  // each patch's coordinate is one number: its normals lie on the axis
  CHECK(snapped.report.n_inverted == 0);
  CHECK(snapped.report.n_inverted_unsnapped == 0);
  CHECK(snapped.report.snap_move > 0);
  CHECK(snapped.report.snap_move < 2e-2);  // the rows had nearly aligned it already (measured 8.4e-3)
  // The rest is solved again, not left: the snapped result still realizes the field's angles.
  CHECK(snapped.report.max_angle_error_deg < plain.report.max_angle_error_deg + 1.0);

  // Labels no polycube has: the +Y side labelled Z joins the top and the bottom into one plane,
  // which flattens the box. That snap inverts tets, so the unsnapped result is kept.
  for (auto& l : f.face_labels)
    if (l.label == 2) l.label = 4;
  const rec::Result unlabelled = rec::reconstruct(f);
  const rec::Result refused = rec::reconstruct(f, snap);
  CHECK_FALSE(refused.report.snapped);
  CHECK(refused.report.n_inverted_snapped > refused.report.n_inverted_unsnapped);
  CHECK(refused.V == unlabelled.V);
  CHECK(refused.report.n_inverted == unlabelled.report.n_inverted);
}

TEST_CASE("reconstruct: isolated vertices and bad options are handled") {
  const TetMesh m = test::cube_mesh(2, 0.2, 1);
  format::AngleField f = field_of(m);
  f.n_vertices += 1;  // one vertex used by no tet
  f.positions->conservativeResize(f.n_vertices, 3);
  f.positions->row(f.n_vertices - 1) = Eigen::RowVector3d(7, 8, 9);
  const rec::Result r = rec::reconstruct(f);
  CHECK(r.report.n_isolated_vertices == 1);
  CHECK(r.V.row(f.n_vertices - 1) == Eigen::RowVector3d(7, 8, 9));
  CHECK(r.V.allFinite());
  rec::Options bad;
  bad.mu = 0;
  CHECK_THROWS_AS((void)rec::reconstruct(f, bad), InvalidInput);
}

TEST_CASE("reconstruct: two components are refused by the spectral solver") {
  TetMesh a = test::cube_mesh(1), b = test::cube_mesh(1);
  TetMesh m;
  m.V.resize(16, 3);
  m.V << a.V, (b.V.rowwise() + Eigen::RowVector3d(3, 0, 0));
  m.T.resize(12, 4);
  m.T << a.T, (b.T.array() + 8).matrix();
  CHECK_THROWS_AS((void)rec::reconstruct(field_of(m)), InvalidInput);
}

TEST_CASE("reconstruct: infeasible angles give finite output and a clamp count") {
  const TetMesh m = test::cube_mesh(2, 0.2, 1);
  format::AngleField f = field_of(m);
  f.angles.row(3).setConstant(M_PI);  // admits no tet at all
  f.angles.row(5).setZero();
  const rec::Result r = rec::reconstruct(f);
  CHECK(r.report.n_clamped == 2);
  CHECK(r.V.allFinite());
}

TEST_CASE("reconstruct: --untangle mends the inverted tets of an inconsistent field locally") {
  // The angles of a jittered cube with one interior vertex pushed through its neighbours: its
  // tets are inverted there, and the field (unsigned angles) is no longer consistent, so the
  // gluing folds around that vertex. The repair moves the vertices around those tets only;
  // every tet ends positive and every wheel wound once.
  TetMesh folded = test::cube_mesh(6, 0.2, 5);
  folded.V.row(171) += Eigen::RowVector3d(0.22, 0.2, 0.18);  // an interior vertex of the 7^3 grid
  REQUIRE(angles::tet_quality(folded.V, folded.T).n_inverted > 0);
  const TetMesh& mesh = folded;
  format::AngleField field = field_of(folded, false);
  const reconstruct::Result plain = reconstruct::reconstruct(field);
  REQUIRE(plain.report.n_inverted > 0);
  reconstruct::Options o;
  o.untangle = true;
  const reconstruct::Result mended = reconstruct::reconstruct(field, o);
  MESSAGE(plain.report.n_inverted << " inverted tets: " << mended.report.n_untangle_moved << " of " << mesh.V.rows() << " vertices moved");
  CHECK(mended.report.n_inverted_before_untangle == plain.report.n_inverted);
  CHECK_FALSE(mended.report.untangle_incomplete);
  CHECK(mended.report.n_inverted == 0);
  CHECK(mended.report.n_untangle_moved > 0);
  CHECK(mended.report.n_untangle_moved < mesh.V.rows() / 10);
  // Interior wheels sum to 2 pi: an immersion, not a wound cover.
  const angles::ConstraintSet set(angles::build_topology(mesh.T, static_cast<int>(mesh.V.rows())), angles::Prescriptions{});
  CHECK(angles::violations(set, angles::dihedral_angles(mended.V, mesh.T)).max[static_cast<std::size_t>(angles::Family::edge)] < 1e-6);
  // A consistent field has nothing to mend.
  const reconstruct::Result clean = reconstruct::reconstruct(field_of(test::cube_mesh(6, 0.2, 5)), o);
  CHECK(clean.report.n_untangle_moved == 0);
}

TEST_CASE("reconstruct: snap_patches with untangle holds the labelled boundary and mends the tets inside") {
  // The folded cube of the previous case, its boundary labelled by the nearest axes: the gluing
  // folds around the pushed vertex. Snapped alone, the patches lie on their planes but the fold
  // stays; with untangle the snapped result is mended with every labelled vertex held, so the
  // normals stay on their axes (flatness 0) and no tet is inverted.
  TetMesh folded = test::cube_mesh(6, 0.2, 5);
  folded.V.row(171) += Eigen::RowVector3d(0.22, 0.2, 0.18);
  format::AngleField field = field_of(folded, false);
  label_by_nearest_axis(field, folded);
  rec::Options snap;
  snap.snap_patches = true;
  const rec::Result snapped = rec::reconstruct(field, snap);
  REQUIRE(snapped.report.n_inverted > 0);
  snap.untangle = true;
  const rec::Result mended = rec::reconstruct(field, snap);
  REQUIRE(mended.report.snapped);
  CHECK(mended.report.n_inverted == 0);
  CHECK(mended.report.n_inverted_snapped == 0);
  CHECK(mended.report.n_untangle_moved_snapped > 0);
  CHECK(flatness(field, mended.V) == 0.0);
  // Only interior vertices moved: the labelled ones are where the snap put them.
  for (const auto& l : field.face_labels)
    for (const int v : {l.a, l.b, l.c}) CHECK(mended.V.row(v) == snapped.V.row(v));
}
