// SPDX-License-Identifier: GPL-3.0-or-later
// The real meshes of ../shared/data: counts as the data README states them, indices in range,
// and a write + read back through our own formats that changes nothing.
#include "mesh_test_util.hpp"

#include <dihedra/core/errors.hpp>
#include <dihedra/format/mesh_io.hpp>

#include <chrono>
#include <filesystem>

using namespace dihedra;
using namespace dihedra::format;
namespace fs = std::filesystem;

namespace {

struct Counts { int vertices, elements; };

/// #verts and #tets (tet meshes) or #tris (surfaces, after fan-splitting), from shared/data/README.md.
const std::map<std::string, Counts> kReadme = {
    {"hand_libigl_30k.mesh", {7234, 29998}}, {"bunny_libigl_34k.mesh", {5433, 34055}},
    {"octopus_libigl_1k.mesh", {452, 1140}}, {"sphere_cinolib_24k.mesh", {4505, 24013}},
    {"armadillo_ipc_55k.msh", {13230, 54985}}, {"bunny_ipc_19k.msh", {4670, 19379}},
    {"dolphin_ipc_36k.msh", {8111, 36304}}, {"monkey_ipc_53k.msh", {12448, 52864}},
    {"sphere_ipc_7k.msh", {1760, 6851}}, {"torus_ipc_491.msh", {200, 491}},
    {"bar_ipc_186.msh", {86, 186}}, {"bar_ipc_2523.msh", {886, 2523}},
    {"bar_ipc_14k.msh", {3842, 14114}}, {"cube_ipc_6.msh", {8, 6}},
    {"cowhead_ipc_5k.msh", {1328, 5029}}, {"hammer_ipc_10k.msh", {2705, 9683}},
    {"alien_ipc_49k.msh", {12531, 48643}}, {"cat_ipc_58k.msh", {12827, 57636}},
    {"screw_polyfem_6k.msh", {1732, 6059}}, {"b0_robustpolycube_4k.mesh", {999, 4365}},
    {"ny2_robustpolycube_2k.mesh", {847, 1986}}, {"s3_robustpolycube_43k.mesh", {9009, 43220}},
    {"cup_robustpolycube_30k.mesh", {7379, 30196}}, {"pente_robustpolycube_862.mesh", {286, 862}},
    {"s1_polycube_114k.mesh", {23999, 113683}},
    {"armadillo598_lim_24k_init.vtk", {6077, 23982}}, {"armadillo598_lim_24k_rest.vtk", {6077, 23982}},
    {"fertility_tetgen_29k.mesh", {6868, 28873}}, {"elephant_tetgen_34k.mesh", {8569, 33672}},
    {"maxplanck_tetgen_38k.mesh", {8668, 38017}}, {"horse_tetgen_12k.mesh", {3286, 12369}},
    {"rockerarm_tetgen_25k.mesh", {5947, 24557}}, {"torus_tetgen_4k.mesh", {1054, 4038}},
    {"bunny_tetgen_24k.mesh", {5626, 24140}}, {"knight_tetgen_1.6k.node", {559, 1586}},
    {"cheburashka_tetgen_40k.mesh", {9767, 39507}}, {"anchor_tetgen_1.7k.mesh", {561, 1677}},
    {"cactus_tetgen_2.6k.mesh", {777, 2568}}, {"dino_tetgen_19k.mesh", {5117, 18622}},
    {"elephant-genus3_tetgen_11k.mesh", {3359, 11248}}, {"fandisk_tetgen_36k.mesh", {9136, 36373}},
    {"femur_tetgen_34k.mesh", {7342, 34406}}, {"hand_tetgen_7k.mesh", {1742, 7077}},
    {"homer_tetgen_34k.mesh", {7944, 34475}}, {"knot_tetgen_15k.mesh", {4201, 15315}},
    {"triceratops_tetgen_14k.mesh", {3765, 14219}}, {"turbine_tetgen_60k.mesh", {13878, 59704}},
    // surfaces
    {"fertility_libigl.off", {4494, 9000}}, {"elephant_libigl.obj", {6034, 12064}},
    {"maxplanck_libigl.obj", {5272, 10540}}, {"horse_libigl_quad.obj", {2400, 4796}},
    {"rockerarm_cinolib_surface.off", {4076, 8152}}, {"torus_cinolib.obj", {768, 1536}},
    {"bunny_libigl.off", {3485, 6966}}, {"knight_libigl.off", {502, 1000}},
    {"cheburashka_libigl.off", {6669, 13334}}, {"anchor_cgal.off", {519, 1050}},
    {"cactus_cgal.off", {620, 1236}}, {"dino_cgal.off", {3916, 7828}},
    {"elephant-genus3_cgal.off", {2775, 5558}}, {"fandisk_cgal.off", {6475, 12946}},
    {"femur_cgal.off", {3897, 7798}}, {"hand_cgal.off", {1197, 2390}},
    {"homer_cgal.off", {4930, 9856}}, {"knot_cgal.off", {3200, 6400}},
    {"triceratops_cgal.off", {2832, 5660}}, {"turbine_cgal.off", {9210, 18460}},
};


std::vector<std::string> tet_files() {
  std::vector<std::string> paths = test::shared_tet_meshes();
  const auto root = test::shared_data();
  for (const char* name : {"armadillo598_lim_24k_init.vtk", "armadillo598_lim_24k_rest.vtk"})
    paths.push_back(*root + "/tangled/" + name);
  return paths;
}

} // namespace

