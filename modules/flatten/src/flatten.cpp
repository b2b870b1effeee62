// SPDX-License-Identifier: GPL-3.0-or-later
// The multi-phase penalty method of Sec. 3: each phase minimizes energy (6) for the current
// Theta*, then Theta* is reset to the solution, until every constraint holds to the tolerance.
#include <dihedra/flatten/flatten.hpp>

#include "energy.hpp"
#include "gauss_newton.hpp"
#include "lbfgs.hpp"
#include "problem.hpp"
#include "spaces.hpp"
#include <dihedra/flatten/untangle.hpp>

#include <dihedra/core/errors.hpp>
#include <numbers>

#include <fmt/core.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <memory>
#include <optional>

namespace dihedra::flatten {

const char* solver_name(Solver solver) { return solver == Solver::lbfgs ? "lbfgs" : "gn"; }

std::string history_csv(const std::vector<Progress>& history) {
  std::string csv = "phase,iteration,total_iterations,seconds,energy,distance,max_violation";
  for (int f = 0; f < angles::kFamilyCount; ++f) csv += fmt::format(",{}", angles::family_name(static_cast<angles::Family>(f)));
  csv += '\n';
  for (const Progress& p : history) {
    csv += fmt::format("{},{},{},{:.6f},{:.17g},{:.17g},{:.17g}", p.phase, p.iteration, p.total_iterations, p.seconds,
                       p.energy, p.distance, p.max_violation);
    for (const double v : p.family_violation) csv += fmt::format(",{:.6g}", v);
    csv += '\n';
  }
  return csv;
}

namespace {

using detail::Problem;
constexpr double kInfinity = std::numeric_limits<double>::infinity();

/// Gauss-Newton steps per phase after the first (unless Options::max_iterations is set).
constexpr int kLaterPhaseSteps = 10;
/// A later phase ends when a step leaves more than this fraction of the largest violation.
constexpr double kLaterPhaseProgress = 0.5;
/// Gauss-Newton's later phases weigh the objective (the distance to the previous phase's
/// solution) this much less than the phase before, down to kMinLaterAlpha x alpha. A reset of
/// Theta* leaves a residual that shrinks by about alpha w / (alpha w + |grad|^2) per phase, slow
/// where a row barely moves with the unknowns (untangling hammer_ipc_10k: 3.3x per phase, phases
/// 6 to 12 spent on 1e-4 -> 1e-7).
constexpr double kLaterPhaseAlpha = 0.1;
constexpr double kMinLaterAlpha = 1e-3;
/// In positions space the structural constraints (cell, facet, interior edge) hold exactly, so
/// alpha only weighs f against the prescriptions and bounds: phase 1 runs at this many times
/// alpha, and each later phase at kLaterPhaseAlpha of the one before (a continuation down to
/// alpha and on to kMinLaterAlpha x alpha). The penalty rows then weigh 1e3, not 1e6, more than
/// the objective, and the damped systems are that much better conditioned (polycube of a 37k-tet
/// TetGen sphere from VPOS: 25 steps, flatten 8.6 s, against 102 steps, 30.1 s, in one sweep;
/// the same smallest and largest angles). The solution hardly depends on alpha there: phase 1
/// at 1e-6, 1e-5, 1e-4 and 1e-3 all end at distance 3730 to the input.
constexpr double kPositionsFirstAlpha = 1e3;
/// A phase of that continuation ends after two steps that each lower E by less than this
/// fraction (GaussNewtonSettings::relative_decrease): E is then mostly alpha f, and the next
/// phase resets Theta* anyway (37k-tet sphere: phase 1 spent steps 10 to 20, 3.7 s, lowering E
/// by 0.15%; with 1e-2 it ends at step 9, flatten 6.6 s against 10.4 s, distance 3742 against
/// 3731).
constexpr double kContinuationDecrease = 1e-2;
/// Gauss-Newton in positions space hands over (flatten(): angle-space bursts, then afresh) after
/// this many phases in a row that neither halve the violation nor relax a bound.
constexpr int kMaxIdlePhases = 3;

/// Progress bookkeeping shared by both solvers.
/// Thrown by Recorder::record past Options::max_seconds, with the iterate it was given (the
/// solvers' own copies of theta are only brought up to date at the end of a phase).
struct TimeLimitReached {
  DihedralAngles theta;
};

struct Recorder {
  Recorder(const Options& o, const DihedralAngles& in) : options(o), input(in) {}
  const Options& options;
  const DihedralAngles& input;
  std::chrono::steady_clock::time_point start = std::chrono::steady_clock::now();
  std::vector<Progress> history;
  int total_iterations = 0;

