// SPDX-License-Identifier: GPL-3.0-or-later
// Polycube label side files (formats/POLYCUBE_LABELS.md).
#include <dihedra/format/polycube_labels.hpp>
#include <dihedra/core/errors.hpp>
#include <dihedra/core/file_io.hpp>
#include <dihedra/core/local_edges.hpp>

#include <Eigen/Geometry>
#include <fmt/core.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <charconv>
#include <cmath>
#include <map>
#include <numbers>
#include <sstream>
#include <string_view>

namespace dihedra::format {

namespace {
constexpr std::array<const char*, 6> kNames{"+X", "-X", "+Y", "-Y", "+Z", "-Z"};

std::array<int, 3> sorted_key(int a, int b, int c) {
  std::array<int, 3> k{a, b, c};
  std::sort(k.begin(), k.end());
  return k;
}

// The integer on line `line_no` of a .flags file, -1..5.
int parse_flag(std::string_view line, const std::string& name, int line_no) {
  while (!line.empty() && std::isspace(static_cast<unsigned char>(line.back()))) line.remove_suffix(1);
  while (!line.empty() && std::isspace(static_cast<unsigned char>(line.front()))) line.remove_prefix(1);
  int value = 0;
  const auto [end, ec] = std::from_chars(line.data(), line.data() + line.size(), value);
  if (line.empty() || ec != std::errc() || end != line.data() + line.size())
    throw FormatError(fmt::format("{}: line {}: expected one integer (-1 or a label 0..5), found '{}'", name, line_no,
                                  std::string(line.substr(0, 40))));
  if (value < -1 || value > 5)
    throw FormatError(fmt::format("{}: line {}: flag {} is outside -1..5 (0..5 = +X -X +Y -Y +Z -Z, -1 = none)", name, line_no, value));
  return value;
}
} // namespace

int parse_axis_label(const std::string& word) {
  std::string w = word;
  std::transform(w.begin(), w.end(), w.begin(), [](unsigned char ch) { return static_cast<char>(std::toupper(ch)); });
  for (int k = 0; k < 6; ++k)
    if (w == kNames[k]) return k;
  if (w.size() == 1 && w[0] >= '0' && w[0] <= '5') return w[0] - '0';
  return -1;
}

const char* axis_label_name(int label) { return label >= 0 && label < 6 ? kNames[label] : "?"; }

Eigen::Vector3d axis_of_label(int label) {
  Eigen::Vector3d n = Eigen::Vector3d::Zero();
  n[label / 2] = label % 2 == 0 ? 1.0 : -1.0;
  return n;
}

LabelFile parse_label_file(const std::string& text, const std::string& name) {
  LabelFile out;
  std::istringstream in(text);
  std::string line;
  int line_no = 0, form = 0;  // 1 bare, 3 explicit
  while (std::getline(in, line)) {
    ++line_no;
    if (const auto hash = line.find('#'); hash != std::string::npos) line.resize(hash);
    std::istringstream words(line);
    std::vector<std::string> w;
    for (std::string s; words >> s;) w.push_back(s);
    if (w.empty()) continue;
    const auto fail = [&](const std::string& what) {
      throw FormatError(fmt::format("{}: line {}: {}", name, line_no, what));
    };
    if (w.size() != 1 && w.size() != 4)
      fail(fmt::format("expected a label or 'a b c LABEL', found {} fields", w.size()));
    const int this_form = w.size() == 1 ? 1 : 3;
    if (form && form != this_form) fail("mixes bare labels and 'a b c LABEL' lines (use one form per file)");
    form = this_form;
    const int label = parse_axis_label(w.back());
    if (label < 0) fail(fmt::format("unknown label '{}' (expected +X -X +Y -Y +Z -Z or 0..5)", w.back()));
    if (form == 1) {
      out.labels.push_back(label);
      continue;
    }
    std::array<int, 3> v{};
    for (int k = 0; k < 3; ++k) {
      std::size_t used = 0;
      long long id = -1;
      try {
        id = std::stoll(w[k], &used);
      } catch (const std::exception&) {
        used = 0;
      }
      if (used != w[k].size()) fail(fmt::format("vertex id '{}' is not an integer", w[k]));
      if (id < 0 || id > 2147483647LL) fail(fmt::format("vertex id {} is out of range", w[k]));
      v[k] = static_cast<int>(id);
    }
    if (v[0] == v[1] || v[1] == v[2] || v[0] == v[2]) fail("the triangle repeats a vertex");
    out.triangles.push_back({v[0], v[1], v[2], label});
  }
  if (out.labels.empty() && out.triangles.empty()) throw FormatError(name + ": no labels (empty file)");
  return out;
}

LabelFile read_label_file(const std::string& path) {
  InputFile file(path);
  std::stringstream all;
  all << file.stream().rdbuf();
  return parse_label_file(all.str(), file.display_name());
}

void write_label_file(const std::string& path, const std::vector<FaceLabel>& labels) {
  OutputFile file(path, false);
  auto& out = file.stream();
  out << "# polycube labels (formats/POLYCUBE_LABELS.md): a b c LABEL, outward triangle, 0-based vertex ids\n";
  for (const auto& l : labels) out << l.a << ' ' << l.b << ' ' << l.c << ' ' << axis_label_name(l.label) << '\n';
  file.commit();
}

std::vector<FaceLabel> labels_for_boundary(const LabelFile& file, const TetIndices& T, const std::string& name) {
  const TriIndices F = boundary_faces(T);
  std::vector<FaceLabel> out;
  if (!file.labels.empty()) {
    if (static_cast<Eigen::Index>(file.labels.size()) != F.rows())
      throw InvalidInput(fmt::format("{}: {} labels for {} boundary triangles", name, file.labels.size(), F.rows()));
    for (Eigen::Index f = 0; f < F.rows(); ++f) out.push_back({F(f, 0), F(f, 1), F(f, 2), file.labels[f]});
    return out;
  }
  std::map<std::array<int, 3>, int> index;
  for (Eigen::Index f = 0; f < F.rows(); ++f) index[sorted_key(F(f, 0), F(f, 1), F(f, 2))] = static_cast<int>(f);
  std::vector<int> seen(static_cast<std::size_t>(F.rows()), 0);
  for (const auto& t : file.triangles) {
    const auto it = index.find(sorted_key(t.a, t.b, t.c));
    if (it == index.end())
      throw InvalidInput(fmt::format("{}: triangle {} {} {} is not a boundary face of the mesh", name, t.a, t.b, t.c));
    if (seen[it->second]++)
      throw InvalidInput(fmt::format("{}: triangle {} {} {} is labelled twice", name, t.a, t.b, t.c));
    const int f = it->second;
    out.push_back({F(f, 0), F(f, 1), F(f, 2), t.label});
  }
  return out;
}

std::vector<FaceLabel> parse_facet_flags(const std::string& text, const Positions& V, const TetIndices& T,
                                         const std::string& name) {
  std::vector<int> flags;
  flags.reserve(static_cast<std::size_t>(4 * T.rows()));
  std::vector<int> line_of;  // line number of each flag
  line_of.reserve(flags.capacity());
  std::string_view rest(text);
  for (int line_no = 1; !rest.empty(); ++line_no) {
    const auto nl = rest.find('\n');
    const std::string_view line = rest.substr(0, nl);
    rest = nl == std::string_view::npos ? std::string_view() : rest.substr(nl + 1);
    if (line.find_first_not_of(" \t\r") == std::string_view::npos) continue;  // blank
    if (flags.size() == static_cast<std::size_t>(4 * T.rows()))
      throw FormatError(fmt::format("{}: line {}: more than 4 flags per tet ({} tets)", name, line_no, T.rows()));
    flags.push_back(parse_flag(line, name, line_no));
    line_of.push_back(line_no);
  }
  if (flags.size() != static_cast<std::size_t>(4 * T.rows()))
    throw FormatError(fmt::format("{}: {} flags for {} tets (expected 4 per tet)", name, flags.size(), T.rows()));
  std::vector<std::pair<int, int>> boundary;  // (tet, local face)
  (void)boundary_faces(T, &boundary);
  std::vector<char> on_boundary(flags.size(), 0);
  for (const auto& [t, k] : boundary) on_boundary[static_cast<std::size_t>(4 * t + k)] = 1;
  std::vector<FaceLabel> out;
  for (std::size_t i = 0; i < flags.size(); ++i) {
    const int t = static_cast<int>(i / 4), k = static_cast<int>(i % 4);
    Eigen::Vector3i f(T(t, kFaceVertices[k][0]), T(t, kFaceVertices[k][1]), T(t, kFaceVertices[k][2]));
    if (flags[i] < 0 && on_boundary[i])
      throw FormatError(fmt::format("{}: line {}: boundary facet {} {} {} (tet {}, facet {}) is unflagged", name, line_of[i],
                                    f[0], f[1], f[2], t, k));
    if (flags[i] < 0) continue;
    if (!on_boundary[i])
      throw FormatError(fmt::format("{}: line {}: facet {} of tet {} is flagged but is not a boundary facet", name, line_of[i], k, t));
    // Outward: away from the tet's fourth vertex (whatever the tet's orientation).
    const Eigen::Vector3d a = V.row(f[0]).transpose(), b = V.row(f[1]).transpose(), c = V.row(f[2]).transpose();
    if ((b - a).cross(c - a).dot(V.row(T(t, k)).transpose() - a) > 0) std::swap(f[1], f[2]);
    out.push_back({f[0], f[1], f[2], flags[i]});
  }
  return out;
}

std::vector<FaceLabel> read_facet_flags(const std::string& path, const Positions& V, const TetIndices& T) {
  InputFile file(path);
  std::stringstream all;
  all << file.stream().rdbuf();
  return parse_facet_flags(all.str(), V, T, file.display_name());
}

int take_signs_from_normals(const Positions& V, std::vector<FaceLabel>& labels) {
  int changed = 0;
  for (auto& l : labels) {
    const Eigen::Vector3d a = V.row(l.a).transpose();
    const double along = (V.row(l.b).transpose() - a).cross(V.row(l.c).transpose() - a)[l.label / 2];
    if (along == 0) continue;
    const int label = 2 * (l.label / 2) + (along > 0 ? 0 : 1);
    changed += label != l.label;
    l.label = label;
  }
  return changed;
}

} // namespace dihedra::format
