// SPDX-License-Identifier: GPL-3.0-or-later
// The angles module on every real mesh of ../shared/data: topology against the data README,
// structural constraints of the real immersion, Jacobians, and a timing print.
#include <dihedra/angles/constraints.hpp>
#include <dihedra/angles/dihedral.hpp>
#include <dihedra/format/mesh_io.hpp>

#include "angles_test_util.hpp"
#include "test_support.hpp"

#include <doctest/doctest.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

using namespace dihedra;
using namespace dihedra::angles;
namespace fs = std::filesystem;

namespace {

struct Expected { int n_vertices = 0, n_tets = 0, genus = 0; bool ball = false; };

/// Rows of the README table: "| `tet/x.msh` | origin | licence | format | #verts | N tets | topology | ...".
std::map<std::string, Expected> readme_table(const std::string& root) {
  std::map<std::string, Expected> out;
  std::ifstream in(fs::path(root) / "README.md");
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("| `", 0) != 0) continue;
    std::vector<std::string> cells;
    std::stringstream ss(line);
    std::string cell;
    while (std::getline(ss, cell, '|')) cells.push_back(cell);
    if (cells.size() < 8 || cells[6].find(" tets") == std::string::npos) continue;
    const size_t open = cells[1].find('`');
    const std::string name = cells[1].substr(open + 1, cells[1].find_first_of(" `", open + 1) - open - 1);
    Expected e;
    e.n_vertices = std::stoi(cells[5]);
    e.n_tets = std::stoi(cells[6]);
    e.ball = cells[7].find("topological ball") != std::string::npos;
    const size_t g = cells[7].find("genus ");
    e.genus = g == std::string::npos ? -1 : std::stoi(cells[7].substr(g + 6));
    out[name] = e;
  }
  return out;
}

/// "tet/x.msh" for a path under the data root.
std::string data_name(const std::string& path) {
  const fs::path p(path);
  return p.parent_path().filename().string() + "/" + p.filename().string();
}

} // namespace

TEST_CASE("dataset: topology matches the data README") {
  const auto root = test::shared_data();
  if (!root) {
    MESSAGE("skipped: ../shared/data not found");
    return;
  }
  const auto table = readme_table(*root);
  int n_checked = 0;
  for (const std::string& path : test::shared_tet_meshes()) {
    const TetMesh mesh = format::read_tet_mesh(path);
    const Topology topo = build_topology(mesh.T, static_cast<int>(mesh.V.rows()));
    const TopologyReport& r = topo.report;
    INFO(path);
    MESSAGE(data_name(path) << ": " << r.n_tets << " tets, " << r.n_edges << " edges, boundary components "
                            << r.n_boundary_components << ", euler " << r.boundary_euler << ", genus " << r.genus
                            << std::string(r.ball ? ", ball" : ""));
    CHECK(r.manifold);
    CHECK(r.consistently_oriented);
    CHECK(r.n_components == 1);
    CHECK(r.n_boundary_components == 1);
    CHECK(r.n_vertices - r.n_isolated_vertices - r.n_edges + r.n_faces - r.n_tets == 1 - r.genus);
    const auto it = table.find(data_name(path));
    if (it == table.end()) continue;
    CHECK(r.n_tets == it->second.n_tets);
    CHECK(r.n_vertices == it->second.n_vertices);
    CHECK(r.ball == it->second.ball);
    CHECK(r.genus == it->second.genus);
    ++n_checked;
  }
  MESSAGE(n_checked << " meshes compared with README.md");
  CHECK(n_checked >= 20);
}

TEST_CASE("dataset: real immersions satisfy every structural constraint") {
  if (!test::shared_data()) {
    MESSAGE("skipped: ../shared/data not found");
    return;
  }
  int skipped = 0;
  for (const std::string& path : test::shared_tet_meshes()) {
    const TetMesh mesh = format::read_tet_mesh(path);
    if (test::over_test_size(mesh.T.rows())) {
      ++skipped;
      continue;
    }
    const Topology topo = build_topology(mesh.T, static_cast<int>(mesh.V.rows()));
    const DihedralAngles theta = dihedral_angles(mesh.V, mesh.T);
    const ConstraintSet set(topo, {});
    const Violations v = violations(set, theta);
    INFO(path);
    // The facet rows divide by sin theta_1 sin theta_2. With the sliver-safe corner cosine
    // (tet_terms.hpp) their residual at exact angles is ~eps / theta_min, the rounding of the
    // angles themselves: 1.1e-10 on bunny_libigl_34k (theta_min 1.4e-6) and triceratops
    // (3.6e-6), where the direct formula of MATH.md gives 2.6e-7 and 2.5e-6.
    MESSAGE(data_name(path) << " (min angle " << theta.minCoeff() << ", max pi - " << 3.14159265358979323846 - theta.maxCoeff()
                            << "): " << test::violations_text(v));
    for (int f = 0; f < kFamilyCount; ++f) {
      INFO(family_name(static_cast<Family>(f)));
      CHECK(v.max[static_cast<size_t>(f)] < 1e-9);
    }
  }
  if (skipped > 0) MESSAGE(skipped << " meshes over DIHEDRA_TEST_MAX_TETS skipped");
}

