// SPDX-License-Identifier: GPL-3.0-or-later
// Inputs named by path or "-" (stdin), and outputs that appear only when complete.
#pragma once
#include <iosfwd>
#include <memory>
#include <string>

namespace dihedra {

/// An input stream for `path`; "-" or "" is standard input. Throws IoError naming the file.
/// `display_name()` is what error messages call it ("<stdin>" for standard input).
class InputFile {
public:
  explicit InputFile(const std::string& path);
  ~InputFile();
  InputFile(const InputFile&) = delete;
  InputFile& operator=(const InputFile&) = delete;
  std::istream& stream();
  const std::string& display_name() const { return name_; }
  bool is_stdin() const { return is_stdin_; }
private:
  std::string name_;
  bool is_stdin_ = false;
  std::unique_ptr<std::istream> owned_;
};

/// An output written to `path + ".tmp.<pid>.<n>"` and renamed onto `path` by commit() (or by the
/// active OutputBatch); if the object dies without commit() the temporary is removed, so no
/// partial file is ever left.
/// "-" or "" is standard output (committed by flushing); `binary` outputs refuse a terminal.
class OutputFile {
public:
  OutputFile(const std::string& path, bool binary);
  ~OutputFile();
  OutputFile(const OutputFile&) = delete;
  OutputFile& operator=(const OutputFile&) = delete;
  std::ostream& stream();
  /// Flush, check every write succeeded, and move the file into place. Throws IoError.
  void commit();
  const std::string& display_name() const { return name_; }
  bool is_stdout() const { return is_stdout_; }
private:
  std::string name_, path_, temp_path_;
  bool is_stdout_ = false, committed_ = false;
  std::unique_ptr<std::ostream> owned_;
};

/// The outputs of one run, moved into place together. While a batch is alive, OutputFile::commit()
/// writes, flushes and checks its temporary file but leaves the rename to the batch: commit()
/// renames them all; a batch destroyed without commit() (an error on the way) removes them, so
/// a run that fails half way leaves none of its files, old outputs untouched. Standard output
/// and devices are written in place and cannot be held back. One batch at a time (cli::run
/// opens one around every tool's body).
class OutputBatch {
public:
  OutputBatch();
  ~OutputBatch();
  OutputBatch(const OutputBatch&) = delete;
  OutputBatch& operator=(const OutputBatch&) = delete;
  /// Rename every held file into place, in the order they were committed. Throws IoError.
  void commit();
};

/// Lower-case file extension with its dot (".mesh"), or "" if none.
std::string extension_of(const std::string& path);

} // namespace dihedra