TEST_CASE("format_mesh: shared tet meshes read with the published counts and round trip") {
  if (!test::shared_data()) {
    MESSAGE("skipped: ../shared/data not found");
    return;
  }
  const std::vector<std::string> paths = tet_files();
  CHECK(paths.size() >= 40);
  const std::string dir = test::temp_dir();
  size_t k = 0;
  for (const std::string& path : paths) {
    CAPTURE(path);
    const TetMesh mesh = read_tet_mesh(path);
    const std::string name = fs::path(path).filename().string();
    const auto it = kReadme.find(name);
    REQUIRE_MESSAGE(it != kReadme.end(), "no README count for " << name);
    CHECK(mesh.V.rows() == it->second.vertices);
    CHECK(mesh.T.rows() == it->second.elements);
    CHECK(test::indices_in_range(mesh.T, mesh.V.rows()));
    CHECK(test::indices_in_range(mesh.F, mesh.V.rows()));
    CHECK(mesh.face_refs.size() == static_cast<size_t>(mesh.F.rows()));
    // Each mesh goes through one of the writable formats in turn, so all are exercised.
    const test::Target& target = test::kTargets[k++ % std::size(test::kTargets)];
    const std::string copy = dir + "/copy" + target.ext;
    write_tet_mesh(copy, mesh, target.options);
    const TetMesh back = read_tet_mesh(copy);
    CHECK(test::same_bits(back.V, mesh.V));
    CHECK(back.T == mesh.T);
    CHECK(back.F == mesh.F);
    CHECK(back.face_refs == mesh.face_refs);
  }
}

TEST_CASE("format_mesh: medit triangles and refs of the shared meshes") {
  const auto root = test::shared_data();
  if (!root) {
    MESSAGE("skipped: ../shared/data not found");
    return;
  }
  // README: hand has 9556 boundary Triangles; the tetgen meshes store their boundary; NY_2 has
  // an empty Triangles section; pente has Edges, skipped.
  CHECK(read_tet_mesh(*root + "/tet/hand_libigl_30k.mesh").F.rows() == 9556);
  CHECK(read_tet_mesh(*root + "/tet/ny2_robustpolycube_2k.mesh").F.rows() == 0);
  const TetMesh torus = read_tet_mesh(*root + "/surface/torus_tetgen_4k.mesh");
  CHECK(torus.F.rows() == boundary_faces(torus.T).rows());
  CHECK(test::is_closed(torus.F));
  // The IPC .msh files are 4.1 ASCII with one node block; the cube's 8 nodes are in file order.
  const TetMesh cube = read_tet_mesh(*root + "/tet/cube_ipc_6.msh");
  CHECK(cube.V.row(2) == Eigen::RowVector3d(1, 0, 1));
  CHECK(cube.T.row(0) == Eigen::RowVector4i(0, 4, 6, 5));
}

TEST_CASE("format_mesh: shared surfaces are closed with the published counts") {
  const auto root = test::shared_data();
  if (!root) {
    MESSAGE("skipped: ../shared/data not found");
    return;
  }
  int count = 0;
  for (const auto& entry : fs::directory_iterator(*root + "/surface")) {
    const std::string ext = entry.path().extension().string();
    if (ext != ".off" && ext != ".obj") continue;
    const std::string name = entry.path().filename().string();
    CAPTURE(name);
    const TriangleMesh s = read_surface(entry.path().string());
    const auto it = kReadme.find(name);
    REQUIRE(it != kReadme.end());
    CHECK(s.V.rows() == it->second.vertices);
    CHECK(s.F.rows() == it->second.elements);
    CHECK(test::indices_in_range(s.F, s.V.rows()));
    CHECK(test::is_closed(s.F));
    ++count;
  }
  CHECK(count == 20);
}

TEST_CASE("format_mesh: the largest shared mesh reads well under a second") {
  const auto root = test::shared_data();
  if (!root) {
    MESSAGE("skipped: ../shared/data not found");
    return;
  }
  const std::string path = *root + "/polycube/s1_polycube_114k.mesh";
  double best = 1e9;
  for (int run = 0; run < 3; ++run) {
    const auto start = std::chrono::steady_clock::now();
    const TetMesh mesh = read_tet_mesh(path);
    best = std::min(best, std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
    CHECK(mesh.T.rows() == 113683);
  }
  MESSAGE("s1_polycube_114k.mesh read in " << best * 1000 << " ms (best of 3)");
  CHECK(best < 1.0);
}