TEST_CASE("dataset: Jacobians match finite differences on a real mesh") {
  const auto root = test::shared_data();
  const std::string path = root ? *root + "/tet/sphere_ipc_7k.msh" : "";
  if (!root || !fs::exists(path)) {
    MESSAGE("skipped: ../shared/data not found");
    return;
  }
  const TetMesh mesh = format::read_tet_mesh(path);
  const Topology topo = build_topology(mesh.T, static_cast<int>(mesh.V.rows()));
  const DihedralAngles theta = test::perturbed(dihedral_angles(mesh.V, mesh.T), 0.01, 12);
  const ConstraintSet set(topo, test::sample_prescriptions(topo, theta, 0.1));
  for (int f = 0; f < kFamilyCount; ++f) REQUIRE(set.rows_of(static_cast<Family>(f)).second > 0);
  const test::JacobianCheck check = test::check_jacobian(set, theta);
  for (int f = 0; f < kFamilyCount; ++f) {
    MESSAGE(std::string(family_name(static_cast<Family>(f))) << ": max relative FD error " << check.max_error[static_cast<size_t>(f)]);
    CHECK(check.max_error[static_cast<size_t>(f)] < 1e-6);
  }
  MESSAGE(check.n_colors << " colours, " << check.n_entries << " entries compared");
}

TEST_CASE("dataset: evaluate and jacobian timing") {
  std::vector<std::pair<std::string, TetMesh>> meshes;
  const auto root = test::shared_data();
  // The 300k-tet cube_mesh(37) takes ~0.6 GB for the two Jacobians: its figures are in the
  // module's report, measured outside the test suite.
  if (root && fs::exists(*root + "/tet/armadillo_ipc_55k.msh"))
    meshes.emplace_back("armadillo_ipc_55k", format::read_tet_mesh(*root + "/tet/armadillo_ipc_55k.msh"));
  else
    meshes.emplace_back("cube_mesh(20, 0.2)", test::cube_mesh(20, 0.2));  // jitter 0.25 already folds tets
  using Clock = std::chrono::steady_clock;
  auto seconds = [](Clock::time_point a) { return std::chrono::duration<double>(Clock::now() - a).count(); };
  for (const auto& [name, mesh] : meshes) {
    auto t0 = Clock::now();
    const Topology topo = build_topology(mesh.T, static_cast<int>(mesh.V.rows()));
    const double t_topology = seconds(t0);
    REQUIRE(topo.report.consistently_oriented);
    const DihedralAngles theta = dihedral_angles(mesh.V, mesh.T);
    t0 = Clock::now();
    const ConstraintSet set(topo, {{}, {}, 0.1});
    const double t_build = seconds(t0);
    Eigen::VectorXd c, d;
    SparseRowMatrix Jc, Jd;
    set.evaluate(theta, c, d);
    set.jacobian(theta, Jc, Jd);  // first call installs the patterns
    const int repeats = 5;
    t0 = Clock::now();
    for (int k = 0; k < repeats; ++k) set.evaluate(theta, c, d);
    const double t_eval = seconds(t0) / repeats;
    t0 = Clock::now();
    for (int k = 0; k < repeats; ++k) set.jacobian(theta, Jc, Jd);
    const double t_jac = seconds(t0) / repeats;
    MESSAGE(name << ": " << mesh.T.rows() << " tets, topology " << t_topology << " s, constraint set " << t_build
                 << " s, evaluate " << 1e3 * t_eval << " ms, jacobian " << 1e3 * t_jac << " ms (" << c.size() << " + "
                 << d.size() << " rows, " << Jc.nonZeros() + Jd.nonZeros() << " nonzeros)");
    // What the timing ran on is a valid immersion: its residuals are at round-off (the
    // bounds rows are left out: real meshes have angles below 0.1).
    CHECK(c.lpNorm<Eigen::Infinity>() < 1e-9);
    CHECK(d.head(10 * topo.n_tets).minCoeff() > -1e-12);
  }
}
