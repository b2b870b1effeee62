// SPDX-License-Identifier: GPL-3.0-or-later
// Flattening time and peak memory against tet count: TetGen meshes of the unit ball (icosphere
// surface, radius-edge 1.4, min dihedral 12 deg, volume bound for the size), 1 deg of noise
// (seed 1), the default solver. Each size runs in a child process so its peak resident memory
// (getrusage) is its own. Prints the log-log slope of time against tets.
// Usage: flatten_scaling [TETS ...]   (target sizes; default 5000 20000 40000 100000 364000)
//        flatten_scaling --lbfgs ...   (the paper's solver instead)
//        flatten_scaling --history ... (also each run's notes and per-iteration time and violation)
#include "child_process.hpp"
#include "test_support.hpp"

#include <dihedra/angles/summary.hpp>
#include <dihedra/angles/tetrahedralize.hpp>
#include <dihedra/apps/edit.hpp>
#include <dihedra/flatten/flatten.hpp>

#include <fmt/core.h>

#include <chrono>
#include <cmath>
#include <cstring>
#include <map>
#include <sys/resource.h>
#include <unistd.h>
#include <vector>

namespace {

/// A TetGen ball of about `target` tets.
dihedra::TetMesh ball(long target) {
  dihedra::angles::TetrahedralizeOptions o;
  o.min_dihedral_deg = 12;
  o.max_volume = 4.18879 / target * 2.0;  // ball volume / count; TetGen's quality refinement adds about as many
  const int levels = std::clamp(static_cast<int>(std::lround(std::log(std::pow(target, 2.0 / 3) / 8) / std::log(4.0))), 1, 6);
  return dihedra::angles::tetrahedralize(dihedra::test::icosphere(levels), o);
}

struct Row {
  long tets = 0;
  double seconds = 0, distance = 0, violation = 0;
  int iterations = 0, phases = 0, converged = 0;
  long peak_kib = 0;
  char solver[48] = {};
};

bool g_history = false;

Row run(long target, bool lbfgs) {
  const dihedra::TetMesh mesh = ball(target);
  dihedra::format::AngleField field = dihedra::angles::angle_field_of(mesh);
  dihedra::apps::jitter(field, 1.0, 1);
  dihedra::flatten::Options o;
  if (lbfgs) o.solver = dihedra::flatten::Solver::lbfgs;
  const auto r = dihedra::flatten::flatten(field, o);
  if (g_history) {
    for (const auto& note : r.notes) fmt::print("  note: {}\n", note);
    for (const auto& p : r.history)
      fmt::print("  phase {} it {:>3} t {:>7.2f} s  E {:.10e}  max violation {:.2e}\n", p.phase, p.iteration, p.seconds,
                 p.energy, p.max_violation);
    std::fflush(stdout);
  }
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  Row row{static_cast<long>(mesh.T.rows()), r.seconds, r.distance, std::max(r.violations.max_equality(), r.violations.max_inequality()),
          r.iterations, r.phases, r.converged ? 1 : 0, usage.ru_maxrss, {}};
  std::snprintf(row.solver, sizeof row.solver, "%s", r.solver.c_str());
  return row;
}

} // namespace

int main(int argc, char** argv) {
  std::vector<long> sizes;
  bool lbfgs = false;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--lbfgs")) lbfgs = true;
    else if (!std::strcmp(argv[i], "--history")) g_history = true;
    else sizes.push_back(static_cast<long>(dihedra::test::bench_number_or_exit("size", argv[i], true)));
  }
  if (sizes.empty()) sizes = {5000, 20000, 40000, 100000, 364000};
  fmt::print("{:>8} {:>9} {:>6} {:>6} {:>9} {:>12} {:>10} {:>10}  solver\n", "tets", "seconds", "phases", "iters",
             "converged", "f", "violation", "peak MiB");
  std::vector<double> lx, ly;
  for (const long n : sizes) {
    Row r;
    if (!dihedra::test::run_in_child([&] { return run(n, lbfgs); }, r)) {
      fmt::print("{:>8} failed\n", n);
      continue;
    }
    fmt::print("{:>8} {:>9.2f} {:>6} {:>6} {:>9} {:>12.6g} {:>10.2e} {:>10.1f}  {}\n", r.tets, r.seconds, r.phases,
               r.iterations, r.converged, r.distance, r.violation, r.peak_kib / 1024.0, r.solver);
    std::fflush(stdout);
    lx.push_back(std::log(static_cast<double>(r.tets)));
    ly.push_back(std::log(r.seconds));
  }
  if (lx.size() >= 2) {
    const double n = static_cast<double>(lx.size());
    double sx = 0, sy = 0, sxx = 0, sxy = 0;
    for (std::size_t i = 0; i < lx.size(); ++i) {
      sx += lx[i]; sy += ly[i]; sxx += lx[i] * lx[i]; sxy += lx[i] * ly[i];
    }
    fmt::print("log-log slope of time against tets: {:.3f}\n", (n * sxy - sx * sy) / (n * sxx - sx * sx));
  }
  return 0;
}
