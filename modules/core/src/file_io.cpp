// SPDX-License-Identifier: GPL-3.0-or-later
#include <dihedra/core/errors.hpp>
#include <dihedra/core/file_io.hpp>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iostream>
#include <memory>
#include <stdexcept>
#include <sys/stat.h>
#include <unistd.h>
#include <vector>

namespace dihedra {

namespace {
bool names_std_stream(const std::string& path) { return path.empty() || path == "-"; }
std::string os_reason() { return std::strerror(errno); }

struct Held { std::string temp, path, name; };
/// The files of the active OutputBatch, written and closed, not yet renamed (nullptr: no batch).
std::vector<Held>* g_batch = nullptr;
int g_temp_counter = 0;
} // namespace

OutputBatch::OutputBatch() {
  if (g_batch) throw std::logic_error("OutputBatch: one batch at a time");
  g_batch = new std::vector<Held>();
}

OutputBatch::~OutputBatch() {
  if (!g_batch) return;
  for (const Held& h : *g_batch) std::remove(h.temp.c_str());
  delete g_batch;
  g_batch = nullptr;
}

void OutputBatch::commit() {
  std::vector<Held>* held = g_batch;
  g_batch = nullptr;
  std::unique_ptr<std::vector<Held>> owner(held);
  for (size_t i = 0; i < held->size(); ++i) {
    const Held& h = (*held)[i];
    if (std::rename(h.temp.c_str(), h.path.c_str()) != 0) {
      const std::string reason = os_reason();
      for (size_t j = i; j < held->size(); ++j) std::remove((*held)[j].temp.c_str());
      throw IoError(h.name + ": cannot move the finished file into place: " + reason);
    }
  }
}

InputFile::InputFile(const std::string& path) {
  if (names_std_stream(path)) {
    name_ = "<stdin>";
    is_stdin_ = true;
    return;
  }
  name_ = path;
  auto file = std::make_unique<std::ifstream>(path, std::ios::binary);
  if (!*file) throw IoError(path + ": cannot open for reading: " + os_reason());
  owned_ = std::move(file);
}

InputFile::~InputFile() = default;

std::istream& InputFile::stream() { return owned_ ? *owned_ : std::cin; }

OutputFile::OutputFile(const std::string& path, bool binary) {
  if (names_std_stream(path)) {
    name_ = "<stdout>";
    is_stdout_ = true;
    if (binary && isatty(STDOUT_FILENO))
      throw InvalidInput("refusing to write binary data to a terminal; name an output file with -o or redirect stdout");
    return;
  }
  name_ = path_ = path;
  // Devices and pipes (/dev/null, /dev/full, /dev/stdout, a fifo) are written in place:
  // renaming a temporary onto them would replace the device node with a regular file.
  struct stat info {};
  const bool special = ::stat(path.c_str(), &info) == 0 && !S_ISREG(info.st_mode);
  temp_path_ = special ? path : path + ".tmp." + std::to_string(getpid()) + "." + std::to_string(g_temp_counter++);
  auto file = std::make_unique<std::ofstream>(temp_path_, std::ios::binary | std::ios::trunc);
  if (!*file) throw IoError(path + ": cannot open for writing: " + os_reason());
  owned_ = std::move(file);
}

OutputFile::~OutputFile() {
  if (!committed_ && owned_) {
    owned_.reset();
    if (temp_path_ != path_) std::remove(temp_path_.c_str());
  }
}

std::ostream& OutputFile::stream() { return owned_ ? *owned_ : std::cout; }

void OutputFile::commit() {
  std::ostream& out = stream();
  out.flush();
  if (!out) throw IoError(name_ + ": write failed: " + os_reason());
  if (owned_) {
    auto* file = static_cast<std::ofstream*>(owned_.get());
    file->close();
    if (file->fail()) throw IoError(name_ + ": write failed: " + os_reason());
    if (temp_path_ != path_ && g_batch) {
      g_batch->push_back({temp_path_, path_, name_});  // renamed (or removed) by the batch
      committed_ = true;
      return;
    }
    if (temp_path_ != path_ && std::rename(temp_path_.c_str(), path_.c_str()) != 0)
      throw IoError(name_ + ": cannot move the finished file into place: " + os_reason());
  }
  committed_ = true;
}

std::string extension_of(const std::string& path) {
  const auto slash = path.find_last_of('/');
  const auto dot = path.find_last_of('.');
  if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) return "";
  std::string ext = path.substr(dot);
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext;
}

} // namespace dihedra
