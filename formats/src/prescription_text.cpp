// SPDX-License-Identifier: GPL-3.0-or-later
#include <dihedra/core/errors.hpp>
#include <dihedra/core/file_io.hpp>
#include <dihedra/format/prescription_text.hpp>

#include <fmt/core.h>

#include <array>
#include <charconv>
#include <cmath>
#include <istream>
#include <numbers>
#include <set>
#include <sstream>

namespace dihedra::format {

namespace {

// One line split into whitespace-separated fields, with the comment removed.
std::vector<std::string> fields_of(const std::string& line) {
  std::istringstream words(line.substr(0, line.find('#')));
  std::vector<std::string> fields;
  for (std::string w; words >> w;) fields.push_back(w);
  return fields;
}

// Read records of `ids` vertex ids and one angle value each, calling `add(ids, value, where)`.
template <size_t N, typename Add>
void read_records(std::istream& in, const std::string& name, AngleUnit unit, const char* what, Add add) {
  std::string line;
  for (long line_no = 1; std::getline(in, line); ++line_no) {
    const auto fields = fields_of(line);
    if (fields.empty()) continue;
    const std::string where = fmt::format("{}: line {}", name, line_no);
    if (fields.size() != N + 1)
      throw FormatError(fmt::format("{}: expected {} vertex ids and a value for {}, got {} fields", where, N, what, fields.size()));
    std::array<int, N> ids{};
    for (size_t i = 0; i < N; ++i) {
      const auto& f = fields[i];
      const auto r = std::from_chars(f.data(), f.data() + f.size(), ids[i]);
      if (r.ec != std::errc() || r.ptr != f.data() + f.size() || ids[i] < 0)
        throw FormatError(fmt::format("{}: '{}' is not a vertex id (a whole number >= 0)", where, f));
    }
    double value = 0;
    const auto& v = fields[N];
    const auto r = std::from_chars(v.data(), v.data() + v.size(), value);
    if (r.ec != std::errc() || r.ptr != v.data() + v.size() || !std::isfinite(value) || value <= 0)
      throw FormatError(fmt::format("{}: '{}' is not a positive finite angle", where, v));
    add(ids, unit == AngleUnit::degrees ? value * std::numbers::pi / 180.0 : value, where);
  }
  if (in.bad()) throw IoError(name + ": read failed");
}

} // namespace

std::vector<EdgeSum> read_edge_prescriptions(std::istream& in, const std::string& name, AngleUnit unit) {
  std::vector<EdgeSum> sums;
  std::set<std::pair<int, int>> seen;
  read_records<2>(in, name, unit, "an edge", [&](const std::array<int, 2>& id, double value, const std::string& where) {
    if (id[0] == id[1]) throw FormatError(fmt::format("{}: edge {} {} joins a vertex to itself", where, id[0], id[1]));
    if (!seen.insert({std::min(id[0], id[1]), std::max(id[0], id[1])}).second)
      throw FormatError(fmt::format("{}: edge {} {} is prescribed twice", where, id[0], id[1]));
    sums.push_back({id[0], id[1], value});
  });
  return sums;
}

std::vector<CornerAngle> read_corner_prescriptions(std::istream& in, const std::string& name, AngleUnit unit) {
  std::vector<CornerAngle> corners;
  std::set<std::array<int, 3>> seen;
  read_records<3>(in, name, unit, "a corner", [&](const std::array<int, 3>& id, double value, const std::string& where) {
    if (id[0] == id[1] || id[1] == id[2] || id[0] == id[2])
      throw FormatError(fmt::format("{}: triangle {} {} {} repeats a vertex", where, id[0], id[1], id[2]));
    if (value >= std::numbers::pi) throw FormatError(fmt::format("{}: a corner angle must be below pi (180 degrees)", where));
    // The corner is (a, {b, c}): the order of b and c does not matter.
    if (!seen.insert({id[0], std::min(id[1], id[2]), std::max(id[1], id[2])}).second)
      throw FormatError(fmt::format("{}: corner {} of triangle {} {} {} is prescribed twice", where, id[0], id[0], id[1], id[2]));
    corners.push_back({id[0], id[1], id[2], value});
  });
  return corners;
}

std::vector<EdgeSum> read_edge_prescriptions(const std::string& path, AngleUnit unit) {
  InputFile file(path);
  return read_edge_prescriptions(file.stream(), file.display_name(), unit);
}

std::vector<CornerAngle> read_corner_prescriptions(const std::string& path, AngleUnit unit) {
  InputFile file(path);
  return read_corner_prescriptions(file.stream(), file.display_name(), unit);
}

} // namespace dihedra::format
