// SPDX-License-Identifier: GPL-3.0-or-later
#include "test_support.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <sstream>
#include <sys/wait.h>

namespace fs = std::filesystem;

namespace dihedra::test {

std::optional<std::string> shared_data() {
  const char* env = std::getenv("DIHEDRA_SHARED_DATA");
  if (!env || !*env || !fs::is_directory(env)) return std::nullopt;
  return std::string(env);
}

bool over_test_size(long n_tets) {
  const char* env = std::getenv("DIHEDRA_TEST_MAX_TETS");
  return env && *env && n_tets > std::atol(env);
}

bool size_limited_suite() {
  const char* env = std::getenv("DIHEDRA_TEST_MAX_TETS");
  return env && *env;
}

std::string tool_dir() {
  const char* env = std::getenv("DIHEDRA_BIN");
  return env ? env : "bin";
}

namespace {
struct TempRoot {
  fs::path path;
  TempRoot() {
    std::string pattern = (fs::temp_directory_path() / "dihedra-test-XXXXXX").string();
    if (mkdtemp(pattern.data())) path = pattern;
  }
  ~TempRoot() { std::error_code ec; fs::remove_all(path, ec); }
};
} // namespace

std::string temp_dir() {
  static TempRoot root;
  static int counter = 0;
  fs::path dir = root.path / std::to_string(counter++);
  fs::create_directories(dir);
  return dir.string();
}

void bench_positional_or_exit(const std::string& argument, const std::string& usage) {
  if (argument == "--help" || argument == "-h") {
    std::fputs((usage + "\n").c_str(), stdout);
    std::exit(0);
  }
  if (argument.size() > 1 && argument[0] == '-') {
    std::fprintf(stderr, "unknown option %s\n%s\n", argument.c_str(), usage.c_str());
    std::exit(2);
  }
}

double bench_number_or_exit(const std::string& name, const std::string& text, bool integer) {
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  const bool whole = !text.empty() && end == text.c_str() + text.size();
  if (!whole || !std::isfinite(v) || (integer && v != std::floor(v))) {
    std::fprintf(stderr, "%s: not %s: '%s'\n", name.c_str(), integer ? "an integer" : "a number", text.c_str());
    std::exit(2);
  }
  return v;
}

std::vector<std::string> shared_tet_meshes() {
  std::vector<std::string> paths;
  const auto root = shared_data();
  if (!root) return paths;
  for (const char* sub : {"tet", "surface", "polycube"}) {
    const fs::path dir = fs::path(*root) / sub;
    if (!fs::is_directory(dir)) continue;
    for (const auto& entry : fs::directory_iterator(dir)) {
      const std::string name = entry.path().filename().string();
      const std::string ext = entry.path().extension().string();
      const bool tet_file = ext == ".msh" || ext == ".node" ||
                            (ext == ".mesh" && (std::string(sub) != "surface" || name.find("_tetgen_") != std::string::npos));
      if (tet_file) paths.push_back(entry.path().string());
    }
  }
  std::sort(paths.begin(), paths.end());
  return paths;
}

TetMesh cube_mesh(int n, double jitter, unsigned seed) {
  TetMesh mesh;
  const int m = n + 1;
  auto id = [m](int i, int j, int k) { return (k * m + j) * m + i; };
  mesh.V.resize(m * m * m, 3);
  const double h = 1.0 / n;
  for (int k = 0; k < m; ++k)
    for (int j = 0; j < m; ++j)
      for (int i = 0; i < m; ++i) mesh.V.row(id(i, j, k)) = Eigen::RowVector3d(i * h, j * h, k * h);
  // Kuhn subdivision: one tet per permutation of the axes, a path from corner 000 to 111.
  const std::array<std::array<int, 3>, 6> perms{{{0, 1, 2}, {0, 2, 1}, {1, 0, 2}, {1, 2, 0}, {2, 0, 1}, {2, 1, 0}}};
  mesh.T.resize(n * n * n * 6, 4);
  int t = 0;
  for (int k = 0; k < n; ++k)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i)
        for (const auto& p : perms) {
          std::array<int, 3> c{i, j, k};
          Eigen::Vector4i tet;
          tet[0] = id(c[0], c[1], c[2]);
          for (int s = 0; s < 3; ++s) {
            ++c[p[s]];
            tet[s + 1] = id(c[0], c[1], c[2]);
          }
          if (signed_volume(mesh.V, tet) < 0) std::swap(tet[2], tet[3]);
          mesh.T.row(t++) = tet.transpose();
        }
  // Jitter after orienting on the regular grid: the orientation stays consistent, and a
  // jitter large enough to fold a tet gives a genuinely inverted tet (untangling tests).
  if (jitter > 0) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> uni(-1.0, 1.0);
    for (int k = 1; k < n; ++k)
      for (int j = 1; j < n; ++j)
        for (int i = 1; i < n; ++i) mesh.V.row(id(i, j, k)) += jitter * h * Eigen::RowVector3d(uni(rng), uni(rng), uni(rng));
  }
  return mesh;
}

