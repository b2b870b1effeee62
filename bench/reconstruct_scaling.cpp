// SPDX-License-Identifier: GPL-3.0-or-later
// Reconstruction time and peak memory against tet count on one shape (the generated ball) at
// several resolutions, with the log-log slope. Each resolution runs in a child process so its
// peak resident memory (getrusage) is its own.
// Usage: reconstruct_scaling [n ...]   (ball resolution; 6 n^3 tets; default 10 16 22 28 37)
#include "child_process.hpp"
#include "test_support.hpp"

#include <dihedra/angles/summary.hpp>
#include <dihedra/reconstruct/reconstruct.hpp>

#include <fmt/core.h>

#include <cmath>
#include <cstdlib>
#include <sys/resource.h>
#include <unistd.h>
#include <vector>

namespace {
struct Row {
  long tets = 0, vertices = 0;
  double seconds = 0, cpu = 0, factor = 0, iterations_s = 0, rel_error = 0;
  int iterations = 0, inverted = 0, converged = 0;
  long peak_kib = 0;
};

double cpu_seconds() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return u.ru_utime.tv_sec + u.ru_stime.tv_sec + 1e-6 * (u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

Row run(int n) {
  const dihedra::TetMesh mesh = dihedra::test::ball_mesh(n);
  const dihedra::format::AngleField field = dihedra::angles::angle_field_of(mesh);
  const double cpu0 = cpu_seconds();
  const auto r = dihedra::reconstruct::reconstruct(field).report;
  const double cpu = cpu_seconds() - cpu0;
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return {static_cast<long>(mesh.T.rows()), static_cast<long>(mesh.V.rows()), r.seconds.total, cpu, r.seconds.factor,
          r.seconds.iterations, r.source_rms / r.source_diagonal, r.iterations, r.n_inverted, r.converged ? 1 : 0,
          usage.ru_maxrss};
}

} // namespace

int main(int argc, char** argv) {
  std::vector<int> sizes;
  for (int i = 1; i < argc; ++i) sizes.push_back(static_cast<int>(dihedra::test::bench_number_or_exit("size", argv[i], true)));
  if (sizes.empty()) sizes = {10, 16, 22, 28, 37};
  fmt::print("# spectral reconstruction of the generated ball (test::ball_mesh), angles of the exact mesh\n");
  fmt::print("# total_s is wall time of reconstruct(); cpu_s its user+system time over all threads\n");
  fmt::print("{:>9} {:>8} {:>9} {:>8} {:>8} {:>8} {:>5} {:>9} {:>10} {:>8}\n", "tets", "verts", "total_s", "cpu_s",
             "factor_s", "iter_s", "iter", "peak_MiB", "rms/diag", "inverted");
  std::vector<double> lx, ly;
  for (int n : sizes) {
    Row r;
    if (!dihedra::test::run_in_child([&] { return run(n); }, r)) {
      fmt::print(stderr, "reconstruct_scaling: run n={} failed\n", n);
      return 1;
    }
    fmt::print("{:>9} {:>8} {:>9.3f} {:>8.3f} {:>8.3f} {:>8.3f} {:>5} {:>9.1f} {:>10.2e} {:>8}{}\n", r.tets, r.vertices,
               r.seconds, r.cpu, r.factor, r.iterations_s, r.iterations, r.peak_kib / 1024.0, r.rel_error, r.inverted,
               r.converged ? "" : "  (not converged)");
    lx.push_back(std::log(static_cast<double>(r.tets)));
    ly.push_back(std::log(r.seconds));
  }
  // Least-squares slope of log(time) against log(tets).
  const double k = static_cast<double>(lx.size());
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  for (size_t i = 0; i < lx.size(); ++i) {
    sx += lx[i];
    sy += ly[i];
    sxx += lx[i] * lx[i];
    sxy += lx[i] * ly[i];
  }
  if (lx.size() >= 2) fmt::print("log-log slope of time against tets: {:.2f}\n", (k * sxy - sx * sy) / (k * sxx - sx * sx));
  return 0;
}
