// SPDX-License-Identifier: GPL-3.0-or-later
// How tools print a FieldSummary (stderr) and put it in --stats JSON: one place, so
// mesh2angles and angles-edit info say the same things the same way.
#pragma once
#include "cli.hpp"

#include <dihedra/angles/summary.hpp>

namespace dihedra::cli {

/// The human-readable lines of a summary (no program prefix).
std::vector<std::string> summary_lines(const angles::FieldSummary& summary);
/// Which sections (chunks) a field holds, with their sizes, one line each.
std::vector<std::string> section_lines(const format::AngleField& field);
/// summary_lines on stderr (unless --quiet).
void print_summary(const angles::FieldSummary& summary);
/// The same figures under `prefix` ("" for the top level) in `stats`.
void add_summary(Stats& stats, const angles::FieldSummary& summary, const std::string& prefix = "");

} // namespace dihedra::cli
