// SPDX-License-Identifier: GPL-3.0-or-later
// angles-flatten: project an angle field onto angles a flat tet mesh can realize (Sec. 3).
// See docs/tools/angles-flatten.md.
#include "common/cli.hpp"

#include <dihedra/core/file_io.hpp>
#include <dihedra/flatten/flatten.hpp>
#include <dihedra/reconstruct/reconstruct.hpp>

#include <numbers>

namespace {
namespace cli = dihedra::cli;
namespace fl = dihedra::flatten;

/// A progress line on stderr at each phase start and about every two seconds (-v: every iteration).
auto progress_printer() {
  return [last = -10.0, phase = 0](const fl::Progress& p) mutable {
    if (cli::quiet() || (!cli::verbose() && p.phase == phase && p.seconds - last < 2)) return;
    last = p.seconds;
    phase = p.phase;
    std::string families;
    for (int f = 0; f < dihedra::angles::kFamilyCount; ++f)
      if (p.family_violation[f] > 0) families += fmt::format(" {} {:.1e}", dihedra::angles::family_name(static_cast<dihedra::angles::Family>(f)), p.family_violation[f]);
    cli::note("phase {} it {:4d} {:7.2f} s  E {:.4e}  f {:.4e}  max violation {:.2e}{}", p.phase, p.iteration,
              p.seconds, p.energy, p.distance, p.max_violation, cli::verbose() ? families : "");
  };
}

void write_stats(const std::string& path, const fl::Report& r, const fl::Options& o) {
  using V = cli::Stats::Value;  // explicit: a bare double or bool would pick the int overload
  const double deg = 180 / std::numbers::pi;
  cli::Stats s;
  s.set("stage", "angles-flatten");
  s.set("solver", r.solver);
  s.set("converged", V{r.converged});
  s.set("time_limit_reached", V{r.time_limit_reached});
  s.set("options.time_limit", V{o.max_seconds});
  s.set("phases", r.phases);
  s.set("notes", r.notes);
  s.set("iterations", r.iterations);
  s.set("seconds", V{r.seconds});
  s.set("options.theta_b", V{r.theta_bound});
  s.set("options.max_angle_deg", V{r.max_angle * deg});
  s.set("options.relax_bounds", V{o.relax_bounds});
  s.set("relaxed_tets", r.relaxed_tets);
  s.set("min_tet_bound", V{r.min_tet_bound});
  s.set("options.tolerance", V{o.tolerance});
  s.set("options.alpha", V{o.alpha});
  s.set("distance", V{r.distance});
  s.set("rms_change_deg", V{r.rms_change * deg});
  s.set("max_change_deg", V{r.max_change * deg});
  for (int f = 0; f < dihedra::angles::kFamilyCount; ++f)
    s.set(std::string("violations.") + dihedra::angles::family_name(static_cast<dihedra::angles::Family>(f)), V{r.violations.max[f]});
  s.write(path);
}
} // namespace

