// SPDX-License-Identifier: GPL-3.0-or-later
// Message fragments shared by the angles sources (private).
#pragma once
#include <initializer_list>
#include <string>

namespace dihedra::angles::detail {

/// "(a, b, c)" for error and report messages. Built with += rather than "(" + std::string,
/// which trips a GCC 12 -Wrestrict false positive.
inline std::string tuple_text(std::initializer_list<int> ids) {
  std::string out(1, '(');
  for (int id : ids) {
    if (out.size() > 1) out += ", ";
    out += std::to_string(id);
  }
  out += ')';
  return out;
}

} // namespace dihedra::angles::detail
