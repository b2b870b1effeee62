// SPDX-License-Identifier: GPL-3.0-or-later
// Thread defaults for every executable of the project (tools, tests, benches): one OpenBLAS
// thread unless the environment sets OPENBLAS_NUM_THREADS.
//
// Why: CHOLMOD's supernodes hand OpenBLAS dense blocks of a few hundred rows, and OpenBLAS's
// idle threads wait in a sched_yield loop. On a 2-core machine running stages side by side
// (make -j, pipes, a benchmark beside), the spinning thread holds the core another stage needs:
// angles-edit polycube on hand_cgal (8.6k tets, 300 deformation steps) took 57.9 s wall, 19.7 s
// of it in the kernel, with OpenBLAS's default threads, and 15.2 s with one, next to one
// benchmark.
//
// How: OpenBLAS reads its variable in its own initializer, before main(). Setting it from the
// executable's DT_PREINIT_ARRAY (what this file did before, for OMP_WAIT_POLICY too) does not
// work: the C library's initialization, which runs after the pre-initializers, sets environ back
// to the process's initial environment, so the libraries never saw the values (measured:
// getenv("OMP_WAIT_POLICY") at main() was null, openblas_get_num_threads() 2). So the count is
// set after the libraries' initializers instead, by a constructor of the executable calling
// openblas_set_num_threads when the BLAS in use is OpenBLAS (looked up at run time: Debian's
// libblas may be another implementation, which then keeps its own default).
#include <cstdlib>
#include <dlfcn.h>

namespace {
[[gnu::constructor]] void one_openblas_thread_by_default() {
  if (std::getenv("OPENBLAS_NUM_THREADS")) return;
  using SetThreads = void (*)(int);
  if (void* set = dlsym(RTLD_DEFAULT, "openblas_set_num_threads")) reinterpret_cast<SetThreads>(set)(1);
}
} // namespace