int main(int argc, char** argv) {
  cli::set_program("angles-flatten");
  fl::Options opt;
  std::string in = "-", out = "-", log_path, stats_path;
  bool best_effort = false, no_immersion = false, no_relax = false, no_pin = false;
  CLI::App app{"angles-flatten: the nearest angle field (Eq. 5) that a tet mesh immersed in R^3 can realize"};
  app.add_option("input", in, "angle field (.daf); '-' reads stdin")->capture_default_str();
  app.add_option("-o,--output", out, "flattened field; '-' writes stdout")->capture_default_str();
  app.add_option("--solver", opt.solver, "gn (default: Gauss-Newton) or lbfgs (the paper's method)")
      ->transform(CLI::CheckedTransformer(std::map<std::string, fl::Solver>{{"gn", fl::Solver::gauss_newton}, {"lbfgs", fl::Solver::lbfgs}}));
  app.add_option("--space", opt.space, "unknowns of gn: auto, positions or lengths")
      ->transform(CLI::CheckedTransformer(std::map<std::string, fl::Space>{{"auto", fl::Space::automatic}, {"positions", fl::Space::positions}, {"lengths", fl::Space::lengths}}));
  app.add_option("--theta-b", opt.theta_bound, "angle bound theta_b in radians [field's BNDS, else 0.1]")->check(cli::Finite);
  double max_angle_deg = -1;
  app.add_option("--max-angle", max_angle_deg, "largest angle allowed, degrees; 0: 180 - theta_b [field's BNDS, else 180 - theta_b]")
      ->check(cli::MaxAngleDegrees);
  app.add_option("--tol", opt.tolerance, "max constraint violation to reach")->capture_default_str()->check(CLI::PositiveNumber);
  app.add_option("--alpha", opt.alpha, "regularization factor of Eq. (6)")->capture_default_str()->check(CLI::PositiveNumber);
  app.add_option("--max-phases", opt.max_phases, "phases (Theta* resets) at most")->capture_default_str()->check(CLI::PositiveNumber);
  app.add_option("--max-iter", opt.max_iterations, "iterations per phase [lbfgs 2000; gn: 100 in phase 1 (up to 1000 while a step still lowers f by 0.01%), 10 in later phases]")->check(CLI::PositiveNumber);
  app.add_option("--lbfgs-memory", opt.lbfgs_memory, "L-BFGS memory")->capture_default_str()->check(CLI::PositiveNumber);
  app.add_flag("--no-immersion", no_immersion, "without a usable VPOS, do not look for an immersion by reconstruction (lengths space / lbfgs instead)");
  app.add_flag("--no-relax", no_relax,
               "never lower theta_b for the tets whose prescriptions leave no room for it (by default a phase that stalls on "
               "bound rows halves those tets' bound, down to theta_b/64, then 0)");
  app.add_flag("--no-pin", no_pin,
               "in positions space, let the fixed vertices (FIXV) move like the others (by default they stay where the start "
               "has them, and the corners and boundary edge sums they fix drop out)");
  app.add_option("--time-limit", opt.max_seconds, "stop after this many seconds of wall-clock time, unconverged (0: no limit); "
                 "with --best-effort the iterate reached is written")->capture_default_str()->check(cli::Finite & CLI::NonNegativeNumber);
  app.add_flag("--best-effort", best_effort, "write the best solution (with a warning) even if the tolerance is not met");
  app.add_option("--log", log_path, "write the convergence history (Figure 1) as CSV");
  app.add_option("--stats", stats_path, "write a JSON summary");
  return cli::run(app, argc, argv, [&] {
    auto field = dihedra::format::read_angle_field(in);
    if (max_angle_deg >= 0) opt.max_angle = max_angle_deg * std::numbers::pi / 180;
    opt.on_progress = progress_printer();
    opt.relax_bounds = !no_relax;
    opt.pin_fixed_vertices = !no_pin;
    if (!no_immersion) opt.immersion = dihedra::reconstruct::positions_for_flattening;  // Sec. 4 as the hook
    const fl::Report rep = cli::on_input(in, [&] { return fl::flatten(field, opt); });
    for (const auto& n : rep.notes) cli::note("{}", n);
    if (!log_path.empty()) {
      dihedra::OutputFile log(log_path, false);
      log.stream() << fl::history_csv(rep.history);
      log.commit();
    }
    write_stats(stats_path, rep, opt);
    const double worst = std::max(rep.violations.max_equality(), rep.violations.max_inequality());
    cli::note("{}: {} phases, {} iterations, {:.2f} s, f {:.6g}, rms change {:.3f} deg, max violation {:.2e}",
              rep.solver, rep.phases, rep.iterations, rep.seconds, rep.distance, rep.rms_change * 180 / std::numbers::pi, worst);
    if (!rep.converged) {
      for (const auto& w : rep.worst)
        cli::warn("still violated: {} {} by {:.3e}", dihedra::angles::family_name(w.family), w.where, w.violation);
      if (rep.time_limit_reached) cli::warn("stopped by --time-limit {:g} s", opt.max_seconds);
      cli::warn("max violation {:.3e} is above the tolerance {:.1e}{}", worst, opt.tolerance,
                best_effort ? "; writing the best solution (--best-effort)" : "; nothing written (see --best-effort)");
      if (!best_effort) return cli::not_converged;
    }
    field.provenance.push_back(cli::invocation(argc, argv));
    field.provenance.push_back(fmt::format("angles-flatten: {} theta_b {} tol {:g} alpha {:g}: {} after {} phases, max violation {:.2e}",
                                           rep.solver, rep.theta_bound, opt.tolerance, opt.alpha,
                                           rep.converged ? "converged" : "NOT converged", rep.phases, worst));
    dihedra::format::write_angle_field(out, field);
    return rep.converged ? cli::ok : cli::not_converged;
  });
}
