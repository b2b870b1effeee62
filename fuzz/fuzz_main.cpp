// SPDX-License-Identifier: GPL-3.0-or-later
// One libFuzzer binary per reader: DIHEDRA_FUZZ_TARGET is the index into fuzz::Target.
#include "fuzz_readers.hpp"

#include <cstddef>
#include <cstdint>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  (void)dihedra::fuzz::run_one(static_cast<dihedra::fuzz::Target>(DIHEDRA_FUZZ_TARGET),
                               std::string_view(reinterpret_cast<const char*>(data), size));
  return 0;
}
