// SPDX-License-Identifier: GPL-3.0-or-later
// Passive OpenMP waiting by default, for every executable of the project (tools, tests, benches).
//
// Why: libgomp reads OMP_WAIT_POLICY once, when it is loaded, before main() runs, and by
// default its idle threads spin between parallel regions. On a 2-core machine running stages
// side by side (make -j, pipes), a spinning thread holds the core another stage needs:
// flattening a 44k-tet ball took 9.7 s instead of 3.0 s next to one compile job. An entry of
// the executable's DT_PREINIT_ARRAY runs before any shared library's initializer, so it can
// set the default in time. A value the user set is kept (setenv does not overwrite).
#include <cstdlib>

namespace {
void passive_wait_by_default(int, char**, char**) { setenv("OMP_WAIT_POLICY", "PASSIVE", 0); }
} // namespace

[[gnu::section(".preinit_array"), gnu::used]] static void (*const dihedra_preinit_omp_wait)(int, char**, char**) =
    passive_wait_by_default;
