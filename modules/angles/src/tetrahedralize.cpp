// SPDX-License-Identifier: GPL-3.0-or-later
// The only file that includes tetgen.h.
#include <dihedra/angles/tetrahedralize.hpp>
#include <dihedra/core/errors.hpp>

#include <fmt/core.h>
#include <tetgen.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstring>
#include <poll.h>
#include <sys/wait.h>
#include <unistd.h>
#include <vector>

namespace dihedra::angles {

std::string tetgen_switches(const TetrahedralizeOptions& options) {
  // p: piecewise linear complex input; z: 0-based output; Q: quiet; Y: keep the surface.
  std::string s = "pzQ";
  if (options.preserve_surface) s += "Y";
  if (options.radius_edge_ratio > 0) {
    s += fmt::format("q{}", options.radius_edge_ratio);
    if (options.min_dihedral_deg > 0) s += fmt::format("/{}", options.min_dihedral_deg);
  }
  if (options.max_volume > 0) s += fmt::format("a{}", options.max_volume);
  return s + options.extra_switches;
}

namespace {

void check_options(const TetrahedralizeOptions& o) {
  if (!(o.radius_edge_ratio == 0 || (std::isfinite(o.radius_edge_ratio) && o.radius_edge_ratio >= 1.0)))
    throw InvalidInput(fmt::format("tetrahedralize: radius-edge ratio must be 0 (off) or >= 1, got {}", o.radius_edge_ratio));
  if (!(std::isfinite(o.min_dihedral_deg) && o.min_dihedral_deg >= 0 && o.min_dihedral_deg < 30))
    throw InvalidInput(fmt::format("tetrahedralize: minimum dihedral angle must be in [0, 30) degrees, got {}", o.min_dihedral_deg));
  if (!(std::isfinite(o.max_volume) && o.max_volume >= 0))
    throw InvalidInput(fmt::format("tetrahedralize: maximum volume must be >= 0, got {}", o.max_volume));
  if (!(std::isfinite(o.time_limit_seconds) && o.time_limit_seconds >= 0))
    throw InvalidInput(fmt::format("tetrahedralize: time limit must be >= 0 seconds, got {}", o.time_limit_seconds));
  if (o.extra_switches.find_first_not_of("pqaAYzQVfenvgkmrdoCTMSOEFINRBX0123456789./") != std::string::npos)
    throw InvalidInput("tetrahedralize: extra TetGen switches contain characters TetGen does not accept");
}

// Fill a tetgenio with the surface as a PLC: one single-polygon facet per triangle, marker
// = triangle index + 1 (0 means "no marker" to TetGen).
void fill_input(const TriangleMesh& surface, tetgenio& in) {
  in.firstnumber = 0;
  in.numberofpoints = static_cast<int>(surface.V.rows());
  in.pointlist = new REAL[3 * in.numberofpoints];
  for (int i = 0; i < in.numberofpoints; ++i)
    for (int c = 0; c < 3; ++c) in.pointlist[3 * i + c] = surface.V(i, c);
  in.numberoffacets = static_cast<int>(surface.F.rows());
  in.facetlist = new tetgenio::facet[in.numberoffacets];
  in.facetmarkerlist = new int[in.numberoffacets];
  for (int f = 0; f < in.numberoffacets; ++f) {
    tetgenio::facet& facet = in.facetlist[f];
    facet.numberofpolygons = 1;
    facet.polygonlist = new tetgenio::polygon[1];
    facet.numberofholes = 0;
    facet.holelist = nullptr;
    facet.polygonlist[0].numberofvertices = 3;
    facet.polygonlist[0].vertexlist = new int[3];
    for (int c = 0; c < 3; ++c) facet.polygonlist[0].vertexlist[c] = surface.F(f, c);
    in.facetmarkerlist[f] = f + 1;
  }
}

// The child sends its result through a pipe as: int32 status (0 ok, else TetGen's code),
// then int32 counts (points, tets, trifaces), then the arrays (double / int32).
void write_all(int fd, const void* data, size_t bytes) {
  const char* p = static_cast<const char*>(data);
  while (bytes > 0) {
    const ssize_t n = ::write(fd, p, bytes);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) _exit(3);
    p += n;
    bytes -= static_cast<size_t>(n);
  }
}

[[noreturn]] void run_child(int fd, const TriangleMesh& surface, std::string switches) {
  tetgenio in, out;
  fill_input(surface, in);
  std::int32_t status = 0;
  try {
    ::tetrahedralize(switches.data(), &in, &out);
  } catch (int code) {
    status = code == 0 ? 2 : code;
  }
  write_all(fd, &status, sizeof status);
  if (status == 0) {
    const std::int32_t counts[3] = {out.numberofpoints, out.numberoftetrahedra, out.numberoftrifaces};
    write_all(fd, counts, sizeof counts);
    write_all(fd, out.pointlist, sizeof(REAL) * 3 * static_cast<size_t>(out.numberofpoints));
    std::vector<std::int32_t> tets(4 * static_cast<size_t>(out.numberoftetrahedra));
    for (int t = 0; t < out.numberoftetrahedra; ++t)
      for (int c = 0; c < 4; ++c) tets[4 * t + c] = out.tetrahedronlist[t * out.numberofcorners + c];
    write_all(fd, tets.data(), sizeof(std::int32_t) * tets.size());
    std::vector<std::int32_t> faces(4 * static_cast<size_t>(out.numberoftrifaces));
    for (int f = 0; f < out.numberoftrifaces; ++f) {
      for (int c = 0; c < 3; ++c) faces[4 * f + c] = out.trifacelist[3 * f + c];
      faces[4 * f + 3] = out.trifacemarkerlist ? out.trifacemarkerlist[f] : 0;
    }
    write_all(fd, faces.data(), sizeof(std::int32_t) * faces.size());
  }
  ::close(fd);
  _exit(0);
}

// Read everything the child writes, within the time limit (0 = none).
std::vector<char> read_child(int fd, pid_t child, double time_limit) {
  std::vector<char> bytes;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(time_limit);
  char buffer[1 << 16];
  for (;;) {
    int wait_ms = -1;
    if (time_limit > 0) {
      const double left = std::chrono::duration<double>(deadline - std::chrono::steady_clock::now()).count();
      if (left <= 0) {
        ::kill(child, SIGKILL);
        ::waitpid(child, nullptr, 0);
        throw InvalidInput(fmt::format("tetrahedralize: TetGen did not finish within {} s", time_limit));
      }
      wait_ms = static_cast<int>(std::ceil(left * 1000));
    }
    pollfd p{fd, POLLIN, 0};
    const int ready = ::poll(&p, 1, wait_ms);
    if (ready < 0 && errno == EINTR) continue;
    if (ready == 0) continue;  // deadline check above
    const ssize_t n = ::read(fd, buffer, sizeof buffer);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) break;
    bytes.insert(bytes.end(), buffer, buffer + n);
  }
  return bytes;
}