TetMesh ball_mesh(int n) {
  TetMesh mesh = cube_mesh(n);
  for (int v = 0; v < mesh.V.rows(); ++v) {
    const Eigen::Vector3d p = 2.0 * mesh.V.row(v).transpose() - Eigen::Vector3d::Ones();
    const double r2 = p.norm();
    const double scale = r2 > 0 ? p.cwiseAbs().maxCoeff() / r2 : 1.0;
    mesh.V.row(v) = (scale * p).transpose();
  }
  return mesh;
}

TetMesh random_tet(unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> uni(-1.0, 1.0);
  TetMesh mesh;
  mesh.T.resize(1, 4);
  mesh.T << 0, 1, 2, 3;
  for (;;) {
    mesh.V.resize(4, 3);
    for (int i = 0; i < 4; ++i) mesh.V.row(i) = Eigen::RowVector3d(uni(rng), uni(rng), uni(rng));
    double vol = signed_volume(mesh.V, mesh.T.row(0).transpose());
    if (vol < 0) {
      mesh.V.row(0).swap(mesh.V.row(1));
      vol = -vol;
    }
    if (vol > 0.05) return mesh;
  }
}

int run_command(const std::string& command, std::string* output) {
  FILE* pipe = popen((command + " 2>&1").c_str(), "r");
  if (!pipe) return -1;
  std::string text;
  std::array<char, 4096> buffer{};
  size_t got;
  while ((got = fread(buffer.data(), 1, buffer.size(), pipe)) > 0) text.append(buffer.data(), got);
  const int status = pclose(pipe);
  if (output) *output = text;
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

int run_command(const std::string& command, std::string& out, std::string& err) {
  const std::string dir = temp_dir();
  const std::string out_path = dir + "/stdout", err_path = dir + "/stderr";
  const std::string line = "( " + command + " ) >" + out_path + " 2>" + err_path + " </dev/null";
  const int status = std::system(line.c_str());
  out = slurp(out_path);
  err = slurp(err_path);
  std::error_code ec;
  fs::remove_all(dir, ec);
  if (status == -1) return -1;
  if (WIFSIGNALED(status)) return 128 + WTERMSIG(status);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

std::string tool(const std::string& name) { return tool_dir() + "/" + name; }

std::string source_dir() {
  const char* env = std::getenv("DIHEDRA_SOURCE");
  return env && *env ? env : ".";
}

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

void spit(const std::string& path, const std::string& text) { std::ofstream(path, std::ios::binary) << text; }

TriangleMesh icosphere(int levels) {
  const double t = (1 + std::sqrt(5.0)) / 2;
  std::vector<Eigen::Vector3d> V{{-1, t, 0}, {1, t, 0}, {-1, -t, 0}, {1, -t, 0}, {0, -1, t}, {0, 1, t},
                                 {0, -1, -t}, {0, 1, -t}, {t, 0, -1}, {t, 0, 1}, {-t, 0, -1}, {-t, 0, 1}};
  std::vector<Eigen::Vector3i> F{{0, 11, 5}, {0, 5, 1}, {0, 1, 7}, {0, 7, 10}, {0, 10, 11}, {1, 5, 9}, {5, 11, 4},
                                 {11, 10, 2}, {10, 7, 6}, {7, 1, 8}, {3, 9, 4}, {3, 4, 2}, {3, 2, 6}, {3, 6, 8},
                                 {3, 8, 9}, {4, 9, 5}, {2, 4, 11}, {6, 2, 10}, {8, 6, 7}, {9, 8, 1}};
  for (auto& v : V) v.normalize();
  for (int l = 0; l < levels; ++l) {
    std::map<std::pair<int, int>, int> mid;
    const auto midpoint = [&](int a, int b) {
      const auto key = std::minmax(a, b);
      const auto it = mid.find(key);
      if (it != mid.end()) return it->second;
      V.push_back((V[a] + V[b]).normalized());
      return mid[key] = static_cast<int>(V.size()) - 1;
    };
    std::vector<Eigen::Vector3i> next;
    for (const auto& f : F) {
      const int a = midpoint(f[0], f[1]), b = midpoint(f[1], f[2]), c = midpoint(f[2], f[0]);
      next.insert(next.end(), {{f[0], a, c}, {f[1], b, a}, {f[2], c, b}, {a, b, c}});
    }
    F = next;
  }
  TriangleMesh m;
  m.V.resize(static_cast<Eigen::Index>(V.size()), 3);
  m.F.resize(static_cast<Eigen::Index>(F.size()), 3);
  for (std::size_t i = 0; i < V.size(); ++i) m.V.row(static_cast<Eigen::Index>(i)) = V[i].transpose();
  for (std::size_t i = 0; i < F.size(); ++i) m.F.row(static_cast<Eigen::Index>(i)) = F[i].transpose();
  return m;
}

std::string medit_text(const std::vector<std::array<double, 3>>& v, const std::vector<std::array<int, 4>>& t) {
  std::ostringstream s;
  s.precision(17);
  s << "MeshVersionFormatted 2\nDimension 3\nVertices\n" << v.size() << "\n";
  for (const auto& p : v) s << p[0] << ' ' << p[1] << ' ' << p[2] << " 0\n";
  s << "Tetrahedra\n" << t.size() << "\n";
  for (const auto& q : t) s << q[0] << ' ' << q[1] << ' ' << q[2] << ' ' << q[3] << " 0\n";
  s << "End\n";
  return s.str();
}

TetMesh tets_with_centroid(const TetMesh& m, const std::function<bool(const Eigen::RowVector3d&)>& keep) {
  std::vector<Eigen::Index> kept;
  for (Eigen::Index t = 0; t < m.T.rows(); ++t) {
    Eigen::RowVector3d c = Eigen::RowVector3d::Zero();
    for (int i = 0; i < 4; ++i) c += m.V.row(m.T(t, i)) / 4.0;
    if (keep(c)) kept.push_back(t);
  }
  std::vector<int> id(static_cast<std::size_t>(m.V.rows()), -1);
  int n = 0;
  for (const Eigen::Index t : kept)
    for (int i = 0; i < 4; ++i)
      if (id[m.T(t, i)] < 0) id[m.T(t, i)] = n++;
  TetMesh out;
  out.V.resize(n, 3);
  for (Eigen::Index v = 0; v < m.V.rows(); ++v)
    if (id[v] >= 0) out.V.row(id[v]) = m.V.row(v);
  out.T.resize(static_cast<Eigen::Index>(kept.size()), 4);
  for (std::size_t k = 0; k < kept.size(); ++k)
    for (int i = 0; i < 4; ++i) out.T(static_cast<Eigen::Index>(k), i) = id[m.T(kept[k], i)];
  return out;
}

TetMesh thin_tet(double height) {
  TetMesh m;
  m.V.resize(4, 3);
  m.V << 0, 0, 0, 1, 0, 0, 0, 1, 0, 0.3, 0.3, height;
  m.T.resize(1, 4);
  m.T << 0, 1, 2, 3;
  return m;
}

} // namespace dihedra::test
