// SPDX-License-Identifier: GPL-3.0-or-later
// angles-edit: edits of an angle field, one subcommand each. See docs/tools/angles-edit.md.
#include "common/field_report.hpp"

#include <dihedra/apps/edit.hpp>
#include <dihedra/apps/optimize.hpp>
#include <dihedra/format/angle_field.hpp>

namespace {
namespace cli = dihedra::cli;
namespace format = dihedra::format;

// Options every field-to-field subcommand has: input, output.
struct Io { std::string in = "-", out = "-"; };
void add_io(CLI::App* sub, Io& io) {
  sub->add_option("input", io.in, "angle field (.daf); '-' reads stdin")->capture_default_str();
  sub->add_option("-o,--output", io.out, "angle field to write; '-' writes stdout")->capture_default_str();
}
int edit(const Io& io, int argc, char** argv, const std::function<void(format::AngleField&)>& change) {
  format::AngleField field = format::read_angle_field(io.in);
  change(field);
  field.provenance.push_back(cli::invocation(argc, argv));
  format::write_angle_field(io.out, field);
  return cli::ok;
}
} // namespace

int main(int argc, char** argv) {
  cli::set_program("angles-edit");
  CLI::App app{"angles-edit: edit a dihedral-angle field (.daf); every subcommand reads stdin and writes stdout by default"};
  app.require_subcommand(1);
  Io io;
  double degrees = 1.0;
  std::uint64_t seed = 1;
  std::string stats_path;
  auto* jitter = app.add_subcommand("jitter", "add seeded Gaussian noise to every angle (Figures 1-2)");
  add_io(jitter, io);
  jitter->add_option("--degrees", degrees, "standard deviation of the noise, degrees")->check(cli::Finite & CLI::NonNegativeNumber)->capture_default_str();
  jitter->add_option("--seed", seed, "random seed; the same seed gives the same field")->capture_default_str();
  auto* regular = app.add_subcommand("regular", "every angle to acos(1/3), source positions dropped (connectivity shapes, Sec. 5.3)");
  add_io(regular, io);
  auto* optimize = app.add_subcommand("optimize", "mesh optimization set-up (Sec. 5.4): regular angles, boundary kept by edge-sum and corner prescriptions, boundary vertices fixed");
  add_io(optimize, io);
  auto* info = app.add_subcommand("info", "print the sections, counts, topology and constraint residuals of a field");
  info->add_option("input", io.in, "angle field (.daf); '-' reads stdin")->capture_default_str();
  info->add_option("--stats", stats_path, "also write the summary as JSON to this file");
  return cli::run(app, argc, argv, [&] {
    if (*jitter) return edit(io, argc, argv, [&](format::AngleField& f) { dihedra::apps::jitter(f, degrees, seed); });
    if (*regular) return edit(io, argc, argv, [](format::AngleField& f) { dihedra::apps::make_regular(f); });
    if (*optimize)
      return edit(io, argc, argv, [](format::AngleField& f) {
        const auto r = dihedra::apps::prepare_optimization(f);
        cli::note("optimize: {} boundary edge sums, {} boundary corners prescribed, {} boundary vertices fixed", r.n_boundary_edges,
                  r.n_boundary_corners, r.n_fixed_vertices);
      });
    const format::AngleField field = format::read_angle_field(io.in);
    const auto summary = dihedra::angles::summarize(field);
    for (const auto& line : cli::section_lines(field)) fmt::print("{}\n", line);
    for (const auto& line : cli::summary_lines(summary)) fmt::print("{}\n", line);
    cli::Stats stats;
    stats.set("stage", "angles-edit info");
    stats.set("input", io.in);
    cli::add_summary(stats, summary);
    stats.write(stats_path);
    return cli::ok;
  });
}