const char* tetgen_reason(int code) {
  // TetGen's terminatetetgen codes (tetgen.h): 1 memory, 2 internal, 3 self-intersection,
  // 4 too small an edge, 5 close facets, 10 input holes.
  switch (code) {
    case 1: return "out of memory";
    case 3: return "the surface intersects itself";
    case 4: return "an edge is too small for TetGen's tolerance";
    case 5: return "two facets are too close to each other";
    case 10: return "the input has a hole or a degenerate facet";
    default: return "internal error";
  }
}

TetMesh parse_child_output(const std::vector<char>& bytes) {
  size_t at = 0;
  auto take = [&](void* dst, size_t n) {
    if (at + n > bytes.size()) throw InvalidInput("tetrahedralize: TetGen's result was cut short");
    std::memcpy(dst, bytes.data() + at, n);
    at += n;
  };
  std::int32_t status = 0, counts[3] = {0, 0, 0};
  take(&status, sizeof status);
  if (status != 0) throw InvalidInput(fmt::format("tetrahedralize: TetGen rejected the surface ({}, code {})", tetgen_reason(status), status));
  take(counts, sizeof counts);
  if (counts[1] <= 0) throw InvalidInput("tetrahedralize: TetGen produced no tetrahedra (is the surface closed?)");
  TetMesh mesh;
  mesh.V.resize(counts[0], 3);
  take(mesh.V.data(), sizeof(double) * 3 * static_cast<size_t>(counts[0]));
  std::vector<std::int32_t> tets(4 * static_cast<size_t>(counts[1])), faces(4 * static_cast<size_t>(counts[2]));
  take(tets.data(), sizeof(std::int32_t) * tets.size());
  take(faces.data(), sizeof(std::int32_t) * faces.size());
  mesh.T = Eigen::Map<const TetIndices>(tets.data(), counts[1], 4);
  mesh.F.resize(counts[2], 3);
  mesh.face_refs.resize(counts[2]);
  for (int f = 0; f < counts[2]; ++f) {
    for (int c = 0; c < 3; ++c) mesh.F(f, c) = faces[4 * f + c];
    mesh.face_refs[f] = faces[4 * f + 3] - 1;
  }
  return mesh;
}

