// SPDX-License-Identifier: GPL-3.0-or-later
// What every tool shares: the single catch site, exit codes, stderr logging, JSON summaries.
#pragma once
#include <CLI/CLI.hpp>
#include <dihedra/core/errors.hpp>
#include <fmt/core.h>

#include <chrono>
#include <functional>
#include <map>
#include <string>
#include <variant>
#include <vector>

namespace dihedra::cli {

/// Exit codes, listed under EXIT STATUS in every docs/tools page.
inline constexpr int ok = 0;
inline constexpr int error = 1;          ///< bad input data, I/O failure
inline constexpr int usage = 2;          ///< bad command line, malformed file
inline constexpr int not_converged = 3;  ///< ran, but a tolerance was not met

/// Program name used as the prefix of every message ("mesh2angles: ...").
void set_program(const std::string& name);
const std::string& program();

/// Parse `argc/argv` with `app`, then call `body`; the only place errors are caught.
/// CLI11 help/version -> 0, parse errors -> 2, FormatError -> 2, other dihedra errors -> 1.
/// Adds -q/--quiet and -v/--verbose to `app`.
int run(CLI::App& app, int argc, char** argv, const std::function<int()>& body);

/// Call `stage` (a module's work on one input); a dihedra error it throws comes back naming the
/// input ("dino.daf: reconstruct: ..."), except a FormatError or an IoError, whose message
/// names its file already. `input` is the tool's argument: "-" is called <stdin>.
template <typename Stage>
decltype(auto) on_input(const std::string& input, Stage&& stage) {
  try {
    return stage();
  } catch (const FormatError&) {
    throw;
  } catch (const IoError&) {
    throw;
  } catch (const Error& e) {
    throw Error(fmt::format("{}: {}", input == "-" ? "<stdin>" : input, e.what()));
  }
}

bool quiet();
bool verbose();
/// A line on stderr, prefixed with the program name, unless --quiet.
template <typename... Args>
void note(fmt::format_string<Args...> format, Args&&... args) {
  if (!quiet()) fmt::print(stderr, "{}: {}\n", program(), fmt::format(format, std::forward<Args>(args)...));
}
/// A warning, printed even with --quiet.
template <typename... Args>
void warn(fmt::format_string<Args...> format, Args&&... args) {
  fmt::print(stderr, "{}: warning: {}\n", program(), fmt::format(format, std::forward<Args>(args)...));
}

/// The provenance line for this invocation: program, arguments, date.
std::string invocation(int argc, char** argv);

/// A flat-to-nested JSON object builder for --stats files: keys with dots ("topology.genus")
/// become nested objects. Values: numbers, strings, bools, number lists, string lists.
class Stats {
public:
  using Value = std::variant<double, long long, bool, std::string, std::vector<double>, std::vector<std::string>>;
  void set(const std::string& key, Value value);
  void set(const std::string& key, int value) { set(key, Value{static_cast<long long>(value)}); }
  void set(const std::string& key, const char* value) { set(key, Value{std::string(value)}); }
  std::string json() const;
  /// Write json() to `path` (temp + rename); nothing when path is empty.
  void write(const std::string& path) const;
private:
  std::vector<std::pair<std::string, Value>> entries_;
};

/// Wall-clock stopwatch for per-phase timings.
class Stopwatch {
public:
  Stopwatch() : start_(std::chrono::steady_clock::now()) {}
  double seconds() const { return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count(); }
private:
  std::chrono::steady_clock::time_point start_;
};

/// CLI11 validator: a finite number (rejects nan/inf spelled on the command line).
extern const CLI::Validator Finite;
/// CLI11 validator of a largest dihedral angle in degrees: 0 (the default bound) or in (90, 180].
extern const CLI::Validator MaxAngleDegrees;

} // namespace dihedra::cli
