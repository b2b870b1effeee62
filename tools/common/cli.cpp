// SPDX-License-Identifier: GPL-3.0-or-later
#include "cli.hpp"

#include <dihedra/core/errors.hpp>
#include <dihedra/core/file_io.hpp>

#include <cmath>
#include <csignal>
#include <ctime>
#include <exception>
#include <new>
#include <sstream>

namespace dihedra::cli {

namespace {
std::string g_program = "dihedra";
bool g_quiet = false;
bool g_verbose = false;

int fail(int code, const std::string& what) {
  fmt::print(stderr, "{}: error: {}\n", g_program, what);
  return code;
}

void append_json_string(std::string& out, const std::string& s) {
  out += '"';
  for (const char c : s) {
    switch (c) {
      case '"': out += "\\\""; break;
      case '\\': out += "\\\\"; break;
      case '\n': out += "\\n"; break;
      case '\t': out += "\\t"; break;
      default:
        if (static_cast<unsigned char>(c) < 0x20) out += fmt::format("\\u{:04x}", static_cast<int>(c));
        else out += c;
    }
  }
  out += '"';
}

void append_json_number(std::string& out, double v) {
  if (std::isfinite(v)) out += fmt::format("{}", v);
  else out += "null";  // JSON has no nan/inf
}
} // namespace

void set_program(const std::string& name) { g_program = name; }
const std::string& program() { return g_program; }
bool quiet() { return g_quiet; }
bool verbose() { return g_verbose; }

int run(CLI::App& app, int argc, char** argv, const std::function<int()>& body) {
  std::signal(SIGPIPE, SIG_IGN);  // a closed pipe becomes a write error, reported once
  app.add_flag("-q,--quiet", g_quiet, "print only errors and warnings on stderr");
  app.add_flag("-v,--verbose", g_verbose, "print more detail on stderr");
  // A misspelt subcommand: CLI11 would only say that one is required.
  if (const auto subs = app.get_subcommands([](CLI::App*) { return true; }); !subs.empty()) {
    for (int i = 1; i < argc; ++i) {
      if (argv[i][0] == '-') continue;
      std::string names;
      bool known = false;
      for (const CLI::App* sub : subs) {
        known = known || sub->check_name(argv[i]);
        names += (names.empty() ? "" : ", ") + sub->get_name();
      }
      if (!known) return fail(usage, fmt::format("unknown subcommand '{}' (one of {}; see --help)", argv[i], names));
      break;
    }
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::Success& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    return fail(usage, std::string(e.what()) + " (see --help)");
  }
  try {
    OutputBatch outputs;  // every file of the run appears only when the whole body succeeded
    const int code = body();
    outputs.commit();
    return code;
  } catch (const FormatError& e) {
    return fail(usage, e.what());
  } catch (const Error& e) {
    return fail(error, e.what());
  } catch (const std::bad_alloc&) {
    return fail(error, "out of memory");
  } catch (const std::exception& e) {
    return fail(error, e.what());
  }
}

std::string invocation(int argc, char** argv) {
  std::string line;
  for (int i = 0; i < argc; ++i) {
    if (i) line += ' ';
    line += i == 0 ? g_program : argv[i];
  }
  const std::time_t now = std::time(nullptr);
  char date[32];
  std::strftime(date, sizeof date, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&now));
  return line + "  # " + date;
}

void Stats::set(const std::string& key, Value value) {
  for (auto& [k, v] : entries_)
    if (k == key) { v = std::move(value); return; }
  entries_.emplace_back(key, std::move(value));
}

std::string Stats::json() const {
  // Build a tree of dotted keys, preserving first-seen order.
  struct Node { std::vector<std::pair<std::string, Node>> children; const Value* value = nullptr; };
  Node root;
  for (const auto& [key, value] : entries_) {
    Node* node = &root;
    std::stringstream parts(key);
    std::string part;
    while (std::getline(parts, part, '.')) {
      auto it = std::find_if(node->children.begin(), node->children.end(), [&](auto& c) { return c.first == part; });
      if (it == node->children.end()) { node->children.emplace_back(part, Node{}); it = std::prev(node->children.end()); }
      node = &it->second;
    }
    node->value = &value;
  }
  std::string out;
  std::function<void(const Node&, int)> emit = [&](const Node& node, int depth) {
    if (node.value) {
      std::visit([&](const auto& v) {
        using T = std::decay_t<decltype(v)>;
        if constexpr (std::is_same_v<T, double>) append_json_number(out, v);
        else if constexpr (std::is_same_v<T, long long>) out += std::to_string(v);
        else if constexpr (std::is_same_v<T, bool>) out += v ? "true" : "false";
        else if constexpr (std::is_same_v<T, std::string>) append_json_string(out, v);
        else if constexpr (std::is_same_v<T, std::vector<double>>) {
          out += '[';
          for (size_t i = 0; i < v.size(); ++i) { if (i) out += ", "; append_json_number(out, v[i]); }
          out += ']';
        } else {
          out += '[';
          for (size_t i = 0; i < v.size(); ++i) { if (i) out += ", "; append_json_string(out, v[i]); }
          out += ']';
        }
      }, *node.value);
      return;
    }
    const std::string pad(2 * (depth + 1), ' ');
    out += "{\n";
    for (size_t i = 0; i < node.children.size(); ++i) {
      out += pad;
      append_json_string(out, node.children[i].first);
      out += ": ";
      emit(node.children[i].second, depth + 1);
      out += i + 1 < node.children.size() ? ",\n" : "\n";
    }
    out += std::string(2 * depth, ' ') + "}";
  };
  emit(root, 0);
  return out + "\n";
}

void Stats::write(const std::string& path) const {
  if (path.empty()) return;
  OutputFile file(path, false);
  file.stream() << json();
  file.commit();
}

const CLI::Validator Finite(
    [](std::string& text) -> std::string {
      try {
        size_t used = 0;
        const double v = std::stod(text, &used);
        if (used != text.size() || !std::isfinite(v)) return "must be a finite number, got '" + text + "'";
      } catch (...) {
        return "must be a finite number, got '" + text + "'";
      }
      return {};
    },
    "FINITE");

const CLI::Validator MaxAngleDegrees(
    [](std::string& text) -> std::string {
      if (!Finite(text).empty()) return Finite(text);
      const double v = std::stod(text);
      if (v == 0 || (v > 90 && v <= 180)) return {};
      return "must be 0 or a number of degrees in (90, 180], got '" + text + "'";
    },
    "DEG");

} // namespace dihedra::cli