// TetGen's vertex order gives det < 0 for its "positive" tets in some versions; make every
// tet positive in our convention (dot(cross(b-a, c-a), d-a) > 0) by swapping two vertices.
void orient_positively(TetMesh& mesh) {
  for (int t = 0; t < mesh.T.rows(); ++t) {
    const Eigen::Vector4i tet = mesh.T.row(t).transpose();
    if (signed_volume(mesh.V, tet) < 0) std::swap(mesh.T(t, 2), mesh.T(t, 3));
  }
}

// With -Y the tet boundary must be the input surface, triangle for triangle; anything else
// means the surface was not closed (TetGen then meshes the hull) or TetGen had to change it.
void check_boundary_is_surface(const TetMesh& mesh, const TriangleMesh& surface) {
  auto sorted = [](const TriIndices& F) {
    std::vector<std::array<int, 3>> s(static_cast<size_t>(F.rows()));
    for (int f = 0; f < F.rows(); ++f) {
      s[f] = {F(f, 0), F(f, 1), F(f, 2)};
      std::sort(s[f].begin(), s[f].end());
    }
    std::sort(s.begin(), s.end());
    return s;
  };
  if (sorted(boundary_faces(mesh.T)) != sorted(surface.F))
    throw InvalidInput("tetrahedralize: the tet boundary differs from the input surface: is the surface closed and free of duplicate triangles?");
}

} // namespace

TetMesh tetrahedralize(const TriangleMesh& surface, const TetrahedralizeOptions& options) {
  check_options(options);
  if (surface.F.rows() < 4) throw InvalidInput("tetrahedralize: a closed surface needs at least 4 triangles");
  int fds[2];
  if (::pipe(fds) != 0) throw InvalidInput(std::string("tetrahedralize: cannot create a pipe: ") + std::strerror(errno));
  const pid_t child = ::fork();
  if (child < 0) throw InvalidInput(std::string("tetrahedralize: cannot start TetGen: ") + std::strerror(errno));
  if (child == 0) {
    ::close(fds[0]);
    run_child(fds[1], surface, tetgen_switches(options));
  }
  ::close(fds[1]);
  std::vector<char> bytes;
  try {
    bytes = read_child(fds[0], child, options.time_limit_seconds);
  } catch (...) {
    ::close(fds[0]);
    throw;
  }
  ::close(fds[0]);
  int wstatus = 0;
  while (::waitpid(child, &wstatus, 0) < 0 && errno == EINTR) {}
  if (WIFSIGNALED(wstatus))
    throw InvalidInput(fmt::format("tetrahedralize: TetGen crashed on this surface (signal {}); the surface probably intersects itself",
                                   WTERMSIG(wstatus)));
  TetMesh mesh = parse_child_output(bytes);
  orient_positively(mesh);
  if (options.preserve_surface) check_boundary_is_surface(mesh, surface);
  return mesh;
}

} // namespace dihedra::angles
