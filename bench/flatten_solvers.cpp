// SPDX-License-Identifier: GPL-3.0-or-later
// The default flattening solver (Gauss-Newton) against the paper's method (--solver lbfgs) on
// the same inputs, both run to the same tolerance, side by side: times, ratio, distance to the
// input (f of Eq. 5) and residuals.
// Usage: flatten_solvers [MESH] [--degrees D] [--regular] [--no-lbfgs] [--tol T]
//   MESH      a tet mesh (default ../shared/data/tet/dolphin_ipc_36k.msh, else a generated ball)
//   --degrees Gaussian noise on every angle (default 1; the input of mesh2angles | angles-edit jitter)
//   --regular connectivity shape instead: every angle acos(1/3), no source positions (Sec. 5.3)
#include "test_support.hpp"

#include <dihedra/angles/summary.hpp>
#include <dihedra/apps/edit.hpp>
#include <dihedra/flatten/flatten.hpp>
#include <dihedra/format/mesh_io.hpp>
#include <dihedra/reconstruct/reconstruct.hpp>

#include <fmt/core.h>

#include <cstring>
#include <filesystem>
#include <string>

namespace {

struct Run {
  dihedra::flatten::Report report;
  double max_violation = 0;
};

Run run(dihedra::format::AngleField field, dihedra::flatten::Solver solver, double tol) {
  dihedra::flatten::Options o;
  o.solver = solver;
  o.tolerance = tol;
  o.immersion = dihedra::reconstruct::positions_for_flattening;  // as angles-flatten does (unused by lbfgs)
  int last_phase = 0;
  o.on_progress = [&last_phase](const dihedra::flatten::Progress& p) {
    if (p.phase != last_phase || p.total_iterations % 500 == 0)
      fmt::print(stderr, "  phase {} it {:5d}  {:8.2f} s  E {:.4e}  f {:.4e}  max violation {:.2e}\n", p.phase,
                 p.iteration, p.seconds, p.energy, p.distance, p.max_violation);
    last_phase = p.phase;
  };
  Run r;
  r.report = dihedra::flatten::flatten(field, o);
  r.max_violation = std::max(r.report.violations.max_equality(), r.report.violations.max_inequality());
  return r;
}

void print(const char* name, const Run& r) {
  fmt::print("{:<8} {:<28} converged {:<5} phases {:2d} iterations {:6d}  {:9.3f} s  f {:.6g}  rms change {:.4f} deg  "
             "max violation {:.2e}\n",
             name, r.report.solver, r.report.converged, r.report.phases, r.report.iterations, r.report.seconds,
             r.report.distance, r.report.rms_change * 180 / 3.14159265358979, r.max_violation);
  for (const auto& note : r.report.notes) fmt::print("         note: {}\n", note);
}

} // namespace

int main(int argc, char** argv) {
  std::string path;
  double degrees = 1, tol = 1e-7;
  bool regular = false, with_lbfgs = true;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--degrees") && i + 1 < argc) degrees = dihedra::test::bench_option_value(argv, i);
    else if (!std::strcmp(argv[i], "--tol") && i + 1 < argc) tol = dihedra::test::bench_option_value(argv, i);
    else if (!std::strcmp(argv[i], "--regular")) regular = true;
    else if (!std::strcmp(argv[i], "--no-lbfgs")) with_lbfgs = false;
    else path = argv[i];
  }
  if (path.empty()) {
    const auto data = dihedra::test::shared_data();
    const std::string dolphin = data ? *data + "/tet/dolphin_ipc_36k.msh" : "";
    if (!dolphin.empty() && std::filesystem::exists(dolphin)) path = dolphin;
  }
  const dihedra::TetMesh mesh = path.empty() ? dihedra::test::ball_mesh(18) : dihedra::format::read_tet_mesh(path);
  dihedra::format::AngleField field = dihedra::angles::angle_field_of(mesh);
  if (regular) dihedra::apps::make_regular(field);
  else dihedra::apps::jitter(field, degrees, 1);
  fmt::print("input: {} ({} tets, {} vertices), {}, tolerance {:g}\n", path.empty() ? "ball_mesh(18)" : path,
             mesh.T.rows(), mesh.V.rows(),
             regular ? std::string("connectivity shape (regular angles, no VPOS)") : fmt::format("jitter {} deg seed 1", degrees),
             tol);
  fmt::print(stderr, "gauss-newton:\n");
  const Run gn = run(field, dihedra::flatten::Solver::gauss_newton, tol);
  print("default", gn);
  if (!with_lbfgs) return 0;
  fmt::print(stderr, "lbfgs:\n");
  const Run lb = run(field, dihedra::flatten::Solver::lbfgs, tol);
  print("lbfgs", lb);
  fmt::print("speed-up (lbfgs time / default time): {:.1f}x   f ratio (default / lbfgs): {:.4f}\n",
             lb.report.seconds / gn.report.seconds, gn.report.distance / lb.report.distance);
  return gn.report.converged ? 0 : 3;
}