  double seconds() const { return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(); }
  void record(int phase, int iteration, double energy, const DihedralAngles& theta, const angles::Violations& v) {
    Progress p;
    p.phase = phase;
    p.iteration = iteration;
    p.total_iterations = total_iterations;
    p.seconds = seconds();
    p.energy = energy;
    p.distance = detail::objective(theta, input);
    p.family_violation = v.max;
    p.max_violation = detail::max_violation(v);
    history.push_back(p);
    if (options.on_progress) options.on_progress(p);
    if (options.max_seconds > 0 && p.seconds > options.max_seconds) throw TimeLimitReached{theta};
  }
};

/// Where a solver stands after its phases.
struct Outcome {
  bool converged = false;
  int phases = 0;
};

// ---- the paper's method -----------------------------------------------------------------

/// Energy (6) over the angles as a SmoothFunction of the flattened angle vector.
class AngleFunction final : public detail::SmoothFunction {
public:
  explicit AngleFunction(detail::AngleEnergy& energy, int n_tets) : energy_(energy), theta_(n_tets, 6) {}
  double value(const Eigen::VectorXd& x) override {
    detail::as_vector(theta_) = x;
    return energy_.value(theta_);
  }
  void gradient(Eigen::VectorXd& g) override { energy_.gradient(g); }
  bool hessian_diagonal(Eigen::VectorXd& D) override {
    energy_.gauss_newton_diagonal(D);
    return true;
  }
private:
  detail::AngleEnergy& energy_;
  DihedralAngles theta_;
};

/// End of a phase that did not reach the tolerance: relax the bounds that hold it up when the
/// phase failed to halve the largest violation (Options::relax_bounds). `phase_in_run` counts
/// the phases of this solver, 1-based; the first is exempt (it minimizes f and may end far off).
bool relax_stalled_bounds(Problem& problem, const DihedralAngles& theta, const Options& o, int phase_in_run, double start_violation,
                          double end_violation, std::vector<std::string>& notes) {
  if (!o.relax_bounds || phase_in_run < 2 || end_violation <= kLaterPhaseProgress * start_violation) return false;
  const int relaxed = problem.relax_bounds(theta, o.tolerance, end_violation);
  if (relaxed == 0) return false;
  notes.push_back(fmt::format("phase {}: stalled at {:.3g}; theta_b halved for {} tets ({} in all, lowest bound {:.4g})", phase_in_run,
                              end_violation, relaxed, problem.n_relaxed_tets(), problem.min_tet_bound()));
  return true;
}

/// `after_phase` (optional) is called at the end of every phase that did not reach the tolerance;
/// true ends the run there (the caller continues with another solver).
Outcome run_lbfgs(Problem& problem, DihedralAngles& theta, const Options& o, Recorder& rec, int first_phase,
                  std::vector<std::string>& notes, const std::function<bool(const DihedralAngles&)>& after_phase = {}) {
  Outcome out;
  detail::AngleEnergy energy(problem);
  AngleFunction fn(energy, problem.n_tets());
  detail::LbfgsSettings s;
  s.memory = o.lbfgs_memory;
  s.max_iterations = o.max_iterations > 0 ? o.max_iterations : 2000;
  for (int phase = first_phase; phase < first_phase + o.max_phases; ++phase) {
    out.phases = phase;
    energy.set_target(theta);  // phase 1: the input; later: the previous solution (Sec. 3)
    Eigen::VectorXd x = detail::as_vector(theta);
    const double start_energy = energy.value(theta);  // before violations(): it sets them
    rec.record(phase, 0, start_energy, theta, energy.violations());
    const double start_violation = detail::max_violation(energy.violations());
    if (start_violation < o.tolerance) {  // already feasible
      out.converged = true;
      return out;
    }
    bool reached = false;
    const auto monitor = [&](int iteration, const Eigen::VectorXd& xk, double E) {
      ++rec.total_iterations;
      detail::as_vector(theta) = xk;
      const auto v = energy.violations();  // the last evaluation is the accepted point
      rec.record(phase, iteration, E, theta, v);
      reached = detail::max_violation(v) < o.tolerance;
      return reached;
    };
    const auto result = detail::minimize_lbfgs(fn, x, s, monitor);
    detail::as_vector(theta) = x;
    if (reached) {
      out.converged = true;
      return out;
    }
    energy.value(theta);
    const bool relaxed = relax_stalled_bounds(problem, theta, o, phase - first_phase + 1, start_violation,
                                              detail::max_violation(energy.violations()), notes);
    if (after_phase && after_phase(theta)) return out;
    if (result.stalled && result.iterations == 0 && !relaxed) break;
  }
  return out;
}

// ---- Gauss-Newton in a reduced space ------------------------------------------------------

/// Log-length space (any manifold mesh), or nullptr with the reason in `notes`.
std::unique_ptr<detail::ReducedSpace> length_space(const Problem& problem, std::vector<std::string>& notes) {
  if (!problem.topology().report.manifold) {
    notes.push_back("lengths not used: the mesh is not manifold");
    return nullptr;
  }
  auto space = std::make_unique<detail::LengthSpace>(problem, problem.field().angles);
  if (space->start_fraction() < 1)
    notes.push_back(fmt::format("lengths start: {:.0f}% of the fitted lengths kept to keep every tet valid",
                                100 * space->start_fraction()));
  return space;
}

/// Per vertex: a fixed vertex of the field (FIXV) that `V` already has at its fixed position
/// (to 1e-12 of the extent of V; the fixed-vertex reconstruction puts them there exactly).
/// Empty when there is none.
std::vector<char> pinned_vertices(const format::AngleField& field, const Positions& V) {
  if (field.fixed_vertices.empty()) return {};
  const double extent = (V.colwise().maxCoeff() - V.colwise().minCoeff()).norm();
  std::vector<char> pinned(static_cast<std::size_t>(V.rows()), 0);
  bool any = false;
  for (const auto& f : field.fixed_vertices) {
    if (f.vertex < 0 || f.vertex >= V.rows()) continue;
    const bool there = (V.row(f.vertex).transpose() - f.position).norm() <= 1e-12 * extent;
    pinned[static_cast<std::size_t>(f.vertex)] = there;
    any = any || there;
  }
  return any ? pinned : std::vector<char>{};
}

/// Positions space on `V` when V is an immersion of the mesh: every tet positive and, since a
/// positive map may still cover a wheel twice, every row the space drops holding at V.
/// nullptr with the reason in `why` otherwise.
std::unique_ptr<detail::PositionSpace> immersion_space(const Problem& problem, const Positions& V, const Options& o,
                                                       std::string& why) {
  why = detail::PositionSpace::unusable(problem, V);
  if (!why.empty()) return nullptr;
  // Pinned fixed vertices first; when the rows that pinning drops do not hold at V (the field's
  // corners disagree with its fixed vertices), the space without pins.
  std::vector<char> pinned = o.pin_fixed_vertices ? pinned_vertices(problem.field(), V) : std::vector<char>{};
  double defect = 0;
  for (int attempt = pinned.empty() ? 1 : 0; attempt < 2; ++attempt) {
    auto space = std::make_unique<detail::PositionSpace>(problem, V, attempt == 0 ? pinned : std::vector<char>{});
    defect = space->start_defect();
    if (defect <= 1e-6) return space;
  }
  why = fmt::format("not an immersion (a structural constraint is off by {:.2e})", defect);
  return nullptr;
}

/// immersion_space on `V`, or, when V has inverted tets and the field pins vertices there (a
/// fixed boundary), on V untangled with those vertices kept (dihedra/flatten/untangle.hpp). Untangling
/// bunny_libigl_34k: the hook's gluing of regular angles has 937 tets inverted, and 10 attempts
/// with up to 5110 L-BFGS iterations in angle space between them did not remove them.
/// `untangle_budget`: untangling iterations left for this flatten() call (spent here).
std::unique_ptr<detail::PositionSpace> immersion_or_untangled(const Problem& problem, const Positions& V, const Options& o,
                                                              std::string& why, std::vector<std::string>& notes,
                                                              int& untangle_budget) {
  if (auto space = immersion_space(problem, V, o, why)) return space;
  const std::vector<char> pinned = o.pin_fixed_vertices ? pinned_vertices(problem.field(), V) : std::vector<char>{};
  if (pinned.empty() || untangle_budget <= 0) return nullptr;
  Positions U = V;
  UntangleSettings settings;
  settings.max_iterations = untangle_budget;
  const UntangleOutcome u = untangle_positions(problem.field().tets, U, pinned, settings);
  untangle_budget -= u.iterations;
  if (u.inverted_before == 0) return nullptr;
  notes.push_back(fmt::format("untangling the hook's positions with the fixed vertices kept: {} -> {} tets inverted ({} rounds, {} iterations)",
                              u.inverted_before, u.inverted_after, u.rounds, u.iterations));
  if (!u.untangled) return nullptr;
  return immersion_space(problem, U, o, why);
}

/// Does `space` keep any equality row (a prescription: boundary edge sum, corner)? With a fixed
/// boundary (Sec. 5.4) only the bounds are left.
bool keeps_equality_rows(const Problem& problem, const detail::ReducedSpace& space) {
  const auto& rows = problem.equality_rows();
  return std::any_of(rows.begin(), rows.end(), [&space](const detail::RowInfo& r) { return space.keeps(r); });
}

/// alpha of Gauss-Newton's phase 1 on `space`, as a multiple of Options::alpha: the start of the
/// continuation in positions space where prescriptions are left (kPositionsFirstAlpha), else 1.
double first_alpha_factor(const Problem& problem, const detail::ReducedSpace& space) {
  return space.name() == "positions" && keeps_equality_rows(problem, space) ? kPositionsFirstAlpha : 1;
}

/// E of Gauss-Newton's phase 1 (Theta* the input) and the largest violation at the start of `space`.
std::pair<double, double> start_energy(const Problem& problem, const detail::ReducedSpace& space) {
  DihedralAngles theta;
  if (!space.evaluate(space.start(), theta, nullptr)) return {kInfinity, kInfinity};
  detail::AngleEnergy energy(problem);  // at Options::alpha
  const DihedralAngles& input = problem.field().angles;
  energy.set_target(input);
  const double E = energy.value(theta) + (first_alpha_factor(problem, space) - 1) * problem.alpha() * detail::objective(theta, input);
  return {E, detail::max_violation(energy.violations())};
}

/// VPOS as the start of positions space, or the immersion hook's gluing of the input angles
/// when VPOS is far from the prescriptions (largest violation over kPoorStart rad) and the
/// gluing is an immersion with a lower E. The gluing solves for every prescription at once
/// (for polycubes with the axis-alignment rows of Sec. 5.1), where Gauss-Newton from VPOS must
/// walk there step by step along the domain's wall (polycube of a 5k-tet TetGen sphere: E 250
/// from VPOS, where phase 1 stuck at violation 1.16; E 54 from the gluing, converged in 14
/// steps, flatten 1.7 s against 10.5 s).
std::unique_ptr<detail::ReducedSpace> better_start(const Problem& problem, std::unique_ptr<detail::ReducedSpace> space,
                                                   const Options& o, std::vector<std::string>& notes) {
  constexpr double kPoorStart = 0.1;
  if (!space || space->name() != "positions" || !o.immersion) return space;
  const auto [E, violation] = start_energy(problem, *space);
  if (!(violation > kPoorStart)) return space;
  const std::optional<Positions> V = o.immersion(problem.field());
  std::string why = "the hook returned none";
  std::unique_ptr<detail::ReducedSpace> glued;
  if (V) glued = immersion_space(problem, *V, o, why);
  if (!glued) {
    notes.push_back(fmt::format("VPOS starts off by {:.3g} rad; the hook's gluing is no start: {}", violation, why));
    return space;
  }
  const auto [E_glued, violation_glued] = start_energy(problem, *glued);
  const bool take = E_glued < E;
  notes.push_back(fmt::format("VPOS starts off by {:.3g} rad (E {:.4g}), the hook's gluing by {:.3g} (E {:.4g}): starting from {}",
                              violation, E, violation_glued, E_glued, take ? "the gluing" : "VPOS"));
  return take ? std::move(glued) : std::move(space);
}

/// The reduced space to use, or nullptr (with the reason in `notes`) when none applies.
std::unique_ptr<detail::ReducedSpace> choose_space(const Problem& problem, const Options& o,
                                                   std::vector<std::string>& notes) {
  const auto& field = problem.field();
  if (o.space != Space::lengths) {
    std::string why = "the field has no VPOS";
    if (field.positions)
      if (auto space = immersion_space(problem, *field.positions, o, why)) return space;
    if (o.space == Space::positions) throw InvalidInput("flatten: --space positions: VPOS: " + why);
    notes.push_back("positions not used: VPOS: " + why);
    if (o.immersion) return nullptr;  // flatten() looks for one by the immersion hook first
  }
  return length_space(problem, notes);
}

/// Sec. 3 in angle space until the immersion hook (in practice the spectral reconstruction of
/// Sec. 4) returns positions that are an immersion: even far from feasible angles, the
/// least-squares gluing of Sec. 4 is nearly one (regular angles on sphere_ipc_7k: 50 of 6851
/// tets inverted), and a few L-BFGS iterations remove what is left. The warm-up minimizes E
/// with Theta* the input, so it is part of phase 1, recorded as phase 0.
/// `first_attempt` 1 skips asking the hook about `theta` as it is.
std::unique_ptr<detail::PositionSpace> find_immersion(const Problem& problem, DihedralAngles& theta, const Options& o,
                                                      Recorder& rec, std::vector<std::string>& notes, int& untangle_budget,
                                                      int first_attempt = 0) {
  detail::AngleEnergy energy(problem);
  AngleFunction fn(energy, problem.n_tets());
  detail::LbfgsSettings s;
  s.memory = o.lbfgs_memory;
  format::AngleField probe = problem.field();
  int burst = 0;
  std::string why;
  for (int attempt = first_attempt; attempt < o.immersion_attempts; ++attempt) {
    if (attempt > 0) {
      burst = attempt == 1 ? 10 : 2 * burst;  // 10, 20, 40, ... iterations between attempts: a hook call costs about as much as 10 of them at 50k tets
      s.max_iterations = burst;
      Eigen::VectorXd x = detail::as_vector(theta);
      int iteration = rec.total_iterations;
      const auto monitor = [&](int, const Eigen::VectorXd& xk, double E) {
        ++rec.total_iterations;
        detail::as_vector(theta) = xk;
        rec.record(0, rec.total_iterations - iteration, E, theta, energy.violations());
        return false;
      };
      detail::minimize_lbfgs(fn, x, s, monitor);
      detail::as_vector(theta) = x;
    }
    probe.angles = theta;
    const std::optional<Positions> V = o.immersion(probe);
    if (!V) { why = "the hook returned none"; continue; }
    if (auto space = immersion_or_untangled(problem, *V, o, why, notes, untangle_budget)) {
      notes.push_back(fmt::format("positions from the immersion hook after {} angle-space iterations", rec.total_iterations));
      return space;
    }
  }
  notes.push_back(fmt::format("no immersion after {} angle-space iterations (last: {})", rec.total_iterations, why));
  return nullptr;
}

Outcome run_gauss_newton(Problem& problem, detail::ReducedSpace& space, DihedralAngles& theta, const Options& o,
                         Recorder& rec, std::vector<std::string>& notes) {
  Outcome out;
  const double t0 = rec.seconds();
  detail::GaussNewton gn(problem, space);
  // The edge rows of the lengths system couple whole wheels: conjugate gradients make no
  // headway on it (the penalty rows weigh 1e6 more than the objective), so without an
  // affordable factorization the angle-space method is the faster choice.
  if (space.name() == "lengths" && !gn.direct() && o.space == Space::automatic) {
    notes.push_back(fmt::format("lengths not used: its factorization would take {:.0f} GFlop", gn.factor_flops() / 1e9));
    return out;
  }
  const auto n_pinned = std::count(space.pinned().begin(), space.pinned().end(), 1);
  notes.push_back(fmt::format("{} space: {} unknowns ({} pinned: fixed vertices), set-up {:.2f} s, factorization {:.2g} GFlop, steps by {}",
                              space.name(), space.n_unknowns(), n_pinned, rec.seconds() - t0, gn.factor_flops() / 1e9,
                              gn.direct() ? "CHOLMOD (factor-preconditioned CG between factorizations)"
                              : space.group_size() == 3 ? "block-Jacobi-preconditioned CG" : "Jacobi-preconditioned CG"));
  detail::GaussNewtonSettings s;
  if (o.max_iterations > 0) s.max_iterations = s.extended_iterations = o.max_iterations;
  Eigen::VectorXd z = space.start();
  DihedralAngles target = rec.input;
  int idle_phases = 0;
  const double first_alpha = first_alpha_factor(problem, space);
  for (int phase = 1; phase <= o.max_phases; ++phase) {
    out.phases = phase;
    const double alpha_factor = std::max(kMinLaterAlpha, first_alpha * std::pow(kLaterPhaseAlpha, phase - 1));
    // A phase of the continuation that does not halve the violation is expected (alpha is
    // still large), so no bound is relaxed for it. It counts as idle all the same: from a start
    // stuck at the domain's wall, phases that reset Theta* drift away from the input (polycube
    // of a 5k-tet TetGen sphere from VPOS: distance to the input 2485 after 9 phases, against
    // 1109 after the hand-over to angle-space bursts).
    const bool continuing = alpha_factor > 1;
    gn.set_alpha(problem.alpha() * alpha_factor);
    const double start_energy = gn.energy(z, target);  // before violations(): it sets them
    rec.record(phase, 0, start_energy, gn.theta(), gn.violations());
    double last_violation = detail::max_violation(gn.violations());
    const double start_violation = last_violation;
    const auto monitor = [&](int iteration, double E) {
      ++rec.total_iterations;
      const auto v = gn.violations();
      rec.record(phase, iteration, E, gn.theta(), v);
      // Phase 1 minimizes f in earnest; later phases only pull the residual under the
      // threshold (their Theta* is the previous solution, not the input), and end as soon as a
      // step after the second fails to halve it: a fresh Theta* then does better (384k-tet cube
      // untangling: 4.9e-7 after three steps, then two steps that changed nothing, then one step
      // of the next phase to 1e-8; flatten 209 s -> 158 s. Untangling anchor_tetgen_1.7k:
      // 149 s -> 24 s).
      const double violation = detail::max_violation(v);
      const bool slow = violation > kLaterPhaseProgress * last_violation;
      last_violation = violation;
      return phase > 1 && (violation < o.tolerance || (slow && iteration >= 2 && o.max_iterations <= 0));
    };
    // Later phases start next to the solution: when a few steps do not bring the residual under
    // the threshold, a fresh Theta* does it faster than more steps against the old one
    // (anchor_tetgen_1.7k, 1 deg: phase 2 crawled from 7e-7 to 7e-7 in 100 steps, phase 3
    // converged in one).
    detail::GaussNewtonSettings phase_settings = s;
    if (continuing) phase_settings.relative_decrease = kContinuationDecrease;
    if (phase > 1 && o.max_iterations <= 0)
      phase_settings.max_iterations = phase_settings.extended_iterations = std::min(s.max_iterations, kLaterPhaseSteps);
    const auto result = gn.run_phase(z, target, phase_settings, monitor);
    notes.push_back(fmt::format("phase {}: {} iterations; so far {} factorizations, {} CG iterations, {:.2f} s", phase,
                                result.iterations, gn.factorizations(), gn.cg_iterations(), rec.seconds()));
    theta = gn.theta();
    if (detail::max_violation(gn.violations()) < o.tolerance) {
      out.converged = true;
      return out;
    }
    const double end_violation = detail::max_violation(gn.violations());
    const bool relaxed = !continuing && relax_stalled_bounds(problem, theta, o, phase, start_violation, end_violation, notes);
    if (result.stalled && result.iterations == 0 && !relaxed && !continuing) break;
    // Phases that neither halve the violation nor relax a bound: positions stalled against the
    // domain, which flatten() leaves for angle-space bursts and a fresh start (polycube of a
    // 5k-tet TetGen sphere: phases 2 to 6 each ended near 1 rad).
    idle_phases = phase > 1 && !relaxed && end_violation > kLaterPhaseProgress * start_violation ? idle_phases + 1 : 0;
    if (idle_phases >= kMaxIdlePhases && space.name() == "positions" && o.immersion) {
      notes.push_back(fmt::format("phase {}: {} phases in a row neither halved the violation nor relaxed a bound", phase, idle_phases));
      break;
    }
    target = theta;  // Sec. 3: reset Theta* after each phase
  }
  return out;
}

/// The solvers in turn (Options::solver, the spaces of Gauss-Newton, L-BFGS to finish).
Outcome solve(Problem& problem, DihedralAngles& theta, const Options& o, Recorder& rec, Report& report) {
  Outcome outcome;
  if (o.solver == Solver::lbfgs) {
    report.solver = "lbfgs";
    outcome = run_lbfgs(problem, theta, o, rec, 1, report.notes);
  } else {
    std::unique_ptr<detail::ReducedSpace> space = better_start(problem, choose_space(problem, o, report.notes), o, report.notes);
    // Untangling iterations (dihedra/flatten/untangle.hpp) for the whole call, over every hook answer.
    int untangle_budget = UntangleSettings{}.max_iterations;
    if (!space && o.immersion && o.space != Space::lengths)
      space = find_immersion(problem, theta, o, rec, report.notes, untangle_budget);
    if (space) outcome = run_gauss_newton(problem, *space, theta, o, rec, report.notes);
    if (outcome.phases > 0) report.solver = "gauss-newton/" + space->name();
    // Positions whose steps stalled against the domain (tets at the wall, the model's step
    // leaving it at any damping): angle space has no such wall, so short L-BFGS bursts from
    // where Gauss-Newton stopped, until the gluing of their angles is an immersion, give it a
    // fresh start (polycube of a 5k-tet TetGen sphere: phase 1 stuck at violation 1.16; then
    // 12 more phases and 5400 L-BFGS iterations, 32 s in all; with the bursts 43 iterations,
    // then Gauss-Newton converged in 32 steps, 12 s in all; handing over after phase 6
    // (kMaxIdlePhases), 9.6 s).
    if (!outcome.converged && outcome.phases > 0 && space->name() == "positions" && o.immersion) {
      report.notes.push_back("gauss-newton did not reach the tolerance; angle-space bursts until the gluing is an immersion again");
      if (auto fresh = find_immersion(problem, theta, o, rec, report.notes, untangle_budget, 1)) {
        report.solver += "+gauss-newton/positions";
        const int before = outcome.phases;
        outcome = run_gauss_newton(problem, *fresh, theta, o, rec, report.notes);
        outcome.phases += before;
      }
    }
    if (!outcome.converged) {
      // No usable space, or it ran out of phases: the angle-space method finishes the job.
      if (outcome.phases > 0) report.notes.push_back("gauss-newton did not reach the tolerance; continuing with lbfgs");
      report.solver += report.solver.empty() ? "lbfgs" : "+lbfgs";
      // Without a space from the start, the immersion hook is asked again after every angle-space
      // phase: once relaxed bounds let the angles settle, the gluing becomes an immersion and
      // Gauss-Newton finishes in positions space (untangling screw_polyfem_6k: the warm-up ended
      // with 1 inverted tet, and 12 L-BFGS phases did not reach the tolerance).
      std::unique_ptr<detail::PositionSpace> late;
      const bool retry = !space && o.immersion && o.space != Space::lengths;
      const auto try_immersion = [&](const DihedralAngles& current) {
        format::AngleField probe = problem.field();
        probe.angles = current;
        const std::optional<Positions> V = o.immersion(probe);
        std::string why;
        if (V) late = immersion_or_untangled(problem, *V, o, why, report.notes, untangle_budget);
        return late != nullptr;
      };
      if (retry) outcome = run_lbfgs(problem, theta, o, rec, outcome.phases + 1, report.notes, try_immersion);
      else outcome = run_lbfgs(problem, theta, o, rec, outcome.phases + 1, report.notes);
      if (late) {
        report.notes.push_back(fmt::format("positions from the immersion hook after lbfgs phase {}", outcome.phases));
        report.solver += "+gauss-newton/positions";
        const int before = outcome.phases;
        outcome = run_gauss_newton(problem, *late, theta, o, rec, report.notes);
        outcome.phases += before;
        if (!outcome.converged) {
          report.solver += "+lbfgs";
          outcome = run_lbfgs(problem, theta, o, rec, outcome.phases + 1, report.notes);
        }
      }
    }
  }
  return outcome;
}

} // namespace

Report flatten(format::AngleField& field, const Options& o) {
  if (!(o.tolerance > 0)) throw InvalidInput(fmt::format("flatten: the tolerance must be positive (got {})", o.tolerance));
  if (o.max_phases < 1) throw InvalidInput("flatten: at least one phase is needed");
  if (!(o.max_seconds >= 0) || !std::isfinite(o.max_seconds))
    throw InvalidInput(fmt::format("flatten: the time limit must be finite and >= 0 seconds (got {})", o.max_seconds));
  if (o.lbfgs_memory < 1) throw InvalidInput("flatten: the L-BFGS memory must be at least 1");
  const DihedralAngles input = field.angles;
  Recorder rec(o, input);  // times the whole call, set-up included
  Problem problem(field, o.theta_bound, o.max_angle, o.alpha);
  Report report;
  report.theta_bound = problem.theta_bound();
  report.max_angle = std::numbers::pi - problem.prescriptions().upper_margin();
  report.notes.push_back(fmt::format("set-up (topology, constraints): {:.2f} s", rec.seconds()));
  // The angle-space energy is defined for angles in (0, pi) only (corner cosines divide by sines):
  // a field may hold angles of exactly 0 or pi (flat tets), so the iterations start just inside.
  constexpr double kInside = 1e-6;
  DihedralAngles theta = input.cwiseMax(kInside).cwiseMin(std::numbers::pi - kInside);
  Outcome outcome;
  try {
    outcome = solve(problem, theta, o, rec, report);
  } catch (TimeLimitReached& stop) {
    theta = std::move(stop.theta);
    outcome.phases = rec.history.back().phase;
    outcome.converged = detail::max_violation(angles::violations(problem.constraints(), theta)) < o.tolerance;
    report.time_limit_reached = true;
    if (report.solver.empty()) report.solver = solver_name(o.solver);  // stopped within its first phase
    report.notes.push_back(fmt::format("stopped by the time limit ({:g} s) after {} iterations", o.max_seconds, rec.total_iterations));
  }
  report.converged = outcome.converged;
  report.phases = outcome.phases;
  report.iterations = rec.total_iterations;
  report.relaxed_tets = problem.n_relaxed_tets();
  report.min_tet_bound = problem.min_tet_bound();
  report.violations = angles::violations(problem.constraints(), theta);
  report.converged = report.converged && detail::max_violation(report.violations) < o.tolerance;
  if (!report.converged) report.worst = problem.worst(theta, o.tolerance, 10);
  report.distance = detail::objective(theta, input);
  const Eigen::ArrayXd change = (detail::as_vector(theta) - detail::as_vector(input)).array();
  report.rms_change = std::sqrt(change.square().mean());
  report.max_change = change.abs().maxCoeff();
  report.history = std::move(rec.history);
  report.seconds = rec.seconds();
  if (!theta.allFinite()) throw SolverError("flatten: the solution is not finite");
  field.angles = theta;
  return report;
}

} // namespace dihedra::flatten
