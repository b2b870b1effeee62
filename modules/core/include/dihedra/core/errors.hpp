// SPDX-License-Identifier: GPL-3.0-or-later
// One error hierarchy for the whole toolkit; only tools/common prints them.
#pragma once
#include <cstdint>
#include <stdexcept>
#include <string>

namespace dihedra {

/// Base of every error the modules throw.
struct Error : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// Input data that breaks a documented precondition (bad mesh, bad option value, ...).
struct InvalidInput : Error {
  using Error::Error;
};

/// A file that is not what its format says: carries where (file, byte offset or line).
/// The message is already complete ("FILE: line 12: expected 4 indices"), ready to print.
struct FormatError : Error {
  using Error::Error;
};

/// A numerical solver that failed (factorization, non-finite values).
struct SolverError : Error {
  using Error::Error;
};

/// The operating system refused a read or a write.
struct IoError : Error {
  using Error::Error;
};

} // namespace dihedra
