// SPDX-License-Identifier: GPL-3.0-or-later
// Run one measurement in a forked child, for benchmarks: its peak resident memory (getrusage)
// is then its own, and a crash or a timeout ends the child, not the benchmark.
#pragma once
#include <csignal>
#include <cstdio>
#include <type_traits>
#include <sys/wait.h>
#include <unistd.h>

namespace dihedra::test {

/// Call `body()` in a child process and copy its result (a trivially copyable struct) into
/// `row` through a pipe. With alarm_seconds > 0 the child is killed after that long, and
/// `*timed_out` (when given) says whether that happened. True when the child returned a row.
template <class Row, class Body>
bool run_in_child(Body&& body, Row& row, unsigned alarm_seconds = 0, bool* timed_out = nullptr) {
  static_assert(std::is_trivially_copyable_v<Row>, "the row crosses a pipe as bytes");
  if (timed_out) *timed_out = false;
  int fd[2];
  if (pipe(fd) != 0) return false;
  std::fflush(stdout);  // the child must not print the parent's buffered lines again
  const pid_t pid = fork();
  if (pid < 0) {
    close(fd[0]);
    close(fd[1]);
    return false;
  }
  if (pid == 0) {
    close(fd[0]);
    if (alarm_seconds > 0) alarm(alarm_seconds);
    const Row r = body();
    const ssize_t w = write(fd[1], &r, sizeof r);
    _exit(w == static_cast<ssize_t>(sizeof r) ? 0 : 1);
  }
  close(fd[1]);
  const ssize_t got = read(fd[0], &row, sizeof row);
  close(fd[0]);
  int status = 0;
  waitpid(pid, &status, 0);
  if (timed_out) *timed_out = WIFSIGNALED(status) && WTERMSIG(status) == SIGALRM;
  return got == static_cast<ssize_t>(sizeof row) && WIFEXITED(status) && WEXITSTATUS(status) == 0;
}

} // namespace dihedra::test
